"""The figure files of a stage's modes, steady state and sensor signal, written atomically into a folder.

Thin writers over the results' own ``plot*`` methods (:mod:`components.planetary.results`), used by the CLI and
the main job. Each returns the paths written; ``formats`` gives the figure formats, ("png",) by default, "svg" on
request.

* :func:`write_mode_figures` — ``mode_sheet`` (the first modes: plane drawing, axial/tilt bars for a 3-D model,
  frequency, type and strain-energy shares), optionally ``mode_<k+1>.gif`` (mode k animated);
* :func:`write_steady_state_figures` — ``mesh_force_spectra`` (sun–planet and ring–planet mesh-force amplitude
  spectra, mesh harmonics marked), ``ring_stress_spectrum`` (flexible ring: von Mises stress at tooth tip, pitch
  line and root at planet 1's mesh, mid-face), ``ring_deformation`` (polar: the ring's radial deformation over its
  circumference at the instant of the largest ring–planet force of planet 1, static load plus vibration);
* :func:`write_sensor_figures` — ``sensor_signal`` and ``sensor_spectrum`` (the fixed sensor's signal over the
  carrier revolutions and its spectrum) and ``sensor_spectrum.json`` (its lines above the floor).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib.figure import Figure

from components.planetary.mode_shapes import SHEET_MODES
from components.planetary.results import ModesResult, SensorSignalResult, SteadyState, save_figure
from components.planetary.vibration_signal import DEFAULT_FLOOR
from gearsym import AnalysisError

FORMATS = ("png", "svg")


def _write(figure: Figure, out: Path, stem: str, formats: Sequence[str]) -> list[Path]:
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        raise AnalysisError(f"formats {list(formats)}: figures are written as one or more of {list(FORMATS)}")
    return [save_figure(figure, Path(out) / f"{stem}.{fmt}") for fmt in formats]


def write_mode_figures(modes: ModesResult, out: Path, *, count: int = SHEET_MODES, animate: int | None = None,
                       formats: Sequence[str] = ("png",)) -> list[Path]:
    """``mode_sheet`` of the first ``count`` modes and, with ``animate`` = k (0-based), ``mode_<k+1>.gif``."""
    files = _write(modes.plot_sheet(count), out, "mode_sheet", formats)
    if animate is not None:
        files.append(modes.animate(animate, Path(out) / f"mode_{animate + 1}.gif"))
    return files


def write_steady_state_figures(state: SteadyState, out: Path, *, formats: Sequence[str] = ("png",)) -> list[Path]:
    """The mesh-force spectra, the ring stress spectrum (flexible ring) and the ring deformation (module docstring)."""
    files = _write(state.plot_spectra(), out, "mesh_force_spectra", formats)
    if state.fields is not None:
        files += _write(state.plot_ring_stress_spectrum(), out, "ring_stress_spectrum", formats)
    return files + _write(state.plot_ring_deformation(), out, "ring_deformation", formats)


def write_sensor_figures(signal: SensorSignalResult, out: Path, *, floor: float = DEFAULT_FLOOR,
                         formats: Sequence[str] = ("png",)) -> list[Path]:
    """The sensor signal, its spectrum (lines above ``floor`` × the largest) and ``sensor_spectrum.json``."""
    files = _write(signal.plot(), out, "sensor_signal", formats)
    files += _write(signal.plot_spectrum(floor=floor), out, "sensor_spectrum", formats)
    return files + [signal.to_json(Path(out) / "sensor_spectrum.json", floor)]
