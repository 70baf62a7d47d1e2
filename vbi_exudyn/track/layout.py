r"""The contact layout: which constraint rows a train has, and what they see of the track.

This is the one description of the moving rigid contacts that both solvers use (DESIGN.md
"Contact"). A vehicle model declares its *local* rows (:class:`ContactRows`: per row the
axle it belongs to, the weights of the left and right rail rows, the weights of the
irregularity components, and how its multiplier maps to the wheel forces P and Q);
:class:`ContactLayout` places the rows of every vehicle of a train on the track at any
time and evaluates, for the rows on the bridge, the rail rows (value, slope, curvature)
through the one rail-row evaluator :meth:`bridge_fem.track.ModalRailTable.stacked`, with
the rail-transition window applied.

Constraint rows
---------------
Row ``c`` of a vehicle is the position-level constraint

.. math:: w_c^\mathsf T u = \sum_{s\in\{L,R\}} a_{cs}\, s(x)\, R_s^{(k_c)}(x)\, q
          + \rho_c^\mathsf T (r_v, r_a, r_c)(x),

with ``u`` the vehicle DOFs, ``w_c`` column ``c`` of the vehicle's contact matrix W,
``x`` the position of the row's axle, ``R_s^{(k)}`` the vertical (k = 0) or lateral
(k = 1) rail row of rail s per modal coordinate (zero off the bridge), ``a_cs`` the rail
weights, ``s(x)`` the rail-transition window (:meth:`VBIProblem.rail_window`) and ρ the
irregularity weights. The 31-DOF wheelset has three rows: normal left
``z_w + b0 φ_w = w_L + r_v + r_c/2``, normal right ``z_w − b0 φ_w = w_R + r_v − r_c/2``,
lateral ``y_w + r0 φ_w = ½ (v_L + v_R) + r_a`` (at the rail head); a sprung mass one
(``z_contact = w_L + r_v + r_c/2``); moving axle loads none (their load enters the bridge
force).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bridge_fem.track import ModalRailTable
from vbi_exudyn._util.arrays import frozen_array
from vbi_exudyn.errors import InputError

__all__ = ["ContactRows", "ContactLayout", "windowed_rows", "VERTICAL", "LATERAL"]

#: Row components: vertical (normal) and lateral rail rows.
VERTICAL, LATERAL = 0, 1


def windowed_rows(rows: np.ndarray, window: np.ndarray) -> np.ndarray:
    """Rail rows times the rail-transition window, derivatives by the product rule.

    Parameters
    ----------
    rows : (n_d, n_x, n_cols) array
        Value, slope, curvature (the first ``n_d`` of them) of rows f at n_x positions.
    window : (3, n_x) array
        s, s', s'' at the same positions (:meth:`VBIProblem.rail_window`).

    Returns
    -------
    (n_d, n_x, n_cols) array
        s f, s' f + s f', s'' f + 2 s' f' + s f''.
    """
    s0, s1, s2 = (w[:, None] for w in window)
    out = [s0 * rows[0]]
    if rows.shape[0] > 1:
        out.append(s1 * rows[0] + s0 * rows[1])
    if rows.shape[0] > 2:
        out.append(s2 * rows[0] + 2.0 * s1 * rows[1] + s0 * rows[2])
    return np.stack(out)


@dataclass(frozen=True, eq=False)
class ContactRows:
    """The contact rows of one vehicle (its local layout).

    Attributes
    ----------
    labels : tuple of str
        One label per row (e.g. ``"wheelset1.normal_left"``).
    axle : (n_rows,) int array
        Axle (0-based, front to rear) of each row.
    component : (n_rows,) int array
        :data:`VERTICAL` or :data:`LATERAL` rail row.
    rail_weights : (n_rows, 2) array
        Weights of the left (+y) and right rail rows [-].
    irregularity_weights : (n_rows, 3) array
        Weights of the vertical profile r_v, alignment r_a and cross level r_c [-].
    wheel_force_map : (n_rows, 3) array
        Row ``c`` adds ``λ_c × map[c]`` to (P_left, P_right, Q) of its axle: the force of
        the rail on the wheels (DESIGN.md signs).
    """

    labels: tuple[str, ...]
    axle: np.ndarray
    component: np.ndarray
    rail_weights: np.ndarray
    irregularity_weights: np.ndarray
    wheel_force_map: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.labels)
        object.__setattr__(self, "labels", tuple(self.labels))
        object.__setattr__(self, "axle", frozen_array(np.reshape(self.axle, n), dtype=np.int64))
        object.__setattr__(self, "component",
                           frozen_array(np.reshape(self.component, n), dtype=np.int64))
        for name in ("rail_weights", "irregularity_weights", "wheel_force_map"):
            width = 2 if name == "rail_weights" else 3
            object.__setattr__(self, name, frozen_array(
                np.reshape(np.asarray(getattr(self, name), dtype=float), (n, width))))

    @property
    def n_rows(self) -> int:
        return len(self.labels)

    @classmethod
    def empty(cls) -> ContactRows:
        """No contact rows (a moving axle load)."""
        return cls((), np.zeros(0), np.zeros(0), np.zeros((0, 2)), np.zeros((0, 3)),
                   np.zeros((0, 3)))

    def rows_of_axle(self, n_axles: int) -> np.ndarray:
        """(n_axles, k) row indices of every axle, in row order (k rows per axle)."""
        if self.n_rows == 0:
            return np.zeros((n_axles, 0), dtype=np.int64)
        groups = [np.flatnonzero(self.axle == a) for a in range(n_axles)]
        if len({g.size for g in groups}) != 1:
            raise InputError("contact rows: every axle must have the same number of rows")
        return np.array(groups, dtype=np.int64)


class ContactLayout:
    """The contact rows of a whole train on the track (the source both solvers use).

    Parameters
    ----------
    rows : ContactRows
        The local rows of one vehicle (every vehicle of a train has the same layout).
    n_vehicles : int
    axle_offsets : (n_vehicles, n_axles) array
        Axle positions behind the first axle of the train [m].
    x_first_axle : callable
        ``t -> x`` of the first axle [m] (``x_start − run_in + v t``).
    speed : float
        [m/s].
    left_table, right_table : ModalRailTable
        Rail tables of the left (+y) and right rail in the solver's bridge basis (modal
        coordinates, or nodal FE DOFs).
    x_range : (float, float)
        Bridge start and end along the track [m]; outside, the rails are rigid ground.
    window : callable or None
        ``x -> (3, n_x)`` rail-transition window s, s', s'' (None: no transition).
    irregularity : callable
        ``x -> (3, 3, *x.shape)`` irregularity derivatives, axes (component r_v / r_a /
        r_c, derivative order, ...) [m, -, 1/m] (``TrackIrregularity.evaluate(x)
        .derivatives``).

    Attributes
    ----------
    n_rows : int
        Constraint rows of the train; row ``c`` belongs to vehicle ``c // rows.n_rows``.
    row_axle : (n_rows,) int array
        Global axle index (``vehicle * n_axles + axle``) of each row.
    row_component, row_left, row_right : (n_rows,) arrays
        Component and rail weights of each row.
    row_irregularity : (n_rows, 3) array
    """

    def __init__(self, rows: ContactRows, n_vehicles: int, axle_offsets: np.ndarray,
                 x_first_axle: Callable[[np.ndarray], np.ndarray], speed: float,
                 left_table: ModalRailTable, right_table: ModalRailTable,
                 x_range: tuple[float, float],
                 window: Callable[[np.ndarray], np.ndarray] | None,
                 irregularity: Callable[[np.ndarray], np.ndarray]) -> None:
        self.rows = rows
        self.n_vehicles = int(n_vehicles)
        self.axle_offsets = np.asarray(axle_offsets, dtype=float)
        self.n_axles = int(self.axle_offsets.shape[1])
        self._x_first = x_first_axle
        self.speed = float(speed)
        self.left_table, self.right_table = left_table, right_table
        self.same_rails = left_table is right_table or left_table.rail is right_table.rail
        self.x_start, self.x_end = float(x_range[0]), float(x_range[1])
        self._window = window
        self._irregularity = irregularity
        nr = rows.n_rows
        self.n_rows = self.n_vehicles * nr
        self.row_axle = (np.repeat(np.arange(self.n_vehicles), nr) * self.n_axles
                         + np.tile(rows.axle, self.n_vehicles))
        self.row_component = np.tile(rows.component, self.n_vehicles)
        self.row_left = np.tile(rows.rail_weights[:, 0], self.n_vehicles)
        self.row_right = np.tile(rows.rail_weights[:, 1], self.n_vehicles)
        self.row_irregularity = np.tile(rows.irregularity_weights, (self.n_vehicles, 1))
        self.axle_rows = rows.rows_of_axle(self.n_axles)        # (n_axles, k) local rows

    # ---------------------------------------------------------------- kinematics
    def positions(self, t: float | np.ndarray) -> np.ndarray:
        """Axle positions at time(s) t [m], shape ``t.shape + (n_vehicles, n_axles)``."""
        t = np.asarray(t, dtype=float)
        return np.asarray(self._x_first(t))[..., None, None] - self.axle_offsets

    def on_bridge(self, x: np.ndarray) -> np.ndarray:
        """Positions on the bridge (x_start <= x <= x_end)."""
        return (x >= self.x_start) & (x <= self.x_end)

    # ------------------------------------------------------------- irregularity
    def irregularity(self, x_axles: np.ndarray) -> np.ndarray:
        """Irregularity part of every row and its x-derivatives at axle positions.

        Parameters
        ----------
        x_axles : (..., n_vehicles * n_axles) array
            Positions of every axle [m] (flattened vehicle-major).

        Returns
        -------
        (..., n_rows, 3) array
            ``ρ_cᵀ r^{(d)}(x)`` for d = 0, 1, 2 [m, -, 1/m].
        """
        x = np.asarray(x_axles, dtype=float)
        if self.n_rows == 0:
            return np.zeros(x.shape[:-1] + (0, 3))
        at = self._irregularity(x)               # (component, order, ..., n_x)
        return np.ascontiguousarray(np.einsum("do...c,cd->...co", at[..., self.row_axle],
                                              self.row_irregularity))

    # ---------------------------------------------------------------- rail rows
    def rail_rows(self, x_axles: np.ndarray, row_index: np.ndarray,
                  n_derivatives: int = 3) -> np.ndarray:
        """Rail rows of the given constraint rows (their axles on the bridge), window applied.

        The one rail-row evaluator: :meth:`ModalRailTable.stacked` at the axle positions,
        the row's component and rail weights, then the transition window by the product
        rule (:func:`windowed_rows`).

        Parameters
        ----------
        x_axles : (n_vehicles * n_axles,) array
            Positions of every axle at one time [m].
        row_index : (n_sel,) int array
            Rows to evaluate (normally those whose axle is on the bridge).
        n_derivatives : {1, 2, 3}
            Value only, value and slope, or value, slope and curvature.

        Returns
        -------
        (n_derivatives, n_sel, n_cols) array
            Rows per bridge coordinate [1/√kg for modes; -, 1/m per derivative].
        """
        row_index = np.asarray(row_index, dtype=np.int64)
        return self._rows(x_axles, self.row_axle[row_index], self.row_component[row_index],
                          self.row_left[row_index], self.row_right[row_index], n_derivatives)

    def load_rows(self, x_axles: np.ndarray, axle_index: np.ndarray,
                  n_derivatives: int = 3) -> np.ndarray:
        """Rows of the left rail line's vertical displacement under the given axles (where
        moving axle loads act), window applied; zero off the bridge. Shape
        (n_derivatives, n_sel, n_cols)."""
        axle_index = np.asarray(axle_index, dtype=np.int64)
        n = axle_index.size
        return self._rows(x_axles, axle_index, np.full(n, VERTICAL), np.ones(n), np.zeros(n),
                          n_derivatives)

    def history_rows(self, X: np.ndarray, n_derivatives: int = 1) -> np.ndarray:
        """Rail rows of every constraint row (moving axle loads: of every axle, as
        :meth:`load_rows`) at every time, zero off the bridge, in one vectorised call.

        Parameters
        ----------
        X : (n_t, n_vehicles * n_axles) array
            Axle positions at each time [m] (:meth:`positions`, flattened per time).

        Returns
        -------
        (n_derivatives, n_t, n, n_cols) array
            ``n`` = :attr:`n_rows`, or the number of axles for moving axle loads.
        """
        X = np.asarray(X, dtype=float)
        n = self.n_rows if self.n_rows else X.shape[1]
        t_idx, r_idx, B = self.rows_on_bridge(X, n_derivatives)
        out = np.zeros((n_derivatives, X.shape[0], n, B.shape[2]))
        out[:, t_idx, r_idx] = B
        return out

    def rows_on_bridge(self, X: np.ndarray, n_derivatives: int = 3
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rail rows of the constraint rows on the bridge (moving axle loads: of the axles
        on the bridge, as :meth:`load_rows`) at a block of times, in one vectorised call.

        Parameters
        ----------
        X : (n_t, n_vehicles * n_axles) array
            Axle positions at each time [m] (:meth:`positions`, flattened per time).
        n_derivatives : {1, 2, 3}

        Returns
        -------
        t_idx, row_idx : (n_on,) int arrays
            The (time, row) pairs on the bridge, time-major, rows ascending within a time.
        B : (n_derivatives, n_on, n_cols) array
            Their rows, as :meth:`rail_rows` (:meth:`load_rows`) gives them at one time.
        """
        X = np.asarray(X, dtype=float)
        t_idx, r_idx, flat, comp, w_left, w_right = self._pairs(X)
        # the rows of one axle at one time share its position: _rows evaluates it once
        return t_idx, r_idx, self._rows(X.ravel(), flat, comp, w_left, w_right,
                                        n_derivatives)

    def _pairs(self, X: np.ndarray) -> tuple[np.ndarray, ...]:
        """(t_idx, row_idx, index of the pair's axle position in X.ravel(), component,
        w_left, w_right) of the (time, row) pairs on the bridge."""
        n_x = X.shape[1]
        if self.n_rows == 0:
            axle = np.arange(n_x)
            comp, w_left, w_right = np.full(n_x, VERTICAL), np.ones(n_x), np.zeros(n_x)
        else:
            axle, comp = self.row_axle, self.row_component
            w_left, w_right = self.row_left, self.row_right
        t_idx, r_idx = np.nonzero(self.on_bridge(X)[:, axle])
        return (t_idx, r_idx, t_idx * n_x + axle[r_idx], comp[r_idx], w_left[r_idx],
                w_right[r_idx])

    def pairs_on_bridge(self, X: np.ndarray) -> tuple[np.ndarray, ...]:
        """The (time, row) pairs on the bridge of a block of times and what their rail rows
        depend on (:meth:`rows_on_bridge` evaluates them; a compiled evaluator may too).

        Parameters
        ----------
        X : (n_t, n_vehicles * n_axles) array
            Axle positions at each time [m].

        Returns
        -------
        t_idx, row_idx : (n_on,) int arrays
            Time-major, rows ascending within a time (moving axle loads: axles).
        x : (n_on,) array
            Position of each pair's axle [m].
        component : (n_on,) int array
            :data:`VERTICAL` or :data:`LATERAL`.
        w_left, w_right : (n_on,) arrays
            Weights of the left and right rail rows.
        """
        X = np.asarray(X, dtype=float)
        t_idx, r_idx, flat, comp, w_left, w_right = self._pairs(X)
        return t_idx, r_idx, X.ravel()[flat], comp, w_left, w_right

    @property
    def has_window(self) -> bool:
        """The rows carry a rail-transition window (:func:`windowed_rows`)."""
        return self._window is not None

    def _rows(self, x_axles: np.ndarray, axle: np.ndarray, comp: np.ndarray,
              w_left: np.ndarray, w_right: np.ndarray, n_derivatives: int) -> np.ndarray:
        n_cols = self.left_table.coefficients.shape[2] // 2
        if axle.size == 0:
            return np.zeros((n_derivatives, 0, n_cols))
        axles, pos = np.unique(axle, return_inverse=True)
        x = np.asarray(x_axles, dtype=float)[axles]
        # row r takes component comp[r] of its axle: entry 2 pos + comp of the tables below
        pick = 2 * pos + comp

        def component_rows(table: ModalRailTable) -> np.ndarray:
            _, stacked = table.stacked(x, n_derivatives=n_derivatives,
                                       by_derivative=True)   # (d, n_x, 2 n_cols)
            return stacked.reshape(n_derivatives, 2 * x.size, n_cols).take(pick, axis=1)

        left = component_rows(self.left_table)
        if self.same_rails:
            B = (w_left + w_right)[:, None] * left
        else:
            B = w_left[:, None] * left + w_right[:, None] * component_rows(self.right_table)
        if self._window is None:
            return B
        return windowed_rows(B, self._window(x)[:, pos])

    def wheel_forces(self, multipliers: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Wheel forces from the row multipliers (rail on wheel, DESIGN.md signs).

        Parameters
        ----------
        multipliers : (..., n_rows) array
            Contact forces λ of every row [N].

        Returns
        -------
        P : (..., n_vehicles, n_axles, 2) array
            Normal force on the left and right wheel [N], > 0 pressing.
        Q : (..., n_vehicles, n_axles) array
            Lateral force of the rails on the wheelset [N], +y.
        """
        lam = np.asarray(multipliers, dtype=float)
        lead = lam.shape[:-1]
        per_vehicle = lam.reshape(lead + (self.n_vehicles, self.rows.n_rows))
        onehot = np.zeros((self.rows.n_rows, self.n_axles))
        onehot[np.arange(self.rows.n_rows), self.rows.axle] = 1.0
        # (..., v, r) × (r, a) × (r, 3) -> (..., v, a, 3)
        out = np.einsum("...vr,ra,rk->...vak", per_vehicle, onehot, self.rows.wheel_force_map)
        return np.ascontiguousarray(out[..., :2]), np.ascontiguousarray(out[..., 2])

