"""The spring list of a 31-DOF vehicle (single source of truth) and its body data.

The spring list: single source of truth
---------------------------------------
:func:`spring_dampers` returns one :class:`SpringDamper` per suspension element and axis:
a zero-length spring–damper acting along one global axis (x, y or z) between a point of a
lower body A and a point of an upper body B, the two points coinciding in the reference
configuration (checked by the tests). Per spring (the data files give values *per spring*):

* primary, 2 per wheelset (left/right axle box): on the wheelset at
  ``(0, ±primary_lateral_half_spacing, 0)``, on the bogie at
  ``(±half_wheelbase, ±primary_lateral_half_spacing, -bogie_cg_above_axle)``;
* secondary, 2 per bogie (left/right): on the bogie at
  ``(0, ±secondary_lateral_half_spacing, +secondary_above_bogie_cg)``, on the car body at
  ``(±half_bogie_distance, ±secondary_lateral_half_spacing, -carbody_cg_above_secondary)``.

Body reference positions (centres of mass in the vehicle frame) are given by
:func:`body_reference_positions`: wheelsets at the wheel radius above the rail, bogies
``bogie_cg_above_axle`` higher, the car body ``secondary_above_bogie_cg +
carbody_cg_above_secondary`` above the bogies. An Exudyn builder creates one Cartesian
spring–damper per entry from exactly these positions and points.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vbi_exudyn._util.arrays import frozen_array
from vbi_exudyn.vehicles.dofs import BODY_KEYS, N_DOF_VEHICLE, body_dof_indices, body_kind
from vbi_exudyn.vehicles.parameters import VehicleParameters, require_vehicle

__all__ = ["SpringDamper", "body_reference_positions", "body_mass_properties",
           "spring_dampers", "spring_elongation_matrix"]


_AXES = {"x": 0, "y": 1, "z": 2}
_SIDES = (("left", 1.0), ("right", -1.0))


@dataclass(frozen=True)
class SpringDamper:
    """One zero-length linear spring–damper acting along a global axis.

    Parameters
    ----------
    name : str
        E.g. ``"primary.wheelset1.left.z"`` or ``"secondary.bogie2.right.x"``.
    level : {"primary", "secondary"}
        Suspension stage.
    body_a, body_b : str
        Lower body A (wheelset for primary, bogie for secondary) and upper body B (bogie /
        car body), keys of :data:`BODY_KEYS`.
    point_a, point_b : tuple of 3 float
        Attachment points relative to the centre of mass of A and of B, vehicle frame [m].
        They coincide in the reference configuration.
    axis : {"x", "y", "z"}
        Direction of action (global axis, = vehicle-frame axis).
    stiffness : float
        [N/m].
    damping : float
        [N s/m].

    Notes
    -----
    The elongation is ``δ = d · (p_B − p_A)`` (p the current positions of the two points,
    d the unit axis): for a vertical spring δ > 0 is an extension. The force on B is
    ``−(k δ + c δ̇) d`` and on A the opposite; the spring force ``N = k δ`` is positive in
    tension.
    """

    name: str
    level: str
    body_a: str
    body_b: str
    point_a: tuple[float, float, float]
    point_b: tuple[float, float, float]
    axis: str
    stiffness: float
    damping: float

    @property
    def direction(self) -> np.ndarray:
        """Unit vector of the axis, shape (3,)."""
        d = np.zeros(3)
        d[_AXES[self.axis]] = 1.0
        return d


def body_reference_positions(params: VehicleParameters) -> dict[str, np.ndarray]:
    """Centres of mass of the bodies in the vehicle frame, reference configuration [m].

    Parameters
    ----------
    params : VehicleParameters
        The vehicle.

    Returns
    -------
    dict
        ``{body key: array (x, y, z)}`` for every key of :data:`BODY_KEYS`: car body at
        ``(0, 0, carbody_cg_height)``, bogie 1 / 2 at ``(±half_bogie_distance, 0,
        bogie_cg_height)``, wheelsets at ``(axle_x[i], 0, wheel_radius)``.
    """
    require_vehicle(params)
    lb = params.half_bogie_distance
    positions = {
        "carbody": (0.0, 0.0, params.carbody_cg_height),
        "bogie1": (lb, 0.0, params.bogie_cg_height),
        "bogie2": (-lb, 0.0, params.bogie_cg_height),
    }
    for i, x in enumerate(params.axle_x, start=1):
        positions[f"wheelset{i}"] = (float(x), 0.0, params.wheel_radius)
    return {key: frozen_array(positions[key], dtype=float) for key in BODY_KEYS}


def body_mass_properties(params: VehicleParameters) -> dict[str, tuple[float, np.ndarray]]:
    """Mass [kg] and principal inertias (roll, pitch, yaw) [kg m²] of every body.

    The wheelset has no pitch DOF; its pitch inertia is reported as the roll inertia (a
    placeholder for builders that need a full inertia tensor; it never acts because the
    wheelset pitch is constrained).
    """
    require_vehicle(params)
    p = params
    carbody = (p.m_carbody, np.array([p.I_carbody_roll, p.I_carbody_pitch, p.I_carbody_yaw]))
    bogie = (p.m_bogie, np.array([p.I_bogie_roll, p.I_bogie_pitch, p.I_bogie_yaw]))
    wheelset = (p.m_wheelset, np.array([p.I_wheelset_roll, p.I_wheelset_roll, p.I_wheelset_yaw]))
    by_kind = {"carbody": carbody, "bogie": bogie, "wheelset": wheelset}
    return {key: (by_kind[body_kind(key)][0], frozen_array(by_kind[body_kind(key)][1]))
            for key in BODY_KEYS}


def spring_dampers(params: VehicleParameters) -> tuple[SpringDamper, ...]:
    """The spring list of a vehicle (single source of truth of the suspension).

    Parameters
    ----------
    params : VehicleParameters
        The vehicle.

    Returns
    -------
    tuple of SpringDamper
        36 entries: primary (wheelsets 1..4 × left/right × x, y, z), then secondary
        (bogies 1, 2 × left/right × x, y, z). Geometry in the module docstring.
    """
    require_vehicle(params)
    p = params
    springs: list[SpringDamper] = []
    for i in range(1, 5):
        bogie = 1 if i <= 2 else 2
        x_in_bogie = p.half_wheelbase if i in (1, 3) else -p.half_wheelbase
        for side, sign in _SIDES:
            y = sign * p.primary_lateral_half_spacing
            for axis in "xyz":
                springs.append(SpringDamper(
                    name=f"primary.wheelset{i}.{side}.{axis}", level="primary",
                    body_a=f"wheelset{i}", body_b=f"bogie{bogie}",
                    point_a=(0.0, y, 0.0), point_b=(x_in_bogie, y, -p.bogie_cg_above_axle),
                    axis=axis, stiffness=getattr(p, f"k_primary_{axis}"),
                    damping=getattr(p, f"c_primary_{axis}")))
    for j in (1, 2):
        x_on_carbody = p.half_bogie_distance if j == 1 else -p.half_bogie_distance
        for side, sign in _SIDES:
            y = sign * p.secondary_lateral_half_spacing
            for axis in "xyz":
                springs.append(SpringDamper(
                    name=f"secondary.bogie{j}.{side}.{axis}", level="secondary",
                    body_a=f"bogie{j}", body_b="carbody",
                    point_a=(0.0, y, p.secondary_above_bogie_cg),
                    point_b=(x_on_carbody, y, -p.carbody_cg_above_secondary),
                    axis=axis, stiffness=getattr(p, f"k_secondary_{axis}"),
                    damping=getattr(p, f"c_secondary_{axis}")))
    return tuple(springs)


def _point_map(key: str, r: np.ndarray) -> np.ndarray:
    """3 × 31 matrix giving the small displacement u + θ × r of a body point."""
    rows = np.zeros((3, N_DOF_VEHICLE))
    dofs = body_dof_indices(key)
    for axis in ("y", "z"):
        rows[_AXES[axis], dofs[axis]] = 1.0
    # θ × r = -[r]× θ, columns for θ = (roll, pitch, yaw)
    skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    for col, rot in enumerate(("roll", "pitch", "yaw")):
        if rot in dofs:
            rows[:, dofs[rot]] -= skew[:, col]
    return rows


def spring_elongation_matrix(params: VehicleParameters,
                             springs: tuple[SpringDamper, ...] | None = None) -> np.ndarray:
    """Matrix G with the linearised spring elongations ``δ = G u``.

    Parameters
    ----------
    params : VehicleParameters
        The vehicle.
    springs : tuple of SpringDamper, optional
        The spring list; default :func:`spring_dampers` of ``params``.

    Returns
    -------
    ndarray, shape (n_springs, 31)
        Row s is ``dᵀ (P_B(r_B) − P_A(r_A))`` with ``P(r) u = u + θ × r``.
    """
    if springs is None:
        springs = spring_dampers(params)
    G = np.zeros((len(springs), N_DOF_VEHICLE))
    for s, spring in enumerate(springs):
        d = spring.direction
        G[s] = d @ (_point_map(spring.body_b, np.asarray(spring.point_b, dtype=float))
                    - _point_map(spring.body_a, np.asarray(spring.point_a, dtype=float)))
    return G
