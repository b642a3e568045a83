"""The ring's energies as pre-integrated, parameter-affine parts: ½ qᵀ K(p) q and ½ q̇ᵀ M(p) q̇.

Every energy integral of a wave block factorises into an angular integral (π, 2π or 0), an axial
integral in ζ = x/B and a radial integral in t = r̄/h (volume element r dr dθ dx = (R0 + h t) h dt dθ B dζ):

* axial integrals ∫₀¹ φ_a^(i) φ_c^(j) dζ (i, j ∈ {0, 1} derivatives) and the end values φ(0), φ(1) are
  numbers, computed once; B enters only as the power B^(1 − #∂ζ);
* radial integrals are done with one Gauss–Legendre rule t_k, w_k on [0, 1] (``radial_points``) with
  numeric basis values ψ(t_k), ψ′(t_k); h enters only as powers and through r_k = R0 + h t_k:
  weight r → R0·Σ w_k(…) + h·Σ w_k t_k(…) (numeric matrices), weight 1 → Σ w_k(…), weight 1/r (terms
  with two ψ/r factors) → Σ_k [1/(R0 + h t_k)]·w_k ψ(t_k)ψ(t_k)ᵀ. Never cos(qπ r̄/h) with a symbolic h
  at a symbolic point (docs/ring-notes.md, §Pre-integrated parts).

Each part is an :class:`EnergyTerm` a(p) · N ⊗ S: a scalar *atom* a(p) (a product of λ, μ, ρ or a
support density with powers of B and h, and possibly one 1/r_k), a numeric "outer" matrix N over
(block, field, axial index) holding the angular integrals, n^p and the axial integrals, and a numeric
radial matrix S. One rule in each direction is used for *all* integrals, so that the stiffness is the
exact energy of the sampled strains: positive semi-definite, with rigid-body motions of exactly zero
energy whatever the rule.

End springs (seed eq. 4, corrected to r dr̄ dθ): ½ ∬ (k_x u² + k_t (v² + w²)) r dr̄ dθ at x = 0 and x = B,
with equal densities on both faces and k_θ = k_r = k_t. A rigid translation δ across the axis then
stores ½ δ² · 2 k_t A (A = π(R1² − R0²); docs/derivations.md, §End springs), an axial one ½ δ² · 2 k_x A;
so the *total* support stiffnesses of the paper's Table 4 (both faces together) are K_t = 2 k_t A and K_a = 2 k_x A,
and the densities are k_t = K_t/(2A), k_x = K_a/(2A). The atoms carry k·h = K/(2π(2R0 + h)). With the
printed measure (``support_measure = "printed"``: ½ ∬ (…) dθ dr̄, the support parameters being the
densities k themselves; :mod:`components.ring.end_springs`) the radial weight is 1 instead of r and the
atoms carry k·h.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from itertools import product

import numpy as np
import scipy.sparse as sp

from components.ring.basis import OrthonormalSet, gauss_legendre
from components.ring.end_springs import DEFAULT_MEASURE, end_spring_measure
from components.ring.layout import ANGULAR, FIELDS, RingLayout, WaveBlock
from components.ring.strains import ENERGY_GROUPS, STRAINS
from gearsym import ca

#: An atom: (material, power of B, power of h, quadrature node k of a 1/r_k factor or None).
AtomKey = tuple[str, int, int, int | None]
#: An outer matrix: (field i, field j, axial integral, angular function, power of n).
OuterKey = tuple[str, str, str, str, int]


@dataclass(frozen=True)
class RingSymbols:
    """The symbols the ring's energy is affine in (SX), and the fixed bore radius R0 [m].

    h = R0(γ − 1); λ = Eν/((1 + ν)(1 − 2ν)), μ = E/(2(1 + ν)) (Lamé constants).
    """

    inner_radius: float
    gamma: ca.SX
    face_width: ca.SX
    youngs_modulus: ca.SX
    poisson_ratio: ca.SX
    density: ca.SX
    support_transverse: ca.SX
    support_axial: ca.SX

    @property
    def thickness(self) -> ca.SX:
        """h = R1 − R0 = R0(γ − 1) [m]."""
        return self.inner_radius * (self.gamma - 1)

    @property
    def lame_lambda(self) -> ca.SX:
        """λ = Eν/((1 + ν)(1 − 2ν)) [Pa]."""
        e, nu = self.youngs_modulus, self.poisson_ratio
        return e * nu / ((1 + nu) * (1 - 2 * nu))

    @property
    def shear_modulus(self) -> ca.SX:
        """μ = E/(2(1 + ν)) [Pa]."""
        return self.youngs_modulus / (2 * (1 + self.poisson_ratio))


@dataclass(frozen=True)
class EnergyTerm:
    """A part atom(p) · N_outer ⊗ radial of an energy's matrix."""

    atom: AtomKey
    outer: OuterKey
    radial: np.ndarray


class AxialIntegrals:
    """∫₀¹ φ^(i) φ^(j)ᵀ dζ for i, j ∈ {X, Xd} and the end matrix φ(0)φ(0)ᵀ + φ(1)φ(1)ᵀ, by a ``points``-point rule."""

    def __init__(self, basis: OrthonormalSet, points: int) -> None:
        nodes, weights = gauss_legendre(points)
        values = {"X": basis.values(nodes, 0), "Xd": basis.values(nodes, 1)}
        self.matrices = {f"{i},{j}": (values[i] * weights) @ values[j].T for i, j in product(values, values)}
        ends = basis.values(np.array([0.0, 1.0]))
        self.matrices["ends"] = ends @ ends.T


class RadialRule:
    """The radial Gauss–Legendre rule t_k, w_k and ψ(t_k), ψ′(t_k) for a radial set."""

    def __init__(self, basis: OrthonormalSet, points: int) -> None:
        self.nodes, self.weights = gauss_legendre(points)
        self.values = {"R": basis.values(self.nodes, 0), "Rd": basis.values(self.nodes, 1)}
        self.values["Ro"] = self.values["R"]

    def integral(self, op_i: str, op_j: str, power: int) -> np.ndarray:
        """Σ_k w_k t_k^power op_i(t_k) op_j(t_k)ᵀ."""
        return (self.values[op_i] * self.weights * self.nodes**power) @ self.values[op_j].T

    def node(self, op_i: str, op_j: str, k: int) -> np.ndarray:
        """w_k op_i(t_k) op_j(t_k)ᵀ."""
        return self.weights[k] * np.outer(self.values[op_i][:, k], self.values[op_j][:, k])


class RingEnergy:
    """Stiffness (strain + end springs) and mass of a ring as lists of :class:`EnergyTerm`.

    ``layout`` fixes the blocks; ``axial``/``radial`` are the 1-D sets; ``inner_radius`` is R0 [m];
    ``axial_points``/``radial_points`` the Gauss–Legendre rules in ζ and t; ``support_measure`` the reading
    of the end springs' measure (:mod:`components.ring.end_springs`).
    """

    def __init__(
        self,
        layout: RingLayout,
        axial: OrthonormalSet,
        radial: OrthonormalSet,
        inner_radius: float,
        axial_points: int,
        radial_points: int,
        support_measure: str = DEFAULT_MEASURE,
    ) -> None:
        self.layout = layout
        self.inner_radius = float(inner_radius)
        self.support_measure = end_spring_measure(support_measure)
        self.axial = AxialIntegrals(axial, axial_points)
        self.rule = RadialRule(radial, radial_points)
        self.stiffness = self._combine(self._strain_terms() + self._support_terms())
        self.mass = self._combine(self._mass_terms())
        self._outer_cache: dict[OuterKey, sp.csc_matrix] = {}

    # ------------------------------------------------------------------ terms
    def _weighted(
        self, atom: tuple[str, int, int], outer: OuterKey, op_i: str, op_j: str, weight: int, factor: float
    ) -> list[EnergyTerm]:
        """Terms of factor·∫ op_i op_j r^weight dt for weight r (two atoms), 1 or 1/r (one atom per node)."""
        material, b_power, h_power = atom
        if weight == 1:
            return [
                EnergyTerm((material, b_power, h_power, None), outer, factor * self.inner_radius * self.rule.integral(op_i, op_j, 0)),
                EnergyTerm((material, b_power, h_power + 1, None), outer, factor * self.rule.integral(op_i, op_j, 1)),
            ]
        if weight == 0:
            return [EnergyTerm((material, b_power, h_power, None), outer, factor * self.rule.integral(op_i, op_j, 0))]
        return [
            EnergyTerm((material, b_power, h_power, k), outer, factor * self.rule.node(op_i, op_j, k))
            for k in range(len(self.rule.nodes))
        ]

    def _strain_terms(self) -> list[EnergyTerm]:
        """K = ∫ [λ e eᵀ + 2μ Σ ε_ii ε_iiᵀ + μ Σ γγᵀ] dV, pair by pair of strain terms."""
        terms = []
        for material, factor, names in ENERGY_GROUPS:
            kind = STRAINS[names[0]][0]
            linear = [t for name in names for t in STRAINS[name][1]]
            for ti, tj in product(linear, linear):
                outer = (ti.field, tj.field, f"{ti.axial},{tj.axial}", kind, ti.wave_power + tj.wave_power)
                b_power = 1 - (ti.axial == "Xd") - (tj.axial == "Xd")
                h_power = 1 - (ti.radial == "Rd") - (tj.radial == "Rd")
                weight = 1 - (ti.radial == "Ro") - (tj.radial == "Ro")
                terms += self._weighted((material, b_power, h_power), outer, ti.radial, tj.radial, weight,
                                        factor * ti.sign * tj.sign)
        return terms

    def _support_terms(self) -> list[EnergyTerm]:
        """End springs: k·h ∫ ψψᵀ (R0 + h t) dt (area) or k·h ∫ ψψᵀ dt (printed) ⊗ (φ(0)φ(0)ᵀ + φ(1)φ(1)ᵀ).

        Each with the angular integral of its field.
        """
        weight, h_power = (1, 0) if self.support_measure.weighted_by_radius else (0, 1)
        terms = []
        for field in FIELDS:
            material = "support_axial" if field == "u" else "support_transverse"
            outer = (field, field, "ends", ANGULAR[field], 0)
            terms += self._weighted((material, 0, h_power), outer, "R", "R", weight, 1.0)
        return terms

    def _mass_terms(self) -> list[EnergyTerm]:
        """M = ρ ∫ ψψᵀ r dV per field: ρ B h (R0 ∫ψψᵀ + h ∫ψψᵀ t) ⊗ ∫φφᵀ."""
        terms = []
        for field in FIELDS:
            terms += self._weighted(("rho", 1, 1), (field, field, "X,X", ANGULAR[field], 0), "R", "R", 1, 1.0)
        return terms

    @staticmethod
    def _combine(terms: Iterable[EnergyTerm]) -> list[EnergyTerm]:
        """Sum the radial matrices of terms with the same atom and outer matrix."""
        total: dict[tuple[AtomKey, OuterKey], np.ndarray] = defaultdict(lambda: 0.0)
        for term in terms:
            total[(term.atom, term.outer)] = total[(term.atom, term.outer)] + term.radial
        return [EnergyTerm(atom, outer, radial) for (atom, outer), radial in total.items()]

    # ------------------------------------------------------------------ atoms
    def atoms(self, symbols: RingSymbols, keys: Iterable[AtomKey]) -> dict[AtomKey, ca.SX]:
        """The SX value of each atom key."""
        h = symbols.thickness
        springs = self.support_measure
        base = {
            "lambda": symbols.lame_lambda,
            "mu": symbols.shear_modulus,
            "rho": symbols.density,
            "support_transverse": springs.spring_atom(symbols.support_transverse, self.inner_radius, h),
            "support_axial": springs.spring_atom(symbols.support_axial, self.inner_radius, h),
        }
        out = {}
        for key in keys:
            material, b_power, h_power, node = key
            value = base[material] * symbols.face_width**b_power * h**h_power
            if node is not None:
                value = value / (self.inner_radius + h * self.rule.nodes[node])
            out[key] = value
        return out

    # ------------------------------------------------------------------ outer matrices
    def outer_factor(self, key: OuterKey, block: WaveBlock) -> float:
        """Angular integral × n^p of an outer matrix in one block (0 if the block lacks a field)."""
        field_i, field_j, _, kind, power = key
        if field_i not in block.fields or field_j not in block.fields:
            return 0.0
        return block.angular_integral(kind) * float(block.wave) ** power

    def outer_matrix(self, key: OuterKey) -> sp.csc_matrix:
        """The numeric outer matrix N of a key over all blocks (sparse, block-diagonal in the waves)."""
        if key not in self._outer_cache:
            axial = self.axial.matrices[key[2]]
            rows, cols, data = [], [], []
            for block in self.layout.blocks:
                factor = self.outer_factor(key, block)
                if factor == 0.0:
                    continue
                ri, cj = self.layout.outer_indices(block, key[0]), self.layout.outer_indices(block, key[1])
                rows.append(np.repeat(ri, len(cj)))
                cols.append(np.tile(cj, len(ri)))
                data.append((factor * axial).ravel())
            size = self.layout.outer_size
            matrix = sp.csc_matrix(
                (np.concatenate(data), (np.concatenate(rows), np.concatenate(cols))), shape=(size, size)
            ) if data else sp.csc_matrix((size, size))
            self._outer_cache[key] = matrix
        return self._outer_cache[key]

    def kronecker_parts(
        self, terms: list[EnergyTerm], atoms: Mapping[AtomKey, ca.SX], scale: ca.SX | float = 1.0
    ) -> list[tuple[ca.SX, sp.csc_matrix]]:
        """Quadratic-form parts (S(p), N): per outer key, S(p) = scale · Σ atom(p) · radial (an SX k×k)."""
        grouped: dict[OuterKey, ca.SX] = {}
        for term in terms:
            contribution = atoms[term.atom] * ca.DM(term.radial)
            grouped[term.outer] = grouped[term.outer] + contribution if term.outer in grouped else contribution
        parts = []
        for key, radial in grouped.items():
            outer = self.outer_matrix(key)
            if outer.nnz:
                parts.append((scale * radial, outer))
        return parts

    # ------------------------------------------------------------------ numeric blocks
    @staticmethod
    def radial_sums(terms: list[EnergyTerm], atom_values: Mapping[AtomKey, float]) -> dict[OuterKey, np.ndarray]:
        """Per outer key, the numeric radial matrix Σ_terms atom · radial at given atom values."""
        sums: dict[OuterKey, np.ndarray] = defaultdict(lambda: 0.0)
        for term in terms:
            sums[term.outer] = sums[term.outer] + atom_values[term.atom] * term.radial
        return dict(sums)

    def block_matrices(self, sums: Mapping[OuterKey, np.ndarray]) -> list[np.ndarray]:
        """The dense symmetric matrix of every block (layout order) from the radial sums of :meth:`radial_sums`.

        A block's matrix is Σ_keys (angular integral · n^p) N_axial ⊗ S_radial over its fields; the Kronecker
        products are formed once for all blocks. Blocks with the same fields and factors have equal matrices
        (for n ≥ 1 the sin family is the cos family turned, :mod:`components.ring.layout`): they share one
        read-only array.
        """
        width = self.layout.axial_size * self.layout.radial_size
        krons = {key: np.kron(self.axial.matrices[key[2]], radial) for key, radial in sums.items()}
        built: dict[tuple, np.ndarray] = {}
        out = []
        for block in self.layout.blocks:
            factors = tuple(self.outer_factor(key, block) for key in krons)
            signature = (block.fields, factors)
            if signature not in built:
                matrix = np.zeros((len(block.fields) * width,) * 2)
                for (key, kron), factor in zip(krons.items(), factors):
                    if factor == 0.0:
                        continue
                    i, j = block.fields.index(key[0]), block.fields.index(key[1])
                    matrix[i * width : (i + 1) * width, j * width : (j + 1) * width] += factor * kron
                matrix = 0.5 * (matrix + matrix.T)
                matrix.setflags(write=False)
                built[signature] = matrix
            out.append(built[signature])
        return out

    def project(self, terms: list[EnergyTerm], basis: np.ndarray) -> dict[AtomKey, np.ndarray]:
        """Φᵀ A_atom Φ for every atom, A_atom = Σ_{terms of the atom} N ⊗ S, symmetrised; Φ = ``basis``.

        Block by block: each term's (axial ⊗ radial) acts on the block's rows of Φ by two matrix products,
        accumulated per atom, and one product with Φᵀ per atom closes the block.
        """
        a, k = self.layout.axial_size, self.layout.radial_size
        width = a * k
        m = basis.shape[1]
        out: dict[AtomKey, np.ndarray] = defaultdict(lambda: np.zeros((m, m)))
        for block, rows in zip(self.layout.blocks, self.layout.block_slices()):
            local = basis[rows]
            used = np.flatnonzero(np.any(local != 0.0, axis=0))
            if used.size == 0:
                continue
            local = local[:, used]
            applied: dict[AtomKey, np.ndarray] = {}
            for term in terms:
                factor = self.outer_factor(term.outer, block)
                if factor == 0.0:
                    continue
                i, j = block.fields.index(term.outer[0]), block.fields.index(term.outer[1])
                right = (self.axial.matrices[term.outer[2]] @ local[j * width : (j + 1) * width].reshape(a, k * used.size))
                product = (term.radial @ right.reshape(a, k, used.size)).reshape(width, used.size)
                target = applied.setdefault(term.atom, np.zeros_like(local))
                target[i * width : (i + 1) * width] += factor * product
            for atom, product in applied.items():
                value = local.T @ product
                out[atom][np.ix_(used, used)] += 0.5 * (value + value.T)
        return dict(out)
