"""Lagrange's equations by CasADi differentiation, checked on problems with closed-form matrices.

Sources: the rotating-frame kinetic energy ½m|u̇ + Ω×(r₀+u)|² gives Coriolis 2mΩ, centripetal −mΩ²
and centrifugal mΩ²r₀ (Goldstein, Classical Mechanics, §4.10); a spinning disk's gyroscopic matrix
is ±I_pΩ (Genta, Dynamics of Rotating Systems, 2005, §4.3); the mass–spring oscillator ω² = k/m.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from components.bearing import Bearing
from components.rigid_body import RigidBody
from gearsym import TIME, Component, ModelError, Port, PortLoad, QuadraticForm, ScalarSpring, System, ca, modal_analysis


def test_quadratic_form_matches_casadi_hessian():
    """The quadratic-form path gives exactly CasADi's hessian of ½ xᵀ(Σ c_j(p) A_j)x."""
    rng = np.random.default_rng(1)

    class Body(Component):
        def __init__(self):
            super().__init__("body")
            self.q = [self.coordinate(f"q{i}", "m", "test coordinate") for i in range(5)]
            self.a = self.parameter("a", 2.0, "-", "coefficient")
            self.b = self.parameter("b", 3.0, "-", "coefficient")
            self.parts = [(self.a, sp.random(5, 5, density=0.6, random_state=1)), (self.a * self.b, rng.standard_normal((5, 5)))]
            self.form = QuadraticForm([c.q for c in self.q], self.parts)

        def potential_energy(self):
            return self.form

        def kinetic_energy(self):
            return 0.5 * sum(c.v**2 for c in self.q)

    body = Body()
    system = System()
    system.add(body)
    model = system.assemble()
    q = ca.vertcat(*[c.q for c in body.q])
    expected = ca.Function("h", [model.p], [ca.hessian(body.form.expression(), q)[0]])
    for values in ({}, {"body.a": -1.5, "body.b": 0.25}):
        p = model.parameter_values(values)
        np.testing.assert_allclose(model.K(0, p).full(), expected(p).full(), rtol=1e-13, atol=1e-13)


def test_rotating_frame_gives_coriolis_centripetal_and_centrifugal_terms():
    """A body whose coordinates are measured in a frame rotating at Ω about z, at r₀ on the x axis."""
    m, omega, r0 = 3.0, 7.0, 0.5
    body = RigidBody("planet", m, (1.0, 1.0, 2.0), position=(r0, 0, 0), frame_speed=omega)
    system = System()
    system.add(body)
    model = system.assemble()
    M, C, K, F = (np.asarray(x) for x in (model.M(model.parameter_values()).full(), model.C(model.parameter_values()).full(),
                                          model.K(0, model.parameter_values()).full(), model.F(0, model.parameter_values()).full().ravel()))
    ix, iy, iz = (model.coordinate_index(f"planet.{a}") for a in "xyz")
    assert M[ix, ix] == pytest.approx(m) and M[iz, iz] == pytest.approx(m)
    assert C[ix, iy] == pytest.approx(-2 * m * omega) and C[iy, ix] == pytest.approx(2 * m * omega)
    assert K[ix, ix] == pytest.approx(-m * omega**2) and K[iy, iy] == pytest.approx(-m * omega**2)
    assert K[iz, iz] == pytest.approx(0.0)
    assert F[ix] == pytest.approx(m * omega**2 * r0) and F[iy] == pytest.approx(0.0)


def test_spinning_body_gyroscopic_matrix():
    """A disk spinning at Ω about +z: C = I_p Ω [[0, 1], [−1, 0]] on (θx, θy), from dH/dt with
    H ≈ I_pΩ(θy, −θx, 1); on tilt springs the forward whirl is the higher frequency (Genta 2005, §4.3)."""
    ip, omega = 4.0, 30.0
    disk = RigidBody("disk", 1.0, (2.0, 2.0, ip), spin_speed=omega)
    system = System()
    system.add(disk)
    model = system.assemble()
    C = model.C(model.parameter_values()).full()
    i, j = model.coordinate_index("disk.theta_x"), model.coordinate_index("disk.theta_y")
    assert C[i, j] == pytest.approx(ip * omega) and C[j, i] == pytest.approx(-ip * omega)


def test_oscillator_frequency_and_time_varying_stiffness():
    """ω² = k/m for a body on a spring to ground; a ScalarSpring with k(t) gives K(t)."""
    body = RigidBody("mass", 2.0, 1.0, planar=True)
    x = body.coordinate_named("x")
    spring = ScalarSpring("spring", x.q, [x], 50.0 * (1 + 0.5 * ca.sin(TIME)), mean_stiffness=50.0)
    system = System()
    system.add(body, spring, Bearing("hold", body.port(), stiffness={"y": 1.0, "rz": 1.0}))
    model = system.assemble()
    modes = modal_analysis(model)
    assert 2 * np.pi * modes.frequencies_hz[-1] == pytest.approx(np.sqrt(50.0 / 2.0), rel=1e-12)
    i = model.coordinate_index("mass.x")
    p = model.parameter_values()
    assert model.K(np.pi / 2, p).full()[i, i] == pytest.approx(75.0)
    assert model.K_static(p).full()[i, i] == pytest.approx(50.0)


def test_join_and_load():
    """Two bodies joined move as one (masses add); a port load gives F = f and the static moment arm."""
    a = RigidBody("a", 1.0, (1.0, 1.0, 1.0))
    b = RigidBody("b", 2.0, (1.0, 1.0, 1.0))
    load = PortLoad("push", a.port((0.0, 0.5, 0.0)), force=(10.0, 0.0, 0.0))
    system = System()
    system.add(a, b, load)
    system.join(a.coordinates, b.coordinates)
    model = system.assemble()
    assert model.coordinate_names == [c.name for c in b.coordinates]
    p = model.parameter_values()
    assert model.M(p).full()[model.coordinate_index("b.x"), model.coordinate_index("b.x")] == pytest.approx(3.0)
    F = model.F(0, p).full().ravel()
    assert F[model.coordinate_index("b.x")] == pytest.approx(10.0)
    # moment of a force f x̂ at arm r = 0.5 ŷ about z: (r × f)_z = −0.5·10
    assert F[model.coordinate_index("b.theta_z")] == pytest.approx(-5.0)


def test_ground_removes_coordinates():
    body = RigidBody("body", 1.0, 1.0, planar=True)
    system = System()
    system.add(body, Bearing("b", body.port(), stiffness={"x": 4.0}))
    system.ground(body.coordinate_named("y"), body.coordinate_named("theta_z"))
    model = system.assemble()
    assert model.coordinate_names == ["body.x"]
    assert Port.ground().u.is_zero()


class Lever(Component):
    """Three coordinates x0, x1, x2 [m] and a point moving by x0 + γ x1 + γ² x2: a port whose displacement depends
    on a parameter, as a flexible ring's contact-line average depends on its thickness."""

    def __init__(self) -> None:
        super().__init__("lever")
        self.x = [self.coordinate(f"x{i}", "m", f"lever coordinate {i}") for i in range(3)]
        self.gamma = self.parameter("gamma", 1.3, "-", "lever ratio")

    def point(self) -> ca.SX:
        return self.x[0].q + self.gamma * self.x[1].q + self.gamma**2 * self.x[2].q

    def kinetic_energy(self):
        return 0.5 * sum((i + 1.0) * c.v**2 for i, c in enumerate(self.x))


def _lever_and_springs():
    """The lever, a planar body, a spring with a parameter-dependent gradient between them (k(t), e(t), c(p)) and a
    spring with a numeric gradient; lever.x2 is joined to body.y."""
    lever, body = Lever(), RigidBody("body", 2.0, 0.5, planar=True)
    k_mean = lever.parameter("k", 4.0e6, "N/m", "mean stiffness")
    e_mean = lever.parameter("e", 2.0e-5, "m", "mean offset")
    zeta = lever.parameter("zeta", 0.05, "1", "damping ratio")
    x, theta = body.coordinate_named("x"), body.coordinate_named("theta_z")
    deflection = lever.point() - x.q + 0.2 * lever.gamma * theta.q
    wave = 0.3 * ca.sin(2 * np.pi * 50.0 * TIME)
    mesh = ScalarSpring("mesh", deflection, list(lever.coordinates + body.coordinates), k_mean * (1 + wave),
                        damping=2 * zeta * ca.sqrt(k_mean * 2.0), offset=e_mean * (1 + wave), mean_stiffness=k_mean,
                        mean_offset=e_mean)
    rigid = ScalarSpring("rigid", x.q - 0.5 * theta.q, [x, theta], 3.0e5, damping=7.0)
    system = System()
    system.add(lever, body, mesh, rigid)
    system.join([lever.x[2]], [body.coordinate_named("y")])
    return system, mesh, rigid, lever, body


def test_scalar_spring_with_parameter_dependent_gradient_matches_casadi_hessian():
    """A spring δ = a(p)ᵀq + e(t) whose gradient depends on a parameter is assembled in rank-one form (k·a aᵀ,
    c·a aᵀ, −k e·a), never differentiated; its K(t), K̄, C, F(t), F̄ are CasADi's derivatives of its energies
    ½k(t)(δ+e(t))², ½k̄(δ+ē)², ½c δ̇² to rounding, with a join in δ. The numeric-gradient spring is
    differentiated as any energy term; mass and damping blocks are one object in the dynamic and static parts."""
    system, mesh, rigid, lever, body = _lever_and_springs()
    model = system.assemble()
    parts = {e.name: e for e in model.element_parts}
    assert len(parts["mesh"].dynamic.stiffness.rank_one) == 1 and not parts["mesh"].dynamic.stiffness.blocks
    assert parts["mesh"].dynamic.damping.rank_one[0] is parts["mesh"].static.damping.rank_one[0]
    assert not parts["rigid"].dynamic.stiffness.rank_one and parts["rigid"].dynamic.stiffness.blocks
    assert parts["body"].dynamic.mass.blocks[0] is parts["body"].static.mass.blocks[0]

    q = ca.vertcat(*[c.q for c in model.coordinates])
    v = ca.vertcat(*[c.v for c in model.coordinates])
    joined = {"old": ca.vertcat(lever.x[2].q, lever.x[2].v),
              "new": ca.vertcat(body.coordinate_named("y").q, body.coordinate_named("y").v)}

    def stated(expression):
        return ca.substitute(ca.SX(expression), joined["old"], joined["new"])

    V = stated(mesh.potential_energy() + rigid.potential_energy())
    V_mean = stated(mesh.static_potential_energy() + rigid.static_potential_energy())
    D = stated(mesh.dissipation() + rigid.dissipation())
    zero = ca.SX.zeros(q.shape)
    expected = ca.Function("expected", [TIME, model.p], [
        ca.hessian(V, q)[0], ca.hessian(V_mean, q)[0], ca.hessian(D, v)[0],
        -ca.substitute(ca.gradient(V, q), q, zero), -ca.substitute(ca.gradient(V_mean, q), q, zero)])
    for values in ({}, {"lever.gamma": 0.7, "lever.k": 9.0e6, "lever.zeta": 0.02, "lever.e": -3.0e-5}):
        p = model.parameter_values(values)
        for t in (0.0, 1.3e-3, 7.7e-3):
            K, K_mean, C, F, F_mean = (np.asarray(x.full()) for x in expected(t, p))
            for got, want in ((model.K(t, p), K), (model.K_static(p), K_mean), (model.C(p), C),
                              (model.F(t, p), F), (model.F_static(p), F_mean)):
                np.testing.assert_allclose(got.full(), want, rtol=1e-13, atol=1e-13 * np.abs(want).max())


def test_spring_whose_stiffness_depends_on_a_coordinate_is_not_quadratic():
    """A spring law with k(q) has no rank-one form: its energy is refused as non-quadratic, naming the element,
    or, stated linearised, expanded about q = 0 (K = k(0)·a aᵀ for δ = 0 at q = 0)."""
    lever, body = Lever(), RigidBody("body", 2.0, 0.5, planar=True)
    x = body.coordinate_named("x")
    spring = ScalarSpring("soft", lever.point() - x.q, list(lever.coordinates) + [x], 1.0e4 * (1 + x.q))
    system = System()
    system.add(lever, body, spring)
    with pytest.raises(ModelError, match=r"element soft: potential energy V, potential_energy\(\) term 1 is not"
                                         r" quadratic"):
        system.assemble()
    system = System()
    system.add(lever, body)
    system.add(spring, linearise=True)
    model = system.assemble()
    assert model.linearised_elements == ("soft",)
    gamma = 1.3
    a = np.zeros(model.size)
    for name, value in (("lever.x0", 1.0), ("lever.x1", gamma), ("lever.x2", gamma**2), ("body.x", -1.0)):
        a[model.coordinate_index(name)] = value
    np.testing.assert_allclose(model.K_static(model.parameter_values()).full(), 1.0e4 * np.outer(a, a), rtol=1e-14)
