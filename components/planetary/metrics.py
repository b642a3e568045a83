"""Gear metrics read off mesh-force time histories (definitions: docs/validation.md, §11).

* Dynamic factor of a mesh type: K_v = max_t max_i F_i(t) / F_static, with F_static the mesh force of
  the same system with mean stiffness and no errors, statically (ISO 6336-1's K_v in spirit: the
  maximum mesh force including internal dynamic effects over the nominal one).
* Load-sharing coefficient of planet i: L_i(t) = N F_i(t) / Σ_j F_j(t); the system's value is the
  maximum over planets and time (AGMA 6123-C16's mesh load factor K_γ, taken on the dynamic forces).
"""

from __future__ import annotations

import numpy as np

from gearsym import AnalysisError


def dynamic_factor(forces: np.ndarray, static_force: float) -> float:
    """max over time and meshes of F(t) / F_static (``forces``: times × meshes of one type) [-]."""
    forces = np.asarray(forces, dtype=float)
    if not static_force > 0:
        raise AnalysisError(f"the static mesh force must be > 0 N to form a dynamic factor, got {static_force}")
    return float(forces.max() / static_force)


def load_sharing(forces: np.ndarray) -> np.ndarray:
    """L_i(t) = N F_i(t) / Σ_j F_j(t) for ``forces`` of shape times × N planets (same mesh type)."""
    forces = np.asarray(forces, dtype=float)
    total = forces.sum(axis=1, keepdims=True)
    if np.any(total <= 0):
        raise AnalysisError("load sharing needs a positive total mesh force at every instant")
    return forces.shape[1] * forces / total


def load_sharing_coefficient(forces: np.ndarray) -> float:
    """The system's load-sharing coefficient: max over planets and time of L_i(t) [-]."""
    return float(load_sharing(forces).max())
