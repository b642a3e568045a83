"""``gearsym run``: the main job on a configuration — its modes, its dynamic response, a report with figures.

Writes into the output folder (atomically): ``modes.csv`` and ``modes.json`` (frequency [Hz], type, multiplicity,
strain-energy share per element group), ``modes.png`` (the frequencies by type) and ``mode_sheet.png`` (the shapes
of the first 12 modes drawn in the stage's plane); for a stage with an operating point, the dynamic response of
``gearsym simulate --out`` (``mesh_forces.csv``, ``metrics.json``, ``mesh_forces.png``, ``mesh_force_spectra.png``,
``ring_deformation.png``; for the flexible ring ``ring_fields.csv`` and ``ring_stress_spectrum.png``) and of
``gearsym signal --out`` (``sensor_signal.png``, ``sensor_spectrum.png``, ``sensor_spectrum.json``: a sensor at 0°
over one carrier revolution); then ``report.md`` with the key numbers and each figure, under it a sentence computed
from its numbers (:mod:`studies.main_job_captions`).

The steady state is sampled :func:`~components.planetary.vibration_signal.sensor_sampling` times per mesh period
(the smallest multiple of N ≥ 128) so that the sensor spectrum follows the sideband rules exactly.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from components.planetary import load
from components.planetary.api import describe_method
from components.planetary.commands import write_steady_state
from components.planetary.mode_shapes import SHEET_MODES
from components.planetary.results import save_figure
from components.planetary.stage_figures import write_mode_figures, write_sensor_figures
from components.planetary.vibration_signal import DEFAULT_FLOOR, sensor_sampling
from gearsym.results import write_text_atomic
from studies.main_job_captions import (
    mesh_spectra_caption, mode_sheet_caption, ring_deformation_caption, ring_stress_caption, sensor_caption,
)

#: Modes listed in the report.
REPORTED_MODES = 12
#: Lines of the sensor spectrum listed in sensor_spectrum.json and drawn: above this fraction of the largest.
SENSOR_FLOOR = DEFAULT_FLOOR


@dataclass
class MainJobReport:
    """The printed report and the files written."""

    text: str
    files: list[Path] = field(default_factory=list)


def _figure(title: str, name: str, caption: str) -> list[str]:
    return [f"![{title}]({name})", "", caption, ""]


def run_main_job(config: str | Path, overrides: Mapping[str, Any], out: Path) -> MainJobReport:
    """Modal analysis and (with an operating point) the dynamic response of the configured stage, into ``out``."""
    model = load(config, overrides)
    result = model.modes()
    table = result.table()
    files = [result.to_csv(out / "modes.csv"), result.to_json(out / "modes.json"), save_figure(result.plot(), out / "modes.png")]
    files += write_mode_figures(result, out, count=SHEET_MODES)
    lines = [
        f"# {model.model.name}",
        "",
        f"Configuration `{model.source}`: {model.model.size} coordinates, {len(model.model.parameters)} symbolic parameters,"
        f" {len(model.model.element_parts)} elements.",
        "",
        f"## Natural frequencies (first {REPORTED_MODES})",
        "",
        "| mode | frequency [Hz] | type | multiplicity |",
        "|---:|---:|:---|---:|",
    ]
    lines += [f"| {r['index'] + 1} | {r['frequency_hz']:.2f} | {r['type']} | {r['multiplicity']} |" for r in table[:REPORTED_MODES]]
    lines += ["", "![modes](modes.png)", "", "## Mode shapes", ""]
    lines += _figure("mode sheet", "mode_sheet.png", mode_sheet_caption(result, SHEET_MODES))
    if model.spec.operating is not None:
        state = model.simulate(outputs_per_period=sensor_sampling(model.stage))
        files += write_steady_state(state, out)
        m = state.metrics()
        lines += [
            "## Dynamic response (periodic steady state)",
            "",
            f"Ring: {m['ring']}; mesh frequency {m['mesh_frequency_hz']:.3f} Hz; {describe_method(m)}.",
            "",
            "| mesh type | dynamic factor | load-sharing coefficient | static mesh force [kN] | max mesh force [kN] |",
            "|:---|---:|---:|---:|---:|",
        ]
        for kind in ("sun_planet", "ring_planet"):
            lines.append(f"| {kind.replace('_', '–')} | {m['dynamic_factor'][kind]:.4f} | {m['load_sharing'][kind]:.4f} | "
                         f"{m['static_mesh_force_N'][kind] / 1e3:.1f} | {m['max_mesh_force_N'][kind] / 1e3:.1f} |")
        if "max_ring_von_mises_Pa" in m:
            lines += ["", f"Ring: maximum von Mises stress {m['max_ring_von_mises_Pa'] / 1e6:.2f} MPa, maximum deformation "
                          f"{m['max_ring_deformation_m'] * 1e6:.2f} µm (tooth tip, pitch line and root across the face width)."]
        lines += ["", "![mesh forces](mesh_forces.png)", "", "## Spectra", ""]
        lines += _figure("mesh-force spectra", "mesh_force_spectra.png", mesh_spectra_caption(state))
        if state.fields is not None:
            lines += _figure("ring stress spectrum", "ring_stress_spectrum.png", ring_stress_caption(state))
        lines += _figure("ring deformation", "ring_deformation.png", ring_deformation_caption(state))
        signal = state.sensor_signal()
        files += write_sensor_figures(signal, out, floor=SENSOR_FLOOR)
        lines += ["## The signal of a sensor on the housing", ""]
        lines += _figure("sensor spectrum", "sensor_spectrum.png", sensor_caption(signal, SENSOR_FLOOR))
        lines += ["![sensor signal](sensor_signal.png)", "", "The lines above the floor: `sensor_spectrum.json`.", ""]
    text = "\n".join(lines)
    files.append(write_text_atomic(out / "report.md", text))
    return MainJobReport(text + f"\nwritten: {', '.join(str(f) for f in files)}", files)
