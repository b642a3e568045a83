"""The Karush–Kuhn–Tucker residuals of a point of a bound- and range-constrained problem, from its multipliers.

Problem:  min f(y)  subject to  g_l ≤ g(y) ≤ g_u,  y_l ≤ y ≤ y_u  (equalities where g_l = g_u).
Multipliers in CasADi's convention (``casadi.nlpsol``): the Lagrangian is L = f + λ_gᵀ g + λ_yᵀ y, a positive
multiplier belongs to an active upper bound, a negative one to an active lower bound. The residuals, each 0 at a
KKT point (Nocedal & Wright, *Numerical Optimization*, 2nd ed., Springer 2006, Theorem 12.1):

* stationarity      ‖∇f + J_gᵀ λ_g + λ_y‖∞;
* primal            the largest bound violation, max(g_l − g, g − g_u, y_l − y, y − y_u, 0);
* dual              the largest multiplier of the wrong sign: λ > 0 where the upper bound is infinite, λ < 0
                    where the lower one is (an equality's multiplier has either sign);
* complementarity   max |λ| × the distance to the bound its sign pairs it with (λ > 0: g_u − g; λ < 0: g − g_l).

They are computed here from the point and the multipliers a solver returns, not taken from the solver.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class KKTResiduals:
    """Stationarity, primal and dual feasibility and complementarity residuals (module docstring)."""

    stationarity: float
    primal: float
    dual: float
    complementarity: float

    @property
    def largest(self) -> float:
        """The largest of the four."""
        return max(self.stationarity, self.primal, self.dual, self.complementarity)

    def to_dict(self) -> dict[str, float]:
        """As plain data."""
        return {k: float(v) for k, v in asdict(self).items()}


def _bound_terms(value: np.ndarray, multiplier: np.ndarray, lower: np.ndarray, upper: np.ndarray
                 ) -> tuple[float, float, float]:
    """(primal, dual, complementarity) of one block of bounded quantities."""
    if value.size == 0:
        return 0.0, 0.0, 0.0
    primal = float(np.max(np.maximum.reduce([lower - value, value - upper, np.zeros_like(value)])))
    equality = lower == upper
    positive, negative = np.maximum(multiplier, 0.0), np.maximum(-multiplier, 0.0)
    wrong = np.where(equality, 0.0, np.where(np.isinf(upper), positive, 0.0) + np.where(np.isinf(lower), negative, 0.0))
    with np.errstate(invalid="ignore"):
        gap_upper = np.where(np.isfinite(upper), np.abs(upper - value), 0.0)
        gap_lower = np.where(np.isfinite(lower), np.abs(value - lower), 0.0)
    complementarity = np.where(equality, 0.0, positive * gap_upper + negative * gap_lower)
    return primal, float(np.max(wrong)), float(np.max(complementarity))


def kkt_residuals(
    gradient: np.ndarray,
    jacobian: np.ndarray,
    y: np.ndarray,
    g: np.ndarray,
    multipliers_y: np.ndarray,
    multipliers_g: np.ndarray,
    bounds_y: tuple[np.ndarray, np.ndarray],
    bounds_g: tuple[np.ndarray, np.ndarray],
) -> KKTResiduals:
    """The residuals at y with constraint values g, ∇f, J_g and the multipliers (module docstring)."""
    gradient, y, g = np.ravel(gradient), np.ravel(y), np.ravel(g)
    lam_y, lam_g = np.ravel(multipliers_y), np.ravel(multipliers_g)
    jacobian = np.asarray(jacobian, dtype=float).reshape(g.size, y.size)
    stationarity = float(np.max(np.abs(gradient + jacobian.T @ lam_g + lam_y)))
    terms = [_bound_terms(y, lam_y, *map(np.ravel, bounds_y)), _bound_terms(g, lam_g, *map(np.ravel, bounds_g))]
    return KKTResiduals(stationarity, *(max(t[i] for t in terms) for i in range(3)))


__all__ = ["KKTResiduals", "kkt_residuals"]
