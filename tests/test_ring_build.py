"""The 5-MW ring at the defaults builds and assembles through the kernel; both matrix paths agree.

Source: docs/ring-notes.md, §Pre-integrated parts (the parameter-affine build); the kernel's
quadratic-form path (tests/test_ring_quadratic_form.py checks it against CasADi's hessian). Here the
assembled K̄(p), M(p) of the default 5-MW ring (G = Q = 4, n ≤ 40: 15552 unknowns) evaluated at a
parameter point away from the defaults equal the ring's own numeric block matrices, and are
block-diagonal in the waves. Build time is measured by studies/ring_convergence.py (benchmark_build),
not asserted here (performance is measured by benchmarks, not by timed tests).
"""

from __future__ import annotations

import numpy as np

from components.ring import FlexibleRing
from gearsym import System

VALUES = {"ring.gamma": 1.15, "ring.face_width": 0.45, "ring.youngs_modulus": 2.1e11, "ring.support_transverse": 6e10}


def test_ring_five_mw_defaults_assemble_and_match_the_block_matrices():
    ring = FlexibleRing("ring", inner_radius=1.0275, face_width=0.505)
    assert len(ring.coordinates) == 15552
    system = System()
    system.add(ring)
    model = system.assemble()
    matrices = model.static_matrices(VALUES)
    stiffness, mass = matrices.K.tocsr(), matrices.M.tocsr()
    covered = 0
    for _, rows, m_block, k_block in ring.block_matrices(VALUES):
        np.testing.assert_allclose(stiffness[rows, rows].toarray(), k_block, rtol=0, atol=1e-12 * np.abs(k_block).max())
        np.testing.assert_allclose(mass[rows, rows].toarray(), m_block, rtol=0, atol=1e-12 * np.abs(m_block).max())
        covered += stiffness[rows, rows].nnz
    assert covered == stiffness.nnz  # nothing couples different wave blocks
