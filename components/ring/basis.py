"""One-dimensional improved-Fourier function sets on s ∈ [0, 1], orthonormalised; Gauss–Legendre rules.

The improved Fourier series of Ye et al. (2014) expands a displacement in a direction of length L as
Σ_j A_j cos(jπ s) + Σ_{l=1,2} a_l ξ_l(s), s = x/L, with the supplementary polynomials
ξ₁ = L s(s − 1)², ξ₂ = L s²(s − 1) that remove the derivative discontinuities of the cosine series at
the ends (docs/derivations.md, §The displacement series). That set cannot represent a linear function
of s, which rigid rotations and tilts of the ring need (docs/ring-notes.md, §Basis), so the linear
function s is added.
The set used here is therefore

    span{1, s, s(s − 1)², s²(s − 1), cos(πs), …, cos(Jπs)}  =  span{cubic polynomials, cos(jπs), j = 1…J},

J + 4 functions (the scale L of ξ₁, ξ₂ is immaterial after orthonormalisation). It is orthonormalised in
L²(0, 1) by one constant lower-triangular matrix T (Gram–Schmidt in the order listed, via a QR
factorisation on a 4(J + 4) + 40-point Gauss–Legendre rule): φ_a(s) = Σ_c T_ac f_c(s), ∫₀¹ φ_a φ_b ds = δ_ab.
T depends on J only, never on a physical length, so it is the same for every face width and thickness;
without it the added linear term makes M numerically singular (cond(M) ≈ 1e16 for the 5-MW ring at
G = Q = 4, against ≈ 1.09 orthonormalised; docs/ring-notes.md, §Basis).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from gearsym import ModelError, ca


@lru_cache(maxsize=64)
def gauss_legendre(count: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the ``count``-point Gauss–Legendre rule on [0, 1] (exact to degree 2·count − 1)."""
    if count < 1:
        raise ModelError(f"a Gauss–Legendre rule needs at least one point, got {count}")
    nodes, weights = np.polynomial.legendre.leggauss(count)
    return 0.5 * (nodes + 1.0), 0.5 * weights


def _raw(s, order: int, derivative: int, cos, sin, stack):
    """The raw functions f_c(s) (derivative 0) or f_c′(s) (derivative 1), stacked along the first axis."""
    if derivative == 0:
        polynomials = [s * 0 + 1, s, s * (s - 1) ** 2, s**2 * (s - 1)]
        trigonometric = [cos(j * np.pi * s) for j in range(1, order + 1)]
    else:
        polynomials = [s * 0, s * 0 + 1, 3 * s**2 - 4 * s + 1, 3 * s**2 - 2 * s]
        trigonometric = [-j * np.pi * sin(j * np.pi * s) for j in range(1, order + 1)]
    return stack(polynomials + trigonometric)


class OrthonormalSet:
    """The orthonormalised improved-Fourier set of ``order`` J on [0, 1]: J + 4 functions φ_a(s).

    ``values(s, derivative)`` evaluates φ_a or dφ_a/ds numerically (array of shape (J + 4, len(s)));
    ``symbolic(s, derivative)`` does the same for an SX scalar s (an SX column of J + 4 entries).
    """

    def __init__(self, order: int) -> None:
        if not isinstance(order, (int, np.integer)) or isinstance(order, bool) or order < 0:
            raise ModelError(f"the order of an improved Fourier set must be an integer ≥ 0, got {order!r}")
        self.order = int(order)
        self.size = self.order + 4
        nodes, weights = gauss_legendre(4 * self.size + 40)
        sampled = np.sqrt(weights)[:, None] * self._raw_values(nodes, 0).T
        _, r = np.linalg.qr(sampled)
        r = r * np.sign(np.diag(r))[:, None]
        #: φ = T f: lower triangular, orthonormalising the raw set in L²(0, 1).
        self.transform = np.linalg.inv(r).T

    def _raw_values(self, s: np.ndarray, derivative: int) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        return _raw(s, self.order, derivative, np.cos, np.sin, np.array)

    def values(self, s: np.ndarray | float, derivative: int = 0) -> np.ndarray:
        """φ_a(s) (``derivative`` 0) or φ_a′(s) (1) at the points ``s``: shape (size, len(s))."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        return self.transform @ self._raw_values(s, derivative)

    def symbolic(self, s: ca.SX, derivative: int = 0) -> ca.SX:
        """φ_a(s) or φ_a′(s) for a symbolic scalar s: an SX column of ``size`` entries."""
        raw = _raw(ca.SX(s), self.order, derivative, ca.cos, ca.sin, lambda items: ca.vertcat(*items))
        return ca.mtimes(ca.DM(self.transform), raw)
