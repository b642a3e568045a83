"""A reduction basis of the flexible ring that spans its dynamics at a set of parameter points (a design box).

The global-basis method of parametric model reduction (Benner, Gugercin & Willcox, "A survey of
projection-based model reduction methods for parametric dynamical systems", SIAM Review 57:483–531,
2015, §4.1): one fixed basis Φ is built from snapshots at sample points p_s of the parameter domain and
compressed, and the reduced matrices ΦᵀK(p)Φ, ΦᵀM(p)Φ stay functions of p (here affine in the ring's
energy atoms, so symbolic). It needs no interpolation of reduced matrices between points, unlike the
manifold interpolation of Amsallem & Farhat (AIAA J. 46:1803–1813, 2008), and it keeps the reduced model
one symbolic function of p, which is what sensitivities and optimisation need.

Snapshots at every point p_s (the nominal point included):

* the ring's modes below the cutoff (rigid-body modes included), block by block;
* the static responses x = K(p_s)⁻¹F(p_s) to unit forces through the load sites (the mesh contact lines),
  along each site's load direction (a mesh's contact normal: a mesh deflects only along it) or, without
  directions, along the three global axes — the static correction vectors of the loads (Craig & Kurdila,
  *Fundamentals of Structural Dynamics*, 2006, §14.6), which carry the ring's compliance above the cutoff.

Norm: the energy norm ‖x‖² = xᵀ W x, W = K(p₀) + σ M(p₀) at the nominal point p₀, with σ = (ω_c/1000)²
(ω_c = 2π·cutoff) only so that rigid-body motions have a norm. In it the Ritz frequency error of a mode
and the compliance error of a load are both the square of the relative residual of the snapshot.

Structure, exploited at every parameter value: K(p) and M(p) are block-diagonal in the wave blocks
(n, family) (:mod:`components.ring.layout`).

* Modes are compressed block by block: a mode vector of the basis lives in one block and has a wave
  number n, and ΦᵀK(p)Φ, ΦᵀM(p)Φ stay block-diagonal among the mode coordinates.
* A static correction couples every wave, and per block it would cost up to six vectors per block and
  point. When the N load sites are rotated copies of one another by 2π/N (equally spaced planets), a
  symmetric combination of the loads with harmonic k excites only the waves n ≡ ±k (mod N); the
  corrections are split by these harmonic classes k = 0 … ⌊N/2⌋ (no more vectors: the class parts of the
  N (or 3N) loads span N (3N) dimensions) and compressed class by class. Every correction vector then lives in one
  class, so mode coordinates and corrections of different classes never couple, at any p. Without that
  symmetry the corrections are compressed together (they mix all waves).

Compression (per block for modes, per class for corrections): the snapshots, each scaled to norm 1 (a
correction's class part by the norm of its whole static response), are compressed by a W-weighted POD —
the method of snapshots, an eigen-decomposition of their Gram matrix — truncated at the smallest size r at
which every snapshot's relative residual is ≤ ``tolerance`` for the modes and ≤ ``correction_tolerance``
(default :data:`CORRECTION_TOLERANCE_FACTOR` · ``tolerance``) for the corrections (not an energy fraction: the
guarantee holds for each snapshot, at every training point). Corrections are first cleared of their part in the span of
the modes (W-orthogonal projection). ``tolerance`` 0 keeps every independent vector (the exact basis of
one point).

Finally, each block's mode vectors are M-orthonormalised and K-diagonalised at the nominal point (a
Rayleigh–Ritz step: the nominal modes come out to the tolerance), and the corrections, made
M-orthogonal to the modes, likewise within their class. Dependent vectors (M-norm² below 1e-10 of the
largest) are dropped.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from threadpoolctl import threadpool_limits

from components.rigid_body import rotation_about_z
from components.ring.flexible import FlexibleRing
from components.ring.modes import RIGID_RELATIVE_TOLERANCE
from components.ring.sites import RingSite
from gearsym import ModelError

#: Static responses whose energy is below this fraction of the largest one are zero to rounding (a load the ring's
#: waves do not carry) and are dropped before they are normalised.
RESPONSE_FLOOR = 1e-20

#: Vectors whose (M- or W-) norm² falls below this fraction of the largest are dependent and dropped.
DEPENDENT_RELATIVE_TOLERANCE = 1e-10
#: σ = (ω_c / NORM_SHIFT_RATIO)² in the norm W = K + σM: three orders below the cutoff, so W is the energy norm
#: of every elastic mode and gives rigid-body motions a norm.
NORM_SHIFT_RATIO = 1000.0
#: By default the static corrections are compressed to this fraction of the tolerance: they carry the fields at
#: points (the ring's stresses under the mesh loads), whose error is linear in a snapshot's residual, not quadratic
#: like a frequency's or a compliance's (studies box_convergence, tests/test_box_accuracy.py).
CORRECTION_TOLERANCE_FACTOR = 1 / 3
#: Relative tolerance on angles and positions when recognising load sites as rotated copies of one another.
SYMMETRY_TOLERANCE = 1e-9


def rayleigh_ritz(gram_m: np.ndarray, gram_k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ω² ascending, T) with Tᵀ G_M T = I and Tᵀ G_K T = diag(ω²) on the independent part of a basis' Gram matrices."""
    s, u = la.eigh(0.5 * (gram_m + gram_m.T))
    keep = s > DEPENDENT_RELATIVE_TOLERANCE * s.max()
    scale = u[:, keep] / np.sqrt(s[keep])
    projected = scale.T @ gram_k @ scale
    eigenvalues, turn = la.eigh(0.5 * (projected + projected.T))
    return eigenvalues, scale @ turn


def compress(gram: np.ndarray, tolerance: float) -> np.ndarray:
    """Coefficients C (snapshots × r) of the POD basis V = S C of snapshots S with Gram matrix G = SᵀWS.

    r is the smallest size at which every snapshot j has ‖s_j − V Vᵀ W s_j‖_W ≤ ``tolerance`` (snapshots scaled
    so that this is their relative residual); V is W-orthonormal.
    """
    eigenvalues, vectors = la.eigh(0.5 * (gram + gram.T))
    order = np.argsort(eigenvalues)[::-1]
    eigenvalues, vectors = eigenvalues[order], vectors[:, order]
    if eigenvalues.size == 0 or eigenvalues[0] <= 0:
        return np.zeros((gram.shape[0], 0))
    independent = int(np.sum(eigenvalues > DEPENDENT_RELATIVE_TOLERANCE * eigenvalues[0]))
    captured = np.cumsum(eigenvalues[:independent, None] * vectors[:, :independent].T ** 2, axis=0)
    residual = np.diag(gram)[None, :] - np.vstack([np.zeros((1, gram.shape[0])), captured])  # after 0, 1, … vectors
    within = np.all(residual <= tolerance**2, axis=1)
    size = int(np.argmax(within)) if within.any() else independent
    return vectors[:, :size] / np.sqrt(eigenvalues[:size])


def cyclic_order(loads: Sequence[RingSite], directions: Sequence[np.ndarray] | None = None) -> int | None:
    """N if the N ≥ 2 load sites (and their load directions) are copies of one rotated by multiples of 2π/N, else None."""
    count = len(loads)
    if count < 2:
        return None
    first = loads[0]
    turns = []
    for i, site in enumerate(loads):
        same = (math.isclose(site.rbar, first.rbar, rel_tol=SYMMETRY_TOLERANCE, abs_tol=1e-12)
                and math.isclose(site.arc, first.arc, abs_tol=SYMMETRY_TOLERANCE)
                and (site.end is None) == (first.end is None)
                and math.isclose(site.start[0], first.start[0], abs_tol=1e-12 + SYMMETRY_TOLERANCE * abs(first.start[0])))
        if not same:
            return None
        shift = site.start[1] - first.start[1]
        if site.end is not None:
            if not (math.isclose(site.end[0], first.end[0], abs_tol=1e-12 + SYMMETRY_TOLERANCE * abs(first.end[0]))
                    and math.isclose(site.end[1] - first.end[1], shift, abs_tol=SYMMETRY_TOLERANCE)):
                return None
        if directions is not None and not np.allclose(directions[i], rotation_about_z(shift) @ directions[0],
                                                      atol=SYMMETRY_TOLERANCE):
            return None
        turn = shift * count / (2 * math.pi)
        if abs(turn - round(turn)) > SYMMETRY_TOLERANCE * count:
            return None
        turns.append(round(turn) % count)
    return count if sorted(turns) == list(range(count)) else None


def harmonic_class(wave: int, order: int) -> int:
    """k = min(n mod N, N − n mod N): the class of the waves n ≡ ±k (mod N) excited by the loads' harmonic k."""
    residue = wave % order
    return min(residue, order - residue)


@dataclass(frozen=True)
class RingBasis:
    """A basis of the ring's Ritz unknowns and what each vector is.

    ``vectors`` (unknowns × m), mode vectors first (by nominal Ritz frequency), then corrections. Per vector:
    ``waves`` (a mode's wave number n; a correction's harmonic class k when ``symmetry`` N is set — its
    lowest wave, n ≡ ±k (mod N) — else None), ``families`` ("cos"/"sin" for modes, None for corrections),
    ``corrections`` (True for static correction vectors) and the Ritz ``eigenvalues`` ω² at the nominal point.
    """

    vectors: np.ndarray
    waves: tuple[int | None, ...]
    families: tuple[str | None, ...]
    corrections: tuple[bool, ...]
    eigenvalues: np.ndarray
    symmetry: int | None

    @property
    def size(self) -> int:
        """Number of basis vectors m."""
        return self.vectors.shape[1]


@dataclass
class _Snapshots:
    """Mode snapshots per block and static responses (unknowns × loads) at one parameter point."""

    modes: list[np.ndarray]
    statics: np.ndarray | None


class _Builder:
    """One construction of a :class:`RingBasis` (:func:`parametric_basis`)."""

    def __init__(self, ring: FlexibleRing, cutoff: float, loads: Sequence[RingSite],
                 directions: Sequence[np.ndarray] | None, nominal: Mapping[str, float], tolerance: float,
                 correction_tolerance: float) -> None:
        self.ring, self.loads, self.directions = ring, list(loads), directions
        self.tolerance, self.correction_tolerance = tolerance, correction_tolerance
        self.limit = (2 * math.pi * cutoff) ** 2
        self.nominal = ring.block_matrices(nominal)
        shift = (2 * math.pi * cutoff / NORM_SHIFT_RATIO) ** 2
        self.norms = [stiffness + shift * mass for _, _, mass, stiffness in self.nominal]
        self.symmetry = cyclic_order(self.loads, directions)
        self._loads_at: dict[tuple[float, float], np.ndarray] = {}
        layout = ring.layout
        self.classes = ([harmonic_class(block.wave, self.symmetry) for block in layout.blocks] if self.symmetry
                        else [0] * len(layout.blocks))

    # ------------------------------------------------------------------ snapshots
    def snapshots(self, values: Mapping[str, float]) -> _Snapshots:
        """The modes below the limit and the static responses to the unit loads at ``values``.

        Blocks that share their matrices (the two families of a wave) share one eigen-solution and factorisation.
        """
        force = self._unit_loads(values) if self.loads else None
        statics = np.zeros(force.shape) if force is not None else None
        solved: dict[tuple[int, int], tuple[np.ndarray, object]] = {}
        modes = []
        for block, rows, mass, stiffness in self.ring.block_matrices(values):
            key = (id(mass), id(stiffness))
            if key not in solved:
                eigenvalues, shapes = self._modes_below_limit(mass, stiffness)
                rigid = eigenvalues.size and eigenvalues[0] <= RIGID_RELATIVE_TOLERANCE * np.trace(stiffness) / np.trace(mass)
                solver = (lambda f, m=mass, k=stiffness: _elastic_solve(m, k, f)) if rigid else _cholesky_solver(stiffness)
                solved[key] = (shapes, solver)
            shapes, solver = solved[key]
            modes.append(shapes)
            if statics is not None:
                statics[rows] = solver(force[rows])
        return _Snapshots(modes, statics)

    def _modes_below_limit(self, mass: np.ndarray, stiffness: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The eigenpairs K φ = λ M φ with λ < the limit; none, without solving, when K − λ_limit M is positive
        definite (Sylvester's law of inertia: then no eigenvalue lies below the limit — most blocks of high waves)."""
        try:
            la.cholesky(stiffness - self.limit * mass, check_finite=False)
            return np.zeros(0), np.zeros((stiffness.shape[0], 0))
        except la.LinAlgError:
            return la.eigh(stiffness, mass, subset_by_value=(-np.inf, self.limit))

    def _unit_loads(self, values: Mapping[str, float]) -> np.ndarray:
        """The generalized forces of unit loads through the sites at ``values``: one column per site and direction.

        They depend on γ and B only (the sites' radial and axial positions in the Ritz functions), so they are
        computed once per (γ, B) of the sample points.
        """
        geometry = self.ring.values(values)
        key = (geometry["gamma"], geometry["face_width"])
        if key not in self._loads_at:
            operators = [self.ring.site_operator(site, "displacement", values).T for site in self.loads]
            self._loads_at[key] = np.hstack(
                operators if self.directions is None else
                [operator @ direction[:, None] for operator, direction in zip(operators, self.directions)])
        return self._loads_at[key]

    # ------------------------------------------------------------------ modes
    def mode_vectors(self, snapshots: list[_Snapshots]) -> list[np.ndarray]:
        """Per block, the W-orthonormal POD vectors of the mode snapshots at every point."""
        out = []
        for b, weight in enumerate(self.norms):
            stack = np.hstack([s.modes[b] for s in snapshots])
            if stack.shape[1] == 0:
                out.append(stack)
                continue
            stack = stack / np.sqrt(np.einsum("ij,ij->j", stack, weight @ stack))
            gram = stack.T @ weight @ stack
            out.append(stack @ compress(gram, self.tolerance))
        return out

    # ------------------------------------------------------------------ corrections
    def correction_vectors(self, snapshots: list[_Snapshots], modes: list[np.ndarray]) -> dict[int, np.ndarray]:
        """Per harmonic class, POD vectors of the static responses cleared of their part in the span of ``modes``."""
        statics = [s.statics for s in snapshots if s.statics is not None]
        if not statics:
            return {}
        stack = np.hstack(statics)
        slices = self.ring.layout.block_slices()
        squared = np.zeros(stack.shape[1])
        for rows, weight, vectors in zip(slices, self.norms, modes):
            local = stack[rows]
            squared += np.einsum("ij,ij->j", local, weight @ local)
            if vectors.shape[1]:
                stack[rows] = local - vectors @ (vectors.T @ (weight @ local))
        # A load with no part in the ring's waves and families (a single-wave ring loaded where its wave has a node)
        # has a zero static response: it adds nothing to the span and is dropped (rounding-level ones with it).
        carried = squared > RESPONSE_FLOOR * squared.max(initial=0.0)
        if not carried.any():
            return {}
        stack, squared = stack[:, carried], squared[carried]
        stack /= np.sqrt(squared)
        out = {}
        for k in sorted(set(self.classes)):
            members = [b for b, c in enumerate(self.classes) if c == k]
            gram = sum(stack[slices[b]].T @ self.norms[b] @ stack[slices[b]] for b in members)
            coefficients = compress(gram, self.correction_tolerance)
            vectors = np.zeros((stack.shape[0], coefficients.shape[1]))
            for b in members:
                vectors[slices[b]] = stack[slices[b]] @ coefficients
            out[k] = vectors
        return out

    # ------------------------------------------------------------------ nominal Ritz step
    def assemble(self, modes: list[np.ndarray], corrections: dict[int, np.ndarray]) -> RingBasis:
        """Ritz-rotate modes per block and corrections per class at the nominal point; stack them."""
        layout = self.ring.layout
        found = []
        ritz_modes = []
        for (block, rows, mass, stiffness), vectors in zip(self.nominal, modes):
            if vectors.shape[1] == 0:
                ritz_modes.append(vectors)
                continue
            eigenvalues, turn = rayleigh_ritz(vectors.T @ mass @ vectors, vectors.T @ stiffness @ vectors)
            vectors = vectors @ turn
            ritz_modes.append(vectors)
            found += [(lam, rows, vectors[:, j], block.wave, block.family) for j, lam in enumerate(eigenvalues)]
        found.sort(key=lambda item: item[0])
        extra = []
        for k, vectors in corrections.items():
            if vectors.shape[1] == 0:
                continue
            gram_m = np.zeros((vectors.shape[1],) * 2)
            gram_k = np.zeros_like(gram_m)
            for (_, rows, mass, stiffness), kept in zip(self.nominal, ritz_modes):
                local = vectors[rows]
                if kept.shape[1]:
                    local = local - kept @ (kept.T @ (mass @ local))
                vectors[rows] = local
                gram_m += local.T @ mass @ local
                gram_k += local.T @ stiffness @ local
            eigenvalues, turn = rayleigh_ritz(gram_m, gram_k)
            rotated = vectors @ turn
            extra += [(lam, rotated[:, j], k if self.symmetry else None) for j, lam in enumerate(eigenvalues)]
        extra.sort(key=lambda item: item[0])
        columns = np.zeros((layout.size, len(found) + len(extra)))
        for i, (_, rows, vector, _, _) in enumerate(found):
            columns[rows, i] = vector
        for i, (_, vector, _) in enumerate(extra):
            columns[:, len(found) + i] = vector
        return RingBasis(
            vectors=columns,
            waves=tuple([f[3] for f in found] + [e[2] for e in extra]),
            families=tuple([f[4] for f in found] + [None] * len(extra)),
            corrections=tuple([False] * len(found) + [True] * len(extra)),
            eigenvalues=np.array([f[0] for f in found] + [e[0] for e in extra]),
            symmetry=self.symmetry,
        )


def _cholesky_solver(stiffness: np.ndarray):
    """F ↦ K⁻¹F for a positive definite block K (one Cholesky factorisation)."""
    factor = la.cho_factor(stiffness)
    return lambda force: la.cho_solve(factor, force)


def _elastic_solve(mass: np.ndarray, stiffness: np.ndarray, force: np.ndarray) -> np.ndarray:
    """K q = F on the elastic modes of a block with rigid-body modes (which carry no static response)."""
    eigenvalues, shapes = la.eigh(stiffness, mass)
    elastic = eigenvalues > RIGID_RELATIVE_TOLERANCE * eigenvalues[-1]
    shapes = shapes[:, elastic]
    return shapes @ ((shapes.T @ force) / eigenvalues[elastic][:, None])


def parametric_basis(
    ring: FlexibleRing,
    *,
    cutoff: float,
    loads: Sequence[RingSite],
    nominal: Mapping[str, float],
    points: Sequence[Mapping[str, float]],
    tolerance: float,
    directions: Sequence[Sequence[float]] | None = None,
    correction_tolerance: float | None = None,
) -> RingBasis:
    """The basis of the module docstring from snapshots at ``nominal`` and ``points`` (full names → values).

    ``cutoff`` [Hz] selects the modes (f < cutoff); ``loads`` are the load sites and
    ``directions`` (one unit 3-vector per site, global frame) their load directions (None: the three axes);
    ``tolerance`` the largest relative residual of any snapshot in the energy norm (0: keep every
    independent vector). BLAS runs on one thread (many small dense problems).
    """
    correction_tolerance = CORRECTION_TOLERANCE_FACTOR * tolerance if correction_tolerance is None else correction_tolerance
    for label, value in (("tolerance", tolerance), ("correction_tolerance", correction_tolerance)):
        if not (isinstance(value, (int, float)) and 0 <= value < 1):
            raise ModelError(f"reduction basis: {label} = {value!r} must be a number with 0 ≤ {label} < 1")
    if directions is not None:
        directions = [np.asarray(d, dtype=float).reshape(3) for d in directions]
        if len(directions) != len(loads) or not all(math.isclose(np.linalg.norm(d), 1.0, rel_tol=1e-9) for d in directions):
            raise ModelError(f"reduction basis: give one unit load direction per load site ({len(loads)}), "
                             f"got {len(directions)} of norms {[round(float(np.linalg.norm(d)), 9) for d in directions]}")
    with threadpool_limits(1):
        builder = _Builder(ring, cutoff, loads, directions, nominal, float(tolerance), float(correction_tolerance))
        snapshots = [builder.snapshots(values) for values in [nominal, *points]]
        modes = builder.mode_vectors(snapshots)
        corrections = builder.correction_vectors(snapshots, modes)
        return builder.assemble(modes, corrections)
