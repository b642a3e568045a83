"""Results of a planetary model that remember what they were computed at, and write and draw themselves.

Each result carries the stage's specification (``configuration``), where it came from (``source``) and the
parameter values it was computed at (``values``: the changes from the model's defaults), so that nothing
has to be passed again to read it:

* :class:`ModesResult` — natural frequencies, mode types and multiplicities (Lin & Parker 1999), and the
  share of strain energy of each element group (none for a rigid-body mode: it stores no strain energy);
* :class:`SteadyState` — the periodic steady state: mesh forces, dynamic factor and load sharing per mesh
  type, the largest Floquet multiplier, and for the flexible ring its stress and deformation fields.

``metrics()`` gives the numbers as plain data (JSON-ready: NaN as None), ``to_json(path)`` and
``to_csv(path or folder)`` write them atomically, and ``plot(ax=None)`` draws them with matplotlib on a
new figure or on the given axes and returns the figure (the display convention of ROSS and scikit-learn).
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from components.planetary.mode_types import ModeType
from components.planetary.response import StageResponse, mesh_names
from components.planetary.ring_fields import RingFields, ring_fields
from components.planetary.spec import MESH_TYPES, StageSpec
from components.planetary.stage import PlanetaryStage
from gearsym import ModalResult
from gearsym.results import write_bytes_atomic, write_csv_atomic, write_json_atomic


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


def save_figure(figure: Any, path: str | Path, dpi: int = 120) -> Path:
    """Save a matplotlib figure as PNG atomically (never half-written), close it, and return the path."""
    import matplotlib.pyplot as plt

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(figure)
    return write_bytes_atomic(path, buffer.getvalue())


def _axes(ax: Any, count: int = 1, **figure: Any) -> tuple[Any, list[Any]]:
    """(figure, axes): new ones (``count`` stacked, sharing x) or those given (one, or a sequence of ``count``)."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, axes = plt.subplots(count, 1, sharex=True, squeeze=False, **figure)
        return fig, list(axes[:, 0])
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
    """Natural frequencies [Hz], mode types, multiplicities and strain-energy shares of a planetary model."""

    configuration: StageSpec
    source: str
    values: dict[str, float]
    model_name: str
    coordinates: int
    modes: ModalResult = field(repr=False)
    types: list[ModeType] = field(repr=False)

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


@dataclass
class SteadyState:
    """The periodic steady state of a planetary model and its gear metrics (module docstring).

    ``response``: mesh forces per mesh type and the metrics (:class:`~components.planetary.response.StageResponse`,
    with the full record of every coordinate); ``stage``: the built stage the record belongs to (for recovering
    the ring's fields, :attr:`fields`);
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
