"""The study paper_reading: the seed paper's claims on its own reading of the 5-MW model (seed §4, Table 3, Figs. 5–12).

Fast: the paper reading alone (five_mw_paper_reading: n = 1 cos ring, eq. (4)'s printed measure, point contact, the
printed 48,800 N·m) at the quick resolution without the Fig. 10 rebuilds; the decision rules on synthetic verdicts.
Slow: the whole quick study (every variant) and its claim table.
"""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from studies.paper_reading import (CLAIMS, QUICK, build_runners, claim_table, claim_verdicts, deciding_departures,
                                   measure_variant, run)
from studies.paper_variants import DEPARTURES, variant, variants
from studies.printed_torque import PRINTED_TORQUE


@pytest.fixture(scope="module")
def paper():
    reading = variant("paper")
    runners, coarse = build_runners(reading.build, QUICK.harmonics)
    data = measure_variant(reading, runners, coarse, replace(QUICK, gammas=()))
    return data, claim_verdicts(data)


def test_paper_reading_runs_at_the_printed_torque_and_stays_in_contact_in_the_steady_state(paper):
    """The printed torque loses contact only in the start-up (study printed_torque): the periodic steady state of the
    paper reading keeps every mesh loaded (min F/F̄ > 0.5), on both rings and for the ring's fields."""
    data, _ = paper
    assert data["values"] == {"operating.carrier_torque": PRINTED_TORQUE}
    assert data["fig5"]["contact_margin"] > 0.5
    assert data["ring"]["contact_margin"] > 0.5


def test_fig5_on_the_paper_reading_is_decided_beyond_the_truncation_error(paper):
    """The harmonic balance resolves the Fig. 5 differences: H/2 → H changes the factors by < 1e-3, so the verdicts
    (flexible ring raises K_v ring–planet and the load sharing instead of lowering them) are not truncation noise."""
    data, verdicts = paper
    metrics = data["fig5"]["metrics"]
    assert data["fig5"]["truncation_error"] < 1e-3
    assert metrics["flexible"]["dynamic_factor"]["ring_planet"] > metrics["rigid"]["dynamic_factor"]["ring_planet"]
    assert verdicts["fig5_ring_planet_lowered"] is False
    assert verdicts["fig5_load_sharing_lowered"] is False


def test_single_wave_ring_at_the_printed_torque_carries_almost_no_stress(paper):
    """Five equal mesh loads at 72° have no n = 1 resultant (Σ cos ψ_i = 0), so the n = 1 ring meets only the loads'
    imbalance: its midpoint stress is four orders below the paper's 366 / 485 MPa and its deformation far below 316 µm."""
    data, verdicts = paper
    stress = data["ring"]["stress"]
    assert max(stress[k]["max_von_mises_Pa"] for k in ("pitch", "root", "tip")) < 1e5
    assert data["ring"]["distribution"]["surface"]["max_deformation_m"] < 1e-6
    assert verdicts["fig6_stress_level"] is False and verdicts["fig9_deformation_level"] is False
    assert verdicts["table3"] is False


def test_error_sweeps_at_the_printed_torque_lose_contact_and_are_not_decided(paper):
    """0.05 mm of pin error or transmission-error mismatch is ≈ 70 times the 0.7 µm static mesh deflection at the
    printed torque: the linear steady state would pull a mesh, so Figs. 11 and 12 are not decidable on the reading."""
    data, verdicts = paper
    for key in ("pin_error", "transmission_error"):
        assert min(r["contact_margin"] for r in data[key]["rows"]) < 0
    assert all(verdicts[c] is None for c in CLAIMS if c.startswith(("fig11", "fig12")))
    assert data["thickness"] is None and all(verdicts[c] is None for c in CLAIMS if c.startswith("fig10"))


def test_deciding_departures_names_those_that_flip_the_verdict():
    """Sufficient: alone on the default it gives the paper reading's verdict; necessary: undone on the reading it gives
    the default's. Undecidable verdicts decide nothing."""
    names = [v.name for v in variants()]
    verdicts = {name: name.startswith("paper") for name in names}
    verdicts.update({ "default + contact": True, "paper − contact": False, "paper − torque": False})
    entry = deciding_departures(verdicts)
    assert entry["sufficient"] == ["contact"] and entry["necessary"] == ["contact", "torque"]
    verdicts["paper"] = None
    assert deciding_departures(verdicts)["sufficient"] == []
    assert set(DEPARTURES) == {"waves", "measure", "contact", "torque"}


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper_reading")
    report = run(out, quick=True)
    return report, json.loads((out / "paper_reading.json").read_text())


@pytest.mark.slow
def test_claim_table_covers_every_claim_and_model(study):
    report, numbers = study
    assert set(numbers["claims"]) == set(CLAIMS)
    assert set(numbers["models"]) == {v.name for v in variants()}
    assert numbers["claims"] == json.loads(json.dumps(claim_table(numbers["models"])))
    assert "## Claim by claim" in report.summary
