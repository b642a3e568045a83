"""Verification of an optimum: a dense grid over the same variables, and a second evaluation of every metric.

**Grid.** :func:`grid_check` evaluates the objective and the constraints at every point of a uniform grid of
``points`` values per scaled variable (:meth:`gearsym.design_space.DesignSpace.grid`, spacing h_i) and takes the
best feasible point (every constraint within its bounds, no tolerance). With s the sense (+1 minimise), f* the
optimum's objective, f_g the grid's best and λ, r the optimum's multipliers and remaining (scaled) constraint
violations, the rule is:

* **not beaten** — s f_g ≥ s f* − ε, ε = σ_f Σ|λ_i| r_i + 1e-9 max(|f*|, σ_f): a feasible grid point better than
  the optimum beyond what its own tiny infeasibility buys would mean a better optimum elsewhere;
* **confirmed** — s f_g − s f* ≤ R + ε, R the grid's resolution at the optimum: the largest change of the
  objective from the optimum to its neighbours one grid step away, y* + Σ_i k_i h_i e_i with k_i ∈ {−1, 0, 1}
  (clipped to the box; the 3^d − 1 neighbours for up to four variables, the 2d along the axes beyond) — the
  grid comes as close to the optimum as one cell allows. A grid too coarse for a thin feasible set fails this
  (refine the grid) rather than passing silently.

The check passes if both hold. The grid's objective and constraint margins are kept for contour plots.

**Second evaluation.** :func:`reference_check` re-evaluates every metric that has a reference (another method:
e.g. a fresh modal analysis of all modes for the natural frequencies and their separation, the time-domain steady
state for the steady-state metrics) at the optimum's parameter values and checks every constraint there, within
the reference's stated accuracy plus the optimiser's KKT tolerance; metrics without a reference are listed. A
reference that refuses the point (its error: e.g. no stable periodic state in the time domain) fails the check with
its message.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gearsym.casadi_setup import dense
from gearsym.errors import GearsymError
from gearsym.optimization import OptimizationProblem, OptimizationResult

#: Relative part of the grid rule's slack ε (module docstring).
RELATIVE_SLACK = 1e-9


@dataclass
class GridCheck:
    """The dense-grid comparison of :func:`grid_check` (module docstring)."""

    points: int
    axes: list[np.ndarray] = field(repr=False)
    objective: np.ndarray = field(repr=False)
    margins: dict[str, np.ndarray] = field(repr=False)
    feasible: np.ndarray = field(repr=False)
    optimum_objective: float
    best_objective: float | None
    best_values: dict[str, float] | None
    resolution: float
    slack: float
    beaten: bool
    confirmed: bool
    seconds: float

    @property
    def passed(self) -> bool:
        """Not beaten and confirmed."""
        return not self.beaten and self.confirmed

    @property
    def verdict(self) -> str:
        """The outcome in words, with the numbers."""
        if self.best_objective is None:
            return f"no feasible point on the {self.points}-per-variable grid: refine the grid to confirm the optimum"
        gap = self.best_objective - self.optimum_objective
        if self.beaten:
            return (f"a feasible grid point beats the optimum: {self.best_objective:.8g} against {self.optimum_objective:.8g}"
                    f" at {self.best_values} — the optimiser found a local optimum")
        if not self.confirmed:
            return (f"the grid's best feasible point ({self.best_objective:.8g}) is {abs(gap):.3g} from the optimum, more"
                    f" than the grid's resolution {self.resolution:.3g}: refine the grid to confirm")
        return (f"no feasible grid point beats the optimum; the best ({self.best_objective:.8g}) lies {abs(gap):.3g} from"
                f" it, within the grid's resolution {self.resolution:.3g}")

    def to_dict(self) -> dict[str, Any]:
        return {"points_per_variable": self.points, "points": int(self.objective.size),
                "feasible_points": int(self.feasible.sum()), "optimum_objective": self.optimum_objective,
                "best_feasible_objective": self.best_objective, "best_feasible_values": self.best_values,
                "resolution": self.resolution, "slack": self.slack, "beaten": self.beaten, "confirmed": self.confirmed,
                "passed": self.passed, "verdict": self.verdict, "seconds": self.seconds}


def _margins(problem: OptimizationProblem, g: np.ndarray) -> dict[str, np.ndarray]:
    """Per constraint, the smallest scaled margin to its bounds at every point (≥ 0 where satisfied); g: m × points."""
    out, start = {}, 0
    with np.errstate(invalid="ignore"):
        lower = g - problem.lbg[:, None]
        upper = problem.ubg[:, None] - g
    both = np.minimum(np.where(np.isnan(lower), np.inf, lower), np.where(np.isnan(upper), np.inf, upper))
    for c in problem.constraints:
        out[c.name] = both[start : start + c.function.size].min(axis=0)
        start += c.function.size
    return out


def _resolution(problem: OptimizationProblem, y: np.ndarray, spacing: np.ndarray, value: float) -> float:
    """The largest change of the objective from y to its neighbours one grid step away (module docstring)."""
    size = y.size
    steps = np.array(list(itertools.product((-1, 0, 1), repeat=size))) if size <= 4 else np.vstack([np.eye(size), -np.eye(size)])
    steps = steps[np.any(steps != 0, axis=1)]
    space = problem.space
    neighbours = np.clip(y + steps * spacing, space.scaled_lower, space.scaled_upper)
    objective = problem.objective.function
    changes = [abs(float(objective(space.physical(n))[0]) - value) for n in neighbours]
    return max(changes)


def grid_check(result: OptimizationResult, points: int) -> GridCheck:
    """Compare the optimum of ``result`` with the best feasible point of a ``points``-per-variable grid."""
    problem = result.problem
    optimum = result.optimum
    began = time.perf_counter()
    axes, grid = problem.space.grid(points)
    f, g = problem.values.map(grid.shape[0])(grid.T)
    scaled_f = dense(f).ravel()
    g = dense(g).reshape(problem.lbg.size, grid.shape[0])
    objective = np.array([problem.objective_value(x) for x in scaled_f])
    margins = _margins(problem, g)
    feasible = np.all(np.vstack([m >= 0 for m in margins.values()]), axis=0) if margins else np.ones(grid.shape[0], bool)
    sign = problem.objective.sign
    resolution = _resolution(problem, np.array(optimum.scaled), np.array([a[1] - a[0] for a in axes]),
                             optimum.objective)
    _, g_opt = problem.evaluate(np.array(optimum.scaled))
    residual = problem.violation(g_opt)
    bought = problem.objective_scale * float(np.abs(optimum.multipliers["constraints"]) @ residual) if residual.size else 0.0
    slack = bought + RELATIVE_SLACK * max(abs(optimum.objective), problem.objective_scale)
    best_objective = best_values = None
    beaten = confirmed = False
    if feasible.any():
        candidates = np.flatnonzero(feasible)
        best = int(candidates[np.argmin(sign * objective[candidates])])
        best_objective = float(objective[best])
        best_values = problem.space.design_values(problem.space.physical(grid[best]))
        beaten = sign * best_objective < sign * optimum.objective - slack
        confirmed = sign * (best_objective - optimum.objective) <= resolution + slack
    shape = (points,) * problem.space.size
    return GridCheck(points, axes, objective.reshape(shape), {k: v.reshape(shape) for k, v in margins.items()},
                     feasible.reshape(shape), optimum.objective, best_objective, best_values, resolution, slack,
                     bool(beaten), bool(confirmed), time.perf_counter() - began)


@dataclass(frozen=True)
class ReferenceValue:
    """A metric at the optimum by its reference: the values, the optimiser's, the bounds and the verdict."""

    name: str
    role: str
    evaluator: str
    values: list[float]
    optimizer_values: list[float]
    difference: float | None
    lower: float
    upper: float
    tolerance: float
    satisfied: bool
    failure: str = ""  # the second evaluator's error, if it refused the point

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass
class ReferenceCheck:
    """Every metric with a reference, re-evaluated at the optimum (module docstring)."""

    values: list[ReferenceValue]
    without_reference: list[str]
    seconds: float

    @property
    def passed(self) -> bool:
        """Every re-evaluated constraint satisfied."""
        return all(v.satisfied for v in self.values)

    def to_dict(self) -> dict[str, Any]:
        return {"passed": self.passed, "values": [v.to_dict() for v in self.values],
                "without_reference": self.without_reference, "seconds": self.seconds}


def reference_check(result: OptimizationResult) -> ReferenceCheck:
    """Re-evaluate the objective and the constraints at the optimum with their references (module docstring)."""
    problem = result.problem
    optimum = result.optimum
    began = time.perf_counter()
    space = problem.space
    values = {p.name: float(space.base[i]) for i, p in enumerate(space.parameters)}
    values.update(space.parameter_values(space.physical(np.array(optimum.scaled))))
    entries = [("objective", problem.objective.function, (-math.inf, math.inf), 0.0, [optimum.objective])]
    entries += [("constraint", c.function, c.bounds, result.settings.kkt_tolerance * c.scale_value,
                 optimum.constraints[c.name]) for c in problem.constraints]
    checked, missing = [], []
    for role, function, (lower, upper), allowed, found in entries:
        if function.reference is None:
            missing.append(function.name)
            continue
        tolerance = function.reference_tolerance + allowed
        try:
            reference = np.ravel(function.reference(values)).astype(float)
        except GearsymError as error:  # the second evaluator refuses the optimum (e.g. no stable periodic state)
            checked.append(ReferenceValue(function.name, role, function.reference_name, [], list(map(float, found)),
                                          None, float(lower), float(upper), tolerance, False, str(error)))
            continue
        difference = float(np.max(np.abs(reference - found))) if reference.size == len(found) else None
        satisfied = bool(np.all(reference >= lower - tolerance) and np.all(reference <= upper + tolerance))
        checked.append(ReferenceValue(function.name, role, function.reference_name, list(map(float, reference)),
                                      list(map(float, found)), difference, float(lower), float(upper), tolerance,
                                      satisfied))
    return ReferenceCheck(checked, missing, time.perf_counter() - began)


def verify(result: OptimizationResult, grid: int | None = None, references: bool = True) -> dict[str, Any]:
    """Run the checks on ``result`` (the grid if ``grid`` points per variable are given) and keep them in
    ``result.checks`` ("grid", "reference"); without an optimum nothing is checked."""
    if not result.success:
        return result.checks
    if grid is not None:
        result.checks["grid"] = grid_check(result, grid)
    if references:
        result.checks["reference"] = reference_check(result)
    return result.checks


__all__ = ["GridCheck", "ReferenceCheck", "ReferenceValue", "grid_check", "reference_check", "verify"]
