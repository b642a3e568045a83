"""The flexible ring gear: a 3-D elastic thick cylinder on end springs, by improved-Fourier Rayleigh–Ritz.

Energies (seed paper eqs. 3–5, with the corrections of :mod:`components.ring.strains`), over the
annulus R0 ≤ r ≤ R1 = γR0, 0 ≤ x ≤ B, 0 ≤ θ < 2π:

    V = ½ ∭ [λ(ε_r + ε_θ + ε_x)² + 2μ(ε_r² + ε_θ² + ε_x²) + μ(γ_rx² + γ_rθ² + γ_θx²)] r dr dθ dx
        + ½ Σ_{x=0,B} ∬ (k_x u² + k_t (v² + w²)) r dr dθ                     (end springs, eq. 4)
    T = ½ ρ ∭ (u̇² + v̇² + ẇ²) r dr dθ dx                                    (eq. 5)
    D = ½ q̇ᵀ (α M + β K) q̇                                                   (optional Rayleigh damping)

with k_t = K_t/(2A), k_x = K_a/(2A), A = π(R1² − R0²): K_t, K_a are the total support stiffnesses of
the paper's Table 4 (both faces together). With ``support_measure = "printed"`` the end springs take eq. (4)'s
printed measure dθ dr̄ instead of r dr̄ dθ, and K_t, K_a are its spring densities k_t, k_x [N/m²]
(:mod:`components.ring.end_springs`). The displacement is the improved Fourier series of Ye et al.
(2014) in ζ = x/B and t = r̄/h (:mod:`components.ring.basis`: cubic polynomials — which include the
supplementary ξ₁, ξ₂ and the added linear term — and cos jπs, j ≤ G or Q, orthonormalised) times
cos nθ / sin nθ, by default n = 0 … n_max and both families; ``waves`` and ``families`` select a subset, e.g.
the paper's eq. (6), n = 1 of the cos family (:mod:`components.ring.layout`). The energies are stated
as quadratic forms built from pre-integrated, parameter-affine parts (:mod:`components.ring.energy`),
symbolic in γ, B, E, ν, ρ, K_t, K_a (and α, β).

Coordinates: one per Ritz unknown, ``<name>.n<n><c|s>_<field><a>_<b>`` [m] (kind "ritz"; tags wave,
family, field, axial_index, radial_index). Ports: :meth:`port`, :meth:`site_port` (points, contact
lines, patches); numeric operators: :meth:`operator`, :meth:`site_operator`; block matrices:
:meth:`block_matrices`. Parameters: :mod:`components.ring.parameters`, plus ``mass_damping`` α [1/s] and
``stiffness_damping`` β [s] when damping is requested.

Sources: seed paper (2019) eqs. 3–7, Table 4; Ye et al. (2014), Jin, Ye & Su (2015) for the improved
Fourier series; docs/ring-notes.md for the basis, the pre-integrated build and the spring-density rule.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from components.ring.basis import OrthonormalSet
from components.ring.elastic import ElasticRing
from components.ring.end_springs import DEFAULT_MEASURE
from components.ring.energy import RingEnergy
from components.ring.layout import FAMILIES, RingLayout, WaveBlock
from components.ring.parameters import ring_parameter_values, ring_symbols
from gearsym import ModelError, Parameter, QuadraticForm, ca

#: Default orders, from the convergence study studies/ring_convergence.py (5-MW ring, γ = 1.1, Table 4 medium
#: supports, against G = Q = 8, n_max = 80): at (4, 4, 40) the first 20 frequencies are within 0.04 % and the
#: rim deflection under five pitch-line loads within 0.28 %; n_max = 30 leaves 0.5–0.6 % in the deflection, and
#: the frequencies alone would need only n_max ≈ 10 and G = Q = 2 (0.15 %).
DEFAULT_AXIAL_ORDER = 4
DEFAULT_RADIAL_ORDER = 4
DEFAULT_MAX_WAVE = 40


def default_points(order: int) -> int:
    """The default Gauss–Legendre rule for a set of order J: 2(J + 4) + 8 points."""
    return 2 * (order + 4) + 8


class FlexibleRing(ElasticRing):
    """3-D elastic ring gear (annulus R0…γR0, width B) on distributed end springs; improved-Fourier Ritz field.

    ``inner_radius`` R0 [m] (bore = addendum radius), ``face_width`` B [m], ``gamma`` = R1/R0;
    ``axial_order`` G, ``radial_order`` Q (cosine orders of the axial and radial sets); the circumferential
    waves n = 0 … ``max_wave`` (default 40) or the given ``waves`` (one of the two), in the ``families`` kept
    (default both, "cos" and "sin"); ``support_transverse`` K_t, ``support_axial`` K_a [N/m] (totals, both faces;
    densities k_t, k_x [N/m²] with ``support_measure = "printed"``); ``material``: mapping of
    youngs_modulus, poisson_ratio, density (numbers or shared Parameters; default steel);
    ``axial_points``/``radial_points``: Gauss–Legendre rules (default 2(G + 4) + 8, 2(Q + 4) + 8);
    ``front_face``: z of the face x = 0 [m]; ``mass_damping`` α, ``stiffness_damping`` β: Rayleigh damping.
    """

    def __init__(
        self,
        name: str = "ring",
        *,
        inner_radius: float,
        face_width: float | Parameter,
        gamma: float | Parameter = 1.1,
        axial_order: int = DEFAULT_AXIAL_ORDER,
        radial_order: int = DEFAULT_RADIAL_ORDER,
        max_wave: int | None = None,
        waves: Sequence[int] | None = None,
        families: Sequence[str] = FAMILIES,
        support_measure: str = DEFAULT_MEASURE,
        support_transverse: float | Parameter = 18e10,
        support_axial: float | Parameter = 6e10,
        material: Mapping[str, float | Parameter] | None = None,
        front_face: float = 0.0,
        axial_points: int | None = None,
        radial_points: int | None = None,
        mass_damping: float | None = None,
        stiffness_damping: float | None = None,
        group: str | None = None,
        source: str = "",
    ) -> None:
        parameters = ring_parameter_values(gamma, face_width, material, support_transverse, support_axial,
                                           elastic=True)
        super().__init__(name, inner_radius=inner_radius, parameters=parameters, front_face=front_face,
                         group=group, source=source, support_measure=support_measure)
        axial, radial = OrthonormalSet(axial_order), OrthonormalSet(radial_order)
        if max_wave is None and waves is None:
            max_wave = DEFAULT_MAX_WAVE
        try:
            layout = RingLayout(axial.size, radial.size, max_wave, waves=waves, families=families)
        except ModelError as error:
            raise ModelError(f"ring {name}: {error}") from None
        self._init_fields(layout, axial, radial)
        self.axial_points = default_points(axial.order) if axial_points is None else axial_points
        self.radial_points = default_points(radial.order) if radial_points is None else radial_points
        for label, points, size in (("axial", self.axial_points, axial.size), ("radial", self.radial_points, radial.size)):
            if not isinstance(points, int) or points < size:
                raise ModelError(
                    f"ring {name}: {label}_points = {points!r} must be an integer ≥ {size} (the {label} set size);"
                    " fewer points make the mass matrix singular"
                )
        self.energy = RingEnergy(layout, axial, radial, self.inner_radius, self.axial_points, self.radial_points,
                                 support_measure)
        for block, field, a, b in layout.labels():
            self.coordinate(
                f"n{block.wave}{block.family[0]}_{field}{a}_{b}", "m",
                f"Ritz amplitude of {field} in wave {block.wave} ({block.family}), axial function {a}, radial {b}",
                kind="ritz", tags={"wave": block.wave, "family": block.family, "field": field,
                                   "axial_index": a, "radial_index": b},
            )
        q = ca.vertcat(*[c.q for c in self.coordinates])
        self._unknowns = ca.reshape(q, layout.radial_size, layout.outer_size).T  # (outer × radial)
        symbols = ring_symbols(self.inner_radius, self.symbol)
        atoms = self.energy.atoms(symbols, {t.atom for t in self.energy.stiffness + self.energy.mass})
        self._potential = QuadraticForm([c.q for c in self.coordinates], self.energy.kronecker_parts(self.energy.stiffness, atoms))
        self._kinetic = QuadraticForm([c.v for c in self.coordinates], self.energy.kronecker_parts(self.energy.mass, atoms))
        self.damping_parameters: dict[str, Parameter] = {}
        self._dissipation: QuadraticForm | None = None
        if mass_damping is not None or stiffness_damping is not None:
            alpha = self.parameter("mass_damping", mass_damping or 0.0, "1/s",
                                   f"mass-proportional (Rayleigh) damping α of {name}: C = αM + βK", lower=0.0, source=source)
            beta = self.parameter("stiffness_damping", stiffness_damping or 0.0, "s",
                                  f"stiffness-proportional (Rayleigh) damping β of {name}: C = αM + βK", lower=0.0,
                                  source=source)
            self.damping_parameters = {r: self.get_parameter(r) for r in ("mass_damping", "stiffness_damping")}
            parts = self.energy.kronecker_parts(self.energy.mass, atoms, alpha) + self.energy.kronecker_parts(
                self.energy.stiffness, atoms, beta)
            self._dissipation = QuadraticForm([c.v for c in self.coordinates], parts)

    # ------------------------------------------------------------------ energies
    # ------------------------------------------------------------------ fields
    def apply_symbolic(self, rows: np.ndarray, factor: ca.SX) -> ca.SX:
        return ca.mtimes(ca.mtimes(ca.DM(rows), self._unknowns), factor)

    def apply_numeric(self, rows: np.ndarray, factor: np.ndarray) -> np.ndarray:
        nq, npts, outer = rows.shape
        return np.einsum("qpo,b->qpob", rows, factor).reshape(nq, npts, outer * factor.size)

    # ------------------------------------------------------------------ numbers
    def atom_values(self, overrides: Mapping[str, float] | None = None) -> dict:
        """The numeric value of every atom of the energies at the parameter values."""
        symbols = ring_symbols(self.inner_radius, self.values(overrides))
        return self.energy.atoms(symbols, {t.atom for t in self.energy.stiffness + self.energy.mass})

    def block_matrices(
        self, overrides: Mapping[str, float] | None = None
    ) -> list[tuple[WaveBlock, slice, np.ndarray, np.ndarray]]:
        """(block, slice of its coordinates, M, K) of every wave block, dense and read-only, at the parameter values.

        Blocks with equal matrices (the two families of a wave n ≥ 1) share the same arrays.
        """
        atoms = self.atom_values(overrides)
        mass = self.energy.block_matrices(self.energy.radial_sums(self.energy.mass, atoms))
        stiffness = self.energy.block_matrices(self.energy.radial_sums(self.energy.stiffness, atoms))
        return list(zip(self.layout.blocks, self.layout.block_slices(), mass, stiffness))
