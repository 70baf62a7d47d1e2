"""The Exudyn system of a :class:`~vbi_exudyn.problem.VBIProblem` (built, not integrated).

:class:`ExudynModel` builds the bridge, the vehicles and the moving contacts as Exudyn
items (the solver's module docstring describes the model) and sends, for any time, the
contact rows and offsets of :class:`~vbi_exudyn.track.layout.ContactLayout` to the
contact objects. Vehicles are built by the builder registered for their model class
(:data:`VEHICLE_BUILDERS`); ``vehicle_model="linear"`` builds any model from its linear
matrices. The model is public so that users can add sensors, graphics or a solution file
to ``model.mbs`` before running (:func:`~vbi_exudyn.solvers.exudyn.build_exudyn_model`).

Every node, object, marker and load has a name (:data:`ITEM_NAMES` lists the patterns;
vehicles and axles count from 1), e.g. ``mbs.GetObjectNumber("vehicle2_carbody")``.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import exudyn as exu
import numpy as np
from exudyn import itemInterface as ei

from vbi_exudyn.errors import InputError, SolverError
from vbi_exudyn.problem import VBIProblem
from vbi_exudyn.solvers.common import VehicleBlocks, static_start, vehicle_blocks
from vbi_exudyn.solvers.exudyn.graphics import DeckGraphics, body_graphics
from vbi_exudyn.solvers.exudyn.options import ExudynOptions
from vbi_exudyn.vehicles.dofs import BODY_KEYS, body_dof_indices
from vbi_exudyn.vehicles.models import RigidBodyVehicle, SprungMass, VehicleModel
from vbi_exudyn.vehicles.springs import (
    body_mass_properties,
    body_reference_positions,
    spring_dampers,
)

__all__ = ["ExudynModel", "ContactState", "VEHICLE_BUILDERS", "REACTION_SIGN", "ITEM_NAMES"]

#: Names of the model's items (``j``: vehicle 1.., ``a``: axle 1.., ``key``: a body key
#: of :data:`~vbi_exudyn.vehicles.dofs.BODY_KEYS`; markers and loads are named after
#: the item they serve, with a suffix).
ITEM_NAMES = {
    "bridge modal coordinates (node)": "bridge_modes",
    "bridge modal body (object)": "bridge",
    "train motion along the track (node, object)": "train_motion",
    "rigid body of a 31-DOF vehicle (node, object)": "vehicle{j}_{key}",
    "suspension spring-damper": "vehicle{j}_{key_a}_{key_b}_spring{n}",
    "sprung mass / its contact point (node)": "vehicle{j}_sprung_mass / vehicle{j}_contact_point",
    "linear vehicle (node, object)": "vehicle{j}_linear",
    "contact constraint to the ground / to the bridge": "vehicle{j}_axle{a}_ground / "
                                                        "vehicle{j}_axle{a}_bridge",
}

#: Node coordinate of NodeRigidBodyRxyz (x, y, z, rx, ry, rz) for each vehicle DOF name.
_NODE_COORD = {"y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}
#: Output steps whose contact rows :meth:`ExudynModel._step_rows` evaluates together (at
#: most; fewer where a block's rows would exceed :data:`_ROW_BLOCK_BYTES`).
_ROW_BLOCK = 256
_ROW_BLOCK_BYTES = 32 * 2 ** 20
#: Sign turning an Exudyn Lagrange multiplier of a contact into the force of the rail on
#: the wheel (solver docstring; checked by the tests against the 71.12 kN load).
REACTION_SIGN = -1.0
#: The same for the multipliers of Exudyn's static solver, which come with the opposite
#: sign (checked by the tests: the first dynamic step continues the static forces).
_STATIC_REACTION_SIGN = 1.0


@dataclass(frozen=True, eq=False)
class ContactState:
    """Contact data at one time, grouped per contact (axle) as the Exudyn objects are.

    Attributes
    ----------
    t : float
        Time [s].
    x : (n_vehicles, n_axles) array
        Contact positions along the track [m].
    on_bridge : (n_vehicles, n_axles) bool array
        Contact point on the bridge (else rigid ground).
    rows : (n_vehicles, n_axles, k, n_modes) array
        Modal rail rows of the k constraints of each axle [1/√kg] (zero off the bridge),
        rail-transition window applied.
    rhs : (n_vehicles, n_axles, k) array
        Irregularity part of each constraint [m].
    """

    t: float
    x: np.ndarray
    on_bridge: np.ndarray
    rows: np.ndarray
    rhs: np.ndarray


@dataclass(frozen=True)
class _Contact:
    """The two constraint objects of one contact group (wheelset or contact point)."""

    ground: int             # constraint to rigid ground (active off the bridge)
    bridge: int             # constraint to the modal coordinates (active on the bridge)
    vehicle: int
    axle: int
    offset0: np.ndarray     # X1 q_ref: reference coordinates included by the marker


class ExudynModel:
    """An assembled Exudyn system for one problem.

    Attributes
    ----------
    SC, mbs : exudyn.SystemContainer, exudyn.MainSystem
    problem : VBIProblem
    layout : ContactLayout
        The contact rows (shared with the condensed solver).
    blocks : VehicleBlocks
        The vehicle models' matrices.
    n_dof : int
        Coordinates per vehicle kept in the state arrays (31, 2 or 0).
    n_steps, dt : int, float
        The problem's number of steps and time step [s].
    dof_index : (n_vehicles, n_dof) int array
        Global ODE2 index of every vehicle coordinate.
    ae_index, ae_index_bridge : (n_vehicles, n_axles, k) int arrays
        Global AE index of the multipliers of the ground and bridge contact objects.
    static_u, static_u_dot : (n_vehicles, n_dof) arrays
        Initial vehicle state (:func:`~vbi_exudyn.solvers.common.static_start`).
    static_lam : (n_vehicles, n_axles, k) array
        Initial contact forces (rail on wheel) [N]; Exudyn's static solution after
        :meth:`solve_static_start`.
    """

    def __init__(self, problem: VBIProblem, options: ExudynOptions) -> None:
        self.problem = problem
        self.options = options
        self.n_modes = problem.bridge.n_modes
        # read in every step (VBIProblem.n_steps is computed from the train each time)
        self.n_steps, self.dt = int(problem.n_steps), float(problem.dt)
        self.layout = problem.contact_layout()
        self.blocks: VehicleBlocks = vehicle_blocks(problem)
        self.k = int(self.layout.axle_rows.shape[1])
        self.static_u, self.static_u_dot, lam = static_start(problem, self.blocks, self.layout)
        self.static_lam = lam[:, self.layout.axle_rows]
        self.n_dof = self.blocks.n_dof
        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        self.exu, self.ei = exu, ei
        self._contacts: list[_Contact] = []
        self._tables: tuple[np.ndarray, np.ndarray] | None = None
        self._row_block: tuple[int, np.ndarray] | None = None   # (first step, rows)
        self.constraint_scale = (float(options.constraint_scale) if options.jacobian_reuse
                                 else 1.0)
        #: a contact changed between its ground and bridge object in the last
        #: :meth:`update_contacts` (the Newton Jacobian must then be renewed)
        self.contacts_switched = False
        self._vehicle_nodes: list[list[tuple[int, int]]] = []     # per vehicle (node, coord)
        self._coordinate_loads: list[list[tuple[int, int]]] = []  # per vehicle (load, dof)
        self._linear_objects: list[tuple[int, np.ndarray]] = []   # (object, gravity vector)
        self._loads_flat = self.blocks.axle_loads.reshape(-1)
        self._all_axles = np.arange(self._loads_flat.size)
        self._build_ground()
        self._build_bridge()
        for j, vehicle in enumerate(problem.vehicle_models):
            build = self._builder(vehicle)
            if build is not None:
                build(self, j, vehicle)
        self.mbs.Assemble()
        self.index_state()

    def _builder(self, vehicle: VehicleModel) -> Callable[..., None] | None:
        if vehicle.n_dof == 0:
            return None
        if self.options.vehicle_model == "linear":
            return ExudynModel._build_linear_vehicle
        try:
            return VEHICLE_BUILDERS[type(vehicle)]
        except KeyError:
            raise InputError(f"exudyn: no Exudyn builder for {type(vehicle).__name__}; "
                              f"use vehicle_model='linear' or register one in "
                              f"VEHICLE_BUILDERS") from None

    # ---------------------------------------------------------------- building
    def _build_ground(self) -> None:
        ei, mbs = self.ei, self.mbs
        node = mbs.AddNode(ei.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0],
                                              name="ground"))
        self.ground_coordinate = mbs.AddMarker(ei.MarkerNodeCoordinate(
            nodeNumber=node, coordinate=0, name="ground_coordinate"))
        self.ground_coordinates = mbs.AddMarker(ei.MarkerNodeCoordinates(
            nodeNumber=node, name="ground_coordinates"))
        self._build_train_motion()

    def _build_train_motion(self) -> None:
        """The train's travel along the track: one coordinate ``train_motion`` held at
        ``x(t) − x(0)`` of the first axle (its constraint's offset, sent each step), to
        which the x coordinate of every rigid body is tied (:meth:`_tie_to_train`).

        The vehicles are thus drawn and sensed in the ground frame, while their equations
        stay those of the frame moving with the train (DESIGN.md): every body of the
        train has the same prescribed x motion at constant speed, so the spring–damper
        forces (relative positions and velocities) and the contact rows (y, z, roll of
        the wheelsets) do not change.
        """
        ei, mbs = self.ei, self.mbs
        speed = float(self.problem.speed)
        self.train_node = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0],
                                                initialCoordinates=[0.0],
                                                initialVelocities=[speed], name="train_motion"))
        mbs.AddObject(ei.ObjectMass1D(mass=1.0, nodeNumber=self.train_node,
                                      name="train_motion",
                                      visualization=ei.VObjectMass1D(show=False)))
        self.train_coordinate = mbs.AddMarker(ei.MarkerNodeCoordinate(
            nodeNumber=self.train_node, coordinate=0, name="train_motion_coordinate"))
        self.train_constraint = mbs.AddObject(ei.ObjectConnectorCoordinate(
            markerNumbers=[self.ground_coordinate, self.train_coordinate], offset=0.0,
            name="train_motion_prescribed"))

    def _tie_to_train(self, node: int, name: str) -> None:
        """Tie the x coordinate of ``node`` to the train's travel (same displacement)."""
        ei, mbs = self.ei, self.mbs
        marker = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=0,
                                                       name=f"{name}_x"))
        mbs.AddObject(ei.ObjectConnectorCoordinate(
            markerNumbers=[self.train_coordinate, marker], offset=0.0, name=f"{name}_travel",
            visualization=ei.VObjectConnectorCoordinate(show=False)))

    def _build_bridge(self) -> None:
        exu, ei, mbs = self.exu, self.ei, self.mbs
        b = self.problem.bridge
        n = self.n_modes
        diag = np.arange(n, dtype=float)

        def sparse_diag(values: np.ndarray) -> Any:
            mc = exu.MatrixContainer()
            mc.SetWithSparseMatrix(np.column_stack([diag, diag, values]), numberOfRows=n,
                                   numberOfColumns=n, useDenseMatrix=False)
            return mc

        zeros = np.zeros(n)
        self.bridge_node = mbs.AddNode(ei.NodeGenericODE2(
            referenceCoordinates=zeros, initialCoordinates=zeros, initialCoordinates_t=zeros,
            numberOfODE2Coordinates=n, name="bridge_modes"))
        self.deck_graphics = DeckGraphics(self.problem, self.bridge_node,
                                          self.options.deformation_scale)
        self.bridge_object = mbs.AddObject(ei.ObjectGenericODE2(
            nodeNumbers=[self.bridge_node], massMatrix=sparse_diag(np.ones(n)),
            stiffnessMatrix=sparse_diag(b.omega ** 2),
            dampingMatrix=sparse_diag(2.0 * b.zeta * b.omega), forceVector=zeros,
            name="bridge", visualization=ei.VObjectGenericODE2(
                graphicsDataUserFunction=self.deck_graphics)))
        self.bridge_marker = mbs.AddMarker(ei.MarkerNodeCoordinates(
            nodeNumber=self.bridge_node, name="bridge_modes_coordinates"))
        self.bridge_force_active = (bool(np.any(self.blocks.axle_loads))
                                    or self.problem.external_loads.bridge_modal_force
                                    is not None)

    def _add_contact(self, j: int, a: int, node: int, X1: np.ndarray,
                     q_ref: np.ndarray) -> None:
        """The ground and the bridge constraint objects of one contact group."""
        ei, mbs = self.ei, self.mbs
        k = X1.shape[0]
        name = f"vehicle{j + 1}_axle{a + 1}"
        marker = mbs.AddMarker(ei.MarkerNodeCoordinates(nodeNumber=node,
                                                        name=f"{name}_contact"))
        X1 = self.constraint_scale * np.ascontiguousarray(X1, dtype=float)
        offset = X1 @ np.asarray(q_ref, dtype=float)
        ground = mbs.AddObject(ei.ObjectConnectorCoordinateVector(
            markerNumbers=[self.ground_coordinates, marker], scalingMarker0=np.zeros((0, 0)),
            scalingMarker1=X1, offset=offset, velocityLevel=False, activeConnector=True,
            name=f"{name}_ground"))
        bridge = mbs.AddObject(ei.ObjectConnectorCoordinateVector(
            markerNumbers=[self.bridge_marker, marker],
            scalingMarker0=np.zeros((k, self.n_modes)), scalingMarker1=X1, offset=offset,
            velocityLevel=False, activeConnector=False, name=f"{name}_bridge"))
        self._contacts.append(_Contact(ground, bridge, j, a, offset))

    def _fix_coordinate(self, node: int, coordinate: int, name: str) -> None:
        """Hold one node coordinate at zero displacement (a 1-equation constraint)."""
        ei, mbs = self.ei, self.mbs
        marker = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate,
                                                       name=f"{name}_coordinate{coordinate}"))
        mbs.AddObject(ei.ObjectConnectorCoordinate(
            markerNumbers=[self.ground_coordinate, marker], offset=0.0,
            name=f"{name}_fixed{coordinate}",
            visualization=ei.VObjectConnectorCoordinate(show=False)))

    def _add_coordinate_loads(self, j: int, dof_map: list[tuple[int, int]]) -> None:
        """One ``LoadCoordinate`` per vehicle DOF for the external vehicle loads."""
        if self.problem.external_loads.vehicle_force is None:
            return
        ei, mbs = self.ei, self.mbs
        loads = []
        for d, (node, coord) in enumerate(dof_map):
            marker = mbs.AddMarker(ei.MarkerNodeCoordinate(
                nodeNumber=node, coordinate=coord, name=f"vehicle{j + 1}_dof{d + 1}"))
            loads.append((mbs.AddLoad(ei.LoadCoordinate(
                markerNumber=marker, load=0.0, name=f"vehicle{j + 1}_dof{d + 1}_load")), d))
        self._coordinate_loads.append(loads)

    def _vehicle_placement(self, j: int, vehicle: Any) -> np.ndarray:
        """Where vehicle j's frame lies in the ground frame at t = 0 [m]: x such that
        each wheelset's centre is above its contact point ``layout.positions(0)``, y the
        loaded track's centre line, z its rail level. Only the drawing and the sensed
        positions depend on it (the contact offsets contain the reference positions)."""
        axle_x = np.asarray(vehicle.axle_x, dtype=float)
        x_contact = self.layout.positions(0.0)[j, :axle_x.size]
        x = x_contact - axle_x
        if np.ptp(x) > 1e-9 * max(1.0, float(np.max(np.abs(x)))):
            raise SolverError(f"vehicle {j + 1}: axle positions of the layout "
                              f"{x_contact.tolist()} do not match the vehicle's axle_x "
                              f"{axle_x.tolist()}")
        track = self.problem.track
        return np.array([float(x[0]), 0.5 * (track.left.y + track.right.y),
                         0.5 * (track.left.z + track.right.z)])

    def _build_rigid_vehicle(self, j: int, model: RigidBodyVehicle) -> None:
        """Seven rigid bodies and the Cartesian spring–dampers of the spring list."""
        ei, mbs = self.ei, self.mbs
        vehicle = model.parameters
        g = self.problem.gravity
        speed = float(self.problem.speed)
        shift = self._vehicle_placement(j, vehicle)
        positions = body_reference_positions(vehicle)
        props = body_mass_properties(vehicle)
        u0, ud0 = self.static_u[j], self.static_u_dot[j]
        nodes, bodies = {}, {}
        for key in BODY_KEYS:
            name = f"vehicle{j + 1}_{key}"
            mass, inertia = props[key]
            ref = positions[key] + shift
            init, init_t = np.zeros(6), np.zeros(6)
            init_t[0] = speed                 # travelling with the train (_tie_to_train)
            for dof, i in body_dof_indices(key).items():
                init[_NODE_COORD[dof]] = u0[i]
                init_t[_NODE_COORD[dof]] = ud0[i]
            node = mbs.AddNode(ei.NodeRigidBodyRxyz(
                referenceCoordinates=[ref[0], ref[1], ref[2], 0.0, 0.0, 0.0],
                initialCoordinates=list(init), initialVelocities=list(init_t), name=name))
            body = mbs.AddObject(ei.ObjectRigidBody(
                mass=float(mass), inertia=[float(inertia[0]), float(inertia[1]),
                                           float(inertia[2]), 0.0, 0.0, 0.0],
                nodeNumber=node, name=name, visualization=ei.VObjectRigidBody(
                    graphicsData=body_graphics(vehicle, key))))
            nodes[key], bodies[key] = node, body
            mbs.AddLoad(ei.LoadMassProportional(
                markerNumber=mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=body,
                                                             name=f"{name}_mass")),
                loadVector=[0.0, 0.0, -g], name=f"{name}_gravity"))
            # the equations of the frame moving with the train: every body's x follows
            # the train's travel (no longitudinal dynamics); no wheelset spin
            self._tie_to_train(node, name)
            if key.startswith("wheelset"):
                self._fix_coordinate(node, 4, name)
        dof_map = [(nodes[key], _NODE_COORD[dof]) for key in BODY_KEYS
                   for dof in body_dof_indices(key)]
        self._vehicle_nodes.append(dof_map)
        # suspension: one Cartesian spring-damper per pair of attachment points
        groups: dict[tuple[str, str, tuple[float, ...], tuple[float, ...]],
                     tuple[np.ndarray, np.ndarray]] = {}
        for s in spring_dampers(vehicle):
            pair = (s.body_a, s.body_b, tuple(s.point_a), tuple(s.point_b))
            k3, c3 = groups.setdefault(pair, (np.zeros(3), np.zeros(3)))
            axis = "xyz".index(s.axis)
            k3[axis] += s.stiffness
            c3[axis] += s.damping
        counts: dict[tuple[str, str], int] = {}
        for (a, b, pa, pb), (k3, c3) in groups.items():
            n = counts[a, b] = counts.get((a, b), 0) + 1
            name = f"vehicle{j + 1}_{a}_{b}_spring{n}"
            ma = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=bodies[a],
                                                     localPosition=list(pa),
                                                     name=f"{name}_point_a"))
            mb = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=bodies[b],
                                                     localPosition=list(pb),
                                                     name=f"{name}_point_b"))
            mbs.AddObject(ei.ObjectConnectorCartesianSpringDamper(
                markerNumbers=[ma, mb], stiffness=list(k3), damping=list(c3),
                offset=[0.0, 0.0, 0.0], name=name,
                visualization=ei.VObjectConnectorCartesianSpringDamper(show=False)))
        # contacts on the wheelset node coordinates (x, y, z, rx, ry, rz)
        b0 = vehicle.half_contact_spacing
        X1 = np.zeros((3, 6))
        X1[0, 2], X1[0, 3] = 1.0, b0          # left wheel: z + b0 roll
        X1[1, 2], X1[1, 3] = 1.0, -b0         # right wheel: z - b0 roll
        X1[2, 1] = 1.0                        # lateral at the rail head: y + r0 roll
        X1[2, 3] = vehicle.wheel_radius       #   (vehicles.matrices.contact_matrix)
        for axle in range(4):
            key = f"wheelset{axle + 1}"
            ref = positions[key] + shift
            self._add_contact(j, axle, nodes[key], X1, np.array([*ref, 0.0, 0.0, 0.0]))
        self._add_coordinate_loads(j, dof_map)

    def _build_linear_vehicle(self, j: int, model: VehicleModel) -> None:
        """Any vehicle model as one ObjectGenericODE2 with its linear M, C, K."""
        exu, ei, mbs = self.exu, self.ei, self.mbs
        blocks = self.blocks

        def dense(a: np.ndarray) -> Any:
            mc = exu.MatrixContainer()
            mc.SetWithDenseMatrix(np.ascontiguousarray(a, dtype=float))
            return mc

        n = blocks.n_dof
        name = f"vehicle{j + 1}_linear"
        node = mbs.AddNode(ei.NodeGenericODE2(
            referenceCoordinates=np.zeros(n), initialCoordinates=self.static_u[j],
            initialCoordinates_t=self.static_u_dot[j], numberOfODE2Coordinates=n, name=name))
        F = blocks.F[j]
        obj = mbs.AddObject(ei.ObjectGenericODE2(
            nodeNumbers=[node], massMatrix=dense(blocks.M[j]),
            stiffnessMatrix=dense(blocks.K[j]), dampingMatrix=dense(blocks.C[j]),
            forceVector=F, name=name, visualization=ei.VObjectGenericODE2(show=False)))
        self._vehicle_nodes.append([(node, d) for d in range(n)])
        self._linear_objects.append((obj, F))
        W = blocks.W[j]
        for a, cols in enumerate(self.layout.axle_rows):
            self._add_contact(j, a, node, W[:, cols].T, np.zeros(n))

    def _build_sprung_mass(self, j: int, model: SprungMass) -> None:
        """Two Node1D (sprung mass, contact point) and a coordinate spring–damper."""
        ei, mbs = self.ei, self.mbs
        vehicle = model.parameters
        g = self.problem.gravity
        u0, ud0 = self.static_u[j], self.static_u_dot[j]
        name = f"vehicle{j + 1}"
        hidden = ei.VObjectMass1D(show=False)
        sprung = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[u0[0]],
                                       initialVelocities=[ud0[0]], name=f"{name}_sprung_mass"))
        mbs.AddObject(ei.ObjectMass1D(mass=vehicle.sprung_mass, nodeNumber=sprung,
                                      name=f"{name}_sprung_mass", visualization=hidden))
        contact = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[u0[1]],
                                        initialVelocities=[ud0[1]],
                                        name=f"{name}_contact_point"))
        if vehicle.unsprung_mass > 0.0:
            mbs.AddObject(ei.ObjectMass1D(mass=vehicle.unsprung_mass, nodeNumber=contact,
                                          name=f"{name}_contact_point", visualization=hidden))
        ms = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=sprung, coordinate=0,
                                                   name=f"{name}_sprung_mass_z"))
        mc = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=contact, coordinate=0,
                                                   name=f"{name}_contact_point_z"))
        mbs.AddObject(ei.ObjectConnectorCoordinateSpringDamper(
            markerNumbers=[mc, ms], stiffness=vehicle.stiffness, damping=vehicle.damping,
            offset=0.0, name=f"{name}_spring",
            visualization=ei.VObjectConnectorCoordinateSpringDamper(show=False)))
        mbs.AddLoad(ei.LoadCoordinate(markerNumber=ms, load=-vehicle.sprung_mass * g,
                                      name=f"{name}_sprung_mass_gravity"))
        if vehicle.unsprung_mass > 0.0:
            mbs.AddLoad(ei.LoadCoordinate(markerNumber=mc, load=-vehicle.unsprung_mass * g,
                                          name=f"{name}_contact_point_gravity"))
        dof_map = [(sprung, 0), (contact, 0)]
        self._vehicle_nodes.append(dof_map)
        self._add_contact(j, 0, contact, np.array([[1.0]]), np.zeros(1))
        self._add_coordinate_loads(j, dof_map[:vehicle.n_dof])

    # --------------------------------------------------------------- indexing
    def index_state(self) -> None:
        """Global ODE2 / AE indices of the vehicle coordinates and the contact multipliers,
        and the per-step bookkeeping of the contacts (after every ``Assemble``)."""
        sd = self.mbs.systemData
        p = self.problem
        self.bridge_index = np.asarray(sd.GetNodeLTGODE2(self.bridge_node), dtype=np.int64)
        n_veh, n_ax = p.axle_offsets.shape
        k = self.k
        self.dof_index = np.zeros((n_veh, self.n_dof), dtype=np.int64)
        for j, dof_map in enumerate(self._vehicle_nodes):
            for d, (node, coord) in enumerate(dof_map[:self.n_dof]):
                self.dof_index[j, d] = sd.GetNodeLTGODE2(node)[coord]
        self.ae_index = np.zeros((n_veh, n_ax, k), dtype=np.int64)
        self.ae_index_bridge = np.zeros_like(self.ae_index)
        for c in self._contacts:
            self.ae_index[c.vehicle, c.axle] = sd.GetObjectLTGAE(c.ground)
            self.ae_index_bridge[c.vehicle, c.axle] = sd.GetObjectLTGAE(c.bridge)
        # A u of every contact from the vehicle coordinates: (n_veh, n_ax, k, n_dof)
        self.contact_A = np.ascontiguousarray(np.swapaxes(
            self.blocks.W[:, :, self.layout.axle_rows], 1, 2).transpose(0, 1, 3, 2))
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

        It starts from the linear equilibrium
        (:func:`~vbi_exudyn.solvers.common.static_start`) and moves it only
        where the rigid-body model differs, i.e. where the vehicle rotates (lateral loads,
        cross-level): the geometric stiffness of the spring preloads. The velocities of
        the quasi-static start are restored afterwards.
        """
        if not self._contacts:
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
            raise SolverError(f"Exudyn static solution of the start state failed: "
                                    f"{exc}") from exc
        finally:
            exu.config.printToConsole = console
        if not ok:
            raise SolverError("Exudyn static solution of the start state failed")
        sd = self.mbs.systemData
        ae = sd.GetAECoordinates()
        self.static_lam = _STATIC_REACTION_SIGN * self.contact_multipliers(ae)
        if np.any(self.static_u_dot != 0.0):
            initial = exu.ConfigurationType.Initial
            rates = np.array(sd.GetODE2Coordinates_t(configuration=initial))
            rates[self.dof_index] = self.static_u_dot
            sd.SetODE2Coordinates_t(rates.tolist(), configuration=initial)

    def contact_multipliers(self, ae: Any) -> np.ndarray:
        """The contact multipliers (n_vehicles, n_axles, k) [N] (Exudyn's sign) in the AE
        vector ``ae``: the sum of a contact's ground and bridge objects (the inactive
        one's is zero), times :attr:`constraint_scale`."""
        ae = np.asarray(ae)
        return self.constraint_scale * (ae[self.ae_index] + ae[self.ae_index_bridge])

    # ------------------------------------------------------------- contact data
    def _step_tables(self) -> tuple[np.ndarray, np.ndarray]:
        """Contact positions (n_steps + 1, n_vehicles, n_axles) [m] and irregularity
        parts (n_steps + 1, n_vehicles, n_axles, k) [m] at the output times k dt,
        evaluated once for the run (they depend on the time only) in blocks of steps."""
        if self._tables is None:
            lay, p = self.layout, self.problem
            x = np.asarray(lay.positions(np.arange(p.n_steps + 1) * p.dt), dtype=float)
            nt, nv, na = x.shape
            rhs = np.zeros((nt, nv, na, self.k))
            if self.k:
                nr = lay.rows.n_rows
                block = 2048
                for i in range(0, nt, block):
                    flat = x[i:i + block].reshape(-1, nv * na)
                    r = lay.irregularity(flat)[..., 0].reshape(-1, nv, nr)
                    rhs[i:i + block] = r[:, :, lay.axle_rows]
            self._tables = (x, rhs)
        return self._tables

    def _step_rows(self, step: int) -> np.ndarray:
        """Rail rows of every contact at output step ``step``, (n_vehicles, n_axles, k,
        n_modes) [1/√kg], zero off the bridge: evaluated for blocks of up to
        :data:`_ROW_BLOCK` steps in one :meth:`ContactLayout.rows_on_bridge` call (the same
        rows as :meth:`ContactLayout.rail_rows` per step) and kept until the run
        leaves the block."""
        if self._row_block is None or not (
                0 <= step - self._row_block[0] < self._row_block[1].shape[0]):
            lay = self.layout
            x_all, _ = self._step_tables()
            size = max(1, min(_ROW_BLOCK, _ROW_BLOCK_BYTES // (8 * lay.n_rows * self.n_modes)))
            first = step - step % size
            X = x_all[first:first + size]
            nt, nv = X.shape[0], X.shape[1]
            t_idx, r_idx, B = lay.rows_on_bridge(X.reshape(nt, -1), n_derivatives=1)
            flat_rows = np.zeros((nt, lay.n_rows, self.n_modes))
            flat_rows[t_idx, r_idx] = B[0]
            rows = flat_rows.reshape(nt, nv, lay.rows.n_rows, self.n_modes)
            self._row_block = (first, np.ascontiguousarray(rows[:, :, lay.axle_rows]))
        first, rows = self._row_block
        return rows[step - first]

    def _step_of(self, t: float) -> int | None:
        """Output step k with t = k dt (to 1e-9 dt), else None."""
        dt = self.dt
        k = int(round(t / dt))
        if 0 <= k <= self.n_steps and abs(t - k * dt) <= 1e-9 * dt:
            return k
        return None

    def contact_state(self, t: float) -> ContactState:
        """Rows and offsets of every contact constraint at time t [s] (from the layout;
        positions, irregularity and rows of the output times from :meth:`_step_tables`
        and :meth:`_step_rows`)."""
        lay = self.layout
        step = self._step_of(t)
        if step is not None:
            x_all, rhs_all = self._step_tables()
            x = x_all[step]
        else:
            x = lay.positions(t)
        on = lay.on_bridge(x)
        nv, na, k, n = x.shape[0], x.shape[1], self.k, self.n_modes
        if k == 0:
            return ContactState(float(t), x, on, np.zeros((nv, na, 0, n)),
                                np.zeros((nv, na, 0)))
        if step is not None:
            return ContactState(float(t), x, on, self._step_rows(step), rhs_all[step])
        flat = x.reshape(-1)
        nr = lay.rows.n_rows
        rhs = lay.irregularity(flat)[:, 0].reshape(nv, nr)[:, lay.axle_rows]
        rows = np.zeros((lay.n_rows, n))
        idx = np.flatnonzero(on.reshape(-1)[lay.row_axle])   # rows are zero off the bridge
        if idx.size:
            rows[idx] = lay.rail_rows(flat, idx, n_derivatives=1)[0]
        rows = rows.reshape(nv, nr, n)[:, lay.axle_rows]
        return ContactState(float(t), x, on, rows, rhs)

    def moving_load_modal_force(self, t: float) -> np.ndarray:
        """Modal force of the moving axle loads at time t, ``−Σ P_k s Φ_left(x_k)``,
        shape (n_modes,); zero without axle loads."""
        if not np.any(self._loads_flat):
            return np.zeros(self.n_modes)
        flat = self.layout.positions(t).reshape(-1)
        rows = self.layout.load_rows(flat, self._all_axles, n_derivatives=1)[0]
        return -(self._loads_flat @ rows)

    def residual(self, state: ContactState, u: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Position-level residual ``A u − R q − r`` [m] of every constraint at the state's
        time (``u``: (n_vehicles, n_dof) coordinates, ``q``: modal coordinates)."""
        if state.rows.shape[-2] == 0:
            return np.zeros(state.rhs.shape)
        Au = np.einsum("vakd,vd->vak", self.contact_A, u)
        # einsum, not matmul: numpy's BLAS would start its threads for the (rows, modes)
        # product in every step
        return Au - np.einsum("vakn,n->vak", state.rows, q) - state.rhs

    # --------------------------------------------------------------- per step
    def update_contacts(self, t: float) -> ContactState:
        """Send the contact data of time t [s] to Exudyn; return it."""
        state = self.contact_state(t)
        # the train's travel x_first(t) - x_first(0) (constant speed)
        self.mbs.SetObjectParameter(self.train_constraint, "offset",
                                    float(self.problem.speed * t))
        if not self._contacts:
            return state
        set_param = self.mbs.SetObjectParameter
        on = state.on_bridge.reshape(-1)
        rhs = state.rhs.reshape(on.size, -1)
        rows = state.rows.reshape(on.size, rhs.shape[1], -1)   # C-contiguous (k, n) blocks
        offsets = self._offset0 + self.constraint_scale * rhs
        if self.constraint_scale != 1.0:
            rows = self.constraint_scale * rows
        changed = np.any(rhs != self._last_rhs, axis=1)
        self._last_rhs = rhs
        self.contacts_switched = bool(np.any(on != self._on_bridge))
        # contacts on the bridge, entering or leaving it, or under a new irregularity
        now, before = on.tolist(), self._on_bridge.tolist()      # Python bools
        for i in np.flatnonzero(on | self._on_bridge | changed).tolist():
            c = self._contacts[i]
            if now[i] != before[i]:
                set_param(c.ground, "activeConnector", not now[i])
                set_param(c.bridge, "activeConnector", now[i])
            if now[i]:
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
            f = self.moving_load_modal_force(t)
            if ext.bridge_modal_force is not None:
                f = f + np.asarray(ext.bridge_modal_force(t), dtype=float)
            self.mbs.SetObjectParameter(self.bridge_object, "forceVector", f)
        if ext.vehicle_force is not None and self.n_dof:
            fv = np.asarray(ext.vehicle_force(t), dtype=float)
            for j, (obj, gravity) in enumerate(self._linear_objects):
                self.mbs.SetObjectParameter(obj, "forceVector", gravity + fv[j])
            for j, loads in enumerate(self._coordinate_loads):
                for load, d in loads:
                    self.mbs.SetLoadParameter(load, "load", float(fv[j, d]))


#: Exudyn builders by vehicle-model class (a third model registers its builder here).
VEHICLE_BUILDERS: dict[type, Callable[[ExudynModel, int, Any], None]] = {
    RigidBodyVehicle: ExudynModel._build_rigid_vehicle,
    SprungMass: ExudynModel._build_sprung_mass,
}
