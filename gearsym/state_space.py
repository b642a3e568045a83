"""The dynamic stiffness K + sC + s²M inverted at many complex frequencies s, from one eigendecomposition.

In first-order form y = (x, ẋ), M ẍ + C ẋ + K x = f reads ẏ = 𝒜y + ℬf with

    𝒜 = [[0, I], [−M⁻¹K, −M⁻¹C]],   ℬ = [0; M⁻¹].

With 𝒜 = V diag(λ) V⁻¹ (2n eigenvalues λ_j; any damping, proportional or not, symmetric or not)

    D(s)⁻¹ = (K + sC + s²M)⁻¹ = Φ diag(1/(s − λ_j)) Ψ,   Φ = [I 0] V  (n × 2n),   Ψ = V⁻¹ℬ  (2n × n),

(the spectral decomposition of a linearised quadratic eigenproblem: Tisseur & Meerbergen, "The quadratic
eigenvalue problem", SIAM Review 43(2):235–286, 2001, §3). After the O(n³) decomposition, D(s)⁻¹b costs
two products with Φ and Ψ, and a transfer matrix Cₒ D(s)⁻¹ Bᵢ at K frequencies one (K × 2n)(2n × pq)
product — the receptances at every harmonic of a harmonic-balance solve (:mod:`gearsym.harmonic_balance`).
The adjoint D(s)⁻ᴴ = Ψᴴ diag(1/(s̄ − λ̄_j)) Φᴴ comes from the same factors.

A nearly defective 𝒜 (two overdamped roots merging) makes V ill-conditioned; :meth:`StateSpaceModes.check`
measures the relative error of D(s)⁻¹b against a direct LU solve at given frequencies, and
:func:`state_space_modes` refuses a decomposition whose error exceeds ``tolerance`` rather than return an
inaccurate receptance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from gearsym.errors import AnalysisError

#: Largest relative error ‖z − z_direct‖/‖z_direct‖ of z = D(s)⁻¹b from the modal factors, against a direct solve.
MODAL_TOLERANCE = 1e-7


@dataclass(frozen=True)
class StateSpaceModes:
    """Eigenvalues λ (2n) and the factors Φ (n × 2n), Ψ (2n × n) of D(s)⁻¹ (module docstring)."""

    eigenvalues: np.ndarray
    output: np.ndarray
    input: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray

    @property
    def size(self) -> int:
        """Number n of coordinates."""
        return self.output.shape[0]

    def solve(self, s: np.ndarray, rhs: np.ndarray, outputs: np.ndarray | None = None) -> np.ndarray:
        """D(s_k)⁻¹ rhs_k for every frequency s_k: ``rhs`` (K, n, q) or (K, n) → the same shape.

        With ``outputs`` (p × n) only outputs · D(s_k)⁻¹ rhs_k is formed (K, p, q): (outputs Φ) is p × 2n.
        """
        second = self.output if outputs is None else outputs @ self.output
        return self._apply(self.input, second, s, rhs, adjoint=False)

    def solve_adjoint(self, s: np.ndarray, rhs: np.ndarray, outputs: np.ndarray | None = None) -> np.ndarray:
        """D(s_k)⁻ᴴ rhs_k for every frequency s_k (``outputs``: only outputs · D(s_k)⁻ᴴ rhs_k, as in :meth:`solve`)."""
        second = self.input.conj().T if outputs is None else outputs @ self.input.conj().T
        return self._apply(self.output.conj().T, second, s, rhs, adjoint=True)

    def _apply(self, first: np.ndarray, second: np.ndarray, s: np.ndarray, rhs: np.ndarray, adjoint: bool) -> np.ndarray:
        """second · diag(1/(s_k − λ)) · first · rhs_k (conjugated denominators for the adjoint), as 2-D products."""
        b = rhs[..., None] if rhs.ndim == 2 else rhs
        K, n, q = b.shape
        modal = (first @ b.transpose(1, 0, 2).reshape(n, K * q)).reshape(-1, K, q)
        denominator = s[None, :, None] - self.eigenvalues[:, None, None]
        modal /= np.conj(denominator) if adjoint else denominator
        z = (second @ modal.reshape(-1, K * q)).reshape(second.shape[0], K, q).transpose(1, 0, 2)
        return z[..., 0] if rhs.ndim == 2 else z

    def transfer(self, s: np.ndarray, inputs: np.ndarray, outputs: np.ndarray) -> np.ndarray:
        """outputs · D(s_k)⁻¹ · inputs for every s_k: ``inputs`` (n × q), ``outputs`` (p × n) → (K, p, q)."""
        left = outputs @ self.output  # p × 2n
        right = self.input @ inputs  # 2n × q
        weights = 1.0 / (s[:, None] - self.eigenvalues[None, :])  # K × 2n
        pairs = (left[:, :, None] * right[None, :, :]).transpose(1, 0, 2).reshape(len(self.eigenvalues), -1)
        return (weights @ pairs).reshape(len(s), left.shape[0], right.shape[1])

    def check(self, s: np.ndarray) -> float:
        """The largest relative error ‖z − z_direct‖/‖z_direct‖ of z = D(s)⁻¹b over the frequencies ``s`` (random b)."""
        b = np.random.default_rng(0).standard_normal((len(s), self.size))
        z = self.solve(s, b)
        worst = 0.0
        for k, sk in enumerate(s):
            direct = np.linalg.solve(self.K + sk * self.C + sk**2 * self.M, b[k])
            worst = max(worst, float(np.linalg.norm(z[k] - direct) / np.linalg.norm(direct)))
        return worst


def state_space_modes(
    M: np.ndarray, C: np.ndarray, K: np.ndarray, check_at: np.ndarray | None = None, tolerance: float = MODAL_TOLERANCE
) -> StateSpaceModes:
    """The modal factors of D(s) = K + sC + s²M (module docstring), checked at the frequencies ``check_at``.

    Raises :class:`AnalysisError` if M is singular or the decomposition's residual exceeds ``tolerance``.
    """
    M, C, K = (np.asarray(a, dtype=float) for a in (M, C, K))
    n = M.shape[0]
    try:
        M_inv = la.inv(M)
    except la.LinAlgError:
        raise AnalysisError("state-space modes: the mass matrix is singular (a coordinate without inertia)") from None
    system = np.block([[np.zeros((n, n)), np.eye(n)], [-M_inv @ K, -M_inv @ C]])
    eigenvalues, vectors = la.eig(system, check_finite=False)
    try:
        inverse = la.inv(vectors)
    except la.LinAlgError:
        raise AnalysisError("state-space modes: the first-order system is defective (repeated roots)") from None
    modes = StateSpaceModes(eigenvalues, vectors[:n].copy(), inverse[:, n:] @ M_inv, M, C, K)
    points = np.array([0.0j]) if check_at is None else np.asarray(check_at, dtype=complex)
    residual = modes.check(points)
    if not residual <= tolerance:
        raise AnalysisError(
            f"state-space modes: the modal receptance has relative error {residual:.2e} > {tolerance:g} against a direct solve"
            f" (condition number of the eigenvectors {np.linalg.cond(vectors):.2e}: nearly repeated roots)"
        )
    return modes


__all__ = ["MODAL_TOLERANCE", "StateSpaceModes", "state_space_modes"]
