"""The report of a calibration (:func:`gearsym.calibration.calibrate`): per target, per free parameter, identifiability
and convergence, as data (:meth:`CalibrationReport.to_dict`) and as text (:meth:`CalibrationReport.to_text`).

The singular values are those of the scaled, weighted sensitivity matrix ∂r/∂s at the solution; a weak direction is
a right singular vector whose singular value lies below the identifiability threshold (the combination of scaled
parameters the targets do not determine).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class TargetResult:
    """One target at the solution: the frequency paired with it at the start and at the end, its residual
    (f − f*)/f* (unweighted), the modes of its cluster, their label and multiplicity, and the MAC if paired by shape."""

    name: str
    label: str | None
    target_hz: float
    start_hz: float
    model_hz: float
    residual: float
    weight: float
    modes: tuple[int, ...]
    model_label: str | None
    mac: float | None


@dataclass(frozen=True)
class ParameterResult:
    """One free parameter: its members, unit, scaling, bounds, start and fitted value; ``identifiable`` False means
    held at its start; ``sensitivity`` is the norm of its column of the scaled Jacobian at the solution; ``bound``
    "lower"/"upper" when the value ended on it."""

    name: str
    members: tuple[str, ...]
    unit: str
    scaling: str
    lower: float
    upper: float
    start: float
    value: float
    identifiable: bool
    sensitivity: float
    bound: str | None

    @property
    def ratio(self) -> float:
        """value / start (nan for a zero start)."""
        return self.value / self.start if self.start != 0 else math.nan


@dataclass
class CalibrationReport:
    """What a calibration did: per target and per parameter results, identifiability and convergence."""

    model: str
    targets: list[TargetResult]
    parameters: list[ParameterResult]
    singular_values: list[float]
    identifiability_tolerance: float
    weak_directions: list[dict[str, float]]
    converged: bool
    message: str
    evaluations: int
    jacobians: int
    rounds: int
    optimality: float
    seconds: float
    values: dict[str, float]

    @property
    def unidentifiable(self) -> list[str]:
        """Names of the free parameters the targets cannot determine (held at their start)."""
        return [p.name for p in self.parameters if not p.identifiable]

    @property
    def rms_residual(self) -> float:
        """Root mean square of the relative residuals (unweighted)."""
        return float(np.sqrt(np.mean([t.residual**2 for t in self.targets])))

    @property
    def max_residual(self) -> float:
        """Largest |relative residual|."""
        return float(max(abs(t.residual) for t in self.targets))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready data."""
        data = asdict(self)
        for row, parameter in zip(data["parameters"], self.parameters):
            row["ratio"] = parameter.ratio
        data.update(unidentifiable=self.unidentifiable, rms_residual=self.rms_residual, max_residual=self.max_residual)
        return data

    def to_text(self) -> str:
        """A readable report (markdown tables)."""
        held = self.unidentifiable
        lines = [
            f"Calibration of {self.model}: {len(self.targets)} target frequencies, {len(self.parameters)} free parameters"
            f" ({len(self.parameters) - len(held)} fitted, {len(held)} not identifiable and held at their start)",
            f"converged: {'yes' if self.converged else 'NO'} ({self.message}); {self.evaluations} evaluations,"
            f" {self.jacobians} Jacobians, {self.rounds} selection round(s), first-order optimality {self.optimality:.2e},"
            f" {self.seconds:.1f} s",
            f"residual (f − f*)/f*: rms {100 * self.rms_residual:.3f} %, max {100 * self.max_residual:.3f} %",
            "",
            "| target | type | target [Hz] | start [Hz] | calibrated [Hz] | residual [%] | weight | modes | model type | MAC |",
            "|:---|:---|---:|---:|---:|---:|---:|:---|:---|---:|",
        ]
        for t in self.targets:
            mac = f"{t.mac:.3f}" if t.mac is not None else ""
            lines.append(f"| {t.name} | {t.label or ''} | {t.target_hz:.6g} | {t.start_hz:.6g} | {t.model_hz:.6g} |"
                         f" {100 * t.residual:+.3f} | {t.weight:g} | {','.join(map(str, t.modes))} | {t.model_label or ''} | {mac} |")
        lines += ["", "| parameter | unit | scaling | bounds | start | calibrated | ratio | sensitivity | status |",
                  "|:---|:---|:---|:---|---:|---:|---:|---:|:---|"]
        for p in self.parameters:
            status = "fitted" if p.identifiable else "NOT identifiable: held at start"
            if p.bound:
                status += f", at its {p.bound} bound"
            members = p.name if p.members == (p.name,) else f"{p.name} ({len(p.members)} tied)"
            lines.append(f"| {members} | {p.unit} | {p.scaling} | [{p.lower:.4g}, {p.upper:.4g}] | {p.start:.6g} |"
                         f" {p.value:.6g} | {p.ratio:.4f} | {p.sensitivity:.3g} | {status} |")
        top = self.singular_values[0] if self.singular_values else 0.0
        relative = ", ".join(f"{s / top:.3g}" for s in self.singular_values) if top > 0 else "all zero"
        lines += ["", f"Singular values of the scaled sensitivity matrix ∂r/∂s at the solution, relative to the largest"
                      f" ({top:.3g}): {relative}; identifiability threshold {self.identifiability_tolerance:g}."]
        for direction in self.weak_directions:
            combination = " ".join(f"{c:+.3f}·s[{name}]" for name, c in direction.items())
            lines.append(f"Not determined by the targets: the combination {combination}.")
        if held:
            lines.append(f"Not identifiable (held at their start): {', '.join(held)}.")
        return "\n".join(lines)
