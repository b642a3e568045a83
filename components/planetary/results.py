"""Results of a planetary model that remember what they were computed at, and write and draw themselves.

Each result carries the stage's specification (``configuration``), where it came from (``source``) and the
parameter values it was computed at (``values``: the changes from the model's defaults), so that nothing
has to be passed again to read it:

* :class:`ModesResult` — natural frequencies, mode types and multiplicities (Lin & Parker 1999), and the
  share of strain energy of each element group (none for a rigid-body mode: it stores no strain energy);
* :class:`SteadyState` — the periodic steady state: mesh forces, dynamic factor and load sharing per mesh
  type, the largest Floquet multiplier, and for the flexible ring its stress and deformation fields;
* :class:`SensorSignalResult` — the vibration a sensor fixed on the ring or housing measures over whole carrier
  revolutions (:mod:`components.planetary.vibration_signal`), and its spectrum's lines.

``metrics()`` gives the numbers as plain data (JSON-ready: NaN as None), ``to_json(path)`` and
``to_csv(path or folder)`` write them atomically, and ``plot(ax=None)`` and the other ``plot_*`` methods draw
them with matplotlib on a new figure or on the given axes and return the figure (the display convention of ROSS
and scikit-learn); figures are made outside pyplot (a notebook shows the returned figure) and
:func:`save_figure` writes one as PNG or SVG, by the file's suffix:

* modes — ``plot()`` the frequencies by type, ``plot_mode(k)`` the shape of mode k drawn in the stage's plane
  (:mod:`components.planetary.plots`), ``plot_sheet(count)`` the first modes, ``animate(k, path)`` a GIF;
* steady state — ``plot()`` the forces over time, ``plot_spectra()`` the mesh-force spectra with the mesh
  harmonics k·f_m marked, ``plot_ring_stress_spectrum()``, ``plot_ring_deformation(instant)`` (polar), and
  ``sensor_signal(sensor_angle, revolutions)`` (:mod:`components.planetary.spectrum_plots`).

Mode indices k are 0-based, as the ``index`` of :meth:`ModesResult.table` (mode k is printed as mode k + 1).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from matplotlib.figure import Figure

from components.planetary.drawing import MemberDrawing, StageKinematics
from components.planetary.mode_shapes import SHEET_MODES, ModeShape, mode_shapes, modal_values
from components.planetary.mode_types import ModeType
from components.planetary.plots import animate_mode, new_figure, plot_mode_shape, plot_mode_sheet, write_figure
from components.planetary.response import StageResponse, mesh_names
from components.planetary.ring_fields import RingFields, ring_fields
from components.planetary.spec import MESH_TYPES, StageSpec
from components.planetary.spectra import AmplitudeSpectrum, mesh_force_spectra, ring_stress_spectra
from components.planetary.spectrum_plots import (
    plot_ring_deformation, plot_sensor_signal, plot_sensor_spectrum, plot_spectrum,
)
from components.planetary.stage import PlanetaryStage
from components.planetary.vibration_signal import (
    DEFAULT_FLOOR, PlanetPassWindow, SensorSignal, SensorSpectrum, SidebandPattern, SpectralLine, stage_sensor_signal,
)
from gearsym import AnalysisError, ModalResult, Model
from gearsym.results import write_csv_atomic, write_json_atomic


def plain(value: Any) -> Any:
    """``value`` as JSON-ready data: NumPy scalars and arrays as Python numbers and lists, NaN as None."""
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [plain(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return None if not math.isfinite(value) else float(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def save_figure(figure: Figure, path: str | Path, dpi: int = 120) -> Path:
    """Save a matplotlib figure atomically (never half-written) as PNG or SVG by the suffix of ``path``
    (:func:`components.planetary.plots.write_figure`), release it from pyplot if pyplot made it, return the path."""
    written = write_figure(figure, path, dpi)
    if figure.canvas.manager is not None:  # a pyplot figure: pyplot holds it until closed
        import matplotlib.pyplot as plt

        plt.close(figure)
    return written


def _axes(ax: Any, count: int = 1, *, figsize: tuple[float, float]) -> tuple[Figure, list[Any]]:
    """(figure, axes): new ones (``count`` stacked, sharing x) or those given (one, or a sequence of ``count``)."""
    if ax is None:
        figure = new_figure(figsize)
        axes = figure.subplots(count, 1, sharex=True, squeeze=False)
        return figure, list(axes[:, 0])
    axes = list(ax) if isinstance(ax, (Sequence, np.ndarray)) else [ax]
    if len(axes) != count:
        raise ValueError(f"plot: ax must be one axes or a sequence of {count} axes, got {len(axes)}")
    return axes[0].figure, axes


def _csv_path(path: str | Path, default: str) -> Path:
    """``path`` if it names a .csv file, else ``path / default`` (a folder)."""
    path = Path(path)
    return path if path.suffix == ".csv" else path / default


@dataclass
class ModesResult:
    """Natural frequencies [Hz], mode types, multiplicities and strain-energy shares of a planetary model.

    ``modes``: the modal analysis in the basis the ``types`` belong to (repeated modes symmetry-adapted);
    ``stage`` and ``model``: the built stage and its model, to draw the shapes (:meth:`plot_mode`).
    """

    configuration: StageSpec
    source: str
    values: dict[str, float]
    model_name: str
    coordinates: int
    modes: ModalResult = field(repr=False)
    types: list[ModeType] = field(repr=False)
    stage: PlanetaryStage | None = field(default=None, repr=False)
    model: Model | None = field(default=None, repr=False)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies [Hz], ascending (0 for rigid-body modes)."""
        return self.modes.frequencies_hz

    def table(self) -> list[dict[str, Any]]:
        """One record per mode: index, frequency_hz, type, multiplicity, rigid, strain_energy_share by element group.

        A rigid-body mode stores no strain energy: its shares are None.
        """
        groups, shares = self.modes.group_share("strain")
        rows = []
        for t in self.types:
            rigid = bool(self.modes.rigid[t.index])
            row_shares = shares[t.index]
            no_share = rigid or not np.all(np.isfinite(row_shares))
            rows.append({
                "index": t.index,
                "frequency_hz": float(t.frequency_hz),
                "type": t.type,
                "multiplicity": t.multiplicity,
                "rigid": rigid,
                "strain_energy_share": {g: None if no_share else float(row_shares[j]) for j, g in enumerate(groups)},
            })
        return rows

    def metrics(self) -> dict[str, Any]:
        """The modes as plain data, with the model, its source and the parameter values."""
        return plain({"model": self.model_name, "source": self.source, "coordinates": self.coordinates,
                      "values": self.values, "modes": self.table()})

    def to_json(self, path: str | Path) -> Path:
        """Write :meth:`metrics` and the configuration as JSON."""
        return write_json_atomic(path, {**self.metrics(), "configuration": self.configuration.to_mapping()})

    def to_csv(self, path: str | Path) -> Path:
        """Write one row per mode (``path``: a .csv file, or a folder for ``modes.csv``)."""
        table = self.table()
        groups = list(table[0]["strain_energy_share"]) if table else []
        header = ["mode", "frequency_hz", "type", "multiplicity", "rigid"] + \
                 [f"strain_share_{g.replace(' ', '_')}" for g in groups]
        rows = [[r["index"] + 1, f"{r['frequency_hz']:.6f}", r["type"], r["multiplicity"], r["rigid"]]
                + ["" if r["strain_energy_share"][g] is None else f"{r['strain_energy_share'][g]:.6f}" for g in groups]
                for r in table]
        return write_csv_atomic(_csv_path(path, "modes.csv"), header, rows)

    def plot(self, ax: Any = None) -> Any:
        """The natural frequencies as a stem chart coloured by mode type; returns the figure."""
        figure, (axes,) = _axes(ax, figsize=(8, 3.5))
        table = self.table()
        for k, kind in enumerate(dict.fromkeys(r["type"] for r in table)):
            rows = [r for r in table if r["type"] == kind]
            axes.stem([r["index"] + 1 for r in rows], [r["frequency_hz"] for r in rows], linefmt=f"C{k}-",
                      markerfmt=f"C{k}o", basefmt=" ", label=kind)
        axes.set_xlabel("mode number [-]")
        axes.set_ylabel("natural frequency [Hz]")
        axes.set_title(self.model_name)
        axes.legend()
        axes.grid(alpha=0.3)
        return figure

    @cached_property
    def kinematics(self) -> StageKinematics:
        """The maps from the model's coordinates to the stage's drawing at the modes' parameter values."""
        if self.stage is None or self.model is None:
            raise AnalysisError("these modes carry no stage to draw: compute them with PlanetaryModel.modes()")
        return StageKinematics(self.stage, self.model, modal_values(self.model, self.modes))

    def mode_shapes(self, indices: Sequence[int] | None = None) -> list[ModeShape]:
        """The drawings of modes ``indices`` (0-based; default the first :data:`SHEET_MODES`), each normalised to a
        largest displacement of 1 (:func:`components.planetary.mode_shapes.mode_shapes`)."""
        kinematics = self.kinematics
        return mode_shapes(self.stage, self.model, self.modes, indices, types=self.types, kinematics=kinematics)

    def plot_mode(self, index: int, ax: Any = None, *, axial_ax: Any = None, scale: float | None = None) -> Figure:
        """Mode ``index`` drawn in the stage's plane, its axial/tilt part beside it for a 3-D stage
        (:func:`components.planetary.plots.plot_mode_shape`; ``scale``: metres per unit of displacement)."""
        return plot_mode_shape(self.mode_shapes([index])[0], ax, axial_ax=axial_ax, scale=scale)

    def plot_sheet(self, count: int = SHEET_MODES, *, columns: int = 4) -> Figure:
        """A sheet of the first ``count`` modes (:func:`components.planetary.plots.plot_mode_sheet`)."""
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
            raise AnalysisError(f"count = {count!r}: the rule is an integer ≥ 1")
        return plot_mode_sheet(self.mode_shapes(range(min(count, len(self.modes)))), columns=columns)

    def animate(self, index: int, path: str | Path, *, frames: int = 24, fps: int = 12) -> Path:
        """An animated GIF of mode ``index`` oscillating, written atomically (:func:`components.planetary.plots.animate_mode`)."""
        return animate_mode(self.mode_shapes([index])[0], path, frames=frames, fps=fps)


@dataclass
class SteadyState:
    """The periodic steady state of a planetary model and its gear metrics (module docstring).

    ``response``: mesh forces per mesh type and the metrics (:class:`~components.planetary.response.StageResponse`,
    with the full record of every coordinate); ``stage`` and ``model``: the built stage and model the record
    belongs to (for recovering the ring's fields, :attr:`fields`, and drawing its deformation);
    ``settings``: the steady-state method's own (e.g. the scheme and step); ``seconds``: timings.
    """

    configuration: StageSpec
    source: str
    values: dict[str, float]
    model_name: str
    coordinates: int
    method: str
    settings: dict[str, Any]
    mesh_frequency_hz: float
    periods: int
    response: StageResponse = field(repr=False)
    stage: PlanetaryStage = field(repr=False)
    seconds: dict[str, float] = field(default_factory=dict)
    model: Model | None = field(default=None, repr=False)

    @cached_property
    def fields(self) -> RingFields | None:
        """The flexible ring's von Mises stress and deformation along the face width at the tooth tip, pitch line
        and root at planet 1's mesh (:func:`~components.planetary.ring_fields.ring_fields`); None for a rigid ring.
        Recovered on first use."""
        return ring_fields(self.stage, self.response.response, values=self.values) if self.stage.flexible_ring else None

    @property
    def ring(self) -> str:
        """"flexible" or "rigid"."""
        return "flexible" if self.stage.flexible_ring else "rigid"

    @property
    def dynamic_factor(self) -> dict[str, float]:
        """Dynamic factor per mesh type [-]."""
        return dict(self.response.dynamic_factor)

    @property
    def load_sharing(self) -> dict[str, float]:
        """Load-sharing coefficient per mesh type [-]."""
        return dict(self.response.load_sharing)

    def metrics(self) -> dict[str, Any]:
        """The numbers gear engineers read, as plain data, with the model, its source and the parameter values."""
        data: dict[str, Any] = {
            "model": self.model_name,
            "source": self.source,
            "ring": self.ring,
            "coordinates": self.coordinates,
            "values": dict(self.values),
            "method": self.method,
            **self.settings,
            "mesh_frequency_hz": self.mesh_frequency_hz,
            "periods": self.periods,
            **self.response.summary(),
            "floquet_multiplier_max": self.response.response.info.get("floquet_multiplier_max"),
        }
        if self.fields is not None:
            maxima = self.fields.maxima()
            data["ring_fields"] = maxima
            data["max_ring_von_mises_Pa"] = max(v["max_von_mises_Pa"] for v in maxima.values())
            data["max_ring_deformation_m"] = max(v["max_deformation_m"] for v in maxima.values())
        return plain(data)

    def to_json(self, path: str | Path) -> Path:
        """Write :meth:`metrics`, the timings and the configuration as JSON."""
        return write_json_atomic(path, {**self.metrics(), "seconds": plain(self.seconds),
                                        "configuration": self.configuration.to_mapping()})

    def to_csv(self, path: str | Path) -> list[Path]:
        """Write the mesh forces (``mesh_forces.csv``) and, for the flexible ring, ``ring_fields.csv``.

        ``path``: a folder, or a .csv file for the mesh forces (the ring fields then go beside it,
        ``<name>_ring_fields.csv``).
        """
        forces_path = _csv_path(path, "mesh_forces.csv")
        names = mesh_names(self.stage)
        header = ["time_s"] + [f"{n}_N" for kind in MESH_TYPES for n in names[kind]]
        rows = np.column_stack([self.response.times] + [self.response.forces[kind] for kind in MESH_TYPES])
        files = [write_csv_atomic(forces_path, header, (list(map(float, r)) for r in rows))]
        if self.fields is not None:
            f = self.fields
            quantities = {"von_mises_Pa": f.von_mises, "deformation_m": f.deformation}
            header = ["time_s"] + [f"{q}_{line}_x{x:.4f}m" for q, data in quantities.items() for line in data for x in f.x]
            data = np.column_stack([f.times] + [values[line] for values in quantities.values() for line in values])
            fields_path = forces_path.parent / ("ring_fields.csv" if forces_path.name == "mesh_forces.csv"
                                                else f"{forces_path.stem}_ring_fields.csv")
            files.append(write_csv_atomic(fields_path, header, (list(map(float, r)) for r in data)))
        return files

    def plot(self, ax: Any = None, *, label: str | None = None, planet: int = 1) -> Any:
        """Ring–planet and sun–planet force of one planet and the load-sharing coefficient over time (seed Fig. 5).

        ``ax``: three axes (to overlay several steady states, e.g. rigid and flexible ring) or None;
        ``label``: the legend's name of this state (default: its ring model). Returns the figure.
        """
        figure, axes = _axes(ax, 3, figsize=(8, 8))
        label = label or self.ring
        k = len(axes[0].get_lines())  # the next colour when overlaying
        t = (self.response.times - self.response.times[0]) * 1e3
        axes[0].plot(t, self.response.forces["ring_planet"][:, planet - 1] / 1e3, f"C{k}-", label=label)
        axes[1].plot(t, self.response.forces["sun_planet"][:, planet - 1] / 1e3, f"C{k}-", label=label)
        axes[2].plot(t, self.response.load_sharing_history("ring_planet").max(axis=1), f"C{k}-", label=f"{label}, ring side")
        axes[2].plot(t, self.response.load_sharing_history("sun_planet").max(axis=1), f"C{k}--", label=f"{label}, sun side")
        axes[0].set_ylabel(f"F_rp, planet {planet} [kN]")
        axes[1].set_ylabel(f"F_sp, planet {planet} [kN]")
        axes[2].set_ylabel("load-sharing coefficient [-]")
        axes[2].set_xlabel("time [ms]")
        for a in axes:
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        return figure

    def mesh_force_spectra(self) -> dict[str, AmplitudeSpectrum]:
        """Per mesh type, the amplitude spectra [N] of the planets' mesh forces (:mod:`components.planetary.spectra`)."""
        return mesh_force_spectra(self.stage, self.response, self.values)

    def plot_spectra(self, ax: Any = None, *, harmonics: int = 8, log: bool = False) -> Figure:
        """The sun–planet and ring–planet mesh-force spectra, one stem series per planet, the mesh harmonics k·f_m
        marked up to ``harmonics``; ``ax``: two axes (sun–planet, ring–planet) or None. Returns the figure."""
        figure, axes = _axes(ax, 2, figsize=(9, 7))
        spectra = self.mesh_force_spectra()
        for axes_of_kind, kind in zip(axes, MESH_TYPES):
            plot_spectrum(spectra[kind], axes_of_kind, harmonics=harmonics, log=log)
        if ax is None:  # the axes share x: one label, below (not over the lower axes' title)
            axes[0].set_xlabel("")
        return figure

    def ring_stress_spectrum(self, x_index: int | None = None) -> AmplitudeSpectrum:
        """The amplitude spectrum [Pa] of the flexible ring's von Mises stress at tooth tip, pitch line and root at
        planet 1's mesh, at point ``x_index`` across the face width (default mid-face)."""
        if self.fields is None:
            raise AnalysisError("the ring stress spectrum needs the flexible ring (ring.model = 'flexible'); this state's ring is rigid")
        return ring_stress_spectra(self.stage, self.fields, self.values, x_index)

    def plot_ring_stress_spectrum(self, ax: Any = None, *, harmonics: int = 8, log: bool = False) -> Figure:
        """The ring stress spectrum (:meth:`ring_stress_spectrum`) with the mesh harmonics marked; returns the figure."""
        return plot_spectrum(self.ring_stress_spectrum(), ax, harmonics=harmonics, log=log)

    def deformation_instant(self) -> int:
        """The output instant of the largest ring–planet mesh force of planet 1."""
        return int(np.argmax(self.response.forces["ring_planet"][:, 0]))

    def ring_deformation(self, instant: int | None = None) -> MemberDrawing:
        """The ring drawn at output ``instant`` (default :meth:`deformation_instant`): static load plus vibration,
        q̄ + x(t), at the points of its drawn circle (:mod:`components.planetary.drawing`)."""
        if self.model is None:
            raise AnalysisError("this steady state carries no model to draw: compute it with PlanetaryModel.simulate()")
        instant = self.deformation_instant() if instant is None else instant
        kinematics = StageKinematics(self.stage, self.model, self.values)
        return kinematics.response_drawing(self.response.response, instant).member(self.stage.ring.name)

    def plot_ring_deformation(self, instant: int | None = None, ax: Any = None) -> Figure:
        """Polar plot of the ring's radial deformation over its circumference at output ``instant`` (default
        :meth:`deformation_instant`), the planets' meshes marked; ``ax``: polar axes or None. Returns the figure."""
        instant = self.deformation_instant() if instant is None else instant
        ring = self.ring_deformation(instant)
        return plot_ring_deformation(ring, ax, planet_angles=self.stage.planet_angles,
                                     time=float(self.response.times[instant]))

    def sensor_signal(self, sensor_angle: float = 0.0, revolutions: int = 1, *,
                      window: PlanetPassWindow | None = None) -> SensorSignalResult:
        """The signal of a sensor fixed at ``sensor_angle`` [rad] on the ring or housing over ``revolutions``
        carrier revolutions (:func:`components.planetary.vibration_signal.stage_sensor_signal`; ``window``: the
        transmission path's planet-pass window, default its von Mises window). The steady state must be sampled
        with every planet's mesh phase on a whole sample
        (:func:`~components.planetary.vibration_signal.sensor_sampling`: ``outputs_per_period`` a multiple of N)."""
        signal = stage_sensor_signal(self.stage, self.response, values=self.values, sensor_angle=sensor_angle,
                                     revolutions=revolutions, window=window)
        return SensorSignalResult(self.configuration, self.source, dict(self.values), self.model_name, revolutions,
                                  signal)


@dataclass
class SensorSignalResult:
    """The signal s(t) [N] a sensor fixed on the ring or housing measures over whole carrier revolutions, and its
    spectrum's lines in Hz and in orders of the carrier frequency (:mod:`components.planetary.vibration_signal`).

    ``floor`` arguments are relative: lines above ``floor`` × the largest line other than the mean.
    """

    configuration: StageSpec
    source: str
    values: dict[str, float]
    model_name: str
    revolutions: int
    signal: SensorSignal = field(repr=False)

    @property
    def sensor_angle(self) -> float:
        """θ_s [rad]."""
        return self.signal.sensor_angle

    @cached_property
    def _spectrum(self) -> SensorSpectrum:
        return self.signal.spectrum()

    def spectrum(self) -> SensorSpectrum:
        """The amplitude spectrum of the signal."""
        return self._spectrum

    def lines(self, floor: float = DEFAULT_FLOOR) -> list[SpectralLine]:
        """The spectral lines above ``floor``, in order of frequency."""
        return self._spectrum.lines(floor)

    def sideband_pattern(self, floor: float = DEFAULT_FLOOR) -> SidebandPattern:
        """Which sidebands of the first two mesh harmonics stand above ``floor``, and which lines break the rule N | p."""
        return self._spectrum.sideband_pattern(floor)

    def metrics(self, floor: float = DEFAULT_FLOOR) -> dict[str, Any]:
        """The sensor, the stage's frequencies, the lines above ``floor`` and the sideband pattern, as plain data."""
        return plain({"model": self.model_name, "source": self.source, "values": self.values,
                      "sensor_angle_rad": self.sensor_angle, "sensor_angle_deg": math.degrees(self.sensor_angle),
                      "revolutions": self.revolutions, **self._spectrum.summary(floor),
                      "sideband_pattern": self.sideband_pattern(floor).record()})

    def to_json(self, path: str | Path, floor: float = DEFAULT_FLOOR) -> Path:
        """Write :meth:`metrics` as JSON."""
        return write_json_atomic(path, self.metrics(floor))

    def plot(self, ax: Any = None, *, contributions: bool = True) -> Figure:
        """The signal over its carrier revolutions and each planet's windowed force; returns the figure."""
        return plot_sensor_signal(self.signal, ax, contributions=contributions)

    def plot_spectrum(self, ax: Any = None, *, floor: float = DEFAULT_FLOOR, harmonics: int = 3) -> Figure:
        """The lines above ``floor`` up to (``harmonics`` + ½) f_m, in Hz with carrier orders on top; returns the figure."""
        return plot_sensor_spectrum(self._spectrum, ax, harmonics=harmonics, relative_floor=floor)
