"""`VehicleModel`: the one vehicle interface the solvers use.

A vehicle model gives everything a solver needs about one vehicle, so that no solver
tests what kind of train it runs: its DOF count and labels, its linear matrices, its
contact matrix and local contact rows (:class:`~vbi_exudyn.track.layout.ContactRows`),
its gravity load, the loads it puts on the rails without a constraint (moving axle
loads), its static wheel loads and the rows that turn its DOF accelerations into the
car-body accelerations reported in results. Three implementations:

* :class:`RigidBodyVehicle` — the 31-DOF vehicle (car body, two bogies, four
  wheelsets; :mod:`vbi_exudyn.vehicles.matrices`), three rows per wheelset;
* :class:`SprungMass` — the 1-DOF sprung mass or 2-DOF sprung + unsprung mass
  benchmark vehicle, one row on the left rail line;
* :class:`MovingAxleLoad` — a constant force, no DOF and no row; its load acts on the
  bridge as the modal force ``−P s(x) Φ_left(x)ᵀ``.

Solvers that build their own representation of a vehicle (the Exudyn engine's rigid
bodies) look the builder up by the model's class, never by a string.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol, runtime_checkable

import numpy as np

from vbi_exudyn._util.arrays import frozen_array
from vbi_exudyn._util.checks import check_number
from vbi_exudyn.errors import InputError
from vbi_exudyn.track.layout import LATERAL, VERTICAL, ContactRows
from vbi_exudyn.vehicles.dofs import CONTACT_LABELS, DOF_LABELS, N_DOF_VEHICLE, dof_index
from vbi_exudyn.vehicles.matrices import (
    VehicleMatrices,
    contact_matrix,
    gravity_load,
    linear_matrices,
)
from vbi_exudyn.vehicles.parameters import SprungMassParameters, VehicleParameters
from vbi_exudyn.vehicles.statics import static_equilibrium

__all__ = ["VehicleModel", "RigidBodyVehicle", "SprungMass", "MovingAxleLoad",
           "CARBODY_POINTS"]

#: Car-body output points of every model (axis 2 of ``SimulationResult.carbody_acceleration``).
CARBODY_POINTS = ("centre", "above_bogie1", "above_bogie2")


@runtime_checkable
class VehicleModel(Protocol):
    """What a solver needs to know about one vehicle.

    Attributes
    ----------
    n_dof : int
        Coordinates of the vehicle (31, 2 or 0), measured from the reference
        configuration (springs unstressed, rails level).
    dof_labels : tuple of str
        One label per coordinate.
    n_reported_dof : int
        Leading coordinates reported in results (the massless contact point of a 1-DOF
        sprung mass is a coordinate but not a DOF of the vehicle).
    n_axles : int
        Contact points (axles).
    contact : ContactRows
        The local constraint rows.
    contact_matrix : (n_dof, n_rows) array
        W: column c is the gradient of row c with respect to the coordinates; ``W λ`` is
        the generalised force of the contact forces λ on the vehicle.
    axle_loads : (n_axles,) array
        Loads the vehicle puts on the left rail line without a constraint [N] (moving
        forces); zeros for constrained vehicles.
    carbody_rows : (3, 2, n_dof) array
        Car-body acceleration (lateral, vertical) at :data:`CARBODY_POINTS` per unit DOF
        acceleration; zeros where the model has no car body.
    contact_has_mass : bool
        A rigid contact with a wheel mass behind it (an impulse is needed to follow a
        jump in rail slope).
    """

    @property
    def n_dof(self) -> int: ...
    @property
    def dof_labels(self) -> tuple[str, ...]: ...
    @property
    def n_reported_dof(self) -> int: ...
    @property
    def n_axles(self) -> int: ...
    @property
    def contact(self) -> ContactRows: ...
    @property
    def contact_matrix(self) -> np.ndarray: ...
    @property
    def axle_loads(self) -> np.ndarray: ...
    @property
    def carbody_rows(self) -> np.ndarray: ...
    @property
    def contact_has_mass(self) -> bool: ...

    def matrices(self) -> VehicleMatrices:
        """Linear M, C, K of the coordinates."""
        ...

    def gravity_load(self, gravity: float) -> np.ndarray:
        """Generalised gravity load of the coordinates [N], shape (n_dof,)."""
        ...

    def static_wheel_loads(self, gravity: float) -> np.ndarray:
        """Static normal force on every wheel on rigid level rails [N], (n_axles, 2)."""
        ...


def _wheelset_rows() -> ContactRows:
    """The 12 rows of a 31-DOF vehicle, in the column order of :func:`contact_matrix`."""
    axle = np.r_[np.repeat(np.arange(4), 2), np.arange(4)]
    component = np.r_[np.full(8, VERTICAL), np.full(4, LATERAL)]
    rail = np.vstack([np.tile([[1.0, 0.0], [0.0, 1.0]], (4, 1)), np.full((4, 2), 0.5)])
    irregularity = np.vstack([np.tile([[1.0, 0.0, 0.5], [1.0, 0.0, -0.5]], (4, 1)),
                              np.tile([0.0, 1.0, 0.0], (4, 1))])
    force_map = np.vstack([np.tile([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], (4, 1)),
                           np.tile([0.0, 0.0, 1.0], (4, 1))])
    return ContactRows(CONTACT_LABELS, axle, component, rail, irregularity, force_map)


@dataclass(frozen=True, eq=False)
class RigidBodyVehicle:
    """The 31-DOF rail vehicle of :class:`VehicleParameters` as a :class:`VehicleModel`.

    Parameters
    ----------
    parameters : VehicleParameters
    """

    parameters: VehicleParameters

    n_dof = N_DOF_VEHICLE
    dof_labels = DOF_LABELS
    n_reported_dof = N_DOF_VEHICLE
    n_axles = 4
    contact_has_mass = True

    def __post_init__(self) -> None:
        if not isinstance(self.parameters, VehicleParameters):
            raise InputError("RigidBodyVehicle.parameters: must be a VehicleParameters")

    @cached_property
    def contact(self) -> ContactRows:
        return _wheelset_rows()

    @cached_property
    def contact_matrix(self) -> np.ndarray:
        return frozen_array(contact_matrix(self.parameters))

    @cached_property
    def axle_loads(self) -> np.ndarray:
        return frozen_array(np.zeros(4))

    @cached_property
    def carbody_rows(self) -> np.ndarray:
        """Point (x, 0, 0) from the car-body centre of mass: (ÿ + x ψ̈, z̈ − x θ̈), x = 0
        and ±half_bogie_distance (bogie 1 at the front, +x)."""
        rows = np.zeros((3, 2, N_DOF_VEHICLE))
        iy, iz = dof_index("carbody", None, "y"), dof_index("carbody", None, "z")
        ip, iw = dof_index("carbody", None, "pitch"), dof_index("carbody", None, "yaw")
        lb = self.parameters.half_bogie_distance
        for slot, x in enumerate((0.0, lb, -lb)):
            rows[slot, 0, iy], rows[slot, 0, iw] = 1.0, x
            rows[slot, 1, iz], rows[slot, 1, ip] = 1.0, -x
        return frozen_array(rows)

    def matrices(self) -> VehicleMatrices:
        return self._matrices

    @cached_property
    def _matrices(self) -> VehicleMatrices:
        return linear_matrices(self.parameters)

    def gravity_load(self, gravity: float) -> np.ndarray:
        return gravity_load(self.parameters, gravity)

    def static_wheel_loads(self, gravity: float) -> np.ndarray:
        return static_equilibrium(self.parameters, gravity).wheel_loads


@dataclass(frozen=True, eq=False)
class SprungMass:
    """A sprung-mass benchmark vehicle as a :class:`VehicleModel`.

    Coordinates ``(z_sprung, z_contact)`` (z up, from the reference): the sprung mass and
    the contact point below its spring–damper (the unsprung mass, or a massless point
    prescribed by the contact for a 1-DOF vehicle, which is then not reported). One row:
    ``z_contact = w_left + r_v + r_c/2`` (the left rail line).

    Parameters
    ----------
    parameters : SprungMassParameters
    """

    parameters: SprungMassParameters

    n_dof = 2
    dof_labels = ("sprung.z", "contact.z")
    n_axles = 1

    def __post_init__(self) -> None:
        if not isinstance(self.parameters, SprungMassParameters):
            raise InputError("SprungMass.parameters: must be a SprungMassParameters")

    @property
    def n_reported_dof(self) -> int:
        return self.parameters.n_dof

    @property
    def contact_has_mass(self) -> bool:
        return self.parameters.unsprung_mass > 0.0

    @cached_property
    def contact(self) -> ContactRows:
        return ContactRows(("contact.normal",), np.array([0]), np.array([VERTICAL]),
                           np.array([[1.0, 0.0]]), np.array([[1.0, 0.0, 0.5]]),
                           np.array([[1.0, 1.0, 0.0]]))

    @cached_property
    def contact_matrix(self) -> np.ndarray:
        return frozen_array([[0.0], [1.0]])

    @cached_property
    def axle_loads(self) -> np.ndarray:
        return frozen_array(np.zeros(1))

    @cached_property
    def carbody_rows(self) -> np.ndarray:
        """The sprung mass's vertical acceleration in every slot."""
        rows = np.zeros((3, 2, 2))
        rows[:, 1, 0] = 1.0
        return frozen_array(rows)

    def matrices(self) -> VehicleMatrices:
        """M, C, K of ``(z_sprung, z_contact)``; with ``unsprung_mass = 0`` the second row
        of M is zero (the contact prescribes that coordinate)."""
        p = self.parameters
        pattern = np.array([[1.0, -1.0], [-1.0, 1.0]])
        return VehicleMatrices(M=np.diag([p.sprung_mass, p.unsprung_mass]),
                               C=p.damping * pattern, K=p.stiffness * pattern)

    def gravity_load(self, gravity: float) -> np.ndarray:
        g = check_number(gravity, "positive", "gravity")
        return -g * np.array([self.parameters.sprung_mass, self.parameters.unsprung_mass])

    def static_wheel_loads(self, gravity: float) -> np.ndarray:
        return np.full((1, 2), self.parameters.static_contact_force(gravity))


@dataclass(frozen=True, eq=False)
class MovingAxleLoad:
    """A constant moving force (one axle of :class:`~vbi_exudyn.vehicles.trains.AxleLoads`)
    as a :class:`VehicleModel`: no coordinate, no row.

    Parameters
    ----------
    load : float
        Axle load P [N], > 0, pushing the left rail line down.
    """

    load: float

    n_dof = 0
    dof_labels: tuple[str, ...] = ()
    n_reported_dof = 0
    n_axles = 1
    contact_has_mass = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "load", check_number(self.load, "positive", "load"))

    @cached_property
    def contact(self) -> ContactRows:
        return ContactRows.empty()

    @cached_property
    def contact_matrix(self) -> np.ndarray:
        return frozen_array(np.zeros((0, 0)))

    @cached_property
    def axle_loads(self) -> np.ndarray:
        return frozen_array([self.load])

    @cached_property
    def carbody_rows(self) -> np.ndarray:
        return frozen_array(np.zeros((3, 2, 0)))

    def matrices(self) -> VehicleMatrices:
        z = np.zeros((0, 0))
        return VehicleMatrices(M=z, C=z, K=z)

    def gravity_load(self, gravity: float) -> np.ndarray:
        return np.zeros(0)

    def static_wheel_loads(self, gravity: float) -> np.ndarray:
        return np.full((1, 2), self.load)


def check_models(models: Sequence[VehicleModel]) -> tuple[VehicleModel, ...]:
    """Validate the vehicle models of one train: at least one, every one a
    :class:`VehicleModel`, all with the same coordinates, axles and contact rows (the
    solvers stack them)."""
    models = tuple(models)
    if not models:
        raise InputError("train: must have at least one vehicle")
    first = models[0]
    for i, m in enumerate(models):
        if not isinstance(m, VehicleModel):
            raise InputError(f"train: vehicle {i} is not a VehicleModel")
        if (type(m) is not type(first) or m.n_dof != first.n_dof
                or m.n_axles != first.n_axles or m.contact.labels != first.contact.labels):
            raise InputError("train: every vehicle of a train must be the same kind of "
                             "model (coordinates, axles and contact rows)")
    return models
