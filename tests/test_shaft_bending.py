"""Bending of a simply supported hollow shaft: Timoshenko closed form, Euler–Bernoulli and Rayleigh limits.

Closed form (docs/validation.md, §5.3; Timoshenko 1921, e.g. Han, Benaroya & Wei 1999, J. Sound
Vib. 225:935–988): for w = W sin βz, β = nπ/L, the bending frequency is the lower root of

    (ρ²I/κG) ω⁴ − [ρA + ρIβ²(1 + E/κG)] ω² + EIβ⁴ = 0.

Rigid in shear (κG → ∞) this is the Rayleigh beam ω² = EIβ⁴/(ρA + ρIβ²); without rotary inertia as
well, the Euler–Bernoulli beam ω² = EIβ⁴/(ρA).

Simple supports: x = y = 0 at both end nodes, rotations free (the moment-free ends of the sine modes).
Each bending plane is tested alone (the other coordinates grounded), so the y–z plane's convention
ψ = −θx is exercised too.

Mass rules (components/shaft/timoshenko.py). With a uniform mesh the discrete simply supported modes are
sampled sines, so their frequencies are the flexural branch of the element's Bloch dispersion relation at
θ = kh = nπ/N (tested below); that relation is what the blended weights are derived from.

* mass="blended" (α_t = ½ translational, α_r = √Φ/(√Φ + √(1+Φ)) rotary): fourth-order
  convergence for the Timoshenko beam (also where shear dominates), sixth order in the Euler–Bernoulli
  limit, fourth in the Rayleigh limit. With 10 elements modes 1–3 are within 0.5 % for the slender
  (≤ 0.005 %) and for the deep section (−0.0001 %, −0.008 %, −0.073 %).
* mass="consistent": the Friedman–Kosmatka element has constant shear strain per element, so where shear
  dominates its frequency error is second order (like a linear shear bar); in the Euler–Bernoulli limit
  (Hermite cubic) it is fourth order. For the deep section (L/D = 4, shear lowers mode 3 by 44 %) 10
  elements give 0.07 %, 0.69 %, 2.2 %: mode 1 only within 0.5 %, all three from 40 elements.

Simple supports are where the blended mass is at its best (its ends do not translate); free and cantilever
ends, and which rule is the default, are in tests/test_shaft_end_conditions.py.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
import scipy.linalg as la

from components.shaft import ShaftMaterial, ShaftSegment, TimoshenkoShaft
from components.shaft import section
from gearsym import System, modal_analysis

E, NU, RHO = 206e9, 0.3, 7850.0
G = E / (2 * (1 + NU))
SLENDER = (2.0, 0.05, 0.03)   # L, D, d [m]: L/D = 40
DEEP = (1.0, 0.25, 0.15)      # L/D = 4
PLANES = {"xz": ("x", "theta_y"), "yz": ("y", "theta_x")}


@lru_cache(maxsize=None)
def simply_supported(geometry, elements, plane="xz", rule="hutchinson", rotary_inertia=True, mass="blended"):
    """(frequencies [Hz], lateral nodal shapes, node z) of the simply supported shaft, one plane free."""
    length, outer, inner = geometry
    shaft = TimoshenkoShaft("beam", [ShaftSegment(length, outer, inner, elements)], ShaftMaterial(E, NU, RHO),
                            shear_coefficient=rule, rotary_inertia=rotary_inertia, mass=mass)
    system = System()
    system.add(shaft)
    lateral, rotation = PLANES[plane]
    grounded = [c for c in shaft.coordinates if c.name.split(".")[-1] not in (lateral, rotation)]
    grounded += [shaft.node_coordinate(1, lateral), shaft.node_coordinate(shaft.node_count, lateral)]
    system.ground(*grounded)
    model = system.assemble([])
    result = modal_analysis(model)
    rows = [model.coordinate_index(shaft.node_coordinate(i, lateral).name) for i in range(2, shaft.node_count)]
    return result.frequencies_hz, result.shapes[rows, :], shaft.stations[1:-1]


def errors(geometry, elements, mass="blended", rule="hutchinson", plane="xz", shear=True, rotary=True):
    """Relative errors of modes 1–3 against the closed form (rigid in shear when ``shear`` is False)."""
    f = simply_supported(geometry, elements, plane, rule if shear else None, rotary, mass)[0][:3]
    return f / closed_form(geometry, rule=rule, shear=shear, rotary=rotary) - 1


def closed_form(geometry, count=3, rule="hutchinson", shear=True, rotary=True):
    """Lower-root bending frequencies [Hz] of the simply supported beam (module doc)."""
    length, outer, inner = geometry
    A, I = section.area(outer, inner), section.second_moment_of_area(outer, inner)
    out = []
    for n in range(1, count + 1):
        beta = n * np.pi / length
        if shear:
            kG = section.shear_coefficient(rule, NU, outer, inner) * G
            roots = np.roots([RHO**2 * I / kG, -(RHO * A + RHO * I * beta**2 * (1 + E / kG)), E * I * beta**4])
            omega2 = np.min(roots.real)
        else:
            omega2 = E * I * beta**4 / (RHO * A + (RHO * I * beta**2 if rotary else 0.0))
        out.append(np.sqrt(omega2) / (2 * np.pi))
    return np.array(out)


def _assert_sine_modes(shapes, z, length, count=3):
    """Mode k has the shape sin(kπz/L) at the nodes (so the modes compared are the right ones)."""
    for k in range(count):
        sine = np.sin((k + 1) * np.pi * z / length)
        correlation = abs(shapes[:, k] @ sine) / (np.linalg.norm(shapes[:, k]) * np.linalg.norm(sine))
        assert correlation > 0.999


@pytest.mark.parametrize("mass", ["blended", "consistent"])
@pytest.mark.parametrize("plane", ["xz", "yz"])
@pytest.mark.parametrize("rule", ["hutchinson", "cowper"])
def test_simply_supported_slender_timoshenko_beam_10_elements(plane, rule, mass):
    """Slender hollow shaft (L/D = 40): modes 1–3 within 0.5 % of the closed form with 10 elements, either
    mass, and closer to Timoshenko than the shear effect itself for mode 3 (EB is 1.2 % above): by 1/5
    consistent (0.12 %), by 1/100 blended (−0.004 %)."""
    f, shapes, z = simply_supported(SLENDER, 10, plane, rule, True, mass)
    exact = closed_form(SLENDER, rule=rule)
    error = f[:3] / exact - 1
    assert np.all(np.abs(error) < 0.005), error
    _assert_sine_modes(shapes, z, SLENDER[0])
    shear_effect = closed_form(SLENDER, shear=False, rotary=False)[2] / exact[2] - 1
    assert abs(error[2]) < (0.01 if mass == "blended" else 0.2) * shear_effect


@pytest.mark.parametrize("plane", ["xz", "yz"])
@pytest.mark.parametrize("rule", ["hutchinson", "cowper"])
def test_simply_supported_deep_timoshenko_beam_10_elements(plane, rule):
    """Deep hollow shaft (L/D = 4, m = 0.6), blended mass: modes 1–3 within 0.5 % of the closed
    form with 10 elements (the required accuracy; measured −0.0001 %, −0.008 %, −0.073 % Hutchinson), below it,
    and the sine modes; the errors are < 1/500 of the shear effect (EB 12–78 % above)."""
    exact = closed_form(DEEP, rule=rule)
    f10, shapes, z = simply_supported(DEEP, 10, plane, rule)
    error = f10[:3] / exact - 1
    assert np.all(np.abs(error) < 0.005), error
    assert np.all(error < 0)
    _assert_sine_modes(shapes, z, DEEP[0])
    shear_effect = closed_form(DEEP, rule=rule, shear=False, rotary=False) / exact - 1
    assert np.all(np.abs(error) < shear_effect / 500)


@pytest.mark.parametrize("plane", ["xz", "yz"])
def test_simply_supported_deep_timoshenko_beam_consistent_mass(plane):
    """mass="consistent", deep shaft: mode 1 within 0.5 % with 10 elements but not modes 2–3 (0.69 %, 2.2 %),
    modes 1–3 within 0.5 % with 40; the 10-element errors are < 1/20 of the shear effect."""
    exact = closed_form(DEEP)
    f10, shapes, z = simply_supported(DEEP, 10, plane, mass="consistent")
    error_10 = f10[:3] / exact - 1
    assert abs(error_10[0]) < 0.005 and np.all(np.abs(error_10[1:]) > 0.005)
    _assert_sine_modes(shapes, z, DEEP[0])
    shear_effect = closed_form(DEEP, shear=False, rotary=False) / exact - 1
    assert np.all(np.abs(error_10) < shear_effect / 20)
    error_40 = errors(DEEP, 40, "consistent", plane=plane)
    assert np.all(np.abs(error_40) < 0.005), error_40


@pytest.mark.parametrize("geometry", [SLENDER, DEEP], ids=["slender", "deep"])
def test_timoshenko_beam_convergence_order(geometry):
    """Observed order log2(e_n/e_2n), 10 → 20 → 40 elements. Deep shaft, modes 1–3: blended in
    [3.9, 4.2], consistent in [1.9, 2.1] (constant shear strain per element). Slender shaft (Φ = 0.27 at
    10 elements, between the Euler–Bernoulli and the shear regime), modes 2–3 from 10 to 20: blended
    above 5, consistent in [2.4, 2.7] — the order of the consistent mass rises to 4 only as Φ → 0."""
    if geometry is DEEP:
        for mass, low, high in (("blended", 3.9, 4.2), ("consistent", 1.9, 2.1)):
            e = [errors(DEEP, n, mass) for n in (10, 20, 40)]
            for coarse, fine in zip(e, e[1:]):
                order = np.log2(coarse / fine)
                assert np.all((order > low) & (order < high)), (mass, order)
    else:
        blended = np.log2(errors(SLENDER, 10)[1:] / errors(SLENDER, 20)[1:])
        consistent = np.log2(errors(SLENDER, 10, "consistent")[1:] / errors(SLENDER, 20, "consistent")[1:])
        assert np.all(blended > 5.0), blended
        assert np.all((consistent > 2.4) & (consistent < 2.7)), consistent


@pytest.mark.parametrize("geometry", [SLENDER, DEEP], ids=["slender", "deep"])
def test_euler_bernoulli_limit_rigid_in_shear_without_rotary_inertia(geometry):
    """shear_coefficient=None, rotary_inertia=False: ω = β²√(EI/ρA) (Euler–Bernoulli); modes 1–3 within
    0.1 % with 10 elements (Hermite cubic), either mass. Consistent: fourth-order convergence 10 → 20
    (observed order in [3.8, 4.2]). Blended (α_t = ½): the θ⁴ dispersion term cancels and the next one,
    λ_h/λ − 1 = −θ⁶/10800 (components/shaft/timoshenko.py, Φ = 0), predicts the errors −θ⁶/21600 of modes 2–3
    within 15 % (mode 1 is at the solver's precision). For the deep section the Timoshenko value is 12–78 %
    lower, so this checks the switch itself."""
    consistent = [errors(geometry, n, "consistent", shear=False, rotary=False) for n in (10, 20)]
    assert np.all(np.abs(consistent[0]) < 0.001), consistent[0]
    order = np.log2(consistent[0] / consistent[1])
    assert np.all((order > 3.8) & (order < 4.2)), order
    blended = errors(geometry, 10, shear=False, rotary=False)
    assert np.all(np.abs(blended) < 0.001), blended
    theta = np.arange(1, 4) * np.pi / 10
    assert np.allclose(blended[1:], -theta[1:] ** 6 / 21600, rtol=0.15), blended


@pytest.mark.parametrize("mass", ["blended", "consistent"])
def test_rayleigh_beam_limit_rigid_in_shear_with_rotary_inertia(mass):
    """shear_coefficient=None with rotary inertia: ω² = EIβ⁴/(ρA + ρIβ²) (Rayleigh beam), deep section,
    modes 1–3 within 0.1 % with 10 elements (the rotary term lowers mode 3 by 18 % here), either mass;
    fourth-order convergence 10 → 20 → 40 (modes 2–3, order in [3.7, 4.2]). Blended: Φ = 0 gives α_r = 0,
    the consistent rotary mass, which the R²θ⁶ dispersion term requires (α_r = ½ would be second order)."""
    exact = closed_form(DEEP, shear=False, rotary=True)
    error = simply_supported(DEEP, 10, "yz", None, True, mass)[0][:3] / exact - 1
    assert np.all(np.abs(error) < 0.001), error
    rotary_effect = 1 - exact[2] / closed_form(DEEP, shear=False, rotary=False)[2]
    assert rotary_effect > 0.15
    e = [errors(DEEP, n, mass, shear=False)[1:] for n in (10, 20, 40)]
    for coarse, fine in zip(e, e[1:]):
        order = np.log2(coarse / fine)
        assert np.all((order > 3.7) & (order < 4.2)), order


# ---------------------------------------------------------------- dispersion relation (Bloch waves)
XZ = [0, 4, 6, 10]  # (x_a, θy_a, x_b, θy_b) of a one-element shaft: w = x, ψ = θy


def element_xz(length, outer, inner, rule, mass):
    """Kernel-derived K, M of one element, x–z bending block."""
    shaft = TimoshenkoShaft("e", [ShaftSegment(length, outer, inner, 1)], ShaftMaterial(E, NU, RHO),
                            shear_coefficient=rule, mass=mass)
    system = System()
    system.add(shaft)
    mats = system.assemble([]).matrices()
    return mats.K.toarray()[np.ix_(XZ, XZ)], mats.M.toarray()[np.ix_(XZ, XZ)]


def flexural_branch(K, M, theta):
    """Lower ω² of the Bloch wave u_j = U e^{ijθ} on a uniform chain of these elements."""
    a, b = [0, 1], [2, 3]
    phase = np.exp(1j * theta)
    symbol = lambda X: X[np.ix_(a, a)] + X[np.ix_(b, b)] + X[np.ix_(a, b)] * phase + X[np.ix_(b, a)] / phase  # noqa: E731
    return la.eigh(symbol(K), symbol(M), eigvals_only=True)[0]


def continuum_omega2(outer, inner, rule, k):
    """Lower root ω² of the Timoshenko (rule None: Rayleigh) dispersion relation at wave number k."""
    A, I = section.area(outer, inner), section.second_moment_of_area(outer, inner)
    if rule is None:
        return E * I * k**4 / (RHO * A + RHO * I * k**2)
    kG = section.shear_coefficient(rule, NU, outer, inner) * G
    return np.min(np.roots([RHO**2 * I / kG, -(RHO * A + RHO * I * k**2 * (1 + E / kG)), E * I * k**4]).real)


@pytest.mark.parametrize("mass", ["blended", "consistent"])
def test_simply_supported_frequencies_are_the_bloch_flexural_branch(mass):
    """Uniform mesh, simple supports: the discrete modes are sampled sines, so the frequencies of modes 1–3
    equal the flexural branch of the element's dispersion relation at θ = nπ/N (1e-10): the dispersion
    analysis of components/shaft/timoshenko.py applies to the benchmark exactly."""
    length, outer, inner = DEEP
    K, M = element_xz(length / 10, outer, inner, "hutchinson", mass)
    bloch = [np.sqrt(flexural_branch(K, M, n * np.pi / 10)) / (2 * np.pi) for n in (1, 2, 3)]
    assert np.allclose(simply_supported(DEEP, 10, mass=mass)[0][:3], bloch, rtol=1e-10, atol=0)


@pytest.mark.parametrize(
    "length, outer, inner, rule",
    [(0.3, 0.05, 0.0, None), (0.3, 0.05, 0.0, "hutchinson"), (0.1, 0.05, 0.03, "hutchinson"),
     (0.1, 0.25, 0.15, "hutchinson")],
    ids=["phi=0", "phi=0.06", "phi=1.1", "phi=27"],
)
def test_dispersion_error_of_the_two_mass_rules(length, outer, inner, rule):
    """The derivation of the blended weights (components/shaft/timoshenko.py), checked on the kernel's element:
    at fixed Φ (one element), consistent mass: λ_h/λ − 1 = (1 + 5Φ) θ⁴/720 + O(θ⁶) (within 4 % at θ = 0.1);
    blended: that term cancels (|error| < 1e-3 of the consistent one) and the error is O(θ⁶) (observed order
    from θ = 0.1 to 0.2 in [5.8, 6.3])."""
    A, I = section.area(outer, inner), section.second_moment_of_area(outer, inner)
    phi = 0.0 if rule is None else 12 * E * I / (section.shear_coefficient(rule, NU, outer, inner) * G * A * length**2)
    error = {}
    for mass in ("consistent", "blended"):
        K, M = element_xz(length, outer, inner, rule, mass)
        error[mass] = np.array([flexural_branch(K, M, t) / continuum_omega2(outer, inner, rule, t / length) - 1
                                for t in (0.1, 0.2)])
    assert error["consistent"][0] / 1e-4 == pytest.approx((1 + 5 * phi) / 720, rel=0.04)
    assert abs(error["blended"][0]) < 1e-3 * error["consistent"][0]
    order = np.log2(error["blended"][1] / error["blended"][0])
    assert 5.8 < order < 6.3, order
