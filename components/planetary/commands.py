"""The model commands of the ``gearsym`` CLI — ``modes``, ``inspect``, ``simulate`` — on the planetary API.

Registered through the ``gearsym.commands`` entry point. Each is a thin layer over
:func:`components.planetary.load` and the results it returns: what a command prints, the API returns as
data. ``--config`` takes a built-in name or a TOML file; ``--set KEY=VALUE`` overrides a configuration key
(a rebuild), and a misspelt key fails at load, naming itself (exit status 2); ``--value NAME=VALUE`` sets a
parameter of the built model (no rebuild), refused naming it if outside its valid range (a design box).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from components.planetary.api import DEFAULT_CONFIGURATION, RING_MODELS, load
from components.planetary.results import SteadyState, save_figure
from gearsym import ConfigError
from gearsym.config import parse_override
from gearsym.summary import summarize


def configuration_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The ``--set KEY=VALUE`` overrides of the command line."""
    return dict(parse_override(text) for text in (args.set or []))


def parameter_values(args: argparse.Namespace) -> dict[str, float]:
    """The ``--value NAME=VALUE`` parameter values of the command line (no rebuild; checked by the model)."""
    values = {}
    for name, value in (parse_override(text) for text in (args.value or [])):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"--value {name}={value!r}: a parameter value must be a number")
        values[name] = float(value)
    return values


def add_parameter_arguments(parser: argparse.ArgumentParser) -> None:
    """``--value``: a parameter value of the built model (no rebuild), unlike ``--set`` (a configuration override)."""
    parser.add_argument("--value", metavar="NAME=VALUE", action="append",
                        help="a parameter value, no rebuild (gearsym inspect lists them), e.g. ring.gamma=1.2")


def add_configuration_arguments(parser: argparse.ArgumentParser) -> None:
    """``--config`` and ``--set``: which stage, with which configuration overrides."""
    parser.add_argument("--config", metavar="PATH", help="configuration file or built-in name (default: five_mw)")
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", help="override a configuration key, e.g. stage.planets=4")


def write_steady_state(state: SteadyState, out: Path) -> list[Path]:
    """Write mesh_forces.csv (and ring_fields.csv), metrics.json and mesh_forces.png into ``out``."""
    return [*state.to_csv(out), state.to_json(out / "metrics.json"), save_figure(state.plot(), out / "mesh_forces.png")]


def _modes(args: argparse.Namespace) -> int:
    model = load(args.config or DEFAULT_CONFIGURATION, configuration_overrides(args))
    result = model.modes(parameter_values(args))
    if args.json:
        print(json.dumps(result.metrics(), indent=2))
        return 0
    print(f"{model.model.name}: {model.model.size} coordinates ({model.source})")
    print(f"{'mode':>4} {'frequency [Hz]':>15} {'type':<22} mult.")
    for row in result.table():
        print(f"{row['index'] + 1:>4} {row['frequency_hz']:>15.2f} {row['type']:<22} {row['multiplicity']}")
    return 0


def _inspect(args: argparse.Namespace) -> int:
    model = load(args.config or DEFAULT_CONFIGURATION, configuration_overrides(args))
    summary = summarize(model.model)
    ring = model.stage.ring.basis_report() if hasattr(model.stage.ring, "basis_report") else None
    if args.json:
        print(json.dumps({**summary.to_dict(), **({"ring_basis": ring} if ring else {})}, indent=2))
        return 0
    print(summary.to_text())
    if ring:
        box = ", ".join(f"{n} {lo:g}–{hi:g}" for n, (lo, hi) in ring["box"].items()) if ring["box"] else "none (one point)"
        print(f"ring basis: {ring['basis_size']} coordinates ({ring['corrections']} static corrections), cutoff "
              f"{ring['cutoff_hz']:g} Hz, tolerance {ring['tolerance']:g}, design box: {box}")
    return 0


def _simulate(args: argparse.Namespace) -> int:
    model = load(args.config or DEFAULT_CONFIGURATION, configuration_overrides(args), ring=args.ring)
    state = model.simulate(periods=args.periods, duration=args.duration, scheme=args.scheme)
    metrics = state.metrics()
    written = write_steady_state(state, Path(args.out)) if args.out else []
    if args.json:
        print(json.dumps({**metrics, "seconds": state.seconds}, indent=2))
        return 0
    print(f"{metrics['model']}: {metrics['coordinates']} coordinates, {metrics['ring']} ring, f_m = {metrics['mesh_frequency_hz']:.3f} Hz")
    print(f"scheme {metrics['scheme']}, step {metrics['step_s']:.4g} s, periodic steady state over {metrics['periods']} mesh periods")
    for kind in ("sun_planet", "ring_planet"):
        print(f"  {kind:<12} dynamic factor {metrics['dynamic_factor'][kind]:.4f}   load sharing {metrics['load_sharing'][kind]:.4f}"
              f"   static force {metrics['static_mesh_force_N'][kind] / 1e3:.1f} kN")
    if "max_ring_von_mises_Pa" in metrics:
        print(f"  ring: max von Mises {metrics['max_ring_von_mises_Pa'] / 1e6:.2f} MPa, max deformation {metrics['max_ring_deformation_m'] * 1e6:.2f} µm")
    print("  seconds: " + ", ".join(f"{k} {v:.2f}" for k, v in state.seconds.items()))
    for path in written:
        print(f"written: {path}")
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``modes``, ``inspect`` and ``simulate`` to the ``gearsym`` parser."""
    modes = commands.add_parser("modes", help="natural frequencies, mode types and energy shares")
    add_configuration_arguments(modes)
    add_parameter_arguments(modes)
    modes.add_argument("--json", action="store_true", help="print one JSON object with a list 'modes'")
    modes.set_defaults(handler=_modes)

    inspect = commands.add_parser("inspect", help="coordinates, parameters, energies, equations and sparsity of a model")
    add_configuration_arguments(inspect)
    inspect.add_argument("--json", action="store_true", help="print the summary as JSON")
    inspect.set_defaults(handler=_inspect)

    simulate = commands.add_parser("simulate", help="dynamic response: mesh forces, dynamic factor, load sharing, ring stress")
    add_configuration_arguments(simulate)
    simulate.add_argument("--ring", help=f"ring model: {' | '.join(RING_MODELS)} (default: the configuration's)")
    span = simulate.add_mutually_exclusive_group()
    span.add_argument("--periods", type=int, help="mesh periods to record (default 2)")
    span.add_argument("--duration", type=float, help="seconds to record (rounded up to whole mesh periods)")
    simulate.add_argument("--scheme", default="hht", choices=["hht", "rk4"], help="integration scheme (default hht)")
    simulate.add_argument("--json", action="store_true", help="print one JSON object with the metrics")
    simulate.add_argument("--out", metavar="DIR", help="write mesh_forces.csv, metrics.json, the figure (and ring_fields.csv)")
    simulate.set_defaults(handler=_simulate)
