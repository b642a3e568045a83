"""The Timoshenko shaft component: segments of hollow circular section, two-node elements, node ports.

The shaft axis is the global z axis shifted to (x, y) = ``axis_position``; it starts at z = ``z0``.
Segments follow each other along +z; each is cut into ``elements`` equal two-node elements.
Nodes are numbered from 1 (node 1 at z0), like the seed paper's Ss1 … Ss6 (seed §3.2, Fig. 4a).

Coordinates (per node i, names ``<shaft>.node<i>.<c>``), in the order and meaning of
:class:`components.rigid_body.RigidBody`: x, y, z [m], theta_x, theta_y, theta_z [rad]; z axial,
theta_z torsion, theta_x/theta_y bending rotations with dx/dz = θy and dy/dz = −θx in the
Euler–Bernoulli limit (a rigid rotation θ moves a point at axial offset s by θ × s e_z). A rigid gear
centred on node i is attached by ``System.join(gear.coordinates, shaft.node_coordinates(i))``.

Energies: per element, those of :mod:`components.shaft.timoshenko` (strain, kinetic with rotary
inertia, optional gyroscopic term; the kinetic terms integrated by the ``mass`` rule, "consistent" by
default — upper bounds that converge at any end condition — or "blended"), plus Rayleigh dissipation

    D = α T(q̇) + β V(q → q̇)      ⇒   C = α M + β K

(mass- and stiffness-proportional damping; T without its gyroscopic part).

Ports: :meth:`TimoshenkoShaft.node_port` — u = (x, y, z)_i + θ_i × (P − node_i), θ = θ_i.

Parameters (SI): ``<shaft>.youngs_modulus`` [Pa], ``.poisson_ratio`` [1], ``.density`` [kg/m^3]
(or shared Parameters given in the material); per segment k ``<shaft>.segment_<k>.length``,
``.outer_diameter``, ``.inner_diameter`` [m]; ``.mass_damping`` α [1/s], ``.stiffness_damping`` β [s];
``.spin_speed`` Ω [rad/s] when the gyroscopic term is requested.
Source: Friedman & Kosmatka (1993); shear coefficients Cowper (1966), Hutchinson (2001); blended mass
Marfurt (1984), Ainsworth & Wajid (2010), with the beam's weights derived in
:mod:`components.shaft.timoshenko`.

Use in a system (a sun gear on node 2, the load torque at node 5, torsion held at node 6)::

    shaft = shaft_from_config(document)            # or TimoshenkoShaft(name, segments, material)
    sun = RigidBody("sun", mass, inertia, position=shaft.node_position(2))
    system.add(shaft, sun, PortLoad("load", shaft.node_port(5), moment=(0.0, 0.0, -torque)))
    system.join(sun.coordinates, shaft.node_coordinates(2))
    system.ground(shaft.node_coordinate(6, "theta_z"))
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from components.shaft import section as sections
from components.shaft.timoshenko import (
    DEFAULT_MASS_RULE,
    MASS_RULES,
    ElementSection,
    gyroscopic_energy,
    kinetic_energy,
    strain_energy,
)
from gearsym import Component, Coordinate, Energy, ModelError, Parameter, Port, ca

#: Node coordinates, in RigidBody order: (local name, unit, kind, axis).
NODE_COORDINATES = (
    ("x", "m", "translation", "x"),
    ("y", "m", "translation", "y"),
    ("z", "m", "translation", "z"),
    ("theta_x", "rad", "rotation", "x"),
    ("theta_y", "rad", "rotation", "y"),
    ("theta_z", "rad", "rotation", "z"),
)


@dataclass(frozen=True)
class ShaftSegment:
    """A uniform stretch of shaft: length, outer and inner diameter [m], cut into ``elements`` elements."""

    length: float
    outer_diameter: float
    inner_diameter: float = 0.0
    elements: int = 1


@dataclass(frozen=True)
class ShaftMaterial:
    """Isotropic elastic material: numbers (declared as the shaft's parameters) or shared Parameters."""

    youngs_modulus: float | Parameter
    poisson_ratio: float | Parameter
    density: float | Parameter
    source: str = ""


def _check_segment(shaft: str, index: int, segment: ShaftSegment) -> None:
    """Raise ModelError naming ``segments[index].<field>`` and the rule it breaks."""
    label = f"TimoshenkoShaft {shaft}: segments[{index}]"
    for field in ("length", "outer_diameter", "inner_diameter"):
        value = getattr(segment, field)
        if not isinstance(value, numbers.Real) or isinstance(value, bool) or not math.isfinite(value):
            raise ModelError(f"{label}.{field} = {value!r} must be a finite number in m")
    if segment.length <= 0:
        raise ModelError(f"{label}.length = {segment.length:g} m must be > 0 m")
    if segment.outer_diameter <= 0:
        raise ModelError(f"{label}.outer_diameter = {segment.outer_diameter:g} m must be > 0 m")
    if segment.inner_diameter < 0:
        raise ModelError(f"{label}.inner_diameter = {segment.inner_diameter:g} m must be ≥ 0 m")
    if segment.inner_diameter >= segment.outer_diameter:
        raise ModelError(
            f"{label}.inner_diameter = {segment.inner_diameter:g} m must be below "
            f"segments[{index}].outer_diameter = {segment.outer_diameter:g} m"
        )
    if not isinstance(segment.elements, numbers.Integral) or isinstance(segment.elements, bool) or segment.elements < 1:
        raise ModelError(f"{label}.elements = {segment.elements!r} must be an integer ≥ 1")


class TimoshenkoShaft(Component):
    """A shaft of two-node Timoshenko elements (Friedman–Kosmatka), six coordinates per node.

    Arguments: ``segments`` (≥ 1, numbered from 1 in messages and parameter names), ``material``;
    ``shear_coefficient`` "cowper" | "hutchinson" (:data:`components.shaft.section.SHEAR_RULES`) or
    None for a shaft rigid in shear (Euler–Bernoulli); ``rotary_inertia`` (ρI terms, default on);
    ``mass`` "consistent" (default: the exact kinetic energy of the element's fields — frequencies bounded
    from above and converging at any end condition and on any mesh, fourth order rigid in shear, second
    where shear dominates; exact rigid-body inertia) or "blended" (consistent and nodal mass blended with
    weights derived from the dispersion relation: fourth order on uniform meshes whose ends do not
    translate, e.g. simply supported from 4 elements, but second order and less accurate than the
    consistent mass at a free or spring-supported end, at every element count on a cantilever; a rigid
    tilt's inertia comes out ρA Σ h³/12 too large). Neither rule is the more accurate at every element
    count on free–free, cantilever and simply supported shafts, so the default is the one whose error is
    bounded (:data:`components.shaft.timoshenko.MASS_RULES`; derivation and measurements in that module);
    ``z0`` and ``axis_position`` place the axis; ``spin_speed`` Ω [rad/s] adds the gyroscopic term
    (None: off); ``mass_damping`` α [1/s], ``stiffness_damping`` β [s]; ``node_labels`` names nodes
    (e.g. {"sun": 2, "load": 5}) for :meth:`labelled_node`.
    """

    def __init__(
        self,
        name: str,
        segments: Sequence[ShaftSegment],
        material: ShaftMaterial,
        *,
        shear_coefficient: str | None = "hutchinson",
        rotary_inertia: bool = True,
        mass: str = DEFAULT_MASS_RULE,
        z0: float = 0.0,
        axis_position: Sequence[float] = (0.0, 0.0),
        spin_speed: float | None = None,
        mass_damping: float = 0.0,
        stiffness_damping: float = 0.0,
        node_labels: Mapping[str, int] | None = None,
        group: str | None = None,
        source: str = "",
    ) -> None:
        super().__init__(name, group)
        segments = list(segments)
        if not segments:
            raise ModelError(f"TimoshenkoShaft {name}: segments is empty; a shaft needs at least one element")
        for index, segment in enumerate(segments, start=1):
            _check_segment(name, index, segment)
        if shear_coefficient is not None and shear_coefficient not in sections.SHEAR_RULES:
            raise ModelError(
                f"TimoshenkoShaft {name}: shear_coefficient {shear_coefficient!r} is unknown; the allowed rules are "
                f"{list(sections.SHEAR_RULES)} (or None: rigid in shear)"
            )
        if mass not in MASS_RULES:
            raise ModelError(
                f"TimoshenkoShaft {name}: mass {mass!r} is unknown; the allowed rules are {list(MASS_RULES)}"
            )
        self.shear_rule = shear_coefficient
        self.rotary_inertia = bool(rotary_inertia)
        self.mass = mass
        self.segments = tuple(segments)
        self.axis_position = np.asarray(axis_position, dtype=float).reshape(2)

        E, nu, rho = self._declare_material(material)
        self.mass_damping = self.parameter(
            "mass_damping", mass_damping, "1/s", f"mass-proportional (Rayleigh) damping α of {name}: C = αM + βK",
            lower=0.0, source=source,
        )
        self.stiffness_damping = self.parameter(
            "stiffness_damping", stiffness_damping, "s",
            f"stiffness-proportional (Rayleigh) damping β of {name}: C = αM + βK", lower=0.0, source=source,
        )
        self.spin_speed = (
            None
            if spin_speed is None
            else self.parameter("spin_speed", spin_speed, "rad/s", f"spin speed of {name} about +z (gyroscopic term)")
        )
        self.sections: list[ElementSection] = []
        stations = [float(z0)]
        for index, segment in enumerate(segments, start=1):
            element = self._declare_segment(index, segment, E, nu, rho, source)
            for _ in range(segment.elements):
                self.sections.append(element)
                stations.append(stations[-1] + segment.length / segment.elements)
        self.stations = np.array(stations)
        self._nodes = [self._declare_node(node) for node in range(1, len(stations) + 1)]
        self.node_labels = {label: self._check_node(node) for label, node in dict(node_labels or {}).items()}

    def _declare_material(self, material: ShaftMaterial) -> tuple[ca.SX, ca.SX, ca.SX]:
        """E [Pa], ν [1], ρ [kg/m^3]: the material's shared Parameters, or parameters of this shaft."""
        declared = []
        for value, local, unit, what, bounds in (
            (material.youngs_modulus, "youngs_modulus", "Pa", "Young's modulus", {"lower": 0.0, "lower_inclusive": False}),
            (material.poisson_ratio, "poisson_ratio", "1", "Poisson's ratio",
             {"lower": -1.0, "lower_inclusive": False, "upper": 0.5}),
            (material.density, "density", "kg/m^3", "density", {"lower": 0.0, "lower_inclusive": False}),
        ):
            if isinstance(value, Parameter):
                declared.append(self.share(value))
            else:
                declared.append(self.parameter(local, value, unit, f"{what} of {self.name}", source=material.source,
                                               **bounds))
        return declared[0], declared[1], declared[2]

    def _declare_segment(self, index: int, segment: ShaftSegment, E: ca.SX, nu: ca.SX, rho: ca.SX,
                         source: str) -> ElementSection:
        """Declare segment ``index``'s geometry parameters; return the section of each of its elements."""
        prefix, where = f"segment_{index}", f"segment {index} of {self.name}"
        positive = {"lower": 0.0, "lower_inclusive": False, "source": source}
        length = self.parameter(f"{prefix}.length", segment.length, "m", f"length of {where}", **positive)
        outer = self.parameter(f"{prefix}.outer_diameter", segment.outer_diameter, "m", f"outer diameter of {where}",
                               **positive)
        inner = self.parameter(f"{prefix}.inner_diameter", segment.inner_diameter, "m",
                               f"inner (bore) diameter of {where}; must stay below the outer diameter",
                               lower=0.0, source=source)
        rule = self.shear_rule
        return ElementSection(
            length=length / segment.elements,
            youngs_modulus=E,
            shear_modulus=E / (2 * (1 + nu)),
            density=rho,
            area=sections.area(outer, inner),
            second_moment=sections.second_moment_of_area(outer, inner),
            polar_moment=sections.polar_moment_of_area(outer, inner),
            shear_coefficient=None if rule is None else sections.shear_coefficient(rule, nu, outer, inner),
        )

    def _declare_node(self, node: int) -> tuple[Coordinate, ...]:
        """The six coordinates of ``node``, in RigidBody order."""
        return tuple(
            self.coordinate(
                f"node{node}.{local}", unit,
                f"{kind} of {self.name} node {node} {'along' if kind == 'translation' else 'about'} {axis}",
                kind=kind, axis=axis, tags={"node": node},
            )
            for local, unit, kind, axis in NODE_COORDINATES
        )

    # ------------------------------------------------------------------ nodes
    @property
    def node_count(self) -> int:
        """Number of nodes (elements + 1)."""
        return len(self._nodes)

    @property
    def element_count(self) -> int:
        """Number of two-node elements."""
        return len(self.sections)

    def _check_node(self, node: int) -> int:
        if not isinstance(node, (int, np.integer)) or isinstance(node, bool) or not 1 <= node <= self.node_count:
            raise ModelError(f"shaft {self.name}: node {node!r} does not exist; nodes are numbered 1 … {self.node_count}")
        return int(node)

    def labelled_node(self, label: str) -> int:
        """The node number named ``label`` in ``node_labels``."""
        if label not in self.node_labels:
            raise ModelError(f"shaft {self.name}: no node labelled {label!r}; labels are {sorted(self.node_labels)}")
        return self.node_labels[label]

    def node_coordinates(self, node: int) -> tuple[Coordinate, ...]:
        """The six coordinates of ``node`` (1-based): x, y, z, theta_x, theta_y, theta_z (RigidBody order)."""
        return self._nodes[self._check_node(node) - 1]

    def node_coordinate(self, node: int, local: str) -> Coordinate:
        """One coordinate of ``node``: ``local`` is one of x, y, z, theta_x, theta_y, theta_z."""
        names = [c[0] for c in NODE_COORDINATES]
        if local not in names:
            raise ModelError(f"shaft {self.name}: unknown node coordinate {local!r}; use one of {names}")
        return self.node_coordinates(node)[names.index(local)]

    def node_position(self, node: int) -> np.ndarray:
        """Reference position of ``node`` in the global frame [m] (at the segments' default lengths)."""
        node = self._check_node(node)
        return np.array([*self.axis_position, self.stations[node - 1]])

    def node_port(self, node: int, point: Sequence[float] | None = None, name: str = "") -> Port:
        """The port of ``node`` (or of a point rigidly attached to its cross-section)."""
        centre = self.node_position(node)
        point = centre if point is None else np.asarray(point, dtype=float).reshape(3)
        q = [c.q for c in self.node_coordinates(node)]
        u, theta = ca.vertcat(*q[:3]), ca.vertcat(*q[3:])
        u = u + ca.cross(theta, ca.DM(point - centre))
        return Port(name or f"{self.name}.node{node}", self.name, u, theta, point, self.node_coordinates(node))

    # ------------------------------------------------------------------ energies
    def _element_vectors(self, which: str) -> list[tuple[ElementSection, ca.SX, ca.SX]]:
        vectors = [ca.vertcat(*[getattr(c, which) for c in node]) for node in self._nodes]
        return [(s, vectors[e], vectors[e + 1]) for e, s in enumerate(self.sections)]

    @cached_property
    def _energies(self) -> dict[str, list[ca.SX]]:
        """Per-element strain, kinetic (without gyroscopic), gyroscopic and damping terms, built once."""
        q, v = self._element_vectors("q"), self._element_vectors("v")
        strain = [strain_energy(s, a, b) for s, a, b in q]
        kinetic = [kinetic_energy(s, a, b, rotary_inertia=self.rotary_inertia, mass=self.mass) for s, a, b in v]
        gyroscopic = (
            []
            if self.spin_speed is None
            else [gyroscopic_energy(s, qa, qb, va, vb, self.spin_speed, mass=self.mass)
                  for (s, qa, qb), (_, va, vb) in zip(q, v)]
        )
        damping = [self.mass_damping * t for t in kinetic] + [
            self.stiffness_damping * strain_energy(s, a, b) for s, a, b in v
        ]
        return {"strain": strain, "kinetic": kinetic + gyroscopic, "damping": damping}

    def potential_energy(self) -> Energy:
        return self._energies["strain"]

    def kinetic_energy(self) -> Energy:
        return self._energies["kinetic"]

    def dissipation(self) -> Energy:
        return self._energies["damping"]
