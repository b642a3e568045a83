"""The figure files of a stage's modes and steady state, written atomically into a folder.

:func:`write_mode_figures` — ``mode_sheet.png`` (the first modes: plane drawing, axial/tilt bars for a 3-D
model, frequency, type and strain-energy shares), optionally ``mode_<k>.gif`` (one mode animated).

:func:`write_steady_state_figures` — from the periodic steady state
(:func:`components.planetary.response.stage_response`):

* ``mesh_force_spectra.png`` — the sun–planet and ring–planet mesh-force amplitude spectra, mesh harmonics marked;
* ``ring_stress_spectrum.png`` — (elastic ring) the von Mises stress spectrum at tooth tip, pitch line and root
  at planet 1's mesh, mid-face;
* ``ring_deformation.png`` — polar: the ring's radial deformation over its circumference at the instant of the
  largest ring–planet force of planet 1 (static load plus vibration);
* ``sensor_signal.png``, ``sensor_spectrum.png``, ``sensor_spectrum.json`` — the fixed sensor's signal over the
  carrier revolutions, its spectrum, and its spectral lines above the floor
  (:mod:`components.planetary.vibration_signal`).

Each returns the paths written; ``formats`` adds SVG copies ("svg").
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from components.planetary.drawing import StageKinematics
from components.planetary.mode_shapes import SHEET_MODES, mode_shapes, modal_values
from components.planetary.mode_types import ModeType
from components.planetary.plots import animate_mode, new_figure, plot_mode_sheet, write_figure
from components.planetary.response import StageResponse
from components.planetary.ring_fields import ring_fields
from components.planetary.spectra import mesh_force_spectra, ring_stress_spectra
from components.planetary.spectrum_plots import (
    plot_ring_deformation, plot_sensor_signal, plot_sensor_spectrum, plot_spectrum,
)
from components.planetary.stage import PlanetaryStage
from components.planetary.vibration_signal import PlanetPassWindow, stage_sensor_signal
from gearsym import AnalysisError, ModalResult, Model
from gearsym.results import write_json_atomic

#: Lines of the sensor spectrum listed in the JSON file: above this fraction of the largest line.
SENSOR_FLOOR = 1e-4
FORMATS = ("png", "svg")


def _write(figure: Figure, out: Path, stem: str, formats: Sequence[str]) -> list[Path]:
    unknown = [f for f in formats if f not in FORMATS]
    if unknown:
        raise AnalysisError(f"formats {unknown}: figures are written as {list(FORMATS)}")
    return [write_figure(figure, out / f"{stem}.{fmt}") for fmt in formats]


def write_mode_figures(stage: PlanetaryStage, model: Model, modes: ModalResult, out: Path, *,
                       types: Sequence[ModeType] | None = None, count: int = SHEET_MODES, animate: int | None = None,
                       formats: Sequence[str] = ("png",)) -> list[Path]:
    """``mode_sheet`` of the first ``count`` modes and, with ``animate`` = k (0-based), ``mode_<k+1>.gif``."""
    kinematics = StageKinematics(stage, model, modal_values(model, modes))
    shapes = mode_shapes(stage, model, modes, range(min(count, len(modes))), types=types, kinematics=kinematics)
    files = _write(plot_mode_sheet(shapes), out, "mode_sheet", formats)
    if animate is not None:
        shape = mode_shapes(stage, model, modes, [animate], types=types, kinematics=kinematics)[0]
        files.append(animate_mode(shape, out / f"mode_{animate + 1}.gif"))
    return files


def write_steady_state_figures(stage: PlanetaryStage, model: Model, response: StageResponse, out: Path, *,
                               values: Mapping[str, float] | None = None, sensor_angle: float = 0.0,
                               revolutions: int = 1, window: PlanetPassWindow | None = None,
                               formats: Sequence[str] = ("png",)) -> list[Path]:
    """The spectra, ring deformation and sensor figures of a steady state (module docstring) into ``out``."""
    spectra = mesh_force_spectra(stage, response, values)
    figure = new_figure((9, 7))
    for ax, kind in zip(figure.subplots(2, 1), ("sun_planet", "ring_planet")):
        plot_spectrum(spectra[kind], ax)
    files = _write(figure, out, "mesh_force_spectra", formats)
    if stage.flexible_ring:
        fields = ring_fields(stage, response.response, values=values)
        files += _write(plot_spectrum(ring_stress_spectra(stage, fields, values)), out, "ring_stress_spectrum", formats)
    instant = int(np.argmax(response.forces["ring_planet"][:, 0]))
    ring = StageKinematics(stage, model, values).response_drawing(response.response, instant).member(stage.ring.name)
    files += _write(plot_ring_deformation(ring, planet_angles=stage.planet_angles, time=float(response.times[instant])),
                    out, "ring_deformation", formats)
    signal = stage_sensor_signal(stage, response, values=values, sensor_angle=sensor_angle, revolutions=revolutions,
                                 window=window)
    spectrum = signal.spectrum()
    files += _write(plot_sensor_signal(signal), out, "sensor_signal", formats)
    files += _write(plot_sensor_spectrum(spectrum, relative_floor=SENSOR_FLOOR), out, "sensor_spectrum", formats)
    files.append(write_json_atomic(out / "sensor_spectrum.json",
                                   {"sensor_angle_deg": float(np.degrees(sensor_angle)), "revolutions": revolutions,
                                    **spectrum.summary(SENSOR_FLOOR)}))
    return files

