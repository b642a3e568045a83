"""Convergence of the dynamics with the cutoff of the reduced flexible ring, which sets the default.

The flexible ring enters the dynamics reduced to its modes below a cutoff plus the static correction modes
of the five mesh loads (:class:`components.ring.reduction.ReducedRing`). For rising cutoffs the periodic
steady state of the 5-MW stage is computed and compared with the finest: the mesh forces (largest difference
over a period relative to the peak force), the dynamic factors and load sharing, and the ring's maximum
von Mises stress and deformation along the tooth lines. The default cutoff
(:data:`components.planetary.DEFAULT_RING_CUTOFF`) is the smallest whose forces and stresses are within
0.5 % of the finest.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from components.planetary import DEFAULT_RING_CUTOFF, load
from gearsym.results import write_csv_atomic, write_text_atomic
from studies.registry import StudyReport

CUTOFFS = (1000.0, 2000.0, 3000.0, 5000.0, 8000.0)
QUICK_CUTOFFS = (1000.0, 2000.0, 5000.0)
TOLERANCE = 0.005


def convergence(cutoffs=CUTOFFS, config: str = "five_mw") -> list[dict]:
    """One row per cutoff: size, metrics and the differences to the finest cutoff."""
    runs = [load(config, {"ring.cutoff": c}, ring="flexible").simulate(periods=1) for c in cutoffs]
    finest = runs[-1]
    rows = []
    for cutoff, run in zip(cutoffs, runs):
        forces = np.hstack([run.response.forces[k] for k in ("sun_planet", "ring_planet")])
        reference = np.hstack([finest.response.forces[k] for k in ("sun_planet", "ring_planet")])
        stress = max(v["max_von_mises_Pa"] for v in run.fields.maxima().values())
        stress_ref = max(v["max_von_mises_Pa"] for v in finest.fields.maxima().values())
        deformation = max(v["max_deformation_m"] for v in run.fields.maxima().values())
        deformation_ref = max(v["max_deformation_m"] for v in finest.fields.maxima().values())
        rows.append({
            "cutoff_hz": cutoff,
            "coordinates": run.coordinates,
            "ring_coordinates": len(run.stage.ring.coordinates),
            "force_error": float(np.abs(forces - reference).max() / np.abs(reference).max()),
            "dynamic_factor_ring_planet": run.response.dynamic_factor["ring_planet"],
            "load_sharing_ring_planet": run.response.load_sharing["ring_planet"],
            "max_von_mises_Pa": stress,
            "stress_error": abs(stress - stress_ref) / stress_ref,
            "max_deformation_m": deformation,
            "deformation_error": abs(deformation - deformation_ref) / deformation_ref,
            "build_s": run.seconds["build"],
            "run_s": run.seconds["run"],
        })
    return rows


def converged_cutoff(rows: list[dict], tolerance: float = TOLERANCE) -> float:
    """The smallest cutoff whose force, stress and deformation errors are all within ``tolerance``."""
    for row in rows:
        if max(row["force_error"], row["stress_error"], row["deformation_error"]) <= tolerance:
            return row["cutoff_hz"]
    return rows[-1]["cutoff_hz"]


def run(out: Path, quick: bool = False) -> StudyReport:
    """Tabulate the convergence (``quick``: three cutoffs) and write ``reduction_convergence.csv/.md``."""
    start = time.perf_counter()
    rows = convergence(QUICK_CUTOFFS if quick else CUTOFFS)
    keys = list(rows[0])
    files = [write_csv_atomic(out / "reduction_convergence.csv", keys, ([r[k] for k in keys] for r in rows))]
    chosen = converged_cutoff(rows)
    md = ["# Reduced flexible ring: convergence with the cutoff", "",
          "| cutoff [Hz] | coordinates | ring coords | force error | K_v ring–planet | LS ring–planet | max σ_vM [MPa] | stress error | max |u| [µm] | deformation error |",
          "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        md.append(f"| {r['cutoff_hz']:.0f} | {r['coordinates']} | {r['ring_coordinates']} | {r['force_error']:.2e} | "
                  f"{r['dynamic_factor_ring_planet']:.5f} | {r['load_sharing_ring_planet']:.5f} | {r['max_von_mises_Pa'] / 1e6:.3f} | "
                  f"{r['stress_error']:.2e} | {r['max_deformation_m'] * 1e6:.3f} | {r['deformation_error']:.2e} |")
    md += ["", f"Errors are against the finest cutoff ({rows[-1]['cutoff_hz']:.0f} Hz). Smallest cutoff within "
           f"{TOLERANCE:.1%}: {chosen:.0f} Hz; the default is {DEFAULT_RING_CUTOFF:.0f} Hz."]
    summary = "\n".join(md)
    files.append(write_text_atomic(out / "reduction_convergence.md", summary + "\n"))
    return StudyReport("reduction_convergence", summary, files, {"rows": rows, "converged_cutoff_hz": chosen},
                       time.perf_counter() - start)
