"""The study commands of the ``gearsym`` CLI — ``study``, ``bench``, ``run`` — registered through the
``gearsym.commands`` entry point (the model commands ``modes``, ``inspect``, ``simulate`` are
:mod:`components.planetary.commands`). Each is a thin layer over the studies' functions.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from components.planetary.api import DEFAULT_CONFIGURATION
from components.planetary.commands import add_configuration_arguments, configuration_overrides
from studies import box_accuracy
from gearsym import ConfigError


def _study(args: argparse.Namespace) -> int:
    from studies.registry import STUDIES, study_runner

    if args.list or not args.name:
        for name, (_, description) in STUDIES.items():
            print(f"{name:<22} {description}")
        print(f"{'all':<22} every study in turn, with the wall time of each and of the whole reproduction")
        return 0
    if args.name == "all":
        from studies.reproduction import reproduce

        report = reproduce(Path(args.out or "results"), args.quick)
        print(report.summary)
        return 0
    out = Path(args.out or f"results/{args.name}")
    runner = study_runner(args.name)
    if args.scheduler or args.workers:
        import inspect

        from studies.sweep import make_executor

        if "executor" not in inspect.signature(runner).parameters:
            raise ConfigError(f"study {args.name} runs no sweep: --scheduler and --workers apply to sweeping studies only")
        with make_executor(scheduler=args.scheduler, workers=args.workers) as executor:
            report = runner(out, args.quick, executor=executor)
    else:
        report = runner(out, args.quick)
    print(report.summary)
    print(f"\n{args.name}: {report.seconds:.1f} s; written: " + ", ".join(str(f) for f in report.files))
    return 0


def _bench(args: argparse.Namespace) -> int:
    import sys

    from studies.bench import format_report, run_benchmark, write_benchmark

    data = run_benchmark(args.config, args.ring, args.duration, args.repeats, quick=args.quick, overrides=configuration_overrides(args),
                         start=args.start, steady_state=not args.no_steady_state, log=lambda message: print(message, file=sys.stderr, flush=True))
    written = write_benchmark(data, Path(args.out)) if args.out else None
    print(json.dumps(data, indent=2, default=float) if args.json else format_report(data))
    if written and not args.json:
        print(f"written: {written}")
    return 0


def _run(args: argparse.Namespace) -> int:
    from studies.main_job import run_main_job

    report = run_main_job(args.config or DEFAULT_CONFIGURATION, configuration_overrides(args), Path(args.out))
    print(report.text)
    return 0


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``study``, ``bench``, ``run`` and ``box-accuracy`` to the ``gearsym`` parser."""
    box_accuracy.register(commands)
    study = commands.add_parser("study", help="run one of the seed paper's studies (gearsym study --list)")
    study.add_argument("name", nargs="?", help="the study to run")
    study.add_argument("--list", action="store_true", help="list the studies")
    study.add_argument("--quick", action="store_true", help="reduced resolution that still checks every claim")
    study.add_argument("--out", metavar="DIR", help="output folder (default results/NAME)")
    study.add_argument("--scheduler", metavar="ADDRESS", help="run the sweep on this Dask scheduler (e.g. tcp://host:8786)")
    study.add_argument("--workers", type=int, metavar="N", help="processes of the local sweep pool (default: all cores)")
    study.set_defaults(handler=_study)

    bench = commands.add_parser("bench", help="benchmark: compiled runs vs SciPy solve_ivp and CVODES at equal accuracy")
    bench.add_argument("--config", default="five_mw", metavar="PATH", help="configuration file or built-in name (default five_mw)")
    bench.add_argument("--set", metavar="KEY=VALUE", action="append", help="override a configuration key")
    bench.add_argument("--ring", default="flexible", help="ring model: flexible | rigid (default flexible)")
    bench.add_argument("--duration", type=float, default=1.0, metavar="S", help="simulated seconds (default 1)")
    bench.add_argument("--repeats", type=int, default=3, metavar="N", help="timed runs per method, medians reported (default 3)")
    bench.add_argument("--quick", action="store_true", help="CI mode: duration <= 0.1 s, one repeat, short budgets")
    bench.add_argument("--no-steady-state", action="store_true",
                       help="skip the periodic-steady-state benchmark (harmonic balance vs monodromy and RK45)")
    bench.add_argument("--json", action="store_true", help="print the benchmark data as one JSON object")
    bench.add_argument("--out", metavar="DIR", help="write bench.json into DIR")
    bench.add_argument("--start", default="steady", choices=["steady", "rest"],
                       help="headline start: the periodic steady state (the operating state, default) or rest in the"
                            " static equilibrium; the other start is reported too")
    bench.set_defaults(handler=_bench)

    run = commands.add_parser("run", help="the main job on a configuration (default: the built-in default)")
    add_configuration_arguments(run)
    run.add_argument("--out", default="results/run", help="output folder for the report (default: results/run)")
    run.set_defaults(handler=_run)
