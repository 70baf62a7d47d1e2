r"""3D two-node beam element (12 DOF): Euler–Bernoulli or Timoshenko, rigid end offsets.

Formulation
-----------
The element is the classical straight prismatic space-frame element of matrix structural
analysis (Przemieniecki, *Theory of Matrix Structural Analysis*, McGraw-Hill 1968,
ch. 5 and 11; Cook, Malkus, Plesha & Witt, *Concepts and Applications of Finite Element
Analysis*, 4th ed., Wiley 2002, ch. 2, 11 and 17), uncoupled in its principal axes:

* axial bar, linear shape functions: ``k = E A / L [[1, -1], [-1, 1]]``;
* St Venant torsion, linear twist: ``k = G J / L [[1, -1], [-1, 1]]`` (no warping);
* bending in the local x–y plane (v, θz; second moment ``Iz``) and in the local x–z
  plane (w, θy; second moment ``Iy``). With shear areas given, each plane uses the
  shear-deformable (Timoshenko) stiffness with

  .. math:: \Phi = \frac{12\,E I}{G A_s L^2},

  .. math:: k = \frac{E I}{(1+\Phi) L^3}
     \begin{bmatrix} 12 & 6L & -12 & 6L\\ 6L & (4+\Phi)L^2 & -6L & (2-\Phi)L^2\\
     -12 & -6L & 12 & -6L\\ 6L & (2-\Phi)L^2 & -6L & (4+\Phi)L^2 \end{bmatrix}

  for ``(v1, θz1, v2, θz2)``. This stiffness is exact for a prismatic Timoshenko beam
  loaded at its ends (``Φ = 0`` gives Euler–Bernoulli). A shear area of ``None`` or
  ``np.inf`` means rigid in shear (``Φ = 0``).

Mass
----
*Consistent* (``lumped=False``): derived from the same shape functions as the stiffness.

* axial: ``ρ A L / 6 [[2, 1], [1, 2]]``;
* torsion: ``ρ Ip L / 6 [[2, 1], [1, 2]]`` with the polar moment ``Ip = Iy + Iz``
  (i.e. ``ρ Ip L / 3`` on the diagonal, ``ρ Ip L / 6`` off it);
* bending: translational inertia ``ρ A`` plus the rotary inertia of the cross-section
  ``ρ I``, integrated with the *interdependent* (Φ-dependent) cubic/quadratic shape
  functions that make the Timoshenko stiffness exact (Przemieniecki 1968, §11.6, the
  "shear-deformable beam" consistent mass; also Friedman & Kosmatka, Comput. Struct. 47,
  1993). For ``Φ = 0`` it is the familiar Euler–Bernoulli matrix
  ``ρ A L / 420 [[156, 22L, 54, -13L], ...] + ρ I / (30 L) [[36, 3L, -36, 3L], ...]``.
  So the Timoshenko case does NOT fall back on the Euler–Bernoulli mass; it uses the
  consistent mass of its own shape functions.

Every consistent matrix reproduces the exact kinetic energy of all six rigid-body motions
of the beam (mass ``ρ A L`` and the inertia tensor of a prismatic bar with section
inertia), because the shape functions contain rigid translations and rotations exactly.

*Lumped* (``lumped=True``), a diagonal matrix at the beam ends:

* ``ρ A L / 2`` on each of the three translations of each end;
* ``ρ Ip L / 2`` on the twist rotation of each end;
* ``ρ I L / 2`` on each bending rotation (θy with ``Iy``, θz with ``Iz``): the
  cross-section's own rotary inertia split equally between the ends.

  No extra rotary inertia of the translational mass (such as the HRZ term
  ``ρ A L³ / 78`` or the half-bar ``ρ A L³ / 24``) is added: the point masses
  ``ρ A L / 2`` already carry the rotational kinetic energy of the distributed mass through
  the motion of neighbouring nodes, and the extra term only lowers the frequencies
  (measured on a 20-element simply supported beam: with ``ρ A L³ / 78`` the 3rd / 5th
  vertical frequencies are 0.29 % / 0.81 % low, with ``ρ I L / 2`` alone 0.005 % /
  0.034 %). The rotational entries stay positive, so M is positive definite, and the
  highest spurious rotational frequency, ``ω² ≈ 8 E / (ρ L²)``, is of the order of the
  element's axial frequency, so the matrix is not ill-conditioned.

Rigid end offsets
-----------------
``offset_i`` / ``offset_j`` are global vectors from the node to the beam end (e.g. a
girder whose centroid lies 1 m below the deck node: ``(0, 0, -1)``). The beam itself
spans the two *ends*; its length, local axes, stiffness and mass are those of the segment
between the ends. The massless, infinitely stiff links give, per node,

.. math:: u_{end} = u_{node} + \theta_{node} \times d, \qquad
          \theta_{end} = \theta_{node},

i.e. ``u_end = T u_node`` with ``T = [[I, -[d]×], [0, I]]`` per node, and the matrices at
the nodes are ``K = Tᵀ K_end T``, ``M = Tᵀ M_end T``. With offsets a lumped mass matrix
is therefore no longer diagonal at the nodes (the mass sits at the eccentric centroid).

Axes and sign conventions
-------------------------
Local axes (:func:`beam_local_axes`): x from end i to end j; the reference vector lies in
the local x–z plane (OpenSees' ``vecxz``): ``y = normalise(ref × x)``, ``z = x × y``.
For a horizontal girder along global X with ``ref = (0, 0, 1)``: local y = global Y,
local z = global Z, so ``Iy`` governs vertical bending and ``Iz`` lateral bending.
Rotations are right-handed about the local axes, so in the x–z plane ``θy = -dw/dx`` and
in the x–y plane ``θz = +dv/dx``. DOFs are node-wise ``(ux, uy, uz, rx, ry, rz)``;
returned matrices are in GLOBAL axes at the NODES.

Units: SI — coordinates [m], E and G [Pa], density [kg/m³], area and shear areas [m²],
Iy, Iz, J [m⁴]; K in N/m, N, N·m/rad; M in kg, kg·m, kg·m².

Everything is vectorised over the elements of a group (batched numpy, no Python loop
over elements).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from bridge_fem.errors import FEModelError

#: |ref × x| / |ref| below this counts as "ref parallel to the beam axis".
PARALLEL_TOLERANCE = 1e-6

# local DOF indices of the two bending planes: (transverse, rotation) at end i, end j
_XY_PLANE = np.array([1, 5, 7, 11])   # v, θz  (bending about local z, Iz)
_XZ_PLANE = np.array([2, 4, 8, 10])   # w, θy  (bending about local y, Iy)
_XZ_SIGN = np.array([1.0, -1.0, 1.0, -1.0])  # θy = -dw/dx


# --------------------------------------------------------------------------- helpers
def _as_xyz(xyz) -> np.ndarray:
    xyz = np.asarray(xyz, dtype=float)
    if xyz.ndim != 3 or xyz.shape[1:] != (2, 3):
        raise FEModelError(f"xyz must have shape (n_el, 2, 3), got {xyz.shape}")
    return xyz


def _per_element(value, n_el: int, name: str) -> np.ndarray:
    """Broadcast a scalar or (n_el,) property to a float array (n_el,)."""
    arr = np.asarray(value, dtype=float)
    try:
        return np.broadcast_to(arr, (n_el,)).astype(float)
    except ValueError:
        raise FEModelError(f"{name} must be a scalar or have shape ({n_el},), "
                           f"got {arr.shape}") from None


def _per_element_vector(value, n_el: int, name: str) -> np.ndarray:
    """Broadcast None (→ zeros), a (3,) or (n_el, 3) vector to a float array (n_el, 3)."""
    if value is None:
        return np.zeros((n_el, 3))
    arr = np.asarray(value, dtype=float)
    try:
        return np.broadcast_to(arr, (n_el, 3)).astype(float)
    except ValueError:
        raise FEModelError(f"{name} must have shape (3,) or ({n_el}, 3), got {arr.shape}") from None


def _shear_area(value, n_el: int, name: str) -> np.ndarray:
    """Shear areas (n_el,) with None / inf meaning rigid in shear (returned as inf)."""
    if value is None:
        return np.full(n_el, np.inf)
    arr = np.asarray(value, dtype=object)
    is_none = np.equal(arr, None)  # type: ignore[call-overload]  # object-array compare
    arr = np.where(is_none, np.inf, arr).astype(float)
    arr = _per_element(arr, n_el, name)
    bad = np.flatnonzero(~(arr > 0.0))
    if bad.size:
        raise FEModelError(f"beam element {bad[0]}: {name} must be > 0 (or None/inf), "
                           f"got {arr[bad[0]]!r}")
    return arr


def _skew(d: np.ndarray) -> np.ndarray:
    """Batched cross-product matrices: ``_skew(d) @ w == d × w``; d (n, 3) → (n, 3, 3)."""
    s = np.zeros(d.shape[:-1] + (3, 3))
    s[..., 0, 1], s[..., 0, 2] = -d[..., 2], d[..., 1]
    s[..., 1, 0], s[..., 1, 2] = d[..., 2], -d[..., 0]
    s[..., 2, 0], s[..., 2, 1] = -d[..., 1], d[..., 0]
    return s


def _bending_stiffness(EI, phi, L) -> np.ndarray:
    """(n,4,4) Timoshenko/Euler–Bernoulli bending stiffness for (v1, θ1, v2, θ2), θ = dv/dx."""
    c = EI / ((1.0 + phi) * L**3)
    L2 = L * L
    k = np.empty(EI.shape + (4, 4))
    k[:, 0, 0] = k[:, 2, 2] = 12.0
    k[:, 0, 2] = k[:, 2, 0] = -12.0
    k[:, 0, 1] = k[:, 1, 0] = k[:, 0, 3] = k[:, 3, 0] = 6.0 * L
    k[:, 1, 2] = k[:, 2, 1] = k[:, 2, 3] = k[:, 3, 2] = -6.0 * L
    k[:, 1, 1] = k[:, 3, 3] = (4.0 + phi) * L2
    k[:, 1, 3] = k[:, 3, 1] = (2.0 - phi) * L2
    return k * c[:, None, None]


def _bending_mass(rhoA, rhoI, phi, L) -> np.ndarray:
    """(n,4,4) consistent bending mass (translational ρA + rotary ρI), θ = dv/dx.

    Integrals of the interdependent Timoshenko shape functions (reduce to the Hermite
    cubic ones for Φ = 0).
    """
    p, p2 = phi, phi * phi
    d = (1.0 + p) ** 2
    L2 = L * L
    # translational inertia, factor ρ A L / (1+Φ)²
    a11 = 13.0 / 35.0 + 7.0 * p / 10.0 + p2 / 3.0
    a12 = (11.0 / 210.0 + 11.0 * p / 120.0 + p2 / 24.0) * L
    a13 = 9.0 / 70.0 + 3.0 * p / 10.0 + p2 / 6.0
    a14 = -(13.0 / 420.0 + 3.0 * p / 40.0 + p2 / 24.0) * L
    a22 = (1.0 / 105.0 + p / 60.0 + p2 / 120.0) * L2
    a24 = -(1.0 / 140.0 + p / 60.0 + p2 / 120.0) * L2
    mt = np.empty(L.shape + (4, 4))
    mt[:, 0, 0] = mt[:, 2, 2] = a11
    mt[:, 0, 1] = mt[:, 1, 0] = a12
    mt[:, 2, 3] = mt[:, 3, 2] = -a12
    mt[:, 0, 2] = mt[:, 2, 0] = a13
    mt[:, 0, 3] = mt[:, 3, 0] = a14
    mt[:, 1, 2] = mt[:, 2, 1] = -a14
    mt[:, 1, 1] = mt[:, 3, 3] = a22
    mt[:, 1, 3] = mt[:, 3, 1] = a24
    mt *= (rhoA * L / d)[:, None, None]
    # rotary inertia, factor ρ I / ((1+Φ)² L)
    b11 = np.full_like(L, 6.0 / 5.0)
    b12 = (1.0 / 10.0 - p / 2.0) * L
    b22 = (2.0 / 15.0 + p / 6.0 + p2 / 3.0) * L2
    b24 = (-1.0 / 30.0 - p / 6.0 + p2 / 6.0) * L2
    mr = np.empty(L.shape + (4, 4))
    mr[:, 0, 0] = mr[:, 2, 2] = b11
    mr[:, 0, 2] = mr[:, 2, 0] = -b11
    mr[:, 0, 1] = mr[:, 1, 0] = mr[:, 0, 3] = mr[:, 3, 0] = b12
    mr[:, 1, 2] = mr[:, 2, 1] = mr[:, 2, 3] = mr[:, 3, 2] = -b12
    mr[:, 1, 1] = mr[:, 3, 3] = b22
    mr[:, 1, 3] = mr[:, 3, 1] = b24
    mr *= (rhoI / (d * L))[:, None, None]
    return mt + mr


def _place_bar(mat: np.ndarray, i: int, j: int, value: np.ndarray, off: float) -> None:
    """Add ``value * [[1, off], [off, 1]]`` on local DOFs (i, j) of every element."""
    mat[:, i, i] += value
    mat[:, j, j] += value
    mat[:, i, j] += off * value
    mat[:, j, i] += off * value


def _place_plane(mat: np.ndarray, block: np.ndarray) -> None:
    """Place the two bending planes of ``block`` (n, 2, 4, 4): [x–y plane, x–z plane]."""
    mat[:, _XY_PLANE[:, None], _XY_PLANE[None, :]] += block[:, 0]
    s = _XZ_SIGN
    mat[:, _XZ_PLANE[:, None], _XZ_PLANE[None, :]] += block[:, 1] * (s[:, None] * s[None, :])


class _Prepared:
    """Geometry of a group (ends, local axes, lengths, offsets), shared by the matrices and
    the end forces."""

    def __init__(self, xyz, ref_vector, offset_i, offset_j):
        xyz = _as_xyz(xyz)
        self.n = n = xyz.shape[0]
        self.d_i = _per_element_vector(offset_i, n, "offset_i")
        self.d_j = _per_element_vector(offset_j, n, "offset_j")
        ends = xyz.copy()
        ends[:, 0] += self.d_i
        ends[:, 1] += self.d_j
        self.has_offsets = bool(np.any(self.d_i) or np.any(self.d_j))
        self.R = beam_local_axes(ends, _per_element_vector(ref_vector, n, "ref_vector"))
        self.L = np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1)

    def to_global(self, mat_local: np.ndarray) -> np.ndarray:
        """``Bᵀ m B`` with ``B = Λ T``: local axes at the beam ends → global axes at the
        nodes (Λ = blockdiag(R, R, R, R), T the rigid-link matrix)."""
        B = self.global_to_local()
        return np.matmul(np.swapaxes(B, 1, 2), np.matmul(mat_local, B))

    def offset_matrix(self) -> np.ndarray:
        """(n,12,12) rigid-link matrix T with u_end = T u_node (global axes)."""
        T = np.broadcast_to(np.eye(12), (self.n, 12, 12)).copy()
        T[:, 0:3, 3:6] = -_skew(self.d_i)
        T[:, 6:9, 9:12] = -_skew(self.d_j)
        return T

    def global_to_local(self) -> np.ndarray:
        """(n,12,12) matrix taking global nodal DOFs to local DOFs at the beam ends."""
        lam = np.zeros((self.n, 12, 12))
        for b in range(4):  # four 3x3 blocks, not a loop over elements
            lam[:, 3 * b:3 * b + 3, 3 * b:3 * b + 3] = self.R
        return lam @ self.offset_matrix() if self.has_offsets else lam


def _local_stiffness(P: _Prepared, E, G, area, Iy, Iz, J, shear_area_y, shear_area_z):
    n, L = P.n, P.L
    E = _per_element(E, n, "E")
    G = _per_element(G, n, "G")
    A = _per_element(area, n, "area")
    Iy = _per_element(Iy, n, "Iy")
    Iz = _per_element(Iz, n, "Iz")
    J = _per_element(J, n, "J")
    Asy = _shear_area(shear_area_y, n, "shear_area_y")
    Asz = _shear_area(shear_area_z, n, "shear_area_z")
    with np.errstate(divide="ignore"):
        # Φy: shear along local y, bending in the x–y plane (Iz); Φz likewise (Iy)
        phi_y = 12.0 * E * Iz / (G * Asy * L**2)
        phi_z = 12.0 * E * Iy / (G * Asz * L**2)
    k = np.zeros((n, 12, 12))
    _place_bar(k, 0, 6, E * A / L, -1.0)
    _place_bar(k, 3, 9, G * J / L, -1.0)
    _place_plane(k, np.stack([_bending_stiffness(E * Iz, phi_y, L),
                              _bending_stiffness(E * Iy, phi_z, L)], axis=1))
    return k, (A, Iy, Iz, phi_y, phi_z)


def _local_mass(P: _Prepared, density, A, Iy, Iz, phi_y, phi_z, lumped, rotary_inertia=True):
    n, L = P.n, P.L
    rho = _per_element(density, n, "density")
    m = np.zeros((n, 12, 12))
    rhoA = rho * A
    Ip = Iy + Iz
    rotary = 1.0 if rotary_inertia else 0.0
    if lumped:
        half = 0.5 * rhoA * L
        rot_y = 0.5 * rotary * rho * Iy * L
        rot_z = 0.5 * rotary * rho * Iz * L
        diag = np.stack([half, half, half, 0.5 * rho * Ip * L, rot_y, rot_z], axis=1)
        idx = np.arange(12)
        m[:, idx, idx] = np.concatenate([diag, diag], axis=1)
        return m
    _place_bar(m, 0, 6, rhoA * L / 3.0, 0.5)
    _place_bar(m, 3, 9, rho * Ip * L / 3.0, 0.5)
    _place_plane(m, np.stack([_bending_mass(rhoA, rotary * rho * Iz, phi_y, L),
                              _bending_mass(rhoA, rotary * rho * Iy, phi_z, L)], axis=1))
    return m


# --------------------------------------------------------------------------- public API
def beam_local_axes(xyz: np.ndarray, ref_vector: np.ndarray) -> np.ndarray:
    """Rotation matrices (n_el, 3, 3) whose ROWS are the local x, y, z unit vectors.

    Parameters
    ----------
    xyz : (n_el, 2, 3) array
        Coordinates of the two beam ends [m] (node + offset when offsets are used).
    ref_vector : (n_el, 3) or (3,) array
        A vector lying in the local x–z plane (OpenSees' ``vecxz`` convention), not
        parallel to the beam axis.

    Returns
    -------
    (n_el, 3, 3) array R with ``R[e] @ v_global = v_local``:
    x from end i to end j, ``y = normalise(ref × x)``, ``z = x × y``.

    Raises
    ------
    FEModelError (a ValueError)
        naming the first element with zero length or with ``ref`` parallel to x
        (``|ref × x| < 1e-6 |ref|``).
    """
    xyz = _as_xyz(xyz)
    n = xyz.shape[0]
    ref = _per_element_vector(ref_vector, n, "ref_vector")
    axis = xyz[:, 1] - xyz[:, 0]
    length = np.linalg.norm(axis, axis=1)
    scale = 1.0 + np.max(np.abs(xyz), axis=(1, 2))
    bad = np.flatnonzero(~(length > 1e-12 * scale))
    if bad.size:
        raise FEModelError(f"beam element {bad[0]}: zero length (its two ends coincide at "
                           f"{xyz[bad[0], 0].tolist()})")
    ex = axis / length[:, None]
    y = np.cross(ref, ex)
    ny = np.linalg.norm(y, axis=1)
    nref = np.linalg.norm(ref, axis=1)
    bad = np.flatnonzero(~(ny > PARALLEL_TOLERANCE * nref))
    if bad.size:
        e = bad[0]
        raise FEModelError(f"beam element {e}: reference vector {ref[e].tolist()} is zero or "
                           f"parallel to the beam axis {ex[e].tolist()}")
    ey = y / ny[:, None]
    ez = np.cross(ex, ey)
    return np.stack([ex, ey, ez], axis=1)


def beam_matrices(xyz: ArrayLike, ref_vector: ArrayLike, E: ArrayLike, G: ArrayLike,
                  density: ArrayLike, area: ArrayLike, Iy: ArrayLike, Iz: ArrayLike,
                  J: ArrayLike, shear_area_y: ArrayLike | None = None,
                  shear_area_z: ArrayLike | None = None, offset_i: ArrayLike | None = None,
                  offset_j: ArrayLike | None = None, lumped: bool = False,
                  rotary_inertia: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Global stiffness and mass matrices of a group of 3D beams, each (n_el, 12, 12).

    Parameters
    ----------
    xyz : (n_el, 2, 3) array
        Node coordinates [m].
    ref_vector : (n_el, 3) or (3,) array
        Orientation vector in the local x–z plane (see :func:`beam_local_axes`).
    E, G : float or (n_el,) array
        Young's and shear moduli [Pa].
    density : float or (n_el,) array
        Mass density [kg/m³] (0 gives a zero mass matrix).
    area, Iy, Iz, J : float or (n_el,) array
        Area [m²], second moments about local y and z [m⁴], torsion constant [m⁴].
    shear_area_y, shear_area_z : None, float or (n_el,) array (may contain None/inf)
        Shear areas for shear along local y / z [m²]; None or inf = rigid in shear
        (Euler–Bernoulli) in that plane.
    offset_i, offset_j : None, (3,) or (n_el, 3) array
        Rigid end offsets [m], GLOBAL vectors from node i / j to the beam end.
    lumped : bool
        Lumped (diagonal at the beam ends) instead of consistent mass.
    rotary_inertia : bool
        Include the rotary inertia ρ I of the cross-section in bending (default). False
        gives the Euler–Bernoulli beam of the classical closed-form benchmarks (Frýba,
        Yang & Yau), whose frequencies (nπ/L)² √(EI/m) ignore it; the torsional mass
        inertia ρ (Iy + Iz) is kept either way.

    Returns
    -------
    K, M : (n_el, 12, 12) arrays in global axes at the nodes, DOFs node-wise
    ``(ux, uy, uz, rx, ry, rz)``.
    """
    P = _Prepared(xyz, ref_vector, offset_i, offset_j)
    k_loc, (A, Iy_, Iz_, phi_y, phi_z) = _local_stiffness(
        P, E, G, area, Iy, Iz, J, shear_area_y, shear_area_z)
    m_loc = _local_mass(P, density, A, Iy_, Iz_, phi_y, phi_z, lumped, rotary_inertia)
    return P.to_global(k_loc), P.to_global(m_loc)


def beam_end_forces(xyz: ArrayLike, ref_vector: ArrayLike, E: ArrayLike, G: ArrayLike,
                    area: ArrayLike, Iy: ArrayLike, Iz: ArrayLike, J: ArrayLike,
                    u: ArrayLike, shear_area_y: ArrayLike | None = None,
                    shear_area_z: ArrayLike | None = None, offset_i: ArrayLike | None = None,
                    offset_j: ArrayLike | None = None) -> np.ndarray:
    """Element end forces in LOCAL axes at the beam ends, (n_el, 12).

    ``u`` is (n_el, 12): the global nodal displacements of each element (e.g.
    ``u_global[element_dofs]``). Returns ``K_local @ (Λ T u)``: the forces and moments
    the nodes exert on the element ends, ordered ``(N, Vy, Vz, Mx, My, Mz)`` at end i then
    end j, components along the local axes [N, N·m]. For a member in tension
    ``f[:, 6] = -f[:, 0] = N > 0``.
    """
    P = _Prepared(xyz, ref_vector, offset_i, offset_j)
    k_loc, _ = _local_stiffness(P, E, G, area, Iy, Iz, J, shear_area_y, shear_area_z)
    u = np.asarray(u, dtype=float)
    if u.shape != (P.n, 12):
        raise FEModelError(f"u must have shape ({P.n}, 12), got {u.shape}")
    u_loc = np.einsum("nij,nj->ni", P.global_to_local(), u)
    return np.einsum("nij,nj->ni", k_loc, u_loc)
