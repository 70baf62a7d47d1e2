"""Verification of the 3D truss element (bridge_fem.elements.truss).

Free element (rank 1, axial mode only, symmetric, exact rigid-translation kinetic
energy, rotation invariance) and pinned 3D trusses with closed-form solutions.
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from scipy.spatial.transform import Rotation

from bridge_fem.assembly import assemble, assemble_vector, element_dofs
from bridge_fem.elements.truss import truss_matrices
from bridge_fem.errors import FEModelError

E, A, RHO = 2.0e11, 3.0e-3, 7850.0

BARS = {
    "along-X": np.array([[[0.0, 0.0, 0.0], [4.0, 0.0, 0.0]]]),
    "vertical": np.array([[[1.0, 2.0, 0.0], [1.0, 2.0, -7.5]]]),
    "skewed": np.array([[[0.4, -1.3, 2.2], [-2.1, 3.3, 0.9]]]),
}


@pytest.mark.parametrize("lumped", [False, True], ids=["consistent", "lumped"])
@pytest.mark.parametrize("bar", list(BARS))
def test_free_element(bar, lumped):
    xyz = BARS[bar]
    K, M = truss_matrices(xyz, E, A, RHO, lumped=lumped)
    K, M = K[0], M[0]
    d = xyz[0, 1] - xyz[0, 0]
    L = np.linalg.norm(d)
    n = d / L
    kmax = np.abs(K).max()
    assert np.abs(K - K.T).max() <= 1e-15 * kmax
    assert np.abs(M - M.T).max() <= 1e-15 * np.abs(M).max()

    # rank 1: one eigenvalue 2EA/L, eleven zeros
    lam, vec = np.linalg.eigh(K)
    order = np.argsort(np.abs(lam))
    lam, vec = lam[order], vec[:, order]
    assert abs(lam[-1] - 2 * E * A / L) <= 1e-12 * 2 * E * A / L
    assert np.abs(lam[:-1]).max() <= 1e-12 * lam[-1]
    # ... whose mode is the axial stretching (-n, 0, n, 0) / √2
    axial = np.concatenate([-n, np.zeros(3), n, np.zeros(3)]) / np.sqrt(2.0)
    assert abs(abs(vec[:, -1] @ axial) - 1.0) <= 1e-12
    # rotational rows / columns carry nothing
    rot = np.r_[3:6, 9:12]
    assert np.abs(K[rot]).max() == 0.0 and np.abs(M[rot]).max() == 0.0

    # rigid translation in any direction: kinetic energy ½ m v² exactly (m = ρ A L)
    m = RHO * A * L
    rng = np.random.default_rng(0)
    for v in (np.eye(3)[0], np.eye(3)[1], np.eye(3)[2], rng.standard_normal(3)):
        u = np.concatenate([v, np.zeros(3), v, np.zeros(3)])
        assert abs(0.5 * u @ M @ u - 0.5 * m * v @ v) <= 1e-13 * m * v @ v
        assert abs(u @ K @ u) <= 1e-12 * kmax * v @ v      # and no strain energy
    # a rigid (infinitesimal) rotation of the bar stores no strain energy either
    w = rng.standard_normal(3)
    u = np.concatenate([np.cross(w, xyz[0, 0]), w, np.cross(w, xyz[0, 1]), w])
    assert abs(u @ K @ u) <= 1e-12 * kmax * (u @ u)
    # translational mass block positive definite
    tr = np.r_[0:3, 6:9]
    np.linalg.cholesky(M[np.ix_(tr, tr)])
    if lumped:
        assert np.abs(M - np.diag(np.diag(M))).max() == 0.0
        assert np.abs(np.diag(M)[tr] - m / 2).max() <= 1e-15 * m
    else:
        assert np.isclose(M[0, 0], m / 3, rtol=1e-15) and np.isclose(M[0, 6], m / 6, rtol=1e-15)


@pytest.mark.parametrize("lumped", [False, True], ids=["consistent", "lumped"])
@pytest.mark.parametrize("seed", [3, 4])
def test_rotation_invariance(seed, lumped):
    Q = Rotation.random(random_state=seed).as_matrix()
    xyz = BARS["skewed"]
    K, M = truss_matrices(xyz, E, A, RHO, lumped=lumped)
    Kr, Mr = truss_matrices(xyz @ Q.T, E, A, RHO, lumped=lumped)
    Qb = np.kron(np.eye(4), Q)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        u = rng.standard_normal(12)
        assert abs((Qb @ u) @ Kr[0] @ (Qb @ u) - u @ K[0] @ u) <= 1e-12 * abs(u @ K[0] @ u)
        assert abs((Qb @ u) @ Mr[0] @ (Qb @ u) - u @ M[0] @ u) <= 1e-12 * abs(u @ M[0] @ u)


def _solve_pinned(nodes, conn, E_, A_, fixed_nodes, loads):
    """Trusses only: pin ``fixed_nodes`` (translations), restrain all rotations (they
    carry no stiffness), apply ``loads`` {node: force (3,)}; return displacements (n, 3)."""
    n_dof = 6 * len(nodes)
    dofs = element_dofs(conn)
    K, _ = truss_matrices(nodes[conn], E_, A_, RHO)
    Kg = assemble(dofs, K, n_dof)
    f = np.zeros(n_dof)
    for node, force in loads.items():
        f += assemble_vector(np.arange(6 * node, 6 * node + 3)[None], np.asarray(force)[None], n_dof)
    fixed = np.zeros(n_dof, bool)
    fixed[3::6] = fixed[4::6] = fixed[5::6] = True
    for node in fixed_nodes:
        fixed[6 * node:6 * node + 3] = True
    free = np.flatnonzero(~fixed)
    u = np.zeros(n_dof)
    u[free] = spla.spsolve(Kg[free][:, free].tocsc(), f[free])
    return u.reshape(-1, 6)[:, :3]


@pytest.mark.parametrize("seed", [None, 21])
@pytest.mark.parametrize("load", [(0.0, 0.0, -1.5e5), (4.0e4, 0.0, 0.0), (3.0e4, -2.0e4, -9.0e4)],
                         ids=["vertical", "horizontal", "oblique"])
def test_symmetric_tripod_closed_form(load, seed):
    """Three equal bars from feet at radius r (120° apart) to an apex at height h.
    Stiffness at the apex: k_z = 3 (EA/L) sin²α, k_x = k_y = 1.5 (EA/L) cos²α, no
    coupling, so u = (Px / k_x, Py / k_y, Pz / k_z). Optionally rigidly rotated."""
    r, h = 2.5, 4.0
    L = np.hypot(r, h)
    sin_a, cos_a = h / L, r / L
    phi = np.deg2rad(17.0) + 2 * np.pi / 3 * np.arange(3)
    nodes = np.zeros((4, 3))
    nodes[:3, 0], nodes[:3, 1] = r * np.cos(phi), r * np.sin(phi)
    nodes[3, 2] = h
    Q = np.eye(3) if seed is None else Rotation.random(random_state=seed).as_matrix()
    conn = np.array([[0, 3], [3, 1], [2, 3]])           # mixed orientation of the bars
    P = np.asarray(load)
    u = _solve_pinned(nodes @ Q.T, conn, E, A, [0, 1, 2], {3: Q @ P})
    k = E * A / L
    exact = np.array([P[0] / (1.5 * k * cos_a**2), P[1] / (1.5 * k * cos_a**2),
                      P[2] / (3.0 * k * sin_a**2)])
    assert np.abs(Q.T @ u[3] - exact).max() <= 1e-10 * np.abs(exact).max()
    assert np.abs(u[:3]).max() == 0.0


def test_two_bar_truss_closed_form():
    """Symmetric two-bar truss in the x–z plane (out-of-plane motion of the apex
    restrained), vertical load P: δ = P L / (2 EA sin²α); horizontal load H:
    δ = H L / (2 EA cos²α)."""
    a, h = 3.0, 1.2
    L = np.hypot(a, h)
    nodes = np.array([[-a, 0.0, 0.0], [a, 0.0, 0.0], [0.0, 0.0, h]])
    conn = np.array([[0, 2], [1, 2]])
    n_dof = 18
    K, _ = truss_matrices(nodes[conn], E, A, RHO)
    Kg = assemble(element_dofs(conn), K, n_dof).toarray()
    free = [12, 14]                                     # apex ux, uz
    for P, (dof, exact) in (((1.0e4, 0.0), (0, 1.0e4 * L / (2 * E * A * (a / L) ** 2))),
                            ((0.0, -2.0e5), (1, -2.0e5 * L / (2 * E * A * (h / L) ** 2)))):
        u = np.linalg.solve(Kg[np.ix_(free, free)], np.array(P))
        assert abs(u[dof] - exact) <= 1e-10 * abs(exact)
        assert abs(u[1 - dof]) <= 1e-10 * abs(exact)


def test_statically_determinate_tripod_with_unequal_members():
    """Unsymmetric tripod, each bar with its own E and A. The member forces follow from
    statics alone (Σ N_i n_i = P), the elongations from Hooke (N_i L_i / E_i A_i), the
    apex displacement from compatibility (n_i · u = e_i): no stiffness matrix involved."""
    feet = np.array([[0.0, 0.0, 0.0], [5.0, 0.5, -0.3], [1.5, 4.0, 0.4]])
    apex = np.array([2.0, 1.2, 3.5])
    nodes = np.vstack([feet, apex])
    conn = np.array([[0, 3], [1, 3], [3, 2]])
    E_ = np.array([2.0e11, 7.0e10, 1.6e11])
    A_ = np.array([3.0e-3, 8.0e-3, 1.5e-3])
    P = np.array([1.2e4, -3.5e4, -8.0e4])
    d = apex - feet
    Ls = np.linalg.norm(d, axis=1)
    n = d / Ls[:, None]                                  # unit vectors towards the apex
    N = np.linalg.solve(n.T, P)   # apex equilibrium P - Σ N_i n_i = 0 (tension pulls by -N n)
    elong = N * Ls / (E_ * A_)
    exact = np.linalg.solve(n, elong)
    u = _solve_pinned(nodes, conn, E_, A_, [0, 1, 2], {3: P})
    assert np.abs(u[3] - exact).max() <= 1e-10 * np.abs(exact).max()


def test_group_matches_single_and_errors():
    rng = np.random.default_rng(5)
    xyz = rng.uniform(-2, 2, (4, 2, 3))
    E_, A_, rho = rng.uniform(1e10, 2e11, 4), rng.uniform(1e-3, 1e-2, 4), rng.uniform(1e3, 8e3, 4)
    for lumped in (False, True):
        K, M = truss_matrices(xyz, E_, A_, rho, lumped=lumped)
        for e in range(4):
            Ke, Me = truss_matrices(xyz[e:e + 1], E_[e], A_[e], rho[e], lumped=lumped)
            assert np.abs(K[e] - Ke[0]).max() <= 1e-15 * np.abs(Ke).max()
            assert np.abs(M[e] - Me[0]).max() <= 1e-15 * np.abs(Me).max()
    bad = xyz.copy()
    bad[2, 1] = bad[2, 0]
    with pytest.raises(FEModelError, match="truss element 2: zero length"):
        truss_matrices(bad, E, A, RHO)
