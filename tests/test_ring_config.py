"""The TOML [ring] table: valid tables build the three ring models; bad input names the full key and the rule.

Source: the project's input rule (gearsym/config.py: bad input fails at load time with a message that
names the key and the rule, before anything is compiled); the 5-MW values of the seed paper (Table 1: B = 505 mm, m_n = 23 mm,
91 teeth, β = 5°; Table 4: support stiffnesses).
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from components.ring import FlexibleRing, ReducedRing, RigidRing, lowest_frequencies, ring_from_config, ring_modes
from gearsym import ConfigError

TOML = """
[material]
youngs_modulus = 206e9
poisson_ratio = 0.3
density = 7850.0

[ring]
model = "flexible"
inner_radius = 1.0275
face_width = 0.505
gamma = 1.1
support_transverse = 18e10
support_axial = 6e10
axial_order = 1
radial_order = 1
max_wave = 5
"""


def _table(**changes):
    data = tomllib.loads(TOML)
    for key, value in changes.items():
        if value is None:
            data["ring"].pop(key)
        else:
            data["ring"][key] = value
    return data


def test_ring_config_builds_flexible_rigid_and_reduced_rings():
    """model = flexible/rigid; a cutoff with mesh lines (and basis samples) gives a ReducedRing."""
    flexible = ring_from_config(_table())
    assert isinstance(flexible, FlexibleRing) and flexible.layout.max_wave == 5
    assert flexible.get_parameter("support_transverse").value == 18e10
    assert flexible.get_parameter("youngs_modulus").value == 206e9
    rigid = ring_from_config(_table(model="rigid", axial_order=None, radial_order=None, max_wave=None))
    assert isinstance(rigid, RigidRing) and len(rigid.coordinates) == 6
    reduced = ring_from_config(_table(cutoff=2500.0, mesh_radius=1.0505, mesh_angles_deg=[0, 72, 144, 216, 288],
                                      helix_angle_deg=5.0, samples=[{"gamma": 1.05}, {"gamma": 1.2}]))
    assert isinstance(reduced, ReducedRing)
    corrections = sum(c.tags["correction"] for c in reduced.coordinates)
    assert 0 < corrections <= 3 * 5 * 3  # three directions per line, at three parameter points
    kept = np.sum(np.concatenate([m.frequencies_hz for m in ring_modes(flexible)]) < 2500.0)
    np.testing.assert_allclose(np.sort(reduced.frequencies_hz)[:kept], lowest_frequencies(ring_modes(flexible), kept),
                               rtol=1e-6)


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"gamma": 1.0}, r"ring\.gamma: must be > 1"),
        ({"gamma": 0.9}, r"ring\.gamma: must be > 1"),
        ({"face_width": 0.0}, r"ring\.face_width: must be > 0"),
        ({"face_width": -0.5}, r"ring\.face_width: must be > 0"),
        ({"axial_order": -1}, r"ring\.axial_order: must be ≥ 0"),
        ({"radial_order": -2}, r"ring\.radial_order: must be ≥ 0"),
        ({"max_wave": -1}, r"ring\.max_wave: must be ≥ 0"),
        ({"axial_order": 2.5}, r"ring\.axial_order: must be an integer"),
        ({"support_transverse": -1.0}, r"ring\.support_transverse: must be ≥ 0"),
        ({"support_axial": -6e10}, r"ring\.support_axial: must be ≥ 0"),
        ({"inner_radius": None}, r"ring\.inner_radius: required key is missing"),
        ({"model": "elastic"}, r"ring\.model: must be one of \['flexible', 'rigid'\]"),
        ({"gamma_ratio": 1.1}, r"ring\.gamma_ratio: unknown key"),
        ({"radial_points": 3}, r"ring\.radial_points: must be ≥ 5"),
        ({"cutoff": 10.0}, r"ring\.cutoff: .*below the first mode"),
        ({"cutoff": -5.0}, r"ring\.cutoff: must be > 0"),
        ({"cutoff": 3000.0, "mesh_angles_deg": [0.0]}, r"ring\.mesh_radius: required key is missing"),
        ({"cutoff": 3000.0, "mesh_radius": 0.9, "mesh_angles_deg": [0.0]}, r"ring\.mesh_radius: .*outside the ring"),
        ({"cutoff": 3000.0, "samples": [{"gamma": 0.8}]}, r"ring\.samples\[1\]: parameter ring\.gamma = 0\.8"),
    ],
)
def test_ring_config_bad_input_names_the_key_and_the_rule(changes, message):
    with pytest.raises(ConfigError, match=message):
        ring_from_config(_table(**changes))


def test_ring_config_bad_material_names_the_key():
    data = _table()
    data["material"]["poisson_ratio"] = 0.6
    with pytest.raises(ConfigError, match=r"material\.poisson_ratio: must be in \(−1, 0\.499\]"):
        ring_from_config(data)
