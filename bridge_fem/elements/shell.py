r"""4-node flat shell element (24 DOF) for the concrete bridge deck.

The element is the superposition, in a local frame attached to the element's mid-plane,
of three uncoupled parts:

1. a **membrane** with bilinear displacements enriched by Wilson's incompatible modes in
   the corrected form that passes the patch test on distorted quads (QM6; Taylor,
   Beresford & Wilson, *Int. J. Numer. Meth. Eng.* 10 (1976) 1211-1219);
2. a **drilling rotation** stiffness of Hughes–Brezzi type (Hughes & Brezzi, *Comput.
   Methods Appl. Mech. Eng.* 72 (1989) 105-121; Ibrahimbegovic, Taylor & Wilson,
   *Int. J. Numer. Meth. Eng.* 30 (1990) 445-457): a penalty on the difference between the
   independently interpolated drilling rotation and the in-plane skew-symmetric
   displacement gradient;
3. **plate bending** with transverse shear by **MITC4** (Bathe & Dvorkin, "A four-node plate
   bending element based on Mindlin/Reissner plate theory and a mixed interpolation",
   *Int. J. Numer. Meth. Eng.* 21 (1985) 367-383; Dvorkin & Bathe, *Eng. Comput.* 1 (1984)
   77-88): assumed covariant transverse shear strains tied at the mid-edges, which removes
   shear locking in the thin limit.

Membrane and bending are uncoupled because the reference surface is the mid-plane of a flat
element. All integrals use 2x2 Gauss quadrature over the isoparametric square
:math:`\xi, \eta \in [-1, 1]`. SI units throughout: coordinates [m], thickness [m],
E [Pa], density [kg/m^3], pressure [Pa]; stiffness terms in N/m, N, N m (per rad) and mass
terms in kg, kg m, kg m^2.

Local frame
-----------
With nodes :math:`x_1..x_4` in counter-clockwise order, the normal is
:math:`n = (x_3 - x_1) \times (x_4 - x_2) / |\cdot|` (the normal of the mean plane; it is
+Z for a CCW element in the XY plane seen from above). The local axis :math:`e_1` is the
mean :math:`\xi` direction :math:`(x_2 + x_3 - x_1 - x_4)/2` projected onto the mean plane
and normalised; :math:`e_2 = n \times e_1`. The rotation ``R`` has rows
:math:`(e_1, e_2, n)`. Nodes are projected onto the mean plane through the centroid
:math:`c`: :math:`(x_i, y_i) = ((X_i - c) \cdot e_1, (X_i - c) \cdot e_2)`, and the warp
offsets :math:`h_i = (X_i - c) \cdot n` (zero for a planar element) are bridged by rigid
links from each node to its projection (MacNeal's warping correction): in local components
:math:`u_p = u - h \theta_y`, :math:`v_p = v + h \theta_x`. The links keep rigid-body
motions exact for slightly warped quads; strongly warped quads are outside the scope of a
flat element. The node-wise transformation is

.. math:: T_i = \begin{bmatrix} R & -[r_i]_\times R \\ 0 & R \end{bmatrix}, \quad
          r_i = (0, 0, -h_i),

and global matrices are :math:`T^T K_\ell T`, :math:`T^T M_\ell T`.

Membrane (QM6) and drilling
---------------------------
Local in-plane displacements and the drilling rotation :math:`\theta_z` (about :math:`n`)
are interpolated with the bilinear functions :math:`N_i`; the in-plane displacements are
enriched with :math:`P_1 = 1 - \xi^2`, :math:`P_2 = 1 - \eta^2` (four internal parameters
:math:`\alpha`). The Cartesian derivatives of :math:`P_k` are taken with the Jacobian at the
element centre :math:`J_0` and scaled by :math:`\det J_0 / \det J`, so that
:math:`\int B_\alpha \, dA = 0` and the constant-strain patch test is passed on any convex
quad. The membrane and drilling energy are

.. math:: \Pi = \tfrac12 \int_A t\, \varepsilon^T D_m \varepsilon \, dA
          + \tfrac12 \int_A \gamma\, t\, (\theta_z - \omega)^2 \, dA, \quad
          \omega = \tfrac12 (\partial_x v - \partial_y u),

with plane-stress :math:`D_m = E/(1-\nu^2) [[1, \nu, 0], [\nu, 1, 0], [0, 0, (1-\nu)/2]]`
and :math:`\gamma = ` :data:`DRILLING_PENALTY` :math:`\times G`. :math:`\omega` includes the
incompatible modes, so a pure in-plane bending field, which the modes represent exactly on
rectangular elements, carries no spurious drilling energy and the nodal drilling
rotations equal the exact in-plane rotation. The 16 x 16 matrix in
:math:`(u_i, v_i, \theta_{z,i}; \alpha)` is integrated with 2x2 points and the
:math:`\alpha` are condensed statically. The penalty term is integrated with the full 2x2
rule, so the four nodal drilling rotations are all tied to :math:`\omega` and a flat mesh
of these elements has no zero-energy drilling modes. In a rigid in-plane rotation
:math:`\theta_z = \omega` and the penalty vanishes; for the linear field of the membrane
patch test likewise. Hughes & Brezzi's recommended value is :math:`\gamma = G`; the default
factor 1 follows it. Its effect on in-plane accuracy is small: on Cook's skew membrane the
mid-edge deflection changes, relative to :math:`\gamma \to 0`, by -2.3 % on a 2x2 mesh and
by -0.03 % on 16x16 (23.875 against the converged 23.96).

Plate bending (MITC4)
---------------------
Reissner–Mindlin kinematics with local rotations :math:`\theta_x, \theta_y` (right-handed,
about :math:`e_1, e_2`): :math:`u = z\theta_y`, :math:`v = -z\theta_x`. Curvatures
:math:`\kappa = (\partial_x\theta_y, -\partial_y\theta_x, \partial_y\theta_y -
\partial_x\theta_x)` with :math:`D_b = E t^3 / (12 (1-\nu^2)) [[1,\nu,0],[\nu,1,0],
[0,0,(1-\nu)/2]]`. Transverse shear strains :math:`\gamma_{xz} = \partial_x w + \theta_y`,
:math:`\gamma_{yz} = \partial_y w - \theta_x` are NOT taken from the displacement
interpolation directly. Instead the covariant components
:math:`\gamma_{\xi} = \partial_\xi w + x_{,\xi}\theta_y - y_{,\xi}\theta_x` (and likewise
:math:`\gamma_{\eta}`) are evaluated at the mid-edge tying points
A = (0, 1), C = (0, -1) for :math:`\gamma_\xi` and D = (1, 0), B = (-1, 0) for
:math:`\gamma_\eta` and interpolated as

.. math:: \gamma_\xi = \tfrac12(1+\eta)\gamma_\xi^A + \tfrac12(1-\eta)\gamma_\xi^C, \quad
          \gamma_\eta = \tfrac12(1+\xi)\gamma_\eta^D + \tfrac12(1-\xi)\gamma_\eta^B,

then transformed to Cartesian components by :math:`(\gamma_{xz}, \gamma_{yz})^T =
J^{-1}(\gamma_\xi, \gamma_\eta)^T` with :math:`J = [[x_{,\xi}, y_{,\xi}], [x_{,\eta},
y_{,\eta}]]`. Shear rigidity :math:`D_s = k G t\, I_2` with :math:`k = 5/6`
(:data:`SHEAR_CORRECTION`). A constant-moment state with zero shear is represented exactly
on distorted quads (the tied shear of a quadratic :math:`w` with consistent linear
rotations is exactly zero), so the bending patch test is passed; there is no shear locking
for :math:`L/t \to \infty`.

Mass
----
Consistent: translational :math:`\rho t \int N^T N\, dA` for each of :math:`u, v, w`;
rotary inertia :math:`\rho t^3/12 \int N^T N\, dA` for :math:`\theta_x, \theta_y`
(Mindlin rotary inertia) and, as a small fictitious value that keeps the mass matrix
positive definite, the same :math:`\rho t^3 / 12` for the drilling rotation
:math:`\theta_z` (the true drilling inertia of the plate is already carried by the
translational mass). The rotary inertia is therefore isotropic and the mass matrix does not
depend on the in-plane orientation of the local frame.

Input checks
------------
Bad shapes, non-positive thickness or E, nu outside (-1, 0.5), negative density and
degenerate, crossed, non-convex or clockwise (about the diagonal normal) quads raise
:class:`bridge_fem.errors.FEModelError`. Since :math:`\det J` of a bilinear quad is linear in
:math:`\xi, \eta`, positivity is checked at the four corners.

Pressure load
-------------
A uniform pressure :math:`p` along :math:`+n` gives local transverse nodal forces
:math:`f_{w,i} = p \int N_i \, dA` and no nodal moments (w and the rotations are
interpolated independently), returned in global axes as :math:`T^T f_\ell`.

Verification
------------
``tests/bridge_fem/test_shell.py``: rigid-body modes and rotation invariance of single elements
(planar, skewed, slightly warped), constant-stress membrane and constant-curvature bending
patch tests on distorted patches, simply supported and clamped square plates (static and
first frequency) against Kirchhoff closed forms, a/t = 1000 without shear locking,
distorted meshes, Cook's membrane, and a free deck without zero-energy drilling modes.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from bridge_fem.errors import FEModelError

#: Drilling penalty factor: gamma = DRILLING_PENALTY * G (Hughes & Brezzi 1989, gamma = G).
DRILLING_PENALTY = 1.0
#: Transverse shear correction factor k of the Reissner–Mindlin plate.
SHEAR_CORRECTION = 5.0 / 6.0

# Isoparametric node coordinates (CCW) and 2x2 Gauss rule (weights 1).
_XI = np.array([-1.0, 1.0, 1.0, -1.0])
_ETA = np.array([-1.0, -1.0, 1.0, 1.0])
_G = 1.0 / np.sqrt(3.0)
_GAUSS = [(-_G, -_G), (_G, -_G), (_G, _G), (-_G, _G)]

# Positions of the local DOF groups inside the node-wise 24-vector (u, v, w, rx, ry, rz).
_MEM = np.array([[6 * i, 6 * i + 1, 6 * i + 5] for i in range(4)]).ravel()  # u, v, θz
_BEN = np.array([[6 * i + 2, 6 * i + 3, 6 * i + 4] for i in range(4)]).ravel()  # w, θx, θy


def _shape(xi: float, eta: float):
    """Bilinear shape functions and their (ξ, η) derivatives, arrays of length 4."""
    n = 0.25 * (1.0 + _XI * xi) * (1.0 + _ETA * eta)
    dxi = 0.25 * _XI * (1.0 + _ETA * eta)
    deta = 0.25 * _ETA * (1.0 + _XI * xi)
    return n, dxi, deta


def _jacobian(xy: np.ndarray, xi: float, eta: float):
    """N, J (n_el, 2, 2), det J, J^-1 and Cartesian derivatives dN (n_el, 2, 4)."""
    n, dxi, deta = _shape(xi, eta)
    dnat = np.stack([dxi, deta])  # (2, 4)
    jac = np.einsum("ak,ekb->eab", dnat, xy)  # rows: d/dξ, d/dη; cols: x, y
    det = jac[:, 0, 0] * jac[:, 1, 1] - jac[:, 0, 1] * jac[:, 1, 0]
    inv = np.empty_like(jac)
    inv[:, 0, 0] = jac[:, 1, 1] / det
    inv[:, 1, 1] = jac[:, 0, 0] / det
    inv[:, 0, 1] = -jac[:, 0, 1] / det
    inv[:, 1, 0] = -jac[:, 1, 0] / det
    dcart = np.einsum("eab,bk->eak", inv, dnat)  # (n_el, 2, 4): d/dx, d/dy
    return n, jac, det, inv, dcart


def _geometry(xyz):
    """Validate ``xyz`` and return (R, local xy (n_el, 4, 2), warp offsets h (n_el, 4))."""
    xyz = np.asarray(xyz, dtype=float)
    if xyz.ndim != 3 or xyz.shape[1:] != (4, 3):
        raise FEModelError(f"shell xyz must have shape (n_el, 4, 3), got {xyz.shape}")
    normal = np.cross(xyz[:, 2] - xyz[:, 0], xyz[:, 3] - xyz[:, 1])
    norm = np.linalg.norm(normal, axis=1)
    scale = np.max(np.linalg.norm(xyz - xyz.mean(axis=1, keepdims=True), axis=2), axis=1)
    bad = np.flatnonzero(~(norm > 1e-12 * scale**2))
    if bad.size:
        raise FEModelError(f"shell element {bad[0]} is degenerate (zero area)")
    normal /= norm[:, None]
    g1 = 0.5 * (xyz[:, 1] + xyz[:, 2] - xyz[:, 0] - xyz[:, 3])
    g1 -= np.einsum("ek,ek->e", g1, normal)[:, None] * normal
    g1 /= np.linalg.norm(g1, axis=1)[:, None]
    e2 = np.cross(normal, g1)
    rot = np.stack([g1, e2, normal], axis=1)  # rows e1, e2, n
    local = np.einsum("eab,enb->ena", rot, xyz - xyz.mean(axis=1, keepdims=True))
    xy = local[:, :, :2]
    # det J of a bilinear quad is linear in ξ and η, so det J > 0 at the four corners means
    # det J > 0 everywhere: the projected quad is strictly convex and counter-clockwise
    # about n. The corner value is a quarter of the cross product of the two edges there.
    edge = np.roll(xy, -1, axis=1) - xy                    # edge k: node k -> node k+1
    prev = xy - np.roll(xy, 1, axis=1)                     # edge into node k
    corner = prev[:, :, 0] * edge[:, :, 1] - prev[:, :, 1] * edge[:, :, 0]
    bad = np.flatnonzero(~np.all(corner > 1e-10 * norm[:, None], axis=1))
    if bad.size:
        raise FEModelError(
            f"shell element {bad[0]} is degenerate, non-convex or not counter-clockwise "
            "(det J <= 0 at a corner)")
    return rot, xy, local[:, :, 2]


def _node_transformation(rot: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Node-wise global-to-local transformations T_i (n_el, 4, 6, 6), warp links included."""
    n_el = rot.shape[0]
    t = np.zeros((n_el, 4, 6, 6))
    t[:, :, :3, :3] = rot[:, None]
    t[:, :, 3:, 3:] = rot[:, None]
    # -[r]x R with r = (0, 0, -h) and [r]x = [[0, h, 0], [-h, 0, 0], [0, 0, 0]]
    t[:, :, 0, 3:] = -h[:, :, None] * rot[:, None, 1, :]
    t[:, :, 1, 3:] = h[:, :, None] * rot[:, None, 0, :]
    return t


def _to_global(a: np.ndarray, tn: np.ndarray) -> np.ndarray:
    """T^T A T for local element matrices a (n_el, 24, 24), block by block (6 x 6)."""
    n_el = a.shape[0]
    blocks = a.reshape(n_el, 4, 6, 4, 6).transpose(0, 1, 3, 2, 4)  # (e, a, b, 6, 6)
    out = np.swapaxes(tn, -1, -2)[:, :, None] @ blocks @ tn[:, None, :]
    return out.transpose(0, 1, 3, 2, 4).reshape(n_el, 24, 24)


def _props(n_el: int, **values):
    out = []
    for name, value in values.items():
        arr = np.asarray(value, dtype=float)
        try:
            arr = np.broadcast_to(arr, (n_el,))
        except ValueError:
            raise FEModelError(
                f"shell {name} must broadcast to ({n_el},), got shape {arr.shape}") from None
        out.append(arr)
    return out


def shell_local_axes(xyz: ArrayLike) -> np.ndarray:
    """Rotation matrices (n_el, 3, 3) whose ROWS are the local e1, e2, n unit vectors.

    See the module docstring for the construction (mean-plane normal from the diagonals,
    e1 along the mean ξ direction).
    """
    return _geometry(xyz)[0]


def _membrane_drilling(xy, det0_inv0, t, e, nu, gamma):
    """Condensed QM6 membrane + Hughes–Brezzi drilling matrix (n_el, 12, 12).

    DOF order per node: (u, v, θz) in local axes.
    """
    n_el = xy.shape[0]
    det0, inv0 = det0_inv0
    c = e / (1.0 - nu**2)
    dm = np.zeros((n_el, 3, 3))
    dm[:, 0, 0] = dm[:, 1, 1] = c
    dm[:, 0, 1] = dm[:, 1, 0] = c * nu
    dm[:, 2, 2] = c * 0.5 * (1.0 - nu)
    k = np.zeros((n_el, 16, 16))
    for xi, eta in _GAUSS:
        n, _, det, _, d = _jacobian(xy, xi, eta)
        # incompatible modes P1 = 1 - ξ², P2 = 1 - η², derivatives with J0, scaled
        dp_nat = np.array([[-2.0 * xi, 0.0], [0.0, -2.0 * eta]])  # rows ξ, η; cols P1, P2
        dp = np.einsum("eab,bk->eak", inv0, dp_nat) * (det0 / det)[:, None, None]
        b = np.zeros((n_el, 3, 16))
        bd = np.zeros((n_el, 16))
        b[:, 0, 0:12:3] = d[:, 0]
        b[:, 1, 1:12:3] = d[:, 1]
        b[:, 2, 0:12:3] = d[:, 1]
        b[:, 2, 1:12:3] = d[:, 0]
        b[:, 0, 12:14] = dp[:, 0]      # α1, α2 act on u
        b[:, 1, 14:16] = dp[:, 1]      # α3, α4 act on v
        b[:, 2, 12:14] = dp[:, 1]
        b[:, 2, 14:16] = dp[:, 0]
        # θz − ω with ω = (∂v/∂x − ∂u/∂y)/2
        bd[:, 0:12:3] = 0.5 * d[:, 1]
        bd[:, 1:12:3] = -0.5 * d[:, 0]
        bd[:, 2:12:3] = n
        bd[:, 12:14] = 0.5 * dp[:, 1]
        bd[:, 14:16] = -0.5 * dp[:, 0]
        w = (t * det)[:, None, None]
        k += w * (np.swapaxes(b, 1, 2) @ (dm @ b))
        k += (w * gamma[:, None, None]) * (bd[:, :, None] * bd[:, None, :])
    kcc, kci, kii = k[:, :12, :12], k[:, :12, 12:], k[:, 12:, 12:]
    kc = kcc - kci @ np.linalg.solve(kii, np.swapaxes(kci, 1, 2))
    return 0.5 * (kc + np.swapaxes(kc, 1, 2))


def _covariant_shear_row(xy, xi, eta, which):
    """Row (n_el, 12) of the covariant shear γ_ξ (which=0) or γ_η (which=1) at (ξ, η).

    DOF order per node: (w, θx, θy) in local axes. γ_a = ∂w/∂a + x_,a θy − y_,a θx.
    """
    n, dxi, deta = _shape(xi, eta)
    dn = dxi if which == 0 else deta
    xa = dn @ xy[:, :, 0].T  # (n_el,)
    ya = dn @ xy[:, :, 1].T
    row = np.zeros((xy.shape[0], 12))
    row[:, 0::3] = dn
    row[:, 1::3] = -ya[:, None] * n
    row[:, 2::3] = xa[:, None] * n
    return row


def _bending_shear(xy, t, e, nu, g):
    """MITC4 plate bending + assumed transverse shear matrix (n_el, 12, 12).

    DOF order per node: (w, θx, θy) in local axes.
    """
    n_el = xy.shape[0]
    c = e * t**3 / (12.0 * (1.0 - nu**2))
    db = np.zeros((n_el, 3, 3))
    db[:, 0, 0] = db[:, 1, 1] = c
    db[:, 0, 1] = db[:, 1, 0] = c * nu
    db[:, 2, 2] = c * 0.5 * (1.0 - nu)
    ds = SHEAR_CORRECTION * g * t
    g_a = _covariant_shear_row(xy, 0.0, 1.0, 0)
    g_c = _covariant_shear_row(xy, 0.0, -1.0, 0)
    g_d = _covariant_shear_row(xy, 1.0, 0.0, 1)
    g_b = _covariant_shear_row(xy, -1.0, 0.0, 1)
    k = np.zeros((n_el, 12, 12))
    for xi, eta in _GAUSS:
        _, _, det, inv, d = _jacobian(xy, xi, eta)
        bb = np.zeros((n_el, 3, 12))
        bb[:, 0, 2::3] = d[:, 0]     # κx = ∂θy/∂x
        bb[:, 1, 1::3] = -d[:, 1]    # κy = −∂θx/∂y
        bb[:, 2, 2::3] = d[:, 1]     # κxy = ∂θy/∂y − ∂θx/∂x
        bb[:, 2, 1::3] = -d[:, 0]
        cov = np.stack([0.5 * (1 + eta) * g_a + 0.5 * (1 - eta) * g_c,
                        0.5 * (1 + xi) * g_d + 0.5 * (1 - xi) * g_b], axis=1)
        bs = np.einsum("eab,ebj->eaj", inv, cov)  # (γxz, γyz)
        k += det[:, None, None] * (np.swapaxes(bb, 1, 2) @ (db @ bb))
        k += (det * ds)[:, None, None] * (np.swapaxes(bs, 1, 2) @ bs)
    return 0.5 * (k + np.swapaxes(k, 1, 2))


def shell_matrices(xyz: ArrayLike, thickness: ArrayLike, E: ArrayLike, nu: ArrayLike,
                   density: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Global stiffness and consistent mass matrices of 4-node flat shells.

    Parameters
    ----------
    xyz : (n_el, 4, 3) float array
        Node coordinates [m] in global axes, counter-clockwise about the element normal.
        Elements should be planar or slightly warped (see the module docstring).
    thickness : (n_el,) array or scalar
        Shell thickness t [m].
    E : (n_el,) array or scalar
        Young's modulus [Pa].
    nu : (n_el,) array or scalar
        Poisson's ratio [-].
    density : (n_el,) array or scalar
        Mass density [kg/m^3].

    Returns
    -------
    K, M : (n_el, 24, 24) float arrays
        Stiffness and consistent mass in global axes, DOFs node-wise
        (ux, uy, uz, rx, ry, rz), ready for :func:`bridge_fem.assembly.assemble`.

    Raises
    ------
    bridge_fem.errors.FEModelError
        Bad array shapes, non-positive thickness or E, nu outside (-1, 0.5), negative
        density, a degenerate element or a non-convex / mis-ordered quad (det J <= 0).
    """
    rot, xy, h = _geometry(xyz)
    n_el = xy.shape[0]
    t, e, pr, rho = _props(n_el, thickness=thickness, E=E, nu=nu, density=density)
    checks = (("thickness", t, t > 0.0, "> 0"), ("E", e, e > 0.0, "> 0"),
              ("nu", pr, (pr > -1.0) & (pr < 0.5), "in (-1, 0.5)"),
              ("density", rho, rho >= 0.0, ">= 0"))
    for name, arr, ok, rule in checks:
        if not np.all(ok):
            el = int(np.flatnonzero(~ok)[0])
            raise FEModelError(f"shell {name} must be {rule}, got {arr[el]!r} (element {el})")

    _, _, det0, inv0, _ = _jacobian(xy, 0.0, 0.0)
    dets = np.stack([_jacobian(xy, xi, eta)[2] for xi, eta in _GAUSS], axis=1)

    g = e / (2.0 * (1.0 + pr))
    kl = np.zeros((n_el, 24, 24))
    kl[:, _MEM[:, None], _MEM[None, :]] = _membrane_drilling(
        xy, (det0, inv0), t, e, pr, DRILLING_PENALTY * g)
    kl[:, _BEN[:, None], _BEN[None, :]] = _bending_shear(xy, t, e, pr, g)

    # consistent mass: ρ t ∫NᵀN dA for translations, ρ t³/12 ∫NᵀN dA for all rotations
    nn = np.zeros((n_el, 4, 4))
    for q, (xi, eta) in enumerate(_GAUSS):
        n = _shape(xi, eta)[0]
        nn += dets[:, q, None, None] * np.outer(n, n)
    ml = np.zeros((n_el, 24, 24))
    mt = (rho * t)[:, None, None] * nn
    mr = (rho * t**3 / 12.0)[:, None, None] * nn
    for a in range(3):
        ml[:, a::6, a::6] = mt
        ml[:, 3 + a::6, 3 + a::6] = mr

    tn = _node_transformation(rot, h)
    k = _to_global(kl, tn)
    m = _to_global(ml, tn)
    return 0.5 * (k + np.swapaxes(k, 1, 2)), 0.5 * (m + np.swapaxes(m, 1, 2))


def shell_pressure_load(xyz: ArrayLike, pressure: ArrayLike) -> np.ndarray:
    """Consistent nodal load of a uniform pressure along the element normal.

    Parameters
    ----------
    xyz : (n_el, 4, 3) float array
        Node coordinates [m], counter-clockwise; the normal is the direction of
        (x3 - x1) x (x4 - x2) (+Z for a CCW element in the XY plane seen from above).
    pressure : (n_el,) array or scalar
        Pressure [Pa], positive along the normal.

    Returns
    -------
    (n_el, 24) float array
        Nodal forces [N] (and zero moments) in global axes, DOFs node-wise
        (ux, uy, uz, rx, ry, rz), ready for :func:`bridge_fem.assembly.assemble_vector`.
    """
    rot, xy, h = _geometry(xyz)
    n_el = xy.shape[0]
    (p,) = _props(n_el, pressure=pressure)
    fl = np.zeros((n_el, 24))
    for xi, eta in _GAUSS:
        n, _, det, _, _ = _jacobian(xy, xi, eta)
        fl[:, 2::6] += (p * det)[:, None] * n[None, :]
    tn = _node_transformation(rot, h)
    return np.einsum("enji,enj->eni", tn, fl.reshape(n_el, 4, 6)).reshape(n_el, 24)
