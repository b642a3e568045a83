"""Seed Fig. 5: dynamic mesh forces F_rp and F_sp, dynamic factors and load sharing, rigid vs flexible ring.

Both ring models of the default 5-MW configuration are run to their periodic steady state (the flexible
ring reduced at the default cutoff) and compared. The paper reports that the flexible ring lowers the
ring–planet dynamic factor from 1.045 to 1.020 and the maximum load-sharing coefficient from 1.029 to
1.0129, while the sun–planet dynamic factor rises slightly.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from components.planetary import load
from gearsym.results import write_csv_atomic, write_json_atomic, write_text_atomic
from studies.figures import save_figure
from studies.registry import StudyReport
from studies.report_text import direction, verdict

#: Seed §4 / Fig. 5: (rigid, flexible).
PAPER = {"dynamic_factor_ring_planet": (1.045, 1.020), "load_sharing": (1.029, 1.0129)}


#: "Slightly" / "small effect": a change below this [-].
SMALL_CHANGE = 0.005


def fig5_claims(metrics: dict, tolerance: float = 0.0) -> dict[str, bool]:
    """The verdicts of seed Fig. 5's claims on ``metrics[ring]`` (``dynamic_factor``, ``load_sharing`` per mesh type).

    ``ring_planet_lowered``: the flexible ring's ring–planet dynamic factor below the rigid ring's;
    ``load_sharing_lowered``: its load-sharing coefficient (the larger of both sides) below; ``sun_planet_rises_slightly``:
    its sun–planet dynamic factor above, by less than :data:`SMALL_CHANGE`. A change counts when it exceeds
    ``tolerance`` (the accuracy of the steady state; 0: any change).
    """
    ls = {ring: max(m["load_sharing"].values()) for ring, m in metrics.items()}
    rp = {ring: m["dynamic_factor"]["ring_planet"] for ring, m in metrics.items()}
    sp_change = metrics["flexible"]["dynamic_factor"]["sun_planet"] - metrics["rigid"]["dynamic_factor"]["sun_planet"]
    return {"ring_planet_lowered": rp["flexible"] < rp["rigid"] - tolerance,
            "load_sharing_lowered": ls["flexible"] < ls["rigid"] - tolerance,
            "sun_planet_rises_slightly": tolerance < sp_change < SMALL_CHANGE}


def _summary(metrics: dict) -> str:
    """The study's markdown: ours against the paper's numbers, and each claim of the paper with the verdict ours give.

    Claims (seed §4, Fig. 5): the flexible ring lowers the ring–planet dynamic factor (1.045 → 1.020) and the
    load-sharing coefficient (1.029 → 1.0129); the sun–planet dynamic factor rises slightly. ``metrics[ring]`` holds
    ``dynamic_factor`` and ``load_sharing`` per mesh type.
    """
    ls = {ring: max(m["load_sharing"].values()) for ring, m in metrics.items()}
    rp = {ring: m["dynamic_factor"]["ring_planet"] for ring, m in metrics.items()}
    sp = {ring: m["dynamic_factor"]["sun_planet"] for ring, m in metrics.items()}
    paper_rp, paper_ls = PAPER["dynamic_factor_ring_planet"], PAPER["load_sharing"]
    md = ["# Fig. 5: rigid vs flexible ring", "",
          "| quantity | rigid (ours) | flexible (ours) | rigid (paper) | flexible (paper) |", "|:---|---:|---:|---:|---:|",
          f"| dynamic factor, ring–planet | {rp['rigid']:.4f} | {rp['flexible']:.4f} | {paper_rp[0]:.3f} | {paper_rp[1]:.3f} |",
          f"| dynamic factor, sun–planet | {sp['rigid']:.4f} | {sp['flexible']:.4f} | – | slightly higher |",
          f"| load-sharing coefficient (max of both sides) | {ls['rigid']:.4f} | {ls['flexible']:.4f} | {paper_ls[0]} | {paper_ls[1]} |",
          "", "## The paper's claims on our data", ""]
    sp_change = sp["flexible"] - sp["rigid"]
    claims = fig5_claims(metrics)
    md += [
        f"* **The flexible ring lowers the ring–planet dynamic factor** (paper {paper_rp[0]:.3f} → {paper_rp[1]:.3f}) — "
        f"{verdict(claims['ring_planet_lowered'])}: ours {rp['rigid']:.4f} → {rp['flexible']:.4f} "
        f"({rp['flexible'] - rp['rigid']:+.4f}).",
        f"* **The flexible ring lowers the load-sharing coefficient** (paper {paper_ls[0]} → {paper_ls[1]}) — "
        f"{verdict(claims['load_sharing_lowered'])}: ours {ls['rigid']:.4f} → {ls['flexible']:.4f} "
        f"({ls['flexible'] - ls['rigid']:+.4f}).",
        f"* **The sun–planet dynamic factor rises slightly with the flexible ring** (criterion: it rises, by less than "
        f"{SMALL_CHANGE}) — {verdict(claims['sun_planet_rises_slightly'])}: ours {sp['rigid']:.4f} → {sp['flexible']:.4f}, it "
        f"{direction(sp_change, 0.0, ('rises', 'falls', 'stays'))}"
        + (" slightly." if 0 < abs(sp_change) < SMALL_CHANGE else "."),
    ]
    ours_excess = max(abs(m["dynamic_factor"][k] - 1) for m in metrics.values() for k in m["dynamic_factor"])
    paper_excess = max(abs(v - 1) for v in paper_rp)
    notes = []
    if ours_excess < paper_excess:
        notes.append(f"Our dynamic factors are closer to 1 than the paper's (at most {1 + ours_excess:.4f} against "
                     f"{1 + paper_excess:.3f}): at the rated torque (4.21 MN·m; static ring–planet force "
                     f"{metrics['rigid']['static_mesh_force_N']['ring_planet'] / 1e3:.0f} kN here) the static mesh deflection "
                     "is several times the 22 µm transmission error (docs/paper-gaps.md §1), the contact-line stiffness model "
                     "is smooth, and the stage's masses, bearings and damping are our documented choices, not the paper's "
                     "(unpublished).")
    effect = max(abs(rp["flexible"] - rp["rigid"]), abs(ls["flexible"] - ls["rigid"]))
    if effect < SMALL_CHANGE:
        notes.append(f"The effect of the flexible ring is small here (at most {effect:.4f} in either number).")
    if notes:
        md += [""] + [" ".join(notes)]
    return "\n".join(md)


def _figure(runs: dict) -> object:
    """Both rings' ring–planet and sun–planet force of planet 1 and load-sharing coefficient, overlaid."""
    figure = None
    for ring, state in runs.items():
        figure = state.plot(None if figure is None else figure.axes, label=ring)
    return figure


def run(out: Path, quick: bool = False) -> StudyReport:
    """Run both ring models, write fig5.csv, fig5.json, fig5.png and fig5.md."""
    start = time.perf_counter()
    periods = 1 if quick else 4
    runs = {ring: load("five_mw", ring=ring).simulate(periods=periods) for ring in ("rigid", "flexible")}
    responses = {ring: r.response for ring, r in runs.items()}
    metrics = {ring: {"dynamic_factor": r.response.dynamic_factor, "load_sharing": r.response.load_sharing,
                      "static_mesh_force_N": r.response.static_force} for ring, r in runs.items()}
    header = ["time_s"] + [f"{ring}_{kind}_planet1_N" for ring in responses for kind in ("ring_planet", "sun_planet")] + \
             [f"{ring}_load_sharing_{kind}" for ring in responses for kind in ("ring_planet", "sun_planet")]
    columns = [responses["rigid"].times - responses["rigid"].times[0]]
    columns += [responses[ring].forces[kind][:, 0] for ring in responses for kind in ("ring_planet", "sun_planet")]
    columns += [responses[ring].load_sharing_history(kind).max(axis=1) for ring in responses for kind in ("ring_planet", "sun_planet")]
    files = [write_csv_atomic(out / "fig5.csv", header, (list(map(float, row)) for row in np.column_stack(columns))),
             write_json_atomic(out / "fig5.json", metrics),
             save_figure(_figure(runs), out / "fig5.png")]
    summary = _summary(metrics)
    files.append(write_text_atomic(out / "fig5.md", summary + "\n"))
    return StudyReport("fig5", summary, files, {"metrics": metrics}, time.perf_counter() - start)
