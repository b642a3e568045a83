"""An assembled model: M(p) q̈ + C(p) q̇ + K(t, p) q = F(t, p), as CasADi Functions.

The Functions are derived by :mod:`gearsym.lagrange` from the elements' energies; their parameter
input p is the vector of the model's symbolic parameters in :attr:`Model.parameters` order. The
static versions K̄(p), F̄(p) use the mean stiffness and the mean loads of time-varying elements.
Numbers are put in only by :meth:`Model.parameter_values` / :meth:`Model.matrices`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from gearsym.casadi_setup import ca, dense, to_dm, to_scipy
from gearsym.component import QuadraticForm
from gearsym.elements import TIME
from gearsym.errors import ModelError
from gearsym.lagrange import KroneckerPart, LinearSystemParts, SparseSum
from gearsym.symbols import Coordinate, Parameter


#: The model's matrix Functions (attributes of :class:`Model`).
MATRIX_FUNCTIONS = ("M", "C", "K", "F", "K_static", "F_static")


@dataclass(frozen=True)
class ElementParts:
    """One element's contributions to the dynamic and the static M, C, K, F."""

    name: str
    group: str
    description: str
    dynamic: LinearSystemParts
    static: LinearSystemParts


@dataclass(frozen=True)
class StatedTerm:
    """An energy term as the element stated it (after joins, grounds and fixed parameters)."""

    element: str
    kind: str
    expression: ca.SX | QuadraticForm
    index: list[int | None] | None


@dataclass(frozen=True)
class SpringInfo:
    """A scalar spring of the model: δ = a(p)·q + e(t, p), force k(t, p) δ + c(p) a·q̇."""

    name: str
    group: str
    direction: ca.SX
    stiffness: ca.SX
    mean_stiffness: ca.SX
    offset: ca.SX
    mean_offset: ca.SX
    damping: ca.SX
    unilateral: bool

    @property
    def time_varying(self) -> bool:
        """True if the stiffness depends on time."""
        return bool(ca.depends_on(self.stiffness, TIME))


@dataclass(frozen=True)
class TimeVaryingStiffness:
    """An element other than a scalar spring whose stiffness K_e(t) depends on time.

    ``coordinates`` are the (sorted) model indices of the coordinates its time-varying entries touch:
    K_e(t) − K̄_e lives on that square block (K̄_e from its static potential energy, the stated mean).
    """

    element: str
    group: str
    coordinates: tuple[int, ...]


@dataclass(frozen=True)
class LinearMatrices:
    """Numeric M, C, K (SciPy sparse, CSC) and F (dense) at one time and one parameter set."""

    M: sp.csc_matrix
    C: sp.csc_matrix
    K: sp.csc_matrix
    F: np.ndarray


def _merge(parts: list[SparseSum], shape: tuple[int, int]) -> SparseSum:
    total = SparseSum(shape)
    for part in parts:
        total.add(part)
    return total


def _matrix_function(name: str, inputs: list[ca.SX], input_names: list[str], total: SparseSum) -> ca.Function:
    """A Function of the inputs returning the assembled sparse matrix (SX, affine, Kronecker and rank-one parts).

    The SX triplets and every symbolic coefficient are evaluated by one SX Function; the numeric
    parts enter an MX expression as constants. The Kronecker parts N_j ⊗ S_j(p) together cost one
    outer product vec S_j · nz(N_j)ᵀ each and a single numeric sparse scatter (with the ½ of the
    symmetrisation) into the union of their global patterns — no per-entry expression is built.
    The rank-one parts w_i·a_i a_iᵀ (or w_i·a_i for a vector) are one sparse product Aᵀ diag(w) A
    (or Aᵀw) of the stacked gradient rows A = [a_iᵀ] — again no per-entry expression.
    """
    sx = total.sx_part()
    if total.symbolic_only:
        return ca.Function(name, inputs, [sx], input_names, [name])
    coefficients = ca.vertcat(*[c for c, _ in total.affine], *[part.coefficient for part in total.kronecker])
    weights = ca.vertcat(*[part.weight for part in total.rank_one]) if total.rank_one else ca.SX(0, 1)
    directions = ca.vertcat(*[part.direction for part in total.rank_one]) if total.rank_one else ca.SX(0, total.shape[0])
    parts = ca.Function(f"{name}_parts", inputs, [sx, coefficients, weights, directions])
    mx_inputs = [ca.MX.sym(n, *x.shape) for n, x in zip(input_names, inputs)]
    sx_value, c_value, w_value, a_value = parts(*mx_inputs)
    result = sx_value
    for j, (_, matrix) in enumerate(total.affine):
        result = result + c_value[j] * ca.MX(to_dm(matrix))
    if total.kronecker:
        result = result + _kronecker_sum(total.kronecker, c_value, len(total.affine), total.shape)
    if total.rank_one:
        if total.shape[1] == 1:
            result = result + ca.mtimes(a_value.T, w_value)
        else:
            result = result + ca.mtimes(a_value.T, ca.mtimes(ca.diag(w_value), a_value))
    return ca.Function(name, mx_inputs, [result], input_names, [name])


def _kronecker_sum(kronecker: list[KroneckerPart], c_value: ca.MX, offset: int, shape: tuple[int, int]) -> ca.MX:
    """Σ_j ½(P_j(N_j ⊗ S_j)P_jᵀ + transpose) as an MX matrix; vec S_j are slices of ``c_value`` from ``offset``.

    Parts with the same block size and scatter (those of one quadratic form) are combined first: on the
    union U of the patterns of all their N_j and N_jᵀ, the nonzeros of Σ_j ½(N_j ⊗ S_j + N_jᵀ ⊗ S_jᵀ) are
    the k² × |U| matrix [vec S_j, vec S_jᵀ]_j · ½[N_j|_U; N_jᵀ|_U]_j — one symbolic-times-numeric product.
    They are then placed by a permutation (or summed by a numeric scatter where joins make entries coincide).
    """
    groups: dict[tuple[int, bytes], list[tuple[KroneckerPart, int]]] = {}
    for part in kronecker:
        groups.setdefault((part.block_size, part.index.tobytes()), []).append((part, offset))
        offset += part.coefficient.numel()
    values, rows, cols = [], [], []
    for (k, _), members in groups.items():
        index = members[0][0].index
        union = sum((abs(p.outer) + abs(p.outer.T) for p, _ in members), sp.csc_matrix(members[0][0].outer.shape))
        union = sp.csc_matrix((np.ones(union.nnz), union.indices, union.indptr), shape=union.shape)
        union.sort_indices()
        slot = sp.csc_matrix((np.arange(1, union.nnz + 1, dtype=float), union.indices, union.indptr), shape=union.shape)
        numeric = np.zeros((2 * len(members), union.nnz))
        transpose = np.arange(k * k).reshape(k, k).T.ravel()  # vec(Sᵀ)[s] = vec(S)[transpose[s]]
        columns = []
        for j, (part, start) in enumerate(members):
            vec_s = c_value[start : start + k * k]
            columns += [vec_s, vec_s[transpose.tolist()]]
            for row, matrix in ((2 * j, part.outer), (2 * j + 1, part.outer.T.tocsc())):
                coo = matrix.tocoo()
                numeric[row, np.asarray(slot[coo.row, coo.col]).ravel().astype(int) - 1] += 0.5 * coo.data
        values.append(ca.vec(ca.mtimes(ca.horzcat(*columns), ca.DM(numeric))))
        coo = union.tocoo()
        s = np.arange(k * k)
        rows.append(index[(coo.row[None, :] * k + (s % k)[:, None]).ravel(order="F")])
        cols.append(index[(coo.col[None, :] * k + (s // k)[:, None]).ravel(order="F")])
    z, r, c = ca.vertcat(*values), np.concatenate(rows), np.concatenate(cols)
    kept = np.flatnonzero((r >= 0) & (c >= 0))
    r, c = r[kept], c[kept]
    order = np.lexsort((r, c))
    r, c, kept = r[order], c[order], kept[order]
    first = np.ones(r.size, dtype=bool)
    first[1:] = (r[1:] != r[:-1]) | (c[1:] != c[:-1])
    colptr = np.searchsorted(c[first], np.arange(shape[1] + 1))
    sparsity = ca.Sparsity(shape[0], shape[1], colptr.tolist(), r[first].tolist())
    if first.all():
        return ca.MX(sparsity, z[kept.tolist()])
    slots = np.cumsum(first) - 1
    scatter = sp.csc_matrix((np.ones(kept.size), (slots, kept)), shape=(int(first.sum()), z.numel()))
    return ca.MX(sparsity, ca.mtimes(to_dm(scatter), z))


class Model:
    """The linearised equations of motion of a system and everything derived from them.

    Attributes ``M``, ``C``, ``K``, ``F`` (and ``K_static``, ``F_static``) are CasADi Functions:
    ``M(p)``, ``C(p)``, ``K(t, p)``, ``F(t, p)``, ``K_static(p)``, ``F_static(p)``. Only K and F depend
    on time: through the scalar springs (``springs``) and the elements listed in
    ``time_varying_stiffness``. ``linearised_elements`` are the elements whose non-quadratic energies
    were replaced, at the caller's request, by their expansion about q = q̇ = 0.
    """

    def __init__(
        self,
        name: str,
        coordinates: tuple[Coordinate, ...],
        parameters: tuple[Parameter, ...],
        fixed_parameters: tuple[Parameter, ...],
        element_parts: tuple[ElementParts, ...],
        stated_terms: tuple[StatedTerm, ...],
        springs: tuple[SpringInfo, ...],
        time_varying_stiffness: tuple[TimeVaryingStiffness, ...] = (),
        linearised_elements: tuple[str, ...] = (),
    ) -> None:
        self.name = name
        self.coordinates = coordinates
        self.parameters = parameters
        self.fixed_parameters = fixed_parameters
        self.element_parts = element_parts
        self.stated_terms = stated_terms
        self.springs = springs
        self.time_varying_stiffness = time_varying_stiffness
        self.linearised_elements = linearised_elements
        self.p = ca.vertcat(*[p.symbol for p in parameters]) if parameters else ca.SX(0, 1)
        self._coordinate_index = {c.name: i for i, c in enumerate(coordinates)}
        self._parameter_index = {p.name: i for i, p in enumerate(parameters)}

        self._build_matrix_functions()

    def __setstate__(self, state: dict[str, object]) -> None:
        """Restore a saved model: its state, then the matrix Functions, rebuilt from the element parts."""
        self.__dict__.update(state)
        self._build_matrix_functions()

    def _build_matrix_functions(self) -> None:
        """Build :data:`MATRIX_FUNCTIONS` now (CasADi builds expressions in one thread only; no lazy build later)."""
        for name in MATRIX_FUNCTIONS:
            getattr(self, name)

    def _sum(self, model: str, matrix: str) -> SparseSum:
        """The sum over the elements of one matrix (``mass``, ``damping``, ``stiffness``, ``force``) of the
        ``dynamic`` or ``static`` model."""
        n = self.size
        shape = (n, 1) if matrix == "force" else (n, n)
        return _merge([getattr(getattr(e, model), matrix) for e in self.element_parts], shape)

    # ----------------------------------------------------------------- matrices
    # Derived from the element parts, so cached properties: a saved model leaves them out and rebuilds them at
    # load (__setstate__) — for the flexible 5-MW stage rebuilding them takes about 0.1 s, reading them back
    # 0.13 s, and they would add 14 MB to the file.
    @cached_property
    def M(self) -> ca.Function:
        """M(p) = ∂²T/∂q̇², the mass matrix (:mod:`gearsym.lagrange`)."""
        return _matrix_function("M", [self.p], ["p"], self._sum("dynamic", "mass"))

    @cached_property
    def C(self) -> ca.Function:
        """C(p) = ∂²D/∂q̇² + N − Nᵀ, damping and gyroscopic terms."""
        return _matrix_function("C", [self.p], ["p"], self._sum("dynamic", "damping"))

    @cached_property
    def K(self) -> ca.Function:
        """K(t, p), the stiffness matrix with the time-varying stiffnesses."""
        return _matrix_function("K", [TIME, self.p], ["t", "p"], self._sum("dynamic", "stiffness"))

    @cached_property
    def F(self) -> ca.Function:
        """F(t, p), the generalized force at q = q̇ = 0 with the time-varying loads and offsets."""
        return _matrix_function("F", [TIME, self.p], ["t", "p"], self._sum("dynamic", "force"))

    @cached_property
    def K_static(self) -> ca.Function:
        """K̄(p), the stiffness of the static energies (mean stiffnesses)."""
        return _matrix_function("K_static", [self.p], ["p"], self._sum("static", "stiffness"))

    @cached_property
    def F_static(self) -> ca.Function:
        """F̄(p), the generalized force of the static energies (mean loads and offsets)."""
        return _matrix_function("F_static", [self.p], ["p"], self._sum("static", "force"))

    # ----------------------------------------------------------------- lookup
    @property
    def size(self) -> int:
        """Number of generalized coordinates."""
        return len(self.coordinates)

    @property
    def coordinate_names(self) -> list[str]:
        """Coordinate names in model order."""
        return [c.name for c in self.coordinates]

    def coordinate_index(self, name: str) -> int:
        """Index of the coordinate called ``name``."""
        try:
            return self._coordinate_index[name]
        except KeyError:
            raise ModelError(f"model {self.name} has no coordinate {name!r}") from None

    def parameter(self, name: str) -> Parameter:
        """The symbolic parameter called ``name``."""
        try:
            return self.parameters[self._parameter_index[name]]
        except KeyError:
            fixed = [p.name for p in self.fixed_parameters]
            if name in fixed:
                raise ModelError(
                    f"parameter {name!r} was fixed to its value at assembly; assemble with it symbolic to change it"
                ) from None
            raise ModelError(f"model {self.name} has no parameter {name!r}") from None

    def parameter_values(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """The parameter vector p: defaults, overridden by ``values`` (checked against the bounds)."""
        vector = np.array([p.value for p in self.parameters], dtype=float)
        for name, value in (values or {}).items():
            parameter = self.parameter(name)
            vector[self._parameter_index[name]] = parameter.check(float(value))
        return vector

    # ----------------------------------------------------------------- numbers
    def matrices(self, values: Mapping[str, float] | None = None, t: float = 0.0) -> LinearMatrices:
        """Numeric M, C, K(t), F(t) at the given parameter values."""
        p = self.parameter_values(values)
        return LinearMatrices(
            to_scipy(self.M(p)), to_scipy(self.C(p)), to_scipy(self.K(t, p)), dense(self.F(t, p)).ravel()
        )

    def static_matrices(self, values: Mapping[str, float] | None = None) -> LinearMatrices:
        """Numeric M, C, K̄, F̄: stiffness and load at their means (for statics and modal analysis)."""
        p = self.parameter_values(values)
        return LinearMatrices(
            to_scipy(self.M(p)), to_scipy(self.C(p)), to_scipy(self.K_static(p)), dense(self.F_static(p)).ravel()
        )

    # ----------------------------------------------------------------- per element
    @property
    def element_names(self) -> list[str]:
        """Names of the elements, in assembly order."""
        return [e.name for e in self.element_parts]

    @cached_property
    def element_energies(self) -> ca.Function:
        """Function (φ, p) → (strain energies ½φᵀK̄_eφ, kinetic energies ½φᵀM_eφ), one per element."""
        n = self.size
        phi = ca.MX.sym("phi", n)
        p = ca.MX.sym("p", self.p.shape[0])
        strain, kinetic = [], []
        for element in self.element_parts:
            for matrix, out in ((element.static.stiffness, strain), (element.static.mass, kinetic)):
                f = _matrix_function("part", [self.p], ["p"], _merge([matrix], (n, n)))
                value = f(p)
                out.append(0.5 * ca.bilin(value, phi, phi))
        return ca.Function("element_energies", [phi, p], [ca.vertcat(*strain), ca.vertcat(*kinetic)], ["phi", "p"], ["strain", "kinetic"])

    # ----------------------------------------------------------------- springs
    @cached_property
    def spring_forces(self) -> ca.Function:
        """Function (q, v, t, p) → force of every scalar spring, F = k(t)δ + c δ̇ (unilateral: ≥ 0)."""
        q = ca.vertcat(*[c.q for c in self.coordinates])
        v = ca.vertcat(*[c.v for c in self.coordinates])
        forces = []
        for s in self.springs:
            delta = ca.mtimes(s.direction, q) + s.offset
            force = s.stiffness * delta + s.damping * ca.mtimes(s.direction, v)
            if s.unilateral:
                force = ca.if_else(delta > 0, ca.fmax(force, 0.0), 0.0)
            forces.append(force)
        out = ca.vertcat(*forces) if forces else ca.SX(0, 1)
        return ca.Function("spring_forces", [q, v, TIME, self.p], [out], ["q", "v", "t", "p"], ["force"])

    @cached_property
    def static_spring_forces(self) -> ca.Function:
        """Function (q, p) → spring forces at mean stiffness and mean offset, F̄ = k̄ (a·q + ē)."""
        q = ca.vertcat(*[c.q for c in self.coordinates])
        forces = [s.mean_stiffness * (ca.mtimes(s.direction, q) + s.mean_offset) for s in self.springs]
        out = ca.vertcat(*forces) if forces else ca.SX(0, 1)
        return ca.Function("static_spring_forces", [q, self.p], [out], ["q", "p"], ["force"])

    @property
    def spring_names(self) -> list[str]:
        """Names of the scalar springs in force-vector order."""
        return [s.name for s in self.springs]

    def __repr__(self) -> str:
        return f"Model({self.name!r}: {self.size} coordinates, {len(self.parameters)} symbolic parameters, {len(self.element_parts)} elements)"
