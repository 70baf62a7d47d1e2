"""Bridge blocks of the condensed solver: the operations on the bridge coordinates.

The time loop of :class:`~vbi_exudyn.solvers.condensed.solver.CondensedSolver` touches
the bridge only through :class:`BridgeOperator`: the Newmark matrix ``A_B = M_B + γ h
C_B + β h² K_B`` and its inverse applied to the columns of the current contact rows,
the mass metric for the initial state and the events, the external load and the
outputs. Two implementations: :class:`ModalBridgeOperator` (diagonal, the default) and
:class:`FEBridgeOperator` (the full FE model, sparse LU, verification runs). Both take
their rail rows from the problem's :class:`~vbi_exudyn.track.layout.ContactLayout`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from bridge_fem.track import ModalRailTable
from vbi_exudyn.errors import InputError
from vbi_exudyn.problem import VBIProblem
from vbi_exudyn.solvers.common import modal_output_rows, output_matrix
from vbi_exudyn.track.layout import ContactLayout

__all__ = ["Rows", "BridgeOperator", "ModalBridgeOperator", "FEBridgeOperator"]


@dataclass
class Rows:
    """Bridge rows of the contact rows that stand on the bridge, at one time.

    Attributes
    ----------
    idx : (n_on,) int array
        Contact rows on the bridge (sorted); the rows of all others are zero.
    B : (3, n_on, n_cols) array
        ``B[d]`` is the d-th x-derivative of the rows (value, slope, curvature).
    cols : int array or None
        Bridge coordinates the rows touch (FE: free DOF indices); None = all (modal).
    rail : int array or None
        FE: the same columns numbered in the rail-DOF set.
    on : (n_axles_total,) bool array
        Axle on the bridge (either rail).
    Bhat : (n_on, n_cols) array or None
        The rows of the implicit constraint row of the Newmark step,
        ``B̂ = c0 B_0 + c1 B_1 + c2 B_2`` (solver docstring), where the solver made them.
    """

    idx: np.ndarray
    B: np.ndarray
    cols: np.ndarray | None
    rail: np.ndarray | None
    on: np.ndarray
    Bhat: np.ndarray | None = None


def _rail(rows: Rows) -> np.ndarray:
    """The rail-DOF indices of FE rows (always set by :meth:`FEBridgeOperator.restrict`)."""
    assert rows.rail is not None
    return rows.rail


class BridgeOperator(Protocol):
    """The operations of the condensed solver on the bridge block.

    Attributes
    ----------
    name : str
        Solver name of results (``"condensed"``, ``"condensed-fe"``).
    n : int
        Bridge coordinates.
    layout : ContactLayout
        Contact rows with rail rows in this bridge's basis.
    factorisations : int
        Sparse factorisations done so far.
    """

    name: str
    n: int
    layout: ContactLayout
    factorisations: int

    def restrict(self, B: np.ndarray) -> tuple[np.ndarray, np.ndarray | None,
                                                np.ndarray | None]:
        """Rows restricted to the coordinates they touch: (B, cols, rail)."""
        ...

    def residual(self, f: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """f − C_B v − K_B u."""
        ...

    def solve(self, r: np.ndarray) -> np.ndarray:
        """A_B⁻¹ r."""
        ...

    def gather(self, vec: np.ndarray, rows: Rows) -> np.ndarray:
        """Bridge vector restricted to the rows' columns."""
        ...

    def schur(self, B_left: np.ndarray, B_right: np.ndarray, rows: Rows) -> np.ndarray:
        """B_left A_B⁻¹ B_rightᵀ."""
        ...

    def inv_rows_t(self, w: np.ndarray, rows: Rows) -> np.ndarray:
        """A_B⁻¹ E w for ``w`` on the rows' columns."""
        ...

    def scatter(self, w: np.ndarray, rows: Rows) -> np.ndarray:
        """Full bridge vector from values on the rows' columns."""
        ...

    def mass_solve(self, r: np.ndarray) -> np.ndarray:
        """M_B⁻¹ r."""
        ...

    def mass_schur(self, B0: np.ndarray, rows: Rows) -> np.ndarray:
        """B_0 M_B⁻¹ B_0ᵀ."""
        ...

    def mass_inv_rows_t(self, w: np.ndarray, rows: Rows) -> np.ndarray:
        """M_B⁻¹ E w."""
        ...

    def static(self, f: np.ndarray) -> np.ndarray:
        """K_B⁻¹ f."""
        ...

    def external(self, t: float) -> np.ndarray:
        """External bridge load at time t in this basis."""
        ...

    def point_rows(self) -> np.ndarray:
        """What :meth:`outputs` needs to evaluate the output points."""
        ...

    def outputs(self, u: np.ndarray, v: np.ndarray, a: np.ndarray,
                point_rows: np.ndarray) -> tuple[np.ndarray, ...]:
        """(q, q̇, q̈, point displacements, point accelerations)."""
        ...


class ModalBridgeOperator:
    """Modal bridge: M_B = I, C_B = diag 2ζω, K_B = diag ω², A_B⁻¹ = diag d."""

    name = "condensed"
    factorisations = 0

    def __init__(self, problem: VBIProblem, beta: float, gamma: float, h: float) -> None:
        b = problem.bridge
        self.problem = problem
        self.n = self.m = b.n_modes
        self.c = 2.0 * b.zeta * b.omega
        self.k = b.omega ** 2
        self.d = 1.0 / (1.0 + gamma * h * self.c + beta * h * h * self.k)
        self.layout = problem.contact_layout()

    def restrict(self, B: np.ndarray) -> tuple[np.ndarray, None, None]:
        """Rows over every modal coordinate (no restriction)."""
        return B, None, None

    # Newmark metric A_B
    def residual(self, f: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """f − C_B v − K_B u."""
        return f - self.c * v - self.k * u

    def solve(self, r: np.ndarray) -> np.ndarray:
        """A_B⁻¹ r."""
        return self.d * r

    @staticmethod
    def gather(vec: np.ndarray, rows: Rows) -> np.ndarray:
        """Bridge vector restricted to the rows' columns."""
        return vec

    def schur(self, B_left: np.ndarray, B_right: np.ndarray, rows: Rows) -> np.ndarray:
        """B_left A_B⁻¹ B_rightᵀ."""
        return (B_left * self.d) @ B_right.T

    def inv_rows_t(self, w: np.ndarray, rows: Rows) -> np.ndarray:
        """A_B⁻¹ E w for ``w`` on the rows' columns (e.g. w = B_0ᵀ λ)."""
        return self.d * w

    @staticmethod
    def scatter(w: np.ndarray, rows: Rows) -> np.ndarray:
        """Full bridge vector from values on the rows' columns."""
        return w

    # mass metric M_B = I
    @staticmethod
    def mass_solve(r: np.ndarray) -> np.ndarray:
        return np.array(r, dtype=float)

    @staticmethod
    def mass_schur(B0: np.ndarray, rows: Rows) -> np.ndarray:
        return B0 @ B0.T

    @staticmethod
    def mass_inv_rows_t(w: np.ndarray, rows: Rows) -> np.ndarray:
        return np.array(w, dtype=float)

    def static(self, f: np.ndarray) -> np.ndarray:
        """Static modal displacement under the modal force f: q = f / ω²."""
        return np.asarray(f, dtype=float) / self.k

    def external(self, t: float) -> np.ndarray:
        """Modal external force f(t) = Φᵀ F(t)."""
        f = self.problem.external_loads.bridge_modal_force
        if f is None:
            return np.zeros(self.n)
        out = np.asarray(f(t), dtype=float)
        if out.shape != (self.n,):
            raise InputError(f"external_loads.bridge_modal_force: must return shape "
                             f"({self.n},), got {out.shape}")
        return out

    # outputs
    def point_rows(self) -> np.ndarray:
        """Rows of every output per modal coordinate (points, then member outputs)."""
        return modal_output_rows(self.problem)

    def outputs(self, u: np.ndarray, v: np.ndarray, a: np.ndarray,
                point_rows: np.ndarray) -> tuple[np.ndarray, ...]:
        """(q, q̇, q̈, point displacements, point accelerations)."""
        return u, v, a, point_rows @ u, point_rows @ a


def _spd_lu(A: sp.spmatrix) -> spla.SuperLU:
    """Sparse LU of a symmetric positive definite matrix: symmetric minimum-degree
    ordering on A + Aᵀ, no pivoting (SuperLU symmetric mode; about 2/3 of the fill of
    the default COLAMD ordering on the arch's Newmark matrix)."""
    return spla.splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                     options=dict(SymmetricMode=True))


class FEBridgeOperator:
    """Full FE bridge: sparse M, K on the free DOFs, C = α M + β K, A_B = sparse LU once,
    ``Z = A_B⁻¹ E`` (stored as Zᵀ) and ``H = Eᵀ Z`` on the rail DOFs E. The rail rows
    come from the same :class:`~vbi_exudyn.track.layout.ContactLayout` as the modal
    bridge's, with rail tables in the basis of the rail DOFs (``E``).

    The rail DOFs are numbered along the track (by the x of their node), so that the
    DOFs the current contacts touch form a narrow range of rows of Zᵀ and H. The
    products with them (:meth:`inv_rows_t`, :meth:`schur`) never copy rows: ``Z E w`` is
    a product with that contiguous range of Zᵀ when the range is short, otherwise one
    LU solve ``A_B⁻¹ (E w)`` (which reads the factors, about ``12 nnz(L + U)`` bytes,
    instead of ``8 n`` bytes per row of Zᵀ); the rows of the contacts are sparse (a few
    dozen rail DOFs each), and ``H Bᵀ`` is a sparse-times-dense product. The solver's
    ordinary steps use the compiled products (:meth:`rows_h`) and deferred corrections
    (:meth:`rail_solve`, :meth:`pending_outputs`).
    """

    name = "condensed-fe"
    #: A product with ``k`` rows of Zᵀ (8 k n bytes read) is used instead of an LU solve
    #: while 8 k n <= this factor times the 12 nnz(L + U) bytes of the factors (measured
    #: break-even on the arch: one LU solve costs a product with about 700 of its 904 rows).
    SOLVE_COST_FACTOR = 2.5

    def __init__(self, problem: VBIProblem, beta: float, gamma: float, h: float) -> None:
        model = problem.fe_model
        if model is None:
            raise InputError("bridge_model='fe': problem.fe_model is None (build the "
                             "problem with arch_problem/beam_problem or pass fe_model)")
        mb = problem.bridge
        if mb.phi.shape[0] != model.n_dof:
            raise InputError("bridge_model='fe': problem.fe_model does not match "
                             "problem.bridge (different number of DOFs)")
        if not (np.isfinite(mb.rayleigh_alpha) and np.isfinite(mb.rayleigh_beta)):
            raise InputError("bridge_model='fe': the full FE model needs Rayleigh damping "
                             "(C = alpha M + beta K); problem.bridge has constant modal "
                             "damping, which has no FE damping matrix here")
        self.problem = problem
        K, M = model.assemble()
        free = np.asarray(model.free_dofs)
        self.free, self.n, self.n_dof = free, free.size, model.n_dof
        self.K = K.tocsr()[free][:, free].tocsr()
        self.M = M.tocsr()[free][:, free].tocsr()
        self.alpha, self.beta_r = mb.rayleigh_alpha, mb.rayleigh_beta
        self._m_coefficient = 1.0 + gamma * h * self.alpha
        self._k_coefficient = gamma * h * self.beta_r + beta * h * h
        A = (self.M * self._m_coefficient + self.K * self._k_coefficient).tocsc()
        self.lu = _spd_lu(A)
        self.factorisations = 1
        self.full_to_free = np.full(model.n_dof, -1, dtype=np.int64)
        self.full_to_free[free] = np.arange(self.n)
        tr = problem.track
        self.left, self.right = tr.left, tr.right
        self.same = tr.left is tr.right
        cols = set()
        for rail in ((tr.left,) if self.same else (tr.left, tr.right)):
            for nodal in rail.nodal_matrices():
                cols.update(np.unique(nodal.indices).tolist())
        rail_free = self.full_to_free[np.array(sorted(cols), dtype=np.int64)]
        rail_free = rail_free[rail_free >= 0]
        # along the track: the rail DOFs of the contacts at one time are a narrow range
        node_x = model.nodes[free[rail_free] // (model.n_dof // model.n_nodes), 0]
        self.rail_free = rail_free[np.lexsort((rail_free, node_x))]
        self.free_to_rail = np.full(self.n, -1, dtype=np.int64)
        self.free_to_rail[self.rail_free] = np.arange(self.rail_free.size)
        self.ZT = self._rail_solves(self.lu)
        self.H = np.ascontiguousarray(self.ZT[:, self.rail_free])
        self._max_product_rows = self._product_rows(self.lu)
        self.phi_f = mb.phi[free]
        self.Mphi = self.M @ self.phi_f
        self.phiTM = np.ascontiguousarray(self.Mphi.T)
        self._mass_lu: spla.SuperLU | None = None
        self._rows_h: tuple[Rows, tuple[int, tuple[int, ...]], np.ndarray] | None = None
        self._pending_rows: tuple[np.ndarray, np.ndarray] | None = None
        # rail tables over the rail-DOF set: E[full DOF, r] = 1 for the rail's free DOFs
        E = sp.csr_matrix((np.ones(self.rail_free.size), (free[self.rail_free],
                                                          np.arange(self.rail_free.size))),
                          shape=(self.n_dof, self.rail_free.size))
        left = ModalRailTable.from_modes(tr.left, E)
        right = left if self.same else ModalRailTable.from_modes(tr.right, E)
        self.layout = problem.contact_layout(left, right)

    def _rail_solves(self, lu: spla.SuperLU) -> np.ndarray:
        """``(lu⁻¹ E)ᵀ`` for the unit columns E of the rail DOFs, (n_rail, n) (stored
        transposed so that the rows of the current contacts are contiguous)."""
        ZT = np.empty((self.rail_free.size, self.n))
        for start in range(0, self.rail_free.size, 128):
            sel = self.rail_free[start:start + 128]
            E = np.zeros((self.n, sel.size))
            E[sel, np.arange(sel.size)] = 1.0
            ZT[start:start + sel.size] = lu.solve(E).T
        return ZT

    def _product_rows(self, lu: spla.SuperLU) -> int:
        """Most rows of Zᵀ for which a product with them is cheaper than an LU solve."""
        factor_bytes = 12.0 * (lu.L.nnz + lu.U.nnz)
        return int(self.SOLVE_COST_FACTOR * factor_bytes / (8.0 * max(self.n, 1)))

    def _inv_rail(self, ZT: np.ndarray, lu: spla.SuperLU, max_rows: int, w: np.ndarray,
                  rail: np.ndarray) -> np.ndarray:
        """``Z E_rail w`` (``Z = lu⁻¹ E``, ``w`` over the rail DOFs ``rail``, ascending;
        ``w`` 1-D or one row per vector) without copying rows of Zᵀ."""
        w = np.asarray(w, dtype=float)
        if rail.size == 0:
            return np.zeros(w.shape[:-1] + (self.n,))
        lo, hi = int(rail[0]), int(rail[-1]) + 1
        if hi - lo <= max_rows:
            w_range = np.zeros(w.shape[:-1] + (hi - lo,))
            w_range[..., rail - lo] = w
            return w_range @ ZT[lo:hi]
        r = np.zeros(w.shape[:-1] + (self.n,))
        r[..., self.rail_free[rail]] = w
        return np.asarray(lu.solve(r.T).T)

    def _h_rows_t(self, H: np.ndarray, B: np.ndarray, rail: np.ndarray) -> np.ndarray:
        """``B H[rail][:, rail]`` (= ``(H[rail][:, rail] Bᵀ)ᵀ``, H symmetric) for rows B
        over the rail DOFs ``rail`` (ascending): B is sparse, the rows of H a contiguous
        range (no copy)."""
        if rail.size == 0:
            return np.zeros((B.shape[0], 0))
        lo, hi = int(rail[0]), int(rail[-1]) + 1
        Bs = sp.csr_matrix(B)
        Bs = sp.csr_matrix((Bs.data, rail[Bs.indices] - lo, Bs.indptr),
                           shape=(B.shape[0], hi - lo))
        return np.asarray(Bs @ H[lo:hi])[:, rail]

    def restrict(self, B: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Keep the rail DOFs the rows touch: (B on them, their free-DOF indices, their
        rail-DOF indices)."""
        used = np.flatnonzero((B != 0.0).reshape(-1, B.shape[2]).any(axis=0))
        if used.size and used[-1] - used[0] + 1 == used.size:     # one range: a slice
            B_used = np.ascontiguousarray(B[:, :, used[0]:used[-1] + 1])
        else:
            B_used = np.ascontiguousarray(B[:, :, used])
        return B_used, self.rail_free[used], used

    def residual(self, f: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return f - self.alpha * (self.M @ v) - self.K @ (u + self.beta_r * v)

    def solve(self, r: np.ndarray) -> np.ndarray:
        return self.lu.solve(r)

    @staticmethod
    def gather(vec: np.ndarray, rows: Rows) -> np.ndarray:
        return vec[rows.cols]

    def schur(self, B_left: np.ndarray, B_right: np.ndarray, rows: Rows) -> np.ndarray:
        # the step and its projection multiply by the same rows (``rows.B[0]``): B_right H
        # is kept for the last Rows when B_right is a view of that Rows' own rows
        own = B_right.base is rows.B
        key = (B_right.__array_interface__["data"][0], B_right.shape)
        cached = self._rows_h
        if own and cached is not None and cached[0] is rows and cached[1] == key:
            right_h = cached[2]
        else:
            right_h = self._h_rows_t(self.H, B_right, _rail(rows))
            if own:
                self._rows_h = (rows, key, right_h)
        return B_left @ right_h.T

    def rows_h(self, B: np.ndarray, rows: Rows) -> tuple[np.ndarray, np.ndarray]:
        """``B H[rail, :]`` and ``B H_r`` for the rows' rail DOFs (``H_r`` the block of
        ``H = Eᵀ A_B⁻¹ E`` on them; compiled product): ``B H_r Cᵀ`` is :meth:`schur`
        ``(C, B)``, ``(B H[rail, :])ᵀ λ`` the values of :meth:`inv_rows_t` ``(Bᵀ λ)`` on
        every rail DOF.

        Parameters
        ----------
        B : (n_rows, n_used) array
            Rows on the rows' rail DOFs (e.g. ``rows.B[0]``).
        rows : Rows
            The current rows (their rail-DOF indices).

        Returns
        -------
        (n_rows, n_rail) array, (n_rows, n_used) array
        """
        from vbi_exudyn.solvers.condensed.kernel import rail_block_product

        rail = _rail(rows)
        full = rail_block_product(np.ascontiguousarray(B, dtype=float), rail, self.H)
        if rail.size and rail[-1] - rail[0] + 1 == rail.size:
            return full, np.ascontiguousarray(full[:, rail[0]:rail[-1] + 1])
        return full, np.ascontiguousarray(full[:, rail])

    def inv_rows_t(self, w: np.ndarray, rows: Rows) -> np.ndarray:
        return self._inv_rail(self.ZT, self.lu, self._max_product_rows, w, _rail(rows))

    def scatter(self, w: np.ndarray, rows: Rows) -> np.ndarray:
        out = np.zeros(self.n)
        out[rows.cols] = w
        return out

    # deferred corrections: bridge vectors ``x − Z p`` kept as x and p (p over every
    # rail DOF; :meth:`CondensedSolver._fe_free_acceleration`)
    @property
    def newmark_coefficients(self) -> tuple[float, float]:
        """(m, k) of ``A_B = m M_B + k K_B`` (Rayleigh damping: ``m = 1 + γhα``,
        ``k = γhβ_R + βh²``)."""
        return self._m_coefficient, self._k_coefficient

    def rail_solve(self, w: np.ndarray) -> np.ndarray:
        """``Z w = A_B⁻¹ E w`` for ``w`` over every rail DOF, (n_rail,) or one row per
        vector (one LU solve, a column per vector)."""
        w = np.asarray(w, dtype=float)
        r = np.zeros(w.shape[:-1] + (self.n,))
        r[..., self.rail_free] = w
        return np.asarray(self.lu.solve(r.T).T)

    def _pending_maps(self) -> tuple[np.ndarray, np.ndarray]:
        """``Zᵀ M Φ`` (n_rail, n_modes) and ``(P Z)ᵀ`` (n_rail, n_outputs) for the point
        rows P (first use only)."""
        if self._pending_rows is None:
            point_rows = self.point_rows()
            self._pending_rows = (self.ZT @ self.Mphi,
                                  np.asarray((point_rows @ self.ZT.T).T))
        return self._pending_rows

    def pending_outputs(self, u: np.ndarray, v: np.ndarray, a: np.ndarray,
                        pending: np.ndarray, point_rows: sp.csr_matrix
                        ) -> tuple[np.ndarray, ...]:
        """:meth:`outputs` of the bridge vectors ``(u, v, a) − Z pending[:3]`` (pending:
        (≥ 3, n_rail), :attr:`CondensedState.bridge_pending`) without forming them."""
        q_z, p_z = self._pending_maps()
        pending = pending[:3]
        q = self.phiTM @ np.column_stack([u, v, a]) - (pending @ q_z).T
        pz_u, pz_a = pending[0] @ p_z, pending[2] @ p_z
        return q[:, 0], q[:, 1], q[:, 2], point_rows @ u - pz_u, point_rows @ a - pz_a

    def _mass_factor(self) -> spla.SuperLU:
        """Sparse LU of M_B and ``Z_M = M_B⁻¹ E`` (first use only: the initial state and
        the events need the mass metric)."""
        if self._mass_lu is None:
            self._mass_lu = _spd_lu(self.M.tocsc())
            self.factorisations += 1
            self.ZMT = self._rail_solves(self._mass_lu)
            self.HM = np.ascontiguousarray(self.ZMT[:, self.rail_free])
            self._max_mass_product_rows = self._product_rows(self._mass_lu)
        return self._mass_lu

    def mass_solve(self, r: np.ndarray) -> np.ndarray:
        return self._mass_factor().solve(r)

    def mass_schur(self, B0: np.ndarray, rows: Rows) -> np.ndarray:
        self._mass_factor()
        return B0 @ self._h_rows_t(self.HM, B0, _rail(rows)).T

    def mass_inv_rows_t(self, w: np.ndarray, rows: Rows) -> np.ndarray:
        lu = self._mass_factor()
        return self._inv_rail(self.ZMT, lu, self._max_mass_product_rows, w, _rail(rows))

    def static(self, f: np.ndarray) -> np.ndarray:
        """Static displacement of the free DOFs under the nodal load f: K⁻¹ f."""
        return spla.spsolve(self.K.tocsc(), np.asarray(f, dtype=float))

    def external(self, t: float) -> np.ndarray:
        """Nodal load ``M Φ f(t)`` for the modal external force f(t)."""
        f = self.problem.external_loads.bridge_modal_force
        if f is None:
            return np.zeros(self.n)
        out = np.asarray(f(t), dtype=float)
        if out.shape != (self.phi_f.shape[1],):
            raise InputError(f"external_loads.bridge_modal_force: must return shape "
                             f"({self.phi_f.shape[1]},), got {out.shape}")
        return self.Mphi @ out

    def point_rows(self) -> sp.csr_matrix:
        """Every output on the free DOFs (points, then member outputs; the fixed DOFs
        are always 0)."""
        return output_matrix(self.problem)[:, self.free].tocsr()

    def outputs(self, u: np.ndarray, v: np.ndarray, a: np.ndarray,
                point_rows: sp.csr_matrix) -> tuple[np.ndarray, ...]:
        if not (u.any() or v.any() or a.any()):     # at rest (before the train)
            zero_q, zero_points = np.zeros(self.phiTM.shape[0]), np.zeros(point_rows.shape[0])
            return zero_q, zero_q, zero_q, zero_points, zero_points
        q = self.phiTM @ np.column_stack([u, v, a])
        return q[:, 0], q[:, 1], q[:, 2], point_rows @ u, point_rows @ a
