"""Accuracy of a stage whose flexible ring is reduced over a design box, measured at test points of the box.

One model is built with the ring reduced over the box (:func:`box_model`; :class:`components.ring.reduction.ReducedRing`
with ``box=``) and evaluated at each test point by parameter values only (:func:`compare`). The reference at each
point is the same stage rebuilt with the ring reduced at that very point (:func:`reference_metrics`: its basis
computed there, by configuration overrides of the [ring] table). Further parameter values (``errors``, e.g. a pin
error, so that the static mesh forces depend on the ring's compliance) apply to both. Compared, per point:

* the stage's first ``modes`` natural frequencies (largest relative difference);
* the static mesh forces of every mesh under the mean loads (largest relative difference);
* the ring's static von Mises stress, its maximum along the face width at the tooth tip, pitch and root
  lines at planet 1's mesh (:func:`components.planetary.ring_fields.ring_fields`; relative difference);
* from the periodic steady state (any method: ``steady_state``), the dynamic factor and the load-sharing
  coefficient of each mesh type, as a fraction of their dynamic part: |ΔDF| / (DF − 1), |ΔLS| / (LS − 1);
  and the maximum dynamic ring stress.

Targets over the 5-MW box (γ 1.06–1.30, seed Table 4's low to high supports): frequencies within 0.3 %,
static mesh forces within 0.1 %, dynamic factor and load sharing within 2 % of their dynamic part.
"""

from __future__ import annotations

import argparse
import json
import time
import weakref
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from components.planetary.api import DEFAULT_CONFIGURATION, configuration_path
from components.planetary.commands import (
    add_configuration_arguments, add_parameter_arguments, configuration_overrides, parameter_values,
)
from components.planetary.config import load_stage
from components.planetary.response import StageResponse, mesh_names
from components.planetary.ring_fields import ring_fields
from components.planetary.stage import PlanetaryStage, build_stage
from components.planetary.steady_state import StageSteadyState
from components.ring.design_box import DesignBox
from gearsym import ConfigError, Model, modal_analysis
from gearsym.simulation import TimeResponse
from gearsym.static import static_equilibrium

#: The design box of the seed paper's ring studies: γ from the smallest rim the toothing allows to 1.30 (seed §4,
#: Fig. 10) and Table 4's low to high support stiffnesses.
FIVE_MW_BOX = {"ring.gamma": (1.06, 1.30), "ring.support_transverse": (6e10, 30e10), "ring.support_axial": (2e10, 10e10)}
#: Targets: relative frequency and static-force differences; dynamic-factor and load-sharing differences as a
#: fraction of their dynamic part.
TARGETS = {"frequency": 3e-3, "static_force": 1e-3, "dynamic": 0.02}

SteadyState = Callable[[PlanetaryStage, Model, Mapping[str, float]], StageResponse]


def harmonic_steady_state(harmonics: int | None = None) -> SteadyState:
    """The steady state by harmonic balance (:class:`components.planetary.steady_state.StageSteadyState`), built once
    per model (``harmonics``: default the method's)."""
    solvers: weakref.WeakKeyDictionary[Model, StageSteadyState] = weakref.WeakKeyDictionary()

    def response(stage: PlanetaryStage, model: Model, values: Mapping[str, float]) -> StageResponse:
        if model not in solvers:
            solvers[model] = (StageSteadyState(stage, model) if harmonics is None
                              else StageSteadyState(stage, model, harmonics))
        return solvers[model].solve(values)[0]

    return response


@dataclass
class StageMetrics:
    """What is compared of one stage at one parameter point."""

    frequencies_hz: np.ndarray
    static_forces: dict[str, float]
    static_stress: float
    dynamic_factor: dict[str, float] = field(default_factory=dict)
    load_sharing: dict[str, float] = field(default_factory=dict)
    dynamic_stress: float | None = None


def _max_stress(stage: PlanetaryStage, response: TimeResponse, values: Mapping[str, float]) -> float:
    return max(v["max_von_mises_Pa"] for v in ring_fields(stage, response, values=values).maxima().values())


def stage_metrics(stage: PlanetaryStage, model: Model, values: Mapping[str, float], modes: int,
                  steady_state: SteadyState | None) -> StageMetrics:
    """Natural frequencies, static mesh forces and ring stress (and, with ``steady_state``, the dynamic metrics)."""
    frequencies = modal_analysis(model, values, count=modes).frequencies_hz[:modes]
    static = static_equilibrium(model, values)
    forces = {name: static.force(name) for names in mesh_names(stage).values() for name in names}
    at_rest = TimeResponse(times=np.zeros(1), displacement=np.zeros((1, model.size)), velocity=np.zeros((1, model.size)),
                           spring_forces=np.zeros((1, 0)), spring_names=[], coordinate_names=model.coordinate_names,
                           static_displacement=static.displacement, static_spring_forces={}, scheme="static", step=0.0,
                           run_seconds=0.0, compile_seconds=0.0)
    metrics = StageMetrics(frequencies, forces, _max_stress(stage, at_rest, values))
    if steady_state is not None:
        response = steady_state(stage, model, values)
        metrics.dynamic_factor = dict(response.dynamic_factor)
        metrics.load_sharing = dict(response.load_sharing)
        metrics.dynamic_stress = _max_stress(stage, response.response, values)
    return metrics


@dataclass
class PointAccuracy:
    """The box model against the point-reduced reference at one test point."""

    point: dict[str, float]
    box: StageMetrics
    reference: StageMetrics

    @property
    def frequency_error(self) -> float:
        """max_k |f_k,box / f_k,ref − 1| over the compared modes (rigid-body modes skipped)."""
        ref, box = self.reference.frequencies_hz, self.box.frequencies_hz
        elastic = ref > 0
        return float(np.max(np.abs(box[elastic] / ref[elastic] - 1)))

    @property
    def static_force_error(self) -> float:
        """max over meshes |F_box / F_ref − 1|."""
        return max(abs(self.box.static_forces[n] / f - 1) for n, f in self.reference.static_forces.items())

    @property
    def static_stress_error(self) -> float:
        """|σ_box / σ_ref − 1| of the maximum static von Mises stress on the tooth lines."""
        return abs(self.box.static_stress / self.reference.static_stress - 1)

    def dynamic_errors(self) -> dict[str, float]:
        """|Δ| / (reference − 1) of the dynamic factor and load sharing per mesh type (empty without dynamics)."""
        out = {}
        for metric in ("dynamic_factor", "load_sharing"):
            box, ref = getattr(self.box, metric), getattr(self.reference, metric)
            for kind in ref:
                out[f"{metric}_{kind}_error"] = abs(box[kind] - ref[kind]) / (ref[kind] - 1)
        return out

    @property
    def dynamic_stress_error(self) -> float | None:
        """|σ_box / σ_ref − 1| of the maximum dynamic von Mises stress (None without dynamics)."""
        if self.reference.dynamic_stress is None:
            return None
        return abs(self.box.dynamic_stress / self.reference.dynamic_stress - 1)

    def row(self) -> dict[str, Any]:
        """The point and its errors as plain data."""
        return {**self.point, "frequency_error": self.frequency_error, "static_force_error": self.static_force_error,
                "static_stress_error": self.static_stress_error, **self.dynamic_errors(),
                "dynamic_stress_error": self.dynamic_stress_error}

    def within(self, targets: Mapping[str, float] = TARGETS) -> bool:
        """True if every error is within its target (module docstring)."""
        return (self.frequency_error <= targets["frequency"] and self.static_force_error <= targets["static_force"]
                and all(e <= targets["dynamic"] for e in self.dynamic_errors().values()))


def ring_overrides(point: Mapping[str, float], ring_name: str = "ring") -> dict[str, float]:
    """Configuration overrides of the [ring] table that put a ring's parameters (full names) at ``point``."""
    return {f"ring.{name.removeprefix(ring_name + '.')}": value for name, value in point.items()}


#: Configuration overrides that reduce the ring at its nominal point (an empty design box): the references.
POINT_RING = {"ring.design": {}}


def design_overrides(box: Mapping[str, tuple[float, float]], ring_name: str = "ring") -> dict[str, Any]:
    """Configuration overrides declaring ``box`` (full parameter names → (lower, upper)) as the [ring.design] table."""
    return {"ring.design": {name.removeprefix(ring_name + "."): list(bounds) for name, bounds in box.items()}}


def reference_metrics(config: str | Path, points: Sequence[Mapping[str, float]], *,
                      overrides: Mapping[str, Any] | None = None, errors: Mapping[str, float] | None = None,
                      modes: int = 30, steady_state: SteadyState | None = None) -> list[StageMetrics]:
    """The metrics of the stage rebuilt with its ring reduced at each point (``errors``: parameter values of both).

    The ring's design box, if the configuration declares one, is dropped (:data:`POINT_RING`).
    """
    out = []
    for point in points:
        stage = build_stage(load_stage(config, {**dict(overrides or {}), **POINT_RING, **ring_overrides(point)}))
        out.append(stage_metrics(stage, stage.system.assemble(), dict(errors or {}), modes, steady_state))
    return out


@dataclass
class BoxModel:
    """A stage with its ring reduced over a design box, assembled, and the seconds it took."""

    stage: PlanetaryStage
    model: Model
    seconds: dict[str, float]

    @property
    def ring_coordinates(self) -> int:
        """The box ring's basis size."""
        return len(self.stage.ring.coordinates)


def box_model(config: str | Path, box: Mapping[str, tuple[float, float]] | None = None, *,
              overrides: Mapping[str, Any] | None = None) -> BoxModel:
    """The stage of ``config`` (with ``overrides``, e.g. the ring's cutoff or ``ring.basis_tolerance``) with its
    ring reduced over ``box`` (full parameter names → (lower, upper); None: the configuration's [ring.design]).

    The ring's static corrections are those of forces along the ring–planet mesh normals (the stage's contact
    lines, :class:`components.ring.spec.MeshLines`).
    """
    start = time.perf_counter()
    spec = load_stage(config, {**dict(overrides or {}), **(design_overrides(box) if box is not None else {})})
    if spec.ring.design is None or not spec.ring.design.ranges:
        raise ConfigError(f"{config}: ring.design: no design box declared; give one (box=) or declare [ring.design]")
    stage = build_stage(spec)
    built = time.perf_counter()
    model = stage.system.assemble()
    return BoxModel(stage, model, {"build": built - start, "assemble": time.perf_counter() - built})


def compare(boxed: BoxModel, points: Sequence[Mapping[str, float]], references: Sequence[StageMetrics], *,
            errors: Mapping[str, float] | None = None, modes: int = 30,
            steady_state: SteadyState | None = None) -> list[PointAccuracy]:
    """The box model at each point (parameter values only) against the reference metrics there."""
    return [PointAccuracy(dict(point), stage_metrics(boxed.stage, boxed.model, {**dict(point), **dict(errors or {})},
                                                     modes, steady_state), reference)
            for point, reference in zip(points, references)]


def worst(points: Sequence[PointAccuracy]) -> dict[str, float]:
    """The largest of each error over the points."""
    rows = [p.row() for p in points]
    keys = [k for k in rows[0] if k.endswith("_error")]
    return {k: max(r[k] for r in rows) for k in keys if all(r[k] is not None for r in rows)}


# ------------------------------------------------------------------------------ the command
def configuration_accuracy(config: str | Path, overrides: Mapping[str, Any] | None = None, *, interior: int = 4,
                           modes: int = 30, errors: Mapping[str, float] | None = None, dynamics: bool = True,
                           reference_cutoff: float | None = None) -> dict[str, Any]:
    """The box model of a configuration (its [ring.design]) against rings reduced at its test points: every
    corner and ``interior`` Halton points (:meth:`components.ring.design_box.DesignBox.test_points`).

    ``reference_cutoff`` [Hz]: the references' cutoff (default the configuration's); ``dynamics``: compare the
    harmonic-balance steady state too. Returns the box, sizes, seconds, one row per point, the worst errors and
    whether every point is within :data:`TARGETS`.
    """
    boxed = box_model(config, overrides=overrides)
    ring = boxed.stage.ring
    points = DesignBox(ring.box.ranges).test_points(interior)
    steady = harmonic_steady_state() if dynamics else None
    reference = {**dict(overrides or {}), **({"ring.cutoff": reference_cutoff} if reference_cutoff else {})}
    start = time.perf_counter()
    references = reference_metrics(config, points, overrides=reference, errors=errors, modes=modes, steady_state=steady)
    reference_seconds = time.perf_counter() - start
    compared = compare(boxed, points, references, errors=errors, modes=modes, steady_state=steady)
    return {"configuration": str(config), "ring_basis": ring.basis_report(), "coordinates": boxed.model.size,
            "seconds": {**boxed.seconds, "references": reference_seconds}, "errors": dict(errors or {}),
            "targets": TARGETS, "points": [p.row() for p in compared], "worst": worst(compared),
            "within_targets": all(p.within() for p in compared)}


def accuracy_lines(report: Mapping[str, Any]) -> list[str]:
    """The accuracy table of :func:`configuration_accuracy` as text: one line per test point and the worst."""
    basis = report["ring_basis"]
    names = list(basis["box"])
    errors = [k for k in report["worst"]]
    lines = [f"{report['configuration']}: ring basis {basis['basis_size']} coordinates, stage {report['coordinates']}; "
             f"box {', '.join(f'{n} {lo:g}–{hi:g}' for n, (lo, hi) in basis['box'].items())}",
             "  ".join([*(n.split('.')[-1] for n in names), *(e.removesuffix('_error') for e in errors)])]
    for row in report["points"]:
        lines.append("  ".join([*(f"{row[n]:.4g}" for n in names), *(f"{row[e]:.2e}" for e in errors)]))
    lines.append("worst  " + "  ".join(f"{e.removesuffix('_error')} {v:.2e}" for e, v in report["worst"].items()))
    lines.append(f"within targets {report['targets']}: {'yes' if report['within_targets'] else 'NO'}")
    return lines


def _box_accuracy(args: argparse.Namespace) -> int:
    report = configuration_accuracy(configuration_path(args.config or DEFAULT_CONFIGURATION),
                                    configuration_overrides(args), interior=args.points, modes=args.modes,
                                    errors=parameter_values(args), dynamics=not args.static,
                                    reference_cutoff=args.reference_cutoff)
    print(json.dumps(report, indent=2, default=float) if args.json else "\n".join(accuracy_lines(report)))
    return 0 if report["within_targets"] else 1


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``box-accuracy`` to the ``gearsym`` parser."""
    parser = commands.add_parser("box-accuracy", help="the ring reduced over the configuration's design box vs rings "
                                                      "reduced at its test points (corners and interior points)")
    add_configuration_arguments(parser)
    add_parameter_arguments(parser)
    parser.add_argument("--points", type=int, default=4, metavar="N", help="interior test points besides the corners (default 4)")
    parser.add_argument("--modes", type=int, default=30, metavar="N", help="natural frequencies compared (default 30)")
    parser.add_argument("--reference-cutoff", type=float, metavar="HZ", help="cutoff of the references (default the configuration's)")
    parser.add_argument("--static", action="store_true", help="skip the steady state (frequencies, static forces and stresses only)")
    parser.add_argument("--json", action="store_true", help="print the report as one JSON object")
    parser.set_defaults(handler=_box_accuracy)
