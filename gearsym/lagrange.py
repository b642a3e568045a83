"""Lagrange's equations by CasADi differentiation, term by term, scattered into sparse matrices.

For coordinates q with velocities v = q̇, kinetic energy T(q, v), potential energy V(q, t),
dissipation D(v) and work of external loads W(q, t), Lagrange's equations read

    d/dt(∂T/∂v) − ∂T/∂q + ∂V/∂q + ∂D/∂v = ∂W/∂q.

Linearised about q = v = 0, with T = ½vᵀM v + vᵀN q + ½qᵀS q + cᵀq + … (each block the exact
second derivative at 0), this is  M q̈ + C q̇ + K q = F  with

    M = ∂²T/∂v²,   C = ∂²D/∂v² + (N − Nᵀ),   K = ∂²V/∂q² − ∂²T/∂q² − ∂²W/∂q² + ∂²D/∂v∂q,
    F = ∂W/∂q + ∂T/∂q − ∂V/∂q − ∂D/∂v        (all at q = v = 0; N = ∂²T/∂v∂q: gyroscopic).

This is exact when every energy is quadratic in (q, v) (its second derivatives free of q and v);
otherwise it is the linearisation about q = v = 0, which the caller must ask for (the assembly,
:meth:`gearsym.system.System.assemble`, refuses a non-quadratic term otherwise). Time may enter V
and W (K(t), F(t)), not M or C: ∂T/∂v and D must not depend on t.

Each energy term is differentiated with respect to only the variables it contains (CasADi
``hessian``/``jacobian`` on SX), and the local blocks are added into global triplets. A
:class:`~gearsym.component.QuadraticForm` ½ xᵀ A(p) x contributes ½(A + Aᵀ) to the Hessian — the
same result CasADi's ``hessian`` gives (tests/test_lagrange.py checks it), obtained without
differentiating a large dense expression, which costs minutes (docs/casadi-notes.md). A
Kronecker part N ⊗ S(p) of a form (numeric N, small symbolic S) is kept in that factored form
(:class:`KroneckerPart`) until the model's Functions are built, where it costs one outer product of
the nonzeros of N with vec S and one numeric scatter (:func:`gearsym.model._matrix_function`).

A scalar spring (δ = aᵀq + e, V = ½kδ², D = ½c(aᵀq̇)²) whose gradient a(p) depends on parameters is
not differentiated at all: its Hessians are k·a aᵀ and c·a aᵀ and its force −k e·a, kept as
:class:`RankOnePart` s — the gradient a(p) once, the scalar weight — and expanded only in the model's
Functions (:func:`add_scalar_spring`). Differentiating ½kδ² instead gives a dense SX Hessian of |a|²
entries built from a(p)'s expressions: for a flexible ring's mesh, whose a(p) averages the Ritz field
along the contact line, about 70 000 nodes per mesh and matrix, built, stored and evaluated for K, K̄
and C each. With a numeric a (a mesh between rigid gears) the Hessian is k times constants, one node
per entry: such a spring is differentiated as any other term (:meth:`gearsym.system.System.assemble`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from gearsym.casadi_setup import ca
from gearsym.component import QuadraticForm
from gearsym.errors import ModelError

KINETIC, POTENTIAL, DISSIPATION, WORK = "T", "V", "D", "W"
KIND_NAMES = {KINETIC: "kinetic energy T", POTENTIAL: "potential energy V", DISSIPATION: "dissipation D",
               WORK: "work of loads W"}


@dataclass(frozen=True)
class KroneckerPart:
    """A matrix contribution N ⊗ S(p), symmetrised, scattered to global rows and columns.

    ``coefficient`` is vec S (k² × 1 SX, column-major), ``outer`` the numeric m×m matrix N, and
    ``index[i·k + b]`` the global row of local variable i·k + b (−1 where it is grounded). The
    contribution to the global matrix is ½(P(N ⊗ S)Pᵀ + P(N ⊗ S)ᵀPᵀ), P the scatter of ``index``.
    """

    coefficient: ca.SX
    outer: sp.csc_matrix
    index: np.ndarray

    @property
    def block_size(self) -> int:
        """k, the size of S."""
        return self.index.size // self.outer.shape[0]


@dataclass(frozen=True)
class RankOnePart:
    """A contribution w·a aᵀ to a matrix, or w·a to a vector: a scalar spring's stiffness, damping or force.

    ``direction`` is aᵀ, the 1 × n sparse SX row of the spring's deflection gradient over the model's
    coordinates (the same object for every part of one spring, so its nodes exist once); ``weight``
    is the scalar w(t, p).
    """

    weight: ca.SX
    direction: ca.SX


@dataclass
class SparseSum:
    """A sparse matrix (or vector) being assembled: SX triplets, parameter-affine, Kronecker and rank-one parts."""

    shape: tuple[int, int]
    blocks: list[ca.SX] = field(default_factory=list)
    affine: list[tuple[ca.SX, sp.csc_matrix]] = field(default_factory=list)
    kronecker: list[KroneckerPart] = field(default_factory=list)
    rank_one: list[RankOnePart] = field(default_factory=list)

    def add_block(self, rows: list[int], cols: list[int], block: ca.SX, sign: float = 1.0) -> None:
        """Add ``sign·block`` at the given global rows and columns (structural nonzeros only)."""
        block = ca.sparsify(ca.SX(block))
        if block.nnz() == 0:
            return
        local_rows, local_cols = block.sparsity().get_triplet()
        values = block.nz[:] if sign == 1.0 else sign * block.nz[:]
        self.blocks.append(ca.SX.triplet([rows[r] for r in local_rows], [cols[c] for c in local_cols], values, *self.shape))

    def add(self, other: SparseSum, sign: float = 1.0) -> None:
        """Add all parts of ``other`` (of the same shape), times ``sign``."""
        self.blocks.extend(other.blocks if sign == 1.0 else [sign * b for b in other.blocks])
        self.affine.extend(other.affine if sign == 1.0 else [(sign * c, m) for c, m in other.affine])
        self.kronecker.extend(other.kronecker if sign == 1.0 else [
            KroneckerPart(sign * k.coefficient, k.outer, k.index) for k in other.kronecker])
        self.rank_one.extend(other.rank_one if sign == 1.0 else [
            RankOnePart(sign * r.weight, r.direction) for r in other.rank_one])

    @staticmethod
    def difference(minuend: SparseSum, subtrahend: SparseSum) -> SparseSum:
        """minuend − subtrahend (of the same shape), e.g. a dynamic matrix less its static mean."""
        result = SparseSum(minuend.shape)
        result.add(minuend)
        result.add(subtrahend, sign=-1.0)
        return result

    def add_affine(self, coefficient: ca.SX, matrix: sp.csc_matrix) -> None:
        """Add coefficient(p)·matrix with a numeric sparse ``matrix`` of the global shape."""
        if matrix.nnz:
            self.affine.append((ca.SX(coefficient), sp.csc_matrix(matrix)))

    def add_kronecker(self, coefficient: ca.SX, outer: sp.csc_matrix, index: np.ndarray) -> None:
        """Add ½(P(N ⊗ S)Pᵀ + transpose) for N = ``outer``, vec S = ``coefficient``, P from ``index``."""
        if outer.nnz:
            self.kronecker.append(KroneckerPart(ca.SX(coefficient), sp.csc_matrix(outer), np.asarray(index, dtype=int)))

    def add_rank_one(self, weight: ca.SX | float, direction: ca.SX) -> None:
        """Add w·a aᵀ (a matrix) or w·a (a vector) for w = ``weight``, aᵀ = ``direction`` (1 × n SX row)."""
        weight = ca.SX(weight)
        if not weight.is_zero() and direction.nnz():
            self.rank_one.append(RankOnePart(weight, direction))

    @property
    def symbolic_only(self) -> bool:
        """True if the sum is its SX block part alone (no affine, Kronecker or rank-one part)."""
        return not (self.affine or self.kronecker or self.rank_one)

    def sx_part(self) -> ca.SX:
        """The SX block part as one sparse SX matrix (a balanced sum of the blocks)."""
        blocks = list(self.blocks)
        if not blocks:
            return ca.SX(*self.shape)
        while len(blocks) > 1:
            blocks = [blocks[i] + blocks[i + 1] if i + 1 < len(blocks) else blocks[i] for i in range(0, len(blocks), 2)]
        return blocks[0]


@dataclass
class LinearSystemParts:
    """M, C, K, F under assembly, plus the static K and F (mean stiffness, mean loads)."""

    size: int
    mass: SparseSum = field(init=False)
    damping: SparseSum = field(init=False)
    stiffness: SparseSum = field(init=False)
    force: SparseSum = field(init=False)

    def __post_init__(self) -> None:
        n = self.size
        self.mass = SparseSum((n, n))
        self.damping = SparseSum((n, n))
        self.stiffness = SparseSum((n, n))
        self.force = SparseSum((n, 1))

    def add(self, other: LinearSystemParts) -> None:
        """Add the parts of ``other`` (same size); the block objects are shared, not copied."""
        for name in ("mass", "damping", "stiffness", "force"):
            getattr(self, name).add(getattr(other, name))


def _local_variables(expression: ca.SX, index: dict[int, int]) -> tuple[list[int], list[ca.SX]]:
    """Global indices and symbols of the variables (from ``index``: hash → global index) in an expression."""
    found = [(index[s.element_hash()], s) for s in ca.symvar(expression) if s.element_hash() in index]
    found.sort(key=lambda pair: pair[0])
    return [i for i, _ in found], [s for _, s in found]


def add_scalar_term(
    parts: LinearSystemParts,
    kind: str,
    expression: ca.SX,
    q_index: dict[int, int],
    v_index: dict[int, int],
) -> bool:
    """Differentiate one scalar energy term and add its contributions to M, C, K, F.

    Returns whether the term is quadratic in (q, q̇): every second derivative is free of q and q̇
    (CasADi's ``is_quadratic`` criterion, here at no extra cost). If it is not, the contributions are
    those of its second-order Taylor expansion at q = q̇ = 0 — the caller decides whether that
    linearisation was asked for. A potential energy or a work that depends on velocities raises
    :class:`ModelError`. A dissipation's mixed derivative ∂²D/∂q̇∂q enters K (the damping force
    ∂D/∂q̇ linearised in q). Time in T or D is the caller's to refuse (M and C are constant; a
    time-dependent ∂T/∂q̇ would also need ∂²T/∂q̇∂t in d/dt(∂T/∂q̇)).
    """
    q_rows, q_vars = _local_variables(expression, q_index)
    v_rows, v_vars = _local_variables(expression, v_index)
    zero_vars = ca.vertcat(*(q_vars + v_vars)) if q_vars or v_vars else None
    quadratic = True

    def at_zero(value: ca.SX, second: bool = True) -> ca.SX:
        """``value`` at q = q̇ = 0; a second derivative that depends on q or q̇ makes the term non-quadratic."""
        nonlocal quadratic
        if zero_vars is None or not ca.depends_on(value, zero_vars):  # e.g. the Hessian of a quadratic energy
            return value
        quadratic = quadratic and not second
        return ca.substitute(value, zero_vars, ca.SX.zeros(zero_vars.shape))

    if kind in (POTENTIAL, WORK) and v_vars:
        raise ModelError(f"the {KIND_NAMES[kind]} depends on the velocities {[str(v) for v in v_vars]}; it may depend"
                         " only on the coordinates, time and parameters")
    if kind == KINETIC:
        if v_vars:
            v = ca.vertcat(*v_vars)
            hess_v, grad_v = ca.hessian(expression, v)
            parts.mass.add_block(v_rows, v_rows, at_zero(hess_v))
            if q_vars:
                mixed = at_zero(ca.jacobian(grad_v, ca.vertcat(*q_vars)))
                parts.damping.add_block(v_rows, q_rows, mixed)
                parts.damping.add_block(q_rows, v_rows, mixed.T, sign=-1.0)
        if q_vars:
            hess_q, grad_q = ca.hessian(expression, ca.vertcat(*q_vars))
            parts.stiffness.add_block(q_rows, q_rows, at_zero(hess_q), sign=-1.0)
            parts.force.add_block(q_rows, [0], at_zero(grad_q, second=False))
    elif kind in (POTENTIAL, WORK):
        if q_vars:
            hess_q, grad_q = ca.hessian(expression, ca.vertcat(*q_vars))
            sign = 1.0 if kind == POTENTIAL else -1.0
            parts.stiffness.add_block(q_rows, q_rows, at_zero(hess_q), sign=sign)
            parts.force.add_block(q_rows, [0], at_zero(grad_q, second=False), sign=-sign)
    elif kind == DISSIPATION:
        if v_vars:
            hess_v, grad_v = ca.hessian(expression, ca.vertcat(*v_vars))
            parts.damping.add_block(v_rows, v_rows, at_zero(hess_v))
            if q_vars:
                parts.stiffness.add_block(v_rows, q_rows, at_zero(ca.jacobian(grad_v, ca.vertcat(*q_vars))))
            parts.force.add_block(v_rows, [0], at_zero(grad_v, second=False), sign=-1.0)
    else:  # pragma: no cover - internal misuse
        raise ValueError(f"unknown energy kind {kind!r}")
    return quadratic


def add_quadratic_form(
    parts: LinearSystemParts,
    kind: str,
    form: QuadraticForm,
    global_index: list[int | None],
) -> None:
    """Add a quadratic form ½ xᵀ A(p) x: its Hessian ½(A + Aᵀ) scattered to the global indices.

    ``global_index[i]`` is the global row of variable i of the form, or None where it is grounded.
    Scalar parts c(p)·A are scattered numerically now; Kronecker parts N ⊗ S(p) are kept factored.
    """
    keep = np.array([i for i, g in enumerate(global_index) if g is not None], dtype=int)
    targets = np.array([global_index[i] for i in keep], dtype=int)
    index = np.array([-1 if g is None else g for g in global_index], dtype=int)
    n = parts.size
    scatter = sp.csc_matrix((np.ones(len(keep)), (targets, keep)), shape=(n, len(global_index)))
    destination = {KINETIC: parts.mass, POTENTIAL: parts.stiffness, DISSIPATION: parts.damping}.get(kind)
    if destination is None:
        raise ModelError(f"the {KIND_NAMES[kind]} cannot be a quadratic form (only T, V and D can)")
    for coefficient, matrix in form.parts:
        if QuadraticForm.block_size(coefficient) == 1:
            destination.add_affine(coefficient, sp.csc_matrix(scatter @ matrix @ scatter.T))
        else:
            destination.add_kronecker(coefficient, matrix, index)


def add_scalar_spring(
    parts: LinearSystemParts,
    kind: str,
    direction: ca.SX,
    weight: ca.SX,
    offset: ca.SX | float = 0.0,
) -> None:
    """Add the Lagrange terms of a scalar spring's energy, δ = aᵀq + e, in rank-one form.

    ``kind`` POTENTIAL, V = ½ k δ² with k = ``weight``: K += k·a aᵀ, F −= k e·a (``offset`` e);
    ``kind`` DISSIPATION, D = ½ c (aᵀq̇)² with c = ``weight``: C += c·a aᵀ. These are exactly the
    derivatives :func:`add_scalar_term` takes of the same energies (∂²V/∂q², −∂V/∂q at q = 0,
    ∂²D/∂q̇²; ∂²D/∂q̇∂q = 0), without differentiating. ``direction`` is aᵀ (1 × n SX row, free of q, q̇).
    """
    if kind == POTENTIAL:
        parts.stiffness.add_rank_one(weight, direction)
        parts.force.add_rank_one(-weight * offset, direction)
    elif kind == DISSIPATION:
        parts.damping.add_rank_one(weight, direction)
    else:  # pragma: no cover - internal misuse
        raise ValueError(f"a scalar spring has no {KIND_NAMES.get(kind, kind)} of its own")
