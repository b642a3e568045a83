"""The printed torque: what the seed paper's 48,800 N·m implies for the 5-MW stage (docs/paper-gaps.md, §1).

The paper prints an input torque of 48,800 N·m at 11.34 rpm, which is 58 kW, not 5 MW; the default
configuration uses the rated 4.21e6 N·m. At the printed torque the static mesh deflection (F_static / k̄)
is below 1 µm, far under the 22 µm amplitude of the static transmission error, so a mesh that had to take
the error up in its own deflection would lose contact every period. This study runs what that implies:

1. both torques with loss of contact in every mesh (unilateral meshes, ``*.loss_of_contact = true``), rigid
   ring, integrated from rest in the static equilibrium with RK4 (:meth:`gearsym.simulation.Simulator.run`,
   the only scheme for the nonlinear model), with a whole number of steps per output and 128 outputs per
   mesh period;
2. the start-up transient is measured: the largest change of any mesh force from one period to the next,
   relative to the static force, falls geometrically; the transient has decayed once it stays below
   ``SETTLE_TOLERANCE``, and that time is the discard; the steady state is read from the last periods;
3. per mesh: the fraction of time out of contact (mesh deflection δ < 0) in the first period, over the
   transient and in the steady state; the dynamic factor and load-sharing coefficient; the mesh deflection's
   f_m amplitude against the transmission error's, and where the error goes (the sun's lateral whirl and
   the planets' spin on their pins at f_m);
4. the linear (bilateral) periodic steady state at the same torques (HHT, :meth:`components.planetary.PlanetaryModel.simulate`),
   which the nonlinear one must equal wherever contact is never lost.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from components.planetary import load
from components.planetary.metrics import dynamic_factor, load_sharing_coefficient
from components.planetary.response import MESH_TYPES, error_free_static_forces, mesh_names
from gearsym import AnalysisError
from gearsym.results import write_csv_atomic, write_json_atomic, write_text_atomic
from gearsym.simulation import RK4_SAFETY
from studies.registry import StudyReport
from studies.report_text import relation
from studies.ring_figures import contact_transient_figure

#: Seed §4: "the input torque is 48,800 Nm" (about +z the carrier torque is negative, see five_mw.toml).
PRINTED_TORQUE = -48_800.0
#: The default configuration's rated torque (5 MW at 11.34 rpm), for the comparison.
RATED_TORQUE = -4.2105e6
LOSS_OF_CONTACT = {"sun_planet.loss_of_contact": True, "ring_planet.loss_of_contact": True}
OUTPUTS_PER_PERIOD = 128
#: The transient has decayed when no mesh force changes by more than this (× static force) from one period to the next.
SETTLE_TOLERANCE = 1e-4
#: Periods integrated from rest, and the last ones kept as the steady state (full, quick).
PERIODS = {False: 96, True: 48}
STEADY_PERIODS = {False: 8, True: 2}


def period_changes(forces: np.ndarray, samples_per_period: int, reference: float) -> np.ndarray:
    """c_k = max over the period and the meshes of |F(t) − F(t − T)| / reference, for periods k = 1, 2, …"""
    count = forces.shape[0] // samples_per_period
    windows = forces[: count * samples_per_period].reshape(count, samples_per_period, -1)
    return np.abs(np.diff(windows, axis=0)).max(axis=(1, 2)) / reference


def settled_period(changes: np.ndarray, tolerance: float = SETTLE_TOLERANCE) -> int | None:
    """The number of whole periods of transient: every later period differs from the next by less than ``tolerance``.

    ``changes[j]`` compares period j + 1 with period j (0-based); if j* is the last above the tolerance, periods
    j* + 1, j* + 2, … agree, so the transient lasts j* + 1 periods. None if the last change is still above it.
    """
    above = np.flatnonzero(changes >= tolerance)
    if len(above) == 0:
        return 1
    if above[-1] == len(changes) - 1:
        return None
    return int(above[-1]) + 1


def decay_per_period(changes: np.ndarray, low: float = 1e-6, high: float = 1e-1) -> float:
    """The geometric decay ratio of the changes per period, fitted where they lie between ``low`` and ``high``."""
    keep = np.flatnonzero((changes > low) & (changes < high))
    if len(keep) < 3:
        return float("nan")
    slope = np.polyfit(keep, np.log(changes[keep]), 1)[0]
    return float(np.exp(slope))


def harmonic_amplitude(values: np.ndarray, samples_per_period: int, harmonic: int = 1) -> np.ndarray:
    """Amplitude of the ``harmonic``-th multiple of the period in ``values`` (times × signals), over whole periods."""
    count = (values.shape[0] // samples_per_period) * samples_per_period
    periods = count // samples_per_period
    spectrum = np.fft.rfft(values[:count] - values[:count].mean(axis=0), axis=0)
    return 2 * np.abs(spectrum[harmonic * periods]) / count


@dataclass
class ContactRun:
    """A transient from rest of the loss-of-contact model at one torque, and its steady state."""

    torque: float
    period: float
    times: np.ndarray
    forces: dict[str, np.ndarray]        # kind → times × planets [N]
    deflection: dict[str, np.ndarray]    # kind → times × planets [m]
    static_force: dict[str, float]
    static_deflection: dict[str, float]
    transmission_error: dict[str, float]
    changes: np.ndarray
    settled: int | None
    steady_periods: int
    whirl: dict[str, float]
    seconds: float
    step: float

    @property
    def per_period(self) -> int:
        return OUTPUTS_PER_PERIOD

    def window(self, kind: str, field: str = "forces", part: str = "steady") -> np.ndarray:
        """A field over the first period ("first"), the transient up to settling ("transient") or the steady state."""
        values = getattr(self, field)[kind]
        n = self.per_period
        if part == "first":
            return values[:n]
        if part == "transient":
            return values[: (self.settled or len(self.changes) + 1) * n]
        return values[-self.steady_periods * n:]

    def numbers(self) -> dict:
        """Every measured quantity as JSON-ready data."""
        out = {"torque_Nm": self.torque, "period_s": self.period, "rk4_step_s": self.step, "run_s": self.seconds,
               "settled_periods": self.settled,
               "settled_s": None if self.settled is None else self.settled * self.period,
               "decay_ratio_per_period": decay_per_period(self.changes),
               "steady_periods": self.steady_periods, "whirl_at_fm_m": dict(self.whirl)}
        ratio = out["decay_ratio_per_period"]
        out["decay_time_constant_s"] = float(-self.period / math.log(ratio)) if 0 < ratio < 1 else float("nan")
        for kind in MESH_TYPES:
            steady = self.window(kind)
            delta = self.window(kind, "deflection")
            out[kind] = {
                "static_force_N": self.static_force[kind],
                "static_deflection_m": self.static_deflection[kind],
                "transmission_error_m": self.transmission_error[kind],
                "deflection_over_error": self.static_deflection[kind] / self.transmission_error[kind],
                "out_of_contact_first_period": [float(v) for v in (self.window(kind, "deflection", "first") < 0).mean(axis=0)],
                "out_of_contact_transient": [float(v) for v in (self.window(kind, "deflection", "transient") < 0).mean(axis=0)],
                "out_of_contact_steady": [float(v) for v in (delta < 0).mean(axis=0)],
                "dynamic_factor": dynamic_factor(steady, self.static_force[kind]),
                "load_sharing": load_sharing_coefficient(steady),
                "max_force_transient_over_static": float(self.window(kind, part="transient").max() / self.static_force[kind]),
                "min_deflection_steady_m": float(delta.min()),
                "deflection_fm_amplitude_m": float(harmonic_amplitude(delta, self.per_period).max()),
                "dynamic_force_N": float(steady.max() - self.static_force[kind]),
            }
        lost = np.concatenate([(self.deflection[k] < 0).any(axis=1)[:, None] for k in MESH_TYPES], axis=1).any(axis=1)
        out["last_loss_of_contact_s"] = float(self.times[np.flatnonzero(lost)[-1]]) if lost.any() else None
        return out


def _sun_coordinates(stage) -> list[str]:
    """Names of the sun gear's coordinates in the model (the shaft node it sits on, or its own body)."""
    if stage.shaft is not None:
        return [c.name for c in stage.shaft.node_coordinates(stage.shaft.labelled_node("sun"))]
    return [c.name for c in stage.sun.coordinates]


def contact_run(torque: float, periods: int, steady_periods: int, config: str = "five_mw") -> ContactRun:
    """Integrate the rigid-ring stage with loss of contact from rest for ``periods`` mesh periods (RK4)."""
    planetary = load(config, {"operating.carrier_torque": torque, **LOSS_OF_CONTACT}, ring="rigid")
    stage, model = planetary.stage, planetary.model
    simulator = planetary.simulator("rk4")
    dynamics = simulator.dynamics()
    period = 1.0 / planetary.mesh_frequency()
    limit, _ = simulator.stability_limit(dynamics, period)
    # a whole number of RK4 steps per output, so that the outputs fall on the same phases every period
    per_output = math.ceil(period / OUTPUTS_PER_PERIOD / (RK4_SAFETY * limit))
    step = period / (OUTPUTS_PER_PERIOD * per_output)
    start = time.perf_counter()
    response = simulator.run(periods * period, step=step, output_interval=period / OUTPUTS_PER_PERIOD, period=period)
    seconds = time.perf_counter() - start
    names = list(response.spring_names)
    excitation = np.array([dynamics.excitation(t)[1] for t in response.times])
    delta_all = dynamics.static_deflection + response.displacement @ dynamics.A + excitation
    kinds = mesh_names(stage)
    columns = {kind: [names.index(n) for n in kinds[kind]] for kind in MESH_TYPES}
    forces = {kind: response.spring_forces[:, idx] for kind, idx in columns.items()}
    deflection = {kind: delta_all[:, idx] for kind, idx in columns.items()}
    static_force = error_free_static_forces(stage, model)
    static_deflection = {kind: float(np.mean(dynamics.static_deflection[idx] + dynamics.mean_offset[idx]))
                         for kind, idx in columns.items()}
    error = {kind: float(getattr(stage.spec, kind).transmission_error) for kind in MESH_TYPES}
    changes = period_changes(np.hstack([forces[k] for k in MESH_TYPES]), OUTPUTS_PER_PERIOD, max(static_force.values()))
    settled = settled_period(changes)
    # where the transmission error goes at f_m: the sun's lateral whirl and planet 1's spin times its base radius
    coordinates = response.coordinate_names
    steady = response.displacement[-steady_periods * OUTPUTS_PER_PERIOD:]
    sun = _sun_coordinates(stage)
    sun_xy = [coordinates.index(n) for n in sun if n.endswith((".x", ".y"))]
    spin = coordinates.index(f"{stage.planets[0].name}.theta_z")
    amplitudes = harmonic_amplitude(steady[:, sun_xy + [spin]], OUTPUTS_PER_PERIOD)
    whirl = {"sun_lateral_m": float(amplitudes[:2].max()),
             "planet1_spin_times_base_radius_m": float(amplitudes[2] * stage.spec.gears.planet.base_radius),
             "sun_planet_phases": [float(v) for v in stage.phases.sun] if stage.phases is not None else []}
    return ContactRun(torque, period, response.times, forces, deflection, static_force, static_deflection, error, changes,
                      settled, steady_periods, whirl, seconds, step)


def linear_periodic(torque: float, config: str = "five_mw") -> dict[str, dict[str, float]]:
    """Dynamic factor and load sharing of the bilateral (linear) periodic steady state, rigid ring, HHT."""
    result = load(config, {"operating.carrier_torque": torque}, ring="rigid").simulate(periods=1)
    return {"dynamic_factor": dict(result.response.dynamic_factor), "load_sharing": dict(result.response.load_sharing)}


def _span(values: list[float]) -> str:
    """"25–30" for a range, "25" when both ends round alike."""
    low, high = f"{min(values):.0f}", f"{max(values):.0f}"
    return low if low == high else f"{low}–{high}"


def _fractions(values: list[float]) -> str:
    return f"{_span([100 * v for v in values])} %" if max(values) > 0 else "0 %"


#: K_v "nowhere near" a separating mesh's K_v ≫ 1: below this. Two models "agree" to this (of K_v).
SEPARATING_DYNAMIC_FACTOR, AGREEMENT = 1.5, 1e-3
#: The paper's rigid-ring ring–planet dynamic factor (seed §4, Fig. 5).
PAPER_DYNAMIC_FACTOR = 1.045


def _implications(printed: dict, rated: dict, linear: dict[str, dict]) -> list[str]:
    """The bullets of "What the printed torque implies": each statement decided by the runs' numbers."""
    sp, rp = printed["sun_planet"], printed["ring_planet"]
    below = all(printed[k]["deflection_over_error"] < 1 for k in MESH_TYPES)
    rated_above = all(rated[k]["deflection_over_error"] > 1 for k in MESH_TYPES)
    out = [
        f"* **Static mesh deflection below the transmission error** — {'confirmed' if below else 'not confirmed'}: "
        f"{sp['static_deflection_m'] * 1e6:.2f} µm (sun–planet) and {rp['static_deflection_m'] * 1e6:.2f} µm (ring–planet) "
        f"against {sp['transmission_error_m'] * 1e6:.0f} µm ({100 * sp['deflection_over_error']:.1f} % and "
        f"{100 * rp['deflection_over_error']:.1f} %), from static forces of {sp['static_force_N'] / 1e3:.2f} kN "
        "(docs/paper-gaps.md §1 estimates 7.8 kN and 0.7–0.9 µm). At the rated torque the deflections are "
        f"{rated['sun_planet']['static_deflection_m'] * 1e6:.1f} and {rated['ring_planet']['static_deflection_m'] * 1e6:.1f} µm, "
        + ("above the error." if rated_above else "not both above the error.")]
    steady_lost = max(max(printed[k]["out_of_contact_steady"]) for k in MESH_TYPES)
    first_lost = max(max(printed[k]["out_of_contact_first_period"]) for k in MESH_TYPES)
    if first_lost > 0 and steady_lost == 0:
        where = "only in the start-up transient"
    elif steady_lost > 0:
        where = "in the start-up transient and in the steady state" if first_lost > 0 else "in the steady state"
    else:
        where = "nowhere"
    text = (f"* **Loss of contact** — {where}: in the first mesh period the meshes are out of contact "
            f"{_fractions(sp['out_of_contact_first_period'])} (sun–planet) and {_fractions(rp['out_of_contact_first_period'])} "
            f"(ring–planet) of the time, the forces reach {sp['max_force_transient_over_static']:.1f}× and "
            f"{rp['max_force_transient_over_static']:.1f}× the static force")
    last = printed["last_loss_of_contact_s"]
    text += f", and the last separation is at {last:.3f} s. " if last is not None else ". "
    text += ("In the steady state no mesh loses contact: the smallest mesh deflection is "
             f"{sp['min_deflection_steady_m'] * 1e6:.3f} µm (sun–planet) and {rp['min_deflection_steady_m'] * 1e6:.3f} µm (ring–planet)."
             if steady_lost == 0 else
             f"In the steady state the meshes are out of contact up to {100 * steady_lost:.1f} % of the time.")
    out.append(text)
    if steady_lost == 0 and below:
        ratios = [1 / printed[k]["deflection_over_error"] for k in MESH_TYPES]
        whirl = printed["whirl_at_fm_m"]
        out.append(
            f"* **Why the steady state keeps contact** although the error is {_span(ratios)}× the static "
            "deflection: the transmission error is a displacement the gears impose, and it loads a mesh only as far as the "
            f"members cannot follow it. At f_m = {1 / printed['period_s']:.1f} Hz, far below the mesh modes, they follow it "
            "almost freely: the planets turn on their pins (no torsional support) and the sun floats on its meshes, and the "
            "five meshes' f_m errors, phased by the mesh phasing (sun–planet γ = "
            f"{', '.join(f'{g:.2f}' for g in whirl['sun_planet_phases'])}), form the translational pattern a lateral whirl "
            f"of the sun takes up (docs/validation.md §7). Measured at f_m: the sun whirls at {whirl['sun_lateral_m'] * 1e6:.1f} µm "
            f"and planet 1 spins by {whirl['planet1_spin_times_base_radius_m'] * 1e6:.1f} µm at its base circle, while the "
            f"mesh deflection itself varies by only {sp['deflection_fm_amplitude_m'] * 1e6:.3f} µm (sun–planet) and "
            f"{rp['deflection_fm_amplitude_m'] * 1e6:.3f} µm (ring–planet) at f_m. The comparison \"static deflection < error "
            "⇒ loss of contact\" assumes a mesh between members held fixed; it holds in the transient from rest, whose "
            "initial velocities are zero, and not once the members move with the error. (The table's f_m deflection "
            "amplitude is mostly the deflection following the stiffness wave at constant force, δ ≈ F/k(t).)")
    kv = {label: max(r[k]["dynamic_factor"] for k in MESH_TYPES) for label, r in (("printed", printed), ("rated", rated))}
    text = (f"* **Dynamic factor** — {sp['dynamic_factor']:.4f} (sun–planet) and {rp['dynamic_factor']:.4f} (ring–planet) "
            f"at the printed torque against {rated['sun_planet']['dynamic_factor']:.4f} and "
            f"{rated['ring_planet']['dynamic_factor']:.4f} at the rated torque: "
            f"{relation(kv['printed'], kv['rated'], ('larger', 'smaller', 'the same'))}")
    text += (", but nowhere near the K_v ≫ 1 of a mesh that separates." if kv["printed"] < SEPARATING_DYNAMIC_FACTOR
             else ", as large as a separating mesh's.")
    torque_ratio = abs(rated["torque_Nm"] / printed["torque_Nm"])
    force_ratio = max(rated[k]["dynamic_force_N"] for k in MESH_TYPES) / max(printed[k]["dynamic_force_N"] for k in MESH_TYPES)
    if force_ratio < 0.5 * torque_ratio:
        text += (f" The dynamic force is not proportional to the torque: {sp['dynamic_force_N']:.0f} / {rp['dynamic_force_N']:.0f} N "
                 "at the printed torque, the part driven by the transmission error (torque-independent), against "
                 f"{rated['sun_planet']['dynamic_force_N']:.0f} / {rated['ring_planet']['dynamic_force_N']:.0f} N at the rated "
                 f"one ({force_ratio:.2g}× for {torque_ratio:.0f}× the torque), where the stiffness variation acting on the "
                 "static deflection dominates.")
    rp_kv = sorted((printed["ring_planet"]["dynamic_factor"], rated["ring_planet"]["dynamic_factor"]))
    if rp_kv[0] <= PAPER_DYNAMIC_FACTOR <= rp_kv[1]:
        text += (f" The paper's rigid-ring ring–planet K_v of {PAPER_DYNAMIC_FACTOR} lies between our two, so K_v alone does "
                 "not tell which torque the paper used.")
    else:
        text += (f" The paper's rigid-ring ring–planet K_v of {PAPER_DYNAMIC_FACTOR} lies "
                 f"{'above' if PAPER_DYNAMIC_FACTOR > rp_kv[1] else 'below'} both of ours.")
    out.append(text)
    agree = {label: max(abs(r[k]["dynamic_factor"] - linear[label]["dynamic_factor"][k]) for k in MESH_TYPES)
             for label, r in (("printed", printed), ("rated", rated))}
    never_lost = steady_lost == 0
    out.append(
        f"* **Check** — {'where contact is never lost in the steady state ' if never_lost else ''}the loss-of-contact "
        f"model's steady-state K_v {'equal' if max(agree.values()) < AGREEMENT else 'differ from'} the linear periodic "
        f"solution's (HHT): by {agree['printed']:.1e} at the printed torque and {agree['rated']:.1e} at the rated one"
        + ("." if never_lost or max(agree.values()) >= AGREEMENT else " (contact is lost in the steady state)."))
    return out


def _summary(runs: dict[str, dict], linear: dict[str, dict], quick: bool) -> str:
    printed, rated = runs["printed"], runs["rated"]
    md = ["# The printed torque (48,800 N·m) against the rated torque (4.21 MN·m)", "",
          "Rigid ring, loss of contact in every mesh, RK4 from rest in the static equilibrium; the steady state is the last "
          f"{printed['steady_periods']} mesh periods.{' Quick resolution.' if quick else ''}", "",
          "| | printed 48.8 kN·m | rated 4.21 MN·m |", "|:---|---:|---:|"]

    def row(label: str, key, fmt: str = "{:.4f}", scale: float = 1.0) -> None:
        values = [key(r) for r in (printed, rated)]
        md.append(f"| {label} | " + " | ".join("—" if v is None else fmt.format(v * scale) for v in values) + " |")

    for kind, name in (("sun_planet", "sun–planet"), ("ring_planet", "ring–planet")):
        row(f"static mesh force, {name} [kN]", lambda r: r[kind]["static_force_N"], "{:.2f}", 1e-3)
        row(f"static mesh deflection, {name} [µm]", lambda r: r[kind]["static_deflection_m"], "{:.3f}", 1e6)
        row(f"static deflection / transmission error (22 µm), {name}", lambda r: r[kind]["deflection_over_error"], "{:.3f}")
    row("transient decayed after [periods]", lambda r: r["settled_periods"], "{:.0f}")
    row("transient decayed after [s]", lambda r: r["settled_s"], "{:.2f}")
    row("decay ratio per period", lambda r: r["decay_ratio_per_period"], "{:.3f}")
    row("decay time constant [s]", lambda r: r["decay_time_constant_s"], "{:.3f}")
    for kind, name in (("sun_planet", "sun–planet"), ("ring_planet", "ring–planet")):
        row(f"time out of contact, first period, {name} (max over planets) [%]",
            lambda r: max(r[kind]["out_of_contact_first_period"]), "{:.1f}", 100)
        row(f"time out of contact, transient, {name} (max over planets) [%]",
            lambda r: max(r[kind]["out_of_contact_transient"]), "{:.2f}", 100)
        row(f"time out of contact, steady state, {name} (max over planets) [%]",
            lambda r: max(r[kind]["out_of_contact_steady"]), "{:.2f}", 100)
    row("last loss of contact [s from rest]", lambda r: r["last_loss_of_contact_s"], "{:.3f}")
    for kind, name in (("sun_planet", "sun–planet"), ("ring_planet", "ring–planet")):
        row(f"dynamic factor K_v, {name}, loss-of-contact model", lambda r: r[kind]["dynamic_factor"])
        row(f"dynamic factor K_v, {name}, linear periodic (HHT)", lambda r: linear["printed" if r is printed else "rated"]["dynamic_factor"][kind])
        row(f"load-sharing coefficient, {name}", lambda r: r[kind]["load_sharing"])
        row(f"dynamic force max F − F_static, {name} [N]", lambda r: r[kind]["dynamic_force_N"], "{:.0f}")
        row(f"min mesh deflection in the steady state, {name} [µm]", lambda r: r[kind]["min_deflection_steady_m"], "{:.3f}", 1e6)
        row(f"mesh deflection amplitude at f_m, {name} [µm]", lambda r: r[kind]["deflection_fm_amplitude_m"], "{:.3f}", 1e6)
    row("sun gear lateral whirl amplitude at f_m [µm]", lambda r: r["whirl_at_fm_m"]["sun_lateral_m"], "{:.1f}", 1e6)
    row("planet 1 spin × base radius, amplitude at f_m [µm]", lambda r: r["whirl_at_fm_m"]["planet1_spin_times_base_radius_m"], "{:.1f}", 1e6)
    md += ["", "## What the printed torque implies", ""] + _implications(printed, rated, linear)
    md += ["", "Files: printed_torque.csv (per torque and mesh), printed_torque_transient.csv (ring–planet 1 force and the "
           "period-to-period change), printed_torque.json (every number), printed_torque_transient.png."]
    return "\n".join(md)


def run(out: Path, quick: bool = False) -> StudyReport:
    """Both torques with loss of contact from rest (``quick``: 48 periods, 2 kept; full: 96, 8 kept)."""
    start = time.perf_counter()
    contact = {label: contact_run(torque, PERIODS[quick], STEADY_PERIODS[quick])
               for label, torque in (("printed", PRINTED_TORQUE), ("rated", RATED_TORQUE))}
    numbers = {label: c.numbers() for label, c in contact.items()}
    for label, c in contact.items():
        if c.settled is None or c.settled + c.steady_periods > len(c.changes) + 1:
            raise AnalysisError(f"{label} torque: the start-up transient has not decayed to {SETTLE_TOLERANCE:g} within "
                                f"{PERIODS[quick]} periods before the {c.steady_periods} steady periods; integrate longer")
    linear = {label: linear_periodic(torque) for label, torque in (("printed", PRINTED_TORQUE), ("rated", RATED_TORQUE))}
    header = ["torque", "torque_Nm", "mesh_type", "planet", "static_force_N", "static_deflection_m", "transmission_error_m",
              "out_of_contact_first_period", "out_of_contact_transient", "out_of_contact_steady", "max_force_steady_N",
              "min_deflection_steady_m", "dynamic_factor_type", "dynamic_factor_linear_type", "settled_s"]
    rows = []
    for label, c in contact.items():
        n = numbers[label]
        for kind in MESH_TYPES:
            steady_f, steady_d = c.window(kind), c.window(kind, "deflection")
            for planet in range(steady_f.shape[1]):
                rows.append([label, c.torque, kind, planet + 1, n[kind]["static_force_N"], n[kind]["static_deflection_m"],
                             n[kind]["transmission_error_m"], n[kind]["out_of_contact_first_period"][planet],
                             n[kind]["out_of_contact_transient"][planet], n[kind]["out_of_contact_steady"][planet],
                             float(steady_f[:, planet].max()), float(steady_d[:, planet].min()), n[kind]["dynamic_factor"],
                             linear[label]["dynamic_factor"][kind], n["settled_s"]])
    files = [write_csv_atomic(out / "printed_torque.csv", header, rows)]
    header = ["torque", "time_s", "force_ring_planet1_N", "deflection_ring_planet1_m", "force_sun_planet1_N"]
    rows = ([label, float(t), float(f), float(d), float(s)] for label, c in contact.items()
            for t, f, d, s in zip(c.times, c.forces["ring_planet"][:, 0], c.deflection["ring_planet"][:, 0], c.forces["sun_planet"][:, 0]))
    files.append(write_csv_atomic(out / "printed_torque_transient.csv", header, rows))
    files.append(write_csv_atomic(out / "printed_torque_settling.csv", ["torque", "period", "time_s", "max_force_change_over_static"],
                                  ([label, k + 1, (k + 1) * c.period, float(v)] for label, c in contact.items()
                                   for k, v in enumerate(c.changes))))
    figure_data = {f"{label} ({abs(c.torque) / 1e3:,.1f} kN·m)": {
        "times": c.times, "force": c.forces["ring_planet"][:, 0], "static_force": c.static_force["ring_planet"],
        "change": c.changes, "settled_period": c.settled, "period": c.period} for label, c in contact.items()}
    files.append(contact_transient_figure(figure_data, out / "printed_torque_transient.png"))
    numbers["linear_periodic"] = linear
    summary = _summary(numbers, linear, quick)
    seconds = time.perf_counter() - start
    numbers["seconds"] = seconds
    summary += f"\n\nWall time: {seconds:.1f} s ({'quick' if quick else 'full'} run).\n"
    files.append(write_json_atomic(out / "printed_torque.json", numbers))
    files.append(write_text_atomic(out / "printed_torque.md", summary))
    return StudyReport("printed_torque", summary, files, numbers, seconds)
