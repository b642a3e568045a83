"""The sun shaft as a typed, validated specification, and the shaft it builds.

:class:`ShaftSpec` holds what a ``[shaft]`` table holds (:mod:`components.shaft.config` documents the
format): its segments (:class:`SegmentSpec`, numbered from 1 like the nodes), the shear and mass rules,
the axis, the Rayleigh damping and the labelled nodes (``sun_node = 2`` in a configuration,
``node_labels={"sun": 2}`` in Python). Every field is checked on construction against the rules of
:data:`ShaftSpec.RULES` (:mod:`gearsym.spec`); :func:`build_shaft` makes the
:class:`~components.shaft.shaft.TimoshenkoShaft` of a spec and its material.
"""

from __future__ import annotations

import numpy as np

from components.material import MaterialSpec
from components.shaft.section import SHEAR_RULES
from components.shaft.shaft import ShaftMaterial, ShaftSegment, TimoshenkoShaft
from components.shaft.timoshenko import MASS_RULES
from gearsym.spec import REQUIRED, Flag, Integer, Labels, Number, Numbers, Spec, SubList, Text, specification

#: The configuration's name for a shaft rigid in shear (``shear_coefficient=None`` of the component).
RIGID_IN_SHEAR = "rigid"


@specification
class SegmentSpec(Spec):
    """A uniform stretch of shaft: length, outer and inner diameter [m], cut into ``elements`` equal elements."""

    length: float = REQUIRED
    outer_diameter: float = REQUIRED
    inner_diameter: float = REQUIRED
    elements: int = 1

    RULES = {
        "length": Number("m", positive=True),
        "outer_diameter": Number("m", positive=True),
        "inner_diameter": Number("m", nonnegative=True),
        "elements": Integer(minimum=1),
    }

    def validate(self) -> None:
        if self.inner_diameter >= self.outer_diameter:
            raise self.error("inner_diameter", f"must be < outer_diameter = {self.outer_diameter:g} m, "
                                               f"got {self.inner_diameter:g} m")


@specification
class ShaftSpec(Spec):
    """A Timoshenko shaft (:class:`~components.shaft.shaft.TimoshenkoShaft` documents each option).

    ``name``: the element's name (None: the last part of the spec's key); ``mass`` None: the component's
    default rule; ``stiffness_damping`` None: not given (a planetary stage then applies its structural β);
    ``node_labels``: label → node number (1 … elements + 1).
    """

    segments: tuple[SegmentSpec, ...] = ()
    name: str | None = None
    shear_coefficient: str = "hutchinson"
    rotary_inertia: bool = True
    mass: str | None = None
    z0: float = 0.0
    axis_position: tuple[float, float] = (0.0, 0.0)
    spin_speed: float | None = None
    mass_damping: float = 0.0
    stiffness_damping: float | None = None
    node_labels: tuple[tuple[str, int], ...] = ()

    RULES = {
        "segments": SubList(SegmentSpec),
        "name": Text(optional=True),
        "shear_coefficient": Text(choices=(*SHEAR_RULES, RIGID_IN_SHEAR)),
        "rotary_inertia": Flag(),
        "mass": Text(choices=MASS_RULES, optional=True),
        "z0": Number("m"),
        "axis_position": Numbers("m", length=2),
        "spin_speed": Number("rad/s", optional=True),
        "mass_damping": Number("1/s", nonnegative=True),
        "stiffness_damping": Number("s", nonnegative=True, optional=True),
        "node_labels": Labels(suffix="_node"),
    }
    DEFAULT_PATH = "shaft"

    def validate(self) -> None:
        if not self.segments:
            raise self.error("segments", f"needs at least one [[{self.path}.segments]] table "
                                         "(length, outer_diameter, inner_diameter)")
        for label, node in self.node_labels:
            if not 1 <= node <= self.node_count:
                raise self.error(f"{label}_node", f"must be a node number 1 … {self.node_count} (the shaft has "
                                                  f"{self.node_count - 1} elements), got {node}")

    @property
    def node_count(self) -> int:
        """Number of nodes: elements + 1."""
        return sum(s.elements for s in self.segments) + 1

    @property
    def stations(self) -> np.ndarray:
        """Axial position z of every node [m] (node 1 at z0)."""
        lengths = [s.length / s.elements for s in self.segments for _ in range(s.elements)]
        return self.z0 + np.concatenate([[0.0], np.cumsum(lengths)])

    def labelled_node(self, label: str) -> int | None:
        """The node labelled ``label``, or None."""
        return dict(self.node_labels).get(label)

    @property
    def element_name(self) -> str:
        """The shaft component's name: ``name``, or the last part of the spec's key."""
        return self.name or self.path.split(".")[-1]


def build_shaft(spec: ShaftSpec, material: MaterialSpec) -> TimoshenkoShaft:
    """The :class:`TimoshenkoShaft` of ``spec`` in ``material``."""
    options = {} if spec.mass is None else {"mass": spec.mass}
    return TimoshenkoShaft(
        spec.element_name,
        [ShaftSegment(s.length, s.outer_diameter, s.inner_diameter, s.elements) for s in spec.segments],
        ShaftMaterial(material.youngs_modulus, material.poisson_ratio, material.density,
                      source=f"configuration [{material.path}]"),
        shear_coefficient=None if spec.shear_coefficient == RIGID_IN_SHEAR else spec.shear_coefficient,
        rotary_inertia=spec.rotary_inertia,
        z0=spec.z0,
        axis_position=spec.axis_position,
        spin_speed=spec.spin_speed,
        mass_damping=spec.mass_damping,
        stiffness_damping=spec.stiffness_damping or 0.0,
        node_labels=dict(spec.node_labels),
        source=f"configuration [{spec.path}]",
        **options,
    )
