"""Seed Fig. 10: the maximum load-sharing coefficient against the ring's thickness ratio γ = R1/R0.

For each support stiffness of seed Table 4 (low, medium, high; transverse/axial N/m) and each γ the 5-MW
stage runs with ``ring.gamma``, ``ring.support_transverse`` and ``ring.support_axial`` set as parameter values of
ONE model per ring type, built and compiled once (:func:`thickness_task`): the rigid ring's mass, inertia and
support springs are exact expressions of them, and the reduced flexible ring's basis is built for the design box
the 5-MW configuration declares ([ring.design]: γ 1.06–1.30, Table 4's low to high supports), with ΦᵀK(p)Φ and
ΦᵀM(p)Φ symbolic in them (:mod:`components.ring.reduction`). The ring's lowest frequencies at each point are the
reduced ring's at the point's values (:meth:`components.ring.reduction.ReducedRing.modes_at`). The points run in
parallel over processes (:func:`evaluate_tasks`); the study's JSON summary reports ``models_built`` (2).

The paper's claims (seed §4, Fig. 10; Conclusions 3): with medium and high support stiffness the
load-sharing coefficient hardly changes with γ; with low support stiffness it falls rapidly as γ grows.
The paper gives no numbers for Fig. 10. What our model does, and why, is in the summary the study writes.

This module also holds what the three sweep studies of Figs. 10–12 share: a :class:`LoadSharingTask` (a case
and its parameter values) and :func:`evaluate_tasks`, which maps tasks over an executor of
:mod:`studies.sweep` and returns the gear metrics and the load-sharing time histories of each.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from components.planetary import DEFAULT_RING_CUTOFF, DEFAULT_STEPS_PER_PERIOD, PlanetaryModel
from components.planetary.response import MESH_TYPES
from gearsym.results import write_csv_atomic, write_json_atomic, write_text_atomic
from studies.registry import StudyReport
from studies.report_text import direction, verdict
from studies.sweep import Executor, StageCase, make_executor, prepared_model, single_threaded_blas

CONFIG = "five_mw"
#: Seed Table 4: support stiffness of the ring, name → (transverse, axial) [N/m].
PAPER_SUPPORTS: dict[str, tuple[float, float]] = {"low": (6e10, 2e10), "medium": (18e10, 6e10), "high": (30e10, 10e10)}
#: Smallest γ the toothing allows: the tooth root circle (1.0792 m) must lie inside the rim, γ R0 > 1.0792 m with
#: R0 = 1.0275 m (the tip circle) gives γ > 1.0503; 1.06 keeps 10 mm of rim below the root.
GAMMA_MIN, GAMMA_MAX = 1.06, 1.30
GAMMA_FULL = tuple(float(g) for g in np.round(np.linspace(GAMMA_MIN, GAMMA_MAX, 9), 4))
GAMMA_QUICK = (1.06, 1.18, 1.30)
#: Resolution of a run: (mesh periods recorded, HHT steps per period).
#: (mesh periods, HHT steps per period): full = the simulation default; quick = coarser, still checking each claim.
FULL_RUN, QUICK_RUN = (2, DEFAULT_STEPS_PER_PERIOD), (1, 256)
#: "Hardly changes": the spread of the coefficient over γ below this (the paper's medium/high curves are flat
#: to the eye on an axis spanning tenths).
FLAT_SPREAD = 0.005


# ------------------------------------------------------------------------------ tasks over an executor
@dataclass(frozen=True)
class LoadSharingTask:
    """One run of a sweep study: a case (which model) and the parameter values to run it at."""

    case: StageCase
    values: Mapping[str, float] = field(default_factory=dict)


def ring_frequencies(prepared: PlanetaryModel, values: Mapping[str, float]) -> dict[str, float | None]:
    """The reduced ring's lowest Ritz frequency and its lowest with ≥ 2 circumferential waves [Hz] at the parameter
    ``values`` (:meth:`components.ring.reduction.ReducedRing.modes_at`; None: a rigid ring, or no such mode)."""
    if not prepared.stage.flexible_ring:
        return {"ring_first_mode_hz": None, "ring_first_bending_mode_hz": None}
    frequencies, waves = prepared.stage.ring.modes_at(values)
    bending = frequencies[waves >= 2]
    return {"ring_first_mode_hz": float(frequencies[0]),
            "ring_first_bending_mode_hz": float(bending[0]) if bending.size else None}


def evaluate_task(task: LoadSharingTask) -> dict[str, Any]:
    """The gear metrics and load-sharing histories of one task (runs in a worker process).

    The model is built (and its library compiled or loaded) once per distinct case and process, and both the
    build (the ring's reduced basis is an eigenproblem) and the run use BLAS on one thread: every executor then
    gives the same bits, and two workers on two cores do not oversubscribe them with BLAS threads.

    Returns ``load_sharing`` and ``dynamic_factor`` per mesh type, ``load_sharing_coefficient`` (the larger of
    the two sides), the static and maximum mesh forces [N], the largest Floquet multiplier, the ring's lowest
    frequencies at the task's values, ``times_s`` (from the start of the record) and ``load_sharing_history`` per mesh type
    (times × planets, L_i(t) = N F_i / Σ F_j), and ``model``: which model ran it (the case's model key), in which
    process, and whether that process loaded it from the model cache or built it (:func:`model_counts`).
    """
    case = task.case
    with single_threaded_blas():
        prepared = prepared_model(case)
        state = prepared.simulate(dict(task.values), periods=case.periods, steps_per_period=case.steps_per_period)
    response = state.response
    summary = response.summary()
    return {
        **summary,
        "load_sharing_coefficient": max(summary["load_sharing"].values()),
        "floquet_multiplier_max": response.response.info.get("floquet_multiplier_max"),
        "coordinates": prepared.model.size,
        "mesh_frequency_hz": state.mesh_frequency_hz,
        **ring_frequencies(prepared, task.values),
        "times_s": response.times - response.times[0],
        "load_sharing_history": {kind: response.load_sharing_history(kind) for kind in MESH_TYPES},
        "model": {"key": case.model_key(), "process": os.getpid(),
                  "loaded_from_cache": bool(prepared.provenance["loaded_from_cache"])},
    }


def model_counts(results: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """How many models a sweep built, from the ``model`` record of each of its results (:func:`evaluate_task`).

    ``models_built``: the distinct models (configurations) the points ran on — each built once, by one process,
    the others loading it from the model cache; ``model_instances``: over the (process, model) pairs, how many
    processes ``built`` a model and how many ``loaded_from_cache`` one (a warm cache builds none).
    """
    instances = {(r["model"]["process"], r["model"]["key"]): r["model"]["loaded_from_cache"] for r in results}
    loaded = sum(instances.values())
    return {"models_built": len({key for _, key in instances}),
            "model_instances": {"built": len(instances) - loaded, "loaded_from_cache": loaded}}


def evaluate_tasks(tasks: Sequence[LoadSharingTask], executor: Executor | None = None,
                   description: str = "", progress: bool = True) -> list[dict[str, Any]]:
    """:func:`evaluate_task` of every task, in task order, on ``executor`` (default: a process pool over all CPUs).

    Tasks of one case share that case's model in each worker; tasks of different cases build their own.
    """
    with owned_executor(executor) as pool:
        return pool.map(evaluate_task, list(tasks), description, progress=progress)


@contextmanager
def owned_executor(executor: Executor | None) -> Iterator[Executor]:
    """``executor``, or a process pool over all CPUs made (and closed) here when it is None."""
    if executor is not None:
        yield executor
        return
    with make_executor() as default:
        yield default


def history_peak_to_peak(result: Mapping[str, Any], kind: str = "ring_planet") -> float:
    """Peak-to-peak of the system's instantaneous coefficient max_i L_i(t) over the record [-]."""
    system = np.asarray(result["load_sharing_history"][kind]).max(axis=1)
    return float(system.max() - system.min())


# ------------------------------------------------------------------------------ the study
def thickness_values(gamma: float, support: str) -> dict[str, float]:
    """The ring's thickness ratio ``gamma`` and the Table 4 ``support`` stiffnesses [N/m] by their keys (the names of
    the model's parameters and of the configuration's keys alike)."""
    transverse, axial = PAPER_SUPPORTS[support]
    return {"ring.gamma": float(gamma), "ring.support_transverse": transverse, "ring.support_axial": axial}


def thickness_task(gamma: float, support: str, ring: str, run: tuple[int, int]) -> LoadSharingTask:
    """The 5-MW stage with the ring of thickness ratio ``gamma`` on the Table 4 ``support``: parameter values of the
    ring type's one model (the flexible ring's valid over its configured design box, values outside it refused)."""
    return LoadSharingTask(StageCase(CONFIG, ring=ring, periods=run[0], steps_per_period=run[1]),
                           thickness_values(gamma, support))


def thickness_sweep(gammas: Sequence[float], run: tuple[int, int], executor: Executor | None = None,
                    progress: bool = True) -> list[dict[str, Any]]:
    """Rows (support, γ, ring, metrics, the model that ran it) of every (support, γ) for the flexible and the rigid ring."""
    keys = [(support, float(g), ring) for ring in ("flexible", "rigid") for support in PAPER_SUPPORTS for g in gammas]
    tasks = [thickness_task(g, support, ring, run) for support, g, ring in keys]
    results = evaluate_tasks(tasks, executor, "Fig. 10 points", progress)
    rows = []
    for (support, gamma, ring), result in zip(keys, results):
        transverse, axial = PAPER_SUPPORTS[support]
        rows.append({"support": support, "support_transverse_N_per_m": transverse, "support_axial_N_per_m": axial,
                     "gamma": gamma, "ring": ring,
                     **{k: v for k, v in result.items() if k not in ("times_s", "load_sharing_history")}})
    return rows


def _curves(rows: Sequence[Mapping[str, Any]], ring: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """support → (γ, maximum load-sharing coefficient), sorted by γ."""
    curves = {}
    for support in PAPER_SUPPORTS:
        pts = sorted((r["gamma"], r["load_sharing_coefficient"]) for r in rows if r["support"] == support and r["ring"] == ring)
        curves[support] = (np.array([p[0] for p in pts]), np.array([p[1] for p in pts]))
    return curves


def thickness_numbers(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Per support and ring: the coefficient at the smallest and largest γ, its spread and its trend (slope)."""
    numbers: dict[str, Any] = {}
    for ring in ("flexible", "rigid"):
        numbers[ring] = {}
        for support, (g, c) in _curves(rows, ring).items():
            numbers[ring][support] = {
                "gamma": g.tolist(), "load_sharing_coefficient": c.tolist(),
                "at_gamma_min": float(c[0]), "at_gamma_max": float(c[-1]),
                "spread": float(c.max() - c.min()),
                "slope_per_unit_gamma": float(np.polyfit(g, c, 1)[0]) if len(g) > 1 else 0.0,
            }
    return numbers


def thickness_claims(numbers: Mapping[str, Any]) -> dict[str, bool]:
    """The verdicts of seed Fig. 10's claims on :func:`thickness_numbers` (the flexible ring's curves).

    ``stiff_supports_flat``: with the medium and high supports the coefficient's spread over γ is below
    :data:`FLAT_SPREAD`; ``low_support_falls_rapidly``: with the low supports it is lower at the largest γ than at the
    smallest by more than :data:`FLAT_SPREAD`.
    """
    flex = numbers["flexible"]
    return {"stiff_supports_flat": flex["medium"]["spread"] < FLAT_SPREAD and flex["high"]["spread"] < FLAT_SPREAD,
            "low_support_falls_rapidly": flex["low"]["at_gamma_min"] - flex["low"]["at_gamma_max"] > FLAT_SPREAD}


#: The mean ring–planet mesh stiffness of the 5-MW stage [N/m] (seed Table 1, components/planetary/configs/five_mw.toml).
RING_PLANET_MESH_STIFFNESS = 10.9e9
#: "Quasi-static" ring: its lowest mode at least this many times the mesh frequency.
QUASI_STATIC_RATIO = 10.0


def _summary(rows: Sequence[Mapping[str, Any]], numbers: Mapping[str, Any], quick: bool, seconds: float) -> str:
    """The study's markdown: the table, and each claim of the paper with its criterion and the verdict our numbers give.

    "Hardly changes": the spread over γ below :data:`FLAT_SPREAD`. "Falls rapidly": the coefficient at the largest γ
    lower than at the smallest by more than :data:`FLAT_SPREAD`. The explanation of a difference is written only when
    the claim is not reproduced, and each of its statements only when the numbers show it.
    """
    flex = numbers["flexible"]
    freq = {(r["support"], r["gamma"]): r["ring_first_mode_hz"] for r in rows if r["ring"] == "flexible"}
    bend = {(r["support"], r["gamma"]): r["ring_first_bending_mode_hz"] for r in rows if r["ring"] == "flexible"}
    gammas = sorted({r["gamma"] for r in rows})
    fm = rows[0]["mesh_frequency_hz"]
    g0, g1 = gammas[0], gammas[-1]
    low, med, high = (flex[s] for s in PAPER_SUPPORTS)
    md = [
        "# Fig. 10: load-sharing coefficient against the ring's thickness ratio γ = R1/R0",
        "",
        f"5-MW stage at the rated carrier torque (4.21 MN·m), reduced flexible ring (cutoff {DEFAULT_RING_CUTOFF:g} Hz) whose basis is built "
        f"once for the design box of γ and the support stiffnesses (each point a parameter value of one model per ring type); periodic steady state over {rows[0]['periods']} mesh period(s) of "
        f"{rows[0]['steps_per_period']} HHT steps"
        f"{' (quick resolution)' if quick else ''}. Coefficient = max over planets, time and both mesh sides of "
        f"N F_i / Σ F_j. γ from {g0} to {g1} (γ R0 must exceed the root radius 1.0792 m: γ ≥ 1.06). Wall time {seconds:.0f} s.",
        "",
        "| support (Table 4) | K_t / K_a [N/m] | coefficient at γ = " + f"{g0} | at γ = {g1} | spread over γ | "
        "rigid ring (same supports) | ring's first mode at γ = " + f"{g0} / {g1} [Hz] | first n ≥ 2 bending mode [Hz] |",
        "|:---|:---|---:|---:|---:|---:|---:|---:|",
    ]
    for support, (kt, ka) in PAPER_SUPPORTS.items():
        f, r = flex[support], numbers["rigid"][support]
        md.append(f"| {support} | {kt / 1e10:.0f}e10 / {ka / 1e10:.0f}e10 | {f['at_gamma_min']:.5f} | {f['at_gamma_max']:.5f} | {f['spread']:.5f} | "
                  f"{min(r['load_sharing_coefficient']):.5f}–{max(r['load_sharing_coefficient']):.5f} | "
                  f"{freq[(support, g0)]:.0f} / {freq[(support, g1)]:.0f} | {bend[(support, g0)]:.0f} / {bend[(support, g1)]:.0f} |")
    by_key = {(r["support"], r["gamma"], r["ring"]): r for r in rows}
    gap = max(abs(by_key[(s, g, "flexible")]["load_sharing_coefficient"] - by_key[(s, g, "rigid")]["load_sharing_coefficient"])
              for s, g, _ in by_key)
    bump = None
    for support in PAPER_SUPPORTS:
        rigid = [r for r in rows if r["ring"] == "rigid" and r["support"] == support]
        median = float(np.median([r["load_sharing_coefficient"] for r in rigid]))
        top = max(rigid, key=lambda r: r["load_sharing_coefficient"])
        if top["load_sharing_coefficient"] - median > 1e-3 and (bump is None or top["load_sharing_coefficient"] - median > bump["excess"]):
            bump = {"support": support, "gamma": top["gamma"], "coefficient": top["load_sharing_coefficient"],
                    "excess": top["load_sharing_coefficient"] - median, "floquet": top["floquet_multiplier_max"]}
    claims = thickness_claims(numbers)
    stiff_flat, falls_rapidly = claims["stiff_supports_flat"], claims["low_support_falls_rapidly"]
    change = low["at_gamma_max"] - low["at_gamma_min"]
    trend = direction(change, 0.0, ("rises", "falls", "stays"))
    size = " slightly" if low["spread"] < FLAT_SPREAD and trend != "stays" else ""
    as_flat = (", about as flat as on the stiffer supports" if low["spread"] <= 2 * max(med["spread"], high["spread"])
               else f", more than on the stiffer supports ({max(med['spread'], high['spread']):.4f})")
    md += [
        "",
        "The paper gives no numbers for Fig. 10, only its trends; the full table is in thickness.csv.",
        "",
        "## The paper's claims on our data",
        "",
        f"* **Medium and high support stiffness: the coefficient hardly changes with γ** (criterion: spread over γ below "
        f"{FLAT_SPREAD}) — {verdict(stiff_flat)}: it varies by {med['spread']:.4f} (medium) and {high['spread']:.4f} (high) "
        f"over γ = {g0}…{g1}.",
        f"* **Low support stiffness: the coefficient falls rapidly as γ grows** (criterion: it falls by more than "
        f"{FLAT_SPREAD} from γ = {g0} to {g1}) — {verdict(falls_rapidly)}. With the low supports ours {trend}{size}, from "
        f"{low['at_gamma_min']:.5f} to {low['at_gamma_max']:.5f} (spread {low['spread']:.4f}){as_flat}, and within {gap:.4f} "
        "of the rigid ring on the same supports at every γ.",
    ]
    if bump is not None:
        md.append(f"* The rigid ring on the {bump['support']} supports has one narrow bump, {bump['coefficient']:.5f} at "
                  f"γ = {bump['gamma']} ({bump['excess']:+.4f} over its median; largest Floquet multiplier {bump['floquet']:.4f} "
                  "per mesh period), not traced further here; it does not touch the claims, which concern the flexible ring.")
    if not falls_rapidly:
        md += ["", "Why ours differs. " + _why_gamma_matters_little(freq, bend, fm, gap, max(f["spread"] for f in flex.values()))]
    return "\n".join(md)


def _why_gamma_matters_little(freq: Mapping, bend: Mapping, fm: float, gap: float, spread: float) -> str:
    """Why the coefficient hardly depends on γ in our model, each statement only where the numbers show it."""
    lowest, highest = min(freq.values()), max(freq.values())
    text = []
    if lowest / fm >= QUASI_STATIC_RATIO:
        text.append(
            f"In our model the ring responds quasi-statically: over the whole range its lowest mode (a mode of the ring on "
            f"its support springs) lies between {lowest:.0f} and {highest:.0f} Hz and its first bending mode (n ≥ 2 waves) "
            f"between {min(bend.values()):.0f} and {max(bend.values()):.0f} Hz (table above), {lowest / fm:.0f}–"
            f"{max(bend.values()) / fm:.0f} times the mesh frequency f_m = {fm:.1f} Hz, while the stage's excitation (the "
            "contact-line stiffness wave and the 22 µm transmission errors) lives at f_m and its first few harmonics.")
    softest = PAPER_SUPPORTS["low"][0]
    text.append(
        f"Even the low support ({softest / 1e10:.0f}e10 N/m) is {softest / RING_PLANET_MESH_STIFFNESS:.1f} times stiffer than one "
        f"ring–planet mesh ({RING_PLANET_MESH_STIFFNESS / 1e9:.1f}e9 N/m), so the ring's support and rim compliance is a small part "
        "of the compliance between a planet and ground, and changing it with γ moves the coefficient by at most "
        f"{spread:.1e} on any support.")
    if gap < FLAT_SPREAD:
        text.append(
            f"The unequal sharing itself (the coefficient differs from the rigid ring's by at most {gap:.4f}) comes from the "
            "phased mesh excitations of the five planets, which the floating sun and the planets' bearings take up in "
            "nearly the same way on every ring.")
    text.append(
        "The paper's model (ring masses, support model and damping unpublished) must put the ring much closer to the "
        "excitation, or couple it more strongly, for γ to matter; we do not tune our documented masses, bearings or "
        "damping (components/planetary/configs/five_mw.toml) to reproduce it.")
    return " ".join(text)


def run(out: Path, quick: bool = False, executor: Executor | None = None) -> StudyReport:
    """Run Fig. 10 and write thickness.csv, thickness.json, thickness.png and thickness.md into ``out``."""
    from studies.sweep_figures import thickness_figure

    start = time.perf_counter()
    run_resolution = QUICK_RUN if quick else FULL_RUN
    rows = thickness_sweep(GAMMA_QUICK if quick else GAMMA_FULL, run_resolution, executor)
    models = model_counts(rows)
    for row in rows:
        row["periods"], row["steps_per_period"] = run_resolution
    numbers = thickness_numbers(rows)
    header = ["support", "support_transverse_N_per_m", "support_axial_N_per_m", "gamma_R1_over_R0", "ring",
              "load_sharing_coefficient", "load_sharing_ring_planet", "load_sharing_sun_planet",
              "dynamic_factor_ring_planet", "dynamic_factor_sun_planet", "static_mesh_force_ring_planet_N",
              "ring_first_mode_Hz", "ring_first_bending_mode_Hz", "floquet_multiplier_max", "coordinates",
              "periods", "steps_per_period"]
    lines = [[r["support"], r["support_transverse_N_per_m"], r["support_axial_N_per_m"], r["gamma"], r["ring"],
              r["load_sharing_coefficient"], r["load_sharing"]["ring_planet"], r["load_sharing"]["sun_planet"],
              r["dynamic_factor"]["ring_planet"], r["dynamic_factor"]["sun_planet"], r["static_mesh_force_N"]["ring_planet"],
              "" if r["ring_first_mode_hz"] is None else r["ring_first_mode_hz"],
              "" if r["ring_first_bending_mode_hz"] is None else r["ring_first_bending_mode_hz"],
              r["floquet_multiplier_max"], r["coordinates"], r["periods"], r["steps_per_period"]] for r in rows]
    files = [write_csv_atomic(out / "thickness.csv", header, lines),
             write_json_atomic(out / "thickness.json", {"quick": quick, **models, "numbers": numbers}),
             thickness_figure(_curves(rows, "flexible"), _curves(rows, "rigid"), PAPER_SUPPORTS, out / "thickness.png")]
    seconds = time.perf_counter() - start
    summary = _summary(rows, numbers, quick, seconds)
    files.append(write_text_atomic(out / "thickness.md", summary + "\n"))
    return StudyReport("thickness", summary, files, {"quick": quick, **models, **numbers}, time.perf_counter() - start)
