"""Named symbolic quantities: design parameters and generalized coordinates.

A :class:`Parameter` is a CasADi symbol with a default value, an SI unit, a description, the bounds it
must respect and its source. A :class:`Coordinate` is a generalized coordinate q with its velocity
symbol q̇, its unit, the component that owns it and what kind of motion it describes. Numbers are
substituted for parameters only when a model is evaluated, so a parameter stays differentiable and a
new value needs no rebuild.
"""

from __future__ import annotations

import math
import re
import weakref
from dataclasses import dataclass, field

from gearsym.casadi_setup import ca
from gearsym.errors import ModelError

#: Relative slack of a valid range (:meth:`Parameter.restrict`) for rounding: a value recomputed from its inputs
#: (e.g. a ratio of radii) may differ from the range's end in the last bits.
VALID_RANGE_ROUNDING = 1e-12

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


def check_name(name: str, what: str) -> str:
    """Return ``name`` if it is a dotted identifier (``sun.mass``), else raise naming ``what``."""
    if not isinstance(name, str) or not _NAME.match(name):
        raise ModelError(
            f"{what} name {name!r} is invalid: names are identifiers (letters, digits, '_'), joined by '.'"
        )
    return name


@dataclass(eq=False)
class Parameter:
    """A named model parameter: a CasADi SX symbol with value, SI unit, description, bounds, source.

    Rule: ``lower ≤ value ≤ upper`` (``lower < value`` when ``lower_inclusive`` is false); a value that
    breaks it raises :class:`ModelError` naming the parameter and the bound. A model may further
    restrict the values it is valid for (:meth:`restrict`: a reduction basis built over a design box,
    a linearisation point); a value outside that range is refused the same way, naming the range and
    why. The rules hold for every value the parameter takes: the default, a new default assigned to
    :attr:`value`, and every value checked by :meth:`check` (``Model.parameter_values``, the ring's
    numeric operators, …).
    """

    name: str
    value: float
    unit: str
    description: str
    lower: float = -math.inf
    upper: float = math.inf
    lower_inclusive: bool = True
    source: str = ""
    symbol: ca.SX = field(init=False, repr=False)
    #: (lower, upper, reason) of the valid range set by :meth:`restrict`, or None (every value within the bounds).
    valid_range: tuple[float, float, str] | None = field(init=False, default=None)

    def __post_init__(self) -> None:
        check_name(self.name, "parameter")
        self.value = self.check(_number(self.name, self.value))
        self.symbol = ca.SX.sym(self.name)

    def __setattr__(self, name: str, value: object) -> None:
        if name == "value" and "symbol" in self.__dict__:  # a new default after construction is checked too
            value = self.check(_number(self.name, value))
        object.__setattr__(self, name, value)

    def check(self, value: float) -> float:
        """Return ``value`` if it respects this parameter's bounds and valid range, else raise naming the rule."""
        if not math.isfinite(value):
            raise ModelError(f"parameter {self.name} = {value} {self.unit}: the value must be finite")
        low_ok = value >= self.lower if self.lower_inclusive else value > self.lower
        if not low_ok:
            relation = "≥" if self.lower_inclusive else ">"
            raise ModelError(
                f"parameter {self.name} = {value:g} {self.unit} breaks the rule {self.name} {relation} {self.lower:g}"
                f" ({self.description})"
            )
        if value > self.upper:
            raise ModelError(
                f"parameter {self.name} = {value:g} {self.unit} breaks the rule {self.name} ≤ {self.upper:g}"
                f" ({self.description})"
            )
        if self.valid_range is not None:
            low, high, reason = self.valid_range
            slack = VALID_RANGE_ROUNDING * max(abs(low), abs(high))
            if not low - slack <= value <= high + slack:
                where = f"is not {self.quantity(low)}" if low == high else f"is outside [{low:g}, {high:g}]{self._unit}"
                raise ModelError(f"parameter {self.name} = {self.quantity(value)} {where}: {reason}")
        return value

    @property
    def _unit(self) -> str:
        """The unit as a suffix for messages (" N/m"); empty for a dimensionless parameter (unit "1")."""
        return "" if self.unit in ("", "1") else f" {self.unit}"

    def quantity(self, value: float) -> str:
        """``value`` with this parameter's unit, for messages: "6e+10 N/m" (a dimensionless one without unit)."""
        return f"{value:g}{self._unit}"

    def restrict(self, lower: float, upper: float, reason: str) -> None:
        """Allow only lower ≤ value ≤ upper from now on, because of ``reason`` (stated in every refusal).

        ``lower == upper`` pins the parameter to one value. A second restriction narrows the first (both
        models that use the parameter must be valid). Raises :class:`ModelError` if the range is empty,
        if it leaves out the parameter's current value, or if it does not meet the earlier range.
        """
        lower, upper = float(lower), float(upper)
        if not lower <= upper:
            raise ModelError(f"parameter {self.name}: a valid range needs lower ≤ upper, got [{lower:g}, {upper:g}]")
        if self.valid_range is not None:
            low, high, earlier = self.valid_range
            if lower > high or upper < low:
                raise ModelError(
                    f"parameter {self.name}: the valid range [{lower:g}, {upper:g}] {self.unit} ({reason}) does not"
                    f" meet the earlier one [{low:g}, {high:g}] {self.unit} ({earlier})"
                )
            lower, upper, reason = max(lower, low), min(upper, high), f"{earlier}; and {reason}"
        previous = self.valid_range
        object.__setattr__(self, "valid_range", (lower, upper, reason))
        try:
            self.check(self.value)
        except ModelError:
            object.__setattr__(self, "valid_range", previous)
            raise


def _number(name: str, value: object) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ModelError(f"parameter {name}: value {value!r} is not a number") from None


def nonnegative(name: str, value: float, unit: str, description: str, source: str = "") -> Parameter:
    """A parameter that must be ≥ 0 (stiffness, damping)."""
    return Parameter(name, value, unit, description, lower=0.0, source=source)


def positive(name: str, value: float, unit: str, description: str, source: str = "") -> Parameter:
    """A parameter that must be > 0 (mass, length, modulus)."""
    return Parameter(name, value, unit, description, lower=0.0, lower_inclusive=False, source=source)


@dataclass(eq=False)
class Coordinate:
    """A generalized coordinate q of a component, with its velocity symbol q̇.

    ``kind`` says what the coordinate is ("translation", "rotation", "modal", ...) and ``axis`` the
    direction of the motion in the global frame where that is defined ("x", "y", "z"), so analyses
    can classify motion without knowing the component. ``tags`` carries further component-specific
    labels (e.g. the circumferential wave number of a ring coordinate).
    """

    name: str
    unit: str
    description: str
    owner: str
    kind: str = ""
    axis: str | None = None
    tags: dict[str, object] = field(default_factory=dict)
    q: ca.SX = field(init=False, repr=False)
    v: ca.SX = field(init=False, repr=False)

    def __post_init__(self) -> None:
        check_name(self.name, "coordinate")
        self.q = ca.SX.sym(self.name)
        self.v = ca.SX.sym(f"d_{self.name}")
        self._register()

    def __setstate__(self, state: dict[str, object]) -> None:
        """Restore a pickled coordinate (:mod:`gearsym.serialization`) and register its symbols again."""
        self.__dict__.update(state)
        self._register()

    def _register(self) -> None:
        """Make :func:`coordinate_of_symbol` find this coordinate from its q and q̇ symbols."""
        _COORDINATES[self.q.element_hash()] = self
        _COORDINATES[self.v.element_hash()] = self


_COORDINATES: weakref.WeakValueDictionary[int, Coordinate] = weakref.WeakValueDictionary()


def coordinate_of_symbol(symbol: ca.SX) -> Coordinate | None:
    """The coordinate whose position or velocity symbol ``symbol`` is, if any."""
    return _COORDINATES.get(symbol.element_hash())
