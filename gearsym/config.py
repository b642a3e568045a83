"""Reading TOML configuration files and dotted-key overrides (``stage.planets=4``).

The tables are read into typed, validated specifications by :mod:`gearsym.spec`, whose rules name the
full key and the rule of every bad value; :class:`ConfigTable` reads a table key by key with the same rules.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Iterable, Mapping
from importlib.resources import files
from pathlib import Path
from typing import Any

from gearsym.errors import ConfigError
from gearsym.spec import REQUIRED, Flag, Integer, Number, Numbers, Rule, RuleBroken, Text, join_key


def load_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file; a missing or malformed file raises :class:`ConfigError` with the cause."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: configuration file not found")
    try:
        with path.open("rb") as handle:
            return tomllib.load(handle)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: malformed TOML: {error}") from None


def packaged_tomls(package: str, folder: str) -> list[str]:
    """Names (file stems) of the TOML files shipped in ``folder`` of ``package``."""
    return sorted(p.name.removesuffix(".toml") for p in files(package).joinpath(folder).iterdir()
                  if p.name.endswith(".toml"))


def toml_source(name_or_path: str | Path, package: str, folder: str) -> tuple[Path, bool]:
    """Where a TOML input named on the command line or in code lives: ``(path, is_packaged)``.

    A name with a ``.toml`` suffix or an existing path is that path (``is_packaged`` False); any other name is
    the shipped file ``folder/<name>.toml`` of ``package``. The caller checks ``path.is_file()`` and words the error.
    """
    candidate = Path(name_or_path)
    if candidate.suffix == ".toml" or candidate.exists():
        return candidate, False
    return Path(str(files(package).joinpath(folder, f"{name_or_path}.toml"))), True


def apply_overrides(data: dict[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Set dotted keys (``stage.planets = 4``) in a parsed configuration; intermediate tables must exist."""
    for dotted, value in overrides.items():
        *path, last = dotted.split(".")
        table = data
        for i, key in enumerate(path):
            if not isinstance(table.get(key), dict):
                raise ConfigError(f"override {dotted}: {'.'.join(path[: i + 1])} is not a table of the configuration")
            table = table[key]
        table[last] = value
    return data


def parse_override(text: str) -> tuple[str, Any]:
    """Parse ``key=value`` (the value as TOML: 4, 1.5e9, "flexible", true)."""
    if "=" not in text:
        raise ConfigError(f"override {text!r}: expected key=value")
    key, raw = text.split("=", 1)
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return key.strip(), value


class ConfigTable:
    """A TOML table at a dotted ``path`` in file ``source``, read key by key with the rules of :mod:`gearsym.spec`.

    For tables that are not read into a specification: every accessor checks the value against the same rule
    (and with the same message) as a specification field would, and :meth:`finish` rejects keys nobody read.
    """

    def __init__(self, data: Mapping[str, Any], path: str = "", source: str = "") -> None:
        if not isinstance(data, Mapping):
            raise ConfigError(f"{self._where(source, path)}must be a table, got {type(data).__name__}")
        self.data = data
        self.path = path
        self.source = source
        self._read: set[str] = set()

    @staticmethod
    def _where(source: str, path: str) -> str:
        prefix = f"{source}: " if source else ""
        return f"{prefix}{path}: " if path else prefix

    def key(self, name: str) -> str:
        """The full dotted name of a key of this table."""
        return join_key(self.path, name)

    def error(self, name: str, message: str) -> ConfigError:
        """A ConfigError naming key ``name`` of this table."""
        prefix = f"{self.source}: " if self.source else ""
        return ConfigError(f"{prefix}{self.key(name)}: {message}")

    def has(self, name: str) -> bool:
        """True if the key is present."""
        return name in self.data

    def _get(self, name: str, default: Any) -> Any:
        self._read.add(name)
        if name in self.data:
            return self.data[name]
        if default is REQUIRED:
            raise self.error(name, "required key is missing")
        return default

    def _checked(self, name: str, rule: Rule, default: Any) -> Any:
        value = self._get(name, default)
        if value is None:
            return None
        try:
            return rule.valid(value, None, self.key(name))
        except RuleBroken as broken:
            raise self.error(name, broken.text) from None

    def number(self, name: str, unit: str, *, default: Any = REQUIRED, positive: bool = False, nonnegative: bool = False,
               minimum: float | None = None, maximum: float | None = None) -> float:
        """A real number in ``unit`` (:class:`gearsym.spec.Number`)."""
        return self._checked(name, Number(unit, positive, nonnegative, minimum, maximum), default)

    def angle_deg(self, name: str, *, default: Any = REQUIRED, minimum: float = -360.0, maximum: float = 360.0) -> float:
        """An angle given in degrees (key ending ``_deg``), returned in radians."""
        return math.radians(self.number(name, "deg", default=default, minimum=minimum, maximum=maximum))

    def integer(self, name: str, *, default: Any = REQUIRED, minimum: int | None = None) -> int:
        """An integer, ≥ ``minimum`` if given."""
        return self._checked(name, Integer(minimum), default)

    def string(self, name: str, *, choices: Iterable[str] | None = None, default: Any = REQUIRED) -> str:
        """A string, one of ``choices`` if given."""
        return self._checked(name, Text(None if choices is None else tuple(choices)), default)

    def boolean(self, name: str, *, default: Any = REQUIRED) -> bool:
        """A boolean."""
        return self._checked(name, Flag(), default)

    def numbers(self, name: str, unit: str, *, length: int | None = None, default: Any = REQUIRED) -> list[float]:
        """An array of numbers (of ``length`` if given)."""
        value = self._checked(name, Numbers(unit, length), default)
        return None if value is None else list(value)

    def table(self, name: str, *, default: Any = REQUIRED) -> ConfigTable:
        """A sub-table (an empty one if absent and ``default`` is given)."""
        value = self._get(name, default)
        if value is default and default is not REQUIRED:
            value = {} if value is None else value
        if not isinstance(value, Mapping):
            raise self.error(name, f"must be a table, got {value!r}")
        return ConfigTable(value, self.key(name), self.source)

    def tables(self, name: str) -> list[ConfigTable]:
        """An array of tables (``[[name]]``)."""
        value = self._get(name, REQUIRED)
        if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
            raise self.error(name, "must be an array of tables ([[...]])")
        return [ConfigTable(v, f"{self.key(name)}[{i + 1}]", self.source) for i, v in enumerate(value)]

    def finish(self) -> None:
        """Reject keys that were never read (misspelt or unsupported)."""
        unknown = sorted(set(self.data) - self._read)
        if unknown:
            raise self.error(unknown[0], f"unknown key; this table takes {sorted(self._read)}")
