"""``gearsym calibrate``: fit a configured stage's parameters to target natural frequencies (model updating).

The stage is built from its configuration (``ring`` selects the rigid or the reduced flexible ring), its modes are
labelled by type (:func:`components.planetary.mode_types.classify_modes`: rotational, translational and planet
modes, "-axial"/"-tilting" in the spatial model), and :func:`gearsym.calibration.calibrate` fits the free parameters
of the targets file (:mod:`gearsym.calibration_targets`) by a bounded least squares with exact frequency
sensitivities. A free-parameter pattern ties the planets' parameters so that the stage stays symmetric and its
mode types defined: ``planet*.mass``, ``planet*_bearing.k_[xy]`` (radial and tangential), ``planet*_bearing.kappa_?``.

The calibrated values are parameter values of the model (``report.values``); the configuration is not changed.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from components.planetary import DEFAULT_CONFIGURATION, load
from components.planetary.mode_types import PLANET, ROTATIONAL, SPATIAL_NAMES, TRANSLATIONAL, classify_stage_modes
from components.planetary.stage import PlanetaryStage
from gearsym import ConfigError, ModalResult, Model
from gearsym.calibration import Labeller, calibrate
from gearsym.calibration_report import CalibrationReport
from gearsym.calibration_targets import CalibrationTargets, read_targets
from gearsym.config import parse_override
from gearsym.results import write_json_atomic, write_text_atomic


def build_stage_model(config: str | Path | None, *, ring: str | None = None,
                      overrides: Mapping[str, Any] | None = None) -> tuple[PlanetaryStage, Model]:
    """The stage and model of a configuration (built-in name, path, or None for the default), with the ring model
    ("rigid" or "flexible", default the configuration's) and configuration overrides."""
    model = load(config or DEFAULT_CONFIGURATION, overrides, ring=ring)
    return model.stage, model.model


def stage_types(stage: PlanetaryStage) -> list[str]:
    """The mode types a target of this stage may name."""
    kinds = [ROTATIONAL, TRANSLATIONAL]
    if stage.spec.spatial:
        kinds = [SPATIAL_NAMES[k] for k in kinds]
    return [*kinds, PLANET]


def stage_labeller(stage: PlanetaryStage, model: Model) -> Labeller:
    """The labeller of a stage's modes: the type of each mode (Lin & Parker 1999; Eritenel & Parker 2009)."""

    def labels(modes: ModalResult) -> list[str]:
        return [t.type for t in classify_stage_modes(stage, model, modes).types]

    return labels


def run_calibration(
    config: str | Path | None,
    targets: str | Path | CalibrationTargets,
    free: Sequence[str] | None = None,
    *,
    ring: str | None = None,
    overrides: Mapping[str, Any] | None = None,
    values: Mapping[str, float] | None = None,
    built: tuple[PlanetaryStage, Model] | None = None,
) -> CalibrationReport:
    """Calibrate the stage of ``config`` to a targets file (or its contents); ``free``: a subset of its [free] keys.

    ``ring``: "rigid" or "flexible" (default: the configuration's); ``overrides``: configuration keys;
    ``values``: values of the parameters that stay fixed; ``built``: the stage and model of this configuration,
    already built (not rebuilt).
    """
    contents = targets if isinstance(targets, CalibrationTargets) else read_targets(targets)
    if free:
        contents = contents.select(list(free))
    stage, model = built if built is not None else build_stage_model(config, ring=ring, overrides=overrides)
    allowed = stage_types(stage)
    for target in contents.targets:
        if target.label is not None and target.label not in allowed:
            raise ConfigError(f"{target.name}.type = {target.label!r}: must be one of {allowed} for this stage")
    return calibrate(model, contents.targets, contents.free, values=values, labeller=stage_labeller(stage, model),
                     identifiability_tolerance=contents.identifiability_tolerance)


def write_calibration(report: CalibrationReport, out: Path) -> list[Path]:
    """Write ``calibration.json`` (the report's data) and ``calibration.md`` (its text) into ``out``."""
    return [write_json_atomic(out / "calibration.json", report.to_dict()),
            write_text_atomic(out / "calibration.md", report.to_text() + "\n")]


def _calibrate(args: argparse.Namespace) -> int:
    free = [name.strip() for name in args.free.split(",") if name.strip()] if args.free else None
    overrides = dict(parse_override(text) for text in (args.set or []))
    report = run_calibration(args.config, args.targets, free, ring=args.ring, overrides=overrides)
    written = write_calibration(report, Path(args.out)) if args.out else []
    print(json.dumps(report.to_dict(), indent=2, default=float) if args.json else report.to_text())
    if written and not args.json:
        print("written: " + ", ".join(str(path) for path in written))
    return 0 if report.converged else 1


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``gearsym calibrate`` to the ``gearsym`` parser."""
    parser = commands.add_parser("calibrate", help="fit parameters to target natural frequencies (model updating)")
    parser.add_argument("--config", metavar="PATH", help="configuration file or built-in name (default: the built-in default)")
    parser.add_argument("--set", metavar="KEY=VALUE", action="append", help="override a configuration key, e.g. ring.cutoff=3000")
    parser.add_argument("--ring", help="ring model: flexible | rigid (default: the configuration's)")
    parser.add_argument("--targets", required=True, metavar="FILE", help="targets file (TOML: [[target]] frequencies, [free] bounds)")
    parser.add_argument("--free", metavar="PARAM,...", help="fit only these keys of the targets file's [free] table")
    parser.add_argument("--json", action="store_true", help="print the report as one JSON object")
    parser.add_argument("--out", metavar="DIR", help="write calibration.json and calibration.md into DIR")
    parser.set_defaults(handler=_calibrate)
