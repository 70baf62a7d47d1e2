"""The Exudyn VBI engine: :class:`ExudynSolver` (registered as ``"exudyn"``) turns a
:class:`~vbi_exudyn.problem.VBIProblem` into a :class:`~vbi_exudyn.results.result.SimulationResult`.

How the model is built
----------------------
(:class:`~vbi_exudyn.solvers.exudyn.model.ExudynModel`; each vehicle model is built by the
builder registered for its class in ``VEHICLE_BUILDERS``, any model by its linear
matrices with ``vehicle_model='linear'``.)

* **Bridge**: one ``NodeGenericODE2`` holding the n modal coordinates q and one
  ``ObjectGenericODE2`` with sparse diagonal matrices M = I, K = diag ω², C = diag 2ζω
  (mass-normalised modes of :class:`~bridge_fem.modal.ModalBridge`). Moving axle loads
  and the modal external bridge load enter through its ``forceVector``, sent once per step.
* **31-DOF vehicles** (``RigidBodyVehicle``): the seven bodies of each vehicle are Exudyn
  rigid bodies (``NodeRigidBodyRxyz`` + ``ObjectRigidBody``; masses and principal inertias
  from :func:`~vbi_exudyn.vehicles.body_mass_properties`, centres of mass at
  :func:`~vbi_exudyn.vehicles.body_reference_positions`, placed in the ground frame
  above the contact points at t = 0). The equations are those of the frame moving with
  the train (Galilean, DESIGN.md): every body's x coordinate is tied by an
  ``ObjectConnectorCoordinate`` to one coordinate ``train_motion`` whose position is
  prescribed as the train's travel ``v t`` (one offset sent per step), and every
  wheelset's pitch is held at zero, so the free coordinates are exactly the 31 DOF (the
  Tait–Bryan x-y-z angles are roll, pitch and yaw) while the bodies cross the bridge in
  the ground frame — in the renderer, the solution file and any sensor. A common
  prescribed x motion at constant speed changes neither the spring–damper forces nor
  the contact rows. The suspension is one ``ObjectConnectorCartesianSpringDamper`` per pair of
  attachment points of :func:`~vbi_exudyn.vehicles.spring_dampers` — the x, y, z entries of
  the list that share the same two points give the diagonal stiffness and damping of one
  Cartesian element — between ``MarkerBodyPosition`` markers at the real attachment
  points, with zero offset (the points coincide in the unstressed reference configuration).
  Gravity is a ``LoadMassProportional`` on every body. Being a nonlinear multibody model,
  it contains the geometric stiffness of the spring preloads that the linear matrices omit
  (about ``−m_carbody g carbody_cg_above_secondary`` in car-body roll,
  :mod:`vbi_exudyn.vehicles.matrices`); the
  vertical response is unaffected at first order, the lateral one somewhat softer.
* **External loads** (``problem.external_loads``): the modal bridge force is added to the
  bridge ``forceVector``; the vehicle forces ``vehicle_force(t)`` (n_vehicles, n_dof) are
  one ``LoadCoordinate`` per vehicle DOF (generalised forces on the node coordinates —
  for the Tait–Bryan angles the torques at small rotations — exactly as the linear model
  applies them), updated each step; both enter the initial equilibrium at t = 0.
* **Sprung masses** (``SprungMass``): per vehicle a ``Node1D`` +
  ``ObjectMass1D`` for the sprung mass and a ``Node1D`` for the contact point (with an
  ``ObjectMass1D`` when the unsprung mass is > 0, massless otherwise), joined by an
  ``ObjectConnectorCoordinateSpringDamper``; gravity as ``LoadCoordinate``.
* **Moving forces** (``MovingAxleLoad``): no DOF; ``−P s(x) Φ_left(x)ᵀ`` in the bridge
  force vector.
* **Rigid contact** (rows and offsets from ``ContactLayout``): per wheelset two
  ``ObjectConnectorCoordinateVector`` objects with three equations each (left normal,
  right normal, lateral), both on ``MarkerNodeCoordinates`` of the wheelset node
  (marker 1): ``X1 q_w − X0 q − offset = 0`` with ``X1`` the constant 3 × 6 selection
  ``(z + b0 φ, z − b0 φ, y)`` and ``offset = X1 q_w,ref + irregularity``. The *ground*
  object (marker 0 on a ground node) is active while the wheelset is on the rigid
  approach or behind the bridge; the *bridge* object (marker 0 = ``MarkerNodeCoordinates``
  of the modal node, ``X0`` = the modal rail rows at the current contact point) is active
  while it is on the bridge. A pre-step user function sends, for the END time of the
  coming step (the time Exudyn passes to it), the rows and offsets of the wheelsets on
  the bridge, the offsets of the others when the irregularity under them changed, and
  switches ``activeConnector`` where a wheelset enters or leaves the bridge. The inactive
  object's multiplier is zero; the contact force is the sum of both.
* **Integration**: generalized-α (Exudyn's Arnold–Brüls form), index 3 (position-level
  constraints, exact for constraints that move with time), spectral radius
  ``ExudynOptions.spectral_radius``, constant step ``problem.dt``, sparse LU (Eigen)
  with the analysed pattern reused, modified Newton with the Jacobian updated at every
  step. With ``ExudynOptions.jacobian_reuse`` modified Newton keeps its factorised
  Jacobian over the steps: Exudyn renews it when the iterations stop contracting, and
  the pre-step function asks for a new one when a contact moves between its ground
  and bridge object (a kept Jacobian would hold the old active/inactive rows); every
  contact equation (both objects) is then multiplied by
  ``ExudynOptions.constraint_scale`` [N/m] (``X1``, ``X0`` and the offset; the
  multipliers come out divided by it and are multiplied back when read), so that
  Newton's residual norm, which adds forces [N] and constraint residuals, bounds the
  drift as well as the forces.
* **Initial state**: every vehicle in static equilibrium on the rigid approach with the
  contacts at their t = 0 rail heights: first the linear equilibrium (on level rails
  :func:`~vbi_exudyn.vehicles.static_equilibrium`), then Exudyn's static solver from there,
  so that the rigid-body model starts in *its* equilibrium (the same on level rails
  without lateral loads, where a symmetric vehicle does not rotate; different under a
  lateral load, which the preload roll term amplifies); the quasi-static velocity
  ``K u̇ = W λ̇, Wᵀ u̇ = v r'`` (zero with a run-in ramp); bridge at rest and undeformed;
  zero accelerations.
* **Outputs**: the pre-step function of step k copies the converged state of step k − 1
  (coordinates, velocities, accelerations, Lagrange multipliers) into preallocated arrays;
  the last state is read after the solve. The contact forces are the multipliers with the
  sign of DESIGN.md: Exudyn adds ``C_qᵀ λ`` to the left-hand side, so the generalised force
  of a contact on the wheelset is ``−X1ᵀ λ`` and the force of the rail on the wheel is
  ``P = −λ`` (normal) and ``Q = −λ`` (lateral). The constraint drift is recomputed in
  numpy from the stored state and the rows of the same step
  (:meth:`ExudynModel.residual`), independently of Exudyn.
  Car-body accelerations above the bogies are those of the car-body points at
  ``(±half_bogie_distance, 0, 0)`` from its centre of mass (at its height),
  ``(ÿ + x ψ̈, z̈ − x θ̈)``.

Exudyn pitfalls avoided (exudyn 1.13.6; DESIGN.md "Exudyn model")
-----------------------------------------------------------------
* ``MarkerNodeCoordinates`` returns reference + displacement coordinates: the wheelset's
  reference part ``X1 q_w,ref`` is moved into the constraint offset.
* A wrong-shaped scaling matrix is accepted by ``SetObjectParameter`` and fails later:
  every bridge object is created with a (k × n) zero matrix and only receives
  C-contiguous (k × n) float blocks of the contact-state array (tests compare them with
  :meth:`VBIProblem.rail_rows`); the ground objects have an empty ``scalingMarker0`` and
  a ground marker (no coordinates).
* The multipliers of Exudyn's static solver have the opposite sign to those of the
  dynamic solver; both signs are constants of this module, checked by the tests (the
  first dynamic step continues the static 71.12 kN).
* Rail jumps: index-3 generalized-α follows a kinematically prescribed coordinate with a
  recursion whose double root is −ρ∞, so a jump in rail height or slope (a wheel entering
  or leaving a deflected bridge whose rails are not continuous) becomes a multiplier
  oscillation growing like n ρ∞^n for ~1/ln(1/ρ∞) steps (tens of MN with ρ∞ = 0.9 on the
  arch, whose rail nodes at the deck ends are not supported). The problem's
  ``rail_foundation`` (the default) or ``rail_transition_length`` keeps the rail
  continuous (shared with the condensed solver); the engine warns when neither is set
  and the wheels have mass.
* ``newton.active = False`` with modified Newton silently returns an undeformed bridge:
  Newton stays active; its tolerances come from the options.
* Index-2 (velocity-level) constraints miss the motion of the rows along the bridge and
  the trapezoidal rule is wrong for moving weights: index 3, generalized-α.
* Exudyn's defaults write ``coordinatesSolution.txt`` and use a dense solver: solution,
  sensor and restart files are switched off (no file is written unless
  ``ExudynOptions.solution_file``) and the sparse solver is chosen. The graphics
  (:mod:`vbi_exudyn.solvers.exudyn.graphics`) are data for the renderer; nothing is drawn
  unless a renderer runs.
* Adaptive step reduction would change the output times silently: it is off; a failed
  Newton iteration raises :class:`~vbi_exudyn.errors.SolverError`.
* Initial accelerations are not computed by Exudyn (``computeInitialAccelerations =
  False``): the start is a static equilibrium (zero accelerations), and the system of a
  massless contact point (1-DOF sprung mass) would be singular.
* FFRF reduced-order objects (3 DOF per node; 17–25× slower for a ground-fixed bridge)
  are not used.

Where the time goes
-------------------
Exudyn forms the Jacobian of a ``CoordinateVector`` constraint as the dense product of its
3 × n scaling matrix with the n × n identity Jacobian of ``MarkerNodeCoordinates``, at
every residual (reaction forces ``C_qᵀ λ``) and Jacobian evaluation: ~4 n² operations per
wheelset, the "constraint Jacobians and reaction forces" of the prototype. Measures taken:
(1) the two-object contact above — wheelsets off the bridge (more than half of them in a
ten-vehicle run) use the ground object, whose marker has no coordinates, and the rows of
an inactive bridge object are not multiplied; (2) a continuous rail at the bridge ends
(:attr:`VBIProblem.rail_foundation` or :attr:`VBIProblem.rail_transition_length`)
avoids the height and slope jumps that cost extra Newton iterations and ruin the
multipliers; (3) the analysed sparsity pattern is
reused by the sparse LU — but Exudyn re-analyses it whenever the Jacobian's non-zero
count changes, which it does in almost every step here: round-off entries (~1e-17 to
1e-13) of the rigid bodies' numerical Jacobians are exactly zero in some steps and not
in others (``exudyn_ten_vehicles.py --pattern``). Holding the pattern fixed with tiny
structural entries (``--pinned-pattern``) saves about a quarter of the factorisation, but
the extra objects' Jacobians cost more than that, so the model does not add them; (4) the
pre-step work is vectorised (the rail rows of the contacts on the bridge for blocks of
256 steps in one call, only changed parameters sent; the contact positions and
irregularity of every output time evaluated once for the run; numpy on one BLAS thread
during the integration); (5) Newton's absolute tolerance is scaled to
the wheel loads (:attr:`ExudynOptions.residual_force_scale`); (6) optionally the kept
Jacobian (``jacobian_reuse``): the factorisation and Jacobian are more than half of a
step, but with the train on the bridge the kept Jacobian needs 3–5 iterations per step,
each dominated by the reaction forces of the bridge objects (the n × n identity marker
Jacobian of every bridge object and the 3 × n × n product of every active one), so on
the ten-vehicle job it is about as fast as a new Jacobian every step; it pays while
few wheelsets are on the bridge. (A single contact object for all wheelsets with
Python constraint and Jacobian functions was measured slower than both.)
``scenarios/benchmarks/exudyn_ten_vehicles.py`` prints the timings (Exudyn's own
breakdown with ``display_timers=True``); its ``--floor`` runs the same model with every
contact on rigid ground, the cost of the rigid-body vehicles alone: a lower bound for
any bridge formulation with this vehicle model.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from vbi_exudyn._util.files import atomic_path
from vbi_exudyn._util.threads import single_threaded_blas
from vbi_exudyn.errors import SolverError
from vbi_exudyn.problem import VBIProblem
from vbi_exudyn.results.result import Diagnostics, SimulationResult
from vbi_exudyn.solvers.base import Solver, register
from vbi_exudyn.solvers.common import (
    PhaseTimer,
    assemble_result,
    divergence,
    modal_output_rows,
    modal_point_rows,
    progress_bar,
)
from vbi_exudyn.solvers.exudyn.graphics import configure_scene
from vbi_exudyn.solvers.exudyn.model import REACTION_SIGN, ContactState, ExudynModel
from vbi_exudyn.solvers.exudyn.options import ExudynOptions

__all__ = ["ExudynSolver", "ExudynSimulation", "ContactUpdater", "build_exudyn_model",
           "write_solution_file"]

#: Updates of the progress bar every this many steps.
_PROGRESS_EVERY = 50


def _simulation_settings(model: ExudynModel, options: ExudynOptions) -> object:
    """Exudyn SimulationSettings of a run (see the module docstring)."""
    exu, problem = model.exu, model.problem
    s = exu.SimulationSettings()
    ti = s.timeIntegration
    ti.numberOfSteps = problem.n_steps
    ti.startTime = 0.0
    ti.endTime = problem.n_steps * problem.dt
    ti.adaptiveStep = False
    ti.verboseMode = 1 if options.display_timers else 0
    ga = ti.generalizedAlpha
    ga.spectralRadius = float(options.spectral_radius)
    ga.useIndex2Constraints = False
    ga.useNewmark = False
    ga.computeInitialAccelerations = False
    nt = ti.newton
    nt.useModifiedNewton = True
    nt.relativeTolerance = float(options.newton_tolerance)
    if options.jacobian_reuse:
        # keep the LU over the steps (the contact equations are scaled to forces, so
        # that the residual norm also bounds the constraint drift)
        nt.modifiedNewtonJacUpdatePerStep = False
    else:
        nt.modifiedNewtonJacUpdatePerStep = True
    scale = options.residual_force_scale
    if scale is None:
        scale = 1e4 * (float(np.max(np.abs(model.static_lam))) if model.static_lam.size
                       else 1.0)
    nt.absoluteTolerance = float(options.newton_tolerance) * max(scale, 1.0)
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    s.linearSolver.reuseAnalyzedPattern = True
    s.solution.file.write = False
    s.solution.file.writeInitialValues = False
    s.solution.sensors.active = False
    s.solution.restart.write = False
    if options.solution_file is not None:
        period = (max(0.01, problem.dt) if options.solution_period is None
                  else options.solution_period)
        write_solution_file(s, options.solution_file, period, problem.dt)
    s.show.computationTime = bool(options.display_timers)
    s.show.statistics = bool(options.display_timers)
    s.parallel.numberOfThreads = int(options.threads)
    return s


def write_solution_file(settings: object, path: str, period: float, dt: float) -> None:
    """Switch on Exudyn's solution file in ``settings``: text format, the initial state and
    a row every ``period`` rounded to whole steps (at least one), node coordinates only
    (what ``exudyn.interactive.SolutionViewer`` needs; no velocities, accelerations or
    multipliers), written to ``path`` (its folder is created).

    Parameters
    ----------
    settings : exudyn.SimulationSettings
    path : str
        Solution file.
    period : float
        Time between rows [s] (at least one step).
    dt : float
        Time step [s].
    """
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    f = settings.solution.file           # type: ignore[attr-defined]
    f.write = True
    f.name = str(path)
    f.writeInitialValues = True
    f.writePeriod = max(round(period / dt), 1) * dt
    f.binary = False
    f.export.velocities = False
    f.export.accelerations = False
    f.export.algebraicCoordinates = False
    f.export.dataCoordinates = False
    f.export.ODE1Velocities = False


class _Recorder:
    """Copies Exudyn's state into preallocated arrays (called one step late)."""

    def __init__(self, model: ExudynModel) -> None:
        p = model.problem
        n_t = p.n_steps + 1
        n = model.n_modes
        self.model = model
        self.q = np.zeros((n_t, n))
        self.q_t = np.zeros((n_t, n))
        self.q_tt = np.zeros((n_t, n))
        self.u = np.zeros((n_t,) + model.dof_index.shape)
        self.u_tt = np.zeros((n_t,) + model.dof_index.shape)
        self.lam = np.zeros((n_t,) + model.ae_index.shape)
        self.drift = np.zeros(n_t)
        self._states: dict[int, ContactState] = {}

    def keep_state(self, k: int, state: ContactState) -> None:
        """Contact data of output step k, used for the drift when step k is recorded."""
        self._states[k] = state

    def record(self, k: int) -> None:
        """Copy the current (converged) Exudyn state into output step k."""
        sd = self.model.mbs.systemData
        m = self.model
        q_all = sd.GetODE2Coordinates()
        q_tt_all = sd.GetODE2Coordinates_tt()
        self.q[k] = q_all[m.bridge_index]
        self.q_t[k] = sd.GetODE2Coordinates_t()[m.bridge_index]
        self.q_tt[k] = q_tt_all[m.bridge_index]
        if m.dof_index.size:
            self.u[k] = q_all[m.dof_index]
            self.u_tt[k] = q_tt_all[m.dof_index]
        if m.ae_index.size:
            ae = sd.GetAECoordinates()
            # the inactive object of a contact has a zero multiplier
            self.lam[k] = m.contact_multipliers(ae)
        state = self._states.pop(k, None)
        if state is not None and m.ae_index.size:
            self.drift[k] = float(np.max(np.abs(m.residual(state, self.u[k], self.q[k]))))


class ContactUpdater:
    """The pre-step user function of the model (``mbs.SetPreStepUserFunction``).

    Called by Exudyn before each step with the END time t of the coming step, it

    1. copies the converged state of the previous step into the recorder (the outputs),
    2. stops the integration (returns False) when that state has diverged
       (:func:`~vbi_exudyn.solvers.common.divergence`; the reason is kept in
       :attr:`invalid`),
    3. sends the contact rows and offsets, the train's travel and the loads of time t
       (:meth:`ExudynModel.update_contacts`, :meth:`ExudynModel.update_loads`),
    4. with ``ExudynOptions.jacobian_reuse``, asks the solver (``mbs.sys
       ['dynamicSolver']``, stored by ``SolveDynamic(..., storeSolver=True)``) for a new
       Jacobian when a contact moved between its ground and bridge object.

    Ctrl-C during the integration sets :attr:`interrupted` and stops it.

    Attributes
    ----------
    last_good : int
        Last output step recorded and found valid (−1 before the first).
    invalid : list of str
        Reasons the run is invalid (empty for a good run).
    interrupted : bool
    """

    def __init__(self, model: ExudynModel) -> None:
        self.model = model
        self.recorder = _Recorder(model)
        self.point_rows = modal_point_rows(model.problem)
        self.last_good = -1
        self.invalid: list[str] = []
        self.interrupted = False
        self.bar: object | None = None
        self._shown = 0

    def start(self) -> None:
        """Send the contact data and loads of t = 0 (before the static start)."""
        self.recorder.keep_state(0, self.model.update_contacts(0.0))
        self.model.update_loads(0.0)

    def check(self, k: int) -> str | None:
        """Divergence reason of recorded output step k, or None."""
        rec = self.recorder
        return divergence(k, k * self.model.dt, rec.lam[k], rec.u[k],
                          self.point_rows @ rec.q[k], rec.q[k])

    def __call__(self, mbs: object, t: float) -> bool:
        model, rec = self.model, self.recorder
        try:
            k = int(round(t / model.dt))   # Exudyn passes the END time of the step
            if k > model.n_steps:
                self.invalid.append(f"stopped: Exudyn asked for t = {t:.6g} s, after the "
                                    f"problem's last step")
                return False
            rec.record(k - 1)
            reason = self.check(k - 1)
            if reason is not None:
                self.invalid.append(reason)
                return False          # stop: steps 0 .. k-2 are kept
            self.last_good = k - 1
            rec.keep_state(k, model.update_contacts(t))
            model.update_loads(t)
            if model.contacts_switched and model.options.jacobian_reuse:
                # a kept Jacobian would still hold the old active/inactive contact rows
                if not self._request_jacobian(mbs):
                    return False
            if self.bar is not None and k - self._shown >= _PROGRESS_EVERY:
                self.bar.update(k - self._shown)     # type: ignore[attr-defined]
                self._shown = k
            return True
        except KeyboardInterrupt:     # re-raised after Exudyn has returned
            self.interrupted = True
            return False

    def _request_jacobian(self, mbs: object) -> bool:
        """Ask Exudyn's running solver for a new Jacobian in the coming step (False, with
        the reason in :attr:`invalid`, when the solver is not reachable)."""
        solver = getattr(mbs, "sys", {}).get("dynamicSolver")
        if solver is None:
            self.invalid.append("stopped: jacobian_reuse needs the solver in "
                                "mbs.sys['dynamicSolver'] (SolveDynamic(..., storeSolver=True))")
            return False
        solver.conv.jacobianUpdateRequested = True
        return True

    def close_bar(self) -> None:
        """Complete and close the progress bar (if any)."""
        if self.bar is not None:
            self.bar.update(max(self.model.problem.n_steps - self._shown, 0))  # type: ignore
            self.bar.close()                                              # type: ignore
            self.bar = None


class ExudynSimulation:
    """An Exudyn model of a problem, ready to run: what :func:`build_exudyn_model` returns.

    Add sensors, graphics or a solution file to :attr:`mbs` / :attr:`settings`, then
    :meth:`run` (which integrates with :attr:`settings` and returns the result), or
    call :meth:`prepare`, integrate yourself (``sim.mbs.SolveDynamic(sim.settings,
    solverType=exudyn.DynamicSolverType.GeneralizedAlpha)``) and call :meth:`result`.
    The time stepping (start, end, step count, constant step) must stay the problem's:
    the outputs are recorded at its steps by the :attr:`updater`.

    Attributes
    ----------
    model : ExudynModel
        The built model (item numbers, contact state, index maps).
    SC, mbs : exudyn.SystemContainer, exudyn.MainSystem
    settings : exudyn.SimulationSettings
        The settings of the module docstring (generalized-α, sparse LU, Newton
        tolerances); with ``ExudynOptions.solution_file`` the solution file is on.
    updater : ContactUpdater
        The pre-step user function (already set on ``mbs``).
    """

    def __init__(self, model: ExudynModel, options: ExudynOptions, timer: PhaseTimer) -> None:
        self.model, self.options, self._timer = model, options, timer
        self.SC, self.mbs = model.SC, model.mbs
        self.problem = model.problem
        self.updater = ContactUpdater(model)
        self.prepare()
        self.settings = _simulation_settings(model, options)
        configure_scene(self.SC, self.problem)
        self._solved = False

    def prepare(self) -> None:
        """Assemble the model if items were added since (sensors, bodies, markers), then
        send the contact data and loads of t = 0 and solve the static start.

        Exudyn's ``Assemble`` resets the initial state to the nodes' initial coordinates,
        which would lose the static start (a sensor added after the build would then
        change the contact forces: tests/solvers/test_exudyn_model.py): :meth:`run` calls
        this itself when the system is not consistent; call it before your own
        ``mbs.SolveDynamic``.
        """
        with self._timer("static_start"):
            # no pre-step function in the static solve (it would move the train to the
            # static solver's pseudo-time); set again afterwards
            self.mbs.SetPreStepUserFunction(0)  # type: ignore[arg-type]  # 0 clears it
            if not self.mbs.systemIsConsistent:
                self.mbs.Assemble()
                self.model.index_state()
            self.updater.start()
            self.model.solve_static_start()
        self.mbs.SetPreStepUserFunction(self.updater)

    def _check_settings(self) -> None:
        ti = self.settings.timeIntegration          # type: ignore[attr-defined]
        p = self.problem
        end = p.n_steps * p.dt
        if (ti.numberOfSteps != p.n_steps or abs(ti.endTime - end) > 1e-9 * end
                or ti.startTime != 0.0 or ti.adaptiveStep):
            raise SolverError(
                f"settings.timeIntegration: must keep the problem's time stepping "
                f"(startTime 0, endTime {end:g} s, numberOfSteps {p.n_steps}, adaptiveStep "
                f"False): the outputs are recorded at its steps; got startTime "
                f"{ti.startTime:g}, endTime {ti.endTime:g}, numberOfSteps {ti.numberOfSteps}")

    def run(self, progress: bool = False) -> SimulationResult:
        """Integrate with :attr:`settings` (once) and return the result; ``progress``
        shows a progress bar. With ``ExudynOptions.render`` the renderer shows the run
        and the call returns when its window is closed. With
        ``ExudynOptions.solution_file`` Exudyn writes to a temporary file beside it,
        moved onto it when the run has a result: a failed or interrupted run leaves no
        solution file."""
        if self._solved:
            raise SolverError("ExudynSimulation.run: already run; build a new model")
        self._check_settings()
        if not self.mbs.systemIsConsistent:       # items added since the build
            self.prepare()
        if self.options.solution_file is None:
            return self._integrate(progress)
        with atomic_path(self.options.solution_file) as tmp:
            self.settings.solution.file.name = str(tmp)      # type: ignore[attr-defined]
            return self._integrate(progress)

    def _integrate(self, progress: bool) -> SimulationResult:
        """SolveDynamic with the progress bar, the renderer and the failure handling."""
        model, options, upd = self.model, self.options, self.updater
        exu = model.exu
        if options.render:
            if not self.SC.renderer.Start():
                raise SolverError("--render: Exudyn's renderer did not start (no display?)")
            self.mbs.WaitForUserToContinue()
        upd.bar = progress_bar(progress and not options.render, self.problem.n_steps,
                               "exudyn")
        # Exudyn's console messages (e.g. its warning about the memory allocations of the
        # contact Jacobians, harmless here) would break the progress bar; keep them for timers
        console = exu.config.printToConsole
        exu.config.printToConsole = bool(options.display_timers)
        ok: bool | None = None
        failure = ""
        try:
            # the pre-step function's small numpy products on one BLAS thread
            with self._timer("integration"), single_threaded_blas():
                ok = self.mbs.SolveDynamic(self.settings,
                                           solverType=exu.DynamicSolverType.GeneralizedAlpha,
                                           storeSolver=True)
        except Exception as exc:  # Exudyn raises RuntimeError (or its own) on failure
            if upd.interrupted:
                raise KeyboardInterrupt from None
            if upd.last_good < 0 and not upd.invalid:
                raise SolverError(f"exudyn: time integration failed: {exc}") from exc
            ok, failure = False, " ".join(str(exc).split())[:200]
        finally:
            exu.config.printToConsole = console
            upd.close_bar()
            if options.render:
                self.SC.renderer.DoIdleTasks(0.05)
                self.SC.WaitForRenderEngineStopFlag()
                self.SC.renderer.Stop()
        return self.result(ok, failure)

    def result(self, ok: bool | None = True, failure: str = "") -> SimulationResult:
        """The result of the integration just done (``ok``: what ``SolveDynamic``
        returned; ``failure``: the text of an exception it raised)."""
        upd, rec, model = self.updater, self.updater.recorder, self.model
        self._solved = True
        if upd.interrupted:
            raise KeyboardInterrupt
        invalid = upd.invalid
        n_steps, dt = self.problem.n_steps, self.problem.dt
        if ok is False and not invalid:
            if upd.last_good < 0:
                raise SolverError("exudyn: time integration failed (Newton did not converge)")
            # Newton failed on the step after the last good one: a diverging run
            t_fail = (upd.last_good + 1) * dt
            invalid.append(f"diverged: Newton did not converge on the step to t = "
                           f"{t_fail:.6g} s, step {upd.last_good + 1}"
                           + (f" ({failure})" if failure else ""))
        with self._timer("output"):
            if invalid:
                n_t = max(upd.last_good, 0) + 1
            else:
                rec.record(n_steps)
                reason = upd.check(n_steps)
                if reason is not None:
                    invalid.append(reason)
                n_t = n_steps if reason is not None else n_steps + 1
            if model.ae_index.size:
                # the dynamic solver starts without multipliers: the static contact forces
                rec.lam[0] = model.static_lam / REACTION_SIGN
            return self._assemble(n_t, tuple(invalid))

    def _assemble(self, n_t: int, invalid_reasons: tuple[str, ...]) -> SimulationResult:
        """The result of the first ``n_t`` output steps."""
        problem, model, rec = self.problem, self.model, self.updater.recorder
        layout = model.layout
        # multipliers per (vehicle, axle, k) -> the layout's rows, rail-on-wheel sign
        rows = np.zeros((n_t, layout.n_vehicles, layout.rows.n_rows))
        rows[:, :, layout.axle_rows] = REACTION_SIGN * rec.lam[:n_t]
        iterations = model.mbs.sys["dynamicSolver"].it
        diagnostics = Diagnostics(
            n_steps=n_t - 1, newton_iterations=int(iterations.newtonStepsCount),
            factorisations=int(iterations.newtonJacobiCount),
            wall_time=dict(self._timer.times), invalid_reasons=invalid_reasons)
        output_rows = modal_output_rows(problem)      # points, then member outputs
        q, q_tt = rec.q[:n_t], rec.q_tt[:n_t]
        return assemble_result(
            problem, layout, model.blocks,
            solver="exudyn" if self.options.vehicle_model == "rigid_body" else "exudyn-linear",
            n_t=n_t, q=q, q_t=rec.q_t[:n_t], q_tt=q_tt,
            point_displacement=q @ output_rows.T, point_acceleration=q_tt @ output_rows.T,
            u=rec.u[:n_t], u_tt=rec.u_tt[:n_t], multipliers=rows.reshape(n_t, -1),
            drift=rec.drift[:n_t], diagnostics=diagnostics)


def build_exudyn_model(problem: VBIProblem,
                       options: ExudynOptions | None = None) -> ExudynSimulation:
    """The Exudyn model of ``problem``, built, in its static start state and ready to run.

    Parameters
    ----------
    problem : VBIProblem
    options : ExudynOptions, optional
        Defaults: ``ExudynOptions()``.

    Returns
    -------
    ExudynSimulation
        ``.mbs`` (named items, :data:`~vbi_exudyn.solvers.exudyn.model.ITEM_NAMES`),
        ``.settings``, ``.updater`` and ``.run()``.

    Examples
    --------
    >>> sim = build_exudyn_model(problem)                      # doctest: +SKIP
    >>> body = sim.mbs.GetObjectNumber("vehicle1_carbody")     # doctest: +SKIP
    >>> sim.settings.solution.file.write = True                # doctest: +SKIP
    >>> result = sim.run()                                     # doctest: +SKIP
    """
    return ExudynSolver(problem, options)._simulation(stacklevel=4)


def _warn_rail_ends(problem: VBIProblem, stacklevel: int) -> None:
    """Warn when rigid contacts with wheel mass meet rail jumps at the bridge ends."""
    if (problem.rail_transition_length > 0.0 or problem.rail_foundation is not None
            or not any(m.contact_has_mass for m in problem.vehicle_models)):
        return      # a massless contact point follows a slope jump without impulse
    ends = np.array([problem.track.x_start, problem.track.x_end])
    mid = np.array([0.5 * (problem.track.x_start + problem.track.x_end)])
    height = any(np.abs(t.evaluate(ends).vertical).max()
                 > 1e-3 * np.abs(t.evaluate(mid).vertical).max()
                 for t in (problem.track.left_table, problem.track.right_table))
    what = ("the rail height (rail nodes at the deck ends are not supported) and slope"
            if height else "the rail slope")
    warnings.warn(
        f"rail_transition_length is 0 and rail_foundation None: {what} jump where a "
        "wheel enters or leaves the "
        "deflected bridge; the rigid contact then needs an impulse, which the index-3 "
        "generalized-α scheme turns into a multiplier oscillation decaying like "
        "n·ρ∞^n (P spikes); set VBIProblem.rail_foundation (the default)",
        stacklevel=stacklevel)


@register
class ExudynSolver(Solver):
    """The Exudyn engine (module docstring): ``ExudynSolver(problem, ExudynOptions(...))``.

    :meth:`build` returns the assembled :class:`ExudynModel`; :meth:`simulation` the
    model in its start state with settings and pre-step function
    (:func:`build_exudyn_model`); :meth:`run` integrates it and returns the result.
    ``result.solver`` is ``'exudyn'`` (``'exudyn-linear'`` with the linear vehicle
    switch); contact forces as in DESIGN.md: the force of the rail on the wheel, P > 0
    pressing, Q in +Y [N]. No files are written unless ``options.solution_file``.
    """

    name = "exudyn"
    Options = ExudynOptions
    options: ExudynOptions

    def __init__(self, problem: VBIProblem, options: ExudynOptions | None = None) -> None:
        super().__init__(problem, options)
        self.model: ExudynModel | None = None
        self._timer = PhaseTimer()

    def build(self) -> ExudynModel:
        """Build and assemble the Exudyn system (once; no time integration)."""
        if self.model is None:
            with self._timer("setup"):
                self.model = ExudynModel(self.problem, self.options)
        return self.model

    def simulation(self) -> ExudynSimulation:
        """The built model in its static start state, ready to run."""
        return self._simulation(stacklevel=4)

    def _simulation(self, stacklevel: int) -> ExudynSimulation:
        """:meth:`simulation`, the rail-ends warning pointing ``stacklevel`` frames up
        from :func:`_warn_rail_ends` (``warnings.warn``'s count): the user's line."""
        _warn_rail_ends(self.problem, stacklevel)
        return ExudynSimulation(self.build(), self.options, self._timer)

    def run(self, progress: bool = False) -> SimulationResult:
        return self._simulation(stacklevel=5).run(progress)   # the caller of solve()
