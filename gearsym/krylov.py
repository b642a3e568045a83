"""Global GMRES: one Krylov space for a block of right-hand sides of a linear operator given as a function.

For L(X) = B with X, B arrays of any shape (each column of a block one right-hand side) and L applied to
whole blocks at once (vectorised FFTs and products), global GMRES builds the Krylov space
span{B, L(B), L²(B), …} in the Frobenius inner product ⟨U, V⟩ = Σ U∘V and minimises ‖B − L(X)‖_F over it
(Jbilou, Messaoudi & Sadok, "Global FOM and GMRES algorithms for matrix equations", Appl. Numer. Math.
31:49–63, 1999). Its iterate is p(L)B for one polynomial p shared by all columns, so an operator whose
spectrum a low-degree polynomial resolves (here I + a compact part) converges for every column in about
the iterations a single column needs, at the cost of block products. Columns are scaled to unit norm
first, so the tolerance holds for each relative to its own size (a small sensitivity is not swamped by a
large one); the true residual of each column is checked after every restart cycle.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from gearsym.errors import AnalysisError


def global_gmres(
    apply: Callable[[np.ndarray], np.ndarray],
    rhs: np.ndarray,
    *,
    tolerance: float = 1e-12,
    restart: int = 80,
    max_restarts: int = 20,
    name: str = "linear system",
) -> tuple[np.ndarray, int]:
    """Solve L(X) = ``rhs`` (``rhs``: (size, columns), L = ``apply`` acting on such blocks) → (X, iterations).

    Each column meets ‖b − L(x)‖ ≤ ``tolerance``·‖b‖. Raises :class:`AnalysisError` naming ``name`` if the
    iteration does not converge within ``max_restarts`` cycles of ``restart`` Krylov vectors.
    """
    rhs = np.asarray(rhs, dtype=float)
    if rhs.ndim != 2:
        raise AnalysisError(f"{name}: right-hand sides must be a (size, columns) array, got shape {rhs.shape}")
    norms = np.linalg.norm(rhs, axis=0)
    scale = np.where(norms > 0, norms, 1.0)
    b = rhs / scale
    x = np.zeros_like(b)
    residual = b.copy()
    iterations = 0
    worst = 0.0
    for _ in range(max_restarts):
        x_step, count = _cycle(apply, residual, 0.1 * tolerance, restart)
        x += x_step
        iterations += count
        residual = b - apply(x)
        worst = float((np.linalg.norm(residual, axis=0) / np.where(norms > 0, 1.0, np.inf)).max())
        if worst <= tolerance:
            return x * scale, iterations
    raise AnalysisError(
        f"{name}: GMRES did not converge: relative residual {worst:.2e} > {tolerance:g} after {iterations} iterations"
    )


def _cycle(apply: Callable[[np.ndarray], np.ndarray], b: np.ndarray, goal: float, size: int) -> tuple[np.ndarray, int]:
    """One GMRES cycle of at most ``size`` Krylov vectors from X = 0 until ‖b − L(X)‖_F ≤ ``goal``.

    Arnoldi with classical Gram–Schmidt twice (CGS2) and Givens rotations (the residual norm at every step); the columns of the original block have unit norm, so a Frobenius
    residual below ``goal`` bounds every column's.
    """
    beta = float(np.linalg.norm(b))
    if beta == 0.0:
        return np.zeros_like(b), 0
    basis = np.zeros((size + 1, b.size))
    basis[0] = b.ravel() / beta
    hessenberg = np.zeros((size + 1, size))
    cosines, sines = np.zeros(size), np.zeros(size)
    target = np.zeros(size + 1)
    target[0] = beta
    k = 0
    for k in range(size):
        w = apply(basis[k].reshape(b.shape)).ravel()
        for _ in range(2):  # classical Gram–Schmidt, twice
            c = basis[: k + 1] @ w
            hessenberg[: k + 1, k] += c
            w = w - c @ basis[: k + 1]
        norm = float(np.linalg.norm(w))
        hessenberg[k + 1, k] = norm
        for i in range(k):  # earlier Givens rotations on the new column
            a, b2 = hessenberg[i, k], hessenberg[i + 1, k]
            hessenberg[i, k], hessenberg[i + 1, k] = cosines[i] * a + sines[i] * b2, -sines[i] * a + cosines[i] * b2
        radius = float(np.hypot(hessenberg[k, k], hessenberg[k + 1, k]))
        cosines[k], sines[k] = hessenberg[k, k] / radius, hessenberg[k + 1, k] / radius
        hessenberg[k, k], hessenberg[k + 1, k] = radius, 0.0
        target[k + 1] = -sines[k] * target[k]
        target[k] = cosines[k] * target[k]
        if abs(target[k + 1]) <= goal or norm <= 1e-300:
            break
        basis[k + 1] = w / norm
    count = k + 1
    y = np.linalg.solve(np.triu(hessenberg[:count, :count]), target[:count])
    return (y @ basis[:count]).reshape(b.shape), count


__all__ = ["global_gmres"]
