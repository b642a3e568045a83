"""The end springs: distributed densities against the total support stiffnesses of seed Table 4; the rigid ring.

Source: seed paper eq. (4) (springs at x = 0 and x = B) and Table 4 (total transverse / axial support
stiffness); docs/derivations.md, §End springs: with equal densities k on both faces a rigid translation δ stores
½δ² · 2kA, A = π(R1² − R0²), so K_t = 2 k_t A and K_a = 2 k_x A. Integrating the same springs over a
rigid rotation gives κ_z = K_t(R0² + R1²)/2 about the axis and κ_x = κ_y = K_a(R0² + R1²)/4 + K_t B²/4
about a diameter through the centre. Mass and inertia of the annulus: m = ρπ(R1² − R0²)B,
I_zz = m(R0² + R1²)/2, I_xx = m[(R0² + R1²)/4 + B²/12] (e.g. Meriam & Kraige, *Engineering Mechanics:
Dynamics*, Appendix D). The rigid ring is the flexible ring with E → ∞.
"""

from __future__ import annotations

import numpy as np
import pytest

from components.ring import FlexibleRing, RigidRing, lowest_frequencies, ring_modes
from gearsym import System, modal_analysis

R0, GAMMA, WIDTH, KT, KA, RHO = 1.0275, 1.1, 0.505, 18e10, 6e10, 7850.0


def _rigid_ritz_vectors(ring: FlexibleRing, values: dict | None = None) -> tuple[np.ndarray, float]:
    """Ritz coordinates of the six unit rigid motions (x, y, z translations; rotations about x, y, z), and the fit residual.

    Least squares on a grid of points: the Ritz coordinates of a rotation depend on h (t = r̄/h), so the
    fit is made at the parameter ``values`` of the check.
    """
    h = ring.thickness(values)
    x, theta, rbar = np.meshgrid(np.linspace(0, WIDTH, 9), np.linspace(0, 2 * np.pi, 13)[:-1], np.linspace(0, h, 8))
    x, theta, rbar = x.ravel(), theta.ravel(), rbar.ravel()
    operators = ring.operator(["u_r", "u_theta", "u_x"], x, theta, rbar, values)
    design = np.vstack([operators["u_r"], operators["u_theta"], operators["u_x"]])
    r = R0 + rbar
    arm = np.stack([r * np.cos(theta), r * np.sin(theta), x - WIDTH / 2])
    e_r = np.stack([np.cos(theta), np.sin(theta), 0 * theta])
    e_t = np.stack([-np.sin(theta), np.cos(theta), 0 * theta])
    columns, worst = [], 0.0
    for k in range(6):
        unit = np.zeros(3)
        unit[k % 3] = 1.0
        field = unit[:, None] * np.ones_like(theta) if k < 3 else np.cross(unit, arm.T).T
        target = np.concatenate([np.sum(field * e_r, 0), np.sum(field * e_t, 0), field[2]])
        solution, *_ = np.linalg.lstsq(design, target, rcond=None)
        worst = max(worst, np.abs(design @ solution - target).max())
        columns.append(solution)
    return np.array(columns).T, worst


@pytest.fixture(scope="module")
def small_ring():
    ring = FlexibleRing("ring", inner_radius=R0, gamma=GAMMA, face_width=WIDTH, axial_order=1, radial_order=1,
                        max_wave=1, support_transverse=KT, support_axial=KA)
    system = System()
    system.add(ring)
    return ring, system.assemble()


@pytest.mark.parametrize("gamma", [GAMMA, 1.3])
def test_ring_rigid_motions_on_end_springs_give_the_total_support_stiffness(small_ring, gamma):
    """q_rigidᵀ K q_rigid = K_t, K_t, K_a, κ_x, κ_y, κ_z (to 1e-10), at the default γ and at γ = 1.3 (A changes)."""
    ring, model = small_ring
    values = {"ring.gamma": gamma}
    rigid, residual = _rigid_ritz_vectors(ring, values)
    assert residual < 1e-12  # rigid motions are exactly representable
    stiffness = model.static_matrices(values).K.toarray()
    r1 = R0 * gamma
    sum_squares = R0**2 + r1**2
    tilt = KA * sum_squares / 4 + KT * WIDTH**2 / 4
    expected = np.diag([KT, KT, KA, tilt, tilt, KT * sum_squares / 2])
    measured = rigid.T @ stiffness @ rigid
    np.testing.assert_allclose(measured, expected, rtol=0, atol=1e-10 * KT * sum_squares)


def test_ring_rigid_motions_carry_the_mass_and_inertia_of_the_annulus(small_ring):
    """q_rigidᵀ M q_rigid = diag(m, m, m, I_xx, I_yy, I_zz) of the annulus (to 1e-10)."""
    ring, model = small_ring
    rigid, _ = _rigid_ritz_vectors(ring)
    mass = model.static_matrices().M.toarray()
    m = RHO * np.pi * R0**2 * (GAMMA**2 - 1) * WIDTH
    sum_squares = R0**2 * (1 + GAMMA**2)
    tilt = m * (sum_squares / 4 + WIDTH**2 / 12)
    expected = np.diag([m, m, m, tilt, tilt, m * sum_squares / 2])
    np.testing.assert_allclose(rigid.T @ mass @ rigid, expected, rtol=0, atol=1e-10 * expected.max())


def test_ring_rigid_ring_is_the_flexible_ring_with_infinite_modulus():
    """RigidRing's six frequencies equal the six lowest of a flexible ring with E = 2.06e17 Pa (to 1e-6)."""
    rigid = RigidRing("ring", inner_radius=R0, gamma=GAMMA, face_width=WIDTH, support_transverse=KT, support_axial=KA)
    system = System()
    system.add(rigid)
    rigid_hz = modal_analysis(system.assemble()).frequencies_hz
    stiff = FlexibleRing("ring", inner_radius=R0, gamma=GAMMA, face_width=WIDTH, axial_order=1, radial_order=1,
                         max_wave=1, support_transverse=KT, support_axial=KA,
                         material={"youngs_modulus": 206e15, "poisson_ratio": 0.3, "density": RHO})
    np.testing.assert_allclose(lowest_frequencies(ring_modes(stiff), 6), np.sort(rigid_hz), rtol=1e-6)
