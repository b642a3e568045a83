"""Design optimisation with IPOPT: an objective and constraints of the design variables, from several starts.

**Problem.** Design variables with bounds and scalings (:class:`gearsym.design_space.DesignSpace`), an objective
and constraints that are :class:`gearsym.metric_registry.DesignFunction` s of the design values v:

    min  s_f · f(v(y)) / σ_f    subject to   g_l,i / σ_i ≤ g_i(v(y)) / σ_i ≤ g_u,i / σ_i,   y_l ≤ y ≤ y_u,

solved in the scaled variables y (a unit box for log and linear scalings), s_f = +1 (minimise) or −1 (maximise),
σ_f the objective's scale (default |f| at the given start, 1 if that is 0) and σ_i a constraint's (default its
largest finite bound in magnitude, 1 if none is non-zero) — so that the KKT residuals and IPOPT's tolerances are
relative quantities. IPOPT's own scaling is off (``nlp_scaling_method = none``): it solves exactly this problem.

**Solver.** IPOPT (Wächter & Biegler, "On the implementation of an interior-point filter line-search algorithm for
large-scale nonlinear programming", Math. Program. 106:25–57, 2006) through ``casadi.nlpsol``. First derivatives
are exact: CasADi's algorithmic differentiation of the expression graph, through the Jacobians of Callbacks (the
natural frequencies: :mod:`gearsym.frequency_metrics`). Second derivatives: ``hessian = "exact"`` — CasADi's exact
Hessian of the Lagrangian, refused when a function has no second derivatives — or ``"limited-memory"`` (the
default) — IPOPT's limited-memory quasi-Newton (L-BFGS) approximation. Bounds are not relaxed
(``bound_relax_factor = 0``): every iterate lies in the design box, where the model is valid.

**Runs.** ``starts = N`` runs IPOPT from N starts: the given start, then a deterministic space-filling set
(:meth:`gearsym.design_space.DesignSpace.starts`). For each run: IPOPT's return status; the KKT residuals
*recomputed* from the point and the multipliers IPOPT returns (:func:`gearsym.kkt.kkt_residuals`, in the scaled
problem above); iterations, function evaluations, wall time; the iterate history (IPOPT's ``iteration_callback``:
the point, objective, constraint violation and KKT residuals of every iteration). A run has **converged** when
IPOPT reports success (``Solve_Succeeded`` or ``Solved_To_Acceptable_Level``) *and* every recomputed residual is at
most ``kkt_tolerance`` — otherwise the report says why (the status, the most violated constraint). The optimum
is the best converged run; if none converged there is no optimum, and the result says so. The "same optimum"
check compares every run with it: within ``same_optimum_tolerance`` (1e-4) in the ∞-norm of the scaled variables.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gearsym.casadi_setup import ca, dense
from gearsym.design_space import DesignSpace
from gearsym.errors import AnalysisError, ModelError
from gearsym.kkt import KKTResiduals, kkt_residuals
from gearsym.metric_registry import DesignFunction

HESSIANS = ("limited-memory", "exact")
SENSES = ("minimize", "maximize")
#: IPOPT return statuses that report a solution.
SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
#: Largest recomputed KKT residual of a converged run (scaled problem: unit-box variables, O(1) functions).
KKT_TOLERANCE = 1e-6
#: Two runs found the same optimum when their scaled points differ by at most this (∞-norm).
SAME_OPTIMUM_TOLERANCE = 1e-4


@dataclass(frozen=True)
class Objective:
    """The quantity to minimise (or maximise): a scalar design function, its sense and scale σ_f (module docstring)."""

    function: DesignFunction
    sense: str = "minimize"
    scale: float | None = None

    def __post_init__(self) -> None:
        if self.function.size != 1:
            raise ModelError(f"objective {self.function.name}: an objective is one value, this metric has {self.function.size}")
        if self.sense not in SENSES:
            raise ModelError(f"objective {self.function.name}: sense {self.sense!r} must be one of {list(SENSES)}")
        _check_scale(self.scale, f"objective {self.function.name}")

    @property
    def sign(self) -> float:
        """+1 to minimise, −1 to maximise."""
        return 1.0 if self.sense == "minimize" else -1.0


@dataclass(frozen=True)
class Constraint:
    """Bounds on a design function's values: ``lower`` ≤ g ≤ ``upper`` (each for every value; None: unbounded).

    Without bounds, a metric's implied bounds apply (e.g. a separation margin ≥ 0); bounds on such a metric are
    refused. ``label`` names the constraint in reports (default the metric's name).
    """

    function: DesignFunction
    lower: float | None = None
    upper: float | None = None
    scale: float | None = None
    label: str = ""

    def __post_init__(self) -> None:
        name = self.label or self.function.name
        implied = self.function.implied_bounds
        if implied is not None and (self.lower is not None or self.upper is not None):
            raise ModelError(f"constraint {name}: the metric's bounds are implied ({implied[0]:g} ≤ value ≤ {implied[1]:g});"
                             " set its options, not lower or upper")
        if implied is None and self.lower is None and self.upper is None:
            raise ModelError(f"constraint {name}: give a lower or an upper bound (or both)")
        for key in ("lower", "upper"):
            value = getattr(self, key)
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value)):
                raise ModelError(f"constraint {name}: {key} = {value!r} must be a number")
        lower, upper = self.bounds
        if not lower <= upper:
            raise ModelError(f"constraint {name}: bounds [{lower:g}, {upper:g}] break the rule lower ≤ upper")
        _check_scale(self.scale, f"constraint {name}")

    @property
    def name(self) -> str:
        """The label, or the metric's name."""
        return self.label or self.function.name

    @property
    def bounds(self) -> tuple[float, float]:
        """(lower, upper), −∞/∞ where unbounded."""
        if self.function.implied_bounds is not None and self.lower is None and self.upper is None:
            return tuple(map(float, self.function.implied_bounds))  # type: ignore[return-value]
        return (-math.inf if self.lower is None else float(self.lower), math.inf if self.upper is None else float(self.upper))

    @property
    def scale_value(self) -> float:
        """σ: the given scale, else the largest finite bound in magnitude (1 if there is none but 0)."""
        if self.scale is not None:
            return float(self.scale)
        finite = [abs(b) for b in self.bounds if math.isfinite(b) and b != 0.0]
        return max(finite) if finite else 1.0

    def violation(self, values: np.ndarray) -> np.ndarray:
        """How far each value lies outside the bounds (0 inside), in the constraint's units."""
        lower, upper = self.bounds
        return np.maximum(np.maximum(lower - values, values - upper), 0.0)


def _check_scale(scale: float | None, what: str) -> None:
    if scale is not None and not (isinstance(scale, (int, float)) and not isinstance(scale, bool)
                                  and math.isfinite(scale) and scale > 0):
        raise ModelError(f"{what}: scale {scale!r} must be a finite number > 0")


@dataclass(frozen=True)
class SolverSettings:
    """IPOPT's settings (module docstring); ``ipopt``: further IPOPT options by name, passed as given."""

    hessian: str = "limited-memory"
    starts: int = 1
    tolerance: float = 1e-8
    max_iterations: int = 200
    kkt_tolerance: float = KKT_TOLERANCE
    same_optimum_tolerance: float = SAME_OPTIMUM_TOLERANCE
    ipopt: Mapping[str, str | int | float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.hessian not in HESSIANS:
            raise ModelError(f"solver hessian {self.hessian!r}: must be one of {list(HESSIANS)}")
        if isinstance(self.starts, bool) or not isinstance(self.starts, int) or self.starts < 1:
            raise ModelError(f"solver starts = {self.starts!r}: the number of starts must be an integer ≥ 1")
        if isinstance(self.max_iterations, bool) or not isinstance(self.max_iterations, int) or self.max_iterations < 1:
            raise ModelError(f"solver max_iterations = {self.max_iterations!r}: must be an integer ≥ 1")
        for key in ("tolerance", "kkt_tolerance", "same_optimum_tolerance"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < 1:
                raise ModelError(f"solver {key} = {value!r}: must be a number in (0, 1)")

    def ipopt_options(self) -> dict[str, Any]:
        """The options given to IPOPT."""
        options = {"tol": self.tolerance, "max_iter": self.max_iterations, "print_level": 0, "sb": "yes",
                   "nlp_scaling_method": "none", "bound_relax_factor": 0.0,
                   "hessian_approximation": self.hessian}
        options.update(self.ipopt)
        return options


class OptimizationProblem:
    """An objective and constraints over a design space, as the scaled nonlinear program of the module docstring."""

    def __init__(self, space: DesignSpace, objective: Objective, constraints: Sequence[Constraint] = (),
                 name: str = "problem") -> None:
        self.space = space
        self.objective = objective
        self.constraints = tuple(constraints)
        self.name = name
        for function in [objective.function, *(c.function for c in self.constraints)]:
            if function.function.size1_in(0) != space.size:
                raise ModelError(f"metric {function.name} takes {function.function.size1_in(0)} design values,"
                                 f" the design space has {space.size}")
        labels = [c.name for c in self.constraints]
        repeated = sorted({n for n in labels if labels.count(n) > 1})
        if repeated:
            raise ModelError(f"constraints {repeated} appear twice: give them distinct labels")
        start_value = float(objective.function(space.start)[0])
        if not math.isfinite(start_value):
            raise AnalysisError(f"objective {objective.function.name} is {start_value} at the start {space.design_values(space.start)}")
        self.objective_scale = objective.scale if objective.scale is not None else (abs(start_value) or 1.0)
        y = ca.MX.sym("y", space.size)
        v = space.physical(y)
        f = objective.sign * objective.function.function(v) / self.objective_scale
        g = ca.vertcat(*[c.function.function(v) / c.scale_value for c in self.constraints]) if self.constraints else ca.MX(0, 1)
        self.y, self.f, self.g = y, f, g
        self.lbg = np.concatenate([np.full(c.function.size, c.bounds[0] / c.scale_value) for c in self.constraints] or [np.zeros(0)])
        self.ubg = np.concatenate([np.full(c.function.size, c.bounds[1] / c.scale_value) for c in self.constraints] or [np.zeros(0)])
        self.values = ca.Function("nlp_values", [y], [f, g])
        self.derivatives = ca.Function("nlp_derivatives", [y], [ca.gradient(f, y), ca.jacobian(g, y)])

    @property
    def functions(self) -> list[DesignFunction]:
        """The objective's and the constraints' design functions."""
        return [self.objective.function, *(c.function for c in self.constraints)]

    def error_logs(self) -> list[list[str]]:
        """The distinct lists in which the functions record failed evaluations."""
        logs: dict[int, list[str]] = {}
        for function in self.functions:
            logs.setdefault(id(function.errors), function.errors)
        return list(logs.values())

    @property
    def second_derivatives(self) -> bool:
        """True if every function has second derivatives (an exact Hessian is possible)."""
        return all(f.second_derivatives for f in self.functions)

    @property
    def constraint_labels(self) -> list[str]:
        """One label per scalar constraint, e.g. ``separation: f3 vs 2·f_e``."""
        return [f"{c.name}: {label}" if c.function.size > 1 else c.name for c in self.constraints for label in c.function.labels]

    def objective_value(self, scaled_objective: float) -> float:
        """f in its own units from the scaled, signed value."""
        return float(scaled_objective) * self.objective_scale * self.objective.sign

    def evaluate(self, y: np.ndarray) -> tuple[float, np.ndarray]:
        """(objective f in its units, scaled constraint values) at scaled y."""
        f, g = self.values(np.ravel(y))
        return self.objective_value(float(f)), dense(g).ravel()

    def violation(self, g: np.ndarray) -> np.ndarray:
        """Per scalar constraint, how far the scaled values lie outside their scaled bounds."""
        return np.maximum(np.maximum(self.lbg - g, g - self.ubg), 0.0)

    def constraint_values(self, g: np.ndarray) -> dict[str, list[float]]:
        """name → the constraint's values in its own units, from scaled values."""
        out, start = {}, 0
        for c in self.constraints:
            out[c.name] = [float(x) * c.scale_value for x in g[start : start + c.function.size]]
            start += c.function.size
        return out


# ------------------------------------------------------------------------------ results
@dataclass(frozen=True)
class Iterate:
    """One IPOPT iteration: scaled point, objective (own units), scaled constraint violation and KKT residuals."""

    iteration: int
    scaled: tuple[float, ...]
    objective: float
    violation: float
    kkt: KKTResiduals

    def to_dict(self) -> dict[str, Any]:
        return {"iteration": self.iteration, "scaled": list(self.scaled), "objective": self.objective,
                "violation": self.violation, "kkt": self.kkt.to_dict()}


@dataclass(frozen=True)
class RunResult:
    """One IPOPT run from one start (module docstring)."""

    index: int
    start: tuple[float, ...]
    status: str
    converged: bool
    reason: str
    scaled: tuple[float, ...]
    values: dict[str, float]
    objective: float
    constraints: dict[str, list[float]]
    violation: float
    most_violated: str
    multipliers: dict[str, list[float]]
    kkt: KKTResiduals
    iterations: int
    evaluations: dict[str, int]
    seconds: float
    history: list[Iterate]
    failed_evaluations: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {
            "index": self.index, "start_scaled": list(self.start), "status": self.status, "converged": self.converged,
            "reason": self.reason, "scaled": list(self.scaled), "values": self.values, "objective": self.objective,
            "constraints": self.constraints, "violation": self.violation, "most_violated": self.most_violated,
            "multipliers": self.multipliers, "kkt": self.kkt.to_dict(), "iterations": self.iterations,
            "evaluations": self.evaluations, "seconds": self.seconds, "history": [i.to_dict() for i in self.history],
            "failed_evaluations": self.failed_evaluations,
        }


@dataclass(frozen=True)
class Agreement:
    """The "same optimum from every start" check: each run's ∞-distance (scaled) to the optimum (None: not converged)."""

    tolerance: float
    distances: list[float | None]

    @property
    def differing(self) -> list[int]:
        """Runs that did not converge or ended farther than the tolerance from the optimum."""
        return [i for i, d in enumerate(self.distances) if d is None or d > self.tolerance]

    @property
    def same_optimum(self) -> bool:
        """True if every run converged to the optimum within the tolerance."""
        return bool(self.distances) and not self.differing

    def to_dict(self) -> dict[str, Any]:
        return {"tolerance": self.tolerance, "distances": self.distances, "same_optimum": self.same_optimum,
                "differing_runs": self.differing}


@dataclass
class OptimizationResult:
    """Every run, the optimum (the best converged run, or None), the agreement check and further checks."""

    problem: OptimizationProblem
    settings: SolverSettings
    runs: list[RunResult]
    best: int | None
    agreement: Agreement
    seconds: float
    checks: dict[str, Any] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        """True if some run converged (there is an optimum)."""
        return self.best is not None

    @property
    def optimum(self) -> RunResult:
        """The best converged run; an :class:`AnalysisError` stating every run's status if none converged."""
        if self.best is None:
            raise AnalysisError(f"problem {self.problem.name}: no run converged — {self.status}")
        return self.runs[self.best]

    @property
    def status(self) -> str:
        """One line: the optimum and the agreement, or why there is none."""
        if self.best is None:
            closest = min(self.runs, key=lambda r: r.violation)
            reasons = "; ".join(f"run {r.index}: {r.reason}" for r in self.runs)
            return (f"no run converged ({reasons}); the least infeasible end point violates {closest.most_violated} by"
                    f" {closest.violation:.3g} (scaled)")
        best = self.runs[self.best]
        agreement = ("the same optimum from every start" if self.agreement.same_optimum
                     else f"runs {self.agreement.differing} end elsewhere or did not converge")
        return f"optimum {self.problem.objective.function.name} = {best.objective:.8g} at {best.values} (run {best.index}); {agreement}"


def _most_violated(problem: OptimizationProblem, g: np.ndarray) -> tuple[float, str]:
    violation = problem.violation(g)
    if violation.size == 0 or float(violation.max()) == 0.0:
        return 0.0, "none"
    k = int(np.argmax(violation))
    return float(violation[k]), problem.constraint_labels[k]


class _IterationRecorder(ca.Callback):
    """IPOPT's iteration callback: stores (y, g, λ_y, λ_g, f) of every iteration."""

    def __init__(self, size: int, constraints: int) -> None:
        ca.Callback.__init__(self)
        self.sizes = {"x": (size, 1), "f": (1, 1), "g": (constraints, 1), "lam_x": (size, 1),
                      "lam_g": (constraints, 1), "lam_p": (0, 1)}
        self.records: list[dict[str, np.ndarray]] = []
        self.construct("iteration_recorder", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(*self.sizes.get(ca.nlpsol_out(i), (0, 1)))

    def eval(self, arg):
        self.records.append({ca.nlpsol_out(i): np.array(arg[i], dtype=float).ravel().copy() for i in range(len(arg))})
        return [0]


def _kkt(problem: OptimizationProblem, y: np.ndarray, g: np.ndarray, lam_y: np.ndarray, lam_g: np.ndarray) -> KKTResiduals:
    gradient, jacobian = problem.derivatives(y)
    return kkt_residuals(dense(gradient), dense(jacobian), y, g, lam_y, lam_g,
                         (problem.space.scaled_lower, problem.space.scaled_upper), (problem.lbg, problem.ubg))


def _run(problem: OptimizationProblem, solver: ca.Function, recorder: _IterationRecorder, index: int,
         start: np.ndarray, settings: SolverSettings) -> RunResult:
    space = problem.space
    recorder.records = []
    logs = problem.error_logs()
    marks = [len(log) for log in logs]
    began = time.perf_counter()
    try:
        solution = solver(x0=start, lbx=space.scaled_lower, ubx=space.scaled_upper, lbg=problem.lbg, ubg=problem.ubg)
        stats = solver.stats()
        status = str(stats["return_status"])
    except RuntimeError as error:  # an evaluation raised (e.g. a refused parameter value)
        message = str(error).strip().splitlines()[-1]
        solution, stats, status = None, {}, f"evaluation error: {message}"
    seconds = time.perf_counter() - began
    if solution is None:
        last = recorder.records[-1] if recorder.records else {"x": start}
        y = np.asarray(last["x"], dtype=float)
        lam_y, lam_g = np.zeros(space.size), np.zeros(problem.lbg.size)
    else:
        y = dense(solution["x"]).ravel()
        lam_y, lam_g = dense(solution["lam_x"]).ravel(), dense(solution["lam_g"]).ravel()
    objective, g = problem.evaluate(y)
    kkt = _kkt(problem, y, g, lam_y, lam_g)
    violation, worst = _most_violated(problem, g)
    history = []
    for k, record in enumerate(recorder.records):
        ry = record["x"]
        rf, rg = problem.evaluate(ry)
        history.append(Iterate(k, tuple(map(float, ry)), rf, float(problem.violation(rg).max(initial=0.0)),
                               _kkt(problem, ry, rg, record["lam_x"], record["lam_g"])))
    failed = [message for log, mark in zip(logs, marks) for message in log[mark:]]
    succeeded = status in SUCCESS_STATUSES
    converged = succeeded and kkt.largest <= settings.kkt_tolerance
    if converged:
        reason = f"IPOPT {status}; KKT residuals ≤ {settings.kkt_tolerance:g}"
    elif succeeded:
        reason = (f"IPOPT {status}, but the recomputed KKT residuals are not ≤ {settings.kkt_tolerance:g}:"
                  f" {kkt.to_dict()}")
    else:
        reason = f"IPOPT {status}; constraint violation {violation:.3g} (scaled) in {worst}"
    if failed:
        reason += f"; {len(failed)} failed evaluation(s), the last {failed[-1]}"
    evaluations = {key[len("n_call_"):]: int(value) for key, value in stats.items() if key.startswith("n_call_nlp")}
    values = space.physical(y)
    return RunResult(
        index=index, start=tuple(map(float, start)), status=status, converged=converged, reason=reason,
        scaled=tuple(map(float, y)), values=space.design_values(values), objective=objective,
        constraints=problem.constraint_values(g), violation=violation, most_violated=worst,
        multipliers={"design_variables": list(map(float, lam_y)), "constraints": list(map(float, lam_g))},
        kkt=kkt, iterations=int(stats.get("iter_count", len(recorder.records))), evaluations=evaluations,
        seconds=seconds, history=history, failed_evaluations=failed,
    )


def optimize(problem: OptimizationProblem, settings: SolverSettings | None = None,
             log: Callable[[str], None] | None = None) -> OptimizationResult:
    """Solve ``problem`` from ``settings.starts`` starts with IPOPT (module docstring)."""
    settings = settings or SolverSettings()
    if settings.hessian == "exact" and not problem.second_derivatives:
        first_only = [f.name for f in problem.functions if not f.second_derivatives]
        raise ModelError(f"solver hessian = 'exact': metrics {first_only} have exact first derivatives only; use"
                         " hessian = 'limited-memory'")
    began = time.perf_counter()
    recorder = _IterationRecorder(problem.space.size, problem.lbg.size)
    options = {"ipopt": settings.ipopt_options(), "print_time": False, "iteration_callback": recorder}
    solver = ca.nlpsol("design_optimum", "ipopt", {"x": problem.y, "f": problem.f, "g": problem.g}, options)
    runs = []
    for index, start in enumerate(problem.space.starts(settings.starts)):
        run = _run(problem, solver, recorder, index, start, settings)
        if log is not None:
            log(f"run {index}: {run.status}, {problem.objective.function.name} = {run.objective:.8g}, "
                f"{run.iterations} iterations, {run.seconds:.2f} s")
        runs.append(run)
    converged = [r for r in runs if r.converged]
    best = min(converged, key=lambda r: problem.objective.sign * r.objective).index if converged else None
    distances: list[float | None] = []
    for run in runs:
        if best is None or not run.converged:
            distances.append(None)
        else:
            distances.append(float(np.max(np.abs(np.subtract(run.scaled, runs[best].scaled)))))
    return OptimizationResult(problem, settings, runs, best, Agreement(settings.same_optimum_tolerance, distances),
                              time.perf_counter() - began)


__all__ = ["HESSIANS", "KKT_TOLERANCE", "SAME_OPTIMUM_TOLERANCE", "Agreement", "Constraint", "Iterate", "Objective",
           "OptimizationProblem", "OptimizationResult", "RunResult", "SolverSettings", "optimize"]
