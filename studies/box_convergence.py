"""Convergence of the 5-MW stage with a box ring in the ring's cutoff and basis tolerance, which sets the defaults.

The ring is reduced over the seed paper's design box (γ 1.06–1.30, Table 4's low to high supports,
:data:`studies.box_accuracy.FIVE_MW_BOX`) for several settings (cutoff of the box ring, tolerance of its basis).
Each box model is compared (:mod:`studies.box_accuracy`) at test points that are not samples of its basis —
every corner of the box and interior points of a scrambled Halton sequence — against the stage rebuilt with the
ring reduced at that very point at 2000 Hz (the point ring's converged cutoff: study reduction_convergence).
Both carry a 50 µm tangential pin error of planet 1 (seed Fig. 11's largest), so that the static mesh forces
and the load sharing depend on the ring's compliance. The cost is the basis size, the stage's coordinate count,
the build time and the step time of the compiled HHT scheme against the point model at the configuration's
nominal point (today's flexible model), timed alternately in one process (medians of ``STEP_REPEATS`` runs).

The chosen setting: among those within half of every target (frequencies 0.3 %, static mesh forces 0.1 %,
dynamic factor and load sharing 2 % of their dynamic part — half, for the points of the box not tested), the
one with the fewest stage coordinates (the step cost grows with their square: the HHT step applies a dense
inverse). The box ring's cutoff may lie below the point ring's: the static corrections carry the ring's
compliance above it, and the stage's first 30 frequencies lie below 600 Hz. The ring's stresses at the tooth
lines have no target; they are reported (the static corrections are compressed to a third of the tolerance).
"""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from components.planetary.api import configuration_path
from components.planetary.config import load_stage
from components.planetary.stage import build_stage
from components.ring.design_box import DesignBox
from components.ring.reduction import DEFAULT_BOX_TOLERANCE
from gearsym import Model
from gearsym.results import write_csv_atomic, write_text_atomic
from gearsym.simulation import Simulator
from studies.box_accuracy import (
    FIVE_MW_BOX, POINT_RING, TARGETS, BoxModel, PointAccuracy, box_model, compare, harmonic_steady_state, reference_metrics,
    worst,
)
from studies.registry import StudyReport

CONFIG = "five_mw"
#: (cutoff of the box ring [Hz], basis tolerance) of the full study; the quick study runs the chosen one only.
SETTINGS = ((800.0, 0.05), (800.0, 0.03), (800.0, 0.02), (1000.0, 0.03))
#: The cutoff this study chooses for a box ring of the 5-MW stage [Hz] (with DEFAULT_BOX_TOLERANCE).
BOX_CUTOFF = 800.0
#: The references: the ring reduced at each test point at the point ring's converged cutoff (study
#: reduction_convergence), without the configuration's design box.
REFERENCE = {**POINT_RING, "ring.cutoff": 2000.0}
#: The chosen setting must be within this fraction of every target.
SAFETY = 0.5
QUICK_SETTINGS = ((BOX_CUTOFF, DEFAULT_BOX_TOLERANCE),)
#: A 50 µm tangential pin error of planet 1 (seed Fig. 11's largest), in both models.
ERRORS = {"planet1_bearing.e_y": 5e-5}
#: Interior test points besides the corners (full, quick); quick tests the four corners of Table 4's pairs.
INTERIOR_POINTS = (4, 1)
STEP_REPEATS = 5


def accuracy_points(box: Mapping[str, tuple[float, float]], quick: bool) -> list[dict[str, float]]:
    """Every corner of ``box`` and interior points (quick: the corners with K_a at the end K_t is at, Table 4's pairs)."""
    design = DesignBox(dict(box))
    points = design.test_points(INTERIOR_POINTS[quick])
    if not quick:
        return points
    corners, interior = points[: 2**design.dimension], points[2**design.dimension:]
    ends = [(n, box[n]) for n in ("ring.support_transverse", "ring.support_axial") if n in box]
    paired = [c for c in corners if len({lower == c[n] for n, (lower, _) in ends}) <= 1]
    return paired + interior


def step_seconds(models: Sequence[Model], period: float, repeats: int = STEP_REPEATS) -> list[float]:
    """Median seconds of one HHT step (1024 per mesh period, one period per run) of each model, timed alternately."""
    simulators = [Simulator(model, "hht") for model in models]
    times = [[] for _ in models]
    for _ in range(repeats):
        for simulator, samples in zip(simulators, times):
            response = simulator.run(period, step=period / 1024)
            samples.append(response.run_seconds / round(period / response.step))
    return [float(np.median(t)) for t in times]


def convergence(settings: Sequence[tuple[float, float]], points: Sequence[Mapping[str, float]], quick: bool,
                config: str | Path | None = None, box: Mapping[str, tuple[float, float]] = FIVE_MW_BOX,
                overrides: Mapping[str, Any] | None = None) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """(one row per setting: sizes, seconds, worst errors, step ratio; one row per setting and point: its errors)."""
    path = configuration_path(config or CONFIG)
    steady = harmonic_steady_state()
    start = time.perf_counter()
    reference = {**REFERENCE, **dict(overrides or {})}
    references = reference_metrics(path, points, overrides=reference, errors=ERRORS, steady_state=steady)
    reference_seconds = time.perf_counter() - start
    nominal = build_stage(load_stage(path, reference))
    nominal_model = nominal.system.assemble()
    period = 1.0 / nominal.mesh_frequency()
    rows, details = [], []
    for cutoff, tolerance in settings:
        boxed: BoxModel = box_model(path, box, overrides={**dict(overrides or {}), "ring.cutoff": cutoff,
                                                          "ring.basis_tolerance": tolerance})
        compared: list[PointAccuracy] = compare(boxed, points, references, errors=ERRORS, steady_state=steady)
        box_step, nominal_step = step_seconds([boxed.model, nominal_model], period)
        rows.append({
            "cutoff_hz": cutoff, "tolerance": tolerance, "correction_tolerance": boxed.stage.ring.correction_tolerance,
            "ring_coordinates": boxed.ring_coordinates, "corrections": sum(boxed.stage.ring.structure.corrections),
            "coordinates": boxed.model.size, "nominal_coordinates": nominal_model.size,
            "build_s": boxed.seconds["build"], "assemble_s": boxed.seconds["assemble"],
            "step_us": box_step * 1e6, "nominal_step_us": nominal_step * 1e6, "step_ratio": box_step / nominal_step,
            **worst(compared), "within_targets": all(p.within() for p in compared),
            "within_half_targets": all(p.within({k: SAFETY * v for k, v in TARGETS.items()}) for p in compared),
            "reference_seconds": reference_seconds,
        })
        details += [{"cutoff_hz": cutoff, "tolerance": tolerance, **p.row()}
                    for p in compared]
    return rows, details


def chosen(rows: Sequence[Mapping[str, Any]]) -> Mapping[str, Any] | None:
    """The setting within half of every target with the fewest stage coordinates (None if none is)."""
    met = [r for r in rows if r["within_half_targets"]]
    return min(met, key=lambda r: (r["coordinates"], -r["tolerance"])) if met else None


def _table(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    lines = ["| cutoff [Hz] | tolerance (corrections) | ring coords (corrections) | stage coords | build + assembly [s] | step [µs] (ratio) | "
             "freq. | static force | static stress | dyn. stress | DF/LS (of dynamic part) | within (½) |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:---|"]
    for r in rows:
        dynamic = max(v for k, v in r.items() if k.startswith(("dynamic_factor_", "load_sharing_")))
        lines.append(f"| {r['cutoff_hz']:.0f} | {r['tolerance']:g} ({r['correction_tolerance']:.2g}) | {r['ring_coordinates']} "
                     f"({r['corrections']}) | {r['coordinates']} | "
                     f"{r['build_s']:.0f} + {r['assemble_s']:.0f} | {r['step_us']:.0f} ({r['step_ratio']:.2f}) | "
                     f"{r['frequency_error']:.2e} | {r['static_force_error']:.2e} | {r['static_stress_error']:.2e} | "
                     f"{r['dynamic_stress_error']:.2e} | {dynamic:.2e} | {'yes' if r['within_targets'] else 'no'} "
                     f"({'yes' if r['within_half_targets'] else 'no'}) |")
    return lines


def run(out: Path, quick: bool = False) -> StudyReport:
    """Tabulate the convergence (``quick``: the chosen setting at five points) and write ``box_convergence.csv/.md``."""
    start = time.perf_counter()
    points = accuracy_points(FIVE_MW_BOX, quick)
    rows, details = convergence(QUICK_SETTINGS if quick else SETTINGS, points, quick)
    files = [write_csv_atomic(out / "box_convergence.csv", list(rows[0]), ([r[k] for k in rows[0]] for r in rows)),
             write_csv_atomic(out / "box_convergence_points.csv", list(details[0]),
                              ([r[k] for k in details[0]] for r in details))]
    best = chosen(rows)
    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
    md = ["# Box ring of the 5-MW stage: convergence in cutoff and tolerance", "",
          f"Box: {', '.join(f'{k} {lo:g}–{hi:g}' for k, (lo, hi) in FIVE_MW_BOX.items())}; {len(points)} test points "
          f"(corners and interior), references: rings reduced at each point at 2000 Hz; steady states by harmonic balance; pin error "
          f"{ERRORS}; targets {TARGETS}. Errors are the worst over the test points; the step ratio is against the "
          f"point model at the nominal point ({rows[0]['nominal_coordinates']} coordinates), medians of "
          f"{STEP_REPEATS} alternating runs on {machine}.", "", *_table(rows), ""]
    if best is None:
        md.append(f"No setting is within {SAFETY:g} of every target.")
    else:
        md.append(f"Chosen: cutoff {best['cutoff_hz']:.0f} Hz, tolerance {best['tolerance']:g} — {best['ring_coordinates']} "
                  f"ring coordinates, {best['coordinates']} in the stage, step cost {best['step_ratio']:.2f}× the point model's.")
    summary = "\n".join(md)
    files.append(write_text_atomic(out / "box_convergence.md", summary + "\n"))
    return StudyReport("box_convergence", summary, files, {"rows": rows, "points": details, "chosen": best},
                       time.perf_counter() - start)
