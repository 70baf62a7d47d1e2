r"""Direct solver of the condensed VBI equations (the paper's Eqs. 3–6), Newmark in time.

(Longer than 600 lines on purpose: a third of it is the derivation below, which DESIGN.md
asks to keep next to the code that implements it; the bridge block is in ``bridge.py``.)

The vehicles and the bridge are coupled by rigid wheel–rail contacts imposed at the
*acceleration* level, as in Zeng & Dimitrakopoulos (section 2.3). This module derives
the condensed equations with the sign conventions of DESIGN.md and of
:mod:`vbi_exudyn.problem`, then integrates them with the Newmark method so that every
step costs a few small dense operations plus one solve with a prefactorised bridge
matrix. Registered as ``"condensed"`` (:func:`vbi_exudyn.solvers.solve`); the bridge
block is a :class:`~vbi_exudyn.solvers.condensed.bridge.BridgeOperator`.

Notation
--------
``u = [u_V; u_B]``: all vehicle DOFs (block j = vehicle j, 31-DOF order of DESIGN.md, or
``(z_sprung, z_contact)`` for a sprung mass) and the bridge coordinates (modal
coordinates q [√kg m] of the mass-normalised modes, or the free FE DOFs). M, C, K are
block diagonal: one block per vehicle, and the bridge block (``I``, ``diag 2ζω``,
``diag ω²`` for the modal bridge; the sparse FE matrices with Rayleigh damping
``α M + β K`` otherwise). Primes are derivatives along the track coordinate x, dots
derivatives in time, v the (constant) train speed, h the time step.

Constraint (position level)
---------------------------
Each contact row i (DESIGN.md: two normal rows and one lateral row per wheelset, one
vertical row per sprung mass) reads, at the contact position ``x_i(t) = x_i(0) + v t``,

.. math:: g_i(u, t) = a_i^T u_V - b_i(x_i)^T u_B - r_i(x_i) = 0,

* ``a_i`` — the constant vehicle column (``VehicleModel.contact_matrix``:
  ``z_w ± b0 φ_w`` for the left/right wheel, ``y_w`` for the lateral row; ``z_contact``
  for a sprung mass);
* ``b_i(x)ᵀ u_B`` — the rail displacement under the contact: the vertical rail row of
  the left / right rail, or the mean of the two lateral rail rows (the rows of
  :class:`bridge_fem.track.RailLine` or their modal form ``row · Φ``); zero off the
  bridge (rigid ground);
* ``r_i(x)`` — the irregularity: ``r_v + r_c/2`` (left wheel, and the single contact of a
  sprung mass, which runs on the left rail line), ``r_v − r_c/2`` (right wheel), ``r_a``
  (lateral row); positive up / +y.

With the paper's direction matrix (one *column* per constraint)
``W = [W_V; −B_0ᵀ]``, ``W_V = [a_i]``, ``B_0 = [b_iᵀ]`` (rows), the constraints are
``g = Wᵀ u − r = 0``. The vehicles live in a frame moving with the train (Galilean, v
constant), so only the bridge part of W depends on time, through x: ``dW/dt = v W'`` with
``W' = [0; −B_1ᵀ]``, ``W'' = [0; −B_2ᵀ]``, ``B_1 = dB_0/dx``, ``B_2 = d²B_0/dx²``.

Velocity and acceleration levels
--------------------------------
Differentiating ``g(u(t), t)`` twice along the motion (chain rule, ``ẋ = v``):

.. math::

    \dot g = W^T \dot u + v W'^T u - v r',\qquad
    \ddot g = W^T \ddot u + 2 v W'^T \dot u + v^2 W''^T u - v^2 r''.

(The factor 2: differentiating ``ġ`` gives ``v W'ᵀ u̇`` once from its term ``Wᵀ u̇``
(through x) and once from ``v W'ᵀ u`` (through u). The irregularity enters as ``v r'``
and ``v² r''``: the wheel sees the profile's slope times v as a vertical velocity and
its curvature times v² as an acceleration.) Rigid contact at
the acceleration level, ``g̈ = 0``, is therefore

.. math:: W^T \ddot u + 2 v W'^T \dot u + v^2 W''^T u = v^2 r''.   \qquad (A)

Condensation (the paper's Eq. 5–6)
----------------------------------
Equations of motion (Eq. 3) with λ the contact forces of the rails on the wheels
(normal P > 0 pressing, lateral Q in +y; ``W λ`` pushes the wheels up / sideways and the
rails down / the other way):

.. math:: M \ddot u + C \dot u + K u = F + W \lambda.

Solve for ``ü = M⁻¹(F + Wλ − Cu̇ − Ku)``, insert in (A) and solve for λ with
``G = Wᵀ M⁻¹ W`` (its inverse is the mass activated by the contact):

.. math:: \lambda = G^{-1}\left[v^2 r'' - 2 v W'^T \dot u - v^2 W''^T u
          - W^T M^{-1} (F - C \dot u - K u)\right].

Back in the equations of motion, with ``Π = E − W G⁻¹ Wᵀ M⁻¹``:

.. math::

    M \ddot u + C^* \dot u + K^* u = F^*,\quad
    C^* = \Pi C + 2 v W G^{-1} W'^T,\quad
    K^* = \Pi K + v^2 W G^{-1} W''^T,\quad
    F^* = \Pi F + v^2 W G^{-1} r''.

Signs: the velocity and stiffness terms carry ``+`` (they move to the left-hand side
from (A)); the irregularity term carries ``+ v² W G⁻¹ r''`` because the rail height is
*deflection + r* with r positive up (DESIGN.md). The paper prints ``− v² W G⁻¹ r_c''``:
its irregularity is the opposite quantity (a gap measured from the wheel to the rail);
the physics is the same — a rail that curves upwards (r'' > 0) presses the wheel harder
(see the single-wheel check in the tests: P = m (g + v² r'')).

Newmark integration and the Schur complement on the contact rows
----------------------------------------------------------------
Newmark (β, γ from ``CondensedOptions``; average acceleration β = 1/4, γ = 1/2 by
default) at ``t_{n+1}``: ``u = ũ + β h² a``, ``u̇ = ṽ + γ h a`` with the predictors
``ũ = u_n + h u̇_n + (½ − β) h² a_n``, ``ṽ = u̇_n + (1 − γ) h a_n``. Applying it to the
condensed equation ``M ü + C* u̇ + K* u = F*`` is *identical* to applying it to the
equations of motion and (A) together at ``t_{n+1}`` and eliminating λ (both are linear
in the unknowns and (5) is obtained from them by the same elimination); the solver uses
the second form, which never needs ``M⁻¹`` (a 1-DOF sprung mass has a massless contact
point) nor the dense, non-symmetric C*, K*:

.. math::

    A a - W \lambda = R := F - C \tilde v - K \tilde u,\qquad
    A = M + \gamma h C + \beta h^2 K,

.. math::

    \hat W^T a = s := v^2 r'' - 2 v W'^T \tilde v - v^2 W''^T \tilde u,\qquad
    \hat W^T = W^T + 2 v \gamma h W'^T + v^2 \beta h^2 W''^T .

A is constant and block diagonal: each vehicle block (31 × 31) is factorised once
(Cholesky), the modal bridge block is diagonal, the FE bridge block is a sparse LU
computed once. Eliminating ``a = A⁻¹(R + W λ)`` gives the contact system of the size of
the number of contact rows n_c (Schur complement; the time-varying part has rank n_c):

.. math::

    S \lambda = s - \hat W^T A^{-1} R,\qquad
    S = \hat W^T A^{-1} W = \underbrace{W_V^T A_V^{-1} W_V}_{\text{constant, per vehicle}}
        + \hat B A_B^{-1} B_0^T,\quad \hat B = B_0 + 2 v\gamma h B_1 + v^2\beta h^2 B_2 .

What is known before the first step is done once: the speed is constant, so every
contact position of the run is known, and the rail rows (value, slope, curvature) and
``B̂`` of a block of steps come from one vectorised evaluation (:class:`_RowBlocks`);
the vehicle part of a step is two constant linear maps per vehicle
(:meth:`CondensedSolver._vehicle_step_maps`), one matrix product each for a train of one
vehicle type. Per step: the bridge predictors and one bridge solve ``A_B⁻¹ R_B`` (a
division for the modal bridge; sparse triangular solves for FE), the vehicle map, the
rows of the step, ``B̂ A_B⁻¹ B_0ᵀ`` (``B̂ diag(d) B_0ᵀ`` for the modal bridge; for FE
through ``H = Eᵀ A_B⁻¹ E`` — the block of ``A_B⁻¹`` on the rail DOFs E, computed once
with ``Z = A_B⁻¹ E`` — restricted to the few DOFs the current rows touch), one dense LU
of S restricted to the vehicles that touch the bridge (a contiguous range; the others
keep their constant ``S_V`` block, inverted once), and the updates
``a_V = A_V⁻¹(R_V + W_V λ)``, ``a_B = A_B⁻¹R_B − A_B⁻¹ B_0ᵀ λ`` (``Z`` rows for FE).
On the full FE bridge the ordinary steps (no event; ``CondensedOptions.compiled``)
never form ``Z B_0ᵀ λ`` or the re-seat's corrections: what the contact system and the
re-seat need of the bridge is its state on the rail DOFs of the rows, obtained through
``H``, and the new state is kept as ``x − Z p`` (``p`` over the rail DOFs,
:attr:`CondensedState.bridge_pending`). The next step's ``R_B`` then gains
``α M Z c_v + K Z (c_u + β_R c_v) = E e + M Z d`` (``A_B Z = E``; ``c_u``, ``c_v`` the
predictors' corrections), one LU solve for ``Z d``; the corrections are applied (one
solve with three columns) every :attr:`CondensedSolver.PENDING_STEPS` steps, at the
events and whenever a step is taken outside :meth:`CondensedSolver.run`
(:meth:`CondensedSolver._fe_free_acceleration`, :meth:`CondensedSolver._finish_fe_step`).
No factorisation of the whole system happens in the time loop. The equivalence with
the dense Eq. (6) is checked in the tests (:meth:`CondensedSolver.dense_condensed_system`).
The small dense algebra runs with single-threaded BLAS (thread start-up costs more than
it saves at these sizes); ``scenarios/benchmarks/main_job.py`` prints the timings.

Contact forces, drift, stabilisation
------------------------------------
λ_{n+1} is the multiplier of the step (``wheel_normal_force`` = the normal rows,
``wheelset_lateral_force`` = the lateral rows). Because only (A) is imposed, the
position-level residual ``g_{n+1} = W_Vᵀ u_V − B_0 u_B − r`` drifts:

* on rigid ground, by the Newmark error of the double integration of the contact
  acceleration, bounded and of order ``h² |v² r''|`` (a few µm at 300 km/h, dt = 1 ms,
  German low-interference irregularity down to 1 m wavelength) — provided the
  irregularity starts from zero (run-in ramp): a train started inside the profile
  carries a velocity offset of the trapezoidal rule and drifts linearly;
* on the deck, *secularly* and to first order in h: the rail rows are cubic Hermite
  along the rail (C1), their curvature jumps at every rail node, and a wheel crossing a
  node sees a jump of ``v² w''`` in (A) that the trapezoidal rule integrates with an
  O(h) velocity error — under the moving load these errors do not cancel (measured on
  the arch, one vehicle, dt = 1 ms: about 1 mm over the crossing, proportional to h);
* at the deck ends, where the rows jump (see below).

``CondensedOptions.constraint_projection`` chooses the remedy (``constraint_drift`` records
``max_i |g_i|`` after it, at every output time):

* ``'every_step'`` (default): after every Newmark step the state is re-seated on the
  position and velocity constraints (below); the drift stays at round-off, the per-step
  corrections are recorded in ``result.diagnostics.values``
  (``max_position_correction_m``, of order 1e-6 m at dt = 1 ms on the arch); the
  accelerations and forces of the step are kept (they satisfy (A)). Cost: one more
  Schur product and a Cholesky factorisation (``Wᵀ A⁻¹ W`` is symmetric positive
  definite) per step;
* ``'events'``: re-seating only at the deck entry/exit steps — the pure
  acceleration-level scheme of the paper otherwise (ten vehicles on the arch, dt = 1 ms:
  drift up to 3e-4 m, car-body accelerations 2 % off the projected run);
* ``'none'``: never (studies of the drift only: velocity errors picked up on the deck
  are kept on the rigid ground behind it; several cm on the ten-vehicle run).

Optional Baumgarte stabilisation (``CondensedOptions.baumgarte_alpha`` = α, ``baumgarte_beta``
= β_b, both [1/s], 0 = off, the default) imposes ``g̈ + 2 α ġ + β_b² g = 0`` instead of
``g̈ = 0``, implicitly at ``t_{n+1}``: with the Newmark relations the coefficient of
``W_Vᵀ a_V`` becomes ``c0 = 1 + 2αγh + β_b²βh²``, ``B̂ = c0 B_0 + 2v(γh + αβh²) B_1 +
v²βh² B_2``, and the predicted parts of ġ and g enter the right-hand side. It combines
with any projection. With ``'events'``, α = β_b = 100 1/s keeps the secular drift of
the arch runs near 1e-5 m and leaves bridge and car body unchanged; gains of order 1/h
and above make the contact forces noisy (the scheme approaches an index-3 one).

Re-seating, entry to and exit from the bridge (events)
------------------------------------------------------
The re-seat corrects the positions (``δu = A⁻¹ W μ``, ``Wᵀ A⁻¹ W μ = −g``), then the
velocities (``δu̇ = A⁻¹ W ν``, ``Wᵀ A⁻¹ W ν = −ġ``) with the Newmark matrix A as metric
(→ M as h → 0) and the same Schur machinery. Where a contact passes from rigid ground
onto the deck or back, the rail rows are not smooth: the rail slope jumps (end rotation
of a deflected span) and, if the rail nodes at the deck end are not supported (the
arch's end crossbeam deflects: about 0.3 mm under an axle 2.5 m inside), the rail
height jumps. A rigid contact then needs an impulse (slope jump) or an instantaneous
displacement (height jump) that no acceleration-level constraint can express. At every
step where a contact changed between ground and deck the re-seat is done whatever the
projection setting (except ``'none'``); the velocity correction is then the perfectly
plastic impact of rigid-body mechanics, ν [N s] its impulse, and ν/h (the mean force
over the step) is added to the step's contact forces; the accelerations and forces are
recomputed for the re-seated state. The position re-seat is a kinematic correction and
adds no force. The events and the residuals removed are listed in
``result.diagnostics`` (events and ``values``). With the rail on its foundation
(``VBIProblem.rail_foundation``, the default) the rows fade out smoothly beyond the deck
ends, and with a transition window (``rail_transition_length`` > 0: ``s f``,
``s' f + s f'``, ``s'' f + 2 s' f' + s f''``, :meth:`VBIProblem.rail_window`) they vanish
at the ends; either way the rail is continuous where a contact is coupled or released and
the events remove only round-off-sized residuals.

Initial state
-------------
The bridge is at rest (``u_B = u̇_B = 0``, its own dead load is not part of the model).
Each vehicle is in static equilibrium under gravity and the vehicle external loads on the
rigid run-in with the irregularity at its t = 0 contact positions
(``K_V u = F_V + W_V λ``, ``W_Vᵀ u = r``), with the quasi-static velocity
``K_V u̇ = W_V λ̇``, ``W_Vᵀ u̇ = v r'`` (zero with a run-in ramp); the initial
accelerations and forces solve the equations of motion with (A) at t = 0 (mass metric,
per-vehicle saddle systems, which also hold for the massless contact point of a 1-DOF
sprung mass), coupled through the bridge if a contact already stands on it.

Outputs
-------
Bridge points: ``Φ[dof] q`` (modal) or the FE DOF directly ('condensed-fe', whose
``modal_*`` fields are the modal projections ``Φᵀ M u_B`` of the FE solution).
Car-body accelerations are those of points on the car body's longitudinal axis at the
height of its centre of mass: the centre, and above the bogie centres
(``x = ±half_bogie_distance``): ``ÿ ± l ψ̈``, ``z̈ ∓ l θ̈``. Moving forces (AxleLoads)
have no DOF: each pushes the left rail line down with its load; their "contact force"
is the load and their drift 0. Sprung masses report ``(z_sprung,)``, or
``(z_sprung, z_unsprung)`` when any vehicle of the train has an unsprung mass (a 1-DOF
vehicle then reports its massless contact point as the second coordinate); their
car-body slots hold the sprung mass's vertical acceleration (lateral 0).
``static_wheel_load`` has the shape (n_vehicles, n_axles, 2) of the force fields
(single contacts repeated in [..., 1]).

The full-FE variant applies an external bridge load given as modal forces f(t)
(``ExternalLoads.bridge_modal_force``) as the nodal load ``M Φ f(t)``, the load in the
span of the modes with that modal projection. It uses the consistent mass matrix (the
default of :func:`bridge_fem.modal.modal_analysis`).
"""
from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.linalg.lapack import dgetrf as _getrf
from scipy.linalg.lapack import dgetrs as _getrs
from scipy.linalg.lapack import dpotrf as _potrf
from scipy.linalg.lapack import dpotrs as _potrs

from vbi_exudyn._util.threads import single_threaded_blas
from vbi_exudyn.errors import InputError, SolverError
from vbi_exudyn.problem import VBIProblem
from vbi_exudyn.results.result import Diagnostics, SimulationResult
from vbi_exudyn.solvers.base import Solver, register
from vbi_exudyn.solvers.common import (
    DIVERGENCE_DISPLACEMENT,
    PhaseTimer,
    assemble_result,
    divergence,
    n_outputs,
    progress_bar,
    static_start,
    vehicle_blocks,
    vehicle_external_force,
)
from vbi_exudyn.solvers.condensed.bridge import (
    BridgeOperator,
    FEBridgeOperator,
    ModalBridgeOperator,
    Rows,
)
from vbi_exudyn.solvers.condensed.options import CondensedOptions

__all__ = ["CondensedSolver", "CondensedState"]

#: Steps whose divergence is checked at once (:meth:`CondensedSolver.run`).
_DIVERGENCE_BLOCK = 64

#: Bridge operator of each ``CondensedOptions.bridge_model``.
BRIDGE_OPERATORS: dict[str, type[ModalBridgeOperator] | type[FEBridgeOperator]] = {
    "modal": ModalBridgeOperator, "fe": FEBridgeOperator}


@dataclass
class CondensedState:
    """State of the coupled system at one time.

    Attributes
    ----------
    step : int
        Time-step index n (time ``n * dt``).
    u_vehicle, v_vehicle, a_vehicle : (n_vehicles, n_dof) arrays
        Internal vehicle DOFs [m, rad], velocities [m/s, rad/s], accelerations
        [m/s², rad/s²] (31 per vehicle; 2 per sprung mass: sprung mass and contact point
        or unsprung mass; 0 for moving forces).
    u_bridge, v_bridge, a_bridge : (n_bridge,) arrays
        Bridge coordinates (modal q [√kg m] or free FE DOFs [m, rad]) and their rates.
    forces : (n_contacts,) array
        Contact forces λ [N] in the layout's row order (per vehicle the columns of its
        contact matrix), including any event impulse / dt; the axle loads [N] of moving
        forces.
    drift : float
        max |position-level residual| over the contacts [m].
    bridge_pending : (6, n_rail) array or None
        Full FE bridge inside :meth:`CondensedSolver.run` only: corrections not yet
        applied, ``p = bridge_pending[:3]`` over every rail DOF and ``H p`` (rows 3–5);
        the bridge displacements, velocities and accelerations are ``(u_bridge,
        v_bridge, a_bridge) − Z p`` (``Z = A_B⁻¹ E``, E the rail DOFs, ``H = Eᵀ Z``;
        :meth:`CondensedSolver._fe_free_acceleration`). None: the fields are the bridge
        state.
    """

    step: int
    u_vehicle: np.ndarray
    v_vehicle: np.ndarray
    a_vehicle: np.ndarray
    u_bridge: np.ndarray
    v_bridge: np.ndarray
    a_bridge: np.ndarray
    forces: np.ndarray
    drift: float = 0.0
    bridge_pending: np.ndarray | None = None

    def copy(self) -> CondensedState:
        """Deep copy."""
        return CondensedState(self.step, self.u_vehicle.copy(), self.v_vehicle.copy(),
                              self.a_vehicle.copy(), self.u_bridge.copy(),
                              self.v_bridge.copy(), self.a_bridge.copy(), self.forces.copy(),
                              self.drift, None if self.bridge_pending is None
                              else self.bridge_pending.copy())

class _RowBlocks:
    """The bridge rows of every step, evaluated for blocks of steps in one call each.

    The speed is constant, so every contact position of the run is known before the first
    step (:attr:`CondensedSolver.X`): the rows of the (step, row) pairs on the bridge of a
    block of steps come from one :meth:`ContactLayout.rows_on_bridge` call, with ``B̂``
    for the whole block; a step takes views of its slice. Blocks hold about
    :attr:`BUDGET` bytes of rows (fewer steps per block on a full FE bridge, whose rows
    span the rail DOFs). Restricted bridges (FE) restrict each step's rows as before.
    """

    #: Bytes of rows held per block.
    BUDGET = 32 * 2 ** 20

    def __init__(self, solver: CondensedSolver) -> None:
        self.solver = solver
        layout = solver.layout
        n_cols = layout.left_table.coefficients.shape[2] // 2
        per_step = 4 * max(solver.n_c, solver.X.shape[1], 1) * n_cols * 8
        self.block = int(max(1, min(512, self.BUDGET // per_step)))
        self.start = self.stop = 0

    def _load(self, n: int) -> None:
        sv = self.solver
        self.start, self.stop = n, min(n + self.block, sv.X.shape[0])
        X = sv.X[self.start:self.stop]
        layout = sv.layout
        if (sv._kernel_ready or sv._fe_fast) and not layout.has_window:  # compiled
            from vbi_exudyn.solvers.condensed.kernel import rail_rows

            t_idx, self.r_idx, x, comp, w_left, w_right = layout.pairs_on_bridge(X)
            left, right = layout.left_table, layout.right_table
            self.B = rail_rows(x, comp, w_left, w_right, left.x, left.coefficients,
                               right.x, right.coefficients)
        else:
            t_idx, self.r_idx, self.B = layout.rows_on_bridge(X)
        # contiguous (np.nonzero's indices are strided views): one type for the kernel
        self.r_idx = np.ascontiguousarray(self.r_idx)
        self.offsets = np.searchsorted(t_idx, np.arange(self.stop - self.start + 1))
        self.Bhat = sv.c0 * self.B[0] + sv.c1 * self.B[1] + sv.c2 * self.B[2]

    def __call__(self, n: int) -> Rows:
        if not self.start <= n < self.stop:
            self._load(n)
        sv = self.solver
        k = n - self.start
        lo, hi = self.offsets[k], self.offsets[k + 1]
        idx = self.r_idx[lo:hi]         # layout rows (moving axle loads: axles)
        B, cols, rail = sv.bridge.restrict(self.B[:, lo:hi])
        # the block's B̂ where the rows keep every column (the same sums)
        Bhat = (self.Bhat[lo:hi] if cols is None or B.shape[2] == self.B.shape[2]
                else sv.c0 * B[0] + sv.c1 * B[1] + sv.c2 * B[2])
        return Rows(idx, B, cols, rail, sv.on_axle[n], Bhat)


class _PerVehicle:
    """A stack of per-vehicle matrices (n_vehicles, p, q) applied to per-vehicle vectors
    (n_vehicles, q) -> (n_vehicles, p): one matrix product when every vehicle has the same
    matrix (a train of one vehicle type), else a batched product."""

    def __init__(self, A: np.ndarray) -> None:
        self.A = np.ascontiguousarray(A)
        same = bool(np.all(self.A == self.A[:1])) if self.A.shape[0] else False
        self._AT = np.ascontiguousarray(self.A[0].T) if same else None

    def __call__(self, x: np.ndarray) -> np.ndarray:
        if self._AT is not None:
            return x @ self._AT
        return _matvec(self.A, x)


def _rail_of(rows: Rows) -> np.ndarray:
    """The rail-DOF indices of full-FE rows (empty without rows on the bridge)."""
    return np.zeros(0, dtype=np.int64) if rows.rail is None else rows.rail


def _matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched (nv, p, q) @ (nv, q) -> (nv, p)."""
    return np.matmul(A, x[..., None])[..., 0]


@register
class CondensedSolver(Solver):
    """The condensed-equation solver of one :class:`~vbi_exudyn.problem.VBIProblem`.

    ``CondensedSolver(problem, CondensedOptions(...)).run()`` (or ``solve(problem,
    "condensed", ...)``). The class exposes the stepping for tests and studies:
    :meth:`initial_state`, :meth:`step`, :meth:`run` (optionally the first ``n_steps``),
    and the dense matrices of the paper's Eq. (6) (:meth:`dense_condensed_system`,
    verification only).
    """

    name = "condensed"
    Options = CondensedOptions
    options: CondensedOptions

    def __init__(self, problem: VBIProblem, options: CondensedOptions | None = None) -> None:
        super().__init__(problem, options)
        self._timer = PhaseTimer()
        with self._timer("setup"):
            self._setup()

    def _setup(self) -> None:
        problem, opt = self.problem, self.options
        self.bridge_model = opt.bridge_model
        self.projection = opt.constraint_projection
        self.beta, self.gamma = opt.newmark_beta, opt.newmark_gamma
        self.h, self.v = problem.dt, problem.speed
        self.b_alpha, self.b_beta = opt.baumgarte_alpha, opt.baumgarte_beta
        h, beta, gamma, v = self.h, self.beta, self.gamma, self.v
        aa, bb = self.b_alpha, self.b_beta
        # coefficients of W_Vᵀa, B_1 a, B_2 a in the implicit constraint row at t_{n+1}
        self.c0 = 1.0 + 2.0 * aa * gamma * h + bb * bb * beta * h * h
        self.c1 = 2.0 * v * (gamma * h + aa * beta * h * h)
        self.c2 = v * v * beta * h * h

        self.veh = veh = vehicle_blocks(problem)
        self.bridge: BridgeOperator = BRIDGE_OPERATORS[self.bridge_model](
            problem, beta, gamma, h)
        self.layout = layout = self.bridge.layout
        self.solver_name = self.bridge.name
        nv, nd = veh.n_vehicles, veh.n_dof
        self.n_axles = layout.n_axles
        self.n_c = layout.n_rows                  # row c belongs to vehicle c // ncv
        # moving forces: no constraint rows; the axle loads act on the left rail line
        self.is_force = self.n_c == 0
        self.loads = veh.axle_loads.reshape(-1)
        self.factorisations = 0

        # vehicle Newmark matrices A_V = M + γh C + βh² K: one Cholesky per distinct block
        if nd:
            A = veh.M + gamma * h * veh.C + beta * h * h * veh.K
            Ainv = np.empty_like(A)
            done = {}
            for j in range(nv):
                key = A[j].tobytes()
                if key not in done:
                    done[key] = sla.cho_solve(sla.cho_factor(A[j]), np.eye(nd))
                    self.factorisations += 1
                Ainv[j] = done[key]
            self.Ainv = Ainv
            self.P = Ainv @ veh.W                                     # A_V⁻¹ W_V
            self.Wt = np.ascontiguousarray(np.swapaxes(veh.W, 1, 2))  # W_Vᵀ
            self.SVb = self.Wt @ self.P                               # (nv, ncv, ncv)
            self.SVb_inv = np.linalg.inv(self.SVb)
            self.SV = sla.block_diag(*self.SVb)
            self.apply_Wt, self.apply_P = _PerVehicle(self.Wt), _PerVehicle(self.P)
            self.apply_SVb_inv = _PerVehicle(self.SVb_inv)

        # contact positions, on-bridge flags and irregularities of every step, at once
        self.times = problem.times
        self.n_steps = problem.n_steps
        self.X = layout.positions(self.times).reshape(self.times.size, -1)  # (n_t, n_x)
        self.on_axle = layout.on_bridge(self.X)
        self.irr_c = layout.irregularity(self.X)                            # (n_t, n_c, 3)
        self.irr_acc = np.ascontiguousarray(v * v * self.irr_c[..., 2])   # v² r'' (n_t, n_c)
        self.irr_rate = np.ascontiguousarray(                               # r, v r' (n_t, 2, n_c)
            np.stack((self.irr_c[..., 0], v * self.irr_c[..., 1]), axis=1))
        self._constant_vehicle_force = (
            vehicle_external_force(problem, veh, 0.0)
            if problem.external_loads.vehicle_force is None else None)
        self._fe_fast = False
        self._row_blocks = _RowBlocks(self)
        self.point_rows = self.bridge.point_rows()
        if nd and not self.is_force:
            self._vehicle_step_maps()
        # the compiled loop (kernel.py) for the ordinary steps, where it applies; steps
        # where a contact enters or leaves the bridge are the reference step's (events)
        self._kernel_ready = bool(nd) and not self.is_force and self._uses_kernel()
        # full FE bridge: the ordinary steps update the bridge vectors once, at their end
        # (:meth:`_finish_fe_step`); ``compiled = false`` keeps the reference step
        self._fe_fast = (opt.compiled and isinstance(self.bridge, FEBridgeOperator)
                         and bool(nd) and not self.is_force)
        # corrections kept deferred between steps only inside run(), which reads them
        self._keep_pending = False
        self._pending_steps = 0
        self._event_steps = np.flatnonzero(
            np.any(self.on_axle[1:] != self.on_axle[:-1], axis=1)) + 1
        self._kernel_done = np.zeros(1, dtype=np.int64)
        self._dense_point_rows = (np.ascontiguousarray(self.point_rows, dtype=float)
                                  if self._kernel_ready else np.zeros((0, 0)))
        self.events: list[tuple[int, float, float, float]] = []
        self._corrections: list[tuple[int, float, float]] = []
        self._prev_on: np.ndarray | None = None
        self._saddle: np.ndarray | None = None
        if self._kernel_ready and self.n_steps:
            self._load_kernel()
        self._prev_on = None

    def _load_kernel(self) -> None:
        """Load the compiled loop now (set-up; compiled on the first run after
        installation, then read from numba's cache): the row block of step 1 and a run of
        no steps with arrays of the run's types."""
        nv, nd, m = self.veh.n_vehicles, self.veh.n_dof, self.bridge.n
        outputs = (np.zeros((1, m)), np.zeros((1, m)), np.zeros((1, m)),
                   np.zeros((1, self._dense_point_rows.shape[0])),
                   np.zeros((1, self._dense_point_rows.shape[0])), np.zeros((1, nv, nd)),
                   np.zeros((1, nv, nd)), np.zeros((1, self.n_c)), np.zeros(1))
        state = CondensedState(0, np.zeros((nv, nd)), np.zeros((nv, nd)), np.zeros((nv, nd)),
                               np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(self.n_c))
        self._compiled_steps(state, 0, 0, outputs, np.zeros((1, 2)), load_only=True)

    # ---------------------------------------------------------------- helpers
    def rows(self, n: int) -> Rows:
        """Bridge rows of the contact rows (or loaded axles) on the bridge at step n."""
        return self._row_blocks(n)

    def _vehicle_force(self, t: float) -> np.ndarray:
        if self._constant_vehicle_force is not None:
            return self._constant_vehicle_force
        return vehicle_external_force(self.problem, self.veh, t)

    def residuals(self, st: CondensedState, rows: Rows,
                  n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity residuals g [m], ġ [m/s] of every contact row."""
        n = st.step if n is None else n
        ub = vb = None
        if rows.idx.size:
            ub = self.bridge.gather(st.u_bridge, rows)
            vb = self.bridge.gather(st.v_bridge, rows)
        return self._rail_residuals(st.u_vehicle, st.v_vehicle, ub, vb, rows, n)

    def _rail_residuals(self, u_vehicle: np.ndarray, v_vehicle: np.ndarray,
                        ub: np.ndarray | None, vb: np.ndarray | None, rows: Rows,
                        n: int) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`residuals` from the bridge displacements and velocities on the rows'
        columns (``ub``, ``vb``: :meth:`BridgeOperator.gather`; None without rows)."""
        nv = self.veh.n_vehicles
        # W_Vᵀ u and W_Vᵀ u̇ in one product; the irregularity parts r and v r' of step n
        wu = self.apply_Wt(np.concatenate((u_vehicle, v_vehicle)))
        g, gd = wu[:nv].ravel() - self.irr_rate[n, 0], wu[nv:].ravel() - self.irr_rate[n, 1]
        if rows.idx.size:
            assert ub is not None and vb is not None
            B0, B1 = rows.B[0], rows.B[1]
            both = B0 @ np.column_stack((ub, vb))
            g[rows.idx] -= both[:, 0]
            gd[rows.idx] -= both[:, 1] + self.v * (B1 @ ub)
        return g, gd

    def _position_residual(self, st: CondensedState, rows: Rows) -> np.ndarray:
        """The position residuals g [m] alone (:meth:`residuals`)."""
        g = self.apply_Wt(st.u_vehicle).ravel() - self.irr_rate[st.step, 0]
        if rows.idx.size:
            g[rows.idx] -= rows.B[0] @ self.bridge.gather(st.u_bridge, rows)
        return g

    def _contact_solver(self, c0: float, rows: Rows, bridge_block: np.ndarray | None,
                        symmetric: bool = False) -> Callable[[np.ndarray], np.ndarray]:
        """Solver of ``(c0 S_V + [bridge_block on rows.idx]) λ = rhs``.

        ``symmetric``: the matrix is symmetric positive definite (the re-seat's
        ``Wᵀ A⁻¹ W``): Cholesky instead of LU (half the work; the upper triangle is used).

        Only the vehicles with a contact on the bridge are coupled (one dense LU of
        their contact rows); the others use the constant inverse of their S_V block. The
        coupled vehicles are those from the first to the last vehicle with a row on the
        bridge (a train on one bridge: a contiguous range of rows).
        """
        ncv = self.veh.n_rows
        idx = rows.idx
        if idx.size == 0:
            def uncoupled(rhs: np.ndarray) -> np.ndarray:
                return (self.apply_SVb_inv(rhs.reshape(-1, ncv)) / c0).ravel()
            return uncoupled
        first, last = idx[0] // ncv * ncv, (idx[-1] // ncv + 1) * ncv
        coupled = slice(first, last)
        n = last - first
        assert bridge_block is not None            # rows on the bridge have a block
        S = self.SV[coupled, coupled] * c0 if c0 != 1.0 else self.SV[coupled, coupled].copy()
        lo, hi = idx[0] - first, idx[-1] - first + 1
        if hi - lo == idx.size:              # the rows on the bridge are one range
            S[lo:hi, lo:hi] += bridge_block
        else:
            pos = idx - first
            S.reshape(-1)[(pos[:, None] * n + pos).ravel()] += bridge_block.ravel()
        self.factorisations += 1
        if symmetric:
            factor, info = _potrf(S, lower=False, clean=False, overwrite_a=True)
            if info == 0:
                def solve_spd(rhs: np.ndarray) -> np.ndarray:
                    lam = (self.apply_SVb_inv(rhs.reshape(-1, ncv)) / c0).ravel()
                    lam[coupled] = _potrs(factor, rhs[coupled], lower=False)[0]
                    return lam
                return solve_spd
            raise SolverError(f"condensed: contact matrix of the re-seat not positive "
                              f"definite (LAPACK potrf info {info})")
        lu, piv, info = _getrf(S, overwrite_a=True)
        if info != 0:
            raise SolverError(f"condensed: singular contact matrix (LAPACK getrf info "
                              f"{info})")

        def solve(rhs: np.ndarray) -> np.ndarray:
            lam = (self.apply_SVb_inv(rhs.reshape(-1, ncv)) / c0).ravel()
            lam[coupled] = _getrs(lu, piv, rhs[coupled])[0]
            return lam
        return solve

    # ---------------------------------------------------------------- initial
    def initial_state(self) -> CondensedState:
        """State at t = 0: bridge at rest, vehicles in (quasi-)static equilibrium on the
        rigid run-in, consistent accelerations and contact forces."""
        veh, nv, nd = self.veh, self.veh.n_vehicles, self.veh.n_dof
        nb = self.bridge.n
        rows = self.rows(0)
        st = CondensedState(0, np.zeros((nv, nd)), np.zeros((nv, nd)), np.zeros((nv, nd)),
                            np.zeros(nb), np.zeros(nb), np.zeros(nb), np.zeros(self.n_c))
        # the bridge starts in static equilibrium under the external load at t = 0 (steady
        # wind), as the Exudyn engine's initial static solve does; no train is on it yet
        f0 = self.bridge.external(0.0)
        if np.any(f0):
            st.u_bridge[:] = self.bridge.static(f0)
        if not self.is_force:
            # static: K u − W λ = F, Wᵀ u = r; quasi-static rate: Wᵀ u̇ = v r'
            st.u_vehicle, st.v_vehicle, _ = static_start(self.problem, veh, self.layout)
        self._consistent_acceleration(st, rows)
        if not self.is_force:
            st.drift = float(np.max(np.abs(self.residuals(st, rows)[0])))
        self._prev_on = rows.on
        return st

    def _saddle_inverses(self) -> np.ndarray:
        """Per vehicle ``[[M, −W], [Wᵀ, 0]]⁻¹`` (mass metric; a massless contact point
        is fine because the contact fixes it), cached."""
        if self._saddle is None:
            veh, nd, ncv = self.veh, self.veh.n_dof, self.veh.n_rows
            X = np.empty((veh.n_vehicles, nd + ncv, nd + ncv))
            done: dict[bytes, np.ndarray] = {}
            for j in range(veh.n_vehicles):
                Ms = np.block([[veh.M[j], -veh.W[j]], [veh.W[j].T, np.zeros((ncv, ncv))]])
                key = Ms.tobytes()
                if key not in done:
                    done[key] = np.linalg.inv(Ms)
                X[j] = done[key]
            self._saddle = X
        return self._saddle

    def _consistent_acceleration(self, st: CondensedState, rows: Rows) -> None:
        """Accelerations and contact forces satisfying the equations of motion and the
        acceleration-level constraint (A) at the state's u, u̇ (mass metric), in place.

        Per vehicle ``[a_V; λ] = X [R_V; c]`` with the constraint target
        ``c = W_Vᵀ a_V = B_0 a_B + 2 v B_1 u̇_B + v² B_2 u_B + v² r''`` (minus the
        Baumgarte terms); the bridge ``M_B a_B = R_B − B_0ᵀ λ`` closes the system through
        ``e = B_0 a_B``: ``(I + B_0 M_B⁻¹ B_0ᵀ Y) e = B_0 M_B⁻¹ (R_B − B_0ᵀ w)``,
        ``λ = w + Y e``, ``w = λ_0 + Y c_free``.
        """
        n = st.step
        br, veh = self.bridge, self.veh
        t = self.times[n]
        idx = rows.idx
        B0, B1, B2 = rows.B
        RB = br.residual(br.external(t), st.u_bridge, st.v_bridge)
        if self.is_force:
            lam = self.loads.copy()
            rb = RB if idx.size == 0 else RB - br.scatter(B0.T @ lam[idx], rows)
            st.a_bridge = br.mass_solve(rb)
            st.forces = lam
            return
        nd, ncv, v = veh.n_dof, veh.n_rows, self.v
        X = self._saddle_inverses()
        r = self.irr_c[n]
        RV = self._vehicle_force(t) - _matvec(veh.C, st.v_vehicle) - _matvec(veh.K, st.u_vehicle)
        c_free = v * v * r[:, 2]
        if idx.size:
            ub, vb = br.gather(st.u_bridge, rows), br.gather(st.v_bridge, rows)
            c_free[idx] += 2.0 * v * (B1 @ vb) + v * v * (B2 @ ub)
        if self.b_alpha or self.b_beta:
            g, gd = self.residuals(st, rows)
            c_free -= 2.0 * self.b_alpha * gd + self.b_beta ** 2 * g
        Y = X[:, nd:, nd:]
        w = (_matvec(X[:, nd:, :nd], RV) + _matvec(Y, c_free.reshape(-1, ncv))).ravel()
        c = c_free.copy()
        if idx.size:
            Ybd = sla.block_diag(*Y)
            Yii = Ybd[np.ix_(idx, idx)]
            y = br.mass_solve(RB - br.scatter(B0.T @ w[idx], rows))
            e = np.linalg.solve(np.eye(idx.size) + br.mass_schur(B0, rows) @ Yii,
                                B0 @ br.gather(y, rows))
            w = w + Ybd[:, idx] @ e
            st.a_bridge = y - br.mass_inv_rows_t(B0.T @ (Yii @ e), rows)
            c[idx] += e
        else:
            st.a_bridge = br.mass_solve(RB)
        st.forces = w
        st.a_vehicle = _matvec(X[:, :nd, :nd], RV) + _matvec(X[:, :nd, nd:], c.reshape(-1, ncv))

    # ------------------------------------------------------------------- step
    def _vehicle_step_maps(self) -> None:
        r"""The vehicle part of a Newmark step as two constant linear maps per vehicle.

        With ``z = [u; u̇; ü]`` of a vehicle at step n, the predictors are ``ũ = U z``,
        ``ṽ = V z`` (``U = [I, h I, (½ − β) h² I]``, ``V = [0, I, (1 − γ) h I]``) and the
        free acceleration ``A_V⁻¹ R_V = A_V⁻¹ F − Q z`` with ``Q = A_V⁻¹ (C V + K U)``.
        So one product ``G z + G_F F`` gives every vehicle quantity the step needs before
        the contact forces are known: the state at n + 1 without them
        (``[ũ + βh² A_V⁻¹R_V; ṽ + γh A_V⁻¹R_V; A_V⁻¹R_V]``), the constraint term
        ``W_Vᵀ A_V⁻¹ R_V`` and the predicted ``W_Vᵀ ũ``, ``W_Vᵀ ṽ`` (Baumgarte); the contact
        forces then add ``H λ``, ``H = [βh² P; γh P; P]``, ``P = A_V⁻¹ W_V``. The same
        arithmetic as the step written out, regrouped (results agree to round-off).
        """
        veh = self.veh
        nv, nd = veh.n_vehicles, veh.n_dof
        h, beta, gamma = self.h, self.beta, self.gamma
        eye, zero = np.eye(nd), np.zeros((nd, nd))
        U = np.hstack([eye, h * eye, (0.5 - beta) * h * h * eye])
        V = np.hstack([zero, eye, (1.0 - gamma) * h * eye])
        Q = self.Ainv @ (veh.C @ V + veh.K @ U)                       # (nv, nd, 3 nd)
        bh2, gh = beta * h * h, gamma * h
        WtU = np.broadcast_to(self.Wt @ U, (nv,) + (self.Wt @ U).shape[1:])
        WtV = np.broadcast_to(self.Wt @ V, WtU.shape)
        blocks = [U - bh2 * Q, V - gh * Q, -Q, -self.Wt @ Q]
        force_blocks = [bh2 * self.Ainv, gh * self.Ainv, self.Ainv, np.swapaxes(self.P, 1, 2)]
        if self.b_alpha or self.b_beta:              # the predicted W_Vᵀ ũ, W_Vᵀ ṽ
            blocks += [WtU, WtV]
            force_blocks.append(np.zeros((nv, 2 * veh.n_rows, nd)))
        self.apply_G = _PerVehicle(np.concatenate(blocks, axis=1))
        self.apply_G_F = _PerVehicle(np.concatenate(force_blocks, axis=1))
        self.apply_H = _PerVehicle(np.concatenate([bh2 * self.P, gh * self.P, self.P], axis=1))
        self._constant_g_force = (None if self._constant_vehicle_force is None
                                  else self.apply_G_F(self._constant_vehicle_force))

    def step(self, st: CondensedState, rows: Rows | None = None) -> CondensedState:
        """One Newmark step from ``st`` (time n dt) to n + 1 (``rows``: those of n + 1)."""
        n = st.step
        h, beta, gamma, v = self.h, self.beta, self.gamma, self.v
        veh, br = self.veh, self.bridge
        t = self.times[n + 1]
        hh = h * h
        rows = self.rows(n + 1) if rows is None else rows
        event = self._prev_on is not None and bool(np.any(rows.on != self._prev_on))
        deferred = self._fe_fast and not event
        if st.bridge_pending is not None and not deferred:
            st = self._fe_resolved(st)
        uBp = st.u_bridge + h * st.v_bridge + (0.5 - beta) * hh * st.a_bridge
        vBp = st.v_bridge + (1.0 - gamma) * h * st.a_bridge
        idx = rows.idx
        B0, B1, B2 = rows.B
        if self.is_force:
            # moving forces are known: they join the right-hand side of the one bridge
            # solve, a_B = A_B⁻¹ (R_B − E B_0ᵀ P) (= A_B⁻¹ R_B − Z B_0ᵀ P)
            lam = self.loads
            RB = br.residual(br.external(t), uBp, vBp)
            if idx.size:
                RB = RB - br.scatter(B0.T @ lam[idx], rows)
            aB = br.solve(RB) if RB.any() else np.zeros_like(RB)   # at rest: exact
            return CondensedState(n + 1, st.u_vehicle, st.v_vehicle, st.a_vehicle,
                                  uBp + beta * hh * aB, vBp + gamma * h * aB, aB,
                                  np.array(lam, dtype=float))
        pending = None
        if deferred:
            y, pending = self._fe_free_acceleration(st, t, uBp, vBp)
        else:
            y = br.solve(br.residual(br.external(t), uBp, vBp))
        nv, nd, ncv = veh.n_vehicles, veh.n_dof, veh.n_rows
        # the vehicle part before the contact forces: G z + G_F F (_vehicle_step_maps)
        z = np.concatenate((st.u_vehicle, st.v_vehicle, st.a_vehicle), axis=1)
        g_force = (self._constant_g_force if self._constant_g_force is not None
                   else self.apply_G_F(self._vehicle_force(t)))
        out = self.apply_G(z) + g_force
        # right-hand side of the constraint row c0 W_Vᵀ a_V − B̂ a_B = s
        rhs = self.irr_acc[n + 1] - self.c0 * out[:, 3 * nd:3 * nd + ncv].ravel()
        if idx.size:
            ub, vb = br.gather(uBp, rows), br.gather(vBp, rows)
            if pending is not None:             # the predictors' deferred corrections
                rail = _rail_of(rows)
                ub, vb = ub - pending[2, rail], vb - pending[3, rail]
            rhs[idx] += 2.0 * v * (B1 @ vb) + v * v * (B2 @ ub)
        if self.b_alpha or self.b_beta:
            r = self.irr_c[n + 1]
            gd0 = out[:, 3 * nd + 2 * ncv:].ravel() - v * r[:, 1]
            g0 = out[:, 3 * nd + ncv:3 * nd + 2 * ncv].ravel() - r[:, 0]
            if idx.size:
                gd0[idx] -= B0 @ vb + v * (B1 @ ub)
                g0[idx] -= B0 @ ub
            rhs -= 2.0 * self.b_alpha * gd0 + self.b_beta ** 2 * g0
        self._prev_on = rows.on
        block = rows_h = rows_h_full = None
        if idx.size:
            Bhat = rows.Bhat if rows.Bhat is not None else (
                self.c0 * B0 + self.c1 * B1 + self.c2 * B2)
            rhs[idx] += Bhat @ br.gather(y, rows)
            if deferred:
                from vbi_exudyn.solvers.condensed.kernel import sparse_rows_product

                assert isinstance(br, FEBridgeOperator)
                rows_h_full, rows_h = br.rows_h(B0, rows)
                block = sparse_rows_product(Bhat, rows_h)
            else:
                block = br.schur(Bhat, B0, rows)
        lam = self._contact_solver(self.c0, rows, block)(rhs)
        z_new = out[:, :3 * nd] + self.apply_H(lam.reshape(nv, ncv))
        if deferred:
            new = self._finish_fe_step(n + 1, z_new, uBp, vBp, y, lam, rows, rows_h,
                                       rows_h_full, pending, ub if idx.size else None,
                                       vb if idx.size else None)
            self._pending_steps = 0 if new.bridge_pending is None else self._pending_steps + 1
            if not self._keep_pending or self._pending_steps >= self.PENDING_STEPS:
                new = self._fe_resolved(new)
            return new
        aB = y if idx.size == 0 else y - br.inv_rows_t(B0.T @ lam[idx], rows)
        new = CondensedState(n + 1, z_new[:, :nd], z_new[:, nd:2 * nd], z_new[:, 2 * nd:],
                             uBp + beta * hh * aB, vBp + gamma * h * aB, aB, lam)
        if self.projection == "every_step" or (event and self.projection == "events"):
            g = self._project(new, rows, event)
        else:
            g = self.residuals(new, rows)[0]
        new.drift = float(np.max(np.abs(g)))
        return new

    def _project(self, st: CondensedState, rows: Rows, event: bool) -> np.ndarray:
        """Re-seat positions, then velocities, on the constraints (metric A), in place.

        ``event`` (contacts entered or left the bridge in this step): the accelerations
        and forces are then recomputed for the new state, the impulse / h is added to the
        forces and the event is logged. Otherwise the corrections are of the order of the
        local integration error; the step's accelerations and forces are kept.

        Returns
        -------
        (n_contacts,) array
            The position residuals g [m] after the re-seat.
        """
        br, veh = self.bridge, self.veh
        idx = rows.idx
        B0 = rows.B[0]
        block = br.schur(B0, B0, rows) if idx.size else None
        solve = self._contact_solver(1.0, rows, block, symmetric=True)
        g = self._position_residual(st, rows)
        mu = solve(-g)
        st.u_vehicle += self.apply_P(mu.reshape(veh.n_vehicles, veh.n_rows))
        if idx.size:
            st.u_bridge -= br.inv_rows_t(B0.T @ mu[idx], rows)
        g_after, gd = self.residuals(st, rows)
        nu = solve(-gd)
        st.v_vehicle += self.apply_P(nu.reshape(veh.n_vehicles, veh.n_rows))
        if idx.size:
            st.v_bridge -= br.inv_rows_t(B0.T @ nu[idx], rows)
        g_max, gd_max = float(np.max(np.abs(g))), float(np.max(np.abs(gd)))
        if event:
            self._consistent_acceleration(st, rows)
            st.forces += nu / self.h
            self.events.append((st.step, g_max, gd_max, float(np.max(np.abs(nu)))))
        else:
            self._corrections.append((st.step, g_max, gd_max))
        return g_after

    #: Steps whose bridge corrections stay deferred before they are applied (one LU solve
    #: with three columns): the stored vectors and ``Z p`` grow apart with the count, and
    #: so does the round-off of their difference (16, the ten-vehicle arch run: the
    #: bridge displacements within 1e-13 of their peak of the reference step's).
    PENDING_STEPS = 16

    def _fe_free_acceleration(self, st: CondensedState, t: float, uBp: np.ndarray,
                              vBp: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        r"""``y = A_B⁻¹ R_B`` of the step on the full FE bridge, with deferred corrections.

        With ``st.bridge_pending = p`` the bridge state is ``x − Z p`` (``Z = A_B⁻¹ E``),
        so the predictors are ``ũ − Z c_u``, ``ṽ − Z c_v`` (``c_u = p_u + h p_v + (½ − β)
        h² p_a``, ``c_v = p_v + (1 − γ) h p_a``) and ``R_B = f − α M ṽ − K (ũ + β_R ṽ)``
        gains ``α M Z c_v + K Z (c_u + β_R c_v)``. From ``A_B Z = E`` with ``A_B = m M +
        k K``: ``K Z = (E − m M Z) / k``, so the gain is ``E e + M Z d``,
        ``e = (c_u + β_R c_v) / k``, ``d = α c_v − m e``: one LU solve for ``Z d``.

        Returns
        -------
        y : (n_bridge,) array
            ``A_B⁻¹ R_B`` of the bridge state.
        pending : (4, n_rail) array or None
            ``(c_u, c_v, H c_u, H c_v)``: the predictors' corrections (None: none).
        """
        br = self.bridge
        assert isinstance(br, FEBridgeOperator)
        R = br.residual(br.external(t), uBp, vBp)
        p = st.bridge_pending
        if p is None:
            # a bridge at rest without load (before the train): A_B⁻¹ 0 = 0
            return (br.solve(R) if R.any() else np.zeros_like(R)), None
        h, beta, gamma = self.h, self.beta, self.gamma
        # the same combinations of p and of H p (rows 3-5)
        c_u = p[0::3] + h * p[1::3] + (0.5 - beta) * h * h * p[2::3]
        c_v = p[1::3] + (1.0 - gamma) * h * p[2::3]
        m, k = br.newmark_coefficients
        e = (c_u[0] + br.beta_r * c_v[0]) / k
        d = br.alpha * c_v[0] - m * e
        R = R + br.M @ br.rail_solve(d)
        R[br.rail_free] += e
        return br.solve(R), np.array([c_u[0], c_v[0], c_u[1], c_v[1]])

    def _fe_resolved(self, st: CondensedState) -> CondensedState:
        """``st`` with its deferred bridge corrections applied (one LU solve, three
        columns); the same object when it has none."""
        if st.bridge_pending is None:
            return st
        br = self.bridge
        assert isinstance(br, FEBridgeOperator)
        zp = br.rail_solve(st.bridge_pending[:3])
        self._pending_steps = 0
        return dataclasses.replace(st, u_bridge=st.u_bridge - zp[0],
                                   v_bridge=st.v_bridge - zp[1],
                                   a_bridge=st.a_bridge - zp[2], bridge_pending=None)

    def _finish_fe_step(self, n: int, z_new: np.ndarray, uBp: np.ndarray, vBp: np.ndarray,
                        y: np.ndarray, lam: np.ndarray, rows: Rows,
                        rows_h: np.ndarray | None, rows_h_full: np.ndarray | None,
                        pending: np.ndarray | None, ub: np.ndarray | None,
                        vb: np.ndarray | None) -> CondensedState:
        """The end of an ordinary step (no event) on the full FE bridge: the bridge update
        ``a_B = y − Z B_0ᵀ λ`` and the re-seat's ``δu_B = −Z B_0ᵀ μ``, ``δu̇_B = −Z B_0ᵀ ν``
        (:meth:`_project`) kept as deferred corrections (``bridge_pending``).

        The same equations as :meth:`step` and :meth:`_project`: what the re-seat needs of
        the bridge is its displacement and velocity on the rows' rail DOFs, and there
        ``Z B_0ᵀ x`` is ``H_r B_0ᵀ x = rows_hᵀ x`` (``rows_h = B_0 H_r``,
        :meth:`FEBridgeOperator.rows_h`). The new state is ``x − Z p`` with
        ``x = (ũ + βh² y, ṽ + γh y, y)`` and ``p = (c_u + βh² w_1 + w_2, c_v + γh w_1 +
        w_3, w_1)``, ``w_1 = B_0ᵀ λ``, ``w_2 = B_0ᵀ μ``, ``w_3 = B_0ᵀ ν`` on the rail DOFs;
        ``H p`` is updated with ``H w = rows_h_fullᵀ x``.

        Parameters
        ----------
        n : int
            The step reached.
        z_new : (n_vehicles, 3 n_dof) array
            Vehicle ``[u; u̇; ü]`` at step n after the contact forces.
        uBp, vBp, y : (n_bridge,) arrays
            Bridge predictors (without their deferred corrections) and ``A_B⁻¹ R_B``.
        lam : (n_contacts,) array
            Contact forces [N] of the step.
        rows, rows_h, rows_h_full
            Rows of step n, ``B_0 H_r`` and ``B_0 H[rail, :]``
            (:meth:`FEBridgeOperator.rows_h`; None without rows on the bridge).
        pending : (4, n_rail) array or None
            The predictors' deferred corrections ``(c_u, c_v, H c_u, H c_v)``
            (:meth:`_fe_free_acceleration`).
        ub, vb : arrays or None
            The predictors on the rows' columns, corrections included.

        Returns
        -------
        CondensedState
        """
        from vbi_exudyn.solvers.condensed.kernel import sparse_rows_product

        br, veh = self.bridge, self.veh
        assert isinstance(br, FEBridgeOperator)
        nv, nd, ncv = veh.n_vehicles, veh.n_dof, veh.n_rows
        h, beta, gamma = self.h, self.beta, self.gamma
        bh2, gh = beta * h * h, gamma * h
        uV, vV, aV = z_new[:, :nd], z_new[:, nd:2 * nd], z_new[:, 2 * nd:]
        idx = rows.idx
        B0 = rows.B[0]
        n_rail = br.rail_free.size
        p = np.zeros((6, n_rail))
        if pending is not None:
            p[[0, 1, 3, 4]] = pending
        rail = _rail_of(rows)
        if idx.size:
            assert (rows_h is not None and rows_h_full is not None and ub is not None
                    and vb is not None)
            w1 = B0.T @ lam[idx]
            hw1 = rows_h_full.T @ lam[idx]
            ab = br.gather(y, rows) - rows_h.T @ lam[idx]
            ub = ub + bh2 * ab
            vb = vb + gh * ab
            p[0, rail] += bh2 * w1
            p[1, rail] += gh * w1
            p[2, rail] = w1
            p[3] += bh2 * hw1
            p[4] += gh * hw1
            p[5] = hw1
        if self.projection == "every_step":
            solve = self._contact_solver(
                1.0, rows, None if rows_h is None else sparse_rows_product(B0, rows_h),
                symmetric=True)
            g = self.apply_Wt(uV).ravel() - self.irr_rate[n, 0]
            if idx.size:
                g[idx] -= B0 @ ub
            mu = solve(-g)
            uV = uV + self.apply_P(mu.reshape(nv, ncv))
            if idx.size:
                assert rows_h is not None and rows_h_full is not None
                p[0, rail] += B0.T @ mu[idx]
                p[3] += rows_h_full.T @ mu[idx]
                ub = ub - rows_h.T @ mu[idx]
            g_after, gd = self._rail_residuals(uV, vV, ub, vb, rows, n)
            nu = solve(-gd)
            vV = vV + self.apply_P(nu.reshape(nv, ncv))
            if idx.size:
                assert rows_h_full is not None
                p[1, rail] += B0.T @ nu[idx]
                p[4] += rows_h_full.T @ nu[idx]
            self._corrections.append((n, float(np.max(np.abs(g))),
                                      float(np.max(np.abs(gd)))))
        else:
            g_after = self._rail_residuals(uV, vV, ub, vb, rows, n)[0]
        new = CondensedState(n, uV, vV, aV, uBp + bh2 * y, vBp + gh * y, y, lam,
                             bridge_pending=p if (idx.size or pending is not None) else None)
        new.drift = float(np.max(np.abs(g_after)))
        return new

    # ------------------------------------------------------- compiled steps
    def _uses_kernel(self) -> bool:
        """The compiled loop (:mod:`~vbi_exudyn.solvers.condensed.kernel`) covers this
        problem's ordinary steps: modal bridge without external load, vehicles with a
        constant load, no Baumgarte terms (``CondensedOptions.compiled`` off: never)."""
        return (self.options.compiled and isinstance(self.bridge, ModalBridgeOperator)
                and not self.is_force and self.veh.n_dof > 0
                and not (self.b_alpha or self.b_beta)
                and self._constant_g_force is not None
                and self.problem.external_loads.bridge_modal_force is None)

    def _compiled_steps(self, st: CondensedState, k: int, planned: int,
                        outputs: tuple[np.ndarray, ...], corrections: np.ndarray,
                        load_only: bool = False) -> CondensedState | None:
        """Run the ordinary steps from step k in the compiled loop, up to the next event
        step, the end of the current block of rows or ``planned``; returns the state
        reached (None: no step run, the reference :meth:`step` takes the next one).
        ``load_only``: a run of no steps (:meth:`_load_kernel`)."""
        if not self._kernel_ready:
            return None
        blocks = self._row_blocks
        if not blocks.start <= k + 1 < blocks.stop:
            blocks._load(k + 1)
        nxt = np.searchsorted(self._event_steps, k + 1)
        event = self._event_steps[nxt] if nxt < self._event_steps.size else planned + 1
        end = k if load_only else min(planned, blocks.stop - 1, event - 1)
        if end <= k and not load_only:
            return None
        from vbi_exudyn.solvers.condensed.kernel import run_steps

        bridge = self.bridge
        assert isinstance(bridge, ModalBridgeOperator) and self._constant_g_force is not None
        zV = np.ascontiguousarray(np.concatenate(
            (st.u_vehicle, st.v_vehicle, st.a_vehicle), axis=1))
        zB = np.stack((st.u_bridge, st.v_bridge, st.a_bridge))
        q, qd, qdd, bd, ba, uv, av, lam, drift = outputs
        self._kernel_done[0] = k
        self.factorisations += run_steps(
            k, end, blocks.start, zV, zB, self.apply_G.A, self._constant_g_force,
            self.apply_H.A, self.apply_P.A, self.apply_Wt.A, self.apply_SVb_inv.A,
            self.SV, bridge.c, bridge.k, bridge.d, self.h, self.beta, self.gamma, self.v,
            self.projection == "every_step", self.irr_acc, self.irr_rate, blocks.B,
            blocks.Bhat, blocks.offsets, blocks.r_idx, self._dense_point_rows,
            q, qd, qdd, bd, ba, uv, av, lam, drift, corrections, self._kernel_done)
        self._prev_on = self.on_axle[end]
        nd = self.veh.n_dof
        return CondensedState(end, zV[:, :nd].copy(), zV[:, nd:2 * nd].copy(),
                              zV[:, 2 * nd:].copy(), zB[0].copy(), zB[1].copy(),
                              zB[2].copy(), lam[end].copy(), float(drift[end]))

    @contextlib.contextmanager
    def _deferring(self) -> Iterator[None]:
        """Inside: the full-FE steps may return states with deferred bridge corrections
        (:attr:`CondensedState.bridge_pending`), which :meth:`run` records."""
        self._keep_pending, self._pending_steps = True, 0
        try:
            yield
        finally:
            self._keep_pending = False

    # -------------------------------------------------------------------- run
    def run(self, progress: bool = False, n_steps: int | None = None) -> SimulationResult:
        """Integrate the whole problem (or only its first ``n_steps`` steps).

        Parameters
        ----------
        progress : bool
            tqdm progress bar on stderr.
        n_steps : int, optional
            Stop early (studies, tests); default all ``problem.n_steps``.

        Returns
        -------
        SimulationResult
            ``solver`` = 'condensed' or 'condensed-fe'; ``diagnostics.events`` lists the
            re-seats where contacts entered or left the bridge, ``diagnostics.values``
            the largest per-step corrections of the projection
            (``max_position_correction_m``, ``max_velocity_correction_m_per_s``).
        """
        p, veh = self.problem, self.veh
        n_steps = self.n_steps if n_steps is None else int(min(n_steps, self.n_steps))
        n_t = n_steps + 1
        nv, nd = veh.n_vehicles, veh.n_dof
        n_m, n_p, n_o = p.bridge.n_modes, len(p.bridge_points), n_outputs(p)
        q, qd, qdd = (np.zeros((n_t, n_m)) for _ in range(3))
        bd, ba = np.zeros((n_t, n_o)), np.zeros((n_t, n_o))   # points, then members
        uv, av = np.zeros((n_t, nv, nd)), np.zeros((n_t, nv, nd))
        lam = np.zeros((n_t, self.n_c))
        drift = np.zeros(n_t)

        def record(k: int, st: CondensedState) -> None:
            if st.bridge_pending is None:
                q[k], qd[k], qdd[k], bd[k], ba[k] = self.bridge.outputs(
                    st.u_bridge, st.v_bridge, st.a_bridge, self.point_rows)
            else:
                assert isinstance(self.bridge, FEBridgeOperator)
                q[k], qd[k], qdd[k], bd[k], ba[k] = self.bridge.pending_outputs(
                    st.u_bridge, st.v_bridge, st.a_bridge, st.bridge_pending,
                    self.point_rows)
            uv[k], av[k] = st.u_vehicle, st.a_vehicle
            if not self.is_force:
                lam[k] = st.forces
            drift[k] = st.drift

        def diverged(k: int) -> str | None:
            return divergence(k, float(self.times[k]), lam[k], uv[k], bd[k, :n_p], q[k])

        def first_diverged(lo: int, hi: int) -> int | None:
            """The first recorded step in lo..hi-1 that :func:`divergence` rejects (the same
            test on every step of a block at once)."""
            bad = np.zeros(max(hi - lo, 0), dtype=bool)
            for values, bounded in ((lam, False), (uv, True), (bd[:, :n_p], True), (q, False)):
                if bad.size and values[0].size:
                    peak = np.abs(values[lo:hi].reshape(hi - lo, -1)).max(axis=1)
                    bad |= ~np.isfinite(peak)
                    if bounded:
                        bad |= peak > DIVERGENCE_DISPLACEMENT
            return lo + int(np.argmax(bad)) if bad.any() else None

        self.events = []
        self._corrections = []
        invalid: list[str] = []
        bar = progress_bar(progress, n_steps, self.solver_name)
        with self._timer("integration"), single_threaded_blas(), self._deferring():
            st = self.initial_state()
            record(0, st)
            reason = diverged(0)
            if reason is not None:  # an absurd start: nothing to keep but the start
                invalid.append(reason)
                n_steps = 0
            # divergence is checked for blocks of steps (every step of the block: the run
            # is cut at the first bad one as if each were checked on its own)
            checked, k, planned = 0, 0, n_steps
            outputs = (q, qd, qdd, bd, ba, uv, av, lam, drift)
            corrections = np.zeros((n_t, 2))
            while k < planned:
                failure = None
                try:
                    compiled = self._compiled_steps(st, k, planned, outputs, corrections)
                    if compiled is None:
                        st = self.step(st, self.rows(k + 1))
                        record(k + 1, st)
                    else:
                        st = compiled
                    reached = st.step
                except (ValueError, FloatingPointError, np.linalg.LinAlgError,
                        SolverError) as exc:
                    failure = exc
                    reached = max(k, int(self._kernel_done[0]))
                if bar is not None:
                    bar.update(reached - k)
                k = reached
                if failure is None and k - checked < _DIVERGENCE_BLOCK and k < planned:
                    continue
                bad = first_diverged(checked + 1, k + 1)
                if bad is not None:
                    invalid.append(diverged(bad) or "")
                    n_steps = bad - 1       # keep steps 0..bad-1, the last good one
                    break
                if failure is not None:
                    if isinstance(failure, SolverError):
                        raise failure
                    # a non-finite load or state reaching a linear solve
                    invalid.append(f"diverged: the step to t = {self.times[k + 1]:.6g} s, "
                                   f"step {k + 1}, failed: {' '.join(str(failure).split())}")
                    n_steps = k
                    break
                checked = k
        if bar is not None:
            bar.close()
        if invalid:
            n_t = n_steps + 1
            q, qd, qdd, bd, ba, uv, av, lam, drift = (
                a[:n_t] for a in (q, qd, qdd, bd, ba, uv, av, lam, drift))
        with self._timer("output"):
            # the steps run after a divergence inside a checked block are not kept
            self.events = [e for e in self.events if e[0] <= n_steps]
            kept = [c[1:] for c in self._corrections if c[0] <= n_steps]
            max_correction = np.max(kept + [corrections[:n_steps + 1].max(axis=0)], axis=0)
            events = tuple(f"step {s}: position residual {g:.3e} m, velocity residual "
                           f"{gd:.3e} m/s, impulse {nu:.3e} N s"
                           for s, g, gd, nu in self.events)
            diagnostics = Diagnostics(
                n_steps=n_steps, newton_iterations=0,
                factorisations=self.factorisations + self.bridge.factorisations,
                wall_time=dict(self._timer.times),
                values={"max_position_correction_m": float(max_correction[0]),
                        "max_velocity_correction_m_per_s": float(max_correction[1]),
                        "n_events": len(self.events)},
                events=events, invalid_reasons=tuple(invalid))
            result = assemble_result(
                p, self.layout, veh, solver=self.solver_name, n_t=n_t, q=q, q_t=qd,
                q_tt=qdd, point_displacement=bd, point_acceleration=ba, u=uv, u_tt=av,
                multipliers=lam, drift=drift, diagnostics=diagnostics,
                modal_basis=self.bridge_model == "modal")
        return result

    # ------------------------------------------------------ dense Eq. (6), tests
    def dense_condensed_system(self, n: int) -> tuple[np.ndarray, ...]:
        """The dense M, C*, K*, F* of Eq. (5)–(6) at step n (verification only).

        Modal bridge, vehicles with an invertible mass matrix (no massless contact
        point), Baumgarte off. Unknowns: all vehicle DOFs (vehicle by vehicle), then the
        modal coordinates. ``M⁻¹`` and ``G⁻¹`` are formed densely.

        Returns
        -------
        M, Cstar, Kstar : (N, N) arrays
        Fstar : (N,) array
        """
        if self.bridge_model != "modal" or self.is_force:
            raise InputError("dense_condensed_system: modal bridge with vehicles only")
        veh = self.veh
        nv, nd = veh.n_vehicles, veh.n_dof
        nm = self.bridge.n
        assert isinstance(self.bridge, ModalBridgeOperator)
        N = nv * nd + nm
        rows = self.rows(n)
        M = sla.block_diag(*veh.M, np.eye(nm))
        C = sla.block_diag(*veh.C, np.diag(self.bridge.c))
        K = sla.block_diag(*veh.K, np.diag(self.bridge.k))
        F = np.r_[self._vehicle_force(self.times[n]).ravel(),
                  self.bridge.external(self.times[n])]
        W, W1, W2 = (np.zeros((N, self.n_c)) for _ in range(3))
        W[:nv * nd] = sla.block_diag(*veh.W)
        for Wd, Bd in zip((W, W1, W2), rows.B):
            Wd[nv * nd:, rows.idx] = -Bd.T
        Minv = np.linalg.inv(M)
        Ginv = np.linalg.inv(W.T @ Minv @ W)
        Pi = np.eye(N) - W @ Ginv @ W.T @ Minv
        v = self.v
        Cs = Pi @ C + 2.0 * v * W @ Ginv @ W1.T
        Ks = Pi @ K + v * v * W @ Ginv @ W2.T
        Fs = Pi @ F + v * v * W @ Ginv @ self.irr_c[n][:, 2]
        return M, Cs, Ks, Fs
