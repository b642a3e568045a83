"""The equations of motion about the static equilibrium, split for fast time integration.

With q = q̄ + x, where K̄ q̄ = F̄ (mean stiffness, mean loads), the model's equations become

    M ẍ + C ẋ + K̄ x + P ΔH(t) Pᵀx = r(t),        K(t) = K̄ + P ΔH(t) Pᵀ,

a constant matrix plus a low-rank, block-structured time-varying part, which the integrators exploit
instead of refactoring (:mod:`gearsym.integrators`). P = [A | E] (n × r, r = m + r_E) and
ΔH(t) = blockdiag(Δk_1, …, Δk_m, ΔH_1(t), …, ΔH_l(t)):

* the m scalar springs whose stiffness k_i(t) or offset e_i(t) vary in time (the excited springs):
  the columns a_i of A are their deflection gradients and Δk_i = k_i(t) − k̄_i, a 1×1 block each;
* the l other elements whose stiffness varies in time (:class:`gearsym.model.TimeVaryingStiffness`):
  E stacks the columns selecting the coordinates each one's time-varying entries touch (E_jᵀx = x[I_j]),
  and its block is ΔH_j(t) = K_j(t) − K̄_j on those coordinates, the element's Hessian ∂²V_j/∂q² less
  that of its static potential energy V̄_j (the stated mean).

The forcing is r(t) = ΔL(t) − A g(t) − E ΔH_E(t) s_E with g_i(t) = k_i(t)(e_i(t) + s_i) − k̄_i(ē_i + s_i),
s_i = a_iᵀ q̄ (the springs' static deflections), s_E = Eᵀ q̄, ΔH_E = blockdiag(ΔH_1, …, ΔH_l), and ΔL(t)
= L(t) − L̄ the time-varying part of the other elements' loads (which includes the time-varying force
of a general element's potential energy). Integrating x rather than q avoids forming mesh forces as
small differences of large wind-up displacements. Spring forces (the observations) are
F_i = k_i(t)(a_iᵀ(q̄ + x) + e_i) + c_i a_iᵀẋ (zero out of contact for unilateral springs).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from gearsym.casadi_setup import ca, dense
from gearsym.elements import TIME
from gearsym.lagrange import SparseSum
from gearsym.model import Model, _matrix_function, _merge
from gearsym.static import StaticResult, static_equilibrium


@dataclass(frozen=True)
class ExcitedSprings:
    """The springs with time-varying stiffness or offset: indices into ``model.springs`` and their Functions."""

    indices: tuple[int, ...]
    excitation: ca.Function  # (t, p) -> (k(t), e(t)), each of length m
    unilateral: np.ndarray
    names: tuple[str, ...]

    @property
    def count(self) -> int:
        """Number m of excited springs."""
        return len(self.indices)


def excited_springs(model: Model) -> ExcitedSprings:
    """Collect the springs of ``model`` whose stiffness or offset depends on time."""
    chosen = [i for i, s in enumerate(model.springs) if ca.depends_on(ca.vertcat(s.stiffness, s.offset), TIME)]
    k = ca.vertcat(*[model.springs[i].stiffness for i in chosen]) if chosen else ca.SX(0, 1)
    e = ca.vertcat(*[model.springs[i].offset for i in chosen]) if chosen else ca.SX(0, 1)
    excitation = ca.Function("excitation", [TIME, model.p], [ca.cse(k), ca.cse(e)], ["t", "p"], ["k", "e"])
    return ExcitedSprings(
        tuple(chosen),
        excitation,
        np.array([model.springs[i].unilateral for i in chosen], dtype=bool),
        tuple(model.springs[i].name for i in chosen),
    )


@dataclass(frozen=True)
class ExcitedElements:
    """The elements other than scalar springs whose stiffness varies in time, and their blocks ΔH_j(t).

    ``coordinates[j]`` are the model indices I_j of block j (E_jᵀx = x[I_j]); ``variation`` is the
    Function (t, p) → ΔH_E(t) = blockdiag(ΔH_1(t), …), r_E × r_E, with ΔH_j = (K_j(t) − K̄_j)[I_j, I_j].
    """

    names: tuple[str, ...]
    coordinates: tuple[tuple[int, ...], ...]
    variation: ca.Function

    @property
    def count(self) -> int:
        """Number l of time-varying elements."""
        return len(self.names)

    @property
    def block_sizes(self) -> tuple[int, ...]:
        """|I_j| of each block."""
        return tuple(len(c) for c in self.coordinates)

    @property
    def index(self) -> np.ndarray:
        """The concatenated I_j (length r_E): row j of Eᵀ selects coordinate index[j]."""
        return np.array([i for block in self.coordinates for i in block], dtype=int)

    def selection(self, n: int) -> sp.csc_matrix:
        """E (n × r_E): column j is the unit vector of coordinate index[j]."""
        return selection_matrix(self.index, n)


def selection_matrix(index: np.ndarray | tuple[int, ...], n: int) -> sp.csc_matrix:
    """The n × len(index) matrix whose column j is the unit vector of coordinate index[j]."""
    index = np.asarray(index, dtype=int)
    return sp.csc_matrix((np.ones(index.size), (index, np.arange(index.size))), shape=(n, index.size))


def excited_elements(model: Model) -> ExcitedElements:
    """Collect the blocks ΔH_j(t) of the model's time-varying elements (see :class:`ExcitedElements`)."""
    parts = {e.name: e for e in model.element_parts}
    t, p = ca.MX.sym("t"), ca.MX.sym("p", model.p.shape[0])
    blocks = []
    for item in model.time_varying_stiffness:
        element = parts[item.element]
        difference = SparseSum.difference(element.dynamic.stiffness, element.static.stiffness)
        full = _matrix_function(f"variation_{item.element}", [TIME, model.p], ["t", "p"], difference)(t, p)
        index = list(item.coordinates)
        blocks.append(full[index, index])
    output = ca.diagcat(*blocks) if blocks else ca.MX(0, 0)
    variation = ca.Function("element_variation", [t, p], [output], ["t", "p"], ["dH"])
    return ExcitedElements(tuple(v.element for v in model.time_varying_stiffness),
                           tuple(v.coordinates for v in model.time_varying_stiffness), variation)


def load_variation_function(model: Model) -> ca.Function:
    """Function (t, p) → ΔL(t) = L(t) − L̄: the time-varying part of the loads of non-spring elements."""
    springs = set(model.spring_names)
    n = model.size
    dynamic = _merge([e.dynamic.force for e in model.element_parts if e.name not in springs], (n, 1))
    static = _merge([e.static.force for e in model.element_parts if e.name not in springs], (n, 1))
    return _matrix_function("load_variation", [TIME, model.p], ["t", "p"], SparseSum.difference(dynamic, static))


@dataclass
class LinearDynamics:
    """Numeric data of the split equations (module docstring) at one parameter set.

    The structure K(t) = K̄ + P ΔH(t) Pᵀ, for the integrators and for frequency-domain solvers:

    * ``K`` = K̄, ``M``, ``C`` (SciPy CSC); :meth:`forcing` r(t);
    * ``P`` = [A | E] (n × r): ``A`` (n × m) the excited springs' directions, E = ``elements.selection(n)``;
    * ``block_sizes``: (1, …, 1, |I_1|, …, |I_l|) — the blocks of ΔH(t) in the order of P's columns;
    * ``stiffness_variation``: the Function (t, p) → ΔH(t) (r × r, block diagonal; p = ``parameter_values``),
      numerically :meth:`delta_h`; the springs' part Δk(t) = k(t) − k̄ also comes from :meth:`excitation`,
      the elements' part ΔH_E(t) from ``elements.variation``;
    * ``static_deflection`` s = Aᵀq̄ and ``element_deflection`` s_E = Eᵀq̄ enter r(t) as in the module docstring.
    """

    model: Model
    parameter_values: np.ndarray
    static: StaticResult
    M: sp.csc_matrix
    C: sp.csc_matrix
    K: sp.csc_matrix
    A: np.ndarray
    mean_stiffness: np.ndarray
    mean_offset: np.ndarray
    static_deflection: np.ndarray
    damping: np.ndarray
    springs: ExcitedSprings
    elements: ExcitedElements
    element_deflection: np.ndarray

    @property
    def size(self) -> int:
        """Number n of coordinates."""
        return self.M.shape[0]

    @property
    def P(self) -> np.ndarray:
        """[A | E] (n × r), the directions of the time-varying stiffness blocks."""
        if not self.elements.count:
            return self.A
        return np.hstack([self.A, self.elements.selection(self.size).toarray()])

    @property
    def block_sizes(self) -> tuple[int, ...]:
        """Sizes of the diagonal blocks of ΔH(t): one per excited spring (1), then each element's |I_j|."""
        return (1,) * self.springs.count + self.elements.block_sizes

    @cached_property
    def stiffness_variation(self) -> ca.Function:
        """(t, p) → ΔH(t) = blockdiag(diag(k(t) − k̄), ΔH_E(t)), r × r."""
        t, p = ca.MX.sym("t"), ca.MX.sym("p", self.model.p.shape[0])
        k, _ = self.springs.excitation(t, p)
        mean = ca.Function("mean_stiffness", [self.model.p],
                           [ca.vertcat(*[self.model.springs[i].mean_stiffness for i in self.springs.indices])
                            if self.springs.count else ca.SX(0, 1)])(p)
        springs = ca.diag(k - mean) if self.springs.count else ca.MX(0, 0)
        return ca.Function("stiffness_variation", [t, p], [ca.diagcat(springs, self.elements.variation(t, p))],
                           ["t", "p"], ["dH"])

    @cached_property
    def load_variation(self) -> ca.Function:
        """(t, p) → ΔL(t)."""
        return load_variation_function(self.model)

    def excitation(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(k(t), e(t)) of the excited springs at time t."""
        k, e = self.springs.excitation(t, self.parameter_values)
        return dense(k).ravel(), dense(e).ravel()

    def element_variation(self, t: float) -> np.ndarray:
        """ΔH_E(t) (r_E × r_E, dense) of the time-varying elements."""
        return dense(self.elements.variation(t, self.parameter_values))

    def delta_h(self, t: float) -> np.ndarray:
        """ΔH(t) (r × r, dense)."""
        return dense(self.stiffness_variation(t, self.parameter_values))

    def parametric_force(self, t: float, x: np.ndarray) -> np.ndarray:
        """P ΔH(t) Pᵀx = A(Δk(t) ∘ Aᵀx) + E ΔH_E(t) Eᵀx: the force of the time-varying stiffness."""
        force = np.zeros(self.size)
        if self.springs.count:
            k, _ = self.excitation(t)
            force += self.A @ ((k - self.mean_stiffness) * (self.A.T @ x))
        if self.elements.count:
            index = self.elements.index
            np.add.at(force, index, self.element_variation(t) @ x[index])
        return force

    def forcing(self, t: float) -> np.ndarray:
        """r(t) = ΔL(t) − A g(t) − E ΔH_E(t) s_E, g = k(t)∘(e(t) + s) − k̄∘(ē + s)."""
        r = np.zeros(self.size)
        if self.springs.count:
            k, e = self.excitation(t)
            s = self.static_deflection
            r -= self.A @ (k * (e + s) - self.mean_stiffness * (self.mean_offset + s))
        if self.elements.count:
            np.add.at(r, self.elements.index, -(self.element_variation(t) @ self.element_deflection))
        if self.loads_vary:
            r += dense(self.load_variation(t, self.parameter_values)).ravel()
        return r

    def spring_forces(self, t: float, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        """F_i = k_i(t)(s_i + a_iᵀx + e_i(t)) + c_i a_iᵀẋ of the excited springs (bilateral)."""
        k, e = self.excitation(t)
        return k * (self.static_deflection + self.A.T @ x + e) + self.damping * (self.A.T @ v)

    @cached_property
    def loads_vary(self) -> bool:
        """True if any non-spring load depends on time."""
        return bool(ca.depends_on(self.load_variation(TIME, self.model.p), TIME))


def linear_dynamics(model: Model, values: Mapping[str, float] | None = None) -> LinearDynamics:
    """Evaluate the split equations (module docstring) of ``model`` at the given parameter values."""
    p = model.parameter_values(values)
    static = static_equilibrium(model, values)
    matrices = model.static_matrices(values)
    springs = excited_springs(model)
    elements = excited_elements(model)
    n = model.size
    parts = ca.Function(
        "spring_data",
        [model.p],
        [
            ca.vertcat(*[s.direction for s in model.springs]) if model.springs else ca.SX(0, n),
            ca.vertcat(*[s.mean_stiffness for s in model.springs]) if model.springs else ca.SX(0, 1),
            ca.vertcat(*[s.mean_offset for s in model.springs]) if model.springs else ca.SX(0, 1),
            ca.vertcat(*[s.damping for s in model.springs]) if model.springs else ca.SX(0, 1),
        ],
    )
    directions, k_mean, e_mean, c = (dense(x) for x in parts(p))
    directions = directions.reshape(len(model.springs), n)
    idx = list(springs.indices)
    A = directions[idx].T.copy() if idx else np.zeros((n, 0))
    return LinearDynamics(
        model=model,
        parameter_values=p,
        static=static,
        M=matrices.M,
        C=matrices.C,
        K=matrices.K,
        A=A,
        mean_stiffness=k_mean.ravel()[idx],
        mean_offset=e_mean.ravel()[idx],
        static_deflection=(A.T @ static.displacement) if idx else np.zeros(0),
        damping=c.ravel()[idx],
        springs=springs,
        elements=elements,
        element_deflection=static.displacement[elements.index],
    )
