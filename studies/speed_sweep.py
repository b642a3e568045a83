"""Study ``speed_sweep``: dynamic factor and load sharing of both mesh types against carrier speed, with a Campbell diagram.

The flexible-ring 5-MW stage (with the pin error of the error studies on planet 1, so that the planets do not share
alike) is solved by harmonic balance (:mod:`components.planetary.steady_state`) at every carrier speed of a range
that crosses the stage's main resonances (1–50 rpm; the torque held, so the power scales with the speed). The
reduced ring's basis does not depend on the speed, so one built model serves every speed (the speed is a parameter).

At every speed the Floquet multipliers are computed first (:meth:`gearsym.periodic_steady_state.PeriodicSteadyState.floquet`):
a speed with |μ|max ≥ 1 is parametrically unstable — it has no periodic steady state; it is recorded as such and
marked, not solved. A resonance is where a mesh harmonic k·f_m (f_m = Z_r|Ω_c|/2π) meets a natural frequency f_n
(the Campbell diagram's crossings, speed Ω = 2π f_n / (k Z_r)); every peak of a dynamic factor is labelled with the
crossing nearest to it (relative distance |k f_m − f_n| / f_n) and that mode's type (Lin & Parker 1999 classes,
:mod:`components.planetary.mode_types`). The natural frequencies are those at the nominal speed (the model's
gyroscopic terms, if any, change them little over the range: recorded at the lowest and highest speed too).

Writes speed_sweep.csv (one row per speed), speed_sweep.json (numbers, peaks, modes), speed_sweep.png and
speed_sweep.md (summary computed from the numbers, :mod:`studies.report_text`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.signal import find_peaks

import components.planetary as planetary
from components.planetary.response import MESH_TYPES
from components.planetary.results import save_figure
from components.planetary.steady_state import SPEED
from gearsym import AnalysisError
from gearsym.results import write_csv_atomic, write_json_atomic, write_text_atomic
from studies.registry import StudyReport
from studies.report_text import relation

SPEEDS_RPM = (1.0, 50.0)
FULL_SPEEDS = 500
QUICK_SPEEDS = 30
#: A pin error on planet 1 [m] (as in the pin-error study's range): unequal planets, a load-sharing signal.
PIN_ERROR = {"planet1_bearing.e_y": 2e-5}
#: Mesh harmonics k = 1 … this drawn and searched for crossings.
MESH_HARMONICS = 6
#: Natural frequencies drawn and searched (the lowest elastic ones).
MODES = 40
#: A peak must stand out of its surroundings by this fraction of the dynamic part max(K_v) − 1 of its curve.
PEAK_PROMINENCE = 0.02


def speed_values(rpm: float, nominal: float) -> dict[str, float]:
    """The parameter values at carrier speed ``rpm`` [rev/min] (converted to rad/s, the sense of ``nominal``)."""
    return {**PIN_ERROR, SPEED: math.copysign(rpm * 2 * math.pi / 60, nominal)}


def sweep(model: planetary.PlanetaryModel, speeds_rpm: Sequence[float]) -> list[dict[str, Any]]:
    """One row per speed: f_m, the largest Floquet multiplier, stability and (if stable) the four metrics."""
    steady = model.harmonic_steady_state(check_stability=False)
    nominal = model.model.parameter(SPEED).value
    rows = []
    for rpm in speeds_rpm:
        values = speed_values(rpm, nominal)
        start = time.perf_counter()
        multiplier = steady.steady.floquet(values).largest
        row: dict[str, Any] = {"speed_rpm": float(rpm), "mesh_frequency_hz": model.mesh_frequency(values),
                               "floquet_multiplier_max": float(multiplier), "stable": bool(multiplier < 1.0), "note": ""}
        row.update({f"{m}_{kind}": math.nan for m in ("dynamic_factor", "load_sharing") for kind in MESH_TYPES})
        if not row["stable"]:
            row["note"] = "parametrically unstable: no steady state"
        else:
            try:
                response, _ = steady.solve(values)
            except AnalysisError as error:  # recorded, not fatal: the sweep goes on
                row["note"] = str(error)
            else:
                for kind in MESH_TYPES:
                    row[f"dynamic_factor_{kind}"] = float(response.dynamic_factor[kind])
                    row[f"load_sharing_{kind}"] = float(response.load_sharing[kind])
        row["seconds"] = time.perf_counter() - start
        rows.append(row)
    return rows


def natural_modes(model: planetary.PlanetaryModel, rpm: float) -> list[dict[str, Any]]:
    """The lowest :data:`MODES` elastic modes at speed ``rpm``: frequency [Hz] and type."""
    nominal = model.model.parameter(SPEED).value
    table = model.modes(speed_values(rpm, nominal), count=MODES + 8).table()
    return [{"frequency_hz": r["frequency_hz"], "type": r["type"]} for r in table if not r["rigid"]][:MODES]


def crossings(modes: Sequence[Mapping[str, Any]], teeth: int) -> list[dict[str, Any]]:
    """Every crossing of k·f_m with a natural frequency: speed Ω = 60 f_n / (k Z_r) [rpm] within the swept range."""
    out = []
    for k in range(1, MESH_HARMONICS + 1):
        for mode in modes:
            rpm = 60 * mode["frequency_hz"] / (k * teeth)
            if SPEEDS_RPM[0] <= rpm <= SPEEDS_RPM[1]:
                out.append({"k": k, "speed_rpm": rpm, **mode})
    return out


def peaks(rows: Sequence[Mapping[str, Any]], modes: Sequence[Mapping[str, Any]], teeth: int) -> list[dict[str, Any]]:
    """The peaks of each dynamic factor over speed, each with its nearest crossing k·f_m = f_n and that mode's type."""
    speeds = np.array([r["speed_rpm"] for r in rows])
    found = []
    for kind in MESH_TYPES:
        curve = np.array([r[f"dynamic_factor_{kind}"] for r in rows])
        finite = np.where(np.isfinite(curve), curve, 1.0)
        dynamic = max(float(np.nanmax(curve)) - 1.0, 1e-12) if np.isfinite(curve).any() else 1e-12
        for i in find_peaks(finite, prominence=PEAK_PROMINENCE * dynamic)[0]:
            fm = rows[i]["mesh_frequency_hz"]
            k, mode = min(((k, m) for k in range(1, MESH_HARMONICS + 1) for m in modes),
                          key=lambda km: abs(km[0] * fm - km[1]["frequency_hz"]) / km[1]["frequency_hz"])
            found.append({"mesh_type": kind, "speed_rpm": float(speeds[i]), "dynamic_factor": float(curve[i]),
                          "k": k, "mode_frequency_hz": mode["frequency_hz"], "mode_type": mode["type"],
                          "relative_distance": abs(k * fm - mode["frequency_hz"]) / mode["frequency_hz"]})
    return found


def unstable_ranges(rows: Sequence[Mapping[str, Any]]) -> list[tuple[float, float]]:
    """(first, last) speed [rpm] of every run of consecutive unstable speeds."""
    ranges, start = [], None
    for row in list(rows) + [{"stable": True, "speed_rpm": math.nan}]:
        if not row["stable"] and start is None:
            start = row["speed_rpm"]
        if row["stable"] and start is not None:
            ranges.append((start, previous))
            start = None
        previous = row["speed_rpm"]
    return ranges


def figure(rows: Sequence[Mapping[str, Any]], modes: Sequence[Mapping[str, Any]], found: Sequence[Mapping[str, Any]],
           nominal_rpm: float, teeth: int) -> Any:
    """Dynamic factors and load sharing over speed (peaks labelled, unstable speeds shaded) above the Campbell diagram."""
    import matplotlib.pyplot as plt

    speeds = np.array([r["speed_rpm"] for r in rows])
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(9, 11), gridspec_kw={"height_ratios": [1, 1, 1.4]})
    for k, kind in enumerate(MESH_TYPES):
        axes[0].plot(speeds, [r[f"dynamic_factor_{kind}"] for r in rows], f"C{k}-", label=kind.replace("_", "–"))
        axes[1].plot(speeds, [r[f"load_sharing_{kind}"] for r in rows], f"C{k}-", label=kind.replace("_", "–"))
    for peak in found:
        axes[0].annotate(f"{peak['k']}·f_m ≈ {peak['mode_frequency_hz']:.0f} Hz\n{peak['mode_type']}",
                         (peak["speed_rpm"], peak["dynamic_factor"]), textcoords="offset points", xytext=(0, 6),
                         ha="center", fontsize=6)
    for first, last in unstable_ranges(rows):
        for a in axes:
            a.axvspan(first, last, color="red", alpha=0.2, lw=0)
    axes[0].margins(y=0.2)
    axes[0].set_ylabel("dynamic factor K_v [-]")
    axes[1].set_ylabel("load-sharing coefficient [-]")
    types = sorted({m["type"] for m in modes})
    for mode in modes:
        axes[2].axhline(mode["frequency_hz"], color=f"C{2 + types.index(mode['type'])}", lw=0.8)
    for t, name in enumerate(types):
        axes[2].plot([], [], f"C{2 + t}-", label=name)
    for k in range(1, MESH_HARMONICS + 1):
        axes[2].plot(speeds, k * np.array([r["mesh_frequency_hz"] for r in rows]), "k--", lw=0.8)
        axes[2].annotate(f"{k}·f_m", (speeds[-1], k * rows[-1]["mesh_frequency_hz"]), fontsize=7)
    top = MESH_HARMONICS * rows[-1]["mesh_frequency_hz"] * 1.05
    axes[2].set_ylim(0, top)
    axes[2].set_ylabel("frequency [Hz]")
    axes[2].set_xlabel(f"carrier speed [rpm] (nominal {nominal_rpm:.2f} rpm; Z_r = {teeth})")
    for a in axes:
        a.axvline(nominal_rpm, color="grey", ls=":", lw=0.8)
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="upper left")
    axes[0].set_title("5-MW stage, flexible ring, harmonic balance; red: parametrically unstable (|μ| ≥ 1)")
    return fig


def _summary(numbers: Mapping[str, Any], found: Sequence[Mapping[str, Any]], quick: bool) -> str:
    n = numbers
    lines = [f"# Speed sweep{' (quick)' if quick else ''}", "",
             f"{n['speeds']} carrier speeds {SPEEDS_RPM[0]:g}–{SPEEDS_RPM[1]:g} rpm, flexible ring, harmonic balance "
             f"(H = {n['harmonics']}), pin error {PIN_ERROR['planet1_bearing.e_y'] * 1e6:.0f} µm on planet 1; "
             f"{n['seconds']:.0f} s ({n['seconds_per_speed'] * 1e3:.0f} ms per speed with its Floquet check).", ""]
    if n["unstable_speeds"]:
        lines.append(f"{n['unstable_speeds']} of {n['speeds']} speeds are parametrically unstable (largest Floquet "
                     f"multiplier ≥ 1; no steady state): " + ", ".join(f"{a:.2f}–{b:.2f} rpm" for a, b in n["unstable_ranges"]) + ".")
    else:
        lines.append(f"No speed is parametrically unstable: the largest Floquet multiplier peaks at "
                     f"{n['floquet_multiplier_max']:.4f} ({n['floquet_multiplier_max_speed_rpm']:.2f} rpm).")
    if n["failed_speeds"]:
        lines.append(f"At {len(n['failed_speeds'])} stable speeds the solve failed (the reason is in the CSV's note): "
                     + ", ".join(f"{v:.2f}" for v in n["failed_speeds"]) + " rpm.")
    lines.append("")
    for kind in MESH_TYPES:
        worst = n["worst"][kind]
        label = kind.replace("_", "–")
        lines.append(f"* {label}: the highest dynamic factor {worst['dynamic_factor']:.4f} at {worst['speed_rpm']:.2f} rpm"
                     f" ({relation(worst['speed_rpm'], n['nominal_rpm'], ('above', 'below', 'at'))} the nominal "
                     f"{n['nominal_rpm']:.2f} rpm, where it is {n['nominal'][kind]['dynamic_factor']:.4f}); the highest "
                     f"load-sharing coefficient {n['worst_load_sharing'][kind]['load_sharing']:.4f} at "
                     f"{n['worst_load_sharing'][kind]['speed_rpm']:.2f} rpm.")
    lines += ["", "| mesh type | peak speed [rpm] | K_v | nearest crossing | mode [Hz] | mode type | distance |",
              "|:---|---:|---:|:---|---:|:---|---:|"]
    lines += [f"| {p['mesh_type'].replace('_', '–')} | {p['speed_rpm']:.2f} | {p['dynamic_factor']:.4f} | {p['k']}·f_m | "
              f"{p['mode_frequency_hz']:.1f} | {p['mode_type']} | {p['relative_distance']:.1%} |" for p in found]
    lines += ["", "![speed sweep](speed_sweep.png)", ""]
    return "\n".join(lines)


def _numbers(rows: Sequence[Mapping[str, Any]], nominal_rpm: float, harmonics: int, seconds: float,
             nominal_row: Mapping[str, Any]) -> dict[str, Any]:
    stable = [r for r in rows if np.isfinite(r["dynamic_factor_ring_planet"])]
    highest = max(rows, key=lambda r: r["floquet_multiplier_max"])
    return {
        "speeds": len(rows), "harmonics": harmonics, "nominal_rpm": nominal_rpm, "seconds": seconds,
        "seconds_per_speed": float(np.median([r["seconds"] for r in rows])),
        "unstable_speeds": sum(not r["stable"] for r in rows), "unstable_ranges": unstable_ranges(rows),
        "failed_speeds": [r["speed_rpm"] for r in rows if r["stable"] and r["note"]],
        "floquet_multiplier_max": highest["floquet_multiplier_max"], "floquet_multiplier_max_speed_rpm": highest["speed_rpm"],
        "worst": {k: {"speed_rpm": (w := max(stable, key=lambda r: r[f"dynamic_factor_{k}"]))["speed_rpm"],
                      "dynamic_factor": w[f"dynamic_factor_{k}"]} for k in MESH_TYPES},
        "worst_load_sharing": {k: {"speed_rpm": (w := max(stable, key=lambda r: r[f"load_sharing_{k}"]))["speed_rpm"],
                                   "load_sharing": w[f"load_sharing_{k}"]} for k in MESH_TYPES},
        "nominal": {k: {"dynamic_factor": nominal_row[f"dynamic_factor_{k}"],
                        "load_sharing": nominal_row[f"load_sharing_{k}"]} for k in MESH_TYPES},
    }


def run(out: Path, quick: bool = False) -> StudyReport:
    """The sweep (module docstring): quick 30 speeds, full 500; writes CSV, JSON, PNG and markdown into ``out``."""
    start = time.perf_counter()
    model = planetary.load("five_mw", ring="flexible")
    teeth = model.spec.gears.ring_teeth
    nominal_rpm = abs(model.model.parameter(SPEED).value) * 60 / (2 * math.pi)
    speeds = np.linspace(*SPEEDS_RPM, QUICK_SPEEDS if quick else FULL_SPEEDS)
    rows = sweep(model, speeds)
    nominal_row = sweep(model, [nominal_rpm])[0]
    modes = natural_modes(model, nominal_rpm)
    drift = {f"{rpm:g}": [m["frequency_hz"] for m in natural_modes(model, rpm)] for rpm in SPEEDS_RPM}
    found = peaks(rows, modes, teeth)
    seconds = time.perf_counter() - start
    numbers = _numbers(rows, nominal_rpm, model.harmonic_steady_state(check_stability=False).steady.grid.harmonics,
                       seconds, nominal_row)
    numbers["mode_frequency_drift_hz"] = float(np.max(np.abs(np.subtract(*drift.values()))))
    header = list(rows[0])
    files = [
        write_csv_atomic(out / "speed_sweep.csv", header, ([r[h] for h in header] for r in rows)),
        write_json_atomic(out / "speed_sweep.json", {"numbers": numbers, "peaks": found, "modes": modes,
                                                     "crossings": crossings(modes, teeth), "modes_at_range_ends_hz": drift,
                                                     "pin_error": PIN_ERROR}),
        save_figure(figure(rows, modes, found, nominal_rpm, teeth), out / "speed_sweep.png"),
    ]
    summary = _summary(numbers, found, quick)
    files.append(write_text_atomic(out / "speed_sweep.md", summary))
    return StudyReport("speed_sweep", summary, files, numbers, time.perf_counter() - start)
