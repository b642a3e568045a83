"""The paper-reading configuration: the default 5-MW stage with exactly the four departures, and what n = 1 implies.

Source: the seed paper's eq. (6) (one wave, u = U cos θ, v = V sin θ, w = W cos θ), eq. (4) (the end springs over
dθ dr̄), eq. (9) (the mesh at the pitch-line midpoint) and §4 (48,800 N·m); components/planetary/configs/
five_mw_paper_reading.toml documents each. A pattern of equal loads at N equally spaced planets has no n = 1 component
(Σ cos ψ_i = Σ sin ψ_i = 0 for N ≥ 2), so under the error-free static load the single-wave ring is not deformed at all,
while the default ring (n = 0 … 40) is. The static ring–planet force at 48,800 N·m is 7.80 kN (docs/paper-gaps.md, §1).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import components.planetary as planetary
from components.planetary.api import read_spec
from gearsym.static import static_equilibrium
from studies.paper_variants import DEFAULT_CONFIG, DEPARTURES, PAPER_CONFIG, variant, variants


def test_paper_reading_is_the_default_with_the_four_departures():
    """five_mw_paper_reading's spec equals five_mw's with the study's build overrides and the printed torque (name
    aside) — but for the ring's reduction, which is numerics, not a reading of the paper: the default reduces its ring
    over the design box at 800 Hz, the single-wave ring (cheap to rebuild per γ) is reduced at its point at 2000 Hz."""
    paper = variant("paper")
    expected, _ = read_spec(DEFAULT_CONFIG, {**paper.overrides(), "operating.carrier_torque": paper.values[
        "operating.carrier_torque"]})
    spec, _ = read_spec(PAPER_CONFIG)
    assert (spec.ring.cutoff, spec.ring.design, spec.ring.basis_tolerance) == (2000.0, None, None)
    assert expected.ring.design is not None
    reduction = {"cutoff": spec.ring.cutoff, "design": None, "basis_tolerance": None}
    expected = replace(expected, ring=replace(expected.ring, **reduction))
    assert replace(spec, stage=replace(spec.stage, name=expected.stage.name)) == expected
    assert spec.stage.name != expected.stage.name


def test_variants_are_the_default_the_paper_and_every_one_departure_step():
    names = [v.name for v in variants()]
    assert names[:2] == ["default", "default + waves"] and "paper" in names and len(names) == 2 + 2 * len(DEPARTURES)
    assert variant("paper − torque").values == {} and variant("default + torque").overrides() == {}
    with pytest.raises(ValueError, match="unknown variant"):
        variant("paper + waves")


@pytest.fixture(scope="module")
def paper_model():
    return planetary.load(PAPER_CONFIG)


def test_single_wave_ring_carries_no_part_of_the_balanced_static_load(paper_model):
    """Error-free statics of the paper reading: the ring's coordinates vanish (to 1e-9 of the planets' motion)."""
    stage, model = paper_model.stage, paper_model.model
    cleared = {name: 0.0 for name in stage.error_parameters}
    static = static_equilibrium(model, cleared)
    names = static.coordinate_names
    ring = np.array([static.displacement[names.index(c.name)] for c in stage.ring.coordinates])
    planet = np.array([static.displacement[names.index(c.name)] for c in stage.planets[0].coordinates])
    assert np.abs(planet).max() > 0
    assert np.abs(ring).max() < 1e-9 * np.abs(planet).max()
    forces = [static.force(mesh.name) for mesh in stage.ring_meshes]
    np.testing.assert_allclose(forces, forces[0], rtol=1e-9)
    assert forces[0] == pytest.approx(7803.6, rel=1e-4)


def test_paper_reading_ring_is_one_wave_on_the_printed_measure_corrected_at_the_points(paper_model):
    ring = paper_model.stage.ring
    assert [(b.wave, b.family) for b in ring.layout.blocks] == [(1, "cos")]
    assert {p.name: p.unit for p in ring.parameters}["ring.support_transverse"] == "N/m^2"
    assert {c.tags["wave"] for c in ring.coordinates if not c.tags["correction"]} == {1}
    assert paper_model.spec.ring_planet.contact == "point"
