"""Floquet multipliers of a linear system with periodic channel stiffness: the dominant eigenvalues of its one-period map.

The free motion of M ẍ + C ẋ + K̄ x + P(ΔH(t)Pᵀx) = 0 (period T; :mod:`gearsym.harmonic_balance`) is stable when
every eigenvalue μ of the one-period map y(T) = Φ y(0), y = (x, ẋ), has |μ| < 1 (Floquet theory; Nayfeh & Mook,
*Nonlinear Oscillations*, 1979, §5.2). In the modal coordinates of the first-order system, y = Vz
(:mod:`gearsym.state_space`), the equations are

    ż = Λ z − B u(t),   u = ΔH(t) Cz,   B = ΨP (2n × r),   C = PᵀΦ (r × 2n):

the uncoupled modes exactly, and r channels coupling them. One period is integrated by exponential time
differencing with a first-order hold on u (Cox & Matthews, J. Comput. Phys. 176:430–455, 2002, the ETD2
quadrature): with step τ, E = e^{Λτ}, a = (E − 1)/Λ, b = (E − 1 − Λτ)/(Λ²τ),

    z_{k+1} = E z_k − (a − b)∘B u_k − b∘B u_{k+1},   (I + ΔH_{k+1} C (b∘B)) u_{k+1} = ΔH_{k+1} C (E z_k − (a − b)∘B u_k),

exact for the decoupled modes however stiff (no step limit, no numerical damping) and second order in τ for
the coupling. A second run at half the steps gives the Richardson extrapolation (4μ_τ − μ_2τ)/3 of the Ritz
values (fourth order in τ for smooth coefficients) and an error estimate. The dominant multipliers follow by subspace iteration with Rayleigh–Ritz (Saad, *Numerical Methods
for Large Eigenvalue Problems*, 2nd ed., 2011, §5.1) started from the uncoupled modes with the largest |e^{λT}|:
each iteration propagates that block of columns over one period (block products, no per-column runs) and the
Ritz values converge at the rate of the first multiplier left out over the kept ones. The iteration stops when the
largest Ritz value changes by less than ``tolerance`` (relative); the change is reported.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from scipy.optimize import linear_sum_assignment

from gearsym.errors import AnalysisError
from gearsym.state_space import StateSpaceModes

#: Uncoupled modes with |e^{λT}| at least this fraction of the largest start the subspace iteration.
SUBSPACE_FRACTION = 1e-2
#: Fewest columns of the subspace iteration.
MIN_COLUMNS = 8
#: Default ETD steps per period.
DEFAULT_STEPS = 64


@dataclass(frozen=True)
class FloquetResult:
    """The dominant Floquet multipliers μ (by decreasing |μ|), the largest |μ| and how they were computed.

    ``change``: relative change of the largest |μ| over the last subspace iteration; ``error``: estimated error of
    the un-extrapolated |μ| at ``steps`` (a third of its difference from the half-step run; the reported,
    Richardson-extrapolated values are more accurate).
    """

    multipliers: np.ndarray
    largest: float
    change: float
    error: float
    steps: int
    columns: int
    iterations: int
    seconds: float

    @property
    def stable(self) -> bool:
        """True if every multiplier lies inside the unit circle."""
        return self.largest < 1.0

    def check(self) -> None:
        """Raise :class:`AnalysisError` if the periodic response is not stable (|μ| ≥ 1)."""
        if not self.stable:
            raise AnalysisError(
                f"no stable periodic response: the largest Floquet multiplier has |μ| = {self.largest:.6g} ≥ 1"
                " (parametric instability, or an undamped free motion)"
            )


def _hold_weights(eigenvalues: np.ndarray, tau: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """E = e^{λτ}, a = (E − 1)/λ, b = (E − 1 − λτ)/(λ²τ), by series where |λτ| is small."""
    z = eigenvalues * tau
    E = np.exp(z)
    small = np.abs(z) < 1e-3
    zs = np.where(small, 1.0, z)
    em1 = np.expm1(zs)
    a = np.where(small, tau * (1 + z / 2 + z**2 / 6 + z**3 / 24), em1 / np.where(small, 1.0, eigenvalues))
    b = np.where(small, tau * (0.5 + z / 6 + z**2 / 24 + z**3 / 120), (em1 - zs) / (zs**2) * tau)
    return E, a, b


def one_period_map(modes: StateSpaceModes, directions: np.ndarray, variation: np.ndarray, period: float,
                   columns: np.ndarray) -> np.ndarray:
    """Φ applied to the modal initial states ``columns`` (2n × q): z(T) by the ETD2 scheme (module docstring).

    ``variation``: ΔH(t_k) at the ``steps`` instants t_k = kT/steps, (steps, r, r); the step count is its length.
    """
    steps = variation.shape[0]
    tau = period / steps
    E, a, b = _hold_weights(modes.eigenvalues, tau)
    B = modes.input @ directions  # 2n × r
    C = directions.T @ modes.output  # r × 2n
    hold0, hold1 = (a - b)[:, None] * B, b[:, None] * B
    following = np.roll(variation, -1, axis=0)  # ΔH_{k+1}
    # u_{k+1} = (I + ΔH_{k+1} C hold1)⁻¹ ΔH_{k+1} C ẑ: the step's channel map, for all steps at once
    gain = np.linalg.solve(np.eye(directions.shape[1]) + following @ (C @ hold1), following @ C.astype(complex))
    z = np.asarray(columns, dtype=complex)
    u = variation[0] @ (C @ z)
    for k in range(steps):
        predicted = E[:, None] * z - hold0 @ u
        u = gain[k] @ predicted
        z = predicted - hold1 @ u
    return z


def floquet_multipliers(
    modes: StateSpaceModes,
    directions: np.ndarray,
    variation: np.ndarray,
    period: float,
    *,
    tolerance: float = 1e-6,
    max_iterations: int = 8,
    fraction: float = SUBSPACE_FRACTION,
) -> FloquetResult:
    """The dominant Floquet multipliers by subspace iteration on the ETD2 one-period map (module docstring).

    ``variation``: ΔH(t_k), (steps, r, r), on equally spaced instants of the period starting at t = 0.
    """
    start = time.perf_counter()
    if not period > 0:
        raise AnalysisError(f"Floquet multipliers: period = {period} s breaks the rule T > 0")
    decay = np.abs(np.exp(modes.eigenvalues * period))
    order = np.argsort(decay)[::-1]
    count = int(max(MIN_COLUMNS, np.count_nonzero(decay >= fraction * decay.max())))
    count = min(count, len(order))
    basis = np.zeros((len(order), count), dtype=complex)
    basis[order[:count], np.arange(count)] = 1.0
    previous, change = None, np.inf
    ritz = np.zeros(0, dtype=complex)
    iteration = 0
    for iteration in range(1, max_iterations + 1):
        image = one_period_map(modes, directions, variation, period, basis)
        ritz = _ritz(basis, image)
        largest = float(np.abs(ritz[0]))
        if previous is not None:
            change = abs(largest - previous) / max(largest, 1e-300)
            if change <= tolerance:
                break
        previous = largest
        basis, _ = np.linalg.qr(image)
    steps = variation.shape[0]
    error = np.nan
    if steps % 2 == 0 and steps >= 4:  # Richardson: ETD2 is second order in the step
        coarse = _ritz(basis, one_period_map(modes, directions, variation[::2], period, basis))
        rows, cols = linear_sum_assignment(np.abs(ritz[:, None] - coarse[None, :]))  # pair each μ_τ with its μ_2τ
        paired = coarse[cols[np.argsort(rows)]]
        error = float(abs(abs(ritz[0]) - abs(paired[0])) / 3)
        ritz = (4 * ritz - paired) / 3
        ritz = ritz[np.argsort(np.abs(ritz))[::-1]]
    return FloquetResult(ritz, float(np.abs(ritz[0])), float(change), error, steps, basis.shape[1], iteration,
                         time.perf_counter() - start)


def _ritz(basis: np.ndarray, image: np.ndarray) -> np.ndarray:
    """Ritz values of the map on span(basis) (orthonormal columns), by decreasing modulus."""
    values = la.eigvals(basis.conj().T @ image)
    return values[np.argsort(np.abs(values))[::-1]]


__all__ = ["DEFAULT_STEPS", "FloquetResult", "floquet_multipliers", "one_period_map"]
