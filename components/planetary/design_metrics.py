"""Design metrics of a planetary stage that need no steady state, by name, for optimisation.

Registered in :data:`DESIGN_METRICS` (a :class:`gearsym.metric_registry.MetricRegistry`; the generic
``parameter.<name>`` and the steady-state metrics of :mod:`components.planetary.steady_design_metrics` — dynamic
factor, load sharing, ring stress and deformation — are joined to it). Each is a CasADi Function of the design variables with exact derivatives:

    ring_mass                         m = ρπR0²(γ² − 1)B [kg], the annulus of the ring component
                                      (:meth:`components.ring.base.RingBase.mass`, symbolic in γ, B, ρ)
    support_stiffness_cost            ½(K_t/K_t⁰ + K_a/K_a⁰) [1]: the ring's total transverse and axial support
                                      stiffness relative to the values of the model as built (the configuration's):
                                      a stiffer housing and support costs material and money, in proportion
    mesh_frequency                    f_m = Z_r |Ω_c| / 2π [Hz] (ring fixed), in the carrier-speed parameter
    natural_frequency.<order>         the order-th lowest distinct elastic natural frequency [Hz] (a repeated
                                      frequency counts once)
    natural_frequency.<type>.<order>  the order-th frequency of a mode type (rotational, translational, planet;
                                      rotational-axial, translational-tilting in the spatial model: Lin & Parker,
                                      J. Vib. Acoust. 121:316–321, 1999; Eritenel & Parker, J. Sound Vib. 325:397–420,
                                      2009), tracked by type through crossings with modes of other types
    frequency_separation              ((f_j/(k f_m) − 1)/x)² − 1 ≥ 0 for the lowest distinct frequencies f_j and
                                      the mesh harmonics k = 1…K (:func:`gearsym.frequency_metrics.frequency_separation_function`):
                                      options ``separation`` x (fraction, e.g. 0.05 for 5 %), ``harmonics`` K,
                                      ``modes`` (how many frequencies; default: every one below 2K f_m at the start
                                      and the next), its bounds implied

Natural frequencies are Callbacks with the exact Jacobian of a repeated eigenvalue's mean (Fox & Kapoor; see
:mod:`gearsym.frequency_metrics`) and no second derivatives. A metric that does not apply to the stage (a ring
mass without a ring component, a mesh frequency without gears and an operating speed) is refused by name.

The context a metric is built on is anything with the built ``stage`` (:class:`components.planetary.stage.PlanetaryStage`)
and its assembled ``model`` (:class:`DesignContext`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

from components.planetary.mode_types import PLANET, ROTATIONAL, SPATIAL_NAMES, TRANSLATIONAL, classify_stage_modes
from components.planetary.stage import PlanetaryStage
from components.planetary.steady_design_metrics import STEADY_DESIGN_METRICS
from components.ring.base import RingBase
from gearsym import AnalysisError, ModalResult, Model, ModelError, ca
from gearsym.frequency_metrics import (
    ClusterSelector,
    every_frequency,
    frequency_separation_function,
    lowest_clusters,
    natural_frequency_function,
)
from gearsym.metric_registry import GENERIC_METRICS, DesignFunction, Metric, MetricOption, MetricRegistry, MetricRequest, closed_form
from gearsym.mode_pairing import mode_clusters

SPEED = "operating.carrier_speed"


class StageContext(Protocol):
    """What a design metric is built on: a built stage and its assembled model."""

    stage: PlanetaryStage
    model: Model


@dataclass
class DesignContext:
    """A built stage and its assembled model; ``steady_states`` keeps the harmonic-balance steady states the
    steady-state metrics share (:func:`components.planetary.steady_design_metrics.stage_steady_state`)."""

    stage: PlanetaryStage
    model: Model
    steady_states: dict = field(default_factory=dict, repr=False, compare=False)


def _symbolic(model: Model, expression: ca.SX) -> ca.SX:
    """``expression`` with the parameters fixed at assembly replaced by their values."""
    if not model.fixed_parameters:
        return expression
    symbols = ca.vertcat(*[p.symbol for p in model.fixed_parameters])
    return ca.substitute(expression, symbols, ca.DM([p.value for p in model.fixed_parameters]))


def _ring(context: StageContext, metric: str) -> RingBase:
    ring = context.stage.ring
    if not isinstance(ring, RingBase):
        raise ModelError(f"metric {metric}: the stage's ring is a lumped rigid body, not a ring component (give [gears]"
                         " and a [ring] table)")
    return ring


def _ring_mass(context: StageContext, request: MetricRequest) -> DesignFunction:
    ring = _ring(context, request.name)
    return closed_form(request.space, _symbolic(context.model, ring.mass()), request.name, "kg",
                       "mass of the ring's annulus ρπR0²(γ² − 1)B")


def _support_stiffness_cost(context: StageContext, request: MetricRequest) -> DesignFunction:
    ring = _ring(context, request.name)
    parts = []
    for role in ("support_transverse", "support_axial"):
        parameter = ring.ring_parameters[role]
        if parameter.value <= 0:
            raise ModelError(f"metric {request.name}: {parameter.name} is {parameter.value:g} N/m as built; the cost is"
                             " relative to a positive stiffness")
        parts.append(parameter.symbol / parameter.value)
    return closed_form(request.space, _symbolic(context.model, 0.5 * (parts[0] + parts[1])), request.name, "1",
                       "the ring's support stiffness relative to the model's: ½(K_t/K_t⁰ + K_a/K_a⁰)")


def mesh_frequency_expression(context: StageContext, metric: str) -> ca.SX | float:
    """f_m = Z_r |Ω_c| / 2π [Hz] in the model's carrier-speed symbol (a number if the speed is not a parameter)."""
    stage, model = context.stage, context.model
    if stage.spec.gears is None or stage.spec.operating is None:
        raise ModelError(f"metric {metric}: the stage has no mesh frequency (it needs [gears] and an [operating] speed)")
    names = {p.name for p in model.parameters}
    if SPEED not in names:
        return stage.mesh_frequency()
    return stage.mesh_frequency_function(model.parameter(SPEED).symbol)  # the stage's own expression of f_m


def _mesh_frequency(context: StageContext, request: MetricRequest) -> DesignFunction:
    expression = ca.SX(mesh_frequency_expression(context, request.name))
    return closed_form(request.space, _symbolic(context.model, expression), request.name, "Hz",
                       "mesh frequency Z_r |Ω_c| / 2π (ring fixed)")


def mode_types(context: StageContext) -> list[str]:
    """The mode types of the stage's modes a metric may name."""
    kinds = [ROTATIONAL, TRANSLATIONAL]
    if context.stage.spec.spatial:
        kinds = [SPATIAL_NAMES[k] for k in kinds]
    return [*kinds, PLANET]


def typed_clusters(context: StageContext, kind: str, order: int) -> ClusterSelector:
    """Selector of the order-th cluster (1-based, ascending frequency) of mode type ``kind``."""
    stage, model = context.stage, context.model

    def select(modes: ModalResult):
        types = classify_stage_modes(stage, model, modes).types
        clusters = [c for c in mode_clusters(modes, [t.type for t in types]) if c.label == kind]
        if len(clusters) < order:
            raise AnalysisError(f"natural_frequency.{kind}.{order}: the model has {len(clusters)} frequencies of type {kind}")
        return [clusters[order - 1]]

    return select


def _order(text: str, metric: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise ModelError(f"metric {metric}: the order {text!r} must be an integer ≥ 1")
    return int(text)


def _natural_frequency(context: StageContext, request: MetricRequest) -> DesignFunction:
    parts = request.suffix.split(".")
    if len(parts) == 1:
        order = _order(parts[0], request.name)
        selector = lowest_clusters(order)
        base = natural_frequency_function(context.model, request.space, selector, order, request.name,
                                          description=f"the {order}-th lowest distinct natural frequency")
        return _last(base, request.name)
    kinds = mode_types(context)
    if len(parts) != 2 or parts[0] not in kinds:
        raise ModelError(f"metric {request.name}: name it natural_frequency.<order> or natural_frequency.<type>.<order>"
                         f" with a type of {kinds}")
    order = _order(parts[1], request.name)
    return natural_frequency_function(context.model, request.space, typed_clusters(context, parts[0], order), 1,
                                      request.name, description=f"the {order}-th natural frequency of type {parts[0]}")


def _last(frequencies: DesignFunction, name: str) -> DesignFunction:
    """The last of a column of frequencies as a scalar design function."""
    v = ca.MX.sym("v", frequencies.function.size1_in(0))
    function = ca.Function(frequencies.function.name() + "_last", [v], [frequencies.function(v)[-1]], ["v"], ["value"])
    reference = frequencies.reference
    return DesignFunction(name, function, "Hz", second_derivatives=False, description=frequencies.description,
                          reference=(lambda values: reference(values)[-1:]), reference_name=frequencies.reference_name,
                          reference_tolerance=frequencies.reference_tolerance, parts=(frequencies,),
                          errors=frequencies.errors)


def _frequency_separation(context: StageContext, request: MetricRequest) -> DesignFunction:
    options = request.options
    separation, harmonics = options["separation"], options["harmonics"]
    excitation = _mesh_frequency(context, MetricRequest("mesh_frequency", "", {}, request.space))
    count = options["modes"]
    if count is None:
        start = request.space.parameter_values(request.space.start)
        spectrum = every_frequency(context.model)({**_fixed(request), **start})
        limit = 2 * harmonics * float(excitation(request.space.start)[0])
        count = min(len(spectrum), int((spectrum < limit).sum()) + 1)
    frequencies = natural_frequency_function(context.model, request.space, lowest_clusters(count), count,
                                             "natural_frequencies", labels=[f"f{j + 1}" for j in range(count)])
    return frequency_separation_function(frequencies, excitation, harmonics, separation, request.name,
                                         spectrum=every_frequency(context.model))


def _fixed(request: MetricRequest) -> dict[str, float]:
    space = request.space
    return {p.name: float(space.base[i]) for i, p in enumerate(space.parameters)}


def _positive_int(value: int) -> bool:
    return value >= 1


#: The design metrics of a planetary stage (module docstring), with the generic ones.
DESIGN_METRICS = GENERIC_METRICS | MetricRegistry([
    Metric("ring_mass", "mass of the ring's annulus ρπR0²(γ² − 1)B", _ring_mass, unit="kg"),
    Metric("support_stiffness_cost", "the ring's support stiffness relative to the model's, ½(K_t/K_t⁰ + K_a/K_a⁰)",
           _support_stiffness_cost, unit="1"),
    Metric("mesh_frequency", "mesh frequency Z_r |Ω_c| / 2π (ring fixed)", _mesh_frequency, unit="Hz"),
    Metric("natural_frequency", "a natural frequency, by order or by mode type and order (exact derivative)",
           _natural_frequency, unit="Hz", suffix="<order> | <type>.<order>"),
    Metric("frequency_separation",
           "every natural frequency at least a fraction x away from the mesh harmonics k·f_m, k = 1…K",
           _frequency_separation, unit="1", options=(
               MetricOption("separation", float, description="the relative separation x (0.05: 5 %)",
                            rule="0 < separation < 1", check=lambda x: 0 < x < 1),
               MetricOption("harmonics", int, description="the number K of mesh harmonics", rule="harmonics ≥ 1",
                            check=_positive_int),
               MetricOption("modes", int, default=None,
                            description="how many of the lowest distinct frequencies (default: those below 2K f_m at"
                                        " the start, and the next)", rule="modes ≥ 1", check=_positive_int),
           )),
]) | STEADY_DESIGN_METRICS

__all__ = ["DESIGN_METRICS", "DesignContext", "StageContext", "mesh_frequency_expression", "mode_types",
           "typed_clusters"]
