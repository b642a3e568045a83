"""One step of the fixed-step integrators, as CasADi MX Functions with the numeric data as inputs.

Both schemes integrate the equations about the static equilibrium (:mod:`gearsym.dynamics`)

    M ẍ + C ẋ + K̄ x + P ΔH(t) Pᵀx = r(t),   P ΔH Pᵀx = A(Δk(t) ∘ Aᵀx) + E ΔH_E(t) Eᵀx,

with the constant matrices, the mesh directions A and the parameters p as run-time inputs, so one
compiled step serves every parameter set (a sweep compiles once). The coordinate blocks I_j of the
time-varying elements (E) are structural, part of the compiled code: Eᵀx gathers x[I_j], E scatters.
A model whose only time-varying stiffnesses are scalar springs (no E) compiles exactly the code of
the springs alone.

* **RK4** (the seed paper's scheme) on y = (x, ẋ): ẍ = M⁻¹(r − Cẋ − K̄x − P ΔH Pᵀx), M⁻¹ passed in
  with the block pattern of M. The step calls the right-hand side Function four times (not inlined).
  Unilateral springs lose their force and damping when δ = s + Aᵀx + e < 0.
* **HHT-α** (Hilber, Hughes & Taylor, Earthquake Eng. Struct. Dyn. 5:283–292, 1977; α = 0 is
  Newmark's average acceleration, unconditionally stable and energy-conserving for linear systems):
  γ = ½ − α, β = (1 − α)²/4, α ∈ [−⅓, 0]. The effective matrix S(t) = S̄ + c P ΔH(t) Pᵀ, c = (1+α)βh²,
  with S̄ = M + (1+α)(γhC + βh²K̄) is inverted once (S̄⁻¹ passed in) and the rank-r change is applied
  by the Sherman–Morrison–Woodbury identity (Woodbury 1950, "Inverting modified matrices", Memo. Rep.
  42, Princeton):  S⁻¹b = y − U (I + c ΔH W)⁻¹ c ΔH Pᵀy,  y = S̄⁻¹b,  with U = S̄⁻¹P and W = PᵀU
  (r × r) precomputed: per step one r×r solve instead of a refactorisation (ΔH block diagonal: the
  springs' part is a diagonal scaling). State (x, ẋ, ẍ, f, r) with f = Cẋ + K(t)x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg  # noqa: F401  (sp.linalg)
from scipy.sparse.csgraph import connected_components

from gearsym.casadi_setup import ca, to_dm
from gearsym.dynamics import LinearDynamics, selection_matrix
from gearsym.errors import AnalysisError

SCHEMES = ("rk4", "hht")


def _pattern(matrix: sp.spmatrix) -> ca.Sparsity:
    csc = sp.csc_matrix(matrix)
    csc.sort_indices()
    return ca.Sparsity(csc.shape[0], csc.shape[1], csc.indptr.tolist(), csc.indices.tolist())


def _nonzeros(matrix: sp.spmatrix, pattern: ca.Sparsity) -> np.ndarray:
    """The values of ``matrix`` on ``pattern`` (column-major nonzeros; absent entries are 0)."""
    rows, cols = np.array(pattern.get_triplet()[0]), np.array(pattern.get_triplet()[1])
    csr = sp.csr_matrix(matrix)
    return np.asarray(csr[rows, cols]).ravel() if rows.size else np.zeros(0)


def block_inverse(M: sp.csc_matrix) -> sp.csc_matrix:
    """M⁻¹ with the block pattern of M (M block-diagonal by the components its entries couple)."""
    count, labels = connected_components(abs(M) > 0, directed=False)
    rows, cols, values = [], [], []
    dense = M.toarray() if M.shape[0] <= 4000 else None
    for b in range(count):
        idx = np.flatnonzero(labels == b)
        block = dense[np.ix_(idx, idx)] if dense is not None else M[idx][:, idx].toarray()
        inverse = la.inv(block)
        r, c = np.meshgrid(idx, idx, indexing="ij")
        rows.append(r.ravel())
        cols.append(c.ravel())
        values.append(inverse.ravel())
    return sp.csc_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))), shape=M.shape)


@dataclass
class StepLayout:
    """The compile-time structure of a step: scheme, sizes, matrix patterns and the excitation Functions."""

    scheme: str
    n: int
    m: int
    n_p: int
    patterns: dict[str, ca.Sparsity]
    unilateral: tuple[bool, ...]
    excitation: ca.Function
    load_variation: ca.Function | None
    element_index: tuple[int, ...] = ()
    element_variation: ca.Function | None = None

    @property
    def state_size(self) -> int:
        """Length of the integrator state vector."""
        return 2 * self.n if self.scheme == "rk4" else 5 * self.n

    @property
    def rank(self) -> int:
        """r = m + r_E, the number of columns of P."""
        return self.m + len(self.element_index)

    def data_names(self) -> list[str]:
        """Names of the run-time data inputs, in input order."""
        common = ["A", "k_mean", "e_mean", "s", "c", "p"] + (["s_E"] if self.element_index else [])
        if self.scheme == "rk4":
            return ["Minv", "C", "K"] + common
        return ["M", "C", "K", "Sinv", "U", "W", "alpha"] + common

    def data_sparsity(self) -> list[ca.Sparsity]:
        """Sparsity of each data input."""
        n, m, r = self.n, self.m, self.rank
        shapes = {
            "A": ca.Sparsity.dense(n, m), "k_mean": ca.Sparsity.dense(m, 1), "e_mean": ca.Sparsity.dense(m, 1),
            "s": ca.Sparsity.dense(m, 1), "c": ca.Sparsity.dense(m, 1), "p": ca.Sparsity.dense(self.n_p, 1),
            "Sinv": ca.Sparsity.dense(n, n), "U": ca.Sparsity.dense(n, r), "W": ca.Sparsity.dense(r, r),
            "alpha": ca.Sparsity.dense(1, 1), "s_E": ca.Sparsity.dense(len(self.element_index), 1),
        }
        return [self.patterns[name] if name in self.patterns else shapes[name] for name in self.data_names()]


def direction_pattern(dynamics: LinearDynamics) -> ca.Sparsity:
    """The structural pattern of A = [a_i] (n × m): the coordinates each excited spring's deflection depends on."""
    directions = [dynamics.model.springs[i].direction for i in dynamics.springs.indices]
    if not directions:
        return ca.Sparsity.dense(dynamics.size, 0)
    return ca.vertcat(*directions).sparsity().T


def step_layout(dynamics: LinearDynamics, scheme: str) -> StepLayout:
    """The layout of the step of ``scheme`` for these dynamics (patterns from the symbolic model)."""
    if scheme not in SCHEMES:
        raise AnalysisError(f"unknown integration scheme {scheme!r}; use one of {list(SCHEMES)}")
    if scheme == "hht" and dynamics.springs.unilateral.any():
        raise AnalysisError(
            "the HHT/Newmark scheme integrates the linear model; springs with loss of contact "
            f"({[n for n, u in zip(dynamics.springs.names, dynamics.springs.unilateral) if u]}) need scheme 'rk4'"
        )
    patterns = {"M": _pattern(dynamics.M), "C": _pattern(dynamics.C), "K": _pattern(dynamics.K),
                "A": direction_pattern(dynamics)}
    if scheme == "rk4":
        patterns["Minv"] = _pattern(block_inverse(dynamics.M))
    load = dynamics.load_variation if dynamics.loads_vary else None
    elements = dynamics.elements
    return StepLayout(scheme, dynamics.size, dynamics.springs.count, dynamics.model.p.shape[0], patterns,
                      tuple(bool(u) for u in dynamics.springs.unilateral), dynamics.springs.excitation, load,
                      tuple(int(i) for i in elements.index), elements.variation if elements.count else None)


# --------------------------------------------------------------------------- symbolic steps
def _symbols(layout: StepLayout) -> dict[str, ca.MX]:
    return {name: ca.MX.sym(name, sparsity) for name, sparsity in zip(layout.data_names(), layout.data_sparsity())}


def _forcing(layout: StepLayout, d: dict[str, ca.MX], t: ca.MX) -> tuple[ca.MX, ca.MX, ca.MX, ca.MX | None]:
    """(k(t), e(t), r(t), ΔH_E(t)) with r = ΔL(t) − A g(t) − E ΔH_E(t) s_E (ΔH_E None without elements)."""
    k, e = layout.excitation(t, d["p"])
    g = k * (e + d["s"]) - d["k_mean"] * (d["e_mean"] + d["s"])
    r = -ca.mtimes(d["A"], g)
    if layout.load_variation is not None:
        r = r + layout.load_variation(t, d["p"])
    variation = None
    if layout.element_variation is not None:
        variation = layout.element_variation(t, d["p"])
        r = r - _scatter(layout, ca.mtimes(variation, d["s_E"]))
    return k, e, r, variation


def _scatter(layout: StepLayout, y: ca.MX) -> ca.MX:
    """E y: the r_E block values added onto their coordinates (a numeric sparse product)."""
    return ca.mtimes(to_dm(selection_matrix(layout.element_index, layout.n)), y)


def _element_part(layout: StepLayout, variation: ca.MX | None, x: ca.MX) -> ca.MX | None:
    """E ΔH_E Eᵀx, or None without time-varying elements."""
    if variation is None:
        return None
    return _scatter(layout, ca.mtimes(variation, x[list(layout.element_index)]))


def _spring_part(layout: StepLayout, d: dict[str, ca.MX], k: ca.MX, e: ca.MX, x: ca.MX, v: ca.MX) -> ca.MX:
    """A(Δk ∘ Aᵀx), corrected for unilateral springs out of contact (no stiffness, no damping force)."""
    ax = ca.mtimes(d["A"].T, x)
    weights = (k - d["k_mean"]) * ax
    if any(layout.unilateral):
        mask = ca.DM(np.array(layout.unilateral, dtype=float))
        delta = d["s"] + ax + e
        open_ = mask * (delta < 0)
        weights = weights - open_ * (k * delta + d["c"] * ca.mtimes(d["A"].T, v))
    return ca.mtimes(d["A"], weights)


def rk4_step(layout: StepLayout) -> ca.Function:
    """step(z, t, h, *data) → z after one classical Runge–Kutta step; z = (x, ẋ)."""
    n = layout.n
    d = _symbols(layout)
    x, v, t = ca.MX.sym("x", n), ca.MX.sym("v", n), ca.MX.sym("t")
    k, e, r, variation = _forcing(layout, d, t)
    residual = r - ca.mtimes(d["C"], v) - ca.mtimes(d["K"], x) - _spring_part(layout, d, k, e, x, v)
    elements = _element_part(layout, variation, x)
    if elements is not None:
        residual = residual - elements
    acceleration = ca.mtimes(d["Minv"], residual)
    data = [d[name] for name in layout.data_names()]
    rhs = ca.Function("gearsym_rhs", [t, x, v, *data], [v, acceleration])
    z, tt, h = ca.MX.sym("z", 2 * n), ca.MX.sym("t"), ca.MX.sym("h")
    x0, v0 = z[:n], z[n:]
    k1x, k1v = rhs(tt, x0, v0, *data)
    k2x, k2v = rhs(tt + h / 2, x0 + h / 2 * k1x, v0 + h / 2 * k1v, *data)
    k3x, k3v = rhs(tt + h / 2, x0 + h / 2 * k2x, v0 + h / 2 * k2v, *data)
    k4x, k4v = rhs(tt + h, x0 + h * k3x, v0 + h * k3v, *data)
    z1 = ca.vertcat(x0 + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x), v0 + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v))
    return ca.Function("gearsym_step", [z, tt, h, *data], [ca.densify(z1)])


def hht_step(layout: StepLayout) -> ca.Function:
    """step(z, t, h, *data) → z after one HHT-α step; z = (x, ẋ, ẍ, f, r)."""
    n, m = layout.n, layout.m
    d = _symbols(layout)
    z, t, h = ca.MX.sym("z", 5 * n), ca.MX.sym("t"), ca.MX.sym("h")
    x, v, a, f, r0 = (z[i * n:(i + 1) * n] for i in range(5))
    alpha = d["alpha"]
    gamma, beta = 0.5 - alpha, (1 - alpha) ** 2 / 4
    x_pred = x + h * v + h**2 * (0.5 - beta) * a
    v_pred = v + h * (1 - gamma) * a
    k, e, r1, variation = _forcing(layout, d, t + h)
    dk = k - d["k_mean"]
    internal = ca.mtimes(d["C"], v_pred) + ca.mtimes(d["K"], x_pred) + ca.mtimes(d["A"], dk * ca.mtimes(d["A"].T, x_pred))
    elements = _element_part(layout, variation, x_pred)
    if elements is not None:
        internal = internal + elements
    b = (1 + alpha) * r1 - alpha * r0 - (1 + alpha) * internal + alpha * f
    y = ca.mtimes(d["Sinv"], b)
    if variation is not None:
        c = (1 + alpha) * beta * h**2
        blocks = ca.diagcat(ca.diag(dk), variation) if m else variation  # ΔH = blockdiag(diag(Δk), ΔH_E)
        projected = ca.vertcat(ca.mtimes(d["A"].T, y), y[list(layout.element_index)])  # Pᵀy
        small = ca.MX.eye(layout.rank) + c * ca.mtimes(blocks, d["W"])
        correction = ca.solve(small, c * ca.mtimes(blocks, projected), "qr")
        a1 = y - ca.mtimes(d["U"], correction)
    elif m:
        scale = (1 + alpha) * beta * h**2 * dk
        small = ca.MX.eye(m) + ca.mtimes(ca.diag(scale), d["W"])
        correction = ca.solve(small, scale * ca.mtimes(d["A"].T, y), "qr")
        a1 = y - ca.mtimes(d["U"], correction)
    else:
        a1 = y
    x1 = x_pred + beta * h**2 * a1
    v1 = v_pred + gamma * h * a1
    f1 = r1 + (alpha * (f - r0) - ca.mtimes(d["M"], a1)) / (1 + alpha)
    data = [d[name] for name in layout.data_names()]
    return ca.Function("gearsym_step", [z, t, h, *data], [ca.densify(ca.vertcat(x1, v1, a1, f1, r1))])


def observe(layout: StepLayout) -> ca.Function:
    """observe(z, t, *data) → forces F_i = k_i(t)(s_i + a_iᵀx + e_i) + c_i a_iᵀẋ of the excited springs."""
    n = layout.n
    d = _symbols(layout)
    z, t = ca.MX.sym("z", layout.state_size), ca.MX.sym("t")
    x, v = z[:n], z[n:2 * n]
    k, e = layout.excitation(t, d["p"])
    delta = d["s"] + ca.mtimes(d["A"].T, x) + e
    force = k * delta + d["c"] * ca.mtimes(d["A"].T, v)
    if any(layout.unilateral):
        mask = ca.DM(np.array(layout.unilateral, dtype=float))
        force = (1 - mask) * force + mask * ca.if_else(delta > 0, ca.fmax(force, 0), 0)
    data = [d[name] for name in layout.data_names()]
    return ca.Function("gearsym_observe", [z, t, *data], [ca.densify(force)])


def step_function(layout: StepLayout) -> ca.Function:
    """The step Function of the layout's scheme."""
    return rk4_step(layout) if layout.scheme == "rk4" else hht_step(layout)


# --------------------------------------------------------------------------- numeric data
def step_data(layout: StepLayout, dynamics: LinearDynamics, h: float, alpha: float = 0.0) -> list[np.ndarray]:
    """The numeric data inputs of the step for these dynamics, step h and (HHT) α."""
    values: dict[str, np.ndarray] = {
        "A": _nonzeros(sp.csc_matrix(dynamics.A), layout.patterns["A"]), "k_mean": dynamics.mean_stiffness, "e_mean": dynamics.mean_offset,
        "s": dynamics.static_deflection, "c": dynamics.damping, "p": dynamics.parameter_values,
        "s_E": dynamics.element_deflection,
    }
    for name in ("M", "C", "K"):
        values[name] = _nonzeros(getattr(dynamics, name), layout.patterns[name])
    if layout.scheme == "rk4":
        values["Minv"] = _nonzeros(block_inverse(dynamics.M), layout.patterns["Minv"])
    else:
        if not -1 / 3 <= alpha <= 0:
            raise AnalysisError(f"HHT α = {alpha} is outside [−1/3, 0]")
        gamma, beta = 0.5 - alpha, (1 - alpha) ** 2 / 4
        S = (dynamics.M + (1 + alpha) * (gamma * h * dynamics.C + beta * h**2 * dynamics.K)).toarray()
        S_inv = la.inv(S)
        P = dynamics.P
        U = S_inv @ P
        values.update({"Sinv": S_inv, "U": U, "W": P.T @ U, "alpha": np.array([alpha])})
    return [np.asfortranarray(np.asarray(values[name], dtype=float)) for name in layout.data_names()]


def initial_state(
    layout: StepLayout,
    dynamics: LinearDynamics,
    t0: float,
    displacement: np.ndarray | None = None,
    velocity: np.ndarray | None = None,
) -> np.ndarray:
    """The state at t0 for x(t0), ẋ(t0) (default: at rest in the static equilibrium, x = ẋ = 0).

    HHT also carries ẍ(t0) = M⁻¹(r(t0) − f(t0)), f = Cẋ + K(t0)x, and r(t0).
    """
    n = layout.n
    x0 = np.zeros(n) if displacement is None else np.asarray(displacement, dtype=float)
    v0 = np.zeros(n) if velocity is None else np.asarray(velocity, dtype=float)
    if x0.shape != (n,) or v0.shape != (n,):
        raise AnalysisError(f"initial displacement and velocity need {n} entries each")
    if layout.scheme == "rk4":
        return np.concatenate([x0, v0])
    r0 = dynamics.forcing(t0)
    f0 = dynamics.C @ v0 + dynamics.K @ x0 + dynamics.parametric_force(t0, x0)
    a0 = sp.linalg.spsolve(dynamics.M.tocsc(), r0 - f0)
    return np.concatenate([x0, v0, np.atleast_1d(a0), f0, r0])


def rk4_stability_limit(dynamics: LinearDynamics, stiffest: np.ndarray | None = None,
                        element_bound: np.ndarray | None = None) -> tuple[float, float]:
    """(h_max, f_max): the largest stable RK4 step for ẏ = J y and the highest natural frequency [Hz].

    J = [[0, I], [−M⁻¹K, −M⁻¹C]] with K at the stiffest point of the excitation: ``stiffest`` the
    largest stiffness of each excited spring over a period, ``element_bound`` an r_E × r_E matrix
    above every ΔH_E(t) of the time-varying elements (default: the means). RK4 is stable when
    |1 + z + z²/2 + z³/6 + z⁴/24| ≤ 1 for z = hλ at every eigenvalue λ of J.
    """
    K = dynamics.K.toarray()
    if stiffest is not None and dynamics.A.size:
        K = K + dynamics.A @ np.diag(stiffest - dynamics.mean_stiffness) @ dynamics.A.T
    if element_bound is not None and dynamics.elements.count:
        E = dynamics.elements.selection(dynamics.size).toarray()
        K = K + E @ element_bound @ E.T
    M = dynamics.M.toarray()
    Minv = la.inv(M)
    n = M.shape[0]
    J = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ dynamics.C.toarray()]])
    lam = la.eigvals(J)
    f_max = float(np.sqrt(max(la.eigvalsh(K, M).max(), 0.0)) / (2 * np.pi))

    def stable(h: float) -> bool:
        z = h * lam
        return bool(np.all(np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) <= 1 + 1e-12))

    high = 2.9 / max(np.abs(lam).max(), 1e-300)
    low = 0.0
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if stable(mid) else (low, mid)
    return low, f_max


__all__ = [
    "SCHEMES",
    "StepLayout",
    "block_inverse",
    "hht_step",
    "initial_state",
    "observe",
    "rk4_stability_limit",
    "rk4_step",
    "step_data",
    "step_function",
    "step_layout",
]
