"""Eigen-analysis of a vehicle with its wheelsets held on rigid rails (``vbi vehicle NAME``).

Boundary conditions
-------------------
The rigid wheel–rail contact of DESIGN.md holds, per wheelset, the two normal directions
(``z ± b0 φ``) and the lateral one (``y``): on rigid, level rails that is ``y = z = φ = 0``
for every wheelset. The wheelset **yaw is left free**: the rigid contact has no
constraint on it (no creep forces), so in the coupled model it is restrained only by the
primary suspension, and the eigen-analysis shows the same. That leaves 19 DOF: car body
(5), bogies (2 × 5) and the four wheelset yaws.

Frequencies are undamped: ``K φ = ω² M φ`` with the linear matrices of
:func:`vbi_exudyn.vehicles.matrices.linear_matrices` (no gravity/preload geometric stiffness).

Mode classification
-------------------
Each mode's kinetic-energy distribution ``M_ii φ_i² / Σ`` (M is diagonal) names the
dominant body group (car body, bogies, wheelsets) and, within it, the dominant motion:

* car body: *bounce* (z), *pitch*, *yaw*, or a lateral–roll mode. For the latter the
  roll centre, the height where the lateral displacement ``y − φ (z − z_cg)`` vanishes, is
  ``z_cg + y/φ``: above the centre of mass the mode is the *lower sway* (the lower part of
  the body swings most, lateral motion dominant), below it the *upper sway* (roll
  dominant). If one of y, φ carries < 5 % of the lateral energy the mode is called
  *lateral* or *roll*.
* bogies: *bogie bounce / pitch / roll / lateral / yaw*, with the two bogies *in phase*
  or in *anti-phase* (or *front* / *rear* bogie alone when one has < 1/10 of the other's
  amplitude).
* wheelsets: *wheelset yaw* with the sign pattern of the four wheelset yaws.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from vbi_exudyn.errors import InputError
from vbi_exudyn.vehicles.dofs import (
    BODY_KEYS,
    DOF_LABELS,
    GRAVITY,
    N_DOF_VEHICLE,
    body_dof_indices,
    dof_index,
)
from vbi_exudyn.vehicles.library import load_vehicle
from vbi_exudyn.vehicles.matrices import linear_matrices
from vbi_exudyn.vehicles.parameters import SprungMassParameters, VehicleParameters, require_vehicle
from vbi_exudyn.vehicles.statics import static_equilibrium

__all__ = [
    "HELD_WHEELSET_DOFS",
    "VehicleMode",
    "VehicleModes",
    "held_dof_indices",
    "vehicle_modes",
    "classify_mode",
    "format_vehicle_modes",
]

#: Wheelset DOFs held by rigid, level rails in the eigen-analysis (yaw stays free).
HELD_WHEELSET_DOFS = ("y", "z", "roll")

_MINOR_SHARE = 0.05
_ALONE_RATIO = 10.0


@dataclass(frozen=True, eq=False)
class VehicleMode:
    """One undamped mode of a vehicle with its wheelsets held.

    Parameters
    ----------
    frequency_hz : float
        Natural frequency [Hz].
    shape : ndarray, shape (31,)
        Mass-normalised mode shape (held DOFs are zero).
    label : str
        Short description, e.g. ``"car-body bounce"``.
    detail : str
        Extra information (roll-centre height, phase), may be empty.
    energy_shares : ndarray, shape (31,)
        Kinetic-energy share of every DOF (sums to 1).
    """

    frequency_hz: float
    shape: np.ndarray
    label: str
    detail: str
    energy_shares: np.ndarray

    def dominant_dofs(self, n: int = 3, minimum: float = _MINOR_SHARE) -> list[tuple[str, float]]:
        """Up to ``n`` DOF labels with the largest energy shares (each >= ``minimum``)."""
        # ties (symmetric pairs) in DOF order, so the listing is reproducible
        rounded = np.round(self.energy_shares, 6)
        order = np.lexsort((np.arange(len(rounded)), -rounded))[:n]
        return [(DOF_LABELS[i], float(self.energy_shares[i])) for i in order
                if self.energy_shares[i] >= minimum]


@dataclass(frozen=True, eq=False)
class VehicleModes:
    """Result of :func:`vehicle_modes`.

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle analysed.
    modes : tuple of VehicleMode
        Sorted by frequency.
    held_dofs : tuple of int
        Indices of the DOFs held by the rails.
    """

    vehicle: VehicleParameters
    modes: tuple[VehicleMode, ...]
    held_dofs: tuple[int, ...]

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies [Hz], ascending."""
        return np.array([m.frequency_hz for m in self.modes])

    def find(self, label: str) -> VehicleMode:
        """The lowest mode whose label is ``label`` (e.g. ``"car-body bounce"``).

        Raises
        ------
        InputError
            If no mode has that label.
        """
        for mode in self.modes:
            if mode.label == label:
                return mode
        labels = sorted({m.label for m in self.modes})
        raise InputError(f"label: no mode {label!r} (labels: {', '.join(labels)})")


def held_dof_indices() -> tuple[int, ...]:
    """Indices of the wheelset DOFs held by rigid rails (:data:`HELD_WHEELSET_DOFS`)."""
    return tuple(dof_index("wheelset", i, d) for i in range(1, 5) for d in HELD_WHEELSET_DOFS)


def vehicle_modes(params: VehicleParameters) -> VehicleModes:
    """Undamped modes of a 31-DOF vehicle with its wheelsets held on rigid rails.

    Parameters
    ----------
    params : VehicleParameters
        The vehicle.

    Returns
    -------
    VehicleModes
        19 modes (31 DOF minus 12 held), sorted by frequency, each classified.
    """
    require_vehicle(params)
    matrices = linear_matrices(params)
    held = held_dof_indices()
    free = np.array([i for i in range(N_DOF_VEHICLE) if i not in held])
    values_list, vectors_list = [], []
    for basis in _symmetry_bases(matrices, free):
        K = basis.T @ matrices.K @ basis
        M = basis.T @ matrices.M @ basis
        values, vectors = scipy.linalg.eigh(0.5 * (K + K.T), 0.5 * (M + M.T))
        values_list.append(values)
        vectors_list.append(basis @ vectors)
    eigenvalues = np.concatenate(values_list)
    shapes = np.concatenate(vectors_list, axis=1)
    order = np.argsort(eigenvalues, kind="stable")
    mass_diagonal = np.diag(matrices.M)
    modes = []
    for value, shape in zip(eigenvalues[order], shapes[:, order].T):
        shape = shape.copy()
        # deterministic sign: largest-magnitude entry positive
        if shape[np.argmax(np.abs(shape))] < 0.0:
            shape = -shape
        shares = mass_diagonal * shape**2
        shares = shares / shares.sum()
        label, detail = classify_mode(shape, mass_diagonal, params)
        shape.setflags(write=False)
        shares.setflags(write=False)
        modes.append(VehicleMode(frequency_hz=math.sqrt(max(value, 0.0)) / (2.0 * math.pi),
                                 shape=shape, label=label, detail=detail,
                                 energy_shares=shares))
    return VehicleModes(vehicle=params, modes=tuple(modes), held_dofs=held)


def _mirror(kind: str) -> np.ndarray:
    """Signed permutation matrix of a vehicle mirror image (DOF vector -> DOF vector).

    ``"fore_aft"`` (x -> -x) swaps bogie 1 <-> 2 and wheelsets 1 <-> 4, 2 <-> 3; under a
    reflection an angle (pseudo-vector) keeps its component along the mirror normal and
    flips the others, so y, z, roll keep their sign and pitch, yaw change it.
    ``"left_right"`` (y -> -y) keeps the bodies; y, roll, yaw change sign.
    """
    if kind == "fore_aft":
        partner = {"carbody": "carbody", "bogie1": "bogie2", "bogie2": "bogie1",
                   "wheelset1": "wheelset4", "wheelset2": "wheelset3",
                   "wheelset3": "wheelset2", "wheelset4": "wheelset1"}
        sign = {"y": 1.0, "z": 1.0, "roll": 1.0, "pitch": -1.0, "yaw": -1.0}
    else:
        partner = {key: key for key in BODY_KEYS}
        sign = {"y": -1.0, "z": 1.0, "roll": -1.0, "pitch": 1.0, "yaw": -1.0}
    T = np.zeros((N_DOF_VEHICLE, N_DOF_VEHICLE))
    for key in BODY_KEYS:
        image = body_dof_indices(partner[key])
        for dof, i in body_dof_indices(key).items():
            T[image[dof], i] = sign[dof]
    return T


def _symmetry_bases(matrices, free: np.ndarray) -> list[np.ndarray]:
    """Orthonormal bases (31 x n_k, zero on held DOFs) of the free DOF space split by the
    two mirror symmetries.

    The vehicle data model is symmetric fore-aft and left-right, so M and K commute with
    both mirrors and each eigenvector lies in one of the four symmetry classes; solving
    per class keeps (nearly) degenerate pairs, e.g. the in-phase and anti-phase bogie
    modes, apart and their labels reproducible. If the matrices do not commute (not
    expected), the whole free space is one class.
    """
    n_free = len(free)
    whole = np.zeros((N_DOF_VEHICLE, n_free))
    whole[free, np.arange(n_free)] = 1.0
    mirrors = [_mirror("fore_aft"), _mirror("left_right")]
    for T in mirrors:
        for A in (matrices.K, matrices.M):
            if np.abs(T @ A - A @ T).max() > 1e-12 * np.abs(A).max():
                return [whole]
    # the held set is mapped onto itself, so the mirrors act on the free DOFs alone
    restricted = [T[np.ix_(free, free)] for T in mirrors]
    bases = []
    for s1 in (1.0, -1.0):
        for s2 in (1.0, -1.0):
            projector = 0.25 * (np.eye(n_free) + s1 * restricted[0]) \
                @ (np.eye(n_free) + s2 * restricted[1])
            values, vectors = np.linalg.eigh(0.5 * (projector + projector.T))
            columns = vectors[:, values > 0.5]
            if columns.shape[1]:
                basis = np.zeros((N_DOF_VEHICLE, columns.shape[1]))
                basis[free] = columns
                bases.append(basis)
    assert sum(b.shape[1] for b in bases) == n_free
    return bases


def _phase(a1: float, a2: float) -> str:
    if abs(a1) > _ALONE_RATIO * abs(a2):
        return "front bogie"
    if abs(a2) > _ALONE_RATIO * abs(a1):
        return "rear bogie"
    return "in phase" if a1 * a2 > 0.0 else "anti-phase"


def classify_mode(shape: np.ndarray, mass_diagonal: np.ndarray,
                  params: VehicleParameters) -> tuple[str, str]:
    """Name a vehicle mode from its shape (rules in the module docstring).

    Parameters
    ----------
    shape : ndarray, shape (31,)
        Mode shape.
    mass_diagonal : ndarray, shape (31,)
        Diagonal of the mass matrix.
    params : VehicleParameters
        The vehicle (for the car-body centre-of-mass height).

    Returns
    -------
    (label, detail) : tuple of str
    """
    shape = np.asarray(shape, dtype=float)
    if shape.shape != (N_DOF_VEHICLE,):
        raise InputError(f"shape: must have shape ({N_DOF_VEHICLE},), got {shape.shape}")
    energy = np.asarray(mass_diagonal, dtype=float) * shape**2
    total = energy.sum()
    if not total > 0.0:
        raise InputError("shape: is zero")
    share = energy / total
    car = body_dof_indices("carbody")
    bogies = [body_dof_indices("bogie1"), body_dof_indices("bogie2")]
    wheelsets = [body_dof_indices(f"wheelset{i}") for i in range(1, 5)]
    group_share = {
        "carbody": sum(share[i] for i in car.values()),
        "bogie": sum(share[i] for b in bogies for i in b.values()),
        "wheelset": sum(share[i] for w in wheelsets for i in w.values()),
    }
    group = max(group_share, key=lambda name: group_share[name])

    if group == "carbody":
        lateral = share[car["y"]] + share[car["roll"]]
        candidates = {"bounce": share[car["z"]], "pitch": share[car["pitch"]],
                      "yaw": share[car["yaw"]], "lateral": lateral}
        motion = max(candidates, key=lambda name: candidates[name])
        if motion != "lateral":
            return f"car-body {motion}", ""
        if share[car["roll"]] < _MINOR_SHARE * lateral:
            return "car-body lateral", ""
        if share[car["y"]] < _MINOR_SHARE * lateral:
            return "car-body roll", ""
        y, phi = shape[car["y"]], shape[car["roll"]]
        above_cg = y / phi
        height = params.carbody_cg_height + above_cg
        kind = "lower sway" if above_cg > 0.0 else "upper sway"
        return f"car-body {kind}", f"roll centre {height:.2f} m above rail"

    if group == "bogie":
        kinds = {}
        for dof in ("y", "z", "roll", "pitch", "yaw"):
            kinds[dof] = share[bogies[0][dof]] + share[bogies[1][dof]]
        motion = max(kinds, key=lambda name: kinds[name])
        names = {"y": "lateral", "z": "bounce", "roll": "roll", "pitch": "pitch", "yaw": "yaw"}
        a1, a2 = shape[bogies[0][motion]], shape[bogies[1][motion]]
        return f"bogie {names[motion]}", _phase(a1, a2)

    yaws = np.array([shape[w["yaw"]] for w in wheelsets])
    biggest = np.max(np.abs(yaws))
    pattern = " ".join(
        f"{i}{'0' if abs(v) < 0.1 * biggest else ('+' if v > 0 else '-')}"
        for i, v in enumerate(yaws, start=1))
    return "wheelset yaw", f"wheelsets {pattern}"


def _format_sprung_mass(vehicle: SprungMassParameters) -> str:
    lines = [
        f"Vehicle {vehicle.name}: {vehicle.description}".rstrip(": "),
        f"  {vehicle.n_dof}-DOF sprung-mass vehicle; contact point held",
        f"  static contact force (g = {GRAVITY} m/s^2): "
        f"{vehicle.static_contact_force() / 1e3:.3f} kN",
        "",
        " mode    f [Hz]  description",
        f"    1  {vehicle.bounce_frequency_hz:8.3f}  sprung-mass bounce",
    ]
    return "\n".join(lines)


def format_vehicle_modes(name: str) -> str:
    """The table printed by ``vbi vehicle NAME``.

    Parameters
    ----------
    name : str
        A library vehicle name (e.g. ``"pioneer_m"``) or a path to a vehicle TOML file.

    Returns
    -------
    str
        Header (vehicle, boundary conditions, static wheel load) and one line per mode:
        number, frequency [Hz], description, dominant DOFs with their energy shares.

    Raises
    ------
    InputError
        For an unknown name (the message lists the available names) or a bad file.
    """
    if not isinstance(name, str) or not name:
        raise InputError(f"name: must be a vehicle name, got {name!r}")
    vehicle = load_vehicle(name)
    if isinstance(vehicle, SprungMassParameters):
        return _format_sprung_mass(vehicle)
    result = vehicle_modes(vehicle)
    static = static_equilibrium(vehicle)
    loads = static.wheel_loads / 1e3
    if loads.max() - loads.min() <= 1e-9 * loads.max():
        load_text = f"{loads.mean():.4f} kN"
    else:
        load_text = f"{loads.min():.4f}..{loads.max():.4f} kN"
    lines = [
        f"Vehicle {vehicle.name}: {vehicle.description}".rstrip(": "),
        f"  mass {vehicle.total_mass:.0f} kg; static wheel load (g = {GRAVITY} m/s^2) "
        f"{load_text}; car-body static settlement "
        f"{-static.displacement('carbody', None, 'z'):.4f} m",
        "  modes with the wheelsets held on rigid rails (wheelset y, z, roll fixed; "
        "wheelset yaw free), undamped",
        "",
        f" {'mode':>4}  {'f [Hz]':>8}  {'description':<52}  dominant DOFs (kinetic energy)",
    ]
    for number, mode in enumerate(result.modes, start=1):
        description = mode.label + (f" ({mode.detail})" if mode.detail else "")
        dominant = ", ".join(f"{label} {share * 100:.0f}%"
                             for label, share in mode.dominant_dofs())
        lines.append(f" {number:>4}  {mode.frequency_hz:8.3f}  {description:<52}  {dominant}")
    return "\n".join(lines)
