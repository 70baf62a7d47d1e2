r"""3D two-node truss / bar element (axial only), in the 6-DOF-per-node layout.

Formulation
-----------
A straight prismatic bar with linear axial displacement (Przemieniecki, *Theory of
Matrix Structural Analysis*, 1968, ch. 5; Cook, Malkus, Plesha & Witt, *Concepts and
Applications of Finite Element Analysis*, 4th ed., 2002, ch. 2). With the unit vector
``n`` from node i to node j and length ``L``:

.. math:: K = \frac{E A}{L} \begin{bmatrix} n n^T & -n n^T \\ -n n^T & n n^T \end{bmatrix}

on the translations ``(ux, uy, uz)`` of the two nodes. Only the axial stretching mode
has stiffness (rank 1); the element carries no bending, shear or torsion, so the
rotational rows and columns of the 12×12 matrices are zero and a model made of trusses
only must restrain the rotations of its nodes (and the transverse motion of a node
joined by a single bar).

Mass (density ``ρ``, total ``m = ρ A L``):

* consistent (``lumped=False``): ``ρ A L / 6 [[2, 1], [1, 2]]`` on EACH of the three
  translations — the consistent mass of linear shape functions applied to the axial and
  to the two transverse translations ("consistent bar mass"), so a rigid translation in
  any direction carries exactly the kinetic energy ``½ m v²``, and the matrix is
  invariant under rotation (it is ``ρ A L / 6 [[2, 1], [1, 2]] ⊗ I₃``);
* lumped (``lumped=True``): ``ρ A L / 2`` on each translation of each node.

No rotary inertia (zero on the rotational DOFs).

Units: SI — coordinates [m], E [Pa], area [m²], density [kg/m³]; K [N/m], M [kg].
Vectorised over the elements of a group.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from bridge_fem.elements.beam import _per_element
from bridge_fem.errors import FEModelError


def truss_axes(xyz: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Unit axis vectors (n_el, 3) from node i to node j, and lengths (n_el,) [m].

    Raises FEModelError naming a bad shape or the first zero-length element.
    """
    xyz = np.asarray(xyz, dtype=float)
    if xyz.ndim != 3 or xyz.shape[1:] != (2, 3):
        raise FEModelError(f"xyz must have shape (n_el, 2, 3), got {xyz.shape}")
    axis = xyz[:, 1] - xyz[:, 0]
    length = np.linalg.norm(axis, axis=1)
    scale = 1.0 + np.max(np.abs(xyz), axis=(1, 2)) if xyz.shape[0] else np.ones(0)
    bad = np.flatnonzero(~(length > 1e-12 * scale))
    if bad.size:
        raise FEModelError(f"truss element {bad[0]}: zero length (its two nodes coincide at "
                           f"{xyz[bad[0], 0].tolist()})")
    return axis / length[:, None], length


def truss_matrices(xyz: ArrayLike, E: ArrayLike, area: ArrayLike, density: ArrayLike,
                   lumped: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Global stiffness and mass matrices (n_el, 12, 12) in the 6-DOF-per-node layout.

    Parameters
    ----------
    xyz : (n_el, 2, 3) array
        Node coordinates [m].
    E : float or (n_el,) array
        Young's modulus [Pa].
    area : float or (n_el,) array
        Cross-section area [m²].
    density : float or (n_el,) array
        Mass density [kg/m³].
    lumped : bool
        ``ρ A L / 2`` per translation per node instead of the consistent bar mass.

    Returns
    -------
    K, M : (n_el, 12, 12) arrays, DOFs node-wise ``(ux, uy, uz, rx, ry, rz)``, global axes;
    rotational rows and columns are zero.
    """
    ex, L = truss_axes(xyz)
    n = ex.shape[0]
    E = _per_element(E, n, "E")
    A = _per_element(area, n, "area")
    rho = _per_element(density, n, "density")

    nn = (E * A / L)[:, None, None] * ex[:, :, None] * ex[:, None, :]
    pattern = np.array([[1.0, -1.0], [-1.0, 1.0]])
    K = np.zeros((n, 2, 6, 2, 6))
    K[:, :, :3, :, :3] = pattern[None, :, None, :, None] * nn[:, None, :, None, :]

    mass = rho * A * L
    mpat = np.eye(2) / 2.0 if lumped else np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
    M = np.zeros((n, 2, 6, 2, 6))
    M[:, :, :3, :, :3] = (mass[:, None, None, None, None]
                          * mpat[None, :, None, :, None] * np.eye(3)[None, None, :, None, :])
    return K.reshape(n, 12, 12), M.reshape(n, 12, 12)
