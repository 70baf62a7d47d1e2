"""`SimulationResult`: what a VBI run returns (the file format: :mod:`vbi_exudyn.results.file`).

Every array has time as axis 0. Every solver fills the same fields, so results compare
field by field. Derived safety quantities (derailment and offload factors, limits) are
pure functions of a result in :mod:`vbi_exudyn.results.checks` (the code checks) and
:mod:`vbi_exudyn.results.safety` (contact events).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from importlib import metadata as importlib_metadata
from types import MappingProxyType
from typing import Any, TypedDict

import numpy as np

from vbi_exudyn.errors import InputError

_PACKAGES = ("vbi-exudyn", "exudyn", "numpy", "scipy", "h5py", "meshio")


def package_versions() -> dict[str, str]:
    """Installed versions of the packages a run depends on (name -> version string)."""
    out: dict[str, str] = {}
    for name in _PACKAGES:
        try:
            out[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


@dataclass(frozen=True)
class Diagnostics:
    """What a solver did besides its result (filled by every solver, stored with it).

    Attributes
    ----------
    n_steps : int
        Time steps integrated.
    newton_iterations : int
        Newton iterations in all (0 for a linear scheme that needs none, e.g. the
        condensed solver's Newmark steps).
    factorisations : int
        Factorisations of a system matrix (Jacobian updates, sparse or dense LU of the
        coupled contact system) in all.
    wall_time : Mapping[str, float]
        Wall-clock time by phase [s]: ``"setup"`` (model build, matrices),
        ``"static_start"`` (initial equilibrium), ``"integration"`` (the time loop),
        ``"output"`` (result assembly); absent phases are absent.
    values : Mapping[str, float]
        Solver-specific scalars, the unit in the name (e.g. ``"max_position_correction_m"``).
    events : tuple of str
        Solver-specific log lines (e.g. the condensed solver's re-seats where contacts
        enter or leave the bridge).
    invalid_reasons : tuple of str
        Why the result is not a valid solution, one line per reason (e.g. ``"diverged:
        non-finite contact force at t = 1.234 s, step 1234"``); empty for a valid run. A
        solver that detects a divergence stops, keeps the steps computed before it (the
        result is truncated to the last good step) and fills this; the CLI reports it as
        ``valid = false`` and exits non-zero.
    """

    n_steps: int = 0
    newton_iterations: int = 0
    factorisations: int = 0
    wall_time: Mapping[str, float] = field(default_factory=dict)
    values: Mapping[str, float] = field(default_factory=dict)
    events: tuple[str, ...] = ()
    invalid_reasons: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "wall_time", MappingProxyType(
            {str(k): float(v) for k, v in self.wall_time.items()}))
        object.__setattr__(self, "values", MappingProxyType(
            {str(k): float(v) for k, v in self.values.items()}))
        object.__setattr__(self, "events", tuple(str(e) for e in self.events))
        object.__setattr__(self, "invalid_reasons",
                           tuple(str(r) for r in self.invalid_reasons))

    @property
    def valid(self) -> bool:
        """True when no reason makes the result invalid (:attr:`invalid_reasons`)."""
        return not self.invalid_reasons

    def as_dict(self) -> dict[str, Any]:
        """Plain-JSON form (``summary.json``, the result file)."""
        return {"n_steps": self.n_steps, "newton_iterations": self.newton_iterations,
                "factorisations": self.factorisations, "wall_time": dict(self.wall_time),
                "values": dict(self.values), "events": list(self.events),
                "invalid_reasons": list(self.invalid_reasons)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Diagnostics:
        """Inverse of :meth:`as_dict`."""
        return cls(int(data.get("n_steps", 0)), int(data.get("newton_iterations", 0)),
                   int(data.get("factorisations", 0)), dict(data.get("wall_time", {})),
                   dict(data.get("values", {})), tuple(data.get("events", ())),
                   tuple(data.get("invalid_reasons", ())))


#: the fields of Φ along the two rail lines (:func:`rail_mode_shapes`): positions first
RAIL_FIELDS = ("rail_x", "rail_vertical_mode_shapes", "rail_vertical_mode_slopes",
               "rail_lateral_mode_shapes", "rail_lateral_mode_slopes")
#: array fields that are not time histories (no time axis 0)
_NOT_TIME_AXIS = ("static_wheel_load", "mode_frequency_hz", "mode_damping_ratio",
                  "point_mode_shapes", *RAIL_FIELDS)


class RailModeShapes(TypedDict):
    """The :data:`RAIL_FIELDS` of a result (:func:`rail_mode_shapes`)."""

    rail_x: np.ndarray
    rail_vertical_mode_shapes: np.ndarray
    rail_vertical_mode_slopes: np.ndarray
    rail_lateral_mode_shapes: np.ndarray
    rail_lateral_mode_slopes: np.ndarray


def rail_mode_shapes(tables: Sequence[Any]) -> RailModeShapes:
    """The :data:`RAIL_FIELDS` of a result from the modal tables of the two rails.

    Each table (a :class:`bridge_fem.track.ModalRailTable`: the deck's rail line under
    one rail, cubic Hermite between its nodes) is sampled at its own nodes
    (``table.x``): the vertical and lateral rail displacement per unit modal coordinate
    and their x-derivatives there are the data the table interpolates, so the cubic
    Hermite interpolation of the stored values and slopes gives the table's rows at any
    x on the deck (to rounding).

    Parameters
    ----------
    tables : sequence of two ModalRailTable
        Left (+y) and right rail, with the same number of modes.

    Returns
    -------
    RailModeShapes
        ``rail_x`` (2, n_samples) [m] and the four (2, n_samples, n_modes) arrays
        [1/√kg, 1/(√kg m)]; a rail with fewer nodes than the other is padded with NaN.
    """
    if len(tables) != 2:
        raise InputError(f"rail_mode_shapes: need the left and the right rail table, got "
                         f"{len(tables)}")
    n_samples = max(np.asarray(t.x).size for t in tables)
    n_modes = int(tables[0].n_modes)
    x = np.full((2, n_samples), np.nan)
    rows = np.full((4, 2, n_samples, n_modes), np.nan)
    for k, table in enumerate(tables):
        xs = np.asarray(table.x, dtype=float)
        _, values = table.stacked(xs, "right", n_derivatives=2)  # (n, 2, 2 n_modes)
        x[k, :xs.size] = xs
        rows[:, k, :xs.size] = (values[:, 0, :n_modes], values[:, 1, :n_modes],
                                values[:, 0, n_modes:], values[:, 1, n_modes:])
    return RailModeShapes(rail_x=x, rail_vertical_mode_shapes=rows[0],
                          rail_vertical_mode_slopes=rows[1],
                          rail_lateral_mode_shapes=rows[2], rail_lateral_mode_slopes=rows[3])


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
    bridge_span : float
        Deck length along the track [m] (``track.x_end - track.x_start``; the span of the
        L/800 deflection check); NaN when unknown (files written before it was stored).
    mode_frequency_hz : (n_modes,) array
        Natural frequencies of the bridge's modal basis [Hz] (empty when unknown).
    mode_damping_ratio : (n_modes,) array
        Modal damping ratios ζ the run used [-] (empty when unknown).
    mode_class : tuple of str
        Class of each mode (:data:`bridge_fem.modal.MODE_CLASSES`: 'vertical', ...;
        empty when unknown).
    point_mode_shapes : (n_points, n_modes) array
        Φ at the output points, per unit modal coordinate [1/√kg or rad/(√kg m)], so that
        ``bridge_displacement ≈ modal_displacement @ point_mode_shapes.T`` (exactly for a
        modal solver; the full-FE path's points are its nodal values, its q their modal
        projection); (0, 0) when unknown (files written before it was stored).
    rail_x : (2, n_samples) array
        Positions along the track [m] of the samples of the deck's rail line under the
        left (+y, row 0) and the right rail (row 1): the nodes of the problem's rail
        tables (``problem.track.left_table.x``; a beam bridge's one line twice); NaN pads
        the rail with fewer nodes. (0, 0) when unknown (files written before it was
        stored). Filled by :func:`rail_mode_shapes`.
    rail_vertical_mode_shapes, rail_lateral_mode_shapes : (2, n_samples, n_modes) arrays
        Vertical and lateral rail-line displacement per unit modal coordinate at
        ``rail_x`` [1/√kg], so that the rail line is ``rail_vertical_mode_shapes[r] @ q``.
    rail_vertical_mode_slopes, rail_lateral_mode_slopes : (2, n_samples, n_modes) arrays
        Their x-derivatives [1/(√kg m)]: the cubic Hermite interpolation of values and
        slopes between the samples is the problem's rail table (exact to rounding).
    member_force_names : tuple of str
        Names of the member outputs (section forces chosen in the scenario,
        :class:`~vbi_exudyn.problem.MemberOutput`), e.g. ``'girder_mid_My'``.
    member_force_units : tuple of str
        Unit of each: ``'N'`` (N, Vy, Vz) or ``'N m'`` (T, My, Mz).
    member_force : (n_t, n_members) array
        Section force histories [N, N m] due to the train (and wind) from the unloaded
        bridge (dead load not included), local element axes, positive-face convention
        (:mod:`bridge_fem.member_forces`); modal solvers add the static correction of the
        truncated modes unless the problem switched it off. Empty (n_t, 0) when none
        were asked for.
    scenario_text : str
        The scenario (TOML) text the run came from ('' if built in code).
    seed : int or None
        Irregularity / wind seed.
    versions : dict
        Package versions (:func:`package_versions`).
    wall_time : float
        Wall-clock time of the time integration [s] (``diagnostics.wall_time``
        has every phase).
    diagnostics : Diagnostics
        What the solver did (steps, Newton iterations, factorisations, timings).
    """

    solver: str
    time: np.ndarray
    modal_displacement: np.ndarray
    modal_velocity: np.ndarray
    modal_acceleration: np.ndarray
    bridge_point_names: tuple[str, ...]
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
    bridge_span: float = float("nan")
    mode_frequency_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    mode_damping_ratio: np.ndarray = field(default_factory=lambda: np.zeros(0))
    mode_class: tuple[str, ...] = ()
    point_mode_shapes: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    rail_x: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    rail_vertical_mode_shapes: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)))
    rail_vertical_mode_slopes: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)))
    rail_lateral_mode_shapes: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)))
    rail_lateral_mode_slopes: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)))
    member_force_names: tuple[str, ...] = ()
    member_force_units: tuple[str, ...] = ()
    member_force: np.ndarray = None  # type: ignore[assignment]  # (n_t, 0) when None
    scenario_text: str = ""
    seed: int | None = None
    versions: dict[str, str] = field(default_factory=package_versions)
    wall_time: float = float("nan")
    diagnostics: Diagnostics = field(default_factory=Diagnostics)

    def __post_init__(self) -> None:
        n_t = np.asarray(self.time).shape[0]
        member = (np.zeros((n_t, 0)) if self.member_force is None
                  else np.asarray(self.member_force, dtype=float))
        object.__setattr__(self, "member_force", member.reshape(n_t, -1) if member.size == 0
                           else member)
        object.__setattr__(self, "member_force_names", tuple(self.member_force_names))
        object.__setattr__(self, "member_force_units", tuple(self.member_force_units))
        n_members = len(self.member_force_names)
        if (member.ndim != 2 or member.shape[1] != n_members
                or len(self.member_force_units) != n_members):
            raise InputError(f"SimulationResult.member_force: need shape (n_t, "
                             f"{n_members}) and one unit per name, got {member.shape} "
                             f"and {len(self.member_force_units)} units")
        for name in ("mode_frequency_hz", "mode_damping_ratio"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=float))
        shapes = np.asarray(self.point_mode_shapes, dtype=float)
        object.__setattr__(self, "point_mode_shapes",
                           shapes.reshape(0, 0) if shapes.size == 0 else shapes)
        n_points = len(self.bridge_point_names)
        if shapes.size and (shapes.ndim != 2 or shapes.shape[0] != n_points
                            or shapes.shape[1] != np.asarray(self.modal_displacement).shape[1]):
            raise InputError(f"SimulationResult.point_mode_shapes: need shape ({n_points}, "
                             f"n_modes), got {shapes.shape}")
        self._check_rails()
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                if f.name not in _NOT_TIME_AXIS and value.shape[0] != n_t:
                    raise InputError(f"SimulationResult.{f.name}: axis 0 has length "
                                     f"{value.shape[0]}, time has {n_t}")
                value.setflags(write=False)
        n_modes = self.mode_frequency_hz.shape
        if (self.mode_frequency_hz.ndim != 1 or self.mode_damping_ratio.shape != n_modes
                or len(self.mode_class) not in (0, n_modes[0])):
            raise InputError(f"SimulationResult.mode_frequency_hz, mode_damping_ratio, "
                             f"mode_class: need one value per mode, got shapes {n_modes}, "
                             f"{self.mode_damping_ratio.shape} and {len(self.mode_class)} "
                             f"classes")
        object.__setattr__(self, "bridge_point_names", tuple(self.bridge_point_names))
        object.__setattr__(self, "mode_class", tuple(str(c) for c in self.mode_class))
        object.__setattr__(self, "bridge_span", float(self.bridge_span))

    def _check_rails(self) -> None:
        """Rail fields as float arrays: all empty, or (2, n) and (2, n, n_modes)."""
        rails = {name: np.asarray(getattr(self, name), dtype=float) for name in RAIL_FIELDS}
        if all(a.size == 0 for a in rails.values()):
            rails = {name: np.zeros((0,) * (2 if name == "rail_x" else 3))
                     for name in RAIL_FIELDS}
        else:
            n_samples = rails["rail_x"].shape[-1] if rails["rail_x"].ndim == 2 else -1
            n_modes = np.asarray(self.modal_displacement).shape[1]
            for name, value in rails.items():
                need = (2, n_samples) if name == "rail_x" else (2, n_samples, n_modes)
                if value.shape != need or n_samples < 0:
                    raise InputError(f"SimulationResult.{name}: need shape (2, n_samples"
                                     f"{')' if name == 'rail_x' else ', n_modes)'} like the "
                                     f"other rail fields, got {value.shape}")
        for name, value in rails.items():
            object.__setattr__(self, name, value)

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

    def member(self, name: str) -> np.ndarray:
        """The history of the named member output [N or N m] (:attr:`member_force`)."""
        try:
            k = self.member_force_names.index(name)
        except ValueError:
            raise InputError(f"member output {name!r} not in the result; have "
                             f"{list(self.member_force_names)}") from None
        return self.member_force[:, k]
