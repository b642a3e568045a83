"""Figures of an optimisation: the convergence history of every run, and for two variables the contours.

Every function returns its figure and takes optional axes to draw into (figures are made without pyplot, so no
backend is chosen here).

* :func:`plot_convergence` — objective, constraint violation (scaled) and largest KKT residual (scaled problem)
  against the iteration, one line per start.
* :func:`plot_contours` — objective contours over the two design variables (from a
  :class:`gearsym.optimization_checks.GridCheck`), each constraint's boundary (margin 0) with its infeasible side
  shaded, every run's path, the optimum and the grid's best feasible point; logarithmic axes for log-scaled variables.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from gearsym.errors import AnalysisError
from gearsym.optimization import OptimizationResult
from gearsym.optimization_checks import GridCheck

#: Values below this are drawn at it on the logarithmic axes (a residual of exactly 0).
FLOOR = 1e-16


def plot_convergence(result: OptimizationResult, axes: Sequence[Axes] | None = None) -> Figure:
    """Objective, violation and KKT residual against the iteration, per run (module docstring); ``axes``: three."""
    if axes is None:
        figure = Figure(figsize=(7, 8))
        axes = figure.subplots(3, 1, sharex=True)
    else:
        if len(axes) != 3:
            raise AnalysisError(f"plot_convergence draws three panels; {len(axes)} axes given")
        figure = axes[0].figure
    objective = result.problem.objective.function
    for run in result.runs:
        iterations = [i.iteration for i in run.history]
        style = "-" if run.converged else ":"
        label = f"run {run.index}" + ("" if run.converged else f" ({run.status})")
        axes[0].plot(iterations, [i.objective for i in run.history], style, label=label)
        axes[1].semilogy(iterations, [max(i.violation, FLOOR) for i in run.history], style)
        axes[2].semilogy(iterations, [max(i.kkt.largest, FLOOR) for i in run.history], style)
    axes[0].set_ylabel(f"{objective.name} [{objective.unit}]")
    axes[1].set_ylabel("constraint violation (scaled)")
    axes[2].set_ylabel("largest KKT residual")
    axes[2].axhline(result.settings.kkt_tolerance, color="grey", linewidth=0.8, linestyle="--")
    axes[2].set_xlabel("IPOPT iteration")
    axes[0].legend(fontsize="small")
    axes[0].set_title(f"{result.problem.name}: convergence from {len(result.runs)} start(s)")
    figure.tight_layout()
    return figure


def plot_contours(result: OptimizationResult, grid: GridCheck, ax: Axes | None = None) -> Figure:
    """Objective and constraint contours with the runs' paths and the optimum (two variables; module docstring)."""
    space = result.problem.space
    if space.size != 2:
        raise AnalysisError(f"contours need two design variables, the problem has {space.size}")
    if ax is None:
        figure = Figure(figsize=(7, 6))
        ax = figure.subplots()
    else:
        figure = ax.figure
    physical = [np.array([space.variables[i].physical(y) for y in grid.axes[i]]) for i in range(2)]
    X, Y = np.meshgrid(physical[0], physical[1], indexing="ij")
    filled = ax.contourf(X, Y, grid.objective, levels=20, cmap="viridis", alpha=0.8)
    figure.colorbar(filled, ax=ax, label=f"{result.problem.objective.function.name} [{result.problem.objective.function.unit}]")
    colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (name, margin) in enumerate(grid.margins.items()):
        colour = colours[k % len(colours)]
        if margin.min() < 0 < margin.max():
            ax.contour(X, Y, margin, levels=[0.0], colors=[colour], linewidths=2)
            ax.contourf(X, Y, margin, levels=[margin.min() - 1, 0.0], colors="none", hatches=["//"])
        ax.plot([], [], color=colour, linewidth=2, label=f"{name} = bound (hatched: violated)")
    for run in result.runs:
        path = np.array([space.physical(np.array(i.scaled)) for i in run.history]) if run.history else np.zeros((0, 2))
        if len(path):
            ax.plot(path[:, 0], path[:, 1], ".-", color="white", linewidth=0.8, markersize=3)
            ax.plot(path[0, 0], path[0, 1], "o", color="white", markersize=5)
    if result.success:
        best = result.optimum
        ax.plot(*[best.values[v.name] for v in space.variables], "*", color="red", markersize=16, label="optimum")
    if grid.best_values is not None:
        ax.plot(*[grid.best_values[v.name] for v in space.variables], "s", color="orange", markersize=8,
                markerfacecolor="none", label="grid's best feasible point")
    for i, setter in enumerate((ax.set_xscale, ax.set_yscale)):
        if space.variables[i].kind == "log":
            setter("log")
    ax.set_xlabel(space.variables[0].name)
    ax.set_ylabel(space.variables[1].name)
    ax.set_title(f"{result.problem.name}: paths from {len(result.runs)} start(s) (white)")
    ax.legend(fontsize="small", loc="best")
    figure.tight_layout()
    return figure


__all__ = ["plot_contours", "plot_convergence"]
