"""A free flexible ring has exactly six rigid-body modes, in the right wave blocks; its mass matrix is well conditioned.

Source: rigid-body kinematics of a free body (six zero-frequency modes); docs/ring-notes.md, §Basis (the printed
basis misses the linear functions that rotation and tilt need, giving three spurious modes at 1.1–1.9 Hz; the linear term with a constant orthonormalisation makes them exact, cond(M) ≈ 1).
Where the modes live: n = 0 cos — axial translation; n = 0 sin — rotation about the axis; n = 1, both
families — the two transverse translations and the two tilts.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from components.ring import FlexibleRing
from gearsym import System, modal_analysis

FIVE_MW = {"inner_radius": 1.0275, "face_width": 0.505, "gamma": 1.1}


def test_ring_free_has_six_exact_rigid_body_modes():
    """Zero springs: six eigenvalues below 1e-6 of the first elastic ω², one each in n = 0 cos/sin, two in each n = 1 family."""
    ring = FlexibleRing("ring", **FIVE_MW, axial_order=3, radial_order=3, max_wave=3,
                        support_transverse=0.0, support_axial=0.0)
    system = System()
    system.add(ring)
    model = system.assemble()
    modes = modal_analysis(model, count=12)
    first_elastic = modes.eigenvalues[6]
    assert np.all(np.abs(modes.eigenvalues[:6]) < 1e-6 * first_elastic)
    assert modes.eigenvalues[6] > 1e3 * np.abs(modes.eigenvalues[:6]).max()
    assert modes.rigid_body_count == 6
    where = Counter()
    for k in range(6):
        tags = model.coordinates[int(np.argmax(np.abs(modes.shapes[:, k])))].tags
        where[(tags["wave"], tags["family"])] += 1
    assert where == {(0, "cos"): 1, (0, "sin"): 1, (1, "cos"): 2, (1, "sin"): 2}


def test_ring_mass_matrix_is_well_conditioned():
    """Every wave block of the 5-MW ring (default orders) has cond(M) < 1.5: the bases are orthonormal."""
    ring = FlexibleRing("ring", **FIVE_MW, max_wave=2)
    conditions = [np.linalg.cond(mass) for _, _, mass, _ in ring.block_matrices()]
    assert max(conditions) < 1.5
