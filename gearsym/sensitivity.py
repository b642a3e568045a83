"""Derivatives of natural frequencies with respect to parameters, from the symbolic model.

For a simple mode with mass-normalised shape φ (φᵀMφ = 1) and ω² = λ:

    ∂λ/∂p = φᵀ (∂K̄/∂p − λ ∂M/∂p) φ,      ∂ω/∂p = (∂λ/∂p) / (2ω),      ∂f/∂p = (∂ω/∂p) / 2π.

The derivative of φᵀ(K̄(p) − λM(p))φ with respect to all parameters at once is one reverse-mode
CasADi gradient. Source: Fox & Kapoor, "Rates of change of eigenvalues and eigenvectors",
AIAA J. 6(12):2426–2429, 1968. A repeated eigenvalue has no unique derivative: it is refused by
:func:`frequency_sensitivities`. What a repeated eigenvalue of multiplicity m does have is a smooth sum: the
eigenvalues' directional derivatives are the eigenvalues of the m × m matrix Φᵀ(∂K̄/∂p − λ∂M/∂p)Φ over any
mass-orthonormal basis Φ of its space (Seyranian, Lund & Olhoff, "Multiple eigenvalues in structural
optimization problems", Struct. Optim. 8:207–227, 1994), so their mean λ̄ has the derivative

    ∂λ̄/∂p = (1/m) trace Φᵀ(∂K̄/∂p − λ∂M/∂p)Φ = (1/m) Σ_k φ_kᵀ(∂K̄/∂p − λ_k ∂M/∂p)φ_k,

independent of the basis. :func:`cluster_frequency_sensitivities` gives ∂f̄/∂p of f̄ = √λ̄ / 2π for
clusters of modes; a cluster must hold every mode of its repeated eigenvalue.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from gearsym.casadi_setup import ca, dense
from gearsym.errors import AnalysisError
from gearsym.modal import ModalResult
from gearsym.model import Model

#: Two eigenvalues closer than this (relative) count as one repeated eigenvalue.
REPEATED_RELATIVE_TOLERANCE = 1e-6


@lru_cache(maxsize=8)
def _rayleigh_gradient(model: Model) -> ca.Function:
    """Function (φ, λ, p) → ∂/∂p [φᵀ(K̄(p) − λ M(p))φ]."""
    phi = ca.MX.sym("phi", model.size)
    lam = ca.MX.sym("lam")
    p = ca.MX.sym("p", model.p.shape[0])
    value = ca.bilin(model.K_static(p), phi, phi) - lam * ca.bilin(model.M(p), phi, phi)
    return ca.Function("rayleigh_gradient", [phi, lam, p], [ca.gradient(value, p)])


def _columns(model: Model, parameters: Sequence[str] | None) -> list[int]:
    names = [p.name for p in model.parameters] if parameters is None else list(parameters)
    return [model.parameters.index(model.parameter(n)) for n in names]


def _repeats(modes: ModalResult, k: int) -> np.ndarray:
    """Indices of the modes whose eigenvalue repeats that of mode k (k included): |λ_j − λ_k| ≤ tol · max(|λ_j|, |λ_k|)."""
    lam = modes.eigenvalues
    return np.flatnonzero(np.abs(lam - lam[k]) <= REPEATED_RELATIVE_TOLERANCE * np.maximum(np.abs(lam), abs(lam[k])))


def _eigenvalue_gradient(model: Model, modes: ModalResult, k: int) -> np.ndarray:
    """φ_kᵀ(∂K̄/∂p − λ_k ∂M/∂p)φ_k over all parameters (∂λ_k/∂p for a simple mode)."""
    return _eigenvalue_gradients(model, modes, [k])[0]


def _eigenvalue_gradients(model: Model, modes: ModalResult, indices: Sequence[int]) -> np.ndarray:
    """:func:`_eigenvalue_gradient` of several modes (rows), in one mapped evaluation."""
    rigid = [k for k in indices if modes.rigid[k]]
    if rigid:
        raise AnalysisError(f"mode {rigid[0]} is a rigid-body mode (0 Hz): it has no frequency derivative")
    count = len(indices)
    gradient = _rayleigh_gradient(model).map(count)
    p = np.tile(modes.parameter_values.reshape(-1, 1), (1, count))
    return dense(gradient(modes.shapes[:, list(indices)], modes.eigenvalues[list(indices)].reshape(1, -1), p)).T


def frequency_sensitivities(
    model: Model,
    modes: ModalResult,
    indices: Sequence[int],
    parameters: Sequence[str] | None = None,
) -> np.ndarray:
    """∂f_k/∂p_j [Hz per parameter unit] for modes ``indices`` and the named parameters (default all).

    Returns an array of shape (len(indices), len(parameters)).
    """
    columns = _columns(model, parameters)
    out = np.zeros((len(indices), len(columns)))
    for row, k in enumerate(indices):
        neighbours = _repeats(modes, k)
        if len(neighbours) > 1 and not modes.rigid[k]:
            raise AnalysisError(
                f"mode {k} ({modes.frequencies_hz[k]:.6g} Hz) is repeated (modes {neighbours.tolist()}):"
                " a repeated eigenvalue has no unique derivative"
            )
        d_lambda = _eigenvalue_gradient(model, modes, k)
        out[row] = d_lambda[columns] / (2 * np.sqrt(modes.eigenvalues[k])) / (2 * np.pi)
    return out


def cluster_frequency_sensitivities(
    model: Model,
    modes: ModalResult,
    clusters: Sequence[Sequence[int]],
    parameters: Sequence[str] | None = None,
) -> np.ndarray:
    """∂f̄_c/∂p_j [Hz per parameter unit] of each cluster's mean-eigenvalue frequency f̄_c = √λ̄_c / 2π.

    ``clusters``: lists of mode indices, each holding every mode of its repeated eigenvalue (a simple mode is
    a cluster of one); the derivative is the trace formula of the module docstring. Returns an array of shape
    (len(clusters), len(parameters)).
    """
    columns = _columns(model, parameters)
    out = np.zeros((len(clusters), len(columns)))
    groups = []
    for row, cluster in enumerate(clusters):
        members = sorted(set(int(k) for k in cluster))
        if not members:
            raise AnalysisError(f"cluster {row} holds no mode")
        missing = sorted(set(np.concatenate([_repeats(modes, k) for k in members]).tolist()) - set(members))
        if missing:
            raise AnalysisError(
                f"cluster {row} (modes {members}) is incomplete: modes {missing} repeat its eigenvalue, and the"
                " derivative of a part of a repeated eigenvalue's space depends on the basis chosen"
            )
        groups.append(members)
    needed = sorted({k for members in groups for k in members})
    if not needed:
        return out
    gradients = dict(zip(needed, _eigenvalue_gradients(model, modes, needed)))
    for row, members in enumerate(groups):
        d_mean = sum(gradients[k] for k in members) / len(members)
        mean = float(np.mean(modes.eigenvalues[members]))
        out[row] = d_mean[columns] / (2 * np.sqrt(mean)) / (2 * np.pi)
    return out
