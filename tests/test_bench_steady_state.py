"""The periodic-steady-state benchmark: its RK45-to-periodicity baseline, and (slow) one quick run end to end."""

from __future__ import annotations

import numpy as np
import pytest

from gearsym.dynamics import linear_dynamics
from gearsym.periodic_steady_state import PeriodicSteadyState, spring_forces_at
from studies.bench_steady_state import PERIODICITY, format_report, rk45_to_periodicity, run_steady_state_benchmark
from test_harmonic_balance import PERIOD, two_mass_model


def test_rk45_from_rest_stops_when_the_forces_repeat_and_lands_on_the_steady_state():
    """The baseline stops at the first period whose forces repeat the previous one within 0.5 % of their dynamic
    part (two-mass system of test_harmonic_balance); its last period is then within a few times that of the
    harmonic-balance steady state (the transient left decays by the largest Floquet multiplier per period)."""
    model = two_mass_model("smooth")
    result = rk45_to_periodicity(linear_dynamics(model), PERIOD, budget_s=60.0, say=lambda message: None)
    changes = result["changes"]
    assert not result["extrapolated"] and changes[-1] <= PERIODICITY < changes[-2]
    steady_state = PeriodicSteadyState(model, PERIOD, 24)
    steady = steady_state.solve()
    ours = spring_forces_at(steady_state, steady, np.array(result["final_times_s"]))[:, 0]
    theirs = np.array(result["final_forces_N"])[:, 0]
    dynamic = np.abs(ours - steady.response.static_spring_forces["mesh"]).max()
    multiplier = steady.floquet.largest
    assert np.abs(theirs - ours).max() / dynamic <= 2 * PERIODICITY * multiplier / (1 - multiplier) + 1e-3


@pytest.mark.slow
def test_quick_benchmark_runs_and_reports_every_target():
    """``run_steady_state_benchmark(quick=True)`` on the rigid stage: every timing, ratio and target is present."""
    data = run_steady_state_benchmark(ring="rigid", quick=True)
    for key in ("speedup_vs_monodromy", "speedup_vs_scipy_rk45_to_periodicity", "floquet", "machine"):
        assert key in data
    assert set(data["targets"]) == {"speedup_vs_monodromy", "speedup_vs_monodromy_with_gradient",
                                    "speedup_vs_scipy_rk45_to_periodicity", "steady_state_with_gradient_s"}
    assert data["harmonic_balance"]["median_s"] > 0 and "monodromy" in format_report(data)
