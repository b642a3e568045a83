"""Strain–displacement relations of 3-D linear elasticity in cylindrical coordinates (x, θ, r), per wave block.

For displacements u (axial), v (circumferential), w (radial):

    ε_r = ∂w/∂r,   ε_θ = (w + ∂v/∂θ)/r,   ε_x = ∂u/∂x,
    γ_rx = ∂w/∂x + ∂u/∂r,   γ_rθ = ∂v/∂r − v/r + (1/r)∂w/∂θ,   γ_θx = ∂v/∂x + (1/r)∂u/∂θ

(e.g. Timoshenko & Goodier, *Theory of Elasticity*, §84; docs/derivations.md, §Ring strains). With the block forms of
:mod:`components.ring.layout` (u = U N(θ), v = V S(θ), w = W N(θ), ∂N/∂θ = −nS, ∂S/∂θ = nN) and
ζ = x/B, t = r̄/h (so ∂/∂x = B⁻¹∂/∂ζ, ∂/∂r = h⁻¹∂/∂t):

    ε_r = h⁻¹ W_t N,          ε_θ = (W + nV)/r · N,          ε_x = B⁻¹ U_ζ N,
    γ_rx = (B⁻¹ W_ζ + h⁻¹ U_t) N,   γ_rθ = (h⁻¹ V_t − V/r − nW/r) S,   γ_θx = (B⁻¹ V_ζ − nU/r) S.

Departures from the seed paper's eq. (3), which has typos: its normal-strain term 2(∂v/(r∂θ))² lacks
the w/r of ε_θ (it is right inside the dilatation term); its eq. (4) integrates the end springs over
"dθ dx" where the end face needs r dr̄ dθ; and its eq. (7) drops the arguments of cos λ_g x, cos λ_q r̄
and writes cos λ_g r̄ for cos λ_q r̄. The prefactor E/(4(1 + μ)) of eq. (3) equals G/2 and is right.

Each strain is a sum of :class:`StrainTerm` — field × axial operator × radial operator × n^p × sign — and
the strain energy density is ½[λ(ε_r + ε_θ + ε_x)² + 2μ(ε_r² + ε_θ² + ε_x²) + μ(γ_rx² + γ_rθ² + γ_θx²)].
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class StrainTerm:
    """One term of a strain: ``sign``·n^``wave_power``·(axial op φ)(radial op ψ) of ``field``.

    Axial operators: "X" (φ) or "Xd" (dφ/dζ, with the factor B⁻¹). Radial operators: "R" (ψ), "Rd"
    (dψ/dt, with h⁻¹) or "Ro" (ψ/r).
    """

    field: str
    axial: str
    radial: str
    wave_power: int = 0
    sign: float = 1.0


#: name → (angular function "normal"/"shear", terms); the six engineering strains of a wave block.
STRAINS: dict[str, tuple[str, tuple[StrainTerm, ...]]] = {
    "e_r": ("normal", (StrainTerm("w", "X", "Rd"),)),
    "e_theta": ("normal", (StrainTerm("w", "X", "Ro"), StrainTerm("v", "X", "Ro", 1))),
    "e_x": ("normal", (StrainTerm("u", "Xd", "R"),)),
    "g_rx": ("normal", (StrainTerm("w", "Xd", "R"), StrainTerm("u", "X", "Rd"))),
    "g_rtheta": (
        "shear",
        (StrainTerm("v", "X", "Rd"), StrainTerm("v", "X", "Ro", 0, -1.0), StrainTerm("w", "X", "Ro", 1, -1.0)),
    ),
    "g_thetax": ("shear", (StrainTerm("v", "Xd", "R"), StrainTerm("u", "X", "Ro", 1, -1.0))),
}

#: The quadratic groups of the strain energy density: (material, factor, strains summed before squaring).
ENERGY_GROUPS: tuple[tuple[str, float, tuple[str, ...]], ...] = (
    ("lambda", 1.0, ("e_r", "e_theta", "e_x")),
    ("mu", 2.0, ("e_r",)),
    ("mu", 2.0, ("e_theta",)),
    ("mu", 2.0, ("e_x",)),
    ("mu", 1.0, ("g_rx",)),
    ("mu", 1.0, ("g_rtheta",)),
    ("mu", 1.0, ("g_thetax",)),
)
