"""A stage with its ring reduced over a design box against stages rebuilt with the ring reduced at each test point.

Method: the global-basis parametric reduction (Benner, Gugercin & Willcox, SIAM Review 57:483, 2015, §4.1) of
:class:`components.ring.reduction.ReducedRing`; the comparison of :mod:`studies.box_accuracy`. Targets (the
project's for the 5-MW box): the first natural frequencies within 0.3 %, static mesh forces within 0.1 %, the
dynamic factor and load-sharing coefficient within 2 % of their dynamic part, at test points that are not sample
points of the basis — the corners of the box and interior points.

Fast case (no steady state, which the slow test covers), through the ``box-accuracy`` command: the 5-MW stage
with a coarse ring (G = Q = 2, n_max = 6) and constant mesh stiffness, a box of γ 1.08–1.14, a 50 µm tangential pin error of planet 1 (so that the
static mesh forces depend on the ring's compliance). Slow: the 5-MW stage over the seed paper's box at every corner
and four interior points, with the harmonic-balance steady state, against rings reduced there at 2000 Hz.
"""

from __future__ import annotations

import argparse
import json

import pytest

from components.planetary.api import configuration_path
from studies import box_accuracy
from studies.box_accuracy import FIVE_MW_BOX, TARGETS, box_model, compare, harmonic_steady_state, reference_metrics
from studies.box_convergence import BOX_CUTOFF, ERRORS, REFERENCE, accuracy_points

SMALL = {"ring.axial_order": 2, "ring.radial_order": 2, "ring.max_wave": 6, "ring.cutoff": 1500.0,
         "sun_planet.stiffness_model": "constant", "ring_planet.stiffness_model": "constant"}


def test_box_accuracy_command_on_a_small_case(capsys):
    """``gearsym box-accuracy`` on a small stage and box (γ 1.08–1.14; both ends and one interior point, no steady
    state): the first 20 frequencies and the static mesh forces within the targets; the static ring stress, first
    order in the static corrections' residual (a third of the tolerance: 1 %), within 2 %; the JSON names the box
    and the basis size."""
    parser = argparse.ArgumentParser()
    box_accuracy.register(parser.add_subparsers())
    sets = [f"{key}={value}" for key, value in SMALL.items() if not isinstance(value, str)]
    sets += [f'{key}="{value}"' for key, value in SMALL.items() if isinstance(value, str)]
    args = parser.parse_args(["box-accuracy", "--static", "--points", "1", "--modes", "20", "--json",
                              "--value", f"planet1_bearing.e_y={ERRORS['planet1_bearing.e_y']}",
                              *(f"--set={s}" for s in sets), "--set=ring.design={gamma = [1.08, 1.14]}"])
    assert args.handler(args) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["ring_basis"]["box"] == {"ring.gamma": [1.08, 1.14]} and len(report["points"]) == 3
    assert report["coordinates"] > report["ring_basis"]["basis_size"] > 0
    errors = report["worst"]
    assert errors["frequency_error"] < TARGETS["frequency"]
    assert errors["static_force_error"] < TARGETS["static_force"]
    assert errors["static_stress_error"] < 2e-2


@pytest.mark.slow
def test_box_ring_five_mw_box_within_targets_at_every_test_point():
    """The seed paper's box (γ 1.06–1.30, Table 4 low–high supports), the chosen cutoff and tolerance: every corner and
    four interior Halton points within the targets against the rings reduced there at 2000 Hz."""
    config = configuration_path("five_mw")
    points = accuracy_points(FIVE_MW_BOX, quick=False)
    assert len(points) >= 10
    steady = harmonic_steady_state()
    references = reference_metrics(config, points, overrides=REFERENCE, errors=ERRORS, steady_state=steady)
    boxed = box_model(config, FIVE_MW_BOX, overrides={"ring.cutoff": BOX_CUTOFF})
    compared = compare(boxed, points, references, errors=ERRORS, steady_state=steady)
    failing = [p.row() for p in compared if not p.within()]
    assert not failing, failing
