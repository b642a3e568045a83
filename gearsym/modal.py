"""Modal analysis: the symmetric generalized eigenproblem K̄ φ = ω² M φ.

K̄ is the static stiffness (time-varying elements at their mean), M the mass matrix. Shapes are
mass-normalised (φᵀ M φ = 1). Rigid-body modes — eigenvalues numerically zero relative to the
largest — are detected and reported with frequency 0. For each mode the share of strain energy
½ φᵀ K̄_e φ / ½ φᵀ K̄ φ held by each element e is given, and the kinetic-energy share
½ φᵀ M_e φ / ½ φᵀ M φ likewise.

A rigid-body mode has no shares: its rows of both arrays are NaN. It stores no strain energy
(φᵀ K̄ φ = 0, so a ratio of round-off), and at zero frequency no kinetic energy either; its shape is
moreover any combination of the rigid motions when there are several. :meth:`ModalResult.group_share`
keeps the NaN rows.

Independent blocks of the coordinate graph (coordinates coupled by no nonzero of M or K̄) are solved
separately, which makes a free flexible body (block-diagonal in its wave numbers) cheap.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from gearsym.casadi_setup import dense
from gearsym.errors import AnalysisError
from gearsym.model import Model

#: An eigenvalue |λ| below this fraction of the largest one is a rigid-body mode.
RIGID_RELATIVE_TOLERANCE = 1e-12


@dataclass
class ModalResult:
    """Natural frequencies, mass-normalised shapes and energy shares of a model's modes.

    ``shapes[:, k]`` is mode k (model coordinate order); ``strain_energy_share[k, e]`` and
    ``kinetic_energy_share[k, e]`` are the fractions held by element ``element_names[e]``; a rigid-body
    mode (``rigid[k]``) has no share — it stores no strain energy — and its rows are NaN.
    """

    eigenvalues: np.ndarray
    shapes: np.ndarray
    rigid: np.ndarray
    coordinate_names: list[str]
    element_names: list[str]
    element_groups: list[str]
    strain_energy_share: np.ndarray
    kinetic_energy_share: np.ndarray
    parameter_values: np.ndarray
    mass_matrix: sp.csc_matrix = field(repr=False)

    @property
    def omega(self) -> np.ndarray:
        """Circular natural frequencies [rad/s] (0 for rigid-body modes)."""
        return np.where(self.rigid, 0.0, np.sqrt(np.clip(self.eigenvalues, 0.0, None)))

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies [Hz] (0 for rigid-body modes)."""
        return self.omega / (2 * np.pi)

    @property
    def rigid_body_count(self) -> int:
        """Number of rigid-body (zero-frequency) modes."""
        return int(self.rigid.sum())

    def group_share(self, which: str = "strain") -> tuple[list[str], np.ndarray]:
        """Energy shares summed per element group: (group names, shares[mode, group]).

        ``which`` is "strain" or "kinetic". A rigid-body mode's row is NaN, as in the per-element arrays.
        """
        if which not in ("strain", "kinetic"):
            raise ValueError(f"group_share: which = {which!r} must be 'strain' or 'kinetic'")
        share = self.strain_energy_share if which == "strain" else self.kinetic_energy_share
        groups = list(dict.fromkeys(self.element_groups))
        out = np.zeros((share.shape[0], len(groups)))
        for e, g in enumerate(self.element_groups):
            out[:, groups.index(g)] += share[:, e]
        out[self.rigid] = np.nan
        return groups, out

    def __len__(self) -> int:
        return len(self.eigenvalues)


def _blocks(M: sp.csc_matrix, K: sp.csc_matrix) -> list[np.ndarray]:
    coupling = (abs(M) + abs(K)).tocsr()
    count, labels = connected_components(coupling, directed=False)
    return [np.flatnonzero(labels == b) for b in range(count)]


def _solve_block(M: np.ndarray, K: np.ndarray, names: list[str]) -> tuple[np.ndarray, np.ndarray]:
    massless = np.flatnonzero(np.diag(M) <= 0)
    if massless.size:
        raise AnalysisError(
            "modal analysis needs a positive-definite mass matrix; coordinates without mass: "
            + ", ".join(names[i] for i in massless[:10])
        )
    try:
        return la.eigh(K, M)
    except la.LinAlgError as error:
        raise AnalysisError(f"mass matrix is not positive definite ({error}); check coordinates {names[:10]}") from None


def modal_analysis(
    model: Model,
    values: Mapping[str, float] | None = None,
    *,
    count: int | None = None,
    rigid_tolerance: float = RIGID_RELATIVE_TOLERANCE,
) -> ModalResult:
    """Solve K̄ φ = ω² M φ at the given parameter values; return the lowest ``count`` modes (all if None).

    Modes are sorted by eigenvalue; within each independent block the dense symmetric solver
    (LAPACK ``sygvd`` via SciPy) is used.
    """
    p = model.parameter_values(values)
    matrices = model.static_matrices(values)
    M, K = matrices.M, matrices.K
    names = model.coordinate_names
    n = model.size
    eigenvalues, owners = [], []
    local: list[tuple[np.ndarray, np.ndarray]] = []
    for block in _blocks(M, K):
        Mb = M[block][:, block].toarray()
        Kb = K[block][:, block].toarray()
        w, v = _solve_block(Mb, Kb, [names[i] for i in block])
        eigenvalues.append(w)
        owners.append(np.column_stack([np.full(len(w), len(local)), np.arange(len(w))]))
        local.append((block, v))
    lam = np.concatenate(eigenvalues)
    scale = max(np.abs(lam).max(), 1e-300)
    origin = np.vstack(owners)
    order = np.argsort(lam, kind="stable")
    if count is not None:
        order = order[:count]
    lam = lam[order]
    phi = np.zeros((n, len(order)))
    for column, (b, j) in enumerate(origin[order]):
        block, v = local[b]
        phi[block, column] = v[:, j]
    rigid = np.abs(lam) <= rigid_tolerance * scale
    if np.any(lam[~rigid] < 0):
        worst = int(np.argmin(lam))
        raise AnalysisError(
            f"the stiffness matrix is not positive semi-definite (eigenvalue {lam[worst]:.3g}); "
            f"largest motion in {names[int(np.argmax(np.abs(phi[:, worst])))]}"
        )
    # sign convention: largest component positive, so shapes are reproducible
    signs = np.sign(phi[np.argmax(np.abs(phi), axis=0), np.arange(phi.shape[1])])
    phi = phi * np.where(signs == 0, 1.0, signs)
    strain_share, kinetic_share = _energy_shares(*_energies(model, phi, p), rigid)
    return ModalResult(
        eigenvalues=lam,
        shapes=phi,
        rigid=rigid,
        coordinate_names=names,
        element_names=model.element_names,
        element_groups=[e.group for e in model.element_parts],
        strain_energy_share=strain_share,
        kinetic_energy_share=kinetic_share,
        parameter_values=p,
        mass_matrix=M,
    )


def with_shapes(model: Model, modes: ModalResult, shapes: np.ndarray) -> ModalResult:
    """The same modes with other shapes — e.g. another mass-orthonormal basis of a repeated eigenvalue's space —
    and their energy shares recomputed; eigenvalues, rigid flags and the rest kept.

    ``shapes`` (coordinates × modes, model order) must stay mass-normalised, φᵀ M φ = 1 (checked to 1e-8).
    """
    shapes = np.asarray(shapes, dtype=float)
    if shapes.shape != modes.shapes.shape:
        raise AnalysisError(f"with_shapes: shapes of shape {shapes.shape} must be {modes.shapes.shape}")
    norms = np.einsum("ij,ij->j", shapes, modes.mass_matrix @ shapes)
    if not np.allclose(norms, 1.0, rtol=0.0, atol=1e-8):
        worst = int(np.argmax(np.abs(norms - 1.0)))
        raise AnalysisError(f"with_shapes: shape {worst} has φᵀMφ = {norms[worst]:.12g}; shapes must be mass-normalised")
    strain_share, kinetic_share = _energy_shares(*_energies(model, shapes, modes.parameter_values), modes.rigid)
    return replace(modes, shapes=shapes, strain_energy_share=strain_share, kinetic_energy_share=kinetic_share)


def _energy_shares(strain: np.ndarray, kinetic: np.ndarray, rigid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-mode fractions of the strain and kinetic energies held by each element; NaN rows for rigid-body modes.

    An elastic mode has ½ φᵀ M φ = ½ and ½ φᵀ K̄ φ = ω²/2 > 0, so both totals are positive there.
    """
    strain_share = strain / np.where(rigid, 1.0, strain.sum(axis=1))[:, None]
    kinetic_share = kinetic / np.where(rigid, 1.0, kinetic.sum(axis=1))[:, None]
    strain_share[rigid] = np.nan
    kinetic_share[rigid] = np.nan
    return strain_share, kinetic_share


def _energies(model: Model, phi: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-mode, per-element strain and kinetic energies (modes × elements)."""
    f = model.element_energies
    mapped = f.map(phi.shape[1])
    strain, kinetic = mapped(phi, np.tile(p.reshape(-1, 1), (1, phi.shape[1])))
    return dense(strain).T, dense(kinetic).T
