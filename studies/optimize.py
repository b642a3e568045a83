"""``gearsym optimize``: design optimisation of a planetary stage with IPOPT, from a problem file or a built-in problem.

A problem file (:mod:`gearsym.problem_file`) names the design variables, the objective and the constraints by the
metrics of :data:`components.planetary.design_metrics.DESIGN_METRICS`, the solver settings and the checks. Its
``[model]`` table says what to build:

    [model]
    config = "five_mw"                          # a built-in configuration or a TOML path (relative to the problem file)
    ring = "rigid"                              # optional: "rigid" or "flexible" (default: the configuration's)
    overrides = { "stage.planets" = 5 }         # optional configuration overrides (they change what is built)
    values = { "operating.carrier_speed" = -1.0 }   # optional parameter values (no rebuild) of the fixed parameters

:func:`run_problem` builds the model once, solves from every start (:func:`gearsym.optimization.optimize`), runs the
checks of ``[verify]`` (:func:`gearsym.optimization_checks.verify`) and returns everything; :func:`write_outputs`
writes ``optimization.json``, ``optimization.md``, ``convergence.png`` and, for two variables with a grid check,
``contours.png``. The built-in problems are the files of ``studies/problems``; ``--set PARAMETER=VALUE`` changes a
value of [model].values (e.g. the support class of ``lightest_ring``; :func:`lightest_ring_per_support` runs it for
every support class of the seed paper's Table 4).

The command's exit status is 0 when there is an optimum, every start reached it and every check passed; 1 otherwise
(the report says which failed).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from components.planetary import DEFAULT_CONFIGURATION, build, configuration_path
from components.planetary.api import with_ring_model
from components.planetary.config import load_stage
from components.planetary.design_metrics import DESIGN_METRICS, DesignContext
from gearsym import ConfigError, GearsymError
from gearsym.config import packaged_tomls, toml_source
from gearsym.optimization import OptimizationResult, optimize
from gearsym.optimization_checks import verify
from gearsym.optimization_plots import plot_contours, plot_convergence
from gearsym.optimization_report import result_data, result_markdown
from gearsym.problem_file import ProblemSpec, read_problem
from gearsym.results import write_json_atomic, write_text_atomic
from studies.figures import save_figure
from studies.thickness import PAPER_SUPPORTS

MODEL_KEYS = ("config", "ring", "overrides", "values")


def builtin_problems() -> list[str]:
    """Names of the shipped problems (file stems of ``studies/problems``)."""
    return packaged_tomls("studies", "problems")


def problem_path(name_or_path: str | Path) -> Path:
    """The file of a problem: a TOML path or a built-in name."""
    path, packaged = toml_source(name_or_path, "studies", "problems")
    if not path.is_file():
        raise ConfigError(f"--problem {name_or_path}: no such file and no built-in problem; built-in: {builtin_problems()}"
                          if packaged else f"--problem {path}: problem file not found")
    return path


def _model_table(spec: ProblemSpec) -> dict[str, Any]:
    table = dict(spec.model)
    unknown = [k for k in table if k not in MODEL_KEYS]
    if unknown:
        raise spec.error(f"model.{unknown[0]}", f"unknown key; allowed: {list(MODEL_KEYS)}")
    for key, kind in (("config", str), ("ring", str), ("overrides", Mapping)):
        if key in table and not isinstance(table[key], kind):
            raise spec.error(f"model.{key}", f"must be {'a string' if kind is str else 'a table'}, got {table[key]!r}")
    return table


def build_context(spec: ProblemSpec, config: str | Path | None = None) -> DesignContext:
    """The stage and model the problem is posed on: ``config`` (the command's --config) replaces [model].config."""
    table = _model_table(spec)
    name = config if config is not None else table.get("config")
    if config is None and name is not None and str(name).endswith(".toml") and not Path(name).is_absolute():
        name = Path(spec.source).parent / name
    stage_spec = load_stage(configuration_path(DEFAULT_CONFIGURATION if name is None else str(name)), table.get("overrides"))
    try:
        stage_spec = with_ring_model(stage_spec, table.get("ring"))
    except GearsymError as error:
        raise spec.error("model.ring", str(error)) from None
    return DesignContext(*build(stage_spec))


@dataclass
class OptimizationRun:
    """A problem, the stage and model it was solved on, the result with its checks, and the build time."""

    spec: ProblemSpec
    context: DesignContext
    result: OptimizationResult
    build_seconds: float

    @property
    def passed(self) -> bool:
        """An optimum, reached from every start, and every check passed."""
        checks = self.result.checks.values()
        return self.result.success and self.result.agreement.same_optimum and all(c.passed for c in checks)

    def data(self) -> dict[str, Any]:
        """The result's data with the problem's source and the build time."""
        return {"source": self.spec.source, "description": self.spec.description, "model": self.context.model.name,
                "coordinates": self.context.model.size, "build_seconds": self.build_seconds, "passed": self.passed,
                **result_data(self.result)}


def with_values(spec: ProblemSpec, values: Mapping[str, float]) -> ProblemSpec:
    """The problem with [model].values updated by ``values`` (parameter name → value; checked when it is built)."""
    return replace(spec, model={**spec.model, "values": {**spec.values, **values}})


def parse_assignments(assignments: list[str]) -> dict[str, float]:
    """``["ring.support_transverse=6e10", …]`` → {name: value}; a malformed one is refused naming it."""
    out = {}
    for text in assignments:
        name, sep, value = text.partition("=")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep or not name.strip():
            raise ConfigError(f"--set {text!r}: give PARAMETER=NUMBER, e.g. ring.support_transverse=6e10")
    return out


def run_problem(problem: str | Path | ProblemSpec, *, config: str | Path | None = None, starts: int | None = None,
                values: Mapping[str, float] | None = None, context: DesignContext | None = None,
                log: Callable[[str], None] | None = None) -> OptimizationRun:
    """Solve a problem (a built-in name, a file or a read spec) and verify its optimum (module docstring).

    ``config`` replaces the problem's [model].config; ``starts`` its number of starts; ``values`` updates its
    [model].values (parameters that are not design variables, no rebuild); ``context`` is a stage and model already
    built for it (not rebuilt).
    """
    spec = problem if isinstance(problem, ProblemSpec) else read_problem(problem_path(problem), DESIGN_METRICS)
    if starts is not None:
        spec = spec.with_starts(starts)
    if values:
        spec = with_values(spec, values)
    began = time.perf_counter()
    context = context or build_context(spec, config)
    build_seconds = time.perf_counter() - began
    optimization = spec.build(context, DESIGN_METRICS, context.model)
    result = optimize(optimization, spec.solver, log=log)
    verify(result, grid=spec.verify.grid, references=spec.verify.references)
    return OptimizationRun(spec, context, result, build_seconds)


def lightest_ring_per_support(supports: Mapping[str, tuple[float, float]] | None = None, *,
                              starts: int | None = None, log: Callable[[str], None] | None = None
                              ) -> dict[str, OptimizationRun]:
    """The built-in problem ``lightest_ring`` for each support class (name → (K_t, K_a) [N/m]; default the seed
    paper's Table 4, :data:`studies.thickness.PAPER_SUPPORTS`), on one model built once."""
    spec = read_problem(problem_path("lightest_ring"), DESIGN_METRICS)
    context = build_context(spec)
    runs = {}
    for name, (transverse, axial) in (supports or PAPER_SUPPORTS).items():
        values = {"ring.support_transverse": transverse, "ring.support_axial": axial}
        runs[name] = run_problem(spec, starts=starts, values=values, context=context, log=log)
    return runs


def write_outputs(run: OptimizationRun, out: Path) -> list[Path]:
    """Write optimization.json, optimization.md, convergence.png (and contours.png for two variables with a grid)."""
    written = [write_json_atomic(out / "optimization.json", run.data()),
               write_text_atomic(out / "optimization.md", result_markdown(run.result)),
               save_figure(plot_convergence(run.result), out / "convergence.png")]
    grid = run.result.checks.get("grid")
    if grid is not None and run.result.problem.space.size == 2:
        written.append(save_figure(plot_contours(run.result, grid), out / "contours.png"))
    return written


def _optimize(args: argparse.Namespace) -> int:
    if args.list:
        for name in builtin_problems():
            print(name)
        return 0
    if args.metrics:
        metrics = DESIGN_METRICS.describe()
        if args.json:
            print(json.dumps(metrics, indent=2))
            return 0
        for metric in metrics:
            print(f"{metric['metric']:<36} [{metric['unit']}] {metric['description']}")
            for name, option in metric["options"].items():
                given = "required" if option["required"] else f"default {option['default']}"
                print(f"{'':<38}{name} ({option['type']}, {option['rule']}; {given}): {option['description']}")
        return 0
    if not args.problem:
        raise ConfigError("--problem: give a built-in problem name or a problem file (gearsym optimize --list)")
    log = None if args.json else (lambda message: print(message, file=sys.stderr, flush=True))
    run = run_problem(args.problem, config=args.config, starts=args.starts, values=parse_assignments(args.set or []),
                      log=log)
    written = write_outputs(run, Path(args.out)) if args.out else []
    if args.json:
        print(json.dumps(run.data(), indent=2, default=float))
    else:
        print(result_markdown(run.result))
        for path in written:
            print(f"written: {path}")
    return 0 if run.passed else 1


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``gearsym optimize`` to the ``gearsym`` parser."""
    parser = commands.add_parser("optimize", help="design optimisation with IPOPT (a problem file or a built-in problem)")
    parser.add_argument("--problem", metavar="NAME|FILE.toml", help="built-in problem name or problem file")
    parser.add_argument("--config", metavar="PATH", help="configuration file or built-in name (replaces the problem's)")
    parser.add_argument("--starts", type=int, metavar="N", help="number of starts (replaces the problem's)")
    parser.add_argument("--set", action="append", metavar="PARAMETER=VALUE",
                        help="a parameter value for [model].values (repeatable), e.g. ring.support_transverse=6e10")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    parser.add_argument("--out", metavar="DIR", help="write optimization.json, optimization.md and the figures into DIR")
    parser.add_argument("--list", action="store_true", help="list the built-in problems")
    parser.add_argument("--metrics", action="store_true", help="list the metrics an objective or constraint may name")
    parser.set_defaults(handler=_optimize)
