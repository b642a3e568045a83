"""A stiffness that varies in time in an element other than a scalar spring, against its closed form.

The test system is a point mass m in the plane on an anisotropic spring whose principal axes rotate at
Ω (the classical rotor with an asymmetric shaft, seen from the fixed frame), with isotropic damping c
and a constant force f₀:

    m q̈ + c q̇ + K(t) q = f₀,   K(t) = R(Ωt) diag(k₁, k₂) R(Ωt)ᵀ = k̄ I + d Q(2Ωt),
    k̄ = (k₁ + k₂)/2,  d = (k₁ − k₂)/2,  Q(φ) = [[cos φ, sin φ], [sin φ, −cos φ]]   (period π/Ω).

In the rotating frame, q = R(Ωt) ξ, the coefficients are constant (e.g. Genta, "Dynamics of Rotating
Systems", Springer 2005, §4.6 on rotors with anisotropic stiffness):

    m(ξ̈ + 2ΩJξ̇ − Ω²ξ) + c(ξ̇ + ΩJξ) + diag(k₁, k₂) ξ = R(Ωt)ᵀ f₀,   J = [[0, −1], [1, 0]],

so the response from any start is the matrix exponential of the constant first-order system plus its
harmonic particular solution (R(Ωt)ᵀf₀ is harmonic at Ω): a closed form, exact to rounding. Below the
critical speeds (Ω < √(k₂/m)) and with damping it is stable, and its periodic part has period π/Ω.
The element states V = ½ Δuᵀ K(t) Δu (not a scalar spring) and its mean V̄ = ½ k̄ |Δu|²; the same K(t)
split between such an element and four time-varying two-port springs must give the same discrete
solution (the block structure P = [A | E] of the split dynamics).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la

from gearsym import TIME, Component, Energy, Port, PortLoad, System, TwoPort, TwoPortSpring, ca
from gearsym.dynamics import linear_dynamics
from gearsym.simulation import Simulator

MASS = 2.0  # kg
K1, K2 = 8.0e3, 3.0e3  # N/m, principal stiffnesses (natural frequencies 10.1 and 6.2 Hz)
SPEED = 2 * np.pi * 1.5  # rad/s, Ω: rotation of the principal axes
DAMPING = 4.0  # N·s/m (about 2 % of critical)
FORCE = np.array([100.0, 40.0])  # N, constant
PERIOD = np.pi / SPEED  # s, the period of K(t)
J = np.array([[0.0, -1.0], [1.0, 0.0]])


class PointMass(Component):
    """A point mass in the plane: coordinates x, y [m]; T = ½ m (ẋ² + ẏ²)."""

    def __init__(self, name: str, mass: float) -> None:
        super().__init__(name)
        self.x = self.coordinate("x", "m", "displacement along x", kind="translation", axis="x")
        self.y = self.coordinate("y", "m", "displacement along y", kind="translation", axis="y")
        self.mass = self.parameter("mass", mass, "kg", "mass", lower=0.0, lower_inclusive=False)

    def port(self) -> Port:
        return Port(f"{self.name}.centre", self.name, ca.vertcat(self.x.q, self.y.q, 0), ca.SX.zeros(3),
                    coordinates=(self.x, self.y))

    def kinetic_energy(self) -> Energy:
        return 0.5 * self.mass * (self.x.v**2 + self.y.v**2)


class RotatingAnisotropicSpring(TwoPort):
    """V = ½ Δuᵀ(k̄ I + d Q(2Ωt))Δu in the xy plane (principal stiffnesses k̄ ± d rotating at Ω), D = ½ c |Δu̇|²."""

    def __init__(self, name: str, a: Port, mean: float, anisotropy: float, speed: float, damping: float) -> None:
        super().__init__(name, a)
        self.mean = self.parameter("mean_stiffness", mean, "N/m", "k̄, the mean principal stiffness", lower=0.0)
        self.anisotropy = self.parameter("anisotropy", anisotropy, "N/m", "d, half the stiffness difference")
        self.speed = self.parameter("speed", speed, "rad/s", "Ω, the rotation speed of the principal axes")
        self.damping = self.parameter("damping", damping, "N*s/m", "isotropic damping", lower=0.0)

    def _planar(self) -> ca.SX:
        return self.relative_displacement[:2]

    def potential_energy(self) -> Energy:
        phase = 2 * self.speed * TIME
        u = self._planar()
        Q = ca.vertcat(ca.horzcat(ca.cos(phase), ca.sin(phase)), ca.horzcat(ca.sin(phase), -ca.cos(phase)))
        return 0.5 * self.mean * ca.dot(u, u) + 0.5 * self.anisotropy * ca.bilin(Q, u, u)

    def static_potential_energy(self) -> Energy:
        u = self._planar()
        return 0.5 * self.mean * ca.dot(u, u)

    def dissipation(self) -> Energy:
        v = self.relative_velocity()[:2]
        return 0.5 * self.damping * ca.dot(v, v)


def rotor_model(spring_share: float = 0.0):
    """The test system; ``spring_share`` of the anisotropy (and half that share of k̄ each way) in four springs."""
    mean, anisotropy = 0.5 * (K1 + K2), 0.5 * (K1 - K2)
    body = PointMass("body", MASS)
    system = System("rotor")
    element_mean = mean * (1 - spring_share)
    system.add(body, RotatingAnisotropicSpring("shaft", body.port(), element_mean, anisotropy * (1 - spring_share),
                                               SPEED, DAMPING))
    if spring_share:
        s, d = 0.5 * mean * spring_share, anisotropy * spring_share  # the four springs sum to 2s I + d Q(2Ωt)
        wave_c, wave_s = ca.cos(2 * SPEED * TIME), ca.sin(2 * SPEED * TIME)
        for name, direction, k in (("along_x", (1, 0, 0), s + d * wave_c), ("along_y", (0, 1, 0), s - d * wave_c),
                                   ("diagonal", (1, 1, 0), s + d * wave_s), ("antidiagonal", (1, -1, 0), s - d * wave_s)):
            n = np.array(direction, dtype=float) / np.linalg.norm(direction)
            system.add(TwoPortSpring(name, body.port(), None, n, k, mean_stiffness=s))
    system.add(PortLoad("push", body.port(), force=(FORCE[0], FORCE[1], 0.0)))
    return system.assemble()


def rotation(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


class ClosedForm:
    """q(t) of the test system from q(0), q̇(0), by the rotating-frame solution (module docstring)."""

    def __init__(self) -> None:
        D = np.diag([K1, K2])
        I = np.eye(2)
        stiffness = D - MASS * SPEED**2 * I + DAMPING * SPEED * J
        gyroscopic = 2 * MASS * SPEED * J + DAMPING * I
        self.system = np.block([[np.zeros((2, 2)), I], [-stiffness / MASS, -gyroscopic / MASS]])
        fx, fy = FORCE
        harmonic = np.array([fx - 1j * fy, fy + 1j * fx])  # R(Ωt)ᵀ f₀ = Re(F̂ e^{iΩt})
        self.amplitude = np.linalg.solve(-MASS * SPEED**2 * I + 1j * SPEED * gyroscopic + stiffness, harmonic)

    def particular(self, t: np.ndarray) -> np.ndarray:
        """(ξ_p, ξ̇_p) at times t, shape (len(t), 4)."""
        phase = np.exp(1j * SPEED * np.asarray(t))[:, None]
        return np.hstack([(self.amplitude * phase).real, (1j * SPEED * self.amplitude * phase).real])

    def periodic(self, t: np.ndarray) -> np.ndarray:
        """q_p(t), the periodic response, shape (len(t), 2)."""
        xi = self.particular(t)[:, :2]
        return np.array([rotation(SPEED * tk) @ x for tk, x in zip(t, xi)])

    def response(self, t: np.ndarray, q0: np.ndarray, v0: np.ndarray) -> np.ndarray:
        """q(t) from q(0) = q0, q̇(0) = v0 (ξ(0) = q0, ξ̇(0) = v0 − ΩJq0), shape (len(t), 2)."""
        y0 = np.concatenate([q0, v0 - SPEED * J @ q0]) - self.particular(np.zeros(1))[0]
        out = []
        for tk, yp in zip(t, self.particular(t)):
            xi = (la.expm(self.system * tk) @ y0 + yp)[:2]
            out.append(rotation(SPEED * tk) @ xi)
        return np.array(out)


@pytest.fixture(scope="module")
def model():
    return rotor_model()


@pytest.fixture(scope="module")
def mixed_model():
    return rotor_model(spring_share=0.5)


@pytest.fixture(scope="module")
def simulators(model, mixed_model, tmp_path_factory):
    cache = tmp_path_factory.mktemp("cache")
    return {(name, scheme): Simulator(m, scheme, cache=cache)
            for name, m in (("element", model), ("mixed", mixed_model)) for scheme in ("hht", "rk4")}


def test_split_structure_reproduces_the_model_stiffness(model, mixed_model):
    """K(t) of the assembled model equals K̄ + P ΔH(t) Pᵀ of the split dynamics at any t (both splits)."""
    for m, blocks in ((model, (2,)), (mixed_model, (1, 1, 1, 1, 2))):
        d = linear_dynamics(m)
        assert d.block_sizes == blocks and d.P.shape == (2, sum(blocks))
        assert [e for e in d.elements.names] == ["shaft"]
        for t in (0.0, 0.013, 0.21):
            K = m.matrices(t=t).K.toarray()
            split = d.K.toarray() + d.P @ d.delta_h(t) @ d.P.T
            assert np.allclose(split, K, rtol=1e-13, atol=1e-9)
            exact = 0.5 * (K1 + K2) * np.eye(2) + 0.5 * (K1 - K2) * np.array(
                [[np.cos(2 * SPEED * t), np.sin(2 * SPEED * t)], [np.sin(2 * SPEED * t), -np.cos(2 * SPEED * t)]])
            assert np.allclose(K, exact, rtol=1e-13)
        assert np.allclose(d.static.displacement, FORCE / (0.5 * (K1 + K2)), rtol=1e-13)


@pytest.mark.parametrize("scheme, order, steps", [("hht", 2, (2e-3, 1e-3, 5e-4)), ("rk4", 4, (4e-3, 2e-3, 1e-3))])
def test_response_from_rest_converges_to_the_closed_form(simulators, scheme, order, steps):
    """From rest at the static equilibrium (K̄ q̄ = f₀) the response converges to the closed form at the scheme's order."""
    exact = ClosedForm()
    simulator = simulators[("element", scheme)]
    errors = []
    for step in steps:
        result = simulator.run(0.6, step=step, output_interval=0.02, period=PERIOD)
        q = result.displacement + result.static_displacement
        reference = exact.response(result.times, result.static_displacement, np.zeros(2))
        errors.append(np.abs(q - reference).max() / np.abs(reference - result.static_displacement).max())
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(rates - order) < 0.3), (errors, rates)
    assert errors[-1] < (2e-3 if scheme == "hht" else 1e-5), errors


@pytest.mark.parametrize("scheme", ["hht", "rk4"])
def test_free_response_from_a_displaced_start(simulators, scheme):
    """A displaced, moving start (x(0), ẋ(0) about the equilibrium): the closed form to the scheme's accuracy."""
    exact = ClosedForm()
    x0, v0 = np.array([2e-3, -1e-3]), np.array([0.05, 0.1])
    result = simulators[("element", scheme)].run(0.5, step=2.5e-4, output_interval=0.01, period=PERIOD,
                                                 initial_displacement=x0, initial_velocity=v0)
    q = result.displacement + result.static_displacement
    reference = exact.response(result.times, result.static_displacement + x0, v0)
    error = np.abs(q - reference).max() / np.abs(reference - result.static_displacement).max()
    assert error < (2e-4 if scheme == "hht" else 1e-8), error


@pytest.mark.parametrize("scheme, order, steps, tolerance", [("hht", 2, (512, 1024), 5e-6), ("rk4", 4, (256, 512), 1e-8)])
def test_periodic_steady_state_is_the_closed_form_periodic_response(simulators, scheme, order, steps, tolerance):
    """Simulator.periodic (one-period map, Floquet) converges to q_p(t) over a period π/Ω at the scheme's order; |μ| < 1."""
    exact = ClosedForm()
    errors = []
    for steps_per_period in steps:
        result = simulators[("element", scheme)].periodic(PERIOD, steps_per_period=steps_per_period, outputs_per_period=64)
        q = result.displacement + result.static_displacement
        reference = exact.periodic(result.times)
        errors.append(np.abs(q - reference).max() / np.abs(reference - result.static_displacement).max())
        assert result.info["floquet_multiplier_max"] < 1.0
    assert abs(np.log2(errors[0] / errors[1]) - order) < 0.3, errors
    assert errors[1] < tolerance, errors


@pytest.mark.parametrize("scheme", ["hht", "rk4"])
def test_springs_and_element_blocks_together_give_the_same_discrete_solution(simulators, scheme):
    """Half of K(t) in four time-varying two-port springs, half in the element: the same steps, to rounding."""
    runs = [simulators[(name, scheme)].run(0.3, step=5e-4, period=PERIOD, initial_velocity=np.array([0.05, 0.0]))
            for name in ("element", "mixed")]
    assert np.allclose(runs[0].displacement, runs[1].displacement, rtol=0, atol=1e-10 * np.abs(runs[0].displacement).max())
    periodic = [simulators[(name, scheme)].periodic(PERIOD, steps_per_period=512) for name in ("element", "mixed")]
    scale = np.abs(periodic[0].displacement).max()
    assert np.allclose(periodic[0].displacement, periodic[1].displacement, rtol=0, atol=1e-10 * scale)
    assert periodic[1].spring_names == ["along_x", "along_y", "diagonal", "antidiagonal"]


def test_rk4_stability_limit_bounds_the_stiffest_instant(simulators):
    """Over a period the RK4 limit sees the stiffest principal stiffness k₁ (f_max = √(k₁/m)/2π), not the mean k̄."""
    simulator = simulators[("element", "rk4")]
    dynamics = simulator.dynamics()
    limit, f_max = simulator.stability_limit(dynamics, PERIOD)
    mean_limit, mean_f_max = simulator.stability_limit(dynamics)
    assert f_max == pytest.approx(np.sqrt(K1 / MASS) / (2 * np.pi), rel=1e-9)
    assert mean_f_max == pytest.approx(np.sqrt(0.5 * (K1 + K2) / MASS) / (2 * np.pi), rel=1e-9)
    assert limit < mean_limit


def test_cvodes_reference_integrates_the_element_blocks(model):
    """The adaptive CVODES reference (same split equations) reproduces the closed form from rest."""
    from gearsym.cvodes import cvodes_response

    dynamics = linear_dynamics(model)
    times = np.linspace(0.02, 0.4, 20)
    result = cvodes_response(dynamics, times, method="adams", rtol=1e-11, atol=1e-14)
    q = result.displacement + dynamics.static.displacement
    reference = ClosedForm().response(times, dynamics.static.displacement, np.zeros(2))
    assert np.abs(q - reference).max() / np.abs(reference - dynamics.static.displacement).max() < 1e-8
