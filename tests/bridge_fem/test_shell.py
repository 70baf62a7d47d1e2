"""Verification of the 4-node flat shell (QM6 membrane + Hughes–Brezzi drilling + MITC4).

Closed forms used (Kirchhoff plate, D = E t^3 / (12 (1 - nu^2))):

* simply supported rectangle, uniform load q, centre deflection (Navier series)
  w = 16 q / (pi^6 D) sum_{m,n odd} sin(m pi/2) sin(n pi/2) / (m n (m^2/a^2 + n^2/b^2)^2);
* simply supported square, first circular frequency omega = pi^2 (2 / a^2) sqrt(D / (rho t));
* clamped square, centre deflection 0.00126532 q a^4 / D (Timoshenko & Woinowsky-Krieger,
  Theory of Plates and Shells, 2nd ed., 1959, table 35);
* Cook's membrane, vertical displacement of the mid-point (48, 52) of the loaded edge
  23.96 (converged reference used in membrane element papers, e.g. Simo & Rifai 1990).

Plates lie in the global XY plane. The simply supported plates use the SOFT support
(only w = 0 on the edges, rotations free). The membrane is uncoupled from bending in a flat
plate; its in-plane rigid-body motion is removed by ux = uy = 0 at one corner and uy = 0 at
the adjacent corner, and rz is left free everywhere (so the solves also prove that the
drilling DOFs of an assembled deck are not singular).
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from bridge_fem.assembly import assemble, assemble_vector, element_dofs
from bridge_fem.elements.shell import shell_local_axes, shell_matrices, shell_pressure_load
from bridge_fem.errors import FEModelError

E_C, NU_C, RHO_C = 3.0e10, 0.3, 2500.0  # concrete-like material [Pa], [-], [kg/m^3]
UX, UY, UZ, RX, RY, RZ = range(6)


# --------------------------------------------------------------------------- helpers
def grid_mesh(nx, ny, mapping=lambda s, r: (s, r)):
    """Structured quad mesh of the unit square mapped by ``mapping(s, r) -> (x, y)``.

    Returns nodes (n, 3), connectivity (n_el, 4) CCW and the (i, j) grid index of each node
    (node id = j * (nx + 1) + i).
    """
    i, j = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1))
    i, j = i.ravel(), j.ravel()
    x, y = mapping(i / nx, j / ny)
    nodes = np.column_stack([x, y, np.zeros_like(x)])
    ie, je = np.meshgrid(np.arange(nx), np.arange(ny))
    n0 = (je * (nx + 1) + ie).ravel()
    conn = np.column_stack([n0, n0 + 1, n0 + nx + 2, n0 + nx + 1])
    return nodes, conn, i, j


def global_matrices(nodes, conn, t, E=E_C, nu=NU_C, rho=RHO_C):
    K, M = shell_matrices(nodes[conn], t, E, nu, rho)
    dofs = element_dofs(conn)
    n_dof = 6 * len(nodes)
    return assemble(dofs, K, n_dof), assemble(dofs, M, n_dof), dofs


def solve_with_supports(K, f, fixed, u_fixed=None):
    """Solve K u = f with DOFs ``fixed`` prescribed (to ``u_fixed``, default 0) by removal."""
    n = K.shape[0]
    u = np.zeros(n)
    fixed = np.unique(np.asarray(fixed, dtype=np.int64))
    if u_fixed is not None:
        u[fixed] = u_fixed[fixed]
    free = np.setdiff1d(np.arange(n), fixed)
    rhs = f[free] - K[free][:, fixed] @ u[fixed]
    u[free] = spla.spsolve(K[free][:, free].tocsc(), rhs)
    return u, free


def plate_supports(i, j, nx, ny, clamped):
    """Fixed DOFs of a rectangular plate: edges (soft SS or clamped) + in-plane rigid body."""
    edge = np.flatnonzero((i == 0) | (i == nx) | (j == 0) | (j == ny))
    fixed = [6 * edge + UZ]
    if clamped:
        fixed += [6 * edge + RX, 6 * edge + RY]
    corner0 = 0
    corner1 = nx  # node (i = nx, j = 0)
    fixed += [np.array([6 * corner0 + UX, 6 * corner0 + UY, 6 * corner1 + UY])]
    return np.concatenate(fixed)


def navier_centre(q, a, b, D, terms=201):
    m = np.arange(1, terms + 1, 2)[:, None]
    n = np.arange(1, terms + 1, 2)[None, :]
    s = np.sin(m * np.pi / 2) * np.sin(n * np.pi / 2) / (m * n * (m**2 / a**2 + n**2 / b**2) ** 2)
    return 16.0 * q / (np.pi**6 * D) * s.sum()


def plate_rigidity(t, E=E_C, nu=NU_C):
    return E * t**3 / (12.0 * (1.0 - nu**2))


def random_rotation(seed):
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def rotate_dofs(R, u):
    """Rotate a node-wise 6-DOF vector (translations and rotations both rotate with R)."""
    return (u.reshape(-1, 2, 3) @ R.T).reshape(u.shape)


def centre_node(i, j, nx, ny):
    return int(np.flatnonzero((i == nx // 2) & (j == ny // 2))[0])


def plate_deflection(nx, a, t, clamped, q=1.0e4, mapping=None):
    mapping = mapping or (lambda s, r: (a * s, a * r))
    nodes, conn, i, j = grid_mesh(nx, nx, mapping)
    K, _, dofs = global_matrices(nodes, conn, t)
    f = assemble_vector(dofs, shell_pressure_load(nodes[conn], -q), K.shape[0])  # downward
    u, _ = solve_with_supports(K, f, plate_supports(i, j, nx, nx, clamped))
    c = centre_node(i, j, nx, nx)
    assert np.allclose(nodes[c, :2], [a / 2, a / 2])
    return -u[6 * c + UZ]


# --------------------------------------------------------------------------- single element
ELEMENTS = {
    "square": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
    "distorted": [[0, 0, 0], [2.0, 0.2, 0], [2.3, 1.7, 0], [0.1, 1.2, 0]],
    "parallelogram_3d": [[1, 2, 3], [3, 2.5, 3.5], [3.5, 4, 4.5], [1.5, 3.5, 4]],
    "slightly_warped": [[0, 0, 0.01], [2.0, 0.2, -0.01], [2.3, 1.7, 0.01], [0.1, 1.2, -0.01]],
}


@pytest.mark.parametrize("t", [0.02, 0.2])
@pytest.mark.parametrize("name", list(ELEMENTS))
def test_single_element_rigid_body_modes_symmetry_mass(name, t):
    """Exactly 6 zero eigenvalues (< 1e-8 max, 7th > 1e-6 max); K, M symmetric to 1e-14;
    M positive definite (min eigenvalue > 1e-10 max)."""
    K, M = shell_matrices(np.array([ELEMENTS[name]], float), t, E_C, NU_C, RHO_C)
    K, M = K[0], M[0]
    assert np.abs(K - K.T).max() <= 1e-14 * np.abs(K).max()
    assert np.abs(M - M.T).max() <= 1e-14 * np.abs(M).max()
    lam = np.linalg.eigvalsh(K)
    assert np.all(np.abs(lam[:6]) < 1e-8 * lam[-1]), lam[:7] / lam[-1]
    assert lam[6] > 1e-6 * lam[-1], lam[:7] / lam[-1]
    mu = np.linalg.eigvalsh(M)
    assert mu[0] > 1e-10 * mu[-1]
    # the rigid-body null space: K annihilates rigid translations and rotations
    xyz = np.array(ELEMENTS[name], float)
    for k in range(3):
        tr = np.zeros((4, 6))
        tr[:, k] = 1.0
        assert np.abs(K @ tr.ravel()).max() < 1e-9 * np.abs(K).max()
        rot = np.zeros((4, 6))
        w = np.eye(3)[k]
        rot[:, :3] = np.cross(w, xyz)
        rot[:, 3:] = w
        assert np.abs(K @ rot.ravel()).max() < 1e-9 * np.abs(K).max() * np.abs(xyz).max()


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("name", list(ELEMENTS))
def test_single_element_rotation_invariance(name, seed):
    """u^T K u and u^T M u unchanged (1e-10 relative) by a rigid rotation + translation."""
    rng = np.random.default_rng(100 + seed)
    xyz = np.array(ELEMENTS[name], float)
    R = random_rotation(seed)
    xyz_r = xyz @ R.T + rng.normal(size=3)
    K, M = shell_matrices(np.stack([xyz, xyz_r]), 0.05, E_C, NU_C, RHO_C)
    u = rng.normal(size=24)
    u_r = rotate_dofs(R, u)
    for A in (K, M):
        e0 = u @ A[0] @ u
        e1 = u_r @ A[1] @ u_r
        assert abs(e1 - e0) <= 1e-10 * abs(e0)
    # and the matrices themselves transform as T^T K T
    T = np.kron(np.eye(8), R)
    assert np.abs(T.T @ K[1] @ T - K[0]).max() <= 1e-10 * np.abs(K[0]).max()


def test_vectorised_and_broadcast_properties():
    """A group of elements with per-element arrays equals elements computed one by one
    (1e-12 relative); scalars broadcast."""
    xyz = np.array([ELEMENTS[k] for k in ELEMENTS], float)
    t = np.array([0.1, 0.2, 0.3, 0.25])
    K, M = shell_matrices(xyz, t, E_C, NU_C, RHO_C)
    for e in range(len(xyz)):
        Ke, Me = shell_matrices(xyz[e:e + 1], t[e], E_C, NU_C, RHO_C)
        assert np.abs(Ke[0] - K[e]).max() <= 1e-12 * np.abs(K[e]).max()
        assert np.abs(Me[0] - M[e]).max() <= 1e-12 * np.abs(M[e]).max()


def test_mass_totals():
    """Total translational mass in each direction = rho t A (1e-12 relative)."""
    xyz = np.array([ELEMENTS["parallelogram_3d"]], float)
    t = 0.3
    _, M = shell_matrices(xyz, t, E_C, NU_C, RHO_C)
    area = 0.5 * np.linalg.norm(np.cross(xyz[0, 2] - xyz[0, 0], xyz[0, 3] - xyz[0, 1]))
    for k in range(3):
        r = np.zeros((4, 6))
        r[:, k] = 1.0
        assert r.ravel() @ M[0] @ r.ravel() == pytest.approx(RHO_C * t * area, rel=1e-12, abs=0)


@pytest.mark.parametrize("name", list(ELEMENTS))
def test_pressure_load_resultant(name):
    """Pressure resultant = p A n (1e-12 relative), n = (x3 - x1) x (x4 - x2) direction;
    no nodal moments; +Z for the CCW element in the XY plane."""
    xyz = np.array([ELEMENTS[name]], float)
    p = 2.5e3
    f = shell_pressure_load(xyz, p)[0].reshape(4, 6)
    cr = np.cross(xyz[0, 2] - xyz[0, 0], xyz[0, 3] - xyz[0, 1])
    area = 0.5 * np.linalg.norm(cr)  # area of the mean-plane projection
    expected = p * area * cr / np.linalg.norm(cr)
    assert np.allclose(f[:, :3].sum(axis=0), expected, rtol=0, atol=1e-12 * p * area)
    assert np.abs(f[:, 3:]).max() <= 1e-12 * p * area
    assert np.allclose(shell_local_axes(xyz)[0, 2], cr / np.linalg.norm(cr), atol=1e-14)
    if name == "square":
        assert np.allclose(f[:, 2], p / 4)


BAD_GEOMETRY = {
    "wrong_shape": np.zeros((1, 3, 3)),
    "crossed": np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]], float),
    "coincident_nodes": np.array([[[0, 0, 0], [1, 0, 0], [1, 0, 0], [0, 1, 0]]], float),
    "non_convex": np.array([[[0, 0, 0], [2, 0, 0], [0.5, 0.5, 0], [0, 2, 0]]], float),
    "collinear": np.array([[[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]], float),
}


@pytest.mark.parametrize("name", list(BAD_GEOMETRY))
def test_bad_geometry_raises(name):
    with pytest.raises(FEModelError):
        shell_matrices(BAD_GEOMETRY[name], 0.1, E_C, NU_C, RHO_C)
    with pytest.raises(FEModelError):
        shell_pressure_load(BAD_GEOMETRY[name], 1.0)


@pytest.mark.parametrize("props", [(-0.1, E_C, NU_C, RHO_C), (0.1, 0.0, NU_C, RHO_C),
                                   (0.1, E_C, 0.5, RHO_C), (0.1, E_C, NU_C, -1.0),
                                   (np.ones(3), E_C, NU_C, RHO_C)],
                         ids=["thickness", "E", "nu", "density", "shape"])
def test_bad_properties_raise(props):
    with pytest.raises(FEModelError):
        shell_matrices(np.array([ELEMENTS["square"]] * 2, float), *props)


@pytest.mark.parametrize("geometry", ["flat", "folded"])
def test_free_mesh_has_only_six_zero_energy_modes(geometry):
    """A free 4x4 deck of shells (flat, or folded about a line) has exactly 6 zero
    eigenvalues of K (< 1e-9 max, 7th > 1e-8 max): no zero-energy drilling modes."""
    nodes, conn, i, j = grid_mesh(4, 4, lambda s, r: (8.0 * s, 6.0 * r))
    if geometry == "folded":
        fold = nodes[:, 0] > 4.0
        nodes[fold, 2] = 0.5 * (nodes[fold, 0] - 4.0)
    K, _, _ = global_matrices(nodes, conn, 0.25)
    lam = np.linalg.eigvalsh(K.toarray())
    assert np.all(np.abs(lam[:6]) < 1e-9 * lam[-1]), lam[:8] / lam[-1]
    assert lam[6] > 1e-8 * lam[-1], lam[:8] / lam[-1]


# --------------------------------------------------------------------------- patch tests
PATCH_NODES = {
    # MacNeal & Harder (1985) 5-element patch, 0.24 x 0.12
    "macneal_harder_5": (
        np.array([[0, 0], [0.24, 0], [0.24, 0.12], [0, 0.12],
                  [0.04, 0.02], [0.18, 0.03], [0.16, 0.08], [0.08, 0.08]]),
        np.array([[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7], [4, 5, 6, 7]]),
        np.arange(4),
    ),
    # 2x2 mesh of the unit square with the centre node moved
    "2x2_moved_centre": (
        np.array([[0, 0], [0.5, 0], [1, 0], [0, 0.5], [0.62, 0.41], [1, 0.5],
                  [0, 1], [0.5, 1], [1, 1]]),
        np.array([[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]]),
        np.array([0, 1, 2, 3, 5, 6, 7, 8]),
    ),
}
ORIENTATIONS = {"xy_plane": np.eye(3), "rotated": random_rotation(7)}


def _patch(name, orientation):
    xy, conn, boundary = PATCH_NODES[name]
    R = ORIENTATIONS[orientation]
    local = np.column_stack([xy, np.zeros(len(xy))])
    return local, local @ R.T, conn, boundary, R


def _boundary_edges(conn):
    """Edges used by exactly one element, as (node_a, node_b) in CCW order."""
    edges = {}
    for el in conn:
        for k in range(4):
            a, b = int(el[k]), int(el[(k + 1) % 4])
            key = (min(a, b), max(a, b))
            edges[key] = None if key in edges else (a, b)
    return [v for v in edges.values() if v is not None]


def _patch_area(local, conn):
    d1 = local[conn[:, 2]] - local[conn[:, 0]]
    d2 = local[conn[:, 3]] - local[conn[:, 1]]
    return 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]).sum()


@pytest.mark.parametrize("orientation", list(ORIENTATIONS))
@pytest.mark.parametrize("name", list(PATCH_NODES))
def test_membrane_patch(name, orientation):
    """Linear in-plane field (constant stress, non-zero rotation) imposed on the boundary:
    interior u, v, rz exact, boundary reactions equal to the consistent edge tractions of
    the exact stress, strain energy exact — all to 1e-10 relative."""
    local, nodes, conn, boundary, R = _patch(name, orientation)
    t, E, nu = 0.01, 1.0e6, 0.25
    a0, a1, a2, b0, b1, b2 = 1e-3, 2e-3, 1.5e-3, -5e-4, -1e-3, 0.7e-3
    u_loc = np.zeros((len(nodes), 6))
    u_loc[:, 0] = a0 + a1 * local[:, 0] + a2 * local[:, 1]
    u_loc[:, 1] = b0 + b1 * local[:, 0] + b2 * local[:, 1]
    u_loc[:, 5] = 0.5 * (b1 - a2)
    u_exact = rotate_dofs(R, u_loc.ravel())
    K, _ = shell_matrices(nodes[conn], t, E, nu, RHO_C)
    dofs = element_dofs(conn)
    Kg = assemble(dofs, K, 6 * len(nodes))
    fixed = (6 * boundary[:, None] + np.arange(6)).ravel()
    interior = np.setdiff1d(np.arange(len(nodes)), boundary)
    fixed = np.concatenate([fixed, (6 * interior[:, None] + np.array([UZ, RX, RY])).ravel()])
    u, _ = solve_with_supports(Kg, np.zeros(6 * len(nodes)), fixed, u_exact)
    scale = np.abs(u_exact).max()
    assert np.abs(u - u_exact).max() <= 1e-10 * scale

    # reactions vs tractions of the exact constant stress
    C = E / (1 - nu**2) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
    sx, sy, txy = C @ np.array([a1, b2, a2 + b1])
    sigma = np.array([[sx, txy], [txy, sy]])
    f_exact = np.zeros((len(nodes), 6))
    for a, b in _boundary_edges(conn):
        d = local[b, :2] - local[a, :2]
        normal = np.array([d[1], -d[0]])  # outward (CCW boundary), length = edge length
        tr = t * sigma @ normal
        f_exact[a, :2] += 0.5 * tr
        f_exact[b, :2] += 0.5 * tr
    f_exact = rotate_dofs(R, f_exact.ravel()).reshape(-1, 6)
    reac = (Kg @ u).reshape(-1, 6)
    fscale = np.abs(f_exact).max()
    assert np.abs(reac[:, :3] - f_exact[:, :3]).max() <= 1e-10 * fscale
    assert np.abs(reac[:, 3:]).max() <= 1e-10 * fscale * 0.24

    area = _patch_area(local, conn)
    eps = np.array([a1, b2, a2 + b1])
    energy_exact = 0.5 * t * area * eps @ C @ eps
    assert 0.5 * u @ Kg @ u == pytest.approx(energy_exact, rel=1e-10, abs=0)


@pytest.mark.parametrize("slenderness", [240, 5], ids=["thin", "thick"])
@pytest.mark.parametrize("orientation", list(ORIENTATIONS))
@pytest.mark.parametrize("name", list(PATCH_NODES))
def test_bending_patch(name, orientation, slenderness):
    """Constant curvature: w quadratic, rotations rx = dw/dy, ry = -dw/dx (zero transverse
    shear) imposed on the boundary: interior w, rx, ry exact to 1e-10 relative; strain
    energy equal to the exact constant-moment energy to 1e-10 relative. Thin (patch length
    / t = 240, the MacNeal–Harder t = 0.001) and thick (5) plates.

    The energy is evaluated on the solution minus the rigid-body part of the imposed field
    (w = c0 + c1 x + c2 y; K annihilates it, see the single-element test): for a thin plate
    the shear stiffness exceeds the bending stiffness by ~ (L/t)^2, and u^T K u of the full
    field would lose ~ (L/t)^2 eps to cancellation in floating point."""
    local, nodes, conn, boundary, R = _patch(name, orientation)
    t = np.ptp(local[:, 0]) / slenderness
    E, nu = 1.0e6, 0.25
    x, y = local[:, 0], local[:, 1]
    c = np.array([1e-3, 2e-3, -1e-3, 3e-3, 1.5e-3, -2e-3])  # 1, x, y, x^2, xy, y^2

    def field(c):
        u_loc = np.zeros((len(nodes), 6))
        u_loc[:, UZ] = c[0] + c[1] * x + c[2] * y + c[3] * x**2 + c[4] * x * y + c[5] * y**2
        u_loc[:, RX] = c[2] + c[4] * x + 2 * c[5] * y      # dw/dy
        u_loc[:, RY] = -(c[1] + 2 * c[3] * x + c[4] * y)   # -dw/dx
        return rotate_dofs(R, u_loc.ravel())

    u_exact = field(c)
    K, _ = shell_matrices(nodes[conn], t, E, nu, RHO_C)
    Kg = assemble(element_dofs(conn), K, 6 * len(nodes))
    fixed = (6 * boundary[:, None] + np.arange(6)).ravel()
    u, _ = solve_with_supports(Kg, np.zeros(6 * len(nodes)), fixed, u_exact)
    assert np.abs(u - u_exact).max() <= 1e-10 * np.abs(u_exact).max()

    D = E * t**3 / (12 * (1 - nu**2))
    Db = D * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
    kappa = -np.array([2 * c[3], 2 * c[5], 2 * c[4]])  # (d ry/dx, -d rx/dy, d ry/dy - d rx/dx)
    energy_exact = 0.5 * _patch_area(local, conn) * kappa @ Db @ kappa
    d = u - field(np.r_[c[:3], 0.0, 0.0, 0.0])
    assert 0.5 * d @ Kg @ d == pytest.approx(energy_exact, rel=1e-10, abs=0)


# --------------------------------------------------------------------------- plates
A_PLATE = 10.0  # plate side [m]


@pytest.mark.parametrize("nx", [16])
def test_simply_supported_plate_uniform_load(nx):
    """Soft simply supported square, a/t = 100, 16x16: centre deflection within 2 % of
    Navier."""
    t = A_PLATE / 100
    w = plate_deflection(nx, A_PLATE, t, clamped=False)
    ref = navier_centre(1.0e4, A_PLATE, A_PLATE, plate_rigidity(t))
    assert ref == pytest.approx(0.00406235 * 1.0e4 * A_PLATE**4 / plate_rigidity(t), rel=1e-5)
    assert abs(w / ref - 1) < 0.02, w / ref - 1


@pytest.mark.parametrize("nx", [16])
def test_simply_supported_plate_first_frequency(nx):
    """Soft simply supported square, a/t = 100: first frequency within 1 % of
    pi^2 (2/a^2) sqrt(D / (rho t)) (consistent mass)."""
    t = A_PLATE / 100
    nodes, conn, i, j = grid_mesh(nx, nx, lambda s, r: (A_PLATE * s, A_PLATE * r))
    K, M, _ = global_matrices(nodes, conn, t)
    free = np.setdiff1d(np.arange(K.shape[0]), plate_supports(i, j, nx, nx, clamped=False))
    Kf, Mf = K[free][:, free].tocsc(), M[free][:, free].tocsc()
    lam, _ = spla.eigsh(Kf, k=3, M=Mf, sigma=0.0, v0=np.ones(len(free)))
    omega = np.sqrt(np.sort(lam)[0])
    ref = np.pi**2 * 2 / A_PLATE**2 * np.sqrt(plate_rigidity(t) / (RHO_C * t))
    assert abs(omega / ref - 1) < 0.01, omega / ref - 1


@pytest.mark.parametrize("nx", [16])
def test_clamped_plate_uniform_load(nx):
    """Clamped square, a/t = 100, 16x16: centre deflection within 2 % of
    0.00126532 q a^4 / D."""
    t = A_PLATE / 100
    w = plate_deflection(nx, A_PLATE, t, clamped=True)
    ref = 0.00126532 * 1.0e4 * A_PLATE**4 / plate_rigidity(t)
    assert abs(w / ref - 1) < 0.02, w / ref - 1


@pytest.mark.parametrize("nx", [8, 16])
@pytest.mark.parametrize("support", ["simply_supported", "clamped"])
def test_thin_plate_no_shear_locking(support, nx):
    """a/t = 1000: centre deflection within 3 % of the Kirchhoff value (Navier for SS,
    0.00126532 q a^4 / D clamped), on 8x8 and 16x16 meshes."""
    t = A_PLATE / 1000
    D = plate_rigidity(t)
    q = 1.0
    w = plate_deflection(nx, A_PLATE, t, clamped=support == "clamped", q=q)
    if support == "clamped":
        ref = 0.00126532 * q * A_PLATE**4 / D
    else:
        ref = navier_centre(q, A_PLATE, A_PLATE, D)
    assert abs(w / ref - 1) < 0.03, w / ref - 1


H_16 = A_PLATE / 16  # element size of the 16x16 mesh


def _interior_s(s):
    return (s > 1e-12) & (s < 1 - 1e-12)


def _parallelogram(s, r):
    """Interior columns shifted along x by +-0.6 h on alternate odd rows (rows 0, +, 0, -, ...;
    the centre row stays): every interior element is a parallelogram skewed by
    atan(0.6) = 31 deg, the edge columns are trapezoids; the boundary stays on the square."""
    j = np.rint(16 * r)
    shift = 0.6 * H_16 * np.sin(0.5 * np.pi * j)
    return A_PLATE * s + _interior_s(s) * shift, A_PLATE * r


def _trapezoid(s, r):
    """Interior columns shifted along x proportionally to (y - a/2), by +-0.5 h at the bottom
    and top edges: the edge columns are trapezoids (edge lengths 0.5 h and 1.5 h)."""
    return A_PLATE * s + _interior_s(s) * 0.5 * H_16 * (2 * r - 1), A_PLATE * r


def _perturbed(s, r):
    """Interior nodes moved by a seeded pseudo-random offset of up to +-0.25 h in x and y
    (the centre node is kept at the centre)."""
    interior = _interior_s(s) & _interior_s(r) & ~((np.abs(s - 0.5) < 1e-12)
                                                   & (np.abs(r - 0.5) < 1e-12))
    dx, dy = np.random.default_rng(3).uniform(-0.25, 0.25, size=(2, np.size(s))) * H_16
    return A_PLATE * s + interior * dx, A_PLATE * r + interior * dy


@pytest.mark.parametrize("support", ["simply_supported", "clamped"])
@pytest.mark.parametrize("mapping", [_parallelogram, _trapezoid, _perturbed],
                         ids=["parallelogram", "trapezoid", "perturbed"])
def test_distorted_mesh_plate(mapping, support):
    """Square plate, a/t = 100, 16x16 mesh with skewed / distorted interior nodes (boundary
    and centre node kept): centre deflection within 5 % of the Kirchhoff reference."""
    t = A_PLATE / 100
    D = plate_rigidity(t)
    w = plate_deflection(16, A_PLATE, t, clamped=support == "clamped", mapping=mapping)
    if support == "clamped":
        ref = 0.00126532 * 1.0e4 * A_PLATE**4 / D
    else:
        ref = navier_centre(1.0e4, A_PLATE, A_PLATE, D)
    assert abs(w / ref - 1) < 0.05, w / ref - 1


@pytest.mark.parametrize("nx", [8, 16])
def test_cook_membrane(nx):
    """Cook's skew membrane (E = 1, nu = 1/3, t = 1, unit shear load on the free edge):
    vertical displacement of the free-edge mid-point (48, 52) within 2 % of 23.96 — the
    drilling penalty does not lock the membrane (and the drilling DOFs are left free).
    (Plain Q4 gives 23.43 there on 16x16, i.e. -2.2 %.)"""
    def cook(s, r):
        x = 48.0 * s
        bottom, top = 44.0 * s, 44.0 + 16.0 * s
        return x, bottom + r * (top - bottom)

    nodes, conn, i, j = grid_mesh(nx, nx, cook)
    K, _, dofs = global_matrices(nodes, conn, 1.0, E=1.0, nu=1.0 / 3.0, rho=1.0)
    n_dof = K.shape[0]
    clamp = np.flatnonzero(i == 0)
    fixed = [6 * clamp + UX, 6 * clamp + UY]
    fixed += [6 * np.arange(len(nodes)) + k for k in (UZ, RX, RY)]
    f = np.zeros(n_dof)
    tip_edge = np.flatnonzero(i == nx)
    np.add.at(f, 6 * tip_edge + UY, 1.0 / nx)
    f[6 * tip_edge[[0, -1]] + UY] -= 0.5 / nx
    u, _ = solve_with_supports(K, f, np.concatenate(fixed))
    tip = int(np.flatnonzero((i == nx) & (j == nx // 2))[0])  # mid-point (48, 52)
    assert np.allclose(nodes[tip, :2], [48.0, 52.0])
    v = u[6 * tip + UY]
    assert abs(v / 23.96 - 1) < 0.02, v / 23.96 - 1


@pytest.mark.parametrize("ny", [1, 2])
def test_inplane_pure_bending_exact_with_drilling(ny):
    """In-plane cantilever (8 x ny rectangular elements) under a tip moment applied as the
    consistent linear end traction: the tip deflection at mid-depth equals M L^2 / (2 E I)
    and the drilling rotations of the tip nodes equal M L / (E I), both to 1e-10 relative —
    the incompatible modes represent pure bending exactly and the Hughes–Brezzi penalty
    neither stiffens it nor leaves rz unrelated to the in-plane rotation (which is what a
    beam connected to a deck node through rz sees)."""
    L, h, t, E, nu, moment = 10.0, 1.0, 0.1, 1.0e7, 0.3, 100.0
    nodes, conn, i, j = grid_mesh(8, ny, lambda s, r: (L * s, h * (r - 0.5)))
    K, _, _ = global_matrices(nodes, conn, t, E=E, nu=nu)
    n = len(nodes)
    inertia = t * h**3 / 12
    f = np.zeros(6 * n)
    tip = np.flatnonzero(i == 8)
    for a, b in zip(tip[:-1], tip[1:]):  # sigma_xx = -M y / I on the end, linear per edge
        ya, yb = nodes[a, 1], nodes[b, 1]
        sa, sb = -moment * ya / inertia, -moment * yb / inertia
        f[6 * a + UX] += t * (yb - ya) * (sa / 3 + sb / 6)
        f[6 * b + UX] += t * (yb - ya) * (sa / 6 + sb / 3)
    root = np.flatnonzero(i == 0)
    fixed = [6 * root + UX, [6 * root[0] + UY] if ny == 1 else [6 * root[ny // 2] + UY]]
    fixed += [6 * np.arange(n) + k for k in (UZ, RX, RY)]  # rz left free everywhere
    u, _ = solve_with_supports(K, f, np.concatenate(fixed))
    mid = tip if ny == 1 else tip[[ny // 2]]
    w_ref = moment * L**2 / (2 * E * inertia)
    assert np.allclose(u[6 * mid + UY], w_ref, rtol=1e-10, atol=0)
    assert np.allclose(u[6 * tip + RZ], moment * L / (E * inertia), rtol=1e-10, atol=0)
