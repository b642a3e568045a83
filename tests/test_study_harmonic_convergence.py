"""The study harmonic_convergence (quick): its claims hold on its own data."""

from __future__ import annotations

import pytest

from gearsym.periodic_steady_state import DEFAULT_HARMONICS
from studies.harmonic_convergence import TOLERANCE, run


@pytest.mark.slow
def test_quick_study_supports_the_default_number_of_harmonics(tmp_path):
    """Rigid stage, H = 32 … 256 against 512: the force error falls at least as H⁻², H = 256 is within the study's
    tolerance in both cases (so the default is no larger than needed on this data), and the files are written."""
    report = run(tmp_path, quick=True)
    rows = report.numbers["rows"]
    assert report.numbers["chosen_harmonics"] <= DEFAULT_HARMONICS
    assert all(r["force_error_vs_finest"] <= TOLERANCE for r in rows if r["harmonics"] == DEFAULT_HARMONICS)
    assert all(rate <= -2.0 for rate in report.numbers["rates"].values()), report.numbers["rates"]
    assert {p.name for p in report.files} == {"harmonic_convergence.csv", "harmonic_convergence.json",
                                              "harmonic_convergence.png", "harmonic_convergence.md"}
