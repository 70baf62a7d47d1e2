"""Support application, mechanism detection and linear static solution.

A mechanism (a zero-energy mode left by missing supports) is reported as an error naming
the DOFs that carry it, never returned as a zero frequency or an enormous displacement.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from bridge_fem.assembly import DOF_PER_NODE
from bridge_fem.errors import FEModelError
from bridge_fem.model import FEModel

#: Modes below this frequency [Hz] are treated as zero-energy mechanisms. No bridge has a
#: real mode this slow; numerical mechanisms come out orders of magnitude lower still.
MECHANISM_FREQUENCY_HZ = 1e-3
#: Shift [rad^2/s^2] of the shift-invert eigen solution: negative, so that K - sigma M is
#: positive definite even when the model is a mechanism.
EIGEN_SHIFT = -1.0


def reduce(matrix: sp.spmatrix, free: np.ndarray) -> sp.csr_matrix:
    """Rows and columns ``free`` of a global sparse matrix (supports applied)."""
    return matrix.tocsr()[free][:, free].tocsc()


def deterministic_start(n: int) -> np.ndarray:
    """Fixed start vector for ARPACK (same on every run), of length ``n``."""
    return np.random.default_rng(20260101).standard_normal(n)


def _describe_mode(model: FEModel, free: np.ndarray, vector: np.ndarray, n_show: int = 6) -> str:
    amplitude = np.abs(vector)
    order = np.argsort(-amplitude)
    big = order[amplitude[order] >= 0.1 * amplitude[order[0]]]
    nodes = np.unique(free[big] // DOF_PER_NODE)
    dofs = model.describe_dofs(free[big[:n_show]])
    more = "" if big.size <= n_show else f" and {big.size - n_show} more DOF(s)"
    return f"{dofs}{more} ({nodes.size} node(s))"


def check_zero_stiffness(model: FEModel, K_ff: sp.spmatrix, free: np.ndarray) -> None:
    """Raise if a free DOF has no stiffness at all (e.g. the rotations of a truss-only node)."""
    diag = np.abs(K_ff.diagonal())
    bad = np.flatnonzero(diag <= 1e-14 * diag.max())
    if bad.size:
        raise FEModelError(
            f"unsupported mechanism: {bad.size} free DOF(s) have no stiffness, e.g. "
            f"{model.describe_dofs(free[bad[:6]])}; support them or connect an element")


def lowest_eigenpairs(K_ff: sp.spmatrix, M_ff: sp.spmatrix,
                      n_modes: int) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``n_modes`` eigenpairs of K φ = ω² M φ by shift-invert Lanczos.

    Returns eigenvalues ω² [rad²/s²] ascending and M-normalised vectors (columns).
    """
    n = K_ff.shape[0]
    k = min(n_modes, n - 2)
    if k < 1:
        raise FEModelError(f"the model has only {n} free DOF(s): too few for an eigen solution")
    try:
        values, vectors = spla.eigsh(K_ff, k=k, M=M_ff, sigma=EIGEN_SHIFT, which="LM",
                                     v0=deterministic_start(n))
    except RuntimeError as exc:  # singular K - sigma M: massless and stiffness-free DOFs
        raise FEModelError(f"eigen solution failed ({exc}); the model has DOFs with neither "
                           "mass nor stiffness") from None
    order = np.argsort(values)
    values, vectors = values[order], vectors[:, order]
    modal_mass = np.einsum("ij,ij->j", vectors, M_ff @ vectors)
    vectors = vectors / np.sqrt(modal_mass)
    # deterministic sign: the largest component of each mode is positive
    pivot = np.argmax(np.abs(vectors), axis=0)
    vectors = vectors * np.sign(vectors[pivot, np.arange(vectors.shape[1])])
    return values, vectors


def check_mechanisms(model: FEModel, values: np.ndarray, vectors: np.ndarray,
                     free: np.ndarray) -> None:
    """Raise :class:`FEModelError` if any eigenvalue is a zero-energy mode."""
    limit = (2.0 * np.pi * MECHANISM_FREQUENCY_HZ) ** 2
    bad = np.flatnonzero(values < limit)
    if bad.size:
        where = _describe_mode(model, free, vectors[:, bad[0]])
        raise FEModelError(
            f"unsupported mechanism: {bad.size} zero-energy mode(s) (f < "
            f"{MECHANISM_FREQUENCY_HZ} Hz); the first moves {where}; add supports")


def solve_static(model: FEModel, load: np.ndarray, check_mechanism: bool = True) -> np.ndarray:
    """Linear static displacements u (all DOFs, zeros at supports) under nodal loads.

    Parameters
    ----------
    model : FEModel
    load : (n_dof,) array
        Nodal forces [N] and moments [N m] in global DOF numbering.
    check_mechanism : bool
        Verify first that the supported model has no zero-energy mode (one small
        eigen solution); a mechanism raises :class:`FEModelError`.
    """
    load = np.asarray(load, dtype=float)
    if load.shape != (model.n_dof,):
        raise FEModelError(f"load must have shape ({model.n_dof},), got {load.shape}")
    K, M = model.assemble()
    free = model.free_dofs
    K_ff = reduce(K, free)
    check_zero_stiffness(model, K_ff, free)
    if check_mechanism:
        values, vectors = lowest_eigenpairs(K_ff, reduce(M, free), 1)
        check_mechanisms(model, values, vectors, free)
    u = np.zeros(model.n_dof)
    u[free] = spla.spsolve(K_ff, load[free])
    return u
