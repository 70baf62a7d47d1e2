r"""Rail lines on the deck: bridge DOFs → rail displacement at moving contact points.

(Over 600 lines: the interpolation is derived in this docstring, next to its code.)

A :class:`RailLine` is the ordered chain of FE nodes under one rail (the deck mesh lines
of the bridge generators pass exactly under each rail). For an array of contact positions
``x`` it returns the sparse rows that map the bridge DOF vector ``u`` (6 per node,
``dof = 6 node + local``, local order ux, uy, uz, rx, ry, rz) to the rail's vertical and
lateral displacement and to their first and second derivatives along ``x``:

.. math:: w(x_c) = W(x_c)\,u,\quad w'(x_c) = W'(x_c)\,u,\quad w''(x_c) = W''(x_c)\,u,

the :math:`W^B, W^{B\prime}, W^{B\prime\prime}` of the condensed equations (see
DESIGN.md: :math:`C^* \ni 2 v W G^{-1} W'^T`, :math:`K^* \ni v^2 W G^{-1} W''^T`; the
paper's :math:`W` holds one *column* per constraint, i.e. the transpose of these rows). For a
modal bridge the rows are :math:`W \Phi`; :class:`ModalRailTable` evaluates them for many
``x`` at once from precomputed per-segment polynomial coefficients.

Interpolation along the rail
----------------------------
Between consecutive rail nodes :math:`x_i < x_j`, :math:`\ell = x_j - x_i`,
:math:`\xi = (x - x_i)/\ell \in [0, 1]`, a displacement :math:`f` (vertical ``w`` or
lateral ``v``) is the cubic Hermite interpolation of its nodal values and slopes
(the shape functions of the Euler–Bernoulli beam element, e.g. Cook, Malkus, Plesha &
Witt, *Concepts and Applications of Finite Element Analysis*, 4th ed., Wiley 2002):

.. math:: f(x) = N_1 f_i + N_2 f'_i + N_3 f_j + N_4 f'_j,

.. math:: N_1 = 1 - 3\xi^2 + 2\xi^3,\quad N_2 = \ell(\xi - 2\xi^2 + \xi^3),\quad
          N_3 = 3\xi^2 - 2\xi^3,\quad N_4 = \ell(-\xi^2 + \xi^3).

They follow from :math:`f = a_0 + a_1\xi + a_2\xi^2 + a_3\xi^3` and the four conditions
:math:`f(0) = f_i`, :math:`f_{,\xi}(0) = \ell f'_i`, :math:`f(1) = f_j`,
:math:`f_{,\xi}(1) = \ell f'_j`. With :math:`d/dx = \ell^{-1} d/d\xi`:

.. math:: N'_1 = \tfrac{6}{\ell}(-\xi + \xi^2),\quad N'_2 = 1 - 4\xi + 3\xi^2,\quad
          N'_3 = \tfrac{6}{\ell}(\xi - \xi^2),\quad N'_4 = -2\xi + 3\xi^2,

.. math:: N''_1 = \tfrac{6}{\ell^2}(-1 + 2\xi),\quad N''_2 = \tfrac{1}{\ell}(-4 + 6\xi),\quad
          N''_3 = \tfrac{6}{\ell^2}(1 - 2\xi),\quad N''_4 = \tfrac{1}{\ell}(-2 + 6\xi).

Because adjacent segments share the nodal value and slope, ``f`` and ``f'`` are
continuous across every node (C1); ``f''`` is piecewise linear and may jump at nodes.
Any cubic field is reproduced exactly. For Euler–Bernoulli beam elements loaded at their
nodes the FE solution *is* this cubic between nodes, so the rail rows then give the exact
deflection line.

Sign conventions (right-handed axes X along the bridge, Y lateral, Z up)
-----------------------------------------------------------------------
* vertical: :math:`w = u_z`, :math:`w' = dw/dx = -r_y`. A positive rotation about +Y
  turns +X towards −Z (:math:`\theta \hat e_y \times \hat e_x = -\theta \hat e_z`), so a
  positive ``ry`` means the rail descends in +x.
* lateral: :math:`v = u_y`, :math:`v' = dv/dx = +r_z` (:math:`\theta \hat e_z \times
  \hat e_x = +\theta \hat e_y`).
* Rail height ``h`` (the rail head lies ``h`` above the node, e.g. a deck shell mid-plane):
  with small rotations the head moves by :math:`u + \theta \times (0, 0, h) =
  (u_x + h r_y,\; u_y - h r_x,\; u_z)`. The vertical displacement is unchanged; the
  lateral one becomes :math:`v = u_y - h\,r_x` (deck twist sways the rail head). Its nodal
  slope is :math:`v'_k = r_{z,k} - h\,r'_{x,k}`, where the twist rate :math:`r'_{x,k}` is
  the derivative at node ``k`` of the parabola through the rail nodes ``k-1, k, k+1``
  (``0, 1, 2`` and ``n-3, n-2, n-1`` at the ends; a straight line for a 2-node rail).
  The lateral field thus stays C1, reproduces twist fields up to quadratic in ``x``
  exactly, and a lateral row at ``x`` in segment ``(i, j)`` involves ``rx`` of up to four
  nodes ``i-1 .. j+1``. With ``h = 0`` (the default) the lateral row only involves
  ``uy``, ``rz`` of nodes ``i`` and ``j``. The longitudinal term ``h ry`` is not used.

Off the bridge
--------------
Positions outside ``[x_first, x_last]`` (both ends included) are on rigid ground: their
rows are zero and ``on_bridge`` is False. At a supported end node ``w`` is zero, so the
rail is continuous in value there, but its slope jumps from ``-ry`` to 0 (the end
rotation of the span), as on a real abutment without a transition slab.

At an interior node both adjacent segments give the same value and slope; the ``side``
argument (``'right'``: the segment starting at the node, ``'left'``: the one ending there)
chooses which segment's second derivative is returned, as in :func:`numpy.searchsorted`.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from bridge_fem.assembly import DOF_PER_NODE
from bridge_fem.errors import FEModelError

if TYPE_CHECKING:
    from bridge_fem.model import FEModel

_UY, _UZ, _RX, _RY, _RZ = 1, 2, 3, 4, 5

# d^d/dt^d of t^k = _POWER_FACTORS[d, k] * t^_POWER_EXPONENTS[d, k], d = 0, 1, 2; k = 0..3
_POWER_EXPONENTS = np.array([[0, 1, 2, 3], [0, 0, 1, 2], [0, 0, 0, 1]])
_POWER_FACTORS = np.array([[1.0, 1.0, 1.0, 1.0], [0.0, 1.0, 2.0, 3.0], [0.0, 0.0, 2.0, 6.0]])

#: Default tolerance [m] for "the nodes lie on the rail line" (same y and z).
RAIL_TOLERANCE = 1e-6


# --------------------------------------------------------------------- Hermite basis
def _side(side: str) -> Literal["left", "right"]:
    """The validated ``side`` argument of :func:`numpy.searchsorted`."""
    return "left" if side == "left" else "right"


def hermite_basis(xi: np.ndarray, length: np.ndarray | float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Cubic Hermite shape functions and their x-derivatives on one segment.

    Parameters
    ----------
    xi : (n,) array_like
        Local coordinate :math:`\xi = (x - x_i)/\ell` [-] (exact cubic outside [0, 1] too).
    length : float or (n,) array_like
        Segment length :math:`\ell` [m], > 0.

    Returns
    -------
    N, dN, ddN : (n, 4) arrays
        Values [-, m, -, m], first x-derivatives [1/m, -, 1/m, -] and second
        x-derivatives [1/m², 1/m, 1/m², 1/m] of (N1, N2, N3, N4) for the nodal
        (f_i, f'_i, f_j, f'_j), see the module docstring.
    """
    xi = np.asarray(xi, dtype=float)
    ell = np.broadcast_to(np.asarray(length, dtype=float), xi.shape)
    xi2, xi3 = xi * xi, xi * xi * xi
    N = np.stack([1.0 - 3.0 * xi2 + 2.0 * xi3, ell * (xi - 2.0 * xi2 + xi3),
                  3.0 * xi2 - 2.0 * xi3, ell * (xi3 - xi2)], axis=-1)
    dN = np.stack([6.0 * (xi2 - xi) / ell, 1.0 - 4.0 * xi + 3.0 * xi2,
                   6.0 * (xi - xi2) / ell, 3.0 * xi2 - 2.0 * xi], axis=-1)
    ddN = np.stack([6.0 * (2.0 * xi - 1.0) / ell ** 2, (6.0 * xi - 4.0) / ell,
                    6.0 * (1.0 - 2.0 * xi) / ell ** 2, (6.0 * xi - 2.0) / ell], axis=-1)
    return N, dN, ddN


def _node_slope_weights(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stencils (n, k) and weights (n, k) of d/dx at each node of a polyline.

    Derivative at node k of the Lagrange parabola through nodes (k-1, k, k+1), with
    one-sided stencils (0, 1, 2), (n-3, n-2, n-1) at the ends; linear for n = 2.
    """
    n = x.size
    if n == 2:
        w = 1.0 / (x[1] - x[0])
        return np.array([[0, 1], [0, 1]]), np.array([[-w, w], [-w, w]])
    start = np.clip(np.arange(n) - 1, 0, n - 3)
    stencil = start[:, None] + np.arange(3)
    xs = x[stencil]                                            # (n, 3)
    xe = x[:, None]                                            # (n, 1)
    weights = np.zeros((n, 3))
    # L_m'(x) = sum_{l != m} 1/(x_m - x_l) * prod_{q != m, l} (x - x_q)/(x_m - x_q)
    for m in range(3):
        for l in range(3):  # noqa: E741 (the index of the formula above)
            if l == m:
                continue
            (q,) = {0, 1, 2} - {m, l}
            weights[:, m] += ((xe[:, 0] - xs[:, q]) / (xs[:, m] - xs[:, q])
                              / (xs[:, m] - xs[:, l]))
    return stencil, weights


# ------------------------------------------------------------------------ rail line
@dataclass(frozen=True)
class RailRows:
    """Rail rows at an array of contact positions (see :meth:`RailLine.rows`).

    Attributes
    ----------
    x : (n_x,) array
        Contact positions [m].
    on_bridge : (n_x,) bool array
        True for ``x_first <= x <= x_last``; the rows of the other positions are zero.
    segment : (n_x,) int array
        Rail segment of each position (``-1`` off the bridge).
    vertical, vertical_dx, vertical_dxx : scipy.sparse.csr_matrix, (n_x, n_dof)
        Rows giving the vertical rail displacement w [m], dw/dx [-] and d²w/dx² [1/m]
        from the bridge DOF vector (translations [m], rotations [rad]).
    lateral, lateral_dx, lateral_dxx : scipy.sparse.csr_matrix, (n_x, n_dof)
        The same for the lateral rail(-head) displacement v (+Y).
    """

    x: np.ndarray
    on_bridge: np.ndarray
    segment: np.ndarray
    vertical: sp.csr_matrix
    vertical_dx: sp.csr_matrix
    vertical_dxx: sp.csr_matrix
    lateral: sp.csr_matrix
    lateral_dx: sp.csr_matrix
    lateral_dxx: sp.csr_matrix


@dataclass(frozen=True, eq=False)
class RailLine:
    """The chain of FE nodes under one rail, ordered along +x.

    Build it with :meth:`from_nodes` (or :func:`rail_lines`), which checks the geometry
    against the model.

    Attributes
    ----------
    nodes : (n,) int array
        Node indices in the model, n >= 2, strictly increasing x.
    x : (n,) float array
        Node x coordinates [m].
    y, z : float
        Lateral and vertical position of the rail line [m] (median of the nodes').
    n_dof : int
        Number of DOFs of the model (columns of the rows).
    rail_height : float
        Height of the rail head above the nodes [m] (lateral displacement ``uy - h rx``,
        see the module docstring); default 0.
    name : str
        Label, e.g. ``'track 1 left'``.
    """

    nodes: np.ndarray
    x: np.ndarray
    y: float
    z: float
    n_dof: int
    rail_height: float = 0.0
    name: str = "rail"
    # nodal value and slope matrices, (2 n, n_dof) CSR: rows [values; slopes]
    _vertical_nodal: sp.csr_matrix = field(init=False, repr=False)
    _lateral_nodal: sp.csr_matrix = field(init=False, repr=False)

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes, dtype=np.int64).ravel()
        x = np.asarray(self.x, dtype=float).ravel()
        label = f"rail {self.name!r}"
        if nodes.size < 2:
            raise FEModelError(f"{label}: needs at least 2 nodes, got {nodes.size}")
        if x.shape != nodes.shape:
            raise FEModelError(f"{label}: {nodes.size} nodes but {x.size} x coordinates")
        if not np.all(np.isfinite(x)):
            raise FEModelError(f"{label}: non-finite node x coordinate")
        steps = np.diff(x)
        if np.any(~(steps > 0)):
            k = int(np.flatnonzero(~(steps > 0))[0])
            raise FEModelError(
                f"{label}: x must increase strictly along the rail, but node {int(nodes[k + 1])} "
                f"(x = {x[k + 1]:.6g} m) follows node {int(nodes[k])} (x = {x[k]:.6g} m)")
        if np.any(nodes < 0) or np.any(DOF_PER_NODE * nodes >= int(self.n_dof)):
            raise FEModelError(f"{label}: node indices must lie in 0..{self.n_dof // 6 - 1}")
        if not np.isfinite(self.rail_height):
            raise FEModelError(f"{label}: rail_height must be finite, got {self.rail_height!r}")
        nodes.setflags(write=False)
        x.setflags(write=False)
        set_ = object.__setattr__
        set_(self, "nodes", nodes)
        set_(self, "x", x)
        set_(self, "y", float(self.y))
        set_(self, "z", float(self.z))
        set_(self, "n_dof", int(self.n_dof))
        set_(self, "rail_height", float(self.rail_height))
        set_(self, "_vertical_nodal", self._nodal_vertical())
        set_(self, "_lateral_nodal", self._nodal_lateral())

    # ------------------------------------------------------------ construction
    @classmethod
    def from_nodes(cls, model: FEModel, nodes: ArrayLike, rail_height: float = 0.0,
                   tolerance: float = RAIL_TOLERANCE, name: str = "rail") -> RailLine:
        """Rail line through the given nodes of a model.

        Parameters
        ----------
        model : FEModel
        nodes : (n,) int array_like
            Node indices in rail order (strictly increasing x), n >= 2.
        rail_height : float
            Height of the rail head above the nodes [m].
        tolerance : float
            All nodes must have the same y and the same z within this [m].
        name : str
            Label used in messages.

        Raises
        ------
        FEModelError
            Fewer than 2 nodes, a missing node, x not strictly increasing, or y / z not
            constant along the rail (one-line message naming the node).
        """
        nodes = np.asarray(nodes, dtype=np.int64).ravel()
        label = f"rail {name!r}"
        if nodes.size < 2:
            raise FEModelError(f"{label}: needs at least 2 nodes, got {nodes.size}")
        bad = nodes[(nodes < 0) | (nodes >= model.n_nodes)]
        if bad.size:
            raise FEModelError(f"{label}: node {int(bad[0])} is not in the model "
                               f"(nodes 0..{model.n_nodes - 1})")
        xyz = model.nodes[nodes]
        for axis, coord in ((1, "y"), (2, "z")):
            dev = np.abs(xyz[:, axis] - xyz[0, axis])
            if dev.max() > tolerance:
                k = int(np.argmax(dev))
                raise FEModelError(
                    f"{label}: {coord} is not constant along the rail: node {int(nodes[k])} has "
                    f"{coord} = {xyz[k, axis]:.6g} m, node {int(nodes[0])} has "
                    f"{xyz[0, axis]:.6g} m (tolerance {tolerance:g} m)")
        return cls(nodes, xyz[:, 0], float(np.median(xyz[:, 1])), float(np.median(xyz[:, 2])),
                   model.n_dof, rail_height, name)

    def _nodal(self, value_local, value_weight, slope_parts) -> sp.csr_matrix:
        """(2 n, n_dof) CSR: rows 0..n-1 nodal values, n..2n-1 nodal slopes."""
        n = self.nodes.size
        rows, cols, vals = [], [], []
        for local, weight in zip(value_local, value_weight):
            rows.append(np.arange(n))
            cols.append(DOF_PER_NODE * self.nodes + local)
            vals.append(np.full(n, weight))
        for r, c, v in slope_parts:
            rows.append(n + r)
            cols.append(c)
            vals.append(v)
        matrix = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                       np.concatenate(cols))),
                               shape=(2 * n, self.n_dof))
        matrix.sum_duplicates()
        matrix.eliminate_zeros()
        return matrix

    def _nodal_vertical(self) -> sp.csr_matrix:
        n = self.nodes.size
        slope = (np.arange(n), DOF_PER_NODE * self.nodes + _RY, -np.ones(n))
        return self._nodal((_UZ,), (1.0,), [slope])

    def _nodal_lateral(self) -> sp.csr_matrix:
        n, h = self.nodes.size, self.rail_height
        parts = [(np.arange(n), DOF_PER_NODE * self.nodes + _RZ, np.ones(n))]
        if h == 0.0:
            return self._nodal((_UY,), (1.0,), parts)
        stencil, weights = _node_slope_weights(self.x)
        k = np.repeat(np.arange(n), stencil.shape[1])
        parts.append((k, DOF_PER_NODE * self.nodes[stencil.ravel()] + _RX,
                      -h * weights.ravel()))
        return self._nodal((_UY, _RX), (1.0, -h), parts)

    # ---------------------------------------------------------------- geometry
    @property
    def n_nodes(self) -> int:
        return int(self.nodes.size)

    @property
    def n_segments(self) -> int:
        return int(self.nodes.size - 1)

    @property
    def x_start(self) -> float:
        """x of the first rail node [m]."""
        return float(self.x[0])

    @property
    def x_end(self) -> float:
        """x of the last rail node [m]."""
        return float(self.x[-1])

    def locate(self, x: ArrayLike,
               side: str = "right") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Segment, local offset and on-bridge mask of contact positions.

        Parameters
        ----------
        x : (n_x,) array_like
            Contact positions [m], finite.
        side : {'right', 'left'}
            Segment of a position exactly at an interior node: the one starting there
            ('right') or the one ending there ('left').

        Returns
        -------
        segment : (n_x,) int array
            Segment index 0..n_segments-1 on the bridge, -1 off it.
        t : (n_x,) float array
            ``x - x_i`` of the segment's first node [m] (0 off the bridge).
        on_bridge : (n_x,) bool array
        """
        x = np.atleast_1d(np.asarray(x, dtype=float))
        if x.ndim != 1:
            raise FEModelError(f"rail {self.name!r}: contact positions must be 1-D, "
                               f"got shape {x.shape}")
        if not np.all(np.isfinite(x)):
            raise FEModelError(f"rail {self.name!r}: contact positions must be finite")
        if side not in ("right", "left"):
            raise FEModelError(f"side must be 'right' or 'left', got {side!r}")
        on = (x >= self.x[0]) & (x <= self.x[-1])
        # searching the interior nodes gives segments 0..n_segments-1 without clipping
        seg = np.searchsorted(self.x[1:-1], x, side=_side(side))
        t = np.where(on, x - self.x[seg], 0.0)
        seg[~on] = -1
        return seg, t, on

    # -------------------------------------------------------------------- rows
    def rows(self, x: ArrayLike, side: str = "right") -> RailRows:
        """Sparse rows of rail displacement and its x-derivatives at contact positions.

        Parameters
        ----------
        x : (n_x,) array_like
            Contact positions [m] along the bridge axis.
        side : {'right', 'left'}
            See :meth:`locate` (only the second derivative depends on it, at nodes).

        Returns
        -------
        RailRows
            Six CSR matrices of shape (n_x, n_dof); rows of off-bridge positions are zero.
        """
        seg, t, on = self.locate(x, side)
        n_x, n = seg.size, self.n_nodes
        idx = np.flatnonzero(on)
        s = seg[idx]
        ell = self.x[s + 1] - self.x[s]
        bases = hermite_basis(t[idx] / ell, ell)
        # nodal rows [values; slopes] combined: f_i, f'_i, f_j, f'_j
        nodal_rows = np.stack([s, n + s, s + 1, n + s + 1], axis=1).ravel()
        out_rows = np.repeat(idx, 4)
        out = {}
        for suffix, basis in zip(("", "_dx", "_dxx"), bases):
            weights = basis.ravel()
            for name, nodal in (("vertical", self._vertical_nodal),
                                ("lateral", self._lateral_nodal)):
                out[name + suffix] = _combine_rows(nodal, out_rows, nodal_rows, weights, n_x)
        return RailRows(np.atleast_1d(np.asarray(x, dtype=float)), on, seg, **out)

    def nodal_matrices(self) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        """Nodal value/slope rows: (vertical, lateral), each (2 n, n_dof) CSR.

        Rows ``0..n-1`` give the nodal values (w_k, v_k) [m], rows ``n..2n-1`` the nodal
        slopes (w'_k = -ry_k, v'_k = rz_k - h rx'_k) [-].
        """
        return self._vertical_nodal.copy(), self._lateral_nodal.copy()


def _combine_rows(nodal: sp.csr_matrix, out_rows: np.ndarray, nodal_rows: np.ndarray,
                  weights: np.ndarray, n_out: int) -> sp.csr_matrix:
    """CSR (n_out, n_dof) with row ``out_rows[p]`` += ``weights[p] * nodal[nodal_rows[p]]``.

    A vectorised gather of CSR rows (no sparse product, no loop over positions).
    """
    start = nodal.indptr[nodal_rows]
    count = nodal.indptr[nodal_rows + 1] - start
    total = int(count.sum())
    # position of each gathered entry in nodal.indices / nodal.data
    pos = np.repeat(start - (np.cumsum(count) - count), count) + np.arange(total)
    # out_rows is non-decreasing, so the gathered entries are already in row order
    indptr = np.zeros(n_out + 1, dtype=nodal.indptr.dtype)
    np.cumsum(np.bincount(out_rows, weights=count, minlength=n_out).astype(indptr.dtype),
              out=indptr[1:])
    matrix = sp.csr_matrix((nodal.data[pos] * np.repeat(weights, count), nodal.indices[pos],
                            indptr), shape=(n_out, nodal.shape[1]))
    matrix.sum_duplicates()
    matrix.eliminate_zeros()
    return matrix


def rail_lines(model: FEModel, positions: Sequence[tuple[float, float]],
               rail_height: float = 0.0, tolerance: float = RAIL_TOLERANCE,
               nodes: ArrayLike | None = None,
               names: Sequence[str] | None = None) -> tuple[RailLine, ...]:
    """Rail lines through the nodes lying on given (y, z) lines of a model.

    Parameters
    ----------
    model : FEModel
    positions : sequence of (y, z)
        Lateral and vertical position of each rail line [m].
    rail_height : float
        Height of the rail heads above the nodes [m] (same for every rail).
    tolerance : float
        A node lies on a line when both ``|y - y_rail|`` and ``|z - z_rail|`` are at most
        this [m].
    nodes : int array_like, optional
        Candidate nodes (e.g. the deck nodes); default every node of the model.
    names : sequence of str, optional
        Labels of the rails (default ``'rail 0'``, ``'rail 1'``, ...).

    Returns
    -------
    tuple of RailLine
        One per position, nodes ordered by x.

    Raises
    ------
    FEModelError
        If fewer than 2 candidate nodes lie on a line.
    """
    pos = np.asarray(positions, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 2 or pos.shape[0] == 0:
        raise FEModelError(f"rail positions must be a non-empty list of (y, z), got shape "
                           f"{pos.shape}")
    candidates = (np.arange(model.n_nodes) if nodes is None
                  else np.unique(np.asarray(nodes, dtype=np.int64)))
    bad = candidates[(candidates < 0) | (candidates >= model.n_nodes)]
    if bad.size:
        raise FEModelError(f"rail_lines: node {int(bad[0])} is not in the model")
    if names is None:
        names = [f"rail {k}" for k in range(pos.shape[0])]
    if len(names) != pos.shape[0]:
        raise FEModelError(f"rail_lines: {len(names)} names for {pos.shape[0]} rails")
    xyz = model.nodes[candidates]
    out = []
    for (y, z), name in zip(pos, names):
        on_line = (np.abs(xyz[:, 1] - y) <= tolerance) & (np.abs(xyz[:, 2] - z) <= tolerance)
        hit = candidates[on_line]
        if hit.size < 2:
            raise FEModelError(
                f"rail {name!r}: {hit.size} node(s) lie on the line y = {y:.6g} m, "
                f"z = {z:.6g} m (tolerance {tolerance:g} m); at least 2 are needed")
        hit = hit[np.argsort(model.nodes[hit, 0], kind="stable")]
        out.append(RailLine.from_nodes(model, hit, rail_height, tolerance, name))
    return tuple(out)


# ------------------------------------------------------------------ modal fast path
@dataclass(frozen=True)
class ModalRailRows:
    """Modal rail rows ``rows(x) @ phi`` at contact positions (dense).

    Attributes
    ----------
    x : (n_x,) array
        Contact positions [m].
    on_bridge : (n_x,) bool array
    vertical, vertical_dx, vertical_dxx : (n_x, n_modes) arrays
        Vertical rail displacement [m], slope [-] and curvature [1/m] per unit modal
        coordinate (i.e. the rows of Φ: [1/√kg] for mass-normalised modes).
    lateral, lateral_dx, lateral_dxx : (n_x, n_modes) arrays
        The same for the lateral rail displacement.

    The six arrays are views into one buffer (not contiguous).
    """

    x: np.ndarray
    on_bridge: np.ndarray
    vertical: np.ndarray
    vertical_dx: np.ndarray
    vertical_dxx: np.ndarray
    lateral: np.ndarray
    lateral_dx: np.ndarray
    lateral_dxx: np.ndarray


#: Bending stiffness E I of a UIC 60 (60E1) rail about its horizontal axis [N m²]:
#: E = 210 GPa, I = 3055 cm⁴ (EN 13674-1 profile 60E1).
UIC60_BENDING_STIFFNESS = 210e9 * 3055e-8
#: Foundation modulus k of one rail on a ballasted high-speed track [N/m²] (support
#: stiffness per metre of rail: pads, sleepers and ballast in series; 50 to 100 MN/m² are
#: typical of modern track, Esveld, *Modern Railway Track*, 2nd ed. 2001, ch. 6). The
#: stiffer end of the range gives the sharper (conservative) transition.
TRACK_FOUNDATION_MODULUS = 100e6


@dataclass(frozen=True)
class RailFoundation:
    r"""The rail as an infinite Euler–Bernoulli beam on a Winkler foundation.

    Between rail and support (deck or abutment) lie pads, sleepers and ballast: a
    distributed spring of modulus ``k`` per metre of rail. With the support line at height
    :math:`w_s(x)` (the deck's rail line on the bridge, zero on the abutments) and no load
    on the rail itself, the rail height :math:`w` solves

    .. math:: EI\,w^{(4)} + k\,(w - w_s) = 0,

    whose solution is the convolution :math:`w = g * w_s` with the Green's function of a
    unit support displacement (Hetényi, *Beams on Elastic Foundation*, 1946: the point-load
    solution for the load :math:`k\,\delta`)

    .. math:: g(x) = \tfrac{\beta}{2} e^{-\beta|x|}(\cos\beta|x| + \sin\beta|x|),
              \qquad \beta = (k / 4EI)^{1/4},\qquad \int g = 1,

    .. math:: g'(x) = -\operatorname{sign}(x)\,\beta^2 e^{-\beta|x|}\sin\beta|x|,\qquad
              g''(x) = -\beta^3 e^{-\beta|x|}(\cos\beta|x| - \sin\beta|x|).

    ``g`` is C2 (its third derivative jumps at 0) and its moments of order 1 to 3 vanish,
    so a support line that is a cubic polynomial over the kernel's reach is followed
    exactly: away from the deck ends the rail is the deck line (up to
    :math:`-(EI/k)\,w_s^{(4)}`). At a deck end the rail bends over the joint: a support
    step δ becomes :math:`w = δ(1 - \tfrac12 e^{-\beta d}\cos\beta d)` at the distance d
    on the deck side and :math:`\tfrac{δ}{2} e^{-\beta d}\cos\beta d` on the abutment,
    with the largest curvature :math:`e^{-\pi/4}\sin(\pi/4)\,\beta^2 δ ≈ 0.322\,\beta^2 δ`
    at βd = π/4; a kink θ (the deck end's rotation) gives the curvature
    :math:`\tfrac{\beta}{2} θ` at the joint. A wheel following the rail at speed v feels
    the vertical acceleration :math:`v^2 w''`: the transient the joint physically explains.

    Attributes
    ----------
    bending_stiffness : float
        E I of one rail [N m²] (default: UIC 60).
    foundation_modulus : float
        k of one rail [N/m²] (default :data:`TRACK_FOUNDATION_MODULUS`).
    """

    bending_stiffness: float = UIC60_BENDING_STIFFNESS
    foundation_modulus: float = TRACK_FOUNDATION_MODULUS

    def __post_init__(self) -> None:
        for name in ("bending_stiffness", "foundation_modulus"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise FEModelError(f"RailFoundation.{name} must be > 0, got {value!r}")

    @property
    def beta(self) -> float:
        """β = (k / 4 E I)^(1/4) [1/m]."""
        return float((self.foundation_modulus / (4.0 * self.bending_stiffness)) ** 0.25)

    @property
    def reach(self) -> float:
        """Distance beyond which the kernel is neglected, 6π/β [m] (|g| < 6.6e-9 β)."""
        return float(6.0 * np.pi / self.beta)

    def kernel(self, x: ArrayLike, derivative: int = 0) -> np.ndarray:
        """g(x), g'(x) or g''(x) [1/m, 1/m², 1/m³] (class docstring)."""
        x = np.asarray(x, dtype=float)
        b = self.beta
        u = b * np.abs(x)
        decay = np.exp(-u)
        if derivative == 0:
            out = 0.5 * b * decay * (np.cos(u) + np.sin(u))
        elif derivative == 1:
            out = -np.sign(x) * b ** 2 * decay * np.sin(u)
        elif derivative == 2:
            out = -b ** 3 * decay * (np.cos(u) - np.sin(u))
        else:
            raise FEModelError(f"RailFoundation.kernel: derivative must be 0, 1 or 2, "
                               f"got {derivative!r}")
        return np.asarray(out)


def _hermite_coefficients(x: np.ndarray, f: np.ndarray, df: np.ndarray) -> np.ndarray:
    """Per-segment power coefficients of the cubic Hermite interpolation of nodal values
    ``f`` and slopes ``df`` (n_nodes, n_cols) at nodes ``x`` (:class:`ModalRailTable`),
    plus the all-zero segment for off-bridge positions; read-only."""
    ell = np.diff(x)[:, None]
    fi, fj, dfi, dfj = f[:-1], f[1:], df[:-1], df[1:]
    c = np.zeros((x.size, 4, f.shape[1]))                        # last segment: zeros
    c[:-1, 0] = fi
    c[:-1, 1] = dfi
    c[:-1, 2] = (3.0 * (fj - fi) / ell - 2.0 * dfi - dfj) / ell
    c[:-1, 3] = (2.0 * (fi - fj) / ell + dfi + dfj) / ell ** 2
    c.setflags(write=False)
    return c


@dataclass(frozen=True, eq=False)
class ModalRailTable:
    r"""Per-segment cubic coefficients of the mode shapes along one rail.

    For segment ``s`` (nodes ``x_s``, ``x_{s+1}``) and each mode and direction the rail
    displacement is :math:`c_0 + c_1 t + c_2 t^2 + c_3 t^3` with :math:`t = x - x_s` [m]:
    :math:`c_0 = f_i`, :math:`c_1 = f'_i`,
    :math:`c_2 = (3 (f_j - f_i)/\ell - 2 f'_i - f'_j)/\ell`,
    :math:`c_3 = (2 (f_i - f_j)/\ell + f'_i + f'_j)/\ell^2` — the Hermite interpolation of
    the module docstring expanded in powers of ``t``. An extra all-zero segment serves the
    off-bridge positions, so :meth:`evaluate` is a ``searchsorted``, one gather and a
    batched (n_x, 3, 4) × (n_x, 4, 2 n_modes) product, with no loop over ``x``.

    Build with :meth:`from_modes`.

    Attributes
    ----------
    rail : RailLine
    coefficients : (n_segments + 1, 4, 2 n_modes) array
        ``[..., :n_modes]`` vertical, ``[..., n_modes:]`` lateral; powers t⁰..t³.
    nodes : (n_segments + 1,) array or None
        Segment nodes along the track [m]; None: the rail's nodes (:attr:`x`).
    """

    rail: RailLine
    coefficients: np.ndarray
    nodes: np.ndarray | None = None

    @classmethod
    def from_modes(cls, rail: RailLine, modes: Any) -> ModalRailTable:
        """Table from a rail and mode shapes.

        Parameters
        ----------
        rail : RailLine
        modes : ModalBridge, (n_dof, n_modes) array or sparse matrix
            Mode shapes Φ in the model's full DOF numbering, or any basis of the bridge
            DOFs (the rail DOFs of a full FE model: a sparse selection matrix).
        """
        phi = getattr(modes, "phi", modes)
        if not sp.issparse(phi):
            phi = np.asarray(phi, dtype=float)
        if phi.ndim != 2 or phi.shape[0] != rail.n_dof:
            raise FEModelError(f"rail {rail.name!r}: mode shapes must have shape "
                               f"({rail.n_dof}, n_modes), got {phi.shape}")
        n = rail.n_nodes
        vert, lat = rail.nodal_matrices()
        if sp.issparse(phi):        # a sparse basis (e.g. the rail DOFs of a full FE model)
            nodal = sp.hstack([vert @ phi, lat @ phi]).toarray()
        else:
            nodal = np.concatenate([vert @ phi, lat @ phi], axis=1)  # (2 n, 2 m)
        return cls(rail, _hermite_coefficients(rail.x, nodal[:n], nodal[n:]))

    @classmethod
    def from_samples(cls, x: ArrayLike, values: ArrayLike, slopes: ArrayLike,
                     rail: RailLine | None = None, name: str = "rail", y: float = 0.0,
                     z: float = 0.0, rail_height: float = 0.0) -> ModalRailTable:
        """Table from mode shapes sampled along a rail (no FE model): the same cubic
        Hermite interpolation as :meth:`from_modes`, of the given values and slopes.

        Parameters
        ----------
        x : (n_x,) array_like
            Stations along the rail [m], strictly increasing, n_x >= 2.
        values, slopes : (n_x, 2 n_modes) array_like
            Vertical (columns ``:n_modes``) and lateral (``n_modes:``) rail displacement
            per unit modal coordinate at the stations, and their x-derivatives.
        rail : RailLine, optional
            The rail the table belongs to (its ``x`` must be the stations). Default: a
            rail line over the stations in a virtual numbering (node k = station k,
            6 DOFs each; there is no FE model behind it, so its :meth:`RailLine.rows`
            belong to no mode-shape matrix), named ``name`` at ``y``, ``z``.
        name, y, z, rail_height
            Of that default rail line.

        Raises
        ------
        FEModelError
            Shapes that do not fit, non-finite values, stations not strictly increasing.
        """
        x = np.asarray(x, dtype=float).ravel()
        label = f"rail {name if rail is None else rail.name!r}"
        if rail is None:
            rail = RailLine(np.arange(x.size), x, y, z, DOF_PER_NODE * x.size, rail_height,
                            name)
        elif rail.x.shape != x.shape or not np.array_equal(rail.x, x):
            raise FEModelError(f"{label}: the stations x are not the rail's node x")
        arrays = []
        for what, value in (("values", values), ("slopes", slopes)):
            array = np.asarray(value, dtype=float)
            if array.ndim != 2 or array.shape[0] != x.size or array.shape[1] % 2:
                raise FEModelError(f"{label}: {what} must have shape ({x.size}, "
                                   f"2 n_modes), got {array.shape}")
            if not np.all(np.isfinite(array)):
                raise FEModelError(f"{label}: non-finite {what}")
            arrays.append(array)
        if arrays[0].shape != arrays[1].shape:
            raise FEModelError(f"{label}: values {arrays[0].shape} and slopes "
                               f"{arrays[1].shape} differ in shape")
        return cls(rail, _hermite_coefficients(rail.x, arrays[0], arrays[1]))

    @property
    def x(self) -> np.ndarray:
        """Nodes of the table's segments along the track [m] (the rail's nodes unless the
        table was resampled, e.g. by :meth:`on_foundation`)."""
        return self.rail.x if self.nodes is None else self.nodes

    def on_foundation(self, foundation: RailFoundation,
                      spacing: float = 0.125) -> ModalRailTable:
        """The rows of the rail lying on the deck through an elastic foundation.

        The rail displacement is the convolution :math:`w = g * f_H` of the deck's rail
        line displacement (this table's rows ``f``, zero beyond the deck ends: the
        abutments) with the Green's function of :class:`RailFoundation`. The result is
        sampled at a uniform grid of about ``spacing`` metres that reaches
        :attr:`RailFoundation.reach` beyond each deck end, with exact values and slopes at
        the grid nodes (Gauss–Legendre quadrature, 6 points per grid interval; the
        kernel's kink at zero falls on grid nodes) and the cubic Hermite interpolation
        between them.

        Parameters
        ----------
        foundation : RailFoundation
        spacing : float
            Target grid spacing [m], > 0 (the deck length is divided into equal intervals).

        Returns
        -------
        ModalRailTable
            Same rail and columns; nodes from ``x_start − reach`` to ``x_end + reach``.
        """
        if not isinstance(foundation, RailFoundation):
            raise FEModelError("on_foundation: foundation must be a RailFoundation")
        if not (np.isfinite(spacing) and spacing > 0):
            raise FEModelError(f"on_foundation: spacing must be > 0 m, got {spacing!r}")
        x0, x1 = float(self.x[0]), float(self.x[-1])
        n_deck = max(int(np.ceil((x1 - x0) / spacing)), 1)
        h = (x1 - x0) / n_deck
        n_out = int(np.ceil(foundation.reach / h))
        grid = x0 + h * np.arange(-n_out, n_deck + n_out + 1)
        gauss, weights = np.polynomial.legendre.leggauss(6)
        xi = (x0 + h * (np.arange(n_deck)[:, None] + 0.5 * (gauss + 1.0))).ravel()
        w = np.tile(0.5 * h * weights, n_deck)
        # deck rows at the quadrature points (none falls on a node: side is irrelevant)
        _, f = self.stacked(xi, n_derivatives=1)
        f = f[:, 0, :]
        # banded kernel matrices: grid node e, quadrature point q within the reach
        half = n_out + 2
        e = np.arange(grid.size)
        first = np.clip(e - n_out - half, 0, n_deck) * 6
        last = np.clip(e - n_out + half, 0, n_deck) * 6
        counts = last - first
        rows_idx = np.repeat(e, counts)
        cols_idx = np.repeat(first - np.r_[0, np.cumsum(counts)[:-1]], counts) + np.arange(
            counts.sum())
        dist = grid[rows_idx] - xi[cols_idx]
        shape = (grid.size, xi.size)
        value, slope = (sp.csr_matrix((foundation.kernel(dist, d) * w[cols_idx],
                                       (rows_idx, cols_idx)), shape=shape) @ f
                        for d in (0, 1))
        return ModalRailTable(self.rail, _hermite_coefficients(grid, value, slope), grid)

    @property
    def n_modes(self) -> int:
        return int(self.coefficients.shape[2] // 2)

    def stacked(self, x: ArrayLike, side: str = "right", n_derivatives: int = 3,
                by_derivative: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """The raw array behind :meth:`evaluate` (for solvers that want one buffer).

        Parameters
        ----------
        x : (n_x,) array_like
            Contact positions [m]; off-bridge positions give zero rows.
        side : {'right', 'left'}
            See :meth:`RailLine.locate`.
        n_derivatives : {1, 2, 3}
            Value only (the per-step update of position-level constraints), value and
            slope, or value, slope and curvature (default).
        by_derivative : bool
            Return the rows derivative first, ``(n_derivatives, n_x, 2 n_modes)``
            (contiguous in that order; for solvers that gather rows per derivative).

        Returns
        -------
        on_bridge : (n_x,) bool array
        rows : (n_x, n_derivatives, 2 n_modes) array
            ``rows[:, d, :n_modes]`` is the d-th x-derivative (d = 0, 1, 2) of the
            vertical rail displacement per modal coordinate, ``rows[:, d, n_modes:]`` the
            lateral.
        """
        x = np.atleast_1d(np.asarray(x, dtype=float))
        if not np.all(np.isfinite(x)):
            raise FEModelError(f"rail {self.rail.name!r}: contact positions must be finite")
        if side != "right" and side != "left":
            raise FEModelError(f"side must be 'right' or 'left', got {side!r}")
        xs = self.x
        on = (x >= xs[0]) & (x <= xs[-1])
        seg = np.searchsorted(xs[1:-1], x, side=_side(side))  # 0..n_segments-1, no clipping
        t = np.where(on, x - xs[seg], 0.0)
        seg = np.where(on, seg, xs.size - 1)             # off the bridge: the zero segment
        # powers[x, d, k] = d^d/dt^d t^k = _POWER_FACTORS[d, k] t^_POWER_EXPONENTS[d, k]
        if n_derivatives not in (1, 2, 3):
            raise FEModelError(f"n_derivatives must be 1, 2 or 3, got {n_derivatives!r}")
        powers = ((t[:, None, None] ** _POWER_EXPONENTS[:n_derivatives])
                  * _POWER_FACTORS[:n_derivatives])
        # a sum over the four powers per position (einsum: no small matrix product per x)
        coefficients = self.coefficients.take(seg, axis=0)
        if not by_derivative:
            return on, np.einsum("xdk,xkc->xdc", powers, coefficients)
        out = np.empty((n_derivatives, x.size, coefficients.shape[2]))
        return on, np.einsum("xdk,xkc->dxc", powers, coefficients, out=out)

    def evaluate(self, x: ArrayLike, side: str = "right") -> ModalRailRows:
        """Modal rail rows at contact positions, equal to ``rail.rows(x, side) @ phi``.

        Parameters
        ----------
        x : (n_x,) array_like
            Contact positions [m]; off-bridge positions give zero rows.
        side : {'right', 'left'}
            See :meth:`RailLine.locate`.

        Returns
        -------
        ModalRailRows
        """
        x = np.atleast_1d(np.asarray(x, dtype=float))
        on, out = self.stacked(x, side)
        m = self.n_modes
        return ModalRailRows(x, on, out[:, 0, :m], out[:, 1, :m], out[:, 2, :m],
                             out[:, 0, m:], out[:, 1, m:], out[:, 2, m:])
