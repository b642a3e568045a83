"""Benchmark of the periodic steady state: harmonic balance against the monodromy steady state and SciPy RK45.

Measured in one process on a configured stage (default: the flexible 5-MW model), every timing the median of
``repeats`` runs:

* **harmonic balance** (:class:`components.planetary.steady_state.StageSteadyState`, default H): the steady state
  and its gear metrics from the parameter values — evaluating the model's data, the modal decomposition, the
  reduced solve — *without* the Floquet check, which is timed separately (``floquet``); every timed run (of any
  kind) at values changed by a new 1e-9 in a bearing stiffness (``STRUCTURAL``), so that nothing is reused, not
  even the modal decomposition of M, C, K; ``harmonic_balance_same_matrices`` changes a pin error instead (a sweep
  over loads, errors or speed: the decomposition is reused);
* **harmonic balance + gradient**: the dynamic factors and load-sharing coefficients of both mesh types and their
  exact derivatives with respect to ``GRADIENT_PARAMETERS`` (10 parameters), one CasADi Function call
  (:class:`components.planetary.steady_metrics.SteadyMetrics`);
* **monodromy** (the landed steady state, :meth:`gearsym.simulation.Simulator.periodic`, HHT at
  ``MONODROMY_STEPS`` steps per period, 2n + 1 compiled one-period runs on the threads of the machine), paired with a
  harmonic-balance run so that a drifting load affects both alike (``speedup_vs_monodromy`` is the median of the
  paired ratios);
* **SciPy RK45 to periodicity** — what a researcher without gearsym would do: ``solve_ivp`` (RK45, rtol 1e-6) on the
  same split equations with the NumPy right-hand side of :class:`studies.bench.NumpyEquations`, from rest in the
  static equilibrium, period after period, until the mesh forces repeat within ``PERIODICITY`` of their dynamic
  part max|F − F_static| from one period to the next. One run (it takes minutes). If it would exceed ``budget_s``
  it stops and the remaining periods are extrapolated from the observed geometric decay of the period-to-period
  change (labelled ``extrapolated``).

Accuracy is reported for each: the harmonic balance and the monodromy steady state against the monodromy at 4096
steps per period (``accuracy_reference``; one run), and the last RK45 period against the harmonic balance.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from components.planetary.response import MESH_TYPES, stage_response
from components.planetary.steady_metrics import SteadyMetrics
from components.planetary.steady_state import StageSteadyState
from gearsym.dynamics import linear_dynamics
from gearsym.periodic_steady_state import DEFAULT_HARMONICS, spring_forces_at
from gearsym.simulation import Simulator
from studies.bench import NumpyEquations, machine_info
import components.planetary as planetary

#: The ten parameters of the gradient benchmark (design, support, error and operating parameters).
GRADIENT_PARAMETERS = (
    "planet1_bearing.e_y", "sun_planet1.stiffness", "ring_planet1.stiffness", "operating.carrier_speed",
    "operating.carrier_torque", "planet1_bearing.k_x", "carrier_support.k_x", "ring.gamma",
    "ring.support_transverse", "sun_planet1.te_amplitude",
)
#: The parameter changed (by 1e-9) between timed runs: a bearing stiffness, so that M, C, K change every run.
STRUCTURAL = "planet1_bearing.k_x"
#: Steps per period of the landed monodromy steady state (its default in the stage response).
MONODROMY_STEPS = 1024
#: Steps per period of the accuracy reference.
REFERENCE_STEPS = 4096
#: RK45 stops when max|F_k − F_{k−1}| ≤ this fraction of the dynamic part of the mesh forces.
PERIODICITY = 5e-3
RK45_RTOL = 1e-6
#: Samples per period at which RK45's mesh forces are compared.
RK45_SAMPLES = 64
TARGETS = {"speedup_vs_monodromy": 20.0, "speedup_vs_monodromy_with_gradient": 20.0,
           "speedup_vs_scipy_rk45_to_periodicity": 1000.0, "steady_state_with_gradient_s": 0.2}
#: Quick mode (CI): one repeat, the RK45 baseline within this budget [s] (extrapolated beyond).
QUICK_BUDGET_S = 15.0



class _Nudges:
    """Parameter values each changed by a new multiple of 1e-9 in one entry: every timed run is a new solve."""

    def __init__(self, values: Mapping[str, float], name: str, value: float) -> None:
        self.values, self.name, self.value, self.count = dict(values), name, value, 0

    def factor(self) -> float:
        self.count += 1
        return 1 + 1e-9 * self.count

    def __call__(self) -> dict[str, float]:
        return {**self.values, self.name: self.value * self.factor()}


def _forces(response) -> np.ndarray:
    return np.hstack([response.forces[kind] for kind in MESH_TYPES])


def run_steady_state_benchmark(
    config: str = "five_mw",
    ring: str | None = "flexible",
    repeats: int = 5,
    *,
    harmonics: int = DEFAULT_HARMONICS,
    values: Mapping[str, float] | None = None,
    overrides: Mapping[str, Any] | None = None,
    budget_s: float = 600.0,
    quick: bool = False,
    log: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run the benchmark (module docstring) and return its data (JSON-ready; the ``periodic_steady_state`` block).

    ``quick``: one repeat, the RK45 baseline within :data:`QUICK_BUDGET_S` (extrapolated beyond), no 4096-step
    accuracy reference. ``overrides``: configuration keys (as ``gearsym bench --set``).
    Besides wall times, the harmonic-balance runs record their CPU time (``cpu_s``: on a loaded machine, the time
    the process actually computed).
    """
    say = log or (lambda message: None)
    if quick:
        repeats, budget_s = 1, min(budget_s, QUICK_BUDGET_S)
    values = {"planet1_bearing.e_y": 5e-5, **dict(values or {})}
    start_all = time.perf_counter()
    loaded = planetary.load(config, overrides, ring=ring)
    stage, model = loaded.stage, loaded.model
    period = 1.0 / stage.mesh_frequency()
    out: dict[str, Any] = {"config": config, "ring": ring, "values": values, "harmonics": harmonics,
                           "model": {"coordinates": model.size, "mesh_frequency_hz": stage.mesh_frequency()}}

    say("harmonic balance: building the steady state and the metric functions")
    start = time.perf_counter()
    steady = StageSteadyState(stage, model, harmonics, check_stability=False)
    metrics = SteadyMetrics(steady)
    names = [f"{m}.{kind}" for m in ("dynamic_factor", "load_sharing") for kind in MESH_TYPES]
    wrt = [n for n in GRADIENT_PARAMETERS if n in {p.name for p in model.parameters}]
    value_and_gradient = metrics.function(names, wrt, values, jacobian=True)
    base = model.parameter_values(values)
    z0 = np.array([base[model.parameters.index(model.parameter(n))] for n in wrt])
    steady.solve(values)
    value_and_gradient(z0)  # first calls: CasADi builds its derivative functions
    out["setup_s"] = time.perf_counter() - start

    # a bearing stiffness: new M, C, K every run (the modal decomposition is repeated)
    nudged = _Nudges(values, STRUCTURAL, float(base[model.parameters.index(model.parameter(STRUCTURAL))]))
    loads = _Nudges(values, "planet1_bearing.e_y", values["planet1_bearing.e_y"])  # an error: the same M, C, K (the decomposition is reused)
    structural_index = wrt.index(STRUCTURAL)
    harmonic_runs, gradient_runs, floquet_runs, harmonic_cpu, gradient_cpu, same_runs = [], [], [], [], [], []
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        response, state = steady.solve(nudged())
        harmonic_runs.append(time.perf_counter() - t)
        harmonic_cpu.append(time.process_time() - c)
        z = z0.copy()
        z[structural_index] *= nudged.factor()
        t, c = time.perf_counter(), time.process_time()
        value_and_gradient(z)
        gradient_runs.append(time.perf_counter() - t)
        gradient_cpu.append(time.process_time() - c)
        floquet_runs.append(steady.steady.floquet(nudged()).seconds)
        t = time.perf_counter()
        steady.solve(loads())
        same_runs.append(time.perf_counter() - t)
    out["harmonic_balance"] = {"median_s": float(np.median(harmonic_runs)), "runs_s": harmonic_runs,
                               "cpu_s": float(np.median(harmonic_cpu)),
                               "parts_s": dict(state.seconds), "samples": state.grid.samples,
                               "gmres_iterations": list(state.iterations),
                               "dynamic_factor": response.dynamic_factor, "load_sharing": response.load_sharing}
    out["harmonic_balance_same_matrices"] = {"median_s": float(np.median(same_runs)), "runs_s": same_runs,
                                             "what": "a new pin error each run: M, C, K unchanged, their modes reused"}
    out["harmonic_balance_with_gradient"] = {"median_s": float(np.median(gradient_runs)), "runs_s": gradient_runs,
                                             "cpu_s": float(np.median(gradient_cpu)),
                                             "parameters": wrt, "metrics": names}
    floquet = steady.steady.floquet(values)
    out["floquet"] = {"median_s": float(np.median(floquet_runs)), "runs_s": floquet_runs, "largest": floquet.largest,
                      "error_estimate": floquet.error, "steps": floquet.steps, "columns": floquet.columns}

    say(f"monodromy steady state: HHT at {MONODROMY_STEPS} steps per period, {2 * model.size + 1} one-period runs each")
    simulator = Simulator(model, "hht")
    monodromy_runs, pairs = [], []
    monodromy = None
    for _ in range(repeats):
        t = time.perf_counter()
        steady.solve(nudged())
        ours = time.perf_counter() - t
        t = time.perf_counter()
        monodromy = stage_response(stage, model, simulator, values=values, periods=1, steps_per_period=MONODROMY_STEPS,
                                   outputs_per_period=256)
        monodromy_runs.append(time.perf_counter() - t)
        pairs.append(monodromy_runs[-1] / ours)
    out["monodromy"] = {"steps_per_period": MONODROMY_STEPS, "median_s": float(np.median(monodromy_runs)),
                        "runs_s": monodromy_runs, "floquet_multiplier_max": monodromy.response.info["floquet_multiplier_max"]}
    out["speedup_vs_monodromy"] = float(np.median(pairs))
    out["speedup_vs_monodromy_with_floquet"] = out["monodromy"]["median_s"] / (
        out["harmonic_balance"]["median_s"] + out["floquet"]["median_s"])
    out["speedup_vs_monodromy_with_gradient"] = out["monodromy"]["median_s"] / out["harmonic_balance_with_gradient"]["median_s"]

    if not quick:
        say(f"accuracy reference: HHT at {REFERENCE_STEPS} steps per period")
        reference = stage_response(stage, model, simulator, values=values, periods=1, steps_per_period=REFERENCE_STEPS,
                                   outputs_per_period=256)
        ref = _forces(reference)
        names_all = [m.name for m in stage.sun_meshes + stage.ring_meshes]
        static = np.array([reference.response.static_spring_forces[n] for n in names_all])
        dynamic = float(np.abs(ref - static).max())
        stride = state.grid.samples // 256
        out["accuracy_reference"] = {
            "method": f"HHT {REFERENCE_STEPS} steps per period (Simulator.periodic)",
            "harmonic_balance_force_error": float(np.abs(_forces(response)[::stride] - ref).max() / dynamic),
            "monodromy_force_error": float(np.abs(_forces(monodromy) - ref).max() / dynamic),
        }

    say("SciPy RK45 from rest until the mesh forces repeat within "
        f"{PERIODICITY:.1%} of their dynamic part (budget {budget_s:g} s)")
    out["scipy_rk45_to_periodicity"] = rk45_to_periodicity(linear_dynamics(model, values), period, budget_s, say)
    out["speedup_vs_scipy_rk45_to_periodicity"] = out["scipy_rk45_to_periodicity"]["seconds"] / out["harmonic_balance"]["median_s"]
    out["speedup_vs_scipy_rk45_to_periodicity_with_gradient"] = (out["scipy_rk45_to_periodicity"]["seconds"]
                                                            / out["harmonic_balance_with_gradient"]["median_s"])
    out["targets"] = {
        "speedup_vs_monodromy": _target(out["speedup_vs_monodromy"], TARGETS["speedup_vs_monodromy"], "≥"),
        "speedup_vs_monodromy_with_gradient": _target(out["speedup_vs_monodromy_with_gradient"],
                                                      TARGETS["speedup_vs_monodromy_with_gradient"], "≥"),
        "speedup_vs_scipy_rk45_to_periodicity": _target(out["speedup_vs_scipy_rk45_to_periodicity"],
                                                        TARGETS["speedup_vs_scipy_rk45_to_periodicity"], "≥"),
        "steady_state_with_gradient_s": _target(out["harmonic_balance_with_gradient"]["median_s"],
                                                TARGETS["steady_state_with_gradient_s"], "≤"),
    }
    out["machine"] = machine_info(1)
    out["quick"] = quick
    out["total_s"] = time.perf_counter() - start_all
    return out


def _target(value: float, bound: float, relation: str) -> dict[str, Any]:
    met = value >= bound if relation == "≥" else value <= bound
    return {"value": value, "bound": bound, "relation": relation, "met": bool(met)}


def rk45_to_periodicity(dynamics, period: float, budget_s: float, say: Callable[[str], None]) -> dict[str, Any]:
    """SciPy RK45 from rest, one period per call, until the mesh forces repeat within :data:`PERIODICITY` (see module)."""
    equations = NumpyEquations(dynamics)
    n = equations.n
    static = np.array([dynamics.static.force(name) for name in dynamics.springs.names])
    y = np.zeros(2 * n)
    previous = None
    changes, evaluations = [], 0
    start = time.perf_counter()
    periods = 0
    while True:
        t0 = periods * period
        times = t0 + period * np.arange(1, RK45_SAMPLES + 1) / RK45_SAMPLES
        solution = solve_ivp(equations, (t0, t0 + period), y, method="RK45", rtol=RK45_RTOL,
                             atol=RK45_RTOL * 1e-6, t_eval=times)
        evaluations += solution.nfev
        y = solution.y[:, -1]
        forces = equations.spring_forces(times, solution.y)
        periods += 1
        if previous is not None:
            dynamic = float(np.abs(forces - static).max())
            change = float(np.abs(forces - previous).max() / dynamic)
            changes.append(change)
            if change <= PERIODICITY:
                seconds = time.perf_counter() - start
                return {"periods": periods, "seconds": seconds, "extrapolated": False, "rhs_evaluations": evaluations,
                        "final_change": change, "changes": changes, "rtol": RK45_RTOL,
                        "final_times_s": (times - t0).tolist(), "final_forces_N": forces.tolist()}
        previous = forces
        elapsed = time.perf_counter() - start
        if elapsed > budget_s and len(changes) >= 4:
            decay = _decay_per_period(changes)
            remaining = math.ceil(math.log(PERIODICITY / changes[-1]) / math.log(decay)) if decay < 1 else math.inf
            say(f"RK45: {periods} periods in {elapsed:.0f} s, change {changes[-1]:.2e}; {remaining} more periods "
                f"extrapolated at the decay {decay:.4f} per period")
            return {"periods": periods + remaining, "periods_run": periods, "seconds": elapsed * (periods + remaining) / periods,
                    "seconds_run": elapsed, "extrapolated": True, "decay_per_period": decay,
                    "rhs_evaluations": evaluations, "final_change": changes[-1], "rtol": RK45_RTOL}
        if periods % 10 == 0:
            say(f"RK45: {periods} periods, {elapsed:.0f} s, change {changes[-1] if changes else float('nan'):.2e}")


def _decay_per_period(changes: list[float]) -> float:
    """The geometric decay of the period-to-period change, fitted over its last half."""
    tail = np.log(np.asarray(changes[len(changes) // 2 :]))
    slope = np.polyfit(np.arange(len(tail)), tail, 1)[0]
    return float(np.exp(slope))


def format_report(data: dict[str, Any]) -> str:
    """The benchmark as readable lines."""
    hb, grad, mono, rk = (data[k] for k in ("harmonic_balance", "harmonic_balance_with_gradient", "monodromy",
                                            "scipy_rk45_to_periodicity"))
    m = data["machine"]
    lines = [
        f"periodic steady state — {data['config']}, {data['ring']} ring, {data['model']['coordinates']} coordinates, "
        f"H = {data['harmonics']} (N = {hb['samples']})",
        f"machine: {m['cpu']}, {m['cores']} cores, load {m['load_average_1_5_15min']}; medians of {len(hb['runs_s'])} runs",
        f"harmonic balance: {hb['median_s'] * 1e3:.1f} ms, CPU {hb['cpu_s'] * 1e3:.1f} ms (parts of the last run: "
        + ", ".join(f"{k} {v * 1e3:.1f} ms" for k, v in hb["parts_s"].items()) + ")",
        f"  with M, C, K unchanged (a new pin error): {data['harmonic_balance_same_matrices']['median_s'] * 1e3:.1f} ms",
        f"  + gradient of {len(grad['metrics'])} metrics w.r.t. {len(grad['parameters'])} parameters: {grad['median_s'] * 1e3:.1f} ms, "
        f"CPU {grad['cpu_s'] * 1e3:.1f} ms",
        f"  Floquet check (separately): {data['floquet']['median_s'] * 1e3:.1f} ms, largest |μ| {data['floquet']['largest']:.8f}",
        f"monodromy (HHT {mono['steps_per_period']} steps/period): {mono['median_s']:.2f} s → speedup {data['speedup_vs_monodromy']:.1f}×"
        f" (with the Floquet check {data['speedup_vs_monodromy_with_floquet']:.1f}×; with the gradient {data['speedup_vs_monodromy_with_gradient']:.1f}×)",
        f"SciPy RK45 to periodicity: {rk['periods']} periods, {rk['seconds']:.1f} s{' (extrapolated)' if rk['extrapolated'] else ''} → "
        f"speedup {data['speedup_vs_scipy_rk45_to_periodicity']:.0f}×"
        + (f"; its last period is {rk['force_error_vs_harmonic_balance']:.1e} of the dynamic part off the harmonic balance"
           if "force_error_vs_harmonic_balance" in rk else ""),
    ]
    if "accuracy_reference" in data:
        a = data["accuracy_reference"]
        lines.append(f"accuracy vs {a['method']}: harmonic balance {a['harmonic_balance_force_error']:.2e}, monodromy "
                     f"{a['monodromy_force_error']:.2e} of the dynamic part")
    for key, t in data["targets"].items():
        lines.append(f"  target {key}: {t['value']:.4g} {t['relation']} {t['bound']:g}: {'met' if t['met'] else 'NOT met'}")
    return "\n".join(lines)


__all__ = ["GRADIENT_PARAMETERS", "format_report", "rk45_to_periodicity", "run_steady_state_benchmark"]
