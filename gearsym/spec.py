"""Typed, validated specifications: frozen dataclasses checked against one rule table, read from TOML tables.

A specification is a frozen, keyword-only dataclass deriving from :class:`Spec` and declared with
:func:`specification`; its class attribute ``RULES`` maps each field to its :class:`Rule` — the type, unit,
sign and range a value must have, the choices of a string, the specification of a sub-table. Construction
checks every field against its rule, then the spec's own rules between fields (:meth:`Spec.validate`), and
raises :class:`SpecError` (a :class:`gearsym.ConfigError`) naming the full dotted key and the rule, e.g.
``ring.gamma: must be > 1 (…), got 0.9``. The key comes from the spec's ``path``: the reader or the parent
gives it (a parent re-paths the specs it holds under its own keys); a spec made on its own takes its
``DEFAULT_PATH`` (its table's name where that is unique, else its class name).

The same rule table reads a configuration: :meth:`Spec.from_mapping` maps the keys of a parsed TOML table
to the fields, converting at the edge the keys whose rule carries a unit suffix (an angle ``*_deg`` in
degrees to radians, a speed ``*_rpm`` to rad/s), rejects the keys it cannot map (a misspelt key fails at
load, naming itself) and builds the spec — which then checks the values. Loader and Python construction
therefore share every rule and every message; only the key of a converted field carries its suffix when
the error is raised by the loader (``gears.helix_angle_deg`` against ``gears.helix_angle``).

:meth:`Spec.with_overrides` sets configuration keys (``{"ring.cutoff": 3000.0}``) on a built spec by the
same keys, and :meth:`Spec.to_mapping` gives the spec back as a TOML-like table in the configuration's units.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, TypeVar

from gearsym.errors import ConfigError

SpecType = TypeVar("SpecType", bound="Spec")


class _Required:
    """The default of a field that must be given (the rule reports "required key is missing")."""

    def __repr__(self) -> str:
        return "REQUIRED"


#: Default of a required field: its absence is reported by the field's rule, in both the loader and Python.
REQUIRED: Any = _Required()


class RuleBroken(Exception):
    """A value breaks its rule: ``text`` states the rule; ``key`` names a part of the field (a labelled entry)."""

    def __init__(self, text: str, key: str | None = None) -> None:
        super().__init__(text)
        self.text = text
        self.key = key


class SpecError(ConfigError):
    """A configuration value breaks a rule: the full dotted key, the rule, and the file it came from.

    ``owner`` is the spec class whose field ``name`` breaks the rule (None: ``name`` is a key as given, e.g.
    an unknown one); ``edge`` selects the configuration's name of a converted field (``helix_angle_deg``)
    over its Python name (``helix_angle``); the rule text is the same.
    """

    def __init__(self, owner: type[Spec] | None, path: str, name: str, text: str, source: str = "",
                 edge: bool = False) -> None:
        self.owner, self.path, self.name, self.text, self.source, self.edge = owner, path, name, text, source, edge
        super().__init__(f"{source}: {self.key}: {text}" if source else f"{self.key}: {text}")

    def __reduce__(self) -> tuple:
        return SpecError, (self.owner, self.path, self.name, self.text, self.source, self.edge)

    @property
    def key(self) -> str:
        """The full dotted key of the offending value."""
        name = self.name
        if self.edge and self.owner is not None and name in self.owner.RULES:
            name += self.owner.RULES[name].suffix
        return join_key(self.path, name)

    def at_edge(self) -> SpecError:
        """The same error naming the configuration's key (with its unit suffix)."""
        return SpecError(self.owner, self.path, self.name, self.text, self.source, edge=True)


def join_key(path: str, name: str) -> str:
    """``path.name`` (or either alone when the other is empty)."""
    return f"{path}.{name}" if path and name else path or name


def _unit(unit: str) -> str:
    return "" if unit == "1" else f" {unit}"


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


# ------------------------------------------------------------------------------------------------ rules
class Rule:
    """What a field's value must be. ``suffix``: the unit suffix of its key in a configuration file."""

    suffix: str = ""
    optional: bool = False

    def check(self, value: Any, owner: Spec, key: str) -> Any:
        """The value, normalised (an int made a float, a list a tuple), or :class:`RuleBroken`.

        ``owner`` is the spec being checked and ``key`` the field's full dotted key (for the sub-tables).
        """
        if value is REQUIRED:
            raise RuleBroken("required key is missing")
        if value is None and self.optional:
            return None
        return self.valid(value, owner, key)

    def valid(self, value: Any, owner: Spec, key: str) -> Any:
        """The normalised value of a given (not missing, not None-and-optional) value."""
        return value

    def read(self, value: Any, path: str, source: str) -> Any:
        """The field's value from a configuration's value (the unit converted at the edge)."""
        return value

    def write(self, value: Any) -> Any:
        """The configuration's value of the field's value (the inverse of :meth:`read`)."""
        return value


@dataclass(frozen=True)
class Number(Rule):
    """A finite real number in ``unit``; ``positive`` > 0, ``nonnegative`` ≥ 0, within [minimum, maximum],
    or > ``greater`` (with ``reason`` said); ``optional``: None allowed (not given)."""

    unit: str
    positive: bool = False
    nonnegative: bool = False
    minimum: float | None = None
    maximum: float | None = None
    greater: float | None = None
    reason: str = ""
    optional: bool = False

    def valid(self, value: Any, owner: Spec, key: str) -> float:
        if not _is_number(value):
            raise RuleBroken(self.type_text(value))
        value = float(value)
        if not math.isfinite(value):
            raise RuleBroken(f"must be finite, got {value}")
        unit = _unit(self.unit)
        if self.positive and value <= 0:
            raise RuleBroken(f"must be > 0{unit}, got {value:g}")
        if self.nonnegative and value < 0:
            raise RuleBroken(f"must be ≥ 0{unit}, got {value:g}")
        if self.greater is not None and value <= self.greater:
            why = f" ({self.reason})" if self.reason else ""
            raise RuleBroken(f"must be > {self.greater:g}{unit}{why}, got {value:g}")
        if self.minimum is not None and value < self.minimum:
            raise RuleBroken(self.bound_text("≥", self.minimum, value))
        if self.maximum is not None and value > self.maximum:
            raise RuleBroken(self.bound_text("≤", self.maximum, value))
        return value

    def type_text(self, value: Any) -> str:
        return f"must be a number in {self.unit}, got {value!r}"

    def bound_text(self, relation: str, bound: float, value: float) -> str:
        return f"must be {relation} {bound:g}{_unit(self.unit)}, got {value:g}"


@dataclass(frozen=True)
class Range(Number):
    """A closed range [lower, upper] of two numbers, each under the :class:`Number` rule, with lower < upper.

    Kept as a tuple (lower, upper); ``optional``: None allowed (no range declared).
    """

    def valid(self, value: Any, owner: Spec, key: str) -> tuple[float, float]:
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise RuleBroken(f"must be a range [lower, upper] of two numbers in {self.unit}, got {value!r}")
        lower, upper = (Number.valid(self, bound, owner, key) for bound in value)
        if not lower < upper:
            raise RuleBroken(f"must have lower < upper, got [{lower:g}, {upper:g}]")
        return lower, upper

    def write(self, value: Any) -> Any:
        return None if value is None else list(value)


@dataclass(frozen=True)
class Angle(Number):
    """An angle [rad], given in degrees at the edge (key suffix ``_deg``); ``minimum``/``maximum`` in degrees."""

    unit: str = "rad"
    suffix: str = "_deg"

    def valid(self, value: Any, owner: Spec, key: str) -> float:
        if not _is_number(value):
            raise RuleBroken(self.type_text(value))
        degrees = math.degrees(float(value))
        if not math.isfinite(degrees):
            raise RuleBroken(f"must be finite, got {value}")
        for relation, bound, broken in (("≥", self.minimum, self.minimum is not None and degrees < self.minimum),
                                        ("≤", self.maximum, self.maximum is not None and degrees > self.maximum)):
            if broken:
                raise RuleBroken(f"must be {relation} {bound:g} deg ({math.radians(bound):.6g} rad), "
                                 f"got {degrees:g} deg ({float(value):.6g} rad)")
        return float(value)

    def type_text(self, value: Any) -> str:
        return f"must be a number (an angle), got {value!r}"

    def read(self, value: Any, path: str, source: str) -> Any:
        return math.radians(value) if _is_number(value) else value

    def write(self, value: Any) -> Any:
        return None if value is None else math.degrees(value)


@dataclass(frozen=True)
class Speed(Number):
    """A rotational speed [rad/s], given in rpm at the edge (key suffix ``_rpm``)."""

    unit: str = "rad/s"
    suffix: str = "_rpm"

    def type_text(self, value: Any) -> str:
        return f"must be a number (a speed), got {value!r}"

    def read(self, value: Any, path: str, source: str) -> Any:
        return value * 2 * math.pi / 60 if _is_number(value) else value

    def write(self, value: Any) -> Any:
        return None if value is None else value * 60 / (2 * math.pi)


@dataclass(frozen=True)
class Integer(Rule):
    """An integer, ≥ ``minimum`` if given; ``optional``: None allowed."""

    minimum: int | None = None
    optional: bool = False

    def valid(self, value: Any, owner: Spec, key: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise RuleBroken(f"must be an integer, got {value!r}")
        if self.minimum is not None and value < self.minimum:
            raise RuleBroken(f"must be ≥ {self.minimum}, got {value}")
        return value


@dataclass(frozen=True)
class Text(Rule):
    """A string, one of ``choices`` if given; ``optional``: None allowed."""

    choices: tuple[str, ...] | None = None
    optional: bool = False

    def valid(self, value: Any, owner: Spec, key: str) -> str:
        if not isinstance(value, str):
            raise RuleBroken(f"must be a string, got {value!r}")
        if self.choices is not None and value not in self.choices:
            raise RuleBroken(f"must be one of {list(self.choices)}, got {value!r}")
        return value


@dataclass(frozen=True)
class Flag(Rule):
    """A boolean."""

    def valid(self, value: Any, owner: Spec, key: str) -> bool:
        if not isinstance(value, bool):
            raise RuleBroken(f"must be true or false, got {value!r}")
        return value


@dataclass(frozen=True)
class Numbers(Rule):
    """An array of real numbers in ``unit`` (of ``length`` if given), kept as a tuple."""

    unit: str
    length: int | None = None

    def valid(self, value: Any, owner: Spec, key: str) -> tuple[float, ...]:
        if not isinstance(value, (list, tuple)) or not all(_is_number(v) for v in value):
            raise RuleBroken(self.type_text(value))
        if self.length is not None and len(value) != self.length:
            raise RuleBroken(f"must have {self.length} entries, got {len(value)}")
        return tuple(float(v) for v in value)

    def type_text(self, value: Any) -> str:
        return f"must be an array of numbers in {self.unit}, got {value!r}"

    def write(self, value: Any) -> Any:
        return list(value)


@dataclass(frozen=True)
class Angles(Numbers):
    """An array of angles [rad], given in degrees at the edge (key suffix ``_deg``)."""

    unit: str = "rad"
    suffix: str = "_deg"

    def type_text(self, value: Any) -> str:
        return f"must be an array of numbers (angles), got {value!r}"

    def read(self, value: Any, path: str, source: str) -> Any:
        if isinstance(value, list) and all(_is_number(v) for v in value):
            return [math.radians(v) for v in value]
        return value

    def write(self, value: Any) -> Any:
        return [math.degrees(v) for v in value]


@dataclass(frozen=True)
class Integers(Rule):
    """A non-empty array of integers, each ≥ ``minimum`` if given, distinct and ascending if ``ascending``; a tuple.
    ``optional``: None allowed."""

    minimum: int | None = None
    ascending: bool = False
    optional: bool = False

    def valid(self, value: Any, owner: Spec, key: str) -> tuple[int, ...]:
        if not isinstance(value, (list, tuple)) or not value \
                or not all(isinstance(v, int) and not isinstance(v, bool) for v in value):
            raise RuleBroken(f"must be a non-empty array of integers, got {value!r}")
        if self.minimum is not None and min(value) < self.minimum:
            raise RuleBroken(f"every entry must be ≥ {self.minimum}, got {list(value)}")
        if self.ascending and any(b <= a for a, b in zip(value, value[1:])):
            raise RuleBroken(f"must be distinct and in ascending order, got {list(value)}")
        return tuple(value)

    def write(self, value: Any) -> Any:
        return None if value is None else list(value)


@dataclass(frozen=True)
class Choices(Rule):
    """A non-empty selection of ``choices`` without repeats, kept as a tuple in the order of ``choices``."""

    choices: tuple[str, ...]

    def valid(self, value: Any, owner: Spec, key: str) -> tuple[str, ...]:
        if not isinstance(value, (list, tuple)) or not value or not all(isinstance(v, str) for v in value):
            raise RuleBroken(f"must be a non-empty array of strings from {list(self.choices)}, got {value!r}")
        if any(v not in self.choices for v in value) or len(set(value)) != len(value):
            raise RuleBroken(f"must hold each of {list(self.choices)} at most once and nothing else, got {list(value)}")
        return tuple(c for c in self.choices if c in value)

    def write(self, value: Any) -> Any:
        return list(value)


@dataclass(frozen=True)
class Labels(Rule):
    """Named integers ≥ ``minimum``, each given at the edge as its own key ``<label><suffix>`` (e.g. ``sun_node``).

    Kept as a tuple of (label, value) pairs sorted by label (hashable); :func:`dict` of it is the mapping.
    """

    suffix: str = ""
    minimum: int | None = None

    def valid(self, value: Any, owner: Spec, key: str) -> tuple[tuple[str, int], ...]:
        pairs = value.items() if isinstance(value, Mapping) else value
        try:
            pairs = [(label, number) for label, number in pairs]
        except (TypeError, ValueError):
            raise RuleBroken(f"must be a mapping of labels to integers, got {value!r}") from None
        out = []
        for label, number in sorted(pairs):
            key = f"{label}{self.suffix}"
            if not isinstance(label, str) or not label.isidentifier():
                raise RuleBroken(f"labels must be identifiers, got {label!r}")
            if isinstance(number, bool) or not isinstance(number, int):
                raise RuleBroken(f"must be an integer, got {number!r}", key=key)
            if self.minimum is not None and number < self.minimum:
                raise RuleBroken(f"must be ≥ {self.minimum}, got {number}", key=key)
            out.append((label, number))
        return tuple(out)


@dataclass(frozen=True)
class Sub(Rule):
    """A sub-table: an instance of one of ``kinds`` (re-pathed under the parent's key), or None if ``optional``.

    ``pick``: which kind a configuration's table is, from the parent's table (default: the first kind).
    """

    kinds: tuple[type[Spec], ...]
    optional: bool = False
    pick: Callable[[Mapping[str, Any]], type[Spec]] | None = None

    def valid(self, value: Any, owner: Spec, key: str) -> Spec:
        if not isinstance(value, self.kinds):
            names = " or ".join(k.__name__ for k in self.kinds)
            raise RuleBroken(f"must be a {names}, got {type(value).__name__}")
        return value.under(key, owner.source)

    def read_table(self, value: Any, path: str, source: str, parent: Mapping[str, Any]) -> Spec:
        kind = self.pick(parent) if self.pick is not None else self.kinds[0]
        return kind.from_mapping(value, path, source)

    def read(self, value: Any, path: str, source: str) -> Any:
        """A whole table given as an override (``{"ring.design": {...}}``) read as the (only) kind's spec."""
        if isinstance(value, Mapping) and self.pick is None:
            return self.read_table(value, path, source, {})
        return value

    def write(self, value: Any) -> Any:
        return None if value is None else value.to_mapping()


@dataclass(frozen=True)
class SubList(Rule):
    """An array of sub-tables (``[[key]]``) of ``kind``, kept as a tuple; item i is keyed ``key[i]`` (from 1)."""

    kind: type[Spec]

    def valid(self, value: Any, owner: Spec, key: str) -> tuple[Spec, ...]:
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, self.kind) for v in value):
            raise RuleBroken(f"must be a sequence of {self.kind.__name__}, got {value!r}")
        return tuple(v.under(f"{key}[{i + 1}]", owner.source) for i, v in enumerate(value))

    def read_table(self, value: Any, path: str, source: str, parent: Mapping[str, Any]) -> tuple[Spec, ...]:
        if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
            raise ConfigError(f"{source + ': ' if source else ''}{path}: must be an array of tables ([[...]])")
        return tuple(self.kind.from_mapping(v, f"{path}[{i + 1}]", source) for i, v in enumerate(value))

    def write(self, value: Any) -> Any:
        return [v.to_mapping() for v in value]


# ------------------------------------------------------------------------------------------------ specs
@dataclass(frozen=True, kw_only=True)
class Spec:
    """Base of the specifications (module docstring): ``path`` names it in messages, ``source`` its file."""

    path: str | None = field(default=None, compare=False, repr=False)
    source: str = field(default="", compare=False, repr=False)

    #: field → rule; every field of a subclass has one.
    RULES: ClassVar[Mapping[str, Rule]] = {}
    #: The key of a spec made on its own (None: its class name).
    DEFAULT_PATH: ClassVar[str | None] = None

    def __post_init__(self) -> None:
        if self.path is None:
            object.__setattr__(self, "path", type(self).__name__ if self.DEFAULT_PATH is None else self.DEFAULT_PATH)
        for name, rule in self.RULES.items():
            value = getattr(self, name)
            try:
                value = rule.check(value, self, self.key(name))
            except RuleBroken as broken:
                raise self.error(broken.key or name, broken.text) from None
            object.__setattr__(self, name, value)
        self.validate()

    def validate(self) -> None:
        """The spec's rules between fields (none by default); raise :meth:`error` naming the key."""

    def key(self, name: str) -> str:
        """The full dotted key of field ``name``."""
        return join_key(self.path, name)

    def error(self, name: str, text: str) -> SpecError:
        """The error of field ``name`` (a key of this table) breaking the rule ``text``."""
        return SpecError(type(self), self.path, name, text, self.source)

    def under(self: SpecType, path: str, source: str = "") -> SpecType:
        """This spec named ``path`` (from ``source``): itself if already so, else a re-validated copy."""
        if path == self.path and source == self.source:
            return self
        return dataclasses.replace(self, path=path, source=source)

    # -------------------------------------------------------------------------------- the edge
    @classmethod
    def edge_keys(cls) -> dict[str, str]:
        """The configuration's key of each field (its name with the unit suffix): key → field."""
        return {name + rule.suffix: name for name, rule in cls.RULES.items() if not isinstance(rule, Labels)}

    @classmethod
    def _unknown(cls, path: str, key: str, source: str) -> SpecError:
        """The error of a key this table does not take, listing the keys it takes."""
        taken = sorted(cls.edge_keys()) + [f"<label>{r.suffix}" for r in cls.RULES.values() if isinstance(r, Labels)]
        return SpecError(None, path, key, f"unknown key; this table takes {taken}", source)  # the key as given

    @classmethod
    def from_mapping(cls: type[SpecType], data: Any, path: str | None = None, source: str = "") -> SpecType:
        """The spec of a parsed configuration table (module docstring); errors name the configuration's keys."""
        path = (cls.DEFAULT_PATH or "") if path is None else path
        if not isinstance(data, Mapping):
            raise ConfigError(f"{source + ': ' if source else ''}{path or 'configuration'}: must be a table, got {data!r}")
        keys = cls.edge_keys()
        labels = [(name, rule) for name, rule in cls.RULES.items() if isinstance(rule, Labels)]
        values: dict[str, Any] = {}
        try:
            for key, value in data.items():
                name = keys.get(key)
                if name is None:
                    label = next(((n, r) for n, r in labels if key.endswith(r.suffix) and len(key) > len(r.suffix)), None)
                    if label is None:
                        raise cls._unknown(path, key, source)
                    values.setdefault(label[0], {})[key.removesuffix(label[1].suffix)] = value
                    continue
                rule = cls.RULES[name]
                if isinstance(rule, (Sub, SubList)):
                    values[name] = rule.read_table(value, join_key(path, key), source, data)
                else:
                    values[name] = rule.read(value, join_key(path, key), source)
            return cls(path=path, source=source, **values)
        except SpecError as error:
            raise error.at_edge() from None

    def to_mapping(self) -> dict[str, Any]:
        """The spec as a configuration table (the keys and units of a TOML file); fields left None are omitted."""
        out: dict[str, Any] = {}
        for name, rule in self.RULES.items():
            value = getattr(self, name)
            if value is None or (isinstance(rule, SubList) and not value):
                continue
            if isinstance(rule, Labels):
                out.update({f"{label}{rule.suffix}": number for label, number in value})
                continue
            out[name + rule.suffix] = rule.write(value)
        return out

    def with_overrides(self: SpecType, overrides: Mapping[str, Any]) -> SpecType:
        """A copy with configuration keys set (``{"ring.cutoff": 3000.0}``, in the configuration's units)."""
        spec = self
        for dotted, value in overrides.items():
            spec = spec._with_key(dotted, dotted, value)
        return spec

    def _with_key(self: SpecType, dotted: str, full: str, value: Any) -> SpecType:
        head, _, rest = dotted.partition(".")
        keys = self.edge_keys()
        labels = [(n, r) for n, r in self.RULES.items() if isinstance(r, Labels) and head.endswith(r.suffix)]
        if head not in keys and labels and not rest:
            name, rule = labels[0]
            merged = dict(getattr(self, name))
            merged[head.removesuffix(rule.suffix)] = value
            return self._replaced(name, merged)
        if head not in keys:
            raise self._unknown(self.path, head, self.source)
        name = keys[head]
        rule = self.RULES[name]
        if rest:
            child = getattr(self, name)
            if not isinstance(child, Spec):
                prefix = full[: len(full) - len(rest) - 1]
                raise ConfigError(f"override {full}: {prefix} is not a table of the configuration")
            return self._replaced(name, child._with_key(rest, full, value))
        return self._replaced(name, rule.read(value, self.key(head), self.source))

    def _replaced(self: SpecType, name: str, value: Any) -> SpecType:
        try:
            return dataclasses.replace(self, **{name: value})
        except SpecError as error:
            raise error.at_edge() from None


def specification(cls: type[SpecType]) -> type[SpecType]:
    """Declare a specification: a frozen, keyword-only dataclass whose unknown keywords are refused by name.

    Every field needs a rule in ``cls.RULES`` (checked here, so a field cannot go unvalidated).
    """
    cls = dataclass(frozen=True, kw_only=True)(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unruled = sorted(names - {"path", "source"} - set(cls.RULES))
    if unruled:
        raise TypeError(f"specification {cls.__name__}: fields without a rule: {unruled}")
    init = cls.__init__

    @functools.wraps(init)
    def __init__(self: Spec, **values: Any) -> None:
        unknown = sorted(set(values) - names)
        if unknown:
            path = values.get("path")
            path = (cls.DEFAULT_PATH if cls.DEFAULT_PATH is not None else cls.__name__) if path is None else path
            raise SpecError(None, path, unknown[0], f"unknown key; this table takes {sorted(cls.RULES)}",
                            values.get("source", ""))
        init(self, **values)

    cls.__init__ = __init__  # type: ignore[method-assign]
    return cls
