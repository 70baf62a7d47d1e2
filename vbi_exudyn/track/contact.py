"""Moving rigid wheel–rail contacts of a :class:`~vbi_exudyn.problem.VBIProblem`, in numbers.

This module knows nothing of Exudyn: it turns a problem and a time into the data of the
position-level contact constraints, so that the Exudyn engine
(:mod:`vbi_exudyn.solvers.exudyn.solver`) only copies arrays into its constraint objects, and the
constraint drift of a result can be checked independently.

Constraints (problem.py, DESIGN.md)
-----------------------------------
Every contact group ``c`` (a wheelset of a 31-DOF vehicle, the contact point of a sprung
mass) has ``k`` scalar constraints written as

.. math:: A_c\\, u_c - R_c(x_c)\\, q = r_c(x_c),

with ``u_c`` the vehicle coordinates the contact acts on (from the reference
configuration), ``q`` the bridge modal coordinates, ``R_c`` the modal rail rows at the
contact position ``x_c = x_c(t)`` (zero rows off the bridge: rigid ground) and ``r_c``
the irregularity:

* 31-DOF wheelset, ``k = 3`` (left normal, right normal, lateral):
  ``A u = (z_w + b0 φ_w, z_w − b0 φ_w, y_w)``, ``R = (Φ_left, Φ_right, ½(Ψ_left +
  Ψ_right))`` with Φ the vertical and Ψ the lateral modal rail rows,
  ``r = (r_v + r_c/2, r_v − r_c/2, r_a)``;
* sprung mass, ``k = 1``: ``A u = z_contact``, ``R = Φ_left``, ``r = r_v + r_c/2`` (the
  left-rail profile: the single contact runs on the left rail line, problem.py);
* moving forces: no constraint; the load ``P`` acts on the bridge as the modal force
  ``−P Φ_left(x)ᵀ``.

With a rail transition (:attr:`VBIProblem.rail_transition_length` > 0) every row is
multiplied by the window s(x) of :meth:`VBIProblem.rail_window` (the rows of
:meth:`VBIProblem.rail_rows`, shared with the condensed solver). Only the values of the
rail rows enter the position-level (index-3) constraints; their x-derivatives are not
needed by the Exudyn engine. Only contacts on the bridge are evaluated, from the
per-segment cubic coefficients of :class:`bridge_fem.track.ModalRailTable` (one
``searchsorted`` and one batched product per rail and step, no loop over contacts).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


__all__ = ["ContactState", "RailContacts"]


@dataclass(frozen=True, eq=False)
class ContactState:
    """Contact data at one time.

    Attributes
    ----------
    t : float
        Time [s].
    x : (n_vehicles, n_axles) array
        Contact positions along the track [m].
    on_bridge : (n_vehicles, n_axles) bool array
        Contact point on the bridge (else rigid ground).
    rows : (n_vehicles, n_axles, k, n_modes) array
        Modal rail rows ``R_c`` [1/√kg] (zero off the bridge); ``k`` = 3, 1 or 0.
    rhs : (n_vehicles, n_axles, k) array
        Irregularity part ``r_c`` [m].
    """

    t: float
    x: np.ndarray
    on_bridge: np.ndarray
    rows: np.ndarray
    rhs: np.ndarray


def _table_values(table, x: np.ndarray, window: np.ndarray | None = None) -> np.ndarray:
    """Rail displacement per modal coordinate at ``x`` (values only), shape (n_x, 2 n_modes)
    ([:, :n] vertical, [:, n:] lateral), times the rail-transition window if given; zero
    off the rail."""
    xs = table.rail.x
    on = (x >= xs[0]) & (x <= xs[-1])
    seg = np.searchsorted(xs[1:-1], x, side="right")
    t = np.where(on, x - xs[seg], 0.0)
    seg = np.where(on, seg, xs.size - 1)                 # the all-zero extra segment
    powers = t[:, None] ** np.arange(4)                  # (n_x, 4)
    if window is not None:
        powers = powers * window[:, None]
    return np.einsum("nk,nkm->nm", powers, table.coefficients.take(seg, axis=0))


class RailContacts:
    """Contact rows and irregularity offsets of a problem at any time.

    Parameters
    ----------
    problem : VBIProblem

    Attributes
    ----------
    kind : {'vehicles', 'sprung_mass', 'moving_forces'}
    rows_per_contact : int
        3 (31-DOF wheelset), 1 (sprung mass) or 0 (moving force).
    n_modes : int
    """

    def __init__(self, problem) -> None:
        self.problem = problem
        self.kind = problem.kind
        self.rows_per_contact = {"vehicles": 3, "sprung_mass": 1, "moving_forces": 0}[self.kind]
        self.n_modes = problem.bridge.n_modes
        self._offsets = problem.axle_offsets
        self._shape = self._offsets.shape
        self._x_start = problem.track.x_start
        self._x_end = problem.track.x_end
        self._left = problem.track.left_table
        self._right = problem.track.right_table
        self._same_rails = self._left is self._right or (
            self._left.rail is self._right.rail)
        if self.kind == "moving_forces":
            self._loads = np.asarray(problem.train.loads, dtype=float)
        self._transition = problem.rail_transition_length > 0.0
        self._x0 = problem.track.x_start - problem.run_in - self._offsets
        self._speed = problem.speed

    # ---------------------------------------------------------------- kinematics
    def positions(self, t: float) -> np.ndarray:
        """Contact positions at time t [m], shape (n_vehicles, n_axles)
        (:meth:`VBIProblem.contact_x`)."""
        return self._x0 + self._speed * float(t)

    def _window(self, x: np.ndarray) -> np.ndarray | None:
        """Rail-transition window s(x) (None without a transition)."""
        return self.problem.rail_window(x)[0] if self._transition else None

    def on_bridge(self, x: np.ndarray) -> np.ndarray:
        """Contact points on the bridge (x_start <= x <= x_end)."""
        return (x >= self._x_start) & (x <= self._x_end)

    def state(self, t: float) -> ContactState:
        """Rows and offsets of every contact constraint at time t (rows with the rail
        transition window of :meth:`VBIProblem.rail_window`).

        Parameters
        ----------
        t : float
            Time [s].
        """
        x = self.positions(t)
        flat = x.ravel()
        n, k = self.n_modes, self.rows_per_contact
        on = self.on_bridge(x)
        rows = np.zeros((flat.size, k, n))
        if k == 0:
            return ContactState(float(t), x, on, rows.reshape(self._shape + (0, n)),
                                np.zeros(self._shape + (0,)))
        r_v, r_a, r_c = self.problem.irregularity.evaluate(flat).derivatives[:, 0, :]
        if k == 1:
            rhs = (r_v + 0.5 * r_c)[:, None]
        else:
            rhs = np.stack([r_v + 0.5 * r_c, r_v - 0.5 * r_c, r_a], axis=1)
        idx = np.flatnonzero(on.ravel())          # rows are zero off the bridge
        if idx.size:
            xb = flat[idx]
            window = self._window(xb)
            left = _table_values(self._left, xb, window)
            if k == 1:
                rows[idx, 0] = left[:, :n]
            else:
                right = (left if self._same_rails
                         else _table_values(self._right, xb, window))
                rows[idx, 0] = left[:, :n]
                rows[idx, 1] = right[:, :n]
                rows[idx, 2] = 0.5 * (left[:, n:] + right[:, n:])
        return ContactState(float(t), x, on, rows.reshape(self._shape + (k, n)),
                            rhs.reshape(self._shape + (k,)))

    def irregularity_slope(self, t: float) -> np.ndarray:
        """x-derivative of the irregularity part r_c of every constraint at time t [-],
        shape (n_vehicles, n_axles, k) (the constraint velocity on rigid ground is
        ``v`` times this)."""
        x = self.positions(t).ravel()
        k = self.rows_per_contact
        if k == 0:
            return np.zeros(self._shape + (0,))
        r_v, r_a, r_c = self.problem.irregularity.evaluate(x).derivatives[:, 1, :]
        if k == 1:
            out = (r_v + 0.5 * r_c)[:, None]
        else:
            out = np.stack([r_v + 0.5 * r_c, r_v - 0.5 * r_c, r_a], axis=1)
        return out.reshape(self._shape + (k,))

    # ------------------------------------------------------------- moving forces
    def moving_load_modal_force(self, t: float) -> np.ndarray:
        """Modal force of the moving axle loads at time t, ``−Σ P_k Φ_left(x_k)``
        [N/√kg... i.e. N m/(m √kg)], shape (n_modes,). Zero for other kinds."""
        if self.kind != "moving_forces":
            return np.zeros(self.n_modes)
        x = self.positions(t).ravel()
        rows = _table_values(self._left, x, self._window(x))[:, :self.n_modes]
        return -(self._loads @ rows)

    # ------------------------------------------------------------------- checks
    def residual(self, state: ContactState, vehicle_contact_coordinates: np.ndarray,
                 q: np.ndarray) -> np.ndarray:
        """Position-level residual ``A u − R q − r`` [m] of every constraint.

        Parameters
        ----------
        state : ContactState
            Rows and offsets at the time of ``q``.
        vehicle_contact_coordinates : (n_vehicles, n_axles, k) array
            ``A u`` of every contact (e.g. ``z_w ± b0 φ_w``, ``y_w``) [m].
        q : (n_modes,) array
            Modal coordinates.
        """
        if state.rows.shape[-2] == 0:
            return np.zeros(self._shape + (0,))
        return vehicle_contact_coordinates - state.rows @ q - state.rhs

