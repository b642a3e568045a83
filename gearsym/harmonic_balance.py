"""Harmonic balance (Hill's method) for linear systems with periodic coefficients, reduced to the excitation channels.

The equations about the static equilibrium (:mod:`gearsym.dynamics`), with period T = 2π/ω,

    M ẍ + C ẋ + K̄ x + P (ΔH(t) Pᵀx) = r(t),

have r excitation channels: the columns of P (n × r; for springs the deflection gradients a_i) and a
block-diagonal r × r variation ΔH(t) (for springs diag(k_i(t) − k̄_i)). Their periodic response is sought as
x(t) = Σ_{|h| ≤ H} c_h e^{ihωt}, c_{−h} = c̄_h (Hill, Acta Math. 8:1–36, 1886; Galerkin in the harmonics of
ω: Nayfeh & Mook, *Nonlinear Oscillations*, 1979, §5.2; Richards, *Analysis of Periodically Time-Varying
Systems*, 1983, ch. 4). Harmonic h balances as

    D_h c_h + P w_h = r_h,   D_h = K̄ − (hω)²M + ihωC,   w = [ΔH(t) y(t)]_h,   y = Pᵀx,

the channel term coupling the harmonics by the convolution of those of ΔH and of y. Eliminating c_h leaves
a system in the channel deflections only (size r(2H+1) instead of n(2H+1)):

    y + G 𝒲(y) = y⁰,   G_h = Pᵀ D_h⁻¹ P,   y⁰_h = Pᵀ D_h⁻¹ r_h,   then   c_h = D_h⁻¹ (r_h − P w_h).

Every D_h⁻¹ comes from one eigendecomposition of the first-order system (:mod:`gearsym.state_space`).
ΔH and r are only *sampled*, on N equally spaced instants of the period; their Fourier coefficients come from
FFTs (r_h for h ≤ H, those of ΔH up to 2H − 1: all that the harmonics h ≤ H of ΔH·y involve, except the coupling
of ±H to ∓H). The product 𝒲(y) is formed in the time domain, the "alternating frequency–time" scheme (Cameron &
Griffin, J. Appl. Mech. 56:149–154, 1989), on a product grid of N_p = 4H instants: y(t) and the truncated ΔH by
inverse real FFTs, their product pointwise, its first H + 1 coefficients by an FFT — the exact Galerkin product,
no aliasing into the kept harmonics. The sampled coefficients themselves are aliased by the excitation's
harmonics beyond N − 2H, which for a kinked excitation (harmonics ∝ 1/h²) matters: on the 5-MW stage at H = 256 the
mesh-force error was 9.6e-4 of its dynamic part with N = 4H, 3.7e-4 with N = 8H and 3.2e-4 with N = 16H (the
truncation error), so the default is N = 8H.

The operator I + G𝒲 is the identity plus a compact part (‖ΔH‖/‖K̄‖ small away from resonances), so global GMRES
(:mod:`gearsym.krylov`) converges in a few tens of iterations at a cost of FFTs and r × r products per harmonic.

Exact derivatives (implicit function theorem): the residual R(X; data) = 0 with data = (M, C, K̄, ω, P,
ΔH(t_j), r(t_j)) has the Jacobian J = ∂R/∂X = D + P𝒲Pᵀ, inverted by the same reduced solve, and its
transpose Jᵀ = Dᵀ + P𝒲ᵀPᵀ by the reduced adjoint solve μ + Gᴴ𝒲ᵀ(μ) = PᵀD⁻ᴴX̄ (Giles & Pierce, "An
introduction to the adjoint approach to design", Flow Turbul. Combust. 65:393–415, 2000). Tangents
(:meth:`HarmonicBalance.tangent`): Ẋ = −J⁻¹ (∂R/∂data) ḋata; adjoints (:meth:`HarmonicBalance.adjoint`):
d̄ata = −(∂R/∂data)ᵀ J⁻ᵀ X̄. Both are exact to the solver tolerance.

Conventions: harmonics are complex arrays (H + 1, rows, columns) of c_0 … c_H (c_0 real); time samples are
(N, rows, columns) at t_j = jT/N; the real inner product of two harmonic arrays is Re Σ_h āᵀ_h b_h (the dot
product of their real stacking [Re c_0 … Re c_H, Im c_1 … Im c_H], :meth:`HarmonicGrid.to_real`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.fft as fft

from gearsym.errors import AnalysisError
from gearsym.krylov import global_gmres
from gearsym.state_space import StateSpaceModes, state_space_modes

#: Relative residual to which the reduced harmonic-balance systems are solved.
SOLVER_TOLERANCE = 1e-8


def left_multiply(matrix: np.ndarray, array: np.ndarray) -> np.ndarray:
    """matrix @ array_k for every k of an (K, n, q) array (one 2-D product) → (K, rows, q)."""
    K, n, q = array.shape
    return (matrix @ array.transpose(1, 0, 2).reshape(n, K * q)).reshape(-1, K, q).transpose(1, 0, 2)


def default_samples(harmonics: int, multiple: int = 1) -> int:
    """The smallest N = ``multiple``·2^k ≥ 8H (module docstring: the sampled excitation's aliasing below the truncation).

    ``multiple``: a number whose fractions of the period must be sampling instants — e.g. the planet count of a stage
    whose meshes are phased by multiples of T/planets, so that every planet's excitation is sampled at the same phases
    and the planets' symmetry holds to round-off (with N = 2048 for 5 planets it was broken at 5e-6 of the force).
    """
    if isinstance(multiple, bool) or int(multiple) != multiple or multiple < 1:
        raise AnalysisError(f"multiple = {multiple!r} breaks the rule: an integer ≥ 1")
    return int(multiple) << max(0, math.ceil(math.log2(8 * harmonics / multiple)))


@dataclass(frozen=True)
class HarmonicGrid:
    """H harmonics of the fundamental and N time samples per period (N ≥ 2H + 1)."""

    harmonics: int
    samples: int

    def __post_init__(self) -> None:
        if isinstance(self.harmonics, bool) or int(self.harmonics) != self.harmonics or self.harmonics < 1:
            raise AnalysisError(f"harmonics = {self.harmonics!r} breaks the rule H ≥ 1 (an integer)")
        if isinstance(self.samples, bool) or int(self.samples) != self.samples or self.samples < 2 * self.harmonics + 1:
            raise AnalysisError(
                f"samples = {self.samples!r} breaks the rule N ≥ 2H + 1 = {2 * self.harmonics + 1} (an integer)"
            )

    @classmethod
    def for_harmonics(cls, harmonics: int, samples: int | None = None) -> HarmonicGrid:
        """The grid with ``harmonics`` and ``samples`` (default :func:`default_samples`; the rules are checked)."""
        valid = isinstance(harmonics, (int, np.integer)) and not isinstance(harmonics, bool) and harmonics >= 1
        if samples is None:
            samples = default_samples(int(harmonics)) if valid else 0
        return cls(harmonics, samples)

    @property
    def orders(self) -> np.ndarray:
        """h = 0 … H."""
        return np.arange(self.harmonics + 1)

    @property
    def real_size(self) -> int:
        """2H + 1: real numbers per row in the real stacking."""
        return 2 * self.harmonics + 1

    @cached_property
    def weights(self) -> np.ndarray:
        """w_h = 1 for h = 0, 2 otherwise: the real synthesis x(t) = Σ_h w_h Re(c_h e^{ihωt})."""
        w = np.full(self.harmonics + 1, 2.0)
        w[0] = 1.0
        return w

    def phases(self) -> np.ndarray:
        """ωt_j = 2πj/N, j = 0 … N − 1."""
        return 2 * np.pi * np.arange(self.samples) / self.samples

    def synthesize(self, c: np.ndarray) -> np.ndarray:
        """Time samples x(t_j) = Σ_{|h| ≤ H} c_h e^{ihωt_j} from harmonics c (H + 1, …) → (N, …)."""
        return fft.irfft(c, n=self.samples, axis=0) * self.samples

    def analyse(self, x: np.ndarray) -> np.ndarray:
        """Harmonics c_h = (1/N) Σ_j x(t_j) e^{−ihωt_j}, h = 0 … H, of time samples (N, …) → (H + 1, …)."""
        c = fft.rfft(x, axis=0)[: self.harmonics + 1] / self.samples
        c[0] = c[0].real
        return c

    def analyse_transpose(self, c: np.ndarray) -> np.ndarray:
        """The transpose of :meth:`analyse` in the real inner products: synthesize(c / w) / N."""
        return self.synthesize(c / self.weights.reshape((-1,) + (1,) * (c.ndim - 1))) / self.samples

    def synthesize_transpose(self, x: np.ndarray) -> np.ndarray:
        """The transpose of :meth:`synthesize` in the real inner products: N w ∘ analyse(x)."""
        return self.samples * self.weights.reshape((-1,) + (1,) * (x.ndim - 1)) * self.analyse(x)

    def derivative(self, c: np.ndarray, omega: float, order: int = 1) -> np.ndarray:
        """Harmonics of the ``order``-th time derivative: (ihω)^order c_h."""
        factor = (1j * omega * self.orders) ** order
        return factor.reshape((-1,) + (1,) * (c.ndim - 1)) * c

    def to_real(self, c: np.ndarray) -> np.ndarray:
        """Real stacking (H + 1, rows, …) → (rows, 2H + 1, …): [Re c_0 … Re c_H, Im c_1 … Im c_H]."""
        stacked = np.concatenate([c.real, c[1:].imag], axis=0)
        return np.moveaxis(stacked, 0, 1)

    def from_real(self, x: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`to_real`: (rows, 2H + 1, …) → complex (H + 1, rows, …)."""
        x = np.moveaxis(np.asarray(x, dtype=float), 1, 0)
        c = x[: self.harmonics + 1].astype(complex)
        c[1:] += 1j * x[self.harmonics + 1 :]
        return c

    def inner(self, a: np.ndarray, b: np.ndarray) -> float:
        """The real inner product Re Σ_h āᵀ_h b_h of two harmonic arrays (c_0 real)."""
        return float(np.sum((np.conj(a) * b).real))


@dataclass(frozen=True)
class PeriodicSystem:
    """Numeric data of M ẍ + C ẋ + K̄ x + P(ΔH(t)Pᵀx) = r(t) on a grid (module docstring).

    ``variation``: ΔH(t_j), (N, r, r); ``forcing``: r(t_j), (N, n); ``omega`` = 2π/T [rad/s].
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    omega: float
    directions: np.ndarray
    variation: np.ndarray
    forcing: np.ndarray

    @property
    def size(self) -> int:
        """Number n of coordinates."""
        return self.M.shape[0]

    @property
    def channels(self) -> int:
        """Number r of excitation channels."""
        return self.directions.shape[1]


@dataclass(frozen=True)
class SystemTangent:
    """A perturbation of every datum of a :class:`PeriodicSystem`, with a trailing axis of q directions.

    Shapes: M, C, K (q, n, n); omega (q,); directions (q, n, r); variation (N, r, r, q); forcing (N, n, q).
    The same layout carries the adjoints (:meth:`HarmonicBalance.adjoint`).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    omega: np.ndarray
    directions: np.ndarray
    variation: np.ndarray
    forcing: np.ndarray


class HarmonicBalance:
    """The periodic response of a :class:`PeriodicSystem` in H harmonics, with its tangents and adjoints."""

    def __init__(self, system: PeriodicSystem, grid: HarmonicGrid, modes: StateSpaceModes | None = None,
                 tolerance: float = SOLVER_TOLERANCE) -> None:
        if system.variation.shape[0] != grid.samples or system.forcing.shape[0] != grid.samples:
            raise AnalysisError(
                f"harmonic balance: ΔH(t) and r(t) need {grid.samples} samples per period, got "
                f"{system.variation.shape[0]} and {system.forcing.shape[0]}"
            )
        if not system.omega > 0:
            raise AnalysisError(f"harmonic balance: ω = {system.omega} rad/s breaks the rule ω > 0")
        self.system = system
        self.grid = grid
        self.tolerance = tolerance
        self.s = 1j * system.omega * grid.orders
        self.modes = modes or state_space_modes(system.M, system.C, system.K, check_at=self.s[[0, -1]])
        P = system.directions
        self.receptance = self.modes.transfer(self.s, P, P.T)  # G_h = Pᵀ D_h⁻¹ P, (H + 1, r, r)
        self.receptance[0] = self.receptance[0].real
        self._receptance_adjoint = np.ascontiguousarray(np.swapaxes(self.receptance.conj(), 1, 2))  # G_hᴴ
        self.iterations: list[int] = []
        r = system.channels
        H = grid.harmonics
        variation_order = min(2 * H - 1, (grid.samples - 1) // 2)
        #: the grid of the products ΔH·y: alias-free for y (≤ H) times ΔH truncated at min(2H − 1, (N − 1)/2)
        #: (2H − 1 rather than 2H: the product grid is then N_p = 4H, a power of two for H one)
        self.product_grid = HarmonicGrid(H, fft.next_fast_len(2 * H + variation_order + 1))
        self._variation_sampled = HarmonicGrid(variation_order, grid.samples)
        self._variation_product = HarmonicGrid(variation_order, self.product_grid.samples)
        #: ΔH(t_j) is diagonal (scalar springs): products are elementwise
        self.diagonal = not np.any(system.variation * (1.0 - np.eye(r)))
        variation = np.einsum("jaa->ja", system.variation) if self.diagonal else system.variation
        self._variation = self.resample_variation(variation)
        if self.diagonal:
            self._variation = self._variation[:, :, None]

    # ------------------------------------------------------------------ building blocks
    def resample_variation(self, samples: np.ndarray) -> np.ndarray:
        """ΔH on the product grid from its N samples: its harmonics up to 2H, re-synthesized, (N_p, …)."""
        return self._variation_product.synthesize(self._variation_sampled.analyse(samples))

    def resample_variation_transpose(self, samples: np.ndarray) -> np.ndarray:
        """The transpose of :meth:`resample_variation`: product-grid samples (N_p, …) → (N, …)."""
        return self._variation_sampled.analyse_transpose(self._variation_product.synthesize_transpose(samples))

    def coupling(self, y: np.ndarray) -> np.ndarray:
        """𝒲(y) = [ΔH(t) y(t)]_h for channel harmonics y (H + 1, r, q), on the product grid."""
        grid = self.product_grid
        return grid.analyse(self._vary(grid.synthesize(y), transpose=False))

    def coupling_transpose(self, mu: np.ndarray) -> np.ndarray:
        """𝒲ᵀ(μ) in the real inner product: synthesizeᵀ(ΔHᵀ ∘ analyseᵀ(μ))."""
        grid = self.product_grid
        return grid.synthesize_transpose(self._vary(grid.analyse_transpose(mu), transpose=True))

    def _vary(self, samples: np.ndarray, transpose: bool) -> np.ndarray:
        """ΔH(t_j) v_j (or ΔH(t_j)ᵀ v_j) on the product grid for channel samples v (N_p, r, q)."""
        if self.diagonal:
            return self._variation * samples
        return (np.swapaxes(self._variation, 1, 2) if transpose else self._variation) @ samples

    def _dynamic_solve(self, rhs: np.ndarray, adjoint: bool = False, outputs: np.ndarray | None = None) -> np.ndarray:
        """D_h⁻¹ rhs_h (or D_h⁻ᴴ rhs_h) for every harmonic, or only ``outputs`` times it; rhs (H + 1, n, q)."""
        z = self.modes.solve_adjoint(self.s, rhs, outputs) if adjoint else self.modes.solve(self.s, rhs, outputs)
        z[0] = z[0].real
        return z

    def _reduced_solve(self, rhs: np.ndarray, adjoint: bool) -> np.ndarray:
        """Solve (I + G𝒲) y = rhs, or its transpose (I + Gᴴ𝒲ᵀ) μ = rhs, for channel harmonics (H + 1, r, q)."""
        shape = rhs.shape
        G = self._receptance_adjoint if adjoint else self.receptance
        couple = self.coupling_transpose if adjoint else self.coupling

        def apply(vector: np.ndarray) -> np.ndarray:
            y = self._unpack(vector, shape)
            return self._pack(y + G @ couple(y))

        solution, iterations = global_gmres(apply, self._pack(rhs), tolerance=self.tolerance,
                                            name="harmonic balance" + (" adjoint" if adjoint else ""))
        self.iterations.append(iterations)
        return self._unpack(solution, shape)

    def _pack(self, c: np.ndarray) -> np.ndarray:
        stacked = np.concatenate([c.real, c[1:].imag], axis=0)
        return stacked.reshape(-1, c.shape[-1])

    def _unpack(self, vector: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
        H = self.grid.harmonics
        stacked = vector.reshape((2 * H + 1,) + shape[1:])
        c = np.empty((H + 1,) + shape[1:], dtype=complex)
        c.real = stacked[: H + 1]
        c.imag[0] = 0.0
        c.imag[1:] = stacked[H + 1 :]
        return c

    # ------------------------------------------------------------------ the response
    @cached_property
    def forcing_harmonics(self) -> np.ndarray:
        """r_h, h = 0 … H, of the sampled forcing, (H + 1, n, 1)."""
        return self.grid.analyse(self.system.forcing[:, :, None])

    def solve(self, rhs: np.ndarray | None = None) -> np.ndarray:
        """J⁻¹ rhs: the harmonics c (H + 1, n, q) with D_h c_h + P 𝒲(Pᵀc)_h = rhs_h (default rhs = r_h: the response)."""
        b = self.forcing_harmonics if rhs is None else rhs
        P = self.system.directions
        y = self._reduced_solve(self._dynamic_solve(b, outputs=P.T), adjoint=False)
        return self._dynamic_solve(b - left_multiply(P, self.coupling(y)))

    def solve_transpose(self, rhs: np.ndarray) -> np.ndarray:
        """J⁻ᵀ rhs in the real inner product: Λ with Dᵀ Λ + P 𝒲ᵀ(PᵀΛ) = rhs, (H + 1, n, q)."""
        P = self.system.directions
        mu = self._reduced_solve(self._dynamic_solve(rhs, adjoint=True, outputs=P.T), adjoint=True)
        return self._dynamic_solve(rhs - left_multiply(P, self.coupling_transpose(mu)), adjoint=True)

    def residual(self, c: np.ndarray) -> np.ndarray:
        """R_h = D_h c_h + P 𝒲(Pᵀc)_h − r_h, for a check of a solution (H + 1, n, q)."""
        s = self.s.reshape(-1, 1, 1)
        sysm = self.system
        dynamic = (np.einsum("ab,hbq->haq", sysm.K, c) + s * np.einsum("ab,hbq->haq", sysm.C, c)
                   + s**2 * np.einsum("ab,hbq->haq", sysm.M, c))
        y = np.einsum("na,hnq->haq", sysm.directions, c)
        return dynamic + np.einsum("na,haq->hnq", sysm.directions, self.coupling(y)) - self.forcing_harmonics

    # ------------------------------------------------------------------ derivatives
    def residual_tangent(self, c: np.ndarray, d: SystemTangent) -> np.ndarray:
        """(∂R/∂data) ḋata at the solution c (H + 1, n, 1), for q directions → (H + 1, n, q)."""
        grid, sysm = self.grid, self.system
        x = c[:, :, 0]
        h = grid.orders.astype(float).reshape(-1, 1, 1)
        omega = sysm.omega
        s = self.s.reshape(-1, 1, 1)
        each = lambda matrices: (matrices @ x.T).transpose(2, 1, 0)  # noqa: E731  (q, a, b) on x_h → (H + 1, a, q)
        out = each(d.K) + s * each(d.C) + s**2 * each(d.M)
        out += (1j * h * (x @ sysm.C.T)[:, :, None] - 2 * h**2 * omega * (x @ sysm.M.T)[:, :, None]) * d.omega
        P = sysm.directions
        y = x @ P
        w = self.coupling(y[:, :, None])[:, :, 0]
        out += (d.directions @ w.T).transpose(2, 1, 0)
        out += left_multiply(P, self.coupling(each(np.swapaxes(d.directions, 1, 2))))
        y_t = self.product_grid.synthesize(y)
        if self.diagonal:
            varied = self.resample_variation(np.einsum("jaaq->jaq", d.variation)) * y_t[:, :, None]
        else:
            varied = np.einsum("jabq,jb->jaq", self.resample_variation(d.variation), y_t)
        out += left_multiply(sysm.directions, self.product_grid.analyse(varied))
        out -= grid.analyse(d.forcing)
        return out

    def tangent(self, c: np.ndarray, d: SystemTangent) -> np.ndarray:
        """ċ = −J⁻¹ (∂R/∂data) ḋata: the harmonics' derivatives in q data directions, (H + 1, n, q)."""
        return -self.solve(self.residual_tangent(c, d))

    def adjoint(self, c: np.ndarray, seed: np.ndarray) -> SystemTangent:
        """d̄ata = −(∂R/∂data)ᵀ J⁻ᵀ c̄ for q seeds c̄ (H + 1, n, q) at the solution c (H + 1, n, 1)."""
        grid, sysm = self.grid, self.system
        lam = self.solve_transpose(seed)
        x = c[:, :, 0]
        omega = sysm.omega
        s = self.s.reshape(-1, 1)
        h = grid.orders.astype(float).reshape(-1, 1)
        lam_t = np.conj(lam).transpose(2, 1, 0)  # (q, n, H + 1): Λ̄ per seed

        def outer(b: np.ndarray) -> np.ndarray:  # Re Σ_h Λ̄_h b_hᵀ per seed, (q, n, n)
            return (lam_t @ b).real

        bar_K = outer(x)
        bar_C = outer(s * x)
        bar_M = outer(s**2 * x)
        bar_omega = np.einsum("qnh,hn->q", lam_t, 1j * h * (x @ sysm.C.T) - 2 * h**2 * omega * (x @ sysm.M.T)).real
        P = sysm.directions
        y = x @ P  # (H + 1, r)
        w = self.coupling(y[:, :, None])[:, :, 0]
        mu = left_multiply(P.T, lam)
        nu = self.coupling_transpose(mu)
        bar_P = (lam_t @ w).real + (x.T @ np.conj(nu).transpose(2, 0, 1)).real
        u = self.product_grid.analyse_transpose(mu)  # (N_p, r, q)
        y_t = self.product_grid.synthesize(y)
        if self.diagonal:
            diagonal = self.resample_variation_transpose(u * y_t[:, :, None])  # (N, r, q)
            bar_variation = np.zeros(diagonal.shape[:2] + diagonal.shape[1:])
            index = np.arange(diagonal.shape[1])
            bar_variation[:, index, index, :] = diagonal
        else:
            bar_variation = self.resample_variation_transpose(np.einsum("jaq,jb->jabq", u, y_t))
        bar_forcing = -grid.analyse_transpose(lam)
        return SystemTangent(-bar_M, -bar_C, -bar_K, -bar_omega, -bar_P, -bar_variation, -bar_forcing)


__all__ = ["SOLVER_TOLERANCE", "HarmonicBalance", "HarmonicGrid", "PeriodicSystem", "SystemTangent", "default_samples"]
