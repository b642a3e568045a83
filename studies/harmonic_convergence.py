"""Convergence of the harmonic-balance steady state with the number of harmonics H, which sets the default.

For the rigid and the flexible 5-MW stage, with and without planet 1's 50 µm tangential pin error, the periodic
steady state is solved by harmonic balance (:class:`components.planetary.steady_state.StageSteadyState`) for
rising H and compared with the finest H: the mesh forces (largest difference over a period relative to their
dynamic part max|F − F_static|), the dynamic factors and load-sharing coefficients. The full study also compares
each case with the landed time-domain steady state (HHT at 4096 steps per period, whose own error is ≈ 0.1 % of
the dynamic part) and measures the largest Floquet multiplier against the ETD step count
(:mod:`gearsym.floquet`). The default (:data:`gearsym.periodic_steady_state.DEFAULT_HARMONICS`) is the smallest H
whose forces are within ``TOLERANCE`` of the finest in every case — a quarter of the 1 % asked against the
time-domain reference, which leaves the reference's own error room.

Why the error falls only algebraically: the contact-line stiffness wave is continuous with kinks, so its
harmonics and those of the quasi-static mesh deflection decay as 1/h²; above the mesh modes (≈ 1–3 kHz, h ≈ 60–170)
inertia adds 1/h², so the truncated tail of the response falls between H⁻¹ and H⁻³. Splitting off the
quasi-static response exactly in the time domain does not help here: its tail (∝ h⁻²) is what the dynamic
correction must cancel above the resonances, so the split's truncation error would be the larger one for H
beyond them — which is where the 1 % accuracy lies.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from components.planetary.metrics import dynamic_factor, load_sharing_coefficient
from components.planetary.response import MESH_TYPES, stage_response
from components.planetary.steady_state import StageSteadyState
from gearsym.periodic_steady_state import DEFAULT_HARMONICS, spring_forces_at
from gearsym.results import write_csv_atomic, write_json_atomic, write_text_atomic
from gearsym.simulation import Simulator
from studies.registry import StudyReport
import components.planetary as planetary

HARMONICS = (32, 64, 128, 192, 256, 384, 512)
FINEST = 1024
QUICK_HARMONICS = (32, 64, 128, 256)
QUICK_FINEST = 512
#: Force error against the finest H (relative to the dynamic part) that the default H meets in every case.
TOLERANCE = 2.5e-3
CASES = {"no_error": {}, "pin_error": {"planet1_bearing.e_y": 5e-5}}
FLOQUET_STEPS = (16, 32, 64, 128, 256)
REFERENCE_STEPS = 4096



def _mesh_rows(stage, springs: list[str]) -> list[int]:
    """Columns of the sun–planet then ring–planet meshes among the excited springs."""
    return [springs.index(m.name) for m in stage.sun_meshes + stage.ring_meshes]


def _metrics(forces: np.ndarray, static: dict, planets: int) -> dict[str, float]:
    """K_v and LS of both mesh types from forces (instants × [sun meshes, ring meshes])."""
    out = {}
    for j, kind in enumerate(MESH_TYPES):
        part = forces[:, j * planets:(j + 1) * planets]
        out[f"dynamic_factor_{kind}"] = dynamic_factor(part, static[kind])
        out[f"load_sharing_{kind}"] = load_sharing_coefficient(part)
    return out


def case_rows(ring: str, harmonics: tuple[int, ...], finest: int, reference: bool) -> tuple[list[dict], dict]:
    """Rows per (case, H) for one ring model (forces on the finest H's instants), and the Floquet convergence."""
    loaded = planetary.load("five_mw", ring=ring)
    stage, model = loaded.stage, loaded.model
    planets = stage.spec.planets
    rows = []
    floquet = {}
    for case, values in CASES.items():
        solved = {}
        for H in (*harmonics, finest):
            steady = StageSteadyState(stage, model, H)
            start = time.perf_counter()
            response, state = steady.solve(values)
            solved[H] = (steady, response, state, time.perf_counter() - start)
        _, best_response, best, _ = solved[finest]
        columns = _mesh_rows(stage, best.response.spring_names)
        static_each = np.array([best.response.static_spring_forces[best.response.spring_names[c]] for c in columns])
        exact = best.response.spring_forces[:, columns]
        dynamic = float(np.abs(exact - static_each).max())
        exact_metrics = _metrics(exact, best_response.static_force, planets)
        time_domain = None
        if reference:
            time_domain = stage_response(stage, model, Simulator(model, "hht"), values=values, periods=1,
                                         steps_per_period=REFERENCE_STEPS, outputs_per_period=256)
            reference_forces = np.hstack([time_domain.forces[k] for k in MESH_TYPES])
            reference_dynamic = float(np.abs(reference_forces - static_each).max())
        for H in harmonics:
            steady, response, state, seconds = solved[H]
            forces = spring_forces_at(steady.steady, state, best.response.times)[:, columns]
            metrics = _metrics(forces, response.static_force, planets)
            row = {
                "ring": ring, "case": case, "harmonics": H, "samples": state.grid.samples,
                "force_error_vs_finest": float(np.abs(forces - exact).max() / dynamic),
                "dynamic_factor_error_vs_finest": max(abs(metrics[k] - exact_metrics[k]) for k in metrics if "dynamic" in k),
                "load_sharing_error_vs_finest": max(abs(metrics[k] - exact_metrics[k]) for k in metrics if "sharing" in k),
                **metrics,
                "seconds": seconds, "solve_s": state.seconds.get("solve", np.nan),
                "modes_s": state.seconds.get("modes", np.nan), "floquet_s": state.seconds.get("floquet", np.nan),
                "gmres_iterations": sum(state.iterations),
            }
            if time_domain is not None:
                sampled = spring_forces_at(steady.steady, state, time_domain.times)[:, columns]
                ours = _metrics(sampled, response.static_force, planets)
                row["force_error_vs_hht4096"] = float(np.abs(sampled - reference_forces).max() / reference_dynamic)
                row["dynamic_factor_error_vs_hht4096"] = max(abs(ours[f"dynamic_factor_{k}"] - time_domain.dynamic_factor[k])
                                                             for k in MESH_TYPES)
                row["load_sharing_error_vs_hht4096"] = max(abs(ours[f"load_sharing_{k}"] - time_domain.load_sharing[k])
                                                           for k in MESH_TYPES)
            rows.append(row)
        if not floquet:
            floquet = floquet_convergence(solved[harmonics[-1]][0], values)
    return rows, floquet


def floquet_convergence(steady: StageSteadyState, values: dict) -> dict:
    """The largest Floquet multiplier (Richardson-extrapolated ETD2) and its cost against the steps per period."""
    out = {}
    for steps in FLOQUET_STEPS:
        result = steady.steady.floquet(values, steps)
        out[steps] = {"largest": result.largest, "error_estimate": result.error, "seconds": result.seconds,
                      "columns": result.columns, "iterations": result.iterations}
    return out


def rate(rows: list[dict]) -> float:
    """Least-squares slope of log(force error vs finest) against log H over the upper half of the H list."""
    h = np.array([r["harmonics"] for r in rows], dtype=float)
    e = np.array([r["force_error_vs_finest"] for r in rows])
    upper = h >= np.median(h)
    return float(np.polyfit(np.log(h[upper]), np.log(e[upper]), 1)[0])


def chosen_harmonics(rows: list[dict], tolerance: float = TOLERANCE) -> int:
    """The smallest H whose force error vs the finest is within ``tolerance`` in every case."""
    for H in sorted({r["harmonics"] for r in rows}):
        if all(r["force_error_vs_finest"] <= tolerance for r in rows if r["harmonics"] == H):
            return H
    return max(r["harmonics"] for r in rows)


def _figure(rows: list[dict], path: Path) -> Path:
    from studies.figures import plt, save_figure

    figure, axes = plt.subplots(figsize=(6.5, 4))
    for (ring, case) in dict.fromkeys((r["ring"], r["case"]) for r in rows):
        chosen = [r for r in rows if r["ring"] == ring and r["case"] == case]
        axes.loglog([r["harmonics"] for r in chosen], [r["force_error_vs_finest"] for r in chosen], "o-",
                    label=f"{ring} ring, {case.replace('_', ' ')}")
    axes.axhline(TOLERANCE, color="k", lw=0.8, ls="--", label=f"{TOLERANCE:.2%} of the dynamic part")
    axes.set_xlabel("harmonics H [-]")
    axes.set_ylabel("max |F − F_finest| / max |F − F_static| [-]")
    axes.grid(alpha=0.3, which="both")
    axes.legend(fontsize=8)
    return save_figure(figure, path)


def run(out: Path, quick: bool = False) -> StudyReport:
    """The convergence tables (``quick``: the rigid ring, H ≤ 256 against H = 512, no time-domain reference)."""
    start = time.perf_counter()
    rings = ("rigid",) if quick else ("rigid", "flexible")
    rows, floquet = [], {}
    for ring in rings:
        ring_rows, ring_floquet = case_rows(ring, QUICK_HARMONICS if quick else HARMONICS,
                                            QUICK_FINEST if quick else FINEST, reference=not quick)
        rows += ring_rows
        floquet[ring] = ring_floquet
    keys = list(dict.fromkeys(k for r in rows for k in r))
    files = [write_csv_atomic(out / "harmonic_convergence.csv", keys, ([r.get(k, "") for k in keys] for r in rows)),
             write_json_atomic(out / "harmonic_convergence.json", {"rows": rows, "floquet": floquet}),
             _figure(rows, out / "harmonic_convergence.png")]
    chosen = chosen_harmonics(rows)
    rates = {f"{ring}/{case}": rate([r for r in rows if r["ring"] == ring and r["case"] == case])
             for ring in rings for case in CASES}
    summary = _summary(rows, floquet, chosen, rates, QUICK_FINEST if quick else FINEST)
    files.append(write_text_atomic(out / "harmonic_convergence.md", summary + "\n"))
    numbers = {"rows": rows, "floquet": floquet, "chosen_harmonics": chosen, "rates": rates,
               "default_harmonics": DEFAULT_HARMONICS}
    return StudyReport("harmonic_convergence", summary, files, numbers, time.perf_counter() - start)


def _summary(rows: list[dict], floquet: dict, chosen: int, rates: dict, finest: int) -> str:
    with_reference = any("force_error_vs_hht4096" in r for r in rows)
    header = "| ring | case | H | N | force error | K_v error | LS error |" + (" vs HHT 4096 | K_v vs HHT | LS vs HHT |" if with_reference else "") + " solve [s] | GMRES its |"
    md = ["# Harmonic balance: convergence with the number of harmonics", "", header,
          "|" + "---|" * (header.count("|") - 1)]
    for r in rows:
        cells = [r["ring"], r["case"], str(r["harmonics"]), str(r["samples"]), f"{r['force_error_vs_finest']:.2e}",
                 f"{r['dynamic_factor_error_vs_finest']:.1e}", f"{r['load_sharing_error_vs_finest']:.1e}"]
        if with_reference:
            cells += [f"{r['force_error_vs_hht4096']:.2e}", f"{r['dynamic_factor_error_vs_hht4096']:.1e}",
                      f"{r['load_sharing_error_vs_hht4096']:.1e}"]
        cells += [f"{r['solve_s']:.3f}", str(r["gmres_iterations"])]
        md.append("| " + " | ".join(cells) + " |")
    md += ["", f"Errors against H = {finest} (forces relative to their dynamic part max|F − F_static|). Fitted rates "
           "(upper half of the H list): " + ", ".join(f"{k} H^{v:.2f}" for k, v in rates.items()) + ".",
           f"Smallest H within {TOLERANCE:.2%} in every case: {chosen}; the default is {DEFAULT_HARMONICS}."]
    for ring, table in floquet.items():
        values = ", ".join(f"{s} steps: {v['largest']:.10f} ({v['seconds'] * 1e3:.0f} ms)" for s, v in table.items())
        md.append(f"Largest Floquet multiplier, {ring} ring (ETD2 + Richardson): {values}.")
    return "\n".join(md)


__all__ = ["chosen_harmonics", "case_rows", "floquet_convergence", "rate", "run"]
