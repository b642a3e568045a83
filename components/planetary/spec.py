"""A planetary stage as a typed, validated specification: one frozen dataclass per table of its configuration.

The specification mirrors the TOML configuration (:mod:`components.planetary.config` documents the format)
table by table, in SI units with angles in radians and speeds in rad/s:

    StageSpec
      stage         StageInfo: name, model "planar" | "spatial", planets N
      gears         GearsSpec (optional): involute geometry; without it the geometry is lumped (Lin & Parker 1999)
      operating     OperatingSpec (optional): carrier speed [rad/s], carrier torque [N·m]
      material      MaterialSpec (optional): shared by the shaft and the ring
      sun           SunSpec: mass and inertias or the blank's bore; its support when it has no shaft
      ring          RingSpec (with gears: the ring component) or LumpedRingSpec (a rigid body, lumped geometry)
      carrier       CarrierSpec: mass and inertias or an equivalent disc; its support
      planet        PlanetSpec: mass and inertias or the blank's bore; its bearing (PlanetBearingSpec)
      sun_planet, ring_planet   MeshSpec: stiffness, its time variation, damping, transmission error, contact
      shaft         ShaftSpec (optional): the sun shaft; shaft_supports: ShaftSupportSpec per shaft bearing
      damping       DampingSpec (optional): structural β
      errors        ErrorsSpec (optional): pin position errors and per-mesh transmission errors

Each part checks its own fields against its rule table on construction (:mod:`gearsym.spec`), and
:class:`StageSpec` the rules between the parts: the tooth counts assemble, the ring's bore is the ring
gear's tip circle, a lumped geometry gives every radius and pressure angle, an error names an existing
planet, a time-varying mesh has an operating point. Every broken rule raises :class:`gearsym.ConfigError`
naming the full key, before anything is built — the same rules, with the same messages, whether the spec
comes from a file or from Python.
"""

from __future__ import annotations

from functools import cached_property

from components.gears.geometry import Gear, GearPair
from components.gears.phasing import check_assembly
from components.gears.stiffness import SHAPE_MODELS
from components.material import MaterialSpec
from components.ring.spec import MESH_CONTACTS, RingSpec
from components.shaft.spec import ShaftSpec
from gearsym import ConfigError, ModelError
from gearsym.spec import REQUIRED, Angle, Flag, Integer, Number, Speed, Spec, Sub, SubList, Text, specification

MODELS = ("planar", "spatial")
HANDS = {"right": 1, "left": -1}
CONTACTS = MESH_CONTACTS
MESH_TYPES = ("sun_planet", "ring_planet")
#: Relative tolerance of the geometric consistency checks between tables (ring bore against the tip circle, …).
GEOMETRY_TOLERANCE = 1e-6


def _stiffness(unit: str) -> Number:
    return Number(unit, nonnegative=True)


#: Stiffness and damping units of a support direction: translational, rotational.
_TRANSLATIONAL = ("N/m", "N*s/m")
_ROTATIONAL = ("N*m/rad", "N*m*s/rad")


def _support_rules(translational: tuple[str, ...]) -> dict[str, Number]:
    """Stiffness ``<direction>`` and damping ``<direction>_damping`` rules, ≥ 0, of a support's directions."""
    rules = {}
    for direction, (stiffness, damping) in [(d, _TRANSLATIONAL) for d in (*translational, "axial")] + \
                                           [(d, _ROTATIONAL) for d in ("tilt", "torsional")]:
        rules[direction] = _stiffness(stiffness)
        rules[f"{direction}_damping"] = _stiffness(damping)
    return rules


@specification
class StageInfo(Spec):
    """The stage's name, model ("planar": x, y, θz per body; "spatial": six coordinates) and planet count N."""

    name: str = REQUIRED
    model: str = REQUIRED
    planets: int = REQUIRED

    RULES = {"name": Text(), "model": Text(choices=MODELS), "planets": Integer(minimum=1)}
    DEFAULT_PATH = "stage"


@specification
class SupportSpec(Spec):
    """A central member's support to ground, diagonal in its frame: ``lateral`` (both in-plane directions),
    ``axial`` [N/m], ``tilt`` (about both in-plane axes), ``torsional`` [N·m/rad], and their damping."""

    lateral: float = 0.0
    axial: float = 0.0
    tilt: float = 0.0
    torsional: float = 0.0
    lateral_damping: float = 0.0
    axial_damping: float = 0.0
    tilt_damping: float = 0.0
    torsional_damping: float = 0.0

    RULES = _support_rules(("lateral",))


@specification
class PlanetBearingSpec(Spec):
    """A planet's bearing on its carrier pin, in the carrier frame at the planet: ``radial``, ``tangential``,
    ``axial`` [N/m], ``tilt``, ``torsional`` [N·m/rad], and their damping."""

    radial: float = 0.0
    tangential: float = 0.0
    axial: float = 0.0
    tilt: float = 0.0
    torsional: float = 0.0
    radial_damping: float = 0.0
    tangential_damping: float = 0.0
    axial_damping: float = 0.0
    tilt_damping: float = 0.0
    torsional_damping: float = 0.0

    RULES = _support_rules(("radial", "tangential"))
    DEFAULT_PATH = "planet.bearing"


_INERTIA_RULES = {
    "mass": Number("kg", positive=True, optional=True),
    "polar_inertia": Number("kg*m^2", positive=True, optional=True),
    "transverse_inertia": Number("kg*m^2", positive=True, optional=True),
}


class _Member(Spec):
    """What the rigid members share: mass [kg], polar and transverse inertia [kg·m²] (None: from the gear blank)."""

    def validate(self) -> None:
        if self.mass is not None and self.polar_inertia is None:
            raise self.error("polar_inertia", "required with mass (give both, or neither to use the blank)")


@specification
class SunSpec(_Member):
    """The sun gear: mass and inertias, or its blank's ``bore_diameter`` [m] (with [gears]); ``base_radius``
    [m] in a lumped geometry; ``support`` to ground when it has no shaft."""

    mass: float | None = None
    polar_inertia: float | None = None
    transverse_inertia: float | None = None
    bore_diameter: float = 0.0
    base_radius: float | None = None
    support: SupportSpec | None = None

    RULES = {**_INERTIA_RULES, "bore_diameter": Number("m", nonnegative=True),
             "base_radius": Number("m", positive=True, optional=True), "support": Sub((SupportSpec,), optional=True)}
    DEFAULT_PATH = "sun"


@specification
class PlanetSpec(_Member):
    """A planet (all alike): mass and inertias, or its blank's ``bore_diameter`` [m]; ``base_radius`` [m] in a
    lumped geometry; its ``bearing`` on the carrier pin."""

    bearing: PlanetBearingSpec = REQUIRED
    mass: float | None = None
    polar_inertia: float | None = None
    transverse_inertia: float | None = None
    bore_diameter: float = 0.0
    base_radius: float | None = None

    RULES = {**_INERTIA_RULES, "bore_diameter": Number("m", nonnegative=True),
             "base_radius": Number("m", positive=True, optional=True), "bearing": Sub((PlanetBearingSpec,))}
    DEFAULT_PATH = "planet"


@specification
class CarrierSpec(_Member):
    """The carrier: mass and inertias, or an equivalent annular disc (``outer_diameter``, ``inner_diameter``,
    ``width`` [m]); ``radius`` [m] of the planet centres in a lumped geometry; its ``support``."""

    support: SupportSpec = REQUIRED
    mass: float | None = None
    polar_inertia: float | None = None
    transverse_inertia: float | None = None
    outer_diameter: float | None = None
    inner_diameter: float | None = None
    width: float | None = None
    radius: float | None = None

    RULES = {**_INERTIA_RULES, "outer_diameter": Number("m", positive=True, optional=True),
             "inner_diameter": Number("m", nonnegative=True, optional=True),
             "width": Number("m", positive=True, optional=True), "radius": Number("m", positive=True, optional=True),
             "support": Sub((SupportSpec,))}
    DEFAULT_PATH = "carrier"

    def validate(self) -> None:
        super().validate()
        disc = ("outer_diameter", "inner_diameter", "width")
        if self.mass is not None:
            given = next((name for name in disc if getattr(self, name) is not None), None)
            if given is not None:
                raise self.error(given, "not used: the mass and inertias are given (the disc gives them only without mass)")
            return
        if self.radius is not None:  # lumped geometry: the stage asks for the mass
            return
        for name in disc:
            if getattr(self, name) is None:
                raise self.error(name, "required key is missing (the carrier's disc, or its mass and inertias)")
        if self.inner_diameter >= self.outer_diameter:
            raise self.error("inner_diameter", f"must be < outer_diameter = {self.outer_diameter:g} m")

    @property
    def blank(self) -> tuple[float, float, float] | None:
        """(outer diameter, inner diameter, width) [m] of the equivalent disc, or None (mass given)."""
        return None if self.mass is not None else (self.outer_diameter, self.inner_diameter, self.width)


@specification
class LumpedRingSpec(_Member):
    """The ring of a lumped geometry (no [gears]): a rigid body with mass [kg], polar inertia [kg·m²], base
    radius [m] and its ``support`` (transverse inertia default: half the polar one)."""

    mass: float = REQUIRED
    polar_inertia: float = REQUIRED
    base_radius: float = REQUIRED
    support: SupportSpec = REQUIRED
    transverse_inertia: float | None = None

    RULES = {**_INERTIA_RULES, "mass": Number("kg", positive=True), "polar_inertia": Number("kg*m^2", positive=True),
             "base_radius": Number("m", positive=True), "support": Sub((SupportSpec,))}
    DEFAULT_PATH = "ring"


@specification
class MeshSpec(Spec):
    """A mesh type: mean stiffness [N/m], its time variation (``stiffness_model``, exact or a Fourier series of
    ``fourier_harmonics`` terms), damping [N·s/m] or damping ratio, the static transmission error amplitude and
    mean [m], loss of contact, the contact on a flexible ring ("line" | "point"), and the pressure angle [rad]
    of a lumped geometry."""

    stiffness: float = REQUIRED
    stiffness_model: str = "constant"
    fourier_harmonics: int = 0
    damping: float | None = None
    damping_ratio: float | None = None
    transmission_error: float | None = None
    transmission_error_mean: float = 0.0
    loss_of_contact: bool = False
    contact: str = "line"
    pressure_angle: float | None = None

    RULES = {
        "stiffness": Number("N/m", positive=True),
        "stiffness_model": Text(choices=tuple(SHAPE_MODELS)),
        "fourier_harmonics": Integer(minimum=0),
        "damping": Number("N*s/m", nonnegative=True, optional=True),
        "damping_ratio": Number("1", nonnegative=True, optional=True),
        "transmission_error": Number("m", nonnegative=True, optional=True),
        "transmission_error_mean": Number("m"),
        "loss_of_contact": Flag(),
        "contact": Text(choices=CONTACTS),
        "pressure_angle": Angle(minimum=0.0, maximum=45.0, optional=True),
    }

    def validate(self) -> None:
        if self.damping is not None and self.damping_ratio is not None:
            raise self.error("damping_ratio", "give damping or damping_ratio, not both")

    @property
    def time_varying(self) -> bool:
        """True if the stiffness varies or a transmission error is given (the mesh needs the mesh frequency)."""
        return self.stiffness_model != "constant" or self.transmission_error is not None


@specification
class GearsSpec(Spec):
    """The involute geometry of the stage (normal module [m], pressure and helix angles [rad], the planets'
    hand, tooth counts, face widths [m]); the sun is of the opposite hand, the ring of the planets'."""

    normal_module: float = REQUIRED
    normal_pressure_angle: float = REQUIRED
    helix_angle: float = REQUIRED
    sun_teeth: int = REQUIRED
    planet_teeth: int = REQUIRED
    ring_teeth: int = REQUIRED
    sun_face_width: float = REQUIRED
    planet_face_width: float = REQUIRED
    ring_face_width: float = REQUIRED
    planet_hand: str = "right"

    RULES = {
        "normal_module": Number("m", positive=True),
        "normal_pressure_angle": Angle(minimum=5.0, maximum=40.0),
        "helix_angle": Angle(minimum=0.0, maximum=45.0),
        "sun_teeth": Integer(minimum=3),
        "planet_teeth": Integer(minimum=3),
        "ring_teeth": Integer(minimum=3),
        "sun_face_width": Number("m", positive=True),
        "planet_face_width": Number("m", positive=True),
        "ring_face_width": Number("m", positive=True),
        "planet_hand": Text(choices=tuple(HANDS)),
    }
    DEFAULT_PATH = "gears"

    def validate(self) -> None:
        try:
            self.sun_planet, self.ring_planet  # noqa: B018 - the gears and pairs check their own rules
        except ModelError as error:
            raise self.error("", str(error)) from None

    @property
    def hand(self) -> int:
        """+1 for right-handed planets, −1 for left-handed."""
        return HANDS[self.planet_hand]

    def _gear(self, name: str, hand: int, internal: bool = False) -> Gear:
        return Gear(getattr(self, f"{name}_teeth"), self.normal_module, self.normal_pressure_angle, self.helix_angle,
                    face_width=getattr(self, f"{name}_face_width"), internal=internal, hand=hand, name=name)

    @cached_property
    def sun(self) -> Gear:
        """The sun gear."""
        return self._gear("sun", -self.hand)

    @cached_property
    def planet(self) -> Gear:
        """A planet gear."""
        return self._gear("planet", self.hand)

    @cached_property
    def ring(self) -> Gear:
        """The ring gear (internal)."""
        return self._gear("ring", self.hand, internal=True)

    @cached_property
    def sun_planet(self) -> GearPair:
        """GearPair(sun, planet)."""
        return GearPair(self.sun, self.planet)

    @cached_property
    def ring_planet(self) -> GearPair:
        """GearPair(ring, planet)."""
        return GearPair(self.ring, self.planet)


@specification
class OperatingSpec(Spec):
    """The operating point: carrier speed [rad/s] and input torque [N·m], both signed about +z."""

    carrier_speed: float = REQUIRED
    carrier_torque: float = REQUIRED

    RULES = {"carrier_speed": Speed(), "carrier_torque": Number("N*m")}
    DEFAULT_PATH = "operating"

    def validate(self) -> None:
        for name in ("carrier_speed", "carrier_torque"):
            if getattr(self, name) == 0:
                raise self.error(name, "must be non-zero")
        if self.carrier_speed * self.carrier_torque < 0:
            raise self.error("carrier_torque", "must have the sign of the carrier speed (power flows in at the carrier)")


@specification
class PinErrorSpec(Spec):
    """The position error of one planet's pin [m], in the carrier frame at that planet (planets from 1)."""

    planet: int = REQUIRED
    radial: float = 0.0
    tangential: float = 0.0
    axial: float = 0.0

    RULES = {"planet": Integer(minimum=1), "radial": Number("m"), "tangential": Number("m"), "axial": Number("m")}


@specification
class ToothErrorSpec(Spec):
    """The static transmission error of one mesh of one planet: amplitude and mean [m] (overrides the mesh type's)."""

    mesh: str = REQUIRED
    planet: int = REQUIRED
    amplitude: float = REQUIRED
    mean: float = 0.0

    RULES = {"mesh": Text(choices=MESH_TYPES), "planet": Integer(minimum=1), "amplitude": Number("m", nonnegative=True),
             "mean": Number("m")}


@specification
class ErrorsSpec(Spec):
    """Manufacturing errors: ``pin`` position errors and per-mesh ``transmission`` errors."""

    pin: tuple[PinErrorSpec, ...] = ()
    transmission: tuple[ToothErrorSpec, ...] = ()

    RULES = {"pin": SubList(PinErrorSpec), "transmission": SubList(ToothErrorSpec)}
    DEFAULT_PATH = "errors"


@specification
class ShaftSupportSpec(Spec):
    """A bearing on a shaft node: lateral, axial [N/m], tilt [N·m/rad]."""

    node: int = REQUIRED
    lateral: float = REQUIRED
    axial: float = 0.0
    tilt: float = 0.0

    RULES = {"node": Integer(minimum=1), "lateral": _stiffness("N/m"), "axial": _stiffness("N/m"),
             "tilt": _stiffness("N*m/rad")}


@specification
class DampingSpec(Spec):
    """Structural damping: β [s] of c = βk in every support and bearing direction, and the default Rayleigh β
    of the shaft and the ring."""

    structural: float = 0.0

    RULES = {"structural": Number("s", nonnegative=True)}
    DEFAULT_PATH = "damping"


def _ring_kind(table) -> type[Spec]:  # noqa: ANN001 - the parsed root table
    """With [gears] the [ring] table is the ring component's; without, the lumped rigid ring's."""
    return RingSpec if "gears" in table else LumpedRingSpec


@specification
class StageSpec(Spec):
    """A validated planetary stage (module docstring)."""

    stage: StageInfo = REQUIRED
    sun: SunSpec = REQUIRED
    ring: RingSpec | LumpedRingSpec = REQUIRED
    carrier: CarrierSpec = REQUIRED
    planet: PlanetSpec = REQUIRED
    sun_planet: MeshSpec = REQUIRED
    ring_planet: MeshSpec = REQUIRED
    gears: GearsSpec | None = None
    operating: OperatingSpec | None = None
    material: MaterialSpec | None = None
    shaft: ShaftSpec | None = None
    shaft_supports: tuple[ShaftSupportSpec, ...] = ()
    damping: DampingSpec | None = None
    errors: ErrorsSpec | None = None

    RULES = {
        "stage": Sub((StageInfo,)),
        "gears": Sub((GearsSpec,), optional=True),
        "operating": Sub((OperatingSpec,), optional=True),
        "material": Sub((MaterialSpec,), optional=True),
        "sun": Sub((SunSpec,)),
        "ring": Sub((RingSpec, LumpedRingSpec), pick=_ring_kind),
        "carrier": Sub((CarrierSpec,)),
        "planet": Sub((PlanetSpec,)),
        "sun_planet": Sub((MeshSpec,)),
        "ring_planet": Sub((MeshSpec,)),
        "shaft": Sub((ShaftSpec,), optional=True),
        "shaft_supports": SubList(ShaftSupportSpec),
        "damping": Sub((DampingSpec,), optional=True),
        "errors": Sub((ErrorsSpec,), optional=True),
    }
    DEFAULT_PATH = ""

    # ------------------------------------------------------------------ views
    @property
    def name(self) -> str:
        """The stage's name."""
        return self.stage.name

    @property
    def planets(self) -> int:
        """The number of planets N."""
        return self.stage.planets

    @property
    def spatial(self) -> bool:
        """True for the 3-D model (six coordinates per body)."""
        return self.stage.model == "spatial"

    @property
    def lumped(self) -> bool:
        """True without [gears]: radii and pressure angles given per member and mesh (Lin & Parker 1999)."""
        return self.gears is None

    @property
    def structural_damping(self) -> float:
        """β [s] of the structural damping (0 without [damping])."""
        return 0.0 if self.damping is None else self.damping.structural

    @property
    def pin_errors(self) -> tuple[PinErrorSpec, ...]:
        """The planets' pin position errors."""
        return () if self.errors is None else self.errors.pin

    @property
    def tooth_errors(self) -> tuple[ToothErrorSpec, ...]:
        """The per-mesh transmission errors."""
        return () if self.errors is None else self.errors.transmission

    @property
    def mid_face(self) -> float:
        """z of the members' centres [m]: the sun's mid-face (z = 0 at its front face; 0 for a lumped geometry)."""
        return 0.0 if self.gears is None else 0.5 * self.gears.sun_face_width

    # ------------------------------------------------------------------ rules between the tables
    def validate(self) -> None:
        self._check_geometry()
        self._check_members()
        self._check_shaft()
        self._check_errors()
        for kind in MESH_TYPES:
            mesh: MeshSpec = getattr(self, kind)
            if mesh.time_varying and (self.gears is None or self.operating is None):
                field = "stiffness_model" if mesh.stiffness_model != "constant" else "transmission_error"
                raise mesh.error(field, "a time-varying mesh needs [gears] and [operating] (the mesh frequency and phases)")

    def _check_geometry(self) -> None:
        lumped = self.gears is None
        if lumped != isinstance(self.ring, LumpedRingSpec):
            raise self.error("ring", "must be a LumpedRingSpec without [gears] and a RingSpec with them")
        if self.operating is not None and lumped:
            raise self.operating.error("", "needs [gears] (the tooth counts set the output torque and the mesh frequency)")
        for kind in MESH_TYPES:
            mesh: MeshSpec = getattr(self, kind)
            if lumped and mesh.pressure_angle is None:
                raise mesh.error("pressure_angle", "required key is missing (a lumped geometry gives each mesh's pressure angle)")
            if not lumped and mesh.pressure_angle is not None:
                raise mesh.error("pressure_angle", "not used with [gears] (the gear geometry gives it)")
        if lumped:
            return
        gears = self.gears
        try:
            check_assembly(gears.sun_teeth, gears.ring_teeth, self.planets, gears.planet_teeth,
                           sun_planet=gears.sun_planet, ring_planet=gears.ring_planet)
        except ConfigError as error:
            raise gears.error("sun_teeth", str(error)) from None
        ring: RingSpec = self.ring
        for name, expected in (("inner_radius", gears.ring.tip_radius), ("face_width", gears.ring.face_width)):
            given = getattr(ring, name)
            if abs(given - expected) > GEOMETRY_TOLERANCE * abs(expected):
                raise ring.error(name, f"is {given:.9g} m but the gear geometry gives {expected:.9g} m")
        for name in ("mesh_radius", "mesh_angles"):
            if getattr(ring, name):
                raise ring.error(name, "not used in a stage: the stage puts the contact lines where its planets mesh")
        if ring.mesh_contact is not None:
            raise ring.error("mesh_contact", "not used in a stage: ring_planet.contact says where the meshes act on the ring")
        pitch = gears.ring_planet.operating_pitch_radius(gears.ring)
        if ring.flexible and ring.inner_radius * ring.gamma < pitch:
            raise ring.error("gamma", f"the ring's outer radius γR0 = {ring.inner_radius * ring.gamma:g} m must exceed "
                                      f"the pitch circle r = {pitch:g} m where the meshes act, got γ = {ring.gamma:g}")

    def _check_members(self) -> None:
        lumped = self.gears is None
        for member, radius in ((self.sun, "base_radius"), (self.carrier, "radius"), (self.planet, "base_radius")):
            if lumped:
                for name in ("mass", "polar_inertia", radius):
                    if getattr(member, name) is None:
                        raise member.error(name, "required key is missing (no [gears] geometry to derive it)")
                if self.spatial and member.transverse_inertia is None:
                    raise member.error("transverse_inertia", "required for a spatial model without [gears]")
            elif getattr(member, radius) is not None:
                raise member.error(radius, "not used with [gears] (the gear geometry gives it)")
        if self.shaft is None and self.sun.support is None:
            raise self.sun.error("support", "required key is missing (the sun's support to ground, or a [shaft])")
        if self.shaft is not None and self.sun.support is not None:
            raise self.sun.error("support", "not used: this member is carried by the sun shaft ([shaft_supports])")

    def _check_shaft(self) -> None:
        shaft = self.shaft
        if shaft is None:
            if self.shaft_supports:
                raise self.error("shaft_supports", "only with a [shaft]")
            return
        if self.material is None:
            raise self.error("material", "required key is missing (the sun shaft needs youngs_modulus, poisson_ratio, density)")
        for label, role in (("sun", "the node the sun gear sits on"), ("load", "the node the output torque acts at")):
            if shaft.labelled_node(label) is None:
                raise shaft.error(f"{label}_node", f"required key is missing ({role})")
        z = float(shaft.stations[shaft.labelled_node("sun") - 1])
        if abs(z - self.mid_face) > GEOMETRY_TOLERANCE * max(abs(self.mid_face), 1.0):
            raise shaft.error("sun_node", f"the node lies at z = {z:.9g} m but the sun's mid-face is at z = "
                                          f"{self.mid_face:.9g} m (the members are centred there)")
        for support in self.shaft_supports:
            if support.node > shaft.node_count:
                raise support.error("node", f"must be ≤ the shaft's {shaft.node_count} nodes, got {support.node}")

    def _check_errors(self) -> None:
        seen: dict[tuple, str] = {}
        for error in (*self.pin_errors, *self.tooth_errors):
            if error.planet > self.planets:
                raise error.error("planet", f"must be ≤ the number of planets {self.planets}, got {error.planet}")
            identity = (type(error), getattr(error, "mesh", None), error.planet)
            if identity in seen:
                raise error.error("planet", f"planet {error.planet} already has this error ({seen[identity]})")
            seen[identity] = error.path

