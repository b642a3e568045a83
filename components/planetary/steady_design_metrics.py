"""Steady-state gear metrics for optimisation: dynamic factor, load sharing and ring fields of the periodic steady state.

Registered in :data:`STEADY_DESIGN_METRICS` (joined to :data:`components.planetary.design_metrics.DESIGN_METRICS`),
each a CasADi Function of the design values v with the exact Jacobian of the harmonic-balance steady state:

    dynamic_factor.<type>     K_v = max_{i,j} F_i(t_j) / F̄ [1], F̄ the error-free static mesh force of the type
    load_sharing.<type>       max_{i,j} N F_i(t_j) / Σ_k F_k(t_j) [1], the load-sharing coefficient over the planets
    ring_von_mises            the largest von Mises stress at the ring's tooth lines [Pa] (flexible ring)
    ring_deformation          the largest deformation |u| there [m] (flexible ring)

with <type> ``sun_planet`` or ``ring_planet``, over the N instants t_j of the mesh period (the definitions and the
symbolic steady state of :class:`components.planetary.steady_metrics.SteadyMetrics`). Options: ``aggregate`` —
``"max"`` (the exact sample maximum, differentiated by the envelope theorem: a one-sided derivative where two
samples tie, e.g. two planets equally loaded) or ``"ks"`` (the smooth Kreisselmeier–Steinhauser aggregate of the same
samples, a lower bound within a few 1e-3 of the maximum: :mod:`gearsym.aggregates`; use it for a max-of-max
objective); ``sharpness`` ρ of the KS aggregate; ``harmonics`` H of the harmonic balance (default 256: K_v and the load sharing of
the 5-MW stage within 6e-6 of a 4096-step HHT steady state; H = 128 within 3.2e-5 at half the cost; docs/numerics.md,
§Convergence in H and validation).

**Derivatives.** Each metric is an :class:`gearsym.metric_registry.ExactJacobianCallback`: its values come from the
symbolic steady state z → metrics (z the parameters the design variables set, the other parameters at the design
space's values), its Jacobian from one reverse (adjoint) sweep per metric through the harmonic-balance solve, or one
forward (tangent) sweep per parameter when there are fewer (:func:`components.planetary.steady_metrics.jacobian_function`),
chained with the tie of the variables to their parameters. No finite differences; no second derivatives (optimise
with the limited-memory Hessian). Values and Jacobians are kept per point; the solves are shared by every metric of
a stage (one :class:`components.planetary.steady_state.StageSteadyState` per stage, model and H).

**Reference.** The dynamic factor and the load sharing are re-evaluated in the time domain: HHT's periodic steady
state (:func:`components.planetary.response.stage_response`, 4096 steps per mesh period, outputs at the same N
instants) with the same aggregate over the same samples. The stated ``reference_tolerance`` is 1e-4 in these ratios:
the harmonic balance at H ≥ 128 agrees with it within 3.2e-5 (docs/numerics.md, §Convergence in H and validation).
The stability of the periodic state (its Floquet multipliers) is not checked at every iterate — that costs more than
the solve — but the time-domain reference refuses an optimum with a multiplier |μ| ≥ 1, and the verification then
fails with its message (the rigid-ring 5-MW stage at its rated speed nears |μ| = 1 as K_t falls to 6e10 N/m).
The ring fields have no second evaluator here (their symbolic operators are checked against the numeric stress
recovery in the steady-state tests); the verification lists them as unchecked.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping
from typing import Any, Protocol

import numpy as np

from components.planetary.metrics import load_sharing
from components.planetary.response import MESH_TYPES, error_free_static_forces, stage_response
from components.planetary.stage import PlanetaryStage
from components.planetary.steady_metrics import RING_METRICS, SMOOTH, SteadyMetrics, jacobian_function
from components.planetary.steady_state import StageSteadyState
from gearsym import GearsymError, Model, ModelError, ca
from gearsym.aggregates import KS_SHARPNESS, ks_maximum
from gearsym.metric_registry import (
    DesignFunction,
    Metric,
    MetricOption,
    MetricRegistry,
    MetricRequest,
    callback_function,
    function_name,
)
from gearsym.periodic_steady_state import DEFAULT_HARMONICS
from gearsym.simulation import Simulator

AGGREGATES = ("max", "ks")
#: HHT steps per mesh period of the time-domain reference.
REFERENCE_STEPS = 4096
#: Accuracy stated for the time-domain reference of the dynamic factor and the load sharing (module docstring).
REFERENCE_TOLERANCE = 1e-4
#: Points whose values and Jacobians are kept.
KEPT_POINTS = 256


class SteadyContext(Protocol):
    """What a steady-state metric is built on: a built stage and its assembled model (optionally a dict
    ``steady_states`` to keep the steady states in, :func:`stage_steady_state`)."""

    stage: PlanetaryStage
    model: Model


def stage_steady_state(context: SteadyContext, harmonics: int) -> StageSteadyState:
    """The harmonic-balance steady state of ``context``'s stage and model in ``harmonics`` harmonics, kept in the
    context's ``steady_states`` (if it has one) so that every metric built on it shares the solves: the objective and
    the constraints at one point then cost one harmonic-balance solve."""
    states = getattr(context, "steady_states", None)
    if states is None:
        return StageSteadyState(context.stage, context.model, harmonics, check_stability=False)
    if harmonics not in states:
        states[harmonics] = StageSteadyState(context.stage, context.model, harmonics, check_stability=False)
    return states[harmonics]


class _SteadyEngine:
    """Values and exact Jacobian of one steady-state metric at design values v (kept per point)."""

    def __init__(self, context: SteadyContext, request: MetricRequest, metric: str) -> None:
        space = request.space
        self.space, self.name = space, request.name
        self.expansion = space.expansion()
        fixed = {p.name: float(space.base[i]) for i, p in enumerate(space.parameters)}
        steady = stage_steady_state(context, request.options["harmonics"])
        metrics = SteadyMetrics(steady, sharpness=request.options["sharpness"])
        value = metrics.function([metric], space.member_names, fixed)
        self._value, self._jacobian = value, jacobian_function(value)
        self.values: OrderedDict[bytes, np.ndarray] = OrderedDict()
        self.jacobians: OrderedDict[bytes, np.ndarray] = OrderedDict()
        self.errors: list[str] = []

    def _members(self, v: np.ndarray) -> np.ndarray:
        return self.expansion @ self.space.clip(np.asarray(v, dtype=float))

    def _keep(self, store: OrderedDict, key: bytes, value: np.ndarray) -> np.ndarray:
        store[key] = value
        while len(store) > KEPT_POINTS:
            store.popitem(last=False)
        return value

    def _failed(self, v: np.ndarray, error: Exception, shape: tuple[int, ...]) -> np.ndarray:
        self.errors.append(f"at {self.space.design_values(v)}: {error}")
        return np.full(shape, np.nan)

    def value(self, v: np.ndarray) -> np.ndarray:
        key = np.asarray(v, dtype=float).tobytes()
        if key not in self.values:
            try:
                result = np.array(self._value(self._members(v))).ravel()
            except (GearsymError, RuntimeError) as error:  # a solve CasADi reports as a failed evaluation
                result = self._failed(v, error, (1,))
            self._keep(self.values, key, result)
        return self.values[key]

    def jacobian(self, v: np.ndarray) -> np.ndarray:
        key = np.asarray(v, dtype=float).tobytes()
        if key not in self.jacobians:
            try:
                value, jacobian = (np.array(a) for a in self._jacobian(self._members(v)))
                self._keep(self.values, key, value.ravel())
                result = jacobian.reshape(1, -1) @ self.expansion
            except (GearsymError, RuntimeError) as error:
                result = self._failed(v, error, (1, self.space.size))
            self._keep(self.jacobians, key, result)
        return self.jacobians[key]


def _time_domain_reference(context: SteadyContext, kind: str, mesh_type: str, options: Mapping[str, Any]):
    """values → the metric from HHT's periodic steady state at the harmonic balance's N instants (module docstring)."""
    steady = stage_steady_state(context, options["harmonics"])
    samples = steady.steady.grid.samples
    simulators: list[Simulator] = []

    def aggregate(values: np.ndarray) -> float:
        if options["aggregate"] == "max":
            return float(np.max(values))
        return float(ks_maximum(ca.DM(np.ravel(values)), options["sharpness"]))

    def reference(values: Mapping[str, float]) -> np.ndarray:
        if not simulators:
            simulators.append(Simulator(context.model, "hht"))
        response = stage_response(context.stage, context.model, simulators[0], values=values, periods=1,
                                  steps_per_period=max(REFERENCE_STEPS, samples), outputs_per_period=samples)
        forces = response.forces[mesh_type]
        if kind == "dynamic_factor":
            static = error_free_static_forces(context.stage, context.model, values)[mesh_type]
            return np.array([aggregate(forces / static)])
        return np.array([aggregate(load_sharing(forces))])

    return reference


def _options(request: MetricRequest) -> str:
    return SMOOTH if request.options["aggregate"] == "ks" else ""


def _gear_metric(kind: str, description: str):
    def build(context: SteadyContext, request: MetricRequest) -> DesignFunction:
        if request.suffix not in MESH_TYPES:
            raise ModelError(f"metric {request.name}: the mesh type {request.suffix!r} must be one of {list(MESH_TYPES)}")
        _needs_speed(context, request.name)
        engine = _SteadyEngine(context, request, f"{kind}.{request.suffix}{_options(request)}")
        function, callback = callback_function(function_name(request.name), request.space.size, 1, engine.value,
                                               engine.jacobian)
        return DesignFunction(request.name, function, "1", second_derivatives=False,
                              description=f"{description} of the {request.suffix} meshes ({request.options['aggregate']})",
                              reference=_time_domain_reference(context, kind, request.suffix, request.options),
                              reference_name=f"HHT's periodic steady state ({REFERENCE_STEPS} steps per mesh period)",
                              reference_tolerance=REFERENCE_TOLERANCE, parts=(callback, engine), errors=engine.errors)

    return build


def _ring_metric(kind: str, unit: str, description: str):
    def build(context: SteadyContext, request: MetricRequest) -> DesignFunction:
        if not context.stage.flexible_ring:
            raise ModelError(f"metric {request.name}: the stage's ring is rigid; the ring's fields need the flexible ring"
                             " ([ring] model = \"flexible\")")
        _needs_speed(context, request.name)
        engine = _SteadyEngine(context, request, f"{kind}{_options(request)}")
        function, callback = callback_function(function_name(request.name), request.space.size, 1, engine.value,
                                               engine.jacobian)
        return DesignFunction(request.name, function, unit, second_derivatives=False,
                              description=f"{description} ({request.options['aggregate']})", parts=(callback, engine),
                              errors=engine.errors)

    return build


def _needs_speed(context: SteadyContext, metric: str) -> None:
    stage = context.stage
    if stage.spec.gears is None or stage.spec.operating is None:
        raise ModelError(f"metric {metric}: the steady state needs [gears] and an [operating] speed")


def _positive_int(value: int) -> bool:
    return value >= 1


OPTIONS = (
    MetricOption("aggregate", str, "max", description="\"max\": the exact sample maximum; \"ks\": the smooth KS aggregate",
                 rule=f"aggregate ∈ {list(AGGREGATES)}", check=lambda x: x in AGGREGATES),
    MetricOption("sharpness", float, KS_SHARPNESS, description="sharpness ρ of the KS aggregate", rule="sharpness > 0",
                 check=lambda x: x > 0),
    MetricOption("harmonics", int, DEFAULT_HARMONICS, description="harmonics H of the harmonic balance",
                 rule="harmonics ≥ 1", check=_positive_int),
)

#: The steady-state metrics of a planetary stage (module docstring).
STEADY_DESIGN_METRICS = MetricRegistry([
    Metric("dynamic_factor", "dynamic factor K_v = max F(t)/F̄ of a mesh type in the periodic steady state",
           _gear_metric("dynamic_factor", "dynamic factor"), unit="1", suffix="<mesh type>", options=OPTIONS),
    Metric("load_sharing", "load-sharing coefficient max N F_i(t)/Σ F_k(t) of a mesh type in the periodic steady state",
           _gear_metric("load_sharing", "load-sharing coefficient"), unit="1", suffix="<mesh type>", options=OPTIONS),
    Metric(RING_METRICS[0], "largest von Mises stress at the ring's tooth lines in the periodic steady state",
           _ring_metric(RING_METRICS[0], "Pa", "largest von Mises stress at the ring's tooth lines"), unit="Pa",
           options=OPTIONS),
    Metric(RING_METRICS[1], "largest ring deformation |u| at the tooth lines in the periodic steady state",
           _ring_metric(RING_METRICS[1], "m", "largest ring deformation at the tooth lines"), unit="m", options=OPTIONS),
])

__all__ = ["AGGREGATES", "STEADY_DESIGN_METRICS", "SteadyContext", "stage_steady_state"]
