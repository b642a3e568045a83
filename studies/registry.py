"""The studies ``gearsym study NAME`` runs: a name, a one-line description and a runner.

A runner is ``run(out: Path, quick: bool) -> StudyReport``: it writes its data (CSV/JSON with named axes and
units), figures (PNG) and a markdown summary into ``out`` and returns what it wrote and the summary text.
``quick`` runs a reduced resolution that still checks every claim of the study.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from gearsym import ConfigError


@dataclass
class StudyReport:
    """What a study wrote, its summary (markdown) and its key numbers."""

    name: str
    summary: str
    files: list[Path] = field(default_factory=list)
    numbers: dict = field(default_factory=dict)
    seconds: float = 0.0


#: name → (module, description). Each module defines ``run(out: Path, quick: bool) -> StudyReport``.
STUDIES: dict[str, tuple[str, str]] = {
    "table3": ("studies.table3", "Table 3: first ten natural frequencies, mode types and strain energy, rigid vs flexible ring"),
    "fig5": ("studies.fig5", "Fig. 5: dynamic mesh forces, dynamic factors and load sharing, rigid vs flexible ring"),
    "reduction_convergence": ("studies.reduction_convergence", "dynamics vs the cutoff of the reduced flexible ring (sets the default)"),
    "box_convergence": ("studies.box_convergence", "the ring reduced over the seed paper's design box vs rings reduced at each test point, by cutoff and tolerance (sets the defaults)"),
    "ring_stress": ("studies.ring_stress", "Fig. 6: ring von Mises stress at the pitch-line and tooth-root midpoints, time history and spectrum"),
    "ring_distribution": ("studies.ring_distribution", "Figs. 7-9: ring stress and deformation along the face width over two mesh periods, tooth surface at T/2"),
    "printed_torque": ("studies.printed_torque", "the printed 48,800 N·m: static mesh deflection vs the transmission error, loss of contact, dynamic factor"),
    "thickness": ("studies.thickness", "Fig. 10: maximum load-sharing coefficient vs the ring's thickness ratio γ for the three support stiffnesses of Table 4"),
    "pin_error": ("studies.pin_error", "Fig. 11: one planet's pin misalignment 0-0.05 mm, radial/tangential/axial, rigid and flexible ring, with the dynamic load sharing"),
    "transmission_error": ("studies.transmission_error_study", "Fig. 12: one planet's static transmission error 0-0.05 mm (the others 0.022 mm), rigid and flexible ring"),
    "paper_reading": ("studies.paper_reading", "every claim of the seed paper on its own reading of the model (five_mw_paper_reading), on the default and on the one-departure steps between"),
    "speed_sweep": ("studies.speed_sweep", "dynamic factor and load sharing vs carrier speed 1-50 rpm with the Campbell diagram, resonances and parametric-instability regions (harmonic balance)"),
    "calibration": ("studies.masta_calibration", "the 5-MW stage's unpublished masses, inertias and bearings fitted to Table 3's MASTA column (a calibration, not a validation)"),
}


def study_runner(name: str) -> Callable[[Path, bool], StudyReport]:
    """The ``run`` function of the study called ``name``."""
    if name not in STUDIES:
        raise ConfigError(f"unknown study {name!r}; the studies are {sorted(STUDIES)} (gearsym study --list)")
    return importlib.import_module(STUDIES[name][0]).run
