"""The optimisation problem file: every bad input names the file, the key and the rule; the command runs a problem."""

from __future__ import annotations

import argparse
import json
import tomllib

import pytest

from components.planetary.design_metrics import DESIGN_METRICS
from gearsym import ConfigError
from gearsym.problem_file import parse_problem, read_problem
from studies.optimize import build_context, builtin_problems, problem_path, register

GOOD = """
name = "placement"
[model]
config = "lin_parker_1999"
overrides = { "stage.planets" = 5 }
[[variable]]
name = "planet*_bearing.k_[xy]"
bounds = [2.0e7, 1.0e9]
[objective]
metric = "parameter.planet1_bearing.k_x"
[[constraint]]
metric = "natural_frequency.planet.1"
lower = 2000.0
[solver]
starts = 2
[solver.ipopt]
mu_strategy = "adaptive"
[verify]
grid = 5
"""


def _write(tmp_path, text: str):
    path = tmp_path / "problem.toml"
    path.write_text(text)
    return path


def test_good_problem_file_is_read(tmp_path):
    """Every table of a good file is read into the spec."""
    spec = read_problem(_write(tmp_path, GOOD), DESIGN_METRICS)
    assert spec.name == "placement" and spec.solver.starts == 2 and spec.verify.grid == 5
    assert spec.variables[0].name == "planet*_bearing.k_[xy]" and spec.variables[0].kind == "log"
    assert spec.constraints[0].lower == 2000.0 and spec.solver.ipopt == {"mu_strategy": "adaptive"}
    assert spec.with_starts(4).solver.starts == 4


@pytest.mark.parametrize("old, new, match", [
    ('name = "placement"', 'name = "placement"\nsolvr = 1', "solvr: unknown key"),
    ("bounds = [2.0e7, 1.0e9]", "bounds = [1.0e9, 2.0e7]", r"variable\[0\].bounds: .*break the rule lower < upper"),
    ("bounds = [2.0e7, 1.0e9]", "bounds = [2.0e7]", r"variable\[0\].bounds: must be \[lower, upper\]"),
    ("bounds = [2.0e7, 1.0e9]", 'bounds = [2.0e7, "big"]', r"variable\[0\].bounds: must be a finite number"),
    ("bounds = [2.0e7, 1.0e9]", "bounds = [2.0e7, 1.0e9]\nstart = 5.0e9", r"variable\[0\].start: .*lies outside its bounds"),
    ("bounds = [2.0e7, 1.0e9]", 'bounds = [-1.0, 1.0e9]\nscaling = "log"', r"variable\[0\].scaling: .*log scaling needs lower > 0"),
    ("bounds = [2.0e7, 1.0e9]", 'bounds = [2.0e7, 1.0e9]\nscaling = "cubic"', r"variable\[0\].scaling: .*must be one of"),
    ("bounds = [2.0e7, 1.0e9]", "bounds = [2.0e7, 1.0e9]\nstep = 1", r"variable\[0\].step: unknown key"),
    ('metric = "parameter.planet1_bearing.k_x"', 'metric = "ring_mas"', "objective.metric: unknown metric 'ring_mas'"),
    ('metric = "natural_frequency.planet.1"\nlower = 2000.0', 'metric = "frequency_separation"\nseparation = 0.05\nharmonics = 2\nmargin = 3',
     r"constraint\[0\].margin: unknown option of metric frequency_separation"),
    ('metric = "natural_frequency.planet.1"\nlower = 2000.0', 'metric = "frequency_separation"\nseparation = "5 %"\nharmonics = 2',
     r"constraint\[0\].separation = '5 %': must be a number"),
    ("lower = 2000.0", "lower = 2000.0\nupper = 1000.0", r"constraint\[0\]: bounds lower = 2000 > upper = 1000 break the rule"),
    ("starts = 2", "starts = 0", r"solver.starts: must be an integer ≥ 1"),
    ("starts = 2", 'starts = 2\nhessian = "bfgs"', "hessian 'bfgs': must be one of"),
    ('mu_strategy = "adaptive"', 'mu_strategy = "bogus"', r"solver.ipopt.mu_strategy = 'bogus': refused by IPOPT"),
    ('mu_strategy = "adaptive"', "no_such_option = 1", r"solver.ipopt.no_such_option = 1: refused by IPOPT \(No such IPOPT option"),
    ('mu_strategy = "adaptive"', "mu_init = [0.1]", r"solver.ipopt.mu_init = \[0.1\]: an IPOPT option is a string, an integer or a number"),
    ('mu_strategy = "adaptive"', "max_iter = \"ten\"", r"solver.ipopt.max_iter = 'ten': refused by IPOPT"),
    ("grid = 5", "grid = 1", "verify.grid: must be an integer ≥ 2"),
])
def test_bad_problem_files_name_the_key_and_the_rule(tmp_path, old, new, match):
    """Structure, types and rules of every table, metric names and options, and IPOPT's own option checks."""
    assert old in GOOD
    with pytest.raises(ConfigError, match=match):
        read_problem(_write(tmp_path, GOOD.replace(old, new, 1)), DESIGN_METRICS)


def test_missing_tables_are_named():
    """A file without variables or without an objective says which table is missing."""
    with pytest.raises(ConfigError, match="variable: give at least one"):
        parse_problem({"objective": {"metric": "ring_mass"}}, DESIGN_METRICS, "p.toml")
    with pytest.raises(ConfigError, match="objective: required table is missing"):
        parse_problem({"variable": [{"name": "a", "bounds": [0, 1]}]}, DESIGN_METRICS, "p.toml")


@pytest.fixture(scope="module")
def lin_parker():
    """The stage and model the good problem is posed on."""
    return build_context(parse_problem(tomllib.loads(GOOD), DESIGN_METRICS))


@pytest.mark.parametrize("old, new, match", [
    ('name = "planet*_bearing.k_[xy]"', 'name = "planet*_bearing.k_q"', r"variable\[0\].name: .*the pattern matches no parameter"),
    ('name = "planet*_bearing.k_[xy]"', 'name = "sun.masss"', r"variable\[0\].name: .*has no parameter 'sun.masss'; did you mean"),
    ("bounds = [2.0e7, 1.0e9]", "bounds = [-1.0e7, 1.0e9]", r"variable\[0\].bounds: .*outside the valid range"),
    ('overrides = { "stage.planets" = 5 }', 'overrides = { "stage.planets" = 5 }\nvalues = { "sun.masss" = 1.0 }',
     "model.values: .*has no parameter 'sun.masss'"),
    ('metric = "parameter.planet1_bearing.k_x"', 'metric = "ring_mass"', "objective.metric: .*lumped rigid body"),
])
def test_problem_errors_against_the_model(lin_parker, tmp_path, old, new, match):
    """Names, bounds and values checked against the built model, each error naming the key."""
    spec = read_problem(_write(tmp_path, GOOD.replace(old, new, 1)), DESIGN_METRICS)
    with pytest.raises(ConfigError, match=match):
        spec.build(lin_parker, DESIGN_METRICS, lin_parker.model)


@pytest.mark.parametrize("old, new, match", [
    ('overrides = { "stage.planets" = 5 }', 'overrides = { "stage.planets" = 5 }\nrng = "rigid"', "model.rng: unknown key"),
    ('overrides = { "stage.planets" = 5 }', 'overrides = { "stage.planets" = 5 }\nring = "wobbly"', "model.ring: .*unknown ring option"),
    ('overrides = { "stage.planets" = 5 }', 'overrides = 5', "model.overrides: must be a table"),
])
def test_model_table_errors(tmp_path, old, new, match):
    """[model]'s keys are checked before anything is built."""
    spec = read_problem(_write(tmp_path, GOOD.replace(old, new, 1)), DESIGN_METRICS)
    with pytest.raises(ConfigError, match=match):
        build_context(spec)


def test_optimize_command_writes_its_outputs(tmp_path, capsys):
    """``gearsym optimize --problem NAME --json --out DIR``: one JSON object, the files, exit status 0 when passed."""
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    assert "lin_parker_planet_bearing" in builtin_problems()
    assert problem_path("lin_parker_planet_bearing").is_file()
    args = parser.parse_args(["optimize", "--problem", "lin_parker_planet_bearing", "--starts", "2", "--json",
                              "--out", str(tmp_path)])
    assert args.handler(args) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["success"] and data["passed"] and len(data["runs"]) == 2
    assert data["optimum"]["constraints"]["lowest planet mode"][0] == pytest.approx(2000.0, rel=1e-9)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["convergence.png", "optimization.json", "optimization.md"]
    with pytest.raises(ConfigError, match="no built-in problem"):
        problem_path("no_such_problem")
    metrics = parser.parse_args(["optimize", "--metrics", "--json"])
    assert metrics.handler(metrics) == 0
    listed = {m["metric"]: m for m in json.loads(capsys.readouterr().out)}
    assert listed["frequency_separation"]["options"]["separation"]["required"]
    assert {"ring_mass", "support_stiffness_cost", "natural_frequency.<order> | <type>.<order>"} <= set(listed)
