"""`SimulationResult`: what a VBI run returns, and its HDF5 file format.

Every array has time as axis 0. Both solvers fill the same fields, so results compare
field by field. Derived safety quantities (derailment and offload factors, limits) are
pure functions of a result in :mod:`vbi_exudyn.safety`.

HDF5 layout (h5py): one dataset per array field under ``/``, the metadata as attributes
of the root group (``scenario_text``, ``seed``, ``solver``, ``versions`` as JSON, the
bridge point names as JSON). :func:`read_result` restores an equal object.
"""
from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field, fields
from importlib import metadata as importlib_metadata
from pathlib import Path

import numpy as np

from vbi_exudyn.errors import InputError

_PACKAGES = ("vbi-exudyn", "exudyn", "numpy", "scipy", "h5py", "meshio")


def package_versions() -> dict:
    """Installed versions of the packages a run depends on (name -> version string)."""
    out = {}
    for name in _PACKAGES:
        try:
            out[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time histories of one VBI run (time is axis 0 everywhere).

    Attributes
    ----------
    solver : str
        'exudyn' or 'condensed' (+ variant, e.g. 'condensed-fe').
    time : (n_t,) array
        Time [s].
    modal_displacement, modal_velocity, modal_acceleration : (n_t, n_modes) arrays
        Bridge modal coordinates q [√kg m], q̇, q̈ (mass-normalised modes).
    bridge_point_names : tuple of str
        Names of the bridge output points (see :class:`~vbi_exudyn.problem.BridgePoint`).
    bridge_displacement, bridge_acceleration : (n_t, n_points) arrays
        Displacement [m or rad] and acceleration [m/s² or rad/s²] at the points.
    vehicle_displacement, vehicle_acceleration : (n_t, n_vehicles, n_dof) arrays
        Vehicle DOFs from the reference configuration [m, rad] and their accelerations
        [m/s², rad/s²] (31-DOF order of DESIGN.md; (z_sprung[, z_unsprung]) for sprung
        masses; n_dof = 0 for moving forces).
    carbody_acceleration : (n_t, n_vehicles, 3, 2) array
        Car-body acceleration [m/s²] at the centre, above bogie 1 and above bogie 2
        (axis 2), lateral y and vertical z (axis 3). Sprung masses: the mass's vertical
        acceleration in every slot; zeros for moving forces.
    wheel_normal_force : (n_t, n_vehicles, n_axles, 2) array
        Normal force of the rail on each wheel P [N], > 0 pressing; last axis left (+y),
        right. A single-contact vehicle uses [..., 0] and repeats it in [..., 1].
    wheelset_lateral_force : (n_t, n_vehicles, n_axles) array
        Lateral force of the rails on each wheelset Q [N], +y.
    contact_x : (n_t, n_vehicles, n_axles) array
        Position of each contact point along the track [m].
    on_bridge : (n_t, n_vehicles, n_axles) bool array
        Contact point on the bridge (else on rigid ground).
    constraint_drift : (n_t,) array
        Largest |position-level contact residual| over all contacts [m].
    static_wheel_load : (n_vehicles, n_axles, 2) array
        Static wheel loads on rigid rails [N] (reference for offload factors).
    scenario_text : str
        The scenario (TOML) text the run came from ('' if built in code).
    seed : int or None
        Irregularity / wind seed.
    versions : dict
        Package versions (:func:`package_versions`).
    wall_time : float
        Wall-clock time of the time integration [s].
    """

    solver: str
    time: np.ndarray
    modal_displacement: np.ndarray
    modal_velocity: np.ndarray
    modal_acceleration: np.ndarray
    bridge_point_names: tuple
    bridge_displacement: np.ndarray
    bridge_acceleration: np.ndarray
    vehicle_displacement: np.ndarray
    vehicle_acceleration: np.ndarray
    carbody_acceleration: np.ndarray
    wheel_normal_force: np.ndarray
    wheelset_lateral_force: np.ndarray
    contact_x: np.ndarray
    on_bridge: np.ndarray
    constraint_drift: np.ndarray
    static_wheel_load: np.ndarray
    scenario_text: str = ""
    seed: int | None = None
    versions: dict = field(default_factory=package_versions)
    wall_time: float = float("nan")

    def __post_init__(self) -> None:
        n_t = np.asarray(self.time).shape[0]
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray) and f.name != "static_wheel_load":
                if value.shape[0] != n_t:
                    raise ValueError(f"SimulationResult.{f.name}: axis 0 has length "
                                     f"{value.shape[0]}, time has {n_t}")
                value.setflags(write=False)
        object.__setattr__(self, "bridge_point_names", tuple(self.bridge_point_names))

    @property
    def n_steps(self) -> int:
        return int(self.time.size - 1)

    def bridge_point(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Displacement and acceleration history of the named bridge point."""
        try:
            k = self.bridge_point_names.index(name)
        except ValueError:
            raise InputError(f"bridge point {name!r} not in the result; have "
                             f"{list(self.bridge_point_names)}") from None
        return self.bridge_displacement[:, k], self.bridge_acceleration[:, k]


_ARRAY_FIELDS = tuple(f.name for f in fields(SimulationResult)
                      if f.name not in ("solver", "bridge_point_names", "scenario_text",
                                        "seed", "versions", "wall_time"))


def write_result(path, result: SimulationResult) -> Path:
    """Write a result to HDF5 atomically (temporary file, then rename)."""
    import h5py

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".h5", dir=path.parent)
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as h5:
            for name in _ARRAY_FIELDS:
                h5.create_dataset(name, data=np.asarray(getattr(result, name)),
                                  compression="gzip", compression_opts=4)
            h5.attrs["solver"] = result.solver
            h5.attrs["bridge_point_names"] = json.dumps(list(result.bridge_point_names))
            h5.attrs["scenario_text"] = result.scenario_text
            h5.attrs["seed"] = json.dumps(result.seed)
            h5.attrs["versions"] = json.dumps(result.versions)
            h5.attrs["wall_time"] = result.wall_time
            h5.attrs["format"] = "vbi-exudyn result 1"
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def read_result(path) -> SimulationResult:
    """Read a result written by :func:`write_result`."""
    import h5py

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such result file")
    with h5py.File(path, "r") as h5:
        arrays = {name: h5[name][()] for name in _ARRAY_FIELDS}
        return SimulationResult(
            solver=str(h5.attrs["solver"]),
            bridge_point_names=tuple(json.loads(h5.attrs["bridge_point_names"])),
            scenario_text=str(h5.attrs["scenario_text"]),
            seed=json.loads(h5.attrs["seed"]),
            versions=json.loads(h5.attrs["versions"]),
            wall_time=float(h5.attrs["wall_time"]),
            **arrays)
