"""``gearsym run``: the main job on a configuration — its modes, its dynamic response, a report with figures.

Writes into the output folder (atomically): ``modes.csv`` (frequency [Hz], type, multiplicity, strain-energy
share per element group), ``modes.png``, and, for a stage with an operating point, the dynamic response of
``gearsym simulate`` (``mesh_forces.csv``, ``metrics.json``, ``mesh_forces.png``, ``ring_fields.csv`` for the
flexible ring), then ``report.md`` with the key numbers.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from components.planetary import load
from components.planetary.api import describe_method
from components.planetary.commands import write_steady_state
from components.planetary.results import save_figure
from gearsym.results import write_text_atomic

#: Modes listed in the report.
REPORTED_MODES = 12


@dataclass
class MainJobReport:
    """The printed report and the files written."""

    text: str
    files: list[Path] = field(default_factory=list)


def run_main_job(config: str | Path, overrides: Mapping[str, Any], out: Path) -> MainJobReport:
    """Modal analysis and (with an operating point) the dynamic response of the configured stage, into ``out``."""
    model = load(config, overrides)
    result = model.modes()
    table = result.table()
    files = [result.to_csv(out / "modes.csv"), result.to_json(out / "modes.json"), save_figure(result.plot(), out / "modes.png")]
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
    lines += ["", "![modes](modes.png)", ""]
    if model.spec.operating is not None:
        state = model.simulate()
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
        lines += ["", "![mesh forces](mesh_forces.png)", ""]
    text = "\n".join(lines)
    files.append(write_text_atomic(out / "report.md", text))
    return MainJobReport(text + f"\nwritten: {', '.join(str(f) for f in files)}", files)
