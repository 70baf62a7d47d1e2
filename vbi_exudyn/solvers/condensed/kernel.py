r"""The condensed solver's time loop for runs of ordinary steps, compiled (numba).

:meth:`CondensedSolver.step <vbi_exudyn.solvers.condensed.solver.CondensedSolver.step>`
is the reference: readable, general, one numpy operation after another. Each of its
steps costs about a hundred small numpy calls, and at the sizes of a train on a bridge
(tens of contact rows, about a hundred modes) their overhead costs more than the
arithmetic. :func:`run_steps` does the same arithmetic for a run of consecutive steps in
one compiled call, for the common case:

* the modal bridge (``A_B``, ``C_B``, ``K_B`` diagonal), no external bridge load;
* vehicles with constraint rows, a constant vehicle load (gravity), no Baumgarte terms
  (``c0 = 1``);
* steps where no contact enters or leaves the bridge (the events stay with the
  reference step: they re-seat, recompute the accelerations and log);
* constraint projection every step or never.

Everything else (the full FE bridge, wind on the vehicles or the bridge, moving loads,
Baumgarte, the event steps) runs through the reference step. The equations, the order of
the operations and the names follow the reference step and the solver module docstring:
predictors, the vehicle maps ``G z + G_F F`` and ``H λ``, the constraint row with ``B̂``,
the contact system on the contiguous range of coupled vehicles (LU, LAPACK through
``numpy.linalg.solve``), then the re-seat with the Cholesky factor of ``Wᵀ A⁻¹ W``
(triangular solves written out). The results agree with the reference step to round-off
(tests/solvers/test_condensed_kernel.py: within 1e-11 of each history's peak, on a beam
and on the ten-vehicle arch).

:func:`rail_block_product` and :func:`sparse_rows_product` are the products of the
full-FE bridge's ordinary steps with the sparse contact rows (``B H`` on the rail DOFs,
``B Tᵀ``), the sparse products of ``FEBridgeOperator.schur`` written out.

The functions are compiled on first use and cached on disk (numba's ``cache=True``, next
to this file, or numba's user-wide cache folder where that is not writable); later
processes load them in well under a second, during the solver's set-up.
"""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["run_steps", "rail_rows", "rail_block_product", "sparse_rows_product"]


@njit(cache=True)
def rail_rows(x: np.ndarray, component: np.ndarray, w_left: np.ndarray,
              w_right: np.ndarray, nodes_left: np.ndarray, coefficients_left: np.ndarray,
              nodes_right: np.ndarray, coefficients_right: np.ndarray) -> np.ndarray:
    """The rail rows (value, slope, curvature) of contact rows without a transition window.

    The reference is :meth:`ContactLayout.rows_on_bridge
    <vbi_exudyn.track.layout.ContactLayout.rows_on_bridge>` (its inputs come from
    :meth:`~vbi_exudyn.track.layout.ContactLayout.pairs_on_bridge`): row r is
    ``w_left[r] R_L(x_r) + w_right[r] R_R(x_r)`` of its component, R the cubic of the
    table segment holding x (:class:`bridge_fem.track.ModalRailTable`, Horner's scheme;
    a position on a segment's end node belongs to the segment to its right, zero off the
    table).

    Returns
    -------
    (3, n_rows, n_cols) array
    """
    n_cols = coefficients_left.shape[2] // 2
    out = np.zeros((3, x.size, n_cols))
    for r in range(x.size):
        for side in range(2):
            w = w_left[r] if side == 0 else w_right[r]
            nodes = nodes_left if side == 0 else nodes_right
            C = coefficients_left if side == 0 else coefficients_right
            xr = x[r]
            if w == 0.0 or xr < nodes[0] or xr > nodes[-1]:
                continue
            seg = np.searchsorted(nodes[1:-1], xr, side="right")
            t = xr - nodes[seg]
            first = component[r] * n_cols
            for j in range(n_cols):
                a0, a1 = C[seg, 0, first + j], C[seg, 1, first + j]
                a2, a3 = C[seg, 2, first + j], C[seg, 3, first + j]
                out[0, r, j] += w * (((a3 * t + a2) * t + a1) * t + a0)
                out[1, r, j] += w * ((3.0 * a3 * t + 2.0 * a2) * t + a1)
                out[2, r, j] += w * (6.0 * a3 * t + 2.0 * a2)
    return out


@njit(cache=True)
def rail_block_product(B: np.ndarray, rail: np.ndarray, H: np.ndarray) -> np.ndarray:
    """``B H[rail, :]`` for rows B over the rail DOFs ``rail``, without copying H.

    The full-FE bridge's block ``H = Eᵀ A_B⁻¹ E`` on the rail DOFs
    (:class:`~vbi_exudyn.solvers.condensed.bridge.FEBridgeOperator`) times the current
    contact rows, which are sparse (a few dozen rail DOFs each): only the nonzero
    entries of B are multiplied, in the order of the DOFs (as the sparse product of the
    reference ``FEBridgeOperator._h_rows_t``); each row of H is read once.

    Parameters
    ----------
    B : (n_rows, n_used) array
        Rows over the DOFs ``rail`` (restricted rail rows, any unit).
    rail : (n_used,) int array
        Indices into the rail-DOF set.
    H : (n_rail, n_rail) array
        The block of ``A_B⁻¹`` on the rail DOFs.

    Returns
    -------
    (n_rows, n_rail) array
        ``B H[rail, :]`` (units of B times those of H).
    """
    n_rows, n_used = B.shape
    n_rail = H.shape[1]
    out = np.zeros((n_rows, n_rail))
    for k in range(n_used):
        r = rail[k]
        for i in range(n_rows):
            b = B[i, k]
            if b != 0.0:
                for j in range(n_rail):
                    out[i, j] += b * H[r, j]
    return out


def sparse_rows_product(B: np.ndarray, T: np.ndarray) -> np.ndarray:
    """``B Tᵀ`` for rows B with few nonzeros (the contact rows on the rail DOFs): only
    the nonzero entries of each row of B are multiplied (:func:`rail_block_product` with
    every column of B and ``H = Tᵀ``).

    Parameters
    ----------
    B : (n_rows, n_used) array
        Sparse rows (stored dense).
    T : (m, n_used) array
        Dense rows.

    Returns
    -------
    (n_rows, m) array
    """
    return rail_block_product(np.ascontiguousarray(B, dtype=float),
                              np.arange(B.shape[1], dtype=np.int64),
                              np.ascontiguousarray(T.T, dtype=float))


@njit(cache=True)
def _cholesky_solve(L: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with ``L Lᵀ x = b`` (L lower triangular)."""
    n = b.size
    y = np.empty(n)
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= L[i, j] * y[j]
        y[i] = s / L[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        s = y[i]
        for j in range(i + 1, n):
            s -= L[j, i] * x[j]
        x[i] = s / L[i, i]
    return x


@njit(cache=True)
def _per_vehicle(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """(nv, p, q) applied to (nv, q) -> (nv, p)."""
    out = np.empty((A.shape[0], A.shape[1]))
    for j in range(A.shape[0]):
        out[j] = A[j] @ x[j]
    return out


@njit(cache=True)
def _coupled_matrix(SV: np.ndarray, idx: np.ndarray, block: np.ndarray,
                    ncv: int) -> tuple[np.ndarray, int, int]:
    """``S_V`` on the coupled range of rows plus the bridge block on the rows ``idx``."""
    first = (idx[0] // ncv) * ncv
    last = (idx[-1] // ncv + 1) * ncv
    S = SV[first:last, first:last].copy()
    for a in range(idx.size):
        for b in range(idx.size):
            S[idx[a] - first, idx[b] - first] += block[a, b]
    return S, first, last


@njit(cache=True)
def _uncoupled(SVb_inv: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    nv, ncv = SVb_inv.shape[0], SVb_inv.shape[1]
    return _per_vehicle(SVb_inv, rhs.reshape(nv, ncv)).ravel()


@njit(cache=True)
def _reseat(SVb_inv: np.ndarray, L: np.ndarray, first: int, last: int,
            residual: np.ndarray, P: np.ndarray, idx: np.ndarray, B0: np.ndarray,
            d: np.ndarray, z: np.ndarray, zB: np.ndarray) -> None:
    """One half of the re-seat (positions or velocities), in place: the multipliers of
    ``−residual`` (``S_V⁻¹`` per uncoupled vehicle, the Cholesky factor L on the coupled
    range first:last), applied to the vehicle coordinates z through P and to the modal
    coordinates zB through ``−d B_0ᵀ``."""
    nv, ncv = SVb_inv.shape[0], SVb_inv.shape[1]
    m = _uncoupled(SVb_inv, -residual)
    if idx.size:
        m[first:last] = _cholesky_solve(L, -residual[first:last])
        zB -= d * (B0.T @ m[idx])
    z += _per_vehicle(P, m.reshape(nv, ncv))


@njit(cache=True)
def _residuals(Wt: np.ndarray, u: np.ndarray, v: np.ndarray, uB: np.ndarray,
               vB: np.ndarray, r_rate: np.ndarray, idx: np.ndarray, B0: np.ndarray,
               B1: np.ndarray, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity residuals g, ġ (reference: ``CondensedSolver.residuals``)."""
    g = _per_vehicle(Wt, u).ravel() - r_rate[0]
    gd = _per_vehicle(Wt, v).ravel() - r_rate[1]
    if idx.size:
        b0u, b0v, b1u = B0 @ uB, B0 @ vB, B1 @ uB
        for a in range(idx.size):
            g[idx[a]] -= b0u[a]
            gd[idx[a]] -= b0v[a] + speed * b1u[a]
    return g, gd


@njit(cache=True)
def run_steps(first_step: int, last_step: int, block_start: int,
              zV: np.ndarray, zB: np.ndarray,
              G: np.ndarray, g_force: np.ndarray, H: np.ndarray, P: np.ndarray,
              Wt: np.ndarray, SVb_inv: np.ndarray, SV: np.ndarray,
              c: np.ndarray, k: np.ndarray, d: np.ndarray,
              h: float, beta: float, gamma: float, speed: float, project: bool,
              irr_acc: np.ndarray, irr_rate: np.ndarray,
              B: np.ndarray, Bhat: np.ndarray, offsets: np.ndarray, r_idx: np.ndarray,
              point_rows: np.ndarray,
              q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, bd: np.ndarray,
              ba: np.ndarray, uv: np.ndarray, av: np.ndarray, lam_out: np.ndarray,
              drift: np.ndarray, corrections: np.ndarray, done: np.ndarray) -> int:
    """Steps ``first_step`` -> ``first_step + 1`` ... -> ``last_step``, in place.

    Parameters
    ----------
    zV : (nv, 3 nd) array
        Vehicle state ``[u, u̇, ü]`` of each vehicle at ``first_step``; updated.
    zB : (3, m) array
        Modal bridge state ``q, q̇, q̈``; updated.
    G, g_force, H, P, Wt, SVb_inv, SV
        The solver's vehicle maps (``CondensedSolver._vehicle_step_maps``), ``G_F F``
        for the constant vehicle load, ``A_V⁻¹ W_V``, ``W_Vᵀ``, the inverse blocks of
        ``S_V`` and ``S_V`` itself (block diagonal, dense).
    c, k, d : (m,) arrays
        ``2 ζ ω``, ``ω²`` and ``1 / (1 + γ h c + β h² k)`` of the modes.
    project : bool
        Re-seat on the position and velocity constraints after every step.
    irr_acc, irr_rate
        ``v² r''`` (n_t, n_c) and ``(r, v r')`` (n_t, 2, n_c) of the solver.
    B, Bhat, offsets, r_idx
        The rows of the current block of steps (``_RowBlocks``; step n has the pairs
        ``offsets[n - block_start]:offsets[n - block_start + 1]``).
    point_rows : (n_o, m) array
        Output rows per modal coordinate.
    q, qd, qdd, bd, ba, uv, av, lam_out, drift
        The run's output arrays, written at each step reached.
    corrections : (n_t, 2) array
        Largest position and velocity correction of each step's re-seat.
    done : (1,) int array
        The last step written (read by the caller if a step raises).

    Returns
    -------
    int
        Factorisations done (one LU per step with rows on the bridge, one Cholesky per
        re-seat with rows on the bridge).
    """
    nv, three_nd = zV.shape
    nd = three_nd // 3
    ncv = SVb_inv.shape[1]
    hh = h * h
    k1, k2 = (0.5 - beta) * hh, (1.0 - gamma) * h
    bh2, gh = beta * hh, gamma * h
    factorisations = 0
    for n in range(first_step, last_step):
        lo, hi = offsets[n + 1 - block_start], offsets[n + 2 - block_start]
        idx = r_idx[lo:hi]
        B0, B1, B2 = B[0, lo:hi], B[1, lo:hi], B[2, lo:hi]
        # bridge predictors and the free bridge acceleration A_B⁻¹ R_B
        uBp = zB[0] + h * zB[1] + k1 * zB[2]
        vBp = zB[1] + k2 * zB[2]
        y = d * (-(c * vBp) - k * uBp)
        # the vehicle maps: the state without contact forces and W_Vᵀ A_V⁻¹ R_V
        out = _per_vehicle(G, zV) + g_force
        rhs = irr_acc[n + 1] - out[:, three_nd:three_nd + ncv].copy().ravel()
        lam = _uncoupled(SVb_inv, rhs)
        if idx.size:
            extra = 2.0 * speed * (B1 @ vBp) + speed * speed * (B2 @ uBp) + Bhat[lo:hi] @ y
            for a in range(idx.size):
                rhs[idx[a]] += extra[a]
            S, first, last = _coupled_matrix(SV, idx, (Bhat[lo:hi] * d) @ B0.T, ncv)
            lam[first:last] = np.linalg.solve(S, rhs[first:last])
            factorisations += 1
        zV_new = out[:, :three_nd] + _per_vehicle(H, lam.reshape(nv, ncv))
        aB = y.copy()
        if idx.size:
            aB -= d * (B0.T @ lam[idx])
        uB = uBp + bh2 * aB
        vB = vBp + gh * aB
        u = zV_new[:, :nd].copy()
        v = zV_new[:, nd:2 * nd].copy()
        first, last, L = 0, 0, np.empty((0, 0))
        if project:
            g = _per_vehicle(Wt, u).ravel() - irr_rate[n + 1, 0]
            if idx.size:
                b0u = B0 @ uB
                for a in range(idx.size):
                    g[idx[a]] -= b0u[a]
                Sp, first, last = _coupled_matrix(SV, idx, (B0 * d) @ B0.T, ncv)
                L = np.linalg.cholesky(Sp)
                factorisations += 1
            _reseat(SVb_inv, L, first, last, g, P, idx, B0, d, u, uB)     # positions
            g_after, gd = _residuals(Wt, u, v, uB, vB, irr_rate[n + 1], idx, B0, B1,
                                     speed)
            _reseat(SVb_inv, L, first, last, gd, P, idx, B0, d, v, vB)    # velocities
            corrections[n + 1, 0] = np.max(np.abs(g))
            corrections[n + 1, 1] = np.max(np.abs(gd))
        else:
            g_after, _ = _residuals(Wt, u, v, uB, vB, irr_rate[n + 1], idx, B0, B1, speed)
        zV[:, :nd] = u
        zV[:, nd:2 * nd] = v
        zV[:, 2 * nd:] = zV_new[:, 2 * nd:]
        zB[0], zB[1], zB[2] = uB, vB, aB
        # the outputs of step n + 1 (reference: CondensedSolver.run's record)
        q[n + 1], qd[n + 1], qdd[n + 1] = uB, vB, aB
        bd[n + 1] = point_rows @ uB
        ba[n + 1] = point_rows @ aB
        uv[n + 1] = u
        av[n + 1] = zV[:, 2 * nd:]
        lam_out[n + 1] = lam
        drift[n + 1] = np.max(np.abs(g_after))
        done[0] = n + 1
    return factorisations
