r"""Direct solver of the condensed VBI equations (the paper's Eqs. 3–6), Newmark in time.

The vehicles and the bridge are coupled by rigid wheel–rail contacts imposed at the
*acceleration* level, as in Zeng & Dimitrakopoulos (section 2.3). This module derives
the condensed equations with the sign conventions of DESIGN.md and of
:mod:`vbi_exudyn.problem`, then integrates them with the Newmark method so that every
step costs a few small dense operations plus one solve with a prefactorised bridge
matrix. Entry point: :func:`solve_condensed`.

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

* ``a_i`` — the constant vehicle column (:func:`vbi_exudyn.vehicle.contact_matrix`:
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
Newmark (β, γ from ``problem.integrator``; average acceleration β = 1/4, γ = 1/2 by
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

Per step: predictors, ``A_V⁻¹ R_V`` (batched 31 × 31 products), one bridge solve
``A_B⁻¹ R_B`` (a division for the modal bridge; sparse triangular solves for FE), the
rail rows of the contacts that stand on the bridge, ``B̂ A_B⁻¹ B_0ᵀ`` (``B̂ diag(d) B_0ᵀ``
for the modal bridge; for FE through ``H = Eᵀ A_B⁻¹ E`` — the block of ``A_B⁻¹`` on the
rail DOFs E, computed once with ``Z = A_B⁻¹ E`` — restricted to the few DOFs the
current rows touch), one dense LU of S restricted to the vehicles that touch the bridge
(the others keep their constant ``S_V`` block, inverted once), and the updates
``a_V = A_V⁻¹(R_V + W_V λ)``, ``a_B = A_B⁻¹R_B − A_B⁻¹ B_0ᵀ λ`` (``Z`` rows for FE).
No factorisation of the whole system happens in the time loop. The equivalence with
the dense Eq. (6) is checked in the tests (:meth:`CondensedSolver.dense_condensed_system`).
The small dense algebra runs with single-threaded BLAS (thread start-up costs more than
it saves at these sizes). Measured on the 2-core development machine, ten vehicles at
300 km/h, dt = 1 ms, 86 modes (20 Hz): about 0.5 wall seconds per simulated second;
the full FE arch (13 k DOFs) about 10 ms per step (one vehicle).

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

``integrator.constraint_projection`` chooses the remedy (``constraint_drift`` records
``max_i |g_i|`` after it, at every output time):

* ``'every_step'`` (default): after every Newmark step the state is re-seated on the
  position and velocity constraints (below); the drift stays at round-off, the per-step
  corrections are recorded in :class:`CondensedDiagnostics`
  (``max_position_correction``, of order 1e-6 m at dt = 1 ms on the arch); the
  accelerations and forces of the step are kept (they satisfy (A)). Cost: one more
  Schur product and LU per step (+30–40 % on the ten-vehicle arch run);
* ``'events'``: re-seating only at the deck entry/exit steps — the pure
  acceleration-level scheme of the paper otherwise (ten vehicles on the arch, dt = 1 ms:
  drift up to 3e-4 m, car-body accelerations 2 % off the projected run);
* ``'none'``: never (studies of the drift only: velocity errors picked up on the deck
  are kept on the rigid ground behind it; several cm on the ten-vehicle run).

Optional Baumgarte stabilisation (``integrator.baumgarte_alpha`` = α, ``baumgarte_beta``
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
:class:`CondensedDiagnostics`. With ``VBIProblem.rail_transition_length`` > 0 the rows
are multiplied by the problem's C2 transition window (``s f``, ``s' f + s f'``,
``s'' f + 2 s' f' + s f''``, :meth:`VBIProblem.rail_window`), the rail is continuous at
the deck ends and the events remove only round-off-sized residuals.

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

import sys
import time as _time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
from scipy.linalg.lapack import dgetrf as _getrf
from scipy.linalg.lapack import dgetrs as _getrs
import scipy.sparse.linalg as spla

from bridge_fem.track import hermite_basis
from vbi_exudyn.errors import InputError
from vbi_exudyn.problem import VBIProblem
from vbi_exudyn.result import SimulationResult
from vbi_exudyn.vehicle import (N_DOF_VEHICLE, constrained_statics, contact_matrix,
                                dof_index, gravity_load, linear_matrices)

__all__ = ["solve_condensed", "CondensedSolver", "CondensedState", "CondensedDiagnostics",
           "BRIDGE_MODELS", "PROJECTIONS"]

#: Bridge representations of :func:`solve_condensed`.
BRIDGE_MODELS = ("modal", "fe")
#: Constraint projections (``IntegratorSettings.constraint_projection``).
PROJECTIONS = ("every_step", "events", "none")

_DOF_LOCAL = {"ux": 0, "uy": 1, "uz": 2, "rx": 3, "ry": 4, "rz": 5}
_CARBODY = {name: dof_index("carbody", None, name) for name in ("y", "z", "pitch", "yaw")}


# ------------------------------------------------------------------------- containers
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
        Contact forces λ [N], contact-row order (per vehicle the columns of
        :func:`~vbi_exudyn.vehicle.contact_matrix`), including any event impulse / dt.
    drift : float
        max |position-level residual| over the contacts [m].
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

    def copy(self) -> "CondensedState":
        """Deep copy."""
        return CondensedState(self.step, *(np.array(getattr(self, k)) for k in (
            "u_vehicle", "v_vehicle", "a_vehicle", "u_bridge", "v_bridge", "a_bridge",
            "forces")), self.drift)


@dataclass
class CondensedDiagnostics:
    """What a run did besides its result.

    Attributes
    ----------
    events : list of tuple
        ``(step, position_residual [m], velocity_residual [m/s], impulse [N s])`` for every
        step where contacts entered or left the bridge and the state was re-seated (the
        largest residuals removed and the largest |ν|).
    n_steps : int
    wall_time : float
        Time-loop wall time [s].
    setup_time : float
        Set-up wall time (matrices, factorisations, tables) [s].
    max_position_correction, max_velocity_correction : float
        Largest |g| [m] and |ġ| [m/s] removed by the ``'every_step'`` projection outside
        the event steps: the per-step drift of the acceleration-level scheme.
    """

    events: list = field(default_factory=list)
    n_steps: int = 0
    wall_time: float = float("nan")
    setup_time: float = float("nan")
    max_position_correction: float = 0.0
    max_velocity_correction: float = 0.0


# ------------------------------------------------------------------- BLAS threads
class _SingleThreadedBLAS:
    """Context manager: run the BLAS of numpy/scipy single-threaded.

    The time loop works on small dense matrices (≤ a few hundred rows), for which the
    thread start-up of a multi-threaded OpenBLAS costs more than it saves (a 120 × 120
    solve: ≈ 0.1 ms on one thread, 1–2 ms on two, measured on the 2-core development
    machine). Uses :mod:`threadpoolctl` when installed, otherwise the thread setters of
    the OpenBLAS libraries bundled with numpy/scipy (through ctypes); does nothing if
    neither is available. The previous thread counts are restored on exit.
    """

    def __enter__(self):
        self._restore = []
        self._ctl = None
        try:
            from threadpoolctl import threadpool_limits
            self._ctl = threadpool_limits(limits=1, user_api="blas")
            return self
        except ImportError:
            pass
        for setter, getter in _openblas_thread_functions():
            try:
                self._restore.append((setter, int(getter())))
                setter(1)
            except Exception:  # pragma: no cover - best effort only
                pass
        return self

    def __exit__(self, *exc):
        if self._ctl is not None:
            self._ctl.restore_original_limits()
        for setter, n in self._restore:
            try:
                setter(n)
            except Exception:  # pragma: no cover
                pass
        return False


_OPENBLAS_FUNCTIONS = None


def _openblas_thread_functions():
    """(set, get) thread-count functions of the OpenBLAS builds loaded from numpy.libs
    and scipy.libs (cached; empty if none is found)."""
    global _OPENBLAS_FUNCTIONS
    if _OPENBLAS_FUNCTIONS is not None:
        return _OPENBLAS_FUNCTIONS
    import ctypes
    import glob
    import os

    import scipy

    found = []
    names = (("scipy_openblas_set_num_threads64_", "scipy_openblas_get_num_threads64_"),
             ("scipy_openblas_set_num_threads", "scipy_openblas_get_num_threads"),
             ("openblas_set_num_threads", "openblas_get_num_threads"))
    for module in (np, scipy):
        libs = os.path.join(os.path.dirname(os.path.dirname(module.__file__)),
                            f"{module.__name__}.libs")
        for path in glob.glob(os.path.join(libs, "*openblas*.so*")):
            try:
                # RTLD_NOLOAD (4 on Linux): attach only to a library already loaded
                lib = ctypes.CDLL(path, mode=getattr(os, "RTLD_NOLOAD", 4))
            except OSError:
                continue
            for set_name, get_name in names:
                if hasattr(lib, set_name) and hasattr(lib, get_name):
                    setter, getter = getattr(lib, set_name), getattr(lib, get_name)
                    setter.argtypes = [ctypes.c_int]
                    getter.restype = ctypes.c_int
                    found.append((setter, getter))
                    break
    _OPENBLAS_FUNCTIONS = found
    return found


# ------------------------------------------------------------------- vehicle blocks
@dataclass
class _Vehicles:
    """Stacked vehicle matrices and the contact layout of one vehicle."""

    M: np.ndarray           # (nv, nd, nd)
    C: np.ndarray
    K: np.ndarray
    W: np.ndarray           # (nv, nd, ncv)
    F: np.ndarray           # (nv, nd) gravity
    n_out: int              # DOFs reported per vehicle
    local_axle: np.ndarray  # (ncv,) axle of each local contact row
    component: np.ndarray   # (ncv,) 0 vertical, 1 lateral
    w_left: np.ndarray      # (ncv,) weight of the left-rail row
    w_right: np.ndarray     # (ncv,) weight of the right-rail row
    irr: np.ndarray         # (ncv, 3) weights of (r_v, r_a, r_c)
    loads: np.ndarray | None = None   # moving forces: (nv,) loads [N]

    @property
    def nv(self) -> int:
        return int(self.M.shape[0])

    @property
    def nd(self) -> int:
        return int(self.M.shape[1])

    @property
    def ncv(self) -> int:
        return int(self.local_axle.size)


def _vehicle_blocks(problem: VBIProblem) -> _Vehicles:
    g = problem.gravity
    kind = problem.kind
    if kind == "vehicles":
        cache = {}
        blocks = []
        for v in problem.train.vehicles:
            if id(v) not in cache:
                m = linear_matrices(v)
                cache[id(v)] = (m.M, m.C, m.K, contact_matrix(v), gravity_load(v, g))
            blocks.append(cache[id(v)])
        M, C, K, W, F = (np.stack([b[i] for b in blocks]) for i in range(5))
        local_axle = np.r_[np.repeat(np.arange(4), 2), np.arange(4)]
        component = np.r_[np.zeros(8, int), np.ones(4, int)]
        w_left = np.r_[np.tile([1.0, 0.0], 4), np.full(4, 0.5)]
        w_right = np.r_[np.tile([0.0, 1.0], 4), np.full(4, 0.5)]
        irr = np.vstack([np.tile([[1.0, 0.0, 0.5], [1.0, 0.0, -0.5]], (4, 1)),
                         np.tile([0.0, 1.0, 0.0], (4, 1))])
        return _Vehicles(M, C, K, W, F, N_DOF_VEHICLE, local_axle, component, w_left,
                         w_right, irr)
    if kind == "sprung_mass":
        mats = [v.linear_matrices() for v in problem.train.vehicles]
        M, C, K = (np.stack([getattr(m, k) for m in mats]) for k in ("M", "C", "K"))
        nv = M.shape[0]
        W = np.zeros((nv, 2, 1))
        W[:, 1, 0] = 1.0
        F = np.array([[-v.sprung_mass * g, -v.unsprung_mass * g]
                      for v in problem.train.vehicles])
        n_out = max(v.n_dof for v in problem.train.vehicles)
        return _Vehicles(M, C, K, W, F, n_out, np.zeros(1, int), np.zeros(1, int),
                         np.ones(1), np.zeros(1), np.array([[1.0, 0.0, 0.5]]))
    loads = np.asarray(problem.train.loads, dtype=float)
    nv = loads.size
    z = np.zeros((nv, 0, 0))
    return _Vehicles(z, z, z, np.zeros((nv, 0, 1)), np.zeros((nv, 0)), 0,
                     np.zeros(1, int), np.zeros(1, int), np.ones(1), np.zeros(1),
                     np.zeros((1, 3)), loads=loads)


def _matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched (nv, p, q) @ (nv, q) -> (nv, p)."""
    return np.matmul(A, x[..., None])[..., 0]


# ------------------------------------------------------------------ bridge backends
@dataclass
class _Rows:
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
    """

    idx: np.ndarray
    B: np.ndarray
    cols: np.ndarray | None
    rail: np.ndarray | None
    on: np.ndarray


class _ModalBridge:
    """Modal bridge: M_B = I, C_B = diag 2ζω, K_B = diag ω², A_B⁻¹ = diag d."""

    name = "condensed"

    def __init__(self, problem: VBIProblem, beta: float, gamma: float, h: float):
        b = problem.bridge
        self.problem = problem
        self.n = self.m = b.n_modes
        self.c = 2.0 * b.zeta * b.omega
        self.k = b.omega ** 2
        self.d = 1.0 / (1.0 + gamma * h * self.c + beta * h * h * self.k)
        tr = problem.track
        self.left, self.right = tr.left_table, tr.right_table
        self.same = tr.left is tr.right

    def rows(self, x_on, pos, comp, w_left, w_right):
        """Rows of contacts at axle positions ``x_on[pos]`` (see :class:`_Rows`)."""
        m, n_on = self.m, pos.size
        _, left = self.left.stacked(x_on)
        L = left[pos].reshape(n_on, 3, 2, m)[np.arange(n_on), :, comp, :]
        if self.same:
            B = (w_left + w_right)[:, None, None] * L
        else:
            _, right = self.right.stacked(x_on)
            R = right[pos].reshape(n_on, 3, 2, m)[np.arange(n_on), :, comp, :]
            B = w_left[:, None, None] * L + w_right[:, None, None] * R
        return np.ascontiguousarray(B.transpose(1, 0, 2)), None, None

    def empty_rows(self):
        return np.zeros((3, 0, self.m)), None, None

    # Newmark metric A_B
    def residual(self, f, u, v):
        """f − C_B v − K_B u."""
        return f - self.c * v - self.k * u

    def solve(self, r):
        """A_B⁻¹ r."""
        return self.d * r

    @staticmethod
    def gather(vec, rows: _Rows):
        """Bridge vector restricted to the rows' columns."""
        return vec

    def schur(self, B_left, B_right, rows: _Rows):
        """B_left A_B⁻¹ B_rightᵀ."""
        return (B_left * self.d) @ B_right.T

    def inv_rows_t(self, w, rows: _Rows):
        """A_B⁻¹ E w for ``w`` on the rows' columns (e.g. w = B_0ᵀ λ)."""
        return self.d * w

    @staticmethod
    def scatter(w, rows: _Rows):
        """Full bridge vector from values on the rows' columns."""
        return w

    # mass metric M_B = I
    @staticmethod
    def mass_solve(r):
        return np.array(r, dtype=float)

    @staticmethod
    def mass_schur(B0, rows: _Rows):
        return B0 @ B0.T

    @staticmethod
    def mass_inv_rows_t(w, rows: _Rows):
        return np.array(w, dtype=float)

    def static(self, f):
        """Static modal displacement under the modal force f: q = f / ω²."""
        return np.asarray(f, dtype=float) / self.k

    def external(self, t):
        """Modal external force f(t) [N √kg⁻¹ m... = Φᵀ F]."""
        f = self.problem.external_loads.bridge_modal_force
        if f is None:
            return np.zeros(self.n)
        out = np.asarray(f(t), dtype=float)
        if out.shape != (self.n,):
            raise InputError(f"external_loads.bridge_modal_force: must return shape "
                             f"({self.n},), got {out.shape}")
        return out

    # outputs
    def point_rows(self, points):
        phi = self.problem.bridge.phi
        idx = np.array([6 * p.node + _DOF_LOCAL[p.dof] for p in points], dtype=int)
        return phi[idx] if idx.size else np.zeros((0, self.n))

    def outputs(self, u, v, a, point_rows):
        """(q, q̇, q̈, point displacements, point accelerations)."""
        return u, v, a, point_rows @ u, point_rows @ a


def _spd_lu(A):
    """Sparse LU of a symmetric positive definite matrix: symmetric minimum-degree
    ordering on A + Aᵀ, no pivoting (SuperLU symmetric mode; about 2/3 of the fill of
    the default COLAMD ordering on the arch's Newmark matrix)."""
    return spla.splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                     options=dict(SymmetricMode=True))


class _FEBridge:
    """Full FE bridge: sparse M, K on the free DOFs, C = α M + β K, A_B = sparse LU once,
    ``Z = A_B⁻¹ E`` (stored as Zᵀ) and ``H = Eᵀ Z`` on the rail DOFs E."""

    name = "condensed-fe"

    def __init__(self, problem: VBIProblem, beta: float, gamma: float, h: float):
        model = problem.fe_model
        if model is None:
            raise InputError("bridge_model='fe': problem.fe_model is None (build the "
                             "problem with arch_problem/beam_problem or pass fe_model)")
        mb = problem.bridge
        if mb.phi.shape[0] != model.n_dof:
            raise InputError("bridge_model='fe': problem.fe_model does not match "
                             "problem.bridge (different number of DOFs)")
        self.problem = problem
        K, M = model.assemble()
        free = np.asarray(model.free_dofs)
        self.free, self.n, self.n_dof = free, free.size, model.n_dof
        self.K = K.tocsr()[free][:, free].tocsr()
        self.M = M.tocsr()[free][:, free].tocsr()
        self.alpha, self.beta_r = mb.rayleigh_alpha, mb.rayleigh_beta
        A = (self.M * (1.0 + gamma * h * self.alpha)
             + self.K * (gamma * h * self.beta_r + beta * h * h)).tocsc()
        self.lu = _spd_lu(A)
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
        self.rail_free = np.sort(rail_free[rail_free >= 0])
        self.free_to_rail = np.full(self.n, -1, dtype=np.int64)
        self.free_to_rail[self.rail_free] = np.arange(self.rail_free.size)
        self.ZT = self._rail_solves(self.lu)
        self.H = np.ascontiguousarray(self.ZT[:, self.rail_free])
        self.phi_f = mb.phi[free]
        self.Mphi = self.M @ self.phi_f
        self.phiTM = np.ascontiguousarray(self.Mphi.T)
        self._mass_lu = None

    def _rail_solves(self, lu):
        """``(lu⁻¹ E)ᵀ`` for the unit columns E of the rail DOFs, (n_rail, n) (stored
        transposed so that the rows of the current contacts are contiguous)."""
        ZT = np.empty((self.rail_free.size, self.n))
        for start in range(0, self.rail_free.size, 128):
            sel = self.rail_free[start:start + 128]
            E = np.zeros((self.n, sel.size))
            E[sel, np.arange(sel.size)] = 1.0
            ZT[start:start + sel.size] = lu.solve(E).T
        return ZT

    def _nodal_dense(self, rail):
        """The rail's nodal value/slope rows (vertical, lateral), dense over the rail-DOF
        set: two (2 n_nodes, n_rail) arrays."""
        out = []
        for nodal in rail.nodal_matrices():
            free_cols = self.full_to_free[np.arange(self.n_dof)]
            csr = nodal.tocsr()
            dense = np.zeros((csr.shape[0], self.rail_free.size))
            coo = csr.tocoo()
            f = free_cols[coo.col]
            keep = f >= 0
            np.add.at(dense, (coo.row[keep], self.free_to_rail[f[keep]]), coo.data[keep])
            out.append(dense)
        return out

    def rows(self, x_on, pos, comp, w_left, w_right):
        """Rows from the cubic Hermite interpolation of the nodal rows (as
        :meth:`bridge_fem.track.RailLine.rows`), restricted to the DOFs they touch."""
        if not hasattr(self, "_nodal"):
            rails = (self.left,) if self.same else (self.left, self.right)
            self._nodal = {id(r): self._nodal_dense(r) for r in rails}
        n_on = pos.size
        B = np.zeros((3, n_on, self.rail_free.size))
        for rail, w in ((self.left, w_left), (self.right, w_right)):
            if not np.any(w):
                continue
            seg, t, on = rail.locate(x_on)
            seg, t, on = seg[pos], t[pos], on[pos]
            w = np.where(on, w, 0.0)
            s_ = np.where(on, seg, 0)
            ell = rail.x[s_ + 1] - rail.x[s_]
            bases = hermite_basis(t / ell, ell)               # 3 × (n_on, 4)
            n = rail.n_nodes
            nodal_rows = np.stack([s_, n + s_, s_ + 1, n + s_ + 1], axis=1)   # (n_on, 4)
            vert, lat = self._nodal[id(rail)]
            G = np.where((comp == 0)[:, None, None], vert[nodal_rows], lat[nodal_rows])
            for d in range(3):
                B[d] += w[:, None] * np.einsum("ck,ckr->cr", bases[d], G)
        used = np.flatnonzero(np.any(B != 0.0, axis=(0, 1)))
        return np.ascontiguousarray(B[:, :, used]), self.rail_free[used], used

    def empty_rows(self):
        e = np.zeros(0, dtype=np.int64)
        return np.zeros((3, 0, 0)), e, e

    def residual(self, f, u, v):
        return f - self.alpha * (self.M @ v) - self.K @ (u + self.beta_r * v)

    def solve(self, r):
        return self.lu.solve(r)

    @staticmethod
    def gather(vec, rows: _Rows):
        return vec[rows.cols]

    def schur(self, B_left, B_right, rows: _Rows):
        return B_left @ self.H[np.ix_(rows.rail, rows.rail)] @ B_right.T

    def inv_rows_t(self, w, rows: _Rows):
        return w @ self.ZT[rows.rail]

    def scatter(self, w, rows: _Rows):
        out = np.zeros(self.n)
        out[rows.cols] = w
        return out

    def _mass_factor(self):
        """Sparse LU of M_B and ``Z_M = M_B⁻¹ E`` (first use only: the initial state and
        the events need the mass metric)."""
        if self._mass_lu is None:
            self._mass_lu = _spd_lu(self.M.tocsc())
            self.ZMT = self._rail_solves(self._mass_lu)
            self.HM = np.ascontiguousarray(self.ZMT[:, self.rail_free])
        return self._mass_lu

    def mass_solve(self, r):
        return self._mass_factor().solve(r)

    def mass_schur(self, B0, rows: _Rows):
        self._mass_factor()
        return B0 @ self.HM[np.ix_(rows.rail, rows.rail)] @ B0.T

    def mass_inv_rows_t(self, w, rows: _Rows):
        self._mass_factor()
        return w @ self.ZMT[rows.rail]

    def static(self, f):
        """Static displacement of the free DOFs under the nodal load f: K⁻¹ f."""
        import scipy.sparse.linalg as spla
        return spla.spsolve(self.K.tocsc(), np.asarray(f, dtype=float))

    def external(self, t):
        """Nodal load ``M Φ f(t)`` for the modal external force f(t)."""
        f = self.problem.external_loads.bridge_modal_force
        if f is None:
            return np.zeros(self.n)
        out = np.asarray(f(t), dtype=float)
        if out.shape != (self.phi_f.shape[1],):
            raise InputError(f"external_loads.bridge_modal_force: must return shape "
                             f"({self.phi_f.shape[1]},), got {out.shape}")
        return self.Mphi @ out

    def point_rows(self, points):
        return np.array([self.full_to_free[6 * p.node + _DOF_LOCAL[p.dof]] for p in points],
                        dtype=np.int64)

    def outputs(self, u, v, a, point_idx):
        ok = point_idx >= 0

        def at(vec):
            out = np.zeros(point_idx.size)
            out[ok] = vec[point_idx[ok]]
            return out
        q = self.phiTM @ np.column_stack([u, v, a])
        return q[:, 0], q[:, 1], q[:, 2], at(u), at(a)


# -------------------------------------------------------------------------- solver
class CondensedSolver:
    """The condensed-equation solver of one :class:`~vbi_exudyn.problem.VBIProblem`.

    Most users call :func:`solve_condensed`. The class exposes the stepping for tests
    and studies: :meth:`initial_state`, :meth:`step`, :meth:`run`, and the dense
    matrices of the paper's Eq. (6) (:meth:`dense_condensed_system`, verification only).

    Parameters
    ----------
    problem : VBIProblem
    bridge_model : {'modal', 'fe'}
        Modal bridge (default) or the full FE model ``problem.fe_model``.
    projection : {'every_step', 'events', 'none'} or None
        Constraint projection (module docstring); None (default) takes
        ``problem.integrator.constraint_projection``.
    """

    def __init__(self, problem: VBIProblem, bridge_model: str = "modal",
                 projection: str | None = None):
        if not isinstance(problem, VBIProblem):
            raise InputError("problem: must be a VBIProblem")
        if bridge_model not in BRIDGE_MODELS:
            raise InputError(f"bridge_model: must be one of {BRIDGE_MODELS}, "
                             f"got {bridge_model!r}")
        t0 = _time.perf_counter()
        integ = problem.integrator
        if projection is None:
            projection = getattr(integ, "constraint_projection", "every_step")
        if projection not in PROJECTIONS:
            raise InputError(f"projection: must be one of {PROJECTIONS}, got {projection!r}")
        self.problem = problem
        self.bridge_model = bridge_model
        self.projection = projection
        self.beta, self.gamma = integ.newmark_beta, integ.newmark_gamma
        self.h, self.v = problem.dt, problem.speed
        self.b_alpha, self.b_beta = integ.baumgarte_alpha, integ.baumgarte_beta
        h, beta, gamma, v = self.h, self.beta, self.gamma, self.v
        aa, bb = self.b_alpha, self.b_beta
        # coefficients of W_Vᵀa, B_1 a, B_2 a in the implicit constraint row at t_{n+1}
        self.c0 = 1.0 + 2.0 * aa * gamma * h + bb * bb * beta * h * h
        self.c1 = 2.0 * v * (gamma * h + aa * beta * h * h)
        self.c2 = v * v * beta * h * h

        self.veh = veh = _vehicle_blocks(problem)
        self.bridge = (_ModalBridge if bridge_model == "modal" else _FEBridge)(
            problem, beta, gamma, h)
        self.solver_name = self.bridge.name
        nv, nd, ncv = veh.nv, veh.nd, veh.ncv
        self.n_axles = problem.axle_offsets.shape[1]
        self.n_c = nv * ncv
        self.is_force = veh.loads is not None
        # global contact layout: contact c belongs to vehicle c // ncv
        self.c_axle = (np.repeat(np.arange(nv), ncv) * self.n_axles
                       + np.tile(veh.local_axle, nv))
        self.c_comp = np.tile(veh.component, nv)
        self.c_wl = np.tile(veh.w_left, nv)
        self.c_wr = np.tile(veh.w_right, nv)
        c_irr = np.tile(veh.irr, (nv, 1))

        # vehicle Newmark matrices A_V = M + γh C + βh² K: one Cholesky per distinct block
        if nd:
            A = veh.M + gamma * h * veh.C + beta * h * h * veh.K
            Ainv = np.empty_like(A)
            done = {}
            for j in range(nv):
                key = A[j].tobytes()
                if key not in done:
                    done[key] = sla.cho_solve(sla.cho_factor(A[j]), np.eye(nd))
                Ainv[j] = done[key]
            self.Ainv = Ainv
            self.P = Ainv @ veh.W                                     # A_V⁻¹ W_V
            self.Wt = np.ascontiguousarray(np.swapaxes(veh.W, 1, 2))  # W_Vᵀ
            self.SVb = self.Wt @ self.P                               # (nv, ncv, ncv)
            self.SVb_inv = np.linalg.inv(self.SVb)
            self.SV = sla.block_diag(*self.SVb)

        # contact positions, on-bridge flags and irregularities of every step, at once
        self.times = problem.times
        self.n_steps = problem.n_steps
        self.X = problem.contact_x(self.times).reshape(self.times.size, -1)  # (n_t, n_x)
        tr = problem.track
        on = np.zeros(self.X.shape, dtype=bool)
        for rail in (tr.left, tr.right):
            on |= (self.X >= rail.x[0]) & (self.X <= rail.x[-1])
        self.on_axle = on
        if self.is_force:
            self.irr_c = np.zeros((self.times.size, self.n_c, 3))
        else:
            at = problem.irregularity.evaluate(self.X).derivatives      # (3, 3, n_t, n_x)
            self.irr_c = np.ascontiguousarray(                             # (n_t, n_c, 3)
                np.einsum("dotc,cd->tco", at[:, :, :, self.c_axle], c_irr))
        self.transition = getattr(problem, "rail_transition_length", 0.0) > 0.0
        self.point_rows = self.bridge.point_rows(problem.bridge_points)
        self.events: list = []
        self._max_correction = (0.0, 0.0)
        self._prev_on = None
        self._saddle = None
        self.setup_time = _time.perf_counter() - t0

    # ---------------------------------------------------------------- helpers
    def rows(self, n: int) -> _Rows:
        """Bridge rows of the contacts on the bridge at step n."""
        on = self.on_axle[n]
        idx = np.flatnonzero(on[self.c_axle])
        if idx.size == 0:
            B, cols, rail = self.bridge.empty_rows()
            return _Rows(idx, B, cols, rail, on)
        axles = np.flatnonzero(on)
        pos = np.searchsorted(axles, self.c_axle[idx])
        x_on = self.X[n, axles]
        B, cols, rail = self.bridge.rows(x_on, pos, self.c_comp[idx],
                                         self.c_wl[idx], self.c_wr[idx])
        if self.transition:
            # rail transition at the bridge ends: rows s f, s' f + s f', s'' f + 2 s' f' + s f''
            s0, s1, s2 = (w[pos, None] for w in self.problem.rail_window(x_on))
            B = np.stack([s0 * B[0], s1 * B[0] + s0 * B[1],
                          s2 * B[0] + 2.0 * s1 * B[1] + s0 * B[2]])
        return _Rows(idx, B, cols, rail, on)

    def _vehicle_force(self, t: float) -> np.ndarray:
        F = self.veh.F.copy()
        f = self.problem.external_loads.vehicle_force
        if f is not None and self.veh.nd:
            ext = np.asarray(f(t), dtype=float)
            nv, nd = self.veh.nv, self.veh.nd
            if ext.ndim != 2 or ext.shape[0] != nv or ext.shape[1] not in (nd, self.veh.n_out):
                raise InputError(f"external_loads.vehicle_force: must return shape "
                                 f"({nv}, {self.veh.n_out}), got {ext.shape}")
            F[:, :ext.shape[1]] += ext
        return F

    def residuals(self, st: CondensedState, rows: _Rows, n: int | None = None):
        """Position and velocity residuals g [m], ġ [m/s] of every contact row."""
        n = st.step if n is None else n
        r = self.irr_c[n]
        g = _matvec(self.Wt, st.u_vehicle).ravel() - r[:, 0]
        gd = _matvec(self.Wt, st.v_vehicle).ravel() - self.v * r[:, 1]
        if rows.idx.size:
            B0, B1 = rows.B[0], rows.B[1]
            ub = self.bridge.gather(st.u_bridge, rows)
            vb = self.bridge.gather(st.v_bridge, rows)
            g[rows.idx] -= B0 @ ub
            gd[rows.idx] -= B0 @ vb + self.v * (B1 @ ub)
        return g, gd

    def _contact_solver(self, c0: float, rows: _Rows, bridge_block):
        """Solver of ``(c0 S_V + [bridge_block on rows.idx]) λ = rhs``.

        Only the vehicles with a contact on the bridge are coupled (one dense LU of
        their contact rows); the others use the constant inverse of their S_V block.
        """
        ncv = self.veh.ncv
        idx = rows.idx
        if idx.size == 0:
            def solve(rhs):
                return (_matvec(self.SVb_inv, rhs.reshape(-1, ncv)) / c0).ravel()
            return solve
        coupled = np.unique(idx // ncv)
        cset = (coupled[:, None] * ncv + np.arange(ncv)).ravel()
        S = self.SV[np.ix_(cset, cset)]
        if c0 != 1.0:
            S *= c0
        pos = np.searchsorted(cset, idx)
        S[np.ix_(pos, pos)] += bridge_block
        lu, piv, info = _getrf(S, overwrite_a=True)
        if info != 0:
            raise FloatingPointError(f"condensed solver: singular contact matrix "
                                     f"(LAPACK getrf info {info})")

        def solve(rhs):
            lam = (_matvec(self.SVb_inv, rhs.reshape(-1, ncv)) / c0).ravel()
            lam[cset] = _getrs(lu, piv, rhs[cset])[0]
            return lam
        return solve

    # ---------------------------------------------------------------- initial
    def initial_state(self) -> CondensedState:
        """State at t = 0: bridge at rest, vehicles in (quasi-)static equilibrium on the
        rigid run-in, consistent accelerations and contact forces."""
        veh, nv, nd, ncv = self.veh, self.veh.nv, self.veh.nd, self.veh.ncv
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
            F = self._vehicle_force(0.0)
            rr = self.irr_c[0].reshape(nv, ncv, 3)
            for j in range(nv):
                # static: K u − W λ = F, Wᵀ u = r; quasi-static rate: Wᵀ u̇ = v r'
                u, _ = constrained_statics(
                    veh.K[j], veh.W[j], np.column_stack([F[j], np.zeros(nd)]),
                    np.column_stack([rr[j, :, 0], self.v * rr[j, :, 1]]))
                st.u_vehicle[j], st.v_vehicle[j] = u[:, 0], u[:, 1]
        self._consistent_acceleration(st, rows)
        if not self.is_force:
            st.drift = float(np.max(np.abs(self.residuals(st, rows)[0])))
        self._prev_on = rows.on
        return st

    def _saddle_inverses(self):
        """Per vehicle ``[[M, −W], [Wᵀ, 0]]⁻¹`` (mass metric; a massless contact point
        is fine because the contact fixes it), cached."""
        if self._saddle is None:
            veh, nd, ncv = self.veh, self.veh.nd, self.veh.ncv
            X = np.empty((veh.nv, nd + ncv, nd + ncv))
            done = {}
            for j in range(veh.nv):
                Ms = np.block([[veh.M[j], -veh.W[j]], [veh.W[j].T, np.zeros((ncv, ncv))]])
                key = Ms.tobytes()
                if key not in done:
                    done[key] = np.linalg.inv(Ms)
                X[j] = done[key]
            self._saddle = X
        return self._saddle

    def _consistent_acceleration(self, st: CondensedState, rows: _Rows) -> None:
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
            lam = veh.loads.copy()
            rb = RB if idx.size == 0 else RB - br.scatter(B0.T @ lam[idx], rows)
            st.a_bridge = br.mass_solve(rb)
            st.forces = lam
            return
        nd, ncv, v = veh.nd, veh.ncv, self.v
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
    def step(self, st: CondensedState, rows: _Rows | None = None) -> CondensedState:
        """One Newmark step from ``st`` (time n dt) to n + 1 (``rows``: those of n + 1)."""
        n = st.step
        h, beta, gamma, v = self.h, self.beta, self.gamma, self.v
        veh, br = self.veh, self.bridge
        t = self.times[n + 1]
        hh = h * h
        uVp = st.u_vehicle + h * st.v_vehicle + (0.5 - beta) * hh * st.a_vehicle
        vVp = st.v_vehicle + (1.0 - gamma) * h * st.a_vehicle
        uBp = st.u_bridge + h * st.v_bridge + (0.5 - beta) * hh * st.a_bridge
        vBp = st.v_bridge + (1.0 - gamma) * h * st.a_bridge
        rows = self.rows(n + 1) if rows is None else rows
        idx = rows.idx
        B0, B1, B2 = rows.B
        y = br.solve(br.residual(br.external(t), uBp, vBp))
        if self.is_force:
            lam = veh.loads
            aB = y if idx.size == 0 else y - br.inv_rows_t(B0.T @ lam[idx], rows)
            aV = st.a_vehicle
        else:
            r = self.irr_c[n + 1]
            RV = self._vehicle_force(t) - _matvec(veh.C, vVp) - _matvec(veh.K, uVp)
            AinvR = _matvec(self.Ainv, RV)
            # right-hand side s of the constraint row c0 W_Vᵀ a_V − B̂ a_B = s
            s = v * v * r[:, 2]
            if idx.size:
                ub, vb = br.gather(uBp, rows), br.gather(vBp, rows)
                s[idx] += 2.0 * v * (B1 @ vb) + v * v * (B2 @ ub)
            if self.b_alpha or self.b_beta:
                gd0 = _matvec(self.Wt, vVp).ravel() - v * r[:, 1]
                g0 = _matvec(self.Wt, uVp).ravel() - r[:, 0]
                if idx.size:
                    gd0[idx] -= B0 @ vb + v * (B1 @ ub)
                    g0[idx] -= B0 @ ub
                s -= 2.0 * self.b_alpha * gd0 + self.b_beta ** 2 * g0
            rhs = s - self.c0 * _matvec(self.Wt, AinvR).ravel()
            block = None
            if idx.size:
                Bhat = self.c0 * B0 + self.c1 * B1 + self.c2 * B2
                rhs[idx] += Bhat @ br.gather(y, rows)
                block = br.schur(Bhat, B0, rows)
            lam = self._contact_solver(self.c0, rows, block)(rhs)
            aV = AinvR + _matvec(self.P, lam.reshape(veh.nv, veh.ncv))
            aB = y if idx.size == 0 else y - br.inv_rows_t(B0.T @ lam[idx], rows)
        new = CondensedState(n + 1, uVp + beta * hh * aV, vVp + gamma * h * aV, aV,
                             uBp + beta * hh * aB, vBp + gamma * h * aB, aB,
                             np.array(lam, dtype=float))
        if self.is_force:
            return new
        event = self._prev_on is not None and bool(np.any(rows.on != self._prev_on))
        self._prev_on = rows.on
        if self.projection == "every_step" or (event and self.projection == "events"):
            self._project(new, rows, event)
        new.drift = float(np.max(np.abs(self.residuals(new, rows)[0])))
        return new

    def _project(self, st: CondensedState, rows: _Rows, event: bool) -> None:
        """Re-seat positions, then velocities, on the constraints (metric A), in place.

        ``event`` (contacts entered or left the bridge in this step): the accelerations
        and forces are then recomputed for the new state, the impulse / h is added to the
        forces and the event is logged. Otherwise the corrections are of the order of the
        local integration error; the step's accelerations and forces are kept.
        """
        br, veh = self.bridge, self.veh
        idx = rows.idx
        B0 = rows.B[0]
        block = br.schur(B0, B0, rows) if idx.size else None
        solve = self._contact_solver(1.0, rows, block)
        g, _ = self.residuals(st, rows)
        mu = solve(-g)
        st.u_vehicle += _matvec(self.P, mu.reshape(veh.nv, veh.ncv))
        if idx.size:
            st.u_bridge -= br.inv_rows_t(B0.T @ mu[idx], rows)
        _, gd = self.residuals(st, rows)
        nu = solve(-gd)
        st.v_vehicle += _matvec(self.P, nu.reshape(veh.nv, veh.ncv))
        if idx.size:
            st.v_bridge -= br.inv_rows_t(B0.T @ nu[idx], rows)
        g_max, gd_max = float(np.max(np.abs(g))), float(np.max(np.abs(gd)))
        if event:
            self._consistent_acceleration(st, rows)
            st.forces += nu / self.h
            self.events.append((st.step, g_max, gd_max, float(np.max(np.abs(nu)))))
        else:
            self._max_correction = (max(self._max_correction[0], g_max),
                                    max(self._max_correction[1], gd_max))

    # -------------------------------------------------------------------- run
    def run(self, progress: bool = False, n_steps: int | None = None
            ) -> tuple[SimulationResult, CondensedDiagnostics]:
        """Integrate the whole problem (or only its first ``n_steps`` steps).

        Parameters
        ----------
        progress : bool
            tqdm progress bar on stderr.
        n_steps : int, optional
            Stop early (studies, tests); default all ``problem.n_steps``.

        Returns
        -------
        result : SimulationResult
        diagnostics : CondensedDiagnostics
        """
        p, veh = self.problem, self.veh
        n_steps = self.n_steps if n_steps is None else int(min(n_steps, self.n_steps))
        n_t = n_steps + 1
        nv, nd = veh.nv, veh.nd
        n_m, n_p = p.bridge.n_modes, len(p.bridge_points)
        q, qd, qdd = (np.zeros((n_t, n_m)) for _ in range(3))
        bd, ba = np.zeros((n_t, n_p)), np.zeros((n_t, n_p))
        uv, av = np.zeros((n_t, nv, nd)), np.zeros((n_t, nv, nd))
        lam = np.zeros((n_t, self.n_c))
        drift = np.zeros(n_t)

        def record(k, st):
            q[k], qd[k], qdd[k], bd[k], ba[k] = self.bridge.outputs(
                st.u_bridge, st.v_bridge, st.a_bridge, self.point_rows)
            uv[k], av[k] = st.u_vehicle, st.a_vehicle
            lam[k] = st.forces
            drift[k] = st.drift

        self.events = []
        self._max_correction = (0.0, 0.0)
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=n_steps, file=sys.stderr, desc=self.solver_name, unit="step",
                       mininterval=0.5)
        t0 = _time.perf_counter()
        with _SingleThreadedBLAS():
            st = self.initial_state()
            record(0, st)
            for k in range(n_steps):
                st = self.step(st, self.rows(k + 1))
                record(k + 1, st)
                if bar is not None:
                    bar.update(1)
        wall = _time.perf_counter() - t0
        if bar is not None:
            bar.close()
        result = self._result(n_t, q, qd, qdd, bd, ba, uv, av, lam, drift, wall)
        diag = CondensedDiagnostics(list(self.events), n_steps, wall, self.setup_time,
                                    *self._max_correction)
        return result, diag

    def _result(self, n_t, q, qd, qdd, bd, ba, uv, av, lam, drift, wall):
        p, veh = self.problem, self.veh
        nv, n_ax = veh.nv, self.n_axles
        times = self.times[:n_t]
        carbody = np.zeros((n_t, nv, 3, 2))
        if p.kind == "vehicles":
            forces = lam.reshape(n_t, nv, veh.ncv)
            normal = forces[:, :, :8].reshape(n_t, nv, 4, 2)
            lateral = forces[:, :, 8:]
            vd, va = uv, av
            lb = np.array([vh.half_bogie_distance for vh in p.train.vehicles])
            ay, az = av[..., _CARBODY["y"]], av[..., _CARBODY["z"]]
            ap, ayaw = av[..., _CARBODY["pitch"]], av[..., _CARBODY["yaw"]]
            carbody[:, :, 0, 0], carbody[:, :, 0, 1] = ay, az
            carbody[:, :, 1, 0], carbody[:, :, 1, 1] = ay + lb * ayaw, az - lb * ap
            carbody[:, :, 2, 0], carbody[:, :, 2, 1] = ay - lb * ayaw, az + lb * ap
        else:
            forces = lam.reshape(n_t, nv, 1)
            normal = np.repeat(forces[..., None], 2, axis=-1)
            lateral = np.zeros((n_t, nv, 1))
            if p.kind == "sprung_mass":
                vd, va = uv[..., :veh.n_out], av[..., :veh.n_out]
                carbody[..., 1] = av[:, :, 0, None]
            else:
                vd = va = np.zeros((n_t, nv, 0))
        static = np.asarray(p.static_wheel_loads(), dtype=float)
        if static.shape[-1] == 1:
            static = np.repeat(static, 2, axis=-1)
        return SimulationResult(
            solver=self.solver_name, time=np.array(times), modal_displacement=q,
            modal_velocity=qd, modal_acceleration=qdd,
            bridge_point_names=tuple(pt.name for pt in p.bridge_points),
            bridge_displacement=bd, bridge_acceleration=ba,
            vehicle_displacement=np.ascontiguousarray(vd),
            vehicle_acceleration=np.ascontiguousarray(va),
            carbody_acceleration=carbody, wheel_normal_force=np.ascontiguousarray(normal),
            wheelset_lateral_force=np.ascontiguousarray(lateral),
            contact_x=self.X[:n_t].reshape(n_t, nv, n_ax).copy(),
            on_bridge=self.on_axle[:n_t].reshape(n_t, nv, n_ax).copy(),
            constraint_drift=drift, static_wheel_load=static,
            scenario_text=p.scenario_text, seed=p.seed, wall_time=wall)

    # ------------------------------------------------------ dense Eq. (6), tests
    def dense_condensed_system(self, n: int):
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
        nv, nd = veh.nv, veh.nd
        nm = self.bridge.n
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


def solve_condensed(problem: VBIProblem, bridge_model: str = "modal",
                    progress: bool = False) -> SimulationResult:
    """Solve a VBI problem with the condensed equations (see the module docstring).

    Parameters
    ----------
    problem : VBIProblem
        Any train kind: 31-DOF vehicles, sprung masses or moving forces (AxleLoads).
    bridge_model : {'modal', 'fe'}
        'modal' (default): the modal bridge ``problem.bridge``; 'fe': the full finite
        element model ``problem.fe_model`` (Rayleigh damping ``α M + β K`` with the modal
        bridge's coefficients; rail rows applied directly; for verification runs).
    progress : bool
        Show a tqdm progress bar on stderr.

    Returns
    -------
    SimulationResult
        ``solver`` = 'condensed' or 'condensed-fe'; every field filled (units in
        :class:`~vbi_exudyn.result.SimulationResult`); ``wall_time`` = the time loop [s].
    """
    result, _ = CondensedSolver(problem, bridge_model).run(progress=progress)
    return result
