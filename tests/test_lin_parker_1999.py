"""Lin & Parker (1999) planar planetary example, assembled from the component library.

Source: J. Lin, R. G. Parker, "Analytical characterization of the unique properties of planetary gear
free vibration", J. Vib. Acoust. 121(3):316–321, 1999, Table 1 (parameters) and the natural
frequencies as transcribed in gfsReboucas/Drivetrain-python tests/test_lin_parker_1999.py
(docs/validation.md, §1). The same model is also written in Python (:func:`lin_parker_in_python`).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.planetary import (CarrierSpec, LumpedRingSpec, MeshSpec, PlanetBearingSpec, PlanetSpec, StageInfo,
                                  StageSpec, SunSpec, SupportSpec, load)
from components.planetary.mode_types import classify_modes

ROTATIONAL = [0.0, 1475.7, 1930.3, 2658.3, 7462.8, 11775.3]
TABLE = {
    3: {"rotational": [0.0, 1475.7, 1930.3, 2658.3, 7462.8, 11775.3],
        "translational": [743.2, 1102.4, 1896.0, 2276.4, 6986.3, 9647.9],
        "planet": []},
    4: {"rotational": [0.0, 1536.6, 1970.6, 2625.7, 7773.6, 13071.1],
        "translational": [727.0, 1091.0, 1892.8, 2342.5, 7189.9, 10437.6],
        "planet": [1808.2, 5963.8, 6981.7]},
    5: {"rotational": [0.0, 1567.4, 2006.1, 2614.8, 8065.4, 14253.1],
        "translational": [710.0, 1072.0, 1888.1, 2425.3, 7382.4, 11172.3],
        "planet": [1808.2, 5963.8, 6981.7]},
}


def _by_type(result) -> dict[str, list[float]]:
    """Distinct frequencies per type (a repeated frequency listed once), the rigid mode as rotational 0 Hz."""
    out: dict[str, list[float]] = {"rotational": [], "translational": [], "planet": []}
    seen: set[tuple[str, float]] = set()
    for t in result.types:
        kind = "rotational" if t.type == "rigid-body" else t.type
        key = (kind, round(t.frequency_hz, 3))
        if key not in seen:
            seen.add(key)
            out[kind].append(t.frequency_hz)
    return out


@pytest.mark.parametrize("planets", [3, 4, 5])
def test_lin_parker_1999_frequencies(lin_parker_config, planets):
    """Every natural frequency within 0.1 % of LP99's table (the 0 Hz mode: the free sun/carrier rotation)."""
    result = load(lin_parker_config, {"stage.planets": planets}).modes()
    assert result.coordinates == 3 * (planets + 3)
    found = _by_type(result)
    for kind, expected in TABLE[planets].items():
        assert len(found[kind]) == len(expected), (kind, found[kind])
        for f, ref in zip(sorted(found[kind]), expected):
            if ref == 0.0:
                assert f == 0.0
            else:
                assert abs(f - ref) / ref < 1e-3, (kind, f, ref)


@pytest.mark.parametrize("planets", [3, 4, 5])
def test_lin_parker_1999_multiplicities(lin_parker_config, planets):
    """Rotational modes are simple, translational double, planet modes of multiplicity N − 3 (LP99 theorems)."""
    result = load(lin_parker_config, {"stage.planets": planets}).modes()
    counts = {"rigid-body": 0, "rotational": 0, "translational": 0, "planet": 0}
    for t in result.types:
        counts[t.type] += 1
        expected = {"rigid-body": 1, "rotational": 1, "translational": 2, "planet": planets - 3}[t.type]
        assert t.multiplicity == expected, t
    assert counts == {"rigid-body": 1, "rotational": 5, "translational": 12, "planet": 3 * (planets - 3)}


def test_planet_modes_do_not_depend_on_planet_count(lin_parker_config):
    """Only the planets move in planet modes, so their frequencies are the same for N = 4 and 5 (LP99)."""
    four = sorted({round(t.frequency_hz, 6) for t in load(lin_parker_config, {"stage.planets": 4}).modes().types if t.type == "planet"})
    five = sorted({round(t.frequency_hz, 6) for t in load(lin_parker_config, {"stage.planets": 5}).modes().types if t.type == "planet"})
    np.testing.assert_allclose(four, five, rtol=1e-9)


def test_mode_shapes_are_mass_normalised(lin_parker_config):
    """φᵀ M φ = I and φᵀ K̄ φ = diag(ω²) for the computed shapes."""
    model = load(lin_parker_config, {"stage.planets": 4})
    result = model.modes()
    matrices = model.model.static_matrices()
    phi = result.modes.shapes
    np.testing.assert_allclose(phi.T @ (matrices.M @ phi), np.eye(phi.shape[1]), atol=1e-10)
    np.testing.assert_allclose(phi.T @ (matrices.K @ phi), np.diag(result.modes.eigenvalues), atol=1e-6 * result.modes.eigenvalues.max())


def test_strain_energy_shares_sum_to_one(lin_parker_config):
    """The per-element strain-energy shares of every elastic mode sum to 1; planet modes store none in the central supports."""
    result = load(lin_parker_config, {"stage.planets": 5}).modes()
    share = result.modes.strain_energy_share
    elastic = ~result.modes.rigid
    np.testing.assert_allclose(share[elastic].sum(axis=1), 1.0, atol=1e-10)
    groups, by_group = result.modes.group_share()
    for t in result.types:
        if t.type == "planet":
            assert by_group[t.index, groups.index("supports")] < 1e-10


@pytest.mark.parametrize("planets", [3, 4, 5])
def test_rigid_body_mode_has_no_energy_shares(lin_parker_config, planets):
    """LP99's free rotation of the sun and carrier (0 Hz) stores no strain energy: its rows of both share arrays
    and of the group shares are NaN (with 4 planets they were once 3.0 and −2.0, ratios of round-off), while the
    elastic modes' shares stay finite and sum to 1."""
    modes = load(lin_parker_config, {"stage.planets": planets}).modes().modes
    assert modes.rigid_body_count == 1 and modes.rigid[0]
    for which, share in (("strain", modes.strain_energy_share), ("kinetic", modes.kinetic_energy_share)):
        assert np.all(np.isnan(share[modes.rigid]))
        assert np.all(np.isfinite(share[~modes.rigid]))
        np.testing.assert_allclose(share[~modes.rigid].sum(axis=1), 1.0, atol=1e-10)
        _, by_group = modes.group_share(which)
        assert np.all(np.isnan(by_group[modes.rigid])) and np.all(np.isfinite(by_group[~modes.rigid]))
        np.testing.assert_allclose(by_group[~modes.rigid].sum(axis=1), 1.0, atol=1e-10)


def test_classification_tolerance_rejects_a_perturbed_system(lin_parker_config):
    """Unequal planet masses break the symmetry: some modes are then no longer of a pure type (the classifier can say so)."""
    model = load(lin_parker_config, {"stage.planets": 4})
    values = {"planet1.mass": 0.9}
    from gearsym import modal_analysis

    perturbed = modal_analysis(model.model, values)
    types = classify_modes(model.model, perturbed, model.stage.central_members)
    assert any(t.type == "mixed" for t in types)


def lin_parker_in_python(planets: int = 3) -> StageSpec:
    """LP99 Table 1 written in Python: inertias (I/r²)·r² [kg·m²], torsional stiffnesses k_u·r² [N·m/rad]."""
    mesh = MeshSpec(stiffness=5e8, pressure_angle=math.radians(24.6))
    return StageSpec(
        stage=StageInfo(name="Lin & Parker (1999) example", model="planar", planets=planets),
        sun=SunSpec(mass=0.4, polar_inertia=0.39 * 0.0387**2, base_radius=0.0387, support=SupportSpec(lateral=1e8)),
        ring=LumpedRingSpec(mass=2.35, polar_inertia=3.0 * 0.1375**2, base_radius=0.1375,
                            support=SupportSpec(lateral=1e8, torsional=1e9 * 0.1375**2)),
        carrier=CarrierSpec(mass=5.43, polar_inertia=6.29 * 0.0884**2, radius=0.0884, support=SupportSpec(lateral=1e8)),
        planet=PlanetSpec(mass=0.66, polar_inertia=0.61 * 0.05015**2, base_radius=0.05015,
                          bearing=PlanetBearingSpec(radial=1e8, tangential=1e8)),
        sun_planet=mesh,
        ring_planet=mesh,
    )


@pytest.mark.parametrize("planets", [3, 4, 5])
def test_lin_parker_1999_written_in_python(lin_parker_config, planets):
    """The same model written in Python reproduces LP99's table (0.1 %), and equals the TOML one to 1e-12."""
    python = load(lin_parker_in_python(planets)).modes()
    found = _by_type(python)
    for kind, expected in TABLE[planets].items():
        assert len(found[kind]) == len(expected), (kind, found[kind])
        for f, ref in zip(sorted(found[kind]), expected):
            assert f == 0.0 if ref == 0.0 else abs(f - ref) / ref < 1e-3, (kind, f, ref)
    toml = load(lin_parker_config, {"stage.planets": planets}).modes()
    np.testing.assert_allclose(python.frequencies_hz, toml.frequencies_hz, rtol=1e-12, atol=1e-9)
    assert [t.type for t in python.types] == [t.type for t in toml.types]
