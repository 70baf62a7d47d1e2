"""Trains: ordered vehicles with coupling gaps, the paper's trains, and EN 1991-2 HSLM-A.

Longitudinal reference
----------------------
A :class:`Train` is measured backwards from its front end: every position is a distance
*behind the front of the first vehicle* [m] (>= 0). Vehicle i occupies
``[front_i, front_i + length_i]``; the gap between the rear of vehicle i and the front of
vehicle i+1 is ``coupling_gaps[i]``. Each vehicle's car-body centre of mass is at its
mid-length, and its axles are at ``length/2 - axle_x`` behind its front
(:attr:`VehicleParameters.axle_x`, front positive). With the train front at global
``x_front(t)`` (moving in +X) an axle at distance s behind the front is at
``x = x_front - s`` (:meth:`Train.axle_x`).

Moving-load models are :class:`AxleLoads`: axle positions measured backwards from the
*first axle* and the axle loads [N].

The paper's trains
------------------
The paper (Zeng & Dimitrakopoulos) runs "a single vehicle representing the locomotive"
and "a completed train consisting of ten vehicles"; it names one vehicle (its 0.90 Hz
vertical mode and its 71.12 kN static wheel load) and no trailer, and its bridge
resonance speeds v = 3.6 f d use a regular spacing d = 25 m (reference data-sources,
"Resonance formulas"). :func:`paper_train` therefore builds ``n`` Pioneer M vehicles
(``pioneer_m``, length 24.775 m) coupled with a gap of 0.225 m, so consecutive vehicles
repeat every :data:`PAPER_VEHICLE_PITCH` = 25 m. This composition is our reading of the
paper, which does not list its cars.

HSLM-A (EN 1991-2, Annex E)
---------------------------
Each HSLM-A train is: a power car, an end coach, N articulated intermediate coaches of
length D, an end coach and a power car, all axles at the load P (EN 1991-2 Table E.1,
values in :data:`HSLM_A_TABLE`). The layout encoded here (EN 1991-2 Figure E.2):

* power car: 4 axles, spacings 3.0 m, 11.0 m, 3.0 m;
* 3.525 m from the power car's last axle to the end coach's first axle;
* end coach: a front bogie of axle spacing d; its rear rests on the first articulated
  bogie, whose centre is ``D + 3.525/2`` behind the power car's last axle (so the end
  coach's bogie centres are ``D − (3.525 + d)/2`` apart);
* N + 1 articulated bogies of axle spacing d, centres D apart (N coaches of length D);
* the rear half mirrors the front.

Hence ``2 N + 14`` axles and a first-to-last-axle length ``(N + 2) D + 37.525`` m. The
axle positions agree with the HSLM-A tables distributed with the CALDINTAV program of the
Universidad Politécnica de Madrid group that prepared the HSLM (files ``a01.def`` ...
``a10.def``, github.com/SoftwareImpacts/SIMPAC-2024-175, ``caldintav/trains``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vbi_exudyn._util.arrays import frozen_array
from vbi_exudyn._util.checks import check_number
from vbi_exudyn.errors import InputError
from vbi_exudyn.vehicles.dofs import GRAVITY
from vbi_exudyn.vehicles.library import load_vehicle_parameters
from vbi_exudyn.vehicles.models import MovingAxleLoad, RigidBodyVehicle, SprungMass
from vbi_exudyn.vehicles.parameters import SprungMassParameters, VehicleParameters
from vbi_exudyn.vehicles.statics import static_equilibrium

__all__ = [
    "PAPER_VEHICLE_PITCH",
    "HSLM_A_TABLE",
    "HSLM_POWER_CAR_AXLE_SPACINGS",
    "HSLM_POWER_CAR_TO_END_COACH",
    "Train",
    "AxleLoads",
    "SprungMassTrain",
    "AnyTrain",
    "HSLMTrain",
    "paper_train",
    "hslm_a",
]

#: Distance between the fronts of consecutive vehicles of the paper's train [m].
PAPER_VEHICLE_PITCH = 25.0

#: EN 1991-2 Table E.1: ``k -> (N intermediate coaches, coach length D [m], bogie axle
#: spacing d [m], axle load P [kN])`` for HSLM-A1..A10.
HSLM_A_TABLE: dict[int, tuple[int, float, float, float]] = {
    1: (18, 18.0, 2.0, 170.0),
    2: (17, 19.0, 3.5, 200.0),
    3: (16, 20.0, 2.0, 180.0),
    4: (15, 21.0, 3.0, 190.0),
    5: (14, 22.0, 2.0, 170.0),
    6: (13, 23.0, 2.0, 180.0),
    7: (13, 24.0, 2.0, 190.0),
    8: (12, 25.0, 2.5, 190.0),
    9: (11, 26.0, 2.0, 210.0),
    10: (11, 27.0, 2.0, 210.0),
}

#: Axle spacings of an HSLM-A power car, front to rear [m] (EN 1991-2 Figure E.2).
HSLM_POWER_CAR_AXLE_SPACINGS = (3.0, 11.0, 3.0)
#: Distance from the power car's last axle to the end coach's first axle [m].
HSLM_POWER_CAR_TO_END_COACH = 3.525


@dataclass(frozen=True, eq=False)
class AxleLoads:
    """A moving-load model: axle positions and loads.

    Parameters
    ----------
    name : str
        Label, e.g. ``"HSLM-A1"``.
    positions : array_like, shape (n_axles,)
        Distance of each axle behind the first axle [m]: starts at 0, non-decreasing.
    loads : array_like, shape (n_axles,)
        Axle loads [N], > 0 (acting downwards).
    """

    name: str
    positions: np.ndarray
    loads: np.ndarray

    def __post_init__(self) -> None:
        positions = np.array(self.positions, dtype=float).reshape(-1)
        loads = np.array(self.loads, dtype=float).reshape(-1)
        if positions.size == 0:
            raise InputError("positions: at least one axle is needed")
        if loads.shape != positions.shape:
            raise InputError(f"loads: must have one value per axle ({positions.size}), "
                             f"got {loads.size}")
        if not np.all(np.isfinite(positions)) or positions[0] != 0.0 \
                or np.any(np.diff(positions) < 0.0):
            raise InputError("positions: must start at 0 (the first axle) and not decrease")
        if not np.all(np.isfinite(loads)) or np.any(loads <= 0.0):
            raise InputError("loads: every axle load must be > 0")
        object.__setattr__(self, "positions", frozen_array(positions))
        object.__setattr__(self, "loads", frozen_array(loads))

    @property
    def n_axles(self) -> int:
        """Number of axles."""
        return int(self.positions.size)

    @property
    def length(self) -> float:
        """Distance from the first to the last axle [m]."""
        return float(self.positions[-1])

    @property
    def total_load(self) -> float:
        """Sum of the axle loads [N]."""
        return float(self.loads.sum())

    def axle_x(self, x_first_axle: float) -> np.ndarray:
        """Global x of the axles when the first axle is at ``x_first_axle`` [m]."""
        return check_number(x_first_axle, "finite", "x_first_axle") - self.positions

    @property
    def axle_offsets(self) -> np.ndarray:
        """Each axle is one 'vehicle' with one contact point: shape (n_axles, 1) [m]."""
        return self.positions[:, None]

    @property
    def vehicle_offsets(self) -> np.ndarray:
        """Reference point of every 'vehicle' (axle) behind the first axle [m]."""
        return np.asarray(self.positions, dtype=float)

    def vehicle_models(self) -> tuple[MovingAxleLoad, ...]:
        """One :class:`MovingAxleLoad` per axle."""
        return tuple(MovingAxleLoad(float(p)) for p in self.loads)


@dataclass(frozen=True, eq=False)
class HSLMTrain(AxleLoads):
    """An EN 1991-2 HSLM-A train (built by :func:`hslm_a`).

    Parameters
    ----------
    number : int
        k of HSLM-Ak (1..10).
    n_intermediate_coaches : int
        N.
    coach_length : float
        D [m].
    bogie_axle_spacing : float
        d [m].
    axle_load : float
        P [N].
    """

    number: int
    n_intermediate_coaches: int
    coach_length: float
    bogie_axle_spacing: float
    axle_load: float

    @property
    def articulated_bogie_centres(self) -> np.ndarray:
        """Centres of the N + 1 articulated bogies behind the first axle [m]."""
        first = (sum(HSLM_POWER_CAR_AXLE_SPACINGS) + 0.5 * HSLM_POWER_CAR_TO_END_COACH
                 + self.coach_length)
        return first + self.coach_length * np.arange(self.n_intermediate_coaches + 1)


def hslm_a(k: int) -> HSLMTrain:
    """The HSLM-Ak load model of EN 1991-2 Annex E as an axle-load list.

    Parameters
    ----------
    k : int
        Train number, 1..10.

    Returns
    -------
    HSLMTrain
        Axle positions behind the first axle [m] and loads [N] (layout in the module
        docstring).
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k not in HSLM_A_TABLE:
        raise InputError(f"k: HSLM-A train number must be an integer in 1..10, got {k!r}")
    n, D, d, P_kN = HSLM_A_TABLE[int(k)]
    power_car = np.concatenate([[0.0], np.cumsum(HSLM_POWER_CAR_AXLE_SPACINGS)])
    last_power_axle = power_car[-1]
    end_coach_front = last_power_axle + HSLM_POWER_CAR_TO_END_COACH
    centres = (last_power_axle + 0.5 * HSLM_POWER_CAR_TO_END_COACH + D
               + D * np.arange(n + 1))
    front_half = np.concatenate([power_car, [end_coach_front, end_coach_front + d]])
    articulated = np.column_stack([centres - 0.5 * d, centres + 0.5 * d]).reshape(-1)
    total = 2.0 * (last_power_axle + 0.5 * HSLM_POWER_CAR_TO_END_COACH) + (n + 2) * D
    rear_half = total - front_half[::-1]
    positions = np.concatenate([front_half, articulated, rear_half])
    loads = np.full(positions.size, P_kN * 1e3)
    return HSLMTrain(name=f"HSLM-A{int(k)}", positions=positions, loads=loads,
                     number=int(k), n_intermediate_coaches=n, coach_length=D,
                     bogie_axle_spacing=d, axle_load=P_kN * 1e3)


@dataclass(frozen=True, eq=False)
class Train:
    """An ordered list of 31-DOF vehicles with coupling gaps (front vehicle first).

    Parameters
    ----------
    vehicles : sequence of VehicleParameters
        Front to rear, at least one.
    coupling_gaps : sequence of float
        ``len(vehicles) - 1`` gaps [m], >= 0, between the rear end of vehicle i and the
        front end of vehicle i+1. Empty for a single vehicle.
    name : str
        Label.
    """

    vehicles: tuple[VehicleParameters, ...]
    coupling_gaps: tuple[float, ...] = ()
    name: str = "train"

    def __post_init__(self) -> None:
        vehicles = tuple(self.vehicles)
        if not vehicles:
            raise InputError("vehicles: a train needs at least one vehicle")
        for i, vehicle in enumerate(vehicles):
            if not isinstance(vehicle, VehicleParameters):
                raise InputError(f"vehicles[{i}]: must be a VehicleParameters, "
                                 f"got {type(vehicle).__name__}")
        gaps = tuple(self.coupling_gaps)
        if len(gaps) != len(vehicles) - 1:
            raise InputError(f"coupling_gaps: need {len(vehicles) - 1} gaps for "
                             f"{len(vehicles)} vehicles, got {len(gaps)}")
        gaps = tuple(check_number(g, "nonnegative", f"coupling_gaps[{i}]")
                     for i, g in enumerate(gaps))
        object.__setattr__(self, "vehicles", vehicles)
        object.__setattr__(self, "coupling_gaps", gaps)

    @property
    def n_vehicles(self) -> int:
        """Number of vehicles."""
        return len(self.vehicles)

    @property
    def vehicle_front_offsets(self) -> np.ndarray:
        """Front end of every vehicle behind the train front [m], shape (n_vehicles,)."""
        lengths = np.array([v.length for v in self.vehicles])
        steps = lengths[:-1] + np.array(self.coupling_gaps)
        return np.concatenate([[0.0], np.cumsum(steps)])

    @property
    def vehicle_centre_offsets(self) -> np.ndarray:
        """Car-body centre of mass of every vehicle behind the train front [m]."""
        return self.vehicle_front_offsets + 0.5 * np.array([v.length for v in self.vehicles])

    @property
    def axle_offsets(self) -> np.ndarray:
        """Axles behind the train front [m], shape (n_vehicles, 4), wheelsets 1..4."""
        return np.array([centre - v.axle_x
                         for centre, v in zip(self.vehicle_centre_offsets, self.vehicles)])

    @property
    def vehicle_offsets(self) -> np.ndarray:
        """Reference point of every vehicle (its car-body centre) behind the front [m]."""
        return self.vehicle_centre_offsets

    def vehicle_models(self) -> tuple[RigidBodyVehicle, ...]:
        """One :class:`RigidBodyVehicle` per vehicle (one model per distinct vehicle)."""
        models: dict[int, RigidBodyVehicle] = {}
        return tuple(models.setdefault(id(v), RigidBodyVehicle(v)) for v in self.vehicles)

    @property
    def length(self) -> float:
        """Front of the first vehicle to the rear of the last [m]."""
        return float(self.vehicle_front_offsets[-1] + self.vehicles[-1].length)

    def axle_x(self, x_front: float) -> np.ndarray:
        """Global x of all axles, shape (n_vehicles, 4), when the train front is at
        ``x_front`` [m]."""
        return check_number(x_front, "finite", "x_front") - self.axle_offsets

    def static_axle_loads(self, gravity: float = GRAVITY) -> np.ndarray:
        """Static axle loads (left + right wheel) from each vehicle's static equilibrium on
        rigid rails [N], shape (n_vehicles, 4)."""
        return np.array([static_equilibrium(v, gravity).wheel_loads.sum(axis=1)
                         for v in self.vehicles])

    def axle_loads(self, gravity: float = GRAVITY) -> AxleLoads:
        """The train as a moving-load model (static axle loads, positions from the first
        axle)."""
        offsets = self.axle_offsets.reshape(-1)
        return AxleLoads(name=self.name, positions=offsets - offsets[0],
                         loads=self.static_axle_loads(gravity).reshape(-1))


@dataclass(frozen=True)
class SprungMassTrain:
    """Benchmark vehicles: sprung masses (1 or 2 DOF) with one contact point each.

    Attributes
    ----------
    vehicles : tuple of SprungMassParameters
    offsets : tuple of float
        Contact point of each vehicle behind the train front [m] (first = 0 usually).
    """

    vehicles: tuple[SprungMassParameters, ...]
    offsets: tuple[float, ...]

    def __post_init__(self) -> None:
        if not self.vehicles or len(self.vehicles) != len(self.offsets):
            raise InputError("SprungMassTrain: give one offset per vehicle (at least one)")
        for i, v in enumerate(self.vehicles):
            if not isinstance(v, SprungMassParameters):
                raise InputError(f"SprungMassTrain.vehicles[{i}]: must be SprungMassParameters")

    @property
    def n_vehicles(self) -> int:
        return len(self.vehicles)

    @property
    def axle_offsets(self) -> np.ndarray:
        """(n_vehicles, 1) contact points behind the train front [m]."""
        return np.asarray(self.offsets, dtype=float)[:, None]

    @property
    def vehicle_offsets(self) -> np.ndarray:
        """Contact point of every vehicle behind the train front [m]."""
        return np.asarray(self.offsets, dtype=float)

    def vehicle_models(self) -> tuple[SprungMass, ...]:
        """One :class:`SprungMass` per vehicle."""
        return tuple(SprungMass(v) for v in self.vehicles)


#: Any train a problem accepts: 31-DOF vehicles, sprung masses or moving axle loads.
AnyTrain = Train | SprungMassTrain | AxleLoads


def paper_train(n_vehicles: int, vehicle: VehicleParameters | None = None) -> Train:
    """The paper's train: ``n_vehicles`` identical vehicles repeating every 25 m.

    Parameters
    ----------
    n_vehicles : int
        Number of vehicles (the paper uses 1 and 10), >= 1.
    vehicle : VehicleParameters, optional
        The vehicle; default the library ``pioneer_m``. Its length must not exceed
        :data:`PAPER_VEHICLE_PITCH`.

    Returns
    -------
    Train
        Coupling gaps ``PAPER_VEHICLE_PITCH - vehicle.length`` (0.225 m for Pioneer M).
    """
    if isinstance(n_vehicles, bool) or not isinstance(n_vehicles, (int, np.integer)) \
            or n_vehicles < 1:
        raise InputError(f"n_vehicles: must be an integer >= 1, got {n_vehicles!r}")
    if vehicle is None:
        vehicle = load_vehicle_parameters("pioneer_m")
    if not isinstance(vehicle, VehicleParameters):
        raise InputError(f"vehicle: must be a VehicleParameters, got {type(vehicle).__name__}")
    gap = PAPER_VEHICLE_PITCH - vehicle.length
    if gap < 0.0:
        raise InputError(f"vehicle: length {vehicle.length} m exceeds the paper's vehicle "
                         f"pitch {PAPER_VEHICLE_PITCH} m")
    n = int(n_vehicles)
    name = "paper_locomotive" if n == 1 else f"paper_train_{n}"
    return Train(vehicles=(vehicle,) * n, coupling_gaps=(gap,) * (n - 1), name=name)
