"""Two-node Timoshenko shaft element: "exact" interpolation and its energies; consistent or blended mass.

The element of length L lies along the global z axis; ξ = (z − z_a)/L ∈ [0, 1]. Each node carries the
six coordinates of :class:`components.rigid_body.RigidBody`, in its order: (x, y, z, θx, θy, θz).

Kinematics (small motion). A small rotation θ moves a point at axial offset s by θ × (0, 0, s) =
(θy s, −θx s, 0), so the cross-section rotations and deflections are related, in the Euler–Bernoulli
limit, by dx/dz = θy and dy/dz = −θx. With shear deformation the shear strains are

    γ_xz = dx/dz − θy,        γ_yz = dy/dz + θx.

Bending in the x–z plane uses the standard beam pair (w, ψ) = (x, θy); the y–z plane uses
(w, ψ) = (y, −θx). The axial displacement z and the twist θz are linear between the nodes.

Interpolation (Friedman & Kosmatka 1993, "An improved two-node Timoshenko beam finite element",
Comput. Struct. 47(3):473–481): w cubic, ψ quadratic, the exact static solution of the homogeneous
Timoshenko equations, with Φ = 12 EI / (κ G A L²):

    N_w = 1/(1+Φ) · [2ξ³ − 3ξ² − Φξ + 1 + Φ,  L(ξ³ − (2 + Φ/2)ξ² + (1 + Φ/2)ξ),
                     −2ξ³ + 3ξ² + Φξ,         L(ξ³ − (1 − Φ/2)ξ² − (Φ/2)ξ)]
    N_ψ = 1/(1+Φ) · [6(ξ² − ξ)/L,  3ξ² − (4 + Φ)ξ + 1 + Φ,  −6(ξ² − ξ)/L,  3ξ² − (2 − Φ)ξ]

for the nodal vector (w_a, ψ_a, w_b, ψ_b). Rigid in shear (κ → ∞) means Φ = 0: the Hermite cubic,
ψ = dw/dz, no shear energy.

Energies of the element (E, G = E/(2(1 + ν)), ρ; section A, I, J; κ):

    V = ½ ∫ [EA z′² + GJ θz′² + EI (θx′² + θy′²) + κGA (γ_xz² + γ_yz²)] dz
    T = ½ ∫ [ρA (ẋ² + ẏ² + ż²) + ρI (θ̇x² + θ̇y²) + ρJ θ̇z²] dz        (ρI terms: rotary inertia)
    T_gyro = ½ ∫ ρJ Ω (θy θ̇x − θx θ̇y) dz                             (spin Ω about +z)

T_gyro is the first-order coupling of a section spinning at Ω about +z: Lagrange's equations then
give ρI θ̈x + ρJΩ θ̇y = …, ρI θ̈y − ρJΩ θ̇x = …, which is dH/dt of the section's angular momentum
H = ρJΩ (θy, −θx, 1) + ρI (θ̇x, θ̇y, 0) (spin along the tilted axis plus the tilting rate).

Strain energy. The integrands are polynomials in ξ of degree ≤ 6 (≤ 2 for the bar fields);
Gauss–Legendre quadrature with four (two) points integrates them exactly, so the kernel's Hessian of V
is the closed-form Friedman–Kosmatka stiffness (docs/validation.md, §5.1) and EA/L, GJ/L.

Kinetic energy: the ``mass`` option (:data:`MASS_RULES`) chooses the rule that integrates T (and
T_gyro) of the same interpolated velocity field; the kernel still differentiates the energy.

* ``"consistent"`` (default): T integrated exactly (Gauss–Legendre, 4 points bending, 2 points bar), so
  M = M_c, the consistent mass: Friedman–Kosmatka's translational and rotary matrices
  (docs/validation.md, §5.1) and ρAL/6·[2 1; 1 2], ρJL/6·[2 1; 1 2] for the axial and torsional fields.
  It is the default because it is never the unsafe choice: a Rayleigh–Ritz method with the exact energies
  of the element's fields, it bounds every frequency from above and converges at any end condition, on
  graded meshes too, at the element's rates — fourth order rigid in shear (the Hermite cubic), second
  order where shear dominates (the element's shear strain is constant) — and it gives a rigid body's
  inertia exactly. The blended rule below is more accurate on some shafts and less on others; neither
  wins at every element count (measured below), so the default is the rule whose error is bounded.
* ``"blended"``: each term of T is (1 − α) T_exact + α T_nodal, where T_nodal integrates
  the same field by the nodal rule (ξ = 0, 1, weights ½: two-point Gauss–Lobatto). The shape
  functions interpolate the nodal values, so M = (1 − α) M_c + α M_n with M_n diagonal: ρAL/2 on x, y,
  z, ρIL/2 on θx, θy, ρJL/2 on θz. The weights:

  - α = ½ for the axial and torsional fields. On linear fields this is the two-point rule
    ξ = ½ (1 ± √(2/3)), weights ½, and M = ρAL/12·[5 1; 1 5]: the averaged mass of Marfurt (1984,
    Geophysics 49:533–549), the optimally blended p = 1 scheme and its nonstandard quadrature of
    Ainsworth & Wajid (2010, SIAM J. Numer. Anal. 48(1):346–371). Dispersion relation
    ω_h² = (12c²/h²)(1 − cos kh)/(5 + cos kh), ω_h/ω = 1 − (kh)⁴/480 + O((kh)⁶): fourth order
    (consistent mass 1 + (kh)²/24, nodal mass 1 − (kh)²/24).
  - α_t = ½ for the translational (ρA) terms and α_r = √Φ/(√Φ + √(1 + Φ)) for the rotary terms
    (ρI, and ρJΩ of T_gyro: products of the same section rotations); α_r = 0 rigid in shear,
    α_r → ½ as Φ → ∞. These weights are derived for this component from the flexural branch of the
    element's dispersion relation (Bloch waves on a uniform mesh; exact series computed with sympy
    outside the package). With λ = ω²ρAh⁴/EI, θ = kh, R = I/(Ah²), at fixed Φ and R:

        λ_h/λ = 1 − (1 + 5Φ)(2α_t − 1) θ⁴/720 − (α_r² + 2Φα_r − Φ) R²θ⁶/(12(1 + Φ))
                + O(θ⁶R⁰, θ⁶R, θ⁸)     (the θ⁶R⁰ term at α_t = ½: −7(5Φ + 4)² θ⁶/(1209600(1 + Φ))).

    Under refinement Rθ² = (kr)² (r² = I/A) stays fixed, so the R²θ⁶ = (kr)⁴θ² term is a
    second-order error — the leading one of the consistent mass (α = 0) on deep sections — and
    the θ⁴ term is the fourth-order error of the Hermite cubic (Φ = 0, consistent mass: +θ⁴/720).
    α_t = ½ and α_r = the root of α² + 2Φα − Φ = 0 remove both. Refinement at fixed kr (Φ ∝ h⁻² → ∞,
    where α_r → ½) keeps fourth order: there the h² term is c_t(α_t − ½) + c_r(α_r − ½) (series checked
    exactly at three (E/κG, kr) pairs, numerically at others). Checked in tests/test_shaft_bending.py:
    the θ⁴ term and its cancellation on the kernel's element, sixth order in the Euler–Bernoulli limit,
    fourth order in the Rayleigh limit (α_r = ½ there would give second order) and for the deep section.

  The weights are thus not tuned to any benchmark. Their derivation holds in the interior of a uniform
  mesh, and there they work (fourth order where the consistent mass is second). The shaft's ends are
  another matter: the nodal rule is the trapezoidal rule, whose Euler–Maclaurin error on f = w² summed
  over the elements is (h²/12)[f′]₀ᴸ, so the blended T carries α_t ρA (h²/12)[w w′]₀ᴸ more than the
  exact one, which gives the frequencies the second-order error

      δω/ω ≈ −α_t (h²/12) ρA [w w′]₀ᴸ / (ρA ∫w² dz + ρI ∫ψ² dz),

  which vanishes only where both ends are held against translation (w = 0: simply supported, clamped).
  A free end, the tip of a cantilever, an end on bearings or carrying a gear translates, and there the
  blended mass is second order (the rotary and the bar terms have no such error at free, pinned or
  clamped ends: ψ′ = 0 or ψ = 0, u′ = 0 or u = 0). On a free–free hollow shaft (OD 0.30 m, ID 0.10 m,
  L 1.5 m, steel) with 10 elements this term is the whole error of the first bending frequency, −1.23 %
  (consistent +0.15 %); the formula predicts the blended error within 0.2 % at 40 elements. Compared
  with the exact Timoshenko frequencies (Huang 1961, J. Appl. Mech. 28:579–584) on 1, 2, 3, 5, 10, 20
  and 40 elements, modes 1–3, solid and hollow, slender (L/D = 40, 25) and deep (L/D = 5, 4, 2) shafts,
  the blended mass is the more accurate simply supported from 4 elements (with 1 element the nodal mass
  sits on the supports) and free–free with 1 element (where both rules are 5–65 % off); the consistent
  mass is the more accurate free–free from 2 elements and on cantilevers at every element count
  (tests/test_shaft_end_conditions.py). Correcting the nodal rule at the shaft's ends (Gregory's end
  weights 3/8, 7/6, 23/24) restores fourth order there but still loses to the consistent mass on coarse
  meshes and on slender shafts, so it is not offered. Other costs of the blended mass: a rigid rotation's
  transverse inertia comes out ρA Σ h³/12 too large (a relative 1/n² for n equal elements; mass,
  momentum, the rotary and the polar inertia stay exact), and its higher order is a property of uniform
  meshes. Use it for uniform shafts held against translation at both ends. Related work: mass
  "templates" tuned by Fourier analysis for bars and beams, including a two-node Timoshenko element
  (Felippa, Guo & Park 2015, Arch. Comput. Methods Eng. 22:1–65, doi:10.1007/s11831-014-9108-x; not
  compared here).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache

import numpy as np

from gearsym import ca

Scalar = float | ca.SX

#: Gauss–Legendre points on [0, 1]; n points integrate polynomials of degree ≤ 2n − 1 exactly.
_GAUSS_BENDING = 4   # integrands up to degree 6 (ẇ²: w is cubic)
_GAUSS_BAR = 2       # integrands up to degree 2 (ż², θ̇z²: linear interpolation)

#: The kinetic-energy rules (``mass`` option): see the module docstring ("consistent" is the default).
MASS_RULES = ("blended", "consistent")
#: The default kinetic-energy rule: the consistent mass (the module docstring says why).
DEFAULT_MASS_RULE = "consistent"
#: Weight of the nodal rule for the axial, torsional and translational (ρA) terms of the "blended" mass.
BLENDING_WEIGHT = 0.5
#: The two-point rule on [0, 1] equivalent on linear fields to ½ Gauss–Legendre + ½ nodal rule
#: (Ainsworth & Wajid 2010): it integrates 1, ξ, ξ² to 1, ½, 5/12 (= ½·⅓ + ½·½).
BLENDED_BAR_POINTS = (0.5 - 0.5 * np.sqrt(2.0 / 3.0), 0.5 + 0.5 * np.sqrt(2.0 / 3.0))


def gauss_legendre_unit(count: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre points and weights mapped to [0, 1]."""
    points, weights = np.polynomial.legendre.leggauss(count)
    return 0.5 * (points + 1.0), 0.5 * weights


def rotary_blending_weight(phi: Scalar) -> Scalar:
    """α_r = √Φ / (√Φ + √(1 + Φ)), the root in [0, ½) of α² + 2Φα − Φ = 0 (module docstring).

    0 for an element rigid in shear (Φ = 0, the Hermite cubic, whose consistent rotary mass is already
    fourth-order), → ½ − 1/(8Φ) for shear-dominated elements (Φ → ∞); floats or SX.
    """
    if isinstance(phi, (int, float)) and phi == 0:
        return 0.0
    root = np.sqrt(phi) if isinstance(phi, (int, float)) else ca.sqrt(phi)
    return root / (root + (np.sqrt(1 + phi) if isinstance(phi, (int, float)) else ca.sqrt(1 + phi)))


def _bending_rule(mass: str, phi: Scalar) -> list[tuple[float, Scalar, Scalar]]:
    """(ξ, weight of the ρA terms, weight of the ρI / ρJΩ terms) on [0, 1] for the bending fields.

    "consistent": four-point Gauss–Legendre (exact). "blended": (1 − α)·Gauss–Legendre + α·nodal rule
    (ξ = 0, 1, weights ½), with α = ½ for the translational and α_r(Φ) for the rotary terms.
    """
    points, weights = gauss_legendre_unit(_GAUSS_BENDING)
    if mass == "consistent":
        return [(float(x), float(w), float(w)) for x, w in zip(points, weights)]
    if mass != "blended":
        raise ValueError(f"unknown mass rule {mass!r}; the allowed rules are {list(MASS_RULES)}")
    a_t, a_r = BLENDING_WEIGHT, rotary_blending_weight(phi)
    rule = [(float(x), (1 - a_t) * float(w), (1 - a_r) * float(w)) for x, w in zip(points, weights)]
    return rule + [(0.0, a_t / 2, a_r / 2), (1.0, a_t / 2, a_r / 2)]


def _bar_rule(mass: str) -> list[tuple[float, float]]:
    """(ξ, weight) on [0, 1] for the linear axial and torsional fields: exact, or the blended two-point rule."""
    if mass == "consistent":
        return [(float(x), float(w)) for x, w in zip(*gauss_legendre_unit(_GAUSS_BAR))]
    if mass != "blended":
        raise ValueError(f"unknown mass rule {mass!r}; the allowed rules are {list(MASS_RULES)}")
    return [(float(x), 0.5) for x in BLENDED_BAR_POINTS]


@dataclass(frozen=True)
class ElementSection:
    """What one element needs: its length, material and section (floats or SX expressions).

    ``shear_coefficient`` None means rigid in shear (Euler–Bernoulli kinematics).
    """

    length: Scalar
    youngs_modulus: Scalar
    shear_modulus: Scalar
    density: Scalar
    area: Scalar
    second_moment: Scalar
    polar_moment: Scalar
    shear_coefficient: Scalar | None

    @property
    def shear_parameter(self) -> Scalar:
        """Φ = 12 EI / (κ G A L²); 0 when rigid in shear."""
        if self.shear_coefficient is None:
            return 0.0
        return 12 * self.youngs_modulus * self.second_moment / (
            self.shear_coefficient * self.shear_modulus * self.area * self.length**2
        )


def bending_shape_functions(xi: float, length: Scalar, phi: Scalar) -> tuple[list, list, list, list]:
    """(N_w, dN_w/dz, N_ψ, dN_ψ/dz) at ξ for the nodal vector (w_a, ψ_a, w_b, ψ_b) (Friedman–Kosmatka)."""
    L, s = length, 1 / (1 + phi)
    n_w = [
        s * (2 * xi**3 - 3 * xi**2 - phi * xi + 1 + phi),
        s * L * (xi**3 - (2 + phi / 2) * xi**2 + (1 + phi / 2) * xi),
        s * (-2 * xi**3 + 3 * xi**2 + phi * xi),
        s * L * (xi**3 - (1 - phi / 2) * xi**2 - (phi / 2) * xi),
    ]
    dn_w = [  # d/dz = (1/L) d/dξ
        s * (6 * xi**2 - 6 * xi - phi) / L,
        s * (3 * xi**2 - (4 + phi) * xi + 1 + phi / 2),
        s * (-6 * xi**2 + 6 * xi + phi) / L,
        s * (3 * xi**2 - (2 - phi) * xi - phi / 2),
    ]
    n_psi = [
        s * 6 * (xi**2 - xi) / L,
        s * (3 * xi**2 - (4 + phi) * xi + 1 + phi),
        -s * 6 * (xi**2 - xi) / L,
        s * (3 * xi**2 - (2 - phi) * xi),
    ]
    dn_psi = [
        s * 6 * (2 * xi - 1) / L**2,
        s * (6 * xi - 4 - phi) / L,
        -s * 6 * (2 * xi - 1) / L**2,
        s * (6 * xi - 2 + phi) / L,
    ]
    return n_w, dn_w, n_psi, dn_psi


def _combine(shape: list, dofs: list) -> ca.SX:
    return sum((n * d for n, d in zip(shape, dofs)), ca.SX(0))


def _planes(a: ca.SX, b: ca.SX) -> tuple[list, list]:
    """Nodal (w_a, ψ_a, w_b, ψ_b) of the x–z plane (x, θy) and of the y–z plane (y, −θx)."""
    return [a[0], a[4], b[0], b[4]], [a[1], -a[3], b[1], -b[3]]


def _bar(a: ca.SX, b: ca.SX, index: int, xi: float, length: Scalar) -> tuple[ca.SX, ca.SX]:
    """Linear interpolation of nodal coordinate ``index``: its value and d/dz at ξ."""
    return (1 - xi) * a[index] + xi * b[index], (b[index] - a[index]) / length


def _strain_energy(section: ElementSection, a: ca.SX, b: ca.SX) -> ca.SX:
    """V by Gauss–Legendre quadrature of the interpolated strains (see the module docstring)."""
    E, G, L = section.youngs_modulus, section.shear_modulus, section.length
    EI = E * section.second_moment
    kGA = None if section.shear_coefficient is None else section.shear_coefficient * G * section.area
    phi = section.shear_parameter
    energy = ca.SX(0)
    xz, yz = _planes(a, b)
    for xi, weight in zip(*gauss_legendre_unit(_GAUSS_BENDING)):
        _, dn_w, n_psi, dn_psi = bending_shape_functions(float(xi), L, phi)
        density = ca.SX(0)
        for dofs in (xz, yz):
            density += EI * _combine(dn_psi, dofs) ** 2
            if kGA is not None:
                density += kGA * (_combine(dn_w, dofs) - _combine(n_psi, dofs)) ** 2
        energy += weight * density
    for xi, weight in zip(*gauss_legendre_unit(_GAUSS_BAR)):
        _, axial = _bar(a, b, 2, float(xi), L)
        _, twist = _bar(a, b, 5, float(xi), L)
        energy += weight * (E * section.area * axial**2 + G * section.polar_moment * twist**2)
    return 0.5 * L * energy


def _kinetic_energy(section: ElementSection, a: ca.SX, b: ca.SX, rotary_inertia: bool, mass: str) -> ca.SX:
    """T (without the gyroscopic part): the interpolated velocities integrated by the ``mass`` rule."""
    rho, L = section.density, section.length
    phi = section.shear_parameter
    energy = ca.SX(0)
    xz, yz = _planes(a, b)
    for xi, translational, rotary in _bending_rule(mass, phi):
        n_w, _, n_psi, _ = bending_shape_functions(xi, L, phi)
        for dofs in (xz, yz):
            energy += translational * rho * section.area * _combine(n_w, dofs) ** 2
            if rotary_inertia:
                energy += rotary * rho * section.second_moment * _combine(n_psi, dofs) ** 2
    for xi, weight in _bar_rule(mass):
        axial, _ = _bar(a, b, 2, xi, L)
        twist, _ = _bar(a, b, 5, xi, L)
        energy += weight * (rho * section.area * axial**2 + rho * section.polar_moment * twist**2)
    return 0.5 * L * energy


def section_rotations(section: ElementSection, a: ca.SX, b: ca.SX, xi: float) -> tuple[ca.SX, ca.SX]:
    """(θx, θy) of the cross-section at ξ, interpolated from nodal vectors a, b."""
    _, _, n_psi, _ = bending_shape_functions(xi, section.length, section.shear_parameter)
    xz, yz = _planes(a, b)
    return -_combine(n_psi, yz), _combine(n_psi, xz)


def _gyroscopic_energy(
    section: ElementSection, qa: ca.SX, qb: ca.SX, va: ca.SX, vb: ca.SX, spin_speed: ca.SX, mass: str
) -> ca.SX:
    """T_gyro: the interpolated section rotations and rates integrated by the ``mass`` rule (as ρI θ̇²)."""
    energy = ca.SX(0)
    for xi, _, weight in _bending_rule(mass, section.shear_parameter):
        theta_x, theta_y = section_rotations(section, qa, qb, xi)
        rate_x, rate_y = section_rotations(section, va, vb, xi)
        energy += weight * (theta_y * rate_x - theta_x * rate_y)
    return 0.5 * section.length * section.density * section.polar_moment * spin_speed * energy


# The energies are built once as CasADi Functions of symbolic element properties (one per shear,
# rotary-inertia and mass variant); an element's energy is that Function applied to its own properties
# and nodal symbols, which inlines the expression without rebuilding it in Python.
_PROPERTIES = [f.name for f in fields(ElementSection)]


@lru_cache(maxsize=None)
def _energy_functions(shear: bool, rotary_inertia: bool, mass: str) -> tuple[ca.Function, ca.Function, ca.Function]:
    values = {name: ca.SX.sym(name) for name in _PROPERTIES}
    symbolic = ElementSection(**{**values, "shear_coefficient": values["shear_coefficient"] if shear else None})
    qa, qb, va, vb = (ca.SX.sym(n, 6) for n in ("qa", "qb", "va", "vb"))
    spin = ca.SX.sym("spin_speed")
    inputs = [values[name] for name in _PROPERTIES]
    return (
        ca.Function("strain_energy", [qa, qb, *inputs], [_strain_energy(symbolic, qa, qb)]),
        ca.Function("kinetic_energy", [va, vb, *inputs], [_kinetic_energy(symbolic, va, vb, rotary_inertia, mass)]),
        ca.Function("gyroscopic_energy", [qa, qb, va, vb, spin, *inputs],
                    [_gyroscopic_energy(symbolic, qa, qb, va, vb, spin, mass)]),
    )


def _arguments(section: ElementSection) -> list:
    """The section's properties in Function-input order (κ is unused by the rigid-in-shear variant)."""
    return [0.0 if (v := getattr(section, name)) is None else v for name in _PROPERTIES]


def strain_energy(section: ElementSection, a: ca.SX, b: ca.SX) -> ca.SX:
    """V of the element for nodal vectors a, b (6 each); with velocities, the stiffness-damping form."""
    function = _energy_functions(section.shear_coefficient is not None, True, "consistent")[0]
    return function(a, b, *_arguments(section))


def kinetic_energy(
    section: ElementSection, a: ca.SX, b: ca.SX, *, rotary_inertia: bool = True, mass: str = DEFAULT_MASS_RULE
) -> ca.SX:
    """T of the element for nodal velocity vectors a, b (6 each), without the gyroscopic part.

    ``mass``: "consistent" (default) or "blended", the kinetic-energy rule of the module docstring.
    """
    function = _energy_functions(section.shear_coefficient is not None, rotary_inertia, mass)[1]
    return function(a, b, *_arguments(section))


def gyroscopic_energy(
    section: ElementSection, qa: ca.SX, qb: ca.SX, va: ca.SX, vb: ca.SX, spin_speed: Scalar, *,
    mass: str = DEFAULT_MASS_RULE,
) -> ca.SX:
    """T_gyro = ½ ∫ ρJ Ω (θy θ̇x − θx θ̇y) dz of the element, by the ``mass`` rule: the same rule as the
    rotary inertia ½ ∫ ρI (θ̇x² + θ̇y²) dz, both being products of the interpolated section rotations
    ("consistent": exact, ψ quadratic gives degree 4)."""
    function = _energy_functions(section.shear_coefficient is not None, True, mass)[2]
    return function(qa, qb, va, vb, spin_speed, *_arguments(section))
