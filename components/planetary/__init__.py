"""Planetary stage: the API (load a stage, its modes, steady state and sweeps), typed specifications, the
configuration reader, the stage builder, mode classification, gear metrics and results.

    import components.planetary as planetary
    model = planetary.load("five_mw")       # or a TOML path, or a StageSpec written in Python
    print(model.modes().table()[:10])
"""

from components.planetary.api import (
    DEFAULT_CONFIGURATION,
    DEFAULT_RING_CUTOFF,
    DEFAULT_STEPS_PER_PERIOD,
    STEADY_STATE_METHODS,
    ParameterInfo,
    PlanetaryModel,
    build,
    builtin_configurations,
    configuration_path,
    load,
)
from components.planetary.results import ModesResult, SteadyState
from components.planetary.spec import (
    CarrierSpec,
    DampingSpec,
    ErrorsSpec,
    GearsSpec,
    LumpedRingSpec,
    MeshSpec,
    OperatingSpec,
    PinErrorSpec,
    PlanetBearingSpec,
    PlanetSpec,
    ShaftSupportSpec,
    StageInfo,
    StageSpec,
    SunSpec,
    SupportSpec,
    ToothErrorSpec,
)
from components.material import MaterialSpec
from components.ring.spec import RingSampleSpec, RingSpec
from components.shaft.spec import SegmentSpec, ShaftSpec

__all__ = [
    "DEFAULT_CONFIGURATION",
    "DEFAULT_RING_CUTOFF",
    "DEFAULT_STEPS_PER_PERIOD",
    "STEADY_STATE_METHODS",
    "CarrierSpec",
    "DampingSpec",
    "ErrorsSpec",
    "GearsSpec",
    "LumpedRingSpec",
    "MaterialSpec",
    "MeshSpec",
    "ModesResult",
    "OperatingSpec",
    "ParameterInfo",
    "PinErrorSpec",
    "PlanetBearingSpec",
    "PlanetSpec",
    "PlanetaryModel",
    "RingSampleSpec",
    "RingSpec",
    "SegmentSpec",
    "ShaftSpec",
    "ShaftSupportSpec",
    "StageInfo",
    "StageSpec",
    "SteadyState",
    "SunSpec",
    "SupportSpec",
    "ToothErrorSpec",
    "build",
    "builtin_configurations",
    "configuration_path",
    "load",
]
