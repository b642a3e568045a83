"""An optimisation result as data (JSON) and as a markdown report whose every statement is computed from the numbers."""

from __future__ import annotations

import os
import platform
from typing import Any

import numpy as np

from gearsym.optimization import OptimizationResult


def derivatives_statement(result: OptimizationResult) -> str:
    """How the derivatives were obtained, in words."""
    second = ("exact second derivatives (CasADi's Hessian of the Lagrangian)" if result.settings.hessian == "exact"
              else "second derivatives by IPOPT's limited-memory quasi-Newton (L-BFGS) approximation")
    return f"exact first derivatives (CasADi algorithmic differentiation, Callback Jacobians); {second}"


def machine() -> dict[str, Any]:
    """The machine the wall times were measured on."""
    return {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
            "cpus": os.cpu_count(), "python": platform.python_version()}


def result_data(result: OptimizationResult) -> dict[str, Any]:
    """Everything of the result as plain data."""
    problem = result.problem
    space = problem.space
    best = result.runs[result.best] if result.best is not None else None
    return {
        "problem": problem.name,
        "success": result.success,
        "status": result.status,
        "derivatives": derivatives_statement(result),
        "variables": [{"name": v.name, "parameters": list(m), "lower": v.lower, "upper": v.upper,
                       "start": float(s), "scaling": v.kind if v.kind != "scale" else float(v.scaling)}
                      for v, m, s in zip(space.variables, space.members, space.start)],
        "objective": {"metric": problem.objective.function.name, "unit": problem.objective.function.unit,
                      "sense": problem.objective.sense, "scale": problem.objective_scale},
        "constraints": [{"name": c.name, "metric": c.function.name, "unit": c.function.unit, "lower": c.bounds[0],
                         "upper": c.bounds[1], "scale": c.scale_value, "values": c.function.size,
                         "labels": list(c.function.labels)} for c in problem.constraints],
        "settings": {**{k: v for k, v in result.settings.__dict__.items() if k != "ipopt"},
                     "ipopt": result.settings.ipopt_options()},
        "optimum": None if best is None else {"run": best.index, "values": best.values, "objective": best.objective,
                                              "constraints": best.constraints, "kkt": best.kkt.to_dict()},
        "agreement": result.agreement.to_dict(),
        "checks": {name: check.to_dict() for name, check in result.checks.items()},
        "runs": [r.to_dict() for r in result.runs],
        "seconds": result.seconds,
        "machine": machine(),
    }


def _active(result: OptimizationResult) -> list[str]:
    """Constraints at (within the KKT tolerance of) a bound at the optimum, with their multipliers."""
    problem, best = result.problem, result.optimum
    out, row = [], 0
    tolerance = result.settings.kkt_tolerance
    for c in problem.constraints:
        for j, label in enumerate(c.function.labels):
            value = best.constraints[c.name][j] / c.scale_value
            lam = best.multipliers["constraints"][row]
            lower, upper = problem.lbg[row], problem.ubg[row]
            if min(abs(value - lower), abs(upper - value)) <= tolerance:
                name = c.name if c.function.size == 1 else f"{c.name}: {label}"
                out.append(f"{name} (multiplier {lam:.3g})")
            row += 1
    return out


def _bounds_at(result: OptimizationResult) -> list[str]:
    best = result.optimum
    out = []
    for v, y, (lo, hi) in zip(result.problem.space.variables, best.scaled,
                              zip(result.problem.space.scaled_lower, result.problem.space.scaled_upper)):
        if abs(y - lo) <= result.settings.kkt_tolerance:
            out.append(f"{v.name} at its lower bound")
        elif abs(hi - y) <= result.settings.kkt_tolerance:
            out.append(f"{v.name} at its upper bound")
    return out


def result_markdown(result: OptimizationResult) -> str:
    """The markdown report (statements computed from the result)."""
    problem = result.problem
    lines = [f"# Optimisation: {problem.name}", "", result.status, "",
             f"Solver: IPOPT, {derivatives_statement(result)}; {len(result.runs)} start(s); wall time"
             f" {result.seconds:.2f} s in total ({machine()['cpus']} CPUs, {machine()['platform']}).", ""]
    objective = problem.objective.function
    lines += [f"Objective: {problem.objective.sense} {objective.name} [{objective.unit}]."]
    for c in problem.constraints:
        lo, hi = c.bounds
        span = " ≤ ".join(x for x in (f"{lo:g}" if np.isfinite(lo) else "", c.name, f"{hi:g}" if np.isfinite(hi) else "") if x)
        lines.append(f"Constraint: {span} [{c.function.unit}] ({c.function.size} value(s)).")
    lines += ["", "| variable | lower | upper | start | optimum |", "|---|---|---|---|---|"]
    best = result.runs[result.best] if result.best is not None else None
    for v, s in zip(problem.space.variables, problem.space.start):
        found = f"{best.values[v.name]:.8g}" if best else "—"
        lines.append(f"| {v.name} ({v.kind}) | {v.lower:g} | {v.upper:g} | {s:g} | {found} |")
    lines += ["", "| run | status | converged | objective | iterations | evaluations f/∇f | seconds | distance to optimum |",
              "|---|---|---|---|---|---|---|---|"]
    for run, distance in zip(result.runs, result.agreement.distances):
        evaluations = f"{run.evaluations.get('nlp_f', 0)}/{run.evaluations.get('nlp_grad_f', 0)}"
        gap = "—" if distance is None else f"{distance:.2g}"
        lines.append(f"| {run.index} | {run.status} | {'yes' if run.converged else 'no: ' + run.reason} | {run.objective:.8g} |"
                     f" {run.iterations} | {evaluations} | {run.seconds:.2f} | {gap} |")
    lines.append("")
    if best is None:
        lines.append("No run converged: there is no optimum.")
        return "\n".join(lines) + "\n"
    k = best.kkt
    lines += [f"KKT residuals at the optimum (recomputed from IPOPT's multipliers, scaled problem): stationarity"
              f" {k.stationarity:.2g}, primal {k.primal:.2g}, dual {k.dual:.2g}, complementarity {k.complementarity:.2g}.",
              f"Same optimum from every start (∞-distance ≤ {result.agreement.tolerance:g} in the scaled variables): "
              + ("yes." if result.agreement.same_optimum else f"no — runs {result.agreement.differing} differ.")]
    active = _active(result) + _bounds_at(result)
    lines.append("Active at the optimum: " + (", ".join(active) if active else "nothing (an interior optimum)") + ".")
    grid = result.checks.get("grid")
    if grid is not None:
        lines.append(f"Grid check ({grid.points} points per variable, {int(grid.feasible.sum())} of {grid.objective.size}"
                     f" feasible): {'passed' if grid.passed else 'FAILED'} — {grid.verdict}.")
    reference = result.checks.get("reference")
    if reference is not None:
        for value in reference.values:
            state = "satisfied" if value.satisfied else "VIOLATED"
            difference = "" if value.difference is None else f", largest difference to the optimiser's {value.difference:.3g}"
            extent = f"{len(value.values)} value(s)"
            if value.failure:
                lines.append(f"{value.name} by {value.evaluator}: REFUSED the optimum — {value.failure}.")
            elif value.role == "objective":
                lines.append(f"Objective by {value.evaluator}: {value.values[0]:.8g}{difference}.")
            else:
                lines.append(f"{value.name} by {value.evaluator} ({extent}): {state} within {value.tolerance:.2g}{difference}.")
        if reference.without_reference:
            lines.append(f"No second evaluator for: {', '.join(reference.without_reference)}.")
    return "\n".join(lines) + "\n"


__all__ = ["derivatives_statement", "machine", "result_data", "result_markdown"]
