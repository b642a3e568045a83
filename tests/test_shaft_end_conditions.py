"""Bending of free–free, cantilever and simply supported Timoshenko shafts against the exact frequencies.

Exact reference: the frequency equations of the uniform Timoshenko beam with simple end conditions (Huang
1961, "The effect of rotatory inertia and of shear deformation on the frequency and normal mode equations of
uniform beams with simple end conditions", J. Appl. Mech. 28:579–584), written numerically. In first-order
form, with the state y = (w, ψ, M, V), M = EI ψ′ and V = κGA (w′ − ψ), the free vibration at ω obeys

    w′ = ψ + V/(κGA),   ψ′ = M/(EI),   M′ = −V − ρI ω² ψ,   V′ = −ρA ω² w,

a system with constant coefficients: y(L) = exp(A(ω) L) y(0). An end condition sets two components to zero
(free: M = V = 0; clamped: w = ψ = 0; pinned: w = M = 0), and the natural frequencies are the roots of the
determinant of the 2 × 2 block of exp(A(ω) L) from the unconstrained components at z = 0 to the constrained
ones at z = L. Rigid in shear (κGA → ∞) it is the Rayleigh beam, without ρI the Euler–Bernoulli beam. The
reference is checked against the simply supported closed form and the Euler–Bernoulli roots.

The finite-element side: the kernel's element matrices (one element, its length and diameters as parameter
values) chained on a uniform mesh, checked once against the whole TimoshenkoShaft through modal_analysis.

What the tests establish (components/shaft/timoshenko.py states it):

* consistent mass (the default) gives upper bounds at every element count and end condition, converging at
  the element's rates: fourth order rigid in shear (the Hermite cubic), second where shear dominates;
* the blended mass's error at an end that translates is the nodal (trapezoidal) rule's Euler–Maclaurin
  boundary term, δω/ω = −α_t (h²/12) ρA [w w′]₀ᴸ / (ρA ∫w² + ρI ∫ψ²), second order — why the reported
  free–free shaft (OD 0.30, ID 0.10, L 1.5 m) with 10 elements came out 1.2 % low;
* where each rule is the more accurate, over 1, 2, 3, 5, 10, 20, 40 elements, modes 1–3, solid and hollow,
  slender and deep sections: no rule of the two wins everywhere.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
import scipy.linalg as la
from scipy.optimize import brentq
from threadpoolctl import threadpool_limits

from components.shaft import ShaftMaterial, ShaftSegment, TimoshenkoShaft
from components.shaft import section
from components.shaft.timoshenko import BLENDING_WEIGHT
from gearsym import System, modal_analysis

E, NU, RHO = 206e9, 0.3, 7850.0
G = E / (2 * (1 + NU))
#: Shafts (L, D, d) [m]: the reported free–free shaft, hollow and solid, slender (L/D = 40, 25) and deep (4, 2).
SHAFTS = {
    "issue": (1.5, 0.30, 0.10),
    "slender_hollow": (2.0, 0.05, 0.03),
    "slender_solid": (1.0, 0.04, 0.0),
    "deep_hollow": (1.0, 0.25, 0.15),
    "deep_solid": (0.5, 0.25, 0.0),
}
#: End conditions (z = 0, z = L) and the state components (w, ψ, M, V) each sets to zero.
ENDS = {"free": (2, 3), "clamped": (0, 1), "pinned": (0, 2)}
SUPPORTS = {"free-free": ("free", "free"), "cantilever": ("clamped", "free"), "simply supported": ("pinned", "pinned"),
            "clamped-clamped": ("clamped", "clamped")}
#: The nodal coordinates (w, ψ) = (x, θy) an end condition grounds.
GROUNDED = {"free": (), "clamped": (0, 1), "pinned": (0,)}
LADDER = (1, 2, 3, 5, 10, 20, 40)
MODES = 3


@pytest.fixture(autouse=True, scope="module")
def one_blas_thread():
    """The matrices here are 4 × 4 to 82 × 82: BLAS threads only add overhead (100× on a loaded machine)."""
    with threadpool_limits(limits=1):
        yield


def section_properties(outer: float, inner: float, shear: bool = True) -> tuple[float, float, float | None]:
    """A, I and κGA (Hutchinson's κ; None rigid in shear)."""
    A, I = section.area(outer, inner), section.second_moment_of_area(outer, inner)
    return A, I, (section.shear_coefficient("hutchinson", NU, outer, inner) * G * A if shear else None)


def state_matrix(omega: float | np.ndarray, shaft: tuple, shear: bool = True, rotary: bool = True) -> np.ndarray:
    """A(ω) of the first-order Timoshenko equations (module docstring) in ζ = z/L for the scaled state
    (w/L, ψ, M L/EI, V L²/EI), whose entries are of order one; ω may be an array (a stack of matrices)."""
    length, outer, inner = shaft
    A, I, kGA = section_properties(outer, inner, shear)
    omega2 = np.asarray(omega, dtype=float)[..., None, None] ** 2
    system = np.zeros(omega2.shape[:-2] + (4, 4))
    system[..., 0, 1], system[..., 1, 2], system[..., 2, 3] = 1.0, 1.0, -1.0
    system[..., 0, 3] = 0.0 if kGA is None else E * I / (kGA * length**2)
    system[..., 2, 1] = -(RHO * I if rotary else 0.0) * length**2 / (E * I) * omega2[..., 0, 0]
    system[..., 3, 0] = -RHO * A * length**4 / (E * I) * omega2[..., 0, 0]
    return system


def transfer_matrix(omega: float, shaft: tuple, fraction: float = 1.0, shear: bool = True, rotary: bool = True) -> np.ndarray:
    """exp(A(ω) ζ) from ζ = 0 to ζ = ``fraction`` (scaled state)."""
    return la.expm(state_matrix(omega, shaft, shear, rotary) * fraction)


def _block(transfer: np.ndarray, support: str) -> tuple[np.ndarray, list[int]]:
    """The 2 × 2 block(s) of the transfer matrix from the unconstrained components at ζ = 0 to the constrained
    ones at ζ = 1, and those unconstrained components."""
    left, right = SUPPORTS[support]
    free = [c for c in range(4) if c not in ENDS[left]]
    return transfer[..., ENDS[right], :][..., free], free


def _determinant(omega, shaft, support, shear, rotary):
    return np.linalg.det(_block(transfer_matrix(omega, shaft, 1.0, shear, rotary), support)[0])


@lru_cache(maxsize=None)
def exact_omega(shaft: tuple, support: str, count: int = MODES, shear: bool = True, rotary: bool = True) -> np.ndarray:
    """The lowest ``count`` non-zero roots ω [rad/s] of the frequency equation.

    Every root lies below the Euler–Bernoulli bound β L < (count + 1) π, so a scan in β L of 100 points per π
    (the transfer matrices by eigendecomposition, all at once) brackets them, and Brent's method refines each
    bracket on the matrix exponential (scipy.linalg.expm).
    """
    length, outer, inner = shaft
    A, I, _ = section_properties(outer, inner)
    scale = np.sqrt(E * I / (RHO * A)) / length**2  # ω = (β L)² scale
    grid = np.linspace(0.5, (count + 1) * np.pi, 100 * (count + 1)) ** 2 * scale
    values, vectors = np.linalg.eig(state_matrix(grid, shaft, shear, rotary))
    transfer = (vectors * np.exp(values)[:, None, :]) @ np.linalg.inv(vectors)
    signs = np.sign(np.linalg.det(_block(transfer.real, support)[0]))
    roots = []
    for a, b in zip(grid[:-1][signs[:-1] != signs[1:]], grid[1:][signs[:-1] != signs[1:]]):
        fa, fb = (_determinant(w, shaft, support, shear, rotary) for w in (a, b))
        if np.sign(fa) != np.sign(fb):
            roots.append(brentq(_determinant, a, b, args=(shaft, support, shear, rotary), xtol=1e-13 * b, rtol=1e-14))
    assert len(roots) >= count, f"found {len(roots)} of {count} roots for {shaft} {support}"
    return np.array(roots[:count])


@lru_cache(maxsize=None)
def _element_model(mass: str, shear: bool, rotary: bool):
    shaft = TimoshenkoShaft("e", [ShaftSegment(1.0, 0.25, 0.15, 1)], ShaftMaterial(E, NU, RHO),
                            shear_coefficient="hutchinson" if shear else None, rotary_inertia=rotary, mass=mass)
    system = System()
    system.add(shaft)
    return system.assemble(["e.segment_1.length", "e.segment_1.outer_diameter", "e.segment_1.inner_diameter"])


XZ = [0, 4, 6, 10]  # (x_a, θy_a, x_b, θy_b) of the element: w = x, ψ = θy


def element_matrices(length, outer, inner, mass, shear=True, rotary=True):
    """The kernel's K, M of one element, x–z bending block (w_a, ψ_a, w_b, ψ_b)."""
    values = {"e.segment_1.length": length, "e.segment_1.outer_diameter": outer, "e.segment_1.inner_diameter": inner}
    matrices = _element_model(mass, shear, rotary).static_matrices(values)
    return matrices.K.toarray()[np.ix_(XZ, XZ)], matrices.M.toarray()[np.ix_(XZ, XZ)]


@lru_cache(maxsize=None)
def fe_omega(shaft: tuple, support: str, elements: int, mass: str, shear: bool = True, rotary: bool = True) -> np.ndarray:
    """Non-zero ω [rad/s] of the uniform mesh of ``elements`` elements, x–z plane (at most MODES)."""
    length, outer, inner = shaft
    k, m = element_matrices(length / elements, outer, inner, mass, shear, rotary)
    size = 2 * (elements + 1)
    K, M = np.zeros((size, size)), np.zeros((size, size))
    for e in range(elements):
        block = slice(2 * e, 2 * e + 4)
        K[block, block] += k
        M[block, block] += m
    left, right = SUPPORTS[support]
    grounded = list(GROUNDED[left]) + [size - 2 + i for i in GROUNDED[right]]
    kept = [i for i in range(size) if i not in grounded]
    omega2 = la.eigh(K[np.ix_(kept, kept)], M[np.ix_(kept, kept)], eigvals_only=True)
    rigid = 2 if support == "free-free" else 0
    return np.sqrt(omega2[rigid:rigid + MODES])


def relative_errors(shaft, support, elements, mass, shear=True, rotary=True) -> np.ndarray:
    """ω_h / ω − 1 of the modes the mesh has (at most MODES)."""
    omega = fe_omega(shaft, support, elements, mass, shear, rotary)
    return omega / exact_omega(shaft, support, MODES, shear, rotary)[: len(omega)] - 1


# ---------------------------------------------------------------------------------- the exact reference
def test_exact_reference_reproduces_the_closed_forms():
    """The frequency-equation solver against independent closed forms: the simply supported Timoshenko beam
    (lower root of (ρ²I/κG) ω⁴ − [ρA + ρIβ²(1 + E/κG)] ω² + EIβ⁴ = 0, β = nπ/L) to 1e-10, deep and slender;
    the Euler–Bernoulli roots β_n L (free–free 4.730041, 7.853205, 10.995608; cantilever 1.875104, 4.694091,
    7.854757; e.g. Blevins 1979, Formulas for Natural Frequency and Mode Shape, Table 8-1) to 1e-9."""
    for shaft in (SHAFTS["deep_hollow"], SHAFTS["slender_hollow"]):
        length, outer, inner = shaft
        A, I, kGA = section_properties(outer, inner)
        kG = kGA / A
        closed = []
        for n in range(1, MODES + 1):
            beta = n * np.pi / length
            roots = np.roots([RHO**2 * I / kG, -(RHO * A + RHO * I * beta**2 * (1 + E / kG)), E * I * beta**4])
            closed.append(np.sqrt(roots.real.min()))
        np.testing.assert_allclose(exact_omega(shaft, "simply supported"), closed, rtol=1e-10)
    length, outer, inner = SHAFTS["issue"]
    A, I, _ = section_properties(outer, inner)
    scale = np.sqrt(E * I / (RHO * A)) / length**2
    for support, beta_l in (("free-free", (4.730040745, 7.853204624, 10.995607838)),
                            ("cantilever", (1.875104069, 4.694091133, 7.854757438))):
        eb = exact_omega(SHAFTS["issue"], support, shear=False, rotary=False)
        np.testing.assert_allclose(np.sqrt(eb / scale), beta_l, rtol=1e-9)


def test_chained_elements_are_the_shaft_component():
    """The uniform mesh chained from the kernel's element equals the whole TimoshenkoShaft (10 elements,
    free–free, both planes, default mass) through System and modal_analysis, to 1e-9."""
    length, outer, inner = SHAFTS["issue"]
    shaft = TimoshenkoShaft("s", [ShaftSegment(length, outer, inner, 10)], ShaftMaterial(E, NU, RHO))
    system = System()
    system.add(shaft)
    system.ground(*[c for c in shaft.coordinates if c.name.split(".")[-1] in ("z", "theta_z")])
    modes = modal_analysis(system.assemble([]))
    assert modes.rigid_body_count == 4  # two per bending plane
    bending = modes.omega[~modes.rigid][: 2 * MODES]
    np.testing.assert_allclose(bending[::2], bending[1::2], rtol=1e-9)
    np.testing.assert_allclose(bending[::2], fe_omega(SHAFTS["issue"], "free-free", 10, shaft.mass), rtol=1e-9)


# ---------------------------------------------------------------------------------- the default rule
def test_default_mass_rule_is_consistent():
    """The shaft's default kinetic-energy rule is "consistent" (components/shaft/timoshenko.py says why)."""
    shaft = TimoshenkoShaft("s", [ShaftSegment(1.0, 0.1)], ShaftMaterial(E, NU, RHO))
    assert shaft.mass == "consistent"


@pytest.mark.parametrize("support", SUPPORTS)
@pytest.mark.parametrize("name", SHAFTS)
def test_consistent_mass_bounds_the_exact_frequencies_from_above(name, support):
    """Consistent mass is a Rayleigh–Ritz method with the exact energies of the element's fields, so every
    frequency lies above the exact one, at every element count of the ladder 1 … 40 and every end condition
    (clamped–clamped from 2 elements: one has no free coordinate), and the error falls along the nested meshes
    5 → 10 → 20 → 40."""
    ladder = LADDER[1:] if support == "clamped-clamped" else LADDER
    errors = {n: relative_errors(SHAFTS[name], support, n, "consistent") for n in ladder}
    for n, e in errors.items():
        assert len(e) and np.all(e > 0), (n, e)
    for coarse, fine in ((5, 10), (10, 20), (20, 40)):
        assert np.all(errors[fine] < errors[coarse]), (coarse, fine)


@pytest.mark.parametrize("support", SUPPORTS)
def test_consistent_mass_convergence_rates(support):
    """Observed order log2(e_20 / e_40), modes 1–3. Rigid in shear without rotary inertia (Euler–Bernoulli, the
    Hermite cubic): 4 ± 0.05, for the errors above the eigensolver's precision (the cantilever's mode 1 error
    is 1e-9 at 40 elements). Deep hollow shaft (L/D = 4), where shear dominates and the element's shear strain
    is constant: 2 ± 0.1."""
    eb = SHAFTS["slender_hollow"]
    fine = relative_errors(eb, support, 40, "consistent", False, False)
    order = np.log2(relative_errors(eb, support, 20, "consistent", False, False) / fine)[fine > 1e-8]
    assert len(order) >= 2 and np.all(np.abs(order - 4) < 0.05), order
    deep = SHAFTS["deep_hollow"]
    order = np.log2(relative_errors(deep, support, 20, "consistent") / relative_errors(deep, support, 40, "consistent"))
    assert np.all(np.abs(order - 2) < 0.1), order


# ---------------------------------------------------------------------------------- why the blended mass fails at a free end
def mode_shape(shaft, support, mode, samples=64):
    """(w, w′, ψ, quadrature weights [m]) of the exact mode ``mode`` (0-based) on a Gauss–Legendre grid of
    ``samples`` points plus both ends (weight 0), in the scaled state: w/L, w′, ψ."""
    length, outer, inner = shaft
    omega = exact_omega(shaft, support)[mode]
    block, free = _block(transfer_matrix(omega, shaft), support)
    start = np.zeros(4)
    start[free] = la.null_space(block, rcond=1e-8)[:, 0]
    _, I, kGA = section_properties(outer, inner)
    x, weights = np.polynomial.legendre.leggauss(samples)
    zeta = np.concatenate([[0.0], 0.5 * (x + 1), [1.0]])
    states = np.array([transfer_matrix(omega, shaft, f) @ start for f in zeta])
    slope = states[:, 1] + states[:, 3] * E * I / (kGA * length**2)
    return states[:, 0], slope, states[:, 1], np.concatenate([[0.0], 0.5 * length * weights, [0.0]])


@lru_cache(maxsize=None)
def boundary_coefficient(shaft, support, mode) -> float:
    """C of the blended mass's boundary term δω/ω = C h² (module docstring), from the exact mode."""
    length, outer, inner = shaft
    A, I, _ = section_properties(outer, inner)
    w, slope, psi, weights = mode_shape(shaft, support, mode)
    w = w * length
    ends = w[-1] * slope[-1] - w[0] * slope[0]
    kinetic = RHO * A * weights @ w**2 + RHO * I * weights @ psi**2
    return -BLENDING_WEIGHT / 12 * RHO * A * ends / kinetic


def boundary_term(shaft, support, mode, elements):
    """δω/ω = −α_t (h²/12) ρA [w w′]₀ᴸ / (ρA ∫w² + ρI ∫ψ²): the trapezoidal rule's Euler–Maclaurin error
    (h²/12)[f′]₀ᴸ for f = w², weighted by α_t in T, halved from ω² to ω."""
    return boundary_coefficient(shaft, support, mode) * (shaft[0] / elements) ** 2


@pytest.mark.parametrize("support", ["free-free", "cantilever"])
def test_blended_mass_error_at_a_free_end_is_the_nodal_rule_boundary_term(support):
    """The reported shaft (OD 0.30, ID 0.10, L 1.5 m): the blended mass's relative error, modes 1–2, equals the
    boundary term of the nodal rule (module docstring) within 2 % at 20 elements and 0.2 % at 40; it is second
    order (log2(e_20/e_40) = 2 ± 0.02); at 10 elements free–free it is −1.23 % against +0.15 % consistent. The
    interior weights cancel the rest: consistent mass has the same boundary term nowhere, since it integrates
    T exactly."""
    shaft = SHAFTS["issue"]
    ratio = {n: relative_errors(shaft, support, n, "blended")[:2] / [boundary_term(shaft, support, k, n) for k in (0, 1)]
             for n in (20, 40)}
    assert np.all(np.abs(ratio[20] - 1) < 0.02), ratio[20]
    assert np.all(np.abs(ratio[40] - 1) < 0.002), ratio[40]
    order = np.log2(relative_errors(shaft, support, 20, "blended") / relative_errors(shaft, support, 40, "blended"))
    assert np.all(np.abs(order[:2] - 2) < 0.02), order
    if support == "free-free":
        assert relative_errors(shaft, support, 10, "blended")[0] == pytest.approx(-0.0123, abs=5e-5)
        assert relative_errors(shaft, support, 10, "consistent")[0] == pytest.approx(0.0015, abs=5e-5)


def test_the_boundary_term_vanishes_where_the_ends_do_not_translate():
    """Pinned ends (w = 0): [w w′]₀ᴸ = 0, and the blended mass keeps its fourth order on the reported shaft
    (log2(e_20/e_40) in [3.8, 4.3], modes 1–3)."""
    shaft = SHAFTS["issue"]
    assert abs(boundary_term(shaft, "simply supported", 0, 10)) < 1e-12
    order = np.log2(relative_errors(shaft, "simply supported", 20, "blended")
                    / relative_errors(shaft, "simply supported", 40, "blended"))
    assert np.all((order > 3.8) & (order < 4.3)), order


# ---------------------------------------------------------------------------------- where each rule wins
def _blended_more_accurate(name, support, elements) -> bool:
    """Whether the blended mass is at least as accurate as the consistent one for every mode the mesh has
    (None: the mesh has no mode, a clamped–clamped element)."""
    if support == "clamped-clamped" and elements == 1:
        return None
    blended = np.abs(relative_errors(SHAFTS[name], support, elements, "blended"))
    consistent = np.abs(relative_errors(SHAFTS[name], support, elements, "consistent"))
    return bool(np.all(blended <= consistent))


@pytest.mark.parametrize("support", SUPPORTS)
def test_where_the_blended_mass_is_the_more_accurate(support):
    """The map documented in components/shaft/timoshenko.py, over every shaft and the ladder 1 … 40, modes 1–3
    ("wins": at least as accurate in every mode the mesh has). Simply supported: blended wins from 4 elements,
    consistent with one (the nodal mass sits on the supports); with 2 and 3 it depends on the section (blended
    wins only for the deep solid shaft, L/D = 2). Clamped–clamped: blended wins from 10 elements, with 2 to 5 it
    depends on the section. Free–free: blended wins only with one element (both rules are 5–65 % off there),
    consistent from 2 elements. Cantilever: consistent wins at every count. Neither wins everywhere, so the
    default is the consistent mass, which bounds from above and converges everywhere."""
    expected = {"free-free": lambda n: n == 1, "cantilever": lambda n: False,
                "simply supported": lambda n: None if n in (2, 3) else n >= 4,
                "clamped-clamped": lambda n: None if n < 10 else True}[support]
    found = {(name, n): _blended_more_accurate(name, support, n) for name in SHAFTS for n in LADDER}
    wrong = {key: value for key, value in found.items() if expected(key[1]) not in (None, value)}
    assert not wrong, wrong
    if support == "simply supported":
        assert {key for key, value in found.items() if key[1] in (2, 3) and value} == {("deep_solid", 2), ("deep_solid", 3)}
