"""The benchmark's data and its baselines' equations (``gearsym bench``) — structure and physics, never timings.

The benchmark runs in quick mode on the rigid-ring 5-MW stage over 0.05 s from both starts: the periodic steady
state (the default, the headline) and rest in the static equilibrium. What must hold whatever the machine: every
method's mesh forces agree with the reference from the same start within the stated tolerance; the reference agrees
with an independent CVODES Adams run; the steady state is one (a period of the reference from it returns to it, the
Floquet multipliers are inside the unit circle) and has no start-up ringing, so HHT's coarsest step is accurate
enough from it and not from rest; Newmark's error falls at second order as the step halves (Newmark 1959; Hilber,
Hughes & Taylor 1977); a cached second construction compiles nothing; the NumPy right-hand side of the SciPy
baselines is the same split equation as gearsym's (:mod:`gearsym.dynamics`) and its Jacobian is exact.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from gearsym import TIME, AnalysisError, Component, ConfigError, Connection, Energy, System, ca
from gearsym.cli import main
from gearsym.dynamics import linear_dynamics
from gearsym.simulation import Simulator
from studies.bench import HHT_STEPS_PER_PERIOD, METHODS, STARTS, NumpyEquations, format_report, run_benchmark
from studies.bench import main as bench_main
from components.planetary import load

DURATION = 0.05  # s: from rest, the start-up transient, where the errors are
BLOCK_KEYS = ("start", "reference", "methods", "equal_accuracy", "us_per_step", "steps", "step_s", "speedup_vs_scipy_rk45",
              "target_speedup_vs_scipy_rk45", "matvec", "tolerance_definition")


@pytest.fixture(scope="module")
def bench() -> dict:
    return run_benchmark("five_mw", "rigid", duration=DURATION, quick=True)


def by_start(bench: dict) -> dict[str, dict]:
    """The data of each start: the headline start's at the top level, the other's under other_starts."""
    return {bench["start"]: bench, **bench["other_starts"]}


@pytest.fixture(scope="module")
def rigid_dynamics(tmp_path_factory):
    model = load("five_mw", ring="rigid").model
    return Simulator(model, "hht", cache=tmp_path_factory.mktemp("cache")).dynamics()


def test_bench_reports_the_keys_of_issue_6(bench):
    """`--json` gives at least speedup_vs_scipy_rk45, compile_s, cached_compile_s, us_per_step; and the machine."""
    for key in ("speedup_vs_scipy_rk45", "compile_s", "cached_compile_s", "us_per_step"):
        assert isinstance(bench[key], float) and bench[key] >= 0, key
    for key in ("cpu", "cores", "python", "numpy", "scipy", "casadi", "compiler", "flags", "load_average_at_start"):
        assert key in bench["machine"], key
    # the default start is the periodic steady state; rest is run alongside, with the same keys
    assert bench["start"] == "steady" and bench["starts_run"] == ["steady", "rest"]
    assert set(by_start(bench)) == set(STARTS)
    assert isinstance(bench["steady_state_solve_s"], float) and bench["steady_state_solve_s"] > 0
    assert bench["steady_state_solve_s"] == bench["steady_state"]["steady_state_solve_s"]
    for start, block in by_start(bench).items():
        for key in BLOCK_KEYS:
            assert key in block, (start, key)
        assert block["start"] == start
        assert set(block["methods"]) == set(METHODS)
        for name, result in block["methods"].items():
            for key in ("median_s", "runs_s", "span_s", "seconds_per_simulated_second", "agreement", "setting", "extrapolated"):
                assert key in result, (start, name, key)
            assert len(result["runs_s"]) == bench["repeats"] == 1
        assert block["speedup_vs_scipy_rk45"] == pytest.approx(block["methods"]["scipy_rk45"]["slowdown_vs_gearsym_hht"])
        assert bench["speedup_vs_scipy_rk45_by_start"][start] == block["speedup_vs_scipy_rk45"]
        assert block["target_speedup_vs_scipy_rk45"]["value"] == block["speedup_vs_scipy_rk45"]
    assert bench["targets"]["speedup_vs_scipy_rk45"] == bench["target_speedup_vs_scipy_rk45"]  # the headline start's
    assert "after_startup" in bench["other_starts"]["rest"] and "after_startup" not in bench
    report = format_report(bench)
    assert "from the periodic steady state (headline)" in report and "from rest in the static equilibrium" in report
    assert "steady state:" in report
    matvec = bench["matvec"]
    assert matvec["generated_c_us"] > 0 and matvec["scipy_sparse_us"] > 0 and matvec["hht_step_over_c_matvec"] > 0
    counts = matvec["operation_counts"]
    n, m = bench["model"]["coordinates"], bench["model"]["meshes"]
    assert counts["bare"] == sum(bench["model"]["nnz"][k] for k in "MCK")
    assert counts["hht_step"]["S_inverse_dense"] == n * n and counts["hht_step"]["A_products_dense"] == 5 * n * m
    json.dumps(bench)  # plain data


def test_bench_cached_construction_compiles_nothing(bench):
    """The first construction compiles (fresh cache folder); the second one on the same cache compiles nothing."""
    for scheme in ("hht", "rk4"):
        assert bench["compile"][scheme]["compiled_first"] is True
        assert bench["compile"][scheme]["cached_compiled_nothing"] is True
    assert bench["cached_compiled_nothing"] is True
    assert bench["targets"]["cached_run_compiles_nothing"]["met"] is True


@pytest.mark.parametrize("start", STARTS)
def test_bench_methods_agree_at_equal_accuracy(bench, start):
    """Every timed method within the tolerance (0.5 % of the peak mesh force) of the reference from the same start."""
    block = by_start(bench)[start]
    assert bench["tolerance"] == 5e-3
    for name, result in block["methods"].items():
        assert result["agreement"] <= bench["tolerance"], (start, name, result["agreement"])
        assert block["equal_accuracy"][name] is True
    # RK4 at ≈ 0.9 × its limit is far more accurate than needed (fourth order); the step respects the limit
    rk4 = block["methods"]["gearsym_rk4"]
    assert 0.8 < rk4["fraction_of_stability_limit"] <= 0.9
    assert rk4["agreement"] < 1e-4


@pytest.mark.parametrize("start", STARTS)
def test_bench_reference_is_independently_confirmed(bench, start):
    """gearsym RK4 at a quarter of its limit agrees with CVODES Adams (rtol 1e-10) from the same start to < 1e-5 of the peak."""
    reference = by_start(bench)[start]["reference"]
    assert reference["fraction_of_stability_limit"] <= 0.25
    assert reference["crosscheck"]["agreement"] < 1e-5
    assert 1e5 < reference["peak_mesh_force_N"] < 1e7  # 5-MW stage: static mesh force ≈ 0.7 MN


def test_bench_steady_state_is_periodic_and_quiet(bench):
    """The start x*, ẋ* is the periodic steady state: one mesh period of the reference from it returns to it, the
    Floquet multipliers are inside the unit circle; it has no start-up ringing (a far smaller dynamic part than from
    rest), so HHT's coarsest step meets the tolerance from it, while from rest it does not."""
    state = bench["steady_state"]
    assert 0 < state["floquet_multiplier_max"] < 1
    assert state["periodicity_error_own_scheme"] < 1e-9
    check = state["check"]
    assert check["met"] is True and check["mesh_force_return"] <= check["bound"] == 1e-4
    assert check["displacement_return"] < 1e-3
    steady, rest = by_start(bench)["steady"], by_start(bench)["rest"]
    assert steady["reference"]["peak_dynamic_mesh_force_N"] < 0.2 * rest["reference"]["peak_dynamic_mesh_force_N"]
    # the same state in the reference's own terms: the static-equilibrium mesh force plus a small dynamic part
    assert state["peak_mesh_force_N"] == pytest.approx(steady["reference"]["peak_mesh_force_N"], rel=1e-3)
    assert steady["methods"]["gearsym_hht"]["steps_per_period"] == HHT_STEPS_PER_PERIOD[0]
    assert rest["methods"]["gearsym_hht"]["steps_per_period"] > HHT_STEPS_PER_PERIOD[0]
    assert rest["methods"]["gearsym_hht"]["step_selection"][0]["agreement"] > bench["tolerance"]


@pytest.mark.parametrize("start", STARTS)
def test_bench_hht_accuracy_ladder(bench, start):
    """HHT's whole step list is reported (untimed): errors against the peak and against the dynamic part fall with
    the step, at second order on the finest two halvings; its head is the step selection."""
    hht = by_start(bench)[start]["methods"]["gearsym_hht"]
    ladder = hht["accuracy_ladder"]
    assert [s["steps_per_period"] for s in ladder] == list(HHT_STEPS_PER_PERIOD)
    errors = np.array([s["agreement"] for s in ladder])
    assert np.all(np.diff(errors) < 0), errors
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all((rates[-2:] > 1.7) & (rates[-2:] < 2.3)), rates
    for s in ladder:
        assert s["agreement_vs_dynamic_part"] >= s["agreement"]  # the dynamic part is smaller than the peak force
    assert [s["agreement"] for s in hht["step_selection"]] == list(errors[:len(hht["step_selection"])])


def test_bench_hht_step_selection_is_second_order(bench):
    """From rest, Newmark's average acceleration is second order: halving the step divides the mesh-force error by ≈ 4.

    (The coarsest steps are not yet asymptotic — T_m/256 misses the start-up ringing by ~17 % — so the rate is
    checked on the finest two halvings.)
    """
    rest = by_start(bench)["rest"]
    selection = rest["methods"]["gearsym_hht"]["step_selection"]
    errors = np.array([s["agreement"] for s in selection])
    assert len(errors) >= 3 and np.all(np.diff(errors) < 0), errors
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all((rates[-2:] > 1.7) & (rates[-2:] < 2.3)), rates
    chosen = rest["methods"]["gearsym_hht"]
    assert chosen["steps_per_period"] == selection[-1]["steps_per_period"]
    assert all(s["agreement"] > bench["tolerance"] for s in selection[:-1])  # the largest step that meets it


class _Slider(Component):
    """One coordinate x with T = ½ ẋ² (a body for the refusal test below)."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.x = self.coordinate("x", "m", "position")

    def kinetic_energy(self) -> Energy:
        return 0.5 * self.x.v**2


def test_numpy_baseline_refuses_time_varying_elements_other_than_springs():
    """The baseline's equations know K(t) − K̄ only as A diag(Δk) Aᵀ: a user element whose Hessian varies in time
    (K(t) = K̄ + P ΔH(t) Pᵀ, gearsym.dynamics) would be integrated with its mean, so it is refused by name."""
    slider = _Slider("a")

    class Pulsing(Connection):
        def potential_energy(self) -> Energy:
            return 0.5 * 10.0 * (1 + 0.3 * ca.sin(TIME)) * slider.x.q**2

        def static_potential_energy(self) -> Energy:
            return 0.5 * 10.0 * slider.x.q**2

    system = System("pulsing")
    system.add(slider, Pulsing("pulsing_link"))
    with pytest.raises(AnalysisError, match="time-varying element.*pulsing_link"):
        NumpyEquations(linear_dynamics(system.assemble()))


def test_numpy_rhs_is_the_split_equation(rigid_dynamics):
    """ẍ = M⁻¹(r(t) − Cẋ − K̄x − A(Δk ∘ Aᵀx)) (gearsym.dynamics), vectorised over columns, exact sparse Jacobian."""
    d = rigid_dynamics
    equations = NumpyEquations(d)
    n = d.size
    rng = np.random.default_rng(5)
    y = np.concatenate([rng.standard_normal(n) * 1e-6, rng.standard_normal(n) * 1e-3])
    t = 0.0123
    k, _ = d.excitation(t)
    x, v = y[:n], y[n:]
    force = d.forcing(t) - d.C @ v - d.K @ x - d.A @ ((k - d.mean_stiffness) * (d.A.T @ x))
    expected = np.concatenate([v, np.linalg.solve(d.M.toarray(), force)])
    got = equations(t, y)
    assert np.allclose(got, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
    columns = np.column_stack([y, 2 * y, -y])
    assert np.allclose(equations(t, columns), np.column_stack([equations(t, c) for c in columns.T]), rtol=1e-12,
                       atol=1e-12 * np.abs(expected).max())
    # linear in y: J y = f(t, y) − f(t, 0)
    J = equations.jacobian(t, y)
    assert np.allclose(J @ y, got - equations(t, np.zeros(2 * n)), rtol=1e-9, atol=1e-9 * np.abs(expected).max())
    assert np.allclose(equations.spring_forces(np.array([t]), y[:, None])[0], d.spring_forces(t, x, v), rtol=1e-12)


def test_bench_reports_the_periodic_steady_state(bench):
    """The `periodic_steady_state` key: harmonic balance (with and without the gradient) against the monodromy
    steady state and SciPy RK45 to periodicity, as ratios with their absolute figures and targets."""
    block = bench["periodic_steady_state"]
    for key in ("speedup_vs_monodromy", "speedup_vs_monodromy_with_gradient", "speedup_vs_scipy_rk45_to_periodicity"):
        assert block[key] > 0 and block["targets"][key]["value"] == block[key], key
    for key in ("harmonic_balance", "harmonic_balance_with_gradient", "monodromy"):
        assert block[key]["median_s"] > 0, key
    assert block["speedup_vs_monodromy_with_gradient"] == pytest.approx(
        block["monodromy"]["median_s"] / block["harmonic_balance_with_gradient"]["median_s"])
    assert len(block["harmonic_balance_with_gradient"]["parameters"]) == 10 and block["quick"]
    assert "periodic steady state" in format_report(bench)


def test_bench_cli_json_and_out(tmp_path, capsys):
    """`gearsym bench --quick --json --out DIR` prints the data and writes bench.json."""
    assert main(["bench", "--ring", "rigid", "--duration", "0.02", "--quick", "--no-steady-state", "--json",
                 "--out", str(tmp_path)]) == 0
    printed = json.loads(capsys.readouterr().out)
    written = json.loads((tmp_path / "bench.json").read_text())
    assert printed["us_per_step"] == written["us_per_step"]
    assert written["model"]["ring"] == "rigid"
    assert written["start"] == "steady" and set(written["other_starts"]) == {"rest"}
    assert "periodic_steady_state" not in written  # --no-steady-state


def test_bench_start_option(capsys):
    """`python -m studies.bench --start rest --one-start`: every method from rest only, no steady-state solve."""
    assert bench_main(["--ring", "rigid", "--duration", "0.02", "--quick", "--start", "rest", "--one-start",
                       "--no-steady-state", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["start"] == "rest" and data["starts_run"] == ["rest"] and data["other_starts"] == {}
    assert data["steady_state"] is None and data["steady_state_solve_s"] is None
    assert data["reference"]["method"].endswith("from rest in the static equilibrium")
    assert data["speedup_vs_scipy_rk45"] == data["speedup_vs_scipy_rk45_by_start"]["rest"]


def test_bench_bad_input():
    """A non-positive duration, no repeats or an unknown ring fail with clear errors before anything runs."""
    with pytest.raises(AnalysisError, match="duration"):
        run_benchmark(duration=0.0)
    with pytest.raises(AnalysisError, match="repeats"):
        run_benchmark(repeats=0)
    with pytest.raises(ConfigError, match="ring"):
        run_benchmark(ring="wobbly")
    with pytest.raises(AnalysisError, match="start"):
        run_benchmark(start="sideways")
    assert main(["bench", "--ring", "wobbly"]) == 2
    assert bench_main(["--ring", "wobbly"]) == 2
    with pytest.raises(SystemExit) as exit_:
        bench_main(["--start", "sideways"])
    assert exit_.value.code == 2
