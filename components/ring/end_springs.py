"""The ring's end springs (seed paper eq. 4) under its two readings, and what Table 4's numbers then are.

The seed paper prints the energy of the boundary springs as

    P_sp = ½ ∫₀^h ∫₀^2π {(k_u0 u² + k_v0 v² + k_w0 w²)|_{x=0} + (k_uB u² + k_vB v² + k_wB w²)|_{x=B}} dθ dx,

with the springs on the end faces x = 0 and x = B. "dx" over [0, h] cannot be followed literally: x is the
axial coordinate, fixed on each face, and h is the rim's radial thickness. Two readings are offered
(equal densities on both faces, k_θ = k_r = k_t, k_x the axial one):

* ``"area"`` (the default, the derived form; docs/derivations.md, §End springs): the face's area element,
  ½ ∬ (k_x u² + k_t (v² + w²)) r dr̄ dθ. The support parameters are the *total* stiffnesses K_t, K_a [N/m]
  of a rigid translation of the ring (both faces together, Table 4 read as totals), so k = K/(2A),
  A = π(R1² − R0²) = πh(2R0 + h).
* ``"printed"``: the printed measure with its one evident slip mended, dx → dr̄ over r̄ ∈ [0, h] and no
  Jacobian r: ½ ∬ (k_x u² + k_t (v² + w²)) dθ dr̄. The support parameters are then the densities k_t, k_x of
  eq. (4) themselves, per unit dθ dr̄ of each face; their unit is N/m² (energy per displacement² per radian
  per metre of r̄), not the N/m Table 4 prints. Read as such densities, Table 4's 6e10 … 30e10 give a total
  translational stiffness K = 2 · 2πh · k = 4πh k: it grows with the rim thickness h = R0(γ − 1) — at the
  5-MW ring's R0 = 1.0275 m, 1.29 k at γ = 1.1, 0.78 k at γ = 1.06, 3.87 k at γ = 1.3 — whereas under the
  "area" reading with totals it is K whatever γ.

Both readings integrate the same springs over the same faces; only the weight of a point of the face and the
meaning of the parameter differ. For a rigid motion of the ring (about its centre, the face mid-plane at
x = B/2) the springs give, with the face moments M₀ = ∬ dμ and M₂ = ∬ r² dμ of the measure μ:

    translation across the axis   K_t = 2 k_t M₀,     along it   K_a = 2 k_x M₀,
    rotation about the axis       κ_z = 2 k_t M₂ = K_t ρ²,
    rotation about a diameter     κ_x = κ_y = k_x M₂ + k_t M₀ B²/2 = K_a ρ²/2 + K_t B²/4,

ρ² = M₂/M₀ the mean square radius of the face under the measure: (R0² + R1²)/2 for the area,
(R1³ − R0³)/(3h) = R0² + R0 h + h²/3 for the printed measure (M₀ = A or 2πh; M₂ = A(R0² + R1²)/2 or
2π(R1³ − R0³)/3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gearsym import ModelError, ca

#: The readings of eq. (4)'s measure: the face's area element (derived), or dθ dr̄ as printed.
MEASURES = ("area", "printed")
DEFAULT_MEASURE = "area"

Scalar = ca.SX | float


@dataclass(frozen=True)
class EndSpringMeasure:
    """One reading of eq. (4): its name and the unit and meaning of the ring's support parameters."""

    name: str
    unit: str
    transverse: str
    axial: str

    @property
    def weighted_by_radius(self) -> bool:
        """True if the face measure carries the Jacobian r (the area element r dr̄ dθ)."""
        return self.name == "area"

    def translational_stiffness(self, parameter: Scalar, thickness: Scalar) -> Scalar:
        """K = 2 k M₀ [N/m] of a rigid translation (both faces) from a support parameter: the total itself, or 4πh k."""
        return parameter if self.name == "area" else 4 * math.pi * thickness * parameter

    def mean_square_radius(self, inner_radius: float, thickness: Scalar) -> Scalar:
        """ρ² = M₂/M₀ [m²]: (R0² + R1²)/2 (area) or R0² + R0 h + h²/3 (printed)."""
        if self.name == "area":
            return (inner_radius**2 + (inner_radius + thickness) ** 2) / 2
        return inner_radius**2 + inner_radius * thickness + thickness**2 / 3

    def spring_atom(self, parameter: Scalar, inner_radius: float, thickness: Scalar) -> Scalar:
        """The base value of the springs' energy atoms (:mod:`components.ring.energy`).

        Area: k·h = K/(2π(2R0 + h)), since the terms integrate k ψψᵀ r dr̄ = k h (R0 + h t) ψψᵀ dt;
        printed: the density k, since the terms integrate k ψψᵀ dr̄ = k h ψψᵀ dt and carry the h as a power.
        """
        if self.name == "area":
            return parameter * (1 / (2 * math.pi * (2 * inner_radius + thickness)))
        return parameter


_MEASURES = {
    "area": EndSpringMeasure(
        "area", "N/m",
        "total transverse support stiffness K_t of the ring, both faces together (K_t = 2 k_t A)",
        "total axial support stiffness K_a of the ring, both faces together (K_a = 2 k_x A)",
    ),
    "printed": EndSpringMeasure(
        "printed", "N/m^2",
        "transverse spring density k_t of each end face per unit dθ dr̄ (seed eq. 4 as printed; K_t = 4πh k_t)",
        "axial spring density k_x of each end face per unit dθ dr̄ (seed eq. 4 as printed; K_a = 4πh k_x)",
    ),
}


def end_spring_measure(name: str) -> EndSpringMeasure:
    """The reading ``name`` ("area" or "printed") of eq. (4); anything else raises :class:`gearsym.ModelError`."""
    if name not in _MEASURES:
        raise ModelError(f"support_measure = {name!r}: unknown reading of the end springs' measure; use one of "
                         f"{list(MEASURES)} (area: r dr̄ dθ, supports as totals; printed: dθ dr̄, supports as densities)")
    return _MEASURES[name]
