"""Time-varying mesh stiffness, shared mesh harmonics and transmission error
(components.gears.stiffness, .harmonics, .transmission_error).

Sources: docs/validation.md, §6 (ε_α 1.466/1.608, ε_β 0.609, ε_γ 2.08/2.22: the rectangular
wave alternates 2 ↔ 3 tooth pairs); docs/paper-gaps.md, §2 (e(t) = E sin(2π f_m t + 2πγ) + e₀);
seed Table 1 (k̄_sp 8.65e9, k̄_rp 10.9e9 N/m, E 0.022 mm); Fourier-series facts: Parseval's identity
and the decay of coefficients of a function with jumps (1/h) or kinks (1/h²); the contact-line length
of a helical mesh in the plane of action (e.g. Velex & Maatar 1996), integrated here by brute force.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.gears import (
    ConstantShape,
    ContactLineWave,
    MeshHarmonics,
    RectangularWave,
    evaluate,
    mesh_stiffness,
    mesh_stiffness_fourier,
    period_mean,
    transmission_error,
)
from gearsym import TIME, ModelError, ca

# the stage (docs/validation.md, §6, recomputed by components.gears.geometry; see test_gear_geometry.py)
EPS_SP, EPS_RP, EPS_B = 1.4660103828945745, 1.608371956064994, 0.6091295630394242
F_MESH = 91 * 11.34 / 60  # 17.199 Hz (docs/paper-gaps.md, §2)

K = ca.SX.sym("k_mean")
F = ca.SX.sym("f_mesh")
G = ca.SX.sym("gamma")
VALUES = {K: 8.65e9, F: F_MESH, G: 0.37}

SHAPES = {
    "constant": ConstantShape(),
    "spur_sp": RectangularWave(EPS_SP),
    "spur_rp_ratio_1.3": RectangularWave(EPS_RP, level_ratio=1.3),
    "pairs_sp": RectangularWave(EPS_SP, EPS_B),
    "pairs_rp": RectangularWave(EPS_RP, EPS_B),
    "lines_sp": ContactLineWave(EPS_SP, EPS_B),
    "lines_rp": ContactLineWave(EPS_RP, EPS_B),
}


@pytest.mark.parametrize("name", list(SHAPES))
def test_time_mean_equals_mean_stiffness(name):
    """∫ k dt / T_m = k̄ over one mesh period for the exact wave (midpoint rule; error ≤ jump/samples)
    and for its Fourier series (exact for trigonometric polynomials), with symbolic k̄, f_m, γ."""
    shape = SHAPES[name]
    period = 1.0 / F_MESH
    exact = mesh_stiffness(shape, K, F, G)
    assert period_mean(exact, period, VALUES, samples=100000) == pytest.approx(8.65e9, rel=2e-5)
    series = mesh_stiffness_fourier(shape, K, MeshHarmonics(F, 40), G)
    assert period_mean(series, period, VALUES, samples=400) == pytest.approx(8.65e9, rel=1e-13)
    if isinstance(shape, RectangularWave):  # the levels themselves average to 1, exactly
        assert shape.low * (1 - shape.duty) + shape.high * shape.duty == pytest.approx(1.0, abs=1e-15)


def test_stage_pairs_alternate_two_and_three():
    """The helical pair count follows ε_γ: 2 ↔ 3 pairs for both meshes, 3 pairs for frac(ε_γ) of the period
    (0.075 sun–planet, 0.2175 ring–planet); a spur view with ε_α alone would give 1 ↔ 2."""
    phi = (np.arange(100000) + 0.5) / 100000
    for eps, fraction in ((EPS_SP, 0.07514), (EPS_RP, 0.21750)):
        wave = RectangularWave(eps, EPS_B)
        pairs = wave.pairs(phi)
        assert set(np.unique(pairs)) == {2, 3}
        assert np.mean(pairs == 3) == pytest.approx(fraction, abs=2e-5)
        assert wave.high / wave.low == pytest.approx(1.5, rel=1e-15)  # equal stiffness per pair
        assert set(np.unique(RectangularWave(eps).pairs(phi))) == {1, 2}


def test_default_levels_equal_stiffness_per_pair():
    """k_high/k_low = ⌈ε⌉/⌊ε⌋ by default, so k = (k̄/ε) × (number of pairs)."""
    wave = RectangularWave(EPS_SP)
    phi = np.linspace(0.0, 3.0, 3001)
    assert np.allclose(wave.value(phi), wave.pairs(phi) / EPS_SP, rtol=1e-15)


@pytest.mark.parametrize("name", ["spur_sp", "pairs_rp", "lines_sp", "lines_rp"])
def test_phase_shift_convention(name):
    """k(t; γ) = k(t + γ T_m; 0) (a mesh with phase γ runs γ T_m ahead), exact and Fourier forms."""
    shape = SHAPES[name]
    t = np.linspace(0.0, 0.2, 37) + 1e-4
    for build in (lambda g: mesh_stiffness(shape, K, F, g),
                  lambda g: mesh_stiffness_fourier(shape, K, MeshHarmonics(F, 25), g)):
        shifted = evaluate(build(G), t, VALUES)
        reference = evaluate(build(0.0), t + VALUES[G] / F_MESH, {K: VALUES[K], F: F_MESH})
        assert np.allclose(shifted, reference, rtol=1e-12)


def _parseval_error(shape, count):
    """‖S − S_H‖₂ over one period by Parseval: ∫S² − 1 − Σ_{h ≤ H} 2|C_h|²."""
    c = shape.complex_coefficients(count)
    return math.sqrt(max(shape.mean_square() - 1.0 - 2.0 * np.sum(np.abs(c) ** 2), 0.0))


@pytest.mark.parametrize("name, rate", [("spur_sp", -0.5), ("pairs_rp", -0.5), ("lines_sp", -1.5), ("lines_rp", -1.5)])
def test_fourier_series_converges_in_l2_at_the_expected_rate(name, rate):
    """L2 error of the H-term series: ∝ H^{-1/2} for the rectangular wave (jumps), ∝ H^{-3/2} for the
    contact-line wave (kinks); measured slope over H = 8 … 4096 within 0.1. The Parseval value is
    checked against direct quadrature of (S − S_H)² at H = 16 and 64."""
    shape = SHAPES[name]
    counts = 2 ** np.arange(3, 13)
    errors = np.array([_parseval_error(shape, h) for h in counts])
    slope = np.polyfit(np.log(counts), np.log(errors), 1)[0]
    assert slope == pytest.approx(rate, abs=0.1)
    assert np.all(np.diff(errors) < 0)
    phi = (np.arange(2**18) + 0.5) / 2**18
    exact = shape.value(phi)
    for h in (16, 64):
        direct = math.sqrt(np.mean((exact - shape.fourier_value(phi, h)) ** 2))
        assert direct == pytest.approx(_parseval_error(shape, h), rel=2e-3)


@pytest.mark.parametrize("name", ["spur_sp", "pairs_sp", "lines_rp"])
def test_fourier_coefficients_match_fft_of_the_wave(name):
    """C_h of the closed forms equal the discrete Fourier transform of the sampled exact wave."""
    shape = SHAPES[name]
    n = 2**16
    phi = np.arange(n) / n
    fft = np.fft.fft(shape.value(phi)) / n
    c = shape.complex_coefficients(10)
    tolerance = 5e-4 if isinstance(shape, RectangularWave) else 1e-8  # jumps: O(1/n) sampling error
    assert np.allclose(fft[1:11], c, atol=tolerance)
    assert fft[0].real == pytest.approx(1.0, abs=tolerance)


def test_contact_line_wave_is_the_contact_length():
    """The closed form equals the total length of contact lines integrated across the face by brute force
    (lines inclined by β_b in the plane of action, n_α(φ + w) pairs in each transverse slice w), its
    mean is ε_α b / cos β_b, it is constant for an integer overlap ratio, and it becomes the spur
    rectangular wave as ε_β → 0."""
    wave = ContactLineWave(EPS_SP, EPS_B)
    phi = np.linspace(0.0, 2.0, 401)
    slices = (np.arange(4000) + 0.5) / 4000 * EPS_B - EPS_B / 2
    spur = RectangularWave(EPS_SP)
    brute = np.array([np.mean(spur.pairs(p + slices)) for p in phi]) / EPS_SP
    assert np.allclose(wave.value(phi), brute, atol=3e-4)
    assert ContactLineWave(1.3, 1.0).value(phi) == pytest.approx(np.ones_like(phi), abs=1e-12)
    tiny = ContactLineWave(EPS_SP, 1e-7)
    off_jumps = (np.abs(((phi - spur.duty) + 0.5) % 1 - 0.5) > 1e-3) & (np.abs((phi + 0.5) % 1 - 0.5) > 1e-3)
    assert np.allclose(tiny.value(phi)[off_jumps], spur.value(phi)[off_jumps], atol=1e-6)
    assert np.allclose(ContactLineWave(EPS_SP, 0.0).value(phi), spur.value(phi))


def test_symbolic_and_numeric_shapes_agree():
    """shape.symbolic (SX, floor-based) equals shape.value at arbitrary cycle positions, also large φ."""
    x = ca.SX.sym("phi")
    phi = np.concatenate([np.linspace(-3.0, 3.0, 97), 1e4 + np.linspace(0.0, 1.0, 31)])
    for shape in SHAPES.values():
        f = ca.Function("s", [x], [shape.symbolic(x)])
        values = np.array(f.map(len(phi))(ca.DM(phi).T).full()).ravel()
        assert np.allclose(values, shape.value(phi), atol=1e-9)


def _count_trig(function: ca.Function) -> int:
    ops = {ca.OP_SIN, ca.OP_COS}
    return sum(function.instruction_id(k) in ops for k in range(function.n_instructions()))


def test_harmonics_are_shared_by_all_meshes():
    """Ten meshes (five sun, five ring phases) with 30 harmonics each from one MeshHarmonics evaluate
    exactly one sin and one cos of Ωt (numeric phases); with symbolic phases one more pair per mesh,
    for cos 2πγ and sin 2πγ only — never per harmonic."""
    harmonics = MeshHarmonics(F, 30)
    shape = SHAPES["lines_sp"]
    phases = [0.0, 0.8, 0.6, 0.4, 0.2] * 2
    meshes = [mesh_stiffness_fourier(shape, K, harmonics, g) for g in phases]
    meshes.append(transmission_error(2.2e-5, harmonics=harmonics, phase=0.8))
    f = ca.Function("k", [TIME, K, F], [ca.vertcat(*meshes)])
    assert _count_trig(f) == 2
    gammas = [ca.SX.sym(f"g{n}") for n in range(10)]
    meshes = [mesh_stiffness_fourier(shape, K, harmonics, g) for g in gammas]
    f = ca.Function("k", [TIME, K, F, *gammas], [ca.vertcat(*meshes)])
    assert _count_trig(f) == 2 + 2 * 10


def test_recurrence_harmonics_are_accurate():
    """Angle-addition harmonics equal direct cos(hΩt), sin(hΩt) for h ≤ 50 up to t = 100 s to 1e-10 —
    the rounding of the argument itself, h Ω t ε ≈ 5e5 · 1.1e-16 ≈ 6e-11, at the end."""
    t = np.linspace(0.0, 100.0, 53)
    fast, direct = MeshHarmonics(F_MESH, 50), MeshHarmonics(F_MESH, 50, recurrence=False)
    for h in (1, 2, 7, 50):
        for which in ("cos", "sin"):
            a = evaluate(getattr(fast, which)(h), t)
            b = evaluate(getattr(direct, which)(h), t)
            assert np.allclose(a, b, atol=1e-10)
            assert np.allclose(a[:3], b[:3], atol=3e-12)  # t ≤ 4 s: h Ω t ε ≈ 2e-12


def test_transmission_error_form_mean_and_phase():
    """e(t) = E sin(2π f_m t + 2πγ) + e₀ (docs/paper-gaps.md, §2): the formula, mean e₀ over a period, the shared-
    harmonics form equal to the direct one, and e(t; γ) = e(t + γ T_m; 0)."""
    amplitude, offset = 2.2e-5, 3e-6
    e = transmission_error(amplitude, F, G, offset)
    t = np.linspace(0.0, 0.3, 41)
    expected = amplitude * np.sin(2 * np.pi * F_MESH * t + 2 * np.pi * VALUES[G]) + offset
    assert np.allclose(evaluate(e, t, VALUES), expected, atol=1e-20, rtol=1e-13)
    assert period_mean(e, 1 / F_MESH, VALUES, samples=64) == pytest.approx(offset, rel=1e-12)
    shared = transmission_error(amplitude, phase=G, mean=offset, harmonics=MeshHarmonics(F, 3))
    assert np.allclose(evaluate(shared, t, VALUES), expected, atol=1e-20, rtol=1e-12)
    unshifted = transmission_error(amplitude, F, 0.0, offset)
    assert np.allclose(evaluate(unshifted, t + VALUES[G] / F_MESH, VALUES), expected, atol=1e-20, rtol=1e-12)


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: RectangularWave(0.95), "ε = 0.95 breaks the rule ε > 1"),
        (lambda: RectangularWave(1.0), "ε = 1 breaks the rule ε > 1"),
        (lambda: RectangularWave(1.4, level_ratio=0.5), "level_ratio = 0.5 breaks the rule level_ratio ≥ 1"),
        (lambda: RectangularWave(-1.4), "contact_ratio = -1.4 breaks the rule contact_ratio > 0"),
        (lambda: ContactLineWave(0.5, 0.3), "ε_γ > 1"),
        (lambda: ContactLineWave(1.5, -0.1), "overlap_ratio"),
        (lambda: MeshHarmonics(17.2, 0), "count ≥ 1"),
        (lambda: MeshHarmonics(-17.2, 3), "f_m > 0"),
        (lambda: mesh_stiffness_fourier(ConstantShape(), 1.0, MeshHarmonics(17.2, 3), count=5), "count ≤ 3"),
        (lambda: mesh_stiffness("rectangular", 1.0, 17.2), "StiffnessShape"),
        (lambda: transmission_error(-2e-5, 17.2), "E ≥ 0"),
        (lambda: transmission_error(2e-5), "frequency"),
        (lambda: evaluate(K * TIME, [0.0, 1.0]), "no value given for the symbol"),
    ],
)
def test_bad_stiffness_input(call, words):
    """Bad input raises ModelError naming the argument and the rule."""
    with pytest.raises(ModelError, match=words):
        call()


def test_shape_for_pair_of_the_stage():
    """shape_for_pair builds the named models from a pair's contact ratios: "rectangular" uses ε_γ
    (2 ↔ 3 pairs), "transverse_rectangular" ε_α (1 ↔ 2), "contact_line" (ε_α, ε_β); bad names fail."""
    from components.gears import SHAPE_MODELS, Gear, GearPair, shape_for_pair

    deg, mm = math.pi / 180, 1e-3
    common = dict(normal_module=23 * mm, normal_pressure_angle=25 * deg, helix_angle=5 * deg)
    pair = GearPair(Gear(29, face_width=505 * mm, hand=-1, **common), Gear(31, face_width=515 * mm, hand=1, **common))
    phi = (np.arange(1000) + 0.5) / 1000
    assert set(np.unique(shape_for_pair(pair, "rectangular").pairs(phi))) == {2, 3}
    assert set(np.unique(shape_for_pair(pair, "transverse_rectangular").pairs(phi))) == {1, 2}
    lines = shape_for_pair(pair, "contact_line")
    assert lines.contact_ratio == pair.transverse_contact_ratio and lines.overlap_ratio == pair.overlap_ratio
    assert isinstance(shape_for_pair(pair, "constant"), ConstantShape)
    assert shape_for_pair(pair, "rectangular", level_ratio=1.2).level_ratio == 1.2
    assert set(SHAPE_MODELS) == {"constant", "rectangular", "transverse_rectangular", "contact_line"}
    with pytest.raises(ModelError, match="model ∈"):
        shape_for_pair(pair, "square")
    with pytest.raises(ModelError, match="rectangular models only"):
        shape_for_pair(pair, "contact_line", level_ratio=1.2)
