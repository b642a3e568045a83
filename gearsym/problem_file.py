"""The optimisation problem file (TOML): design variables, objective, constraints, solver and checks, validated.

Format (SI units; every table but ``[model]`` is read here, ``[model]`` by the caller that builds the model)::

    name = "lightest_ring"                # optional (default: the file's stem)
    description = "…"                     # optional

    [model]                               # what to build and the values of the parameters that are not varied:
    values = { "operating.carrier_speed" = -1.19 }     # parameter values (no rebuild); other keys: the caller's

    [[variable]]                          # one per design variable
    name = "ring.gamma"                   # a model parameter, or a pattern tying several: "planet*_bearing.k_x"
    bounds = [1.06, 1.30]                 # lower < upper, within the parameter's valid range
    start = 1.1                           # optional, within the bounds (default: the parameter's value)
    scaling = "linear"                    # optional: "log" (default if lower > 0), "linear", or a scale (number)

    [objective]
    metric = "ring_mass"                  # a registered metric (its options as further keys)
    sense = "minimize"                    # optional: "minimize" (default) or "maximize"
    scale = 1000.0                        # optional, > 0 (default: |objective| at the start)

    [[constraint]]                        # any number
    metric = "natural_frequency.planet.1"
    lower = 2000.0                        # lower and/or upper (none for metrics with implied bounds)
    label = "planet mode"                 # optional name in reports (default: the metric)
    scale = 2000.0                        # optional, > 0 (default: the largest bound in magnitude)

    [solver]                              # optional
    hessian = "limited-memory"            # or "exact"
    starts = 5                            # ≥ 1
    tolerance = 1e-8                      # IPOPT's tol
    max_iterations = 200
    kkt_tolerance = 1e-6                  # recomputed KKT residuals of a converged run
    [solver.ipopt]                        # further IPOPT options (strings, integers, numbers), checked by IPOPT
    mu_strategy = "adaptive"

    [verify]                              # optional
    grid = 9                              # points per variable of the dense-grid check (omit: no grid)
    references = true                     # re-evaluate the metrics with their references (default true)

:func:`read_problem` checks the structure, every type and rule, the metric names and options (against a
:class:`gearsym.metric_registry.MetricRegistry`) and the IPOPT options, before any model is built; every error
is a :class:`gearsym.ConfigError` naming the file, the key and the rule. :meth:`ProblemSpec.build` then checks the
variables against the model (unknown parameter, bounds outside a parameter's valid range, a start outside the
bounds) and builds the :class:`gearsym.optimization.OptimizationProblem`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gearsym.casadi_setup import ca
from gearsym.config import load_toml
from gearsym.design_space import DesignSpace, DesignVariable, design_space
from gearsym.errors import ConfigError, GearsymError
from gearsym.metric_registry import MetricRegistry
from gearsym.model import Model
from gearsym.optimization import SENSES, Constraint, Objective, OptimizationProblem, SolverSettings

TOP_KEYS = ("name", "description", "model", "variable", "objective", "constraint", "solver", "verify")
VARIABLE_KEYS = ("name", "bounds", "start", "scaling")
OBJECTIVE_KEYS = ("metric", "sense", "scale")
CONSTRAINT_KEYS = ("metric", "lower", "upper", "scale", "label")
SOLVER_KEYS = ("hessian", "starts", "tolerance", "max_iterations", "kkt_tolerance", "ipopt")
VERIFY_KEYS = ("grid", "references")


@dataclass(frozen=True)
class MetricUse:
    """A metric as the objective or a constraint: its name, options, bounds, scale, sense and where it was given."""

    key: str
    metric: str
    options: Mapping[str, Any]
    lower: float | None = None
    upper: float | None = None
    scale: float | None = None
    sense: str = "minimize"
    label: str = ""


@dataclass(frozen=True)
class VerifySpec:
    """The checks of the optimum: grid points per variable (None: no grid), references on or off."""

    grid: int | None = None
    references: bool = True


@dataclass(frozen=True)
class ProblemSpec:
    """A validated problem file (module docstring); ``model`` is its ``[model]`` table as given."""

    name: str
    description: str
    source: str
    model: Mapping[str, Any]
    variables: tuple[DesignVariable, ...]
    objective: MetricUse
    constraints: tuple[MetricUse, ...]
    solver: SolverSettings
    verify: VerifySpec = field(default_factory=VerifySpec)

    def with_starts(self, starts: int) -> ProblemSpec:
        """The same problem with another number of starts."""
        try:
            solver = SolverSettings(**{**self.solver.__dict__, "starts": starts})
        except GearsymError as error:
            raise ConfigError(f"--starts: {error}") from None
        return ProblemSpec(self.name, self.description, self.source, self.model, self.variables, self.objective,
                           self.constraints, solver, self.verify)

    @property
    def values(self) -> dict[str, float]:
        """[model].values: the parameter values of the parameters that are not design variables."""
        return dict(self.model.get("values", {}))

    def error(self, key: str, message: str) -> ConfigError:
        """A ConfigError naming this file and ``key``."""
        return ConfigError(f"{self.source}: {key}: {message}")

    def space(self, model: Model) -> DesignSpace:
        """The design space of the variables on ``model``, each variable checked against it (errors name the key)."""
        try:
            model.parameter_values(self.values)
        except GearsymError as error:
            raise self.error("model.values", str(error)) from None
        for i, variable in enumerate(self.variables):
            try:
                design_space(model, [variable], self._others(variable))
            except GearsymError as error:
                raise self.error(f"variable[{i}].{getattr(error, 'key', 'name')}", str(error)) from None
        try:
            return design_space(model, self.variables, self.values)
        except GearsymError as error:
            raise self.error("variable", str(error)) from None

    def _others(self, variable: DesignVariable) -> dict[str, float]:
        """[model].values without the parameters a variable names exactly (their overlap is checked with all)."""
        return {k: v for k, v in self.values.items() if k != variable.name}

    def build(self, context: Any, registry: MetricRegistry, model: Model) -> OptimizationProblem:
        """The optimisation problem on ``model`` (metrics built on ``context`` from ``registry``)."""
        space = self.space(model)

        def metric(use: MetricUse):
            try:
                return registry.build(context, use.metric, space, use.options, where=use.key)
            except GearsymError as error:
                raise self.error(f"{use.key}.metric", str(error)) from None

        try:
            objective = Objective(metric(self.objective), self.objective.sense, self.objective.scale)
            constraints = []
            for use in self.constraints:
                try:
                    constraints.append(Constraint(metric(use), use.lower, use.upper, use.scale, use.label))
                except ConfigError:
                    raise
                except GearsymError as error:
                    raise self.error(use.key, str(error)) from None
            return OptimizationProblem(space, objective, constraints, self.name)
        except ConfigError:
            raise
        except GearsymError as error:
            raise self.error("objective", str(error)) from None


# ------------------------------------------------------------------------------ reading
def _table(data: Any, key: str, source: str) -> dict[str, Any]:
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: {key}: must be a table, got {type(data).__name__}")
    return dict(data)


def _unknown(table: Mapping[str, Any], allowed: tuple[str, ...], key: str, source: str) -> None:
    unknown = [k for k in table if k not in allowed]
    if unknown:
        where = f"{key}.{unknown[0]}" if key else unknown[0]
        raise ConfigError(f"{source}: {where}: unknown key; allowed: {list(allowed)}")


def _number(value: Any, key: str, source: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{source}: {key}: must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ConfigError(f"{source}: {key}: must be > 0, got {value!r}")
    return float(value)


def _integer(value: Any, key: str, source: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(f"{source}: {key}: must be an integer ≥ {minimum}, got {value!r}")
    return value


def _variable(data: Any, i: int, source: str) -> DesignVariable:
    key = f"variable[{i}]"
    table = _table(data, key, source)
    _unknown(table, VARIABLE_KEYS, key, source)
    for required in ("name", "bounds"):
        if required not in table:
            raise ConfigError(f"{source}: {key}.{required}: required key is missing")
    if not isinstance(table["name"], str) or not table["name"]:
        raise ConfigError(f"{source}: {key}.name: must be a parameter name or pattern (a string)")
    bounds = table["bounds"]
    if not isinstance(bounds, list) or len(bounds) != 2:
        raise ConfigError(f"{source}: {key}.bounds: must be [lower, upper], got {bounds!r}")
    lower, upper = (_number(b, f"{key}.bounds", source) for b in bounds)
    start = _number(table["start"], f"{key}.start", source) if "start" in table else None
    scaling = table.get("scaling")
    if scaling is not None and not isinstance(scaling, str):
        scaling = _number(scaling, f"{key}.scaling", source, positive=True)
    try:
        return DesignVariable(table["name"], lower, upper, start, scaling)
    except GearsymError as error:
        raise ConfigError(f"{source}: {key}.{getattr(error, 'key', 'name')}: {error}") from None


def _metric_use(data: Any, key: str, allowed: tuple[str, ...], registry: MetricRegistry, source: str) -> MetricUse:
    table = _table(data, key, source)
    if "metric" not in table:
        raise ConfigError(f"{source}: {key}.metric: required key is missing")
    name = table["metric"]
    try:
        registry.resolve(name)
    except GearsymError as error:
        raise ConfigError(f"{source}: {key}.metric: {error}") from None
    options = {k: v for k, v in table.items() if k not in allowed}
    try:
        registry.check_options(name, options, key)
    except GearsymError as error:
        raise ConfigError(f"{source}: {error}") from None
    bounds = {}
    for bound in ("lower", "upper", "scale"):
        if bound in table and bound in allowed:
            bounds[bound] = _number(table[bound], f"{key}.{bound}", source, positive=bound == "scale")
    if "lower" in bounds and "upper" in bounds and not bounds["lower"] <= bounds["upper"]:
        raise ConfigError(f"{source}: {key}: bounds lower = {bounds['lower']:g} > upper = {bounds['upper']:g} break the"
                          " rule lower ≤ upper")
    sense = table.get("sense", "minimize")
    if sense not in SENSES:
        raise ConfigError(f"{source}: {key}.sense: must be one of {list(SENSES)}, got {sense!r}")
    label = table.get("label", "")
    if not isinstance(label, str):
        raise ConfigError(f"{source}: {key}.label: must be a string, got {label!r}")
    return MetricUse(key, name, options, bounds.get("lower"), bounds.get("upper"), bounds.get("scale"), sense, label)


def check_ipopt_options(options: Mapping[str, Any], key: str, source: str) -> dict[str, Any]:
    """IPOPT options checked by IPOPT itself (a one-variable solver is made with each); errors name the option."""
    x = ca.SX.sym("x")
    for name, value in options.items():
        if isinstance(value, bool) or not isinstance(value, (str, int, float)):
            raise ConfigError(f"{source}: {key}.{name} = {value!r}: an IPOPT option is a string, an integer or a number"
                              " (IPOPT's yes/no options are the strings \"yes\" and \"no\")")
        try:
            ca.nlpsol("option_check", "ipopt", {"x": x, "f": x**2},
                      {"ipopt": {"print_level": 0, "sb": "yes", name: value}, "print_time": False})
        except RuntimeError as error:
            message = str(error).strip().splitlines()[-1].split(": ", 1)[-1]
            raise ConfigError(f"{source}: {key}.{name} = {value!r}: refused by IPOPT ({message})") from None
    return dict(options)


def _solver(data: Any, source: str) -> SolverSettings:
    table = _table(data, "solver", source)
    _unknown(table, SOLVER_KEYS, "solver", source)
    arguments: dict[str, Any] = {}
    if "hessian" in table:
        arguments["hessian"] = table["hessian"]
    for name, minimum in (("starts", 1), ("max_iterations", 1)):
        if name in table:
            arguments[name] = _integer(table[name], f"solver.{name}", source, minimum)
    for name in ("tolerance", "kkt_tolerance"):
        if name in table:
            arguments[name] = _number(table[name], f"solver.{name}", source, positive=True)
    if "ipopt" in table:
        arguments["ipopt"] = check_ipopt_options(_table(table["ipopt"], "solver.ipopt", source), "solver.ipopt", source)
    try:
        return SolverSettings(**arguments)
    except GearsymError as error:
        raise ConfigError(f"{source}: solver: {error}") from None


def _verify(data: Any, source: str) -> VerifySpec:
    table = _table(data, "verify", source)
    _unknown(table, VERIFY_KEYS, "verify", source)
    grid = _integer(table["grid"], "verify.grid", source, 2) if "grid" in table else None
    references = table.get("references", True)
    if not isinstance(references, bool):
        raise ConfigError(f"{source}: verify.references: must be true or false, got {references!r}")
    return VerifySpec(grid, references)


def parse_problem(data: Mapping[str, Any], registry: MetricRegistry, source: str = "problem", name: str = "problem") -> ProblemSpec:
    """A :class:`ProblemSpec` from a parsed problem file (module docstring); ``name``: its default name."""
    _unknown(data, TOP_KEYS, "", source)
    model = _table(data.get("model", {}), "model", source)
    if "values" in model:
        values = _table(model["values"], "model.values", source)
        for key, value in values.items():
            _number(value, f"model.values.{key}", source)
    variables = data.get("variable")
    if not isinstance(variables, list) or not variables:
        raise ConfigError(f"{source}: variable: give at least one [[variable]] table")
    parsed = tuple(_variable(v, i, source) for i, v in enumerate(variables))
    names = [v.name for v in parsed]
    for i, n in enumerate(names):
        if n in names[:i]:
            raise ConfigError(f"{source}: variable[{i}].name: {n!r} is already variable[{names.index(n)}]")
    if "objective" not in data:
        raise ConfigError(f"{source}: objective: required table is missing")
    objective = _metric_use(data["objective"], "objective", OBJECTIVE_KEYS, registry, source)
    constraints = data.get("constraint", [])
    if not isinstance(constraints, list):
        raise ConfigError(f"{source}: constraint: must be an array of tables ([[constraint]])")
    uses = tuple(_metric_use(c, f"constraint[{i}]", CONSTRAINT_KEYS, registry, source) for i, c in enumerate(constraints))
    solver = _solver(data.get("solver", {}), source)
    verify = _verify(data.get("verify", {}), source)
    title = data.get("name", name)
    description = data.get("description", "")
    for key, value in (("name", title), ("description", description)):
        if not isinstance(value, str):
            raise ConfigError(f"{source}: {key}: must be a string, got {value!r}")
    return ProblemSpec(title, description, source, model, parsed, objective, uses, solver, verify)


def read_problem(path: str | Path, registry: MetricRegistry) -> ProblemSpec:
    """Read and validate a problem file (module docstring)."""
    path = Path(path)
    return parse_problem(load_toml(path), registry, str(path), path.stem)


__all__ = ["MetricUse", "ProblemSpec", "VerifySpec", "check_ipopt_options", "parse_problem", "read_problem"]
