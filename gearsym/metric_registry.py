"""Metrics of a design by name: a registry that turns ``"ring_mass"`` or ``"natural_frequency.planet.1"`` into a
CasADi Function of the design variables.

A :class:`DesignFunction` is a quantity of the design — a scalar or a column — as a CasADi Function of the design
values v (physical units, in the design variables' order, :class:`gearsym.design_space.DesignSpace`), with exact
first derivatives (CasADi's AD, or a Callback's own Jacobian), and second ones where ``second_derivatives`` says so.

A :class:`Metric` is a family of such quantities: a name (``natural_frequency``), an optional suffix grammar
(``<order>`` or ``<type>.<order>``), declared options (name, type, default, rule) and a builder
``build(context, request) → DesignFunction``; ``context`` is whatever the family needs (for a planetary stage:
its components and model), ``request`` the full name, the suffix, the checked options and the design space.
A metric may also give a ``reference``: an independent evaluation of the same quantity (another method, e.g. the
time-domain steady state against the frequency-domain one), used to re-check an optimum.

:class:`MetricRegistry` resolves names (the longest registered family that is the name or a dotted prefix of it),
checks options (unknown keys, wrong types, broken rules: a :class:`gearsym.ModelError` naming the option and the
rule) and builds. Families register by name; the registries of several layers are merged with ``|``.

Quantities given directly as CasADi Functions of the parameter vector become design functions by
:func:`parameter_function`; closed-form SX expressions of the parameters by :func:`closed_form`.

Generic families (:data:`GENERIC_METRICS`): ``parameter.<name>`` — the value of a model parameter (a design
variable's or a fixed one), e.g. to minimise a stiffness.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gearsym.casadi_setup import ca, dense
from gearsym.design_space import DesignSpace
from gearsym.errors import ModelError

#: A metric option without a default must be given.
REQUIRED = object()
_OPTION_TYPES = {float: "a number", int: "an integer", str: "a string", bool: "true or false"}


@dataclass(frozen=True)
class DesignFunction:
    """A quantity of the design: ``function`` maps the design values v (n × 1) to its values (m × 1).

    ``labels`` name the m values; ``implied_bounds`` are the bounds the quantity is a constraint with by its
    definition (e.g. a separation margin ≥ 0), if any; ``reference`` evaluates the same quantity independently at
    parameter values (name → value) to re-check an optimum, with ``reference_tolerance`` its absolute accuracy
    (its values need not be the same entries as the function's: a separation margin may be re-checked over every
    mode, not only the selected ones). An evaluation that fails returns NaN and appends its message to ``errors``.
    """

    name: str
    function: ca.Function
    unit: str = ""
    labels: tuple[str, ...] = ()
    second_derivatives: bool = True
    implied_bounds: tuple[float, float] | None = None
    description: str = ""
    reference: Callable[[Mapping[str, float]], np.ndarray] | None = field(default=None, compare=False)
    reference_name: str = ""
    reference_tolerance: float = 0.0
    parts: tuple = field(default=(), compare=False, repr=False)  # Python Callbacks the Function calls: kept alive
    errors: list[str] = field(default_factory=list, compare=False, repr=False)  # messages of failed evaluations

    def __post_init__(self) -> None:
        if self.function.n_in() != 1 or self.function.n_out() != 1 or self.function.size2_out(0) != 1:
            raise ModelError(f"metric {self.name}: its Function must map one column v to one column of values")
        if not self.labels:
            size = self.size
            object.__setattr__(self, "labels", (self.name,) if size == 1 else tuple(f"{self.name}[{i}]" for i in range(size)))
        if len(self.labels) != self.size:
            raise ModelError(f"metric {self.name}: {len(self.labels)} labels for {self.size} values")

    @property
    def size(self) -> int:
        """Number of values m."""
        return int(self.function.size1_out(0))

    def __call__(self, values: np.ndarray) -> np.ndarray:
        """The values at design values v (NumPy)."""
        return dense(self.function(np.ravel(values))).ravel()


@dataclass(frozen=True)
class MetricOption:
    """An option of a metric: its name, type (float, int, str, bool), default (:data:`REQUIRED` if none) and rule.

    ``check`` returns True for a valid value; ``rule`` says the rule in words for the error message.
    """

    name: str
    kind: type
    default: Any = REQUIRED
    description: str = ""
    rule: str = ""
    check: Callable[[Any], bool] | None = None

    def validate(self, value: Any, where: str) -> Any:
        """``value`` checked (an int is accepted as a float); a :class:`ModelError` naming ``where`` otherwise."""
        kind = self.kind
        ok = isinstance(value, kind) and not (kind is not bool and isinstance(value, bool))
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value, ok = float(value), True
        if ok and kind is float and not math.isfinite(value):
            ok = False
        if not ok:
            raise ModelError(f"{where}.{self.name} = {value!r}: must be {_OPTION_TYPES[kind]}"
                             + (f" ({self.rule})" if self.rule else ""))
        if self.check is not None and not self.check(value):
            raise ModelError(f"{where}.{self.name} = {value!r} breaks the rule {self.rule}")
        return value


@dataclass(frozen=True)
class MetricRequest:
    """What a builder gets: the metric's full name, its suffix (after ``family.``), checked options, the design space."""

    name: str
    suffix: str
    options: Mapping[str, Any]
    space: DesignSpace


@dataclass(frozen=True)
class Metric:
    """A family of design quantities (module docstring). ``suffix`` describes the part after ``family.`` ("" if none)."""

    family: str
    description: str
    build: Callable[[Any, MetricRequest], DesignFunction]
    unit: str = ""
    suffix: str = ""
    options: tuple[MetricOption, ...] = ()

    @property
    def usage(self) -> str:
        """The name as written, e.g. ``natural_frequency.<type>.<order>``."""
        return f"{self.family}.{self.suffix}" if self.suffix else self.family


class MetricRegistry:
    """Metric families by name (module docstring)."""

    def __init__(self, metrics: Sequence[Metric] = ()) -> None:
        self._metrics: dict[str, Metric] = {}
        for metric in metrics:
            self.register(metric)

    def register(self, metric: Metric) -> None:
        """Add a family; a name registered twice is refused."""
        if metric.family in self._metrics:
            raise ModelError(f"metric family {metric.family!r} is already registered")
        self._metrics[metric.family] = metric

    def __or__(self, other: MetricRegistry) -> MetricRegistry:
        return MetricRegistry([*self._metrics.values(), *other._metrics.values()])

    def __contains__(self, name: str) -> bool:
        try:
            self.resolve(name)
        except ModelError:
            return False
        return True

    @property
    def metrics(self) -> list[Metric]:
        """The registered families."""
        return list(self._metrics.values())

    def resolve(self, name: str) -> tuple[Metric, str]:
        """(family, suffix) of a metric name; an unknown name or a suffix where the family takes none is refused."""
        if not isinstance(name, str) or not name:
            raise ModelError(f"metric {name!r}: a metric is named by a string")
        parts = name.split(".")
        for cut in range(len(parts), 0, -1):
            family = ".".join(parts[:cut])
            if family in self._metrics:
                metric, suffix = self._metrics[family], ".".join(parts[cut:])
                if suffix and not metric.suffix:
                    raise ModelError(f"metric {name!r}: {family} takes no suffix")
                if metric.suffix and not suffix:
                    raise ModelError(f"metric {name!r}: name it as {metric.usage}")
                return metric, suffix
        close = difflib.get_close_matches(name, [m.usage for m in self.metrics], n=3, cutoff=0.5)
        hint = f"; did you mean {close}?" if close else ""
        raise ModelError(f"unknown metric {name!r}{hint} The metrics are {[m.usage for m in self.metrics]}")

    def check_options(self, name: str, given: Mapping[str, Any], where: str) -> dict[str, Any]:
        """The options of metric ``name``: ``given`` checked, defaults filled in (errors name ``where.option``)."""
        metric, _ = self.resolve(name)
        declared = {o.name: o for o in metric.options}
        unknown = [key for key in given if key not in declared]
        if unknown:
            allowed = sorted(declared) or "none"
            raise ModelError(f"{where}.{unknown[0]}: unknown option of metric {metric.family}; its options: {allowed}")
        out = {}
        for option in metric.options:
            if option.name in given:
                out[option.name] = option.validate(given[option.name], where)
            elif option.default is REQUIRED:
                raise ModelError(f"{where}.{option.name}: required option of metric {metric.family} is missing"
                                 + (f" ({option.description})" if option.description else ""))
            else:
                out[option.name] = option.default
        return out

    def build(self, context: Any, name: str, space: DesignSpace, options: Mapping[str, Any] | None = None,
              where: str | None = None) -> DesignFunction:
        """The :class:`DesignFunction` of metric ``name`` with ``options`` over ``space``."""
        metric, suffix = self.resolve(name)
        checked = self.check_options(name, options or {}, where or name)
        return metric.build(context, MetricRequest(name, suffix, checked, space))

    def describe(self) -> list[dict[str, Any]]:
        """Every family as data: usage, unit, description, options."""
        return [{"metric": m.usage, "unit": m.unit, "description": m.description,
                 "options": {o.name: {"type": o.kind.__name__, "required": o.default is REQUIRED,
                                      "default": None if o.default is REQUIRED else o.default, "rule": o.rule,
                                      "description": o.description} for o in m.options}}
                for m in self.metrics]


# ------------------------------------------------------------------------------ building blocks
def function_name(name: str) -> str:
    """A CasADi Function name for a metric name: letters, digits and single underscores, starting with a letter."""
    cleaned = re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9]", "_", name)).strip("_")
    return cleaned if cleaned[:1].isalpha() else f"f_{cleaned}"


def expression_function(space: DesignSpace, expression: ca.SX, name: str) -> ca.Function:
    """v → ``expression`` (SX in the symbols of ``space.parameters``) with p = p(v) put in."""
    symbols = ca.vertcat(*[p.symbol for p in space.parameters])
    label = function_name(name)
    of_p = ca.Function(f"{label}_of_p", [symbols], [ca.vec(expression)])
    v = ca.SX.sym("v", space.size)
    return ca.Function(label, [v], [of_p(space.parameter_vector(v))], ["v"], ["value"])


def parameter_function(space: DesignSpace, function: ca.Function, name: str, unit: str = "", *,
                       members_only: bool = False, second_derivatives: bool = True, description: str = "") -> DesignFunction:
    """A :class:`DesignFunction` of a CasADi Function of the full parameter vector p (``members_only``: of the values z
    of the parameters the design variables set, in :attr:`DesignSpace.member_names` order, z = E v — e.g. a
    steady-state metric differentiated with respect to those parameters only)."""
    v = ca.MX.sym("v", space.size)
    argument = ca.mtimes(ca.DM(space.expansion()), v) if members_only else space.parameter_vector(v)
    if function.n_in() != 1 or function.size1_in(0) != argument.size1():
        what = "the design variables' parameters" if members_only else "the parameters"
        raise ModelError(f"metric {name}: its Function must take one column of {what} ({argument.size1()} values)")
    wrapped = ca.Function(function_name(name), [v], [ca.vec(function(argument))], ["v"], ["value"])
    return DesignFunction(name, wrapped, unit, second_derivatives=second_derivatives, description=description,
                          parts=(function,))


def closed_form(space: DesignSpace, expression: ca.SX, name: str, unit: str = "", description: str = "") -> DesignFunction:
    """A :class:`DesignFunction` of a closed-form SX expression of the parameters (exact second derivatives); its
    reference evaluates the expression at parameter values (the same formula: a closed form has no second method)."""
    symbols = ca.vertcat(*[p.symbol for p in space.parameters])
    of_p = ca.Function(f"{function_name(name)}_of_p", [symbols], [ca.vec(expression)])
    names = [p.name for p in space.parameters]

    def reference(values: Mapping[str, float]) -> np.ndarray:
        p = space.base.copy()
        for key, value in values.items():
            p[names.index(key)] = value
        return dense(of_p(p)).ravel()

    return DesignFunction(name, expression_function(space, expression, name), unit, description=description,
                          reference=reference, reference_name="the closed-form expression", reference_tolerance=0.0)



class ExactJacobianCallback(ca.Callback):
    """v (n × 1) → values (m × 1) computed in Python by ``evaluate``, with the exact Jacobian ``jacobian(v)`` (m × n)
    as a second Callback (:class:`_JacobianOfCallback`) and no further derivatives (no finite differences).

    For quantities solved numerically with their own derivative rule (natural frequencies by Fox & Kapoor, the
    harmonic-balance steady state by its tangent and adjoint solves): CasADi then never traces their inside.
    """

    def __init__(self, name: str, size_in: int, size_out: int, evaluate: Callable[[np.ndarray], np.ndarray],
                 jacobian: Callable[[np.ndarray], np.ndarray]) -> None:
        ca.Callback.__init__(self)
        self.size_in, self.size_out, self.evaluate, self.jacobian_of = size_in, size_out, evaluate, jacobian
        self._jacobian: _JacobianOfCallback | None = None
        self.construct(name, {"enable_fd": False})

    def get_n_in(self) -> int:
        return 1

    def get_n_out(self) -> int:
        return 1

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.size_in, 1)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.size_out, 1)

    def eval(self, arg):
        return [ca.DM(self.evaluate(np.array(arg[0]).ravel()))]

    def has_jacobian(self) -> bool:
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jacobian = _JacobianOfCallback(self, name, opts)
        return self._jacobian


class _JacobianOfCallback(ca.Callback):
    """(v, values) → ∂values/∂v of an :class:`ExactJacobianCallback` (exact, no further derivatives)."""

    def __init__(self, parent: ExactJacobianCallback, name: str, opts: dict) -> None:
        ca.Callback.__init__(self)
        self.parent = parent
        self.construct(name, {**opts, "enable_fd": False})

    def get_n_in(self) -> int:
        return 2

    def get_n_out(self) -> int:
        return 1

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.parent.size_in if i == 0 else self.parent.size_out, 1)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.parent.size_out, self.parent.size_in)

    def eval(self, arg):
        return [ca.DM(self.parent.jacobian_of(np.array(arg[0]).ravel()))]


def callback_function(name: str, size_in: int, size_out: int, evaluate: Callable[[np.ndarray], np.ndarray],
                      jacobian: Callable[[np.ndarray], np.ndarray]) -> tuple[ca.Function, ExactJacobianCallback]:
    """(Function v → values, the Callback it calls — keep it alive) of an :class:`ExactJacobianCallback`."""
    callback = ExactJacobianCallback(name, size_in, size_out, evaluate, jacobian)
    v = ca.MX.sym("v", size_in)
    return ca.Function(name, [v], [callback(v)], ["v"], ["value"]), callback


def _parameter(context: Any, request: MetricRequest) -> DesignFunction:
    space = request.space
    names = [p.name for p in space.parameters]
    if request.suffix not in names:
        close = difflib.get_close_matches(request.suffix, names, n=3)
        raise ModelError(f"metric {request.name}: {space.owner} has no parameter {request.suffix!r}"
                         + (f"; did you mean {close}?" if close else ""))
    parameter = space.parameters[names.index(request.suffix)]
    return closed_form(space, parameter.symbol, request.name, parameter.unit,
                       f"the value of {parameter.name} ({parameter.description})")


#: Metrics any model has.
GENERIC_METRICS = MetricRegistry([
    Metric("parameter", "the value of a model parameter (a design variable's or a fixed one)", _parameter,
           suffix="<parameter name>"),
])

__all__ = ["GENERIC_METRICS", "REQUIRED", "DesignFunction", "ExactJacobianCallback", "Metric", "MetricOption", "MetricRegistry",
           "MetricRequest", "callback_function", "closed_form", "expression_function", "function_name", "parameter_function"]
