"""The built-in optimisation problems of studies/problems, on the 5-MW stage (rigid ring; flexible design-box ring for
``supports_and_thickness``).

Fast: every built-in problem reads and builds on its model; cheap versions (fewer harmonics, starts and grid points)
of the steady-state problems solve, and the optimum of ``softest_planet_pins`` is checked independently: the load
sharing coefficient falls as the planet bearings soften, so the optimum is the stiffness at which the second planet
mode is at its bound, found here by a root-finder on a plain modal analysis. Slow: the full problems as shipped, with
their grid and time-domain (HHT periodic steady state) checks, and the command for each name.
"""

from __future__ import annotations

import argparse
import json
import re

import numpy as np
import pytest
from scipy.optimize import brentq

from components.planetary.design_metrics import DESIGN_METRICS
from components.planetary.mode_types import classify_modes
from gearsym import modal_analysis
from gearsym.mode_pairing import mode_clusters
from gearsym.problem_file import parse_problem
from gearsym.config import load_toml
from gearsym import ConfigError
from studies.optimize import (
    build_context,
    builtin_problems,
    lightest_ring_per_support,
    parse_assignments,
    problem_path,
    register,
    run_problem,
    with_values,
)



def _cheap(name: str, starts: int, grid: int | None, harmonics: int | None = None):
    """The built-in problem with ``starts`` starts, a ``grid``-point grid (None: none), no time-domain re-check (the
    slow tests run it) and, if given, H = ``harmonics`` for its steady-state metrics."""
    data = load_toml(problem_path(name))
    for table in [data["objective"], *data.get("constraint", [])]:
        if harmonics and "harmonics" in table:
            table["harmonics"] = harmonics
    data["solver"]["starts"] = starts
    data["verify"] = {"references": False, **({"grid": grid} if grid else {})}
    return parse_problem(data, DESIGN_METRICS, name, name)


def test_every_builtin_problem_builds():
    """Each shipped problem reads, validates and builds its optimisation problem on its model."""
    names = builtin_problems()
    assert {"lightest_ring", "supports_and_thickness", "softest_planet_pins", "lin_parker_planet_bearing"} <= set(names)
    contexts = {}
    for name in names:
        spec = _cheap(name, 1, None)
        key = (spec.model.get("config"), spec.model.get("ring"), str(spec.model.get("overrides")))
        context = contexts.setdefault(key, build_context(spec))
        problem = spec.build(context, DESIGN_METRICS, context.model)
        assert np.isfinite(problem.evaluate(problem.space.scaled(problem.space.start))[0]), name


def _second_planet_mode(context, stiffness: float) -> float:
    values = {"planet1_bearing.e_y": 5e-5, **{f"planet{i}_bearing.k_{a}": stiffness for i in range(1, 6) for a in "xy"}}
    stage, model = context.stage, context.model
    modes = modal_analysis(model, values)
    types = classify_modes(model, modes, stage.central_members, stage.planet_members, elastic=[], spatial=stage.spec.spatial)
    return [c.frequency_hz for c in mode_clusters(modes, [t.type for t in types]) if c.label == "planet"][1]


def test_softest_planet_pins_cheap():
    """Two starts reach one optimum with KKT residuals ≤ 1e-6; the stiffness is the root of f_planet,2(k) = 250 Hz
    (within 1e-6 relative) and the 9-point grid confirms it."""
    spec = _cheap("softest_planet_pins", 2, 9, harmonics=32)
    context = build_context(spec)
    run = run_problem(spec, context=context)
    result = run.result
    assert run.passed and result.agreement.same_optimum, result.status
    stiffness = result.optimum.values["planet*_bearing.k_[xy]"]
    root = brentq(lambda k: _second_planet_mode(context, k) - 250.0, 2e9, 1e10, xtol=1e-3)
    assert stiffness == pytest.approx(root, rel=1e-6)
    assert result.optimum.kkt.largest <= 1e-6
    assert result.checks["grid"].passed


def test_supports_and_thickness_cheap():
    """On the flexible design-box ring, one start at H = 64 (dynamic factors within 2.8e-4 of the time-domain steady
    state, docs/numerics.md) converges (recomputed KKT residuals ≤ 1e-6) to the box's thin, soft corner γ = 1.06,
    K_t = 6e10, K_a = 2e10 N/m with both budgets inactive, and a 3-point-per-variable grid confirms it: a thinner rim
    and softer supports share the load of a mispositioned planet better (Kahraman & Vijayakar 2001, "Effect of
    internal gear flexibility on the quasi-static behavior of a planetary gear set", J. Mech. Des. 123, 408–415:
    ring rim flexibility improves the load sharing under planet position errors)."""
    run = run_problem(_cheap("supports_and_thickness", 1, 3, harmonics=64))
    result = run.result
    assert result.success and result.optimum.kkt.largest <= 1e-6, result.status
    values = result.optimum.values
    assert values["ring.gamma"] == pytest.approx(1.06, rel=1e-6)
    assert values["ring.support_transverse"] == pytest.approx(6e10, rel=1e-6)
    assert values["ring.support_axial"] == pytest.approx(2e10, rel=1e-6)
    assert result.optimum.constraints["mass budget"][0] < 3000.0
    assert result.optimum.constraints["support stiffness budget"][0] < 1.0
    assert result.checks["grid"].passed, result.checks["grid"].verdict


def test_builtin_names_are_listed(capsys):
    """``gearsym optimize --list`` names every built-in problem."""
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    args = parser.parse_args(["optimize", "--list"])
    assert args.handler(args) == 0
    assert capsys.readouterr().out.split() == builtin_problems()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["softest_planet_pins", "supports_and_thickness", "lightest_ring"])
def test_builtin_problem_command(name, tmp_path, capsys):
    """``gearsym optimize --problem NAME --json --out DIR`` for each built-in problem: an optimum that the grid does not
    beat and that the time-domain steady state (or the fresh modal analysis) confirms. ``softest_planet_pins`` and
    ``lightest_ring`` (medium supports) and ``supports_and_thickness`` (flexible design-box ring) also reach one
    optimum from all 5 starts."""
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    args = parser.parse_args(["optimize", "--problem", name, "--json", "--out", str(tmp_path)])
    status = args.handler(args)
    data = json.loads(capsys.readouterr().out)
    assert data["success"]
    assert data["checks"]["grid"]["passed"] and data["checks"]["reference"]["passed"]
    assert status == 0 and data["passed"]
    assert (tmp_path / "optimization.json").is_file() and (tmp_path / "convergence.png").is_file()


@pytest.mark.slow
def test_lightest_ring_per_support_class():
    """For each support class of the seed's Table 4 the best optimum is not beaten by the 9 × 9 grid and keeps every
    mode 5 % from f_m and 2 f_m by a fresh modal analysis. On the medium supports all 5 starts agree; on the low and
    high ones the feasible set has several pieces and some starts end in a local optimum (reported as such)."""
    runs = lightest_ring_per_support()
    assert set(runs) == {"low", "medium", "high"}
    for name, run in runs.items():
        result = run.result
        assert result.success, name
        assert not result.checks["grid"].beaten and result.checks["reference"].passed, name
    assert runs["medium"].passed


def test_set_assignments():
    """``--set PARAMETER=VALUE`` updates [model].values; a malformed one is refused naming it and the rule."""
    assert parse_assignments(["ring.support_transverse=6e10", "ring.support_axial = 2e10"]) == {
        "ring.support_transverse": 6e10, "ring.support_axial": 2e10}
    for bad in ("ring.support_transverse", "ring.support_transverse=soft", "=6e10"):
        with pytest.raises(ConfigError, match=f"--set '{re.escape(bad)}': give PARAMETER=NUMBER"):
            parse_assignments([bad])
    spec = with_values(_cheap("lightest_ring", 1, None), {"ring.support_transverse": 6e10})
    assert spec.values["ring.support_transverse"] == 6e10 and spec.values["operating.carrier_speed"] == -75.95052
