"""The targets file of a calibration (TOML): target natural frequencies and the free parameters with their bounds.

:func:`read_targets` reads and validates a file, :func:`format_targets` writes one (e.g. the targets a study used).

Format (frequencies in Hz, every other value in the SI unit of its parameter)::

    [calibration]                       # optional
    identifiability_tolerance = 1e-3    # relative threshold on the singular values (gearsym.calibration)

    [[target]]                          # one table per target natural frequency
    frequency_hz = 27.0                 # > 0
    type = "rotational-axial"           # optional: the mode type, as the model's mode classifier names it
    order = 1                           # optional: 1-based order among the model's modes of that type (without a
                                        #   type: among its distinct natural frequencies); default: by ascending
                                        #   frequency; give it to every target of a type or to none
    weight = 1.0                        # optional, > 0: multiplies the squared relative residual
    shape = { "carrier.z" = 1.0, "planet1.z" = 0.4 }   # optional: mode shape on named coordinates, paired by
                                        #   MAC instead of order; give it to every target or to none

    [free]                              # the parameters to fit: name (or pattern) = bounds ...
    "carrier_support.k_z" = [1.5e8, 1.5e9]
    "planet*.mass" = { bounds = [721.0, 1626.0], start = 1215.0, scaling = "log" }

A free key is a model parameter's name or a shell-style pattern (``*``, ``?``, ``[xy]``) that ties every parameter
it matches to one value. ``start`` defaults to the model's value, ``scaling`` to "log" for a positive lower bound
and "linear" otherwise. Every rule is checked when the file is read; an error names the key and the rule. The
rules that involve the model (names, patterns, parameter ranges, types) are checked when the calibration starts.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gearsym.calibration import IDENTIFIABILITY_TOLERANCE, SCALINGS, FreeParameter
from gearsym.config import ConfigTable, load_toml
from gearsym.errors import ConfigError, ModelError
from gearsym.mode_pairing import FrequencyTarget, check_targets


@dataclass(frozen=True)
class CalibrationTargets:
    """The contents of a targets file: targets, free parameters and the identifiability tolerance."""

    targets: tuple[FrequencyTarget, ...]
    free: tuple[FreeParameter, ...]
    identifiability_tolerance: float = IDENTIFIABILITY_TOLERANCE

    def select(self, names: list[str]) -> CalibrationTargets:
        """Only the free parameters named (each must be a key of the file's ``[free]`` table)."""
        keys = [p.name for p in self.free]
        unknown = [n for n in names if n not in keys]
        if unknown:
            raise ConfigError(f"--free {unknown[0]}: not in the targets file's [free] table, which gives bounds to {keys}")
        return CalibrationTargets(self.targets, tuple(p for p in self.free if p.name in names), self.identifiability_tolerance)


def _target(table: ConfigTable) -> FrequencyTarget:
    shape = None
    if table.has("shape"):
        shape_table = table.table("shape")
        shape = {name: shape_table.number(name, "1") for name in list(shape_table.data)}
    target = _checked(None, lambda: FrequencyTarget(
        frequency_hz=table.number("frequency_hz", "Hz"),
        label=table.string("type", default=None) if table.has("type") else None,
        order=table.integer("order", minimum=1) if table.has("order") else None,
        weight=table.number("weight", "1", default=1.0),
        shape=shape,
        name=table.path,
    ), table.source)
    table.finish()
    return target


def _free(table: ConfigTable, name: str) -> FreeParameter:
    value = table.data[name]
    if isinstance(value, list):
        lower, upper = table.numbers(name, "SI", length=2)
        start, scaling = None, None
    else:
        entry = table.table(name)
        lower, upper = entry.numbers("bounds", "SI", length=2)
        start = entry.number("start", "SI", default=None)
        scaling = entry.string("scaling", choices=SCALINGS, default=None) if entry.has("scaling") else None
        entry.finish()
    return _checked(table.key(name), lambda: FreeParameter(name, lower, upper, start, scaling), table.source)


def _checked(key: str | None, build: Callable[[], Any], source: str) -> Any:
    """``build()``, its ModelError re-raised as a ConfigError naming the file and ``key`` (None: the error names it)."""
    try:
        return build()
    except ModelError as error:
        raise ConfigError(f"{source}: {key + ': ' if key else ''}{error}") from None


def read_targets(path: str | Path) -> CalibrationTargets:
    """Read and validate a targets file (module docstring)."""
    source = str(path)
    root = ConfigTable(load_toml(path), "", source)
    tolerance = IDENTIFIABILITY_TOLERANCE
    if root.has("calibration"):
        options = root.table("calibration")
        tolerance = options.number("identifiability_tolerance", "1", default=IDENTIFIABILITY_TOLERANCE)
        if not 0 < tolerance < 1:
            raise options.error("identifiability_tolerance", f"must lie in (0, 1), got {tolerance:g}")
        options.finish()
    targets = tuple(_target(t) for t in root.tables("target"))
    if not targets:
        raise root.error("target", "give at least one [[target]]")
    _checked(None, lambda: check_targets(targets), source)
    free_table = root.table("free")
    free = tuple(_free(free_table, name) for name in list(free_table.data))
    if not free:
        raise root.error("free", "give at least one free parameter with its bounds")
    root.finish()
    return CalibrationTargets(targets, free, tolerance)


def _toml_key(name: str) -> str:
    return json.dumps(name)  # a TOML basic string: every free key and coordinate name is plain ASCII


def format_targets(contents: CalibrationTargets) -> str:
    """The targets file of ``contents`` (TOML, the format of the module docstring; :func:`read_targets` reads it back)."""
    lines = ["[calibration]", f"identifiability_tolerance = {contents.identifiability_tolerance!r}", ""]
    for target in contents.targets:
        lines += ["[[target]]", f"frequency_hz = {float(target.frequency_hz)!r}"]
        if target.label is not None:
            lines.append(f"type = {_toml_key(target.label)}")
        if target.order is not None:
            lines.append(f"order = {target.order}")
        lines.append(f"weight = {float(target.weight)!r}")
        if target.shape is not None:
            entries = ", ".join(f"{_toml_key(k)} = {float(v)!r}" for k, v in target.shape.items())
            lines.append(f"shape = {{ {entries} }}")
        lines.append("")
    lines.append("[free]")
    for parameter in contents.free:
        entry = f"bounds = [{float(parameter.lower)!r}, {float(parameter.upper)!r}]"
        if parameter.start is not None:
            entry += f", start = {float(parameter.start)!r}"
        if parameter.scaling is not None:
            entry += f", scaling = {_toml_key(parameter.scaling)}"
        lines.append(f"{_toml_key(parameter.name)} = {{ {entry} }}")
    return "\n".join(lines) + "\n"
