"""Sparse assembly: element matrices scattered to global CSR through COO triplets.

No Python loop over DOFs or elements: the row and column index arrays of all element
matrices of a group are built by broadcasting, and scipy sums duplicates when
converting COO to CSR.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from bridge_fem.errors import FEModelError

DOF_PER_NODE = 6


def element_dofs(connectivity: np.ndarray, dof_per_node: int = DOF_PER_NODE) -> np.ndarray:
    """Global DOF numbers of each element, node-wise.

    Parameters
    ----------
    connectivity : (n_el, n_nodes) int array
        Node indices (0-based, into the model's node array) of each element.
    dof_per_node : int
        DOFs per node (6 for the bridge models).

    Returns
    -------
    (n_el, n_nodes * dof_per_node) int array
        ``dof_per_node * node + local`` for each node and local DOF.
    """
    connectivity = np.asarray(connectivity, dtype=np.int64)
    local = np.arange(dof_per_node, dtype=np.int64)
    dofs = dof_per_node * connectivity[:, :, None] + local[None, None, :]
    return dofs.reshape(connectivity.shape[0], -1)


def assemble(dofs: np.ndarray, matrices: np.ndarray, n_dof: int) -> sp.csr_matrix:
    """Sum element matrices into a global sparse matrix.

    Parameters
    ----------
    dofs : (n_el, k) int array
        Global DOF of each element row/column (from :func:`element_dofs`).
    matrices : (n_el, k, k) float array
        Element matrices in global axes.
    n_dof : int
        Size of the global matrix.

    Returns
    -------
    scipy.sparse.csr_matrix of shape (n_dof, n_dof)
    """
    dofs = np.asarray(dofs, dtype=np.int64)
    matrices = np.asarray(matrices, dtype=float)
    n_el, k = dofs.shape
    if matrices.shape != (n_el, k, k):
        raise FEModelError(f"matrices must have shape {(n_el, k, k)}, got {matrices.shape}")
    rows = np.broadcast_to(dofs[:, :, None], (n_el, k, k)).ravel()
    cols = np.broadcast_to(dofs[:, None, :], (n_el, k, k)).ravel()
    coo = sp.coo_matrix((matrices.ravel(), (rows, cols)), shape=(n_dof, n_dof))
    return coo.tocsr()


def assemble_vector(dofs: np.ndarray, vectors: np.ndarray, n_dof: int) -> np.ndarray:
    """Sum element vectors ``(n_el, k)`` into a global vector of length ``n_dof``."""
    out = np.zeros(n_dof)
    np.add.at(out, np.asarray(dofs, dtype=np.int64).ravel(), np.asarray(vectors, float).ravel())
    return out
