"""Rail vehicles: parameters, the spring list, linear 31-DOF matrices and static equilibrium.

The vehicle
-----------
One car body, two bogies and four wheelsets, rigid bodies connected by linear
spring–dampers: the *primary* suspension between each bogie and its two wheelsets, the
*secondary* suspension between the car body and each bogie (paper, Section 2.1, after
Antolín et al. 2013). Bogie 1 and wheelsets 1, 2 are at the front (the vehicle moves in +X).

Vehicle frame and sign conventions
----------------------------------
The vehicle frame is parallel to the global axes (DESIGN.md): x forward (direction of
travel), y lateral to the *left* of a passenger facing forward, z up; right-handed. Its
origin is on the track centreline in the top-of-rail plane, vertically below the car-body
centre of mass. Rotations are right-handed small angles about the body axes through the
body's centre of mass: roll φ about +x (the left side, +y, goes up), pitch θ about +y (the
front, +x, goes *down*), yaw ψ about +z (the front turns to the left). A point at
``r`` from a body's centre of mass is displaced by ``u + θ × r`` with ``θ = (φ, θ, ψ)``.

Degrees of freedom (31, DESIGN.md)
----------------------------------
Car body (y, z, roll, pitch, yaw), bogie 1 (same five), bogie 2, then wheelsets 1..4
(y, z, roll, yaw), front to rear. The longitudinal motion is prescribed (x = x0 + v t, the
same for all bodies) and the wheelset pitch (spin) is excluded, so those coordinates are
zero in the linear model. Use :func:`dof_index` (``dof_index("bogie", 1, "z")``) and
:data:`DOF_LABELS` instead of numbers.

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

Linearisation
-------------
The elongation of spring s is ``δ_s = dᵀ (u_B + θ_B × r_B − u_A − θ_A × r_A)`` with d the
spring axis, using only the DOFs that exist (x translations and wheelset pitch are zero).
Its force on B is ``−k δ_s d − c δ̇_s d`` (and the opposite on A), so with ``δ = G u``
(:func:`spring_elongation_matrix`) ``K = Gᵀ diag(k) G`` and ``C = Gᵀ diag(c) G``. The
longitudinal springs therefore give yaw stiffness (lever = lateral half-spacing) and pitch
stiffness (lever = vertical offset of the attachment point). The matrices contain no
geometric stiffness of the spring preload under gravity (a Cartesian spring in a nonlinear
multibody model produces one, e.g. about ``-m_carbody g carbody_cg_above_secondary`` in
car-body roll). The mass matrix is diagonal (bodies' principal axes parallel to the frame).

Static equilibrium
------------------
:func:`static_equilibrium` solves the linear statics under gravity :data:`GRAVITY`
(9.81 m/s², the value that gives the paper's 71.12 kN wheel load) on rigid, level rails:
per wheelset two normal constraints ``z_w ± b0 φ_w = 0`` (left rail at +b0) and one lateral
``y_w = 0`` (DESIGN.md), as the saddle-point system ``K u = F + W λ``, ``Wᵀ u = 0``. The
multipliers λ are the forces of the rail on the wheels (:func:`contact_matrix`): normal P
(+z, positive when pressing) at the contact points ``(0, ±b0, -wheel_radius)`` and lateral
Q (+y) through the wheelset centre, consistent with the constraint on ``y_w``.

Benchmark vehicles
------------------
The 1-DOF moving sprung mass and the 2-DOF sprung + unsprung mass are not 31-DOF vehicles;
they are :class:`SprungMassParameters` and live in the same library
(``vbi_exudyn/data/vehicles``); :func:`load_vehicle` returns the right type from the
file's ``model`` key (``"rail_vehicle_31dof"`` or ``"sprung_mass"``).
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import MISSING, dataclass, field, fields
from importlib import resources
from pathlib import Path
from typing import Any, Callable

import numpy as np
import scipy.linalg

from vbi_exudyn.datafile import check_keys, check_number, file_prefix, read_toml
from vbi_exudyn.errors import InputError

__all__ = [
    "GRAVITY",
    "N_DOF_VEHICLE",
    "BODY_KEYS",
    "DOF_LABELS",
    "CONTACT_LABELS",
    "MODEL_31DOF",
    "MODEL_SPRUNG_MASS",
    "body_key",
    "dof_index",
    "body_dof_indices",
    "contact_index",
    "VehicleParameters",
    "SprungMassParameters",
    "SpringDamper",
    "VehicleMatrices",
    "StaticEquilibrium",
    "body_reference_positions",
    "body_mass_properties",
    "spring_dampers",
    "spring_elongation_matrix",
    "mass_matrix",
    "linear_matrices",
    "contact_matrix",
    "gravity_load",
    "static_equilibrium",
    "library_vehicle_names",
    "library_vehicle_path",
    "load_vehicle",
    "load_vehicle_parameters",
    "load_sprung_mass",
]

#: Gravitational acceleration [m/s²] used for vehicle weights (the paper's 71.12 kN wheel
#: load of Pioneer M is 58 000 kg · 9.81 m/s² / 8).
GRAVITY = 9.81

#: Number of DOF of one 31-DOF vehicle.
N_DOF_VEHICLE = 31

#: ``model`` value of a 31-DOF vehicle data file.
MODEL_31DOF = "rail_vehicle_31dof"
#: ``model`` value of a sprung-mass benchmark vehicle data file.
MODEL_SPRUNG_MASS = "sprung_mass"

# ---------------------------------------------------------------------------------------
# DOF numbering
# ---------------------------------------------------------------------------------------

_BODY_KIND_DOFS = {
    "carbody": ("y", "z", "roll", "pitch", "yaw"),
    "bogie": ("y", "z", "roll", "pitch", "yaw"),
    "wheelset": ("y", "z", "roll", "yaw"),
}
_BODY_COUNT = {"carbody": 1, "bogie": 2, "wheelset": 4}
_DOF_ALIASES = {"phi": "roll", "theta": "pitch", "psi": "yaw"}

#: Body keys in DOF order: car body, bogies front to rear, wheelsets front to rear.
BODY_KEYS = ("carbody", "bogie1", "bogie2", "wheelset1", "wheelset2", "wheelset3", "wheelset4")


def _kind_of(key: str) -> str:
    return key.rstrip("0123456789")


def _build_dof_table() -> dict[tuple[str, str], int]:
    table: dict[tuple[str, str], int] = {}
    index = 0
    for key in BODY_KEYS:
        for dof in _BODY_KIND_DOFS[_kind_of(key)]:
            table[(key, dof)] = index
            index += 1
    assert index == N_DOF_VEHICLE
    return table


_DOF_TABLE = _build_dof_table()

#: Labels of the 31 DOF, e.g. ``"carbody.y"``, ``"bogie1.pitch"``, ``"wheelset4.yaw"``.
DOF_LABELS = tuple(f"{key}.{dof}" for (key, dof) in _DOF_TABLE)


def body_key(kind: str, number: int | None = None) -> str:
    """Return the body key (``"carbody"``, ``"bogie1"``, ..., ``"wheelset4"``).

    Parameters
    ----------
    kind : {"carbody", "bogie", "wheelset"}
        Body kind.
    number : int or None
        Bogie 1..2 or wheelset 1..4, counted from the front; ``None`` (or 1) for the car
        body.

    Raises
    ------
    InputError
        If the kind or the number is not valid.
    """
    if kind not in _BODY_KIND_DOFS:
        raise InputError(f"kind: must be one of {tuple(_BODY_KIND_DOFS)}, got {kind!r}")
    if kind == "carbody":
        if number not in (None, 1):
            raise InputError(f"number: the car body has no number other than 1, got {number!r}")
        return "carbody"
    count = _BODY_COUNT[kind]
    if isinstance(number, bool) or not isinstance(number, (int, np.integer)) \
            or not 1 <= number <= count:
        raise InputError(f"number: {kind} number must be an integer in 1..{count}, got {number!r}")
    return f"{kind}{int(number)}"


def dof_index(kind: str, number: int | None, dof: str) -> int:
    """Index of one DOF in the 31-DOF vehicle vector.

    Parameters
    ----------
    kind : {"carbody", "bogie", "wheelset"}
        Body kind.
    number : int or None
        Bogie 1..2 / wheelset 1..4 (front to rear); ``None`` for the car body.
    dof : {"y", "z", "roll", "pitch", "yaw"}
        The coordinate (``"phi"``, ``"theta"``, ``"psi"`` are accepted as aliases). A
        wheelset has no ``"pitch"``.

    Returns
    -------
    int
        Index in 0..30.

    Examples
    --------
    >>> dof_index("bogie", 1, "z")
    6
    """
    key = body_key(kind, number)
    name = _DOF_ALIASES.get(dof, dof)
    try:
        return _DOF_TABLE[(key, name)]
    except KeyError:
        raise InputError(f"dof: {key} has DOFs {_BODY_KIND_DOFS[kind]}, got {dof!r}") from None


def body_dof_indices(key: str) -> dict[str, int]:
    """DOF indices of one body, ``{"y": i, "z": j, ...}``, for a key of :data:`BODY_KEYS`."""
    if key not in BODY_KEYS:
        raise InputError(f"key: must be one of {BODY_KEYS}, got {key!r}")
    return {dof: _DOF_TABLE[(key, dof)] for dof in _BODY_KIND_DOFS[_kind_of(key)]}


#: Contact force labels in the column order of :func:`contact_matrix`: the 8 normal forces
#: (wheelset 1 left, wheelset 1 right, ..., wheelset 4 right), then the 4 lateral forces.
CONTACT_LABELS = tuple(
    [f"wheelset{i}.normal_{side}" for i in range(1, 5) for side in ("left", "right")]
    + [f"wheelset{i}.lateral" for i in range(1, 5)]
)


def contact_index(wheelset: int, kind: str) -> int:
    """Column of :func:`contact_matrix` (and index of λ) for one contact force.

    Parameters
    ----------
    wheelset : int
        Wheelset number 1..4 (front to rear).
    kind : {"left", "right", "lateral"}
        Normal force at the left (+y) or right rail, or the lateral force.
    """
    body_key("wheelset", wheelset)
    if kind == "left":
        return 2 * (wheelset - 1)
    if kind == "right":
        return 2 * (wheelset - 1) + 1
    if kind == "lateral":
        return 8 + (wheelset - 1)
    raise InputError(f"kind: must be 'left', 'right' or 'lateral', got {kind!r}")


# ---------------------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------------------


def _param(unit: str, rule: str, doc: str, default: Any = MISSING) -> Any:
    metadata = {"unit": unit, "rule": rule, "doc": doc}
    if default is MISSING:
        return field(metadata=metadata)
    return field(default=default, metadata=metadata)


def _numeric_fields(cls: type) -> dict[str, str]:
    return {f.name: f.metadata["rule"] for f in fields(cls) if "rule" in f.metadata}


def _validate_numbers(cls: type, values: Mapping[str, Any],
                      prefix: Callable[[str], str]) -> dict[str, float]:
    return {key: check_number(values[key], rule, prefix(key))
            for key, rule in _numeric_fields(cls).items() if key in values}


@dataclass(frozen=True)
class VehicleParameters:
    """Parameters of a 31-DOF rail vehicle (SI units; stiffness and damping per spring).

    Construction validates every value: masses, inertias, stiffnesses and the spacings
    must be > 0, dampings >= 0, vertical offsets finite; an
    :class:`~vbi_exudyn.errors.InputError` names the field. Geometry is described in the
    module docstring.

    Parameters
    ----------
    name : str
        Library name, e.g. ``"pioneer_m"``.
    m_carbody, m_bogie, m_wheelset : float
        Masses of the car body, of one bogie frame and of one wheelset [kg].
    I_carbody_roll, I_carbody_pitch, I_carbody_yaw : float
        Car-body moments of inertia about x, y, z through its centre of mass [kg m²].
    I_bogie_roll, I_bogie_pitch, I_bogie_yaw : float
        Same for one bogie [kg m²].
    I_wheelset_roll, I_wheelset_yaw : float
        Same for one wheelset [kg m²] (the wheelset pitch is not a DOF).
    k_primary_x, k_primary_y, k_primary_z : float
        Primary (bogie–wheelset) stiffness per spring, longitudinal / lateral / vertical
        [N/m]; two springs (left/right) per wheelset.
    c_primary_x, c_primary_y, c_primary_z : float
        Primary damping per spring [N s/m].
    k_secondary_x, k_secondary_y, k_secondary_z : float
        Secondary (car body–bogie) stiffness per spring [N/m]; two springs per bogie.
    c_secondary_x, c_secondary_y, c_secondary_z : float
        Secondary damping per spring [N s/m].
    half_bogie_distance : float
        Half the distance between the bogie centres [m].
    half_wheelbase : float
        Half the axle spacing within a bogie [m].
    primary_lateral_half_spacing : float
        Half the lateral distance between the left and right primary springs [m].
    secondary_lateral_half_spacing : float
        Half the lateral distance between the left and right secondary springs [m].
    carbody_cg_above_secondary : float
        Height of the car-body centre of mass above the secondary spring plane [m].
    secondary_above_bogie_cg : float
        Height of the secondary spring plane above the bogie centre of mass [m].
    bogie_cg_above_axle : float
        Height of the bogie centre of mass above the wheelset centre (axle), which is the
        primary spring plane [m].
    half_contact_spacing : float
        b0, half the lateral distance between the left and right wheel–rail contact points
        [m] (0.7465 m for standard gauge).
    wheel_radius : float
        Nominal rolling radius [m]; the wheelset centre is this high above the rail.
    length : float
        Vehicle length over couplers [m]; the car-body centre of mass is at mid-length.
    wind_reference_area : float
        Reference area A of the vehicle's aerodynamic coefficients [m²] (wind forces
        ½ ρ V_R² A C). Default 10 m²: an estimate (order of the frontal cross-section of a
        high-speed car body), to be checked against the source of the coefficients.
    wind_reference_height : float
        Reference length of the aerodynamic moment coefficient [m] (moment
        ½ ρ V_R² A h C_M). Default 3.5 m: an estimate (car-body height).
    description : str
        Free text (source of the data).
    """

    name: str
    m_carbody: float = _param("kg", "positive", "car-body mass")
    I_carbody_roll: float = _param("kg m^2", "positive", "car-body roll inertia")
    I_carbody_pitch: float = _param("kg m^2", "positive", "car-body pitch inertia")
    I_carbody_yaw: float = _param("kg m^2", "positive", "car-body yaw inertia")
    m_bogie: float = _param("kg", "positive", "bogie mass (one bogie)")
    I_bogie_roll: float = _param("kg m^2", "positive", "bogie roll inertia")
    I_bogie_pitch: float = _param("kg m^2", "positive", "bogie pitch inertia")
    I_bogie_yaw: float = _param("kg m^2", "positive", "bogie yaw inertia")
    m_wheelset: float = _param("kg", "positive", "wheelset mass (one wheelset)")
    I_wheelset_roll: float = _param("kg m^2", "positive", "wheelset roll inertia")
    I_wheelset_yaw: float = _param("kg m^2", "positive", "wheelset yaw inertia")
    k_primary_x: float = _param("N/m", "positive", "primary longitudinal stiffness per spring")
    k_primary_y: float = _param("N/m", "positive", "primary lateral stiffness per spring")
    k_primary_z: float = _param("N/m", "positive", "primary vertical stiffness per spring")
    c_primary_x: float = _param("N s/m", "nonnegative", "primary longitudinal damping per spring")
    c_primary_y: float = _param("N s/m", "nonnegative", "primary lateral damping per spring")
    c_primary_z: float = _param("N s/m", "nonnegative", "primary vertical damping per spring")
    k_secondary_x: float = _param("N/m", "positive", "secondary longitudinal stiffness per spring")
    k_secondary_y: float = _param("N/m", "positive", "secondary lateral stiffness per spring")
    k_secondary_z: float = _param("N/m", "positive", "secondary vertical stiffness per spring")
    c_secondary_x: float = _param("N s/m", "nonnegative",
                                  "secondary longitudinal damping per spring")
    c_secondary_y: float = _param("N s/m", "nonnegative", "secondary lateral damping per spring")
    c_secondary_z: float = _param("N s/m", "nonnegative", "secondary vertical damping per spring")
    half_bogie_distance: float = _param("m", "positive", "half distance between bogie centres")
    half_wheelbase: float = _param("m", "positive", "half the bogie axle spacing")
    primary_lateral_half_spacing: float = _param("m", "positive",
                                                 "lateral half-spacing of primary springs")
    secondary_lateral_half_spacing: float = _param("m", "positive",
                                                   "lateral half-spacing of secondary springs")
    carbody_cg_above_secondary: float = _param("m", "finite",
                                               "car-body CG above the secondary spring plane")
    secondary_above_bogie_cg: float = _param("m", "finite",
                                             "secondary spring plane above the bogie CG")
    bogie_cg_above_axle: float = _param("m", "finite", "bogie CG above the wheelset centre")
    half_contact_spacing: float = _param("m", "positive",
                                         "b0, half distance between the contact points")
    wheel_radius: float = _param("m", "positive", "nominal rolling radius")
    length: float = _param("m", "positive", "vehicle length over couplers")
    wind_reference_area: float = _param("m^2", "positive",
                                        "reference area of the aerodynamic coefficients",
                                        default=10.0)
    wind_reference_height: float = _param("m", "positive",
                                          "reference length of the aerodynamic moment",
                                          default=3.5)
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(
                f"VehicleParameters.name: must be a non-empty string, got {self.name!r}")
        prefix = lambda key: f"VehicleParameters({self.name!r}).{key}"  # noqa: E731
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        checked = self.validate_values(values, prefix)
        for key, value in checked.items():
            object.__setattr__(self, key, value)

    @classmethod
    def validate_values(cls, values: Mapping[str, Any],
                        prefix: Callable[[str], str]) -> dict[str, float]:
        """Check numeric values (single and cross-field rules); return them as floats.

        Parameters
        ----------
        values : Mapping
            Field values by name (all numeric fields without a default must be present).
        prefix : callable
            ``key -> start of the error message`` (a file name and key, or the class).

        Raises
        ------
        InputError
            ``"<prefix(key)>: <what is wrong>"`` for the first bad value.
        """
        checked = _validate_numbers(cls, values, prefix)
        lb, la = checked["half_bogie_distance"], checked["half_wheelbase"]
        if not lb > la:
            raise InputError(f"{prefix('half_bogie_distance')}: must exceed half_wheelbase "
                             f"({la!r} m) so the bogies do not overlap, got {lb!r}")
        if not checked["length"] > 2.0 * (lb + la):
            raise InputError(f"{prefix('length')}: must exceed the outer axle spacing "
                             f"2 (half_bogie_distance + half_wheelbase) = {2 * (lb + la)!r} m, "
                             f"got {checked['length']!r}")
        bogie_height = checked["wheel_radius"] + checked["bogie_cg_above_axle"]
        if not bogie_height > 0.0:
            raise InputError(f"{prefix('bogie_cg_above_axle')}: puts the bogie centre of mass "
                             f"at {bogie_height!r} m, not above the rail")
        carbody_height = (bogie_height + checked["secondary_above_bogie_cg"]
                          + checked["carbody_cg_above_secondary"])
        if not carbody_height > 0.0:
            raise InputError(f"{prefix('carbody_cg_above_secondary')}: puts the car-body centre "
                             f"of mass at {carbody_height!r} m, not above the rail")
        return checked

    # -- derived geometry ---------------------------------------------------------------
    @property
    def bogie_cg_height(self) -> float:
        """Height of the bogie centres of mass above the top of rail [m]."""
        return self.wheel_radius + self.bogie_cg_above_axle

    @property
    def secondary_plane_height(self) -> float:
        """Height of the secondary spring plane above the top of rail [m]."""
        return self.bogie_cg_height + self.secondary_above_bogie_cg

    @property
    def carbody_cg_height(self) -> float:
        """Height of the car-body centre of mass above the top of rail [m]."""
        return self.secondary_plane_height + self.carbody_cg_above_secondary

    @property
    def total_mass(self) -> float:
        """Mass of the vehicle, car body + 2 bogies + 4 wheelsets [kg]."""
        return self.m_carbody + 2.0 * self.m_bogie + 4.0 * self.m_wheelset

    @property
    def axle_x(self) -> np.ndarray:
        """x of the wheelsets 1..4 in the vehicle frame (front positive) [m], shape (4,)."""
        lb, la = self.half_bogie_distance, self.half_wheelbase
        return np.array([lb + la, lb - la, -lb + la, -lb - la])

    @classmethod
    def from_toml(cls, path: str | Path) -> "VehicleParameters":
        """Load from a TOML data file (see :func:`load_vehicle_parameters`)."""
        vehicle = load_vehicle(path)
        if not isinstance(vehicle, cls):
            raise InputError(f"{path}: model: is {MODEL_SPRUNG_MASS!r}, expected {MODEL_31DOF!r}")
        return vehicle


@dataclass(frozen=True)
class SprungMassParameters:
    """A moving sprung mass (1 DOF) or sprung + unsprung mass (2 DOF) benchmark vehicle.

    The sprung mass rests through one spring–damper on the unsprung mass, which follows the
    rail (rigid contact, one contact point). With ``unsprung_mass = 0`` the lower end of the
    spring is the massless contact point: a 1-DOF moving sprung mass (Yang & Yau).

    Parameters
    ----------
    name : str
        Library name.
    sprung_mass : float
        Sprung mass [kg], > 0.
    stiffness : float
        Suspension stiffness [N/m], > 0.
    damping : float
        Suspension damping [N s/m], >= 0.
    unsprung_mass : float
        Unsprung (wheel) mass [kg], >= 0; 0 means a 1-DOF vehicle.
    description : str
        Free text (source of the data).
    """

    name: str
    sprung_mass: float = _param("kg", "positive", "sprung mass")
    stiffness: float = _param("N/m", "positive", "suspension stiffness")
    damping: float = _param("N s/m", "nonnegative", "suspension damping")
    unsprung_mass: float = _param("kg", "nonnegative", "unsprung mass (0: 1-DOF)", default=0.0)
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(
                f"SprungMassParameters.name: must be a non-empty string, got {self.name!r}")
        prefix = lambda key: f"SprungMassParameters({self.name!r}).{key}"  # noqa: E731
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        for key, value in _validate_numbers(type(self), values, prefix).items():
            object.__setattr__(self, key, value)

    @classmethod
    def validate_values(cls, values: Mapping[str, Any],
                        prefix: Callable[[str], str]) -> dict[str, float]:
        """Check numeric values; same contract as :meth:`VehicleParameters.validate_values`."""
        return _validate_numbers(cls, values, prefix)

    @property
    def n_dof(self) -> int:
        """1 for a sprung mass alone, 2 with an unsprung mass."""
        return 1 if self.unsprung_mass == 0.0 else 2

    @property
    def dof_labels(self) -> tuple[str, ...]:
        """``("sprung.z",)`` or ``("sprung.z", "unsprung.z")``."""
        return ("sprung.z",) if self.n_dof == 1 else ("sprung.z", "unsprung.z")

    @property
    def total_mass(self) -> float:
        """Sprung + unsprung mass [kg]."""
        return self.sprung_mass + self.unsprung_mass

    def static_contact_force(self, gravity: float = GRAVITY) -> float:
        """Static force of the rail on the wheel, (sprung + unsprung mass) g [N]."""
        check_number(gravity, "positive", "gravity")
        return self.total_mass * gravity

    def static_deflection(self, gravity: float = GRAVITY) -> float:
        """Static compression of the suspension, sprung_mass g / stiffness [m]."""
        check_number(gravity, "positive", "gravity")
        return self.sprung_mass * gravity / self.stiffness

    @property
    def bounce_frequency_hz(self) -> float:
        """Natural frequency of the sprung mass with the contact point held [Hz]."""
        return math.sqrt(self.stiffness / self.sprung_mass) / (2.0 * math.pi)

    def linear_matrices(self) -> "VehicleMatrices":
        """M, C, K for the DOF vector ``(z_sprung, z_unsprung)`` (z up, from the reference).

        For a 1-DOF vehicle (``unsprung_mass = 0``) the second coordinate is the massless
        contact point: its row of M is zero, so it must be prescribed by the contact
        (moving with the rail), not integrated.
        """
        k, c = self.stiffness, self.damping
        pattern = np.array([[1.0, -1.0], [-1.0, 1.0]])
        return VehicleMatrices(M=np.diag([self.sprung_mass, self.unsprung_mass]),
                               C=c * pattern, K=k * pattern)


# ---------------------------------------------------------------------------------------
# Spring list and body data
# ---------------------------------------------------------------------------------------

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
    _require_vehicle(params)
    lb = params.half_bogie_distance
    positions = {
        "carbody": (0.0, 0.0, params.carbody_cg_height),
        "bogie1": (lb, 0.0, params.bogie_cg_height),
        "bogie2": (-lb, 0.0, params.bogie_cg_height),
    }
    for i, x in enumerate(params.axle_x, start=1):
        positions[f"wheelset{i}"] = (float(x), 0.0, params.wheel_radius)
    return {key: _readonly(np.array(positions[key], dtype=float)) for key in BODY_KEYS}


def body_mass_properties(params: VehicleParameters) -> dict[str, tuple[float, np.ndarray]]:
    """Mass [kg] and principal inertias (roll, pitch, yaw) [kg m²] of every body.

    The wheelset has no pitch DOF; its pitch inertia is reported as the roll inertia (a
    placeholder for builders that need a full inertia tensor; it never acts because the
    wheelset pitch is constrained).
    """
    _require_vehicle(params)
    p = params
    carbody = (p.m_carbody, np.array([p.I_carbody_roll, p.I_carbody_pitch, p.I_carbody_yaw]))
    bogie = (p.m_bogie, np.array([p.I_bogie_roll, p.I_bogie_pitch, p.I_bogie_yaw]))
    wheelset = (p.m_wheelset, np.array([p.I_wheelset_roll, p.I_wheelset_roll, p.I_wheelset_yaw]))
    by_kind = {"carbody": carbody, "bogie": bogie, "wheelset": wheelset}
    return {key: (by_kind[_kind_of(key)][0], _readonly(by_kind[_kind_of(key)][1].copy()))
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
    _require_vehicle(params)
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


@dataclass(frozen=True, eq=False)
class VehicleMatrices:
    """Linear mass, damping and stiffness matrices (read-only arrays).

    Parameters
    ----------
    M : ndarray
        Mass matrix [kg, kg m²].
    C : ndarray
        Damping matrix [N s/m, N m s/rad, ...].
    K : ndarray
        Stiffness matrix [N/m, N m/rad, ...].
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray

    def __post_init__(self) -> None:
        for name in ("M", "C", "K"):
            object.__setattr__(self, name, _readonly(np.array(getattr(self, name), dtype=float)))


def mass_matrix(params: VehicleParameters) -> np.ndarray:
    """Diagonal 31 × 31 mass matrix (masses on y, z; inertias on roll, pitch, yaw)."""
    _require_vehicle(params)
    diagonal = np.zeros(N_DOF_VEHICLE)
    props = body_mass_properties(params)
    for key in BODY_KEYS:
        mass, inertia = props[key]
        for dof, i in body_dof_indices(key).items():
            diagonal[i] = {"y": mass, "z": mass, "roll": inertia[0], "pitch": inertia[1],
                           "yaw": inertia[2]}[dof]
    return np.diag(diagonal)


def linear_matrices(params: VehicleParameters) -> VehicleMatrices:
    """Linear 31-DOF M, C, K of a vehicle from its spring list.

    ``K = Gᵀ diag(k) G``, ``C = Gᵀ diag(c) G`` with G from
    :func:`spring_elongation_matrix`; M from :func:`mass_matrix`.
    """
    springs = spring_dampers(params)
    G = spring_elongation_matrix(params, springs)
    k = np.array([s.stiffness for s in springs])
    c = np.array([s.damping for s in springs])
    K = G.T @ (k[:, None] * G)
    C = G.T @ (c[:, None] * G)
    # exact symmetry (the products are symmetric up to round-off)
    return VehicleMatrices(M=mass_matrix(params), C=0.5 * (C + C.T), K=0.5 * (K + K.T))


def contact_matrix(params: VehicleParameters) -> np.ndarray:
    """Vehicle part W of the rigid wheel–rail contact (constant), shape (31, 12).

    Column j is the gradient of constraint j with respect to u (columns ordered as
    :data:`CONTACT_LABELS`): normal left ``z_w + b0 φ_w``, normal right ``z_w − b0 φ_w``,
    lateral ``y_w``. ``W λ`` is the generalised force of the contact forces λ on the
    vehicle (rail on wheel: normal +z, lateral +y).
    """
    _require_vehicle(params)
    W = np.zeros((N_DOF_VEHICLE, 12))
    b0 = params.half_contact_spacing
    for i in range(1, 5):
        iz, iroll, iy = (dof_index("wheelset", i, d) for d in ("z", "roll", "y"))
        W[iz, contact_index(i, "left")] = 1.0
        W[iroll, contact_index(i, "left")] = b0
        W[iz, contact_index(i, "right")] = 1.0
        W[iroll, contact_index(i, "right")] = -b0
        W[iy, contact_index(i, "lateral")] = 1.0
    return W


def gravity_load(params: VehicleParameters, gravity: float = GRAVITY) -> np.ndarray:
    """Generalised gravity load, −m g on every z DOF [N], shape (31,)."""
    _require_vehicle(params)
    g = check_number(gravity, "positive", "gravity")
    F = np.zeros(N_DOF_VEHICLE)
    props = body_mass_properties(params)
    for key in BODY_KEYS:
        F[body_dof_indices(key)["z"]] = -props[key][0] * g
    return F


@dataclass(frozen=True, eq=False)
class StaticEquilibrium:
    """Static state of a vehicle under gravity on rigid, level rails.

    Parameters
    ----------
    gravity : float
        Gravitational acceleration used [m/s²].
    displacements : ndarray, shape (31,)
        u from the reference configuration (undeformed springs) [m, rad].
    gravity_load : ndarray, shape (31,)
        F [N].
    contact_forces : ndarray, shape (12,)
        λ, ordered as :data:`CONTACT_LABELS` [N]; ``K u = F + W λ``.
    springs : tuple of SpringDamper
        The spring list the next two arrays refer to.
    spring_elongations : ndarray, shape (n_springs,)
        δ [m] (vertical springs: negative = compressed).
    spring_forces : ndarray, shape (n_springs,)
        k δ [N], positive in tension.
    """

    gravity: float
    displacements: np.ndarray
    gravity_load: np.ndarray
    contact_forces: np.ndarray
    springs: tuple[SpringDamper, ...]
    spring_elongations: np.ndarray
    spring_forces: np.ndarray

    def __post_init__(self) -> None:
        for name in ("displacements", "gravity_load", "contact_forces", "spring_elongations",
                     "spring_forces"):
            object.__setattr__(self, name, _readonly(np.array(getattr(self, name), dtype=float)))

    @property
    def wheel_loads(self) -> np.ndarray:
        """Normal forces of the rails on the wheels, P > 0 pressing [N], shape (4, 2).

        Row i-1 is wheelset i (front to rear); column 0 the left wheel (+y), 1 the right.
        """
        return self.contact_forces[:8].reshape(4, 2).copy()

    @property
    def lateral_contact_forces(self) -> np.ndarray:
        """Lateral forces of the rails on the wheelsets, +y [N], shape (4,)."""
        return self.contact_forces[8:].copy()

    def _vertical(self, level: str) -> np.ndarray:
        return np.array([-e for s, e in zip(self.springs, self.spring_elongations)
                         if s.level == level and s.axis == "z"])

    @property
    def primary_vertical_compression(self) -> np.ndarray:
        """Static compression of the vertical primary springs [m], shape (4, 2)
        (wheelset, left/right)."""
        return self._vertical("primary").reshape(4, 2)

    @property
    def secondary_vertical_compression(self) -> np.ndarray:
        """Static compression of the vertical secondary springs [m], shape (2, 2)
        (bogie, left/right)."""
        return self._vertical("secondary").reshape(2, 2)

    def displacement(self, kind: str, number: int | None, dof: str) -> float:
        """One entry of :attr:`displacements`, addressed as in :func:`dof_index`."""
        return float(self.displacements[dof_index(kind, number, dof)])


def constrained_statics(K: np.ndarray, W: np.ndarray, F: np.ndarray,
                        constraint_values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Linear statics with linear constraints: ``K u = F + W λ``, ``Wᵀ u = c``.

    The saddle-point system ``[[K, −s W], [−s Wᵀ, 0]] [u; λ/s] = [F; −s c]`` is solved
    with the constraint block scaled by s = max |diag K| for a well-balanced LU. F and c
    may carry several right-hand sides as columns (e.g. a load case and a rate case).

    Parameters
    ----------
    K : (n, n) array
        Stiffness [N/m, ...].
    W : (n, m) array
        Constraint gradients (columns), e.g. :func:`contact_matrix`.
    F : (n,) or (n, k) array
        Loads [N, N m].
    constraint_values : (m,) or (m, k) array
        Prescribed values c of ``Wᵀ u`` [m, rad].

    Returns
    -------
    u : (n,) or (n, k) array
    lam : (m,) or (m, k) array
        Constraint forces λ (for the contact matrix: rail on wheel) [N].
    """
    n, m = W.shape
    scale = float(np.max(np.abs(np.diag(K))))
    A = np.zeros((n + m, n + m))
    A[:n, :n] = K
    A[:n, n:] = -scale * W
    A[n:, :n] = -scale * W.T
    rhs = np.concatenate([np.asarray(F, dtype=float),
                          -scale * np.asarray(constraint_values, dtype=float)])
    solution = scipy.linalg.solve(A, rhs, assume_a="sym")
    return solution[:n], scale * solution[n:]


def static_equilibrium(params: VehicleParameters, gravity: float = GRAVITY) -> StaticEquilibrium:
    """Static equilibrium under gravity on rigid, level rails.

    Solves the saddle-point system ``[[K, −W], [−Wᵀ, 0]] [u; λ] = [F; 0]`` (rail
    constraints of every wheelset: ``z ± b0 φ = 0``, ``y = 0``).

    Parameters
    ----------
    params : VehicleParameters
        The vehicle.
    gravity : float
        Gravitational acceleration [m/s²], default :data:`GRAVITY`.

    Returns
    -------
    StaticEquilibrium
        Displacements, contact forces (wheel loads), spring elongations and forces.
    """
    g = check_number(gravity, "positive", "gravity")
    springs = spring_dampers(params)
    G = spring_elongation_matrix(params, springs)
    k = np.array([s.stiffness for s in springs])
    K = linear_matrices(params).K
    W = contact_matrix(params)
    F = gravity_load(params, g)
    u, lam = constrained_statics(K, W, F, np.zeros(W.shape[1]))
    elongations = G @ u
    return StaticEquilibrium(gravity=g, displacements=u, gravity_load=F, contact_forces=lam,
                             springs=springs, spring_elongations=elongations,
                             spring_forces=k * elongations)


# ---------------------------------------------------------------------------------------
# Library and data files
# ---------------------------------------------------------------------------------------

_LIBRARY_PACKAGE = "vbi_exudyn"
_LIBRARY_FOLDER = ("data", "vehicles")


def _library_dir() -> Path:
    return Path(str(resources.files(_LIBRARY_PACKAGE).joinpath(*_LIBRARY_FOLDER)))


def library_vehicle_names() -> tuple[str, ...]:
    """Names of the vehicles shipped in ``vbi_exudyn/data/vehicles`` (sorted)."""
    return tuple(sorted(p.stem for p in _library_dir().glob("*.toml")))


def library_vehicle_path(name: str) -> Path:
    """Path of a library vehicle file.

    Raises
    ------
    InputError
        ``"vehicle: unknown vehicle 'x' (available: ...)"`` for an unknown name.
    """
    names = library_vehicle_names()
    if not isinstance(name, str) or name not in names:
        raise InputError(f"vehicle: unknown vehicle {name!r} (available: {', '.join(names)})")
    return _library_dir() / f"{name}.toml"


def _resolve(name_or_path: str | Path) -> Path:
    if isinstance(name_or_path, Path) or str(name_or_path).endswith(".toml") \
            or "/" in str(name_or_path) or "\\" in str(name_or_path):
        return Path(name_or_path)
    return library_vehicle_path(str(name_or_path))


def _required_optional(cls: type) -> tuple[list[str], list[str]]:
    required, optional = [], []
    for f in fields(cls):
        if f.name in ("name", "description"):
            optional.append(f.name)
        elif f.default is MISSING:
            required.append(f.name)
        else:
            optional.append(f.name)
    return required, optional


def load_vehicle(name_or_path: str | Path) -> VehicleParameters | SprungMassParameters:
    """Load a vehicle from the library (by name) or from a TOML file (by path).

    File format: flat ``key = value`` pairs named as the fields of
    :class:`VehicleParameters` or :class:`SprungMassParameters`, plus ``model``
    (``"rail_vehicle_31dof"`` or ``"sprung_mass"``, required), ``name`` (optional, default
    the file stem) and ``description`` (optional). Units are SI as in the field docs.

    Parameters
    ----------
    name_or_path : str or Path
        A library name (see :func:`library_vehicle_names`) or a path ending in ``.toml``.

    Raises
    ------
    InputError
        One line ``"<file>: <key>: <what is wrong>"`` for an unknown key, a missing key or a
        bad value (e.g. a mass <= 0); ``"vehicle: unknown vehicle ..."`` for an unknown name.
    """
    path = _resolve(name_or_path)
    table = read_toml(path)
    prefix = file_prefix(path)
    model = table.get("model")
    if model is None:
        raise InputError(f"{prefix('model')}: missing required key "
                         f"(one of {MODEL_31DOF!r}, {MODEL_SPRUNG_MASS!r})")
    classes = {MODEL_31DOF: VehicleParameters, MODEL_SPRUNG_MASS: SprungMassParameters}
    if model not in classes:
        raise InputError(f"{prefix('model')}: must be {MODEL_31DOF!r} or "
                         f"{MODEL_SPRUNG_MASS!r}, got {model!r}")
    cls = classes[model]
    values = {key: value for key, value in table.items() if key != "model"}
    required, optional = _required_optional(cls)
    check_keys(values, required, optional, prefix)
    for key in ("name", "description"):
        if key in values and not isinstance(values[key], str):
            raise InputError(f"{prefix(key)}: must be a string, got {values[key]!r}")
    values.setdefault("name", path.stem)
    if not values["name"]:
        raise InputError(f"{prefix('name')}: must be a non-empty string")
    checked = cls.validate_values(values, prefix)
    values.update(checked)
    return cls(**values)


def load_vehicle_parameters(name_or_path: str | Path) -> VehicleParameters:
    """Load a 31-DOF vehicle (library name or TOML path); see :func:`load_vehicle`."""
    vehicle = load_vehicle(name_or_path)
    if not isinstance(vehicle, VehicleParameters):
        raise InputError(f"{_resolve(name_or_path)}: model: is {MODEL_SPRUNG_MASS!r}, "
                         f"expected a {MODEL_31DOF!r} vehicle")
    return vehicle


def load_sprung_mass(name_or_path: str | Path) -> SprungMassParameters:
    """Load a sprung-mass benchmark vehicle (library name or TOML path)."""
    vehicle = load_vehicle(name_or_path)
    if not isinstance(vehicle, SprungMassParameters):
        raise InputError(f"{_resolve(name_or_path)}: model: is {MODEL_31DOF!r}, "
                         f"expected a {MODEL_SPRUNG_MASS!r} vehicle")
    return vehicle


# ---------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------


def _readonly(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


def _require_vehicle(params: Any) -> None:
    if not isinstance(params, VehicleParameters):
        raise InputError(f"params: must be a VehicleParameters, got {type(params).__name__}")
