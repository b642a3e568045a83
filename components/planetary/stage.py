"""Build the system of a planetary stage from its :class:`StageSpec`.

Members: sun, ring and carrier centred on the axis at the mid-face z_m (z = 0 at the sun's front face);
N planets at ψ_n = 2π(n−1)/N on the centre distance, coordinates radial/tangential/axial in the carrier
frame, each on a bearing to the carrier's pin point (pin errors are the bearing's seat offsets). The
sun sits on node ``sun_node`` of its Timoshenko shaft when the configuration has one (joined
coordinates), the shaft on ``[[shaft_supports]]``, its torsion held at the output end (last node) and
the output torque at ``load_node``; otherwise the sun has a support to ground. The ring is a rigid body
(lumped), or the ring component of ``[ring]`` (rigid, flexible or reduced flexible).

Meshes (:class:`components.mesh.GearMesh`): the lines of action of :mod:`components.gears.line_of_action`
for the loaded drive side s = −sgn(T_c), the mesh phases of :mod:`components.gears.phasing` (sun sense
σ from the carrier speed), the stiffness shape of ``stiffness_model`` (exact or its Fourier series),
the transmission error, a damping ratio on the pair's equivalent mass
m_e = 1/(r_b,a²/J_a + r_b,b²/J_b). On the flexible ring the mesh acts on the ring's displacement
averaged along the contact line across the face width (``contact = "line"``) or at the pitch-line
midpoint x = B/2 (``"point"``, the paper's choice). Without [gears] the geometry is lumped: Lin &
Parker's directions d_sn = (−sin(ψ−α), cos(ψ−α), 0), d_rn = (−sin(ψ+α), cos(ψ+α), 0) with each gear's
port on its own pitch point r_b/cos α, so that its moment arm is its own base radius.

Loads: the carrier input torque T_c ("operating.carrier_torque") about +z on the carrier and the output
torque −T_c Z_s/(Z_s + Z_r) on the sun (shaft load node).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from components.bearing import Bearing
from components.gears.blanks import annular_cylinder, external_gear_blank
from components.gears.harmonics import MeshHarmonics
from components.gears.line_of_action import mesh_geometry, transverse_direction
from components.gears.phasing import MeshPhases, drive_side_for_carrier_torque, mesh_phases, sun_rotation_sense
from components.gears.stiffness import shape_for_pair
from components.mesh import GearMesh
from components.planetary.spec import CarrierSpec, MeshSpec, PlanetBearingSpec, PlanetSpec, StageSpec, SunSpec, SupportSpec
from components.ring.base import RingBase
from components.ring.spec import MeshLines, build_ring
from components.rigid_body import RigidBody
from components.shaft.shaft import TimoshenkoShaft
from components.shaft.spec import build_shaft
from gearsym import Component, ModelError, Parameter, PortLoad, System, ca


@dataclass
class PlanetaryStage:
    """A built planetary stage: the system and handles on its members, meshes and operating data."""

    spec: StageSpec
    system: System
    sun: RigidBody
    ring: Component
    carrier: RigidBody
    planets: list[RigidBody] = field(default_factory=list)
    sun_meshes: list[GearMesh] = field(default_factory=list)
    ring_meshes: list[GearMesh] = field(default_factory=list)
    shaft: TimoshenkoShaft | None = None
    phases: MeshPhases | None = None
    drive_side: int = 1
    mid_face: float = 0.0
    error_parameters: list[str] = field(default_factory=list)
    carrier_speed: Parameter | None = None
    mesh_frequency_function: ca.Function | None = field(default=None, repr=False)

    @property
    def central_members(self) -> list[str]:
        """Names of the components whose coordinates belong to the central members."""
        sun = self.shaft.name if self.shaft is not None else self.sun.name
        return [sun, self.ring.name, self.carrier.name]

    @property
    def planet_members(self) -> list[str]:
        """Names of the planet components."""
        return [p.name for p in self.planets]

    @property
    def planet_angles(self) -> np.ndarray:
        """ψ_n = 2π(n−1)/N [rad]."""
        return 2 * np.pi * np.arange(self.spec.planets) / self.spec.planets

    def mesh_frequency(self, values: Mapping[str, float] | None = None) -> float:
        """f_m = Z_r |Ω_c| / 2π [Hz] (ring fixed) at the parameter values (``operating.carrier_speed`` may change).

        The model's own expression of f_m (the one its meshes are excited at), evaluated at the carrier speed.
        """
        if self.mesh_frequency_function is None:
            raise ModelError(f"stage {self.spec.name}: the mesh frequency needs [gears] (the ring's teeth) and "
                             "[operating] (the carrier speed)")
        speed = self.carrier_speed
        value = speed.check(float((values or {}).get(speed.name, speed.value)))
        return float(self.mesh_frequency_function(value))

    @property
    def flexible_ring(self) -> bool:
        """True if the ring is elastic (a Ritz or reduced ring)."""
        return isinstance(self.ring, RingBase) and self.ring.resolution != (0, 1)


# ------------------------------------------------------------------------------ members
def _inertias(spec: SunSpec | CarrierSpec | PlanetSpec, default: tuple[float, float, float]) -> tuple[float, float, float]:
    """(mass, polar, transverse): the configuration's values where given, else the blank's."""
    mass = spec.mass if spec.mass is not None else default[0]
    polar = spec.polar_inertia if spec.polar_inertia is not None else default[1]
    transverse = spec.transverse_inertia if spec.transverse_inertia is not None else default[2]
    return mass, polar, transverse


def _body(name: str, masses: tuple[float, float, float], planar: bool, position, frame_angle=0.0,
          group: str | None = None, source: str = "") -> RigidBody:
    mass, polar, transverse = masses
    inertia = polar if planar else (transverse, transverse, polar)
    return RigidBody(name, mass, inertia, position=position, frame_angle=frame_angle, planar=planar,
                     group=group or name, source=source)


def _support_directions(support: SupportSpec | PlanetBearingSpec, planar: bool, beta: float = 0.0) -> tuple[dict, dict]:
    """Stiffness and damping maps of a support (directions with zero stiffness are left out).

    Damping per direction: the configured coefficient plus the structural part β k.
    """
    planet = isinstance(support, PlanetBearingSpec)
    pairs = [("x", "radial" if planet else "lateral"), ("y", "tangential" if planet else "lateral"),
             ("rz", "torsional")]
    if not planar:
        pairs += [("z", "axial"), ("rx", "tilt"), ("ry", "tilt")]
    stiffness, damping = {}, {}
    for direction, key in pairs:
        value = getattr(support, key)
        if value > 0:
            stiffness[direction] = value
            damping[direction] = getattr(support, f"{key}_damping") + beta * value
    return stiffness, damping


def _ground_support(body: RigidBody, support: SupportSpec, planar: bool, source: str, beta: float = 0.0) -> Bearing:
    stiffness, damping = _support_directions(support, planar, beta=beta)
    return Bearing(f"{body.name}_support", body.port(name=f"{body.name}.centre"), stiffness=stiffness,
                   damping=damping, group="supports", source=source)


# ------------------------------------------------------------------------------ builder
def build_stage(spec: StageSpec) -> PlanetaryStage:
    """Assemble the elements of the stage into a :class:`gearsym.System` (not yet assembled)."""
    return _StageBuilder(spec).build()


class _StageBuilder:
    """One build of a stage: the steps of :func:`build_stage`, sharing the geometry they derive."""

    def __init__(self, spec: StageSpec) -> None:
        self.spec = spec
        self.planar = not spec.spatial
        self.source = spec.source
        self.system = System(spec.name)
        gears = spec.gears
        if gears is not None:
            self.sun_pair, self.ring_pair = gears.sun_planet, gears.ring_planet
            self.centre_distance = self.sun_pair.operating_centre_distance
        else:
            self.centre_distance = spec.carrier.radius
        self.mid_face = spec.mid_face
        operating = spec.operating
        self.drive_side = drive_side_for_carrier_torque(operating.carrier_torque) if operating else 1
        self.phases = None
        if gears is not None and operating is not None:
            sigma = sun_rotation_sense(gears.sun.teeth, gears.ring.teeth, operating.carrier_speed)
            self.phases = mesh_phases(self.sun_pair, self.ring_pair, spec.planets, drive_side=self.drive_side,
                                      sun_rotation=sigma)
        self.speed = None
        if operating is not None:
            self.speed = Parameter("operating.carrier_speed", operating.carrier_speed, "rad/s",
                                   "carrier speed about +z (ring fixed)", source=self.source)
        # one mesh-frequency expression f_m = Z_r |Ω_c| / 2π and one set of shared harmonics for all meshes
        self.frequency = None
        if self.speed is not None and gears is not None:
            self.frequency = gears.ring.teeth * ca.fabs(self.speed.symbol) / (2 * math.pi)
        count = max(spec.sun_planet.fourier_harmonics, spec.ring_planet.fourier_harmonics)
        self.harmonics = MeshHarmonics(self.frequency, count) if self.frequency is not None and count else None
        self.error_parameters: list[str] = []
        self.beta = spec.structural_damping

    @property
    def centre(self) -> np.ndarray:
        return np.array([0.0, 0.0, self.mid_face])

    def build(self) -> PlanetaryStage:
        sun, shaft = self._sun()
        carrier = self._carrier()
        ring = self._ring()
        stage = PlanetaryStage(self.spec, self.system, sun, ring, carrier, shaft=shaft, phases=self.phases,
                               drive_side=self.drive_side, mid_face=self.mid_face, carrier_speed=self.speed)
        if self.frequency is not None:
            stage.mesh_frequency_function = ca.Function("mesh_frequency", [self.speed.symbol], [self.frequency])
        for n in range(self.spec.planets):
            self._planet(stage, n)
        self._loads(stage)
        stage.error_parameters = self.error_parameters
        return stage

    # -- members
    def _sun(self) -> tuple[RigidBody, TimoshenkoShaft | None]:
        spec = self.spec
        blank = (0.0, 0.0, 0.0)
        if spec.gears is not None:
            b = external_gear_blank(spec.gears.sun, bore_diameter=spec.sun.bore_diameter)
            blank = (b.mass, b.polar_inertia, b.transverse_inertia)
        sun = _body("sun", _inertias(spec.sun, blank), self.planar, self.centre, source=self.source)
        self.system.add(sun)
        if spec.shaft is None:
            self.system.add(_ground_support(sun, spec.sun.support, self.planar, self.source, self.beta))
            return sun, None
        shaft_spec = spec.shaft
        if self.beta and shaft_spec.stiffness_damping is None:
            shaft_spec = replace(shaft_spec, stiffness_damping=self.beta)
        shaft = build_shaft(shaft_spec, spec.material)
        node = shaft.labelled_node("sun")
        self.system.add(shaft)
        self.system.join(sun.coordinates, shaft.node_coordinates(node))
        for support in spec.shaft_supports:
            stiffness = {"x": support.lateral, "y": support.lateral}
            if support.axial > 0:
                stiffness["z"] = support.axial
            if support.tilt > 0:
                stiffness.update(rx=support.tilt, ry=support.tilt)
            damping = {direction: self.beta * value for direction, value in stiffness.items()}
            self.system.add(Bearing(f"shaft_support{support.node}", shaft.node_port(support.node), stiffness=stiffness,
                                    damping=damping, group="supports", source=self.source))
        self.system.ground(shaft.node_coordinate(shaft.node_count, "theta_z"))
        return sun, shaft

    def _carrier(self) -> RigidBody:
        spec = self.spec
        blank = (0.0, 0.0, 0.0)
        if spec.carrier.blank is not None:
            outer, inner, width = spec.carrier.blank
            b = annular_cylinder(outer / 2, inner / 2, width)
            blank = (b.mass, b.polar_inertia, b.transverse_inertia)
        carrier = _body("carrier", _inertias(spec.carrier, blank), self.planar, self.centre, source=self.source)
        self.system.add(carrier, _ground_support(carrier, spec.carrier.support, self.planar, self.source, self.beta))
        return carrier

    def _ring(self) -> Component:
        spec = self.spec
        if spec.gears is None:
            ring = _body("ring", (spec.ring.mass, spec.ring.polar_inertia, spec.ring.transverse_inertia or spec.ring.polar_inertia / 2),
                         self.planar, self.centre, source=self.source)
            self.system.add(ring, _ground_support(ring, spec.ring.support, self.planar, self.source, self.beta))
            return ring
        ring_spec = spec.ring
        if self.beta and ring_spec.flexible and ring_spec.stiffness_damping is None:
            ring_spec = replace(ring_spec, stiffness_damping=self.beta)
        ring = build_ring(ring_spec, spec.material, self._mesh_lines())
        self.system.add(ring)
        return ring

    def _mesh_lines(self) -> MeshLines:
        """The ring–planet contact lines: on the ring's operating pitch circle, at the planets, along their helix, the
        meshes acting along them or at their midpoints (``ring_planet.contact``), each loaded along its mesh's contact
        normal (the only direction a mesh force has)."""
        gear = self.spec.gears.ring
        angles = tuple(float(a) for a in 2 * np.pi * np.arange(self.spec.planets) / self.spec.planets)
        normals = tuple(tuple(float(c) for c in mesh_geometry(self.ring_pair, psi, drive_side=self.drive_side).normal)
                        for psi in angles)
        return MeshLines(self.ring_pair.operating_pitch_radius(gear), angles, self.spec.gears.hand * gear.helix_angle,
                         self.spec.ring_planet.contact, normals)

    # -- planets and meshes
    def _planet_masses(self) -> tuple[float, float, float]:
        spec = self.spec
        blank = (0.0, 0.0, 0.0)
        if spec.gears is not None:
            b = external_gear_blank(spec.gears.planet, bore_diameter=spec.planet.bore_diameter)
            blank = (b.mass, b.polar_inertia, b.transverse_inertia)
        return _inertias(spec.planet, blank)

    def _planet(self, stage: PlanetaryStage, index: int) -> None:
        spec = self.spec
        n = index + 1
        psi = stage.planet_angles[index]
        radial = np.array([math.cos(psi), math.sin(psi), 0.0])
        centre = self.centre_distance * radial + self.centre
        planet = _body(f"planet{n}", self._planet_masses(), self.planar, centre, psi, group="planets", source=self.source)
        stiffness, damping = _support_directions(spec.planet.bearing, self.planar, beta=self.beta)
        pin = next((e for e in spec.pin_errors if e.planet == n), None)
        offset = {} if pin is None else {k: v for k, v in (("x", pin.radial), ("y", pin.tangential), ("z", pin.axial)) if k in stiffness}
        bearing = Bearing(f"planet{n}_bearing", planet.port(name=f"planet{n}.centre"),
                          stage.carrier.port(centre, name=f"carrier.pin{n}"), stiffness=stiffness, damping=damping,
                          offset=offset, frame_angle=psi, group="planet bearings", source=self.source)
        self.error_parameters += [p.name for p in bearing.parameters if p.name.split(".")[-1].startswith("e_")]
        self.system.add(planet, bearing)
        stage.planets.append(planet)
        for kind in ("sun_planet", "ring_planet"):
            mesh = self._mesh(stage, kind, planet, index, psi, radial, centre)
            self.system.add(mesh)
            (stage.sun_meshes if kind == "sun_planet" else stage.ring_meshes).append(mesh)

    def _mesh(self, stage, kind: str, planet: RigidBody, index: int, psi: float, radial, centre) -> GearMesh:
        spec = self.spec
        mesh_spec: MeshSpec = getattr(spec, kind)
        n = index + 1
        central = stage.sun if kind == "sun_planet" else stage.ring
        if spec.gears is None:
            alpha = mesh_spec.pressure_angle
            normal = transverse_direction("external" if kind == "sun_planet" else "internal", psi, alpha, self.drive_side)
            central_radius = (spec.sun if kind == "sun_planet" else spec.ring).base_radius / math.cos(alpha)
            planet_radius = spec.planet.base_radius / math.cos(alpha)
            side = -1.0 if kind == "sun_planet" else 1.0
            a_port = central.port(central_radius * radial + self.centre, name=f"{central.name}.contact{n}")
            b_port = planet.port(centre + side * planet_radius * radial, name=f"planet{n}.{kind}_contact")
            base_a, base_b = (spec.sun if kind == "sun_planet" else spec.ring).base_radius, spec.planet.base_radius
            phase = 0.0
            pair = None
        else:
            pair = self.sun_pair if kind == "sun_planet" else self.ring_pair
            geometry = mesh_geometry(pair, psi, drive_side=self.drive_side, axial_position=self.mid_face)
            normal = geometry.normal
            contact = geometry.contact_point
            if isinstance(central, RingBase):
                a_port = self._ring_port(central, mesh_spec, psi, n)
            else:
                a_port = central.port(contact, name=f"{central.name}.contact{n}")
            b_port = planet.port(contact, name=f"planet{n}.{kind}_contact")
            base_a, base_b = geometry.central_base_radius, geometry.planet_base_radius
            phase = float((self.phases.sun if kind == "sun_planet" else self.phases.ring)[index]) if self.phases else 0.0
        equivalent_mass = None
        if mesh_spec.damping_ratio is not None:
            equivalent_mass = 1.0 / (base_a**2 / self._polar_inertia(central) + base_b**2 / planet.inertia[2])
        shape = None
        if mesh_spec.stiffness_model != "constant":
            shape = shape_for_pair(pair, mesh_spec.stiffness_model)
        tooth = next((e for e in spec.tooth_errors if e.mesh == kind and e.planet == n), None)
        amplitude = tooth.amplitude if tooth else mesh_spec.transmission_error
        mean = tooth.mean if tooth else mesh_spec.transmission_error_mean
        frequency, harmonics = self._time_base(mesh_spec)
        mesh = GearMesh(
            f"{kind}{n}", a_port, b_port, normal,
            stiffness=mesh_spec.stiffness, damping=mesh_spec.damping, damping_ratio=mesh_spec.damping_ratio,
            equivalent_mass=equivalent_mass, shape=shape, phase=phase, frequency=frequency, harmonics=harmonics,
            transmission_error_amplitude=amplitude, transmission_error_mean=mean,
            unilateral=mesh_spec.loss_of_contact, group=kind.replace("_", "-") + " meshes", source=self.source,
        )
        if self.speed is not None and (shape is not None or amplitude is not None):
            mesh.share(self.speed)
        self.error_parameters += [p.name for p in mesh.parameters if p.name.endswith((".te_amplitude", ".te_mean"))]
        return mesh

    def _time_base(self, mesh_spec: MeshSpec) -> tuple[ca.SX | None, MeshHarmonics | None]:
        """(f_m, None) for the exact stiffness wave, or (None, the shared harmonics) for its Fourier series."""
        if mesh_spec.fourier_harmonics == 0:
            return self.frequency, None
        return None, self.harmonics

    def _ring_port(self, ring: RingBase, mesh_spec: MeshSpec, psi: float, n: int):
        radius = self.ring_pair.operating_pitch_radius(self.spec.gears.ring)
        if mesh_spec.contact == "point" or ring.resolution == (0, 1):
            return ring.port(0.5 * ring.face_width(), psi, radius=radius, name=f"ring.contact{n}")
        helix = self.spec.gears.hand * self.spec.gears.ring.helix_angle
        return ring.site_port(ring.contact_line(psi, radius=radius, helix_angle=helix), name=f"ring.contact{n}")

    @staticmethod
    def _polar_inertia(member: Component) -> ca.SX | float:
        """J_zz of a rigid member, or of a ring component's annulus as a rigid body."""
        return member.inertia[2] if isinstance(member, RigidBody) else member.inertia()[2]

    # -- loads
    def _loads(self, stage: PlanetaryStage) -> None:
        spec = self.spec
        if spec.operating is None:
            return
        torque = Parameter("operating.carrier_torque", spec.operating.carrier_torque, "N*m",
                           "input torque on the carrier about +z", source=self.source)
        ratio = spec.gears.sun.teeth / (spec.gears.sun.teeth + spec.gears.ring.teeth)
        moment = ca.vertcat(0, 0, torque.symbol)
        drive = PortLoad("input_torque", stage.carrier.port(name="carrier.centre"), moment=moment, group="loads")
        drive.share(torque)
        if stage.shaft is not None:
            port = stage.shaft.node_port(stage.shaft.labelled_node("load"))
        else:
            port = stage.sun.port(name="sun.centre")
        load = PortLoad("output_torque", port, moment=-ratio * moment, group="loads")
        load.share(torque)
        self.system.add(drive, load)
