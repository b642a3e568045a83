"""Mode shapes of a planetary stage as data to draw: each mode's stage drawing, normalised, and its label.

For mode k of a :class:`gearsym.ModalResult` (mass-normalised φ_k, units m/√kg and rad/√kg): the stage drawing
of φ_k (:mod:`components.planetary.drawing`) divided by its largest displacement — a rigid member's centre
translation or rim point (which includes r|θ|), a point of an elastic rim — so that the largest is 1 [-] (a mode that moves no drawn member, e.g. of the shaft alone, is drawn as it is); the
natural frequency; the mode type and multiplicity (:func:`components.planetary.mode_types.classify`, Lin &
Parker 1999; Eritenel & Parker 2009 for the 3-D names) — a repeated mode drawn in the symmetry-adapted basis the
classifier decides its type on; the largest strain-energy shares by element group and
each mesh's share. A rigid-body mode stores no strain energy: it has no shares (the modal analysis reports them
as zero or NaN).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from components.planetary.drawing import StageDrawing, StageKinematics
from components.planetary.mode_types import ModeType, classified_stage_modes
from components.planetary.stage import PlanetaryStage
from gearsym import AnalysisError, ModalResult, Model

#: Strain-energy shares listed in a mode's label.
LISTED_SHARES = 3
#: Shares below this fraction are not listed.
SHARE_FLOOR = 0.005
#: Modes on a mode sheet.
SHEET_MODES = 12


@dataclass(frozen=True)
class ModeShape:
    """One mode drawn: ``drawing`` normalised to a largest displacement of 1 [-]; ``normalisation`` that
    largest displacement of the mass-normalised shape [m/√kg]; shares largest first (group, fraction)."""

    index: int
    frequency_hz: float
    type: str
    multiplicity: int
    rigid: bool
    drawing: StageDrawing
    normalisation: float
    strain_energy_shares: list[tuple[str, float]] = field(default_factory=list)
    mesh_shares: dict[str, float] = field(default_factory=dict)

    @property
    def title(self) -> str:
        """'mode 8: 1808.2 Hz, planet (×2)' (modes numbered from 1)."""
        repeated = f" (×{self.multiplicity})" if self.multiplicity > 1 else ""
        return f"mode {self.index + 1}: {self.frequency_hz:.1f} Hz, {self.type}{repeated}"

    @property
    def shares_text(self) -> str:
        """The largest strain-energy shares, e.g. 'strain energy: planet bearings 52 %, ring-planet meshes 31 %'."""
        if not self.strain_energy_shares:
            return "rigid-body mode: no strain energy" if self.rigid else "no strain energy"
        return "strain energy: " + ", ".join(f"{group} {100 * share:.0f}\u00a0%" for group, share in self.strain_energy_shares)

    def record(self) -> dict:
        """As plain data (JSON-ready: a share the modal analysis left undefined, NaN, is None)."""
        return {"index": self.index, "frequency_hz": self.frequency_hz, "type": self.type,
                "multiplicity": self.multiplicity, "rigid": self.rigid, "normalisation": self.normalisation,
                "strain_energy_shares": dict(self.strain_energy_shares),
                "mesh_shares": {k: v if math.isfinite(v) else None for k, v in self.mesh_shares.items()}}


def _largest_shares(modes: ModalResult, index: int, count: int) -> list[tuple[str, float]]:
    """The ``count`` largest group shares (≥ :data:`SHARE_FLOOR`) of mode ``index``; none without strain energy."""
    groups, shares = modes.group_share("strain")
    row = shares[index]
    if modes.rigid[index] or not np.all(np.isfinite(row)) or not row.sum() > 0:
        return []
    order = np.argsort(row)[::-1][:count]
    return [(groups[g], float(row[g])) for g in order if row[g] >= SHARE_FLOOR]


def _mesh_shares(stage: PlanetaryStage, modes: ModalResult, index: int) -> dict[str, float]:
    names = [m.name for m in stage.sun_meshes + stage.ring_meshes]
    row = modes.strain_energy_share[index]
    return {name: float(row[modes.element_names.index(name)]) for name in names if name in modes.element_names}


def modal_values(model: Model, modes: ModalResult) -> dict[str, float]:
    """The parameter values (full names) the modes were computed at."""
    return {p.name: float(v) for p, v in zip(model.parameters, modes.parameter_values)}


def mode_shapes(
    stage: PlanetaryStage,
    model: Model,
    modes: ModalResult,
    indices: Sequence[int] | None = None,
    *,
    types: Sequence[ModeType] | None = None,
    kinematics: StageKinematics | None = None,
) -> list[ModeShape]:
    """The modes ``indices`` (default the first :data:`SHEET_MODES`) of the stage as :class:`ModeShape` drawings.

    ``types``: the types of ``modes`` — then ``modes`` are drawn as given, so pass the basis the types belong to
    (:func:`~components.planetary.mode_types.classified_stage_modes`); default: classified here, and the
    classifier's basis drawn (repeated modes symmetry-adapted). ``kinematics``: the stage's drawing maps at the
    modes' parameter values (default: built here).
    """
    chosen = list(range(min(SHEET_MODES, len(modes)))) if indices is None else [int(i) for i in indices]
    bad = [i for i in chosen if not 0 <= i < len(modes)]
    if bad:
        raise AnalysisError(f"mode indices {bad} are outside the {len(modes)} modes (0 … {len(modes) - 1})")
    if types is None:
        modes, types = classified_stage_modes(stage, model, modes)
    types = list(types)
    if len(types) != len(modes):
        raise AnalysisError(f"{len(types)} mode types for {len(modes)} modes")
    kinematics = kinematics or StageKinematics(stage, model, modal_values(model, modes))
    out = []
    for k in chosen:
        drawing = kinematics.drawing(modes.shapes[:, k])
        largest = drawing.largest_displacement
        if not math.isfinite(largest):
            raise AnalysisError(f"mode {k + 1}: its shape is not finite (largest drawn displacement {largest!r})")
        t = types[k]
        out.append(ModeShape(k, float(modes.frequencies_hz[k]), t.type, t.multiplicity, bool(modes.rigid[k]),
                             drawing.scaled(1.0 / largest) if largest > 0 else drawing, largest, _largest_shares(modes, k, LISTED_SHARES),
                             _mesh_shares(stage, modes, k)))
    return out
