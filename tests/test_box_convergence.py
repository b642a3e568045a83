"""The box-convergence study (studies.box_convergence): its machinery on a small case, and its quick run.

Its claims: among the settings (cutoff of the box ring, basis tolerance), the chosen one is within half of every
target (frequencies 0.3 %, static mesh forces 0.1 %, dynamic factor and load sharing 2 % of their dynamic part) at
every test point — corners and interior points of the seed paper's box — against rings reduced at each point, with
its step cost against today's point-reduced model measured in the same process.
"""

from __future__ import annotations

import pytest

from components.ring.reduction import DEFAULT_BOX_TOLERANCE
from studies.box_convergence import BOX_CUTOFF, accuracy_points, chosen, convergence, run

SMALL = {"ring.axial_order": 2, "ring.radial_order": 2, "ring.max_wave": 6, "ring.cutoff": 1500.0,
         "sun_planet.stiffness_model": "constant", "ring_planet.stiffness_model": "constant"}


def test_box_convergence_row_on_a_small_case():
    """One setting on a small stage and box (γ 1.08–1.14): its row has the sizes, seconds, errors and step ratio, and
    the errors are within half of every target."""
    box = {"ring.gamma": (1.08, 1.14)}
    points = accuracy_points(box, quick=True)
    assert len(points) == 3  # both ends and one interior point
    rows, details = convergence([(1500.0, 0.03)], points, quick=True, box=box, overrides=SMALL)
    (row,) = rows
    assert len(details) == len(points) and row["correction_tolerance"] == pytest.approx(0.01)
    assert row["coordinates"] > row["ring_coordinates"] > 0 and row["step_ratio"] > 0
    assert row["within_half_targets"], row


def test_box_convergence_chooses_the_fewest_coordinates_within_half_the_targets():
    rows = [{"cutoff_hz": 800.0, "tolerance": 0.05, "coordinates": 170, "within_half_targets": False},
            {"cutoff_hz": 800.0, "tolerance": 0.03, "coordinates": 181, "within_half_targets": True},
            {"cutoff_hz": 1000.0, "tolerance": 0.03, "coordinates": 217, "within_half_targets": True}]
    assert chosen(rows) is rows[1]
    assert chosen(rows[:1]) is None


@pytest.mark.slow
def test_box_convergence_quick_run_confirms_the_defaults(tmp_path):
    """The quick study (the defaults at the four Table-4 corners and one interior point of the 5-MW box) is within half
    of every target and within 3× the step cost of today's point-reduced flexible model."""
    report = run(tmp_path, quick=True)
    best = report.numbers["chosen"]
    assert best is not None
    assert (best["cutoff_hz"], best["tolerance"]) == (BOX_CUTOFF, DEFAULT_BOX_TOLERANCE)
    assert best["step_ratio"] < 3.0
    assert (tmp_path / "box_convergence.md").is_file()
