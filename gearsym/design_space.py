"""Design variables of an optimisation: model parameters with bounds, a start and a scaling, and their box.

A :class:`DesignVariable` names one model parameter, or a shell-style pattern (``planet*_bearing.k_x``) that ties
every parameter it matches to one value (:func:`tied_members`), with bounds l < u, an optional start (default: the
parameter's value) and a scaling. The optimiser works in the scaled variable y of each design variable:

* ``"log"`` (the default when l > 0): y = ln(v / l) / ln(u / l) ∈ [0, 1] — a step in y is a relative change of v,
  right for stiffnesses, masses and other positive quantities spanning a range;
* ``"linear"`` (the default otherwise): y = (v − l) / (u − l) ∈ [0, 1];
* a stated scale s > 0 (a number): y = v / s ∈ [l/s, u/s].

The box of the first two is the unit cube, so a distance in y is a fraction of the range (e.g. the "same optimum
within 1e-4" of :mod:`gearsym.optimization`). :class:`DesignSpace` holds the variables bound to a parameter set (a
model's :attr:`gearsym.Model.parameters`) and the values of the others; it maps y ↔ v and embeds v in the full
parameter vector p. Starts for several runs (:meth:`DesignSpace.starts`) are the given start followed by the
points of the Halton sequence in the box (unscrambled, so deterministic, its first point — the origin — skipped:
Halton, "On the efficiency of certain quasi-random sequences of points in evaluating multi-dimensional
integrals", Numer. Math. 2:84–90, 1960); a dense check grid (:meth:`DesignSpace.grid`) is uniform in y.

Rules (each broken one raises :class:`gearsym.ModelError` naming the variable and the rule): bounds finite with
l < u; both bounds within the valid range of every parameter the variable sets; the start within [l, u]; log
scaling only with l > 0; a stated scale finite and > 0; no parameter set by two variables.
"""

from __future__ import annotations

import difflib
import fnmatch
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from gearsym.casadi_setup import ca
from gearsym.errors import ModelError
from gearsym.symbols import Parameter

SCALINGS = ("log", "linear")
#: Largest number of points of a check grid (points per variable ** variables).
MAX_GRID_POINTS = 40_000


def tied_members(
    names: Sequence[str],
    parameters: Sequence[Parameter],
    *,
    what: str,
    owner: str,
    lookup: Callable[[str], Parameter] | None = None,
) -> list[tuple[str, ...]]:
    """The parameter names each entry of ``names`` sets: the name itself, or every parameter a pattern (``*?[``)
    matches, tied to one value.

    Refused (:class:`ModelError` naming the ``what`` entry): an unknown name (``lookup`` gives the message, e.g.
    :meth:`gearsym.Model.parameter`), a pattern that matches nothing of ``owner``, a parameter set by two entries.
    """
    available = [p.name for p in parameters]
    known = set(available)
    owners: dict[str, str] = {}
    out = []
    for name in names:
        if any(ch in name for ch in "*?["):
            members = tuple(n for n in available if fnmatch.fnmatchcase(n, name))
            if not members:
                raise ModelError(f"{what} {name}: the pattern matches no parameter of {owner}")
        elif name in known:
            members = (name,)
        else:
            try:
                if lookup is None:
                    raise ModelError(f"{owner} has no parameter {name!r}")
                members = (lookup(name).name,)
            except ModelError as error:
                close = difflib.get_close_matches(name, available, n=3)
                hint = f"; did you mean {close}?" if close else ""
                raise ModelError(f"{what} {name}: {error}{hint}") from None
        for member in members:
            if member in owners:
                raise ModelError(f"{what}s {owners[member]} and {name} both set {member}")
            owners[member] = name
        out.append(members)
    return out


def _error(key: str, message: str) -> ModelError:
    """A ModelError that remembers the design variable's field it is about (``key``), for file readers."""
    error = ModelError(message)
    error.key = key  # type: ignore[attr-defined]
    return error


def _finite_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


@dataclass(frozen=True)
class DesignVariable:
    """A design variable: a parameter name or tying pattern, bounds, start (None: the parameter's value), scaling.

    ``scaling``: "log", "linear", a stated scale (a number > 0), or None for the default (log if lower > 0).
    """

    name: str
    lower: float
    upper: float
    start: float | None = None
    scaling: str | float | None = None

    def __post_init__(self) -> None:
        for key in ("lower", "upper"):
            if not _finite_number(getattr(self, key)):
                raise _error("bounds", f"design variable {self.name}: {key} bound {getattr(self, key)!r} must be a finite number")
        if not self.lower < self.upper:
            raise _error("bounds", f"design variable {self.name}: bounds [{self.lower:g}, {self.upper:g}] break the rule"
                                   " lower < upper")
        if self.start is not None:
            if not _finite_number(self.start):
                raise _error("start", f"design variable {self.name}: start {self.start!r} must be a finite number")
            if not self.lower <= self.start <= self.upper:
                raise _error("start", f"design variable {self.name}: start {self.start:g} lies outside its bounds"
                                      f" [{self.lower:g}, {self.upper:g}]")
        scaling = self.scaling
        if isinstance(scaling, str):
            if scaling not in SCALINGS:
                raise _error("scaling", f"design variable {self.name}: scaling {scaling!r} must be one of"
                                        f" {list(SCALINGS)} or a scale (a number > 0)")
            if scaling == "log" and self.lower <= 0:
                raise _error("scaling", f"design variable {self.name}: log scaling needs lower > 0, got lower ="
                                        f" {self.lower:g}")
        elif scaling is not None and not (_finite_number(scaling) and scaling > 0):
            raise _error("scaling", f"design variable {self.name}: scale {scaling!r} must be a finite number > 0")

    @property
    def kind(self) -> str:
        """"log", "linear" or "scale"."""
        if self.scaling is None:
            return "log" if self.lower > 0 else "linear"
        return self.scaling if isinstance(self.scaling, str) else "scale"

    def scaled(self, value):
        """y of a value v (NumPy or CasADi)."""
        lib = ca if isinstance(value, (ca.MX, ca.SX)) else np
        if self.kind == "log":
            return lib.log(value / self.lower) / math.log(self.upper / self.lower)
        if self.kind == "linear":
            return (value - self.lower) / (self.upper - self.lower)
        return value / float(self.scaling)

    def physical(self, y):
        """v of a scaled value y (NumPy or CasADi)."""
        lib = ca if isinstance(y, (ca.MX, ca.SX)) else np
        if self.kind == "log":
            return self.lower * lib.exp(y * math.log(self.upper / self.lower))
        if self.kind == "linear":
            return self.lower + y * (self.upper - self.lower)
        return y * float(self.scaling)

    @property
    def scaled_bounds(self) -> tuple[float, float]:
        """The box of y: [0, 1], or [l/s, u/s] for a stated scale."""
        return (0.0, 1.0) if self.kind != "scale" else (self.lower / float(self.scaling), self.upper / float(self.scaling))


class DesignSpace:
    """Design variables bound to a parameter set, with the values of the other parameters (module docstring).

    ``parameters``: the parameter vector's entries in order (a model's :attr:`gearsym.Model.parameters`);
    ``values``: values of parameters that are not design variables (default: their own); ``lookup``: the
    parameter of a name, raising a helpful :class:`ModelError` for names outside ``parameters`` (e.g.
    :meth:`gearsym.Model.parameter`, which names fixed parameters); ``owner``: how messages name the set.
    """

    def __init__(
        self,
        parameters: Sequence[Parameter],
        variables: Sequence[DesignVariable],
        values: Mapping[str, float] | None = None,
        *,
        lookup: Callable[[str], Parameter] | None = None,
        owner: str = "the model",
    ) -> None:
        if not variables:
            raise ModelError("design space: give at least one design variable")
        self.parameters = tuple(parameters)
        self.variables = tuple(variables)
        self.owner = owner
        index = {p.name: i for i, p in enumerate(self.parameters)}
        self.members = tied_members([v.name for v in self.variables], self.parameters, what="design variable",
                                    owner=owner, lookup=lookup)
        base = np.array([p.value for p in self.parameters], dtype=float)
        for name, value in (values or {}).items():
            if name not in index:
                if lookup is not None:
                    lookup(name)
                raise ModelError(f"value of {name}: {owner} has no parameter {name!r}")
            base[index[name]] = self.parameters[index[name]].check(float(value))
        tied = {m for members in self.members for m in members}
        fixed = sorted(tied & set(values or {}))
        if fixed:
            raise ModelError(f"parameters {fixed} are design variables and cannot also be given fixed values")
        self.base = base
        self.member_index = [[index[m] for m in members] for members in self.members]
        starts = []
        for variable, rows in zip(self.variables, self.member_index):
            for row in rows:
                for bound in (variable.lower, variable.upper):
                    try:
                        self.parameters[row].check(bound)
                    except ModelError as error:
                        raise _error("bounds", f"design variable {variable.name}: bound {bound:g} is outside the valid"
                                               f" range of {self.parameters[row].name}: {error}") from None
            starts.append(self._start(variable, rows))
        self.start = np.array(starts)

    def _start(self, variable: DesignVariable, rows: list[int]) -> float:
        if variable.start is not None:
            return float(variable.start)
        current = {self.parameters[r].name: float(self.base[r]) for r in rows}
        if len(set(current.values())) > 1:
            listed = ", ".join(f"{n} = {v:g}" for n, v in current.items())
            raise _error("start", f"design variable {variable.name} ties parameters of different values ({listed}):"
                                  " give a start")
        start = next(iter(current.values()))
        if not variable.lower <= start <= variable.upper:
            raise _error("start", f"design variable {variable.name}: its start (the parameter's value {start:g}) lies"
                                  f" outside its bounds [{variable.lower:g}, {variable.upper:g}]; give a start")
        return start

    # ------------------------------------------------------------------ sizes and names
    @property
    def size(self) -> int:
        """Number of design variables."""
        return len(self.variables)

    @property
    def names(self) -> list[str]:
        """The design variables' names (or patterns)."""
        return [v.name for v in self.variables]

    @property
    def member_names(self) -> list[str]:
        """Every parameter a design variable sets, in variable order."""
        return [m for members in self.members for m in members]

    # ------------------------------------------------------------------ maps
    @property
    def scaled_lower(self) -> np.ndarray:
        return np.array([v.scaled_bounds[0] for v in self.variables])

    @property
    def scaled_upper(self) -> np.ndarray:
        return np.array([v.scaled_bounds[1] for v in self.variables])

    def scaled(self, values: np.ndarray) -> np.ndarray:
        """y of design values v."""
        return np.array([var.scaled(float(x)) for var, x in zip(self.variables, np.ravel(values))])

    def physical(self, y):
        """v of scaled values y: NumPy (clipped to the bounds against the rounding of exp) or a CasADi column."""
        if isinstance(y, (ca.MX, ca.SX)):
            return ca.vertcat(*[var.physical(y[i]) for i, var in enumerate(self.variables)])
        v = np.array([var.physical(float(x)) for var, x in zip(self.variables, np.ravel(y))])
        return np.clip(v, [var.lower for var in self.variables], [var.upper for var in self.variables])

    def clip(self, values: np.ndarray) -> np.ndarray:
        """Design values clipped to their bounds (for evaluators that refuse values outside a valid range)."""
        return np.clip(np.ravel(values), [v.lower for v in self.variables], [v.upper for v in self.variables])

    def expansion(self) -> np.ndarray:
        """E (members × variables): the tied members' values z = E v."""
        columns = [j for j, members in enumerate(self.members) for _ in members]
        matrix = np.zeros((len(columns), self.size))
        matrix[np.arange(len(columns)), columns] = 1.0
        return matrix

    def parameter_vector(self, values):
        """The full parameter vector p with the design values v put in (NumPy, or a CasADi column of v)."""
        if isinstance(values, (ca.MX, ca.SX)):
            placement = np.zeros((len(self.base), self.size))
            others = self.base.copy()
            for j, rows in enumerate(self.member_index):
                placement[rows, j] = 1.0
                others[rows] = 0.0
            return ca.DM(others) + ca.mtimes(ca.DM(placement), values)
        p = self.base.copy()
        for x, rows in zip(np.ravel(values), self.member_index):
            p[rows] = x
        return p

    def parameter_values(self, values: np.ndarray) -> dict[str, float]:
        """name → value of every parameter a design variable sets, at design values v."""
        return {m: float(x) for x, members in zip(np.ravel(values), self.members) for m in members}

    def design_values(self, values: np.ndarray) -> dict[str, float]:
        """design-variable name → value."""
        return {name: float(x) for name, x in zip(self.names, np.ravel(values))}

    # ------------------------------------------------------------------ point sets
    def starts(self, count: int) -> np.ndarray:
        """``count`` scaled starts (rows): the given start, then Halton points in the box (module docstring)."""
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise ModelError(f"starts = {count!r}: the number of starts must be an integer ≥ 1")
        lower, upper = self.scaled_lower, self.scaled_upper
        first = self.scaled(self.start)[None, :]
        if count == 1:
            return first
        unit = qmc.Halton(d=self.size, scramble=False).random(count)[1:]
        return np.vstack([first, lower + unit * (upper - lower)])

    def grid(self, points: int) -> tuple[list[np.ndarray], np.ndarray]:
        """(axes, points): ``points`` uniform values of y per variable and every combination (rows, first axis slowest)."""
        if isinstance(points, bool) or not isinstance(points, int) or points < 2:
            raise ModelError(f"grid = {points!r}: the points per variable must be an integer ≥ 2")
        total = points**self.size
        if total > MAX_GRID_POINTS:
            raise ModelError(f"grid = {points}: {points}^{self.size} = {total} points exceed the limit {MAX_GRID_POINTS}")
        axes = [np.linspace(lo, hi, points) for lo, hi in zip(self.scaled_lower, self.scaled_upper)]
        mesh = np.meshgrid(*axes, indexing="ij")
        return axes, np.column_stack([m.ravel() for m in mesh])


def design_space(model, variables: Sequence[DesignVariable], values: Mapping[str, float] | None = None) -> DesignSpace:
    """The design space of variables of a :class:`gearsym.Model` (its parameters, its lookup and name)."""
    return DesignSpace(model.parameters, variables, values, lookup=model.parameter, owner=f"model {model.name}")


__all__ = ["MAX_GRID_POINTS", "SCALINGS", "DesignSpace", "DesignVariable", "design_space", "tied_members"]
