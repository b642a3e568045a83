"""The fixed-sensor vibration signal against the published sideband rules of planetary gear sets.

Sources. McFadden & Smith (1985), "An explanation for the asymmetry of the modulation sidebands about the tooth
meshing frequency in epicyclic gear vibration", Proc. IMechE 199(C1):65–70: with N equally spaced planets the
sensor sees only the orders p (frequencies p·f_c) that are multiples of N; sequentially phased meshes suppress
the tooth-meshing line and make the sidebands asymmetric, in-phase meshes keep it with symmetric sidebands.
Inalpolat & Kahraman (2009), "A theoretical and experimental investigation of modulation sidebands of planetary
gear sets", J. Sound Vib. 323:677–696: unequally spaced planets add sidebands at the other orders. Inalpolat &
Kahraman (2010), J. Sound Vib. 329:371–393: manufacturing errors such as a planet pin position error add
sidebands the error-free set does not have. The rules follow from the planet sum Σ_n e^{ipψ_n} of the
module docstring of components/planetary/vibration_signal.py; the synthetic cases check them line by line, and
the signal itself against its Fourier series computed independently (window harmonics by quadrature).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.planetary.config import load_stage
from components.planetary.response import stage_response
from components.planetary.stage import build_stage
from components.planetary.vibration_signal import (
    HannWindow, VonMisesWindow, sensor_signal, stage_sensor_signal, wrapped_angle,
)
from gearsym import AnalysisError, ModelError
from gearsym.simulation import Simulator

from conftest import CONFIGS

#: Mesh-harmonic amplitudes A_m [N] and phases of the synthetic mesh force F(t) = A_0 + Σ A_m cos(2πm f_m t + φ_m).
AMPLITUDES = {0: 1000.0, 1: 120.0, 2: 45.0, 3: 10.0}
PHASES = {1: 0.3, 2: -1.1, 3: 2.0}
SAMPLES = 64  # per mesh period
SPEED = 3.0  # rad/s
SENSOR = 0.4  # rad
SPAN = 6  # window harmonics checked on each side of a mesh harmonic


def _natural_phases(angles: np.ndarray, ring_teeth: int, speed: float) -> np.ndarray:
    """γ_n = frac(σ Z_r ψ_n / 2π): each planet's mesh cycle follows its position on the fixed ring."""
    return np.mod(np.sign(speed) * ring_teeth * angles / (2 * np.pi), 1.0)


def _forces(angles, ring_teeth, speed, phases=None):
    period = 2 * np.pi / (ring_teeth * abs(speed))
    t = np.arange(SAMPLES) * period / SAMPLES
    gamma = _natural_phases(angles, ring_teeth, speed) if phases is None else np.asarray(phases)
    cycle = t[:, None] / period + gamma[None, :]
    forces = AMPLITUDES[0] + sum(a * np.cos(2 * np.pi * m * cycle + PHASES[m]) for m, a in AMPLITUDES.items() if m)
    return t, forces, gamma


def _spectrum(planets=None, ring_teeth=91, speed=SPEED, angles=None, window=None, revolutions=1):
    angles = 2 * np.pi * np.arange(planets) / planets if angles is None else np.asarray(angles, dtype=float)
    t, forces, _ = _forces(angles, ring_teeth, speed)
    signal = sensor_signal(t, forces, angles, speed, ring_teeth, sensor_angle=SENSOR, revolutions=revolutions,
                           window=window)
    return signal.spectrum()


def _amplitudes(spectrum, orders):
    return np.array([spectrum.amplitude_at_order(p) for p in orders])


def _orders_near_mesh_harmonics(ring_teeth):
    return [m * ring_teeth + k for m in (1, 2) for k in range(-SPAN, SPAN + 1)]


@pytest.mark.parametrize("planets, ring_teeth, speed", [(3, 91, SPEED), (4, 90, SPEED), (5, 91, SPEED), (5, 90, -SPEED),
                                                        (6, 93, SPEED)])
def test_equally_spaced_planets_only_orders_that_are_multiples_of_n(planets, ring_teeth, speed):
    """McFadden & Smith (1985): equally spaced planets — every line at an order p with N ∤ p vanishes (below 1e-12
    of the largest), every order p = m Z_r + k (m = 1, 2; |k| ≤ 6) with N | p is present (above 1e-6)."""
    spectrum = _spectrum(planets, ring_teeth, speed)
    largest = spectrum.amplitudes[1:].max()
    orders = np.arange(1, 2 * ring_teeth + 2 * planets)
    amplitudes = _amplitudes(spectrum, orders)
    assert np.all(amplitudes[orders % planets != 0] < 1e-12 * largest)
    near = np.array(_orders_near_mesh_harmonics(ring_teeth))
    assert np.all(_amplitudes(spectrum, near[near % planets == 0]) > 1e-6 * largest)


@pytest.mark.parametrize("planets, ring_teeth", [(3, 90), (4, 92), (5, 90)])
def test_in_phase_meshes_keep_the_mesh_harmonics_with_symmetric_sidebands(planets, ring_teeth):
    """McFadden & Smith (1985): in-phase meshes (N | Z_r) — the mesh harmonics m Z_r are the largest lines near them,
    and the sidebands m Z_r ± jN have equal amplitudes (to 1e-9)."""
    spectrum = _spectrum(planets, ring_teeth)
    for m in (1, 2):
        centre = m * ring_teeth
        near = _amplitudes(spectrum, range(centre - SPAN, centre + SPAN + 1))
        assert spectrum.amplitude_at_order(centre) == near.max()
        for j in (1, 2):
            upper, lower = (spectrum.amplitude_at_order(centre + s * j * planets) for s in (1, -1))
            assert upper > 0 and upper == pytest.approx(lower, rel=1e-9)


@pytest.mark.parametrize("planets, ring_teeth, present, absent", [(3, 91, 90, 92), (4, 91, 92, 90), (5, 91, 90, 92),
                                                                  (5, 92, 95, 89)])
def test_sequential_phasing_suppresses_the_mesh_frequency_and_makes_sidebands_asymmetric(planets, ring_teeth, present,
                                                                                          absent):
    """McFadden & Smith (1985): sequentially phased meshes (N ∤ Z_r) — the tooth-meshing line Z_r vanishes and the
    sidebands sit at Z_r + k with Z_r + k ≡ 0 (mod N): one of two lines equally far from Z_r exists, its mirror not."""
    spectrum = _spectrum(planets, ring_teeth)
    largest = spectrum.amplitudes[1:].max()
    assert spectrum.amplitude_at_order(ring_teeth) < 1e-12 * largest
    assert spectrum.amplitude_at_order(present) > 1e-3 * largest
    assert spectrum.amplitude_at_order(absent) < 1e-12 * largest
    assert abs(present - ring_teeth) == abs(absent - ring_teeth)


@pytest.mark.parametrize("ring_teeth, positions, in_phase", [(90, [0, 28, 64, 92], True), (91, [0, 28, 61, 89], False),
                                                             (91, [0, 38, 81], False)])
def test_unequally_spaced_planets_add_sidebands_at_other_orders(ring_teeth, positions, in_phase):
    """Inalpolat & Kahraman (2009): unequally spaced planets (ψ_n = 2π j_n/(Z_s + Z_r), Z_s + Z_r = 120, as the
    assembly condition places them) — a line at every order m Z_r + k (|k| ≤ 6) whose planet sum Σ_n e^{ipψ_n} is
    not zero, which now includes most orders N does not divide; where the sum vanishes (by accident of the
    spacing, e.g. p = 180 for j = 0, 28, 61, 89) so does the line. In-phase meshes (Z_r j_n/120 integers) keep the
    mesh harmonic as the largest line near it; sequentially phased ones weaken it by |Σ_n e^{i Z_r ψ_n}|/N."""
    angles = 2 * np.pi * np.array(positions) / 120
    spectrum = _spectrum(angles=angles, ring_teeth=ring_teeth)
    largest = spectrum.amplitudes[1:].max()
    near = np.array(_orders_near_mesh_harmonics(ring_teeth))
    sums = np.abs(np.exp(1j * near[:, None] * angles[None, :]).sum(axis=1))
    amplitudes = _amplitudes(spectrum, near)
    assert np.all(amplitudes[sums > 1e-6] > 1e-6 * largest)
    assert np.all(amplitudes[sums < 1e-9] < 1e-12 * largest)
    other = near % len(positions) != 0
    assert np.count_nonzero(amplitudes[other] > 1e-6 * largest) >= 0.9 * np.count_nonzero(other)
    around = _amplitudes(spectrum, range(ring_teeth - SPAN, ring_teeth + SPAN + 1))
    planet_sum = abs(np.exp(1j * ring_teeth * angles).sum())
    if in_phase:
        assert planet_sum == pytest.approx(len(positions), rel=1e-12)
        assert spectrum.amplitude_at_order(ring_teeth) == around.max()
    else:
        assert planet_sum < 0.9 * len(positions)


def test_diametrically_opposite_planet_pairs_remove_the_odd_orders():
    """Unequal spacing with a symmetry of its own: two diametrically opposite pairs (ψ, ψ + π) give
    Σ_n e^{ipψ_n} = (1 + e^{ipπ}) Σ_pairs e^{ipψ} = 0 for odd p — no odd order exists (1e-12), while the even
    orders near the mesh harmonics do wherever the pairs' own sum does not vanish."""
    angles = 2 * np.pi * np.array([0, 25, 60, 85]) / 120
    spectrum = _spectrum(angles=angles, ring_teeth=90)
    largest = spectrum.amplitudes[1:].max()
    near = np.array(_orders_near_mesh_harmonics(90))
    assert np.all(_amplitudes(spectrum, near[near % 2 == 1]) < 1e-12 * largest)
    even = near[near % 2 == 0]
    pairs = np.abs(1 + np.exp(1j * even * angles[1]))
    assert np.all(_amplitudes(spectrum, even[pairs > 1e-6]) > 1e-6 * largest)
    assert np.count_nonzero(pairs > 1e-6) >= len(even) - 2


def _window_harmonics(window, count=SPAN + 2, points=4096):
    """W_k = (1/2π) ∫ w(φ) e^{−ikφ} dφ by the trapezoidal rule (spectrally exact for a smooth periodic window)."""
    phi = 2 * np.pi * np.arange(points) / points
    values = window(phi)
    return {k: complex(np.mean(values * np.exp(-1j * k * phi))) for k in range(-count, count + 1)}


@pytest.mark.parametrize("window, angles, speed", [
    (VonMisesWindow(), 2 * np.pi * np.arange(5) / 5, SPEED),
    (VonMisesWindow(math.pi / 6), 2 * np.pi * np.array([0, 28, 61, 89]) / 120, -SPEED),
])
def test_signal_equals_its_fourier_series(window, angles, speed):
    """s(t) = Σ_n w(ψ_n + Ω_c t − θ_s) F_n(t) against its Fourier series Σ_{m,k} a_m W_k e^{ik(ψ_n − θ_s)} e^{2πimγ_n}
    at the orders p = m Z_r + σk: every line within 1e-9 of the largest."""
    ring_teeth = 91
    t, forces, gamma = _forces(angles, ring_teeth, speed)
    signal = sensor_signal(t, forces, angles, speed, ring_teeth, sensor_angle=SENSOR, window=window)
    spectrum = signal.spectrum()
    harmonics = _window_harmonics(window)
    sigma = int(np.sign(speed))
    coefficients: dict[int, complex] = {}
    for m in range(-3, 4):
        a = AMPLITUDES[0] if m == 0 else 0.5 * AMPLITUDES[abs(m)] * np.exp(1j * np.sign(m) * PHASES[abs(m)])
        for k, w in harmonics.items():
            p = m * ring_teeth + sigma * k
            term = a * w * np.sum(np.exp(1j * k * (angles - SENSOR)) * np.exp(2j * np.pi * m * gamma))
            coefficients[p] = coefficients.get(p, 0.0) + term
    orders = [p for p in coefficients if p > 0]
    predicted = np.array([2 * abs(coefficients[p]) for p in orders])
    largest = spectrum.amplitudes[1:].max()
    np.testing.assert_allclose(_amplitudes(spectrum, orders), predicted, rtol=0, atol=1e-9 * largest)
    assert spectrum.amplitude_at_order(0) == pytest.approx(abs(coefficients[0]), rel=1e-9)


def test_more_revolutions_keep_the_lines_at_integer_orders():
    """Over R = 3 carrier revolutions the signal repeats: the same lines at the integer orders (1e-9), nothing between."""
    one, three = _spectrum(5, 91), _spectrum(5, 91, revolutions=3)
    orders = np.arange(0, 200)
    np.testing.assert_allclose(_amplitudes(three, orders), _amplitudes(one, orders), rtol=1e-9, atol=1e-9)
    between = np.abs(three.orders - np.round(three.orders)) > 0.1
    assert three.amplitudes[between].max() < 1e-9 * three.amplitudes[1:].max()


def test_windows():
    """The von Mises window is 1 at the sensor and ½ at ± its half width; the Hann window of width W vanishes
    beyond ±W/2 and its harmonics vanish where kW/2π is an integer ≥ 2 (here W = π: k = ±4, ±6)."""
    mises = VonMisesWindow(math.pi / 5)
    assert mises(np.array(0.0)) == pytest.approx(1.0)
    assert mises(np.array([math.pi / 5, -math.pi / 5])) == pytest.approx([0.5, 0.5], rel=1e-12)
    assert min(abs(w) for w in _window_harmonics(mises).values()) > 0
    hann = HannWindow(math.pi)
    assert hann(np.array([0.0, math.pi / 2 + 1e-9, 2 * math.pi - 0.1])) == pytest.approx([1.0, 0.0, np.cos(0.1) ** 2])
    harmonics = _window_harmonics(hann, points=1 << 16)
    assert abs(harmonics[4]) < 1e-6 * abs(harmonics[0]) and abs(harmonics[6]) < 1e-6 * abs(harmonics[0])
    assert abs(harmonics[3]) > 1e-3 * abs(harmonics[0])
    assert wrapped_angle(np.array([3 * math.pi, -3 * math.pi + 0.1])) == pytest.approx([math.pi, -math.pi + 0.1])


@pytest.mark.parametrize("change, message", [
    (dict(forces=np.ones((64, 4))), "forces of shape"),
    (dict(times=np.arange(60) * 0.01, forces=np.ones((60, 5))), "whole mesh periods"),
    (dict(carrier_speed=0.0), "carrier_speed"),
    (dict(ring_teeth=0), "ring_teeth"),
    (dict(revolutions=0), "revolutions"),
])
def test_bad_input_is_refused_with_the_argument(change, message):
    """Forces not matching the planets, histories that are not whole mesh periods, a zero speed: refused by name."""
    angles = 2 * np.pi * np.arange(5) / 5
    t, forces, _ = _forces(angles, 91, SPEED)
    arguments = dict(times=t, forces=forces, planet_angles=angles, carrier_speed=SPEED, ring_teeth=91, revolutions=1)
    arguments.update(change)
    with pytest.raises((AnalysisError, ModelError), match=message):
        sensor_signal(arguments.pop("times"), arguments.pop("forces"), arguments.pop("planet_angles"),
                      arguments.pop("carrier_speed"), arguments.pop("ring_teeth"), **arguments)
    with pytest.raises(ModelError, match="half_width"):
        VonMisesWindow(0.0)
    with pytest.raises(ModelError, match="width"):
        HannWindow(7.0)


# ----------------------------------------------------------------------------------------------- the 5-MW stage
#: Integration steps and outputs per mesh period: a multiple of N = 5, so each planet's mesh phase (multiples of
#: T_m/5) falls on whole steps and samples and the planets' discretised forces are the same up to the shift.
STEPS = 320
PIN_ERROR = "planet1_bearing.e_y"
ERROR = -1e-5  # m, tangential pin position error of planet 1


@pytest.fixture(scope="module")
def five_mw():
    """The 5-MW stage (rigid ring), its steady state without and with a tangential pin error of 10 and 20 µm."""
    stage = build_stage(load_stage(CONFIGS / "five_mw.toml", {"ring.model": "rigid"}))
    model = stage.system.assemble()
    simulator = Simulator(model, "hht")
    spectra = {}
    for error in (0.0, ERROR, 2 * ERROR):
        response = stage_response(stage, model, simulator, values={PIN_ERROR: error}, periods=1,
                                  steps_per_period=STEPS, outputs_per_period=STEPS)
        spectra[error] = (response, stage_sensor_signal(stage, response, sensor_angle=SENSOR).spectrum())
    return stage, spectra, model


def test_five_mw_sensor_spectrum_follows_the_equal_spacing_rules(five_mw):
    """5-MW stage, no errors (N = 5, Z_r = 91, sequentially phased): lines only at orders that are multiples of 5
    (others below 1e-9 of the largest); the mesh frequency (order 91) is suppressed, its sidebands 90 and 95 exist
    (k = −1, +4), the mirror 92 of 90 does not (McFadden & Smith 1985)."""
    stage, spectra, _ = five_mw
    _, spectrum = spectra[0.0]
    largest = spectrum.amplitudes[1:].max()
    orders = np.arange(1, 3 * 91 + 10)
    amplitudes = _amplitudes(spectrum, orders)
    assert np.all(amplitudes[orders % 5 != 0] < 1e-9 * largest)
    assert spectrum.amplitude_at_order(91) < 1e-9 * largest
    assert spectrum.amplitude_at_order(90) > 1e-3 * largest and spectrum.amplitude_at_order(95) > 1e-4 * largest
    assert spectrum.amplitude_at_order(92) < 1e-9 * largest
    assert spectrum.planets == stage.spec.planets and spectrum.mesh_frequency == pytest.approx(stage.mesh_frequency())


def test_a_pin_error_adds_the_sidebands_of_an_unequal_load_share(five_mw):
    """A tangential pin error on planet 1 changes its load share (Inalpolat & Kahraman 2010): lines at orders that
    5 does not divide appear — carrier harmonics 2, 3 and sidebands 88, 93 of the mesh frequency above 1e-3 of the
    largest line — proportional to the error (the model is linear: twice the error, twice the line, to 1e-6); the
    low carrier harmonics are the window's harmonics W_p times the planet sum of the mean loads, 2|W_p Σ_n F̄_n
    e^{iσpψ_n}| (to 1e-6). The floating sun takes up the first circumferential harmonic of the load pattern, so
    the added orders are those ≡ ±2 (mod 5)."""
    stage, spectra, _ = five_mw
    _, clean = spectra[0.0]
    response, single = spectra[ERROR]
    _, double = spectra[2 * ERROR]
    largest = single.amplitudes[1:].max()
    added = [2, 3, 88, 93]
    for p in added:
        assert clean.amplitude_at_order(p) < 1e-9 * largest
        assert single.amplitude_at_order(p) > 1e-3 * largest
        assert double.amplitude_at_order(p) == pytest.approx(2 * single.amplitude_at_order(p), rel=1e-6)
    harmonics = _window_harmonics(VonMisesWindow())
    mean = response.forces["ring_planet"].mean(axis=0)
    sigma = np.sign(stage.spec.operating.carrier_speed)
    for p in (1, 2, 3, 4):
        expected = 2 * abs(harmonics[p] * np.sum(mean * np.exp(1j * sigma * p * (stage.planet_angles - SENSOR))))
        assert single.amplitude_at_order(p) == pytest.approx(expected, rel=1e-6, abs=1e-9 * largest)
