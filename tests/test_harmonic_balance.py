"""Harmonic balance on small parametrically excited systems whose periodic response is computed independently.

Sources: the periodic response of a linear time-periodic system is x_p = (I − Φ)⁻¹ x_f from its one-period map
(Floquet theory; Nayfeh & Mook, *Nonlinear Oscillations*, 1979, §5.2), here integrated by SciPy's DOP853 at
rtol 1e-12 on the original equations M q̈ + C q̇ + K(t) q = F(t) — a method that shares nothing with the harmonic
balance. The Mathieu equation ẍ + 2ζω₀ẋ + ω₀²(1 + ε cos Ωt)x = 0 is unstable near Ω = 2ω₀ for ε > 4ζ
(principal parametric resonance, first order in ε; Nayfeh & Mook §5.4).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gearsym import TIME, AnalysisError, Component, ScalarSpring, System, ca
from gearsym.casadi_setup import dense
from gearsym.harmonic_balance import HarmonicGrid
from gearsym.periodic_steady_state import PeriodicSteadyState

PERIOD = 0.01  # s: Ω = 2π · 100 Hz


class Masses(Component):
    """Two masses on grounded springs and dampers (x1, x2) — the test's inertia and LTI part."""

    def __init__(self):
        super().__init__("masses")
        self.x = [self.coordinate(f"x{i}", "m", f"displacement of mass {i}") for i in (1, 2)]
        self.m = [self.parameter(f"m{i}", v, "kg", f"mass {i}", lower=0.0) for i, v in ((1, 2.0), (2, 1.0))]
        self.k = [self.parameter(f"k{i}", v, "N/m", f"ground spring {i}", lower=0.0) for i, v in ((1, 4e5), (2, 9e5))]
        self.c = [self.parameter(f"c{i}", v, "N*s/m", f"ground damper {i}", lower=0.0) for i, v in ((1, 40.0), (2, 25.0))]

    def kinetic_energy(self):
        return 0.5 * sum(m * x.v**2 for m, x in zip(self.m, self.x))

    def potential_energy(self):
        return 0.5 * sum(k * x.q**2 for k, x in zip(self.k, self.x))

    def dissipation(self):
        return 0.5 * sum(c * x.v**2 for c, x in zip(self.c, self.x))


def two_mass_model(kind: str = "smooth"):
    """The masses coupled by a 'mesh' spring k(t)(x1 − x2 + e(t)), k(t) = k̄ S(f t) with mean k̄, e = E sin 2πft.

    f = 1/T is the parameter ``masses.frequency`` [Hz]. ``smooth``: S = 1 + 0.3 cos 2πft + 0.1 sin 4πft;
    ``kinked``: a triangle wave of ±30 % (harmonics ∝ 1/h²).
    """
    masses = Masses()
    x1, x2 = masses.x
    k_mean = masses.parameter("k_mesh", 6e5, "N/m", "mean mesh stiffness", lower=0.0)
    error = masses.parameter("te", 1e-4, "m", "transmission error amplitude")
    frequency = masses.parameter("frequency", 1 / PERIOD, "Hz", "excitation frequency", lower=0.0)
    cycles = frequency * TIME
    phase = 2 * np.pi * cycles
    if kind == "smooth":
        shape = 1 + 0.3 * ca.cos(phase) + 0.1 * ca.sin(2 * phase)
    else:
        u = cycles - ca.floor(cycles)
        shape = 1 + 0.3 * (4 * ca.fabs(u - 0.5) - 1)
    spring = ScalarSpring("mesh", x1.q - x2.q, [x1, x2], k_mean * shape, damping=30.0,
                          offset=error * ca.sin(phase), mean_stiffness=k_mean, mean_offset=0.0)
    system = System("two masses")
    system.add(masses, spring)
    return system.assemble()


def reference_response(model, times: np.ndarray, values=None, period: float = PERIOD):
    """q(t) of the periodic response by DOP853 monodromy on M q̈ + C q̇ + K(t) q = F(t) (module docstring)."""
    p = model.parameter_values(values)
    M, C = dense(model.M(p)), dense(model.C(p))
    M_inv = np.linalg.inv(M)
    n = M.shape[0]

    def rhs(t, y):
        K, F = dense(model.K(t, p)), dense(model.F(t, p)).ravel()
        x, v = y[:n], y[n:]
        return np.concatenate([v, M_inv @ (F - C @ v - K @ x)])

    def run(y0, t_eval=None):
        return solve_ivp(rhs, (0.0, period), y0, method="DOP853", rtol=1e-12, atol=1e-16, t_eval=t_eval)

    free = run(np.zeros(2 * n)).y[:, -1]
    monodromy = np.column_stack([run(e).y[:, -1] - free for e in np.eye(2 * n)])
    y0 = np.linalg.solve(np.eye(2 * n) - monodromy, free)
    return run(y0, times).y[:n].T, np.linalg.eigvals(monodromy)


def test_smooth_parametric_response_matches_the_monodromy_reference():
    """A trigonometric k(t): harmonic balance converges exponentially; H = 24 matches DOP853 to 1e-9 of the peak.

    The largest Floquet multiplier (ETD2 at the default 64 steps, Richardson-extrapolated) matches the eigenvalues
    of the DOP853 monodromy matrix to 1e-6.
    """
    model = two_mass_model("smooth")
    steady = PeriodicSteadyState(model, PERIOD, 24).solve()
    times = steady.response.times[::4]
    q, multipliers = reference_response(model, times)
    x = steady.response.displacement[::4] + steady.response.static_displacement
    assert np.abs(x - q).max() <= 1e-9 * np.abs(q).max()
    assert steady.floquet.largest == pytest.approx(np.abs(multipliers).max(), rel=1e-6)


def test_kinked_stiffness_converges_at_second_order():
    """A triangle-wave k(t) (harmonics ∝ 1/h²): the force error falls at least as H⁻² against the DOP853 reference."""
    model = two_mass_model("kinked")
    errors = []
    for harmonics in (16, 32, 64):
        steady = PeriodicSteadyState(model, PERIOD, harmonics, check_stability=False).solve()
        step = steady.grid.samples // 32
        times = steady.response.times[::step]
        if not errors:
            q, _ = reference_response(model, times)
            delta_ref = q[:, 0] - q[:, 1]
        delta = (steady.response.displacement[::step] + steady.response.static_displacement) @ np.array([1.0, -1.0])
        errors.append(np.abs(delta - delta_ref).max() / np.abs(delta_ref).max())
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 1e-3 and rates.min() >= 1.9, (errors, rates)


def test_principal_parametric_resonance_is_refused():
    """Mathieu's equation at Ω = 2ω₀ with ε = 0.4 > 4ζ = 0.04: the Floquet check refuses the design."""

    class Oscillator(Component):
        def __init__(self):
            super().__init__("oscillator")
            self.x = self.coordinate("x", "m", "displacement")

        def kinetic_energy(self):
            return 0.5 * self.x.v**2

        def dissipation(self):
            return 0.5 * 2 * 0.01 * (2 * np.pi * 50.0) * self.x.v**2

    body = Oscillator()
    k0 = (2 * np.pi * 50.0) ** 2  # ω₀ = Ω/2 for Ω = 2π · 100 Hz
    spring = ScalarSpring("spring", body.x.q, [body.x], k0 * (1 + 0.4 * ca.cos(2 * np.pi * TIME / PERIOD)),
                          offset=1e-3 * ca.sin(2 * np.pi * TIME / PERIOD), mean_stiffness=k0, mean_offset=0.0)
    system = System("mathieu")
    system.add(body, spring)
    with pytest.raises(AnalysisError, match="Floquet multiplier"):
        PeriodicSteadyState(system.assemble(), PERIOD, 16).solve()


def test_gradients_match_central_differences_of_the_same_method():
    """d(max force, force amplitude at h = 1)/d(mass, stiffness, damping, error, frequency) through the harmonic
    balance's implicit-function derivatives agree with 4th-order central differences of the same solve within 1e-6."""
    model = two_mass_model("smooth")
    steady = PeriodicSteadyState(model, 1 / model.parameter("masses.frequency").symbol, 24, check_stability=False,
                                 tolerance=1e-13)
    names = ["masses.m1", "masses.k_mesh", "masses.c2", "masses.te", "masses.frequency"]
    z, p = steady.parameter_vector(names)
    state = steady.expressions(p)
    force = state.spring_forces[0, :]
    grid = steady.grid
    basis = ca.DM(np.column_stack([np.cos(grid.phases()), -np.sin(grid.phases())]) / grid.samples)
    outputs = ca.vertcat(ca.mmax(force), 2 * ca.norm_2(ca.mtimes(force, basis).T))
    value = ca.Function("value", [z], [outputs])
    jacobian = ca.Function("jacobian", [z], [ca.jacobian(outputs, z)])
    z0 = np.array([model.parameter(n).value for n in names])
    exact = np.array(jacobian(z0))
    for i in range(len(names)):
        h = 1e-4 * abs(z0[i])  # small: the maximal sample changes within a step of 1e-3 (a kink of the maximum)

        def central(step):
            e = np.zeros(len(names))
            e[i] = step
            return (np.array(value(z0 + e)) - np.array(value(z0 - e))).ravel() / (2 * step)

        richardson = (4 * central(h / 2) - central(h)) / 3
        np.testing.assert_allclose(exact[:, i], richardson, rtol=1e-6, err_msg=names[i])


def test_grid_transforms_are_each_others_transposes():
    """⟨synthesize(c), v⟩ = ⟨c, synthesizeᵀ(v)⟩ and ⟨analyse(v), c⟩ = ⟨v, analyseᵀ(c)⟩ in the real inner products."""
    grid = HarmonicGrid.for_harmonics(7)
    rng = np.random.default_rng(3)
    c = rng.standard_normal((8, 3)) + 1j * rng.standard_normal((8, 3))
    c[0] = c[0].real
    v = rng.standard_normal((grid.samples, 3))
    assert np.sum(grid.synthesize(c) * v) == pytest.approx(grid.inner(c, grid.synthesize_transpose(v)), rel=1e-12)
    assert grid.inner(grid.analyse(v), c) == pytest.approx(np.sum(v * grid.analyse_transpose(c)), rel=1e-12)
    np.testing.assert_allclose(grid.analyse(grid.synthesize(c)), c, atol=1e-14)


def test_bad_input_is_refused_with_the_rule():
    """H < 1, N < 2H + 1, a non-positive period and loss-of-contact springs are refused with the rule named."""
    model = two_mass_model()
    with pytest.raises(AnalysisError, match="H ≥ 1"):
        PeriodicSteadyState(model, PERIOD, 0)
    with pytest.raises(AnalysisError, match="N ≥ 2H"):
        PeriodicSteadyState(model, PERIOD, 8, samples=10)
    with pytest.raises(AnalysisError, match="T > 0"):
        PeriodicSteadyState(model, -1.0, 8)
    masses = Masses()
    x1, x2 = masses.x
    contact = ScalarSpring("contact", x1.q - x2.q, [x1, x2], 1e5 * (1 + 0.1 * ca.cos(TIME)), mean_stiffness=1e5,
                           unilateral=True)
    system = System("contact")
    system.add(masses, contact)
    with pytest.raises(AnalysisError, match="loss of contact"):
        PeriodicSteadyState(system.assemble(), PERIOD, 8)


@pytest.mark.parametrize("share", [0.0, 0.5], ids=["element", "springs_and_element"])
def test_element_blocks_give_the_closed_form_periodic_response(share):
    """A rotating anisotropic stiffness as one element's 2 × 2 block ΔH(t) (and half of it in four time-varying
    springs): the periodic response is a trigonometric polynomial, so H = 4 gives the rotating-frame closed form of
    tests/test_time_varying_stiffness.py (Genta 2005, §4.6) to 1e-10 — the block-diagonal channels of the solver."""
    from test_time_varying_stiffness import PERIOD as ROTOR_PERIOD
    from test_time_varying_stiffness import ClosedForm, rotor_model

    steady = PeriodicSteadyState(rotor_model(share), ROTOR_PERIOD, 4).solve()
    q = steady.response.displacement + steady.response.static_displacement
    reference = ClosedForm().periodic(steady.response.times)
    assert np.abs(q - reference).max() <= 1e-10 * np.abs(reference - steady.response.static_displacement).max()
    assert steady.floquet.largest < 1.0
