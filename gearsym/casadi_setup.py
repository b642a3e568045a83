"""The one place gearsym imports CasADi, with its NumPy interoperation mode set explicitly.

CasADi 3.8 warns when NumPy functions receive CasADi values unless the mode is chosen
(docs/casadi-notes.md, §The NumPy interoperation mode); gearsym uses the CasADi-aware mode.
Also: conversions between CasADi sparse matrices and SciPy sparse matrices.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sp

if hasattr(ca.GlobalOptions, "setNumpyMode"):
    ca.GlobalOptions.setNumpyMode(1)

__all__ = ["ca", "to_scipy", "to_dm", "dense"]


def to_scipy(matrix: ca.DM) -> sp.csc_matrix:
    """A CasADi DM (sparse, column-compressed) as a SciPy CSC matrix with the same pattern."""
    matrix = ca.DM(matrix)
    sparsity = matrix.sparsity()
    return sp.csc_matrix(
        (np.array(matrix.nonzeros(), dtype=float), np.array(sparsity.row()), np.array(sparsity.colind())),
        shape=(matrix.size1(), matrix.size2()),
    )


def to_dm(matrix: sp.spmatrix | np.ndarray) -> ca.DM:
    """A SciPy sparse or NumPy dense matrix as a CasADi DM that keeps the sparsity pattern."""
    if not sp.issparse(matrix):
        return ca.DM(np.asarray(matrix, dtype=float))
    csc = sp.csc_matrix(matrix)
    csc.sort_indices()
    pattern = ca.Sparsity(csc.shape[0], csc.shape[1], csc.indptr.tolist(), csc.indices.tolist())
    return ca.DM(pattern, csc.data.tolist())


def dense(value: ca.DM | np.ndarray | float) -> np.ndarray:
    """A CasADi or NumPy value as a dense float NumPy array."""
    if isinstance(value, (ca.DM, ca.SX, ca.MX)):
        return np.array(ca.DM(value).full(), dtype=float)
    return np.asarray(value, dtype=float)
