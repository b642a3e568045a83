"""The optimisation facility (gearsym.optimization, design_space, kkt, optimization_checks) on problems with known optima.

Sources of the known answers: closed-form KKT points worked out in each test's docstring (the KKT conditions as in
Nocedal & Wright, *Numerical Optimization*, 2nd ed., Springer 2006, Theorem 12.1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearsym import ModelError, Parameter, ca
from gearsym.design_space import DesignSpace, DesignVariable, tied_members
from gearsym.kkt import kkt_residuals
from gearsym.metric_registry import closed_form, parameter_function
from gearsym.optimization import Constraint, Objective, OptimizationProblem, SolverSettings, optimize
from gearsym.optimization_checks import grid_check, reference_check, verify
from gearsym.optimization_plots import plot_contours, plot_convergence
from gearsym.optimization_report import result_data, result_markdown


def _circle_problem(scaling_a: str | float | None = None) -> OptimizationProblem:
    """min a² + b² subject to a·b ≥ 1, a ∈ [0.1, 10] (log), b ∈ [−1, 3] (linear)."""
    a = Parameter("a", 3.0, "m", "first variable", lower=0.0, lower_inclusive=False)
    b = Parameter("b", 2.0, "m", "second variable")
    space = DesignSpace([a, b], [DesignVariable("a", 0.1, 10.0, scaling=scaling_a), DesignVariable("b", -1.0, 3.0)],
                        owner="the test")
    objective = closed_form(space, a.symbol**2 + b.symbol**2, "f", "m^2")
    product = closed_form(space, a.symbol * b.symbol, "ab", "m^2")
    return OptimizationProblem(space, Objective(objective), [Constraint(product, lower=1.0)], "circle")


@pytest.mark.parametrize("hessian", ["limited-memory", "exact"])
def test_active_constraint_optimum_from_five_starts(hessian):
    """min a² + b² s.t. ab ≥ 1: the KKT point a = b = 1, f = 2, with ∇f = λ∇(ab) → λ = 2 (physical units).

    Every one of 5 starts reaches it (1e-4 in the scaled variables), the recomputed KKT residuals vanish, and the
    returned constraint multiplier is −λ σ_g/σ_f in the scaled problem (σ_f = f(start) = 13, σ_g = 1; negative: a
    lower bound is active).
    """
    problem = _circle_problem()
    result = optimize(problem, SolverSettings(hessian=hessian, starts=5))
    assert result.success and result.agreement.same_optimum
    assert len(result.runs) == 5 and all(r.converged for r in result.runs)
    best = result.optimum
    assert best.values["a"] == pytest.approx(1.0, abs=1e-6)
    assert best.values["b"] == pytest.approx(1.0, abs=1e-6)
    assert best.objective == pytest.approx(2.0, abs=1e-6)
    assert best.kkt.largest < 1e-7
    assert problem.objective_scale == pytest.approx(13.0)
    assert best.multipliers["constraints"][0] * problem.objective_scale == pytest.approx(-2.0, rel=1e-5)
    for run in result.runs:
        assert run.iterations == len(run.history) - 1
        assert run.evaluations["nlp_f"] >= run.iterations
        assert run.history[-1].kkt.largest < 1e-6


def test_stated_scale_gives_the_same_optimum():
    """A stated scale (y = a / 2) instead of log scaling does not move the optimum a = b = 1."""
    result = optimize(_circle_problem(scaling_a=2.0), SolverSettings(starts=3))
    assert result.agreement.same_optimum
    assert result.optimum.values["a"] == pytest.approx(1.0, abs=1e-6)
    assert result.problem.space.variables[0].scaled_bounds == (0.05, 5.0)


def _double_well() -> OptimizationProblem:
    """f(x) = (x² − 1)² + 0.3 x on [−2, 2], start 0.9: a global minimum near x = −1.036, a local one near x = 0.960."""
    x = Parameter("x", 0.9, "1", "the variable")
    space = DesignSpace([x], [DesignVariable("x", -2.0, 2.0, scaling="linear")], owner="the test")
    return OptimizationProblem(space, Objective(closed_form(space, (x.symbol**2 - 1) ** 2 + 0.3 * x.symbol, "f")),
                               name="double well")


def test_local_optimum_is_caught_by_the_grid_and_by_the_starts():
    """From x = 0.9 alone IPOPT (exact Hessian) ends in the local minimum: the grid's best feasible point beats it (the
    check fails). From 5 starts the best run is the global minimum (the root of f'(x) = 4x³ − 4x + 0.3 below −1) and
    the agreement check names the runs that ended in the other well."""
    roots = np.roots([4, 0, -4, 0.3]).real
    single = optimize(_double_well(), SolverSettings(starts=1, hessian="exact"))
    assert single.optimum.values["x"] == pytest.approx(roots.max(), abs=1e-6)
    check = grid_check(single, 41)
    assert check.beaten and not check.passed
    assert "local optimum" in check.verdict

    several = optimize(_double_well(), SolverSettings(starts=5, hessian="exact"))
    assert several.optimum.values["x"] == pytest.approx(roots.min(), abs=1e-6)
    assert not several.agreement.same_optimum and several.agreement.differing
    assert grid_check(several, 41).passed


def test_infeasible_problem_has_no_optimum():
    """a·b ≥ 1 and a·b ≤ 0.5 cannot both hold: no run converges, the result says so and names the violation."""
    problem = _circle_problem()
    a, b = problem.space.parameters
    low = closed_form(problem.space, a.symbol * b.symbol, "ab_low")
    infeasible = OptimizationProblem(problem.space, problem.objective,
                                     [*problem.constraints, Constraint(low, upper=0.5)], "infeasible")
    result = optimize(infeasible, SolverSettings(starts=2))
    assert not result.success
    assert all(not r.converged for r in result.runs)
    assert "no run converged" in result.status and "violates" in result.status
    with pytest.raises(Exception, match="no run converged"):
        result.optimum
    assert verify(result, grid=5) == {}
    assert "No run converged" in result_markdown(result)


def test_iteration_limit_is_not_an_optimum():
    """Stopped after 2 iterations IPOPT returns Maximum_Iterations_Exceeded: the run is not converged."""
    result = optimize(_circle_problem(), SolverSettings(max_iterations=2))
    assert not result.success
    assert result.runs[0].status == "Maximum_Iterations_Exceeded"
    assert "Maximum_Iterations_Exceeded" in result.runs[0].reason


def test_kkt_residuals_by_hand():
    """min y² + (y₂ − 2)² s.t. y₂ ≤ 1 at y = (0, 1): ∇f = (0, −2), the constraint's multiplier λ = 2 (upper bound)
    makes the Lagrangian stationary; a wrong-signed or a missing multiplier shows in the residuals."""
    gradient, jacobian = np.array([0.0, -2.0]), np.array([[0.0, 1.0]])
    bounds_y = (np.array([-5.0, -5.0]), np.array([5.0, 5.0]))
    bounds_g = (np.array([-np.inf]), np.array([1.0]))
    exact = kkt_residuals(gradient, jacobian, [0.0, 1.0], [1.0], [0.0, 0.0], [2.0], bounds_y, bounds_g)
    assert exact.largest == 0.0
    wrong = kkt_residuals(gradient, jacobian, [0.0, 1.0], [1.0], [0.0, 0.0], [-2.0], bounds_y, bounds_g)
    assert wrong.dual == 2.0 and wrong.stationarity == 4.0
    slack = kkt_residuals(gradient, jacobian, [0.0, 0.5], [0.5], [0.0, 0.0], [2.0], bounds_y, bounds_g)
    assert slack.complementarity == pytest.approx(1.0) and slack.primal == 0.0
    outside = kkt_residuals(gradient, jacobian, [0.0, 1.5], [1.5], [0.0, 0.0], [2.0], bounds_y, bounds_g)
    assert outside.primal == pytest.approx(0.5)


def test_scalings_round_trip_and_starts_fill_the_box():
    """y(v(y)) = y for each scaling; the starts are the given start, then distinct Halton points inside the box."""
    parameters = [Parameter("k", 1e9, "N/m", "k", lower=0.0), Parameter("z", 0.0, "m", "z")]
    space = DesignSpace(parameters, [DesignVariable("k", 1e8, 1e10), DesignVariable("z", -1.0, 1.0)], owner="test")
    assert [v.kind for v in space.variables] == ["log", "linear"]
    assert space.scaled(space.start) == pytest.approx([0.5, 0.5])
    y = np.array([0.3, 0.7])
    assert space.scaled(space.physical(y)) == pytest.approx(y)
    starts = space.starts(6)
    assert starts[0] == pytest.approx([0.5, 0.5])
    assert np.all((starts > 0) & (starts < 1)) and len({tuple(s) for s in starts}) == 6
    assert np.array_equal(starts, space.starts(6))
    assert space.parameter_vector(space.physical(y))[0] == pytest.approx(1e8 * 100**0.3)


def test_tied_parameters_move_together():
    """A pattern ties every matching parameter to one design value; the expansion matrix repeats it."""
    parameters = [Parameter(f"p{i}.k", 2.0, "N/m", "k", lower=0.0) for i in (1, 2, 3)] + [Parameter("q", 1.0, "1", "q")]
    space = DesignSpace(parameters, [DesignVariable("p*.k", 1.0, 4.0)], owner="test")
    assert space.member_names == ["p1.k", "p2.k", "p3.k"]
    assert space.parameter_vector(np.array([3.0])) == pytest.approx([3.0, 3.0, 3.0, 1.0])
    assert space.expansion() == pytest.approx(np.ones((3, 1)))
    with pytest.raises(ModelError, match="both set p1.k"):
        tied_members(["p*.k", "p1.k"], parameters, what="design variable", owner="test")


@pytest.mark.parametrize("variable, values, match", [
    (DesignVariable("nope", 0.0, 1.0), None, "has no parameter 'nope'"),
    (DesignVariable("x*", 0.0, 1.0), None, "the pattern matches no parameter"),
    (DesignVariable("a", -1.0, 1.0), None, "outside the valid range of a"),
    (DesignVariable("b", 5.0, 6.0), None, "lies outside its bounds"),
    (DesignVariable("b", 0.0, 3.0), {"b": 1.0}, "cannot also be given fixed values"),
])
def test_bad_design_variables_are_refused(variable, values, match):
    """Unknown names, empty patterns, bounds outside a parameter's rule, a start outside the bounds, a value twice."""
    parameters = [Parameter("a", 1.0, "m", "a", lower=0.0, lower_inclusive=False), Parameter("b", 2.0, "m", "b")]
    with pytest.raises(ModelError, match=match):
        DesignSpace(parameters, [variable], values, owner="the test")


@pytest.mark.parametrize("arguments, match", [
    (("a", 2.0, 1.0), "break the rule lower < upper"),
    (("a", 1.0, 2.0, 3.0), "start 3 lies outside its bounds"),
    (("a", -1.0, 2.0, None, "log"), "log scaling needs lower > 0"),
    (("a", 1.0, 2.0, None, "cubic"), "scaling 'cubic' must be one of"),
    (("a", 1.0, 2.0, None, -3.0), "scale -3.0 must be a finite number > 0"),
    (("a", 1.0, math.inf), "upper bound inf must be a finite number"),
])
def test_design_variable_rules(arguments, match):
    """Each rule of a design variable, broken, is named."""
    with pytest.raises(ModelError, match=match):
        DesignVariable(*arguments)


def test_exact_hessian_needs_second_derivatives():
    """A metric with first derivatives only (a Callback) cannot be used with hessian = 'exact'."""
    problem = _circle_problem()
    objective = problem.objective.function
    first_only = type(objective)(objective.name, objective.function, second_derivatives=False)
    with pytest.raises(ModelError, match="exact first derivatives only"):
        optimize(OptimizationProblem(problem.space, Objective(first_only), problem.constraints),
                 SolverSettings(hessian="exact"))


def test_functions_of_the_parameter_vector():
    """A CasADi Function of the full parameter vector (or of the design variables' parameters) is a design function:
    the same optimum a = b = 1 as the closed forms."""
    problem = _circle_problem()
    space = problem.space
    p = ca.SX.sym("p", 2)
    objective = parameter_function(space, ca.Function("f", [p], [p[0] ** 2 + p[1] ** 2]), "f")
    product = parameter_function(space, ca.Function("g", [p], [p[0] * p[1]]), "ab", members_only=True)
    result = optimize(OptimizationProblem(space, Objective(objective), [Constraint(product, lower=1.0)]))
    assert result.optimum.values["a"] == pytest.approx(1.0, abs=1e-6)
    with pytest.raises(ModelError, match="one column of the parameters"):
        parameter_function(space, ca.Function("h", [ca.SX.sym("q", 3)], [0]), "h")


def test_reference_check_and_outputs():
    """The closed-form references reproduce the optimum; the report, the data and both figures are made."""
    result = optimize(_circle_problem(), SolverSettings(starts=2))
    verify(result, grid=11)
    reference = result.checks["reference"]
    assert reference.passed and all(v.difference == 0.0 for v in reference.values)
    data = result_data(result)
    assert data["optimum"]["values"]["a"] == pytest.approx(1.0, abs=1e-6)
    assert data["checks"]["grid"]["passed"] and "limited-memory" in data["derivatives"]
    text = result_markdown(result)
    assert "Same optimum from every start" in text and "ab (multiplier" in text
    assert len(plot_convergence(result).axes) == 3
    assert plot_contours(result, result.checks["grid"]).axes
    with pytest.raises(Exception, match="three panels"):
        plot_convergence(result, axes=[None])
    assert reference_check(result).passed
