"""The ring gear as a typed, validated specification, and the ring it builds.

:class:`RingSpec` holds what a ``[ring]`` table holds (:mod:`components.ring.config` documents the format):
the model ("flexible" or "rigid"), the annulus (R0, B, γ), the support stiffnesses and the reading of the end
springs' measure that gives them their meaning (``support_measure``, :mod:`components.ring.end_springs`), the
Ritz orders, circumferential waves and families and the quadrature of the flexible ring, its Rayleigh damping
and, with a ``cutoff``, the reduction to the modes below it plus the static corrections of the mesh loads along
the contact lines or at their midpoints (:class:`MeshLines`) and at further parameter points (``samples``) — over
a design box (``design``, :class:`RingDesignSpec`, compressed to ``basis_tolerance``), or at the nominal point
without one. The flexible-only fields are ignored by the rigid ring, so that one table serves both models. Every
field is checked on construction (:data:`RingSpec.RULES`,
:mod:`gearsym.spec`); :func:`build_ring` makes the ring component: a
:class:`~components.ring.flexible.FlexibleRing`, a :class:`~components.ring.reduction.ReducedRing` or a
:class:`~components.ring.rigid.RigidRing`.

A planetary stage computes the contact lines from its gear geometry and its ring–planet contact and passes them
to :func:`build_ring` as :class:`MeshLines`; a ring on its own takes them from ``mesh_radius``, ``mesh_angles``,
``helix_angle`` and ``mesh_contact``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from components.material import MaterialSpec
from components.ring.base import BOUNDS_TOLERANCE, RingBase
from components.ring.end_springs import DEFAULT_MEASURE, MEASURES
from components.ring.flexible import DEFAULT_AXIAL_ORDER, DEFAULT_MAX_WAVE, DEFAULT_RADIAL_ORDER, FlexibleRing
from components.ring.layout import FAMILIES
from components.ring.reduction import DEFAULT_BOX_TOLERANCE, ReducedRing
from components.ring.rigid import RigidRing
from components.ring.sites import RingSite
from gearsym import ConfigError, ModelError
from gearsym.spec import (REQUIRED, Angle, Angles, Choices, Integer, Integers, Number, Range, Spec, Sub, SubList, Text,
                          specification)

MODELS = ("flexible", "rigid")
#: Where the mesh loads act on the ring: averaged along each contact line, or at its midpoint x = B/2 (seed eq. 9).
MESH_CONTACTS = ("line", "point")


@dataclass(frozen=True)
class MeshLines:
    """The mesh contact lines on the ring: their radius [m], their angles θ [rad] and helix angle β [rad], and where
    the mesh acts on each (``contact``: "line", averaged along it, or "point", at its midpoint x = B/2)."""

    radius: float
    angles: tuple[float, ...]
    helix_angle: float = 0.0
    contact: str = "line"
    #: Per line, the unit direction (x, y, z) of the mesh force through it (a mesh's contact normal), or None:
    #: the static corrections of a ring reduced over a design box then follow that direction only.
    normals: tuple[tuple[float, float, float], ...] | None = None

    def sites(self, ring: RingBase) -> list[RingSite]:
        """The places of the mesh loads on ``ring``: the contact lines, or their midpoints at x = B/2."""
        if self.contact == "point":
            return [ring.point(0.5 * ring.face_width(), theta, radius=self.radius) for theta in self.angles]
        return [ring.contact_line(theta, radius=self.radius, helix_angle=self.helix_angle) for theta in self.angles]

    def outside(self, inner_radius: float, gamma: float) -> bool:
        """True if the lines leave the annulus R0 ≤ r ≤ γR0 (to the tolerance of :meth:`RingBase.check_site`)."""
        h = inner_radius * (gamma - 1.0)
        rbar = self.radius - inner_radius
        return not -BOUNDS_TOLERANCE * h <= rbar <= h * (1 + BOUNDS_TOLERANCE)


@specification
class RingSampleSpec(Spec):
    """A further parameter point of the reduced ring's basis: any of the ring's parameters (SI)."""

    gamma: float | None = None
    face_width: float | None = None
    youngs_modulus: float | None = None
    poisson_ratio: float | None = None
    density: float | None = None
    support_transverse: float | None = None
    support_axial: float | None = None

    RULES = {
        "gamma": Number("1", optional=True),
        "face_width": Number("m", optional=True),
        "youngs_modulus": Number("Pa", optional=True),
        "poisson_ratio": Number("1", optional=True),
        "density": Number("kg/m^3", optional=True),
        "support_transverse": Number("N/m", optional=True),
        "support_axial": Number("N/m", optional=True),
    }

    def values(self, ring: str) -> dict[str, float]:
        """{``<ring>.<parameter>``: value} of the parameters given."""
        return {f"{ring}.{name}": getattr(self, name) for name in self.RULES if getattr(self, name) is not None}


@specification
class RingDesignSpec(Spec):
    """The design box of the reduced ring: role name → [lower, upper] (SI) of the parameters it must be valid over.

    Each bound obeys the parameter's physical rule (γ > 1, B, E, ρ > 0, −1 < ν ≤ 0.499, K_t, K_a ≥ 0); the
    nominal value must lie inside the range (checked by :class:`RingSpec` and, for the material, by
    :func:`build_ring`). Parameters not given stay pinned to their nominal value.
    """

    gamma: tuple[float, float] | None = None
    face_width: tuple[float, float] | None = None
    youngs_modulus: tuple[float, float] | None = None
    poisson_ratio: tuple[float, float] | None = None
    density: tuple[float, float] | None = None
    support_transverse: tuple[float, float] | None = None
    support_axial: tuple[float, float] | None = None

    RULES = {
        "gamma": Range("1", greater=1.0, reason="the outer radius R1 = γR0 exceeds the bore R0", optional=True),
        "face_width": Range("m", positive=True, optional=True),
        "youngs_modulus": Range("Pa", positive=True, optional=True),
        "poisson_ratio": Range("1", greater=-1.0, maximum=0.499, optional=True),
        "density": Range("kg/m^3", positive=True, optional=True),
        "support_transverse": Range("N/m", nonnegative=True, optional=True),
        "support_axial": Range("N/m", nonnegative=True, optional=True),
    }
    DEFAULT_PATH = "ring.design"

    @property
    def ranges(self) -> dict[str, tuple[float, float]]:
        """{role: (lower, upper)} of the ranges declared."""
        return {name: getattr(self, name) for name in self.RULES if getattr(self, name) is not None}

    def check_nominal(self, role: str, value: float) -> None:
        """Raise naming ``design.<role>`` if the nominal ``value`` lies outside its declared range."""
        lower, upper = getattr(self, role)
        if not lower <= value <= upper:
            raise self.error(role, f"the nominal value {value:g} must lie inside the range, the rule is "
                                   f"lower ≤ nominal ≤ upper, got [{lower:g}, {upper:g}]")


@specification
class RingSpec(Spec):
    """The ring gear (module docstring); lengths [m], stiffnesses [N/m], angles [rad], cutoff [Hz]."""

    inner_radius: float = REQUIRED
    face_width: float = REQUIRED
    gamma: float = REQUIRED
    support_transverse: float = REQUIRED
    support_axial: float = REQUIRED
    model: str = "flexible"
    name: str = "ring"
    front_face: float = 0.0
    support_measure: str = DEFAULT_MEASURE
    axial_order: int = DEFAULT_AXIAL_ORDER
    radial_order: int = DEFAULT_RADIAL_ORDER
    max_wave: int | None = None
    waves: tuple[int, ...] | None = None
    families: tuple[str, ...] = FAMILIES
    axial_points: int | None = None
    radial_points: int | None = None
    mass_damping: float | None = None
    stiffness_damping: float | None = None
    cutoff: float | None = None
    mesh_radius: float | None = None
    mesh_angles: tuple[float, ...] = ()
    helix_angle: float = 0.0
    mesh_contact: str | None = None
    samples: tuple[RingSampleSpec, ...] = ()
    design: RingDesignSpec | None = None
    basis_tolerance: float | None = None

    RULES = {
        "inner_radius": Number("m", positive=True),
        "face_width": Number("m", positive=True),
        "gamma": Number("1", greater=1.0, reason="the outer radius R1 = γR0 exceeds the bore R0"),
        "support_transverse": Number("N/m", nonnegative=True),
        "support_axial": Number("N/m", nonnegative=True),
        "model": Text(choices=MODELS),
        "name": Text(),
        "front_face": Number("m"),
        "support_measure": Text(choices=MEASURES),
        "axial_order": Integer(minimum=0),
        "radial_order": Integer(minimum=0),
        "max_wave": Integer(minimum=0, optional=True),
        "waves": Integers(minimum=0, ascending=True, optional=True),
        "families": Choices(FAMILIES),
        "axial_points": Integer(optional=True),
        "radial_points": Integer(optional=True),
        "mass_damping": Number("1/s", nonnegative=True, optional=True),
        "stiffness_damping": Number("s", nonnegative=True, optional=True),
        "cutoff": Number("Hz", positive=True, optional=True),
        "mesh_radius": Number("m", positive=True, optional=True),
        "mesh_angles": Angles(),
        "helix_angle": Angle(minimum=-45.0, maximum=45.0),
        "mesh_contact": Text(choices=MESH_CONTACTS, optional=True),
        "samples": SubList(RingSampleSpec),
        "design": Sub((RingDesignSpec,), optional=True),
        "basis_tolerance": Number("1", positive=True, maximum=0.5, optional=True),
    }
    DEFAULT_PATH = "ring"

    def validate(self) -> None:
        for points, order in (("axial_points", "axial_order"), ("radial_points", "radial_order")):
            value, minimum = getattr(self, points), getattr(self, order) + 4
            if value is not None and value < minimum:
                raise self.error(points, f"must be ≥ {minimum}, got {value}")
        if self.waves is not None and self.max_wave is not None:
            raise self.error("waves", "give max_wave (the waves 0 … n_max) or waves (the list), not both")
        if self.cutoff is None:
            for name in ("mesh_radius", "mesh_angles", "helix_angle", "mesh_contact", "samples", "design",
                         "basis_tolerance"):
                if getattr(self, name):
                    raise self.error(name, "only with a cutoff: the reduced ring's static corrections, basis points, "
                                           "design box and basis tolerance")
        if self.design is not None:
            for role in set(self.design.ranges) & {"gamma", "face_width", "support_transverse", "support_axial"}:
                self.design.check_nominal(role, getattr(self, role))
        if self.mesh_angles and self.mesh_radius is None:
            raise self.error("mesh_radius", "required key is missing (the mesh angles need the contact-line radius)")
        lines = self.mesh_lines
        if lines is not None and lines.outside(self.inner_radius, self.gamma):
            raise self.error("mesh_radius", f"the contact lines would lie outside the ring: the rule is R0 = "
                                            f"{self.inner_radius:g} m ≤ mesh_radius ≤ R1 = γR0 = "
                                            f"{self.gamma * self.inner_radius:g} m, got {self.mesh_radius:g} m")

    @property
    def flexible(self) -> bool:
        """True for the elastic (full or reduced) ring."""
        return self.model == "flexible"

    @property
    def mesh_lines(self) -> MeshLines | None:
        """The contact lines of ``mesh_radius``/``mesh_angles``/``helix_angle``/``mesh_contact`` (None without them)."""
        if not self.mesh_angles:
            return None
        return MeshLines(self.mesh_radius, self.mesh_angles, self.helix_angle, self.mesh_contact or "line")

    @property
    def wave_options(self) -> dict[str, object]:
        """The flexible ring's circumferential waves: ``max_wave`` (default 40) or ``waves``, and ``families``."""
        if self.waves is not None:
            return {"waves": self.waves, "families": self.families}
        return {"max_wave": DEFAULT_MAX_WAVE if self.max_wave is None else self.max_wave, "families": self.families}


def build_ring(spec: RingSpec, material: MaterialSpec | None = None, mesh_lines: MeshLines | None = None) -> RingBase:
    """The ring of ``spec`` in ``material`` (None: steel): rigid, flexible, or reduced (with a cutoff).

    ``mesh_lines``: the contact lines of the mesh loads (a stage's, from its geometry and its ring–planet contact);
    default the spec's own. The reduced ring's static corrections are the responses to unit loads there.
    A cutoff below the first mode, or a basis point whose values break a parameter's rule, raises
    :class:`gearsym.ConfigError` naming ``cutoff`` or ``samples[i]``.
    """
    common = {
        "inner_radius": spec.inner_radius, "face_width": spec.face_width, "gamma": spec.gamma,
        "support_transverse": spec.support_transverse, "support_axial": spec.support_axial,
        "front_face": spec.front_face, "material": None if material is None else material.as_dict(),
        "support_measure": spec.support_measure,
    }
    if not spec.flexible:
        return RigidRing(spec.name, **common)
    flexible = FlexibleRing(
        spec.name, **common, axial_order=spec.axial_order, radial_order=spec.radial_order, **spec.wave_options,
        axial_points=spec.axial_points, radial_points=spec.radial_points, mass_damping=spec.mass_damping,
        stiffness_damping=spec.stiffness_damping,
    )
    if spec.cutoff is None:
        return flexible
    lines = mesh_lines if mesh_lines is not None else spec.mesh_lines
    loads = [] if lines is None else lines.sites(flexible)
    samples = _checked_samples(spec, flexible)
    box = _checked_box(spec, flexible)
    options = {} if box is None else {
        "box": box, "tolerance": spec.basis_tolerance if spec.basis_tolerance is not None else DEFAULT_BOX_TOLERANCE,
        "load_directions": None if lines is None else lines.normals}
    try:
        return ReducedRing(flexible, cutoff=spec.cutoff, loads=loads, samples=samples, **options)
    except ModelError as error:
        raise ConfigError(f"{spec.key('cutoff')}: {error}") from None


def _checked_box(spec: RingSpec, ring: FlexibleRing) -> dict[str, tuple[float, float]] | None:
    """The design box as {full parameter name: (lower, upper)}, the nominal material values checked inside it."""
    if spec.design is None or not spec.design.ranges:
        return None
    values = ring.values()
    box = {}
    for role, bounds in spec.design.ranges.items():
        parameter = ring.ring_parameters[role]
        spec.design.check_nominal(role, values[role])
        box[parameter.name] = bounds
    return box


def _checked_samples(spec: RingSpec, ring: FlexibleRing) -> Sequence[dict[str, float]]:
    """The basis points as parameter values, each checked against the ring's parameter rules."""
    samples = [sample.values(ring.name) for sample in spec.samples]
    for sample, values in zip(spec.samples, samples):
        try:
            ring.values(values)
        except ModelError as error:
            raise ConfigError(f"{sample.path}: {error}") from None
    return samples
