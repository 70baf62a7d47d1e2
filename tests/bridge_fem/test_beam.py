"""Verification of the 3D beam element (bridge_fem.elements.beam) against closed forms.

Rigid-body modes, symmetry and definiteness, rotation invariance, cantilever and
simply supported closed forms (Euler–Bernoulli and Timoshenko), rigid end offsets
(eccentric bar), the consistent matrices against an independent quadrature of the
Timoshenko shape functions, vectorisation and input errors.
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse.linalg as spla
from scipy.spatial.transform import Rotation

from bridge_fem.assembly import assemble, assemble_vector, element_dofs
from bridge_fem.elements.beam import beam_end_forces, beam_local_axes, beam_matrices
from bridge_fem.errors import FEModelError

# steel-like properties of a generic member (SI)
E, G, RHO = 2.1e11, 8.1e10, 7850.0
A, IY, IZ, J = 0.02, 3.0e-4, 1.2e-4, 5.0e-5
ASY, ASZ = 0.9e-2, 1.1e-2            # shear areas (make Φ = O(0.1–1) on a short element)

SKEW_XYZ = np.array([[[0.3, -0.2, 0.5], [1.4, 0.9, -0.1]]])   # length ≈ 1.67 m
SKEW_REF = np.array([[0.2, -0.4, 1.0]])
SKEW_OFFSETS = (np.array([[0.1, -0.3, -0.6]]), np.array([[-0.2, 0.25, -0.9]]))


def _props(shear: bool):
    return dict(E=E, G=G, density=RHO, area=A, Iy=IY, Iz=IZ, J=J,
                shear_area_y=ASY if shear else None, shear_area_z=ASZ if shear else None)


def _skew(d):
    d = np.asarray(d, float)
    return np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])


def _rigid_body_modes(nodes: np.ndarray) -> np.ndarray:
    """(6 n_nodes, 6) nodal DOF vectors of the 3 translations t and 3 rotations ω about
    the origin: u = t + ω × x, θ = ω."""
    cols = []
    for k in range(6):
        t = np.zeros(3)
        w = np.zeros(3)
        (t if k < 3 else w)[k % 3] = 1.0
        cols.append(np.concatenate([np.concatenate([t + np.cross(w, x), w]) for x in nodes]))
    return np.array(cols).T


def _element(shear: bool, offsets: bool, lumped: bool):
    oi, oj = SKEW_OFFSETS if offsets else (None, None)
    return beam_matrices(SKEW_XYZ, SKEW_REF, **_props(shear), offset_i=oi, offset_j=oj,
                         lumped=lumped)


CASES = [pytest.param(s, o, lm, id=f"{'timo' if s else 'eb'}-{'offset' if o else 'plain'}-"
                                  f"{'lumped' if lm else 'consistent'}")
         for s in (False, True) for o in (False, True) for lm in (False, True)]


# --------------------------------------------------------------------- (1) free element
@pytest.mark.parametrize("shear, offsets, lumped", CASES)
def test_free_element_rigid_body_modes_symmetry_definiteness(shear, offsets, lumped):
    K, M = _element(shear, offsets, lumped)
    K, M = K[0], M[0]
    kmax = np.abs(K).max()
    assert np.abs(K - K.T).max() <= 1e-13 * kmax
    assert np.abs(M - M.T).max() <= 1e-13 * np.abs(M).max()

    lam = np.sort(np.abs(np.linalg.eigvalsh(K)))
    assert lam[5] < 1e-9 * lam[-1], lam[:7] / lam[-1]     # exactly six zero eigenvalues
    assert lam[6] > 1e-5 * lam[-1], lam[:7] / lam[-1]     # ... and the 7th clearly not zero

    # the six zero-energy modes are the rigid-body motions of the NODES
    R = _rigid_body_modes(SKEW_XYZ[0])
    assert np.abs(K @ R).max() <= 1e-10 * kmax * np.abs(R).max()

    mu = np.linalg.eigvalsh(M)
    assert mu[0] > 1e-8 * mu[-1] > 0.0, mu[[0, -1]]        # positive definite
    np.linalg.cholesky(M)


def _rigid_inertia(ends: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Exact 6x6 rigid-body mass matrix (t, ω about the origin) of the prismatic beam
    spanning ``ends``: line mass ρA plus the section's rotary inertia ρ(Ip, Iy, Iz)."""
    Rl = beam_local_axes(ends[None], ref[None])[0]
    L = np.linalg.norm(ends[1] - ends[0])
    m = RHO * A * L
    c = ends.mean(axis=0)
    ex = Rl[0]
    J_c = m * L**2 / 12.0 * (np.eye(3) - np.outer(ex, ex)) \
        + RHO * L * Rl.T @ np.diag([IY + IZ, IY, IZ]) @ Rl
    J_o = J_c + m * (c @ c * np.eye(3) - np.outer(c, c))
    out = np.zeros((6, 6))
    out[:3, :3] = m * np.eye(3)
    out[:3, 3:] = -m * _skew(c)
    out[3:, :3] = m * _skew(c)
    out[3:, 3:] = J_o
    return out


@pytest.mark.parametrize("shear, offsets", [(False, False), (True, False), (False, True),
                                            (True, True)], ids=["eb", "timo", "eb-offset",
                                                                "timo-offset"])
def test_consistent_mass_gives_exact_rigid_body_inertia(shear, offsets):
    """Consistent mass: kinetic energy of all six rigid motions exact (mass ρAL,
    static moments, inertia tensor with the section rotary inertia)."""
    _, M = _element(shear, offsets, lumped=False)
    R = _rigid_body_modes(SKEW_XYZ[0])
    ends = SKEW_XYZ[0].copy()
    if offsets:
        ends[0] += SKEW_OFFSETS[0][0]
        ends[1] += SKEW_OFFSETS[1][0]
    exact = _rigid_inertia(ends, SKEW_REF[0])
    assert np.abs(R.T @ M[0] @ R - exact).max() <= 1e-12 * np.abs(exact).max()


@pytest.mark.parametrize("offsets", [False, True], ids=["plain", "offset"])
def test_lumped_mass_values_and_rigid_translation(offsets):
    _, M = _element(False, offsets, lumped=True)
    L = np.linalg.norm(np.diff(SKEW_XYZ[0] + (np.stack([SKEW_OFFSETS[0][0], SKEW_OFFSETS[1][0]])
                                              if offsets else 0.0), axis=0))
    m = RHO * A * L
    R = _rigid_body_modes(SKEW_XYZ[0])[:, :3]
    assert np.abs(R.T @ M[0] @ R - m * np.eye(3)).max() <= 1e-12 * m
    if not offsets:
        # diagonal in local axes = rotation-invariant diagonal blocks in global axes
        Rl = beam_local_axes(SKEW_XYZ, SKEW_REF)[0]
        blk = lambda b: Rl @ M[0][3 * b:3 * b + 3, 3 * b:3 * b + 3] @ Rl.T  # noqa: E731
        expect_t = np.eye(3) * m / 2
        expect_r = np.diag([RHO * (IY + IZ) * L / 2, RHO * IY * L / 2, RHO * IZ * L / 2])
        for b, ex in ((0, expect_t), (1, expect_r), (2, expect_t), (3, expect_r)):
            assert np.abs(blk(b) - ex).max() <= 1e-12 * np.abs(ex).max()
        off = M[0].copy()
        for b in range(4):
            off[3 * b:3 * b + 3, 3 * b:3 * b + 3] = 0.0
        assert np.abs(off).max() == 0.0


# --------------------------------------------------------------------- (2) invariance
@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("shear, offsets, lumped", CASES)
def test_rigid_rotation_invariance_of_energies(shear, offsets, lumped, seed):
    Q = Rotation.random(random_state=seed).as_matrix()
    oi, oj = SKEW_OFFSETS if offsets else (None, None)
    K, M = beam_matrices(SKEW_XYZ, SKEW_REF, **_props(shear), offset_i=oi, offset_j=oj,
                         lumped=lumped)
    rot = lambda v: None if v is None else v @ Q.T  # noqa: E731
    Kr, Mr = beam_matrices(SKEW_XYZ @ Q.T, SKEW_REF @ Q.T, **_props(shear),
                           offset_i=rot(oi), offset_j=rot(oj), lumped=lumped)
    Qb = np.kron(np.eye(4), Q)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        u = rng.standard_normal(12)
        v = rng.standard_normal(12)
        ur, vr = Qb @ u, Qb @ v
        ue, uer = u @ K[0] @ u, ur @ Kr[0] @ ur
        ke, ker = v @ M[0] @ v, vr @ Mr[0] @ vr
        assert abs(uer - ue) <= 1e-10 * abs(ue)
        assert abs(ker - ke) <= 1e-10 * abs(ke)


# --------------------------------------------------------------------- cantilever helpers
def _line_model(start, direction, length, n_el):
    direction = np.asarray(direction, float) / np.linalg.norm(direction)
    s = np.linspace(0.0, length, n_el + 1)
    nodes = np.asarray(start, float) + s[:, None] * direction
    conn = np.stack([np.arange(n_el), np.arange(1, n_el + 1)], axis=1)
    return nodes, conn


def _solve_cantilever(nodes, conn, K_el, tip_load):
    """Clamp node 0 (all 6 DOFs), load the last node with the 6-vector tip_load."""
    n_dof = 6 * len(nodes)
    dofs = element_dofs(conn)
    K = assemble(dofs, K_el, n_dof)
    f = assemble_vector(dofs[-1:, 6:], np.asarray(tip_load, float)[None], n_dof)
    free = np.arange(6, n_dof)
    u = np.zeros(n_dof)
    u[free] = spla.spsolve(K[free][:, free].tocsc(), f[free])
    return u


ORIENTATIONS = {
    "along-X": dict(start=(0.0, 0.0, 0.0), direction=(1.0, 0.0, 0.0), ref=(0.0, 0.0, 1.0)),
    "skewed": dict(start=(1.0, -2.0, 0.5), direction=(0.6, -1.1, 0.8), ref=(0.3, 0.5, 1.0)),
}
P_FORCE, T_TORQUE = 3.7e4, 2.9e4


@pytest.mark.parametrize("load", ["force-local-y", "force-local-z", "axial", "torque"])
@pytest.mark.parametrize("orient", list(ORIENTATIONS))
def test_cantilever_closed_forms_euler_bernoulli(orient, load):
    o = ORIENTATIONS[orient]
    L, n_el = 5.0, 4
    nodes, conn = _line_model(o["start"], o["direction"], L, n_el)
    xyz = nodes[conn]
    K, _ = beam_matrices(xyz, np.asarray(o["ref"]), **_props(False))
    ex, ey, ez = beam_local_axes(xyz[:1], np.asarray(o["ref"])[None])[0]
    load_vec = {"force-local-y": (P_FORCE * ey, 0 * ey), "force-local-z": (P_FORCE * ez, 0 * ez),
                "axial": (P_FORCE * ex, 0 * ex), "torque": (0 * ex, T_TORQUE * ex)}[load]
    u = _solve_cantilever(nodes, conn, K, np.concatenate(load_vec))
    d, th = u[-6:-3], u[-3:]
    local_d, local_th = np.array([d @ ex, d @ ey, d @ ez]), np.array([th @ ex, th @ ey, th @ ez])
    exp_d, exp_th = np.zeros(3), np.zeros(3)
    if load == "force-local-y":
        exp_d[1] = P_FORCE * L**3 / (3 * E * IZ)
        exp_th[2] = P_FORCE * L**2 / (2 * E * IZ)
    elif load == "force-local-z":
        exp_d[2] = P_FORCE * L**3 / (3 * E * IY)
        exp_th[1] = -P_FORCE * L**2 / (2 * E * IY)      # θy = -dw/dx
    elif load == "axial":
        exp_d[0] = P_FORCE * L / (E * A)
    else:
        exp_th[0] = T_TORQUE * L / (G * J)
    scale_d = np.abs(exp_d).max() or np.abs(exp_th).max() * L
    scale_th = np.abs(exp_th).max() or np.abs(exp_d).max() / L
    assert np.abs(local_d - exp_d).max() <= 1e-8 * scale_d, (local_d, exp_d)
    assert np.abs(local_th - exp_th).max() <= 1e-8 * scale_th, (local_th, exp_th)

    # end forces: the root element carries the full tip load; root moment = P L
    dofs = element_dofs(conn)
    f = beam_end_forces(xyz, np.asarray(o["ref"]), E, G, A, IY, IZ, J, u[dofs])
    root = f[0]
    if load == "force-local-y":
        assert abs(root[1] + P_FORCE) <= 1e-8 * P_FORCE           # V_y at end i
        assert abs(root[5] + P_FORCE * L) <= 1e-8 * P_FORCE * L    # M_z at end i
    elif load == "force-local-z":
        assert abs(root[2] + P_FORCE) <= 1e-8 * P_FORCE
        assert abs(root[4] - P_FORCE * L) <= 1e-8 * P_FORCE * L
    elif load == "axial":
        assert abs(root[6] - P_FORCE) <= 1e-8 * P_FORCE           # tension N at end j
    else:
        assert abs(root[9] - T_TORQUE) <= 1e-8 * T_TORQUE


# --------------------------------------------------------------------- (4) Timoshenko
@pytest.mark.parametrize("n_el", [1, 4])
@pytest.mark.parametrize("plane", ["local-y", "local-z"])
@pytest.mark.parametrize("orient", list(ORIENTATIONS))
def test_timoshenko_deep_cantilever(orient, plane, n_el):
    """Deep cantilever (L/h = 1.5): tip deflection PL³/(3EI) + PL/(G A_s), exact."""
    o = ORIENTATIONS[orient]
    L = 1.5
    a, iy, iz = 0.6, 0.05, 0.018                   # solid 0.6 m (y) x 1.0 m (z) rectangle
    asy, asz = 5.0 / 6.0 * a, 5.0 / 6.0 * a * 0.9
    nodes, conn = _line_model(o["start"], o["direction"], L, n_el)
    xyz = nodes[conn]
    K, _ = beam_matrices(xyz, np.asarray(o["ref"]), E, G, RHO, a, iy, iz, J, asy, asz)
    ex, ey, ez = beam_local_axes(xyz[:1], np.asarray(o["ref"])[None])[0]
    direction, I, As = (ey, iz, asy) if plane == "local-y" else (ez, iy, asz)
    u = _solve_cantilever(nodes, conn, K, np.concatenate([P_FORCE * direction, np.zeros(3)]))
    bend = P_FORCE * L**3 / (3 * E * I)
    shear = P_FORCE * L / (G * As)
    assert shear > 0.1 * bend                      # shear deformation really matters here
    tip = u[-6:-3] @ direction
    assert abs(tip - (bend + shear)) <= 1e-8 * (bend + shear)
    rot = u[-3:] @ (ez if plane == "local-y" else ey)
    rot_exact = P_FORCE * L**2 / (2 * E * I) * (1.0 if plane == "local-y" else -1.0)
    assert abs(rot - rot_exact) <= 1e-8 * abs(rot_exact)


# --------------------------------------------------------------------- (5) SS frequencies
SS_L, SS_N, SS_A, SS_IY, SS_IZ = 20.0, 20, 0.01, 1.0e-6, 2.0e-6   # radius of gyration ~1 cm


def _ss_frequencies(lumped: bool, plane: str, n_modes: int):
    """Simply supported beam along X, only the DOFs of one bending plane left free
    (vertical: uz, ry; lateral: uy, rz); uz/uy = 0 at both supports."""
    nodes, conn = _line_model((0, 0, 0), (1, 0, 0), SS_L, SS_N)
    K, M = beam_matrices(nodes[conn], (0.0, 0.0, 1.0), E, G, RHO, SS_A, SS_IY, SS_IZ, J,
                         lumped=lumped)
    n_dof = 6 * len(nodes)
    dofs = element_dofs(conn)
    Kg, Mg = assemble(dofs, K, n_dof).toarray(), assemble(dofs, M, n_dof).toarray()
    tr, rot = (2, 4) if plane == "vertical" else (1, 5)
    free = [6 * i + tr for i in range(1, SS_N)] + [6 * i + rot for i in range(SS_N + 1)]
    w2 = sla.eigh(Kg[np.ix_(free, free)], Mg[np.ix_(free, free)], eigvals_only=True,
                  subset_by_index=[0, n_modes - 1])
    I = SS_IY if plane == "vertical" else SS_IZ
    n = np.arange(1, n_modes + 1)
    exact = (n * np.pi / SS_L) ** 2 * np.sqrt(E * I / (RHO * SS_A)) / (2 * np.pi)
    return np.sqrt(w2) / (2 * np.pi), exact


@pytest.mark.parametrize("plane", ["vertical", "lateral"])
@pytest.mark.parametrize("lumped, n_modes, tol", [(False, 5, 1e-3), (True, 3, 1e-2),
                                                 (True, 5, 1e-3)],
                         ids=["consistent-5-0.1%", "lumped-3-1%", "lumped-5-0.1%"])
def test_simply_supported_bending_frequencies(lumped, n_modes, tol, plane):
    """20 elements vs (nπ/L)² √(EI/m) / 2π. The beam is slender (r/L = 5e-4 for the
    vertical plane), so the rotary-inertia shift of the exact frequency,
    ≈ ½ (nπ r / L)² ≤ 3e-5 for n = 5, is far below the tolerance."""
    f, exact = _ss_frequencies(lumped, plane, n_modes)
    rel = np.abs(f / exact - 1.0)
    assert np.all(rel <= tol), rel


# --------------------------------------------------------------------- (6) offsets
@pytest.mark.parametrize("seed", [None, 7])
@pytest.mark.parametrize("load", ["axial", "vertical"])
def test_eccentric_cantilever_offsets(load, seed):
    """Cantilever whose beam axis lies e below its nodes (offset (0,0,-e) at both ends of
    every element), root node clamped. Node load along X (axial) gives N = P and a
    constant moment P·e:  ux = PL/EA + e²PL/(EIy), uz = -ePL²/(2EIy), θy = ePL/(EIy).
    Node load along Z gives the ordinary cantilever at the beam axis plus the link
    kinematics: uz = PL³/(3EIy), θy = -PL²/(2EIy), ux = e θy.
    With a seed, the whole model (nodes, ref, offsets, load) is rotated rigidly."""
    L, n_el, e = 6.0, 4, 0.8
    Q = np.eye(3) if seed is None else Rotation.random(random_state=seed).as_matrix()
    nodes, conn = _line_model((0, 0, 0), (1, 0, 0), L, n_el)
    offset = np.array([0.0, 0.0, -e])
    K, _ = beam_matrices(nodes[conn] @ Q.T, Q @ [0.0, 0.0, 1.0], **_props(False),
                         offset_i=Q @ offset, offset_j=Q @ offset)
    force = np.array([P_FORCE, 0, 0]) if load == "axial" else np.array([0, 0, P_FORCE])
    u = _solve_cantilever(nodes @ Q.T, conn, K, np.concatenate([Q @ force, np.zeros(3)]))
    d, th = Q.T @ u[-6:-3], Q.T @ u[-3:]           # back to the unrotated axes
    if load == "axial":
        exp_d = np.array([P_FORCE * L / (E * A) + e**2 * P_FORCE * L / (E * IY), 0.0,
                          -e * P_FORCE * L**2 / (2 * E * IY)])
        exp_th = np.array([0.0, e * P_FORCE * L / (E * IY), 0.0])
    else:
        th_y = -P_FORCE * L**2 / (2 * E * IY)
        exp_d = np.array([e * th_y, 0.0, P_FORCE * L**3 / (3 * E * IY)])
        exp_th = np.array([0.0, th_y, 0.0])
    assert np.abs(d - exp_d).max() <= 1e-8 * np.abs(exp_d).max(), (d, exp_d)
    assert np.abs(th - exp_th).max() <= 1e-8 * np.abs(exp_th).max(), (th, exp_th)


@pytest.mark.parametrize("e", [0.8, 3.0, 40.0])
def test_offset_element_has_six_rigid_body_modes(e):
    """Offsets (0,0,-e) on a 1.5 m element: still exactly six zero-energy modes, and they
    are the rigid motions of the nodes. The non-zero spectrum spreads like e², so for the
    extreme e = 40 m (27 L) the 7th eigenvalue is ~6e-10 of the largest; there the
    six-zero test is the gap lam7 / lam6 > 1e6 instead of lam7 > 1e-6 max."""
    nodes = np.array([[[0.0, 0.0, 0.0], [1.5, 0.0, 0.0]]])
    off = np.array([[0.0, 0.0, -e]])
    K, M = beam_matrices(nodes, (0.0, 0.0, 1.0), **_props(True), offset_i=off, offset_j=off)
    lam = np.sort(np.abs(np.linalg.eigvalsh(K[0])))
    assert lam[5] < 1e-9 * lam[-1], lam[:7] / lam[-1]
    if e < 10.0:
        assert lam[6] > 1e-6 * lam[-1], lam[:7] / lam[-1]
    assert lam[6] > 1e6 * lam[5], lam[:7] / lam[-1]
    assert np.abs(K[0] @ _rigid_body_modes(nodes[0])).max() <= 1e-10 * np.abs(K[0]).max() * e
    np.linalg.cholesky(M[0])


# --------------------------------------------------------------------- formulation checks
def _timoshenko_shape_matrices(L, EI, GAs, rhoA, rhoI, n_gauss=6):
    """Independent construction of the x–y plane element (v, θz) from the exact static
    Timoshenko solution θ = a + b x + c x², γ = v' - θ = -2 c EI/(G As),
    v = d + (a - 2 c EI/GAs) x + b x²/2 + c x³/3, integrated with Gauss–Legendre."""
    g = EI / GAs if np.isfinite(GAs) else 0.0

    def rows(x):           # v, θ, θ', γ as linear maps of the coefficients (a, b, c, d)
        v = np.array([x, x**2 / 2, x**3 / 3 - 2 * g * x, 1.0])
        th = np.array([1.0, x, x**2, 0.0])
        dth = np.array([0.0, 1.0, 2 * x, 0.0])
        gam = np.array([0.0, 0.0, -2 * g, 0.0])
        return v, th, dth, gam

    v0, t0, _, _ = rows(0.0)
    vL, tL, _, _ = rows(L)
    C = np.array([v0, t0, vL, tL])                 # coefficients → (v1, θ1, v2, θ2)
    Cinv = np.linalg.inv(C)
    xg, wg = np.polynomial.legendre.leggauss(n_gauss)
    xg, wg = 0.5 * L * (xg + 1.0), 0.5 * L * wg
    K = np.zeros((4, 4))
    M = np.zeros((4, 4))
    for x, w in zip(xg, wg):
        v, th, dth, gam = (r @ Cinv for r in rows(x))
        K += w * (EI * np.outer(dth, dth) + (GAs * np.outer(gam, gam) if g else 0.0))
        M += w * (rhoA * np.outer(v, v) + rhoI * np.outer(th, th))
    return K, M


@pytest.mark.parametrize("shear_area", [None, np.inf, 0.05, 0.01, 0.002],
                         ids=["None", "inf", "phi-small", "phi-mid", "phi-large"])
def test_local_matrices_match_shape_function_quadrature(shear_area):
    """Consistent K and M (both planes) equal the quadrature of the exact Timoshenko
    shape functions; Euler–Bernoulli when the shear area is None/inf."""
    L = 1.3
    xyz = np.array([[[0.0, 0.0, 0.0], [L, 0.0, 0.0]]])       # local axes = global axes
    K, M = beam_matrices(xyz, (0.0, 0.0, 1.0), E, G, RHO, A, IY, IZ, J,
                         shear_area_y=shear_area, shear_area_z=shear_area)
    gas = np.inf if shear_area is None else G * shear_area
    s = np.array([1.0, -1.0, 1.0, -1.0])
    for idx, I, sign in (([1, 5, 7, 11], IZ, np.ones(4)), ([2, 4, 8, 10], IY, s)):
        Kq, Mq = _timoshenko_shape_matrices(L, E * I, gas, RHO * A, RHO * I)
        Kq, Mq = Kq * np.outer(sign, sign), Mq * np.outer(sign, sign)
        ix = np.ix_(idx, idx)
        assert np.abs(K[0][ix] - Kq).max() <= 1e-11 * np.abs(Kq).max()
        assert np.abs(M[0][ix] - Mq).max() <= 1e-11 * np.abs(Mq).max()
    if shear_area not in (None, np.inf):
        phi = 12 * E * IY / (G * shear_area * L**2)
        assert phi > 0.01                                      # the case exercises Φ
    # axial and torsion
    assert np.isclose(K[0][0, 0], E * A / L, rtol=1e-14) and np.isclose(K[0][0, 6], -E * A / L, rtol=1e-14)
    assert np.isclose(K[0][3, 3], G * J / L, rtol=1e-14) and np.isclose(K[0][3, 9], -G * J / L, rtol=1e-14)
    ip = RHO * (IY + IZ) * L
    assert np.isclose(M[0][3, 3], ip / 3, rtol=1e-14) and np.isclose(M[0][3, 9], ip / 6, rtol=1e-14)
    assert np.isclose(M[0][0, 0], RHO * A * L / 3, rtol=1e-14)


def test_local_axes_convention():
    xyz = np.array([[[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]], [[0.0, 0.0, 0.0], [0.0, 0.0, 2.0]]])
    R = beam_local_axes(xyz, np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]))
    assert np.abs(R[0] - np.eye(3)).max() <= 1e-15                 # girder: z up, y lateral
    # column along Z with ref = X: y = ref × x = -Y, z = x × y = +X (z points towards ref)
    assert np.abs(R[1] - np.array([[0, 0, 1], [0, -1, 0], [1, 0, 0]])).max() <= 1e-15
    assert np.abs(np.einsum("nij,nkj->nik", R, R) - np.eye(3)).max() <= 1e-15
    assert np.all(np.abs(np.linalg.det(R) - 1.0) <= 1e-15)


def test_group_equals_elements_one_by_one():
    """Vectorised group with mixed properties, shear areas (incl. None/inf) and offsets
    equals the elements computed one at a time."""
    rng = np.random.default_rng(11)
    n = 5
    xyz = rng.uniform(-3, 3, (n, 2, 3))
    ref = rng.standard_normal((n, 3))
    props = dict(E=rng.uniform(1e10, 3e11, n), G=rng.uniform(1e10, 1e11, n),
                 density=rng.uniform(1e3, 8e3, n), area=rng.uniform(0.01, 0.1, n),
                 Iy=rng.uniform(1e-5, 1e-3, n), Iz=rng.uniform(1e-5, 1e-3, n),
                 J=rng.uniform(1e-5, 1e-3, n))
    asy = np.array([0.01, None, 0.02, np.inf, 0.05], dtype=object)
    asz = np.array([np.inf, 0.03, None, 0.01, 0.04], dtype=object)
    oi, oj = rng.uniform(-1, 1, (n, 3)), rng.uniform(-1, 1, (n, 3))
    for lumped in (False, True):
        K, M = beam_matrices(xyz, ref, **props, shear_area_y=asy, shear_area_z=asz,
                             offset_i=oi, offset_j=oj, lumped=lumped)
        for e in range(n):
            one = {k: v[e:e + 1] for k, v in props.items()}
            Ke, Me = beam_matrices(xyz[e:e + 1], ref[e:e + 1], **one,
                                   shear_area_y=asy[e], shear_area_z=asz[e],
                                   offset_i=oi[e], offset_j=oj[e], lumped=lumped)
            assert np.abs(K[e] - Ke[0]).max() <= 1e-14 * np.abs(Ke).max()
            assert np.abs(M[e] - Me[0]).max() <= 1e-14 * np.abs(Me).max()


@pytest.mark.parametrize("shear_area", [None, np.inf], ids=["None", "inf"])
def test_rigid_shear_equals_euler_bernoulli(shear_area):
    K0, M0 = _element(False, True, False)
    K1, M1 = beam_matrices(SKEW_XYZ, SKEW_REF, E, G, RHO, A, IY, IZ, J,
                           shear_area_y=np.array([shear_area], dtype=object),
                           shear_area_z=shear_area, offset_i=SKEW_OFFSETS[0],
                           offset_j=SKEW_OFFSETS[1])
    assert np.abs(K1 - K0).max() <= 1e-15 * np.abs(K0).max()
    assert np.abs(M1 - M0).max() <= 1e-15 * np.abs(M0).max()


def test_errors_name_the_element():
    xyz = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [[0.0, 0.0, 0.0], [0.0, 0.0, 4.0]]])
    with pytest.raises(FEModelError, match="beam element 1: reference vector"):
        beam_local_axes(xyz, np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -2.0]]))
    with pytest.raises(ValueError, match="beam element 1"):
        beam_matrices(xyz, np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]), **_props(False))
    zero = xyz.copy()
    zero[0, 1] = zero[0, 0]
    with pytest.raises(FEModelError, match="beam element 0: zero length"):
        beam_matrices(zero, np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]), **_props(False))
    # an offset that brings the two ends together is also a zero-length beam
    with pytest.raises(FEModelError, match="beam element 0: zero length"):
        beam_matrices(xyz[:1], (0.0, 0.0, 1.0), **_props(False),
                      offset_i=(0.5, 0.0, 0.0), offset_j=(-0.5, 0.0, 0.0))
    with pytest.raises(FEModelError, match="shear_area_z"):
        beam_matrices(xyz[:1], (0.0, 0.0, 1.0), **_props(False) | {"shear_area_z": -1.0})
