"""The model commands of the ``gearsym`` CLI — ``modes``, ``inspect``, ``simulate``, ``sensitivity`` — on the planetary API.

Registered through the ``gearsym.commands`` entry point. Each is a thin layer over
:func:`components.planetary.load` and the results it returns: what a command prints, the API returns as
data. ``--config`` takes a built-in name or a TOML file; ``--set KEY=VALUE`` overrides a configuration key
(a rebuild), and a misspelt key fails at load, naming itself (exit status 2).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from components.planetary.api import DEFAULT_CONFIGURATION, DEFAULT_STEADY_STATE_METHOD, RING_MODELS, describe_method, load
from components.planetary.results import SteadyState, save_figure
from gearsym import ConfigError
from gearsym.config import parse_override
from gearsym.periodic_steady_state import DEFAULT_HARMONICS
from gearsym.summary import summarize


def configuration_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The ``--set KEY=VALUE`` overrides of the command line."""
    return dict(parse_override(text) for text in (args.set or []))


def add_configuration_arguments(parser: argparse.ArgumentParser) -> None:
    """``--config`` and ``--set``: which stage, with which configuration overrides."""
    parser.add_argument("--config", metavar="PATH", help="configuration file or built-in name (default: five_mw)")
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", help="override a configuration key, e.g. stage.planets=4")


def write_steady_state(state: SteadyState, out: Path) -> list[Path]:
    """Write mesh_forces.csv (and ring_fields.csv), metrics.json and mesh_forces.png into ``out``."""
    return [*state.to_csv(out), state.to_json(out / "metrics.json"), save_figure(state.plot(), out / "mesh_forces.png")]


def _modes(args: argparse.Namespace) -> int:
    model = load(args.config or DEFAULT_CONFIGURATION, configuration_overrides(args))
    result = model.modes()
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
    print(json.dumps(summary.to_dict(), indent=2) if args.json else summary.to_text())
    return 0


def _simulate(args: argparse.Namespace) -> int:
    model = load(args.config or DEFAULT_CONFIGURATION, configuration_overrides(args), ring=args.ring)
    method = args.method or ("time" if args.scheme else DEFAULT_STEADY_STATE_METHOD)
    if method == "harmonic" and args.scheme:
        raise ConfigError("--scheme chooses the time integrator: it needs --method time")
    options = {"scheme": args.scheme or "hht"} if method == "time" else {}
    state = model.simulate(periods=args.periods, duration=args.duration, method=method, **options)
    metrics = state.metrics()
    written = write_steady_state(state, Path(args.out)) if args.out else []
    if args.json:
        print(json.dumps({**metrics, "seconds": state.seconds}, indent=2))
        return 0
    print(f"{metrics['model']}: {metrics['coordinates']} coordinates, {metrics['ring']} ring, f_m = {metrics['mesh_frequency_hz']:.3f} Hz")
    floquet = metrics.get("floquet_multiplier_max")
    print(f"{describe_method(metrics)}, periodic steady state over {metrics['periods']} mesh periods"
          + (f", largest Floquet multiplier {floquet:.6f}" if floquet is not None else ""))
    for kind in ("sun_planet", "ring_planet"):
        print(f"  {kind:<12} dynamic factor {metrics['dynamic_factor'][kind]:.4f}   load sharing {metrics['load_sharing'][kind]:.4f}"
              f"   static force {metrics['static_mesh_force_N'][kind] / 1e3:.1f} kN")
    if "max_ring_von_mises_Pa" in metrics:
        print(f"  ring: max von Mises {metrics['max_ring_von_mises_Pa'] / 1e6:.2f} MPa, max deformation {metrics['max_ring_deformation_m'] * 1e6:.2f} µm")
    print("  seconds: " + ", ".join(f"{k} {v:.2f}" for k, v in state.seconds.items()))
    for path in written:
        print(f"written: {path}")
    return 0


def _names(text: str) -> list[str]:
    return [name.strip() for name in text.split(",") if name.strip()]


def _sensitivity(args: argparse.Namespace) -> int:
    model = load(args.config or DEFAULT_CONFIGURATION, configuration_overrides(args), ring=args.ring)
    result = model.sensitivity(_names(args.of), _names(args.wrt), check=args.check, harmonics=args.harmonics,
                               relative_step=args.step)
    written = [result.to_json(Path(args.out) / "sensitivity.json")] if args.out else []
    print(json.dumps(result.to_dict(), indent=2) if args.json else result.to_text())
    for path in written:
        print(f"written: {path}")
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``modes``, ``inspect``, ``simulate`` and ``sensitivity`` to the ``gearsym`` parser."""
    modes = commands.add_parser("modes", help="natural frequencies, mode types and energy shares")
    add_configuration_arguments(modes)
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
    simulate.add_argument("--method", choices=["harmonic", "time"],
                          help=f"steady-state method: harmonic balance or the time-domain monodromy (default {DEFAULT_STEADY_STATE_METHOD})")
    simulate.add_argument("--scheme", choices=["hht", "rk4"], help="time integration scheme of --method time (default hht)")
    simulate.add_argument("--json", action="store_true", help="print one JSON object with the metrics")
    simulate.add_argument("--out", metavar="DIR", help="write mesh_forces.csv, metrics.json, the figure (and ring_fields.csv)")
    simulate.set_defaults(handler=_simulate)

    sensitivity = commands.add_parser(
        "sensitivity", help="exact derivatives of steady-state metrics with respect to model parameters")
    add_configuration_arguments(sensitivity)
    sensitivity.add_argument("--ring", help=f"ring model: {' | '.join(RING_MODELS)} (default: the configuration's)")
    sensitivity.add_argument("--of", required=True, metavar="METRIC[,METRIC]",
                             help="metrics: dynamic_factor.<type>, load_sharing.<type> (':ks' smooth), ring_von_mises, "
                                  "ring_deformation, mesh_force_amplitude.<mesh>.<h>; <type> sun_planet | ring_planet")
    sensitivity.add_argument("--wrt", required=True, metavar="PARAM[,PARAM]", help="model parameters (gearsym inspect lists them)")
    sensitivity.add_argument("--check", action="store_true", help="compare each derivative with central differences")
    sensitivity.add_argument("--step", type=float, default=1e-4, metavar="EPS",
                             help="relative step of the --check differences, h = EPS·|z| (default 1e-4)")
    sensitivity.add_argument("--harmonics", type=int, metavar="H", help=f"harmonics of the steady state (default {DEFAULT_HARMONICS})")
    sensitivity.add_argument("--json", action="store_true", help="print one JSON object")
    sensitivity.add_argument("--out", metavar="DIR", help="write sensitivity.json")
    sensitivity.set_defaults(handler=_sensitivity)
