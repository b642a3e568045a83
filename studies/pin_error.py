"""Seed Fig. 11: one planet's pin misalignment from 0 to 0.05 mm, radial, tangential and axial, rigid and flexible ring.

The pin of planet 1 is offset in the carrier frame at that planet, along the radius (``planet1_bearing.e_x``),
the tangent (``.e_y``) or the axis (``.e_z``) [m] (:class:`components.bearing.Bearing`: at rest the planet's
centre and its pin are e apart). A pin error does not change the ring's reduced basis, so each ring model is
compiled once and the errors are swept as its parameter values (:func:`error_sweep`, over processes). Fig. 11a
is the maximum load-sharing coefficient against the misalignment; Figs. 11b and 11c are the dynamic
load-sharing coefficient max_i L_i(t) over the record for the tangential misalignments, rigid and flexible ring.

The paper's claims (seed §4, Fig. 11; Conclusions 3): misalignment raises the load-sharing coefficient in all
three directions, from 1.03 to 1.10 / 1.12 / 1.046 (radial / tangential / axial) with the rigid ring and from
1.015 to 1.05 / 1.065 / 1.02 with the flexible ring; the tangential misalignment has the largest effect; the
flexible ring shares the load better; with growing tangential misalignment the dynamic coefficient grows and
its amplitude increases. What our model does, and why, is in the summary the study writes.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gearsym import ModelError
from gearsym.results import write_csv_atomic, write_json_atomic, write_text_atomic
from studies.registry import StudyReport
from studies.report_text import direction, partial_verdict, percent_change, relation, verdict
from studies.sweep import Executor, StageCase, prepared_model, single_threaded_blas
from studies.thickness import (CONFIG, FULL_RUN, QUICK_RUN, LoadSharingTask, evaluate_tasks, history_peak_to_peak,
                              model_counts)

RINGS = ("rigid", "flexible")
#: Direction of the pin misalignment of planet 1 → model parameter [m].
DIRECTIONS = {"radial": "planet1_bearing.e_x", "tangential": "planet1_bearing.e_y", "axial": "planet1_bearing.e_z"}
#: Seed §4 (text of Fig. 11a): load-sharing coefficient at 0 and at 0.05 mm misalignment, per ring and direction.
PAPER = {
    "rigid": {"radial": (1.03, 1.10), "tangential": (1.03, 1.12), "axial": (1.03, 1.046)},
    "flexible": {"radial": (1.015, 1.05), "tangential": (1.015, 1.065), "axial": (1.015, 1.02)},
}
MISALIGNMENTS_FULL = tuple(float(e) for e in np.round(np.linspace(0.0, 5e-5, 11), 12))
MISALIGNMENTS_QUICK = (0.0, 2.5e-5, 5e-5)
#: Tangential misalignments whose time histories are drawn (Figs. 11b, c) at full resolution (quick: all).
HISTORIES_FULL = (0.0, 1e-5, 2e-5, 3e-5, 4e-5, 5e-5)


def error_sweep(parameters: Mapping[str, str], errors: Sequence[float], run: tuple[int, int],
                executor: Executor | None = None, description: str = "", progress: bool = True) -> list[dict[str, Any]]:
    """One row per (ring, label, error): the metrics and histories of the stage with ``parameters[label]`` = error.

    ``parameters`` maps a label (a direction, say) to a model parameter. Every ring model is one
    :class:`StageCase` whose parameter values change. Every point is checked against the (rigid-ring) model first,
    and a value equal to the parameter's configured one is dropped, so that points that are the configured stage
    (e.g. the zero pin error of every direction) run once. Flexible-ring tasks are listed first, as they take longest.
    """
    cases = {ring: StageCase(CONFIG, ring=ring, periods=run[0], steps_per_period=run[1]) for ring in RINGS}
    with single_threaded_blas():
        model = prepared_model(cases["rigid"]).model
    keys = [(ring, label, float(e)) for ring in reversed(RINGS) for label in parameters for e in errors]

    def point(label: str, error: float) -> tuple[tuple[str, float], ...]:
        try:
            model.parameter_values({parameters[label]: error})
        except ModelError as failure:
            raise ModelError(f"{description or 'error sweep'}: {parameters[label]} = {error}: {failure}") from None
        return () if error == model.parameter(parameters[label]).value else ((parameters[label], error),)

    unique: dict[tuple, LoadSharingTask] = {}
    for ring, label, error in keys:
        values = point(label, error)
        unique.setdefault((ring, values), LoadSharingTask(cases[ring], dict(values)))
    results = dict(zip(unique, evaluate_tasks(list(unique.values()), executor, description, progress)))
    return [{"ring": ring, "label": label, "parameter": parameters[label], "error_m": error,
             "periods": run[0], "steps_per_period": run[1], **results[(ring, point(label, error))]}
            for ring, label, error in keys]


def curve(rows: Sequence[Mapping[str, Any]], ring: str, label: str, key: str = "load_sharing_coefficient") -> tuple[np.ndarray, np.ndarray]:
    """(errors [m], ``key`` of each row) of one ring and label, sorted by error."""
    pts = sorted((r["error_m"], r[key]) for r in rows if r["ring"] == ring and r["label"] == label)
    return np.array([p[0] for p in pts]), np.array([p[1] for p in pts])


def row_at(rows: Sequence[Mapping[str, Any]], ring: str, label: str, error: float) -> Mapping[str, Any]:
    """The row of one ring, label and error."""
    return next(r for r in rows if r["ring"] == ring and r["label"] == label and np.isclose(r["error_m"], error, rtol=0, atol=1e-12))


def sweep_rows_csv(path: Path, rows: Sequence[Mapping[str, Any]], error_column: str) -> Path:
    """The load-sharing sweep table: one row per (ring, label, error), error in mm."""
    header = ["ring", "label", "parameter", error_column, "load_sharing_coefficient", "load_sharing_ring_planet",
              "load_sharing_sun_planet", "dynamic_factor_ring_planet", "dynamic_factor_sun_planet",
              "dynamic_load_sharing_peak_to_peak_ring_planet", "max_mesh_force_ring_planet_N",
              "static_mesh_force_ring_planet_N", "floquet_multiplier_max", "periods", "steps_per_period"]
    lines = [[r["ring"], r["label"], r["parameter"], r["error_m"] * 1e3, r["load_sharing_coefficient"],
              r["load_sharing"]["ring_planet"], r["load_sharing"]["sun_planet"], r["dynamic_factor"]["ring_planet"],
              r["dynamic_factor"]["sun_planet"], history_peak_to_peak(r), r["max_mesh_force_N"]["ring_planet"],
              r["static_mesh_force_N"]["ring_planet"], r["floquet_multiplier_max"], r["periods"], r["steps_per_period"]]
             for r in rows]
    return write_csv_atomic(path, header, lines)


def histories_csv(path: Path, rows: Sequence[Mapping[str, Any]], label: str, errors: Sequence[float], tag: str) -> Path:
    """Time histories of max_i L_i(t) and planet 1's L_1(t) (ring–planet side) per ring and error."""
    first = row_at(rows, RINGS[0], label, errors[0])
    header, columns = ["time_s"], [np.asarray(first["times_s"])]
    for ring in RINGS:
        for e in errors:
            history = np.asarray(row_at(rows, ring, label, e)["load_sharing_history"]["ring_planet"])
            name = f"{ring}_{tag}{e * 1e3:.3f}mm"
            header += [f"{name}_load_sharing_max_over_planets", f"{name}_load_sharing_planet1"]
            columns += [history.max(axis=1), history[:, 0]]
    return write_csv_atomic(path, header, (list(map(float, line)) for line in np.column_stack(columns)))


def pin_numbers(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Per ring and direction: the curve, its ends and rise; the tangential histories' mean and peak-to-peak."""
    numbers: dict[str, Any] = {}
    for ring in RINGS:
        numbers[ring] = {}
        for label in DIRECTIONS:
            e, c = curve(rows, ring, label)
            _, p2p = curve(rows, ring, label, "dynamic_peak_to_peak")
            _, mean = curve(rows, ring, label, "dynamic_mean")
            numbers[ring][label] = {"misalignment_m": e.tolist(), "load_sharing_coefficient": c.tolist(),
                                    "at_zero": float(c[0]), "at_max": float(c[-1]), "rise": float(c[-1] - c[0]),
                                    "dynamic_peak_to_peak": p2p.tolist(), "dynamic_mean": mean.tolist()}
    numbers["flexible_lower_everywhere"] = flexible_lower_everywhere(rows, DIRECTIONS)
    return numbers


def flexible_lower_everywhere(rows: Sequence[Mapping[str, Any]], labels: Sequence[str]) -> bool:
    """Whether the flexible ring's coefficient is below the rigid ring's at every label and error."""
    return all(bool(np.all(curve(rows, "flexible", label)[1] < curve(rows, "rigid", label)[1])) for label in labels)


def add_history_numbers(rows: list[dict[str, Any]]) -> None:
    """Add the peak-to-peak and the mean of each row's dynamic coefficient max_i L_i(t) (ring–planet side)."""
    for r in rows:
        r["dynamic_peak_to_peak"] = history_peak_to_peak(r)
        r["dynamic_mean"] = float(np.asarray(r["load_sharing_history"]["ring_planet"]).max(axis=1).mean())


#: "Raises the coefficient": a rise above this from 0 to 0.05 mm [-] (the paper's smallest rise is 0.005).
RISE_TOLERANCE = 1e-3
#: "Comparable" magnitudes: within this fraction of the paper's.
COMPARABLE = 0.25


def pin_error_claims(numbers: Mapping[str, Any]) -> dict[str, bool]:
    """The verdicts of seed Fig. 11's claims on :func:`pin_numbers`.

    ``raises_<direction>``: the coefficient rises by more than :data:`RISE_TOLERANCE` from 0 to the largest misalignment
    on both rings; ``tangential_largest``: the tangential rise the largest on both rings; ``flexible_lower_everywhere``:
    the flexible ring's coefficient the lower at every direction and misalignment; ``dynamic_grows`` and
    ``dynamic_amplitude_increases``: the mean and the peak-to-peak of max_i L_i(t) larger at the largest tangential
    misalignment than at 0 on both rings.
    """
    claims = {f"raises_{d}": all(numbers[ring][d]["rise"] > RISE_TOLERANCE for ring in RINGS) for d in DIRECTIONS}
    claims["tangential_largest"] = all(
        numbers[ring]["tangential"]["rise"] > max(numbers[ring][d]["rise"] for d in ("radial", "axial")) for ring in RINGS)
    claims["flexible_lower_everywhere"] = bool(numbers["flexible_lower_everywhere"])
    tangential = [numbers[ring]["tangential"] for ring in RINGS]
    claims["dynamic_grows"] = all(t["dynamic_mean"][-1] > t["dynamic_mean"][0] for t in tangential)
    claims["dynamic_amplitude_increases"] = all(t["dynamic_peak_to_peak"][-1] > t["dynamic_peak_to_peak"][0] for t in tangential)
    return claims


def _summary(numbers: Mapping[str, Any], quick: bool, run: tuple[int, int], seconds: float) -> str:
    """The study's markdown: the table, and each claim of the paper with its criterion and the verdict our numbers give.

    "Raises": a rise above :data:`RISE_TOLERANCE` on both rings. Explanations of a difference are written only when
    the numbers show that difference.
    """
    md = [
        "# Fig. 11: pin misalignment of planet 1 — radial, tangential, axial; rigid and flexible ring",
        "",
        f"5-MW stage at the rated carrier torque (4.21 MN·m), all transmission errors 0.022 mm; planet 1's pin offset from "
        f"0 to 0.05 mm in the carrier frame; periodic steady state over {run[0]} mesh period(s) of {run[1]} HHT steps"
        f"{' (quick resolution)' if quick else ''}. Coefficient = max over planets, time and both mesh sides of "
        f"N F_i / Σ F_j. Wall time {seconds:.0f} s.",
        "",
        "| ring | direction | ours at 0 mm | ours at 0.05 mm | rise | paper at 0 mm | paper at 0.05 mm | paper rise |",
        "|:---|:---|---:|---:|---:|---:|---:|---:|",
    ]
    for ring in RINGS:
        for label in DIRECTIONS:
            n, (p0, p1) = numbers[ring][label], PAPER[ring][label]
            rise = f"{n['rise']:+.4f}" if abs(n["rise"]) >= 5e-5 else f"{n['rise']:.0e}"
            md.append(f"| {ring} | {label} | {n['at_zero']:.4f} | {n['at_max']:.4f} | {rise} | {p0} | {p1} | {p1 - p0:+.3f} |")
    r, f = numbers["rigid"], numbers["flexible"]
    tr, tf = r["tangential"], f["tangential"]
    claims = pin_error_claims(numbers)
    raised = [d for d in DIRECTIONS if claims[f"raises_{d}"]]
    others = [d for d in DIRECTIONS if d not in raised]
    unchanged = [d for d in others if all(abs(numbers[ring][d]["rise"]) < RISE_TOLERANCE for ring in RINGS)]
    raises = (f"* **Misalignment raises the load-sharing coefficient** (criterion: a rise above {RISE_TOLERANCE:g} at 0.05 mm "
              f"on both rings, in each of the three directions) — {partial_verdict(len(raised), len(DIRECTIONS))}")
    if raised:
        raises += (f": {' and '.join(raised)} raise{'s' if len(raised) == 1 else ''} it (rigid "
                   + ", ".join(f"{numbers['rigid'][d]['at_zero']:.4f} → {numbers['rigid'][d]['at_max']:.4f}" for d in raised)
                   + ", flexible "
                   + ", ".join(f"{numbers['flexible'][d]['at_zero']:.4f} → {numbers['flexible'][d]['at_max']:.4f}" for d in raised)
                   + ")")
    parts = []
    if unchanged:
        parts.append(f"{' and '.join(unchanged)} {'leave' if len(unchanged) > 1 else 'leaves'} our coefficient unchanged "
                     f"(largest change {max(abs(numbers[ring][d]['rise']) for ring in RINGS for d in unchanged):.1e})")
    for d in (d for d in others if d not in unchanged):
        parts.append(f"{d} does not raise it on both rings (rise rigid {numbers['rigid'][d]['rise']:+.4f}, flexible "
                     f"{numbers['flexible'][d]['rise']:+.4f})")
    if parts:
        raises += ("; " if raised else ": ") + "; ".join(parts)
    raises += "."
    if sorted(unchanged) == ["axial", "radial"] and raised == ["tangential"]:
        raises += (" Why: the planet turns freely on its pin. A radial offset e projects onto the sun–planet and the "
                   "ring–planet lines of action as −e sin α_t and +e sin α_t (both meshes have the transverse pressure angle "
                   "α_t, the gears are unshifted), and a planet rotation that adds +r_b φ to the sun mesh adds −r_b φ to the "
                   "ring mesh: the planet turns by r_b φ = e sin α_t and neither mesh deflects. An axial offset likewise "
                   "projects with opposite signs ±e sin β_b onto the two meshes (the planet meshes the sun and the ring with "
                   "its own helix on opposite sides), and the same free rotation absorbs it. A tangential offset projects as "
                   "−e cos α_t onto both meshes, which no rotation removes, so planet 1 takes more load. In a linear model "
                   "with equal pressure angles this holds exactly; the paper's larger radial and axial effects must come from "
                   "a different definition (Zhai et al. 2016) or a model in which the planet does not turn freely, neither of "
                   "which it publishes.")
    tangential_largest = claims["tangential_largest"]
    paper_relief = PAPER["flexible"]["tangential"][1] - PAPER["flexible"]["tangential"][0]
    paper_rigid = PAPER["rigid"]["tangential"][1] - PAPER["rigid"]["tangential"][0]
    md += [
        "",
        "## The paper's claims on our data",
        "",
        raises,
        f"* **The tangential misalignment has the largest effect** (criterion: the largest rise on both rings) — "
        f"{verdict(tangential_largest)}: rises rigid {tr['rise']:+.4f} (radial {r['radial']['rise']:+.1e}, axial "
        f"{r['axial']['rise']:+.1e}); flexible {tf['rise']:+.4f} (radial {f['radial']['rise']:+.1e}, axial {f['axial']['rise']:+.1e}).",
        f"* **The flexible ring shares the load better** (criterion: its coefficient the lower at every direction and "
        f"misalignment) — {verdict(numbers['flexible_lower_everywhere'])}: the flexible ring's coefficient is "
        f"{'the lower at every misalignment' if numbers['flexible_lower_everywhere'] else 'not the lower at every misalignment'}, "
        f"and its tangential rise is {tf['rise']:.4f} against the rigid ring's {tr['rise']:.4f} ("
        + (f"{percent_change(tf['rise'], tr['rise'])}; " if tr["rise"] != 0 else "")
        + f"paper {paper_relief:.3f} against {paper_rigid:.3f}, {percent_change(paper_relief, paper_rigid)}).",
        _dynamic_claim(tr, tf, claims),
        "",
        _magnitudes(tr, tf),
    ]
    return "\n".join(md)


def _dynamic_claim(tr: Mapping[str, Any], tf: Mapping[str, Any], claims: Mapping[str, bool]) -> str:
    """The claim on the dynamic coefficient under growing tangential misalignment (both rings), from the histories."""
    grows, increases = claims["dynamic_grows"], claims["dynamic_amplitude_increases"]
    text = (f"* **With growing tangential misalignment the dynamic coefficient grows and its amplitude increases** (criterion: "
            f"the mean and the peak-to-peak of max_i L_i(t) over the record larger at 0.05 mm than at 0 on both rings) — "
            f"{partial_verdict(grows + increases, 2)}: the coefficient's mean over the record "
            f"{direction(tr['dynamic_mean'][-1] - tr['dynamic_mean'][0], 0.0, ('grows', 'falls', 'stays'))} (rigid "
            f"{tr['dynamic_mean'][0]:.4f} → {tr['dynamic_mean'][-1]:.4f}, flexible {tf['dynamic_mean'][0]:.4f} → "
            f"{tf['dynamic_mean'][-1]:.4f}); its peak-to-peak over the record goes {tr['dynamic_peak_to_peak'][0]:.4f} → "
            f"{tr['dynamic_peak_to_peak'][-1]:.4f} (rigid) and {tf['dynamic_peak_to_peak'][0]:.4f} → "
            f"{tf['dynamic_peak_to_peak'][-1]:.4f} (flexible)")
    p2p = tr["dynamic_peak_to_peak"]
    if p2p[-1] > p2p[0] and len(p2p) > 2 and p2p[1] - p2p[0] > 0.5 * (p2p[-1] - p2p[0]):
        return text + (f": it increases, as in the paper, but mostly at the first step ({p2p[1]:.4f} rigid at "
                       f"{tr['misalignment_m'][1] * 1e3:.3f} mm): without misalignment the maximum over planets switches "
                       "between planets and its envelope varies little; once planet 1 carries the most, the maximum follows "
                       "planet 1's own fluctuation, which the misalignment then enlarges only slowly (the mesh excitation is "
                       "unchanged).")
    if p2p[-1] > p2p[0]:
        return text + ": it increases, as in the paper."
    return text + (": it does not increase. Here the offset mostly shifts planet 1's static share (a constant added to "
                   "L_1), while the fluctuation is set by the mesh excitation, which the offset does not change.")


def _magnitudes(tr: Mapping[str, Any], tf: Mapping[str, Any]) -> str:
    """Our error-free coefficient and tangential rise against the paper's, with the reason only where ours differ."""
    paper = {ring: PAPER[ring]["tangential"] for ring in RINGS}
    rise = {ring: p1 - p0 for ring, (p0, p1) in paper.items()}

    def size(ours: float, theirs: float) -> str:
        if abs(ours - theirs) <= COMPARABLE * abs(theirs):
            return "comparable to the paper's"
        return f"{relation(ours, theirs, ('larger', 'smaller', 'equal'))} than the paper's"

    text = (f"Magnitudes. Our error-free coefficient is {tr['at_zero']:.4f} with the rigid ring "
            f"({relation(tr['at_zero'], paper['rigid'][0])} the paper's {paper['rigid'][0]}) and {tf['at_zero']:.4f} with the "
            f"flexible ring ({relation(tf['at_zero'], paper['flexible'][0])} its {paper['flexible'][0]}); our tangential rise is "
            f"{size(tr['rise'], rise['rigid'])} with the rigid ring ({tr['rise']:.3f} against {rise['rigid']:.3f}) and "
            f"{size(tf['rise'], rise['flexible'])} with the flexible ring ({tf['rise']:.3f} against {rise['flexible']:.3f})")
    if tf["rise"] > (1 + COMPARABLE) * rise["flexible"]:
        text += ": our flexible ring, stiff on its medium supports, relieves a misaligned planet less than the paper's does"
    return text + (". Our stage runs at the rated 4.21 MN·m, its masses, bearings and damping are our documented choices "
                   "(components/planetary/configs/five_mw.toml), the paper's are unpublished; nothing is tuned to the paper.")


def run(out: Path, quick: bool = False, executor: Executor | None = None) -> StudyReport:
    """Run Fig. 11 and write pin_error.csv, pin_error_histories.csv, pin_error.json, pin_error.png and pin_error.md."""
    from studies.sweep_figures import error_sweep_figure

    start = time.perf_counter()
    resolution = QUICK_RUN if quick else FULL_RUN
    errors = MISALIGNMENTS_QUICK if quick else MISALIGNMENTS_FULL
    histories = MISALIGNMENTS_QUICK if quick else HISTORIES_FULL
    rows = error_sweep(DIRECTIONS, errors, resolution, executor, "Fig. 11 points")
    models = model_counts(rows)
    add_history_numbers(rows)
    numbers = pin_numbers(rows)
    curves = {(ring, label): curve(rows, ring, label) for ring in RINGS for label in DIRECTIONS}
    history_data = {ring: {e: (np.asarray(row_at(rows, ring, "tangential", e)["times_s"]),
                               np.asarray(row_at(rows, ring, "tangential", e)["load_sharing_history"]["ring_planet"]).max(axis=1))
                           for e in histories} for ring in RINGS}
    paper = {(ring, label): {0.0: PAPER[ring][label][0], 5e-5: PAPER[ring][label][1]} for ring in RINGS for label in DIRECTIONS}
    files = [sweep_rows_csv(out / "pin_error.csv", rows, "misalignment_mm"),
             histories_csv(out / "pin_error_histories.csv", rows, "tangential", histories, "tangential"),
             write_json_atomic(out / "pin_error.json", {"quick": quick, **models, "numbers": numbers}),
             error_sweep_figure(curves, paper, history_data, out / "pin_error.png", figure="Fig. 11",
                                xlabel="pin misalignment of planet 1 [mm]", history_label="tangential misalignment")]
    seconds = time.perf_counter() - start
    summary = _summary(numbers, quick, resolution, seconds)
    files.append(write_text_atomic(out / "pin_error.md", summary + "\n"))
    return StudyReport("pin_error", summary, files, {"quick": quick, **models, **numbers}, time.perf_counter() - start)
