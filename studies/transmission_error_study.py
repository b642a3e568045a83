"""Seed Fig. 12: one planet's static transmission error from 0 to 0.05 mm, the others at 0.022 mm.

The amplitude of the static transmission error of planet 1's ring–planet mesh (``ring_planet1.te_amplitude``
[m]) is varied from 0 to 0.05 mm while every other mesh keeps the configured 0.022 mm (seed Table 1). The
amplitude does not change the ring's reduced basis, so each ring model is compiled once and the amplitude is
swept as its parameter value (:func:`studies.pin_error.error_sweep`, over processes). Fig. 12a is the maximum
load-sharing coefficient against the amplitude; Figs. 12b and 12c are the dynamic load-sharing coefficient
max_i L_i(t) over the record for several amplitudes, rigid and flexible ring.

The paper's claims (seed §4, Fig. 12; Conclusions 3): the coefficient is lowest when planet 1's error equals the
others' (0.022 mm) and rises on both sides — with the rigid ring from 1.20 at 0 mm to 1.03 at 0.022 mm and to
1.27 at 0.05 mm; with the flexible ring the transmission error has less effect. What our model does, and why,
is in the summary the study writes.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from gearsym.results import write_json_atomic, write_text_atomic
from studies.pin_error import RINGS, flexible_lower_everywhere, add_history_numbers, curve, error_sweep, histories_csv, row_at, sweep_rows_csv
from studies.registry import StudyReport
from studies.pin_error import PAPER as PIN_ERROR_PAPER
from studies.report_text import partial_verdict, percent_change, times, verdict
from studies.thickness import RING_PLANET_MESH_STIFFNESS
from studies.sweep import Executor, StageCase
from studies.thickness import CONFIG, FULL_RUN, QUICK_RUN, LoadSharingTask, evaluate_tasks, model_counts, owned_executor

PARAMETER = "ring_planet1.te_amplitude"
LABEL = "ring_planet1_te"
#: The amplitude of every other mesh's static transmission error [m] (seed Table 1, components/planetary/configs/five_mw.toml).
NOMINAL = 2.2e-5
#: Seed §4 (text of Fig. 12a), rigid ring: coefficient at 0, 0.022 and 0.05 mm. The flexible ring's are not given.
PAPER_RIGID = {0.0: 1.20, 2.2e-5: 1.03, 5e-5: 1.27}
AMPLITUDES_FULL = tuple(float(e) for e in np.round(np.arange(0.0, 5e-5 + 1e-12, 2e-6), 12))
AMPLITUDES_QUICK = (0.0, 1.1e-5, 2.2e-5, 3.3e-5, 5e-5)
HISTORIES_FULL = (0.0, 1e-5, 2.2e-5, 3.6e-5, 5e-5)
HISTORIES_QUICK = (0.0, 2.2e-5, 5e-5)


def te_numbers(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per ring: the curve, its minimum and where, the values at 0, 0.022 and 0.05 mm and the range (sensitivity)."""
    numbers: dict[str, Any] = {}
    for ring in RINGS:
        e, c = curve(rows, ring, LABEL)
        _, p2p = curve(rows, ring, LABEL, "dynamic_peak_to_peak")
        k = int(np.argmin(c))
        numbers[ring] = {
            "amplitude_m": e.tolist(), "load_sharing_coefficient": c.tolist(), "dynamic_peak_to_peak": p2p.tolist(),
            "minimum": float(c[k]), "minimum_at_m": float(e[k]),
            "at_zero": float(c[0]), "at_nominal": float(row_at(rows, ring, LABEL, NOMINAL)["load_sharing_coefficient"]),
            "at_max": float(c[-1]), "range": float(c.max() - c.min()),
            "rise_below": float(c[0] - c[k]), "rise_above": float(c[-1] - c[k]),
            "falls_then_rises": bool(np.all(np.diff(c[:k + 1]) < 0) and np.all(np.diff(c[k:]) > 0)),
        }
    numbers["flexible_lower_everywhere"] = flexible_lower_everywhere(rows, [LABEL])
    return numbers


def static_references(mismatch: float, run: tuple[int, int], executor: Executor | None) -> dict[str, float]:
    """Rigid ring: the coefficient with planet 1's ring mesh error as a static offset (``te_mean``) of ``mismatch`` [m]
    and with a tangential pin offset of the same size, beside the error-free stage — what the V's depth compares to."""
    case = StageCase(CONFIG, ring="rigid", periods=run[0], steps_per_period=run[1])
    points = {"configured": {}, "static_offset": {"ring_planet1.te_mean": mismatch}, "tangential_pin": {"planet1_bearing.e_y": mismatch}}
    results = evaluate_tasks([LoadSharingTask(case, v) for v in points.values()], executor, "Fig. 12 references", False)
    return {name: r["load_sharing_coefficient"] for name, r in zip(points, results)}


def transmission_error_claims(numbers: Mapping[str, Any]) -> dict[str, bool]:
    """The verdicts of seed Fig. 12's claims on :func:`te_numbers`.

    ``v_shaped_<ring>``: on that ring the minimum lies at the nominal 0.022 mm, the curve falling before it and rising
    after it; ``flexible_less_sensitive``: the flexible ring's range of the coefficient over the amplitudes smaller than
    the rigid ring's.
    """
    claims = {f"v_shaped_{ring}": bool(np.isclose(numbers[ring]["minimum_at_m"], NOMINAL, rtol=0, atol=1e-12)
                                       and numbers[ring]["falls_then_rises"]) for ring in RINGS}
    claims["flexible_less_sensitive"] = numbers["flexible"]["range"] < numbers["rigid"]["range"]
    return claims


#: Two ratios "agree" within this factor (either way).
AGREEMENT_FACTOR = 2.0


def _summary(numbers: Mapping[str, Any], quick: bool, run: tuple[int, int], seconds: float) -> str:
    """The study's markdown: the table, and each claim of the paper with its criterion and the verdict our numbers give.

    "Lowest at 0.022 mm and rising on both sides": per ring, the minimum at the nominal amplitude and the curve falling
    before it and rising after it. Explanations of a difference are written only when the numbers show that difference.
    """
    r, f, ref = numbers["rigid"], numbers["flexible"], numbers["references"]
    md = [
        "# Fig. 12: static transmission error of planet 1's ring–planet mesh, the others at 0.022 mm",
        "",
        f"5-MW stage at the rated carrier torque (4.21 MN·m); the amplitude of planet 1's ring–planet static transmission "
        f"error from 0 to 0.05 mm, every other mesh at 0.022 mm; periodic steady state over {run[0]} mesh period(s) of "
        f"{run[1]} HHT steps{' (quick resolution)' if quick else ''}. Coefficient = max over planets, time and both mesh "
        f"sides of N F_i / Σ F_j. Wall time {seconds:.0f} s.",
        "",
        "| ring | ours at 0 mm | ours at 0.022 mm | ours at 0.05 mm | minimum (at) | range | paper at 0 / 0.022 / 0.05 mm |",
        "|:---|---:|---:|---:|---:|---:|:---|",
        f"| rigid | {r['at_zero']:.4f} | {r['at_nominal']:.4f} | {r['at_max']:.4f} | {r['minimum']:.4f} "
        f"({r['minimum_at_m'] * 1e3:.3f} mm) | {r['range']:.4f} | 1.20 / 1.03 / 1.27 |",
        f"| flexible | {f['at_zero']:.4f} | {f['at_nominal']:.4f} | {f['at_max']:.4f} | {f['minimum']:.4f} "
        f"({f['minimum_at_m'] * 1e3:.3f} mm) | {f['range']:.4f} | less sensitive (no numbers) |",
        "",
        "## The paper's claims on our data",
        "",
    ]
    at = {ring: numbers[ring]["minimum_at_m"] for ring in RINGS}
    claims = transmission_error_claims(numbers)
    v_shaped = [ring for ring in RINGS if claims[f"v_shaped_{ring}"]]
    rises_both_sides = any(numbers[ring]["rise_below"] > 0 and numbers[ring]["rise_above"] > 0 for ring in RINGS)
    paper = [PAPER_RIGID[a] for a in (0.0, NOMINAL, 5e-5)]
    lowest = (f"* **The coefficient is lowest at 0.022 mm and rises on both sides** (criterion: on each ring the minimum at "
              f"0.022 mm, the curve falling before and rising after it) — {partial_verdict(len(v_shaped), len(RINGS))}: the "
              f"minimum lies at {at['rigid'] * 1e3:.3f} mm (rigid) and {at['flexible'] * 1e3:.3f} mm (flexible); the rigid "
              f"ring's coefficient goes {r['at_zero']:.4f} → {r['at_nominal']:.4f} → {r['at_max']:.4f} (paper "
              f"{paper[0]:.2f} → {paper[1]:.2f} → {paper[2]:.2f}).")
    if rises_both_sides:
        lowest += (" With equal amplitudes the five ring–planet errors form the phased pattern of the planets' mesh phases "
                   "and load the planets alike; a different amplitude on one planet adds an error of amplitude |a − 0.022 mm| "
                   "to that planet alone, so the coefficient grows with the mismatch on either side (a V, since the "
                   "coefficient is a maximum).")
    less_sensitive = claims["flexible_less_sensitive"]
    sensitivity = (f"* **The flexible ring is less sensitive** (criterion: a smaller range of the coefficient over 0…0.05 mm) — "
                   f"{verdict(less_sensitive)}: the flexible ring's range is {f['range']:.4f} against the rigid ring's "
                   f"{r['range']:.4f}" + (f" ({percent_change(f['range'], r['range'])})" if r["range"] > 0 else "")
                   + f", and its coefficient is {'the lower' if numbers['flexible_lower_everywhere'] else 'not the lower'} "
                   "at every amplitude")
    sensitivity += ("; the ring's compliance adds to the meshes' in series and softens the path through which an error "
                    "loads one planet." if less_sensitive else ".")
    md += [lowest, sensitivity, "", _magnitudes(r, ref)]
    return "\n".join(md)


def _magnitudes(r: Mapping[str, Any], ref: Mapping[str, Any]) -> str:
    """The depth of our V against the paper's and its weight against a pin offset, explained only where they differ."""
    depth = r["at_max"] - r["at_nominal"]
    paper_depth = PAPER_RIGID[5e-5] - PAPER_RIGID[NOMINAL]
    if depth <= 0:
        return (f"Magnitudes. Our rigid ring's coefficient does not rise from 0.022 to 0.05 mm ({depth:+.4f}); the paper's "
                f"rises by {paper_depth:.2f}.")
    pin = ref["tangential_pin"] - ref["configured"]
    mismatch = ref["mismatch_m"]
    text = (f"Magnitudes. Our V is {times(depth, paper_depth, ('deeper', 'shallower'))} than the paper's ({depth:.4f} "
            f"against {paper_depth:.2f} from 0.022 to 0.05 mm, rigid ring).")
    if depth < paper_depth:
        text += (f" Our stage yields to one planet's mismatch: a mismatch of {mismatch * 1e3:.3f} mm (0.05 − 0.022 mm), were "
                 f"it held by one ring–planet mesh alone, would be {RING_PLANET_MESH_STIFFNESS / 1e9:.1f}e9 N/m × {mismatch * 1e6:.0f} µm "
                 f"= {RING_PLANET_MESH_STIFFNESS * mismatch / 1e3:.0f} kN against the static mesh force of "
                 f"{r['static_force_kN']:.0f} kN; as the sinusoidal error of this study it raises the rigid ring's coefficient "
                 f"by {depth:.4f}, as a static offset of planet 1's ring mesh (te_mean) by "
                 f"{ref['static_offset'] - ref['configured']:.4f}, and as a tangential pin offset of the same size by "
                 f"{pin:.4f} (rigid ring, measured here): the sun floats on its long shaft and the planet turns on its pin, "
                 "so only a small part of the mismatch becomes mesh force.")
    pin_zero, pin_max = PIN_ERROR_PAPER["rigid"]["tangential"]  # seed Fig. 11a: 0 and 0.05 mm tangential pin offset
    paper_pin = (pin_max - pin_zero) / 5e-5
    paper_ratio = (paper_depth / (5e-5 - NOMINAL)) / paper_pin
    if pin > 0:
        ratio = depth / pin
        text += (" The ratio of two such effects does not depend on the load (in a linear model both scale as 1/load): in "
                 f"our model one planet's transmission-error mismatch weighs {ratio:.1f} times a tangential pin offset of "
                 f"the same size; in the paper's (Figs. 11 and 12 together) it weighs {paper_ratio:.1f} times "
                 f"({paper_depth:.2f} over {(5e-5 - NOMINAL) * 1e3:.3f} mm against {pin_max - pin_zero:.2f} over 0.05 mm)")
        if max(ratio / paper_ratio, paper_ratio / ratio) > AGREEMENT_FACTOR:
            text += (", which is hard to reconcile with a tangential pin offset displacing both of the planet's meshes "
                     "unless the paper's transmission error enters its model differently (its definition and phasing are "
                     "not published).")
        else:
            text += ": the two models agree on it within a factor of two."
    return text + (" Its masses, bearings and damping are unpublished, ours are documented choices "
                   "(components/planetary/configs/five_mw.toml), and nothing is tuned to the paper.")


def run(out: Path, quick: bool = False, executor: Executor | None = None) -> StudyReport:
    """Run Fig. 12 and write transmission_error.csv, …_histories.csv, .json, .png and .md into ``out``."""
    from studies.sweep_figures import error_sweep_figure

    start = time.perf_counter()
    resolution = QUICK_RUN if quick else FULL_RUN
    amplitudes = AMPLITUDES_QUICK if quick else AMPLITUDES_FULL
    histories = HISTORIES_QUICK if quick else HISTORIES_FULL
    with owned_executor(executor) as pool:
        rows = error_sweep({LABEL: PARAMETER}, amplitudes, resolution, pool, "Fig. 12 points")
        references = static_references(max(amplitudes) - NOMINAL, resolution, pool)
    models = model_counts(rows)
    add_history_numbers(rows)
    numbers = te_numbers(rows)
    numbers["references"] = {"mismatch_m": max(amplitudes) - NOMINAL, **references}
    for ring in RINGS:
        numbers[ring]["static_force_kN"] = float(row_at(rows, ring, LABEL, NOMINAL)["static_mesh_force_N"]["ring_planet"] / 1e3)
    curves = {(ring, "planet 1 ring–planet TE"): curve(rows, ring, LABEL) for ring in RINGS}
    paper = {("rigid", "planet 1 ring–planet TE"): PAPER_RIGID}
    history_data = {ring: {e: (np.asarray(row_at(rows, ring, LABEL, e)["times_s"]),
                               np.asarray(row_at(rows, ring, LABEL, e)["load_sharing_history"]["ring_planet"]).max(axis=1))
                           for e in histories} for ring in RINGS}
    files = [sweep_rows_csv(out / "transmission_error.csv", rows, "te_amplitude_mm"),
             histories_csv(out / "transmission_error_histories.csv", rows, LABEL, histories, "te"),
             write_json_atomic(out / "transmission_error.json", {"quick": quick, **models, "numbers": numbers}),
             error_sweep_figure(curves, paper, history_data, out / "transmission_error.png", figure="Fig. 12",
                                xlabel="static transmission error amplitude of planet 1's ring–planet mesh [mm]",
                                history_label="planet 1 TE", marker_at=NOMINAL)]
    seconds = time.perf_counter() - start
    summary = _summary(numbers, quick, resolution, seconds)
    files.append(write_text_atomic(out / "transmission_error.md", summary + "\n"))
    return StudyReport("transmission_error", summary, files, {"quick": quick, **models, **numbers}, time.perf_counter() - start)
