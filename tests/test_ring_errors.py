"""Bad input to the ring components raises ModelError naming the quantity and the rule.

Source: gearsym/config.py and gearsym/errors.py (every error names the object and the rule). The
the list of rules: R1 ≤ R0, non-positive width, negative G, Q, n_max or stiffness, a point outside the ring
(tests/test_ring_ports.py), a cutoff below the first mode (tests/test_ring_reduction.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from components.ring import FlexibleRing, RigidRing, RingSite, SurfaceTraction
from gearsym import ModelError

GOOD = {"inner_radius": 1.0275, "face_width": 0.505, "axial_order": 1, "radial_order": 1, "max_wave": 1}


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"gamma": 1.0}, r"ring\.gamma = 1 1 breaks the rule ring\.gamma > 1"),
        ({"gamma": 0.95}, r"ring\.gamma = 0\.95 1 breaks the rule ring\.gamma > 1"),
        ({"face_width": 0.0}, r"ring\.face_width = 0 m breaks the rule ring\.face_width > 0"),
        ({"face_width": -0.1}, r"ring\.face_width = -0\.1 m breaks the rule"),
        ({"axial_order": -1}, r"order of an improved Fourier set must be an integer ≥ 0"),
        ({"radial_order": -3}, r"order of an improved Fourier set must be an integer ≥ 0"),
        ({"max_wave": -1}, r"n_max must be an integer ≥ 0"),
        ({"max_wave": 2.0}, r"n_max must be an integer ≥ 0"),
        ({"support_transverse": -1.0}, r"ring\.support_transverse = -1 N/m breaks the rule ring\.support_transverse ≥ 0"),
        ({"support_axial": -2e10}, r"ring\.support_axial = -2e\+10 N/m breaks the rule"),
        ({"inner_radius": 0.0}, r"bore radius R0 = 0\.0 m must be a finite number > 0"),
        ({"axial_points": 4}, r"axial_points = 4 must be an integer ≥ 5"),
        ({"material": {"youngs_modulus": 2e11, "density": 7850.0}}, r"missing \['poisson_ratio'\]"),
    ],
)
def test_ring_flexible_bad_input(changes, message):
    with pytest.raises(ModelError, match=message):
        FlexibleRing("ring", **{**GOOD, **changes})


def test_ring_rigid_bad_input():
    with pytest.raises(ModelError, match=r"ring\.gamma = 1 1 breaks the rule ring\.gamma > 1"):
        RigidRing("ring", inner_radius=1.0, face_width=0.5, gamma=1.0)
    with pytest.raises(ModelError, match=r"ring\.support_axial = -1 N/m breaks the rule"):
        RigidRing("ring", inner_radius=1.0, face_width=0.5, support_axial=-1.0)


def test_ring_bad_places_quantities_and_loads():
    ring = FlexibleRing("ring", **GOOD)
    with pytest.raises(ModelError, match="give exactly one of rbar"):
        ring.port(0.1, 0.0, rbar=0.01, radius=1.05)
    with pytest.raises(ModelError, match="patch width arc = -0.1 rad must be ≥ 0"):
        RingSite((0.0, 0.0), 0.01, (0.5, 0.0), -0.1)
    with pytest.raises(ModelError, match="finite numbers"):
        RingSite((np.nan, 0.0), 0.01)
    with pytest.raises(ModelError, match="unknown quantities"):
        ring.operator(["sigma_vm"], 0.1, 0.0, 0.01)
    with pytest.raises(ModelError, match="outside the ring"):
        ring.operator(["u_r"], [0.1, 0.6], 0.0, 0.01)
    with pytest.raises(ModelError, match="must be a patch"):
        SurfaceTraction("p", ring, ring.contact_line(0.0, radius=1.0505), (1e6, 0.0, 0.0))
    with pytest.raises(ModelError, match="unknown ring parameter"):
        ring.values({"ring.gama": 1.2})
