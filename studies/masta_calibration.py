"""Study ``calibration``: the 5-MW stage's unpublished values fitted to the MASTA column of seed Table 3.

This is a CALIBRATION, not a validation. The seed paper publishes the gear data, the mesh stiffnesses and the ring's
supports, but not the masses, inertias and bearing stiffnesses behind its Table 3; the configuration
(``five_mw.toml``) derives them from the gear blanks and the NREL 5-MW bearing set (Nejad, Guo, Gao & Moan, Wind
Energy 19:1089–1106, 2016, Table IX). Here those unpublished values are fitted, within the physical bounds of
:data:`FREE` (each with its reason), to the ten MASTA frequencies of Table 3 (27 … 231 Hz) with
:func:`gearsym.calibration.calibrate`. Agreement after the fit says that the bounds admit values reproducing MASTA's
frequencies, not that the model is right; the uncalibrated configuration stays the default, and the calibrated
values are parameter values in ``calibration.json``, never written into it.

Pairing: the paper gives no mode types, so the k-th MASTA frequency pairs with the model's k-th distinct natural
frequency (a repeated translational frequency counts once, as in the paper's list); the report names the type of
the model's mode each target ended on. The published values (mesh stiffnesses, ring supports, the ring's γ, gear
geometry) and the sun shaft's dimensions stay fixed.

Identifiability: Table 3 is rounded to 1 Hz, a relative error up to 0.5/f* (1.9 % at 27 Hz). The threshold
τ = :data:`IDENTIFIABILITY_TOLERANCE` on the relative singular values is chosen so that the rounding cannot move a
fitted parameter combination by more than about half an e-fold (the summary computes the figure).

The rigid ring is the calibrated model (fast); the full run (not ``quick``) also evaluates the rigid-ring calibration
on the flexible ring and calibrates the flexible-ring stage, to say whether the ring's flexibility changes the result.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from components.gears.blanks import BlankInertia, annular_cylinder
from gearsym import Model, modal_analysis
from gearsym.calibration import FreeParameter
from gearsym.calibration_report import CalibrationReport
from gearsym.calibration_targets import CalibrationTargets, format_targets
from gearsym.mode_pairing import FrequencyTarget, mode_clusters
from gearsym.results import write_csv_atomic, write_json_atomic, write_text_atomic
from studies.calibration import build_stage_model, run_calibration
from studies.registry import StudyReport
from studies.table3 import PAPER_TABLE3

#: The MASTA column of seed Table 3 [Hz], orders 1–10.
MASTA_HZ = [float(row[2]) for row in PAPER_TABLE3]
#: Relative singular-value threshold (module docstring; the summary states what it means for Table 3's rounding).
IDENTIFIABILITY_TOLERANCE = 0.03
#: Largest change of a fitted combination [e-folds of the scaled parameters] the rounding of Table 3 may cause.
ROUNDING_SHIFT = 0.5


@dataclass(frozen=True)
class Bound:
    """A free parameter of the study with its physical bounds and the reason for them."""

    name: str
    lower: float
    upper: float
    reason: str


def _planet_blank(bore: float) -> BlankInertia:
    # seed Table 1: 31 teeth, m_n = 23 mm, β = 5°, planet face width 515 mm; the blank to the pitch circle
    return annular_cylinder(31 * 0.023 / (2 * math.cos(math.radians(5.0))), bore / 2, 0.515)


def _sun_blank(outer_radius: float) -> BlankInertia:
    # the sun's blank from the shaft (D = 0.45 m) outwards, face width 505 mm (seed Table 1)
    return annular_cylinder(outer_radius, 0.225, 0.505)


def _carrier_disc(width: float) -> BlankInertia:
    # the configuration's equivalent disc (outer 1.70 m, bore 0.60 m) with 0.15–0.60 m of steel (0.30 m assumed)
    return annular_cylinder(0.85, 0.30, width)


_SUN_PITCH = 29 * 0.023 / (2 * math.cos(math.radians(5.0)))  # seed Table 1: 29 teeth, m_n 23 mm, β 5°
_BORES = (0.534, 0.25)  # planet bore [m]: rim ≥ 1.2 tooth depths under the root circle (658 mm) / two roller bearings
_WIDTHS = (0.15, 0.60)  # carrier's steel width [m]

#: The free parameters of the study and their bounds (SI). Tied patterns keep the five planets alike.
FREE = [
    Bound("planet*.mass", _planet_blank(_BORES[0]).mass, _planet_blank(_BORES[1]).mass,
          "planet blank to the pitch circle with a bore from 0.534 m (the rim under the teeth ≥ 1.2 tooth depths) "
          "down to 0.25 m (a pin with two roller bearings inside); configuration: 0.36 m"),
    Bound("planet*.inertia_zz", _planet_blank(_BORES[0]).polar_inertia, _planet_blank(_BORES[1]).polar_inertia,
          "the same bore range"),
    Bound("planet*.inertia_[xy][xy]", _planet_blank(_BORES[0]).transverse_inertia,
          _planet_blank(_BORES[1]).transverse_inertia, "the same bore range"),
    Bound("planet*_bearing.k_[xy]", 2 * 3.2e9, 2 * 9.4e9,
          "two bearings, each between the two radial stiffnesses of the NREL planet CRB (3.2e9, 9.4e9 N/m, Nejad 2016 "
          "Table IX); configuration: their mean"),
    Bound("planet*_bearing.k_z", 1e8, 1e10,
          "axial location by thrust faces or tapered rollers: a decade either side of the configuration's assumed 1e9 N/m"),
    Bound("planet*_bearing.kappa_?", 2 * 3.2e9 * 0.10**2, 2 * 9.4e9 * 0.225**2,
          "two bearings 0.20–0.45 m apart (within the 515 mm face width), radial stiffness as above"),
    Bound("carrier.mass", _carrier_disc(_WIDTHS[0]).mass, _carrier_disc(_WIDTHS[1]).mass,
          "the equivalent disc (1.70/0.60 m) with 0.15–0.60 m of steel; configuration: 0.30 m"),
    Bound("carrier.inertia_zz", _carrier_disc(_WIDTHS[0]).polar_inertia, _carrier_disc(_WIDTHS[1]).polar_inertia,
          "the same width range"),
    Bound("carrier.inertia_[xy][xy]", _carrier_disc(_WIDTHS[0]).transverse_inertia,
          _carrier_disc(_WIDTHS[1]).transverse_inertia, "the same width range"),
    Bound("carrier_support.k_[xy]", 2 * 1.1e9, 2 * 1.7e9,
          "two bearings, each between the two radial stiffnesses of the NREL carrier bearings (1.1e9, 1.7e9 N/m)"),
    Bound("carrier_support.k_z", 1.5e8, 1.5e9,
          "about a factor 3 either side of the NREL main bearing's 4.06e8 N/m: the main shaft's axial compliance in "
          "series lowers it, a stiffer locating bearing raises it"),
    Bound("carrier_support.kappa_?", 2 * 1.1e9 * 0.30**2, 2 * 1.7e9 * 0.75**2,
          "two bearings 0.6–1.5 m apart, radial stiffness as above"),
    Bound("sun.mass", _sun_blank(_SUN_PITCH - 1.25 * 0.023).mass, _sun_blank(_SUN_PITCH + 0.023).mass,
          "the sun's blank from the shaft to its root circle (teeth counted as nothing) or its tip circle (as solid)"),
    Bound("shaft_support6.k_z", 1.5e8, 1.5e9, "as the carrier's axial support (NREL INP-B, 4.06e8 N/m)"),
    Bound("shaft_support6.k_[xy]", 7.7e9, 3.08e10,
          "a factor 2 either side of NREL INP-B's 1.54e10 N/m (the next stage's bearing and housing are not published)"),
]


def masta_targets() -> CalibrationTargets:
    """The MASTA column as unlabelled targets (orders 1–10) and the study's free parameters."""
    targets = tuple(FrequencyTarget(f, name=f"order {k + 1}") for k, f in enumerate(MASTA_HZ))
    free = tuple(FreeParameter(b.name, b.lower, b.upper) for b in FREE)
    return CalibrationTargets(targets, free, IDENTIFIABILITY_TOLERANCE)


def _rounding_norm() -> float:
    """‖ε‖₂ of the relative rounding errors of Table 3: uniform in ±0.5 Hz, standard deviation 0.5/√3 Hz."""
    return float(np.linalg.norm([0.5 / math.sqrt(3) / f for f in MASTA_HZ]))


def _distinct_frequencies(model: Model, values: Mapping[str, float] | None, count: int) -> list[float]:
    """The ``count`` lowest distinct natural frequencies [Hz] (what the targets pair with) at the parameter values."""
    return [c.frequency_hz for c in mode_clusters(modal_analysis(model, values))[:count]]


def _rms(frequencies: list[float]) -> float:
    return float(np.sqrt(np.mean([((f - t) / t) ** 2 for f, t in zip(frequencies, MASTA_HZ)])))


def run(out: Path, quick: bool = False) -> StudyReport:
    """Calibrate the rigid-ring stage (and, unless ``quick``, the flexible one); write the data and the summary."""
    start = time.perf_counter()
    contents = masta_targets()
    config = "five_mw"
    rigid = build_stage_model(config, ring="rigid")
    reports = {"rigid": run_calibration(config, contents, built=rigid)}
    columns = {"uncalibrated_rigid_hz": _distinct_frequencies(rigid[1], None, len(MASTA_HZ)),
               "calibrated_rigid_hz": [t.model_hz for t in reports["rigid"].targets]}
    if not quick:
        flexible = build_stage_model(config, ring="flexible")
        columns["flexible_at_rigid_calibration_hz"] = _distinct_frequencies(flexible[1], reports["rigid"].values,
                                                                            len(MASTA_HZ))
        reports["flexible"] = run_calibration(config, contents, built=flexible)
        columns["calibrated_flexible_hz"] = [t.model_hz for t in reports["flexible"].targets]
    header = ["order", "masta_hz", *columns, "calibrated_rigid_type"]
    rows = [[k + 1, MASTA_HZ[k], *(f"{c[k]:.4f}" for c in columns.values()), reports["rigid"].targets[k].model_label]
            for k in range(len(MASTA_HZ))]
    files = [write_csv_atomic(out / "calibration.csv", header, rows),
             write_json_atomic(out / "calibration.json", {ring: r.to_dict() for ring, r in reports.items()}),
             write_text_atomic(out / "targets.toml", format_targets(contents))]
    summary = _summary(reports, columns)
    files.append(write_text_atomic(out / "calibration.md", summary + "\n"))
    numbers = {"rms_residual": {ring: r.rms_residual for ring, r in reports.items()},
               "max_residual": {ring: r.max_residual for ring, r in reports.items()},
               "uncalibrated_rms_residual": _rms(columns["uncalibrated_rigid_hz"]),
               "unidentifiable": {ring: r.unidentifiable for ring, r in reports.items()},
               "values": {ring: r.values for ring, r in reports.items()}, "frequencies_hz": columns}
    if "flexible_at_rigid_calibration_hz" in columns:
        numbers["flexible_at_rigid_calibration_rms_residual"] = _rms(columns["flexible_at_rigid_calibration_hz"])
    return StudyReport("calibration", summary, files, numbers, time.perf_counter() - start)


def _summary(reports: dict[str, CalibrationReport], columns: dict[str, list[float]]) -> str:
    rigid = reports["rigid"]
    before = _rms(columns["uncalibrated_rigid_hz"])
    top = rigid.singular_values[0]
    lines = [
        "# Calibration of the 5-MW stage to the MASTA column of seed Table 3",
        "",
        "**A calibration, not a validation**: the stage's unpublished masses, inertias and bearing stiffnesses are fitted,",
        "within the physical bounds below, to MASTA's ten natural frequencies. The uncalibrated configuration stays the",
        "default; the calibrated values are parameter values in calibration.json.",
        "",
        f"Rigid ring: rms relative residual {100 * before:.2f} % before, {100 * rigid.rms_residual:.2f} % after"
        f" (largest {100 * rigid.max_residual:.2f} %, {_worst(rigid)}); {'converged' if rigid.converged else 'NOT converged'}"
        f" in {rigid.evaluations} evaluations, {rigid.seconds:.1f} s.",
        f"Identifiability threshold τ = {rigid.identifiability_tolerance:g} of the largest singular value ({top:.3g}): the"
        f" rounding of Table 3 to 1 Hz (relative error norm {_rounding_norm():.4f}) moves a combination with σ = τσ₁ by"
        f" {_rounding_norm() / (rigid.identifiability_tolerance * top):.2f} e-folds (the study's limit: {ROUNDING_SHIFT}).",
        f"Fitted {len(rigid.parameters) - len(rigid.unidentifiable)} of {len(rigid.parameters)} free parameters; not"
        f" identifiable from these ten frequencies, held at the configuration's values: {', '.join(rigid.unidentifiable) or 'none'}.",
    ]
    at_bounds = [f"{p.name} ({p.bound})" for p in rigid.parameters if p.bound]
    if at_bounds:
        lines.append(f"At a bound of its physical range: {', '.join(at_bounds)} — MASTA's model lies outside these bounds"
                     " there, or differs in a part this one holds fixed.")
    lines += ["", "| order | MASTA [Hz] | uncalibrated [Hz] | calibrated [Hz] | residual [%] | model's mode type |",
              "|---:|---:|---:|---:|---:|:---|"]
    for k, t in enumerate(rigid.targets):
        lines.append(f"| {k + 1} | {t.target_hz:g} | {columns['uncalibrated_rigid_hz'][k]:.1f} | {t.model_hz:.1f} |"
                     f" {100 * t.residual:+.2f} | {t.model_label} |")
    lines += ["", "| free parameter | bounds | configuration | calibrated | ratio | status | reason for the bounds |",
              "|:---|:---|---:|---:|---:|:---|:---|"]
    for p, bound in zip(rigid.parameters, FREE):
        status = ("fitted" if p.identifiable else "not identifiable") + (f", at {p.bound} bound" if p.bound else "")
        lines.append(f"| {p.name} [{p.unit}] | [{p.lower:.4g}, {p.upper:.4g}] | {p.start:.4g} | {p.value:.4g} |"
                     f" {p.ratio:.3f} | {status} | {bound.reason} |")
    if "flexible" in reports:
        lines += ["", _flexible_verdict(reports, columns)]
    else:
        lines += ["", "Quick run: the rigid ring only (the full run also calibrates the flexible-ring stage)."]
    return "\n".join(lines)


def _worst(report: CalibrationReport) -> str:
    worst = max(report.targets, key=lambda t: abs(t.residual))
    return f"{worst.name}, {worst.target_hz:g} Hz vs {worst.model_hz:.1f} Hz, a {worst.model_label} mode"


def _flexible_verdict(reports: dict[str, CalibrationReport], columns: dict[str, list[float]]) -> str:
    """Whether the flexible ring changes the calibration: its residual and its fitted values against the rigid ring's."""
    rigid, flexible = reports["rigid"], reports["flexible"]
    transfer = _rms(columns["flexible_at_rigid_calibration_hz"])
    moved = max(abs(math.log(f.value / r.value)) for f, r in zip(flexible.parameters, rigid.parameters))
    changes = abs(flexible.rms_residual - rigid.rms_residual) > 0.001 or moved > 0.05
    return (f"Flexible ring (reduced at the default cutoff): the rigid-ring calibration gives an rms residual of"
            f" {100 * transfer:.2f} % on it; calibrated on the flexible ring {100 * flexible.rms_residual:.2f} %"
            f" (rigid {100 * rigid.rms_residual:.2f} %), the fitted values differing by at most"
            f" {100 * (math.exp(moved) - 1):.1f} % from the rigid ring's. The ring's flexibility "
            + ("changes" if changes else "does not change")
            + " the picture (criterion: 0.1 percentage points of rms residual or 5 % in a fitted value).")
