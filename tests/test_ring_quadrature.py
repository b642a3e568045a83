"""The quadrature rule of the ring's energy integrals is sufficient: two more points change nothing.

Rule (components/ring/energy.py): Gauss–Legendre with 2(G + 4) + 8 points in ζ = x/B and 2(Q + 4) + 8
in t = r̄/h, one rule for every integral in each direction. Measured (docs/ring-notes.md, §Quadrature, G = Q = 4): 5.6e-8 at 14
points, 1.2e-10 at 16, rounding level from 18. Check: at the 5-MW defaults, two
more points in both directions change every natural frequency of every wave block by < 1e-8. The rule
depends on G and Q only (defaults 4, 4); n_max is 20 here to keep the test short — every block uses the
same integrals, n enters only as exact factors.
"""

from __future__ import annotations

import numpy as np

from components.ring import FlexibleRing, ring_modes

FIVE_MW = {"inner_radius": 1.0275, "face_width": 0.505, "gamma": 1.1}


def test_ring_two_more_quadrature_points_change_frequencies_below_1e_8():
    """All frequencies of the 5-MW ring (default G = Q = 4, n ≤ 20) with the default rule and two more points."""
    ring = FlexibleRing("ring", **FIVE_MW, max_wave=20)
    finer = FlexibleRing("ring", **FIVE_MW, max_wave=20, axial_points=ring.axial_points + 2,
                         radial_points=ring.radial_points + 2)
    base = np.concatenate([m.frequencies_hz for m in ring_modes(ring)])
    more = np.concatenate([m.frequencies_hz for m in ring_modes(finer)])
    assert base.size == more.size == ring.layout.size
    assert np.max(np.abs(more / base - 1)) < 1e-8
