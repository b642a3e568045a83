"""Timoshenko sun shaft: hollow circular sections, two-node Friedman–Kosmatka elements, specification.

Modules: :mod:`~components.shaft.section` (A, I, J, shear coefficients), :mod:`~components.shaft.timoshenko`
(element interpolation and energies), :mod:`~components.shaft.shaft` (the component),
:mod:`~components.shaft.spec` (the typed, validated specification and the shaft it builds),
:mod:`~components.shaft.config` (the TOML reader).
"""

from components.shaft.config import shaft_from_config
from components.shaft.section import SHEAR_RULES
from components.shaft.shaft import ShaftMaterial, ShaftSegment, TimoshenkoShaft
from components.shaft.spec import SegmentSpec, ShaftSpec, build_shaft

__all__ = ["SHEAR_RULES", "SegmentSpec", "ShaftMaterial", "ShaftSegment", "ShaftSpec", "TimoshenkoShaft",
           "build_shaft", "shaft_from_config"]
