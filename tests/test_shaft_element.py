"""The Timoshenko shaft element: kernel-derived matrices against closed forms, kinematics, damping.

The kernel differentiates the element's energies (Lagrange, CasADi Hessians); these tests compare the
result with the closed-form matrices — mass="consistent": docs/validation.md, §5.1; mass="blended":
(1 − α) M_consistent + α M_nodal, components/shaft/timoshenko.py — and with rigid-body
mechanics.
"""

from __future__ import annotations

import numpy as np
import pytest

from components.rigid_body import RigidBody
from components.shaft import ShaftMaterial, ShaftSegment, TimoshenkoShaft
from components.shaft import section
from components.shaft.timoshenko import BLENDED_BAR_POINTS, bending_shape_functions, rotary_blending_weight
from gearsym import System, ca

E, NU, RHO = 206e9, 0.3, 7850.0
G = E / (2 * (1 + NU))
STEEL = ShaftMaterial(E, NU, RHO)
# node coordinate order (x, y, z, θx, θy, θz); two nodes → 12 coordinates
XZ = [0, 4, 6, 10]            # (x_a, θy_a, x_b, θy_b): w = x, ψ = θy
YZ = [1, 3, 7, 9]             # (y_a, θx_a, y_b, θx_b): w = y, ψ = −θx
YZ_SIGN = np.diag([1.0, -1.0, 1.0, -1.0])


def _one_element(length, outer, inner, **options):
    shaft = TimoshenkoShaft("e", [ShaftSegment(length, outer, inner, 1)], STEEL, **options)
    system = System()
    system.add(shaft)
    return shaft, system.assemble([]).matrices()


def _symmetric(upper):
    upper = np.asarray(upper, dtype=float)
    return np.triu(upper) + np.triu(upper, 1).T


def friedman_kosmatka(length, outer, inner, kappa, rotary=True, parts=False):
    """Closed-form stiffness and consistent mass (translational + rotary), docs/validation.md, §5.1.

    ``parts``: return (K, translational mass, rotary mass, Φ) instead of (K, mass, Φ).
    """
    L = length
    A, I = section.area(outer, inner), section.second_moment_of_area(outer, inner)
    P = 0.0 if kappa is None else 12 * E * I / (kappa * G * A * L**2)
    K = E * I / ((1 + P) * L**3) * np.array([
        [12, 6 * L, -12, 6 * L],
        [6 * L, (4 + P) * L**2, -6 * L, (2 - P) * L**2],
        [-12, -6 * L, 12, -6 * L],
        [6 * L, (2 - P) * L**2, -6 * L, (4 + P) * L**2],
    ])
    m11, m13 = 78 + 147 * P + 70 * P**2, 27 + 63 * P + 35 * P**2
    m12, m14 = (44 + 77 * P + 35 * P**2) * L / 4, -(26 + 63 * P + 35 * P**2) * L / 4
    m22, m24 = (8 + 14 * P + 7 * P**2) * L**2 / 4, -(6 + 14 * P + 7 * P**2) * L**2 / 4
    translational = RHO * A * L / (210 * (1 + P) ** 2) * _symmetric(
        [[m11, m12, m13, m14], [0, m22, -m14, m24], [0, 0, m11, -m12], [0, 0, 0, m22]]
    )
    r12, r22, r24 = (3 - 15 * P) * L, (4 + 5 * P + 10 * P**2) * L**2, (-1 - 5 * P + 5 * P**2) * L**2
    rotary_part = RHO * I / (30 * (1 + P) ** 2 * L) * _symmetric(
        [[36, r12, -36, r12], [0, r22, -r12, r24], [0, 0, 36, -r12], [0, 0, 0, r22]]
    )
    if parts:
        return K, translational, rotary_part, P
    return K, translational + (rotary_part if rotary else 0.0), P


def blended_mass(length, outer, inner, kappa, rotary=True):
    """Closed form of the blended bending mass: ½ M_t + ½ diag(ρAL/2, 0, ρAL/2, 0)
    + (1 − α_r) M_r + α_r diag(0, ρIL/2, 0, ρIL/2), α_r = √Φ/(√Φ + √(1 + Φ)) (components/shaft/timoshenko.py)."""
    _, Mt, Mr, P = friedman_kosmatka(length, outer, inner, kappa, parts=True)
    A, I = section.area(outer, inner), section.second_moment_of_area(outer, inner)
    alpha_r = 0.0 if P == 0 else np.sqrt(P) / (np.sqrt(P) + np.sqrt(1 + P))
    mass = 0.5 * Mt + 0.5 * np.diag([RHO * A * length / 2, 0.0, RHO * A * length / 2, 0.0])
    if rotary:
        mass = mass + (1 - alpha_r) * Mr + alpha_r * np.diag([0.0, RHO * I * length / 2, 0.0, RHO * I * length / 2])
    return mass


def _relative(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


@pytest.mark.parametrize(
    "length, outer, inner, rule",
    [
        (0.3, 0.2, 0.1, "hutchinson"),   # deep hollow element, Φ ≈ 1.65
        (0.3, 0.2, 0.1, "cowper"),
        (1.0, 0.05, 0.0, "hutchinson"),  # slender solid element, Φ ≈ 0.006
        (0.3, 0.2, 0.1, None),           # rigid in shear: Φ = 0, Hermite cubic
    ],
)
def test_kernel_element_matrices_equal_friedman_kosmatka_1993(length, outer, inner, rule):
    """mass="consistent": kernel Hessians of the element energies = Friedman & Kosmatka (1993) closed forms
    (docs/validation.md, §5.1).

    Bending in both planes (the y–z plane with ψ = −θx), bar EA/L, torsion GJ/L and their consistent
    masses ρAL/6·[2 1; 1 2], ρJL/6·[2 1; 1 2]; tolerance 1e-10 relative.
    """
    _, mats = _one_element(length, outer, inner, shear_coefficient=rule, mass="consistent")
    K, M = mats.K.toarray(), mats.M.toarray()
    kappa = None if rule is None else section.shear_coefficient(rule, NU, outer, inner)
    K_fk, M_fk, phi = friedman_kosmatka(length, outer, inner, kappa)
    if rule is not None:
        assert phi > 0
    assert _relative(K[np.ix_(XZ, XZ)], K_fk) < 1e-10
    assert _relative(YZ_SIGN @ K[np.ix_(YZ, YZ)] @ YZ_SIGN, K_fk) < 1e-10
    assert _relative(M[np.ix_(XZ, XZ)], M_fk) < 1e-10
    assert _relative(YZ_SIGN @ M[np.ix_(YZ, YZ)] @ YZ_SIGN, M_fk) < 1e-10
    A, J = section.area(outer, inner), section.polar_moment_of_area(outer, inner)
    bar = np.array([[1.0, -1.0], [-1.0, 1.0]])
    mass = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6
    for index, stiffness, inertia in (([2, 8], E * A, RHO * A), ([5, 11], G * J, RHO * J)):
        assert _relative(K[np.ix_(index, index)], stiffness / length * bar) < 1e-10
        assert _relative(M[np.ix_(index, index)], inertia * length * mass) < 1e-10
    # nothing else couples: bending planes, bar and torsion are independent in a straight shaft
    blocks = np.zeros((12, 12), dtype=bool)
    for index in (XZ, YZ, [2, 8], [5, 11]):
        blocks[np.ix_(index, index)] = True
    assert np.abs(K[~blocks]).max() == 0 and np.abs(M[~blocks]).max() == 0


@pytest.mark.parametrize(
    "length, outer, inner, rule",
    [
        (0.3, 0.2, 0.1, "hutchinson"),   # deep hollow element, Φ ≈ 1.65, α_r ≈ 0.40
        (0.3, 0.2, 0.1, "cowper"),
        (1.0, 0.05, 0.0, "hutchinson"),  # slender solid element, Φ ≈ 0.006, α_r ≈ 0.07
        (0.3, 0.2, 0.1, None),           # rigid in shear: Φ = 0, α_r = 0
    ],
)
def test_kernel_blended_mass_equals_its_closed_form(length, outer, inner, rule):
    """mass="blended": the kernel's M = ½ (consistent + nodal) for the translational terms,
    (1 − α_r) consistent + α_r nodal for the rotary ones (:func:`blended_mass`), both planes; bar and torsion
    ρAL/12·[5 1; 1 5], ρJL/12·[5 1; 1 5] (the average of consistent and lumped, Marfurt 1984); the stiffness
    is unchanged (Friedman–Kosmatka); 1e-10 relative."""
    _, mats = _one_element(length, outer, inner, shear_coefficient=rule, mass="blended")
    K, M = mats.K.toarray(), mats.M.toarray()
    kappa = None if rule is None else section.shear_coefficient(rule, NU, outer, inner)
    K_fk, _, _ = friedman_kosmatka(length, outer, inner, kappa)
    M_blended = blended_mass(length, outer, inner, kappa)
    assert _relative(K[np.ix_(XZ, XZ)], K_fk) < 1e-10
    assert _relative(M[np.ix_(XZ, XZ)], M_blended) < 1e-10
    assert _relative(YZ_SIGN @ M[np.ix_(YZ, YZ)] @ YZ_SIGN, M_blended) < 1e-10
    A, J = section.area(outer, inner), section.polar_moment_of_area(outer, inner)
    averaged = np.array([[5.0, 1.0], [1.0, 5.0]]) / 12
    for index, inertia in (([2, 8], RHO * A), ([5, 11], RHO * J)):
        assert _relative(M[np.ix_(index, index)], inertia * length * averaged) < 1e-10
    blocks = np.zeros((12, 12), dtype=bool)
    for index in (XZ, YZ, [2, 8], [5, 11]):
        blocks[np.ix_(index, index)] = True
    assert np.abs(M[~blocks]).max() == 0


def test_blended_bar_rule_is_the_average_of_consistent_and_lumped():
    """The two-point rule ξ = ½ (1 ± √(2/3)), weights ½, applied to the linear shape functions gives
    ∫NᵢNⱼ = [5 1; 1 5]/12 = ½ ([2 1; 1 2]/6 + [1 0; 0 1]/2) (Ainsworth & Wajid 2010 for p = 1)."""
    rule = sum(np.array([[(1 - x) ** 2, (1 - x) * x], [x * (1 - x), x**2]]) / 2 for x in BLENDED_BAR_POINTS)
    consistent, lumped = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6, np.eye(2) / 2
    assert np.allclose(rule, (consistent + lumped) / 2, rtol=0, atol=1e-15)
    assert np.allclose(rule, np.array([[5.0, 1.0], [1.0, 5.0]]) / 12, rtol=0, atol=1e-15)


@pytest.mark.parametrize("phi", [1e-4, 0.27, 1.65, 26.8, 1e4])
def test_rotary_blending_weight_is_the_root_of_its_dispersion_condition(phi):
    """α_r solves α² + 2Φα − Φ = 0 (the R²θ⁶ dispersion term cancels, components/shaft/timoshenko.py), lies in
    [0, ½), tends to ½ − 1/(8Φ) for large Φ; 0 at Φ = 0; the SX form equals the float form."""
    alpha = rotary_blending_weight(phi)
    assert abs(alpha**2 + 2 * phi * alpha - phi) < 1e-12 * max(1.0, phi)
    assert 0 < alpha < 0.5
    if phi > 100:
        assert alpha == pytest.approx(0.5 - 1 / (8 * phi), rel=1e-6)
    symbol = ca.SX.sym("phi")
    assert float(ca.Function("a", [symbol], [rotary_blending_weight(symbol)])(phi)) == pytest.approx(alpha, rel=1e-14)
    assert rotary_blending_weight(0.0) == 0.0


@pytest.mark.parametrize("mass", ["blended", "consistent"])
def test_rotary_inertia_switch_removes_the_rotary_mass(mass):
    """rotary_inertia=False leaves exactly the translational mass of the rule (docs/validation.md, §5.1; blended:
    ½ consistent + ½ nodal)."""
    _, mats = _one_element(0.3, 0.2, 0.1, rotary_inertia=False, mass=mass)
    kappa = section.shear_coefficient("hutchinson", NU, 0.2, 0.1)
    expected = (friedman_kosmatka(0.3, 0.2, 0.1, kappa, rotary=False)[1] if mass == "consistent"
                else blended_mass(0.3, 0.2, 0.1, kappa, rotary=False))
    assert _relative(mats.M.toarray()[np.ix_(XZ, XZ)], expected) < 1e-10


@pytest.mark.parametrize("phi", [0.0, 0.4, 3.0])
def test_friedman_kosmatka_shape_functions_solve_the_static_timoshenko_equations(phi):
    """Friedman & Kosmatka (1993): N_w, N_ψ interpolate the nodal values and satisfy the homogeneous
    equations EI ψ'' + κGA (w' − ψ) = 0 (constant shear force), i.e. Φ L² ψ''/12 = ψ − w'."""
    L = 0.7
    h = 1e-4
    at = lambda xi: [np.array(v, dtype=float) for v in bending_shape_functions(xi, L, phi)]  # noqa: E731
    n_w0, _, n_psi0, _ = at(0.0)
    n_w1, _, n_psi1, _ = at(1.0)
    assert np.allclose(n_w0, [1, 0, 0, 0]) and np.allclose(n_w1, [0, 0, 1, 0])
    assert np.allclose(n_psi0, [0, 1, 0, 0]) and np.allclose(n_psi1, [0, 0, 0, 1])
    for xi in (0.13, 0.5, 0.91):
        n_w, dn_w, n_psi, dn_psi = at(xi)
        # the stated derivatives are the derivatives (central differences in z)
        assert np.allclose(dn_w, (at(xi + h)[0] - at(xi - h)[0]) / (2 * h * L), rtol=1e-6, atol=1e-8)
        assert np.allclose(dn_psi, (at(xi + h)[2] - at(xi - h)[2]) / (2 * h * L), rtol=1e-6, atol=1e-8)
        second = (at(xi + h)[3] - at(xi - h)[3]) / (2 * h * L)
        assert np.allclose(phi * L**2 * second / 12, n_psi - dn_w, atol=1e-7)


def _rigid_map(shaft, body):
    """R with q_shaft = R q_body for the shaft moving rigidly with ``body`` (from the body's own ports)."""
    q_body = ca.vertcat(*[c.q for c in body.coordinates])
    rows = []
    for node in range(1, shaft.node_count + 1):
        port = body.port(shaft.node_position(node))
        rows.append(ca.jacobian(ca.vertcat(port.u, port.theta), q_body))
    return np.array(ca.DM(ca.vertcat(*rows)).full())


ELEMENTS = ((0.5, 2), (0.7, 3))  # (segment length, elements) of the shaft below


def _shaft_and_body(rotary_inertia=True, mass="blended"):
    length, outer, inner = 1.2, 0.3, 0.12
    shaft = TimoshenkoShaft("s", [ShaftSegment(L, outer, inner, n) for L, n in ELEMENTS], STEEL,
                            rotary_inertia=rotary_inertia, mass=mass, z0=0.4, axis_position=(0.05, -0.02))
    A, I, J = (f(outer, inner) for f in (section.area, section.second_moment_of_area, section.polar_moment_of_area))
    mass_total = RHO * A * length
    transverse = RHO * A * length**3 / 12 + (RHO * I * length if rotary_inertia else 0.0)
    body = RigidBody("b", mass_total, (transverse, transverse, RHO * J * length),
                     position=(0.05, -0.02, 0.4 + length / 2))
    system = System()
    system.add(shaft)
    shaft_matrices = system.assemble([]).matrices()
    system = System()
    system.add(body)
    return shaft, body, shaft_matrices, system.assemble([]).matrices()


@pytest.mark.parametrize("mass", ["consistent", "blended"])
@pytest.mark.parametrize("rotary_inertia", [True, False])
def test_rigid_motion_has_zero_strain_and_the_rigid_body_kinetic_energy(rotary_inertia, mass):
    """Kinematic consistency with components.rigid_body.RigidBody (u = u_c + θ × r; dx/dz = θy, dy/dz = −θx).

    Any rigid motion of the shaft, taken from a RigidBody's ports at the nodes, has zero strain energy
    (RᵀKR = 0). Consistent mass: its kinetic energy is that of the rigid body of mass ρAL and inertias
    ρAL³/12 + ρIL, ρJL (RᵀMR = M_body) — the Friedman–Kosmatka interpolation reproduces rigid motion exactly.
    Blended mass: the same except the two tilt inertias, larger by ρA Σ h³/12 (the nodal rule integrates
    w² = θ²(z − z_c)² with the trapezoidal error h³/6 per element, weighted ½); mass, momentum, the rotary
    (ψ constant) and the polar inertia stay exact.
    """
    shaft, body, s, b = _shaft_and_body(rotary_inertia, mass)
    R = _rigid_map(shaft, body)
    K, M = s.K.toarray(), s.M.toarray()
    assert np.abs(R.T @ K @ R).max() < 1e-9 * np.abs(K).max()
    expected = b.M.toarray()
    if mass == "blended":
        A = section.area(0.3, 0.12)
        excess = RHO * A * sum(n * (L / n) ** 3 for L, n in ELEMENTS) / 12
        expected = expected + np.diag([0.0, 0.0, 0.0, excess, excess, 0.0])
        assert excess > 1e-3 * expected[3, 3]  # a visible difference, so the test can tell
    assert _relative(R.T @ M @ R, expected) < 1e-12
    # the test can fail: with the opposite sign convention (dy/dz = +θx) a tilt about x strains the shaft
    wrong = R.copy()
    wrong[3::6, :] *= -1.0
    tilt_x = wrong[:, 3]
    assert tilt_x @ K @ tilt_x > 1e-3 * np.abs(K).max()


def test_rayleigh_damping_is_mass_and_stiffness_proportional():
    """D = α T(q̇) + β V(q̇)  ⇒  C = α M + β K (Rayleigh damping; the kernel's C = ∂²D/∂q̇²)."""
    alpha, beta = 3.0, 2e-5
    shaft = TimoshenkoShaft("s", [ShaftSegment(1.0, 0.2, 0.1, 4)], STEEL, mass_damping=alpha, stiffness_damping=beta)
    system = System()
    system.add(shaft)
    model = system.assemble(["s.mass_damping", "s.stiffness_damping"])
    mats = model.matrices()
    C, M, K = mats.C.toarray(), mats.M.toarray(), mats.K.toarray()
    assert _relative(C, alpha * M + beta * K) < 1e-12
    changed = model.matrices({"s.mass_damping": 0.0, "s.stiffness_damping": 1e-4}).C.toarray()
    assert _relative(changed, 1e-4 * K) < 1e-12


def test_no_gyroscopic_or_damping_terms_by_default():
    """Off by default: a shaft without spin_speed and damping has C = 0 and no spin parameter."""
    shaft, mats = _one_element(0.5, 0.2, 0.1)
    assert mats.C.nnz == 0 or np.abs(mats.C.toarray()).max() == 0
    assert all("spin_speed" not in p.name for p in shaft.parameters)


def test_node_port_moves_an_attached_point_with_the_section():
    """node_port(i, P): u = (x, y, z)_i + θ_i × (P − node_i), θ = θ_i — the RigidBody port rule at a node."""
    shaft = TimoshenkoShaft("s", [ShaftSegment(0.5, 0.3, 0.1, 2)], STEEL, z0=1.0, axis_position=(0.2, 0.0))
    node = 2
    point = shaft.node_position(node) + np.array([0.0, 0.15, 0.05])
    port = shaft.node_port(node, point)
    q = ca.vertcat(*[c.q for c in shaft.node_coordinates(node)])
    jacobian = np.array(ca.DM(ca.jacobian(ca.vertcat(port.u, port.theta), q)).full())
    r = point - shaft.node_position(node)
    cross = np.array([[0.0, r[2], -r[1]], [-r[2], 0.0, r[0]], [r[1], -r[0], 0.0]])  # θ × r = cross @ θ
    assert np.allclose(jacobian, np.block([[np.eye(3), cross], [np.zeros((3, 3)), np.eye(3)]]), atol=1e-15)
    assert np.allclose(port.position, point) and np.allclose(shaft.node_position(node), [0.2, 0.0, 1.25])
