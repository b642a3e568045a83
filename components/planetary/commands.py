"""The model commands of the ``gearsym`` CLI — ``modes``, ``inspect``, ``simulate``, ``signal``, ``sensitivity`` — on
the planetary API.

Registered through the ``gearsym.commands`` entry point. Each is a thin layer over
:func:`components.planetary.load` and the results it returns: what a command prints, the API returns as
data. ``--config`` takes a built-in name or a TOML file; ``--set KEY=VALUE`` overrides a configuration key
(a rebuild), and a misspelt key fails at load, naming itself (exit status 2); ``--value NAME=VALUE`` sets a
parameter of the built model (no rebuild), refused naming it if outside its valid range (a design box). Figures
are PNG, with ``--svg`` also SVG (:mod:`components.planetary.stage_figures`); angles on the command line are in
degrees, converted to radians here.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from components.planetary.api import DEFAULT_CONFIGURATION, DEFAULT_STEADY_STATE_METHOD, RING_MODELS, describe_method, load
from components.planetary.results import SensorSignalResult, SteadyState, save_figure
from components.planetary.stage_figures import write_mode_figures, write_sensor_figures, write_steady_state_figures
from components.planetary.vibration_signal import DEFAULT_FLOOR, sensor_sampling
from gearsym import ConfigError
from gearsym.config import parse_override
from gearsym.periodic_steady_state import DEFAULT_HARMONICS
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


def figure_formats(args: argparse.Namespace) -> tuple[str, ...]:
    """("png",), or ("png", "svg") with ``--svg``."""
    return ("png", "svg") if getattr(args, "svg", False) else ("png",)


def write_steady_state(state: SteadyState, out: Path, formats: tuple[str, ...] = ("png",)) -> list[Path]:
    """Write mesh_forces.csv (and ring_fields.csv), metrics.json, mesh_forces.png and the spectra and ring
    deformation figures (:func:`~components.planetary.stage_figures.write_steady_state_figures`) into ``out``."""
    files = [*state.to_csv(out), state.to_json(out / "metrics.json")]
    files += [save_figure(state.plot(), out / f"mesh_forces.{fmt}") for fmt in formats]
    return files + write_steady_state_figures(state, out, formats=formats)


def positive_integer(text: str) -> int:
    """An integer ≥ 1 from the command line (argparse type)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value}: the rule is an integer ≥ 1")
    return value


def checked_number(text: str, accept: Callable[[float], bool], rule: str) -> float:
    """``float(text)`` if ``accept`` takes it, else an argparse error stating ``rule``."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not accept(value):
        raise argparse.ArgumentTypeError(f"{value}: the rule is {rule}")
    return value


def relative_floor(text: str) -> float:
    """A floor 0 ≤ F < 1 from the command line (argparse type)."""
    return checked_number(text, lambda value: 0 <= value < 1, "0 ≤ floor < 1 (a fraction of the largest line)")


def finite_angle(text: str) -> float:
    """A finite angle [°] from the command line (argparse type)."""
    return checked_number(text, math.isfinite, "a finite angle in degrees")


def _modes(args: argparse.Namespace) -> int:
    if args.animate is not None and not args.plot:
        raise ConfigError(f"--animate {args.animate}: the animation is written with the sheet, give --plot DIR")
    model = load(args.config or DEFAULT_CONFIGURATION, configuration_overrides(args))
    result = model.modes(parameter_values(args))
    if args.animate is not None and args.animate > len(result.modes):
        raise ConfigError(f"--animate {args.animate}: the rule is a mode number 1 … {len(result.modes)}")
    written = []
    if args.plot:
        animate = None if args.animate is None else args.animate - 1
        written = write_mode_figures(result, Path(args.plot), animate=animate, formats=figure_formats(args))
    if args.json:
        print(json.dumps(result.metrics(), indent=2))
        return 0
    print(f"{model.model.name}: {model.model.size} coordinates ({model.source})")
    print(f"{'mode':>4} {'frequency [Hz]':>15} {'type':<22} mult.")
    for row in result.table():
        print(f"{row['index'] + 1:>4} {row['frequency_hz']:>15.2f} {row['type']:<22} {row['multiplicity']}")
    for path in written:
        print(f"written: {path}")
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
    method = args.method or ("time" if args.scheme else DEFAULT_STEADY_STATE_METHOD)
    if method == "harmonic" and args.scheme:
        raise ConfigError("--scheme chooses the time integrator: it needs --method time")
    options = {"scheme": args.scheme or "hht"} if method == "time" else {}
    state = model.simulate(periods=args.periods, duration=args.duration, method=method, **options)
    metrics = state.metrics()
    written = write_steady_state(state, Path(args.out), figure_formats(args)) if args.out else []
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


def _signal(args: argparse.Namespace) -> int:
    model = load(args.config or DEFAULT_CONFIGURATION, configuration_overrides(args), ring=args.ring)
    state = model.simulate(periods=1, outputs_per_period=sensor_sampling(model.stage),
                           method=args.method or DEFAULT_STEADY_STATE_METHOD)
    result = state.sensor_signal(math.radians(args.sensor_angle_deg), args.revolutions)
    written = write_sensor_figures(result, Path(args.out), floor=args.floor, formats=figure_formats(args)) if args.out else []
    print_sensor_lines(result, args.floor, args.json)
    if not args.json:  # the JSON output stays one object
        for path in written:
            print(f"written: {path}")
    return 0


def print_sensor_lines(result: SensorSignalResult, floor: float, as_json: bool) -> None:
    """Print the sensor spectrum's lines above ``floor`` (a table, or :meth:`SensorSignalResult.metrics` as JSON)."""
    if as_json:
        print(json.dumps(result.metrics(floor), indent=2))
        return
    data = result.metrics(floor)
    print(f"{data['model']}: sensor at {data['sensor_angle_deg']:.1f}°, {data['revolutions']} carrier revolution(s); "
          f"f_c = {data['carrier_frequency_hz']:.5g} Hz, f_m = {data['mesh_frequency_hz']:.5g} Hz = "
          f"{data['ring_teeth']} f_c, {data['planets']} planets")
    print(f"lines above {floor:g} × the largest ({data['floor_N']:.4g} N):")
    print(f"{'frequency [Hz]':>15} {'order [-]':>10} {'amplitude [N]':>14}")
    for line in data["lines"]:
        print(f"{line['frequency_hz']:>15.4f} {line['order']:>10.2f} {line['amplitude_N']:>14.5g}")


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
    """Add ``modes``, ``inspect``, ``simulate``, ``signal`` and ``sensitivity`` to the ``gearsym`` parser."""
    modes = commands.add_parser("modes", help="natural frequencies, mode types and energy shares")
    add_configuration_arguments(modes)
    add_parameter_arguments(modes)
    modes.add_argument("--json", action="store_true", help="print one JSON object with a list 'modes'")
    modes.add_argument("--plot", metavar="DIR", help="write mode_sheet.png: the shapes of the first 12 modes")
    modes.add_argument("--animate", type=positive_integer, metavar="K",
                       help="with --plot: also write mode_K.gif, mode K (numbered from 1, as listed) animated")
    modes.add_argument("--svg", action="store_true", help="write the figures as SVG too")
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
    simulate.add_argument("--out", metavar="DIR", help="write mesh_forces.csv, metrics.json (and ring_fields.csv) and the "
                          "figures: forces over time, mesh-force spectra, ring stress spectrum, ring deformation")
    simulate.add_argument("--svg", action="store_true", help="write the figures as SVG too")
    simulate.set_defaults(handler=_simulate)

    signal = commands.add_parser("signal", help="the vibration a sensor fixed on the ring/housing measures, and its spectral lines")
    add_configuration_arguments(signal)
    signal.add_argument("--ring", help=f"ring model: {' | '.join(RING_MODELS)} (default: the configuration's)")
    signal.add_argument("--sensor-angle-deg", type=finite_angle, default=0.0, metavar="A",
                        help="angle of the sensor about the gear axis [°] (default 0: at planet 1's position at t = 0)")
    signal.add_argument("--revolutions", type=positive_integer, default=1, metavar="R",
                        help="carrier revolutions of the signal (default 1)")
    signal.add_argument("--floor", type=relative_floor, default=DEFAULT_FLOOR, metavar="F",
                        help=f"list the lines above F × the largest line other than the mean (default {DEFAULT_FLOOR:g})")
    signal.add_argument("--method", choices=["harmonic", "time"],
                        help=f"steady-state method: harmonic balance or the time-domain periodic solve (default "
                             f"{DEFAULT_STEADY_STATE_METHOD})")
    signal.add_argument("--json", action="store_true", help="print one JSON object with the lines (frequency_hz, order, amplitude_N)")
    signal.add_argument("--out", metavar="DIR", help="write sensor_signal.png, sensor_spectrum.png and sensor_spectrum.json")
    signal.add_argument("--svg", action="store_true", help="write the figures as SVG too")
    signal.set_defaults(handler=_signal)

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
