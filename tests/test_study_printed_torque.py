"""What the seed paper's printed torque implies (docs/paper-gaps.md, §1), on the quick study's data.

The paper prints 48,800 N·m at 11.34 rpm (58 kW); the default configuration uses the rated 4.21 MN·m.
§6.5 expects the printed torque's static mesh deflection (< 1 µm) to lie far below the 22 µm transmission
error, hence loss of contact and K_v ≫ 1. The study (:mod:`studies.printed_torque`) runs the loss-of-contact
model from rest at both torques; the tests assert what it finds.
"""

from __future__ import annotations

import pytest

from components.planetary.response import MESH_TYPES
from studies import printed_torque

TE = 22e-6  # m, seed Table 1


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    return printed_torque.run(tmp_path_factory.mktemp("printed_torque"), quick=True)


def test_printed_torque_static_deflection_below_the_transmission_error(study):
    """§6.5: at 48.8 kN·m the mesh force is about 7.8 kN and the static deflection 0.7–0.9 µm ≪ 22 µm; at the rated
    torque it is tens of µm, above the error (72/90 µm at 4.88 MN·m scale to 62/78 µm at 4.21 MN·m)."""
    printed, rated = study.numbers["printed"], study.numbers["rated"]
    assert printed["sun_planet"]["static_force_N"] == pytest.approx(7.8e3, rel=0.01)
    assert printed["sun_planet"]["static_deflection_m"] == pytest.approx(0.90e-6, rel=0.02)
    assert printed["ring_planet"]["static_deflection_m"] == pytest.approx(0.716e-6, rel=0.02)
    for kind in MESH_TYPES:
        assert printed[kind]["static_deflection_m"] < 0.05 * TE
        assert rated[kind]["static_deflection_m"] > 2 * TE
        assert printed[kind]["transmission_error_m"] == TE


def test_printed_torque_loses_contact_only_in_the_transient_from_rest(study):
    """§8 expects loss of contact at the printed torque. Our model loses contact in the start-up transient only (every
    mesh, 10–30 % of the first period), never in the steady state: the members follow the transmission error (next
    test), so the mesh deflection stays positive. At the rated torque no mesh ever separates."""
    printed, rated = study.numbers["printed"], study.numbers["rated"]
    for kind in MESH_TYPES:
        assert min(printed[kind]["out_of_contact_first_period"]) > 0.05
        assert max(printed[kind]["out_of_contact_steady"]) == 0.0
        assert printed[kind]["min_deflection_steady_m"] > 0.0
        assert max(rated[kind]["out_of_contact_transient"]) == 0.0
    assert printed["last_loss_of_contact_s"] < printed["settled_s"]
    assert rated["last_loss_of_contact_s"] is None


def test_printed_torque_transmission_error_taken_up_by_the_members(study):
    """Why contact holds: at f_m = 17.2 Hz, far below the mesh modes, the planets spin on their pins and the floating
    sun whirls (the five phased f_m errors form a translational pattern, docs/validation.md, §7), so the mesh
    deflection varies by a small fraction of the 22 µm error."""
    printed = study.numbers["printed"]
    assert printed["whirl_at_fm_m"]["planet1_spin_times_base_radius_m"] == pytest.approx(TE, rel=0.2)
    assert printed["whirl_at_fm_m"]["sun_lateral_m"] > TE
    for kind in MESH_TYPES:
        assert printed[kind]["deflection_fm_amplitude_m"] < 0.05 * TE


def test_printed_torque_transient_decays_before_the_steady_state(study):
    """The discard is measured, not guessed: the period-to-period change of the mesh forces falls geometrically (the
    same rate at both torques once contact is regained: the linear dynamics' slowest decay) and stays below 1e-4 of the
    static force before the periods kept as the steady state."""
    for label in ("printed", "rated"):
        n = study.numbers[label]
        assert n["settled_periods"] is not None
        assert n["settled_periods"] + n["steady_periods"] <= printed_torque.PERIODS[True]
        assert 0.5 < n["decay_ratio_per_period"] < 0.9
    assert study.numbers["printed"]["decay_ratio_per_period"] == pytest.approx(
        study.numbers["rated"]["decay_ratio_per_period"], rel=0.05)


def test_printed_torque_dynamic_factor_above_rated_but_not_separating(study):
    """§6.5 expects K_v ≫ 1 at the printed torque against 1.02–1.05 (the paper; our default ≈ 1.01). Ours: K_v rises
    (the error-driven dynamic force is torque-independent, so it weighs more on a small static force) but stays below
    1.1, and the loss-of-contact model equals the linear periodic solution where contact is never lost."""
    printed, rated, linear = (study.numbers[k] for k in ("printed", "rated", "linear_periodic"))
    for kind in MESH_TYPES:
        assert rated[kind]["dynamic_factor"] == pytest.approx(1.01, abs=0.01)
        assert rated[kind]["dynamic_factor"] < printed[kind]["dynamic_factor"] < 1.1
        assert printed[kind]["dynamic_factor"] == pytest.approx(linear["printed"]["dynamic_factor"][kind], abs=1e-3)
        assert rated[kind]["dynamic_factor"] == pytest.approx(linear["rated"]["dynamic_factor"][kind], abs=1e-3)
        assert printed[kind]["dynamic_force_N"] < 0.1 * rated[kind]["dynamic_force_N"]


def test_printed_torque_outputs(study):
    """The study writes its tables, transient, settling record, figure and summary, with its wall time."""
    names = {p.name for p in study.files}
    assert {"printed_torque.csv", "printed_torque_transient.csv", "printed_torque_settling.csv",
            "printed_torque_transient.png", "printed_torque.json", "printed_torque.md"} <= names
    assert "Wall time" in study.summary and study.seconds > 0
