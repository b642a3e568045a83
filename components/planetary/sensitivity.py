"""Exact sensitivities of the steady-state metrics of a planetary stage to its parameters, with their check.

:func:`steady_state_sensitivity` evaluates the metrics of :mod:`components.planetary.steady_metrics` (dynamic factor
and load-sharing coefficient per mesh type, exact or ``:ks``, the ring's maximum von Mises stress and deformation,
a mesh-force harmonic amplitude) at one parameter set and their derivatives ∂m/∂z with respect to any model
parameters z, by CasADi's automatic differentiation through the harmonic-balance solve
(:mod:`gearsym.harmonic_callbacks`: exact derivatives of the discrete solution, no finite differences).

With ``check`` every derivative is compared with Richardson-extrapolated central differences of the same method,

    D(h) = (m(z + h) − m(z − h)) / 2h,   D_R = (4 D(h/2) − D(h)) / 3,   h = ε|z|  (h = ε in SI units if z = 0),

and the relative error |∂m/∂z − D_R| / |∂m/∂z| reported (ε = ``relative_step``, default 1e-4: small enough that the
sample attaining a maximum does not change within the step — a maximum is differentiable only where its maximiser
is unique, so at a tie, e.g. the load sharing of identical planets without errors, the check shows the kink).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from components.planetary.results import plain
from components.planetary.steady_metrics import SMOOTH, SteadyMetrics
from gearsym import ModelError
from gearsym.results import write_json_atomic

#: SI unit of each metric family (the part of the name before the first dot, or the whole name).
METRIC_UNITS = {"dynamic_factor": "1", "load_sharing": "1", "ring_von_mises": "Pa", "ring_deformation": "m",
                "mesh_force_amplitude": "N"}


def metric_unit(name: str) -> str:
    """The SI unit of metric ``name`` (``:ks`` aggregates have the unit of their maximum)."""
    return METRIC_UNITS[name.removesuffix(SMOOTH).split(".", 1)[0]]


def derivative_unit(metric: str, parameter: str) -> str:
    """The unit of ∂metric/∂parameter: metric unit / parameter unit, "1" dropped, a compound divisor bracketed."""
    if parameter == "1":
        return metric
    divisor = f"({parameter})" if any(c in parameter for c in "/*") else parameter
    return f"{metric}/{divisor}"


@dataclass
class SensitivityResult:
    """Metric values, their exact derivatives with respect to ``parameters`` and, if checked, the differences.

    ``derivatives[m][z]``: ∂m/∂z in ``derivative_units[m][z]``; ``check[m][z]``: ``central_difference``,
    ``relative_error`` and ``step`` (absolute, in the parameter's unit) — None without the check.
    """

    model_name: str
    source: str
    values: dict[str, float]
    harmonics: int
    metrics: dict[str, float]
    metric_units: dict[str, str]
    parameters: dict[str, float]
    parameter_units: dict[str, str]
    derivatives: dict[str, dict[str, float]]
    derivative_units: dict[str, dict[str, str]]
    check: dict[str, dict[str, dict[str, float]]] | None = None
    relative_step: float | None = None
    seconds: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The result as plain data (JSON-ready: NaN as None)."""
        return plain({"model": self.model_name, "source": self.source, "values": self.values,
                      "harmonics": self.harmonics, "metrics": self.metrics, "metric_units": self.metric_units,
                      "parameters": self.parameters, "parameter_units": self.parameter_units,
                      "derivatives": self.derivatives, "derivative_units": self.derivative_units,
                      "check": self.check, "relative_step": self.relative_step, "seconds": self.seconds})

    def to_json(self, path: str | Path) -> Path:
        """Write :meth:`to_dict` as JSON atomically."""
        return write_json_atomic(path, self.to_dict())

    def to_text(self) -> str:
        """One line per derivative: value and unit, and with the check its difference and relative error."""
        lines = [f"{self.model_name}: steady state by harmonic balance, H = {self.harmonics}"]
        for m, value in self.metrics.items():
            lines.append(f"{m} = {value:.10g} {self.metric_units[m]}")
            for z, d in self.derivatives[m].items():
                text = f"  ∂/∂{z} = {d:.6e} {self.derivative_units[m][z]}"
                if self.check is not None:
                    c = self.check[m][z]
                    text += (f"   central difference {c['central_difference']:.6e} (step {c['step']:.3g}), "
                             f"relative error {c['relative_error']:.1e}")
                lines.append(text)
        if self.check is not None:
            lines.append(f"check: Richardson central differences of the same method, step {self.relative_step:g}·|z|")
        return "\n".join(lines)


def _validated_parameters(model: Any, wrt: Sequence[str]) -> None:
    known = [p.name for p in model.parameters]
    unknown = [name for name in wrt if name not in known]
    if unknown or not wrt:
        rule = f"unknown parameters {unknown}" if unknown else "no parameter given (--wrt)"
        raise ModelError(f"sensitivity: {rule} of model {model.model.name}; valid: {known}")


def steady_state_sensitivity(model: Any, of: Sequence[str], wrt: Sequence[str], values: Mapping[str, float],
                             check: bool = False, *, harmonics: int | None = None,
                             relative_step: float = 1e-4) -> SensitivityResult:
    """The metrics ``of`` and ∂/∂``wrt`` of the planetary ``model`` at ``values`` (module docstring)."""
    if not of:
        raise ModelError("sensitivity: no metric given (--of)")
    _validated_parameters(model, wrt)
    if not 0 < relative_step < 1:
        raise ModelError(f"sensitivity: relative_step = {relative_step} breaks the rule 0 < step < 1")
    start = time.perf_counter()
    metrics = model.steady_metrics(harmonics)
    names, wrt = list(of), list(wrt)
    with_jacobian = metrics.function(names, wrt, values, jacobian=True)
    seconds = {"setup": time.perf_counter() - start}
    base = model.model.parameter_values(values)
    z0 = np.array([base[model.model.parameters.index(model.model.parameter(n))] for n in wrt])
    start = time.perf_counter()
    value, jacobian = (np.array(a) for a in with_jacobian(z0))
    seconds["value_and_gradient"] = time.perf_counter() - start
    value = value.ravel()
    units = {p.name: p.unit for p in model.parameters}
    result = SensitivityResult(
        model.model.name, model.source, dict(values), metrics.steady.steady.grid.harmonics,
        dict(zip(names, map(float, value))), {m: metric_unit(m) for m in names},
        dict(zip(wrt, map(float, z0))), {z: units[z] for z in wrt},
        {m: dict(zip(wrt, map(float, jacobian[i]))) for i, m in enumerate(names)},
        {m: {z: derivative_unit(metric_unit(m), units[z]) for z in wrt} for m in names},
    )
    if check:
        start = time.perf_counter()
        result.check = _central_differences(metrics, names, wrt, values, z0, jacobian, relative_step)
        result.relative_step = relative_step
        seconds["check"] = time.perf_counter() - start
    result.seconds = seconds
    return result


def _central_differences(metrics: SteadyMetrics, names: list[str], wrt: list[str], values: Mapping[str, float],
                         z0: np.ndarray, jacobian: np.ndarray, relative_step: float
                         ) -> dict[str, dict[str, dict[str, float]]]:
    """check[m][z] of the module docstring."""
    value = metrics.function(names, wrt, values)
    out: dict[str, dict[str, dict[str, float]]] = {m: {} for m in names}
    for j, z in enumerate(wrt):
        h = relative_step * (abs(z0[j]) if z0[j] != 0 else 1.0)

        def central(step: float) -> np.ndarray:
            e = np.zeros(len(wrt))
            e[j] = step
            return (np.array(value(z0 + e)).ravel() - np.array(value(z0 - e)).ravel()) / (2 * step)

        richardson = (4 * central(h / 2) - central(h)) / 3
        for i, m in enumerate(names):
            exact = jacobian[i, j]
            scale = abs(exact) if exact != 0 else abs(richardson[i])
            error = abs(exact - richardson[i]) / scale if scale > 0 else 0.0
            out[m][z] = {"central_difference": float(richardson[i]), "relative_error": float(error), "step": float(h)}
    return out


__all__ = ["METRIC_UNITS", "SensitivityResult", "derivative_unit", "metric_unit", "steady_state_sensitivity"]
