"""Study speed_sweep: its resonance bookkeeping (crossings, peak labels, unstable ranges) and (slow) the quick run.

A crossing of the mesh harmonic k·f_m = k Z_r n / 60 with a natural frequency f_n lies at n = 60 f_n / (k Z_r) rpm
(the Campbell diagram of a gear stage, e.g. Lin & Parker 1999's mesh-frequency excitation of planetary modes).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from studies.speed_sweep import SPEEDS_RPM, crossings, peaks, run, unstable_ranges

TEETH = 91
MODES = [{"frequency_hz": 60.0, "type": "translational-tilting"}, {"frequency_hz": 33.0, "type": "rotational-axial"}]


def _rows(speeds, curve, stable=None):
    stable = np.ones(len(speeds), bool) if stable is None else stable
    return [{"speed_rpm": float(n), "mesh_frequency_hz": TEETH * n / 60, "stable": bool(s),
             "dynamic_factor_sun_planet": float(c) if s else math.nan,
             "dynamic_factor_ring_planet": float(c) if s else math.nan} for n, c, s in zip(speeds, curve, stable)]


def test_crossings_lie_where_a_mesh_harmonic_meets_a_natural_frequency():
    found = crossings(MODES, TEETH)
    first = next(c for c in found if c["k"] == 1 and c["frequency_hz"] == 60.0)
    assert first["speed_rpm"] == pytest.approx(60 * 60.0 / TEETH)
    assert all(SPEEDS_RPM[0] <= c["speed_rpm"] <= SPEEDS_RPM[1] for c in found)
    assert {(c["k"], c["frequency_hz"]) for c in found} >= {(2, 60.0), (1, 33.0), (3, 33.0)}


def test_a_resonance_peak_is_labelled_with_the_crossing_at_its_speed():
    """A resonance curve centred on the 1·f_m crossing of the 60 Hz mode is one peak labelled with that mode."""
    speeds = np.linspace(*SPEEDS_RPM, 400)
    centre = 60 * 60.0 / TEETH
    curve = 1.02 + 0.2 / (1 + ((speeds - centre) / 0.5) ** 2)
    found = [p for p in peaks(_rows(speeds, curve), MODES, TEETH) if p["mesh_type"] == "ring_planet"]
    assert len(found) == 1
    assert found[0]["k"] == 1 and found[0]["mode_type"] == "translational-tilting"
    assert found[0]["speed_rpm"] == pytest.approx(centre, abs=speeds[1] - speeds[0])
    assert found[0]["relative_distance"] < 0.01


def test_unstable_speeds_are_grouped_into_ranges():
    speeds = np.arange(1.0, 11.0)
    stable = np.array([1, 0, 0, 1, 1, 0, 1, 1, 1, 0], bool)
    assert unstable_ranges(_rows(speeds, np.ones(10), stable)) == [(2.0, 3.0), (6.0, 6.0), (10.0, 10.0)]


@pytest.mark.slow
def test_quick_study_runs_and_its_summary_states_its_numbers(tmp_path):
    """`gearsym study speed_sweep --quick`: every file, one row per speed, the summary quoting the numbers."""
    report = run(tmp_path, quick=True)
    assert {p.name for p in report.files} == {"speed_sweep.csv", "speed_sweep.json", "speed_sweep.png", "speed_sweep.md"}
    assert report.numbers["speeds"] == 30
    worst = report.numbers["worst"]["ring_planet"]
    assert f"{worst['dynamic_factor']:.4f}" in report.summary and worst["dynamic_factor"] > 1
