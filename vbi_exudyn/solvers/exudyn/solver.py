"""The Exudyn VBI engine: :func:`solve_exudyn` turns a :class:`~vbi_exudyn.problem.VBIProblem`
into a :class:`~vbi_exudyn.result.SimulationResult`.

How the model is built
----------------------
* **Bridge**: one ``NodeGenericODE2`` holding the n modal coordinates q and one
  ``ObjectGenericODE2`` with sparse diagonal matrices M = I, K = diag ω², C = diag 2ζω
  (mass-normalised modes of :class:`~bridge_fem.modal.ModalBridge`). Moving axle loads
  and the modal external bridge load enter through its ``forceVector``, sent once per step.
* **31-DOF vehicles** (``kind == 'vehicles'``): the seven bodies of each vehicle are Exudyn
  rigid bodies (``NodeRigidBodyRxyz`` + ``ObjectRigidBody``; masses and principal inertias
  from :func:`~vbi_exudyn.vehicle.body_mass_properties`, centres of mass at
  :func:`~vbi_exudyn.vehicle.body_reference_positions`). The vehicle lives in a frame
  moving with the train (Galilean, DESIGN.md): every body's x coordinate and every
  wheelset's pitch are held at zero by ``ObjectConnectorCoordinate`` constraints, so the
  free coordinates are exactly the 31 DOF (the Tait–Bryan x-y-z angles are roll, pitch and
  yaw). The suspension is one ``ObjectConnectorCartesianSpringDamper`` per pair of
  attachment points of :func:`~vbi_exudyn.vehicle.spring_dampers` — the x, y, z entries of
  the list that share the same two points give the diagonal stiffness and damping of one
  Cartesian element — between ``MarkerBodyPosition`` markers at the real attachment
  points, with zero offset (the points coincide in the unstressed reference configuration).
  Gravity is a ``LoadMassProportional`` on every body. Being a nonlinear multibody model,
  it contains the geometric stiffness of the spring preloads that the linear matrices omit
  (about ``−m_carbody g carbody_cg_above_secondary`` in car-body roll, vehicle.py); the
  vertical response is unaffected at first order, the lateral one somewhat softer.
* **External loads** (``problem.external_loads``): the modal bridge force is added to the
  bridge ``forceVector``; the vehicle forces ``vehicle_force(t)`` (n_vehicles, n_dof) are
  one ``LoadCoordinate`` per vehicle DOF (generalised forces on the node coordinates —
  for the Tait–Bryan angles the torques at small rotations — exactly as the linear model
  applies them), updated each step; both enter the initial equilibrium at t = 0.
* **Sprung masses** (``kind == 'sprung_mass'``): per vehicle a ``Node1D`` +
  ``ObjectMass1D`` for the sprung mass and a ``Node1D`` for the contact point (with an
  ``ObjectMass1D`` when the unsprung mass is > 0, massless otherwise), joined by an
  ``ObjectConnectorCoordinateSpringDamper``; gravity as ``LoadCoordinate``.
* **Moving forces** (``kind == 'moving_forces'``): no DOF; ``−P s(x) Φ_left(x)ᵀ`` in the
  bridge force vector.
* **Rigid contact** (numbers from :mod:`vbi_exudyn.contact`): per wheelset two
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
  ``problem.integrator.spectral_radius``, constant step ``problem.dt``, modified Newton
  with the Jacobian updated at every step, sparse LU (Eigen) with the analysed pattern
  reused.
* **Initial state**: every vehicle in static equilibrium on the rigid approach with the
  contacts at their t = 0 rail heights: first the linear equilibrium (on level rails
  :func:`~vbi_exudyn.vehicle.static_equilibrium`), then Exudyn's static solver from there,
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
  (:meth:`~vbi_exudyn.contact.RailContacts.residual`), independently of Exudyn.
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
  arch, whose rail nodes at the deck ends are not supported). Use
  ``rail_transition_length`` (a C2 transition, shared with the condensed solver); the
  engine warns when it is 0 and the wheels have mass.
* ``newton.active = False`` with modified Newton silently returns an undeformed bridge:
  Newton stays active; its tolerances come from the problem.
* Index-2 (velocity-level) constraints miss the motion of the rows along the bridge and
  the trapezoidal rule is wrong for moving weights: index 3, generalized-α.
* Exudyn's defaults write ``coordinatesSolution.txt`` and use a dense solver: solution,
  sensor and restart files are switched off (no file is written) and the sparse solver is
  chosen. No graphics module is imported.
* Adaptive step reduction would change the output times silently: it is off; a failed
  Newton iteration raises :class:`ExudynSolverError`.
* Initial accelerations are not computed by Exudyn (``computeInitialAccelerations =
  False``): the start is a static equilibrium (zero accelerations), and the system of a
  massless contact point (1-DOF sprung mass) would be singular.
* FFRF reduced-order objects (3 DOF per node; 17–25× slower for a ground-fixed bridge)
  are not used.

Where the time goes (Exudyn timers, ten vehicles, 300 km/h, dt = 1 ms)
-----------------------------------------------------------------------
Measured on the 2-core development machine (shared with other jobs: ±20 % run to run)
with 106 modes (every mode up to 25 Hz of the arch before its calibration): factorisation
≈ 36 %, reaction forces ≈ 21 %, ODE2 Jacobians (rigid bodies, springs) ≈ 14 %, constraint
Jacobians ≈ 10 %, Python pre-step ≈ 12 %, residuals ≈ 6 %; one Newton iteration per step;
3.5–4.1 wall seconds per simulated second (3.1 with 86 modes, 4.7 with 134, 7.4 with
203), against ≈ 9 at 100 modes before the measures below.
Exudyn forms the Jacobian of a ``CoordinateVector`` constraint as the dense product of its
3 × n scaling matrix with the n × n identity Jacobian of ``MarkerNodeCoordinates``, at
every residual (reaction forces ``C_qᵀ λ``) and Jacobian evaluation: ~4 n² operations per
wheelset, the "constraint Jacobians and reaction forces" of the prototype. Measures taken:
(1) the two-object contact above — wheelsets off the bridge (more than half of them in a
ten-vehicle run) use the ground object, whose marker has no coordinates, and the rows of
an inactive bridge object are not multiplied; (2) a rail transition at the bridge ends
(:attr:`VBIProblem.rail_transition_length`) avoids the height and slope jumps that cost
extra Newton iterations and ruin the multipliers; (3) the analysed sparsity pattern is
reused by the sparse LU (≈ −20 %); (4) the pre-step work is vectorised (one rail
evaluation for the contacts on the bridge, only changed parameters sent; ≈ 0.2 ms per
step); (5) Newton's absolute tolerance is scaled to the wheel loads
(:attr:`ExudynSettings.residual_force_scale`), so that the one update per step that the
almost linear equations need is accepted (≈ −15 %).
Parallel threads (2 cores) made it slower. Numbers are in
``scenarios/benchmarks/exudyn_ten_vehicles.py``.
"""
from __future__ import annotations

import sys
import time as _time
import warnings
from dataclasses import dataclass

import numpy as np

from vbi_exudyn.contact import ContactState, RailContacts
from vbi_exudyn.errors import InputError
from vbi_exudyn.result import SimulationResult
from vbi_exudyn.vehicle import (
    BODY_KEYS,
    N_DOF_VEHICLE,
    body_dof_indices,
    body_mass_properties,
    body_reference_positions,
    contact_index,
    constrained_statics,
    contact_matrix,
    dof_index,
    gravity_load,
    linear_matrices,
    spring_dampers,
)

__all__ = ["ExudynSolverError", "ExudynSettings", "ExudynModel", "build_exudyn_model",
           "solve_exudyn"]

_DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")
#: Node coordinate of NodeRigidBodyRxyz (x, y, z, rx, ry, rz) for each vehicle DOF name.
_NODE_COORD = {"y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}
#: Sign turning an Exudyn Lagrange multiplier of a contact into the force of the rail on
#: the wheel (see the module docstring; checked by the tests against the 71.12 kN load).
_REACTION_SIGN = -1.0
#: The same for the multipliers of Exudyn's static solver, which come with the opposite
#: sign (checked by the tests: the first dynamic step continues the static forces).
_STATIC_REACTION_SIGN = 1.0
#: Updates of the progress bar every this many steps.
_PROGRESS_EVERY = 50


class ExudynSolverError(RuntimeError):
    """The Exudyn time integration failed (Newton did not converge, singular system)."""


@dataclass(frozen=True)
class ExudynSettings:
    """Engine options that are not part of the physics problem.

    Attributes
    ----------
    vehicle_model : {'rigid_body', 'linear'}
        ``'rigid_body'`` (default): seven Exudyn rigid bodies and spring–dampers per
        vehicle. ``'linear'``: each vehicle as one ``ObjectGenericODE2`` with the linear
        31-DOF M, C, K of :func:`~vbi_exudyn.vehicle.linear_matrices` — a verification
        switch for tests (the linear model lacks the geometric stiffness of the spring
        preloads).
    residual_force_scale : float or None
        Scale [N] of Newton's absolute tolerance ``newton_tolerance × scale``, which
        Exudyn compares with the residual norm divided by the number of coordinates
        (~10³ here); default 10⁴ × the largest static contact force (or axle load), i.e.
        1e-6 of a wheel load per coordinate with the default ``newton_tolerance`` 1e-10.
        The equations are linear up to the small rotations of the rigid bodies, so one
        Newton update per step (Jacobian of the step) reaches this; on the ten-vehicle
        benchmark the wheel forces then differ by < 3e-3 N, the deflections by < 1e-11 m
        and the car-body accelerations by < 1e-7 m/s² from a 10⁴ times tighter tolerance,
        which needs a second, polishing iteration in most steps (~15 % more time).
    threads : int
        Exudyn worker threads (``parallel.numberOfThreads``); more than 1 was slower on
        the 2-core development machine.
    display_timers : bool
        Print Exudyn's computation-time breakdown after the run (benchmarks).
    """

    vehicle_model: str = "rigid_body"
    residual_force_scale: float | None = None
    threads: int = 1
    display_timers: bool = False

    def __post_init__(self) -> None:
        if self.vehicle_model not in ("rigid_body", "linear"):
            raise InputError(f"vehicle_model: must be 'rigid_body' or 'linear', got "
                             f"{self.vehicle_model!r}")
        if isinstance(self.threads, bool) or int(self.threads) < 1:
            raise InputError(f"threads: must be an integer >= 1, got {self.threads!r}")


# =========================================================================== statics
def _static_states(problem, contacts: RailContacts):
    """Linear static state of every vehicle on the rigid approach at t = 0.

    Solves ``K u = F + W λ``, ``Wᵀ u = r0`` and ``K u̇ = W λ̇``, ``Wᵀ u̇ = v r0'`` per
    vehicle (r0, r0' the contact irregularity and its slope at the t = 0 positions; zero
    with a run-in ramp).

    Returns
    -------
    u, u_dot : (n_vehicles, n_dof) arrays
        Displacements from the reference configuration [m, rad] and velocities.
    lam : (n_vehicles, n_axles, k) array
        Contact forces of the rail on the wheels [N] (P and Q as in DESIGN.md); the axle
        loads for moving forces.
    """
    n_veh = problem.n_vehicles
    if problem.kind == "moving_forces":
        return (np.zeros((n_veh, 0)), np.zeros((n_veh, 0)),
                np.asarray(problem.train.loads, float)[:, None, None])
    state = contacts.state(0.0)         # run_in >= 0: every contact at or before x_start
    slope = contacts.irregularity_slope(0.0)                  # (n_veh, n_ax, k)
    ext = problem.external_loads.vehicle_force
    f_ext = None if ext is None else np.asarray(ext(0.0), dtype=float)
    us, uds, lams = [], [], []
    for j, vehicle in enumerate(problem.train.vehicles):
        if problem.kind == "vehicles":
            K = linear_matrices(vehicle).K
            order = [contact_index(i, s) for i in range(1, 5)
                     for s in ("left", "right", "lateral")]
            W = contact_matrix(vehicle)[:, order]              # (31, 12) per wheelset
            F = gravity_load(vehicle, problem.gravity)
        else:
            K = vehicle.linear_matrices().K
            W = np.array([[0.0], [1.0]])
            F = -problem.gravity * np.array([vehicle.sprung_mass, vehicle.unsprung_mass])
        if f_ext is not None:
            F = F.copy()
            F[:f_ext.shape[1]] += f_ext[j]
        # static state and the quasi-static rate Wᵀ u̇ = v r' of the run-in in one solve
        constraint = np.column_stack([state.rhs[j].reshape(-1),
                                      problem.speed * slope[j].reshape(-1)])
        sol, lam = constrained_statics(K, W, np.column_stack([F, np.zeros_like(F)]),
                                       constraint)
        us.append(sol[:, 0])
        uds.append(sol[:, 1])
        lams.append(lam[:, 0])
    n_dof = max(u.size for u in us)
    u = np.zeros((n_veh, n_dof))
    ud = np.zeros((n_veh, n_dof))
    for j, (uj, udj) in enumerate(zip(us, uds)):
        u[j, :uj.size] = uj
        ud[j, :udj.size] = udj
    lam = np.array(lams).reshape(n_veh, -1, contacts.rows_per_contact)
    return u, ud, lam


# ====================================================================== the model
@dataclass(frozen=True)
class _Contact:
    """The two constraint objects of one contact group (wheelset or contact point)."""

    ground: int             # constraint to rigid ground (active off the bridge)
    bridge: int             # constraint to the modal coordinates (active on the bridge)
    vehicle: int
    axle: int
    offset0: np.ndarray     # X1 q_ref: reference coordinates included by the marker


class ExudynModel:
    """An assembled Exudyn system for one problem (built by :func:`build_exudyn_model`).

    Attributes
    ----------
    SC, mbs : exudyn.SystemContainer, exudyn.MainSystem
    problem : VBIProblem
    contacts : RailContacts
    n_dof : int
        Coordinates per vehicle kept in the state arrays (31, 2 or 0).
    dof_index : (n_vehicles, n_dof) int array
        Global ODE2 index of every vehicle DOF.
    ae_index, ae_index_bridge : (n_vehicles, n_axles, k) int arrays
        Global AE index of the multipliers of the ground and bridge contact objects.
    static_u, static_u_dot, static_lam : arrays
        Initial vehicle state and contact forces (:func:`_static_states`).
    """

    def __init__(self, problem, settings: ExudynSettings) -> None:
        import exudyn as exu
        from exudyn import itemInterface as ei

        self.exu, self.ei = exu, ei
        self.problem = problem
        self.settings = settings
        self.kind = problem.kind
        self.n_modes = problem.bridge.n_modes
        self.contacts = RailContacts(problem)
        self.static_u, self.static_u_dot, self.static_lam = _static_states(problem,
                                                                           self.contacts)
        self.n_dof = int(self.static_u.shape[1])
        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        self._contacts: list[_Contact] = []
        self._vehicle_nodes: list[list[tuple[int, int]]] = []     # per vehicle (node, coord)
        self._coordinate_loads: list[list[tuple[int, int]]] = []  # per vehicle (load, dof)
        self._linear_objects: list[tuple[int, np.ndarray]] = []   # (object, gravity vector)
        self._build_ground()
        self._build_bridge()
        if self.kind == "vehicles":
            build = (self._build_rigid_vehicle if settings.vehicle_model == "rigid_body"
                     else self._build_linear_vehicle)
            for j, vehicle in enumerate(problem.train.vehicles):
                build(j, vehicle)
        elif self.kind == "sprung_mass":
            for j, vehicle in enumerate(problem.train.vehicles):
                self._build_sprung_mass(j, vehicle)
        self.mbs.Assemble()
        self._index_state()

    # ---------------------------------------------------------------- building
    def _build_ground(self) -> None:
        ei, mbs = self.ei, self.mbs
        node = mbs.AddNode(ei.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
        self.ground_coordinate = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node,
                                                                       coordinate=0))
        self.ground_coordinates = mbs.AddMarker(ei.MarkerNodeCoordinates(nodeNumber=node))

    def _build_bridge(self) -> None:
        exu, ei, mbs = self.exu, self.ei, self.mbs
        b = self.problem.bridge
        n = self.n_modes
        diag = np.arange(n, dtype=float)

        def sparse_diag(values):
            mc = exu.MatrixContainer()
            mc.SetWithSparseMatrix(np.column_stack([diag, diag, values]), numberOfRows=n,
                                   numberOfColumns=n, useDenseMatrix=False)
            return mc

        zeros = np.zeros(n)
        self.bridge_node = mbs.AddNode(ei.NodeGenericODE2(
            referenceCoordinates=zeros, initialCoordinates=zeros, initialCoordinates_t=zeros,
            numberOfODE2Coordinates=n))
        self.bridge_object = mbs.AddObject(ei.ObjectGenericODE2(
            nodeNumbers=[self.bridge_node], massMatrix=sparse_diag(np.ones(n)),
            stiffnessMatrix=sparse_diag(b.omega ** 2),
            dampingMatrix=sparse_diag(2.0 * b.zeta * b.omega), forceVector=zeros))
        self.bridge_marker = mbs.AddMarker(ei.MarkerNodeCoordinates(nodeNumber=self.bridge_node))
        self.bridge_force_active = (self.kind == "moving_forces"
                                    or self.problem.external_loads.bridge_modal_force
                                    is not None)

    def _add_contact(self, j: int, a: int, node: int, X1: np.ndarray,
                     q_ref: np.ndarray) -> None:
        """The ground and the bridge constraint objects of one contact group."""
        ei, mbs = self.ei, self.mbs
        k = X1.shape[0]
        marker = mbs.AddMarker(ei.MarkerNodeCoordinates(nodeNumber=node))
        X1 = np.ascontiguousarray(X1, dtype=float)
        offset = X1 @ np.asarray(q_ref, dtype=float)
        ground = mbs.AddObject(ei.ObjectConnectorCoordinateVector(
            markerNumbers=[self.ground_coordinates, marker], scalingMarker0=np.zeros((0, 0)),
            scalingMarker1=X1, offset=offset, velocityLevel=False, activeConnector=True))
        bridge = mbs.AddObject(ei.ObjectConnectorCoordinateVector(
            markerNumbers=[self.bridge_marker, marker],
            scalingMarker0=np.zeros((k, self.n_modes)), scalingMarker1=X1, offset=offset,
            velocityLevel=False, activeConnector=False))
        self._contacts.append(_Contact(ground, bridge, j, a, offset))

    def _fix_coordinate(self, node: int, coordinate: int) -> None:
        """Hold one node coordinate at zero displacement (a 1-equation constraint)."""
        ei, mbs = self.ei, self.mbs
        marker = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
        mbs.AddObject(ei.ObjectConnectorCoordinate(
            markerNumbers=[self.ground_coordinate, marker], offset=0.0))

    def _add_coordinate_loads(self, dof_map) -> None:
        """One ``LoadCoordinate`` per vehicle DOF for the external vehicle loads."""
        if self.problem.external_loads.vehicle_force is None:
            return
        ei, mbs = self.ei, self.mbs
        loads = []
        for d, (node, coord) in enumerate(dof_map):
            marker = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=coord))
            loads.append((mbs.AddLoad(ei.LoadCoordinate(markerNumber=marker, load=0.0)), d))
        self._coordinate_loads.append(loads)

    def _build_rigid_vehicle(self, j: int, vehicle) -> None:
        ei, mbs = self.ei, self.mbs
        g = self.problem.gravity
        shift = np.array([-float(self.problem.train.vehicle_centre_offsets[j]), 0.0, 0.0])
        positions = body_reference_positions(vehicle)
        props = body_mass_properties(vehicle)
        u0, ud0 = self.static_u[j], self.static_u_dot[j]
        nodes, bodies = {}, {}
        for key in BODY_KEYS:
            mass, inertia = props[key]
            ref = positions[key] + shift
            init, init_t = np.zeros(6), np.zeros(6)
            for dof, i in body_dof_indices(key).items():
                init[_NODE_COORD[dof]] = u0[i]
                init_t[_NODE_COORD[dof]] = ud0[i]
            node = mbs.AddNode(ei.NodeRigidBodyRxyz(
                referenceCoordinates=[ref[0], ref[1], ref[2], 0.0, 0.0, 0.0],
                initialCoordinates=list(init), initialVelocities=list(init_t)))
            body = mbs.AddObject(ei.ObjectRigidBody(
                mass=float(mass), inertia=[float(inertia[0]), float(inertia[1]),
                                           float(inertia[2]), 0.0, 0.0, 0.0],
                nodeNumber=node))
            nodes[key], bodies[key] = node, body
            mbs.AddLoad(ei.LoadMassProportional(
                markerNumber=mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=body)),
                loadVector=[0.0, 0.0, -g]))
            # frame moving with the train: no longitudinal motion; no wheelset spin
            self._fix_coordinate(node, 0)
            if key.startswith("wheelset"):
                self._fix_coordinate(node, 4)
        dof_map = [(nodes[key], _NODE_COORD[dof]) for key in BODY_KEYS
                   for dof in body_dof_indices(key)]
        self._vehicle_nodes.append(dof_map)
        # suspension: one Cartesian spring-damper per pair of attachment points
        groups: dict = {}
        for s in spring_dampers(vehicle):
            key = (s.body_a, s.body_b, tuple(s.point_a), tuple(s.point_b))
            k3, c3 = groups.setdefault(key, (np.zeros(3), np.zeros(3)))
            axis = "xyz".index(s.axis)
            k3[axis] += s.stiffness
            c3[axis] += s.damping
        for (a, b, pa, pb), (k3, c3) in groups.items():
            ma = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=bodies[a],
                                                     localPosition=list(pa)))
            mb = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=bodies[b],
                                                     localPosition=list(pb)))
            mbs.AddObject(ei.ObjectConnectorCartesianSpringDamper(
                markerNumbers=[ma, mb], stiffness=list(k3), damping=list(c3),
                offset=[0.0, 0.0, 0.0]))
        # contacts on the wheelset node coordinates (x, y, z, rx, ry, rz)
        b0 = vehicle.half_contact_spacing
        X1 = np.zeros((3, 6))
        X1[0, 2], X1[0, 3] = 1.0, b0          # left wheel: z + b0 roll
        X1[1, 2], X1[1, 3] = 1.0, -b0         # right wheel: z - b0 roll
        X1[2, 1] = 1.0                        # lateral: y
        for a in range(4):
            key = f"wheelset{a + 1}"
            ref = positions[key] + shift
            self._add_contact(j, a, nodes[key], X1, np.array([*ref, 0.0, 0.0, 0.0]))
        self._add_coordinate_loads(dof_map)

    def _build_linear_vehicle(self, j: int, vehicle) -> None:
        exu, ei, mbs = self.exu, self.ei, self.mbs
        mats = linear_matrices(vehicle)

        def dense(a):
            mc = exu.MatrixContainer()
            mc.SetWithDenseMatrix(np.ascontiguousarray(a, dtype=float))
            return mc

        n = N_DOF_VEHICLE
        node = mbs.AddNode(ei.NodeGenericODE2(
            referenceCoordinates=np.zeros(n), initialCoordinates=self.static_u[j],
            initialCoordinates_t=self.static_u_dot[j], numberOfODE2Coordinates=n))
        F = gravity_load(vehicle, self.problem.gravity)
        obj = mbs.AddObject(ei.ObjectGenericODE2(
            nodeNumbers=[node], massMatrix=dense(mats.M), stiffnessMatrix=dense(mats.K),
            dampingMatrix=dense(mats.C), forceVector=F))
        self._vehicle_nodes.append([(node, d) for d in range(n)])
        self._linear_objects.append((obj, F))
        W = contact_matrix(vehicle)
        for a in range(4):
            cols = [contact_index(a + 1, s) for s in ("left", "right", "lateral")]
            self._add_contact(j, a, node, W[:, cols].T, np.zeros(n))

    def _build_sprung_mass(self, j: int, vehicle) -> None:
        ei, mbs = self.ei, self.mbs
        g = self.problem.gravity
        u0, ud0 = self.static_u[j], self.static_u_dot[j]
        sprung = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[u0[0]],
                                       initialVelocities=[ud0[0]]))
        mbs.AddObject(ei.ObjectMass1D(mass=vehicle.sprung_mass, nodeNumber=sprung))
        contact = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[u0[1]],
                                        initialVelocities=[ud0[1]]))
        if vehicle.unsprung_mass > 0.0:
            mbs.AddObject(ei.ObjectMass1D(mass=vehicle.unsprung_mass, nodeNumber=contact))
        ms = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=sprung, coordinate=0))
        mc = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=contact, coordinate=0))
        mbs.AddObject(ei.ObjectConnectorCoordinateSpringDamper(
            markerNumbers=[mc, ms], stiffness=vehicle.stiffness, damping=vehicle.damping,
            offset=0.0))
        mbs.AddLoad(ei.LoadCoordinate(markerNumber=ms, load=-vehicle.sprung_mass * g))
        if vehicle.unsprung_mass > 0.0:
            mbs.AddLoad(ei.LoadCoordinate(markerNumber=mc, load=-vehicle.unsprung_mass * g))
        dof_map = [(sprung, 0), (contact, 0)]
        self._vehicle_nodes.append(dof_map)
        self._add_contact(j, 0, contact, np.array([[1.0]]), np.zeros(1))
        self._add_coordinate_loads(dof_map[:vehicle.n_dof])

    # --------------------------------------------------------------- indexing
    def _index_state(self) -> None:
        sd = self.mbs.systemData
        p = self.problem
        self.bridge_index = np.asarray(sd.GetNodeLTGODE2(self.bridge_node), dtype=np.int64)
        n_veh, n_ax = p.axle_offsets.shape
        k = self.contacts.rows_per_contact
        self.dof_index = np.zeros((n_veh, self.n_dof), dtype=np.int64)
        for j, dof_map in enumerate(self._vehicle_nodes):
            for d, (node, coord) in enumerate(dof_map[:self.n_dof]):
                self.dof_index[j, d] = sd.GetNodeLTGODE2(node)[coord]
        self.ae_index = np.zeros((n_veh, n_ax, k), dtype=np.int64)
        self.ae_index_bridge = np.zeros_like(self.ae_index)
        for c in self._contacts:
            self.ae_index[c.vehicle, c.axle] = sd.GetObjectLTGAE(c.ground)
            self.ae_index_bridge[c.vehicle, c.axle] = sd.GetObjectLTGAE(c.bridge)
        # A u of every contact from the vehicle DOF vector: (n_veh, n_ax, k, n_dof)
        self.contact_A = np.zeros((n_veh, n_ax, k, self.n_dof))
        if self.kind == "vehicles":
            for j, v in enumerate(p.train.vehicles):
                b0 = v.half_contact_spacing
                for a in range(4):
                    iz, ir, iy = (dof_index("wheelset", a + 1, d) for d in ("z", "roll", "y"))
                    A = self.contact_A[j, a]
                    A[0, iz], A[0, ir] = 1.0, b0
                    A[1, iz], A[1, ir] = 1.0, -b0
                    A[2, iy] = 1.0
        elif self.kind == "sprung_mass":
            self.contact_A[:, 0, 0, 1] = 1.0
        # per-step bookkeeping, contacts in the C order of (vehicle, axle)
        self._contacts.sort(key=lambda c: (c.vehicle, c.axle))
        n_c = len(self._contacts)
        self._offset0 = (np.array([c.offset0 for c in self._contacts]).reshape(n_c, k)
                         if n_c else np.zeros((0, k)))
        self._last_rhs = np.full((n_c, k), np.nan)
        self._on_bridge = np.zeros(n_c, dtype=bool)

    # ------------------------------------------------------------ static start
    def solve_static_start(self) -> None:
        """Exudyn static solution at t = 0 (vehicles on the rigid approach, loads of t = 0),
        written to the initial values; the initial contact forces are its multipliers.

        It starts from the linear equilibrium (:func:`_static_states`) and moves it only
        where the rigid-body model differs, i.e. where the vehicle rotates (lateral loads,
        cross-level): the geometric stiffness of the spring preloads. The velocities of
        the quasi-static start are restored afterwards.
        """
        if self.kind == "moving_forces" or not self._contacts:
            return
        exu = self.exu
        s = exu.SimulationSettings()
        s.staticSolver.verboseMode = 0
        s.staticSolver.numberOfLoadSteps = 1
        s.staticSolver.adaptiveStep = False
        s.staticSolver.newton.relativeTolerance = 1e-12
        s.staticSolver.newton.absoluteTolerance = 1e-9 * max(
            float(np.max(np.abs(self.static_lam))), 1.0)
        s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        s.solution.file.write = False
        s.solution.file.writeInitialValues = False
        s.solution.sensors.active = False
        s.solution.restart.write = False
        console = exu.config.printToConsole
        exu.config.printToConsole = False
        try:
            ok = self.mbs.SolveStatic(s, updateInitialValues=True)
        except Exception as exc:
            raise ExudynSolverError(f"Exudyn static solution of the start state failed: "
                                    f"{exc}") from exc
        finally:
            exu.config.printToConsole = console
        if not ok:
            raise ExudynSolverError("Exudyn static solution of the start state failed")
        sd = self.mbs.systemData
        ae = sd.GetAECoordinates()
        self.static_lam = _STATIC_REACTION_SIGN * (ae[self.ae_index]
                                                   + ae[self.ae_index_bridge])
        if np.any(self.static_u_dot != 0.0):
            initial = exu.ConfigurationType.Initial
            v = sd.GetODE2Coordinates_t(configuration=initial)
            v[self.dof_index] = self.static_u_dot
            sd.SetODE2Coordinates_t(v, configuration=initial)

    # --------------------------------------------------------------- per step
    def update_contacts(self, t: float) -> ContactState:
        """Send the contact data of time t [s] to Exudyn; return it."""
        state = self.contacts.state(t)
        if not self._contacts:
            return state
        set_param = self.mbs.SetObjectParameter
        on = state.on_bridge.reshape(-1)
        rhs = state.rhs.reshape(on.size, -1)
        rows = state.rows.reshape(on.size, rhs.shape[1], -1)   # C-contiguous (k, n) blocks
        offsets = self._offset0 + rhs
        changed = np.any(rhs != self._last_rhs, axis=1)
        self._last_rhs = rhs
        # contacts on the bridge, entering or leaving it, or under a new irregularity
        for i in np.flatnonzero(on | self._on_bridge | changed):
            c = self._contacts[i]
            if on[i] != self._on_bridge[i]:
                set_param(c.ground, "activeConnector", not on[i])
                set_param(c.bridge, "activeConnector", bool(on[i]))
            if on[i]:
                set_param(c.bridge, "scalingMarker0", rows[i])
                set_param(c.bridge, "offset", offsets[i])
            else:
                set_param(c.ground, "offset", offsets[i])
        self._on_bridge = on.copy()
        return state

    def update_loads(self, t: float) -> None:
        """Send the moving-load and external forces of time t [s] to Exudyn."""
        ext = self.problem.external_loads
        if self.bridge_force_active:
            f = self.contacts.moving_load_modal_force(t)
            if ext.bridge_modal_force is not None:
                f = f + np.asarray(ext.bridge_modal_force(t), dtype=float)
            self.mbs.SetObjectParameter(self.bridge_object, "forceVector", f)
        if ext.vehicle_force is not None and self.kind != "moving_forces":
            fv = np.asarray(ext.vehicle_force(t), dtype=float)
            for j, (obj, gravity) in enumerate(self._linear_objects):
                self.mbs.SetObjectParameter(obj, "forceVector", gravity + fv[j])
            for j, loads in enumerate(self._coordinate_loads):
                for load, d in loads:
                    self.mbs.SetLoadParameter(load, "load", float(fv[j, d]))


def build_exudyn_model(problem, settings: ExudynSettings | None = None) -> ExudynModel:
    """Build and assemble the Exudyn system of a problem (no time integration).

    Parameters
    ----------
    problem : VBIProblem
    settings : ExudynSettings, optional

    Returns
    -------
    ExudynModel
    """
    return ExudynModel(problem, settings or ExudynSettings())


# ====================================================================== the run
def _simulation_settings(exu, problem, model: ExudynModel, settings: ExudynSettings):
    """Exudyn SimulationSettings of a run (see the module docstring)."""
    s = exu.SimulationSettings()
    ti = s.timeIntegration
    ti.numberOfSteps = problem.n_steps
    ti.startTime = 0.0
    ti.endTime = problem.n_steps * problem.dt
    ti.adaptiveStep = False
    ti.verboseMode = 1 if settings.display_timers else 0
    ga = ti.generalizedAlpha
    ga.spectralRadius = float(problem.integrator.spectral_radius)
    ga.useIndex2Constraints = False
    ga.useNewmark = False
    ga.computeInitialAccelerations = False
    nt = ti.newton
    nt.useModifiedNewton = True
    nt.modifiedNewtonJacUpdatePerStep = True
    nt.relativeTolerance = float(problem.integrator.newton_tolerance)
    scale = settings.residual_force_scale
    if scale is None:
        scale = 1e4 * (float(np.max(np.abs(model.static_lam))) if model.static_lam.size
                       else 1.0)
    nt.absoluteTolerance = float(problem.integrator.newton_tolerance) * max(scale, 1.0)
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    s.linearSolver.reuseAnalyzedPattern = True
    s.solution.file.write = False
    s.solution.file.writeInitialValues = False
    s.solution.sensors.active = False
    s.solution.restart.write = False
    s.show.computationTime = bool(settings.display_timers)
    s.show.statistics = bool(settings.display_timers)
    s.parallel.numberOfThreads = int(settings.threads)
    return s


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
            self.lam[k] = ae[m.ae_index] + ae[m.ae_index_bridge]
        state = self._states.pop(k, None)
        if state is not None and m.ae_index.size:
            Au = np.einsum("vakd,vd->vak", m.contact_A, self.u[k])
            self.drift[k] = float(np.max(np.abs(m.contacts.residual(state, Au, self.q[k]))))


def _warn_rail_ends(problem) -> None:
    """Warn when rigid contacts with wheel mass meet rail jumps at the bridge ends."""
    if problem.rail_transition_length > 0.0 or problem.kind == "moving_forces":
        return
    if problem.kind == "sprung_mass" and all(v.unsprung_mass == 0.0
                                             for v in problem.train.vehicles):
        return          # a massless contact point follows a slope jump without impulse
    ends = np.array([problem.track.x_start, problem.track.x_end])
    mid = np.array([0.5 * (problem.track.x_start + problem.track.x_end)])
    height = any(np.abs(t.evaluate(ends).vertical).max()
                 > 1e-3 * np.abs(t.evaluate(mid).vertical).max()
                 for t in (problem.track.left_table, problem.track.right_table))
    what = ("the rail height (rail nodes at the deck ends are not supported) and slope"
            if height else "the rail slope")
    warnings.warn(
        f"rail_transition_length is 0: {what} jump where a wheel enters or leaves the "
        "deflected bridge; the rigid contact then needs an impulse, which the index-3 "
        "generalized-α scheme turns into a multiplier oscillation decaying like "
        "n·ρ∞^n (P spikes); set VBIProblem.rail_transition_length (e.g. 3 m)",
        stacklevel=3)


def solve_exudyn(problem, progress: bool = False, *,
                 settings: ExudynSettings | None = None) -> SimulationResult:
    """Run a VBI problem with the Exudyn engine (no graphics, no files written).

    Parameters
    ----------
    problem : VBIProblem
        Kinds 'vehicles' (31-DOF), 'sprung_mass' and 'moving_forces'.
    progress : bool
        Show a tqdm progress bar on stderr.
    settings : ExudynSettings, optional
        Engine options (vehicle-model switch for verification, threads, timers).

    Returns
    -------
    SimulationResult
        Every field filled; solver ``'exudyn'`` (``'exudyn-linear'`` with the linear
        vehicle switch). Contact forces as in DESIGN.md: the force of the rail on the
        wheel, P > 0 pressing, Q in +Y [N]. ``wall_time`` is the time integration only.

    Raises
    ------
    ExudynSolverError
        If the time integration fails.
    """
    settings = settings or ExudynSettings()
    _warn_rail_ends(problem)
    model = build_exudyn_model(problem, settings)
    exu = model.exu
    sim = _simulation_settings(exu, problem, model, settings)
    rec = _Recorder(model)
    dt, n_steps = problem.dt, problem.n_steps
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=n_steps, file=sys.stderr, unit="step", desc="exudyn",
                   mininterval=0.5)
    shown = [0]

    def pre_step(mbs, t):
        k = int(round(t / dt))        # Exudyn passes the END time of the coming step
        rec.record(k - 1)
        rec.keep_state(k, model.update_contacts(t))
        model.update_loads(t)
        if bar is not None and k - shown[0] >= _PROGRESS_EVERY:
            bar.update(k - shown[0])
            shown[0] = k
        return True

    rec.keep_state(0, model.update_contacts(0.0))
    model.update_loads(0.0)
    model.solve_static_start()
    model.mbs.SetPreStepUserFunction(pre_step)
    # Exudyn's console messages (e.g. its warning about the memory allocations of the
    # contact Jacobians, harmless here) would break the progress bar; keep them for timers
    console = exu.config.printToConsole
    exu.config.printToConsole = bool(settings.display_timers)
    t0 = _time.perf_counter()
    try:
        ok = model.mbs.SolveDynamic(sim, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    except Exception as exc:  # Exudyn raises RuntimeError (or its own) on failure
        raise ExudynSolverError(f"Exudyn time integration failed: {exc}") from exc
    finally:
        exu.config.printToConsole = console
        if bar is not None:
            bar.update(max(n_steps - shown[0], 0))
            bar.close()
    wall = _time.perf_counter() - t0
    if ok is False:
        raise ExudynSolverError("Exudyn time integration failed (Newton did not converge)")
    rec.record(n_steps)
    if model.ae_index.size:
        # the dynamic solver starts without multipliers: the static contact forces
        rec.lam[0] = model.static_lam / _REACTION_SIGN
    return _result(problem, model, rec, wall, settings)


def _bridge_point_rows(problem) -> np.ndarray:
    idx = [6 * p.node + _DOF_NAMES.index(p.dof) for p in problem.bridge_points]
    return (problem.bridge.phi[idx] if idx
            else np.zeros((0, problem.bridge.n_modes)))


def _carbody_acceleration(problem, u_tt: np.ndarray) -> np.ndarray:
    """(n_t, n_vehicles, 3, 2): centre, above bogie 1, above bogie 2; lateral, vertical."""
    out = np.zeros((u_tt.shape[0], problem.n_vehicles, 3, 2))
    if problem.kind == "vehicles":
        iy, iz = dof_index("carbody", None, "y"), dof_index("carbody", None, "z")
        ip, iw = dof_index("carbody", None, "pitch"), dof_index("carbody", None, "yaw")
        for j, v in enumerate(problem.train.vehicles):
            for slot, x in enumerate((0.0, v.half_bogie_distance, -v.half_bogie_distance)):
                # point (x, 0, 0) from the car-body centre of mass: u + θ × r
                out[:, j, slot, 0] = u_tt[:, j, iy] + x * u_tt[:, j, iw]
                out[:, j, slot, 1] = u_tt[:, j, iz] - x * u_tt[:, j, ip]
    elif problem.kind == "sprung_mass":
        out[:, :, :, 1] = u_tt[:, :, 0][:, :, None]
    return out


def _result(problem, model: ExudynModel, rec: _Recorder, wall: float,
            settings: ExudynSettings) -> SimulationResult:
    n_t = problem.n_steps + 1
    n_veh, n_ax = problem.axle_offsets.shape
    forces = _REACTION_SIGN * rec.lam
    P = np.zeros((n_t, n_veh, n_ax, 2))
    Q = np.zeros((n_t, n_veh, n_ax))
    if problem.kind == "vehicles":
        P[..., 0], P[..., 1], Q[...] = forces[..., 0], forces[..., 1], forces[..., 2]
    elif problem.kind == "sprung_mass":
        P[..., 0] = P[..., 1] = forces[..., 0]
    else:
        P[..., 0] = P[..., 1] = np.asarray(problem.train.loads, dtype=float)[:, None]
    u, u_tt = rec.u, rec.u_tt
    if problem.kind == "sprung_mass":
        n_dof = max(v.n_dof for v in problem.train.vehicles)
        u, u_tt = u[..., :n_dof], u_tt[..., :n_dof]
    rows = _bridge_point_rows(problem)
    times = problem.times
    x = problem.contact_x(times)
    return SimulationResult(
        solver="exudyn" if settings.vehicle_model == "rigid_body" else "exudyn-linear",
        time=times,
        modal_displacement=rec.q,
        modal_velocity=rec.q_t,
        modal_acceleration=rec.q_tt,
        bridge_point_names=tuple(p.name for p in problem.bridge_points),
        bridge_displacement=rec.q @ rows.T,
        bridge_acceleration=rec.q_tt @ rows.T,
        vehicle_displacement=np.ascontiguousarray(u),
        vehicle_acceleration=np.ascontiguousarray(u_tt),
        carbody_acceleration=_carbody_acceleration(problem, rec.u_tt),
        wheel_normal_force=P,
        wheelset_lateral_force=Q,
        contact_x=x,
        on_bridge=(x >= problem.track.x_start) & (x <= problem.track.x_end),
        constraint_drift=rec.drift,
        static_wheel_load=problem.static_wheel_loads(),
        scenario_text=problem.scenario_text,
        seed=problem.seed,
        wall_time=wall,
    )
