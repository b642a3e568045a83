"""The study paper_reading: the seed paper's claims on its own reading of the 5-MW model (seed §4, Table 3, Figs. 5–12).

Fast: the paper reading alone (five_mw_paper_reading: n = 1 cos ring, eq. (4)'s printed measure, point contact, the
printed 48,800 N·m) at the quick resolution without the Fig. 10 rebuilds; the decision rules on synthetic verdicts.
Slow: the whole quick study (every variant) and its claim table.
"""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from studies.paper_reading import (CLAIMS, QUICK, RATED_TORQUE, build_runners, claim_table, claim_verdicts,
                                   deciding_departures, measure_variant, run)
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


@pytest.mark.slow
def test_every_steady_state_of_fig5_and_the_ring_stays_in_contact(study):
    """At both torques the periodic steady state keeps every mesh loaded, so Figs. 5–9 are decided on every model."""
    _, numbers = study
    for name, data in numbers["models"].items():
        assert data["fig5"]["contact_margin"] > 0.5, name
        assert data["ring"]["contact_margin"] > 0.5, name
        assert data["fig5"]["truncation_error"] < 1e-3, name


@pytest.mark.slow
def test_fig5_claims_hold_on_the_default_and_fail_on_the_reading_by_waves_or_torque(study):
    """Seed Fig. 5: the flexible ring lowers K_v ring–planet and the load sharing. On the default (n ≤ 40 ring, rated
    torque) it does; on the reading it raises both. Either the single wave or the printed torque alone on the default
    already makes it rise (the sufficient departures); no one departure undone on the reading brings it back."""
    _, numbers = study
    for claim in ("fig5_ring_planet_lowered", "fig5_load_sharing_lowered"):
        row = numbers["claims"][claim]
        assert row["default"] is True and row["paper"] is False
        assert set(row["sufficient"]) == {"waves", "torque"} and row["necessary"] == []


@pytest.mark.slow
def test_root_stress_above_pitch_is_decided_by_the_single_wave(study):
    """Seed Fig. 6, root above pitch ("like a beam"): it holds wherever the ring keeps its waves n ≠ 1 and fails on
    every single-wave model, whose ring only takes the planets' load imbalance."""
    _, numbers = study
    row = numbers["claims"]["fig6_root_above_pitch"]
    assert row["default"] is True and row["paper"] is False
    assert row["sufficient"] == ["waves"] and row["necessary"] == ["waves"]
    single = {name for name, d in numbers["models"].items() if "waves" in d["departures"]}
    assert not single & set(row["reproduced_on"])


@pytest.mark.slow
def test_printed_stress_deformation_and_frequencies_are_reproduced_on_no_model(study):
    """Seed Figs. 6 and 9 (366 / 485 MPa, 316 µm) and Table 3: no variant comes within a factor 2 of the levels (the
    default's midpoint stresses are 4–7 MPa at the rated torque) nor has all ten frequencies within 10 %."""
    _, numbers = study
    for claim in ("fig6_stress_level", "fig9_deformation_level", "table3"):
        assert numbers["claims"][claim]["reproduced_on"] == [], claim


@pytest.mark.slow
def test_error_sweeps_are_decided_on_the_default_and_not_on_the_reading(study):
    """Seed Figs. 11–12 at the printed torque need a mesh to pull (contact lost): not decidable on the reading. On the
    default the tangential pin error raises the coefficient and the radial and axial ones do not (with equal pressure
    angles on both meshes of a freely turning planet), and Fig. 12's V at 0.022 mm holds on both rings."""
    _, numbers = study
    claims = numbers["claims"]
    assert all(claims[c]["paper"] is None for c in CLAIMS if c.startswith(("fig11", "fig12")))
    assert claims["fig11_raises_tangential"]["default"] is True
    assert claims["fig11_raises_radial"]["default"] is False and claims["fig11_raises_axial"]["default"] is False
    assert claims["fig12_v_shaped_rigid"]["default"] is True and claims["fig12_v_shaped_flexible"]["default"] is True


@pytest.mark.slow
def test_reading_is_converged_in_g_q_and_the_reduced_ring_matches_the_full_one(study):
    """Within n = 1, G = Q = 3 … 5 changes the midpoint stress by < 5 % and the load sharing by < 1e-4; the reduced ring
    at G = Q = 4 gives the full ring's stress within 1 % and K_v within 1e-5."""
    _, numbers = study
    rows = numbers["convergence"]
    reduced = [r for r in rows if r["reduced"]]
    full = next(r for r in rows if not r["reduced"])
    at4 = next(r for r in reduced if r["order"] == 4)
    for line in ("pitch", "root"):
        values = [r["stress_MPa"][line] for r in reduced]
        assert max(values) / min(values) < 1.05
        assert at4["stress_MPa"][line] == pytest.approx(full["stress_MPa"][line], rel=0.01)
    assert max(r["load_sharing_coefficient"] for r in reduced) - min(r["load_sharing_coefficient"] for r in reduced) < 1e-4
    assert at4["dynamic_factor"]["ring_planet"] == pytest.approx(full["dynamic_factor"]["ring_planet"], abs=1e-5)


@pytest.mark.slow
def test_printed_torque_scales_the_default_rings_stress_with_the_load(study):
    """On the default ring at the rated torque the static load dominates the ring's stress: the printed torque scales
    the midpoint stress by the load ratio 48,800 / 4.2105e6 within 10 %, and the static displacement's stress exactly."""
    _, numbers = study
    effect = numbers["departure_effects"]["torque"]["default"]
    ratio = PRINTED_TORQUE / RATED_TORQUE
    for line in ("pitch", "root"):
        assert effect[f"{line}_max_ratio"] == pytest.approx(ratio, rel=0.10)
        assert effect[f"{line}_static_ratio"] == pytest.approx(ratio, rel=1e-6)
