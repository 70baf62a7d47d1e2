"""`VBIProblem`: everything both VBI solvers need, validated once at construction.

A problem is a pure description: physics and the time step, no solver state and no
numerical knobs (those are solver options, :func:`vbi_exudyn.solvers.solve`). Every
solver consumes the same object, so a cross-check compares solvers, never inputs. The
train enters through its vehicle models (:attr:`VBIProblem.vehicle_models`) and the
contacts through one :class:`~vbi_exudyn.track.layout.ContactLayout`
(:meth:`VBIProblem.contact_layout`).

Kinematics and conventions (DESIGN.md)
--------------------------------------
* The train runs in +X at constant ``speed`` v. At t = 0 the FIRST axle (or contact point)
  stands ``run_in`` metres before the bridge start ``track.x_start``; axle k of vehicle j is
  at ``x_jk(t) = track.x_start − run_in − axle_offsets[j, k] + v t``.
* Off the bridge (x < x_start or x > x_end) the rails are rigid ground: only the
  irregularity moves the wheels. On the bridge the rail displacement is the modal rail row
  times the modal coordinates q: ``w_rail(x) = table.evaluate(x).vertical @ q``.
* Rigid contact of a 31-DOF wheelset (two normal, one lateral constraint):
  ``z_w + b0 φ_w = w_left(x) + r_v(x) + r_c(x)/2``,
  ``z_w − b0 φ_w = w_right(x) + r_v(x) − r_c(x)/2``,
  ``y_w + r0 φ_w = ½ (v_left(x) + v_right(x)) + r_a(x)`` (the contact point a rolling
  radius r0 below the wheelset centre: the lateral force acts at the rail head),
  the left rail being the +y rail. A sprung-mass vehicle has one vertical contact on the
  left rail line (for a beam bridge both "rails" are the beam line). A moving force has no
  DOF: it pushes the left rail line down with its load.
* Deck ends: the rail on an elastic foundation (``rail_foundation``, the default): the
  rail is a beam on pads, sleepers and ballast that bends over the deck joint from the
  abutment onto the deck, so the rail line a wheel follows is the convolution of the
  deck's rail line (zero on the abutments) with the foundation's Green's function
  (:class:`bridge_fem.track.RailFoundation`, derivation there). The rows then extend
  :attr:`~bridge_fem.track.RailFoundation.reach` beyond each deck end: a wheel on the
  abutment that close to the joint already rides on a rail lifted or lowered by the deck
  (the contact is coupled to the bridge; ``on_bridge`` of a result still means "on the
  deck"). Remaining wheel-load transients are those of the joint itself: a deck end
  displaced by δ and rotated by θ gives the rail curvature ≈ 0.32 β² δ + β θ / 2 (class
  docstring), i.e. ΔP ≈ m_wheelset v² (0.32 β² δ + β θ / 2).
* Rail transition at the bridge ends (the older model, ``rail_transition_length`` L_t > 0,
  ``rail_foundation=None``): the
  modal rail rows are multiplied by a C2 window ``s(x)`` that rises from 0 at each bridge
  end to 1 at the distance L_t inside the bridge (``s = ξ³(10 − 15ξ + 6ξ²)``, ξ = distance
  from the nearer end / L_t, clipped to [0, 1]): ``w_rail(x) = s(x) table.evaluate(x) @ q``
  and the derivatives follow by the product rule (:meth:`VBIProblem.rail_rows`). It models
  the continuity of the rails over the deck joint (the rail bridges from the abutment onto
  the deck): without it a deck whose rail nodes at the ends are not supported (the arch's
  end crossbeam) makes the rail height jump where a wheel enters or leaves the bridge, and
  the slope jumps on any deflected span, which a rigid contact can only follow with an
  impulse. A window of 3 m (the default before the foundation model) lets the wheels of a
  smooth-track ten-vehicle run feel −7 % / +9 % of their static load at the deck exit:
  it pulls the rail to zero at the joint, so the rail drops by the deck deflection at
  L_t inside the deck within L_t, where the real rail follows the deck up to the joint.
  Both models off (0 and None) keep the raw rows.
* Vehicle DOFs are measured from the reference configuration (springs unstressed, rails
  level and undeformed); gravity acts as a load ``−m g`` on every z DOF.
* The run ends when the last axle leaves the bridge, plus ``tail_time``.

Size and accuracy guards (checked at construction, before a solver allocates anything)
------------------------------------------------------------------------------------
* Size (:mod:`vbi_exudyn._util.budget`): at most :data:`~vbi_exudyn._util.budget.MAX_STEPS`
  time steps, :data:`~vbi_exudyn._util.budget.MAX_VEHICLES` vehicles, and a result
  (steps × outputs, :func:`result_bytes`) that fits the memory a run may use.
* Speed: at most :data:`MAX_SPEED_M_S` (1000 km/h; the rail speed record is 574.8 km/h).
* Time step against the modes of the bridge basis (:func:`check_accuracy`): refused when
  dt > 1/(2 f_1), the LOWEST mode (fewer than two steps per period of the fundamental:
  no mode of the bridge is represented dynamically, the step aliases every one), warned
  when dt > 1/(10 f_max), the HIGHEST mode. Why 10: the trapezoidal rule (Newmark average
  acceleration, the condensed solver) and generalized-α (Exudyn; second order, the same
  leading term) lengthen the period of a mode by ΔT/T ≈ (ω dt)²/12 (Hilber & Hughes
  1978; Chung & Hulbert 1993, "period error"): (2π/10)²/12 = 3.3 % at 10 steps per
  period, 82 % at 2. A mode above 1/(2 dt) is not refused: both schemes are
  unconditionally stable and give such a stiff mode its quasi-static response (what a
  crawling run needs), with ρ∞ < 1 damping its dynamics numerically; the warning says so.
* Time step against the shortest irregularity wavelength λ_min at the train speed v (the
  excitation frequency v/λ_min; :attr:`TrackIrregularity.shortest_wavelength_m`, a
  generated profile): samples per wavelength λ_min/(v dt) below 2 are refused (the
  excitation itself aliases: the run does not see the irregularity it was given), below
  10 warned (the same period error of the excitation). A measured (CSV) profile has no
  known wavelength content and is not checked.
"""
from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from bridge_fem.elements.beam import beam_local_axes
from bridge_fem.errors import FEModelError
from bridge_fem.member_forces import section_functionals
from bridge_fem.modal import STATIC_CORRECTION_CLASS, ModalBridge
from bridge_fem.modal_file import ModalModelFile, fields_equal
from bridge_fem.modal_import import rail_table_from_shapes, track_pairs
from bridge_fem.model import FEModel
from bridge_fem.track import ModalRailRows, ModalRailTable, RailFoundation, RailLine, rail_lines
from vbi_exudyn._util.budget import MAX_STEPS, MAX_VEHICLES, check_budget, check_count
from vbi_exudyn._util.checks import check_number
from vbi_exudyn.errors import InputError
from vbi_exudyn.io.cache import cached_foundation_table
from vbi_exudyn.track.irregularity import TrackIrregularity, no_irregularity
from vbi_exudyn.track.layout import ContactLayout, windowed_rows
from vbi_exudyn.vehicles.dofs import GRAVITY
from vbi_exudyn.vehicles.models import VehicleModel, check_models
from vbi_exudyn.vehicles.trains import AnyTrain, AxleLoads, SprungMassTrain, Train

__all__ = ["VBIProblem", "BridgeTrack", "BridgePoint", "MemberOutput", "RailSegment",
           "member_output", "ExternalLoads",
           "AnyTrain",
           "SprungMassTrain", "arch_problem", "beam_problem", "modal_file_problem",
           "BRIDGE_DOFS",
           "MAX_SPEED_M_S", "result_bytes", "check_accuracy", "STEPS_PER_PERIOD_REFUSE",
           "STEPS_PER_PERIOD_WARN", "arch_rails", "beam_rail"]

#: Local DOF order of a bridge node (6 per node).
BRIDGE_DOFS = ("ux", "uy", "uz", "rx", "ry", "rz")
#: Highest train speed [m/s] (1000 km/h; the rail speed record is 574.8 km/h, TGV 2007).
MAX_SPEED_M_S = 1000.0 / 3.6
#: Accuracy rule (module docstring): fewer steps per period of the highest mode or of the
#: shortest irregularity wavelength than this is refused (Nyquist) ...
STEPS_PER_PERIOD_REFUSE = 2.0
#: ... and fewer than this is warned (period error (2π/n)²/12 > 3 %).
STEPS_PER_PERIOD_WARN = 10.0


def result_bytes(n_steps: float, n_modes: int, n_points: int, n_vehicles: int,
                 n_dof: int, n_axles: int) -> float:
    """Estimated memory of a run's time histories [bytes]: float64 arrays of n_steps + 1
    rows (modal q, q̇, q̈; bridge points; vehicle DOFs and accelerations; car-body points;
    P, Q, contact x, on_bridge; drift), twice (the solver's records and the result)."""
    per_step = (3 * n_modes + 2 * n_points + 2 * n_vehicles * n_dof + 6 * n_vehicles
                + 6 * n_vehicles * n_axles + 2)
    return 2.0 * 8.0 * (float(n_steps) + 1.0) * per_step


def check_accuracy(dt: float, f_min_hz: float | None, f_max_hz: float | None, speed: float,
                   shortest_wavelength_m: float | None, where: str = "dt",
                   wavelength_hint: str = "") -> None:
    """The time-step accuracy rules of the module docstring.

    Parameters
    ----------
    dt : float
        Time step [s].
    f_min_hz, f_max_hz : float or None
        Lowest and highest natural frequency of the basis [Hz].
    speed : float
        Train speed [m/s].
    shortest_wavelength_m : float or None
        Shortest irregularity wavelength [m] (None: no irregularity).
    where : str
        Start of the messages (the key of dt).
    wavelength_hint : str
        Where the wavelength comes from (named in the message).

    Raises
    ------
    InputError
        Fewer than :data:`STEPS_PER_PERIOD_REFUSE` steps per period (one line, numbers).

    Warns
    -----
    UserWarning
        Fewer than :data:`STEPS_PER_PERIOD_WARN` steps per period.
    """
    notes = []          # warnings, issued only once no rule refuses the step
    if f_min_hz is not None and f_min_hz > 0:
        steps = 1.0 / (f_min_hz * dt)
        if steps < STEPS_PER_PERIOD_REFUSE:
            raise InputError(f"{where}: {dt:g} s gives {steps:.3g} steps per period of the "
                             f"lowest bridge mode ({f_min_hz:.4g} Hz); need dt <= 1/(2 f_1) "
                             f"= {0.5 / f_min_hz:.3g} s (beyond the Nyquist frequency the "
                             "step aliases every mode of the bridge)")
    if f_max_hz is not None and f_max_hz > 0:
        steps = 1.0 / (f_max_hz * dt)
        if steps < STEPS_PER_PERIOD_WARN:
            error = (2 * np.pi / steps) ** 2 / 12.0
            what = (f"period error ~{error:.0%} (Newmark / generalized-α, (ω dt)²/12)"
                    if steps >= STEPS_PER_PERIOD_REFUSE else
                    "above the Nyquist frequency: only its quasi-static response is right")
            notes.append(f"{where}: {dt:g} s gives {steps:.3g} steps per period of the "
                         f"highest mode of the basis ({f_max_hz:.4g} Hz): {what}; dt <= "
                         f"1/(10 f_max) = {0.1 / f_max_hz:.3g} s is accurate to 3 %")
    if shortest_wavelength_m is not None and shortest_wavelength_m > 0:
        samples = shortest_wavelength_m / (speed * dt)
        text = (f"{where}: {dt:g} s gives {samples:.3g} samples per shortest irregularity "
                f"wavelength ({shortest_wavelength_m:g} m{wavelength_hint} at "
                f"{speed:.4g} m/s: {speed / shortest_wavelength_m:.4g} Hz)")
        if samples < STEPS_PER_PERIOD_REFUSE:
            raise InputError(f"{text}; need dt <= lambda_min/(2 v) = "
                             f"{shortest_wavelength_m / (2 * speed):.3g} s (aliasing)")
        if samples < STEPS_PER_PERIOD_WARN:
            notes.append(f"{text}: fewer than {STEPS_PER_PERIOD_WARN:g}; dt <= "
                         f"lambda_min/(10 v) = {shortest_wavelength_m / (10 * speed):.3g} s "
                         "is accurate to 3 %")
    for note in notes:
        warnings.warn(note, stacklevel=3)


@dataclass(frozen=True, eq=False)
class BridgeTrack:
    """The two rails of the loaded track on the bridge, with their modal tables.

    Attributes
    ----------
    left, right : RailLine
        The +y and −y rails (the same line twice for a beam bridge).
    left_table, right_table : ModalRailTable
        Modal rows of each rail (built from the problem's ModalBridge).
    """

    left: RailLine
    right: RailLine
    left_table: ModalRailTable
    right_table: ModalRailTable

    @classmethod
    def from_rails(cls, left: RailLine, right: RailLine,
                   bridge: ModalBridge) -> BridgeTrack:
        """Build the modal tables of both rails for ``bridge``."""
        return cls(left, right, ModalRailTable.from_modes(left, bridge),
                   ModalRailTable.from_modes(right, bridge))

    @property
    def x_start(self) -> float:
        """Bridge start along the track [m] (the rails' first node)."""
        return float(min(self.left.x_start, self.right.x_start))

    @property
    def x_end(self) -> float:
        """Bridge end along the track [m] (the rails' last node)."""
        return float(max(self.left.x_end, self.right.x_end))


@dataclass(frozen=True)
class BridgePoint:
    """A bridge output point: a node and a displacement component.

    Attributes
    ----------
    name : str
        Label, e.g. ``'midspan_uz'`` (the deck-centre midspan point every problem
        builder names so).
    node : int
        FE node index.
    dof : {'ux', 'uy', 'uz', 'rx', 'ry', 'rz'}
    """

    name: str
    node: int
    dof: str


@dataclass(frozen=True)
class RailSegment:
    """A member output's element lies along a rail line: loads ON it add the clamped-beam
    section force (:func:`bridge_fem.member_forces.clamped_section_forces`), the element
    load term that nodal displacements cannot give.

    Attributes
    ----------
    x_i : float
        Track position of the element's end i [m].
    direction : float
        +1 when end j lies at larger x, −1 otherwise.
    length : float
        Element length [m].
    position : float
        Section position from end i [m].
    component : str
        The section-force component (:data:`bridge_fem.member_forces.SECTION_COMPONENTS`).
    axis : (float, float, float)
        Global components of the local axis the component's load acts along (local z for
        Vz and My, local y for Vy and Mz).
    left, right : bool
        The element is a segment of the left / right rail line.
    """

    x_i: float
    direction: float
    length: float
    position: float
    component: str
    axis: tuple[float, float, float]
    left: bool
    right: bool


@dataclass(frozen=True, eq=False)
class MemberOutput:
    """A section force of the bridge as an output: a linear functional of the nodal
    displacements, ``S(u) = weights · u[dofs]``
    (:func:`bridge_fem.member_forces.section_functionals`).

    Attributes
    ----------
    name : str
        Label, e.g. ``'girder_midspan_My'``.
    dofs : (12,) int array
        FE DOF indices (the element's two nodes).
    weights : (12,) array
        Weights per DOF [N/m, N/rad or N·m/m, N·m/rad].
    unit : {'N', 'N m'}
        Unit of the force: ``'N'`` for N, Vy, Vz; ``'N m'`` for T, My, Mz.
    segment : RailSegment or None
        Where the element lies along a rail line (its element-load term), else None.

    Build with :func:`member_output`.
    """

    name: str
    dofs: np.ndarray
    weights: np.ndarray
    unit: str
    segment: RailSegment | None = None

    def __post_init__(self) -> None:
        dofs = np.asarray(self.dofs, dtype=np.int64).ravel()
        weights = np.asarray(self.weights, dtype=float).ravel()
        if dofs.shape != weights.shape or dofs.size == 0:
            raise InputError(f"member_outputs: {self.name}: dofs and weights must be two "
                             f"equal non-empty vectors, got {dofs.shape} and "
                             f"{weights.shape}")
        if not np.all(np.isfinite(weights)):
            raise InputError(f"member_outputs: {self.name}: non-finite weights")
        object.__setattr__(self, "dofs", dofs)
        object.__setattr__(self, "weights", weights)


@dataclass(frozen=True)
class ExternalLoads:
    """Time-dependent external loads, applied identically by both solvers.

    Attributes
    ----------
    bridge_modal_force : callable or None
        ``f(t) -> (n_modes,)`` generalised (modal) force on the bridge [N m/√kg... i.e.
        Φᵀ F(t)]. Nodal loads F(t) enter through their modal projection.
    vehicle_force : callable or None
        ``f(t) -> (n_vehicles, n_dof_vehicle)`` generalised forces on the vehicle DOFs [N,
        N m] (e.g. wind on the car bodies), in addition to gravity.
    """

    bridge_modal_force: Callable[[float], np.ndarray] | None = None
    vehicle_force: Callable[[float], np.ndarray] | None = None


@dataclass(frozen=True, eq=False)
class VBIProblem:
    """A vehicle–bridge interaction problem (see the module docstring for kinematics).

    Parameters
    ----------
    bridge : ModalBridge
        The modal bridge (ω, Φ, ζ and truncation record).
    track : BridgeTrack
        Rails of the loaded track and their modal tables.
    train : Train, SprungMassTrain or AxleLoads
        31-DOF vehicles, benchmark sprung masses, or moving constant forces.
    speed : float
        Train speed v [m/s], > 0.
    dt : float
        Time step [s], > 0.
    run_in : float
        Distance of the FIRST axle (contact point) before the bridge start
        ``track.x_start`` at t = 0 [m], >= 0 (default 0); the axles behind it and any
        vehicle off the deck sit on rigid ground with the same irregularity. Not the
        scenario file's ``[run] approach_length``, which is measured from the LAST axle
        (``run_in = approach_length - train_length``; :mod:`vbi_exudyn.studies.build`).
    irregularity : TrackIrregularity
        Track irregularity (default: none). Must cover every contact position of the run.
    gravity : float
        [m/s²].
    tail_time : float
        Free vibration after the last axle leaves the bridge [s].
    bridge_points : tuple of BridgePoint
        Output points (displacement and acceleration histories).
    member_outputs : tuple of MemberOutput
        Section forces to record (histories in ``SimulationResult.member_force``); they
        need ``fe_model`` (their DOFs are its DOFs).
    member_static_correction : bool
        Add the static correction of the truncated modes to the member forces of a modal
        solver (:func:`vbi_exudyn.solvers.common.member_force_terms`; default True).
    external_loads : ExternalLoads
    fe_model : FEModel or None
        The full FE model behind ``bridge`` (for full-FE verification runs).
    scenario_text, seed : str, int or None
        Provenance recorded in results.
    rail_foundation : bridge_fem.track.RailFoundation or None
        The rail on its elastic foundation over the deck joints (module docstring; default
        ``RailFoundation()``: UIC 60 on 100 MN/m², as in a scenario file); None: raw rows
        or the transition window.
    rail_transition_length : float
        Length L_t [m] of the C2 rail transition window at each bridge end (module
        docstring), >= 0, at most half the bridge length; 0 = none (default). Only with
        ``rail_foundation=None``.

    Numerical settings (time-integration parameters, tolerances) are not part of the
    problem: they are options of the solver (:func:`vbi_exudyn.solvers.solve`).
    """

    bridge: ModalBridge
    track: BridgeTrack
    train: AnyTrain
    speed: float
    dt: float
    run_in: float = 0.0
    irregularity: TrackIrregularity = field(default_factory=no_irregularity)
    gravity: float = GRAVITY
    tail_time: float = 0.0
    bridge_points: tuple[BridgePoint, ...] = ()
    member_outputs: tuple[MemberOutput, ...] = ()
    member_static_correction: bool = True
    external_loads: ExternalLoads = field(default_factory=ExternalLoads)
    fe_model: FEModel | None = None
    scenario_text: str = ""
    seed: int | None = None
    rail_foundation: RailFoundation | None = RailFoundation()
    rail_transition_length: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.bridge, ModalBridge):
            raise InputError("bridge: must be a ModalBridge")
        if not isinstance(self.track, BridgeTrack):
            raise InputError("track: must be a BridgeTrack")
        if not isinstance(self.train, (Train, SprungMassTrain, AxleLoads)):
            raise InputError("train: must be a Train, SprungMassTrain or AxleLoads")
        for table in (self.track.left_table, self.track.right_table):
            if table.coefficients.shape[-1] != 2 * self.bridge.n_modes:
                raise InputError("track: modal tables were built for a different number of "
                                 "modes than bridge")
        for name, rule in (("speed", "positive"), ("dt", "positive"), ("run_in", "nonnegative"),
                           ("gravity", "positive"), ("tail_time", "nonnegative"),
                           ("rail_transition_length", "nonnegative")):
            object.__setattr__(self, name, check_number(getattr(self, name), rule, name))
        object.__setattr__(self, "bridge_points", tuple(self.bridge_points))
        check_models(self.vehicle_models)
        if not isinstance(self.rail_foundation, (RailFoundation, type(None))):
            raise InputError("rail_foundation: must be a bridge_fem.track.RailFoundation "
                             "or None")
        if self.rail_foundation is not None and self.rail_transition_length > 0.0:
            raise InputError("rail_transition_length: a transition window and "
                             "rail_foundation are two deck-end models; give one (set "
                             "rail_foundation=None for the window)")
        if 2.0 * self.rail_transition_length > self.track.x_end - self.track.x_start:
            raise InputError(f"rail_transition_length: {self.rail_transition_length} m is "
                             f"more than half the bridge length")
        if self.speed > MAX_SPEED_M_S:
            raise InputError(f"speed: {self.speed:.4g} m/s ({3.6 * self.speed:.4g} km/h) is "
                             f"above {MAX_SPEED_M_S:.4g} m/s (1000 km/h; the rail speed "
                             "record is 574.8 km/h)")
        check_count("vehicles", self.n_vehicles, MAX_VEHICLES, "train",
                    "the longest trainsets have 32 vehicles")
        duration = self.duration
        if duration < 10 * self.dt:
            raise InputError(f"dt: {self.dt:g} s is too coarse for a {duration:.3g} s run "
                             f"(run-in, crossing and tail at {self.speed:.4g} m/s; need at "
                             "least 10 steps)")
        n_steps = duration / self.dt
        if not n_steps <= MAX_STEPS:
            raise InputError(f"dt: {self.dt:g} s over a {duration:.4g} s run (run-in, "
                             f"crossing and tail at {self.speed:.4g} m/s) is {n_steps:.4g} "
                             f"time steps, more than the bound {MAX_STEPS} "
                             "(vbi_exudyn._util.budget.MAX_STEPS)")
        n_dof = max((m.n_dof for m in self.vehicle_models), default=0)
        n_outputs = len(self.bridge_points) + len(self.member_outputs)
        check_budget(f"the time histories ({n_steps:.4g} steps)",
                     result_bytes(n_steps, self.bridge.n_modes, n_outputs,
                                  self.n_vehicles, n_dof, self.axle_offsets.shape[1]),
                     f"dt: {self.dt:g} s")
        # the natural modes only: static-correction coordinates (bridge_fem.ritz) carry a
        # quasi-static response, their pseudo-frequencies are no periods to resolve
        frequencies = np.asarray(self.bridge.frequencies_hz, dtype=float)
        classes = np.asarray(self.bridge.mode_class)
        if classes.shape == frequencies.shape:
            frequencies = frequencies[classes != STATIC_CORRECTION_CLASS]
        check_accuracy(self.dt, float(frequencies.min()) if frequencies.size else None,
                       float(frequencies.max()) if frequencies.size else None,
                       self.speed, self.irregularity.shortest_wavelength_m)
        n_dof = self.bridge.phi.shape[0]
        for p in self.bridge_points:
            if not isinstance(p, BridgePoint):
                raise InputError("bridge_points: items must be BridgePoint")
            if not 0 <= p.node < n_dof // 6:
                raise InputError(f"bridge_points: {p.name}: node {p.node} is not in the model")
        object.__setattr__(self, "member_outputs", tuple(self.member_outputs))
        if self.member_outputs and self.fe_model is None:
            raise InputError("member_outputs: need the FE model (fe_model) the section "
                             "forces are defined on")
        for m in self.member_outputs:
            if not isinstance(m, MemberOutput):
                raise InputError("member_outputs: items must be MemberOutput")
            if m.dofs.min() < 0 or m.dofs.max() >= n_dof:
                raise InputError(f"member_outputs: {m.name}: a DOF is not in the model")
        names = [p.name for p in self.bridge_points] + [m.name for m in self.member_outputs]
        if len(set(names)) != len(names):
            twice = sorted({n for n in names if names.count(n) > 1})
            raise InputError(f"bridge_points, member_outputs: names must be unique, "
                             f"{twice[0]!r} is given twice")
        x_lo, x_hi = self.contact_x_range
        lo, hi = self.irregularity.x_range_m or (-np.inf, np.inf)
        if x_lo < lo or x_hi > hi:
            raise InputError(f"irregularity: covers x = {lo:.1f}..{hi:.1f} m but the contacts "
                             f"travel x = {x_lo:.1f}..{x_hi:.1f} m")

    # ----------------------------------------------------------------- geometry
    @cached_property
    def vehicle_models(self) -> tuple[VehicleModel, ...]:
        """One :class:`~vbi_exudyn.vehicles.models.VehicleModel` per vehicle (per axle for
        moving forces), front to rear."""
        models: tuple[VehicleModel, ...] = tuple(self.train.vehicle_models())
        return models

    @property
    def axle_offsets(self) -> np.ndarray:
        """Contact points behind the first one [m], shape (n_vehicles, n_axles).

        Moving forces are one 'vehicle' per axle: shape (n_axles, 1).
        """
        offsets = np.asarray(self.train.axle_offsets, dtype=float)
        return np.asarray(offsets - offsets.min())

    @property
    def n_vehicles(self) -> int:
        return int(self.axle_offsets.shape[0])

    def contact_x(self, t: float | np.ndarray) -> np.ndarray:
        """Positions of every contact point at time(s) t [m], shape t.shape + (n_veh, n_ax)."""
        t = np.asarray(t, dtype=float)
        x_first = self.track.x_start - self.run_in + self.speed * t
        return np.asarray(x_first[..., None, None] - self.axle_offsets)

    @property
    def train_length(self) -> float:
        """First to last contact point [m]."""
        return float(self.axle_offsets.max())

    @property
    def duration(self) -> float:
        """Until the last contact point leaves the bridge, plus the tail [s]."""
        distance = self.run_in + (self.track.x_end - self.track.x_start) + self.train_length
        return distance / self.speed + self.tail_time

    @property
    def n_steps(self) -> int:
        return int(np.ceil(self.duration / self.dt - 1e-9))

    @property
    def times(self) -> np.ndarray:
        """Output times 0, dt, ..., n_steps dt [s]."""
        return self.dt * np.arange(self.n_steps + 1)

    @property
    def contact_x_range(self) -> tuple[float, float]:
        """Smallest and largest contact position over the run [m]."""
        x0 = self.contact_x(0.0)
        x1 = self.contact_x(self.n_steps * self.dt)
        return float(x0.min()), float(x1.max())

    def rail_window(self, x: float | np.ndarray) -> np.ndarray:
        """Rail transition window s(x) and its x-derivatives (module docstring).

        Parameters
        ----------
        x : (n_x,) array_like
            Positions along the track [m].

        Returns
        -------
        (3, n_x) array
            s [-], s' [1/m], s'' [1/m²]; (1, 0, 0) everywhere when
            ``rail_transition_length`` is 0 (off the bridge the rows are zero anyway).
        """
        x = np.atleast_1d(np.asarray(x, dtype=float))
        out = np.zeros((3, x.size))
        length = self.rail_transition_length
        if length == 0.0:
            out[0] = 1.0
            return out
        d_start = x - self.track.x_start
        d_end = self.track.x_end - x
        near_start = d_start <= d_end
        dist = np.where(near_start, d_start, d_end)
        sign = np.where(near_start, 1.0, -1.0)            # d(dist)/dx
        xi = np.clip(dist / length, 0.0, 1.0)
        inside = (dist > 0.0) & (dist < length)
        out[0] = xi ** 3 * (10.0 + xi * (6.0 * xi - 15.0))
        out[1] = np.where(inside, sign * 30.0 * (xi * (1.0 - xi)) ** 2 / length, 0.0)
        out[2] = np.where(inside, 60.0 * xi * (1.0 - xi) * (1.0 - 2.0 * xi) / length ** 2,
                          0.0)
        return out

    def rail_rows(self, x: float | np.ndarray,
                  side: str = "right") -> tuple[ModalRailRows, ModalRailRows]:
        """Modal rail rows of both rails at positions x, with the rail transition applied.

        Equal to ``track.left_table.evaluate(x, side)`` (and right) when
        ``rail_transition_length`` is 0; otherwise each row f becomes s f, its slope
        s' f + s f', its curvature s'' f + 2 s' f' + s f''
        (:func:`vbi_exudyn.track.layout.windowed_rows`).

        Parameters
        ----------
        x : (n_x,) array_like
            Contact positions [m].
        side : {'right', 'left'}
            See :meth:`bridge_fem.track.RailLine.locate`.

        Returns
        -------
        left, right : bridge_fem.track.ModalRailRows
        """
        x = np.atleast_1d(np.asarray(x, dtype=float))
        window = self.rail_window(x) if self.rail_transition_length > 0.0 else None
        out = []
        for table in self.rail_tables():
            on, rows = table.stacked(x, side)
            if window is not None:
                rows = windowed_rows(rows.transpose(1, 0, 2), window).transpose(1, 0, 2)
            m = table.n_modes
            out.append(ModalRailRows(x, on, rows[:, 0, :m], rows[:, 1, :m], rows[:, 2, :m],
                                     rows[:, 0, m:], rows[:, 1, m:], rows[:, 2, m:]))
        return out[0], out[1]

    @cached_property
    def _modal_rail_tables(self) -> tuple[ModalRailTable, ModalRailTable]:
        return self._through_foundation(self.track.left_table, self.track.right_table,
                                        cached=True)

    def _through_foundation(self, left: ModalRailTable, right: ModalRailTable,
                            cached: bool = False) -> tuple[ModalRailTable, ModalRailTable]:
        """Both rail tables seen through :attr:`rail_foundation` (one convolution when
        both rails are one line, e.g. a beam bridge); ``cached``: through the on-disk
        cache (:func:`vbi_exudyn.io.cache.cached_foundation_table`; the modal tables of
        ``track``, not the large full-FE tables of a solver)."""
        if self.rail_foundation is None:
            return left, right
        foundation = self.rail_foundation

        def through(table: ModalRailTable) -> ModalRailTable:
            if cached:
                return cached_foundation_table(table, foundation)
            return table.on_foundation(foundation)

        on_left = through(left)
        same = right is left or right.rail is left.rail
        return on_left, (on_left if same else through(right))

    def rail_tables(self, left_table: ModalRailTable | None = None,
                    right_table: ModalRailTable | None = None
                    ) -> tuple[ModalRailTable, ModalRailTable]:
        """The rail tables the wheels ride on: the deck's (``track``'s modal tables, or the
        given ones of a full-FE solver) seen through :attr:`rail_foundation` if set."""
        if left_table is None and right_table is None:
            return self._modal_rail_tables
        return self._through_foundation(left_table or self.track.left_table,
                                        right_table or self.track.right_table)

    def on_deck(self, x: np.ndarray) -> np.ndarray:
        """Positions on the deck, ``track.x_start <= x <= track.x_end`` (a result's
        ``on_bridge``)."""
        return (x >= self.track.x_start) & (x <= self.track.x_end)

    def contact_layout(self, left_table: ModalRailTable | None = None,
                       right_table: ModalRailTable | None = None) -> ContactLayout:
        """The contact rows of the train (:class:`~vbi_exudyn.track.layout.ContactLayout`),
        with rail rows in the modal basis of ``track`` or, for a full-FE solver, in the
        basis of the given rail tables (both through :meth:`rail_tables`). Contacts are
        coupled to the bridge wherever the tables reach (beyond the deck ends with a
        rail foundation)."""
        left, right = self.rail_tables(left_table, right_table)
        window = self.rail_window if self.rail_transition_length > 0.0 else None
        x_first = self.track.x_start - self.run_in

        def irregularity(x: np.ndarray) -> np.ndarray:
            return self.irregularity.evaluate(x).derivatives

        return ContactLayout(
            self.vehicle_models[0].contact, self.n_vehicles, self.axle_offsets,
            lambda t: x_first + self.speed * t, self.speed, left, right,
            (min(left.x[0], right.x[0]), max(left.x[-1], right.x[-1])), window,
            irregularity)

    def static_wheel_loads(self) -> np.ndarray:
        """Static normal force of every wheel on rigid level rails [N], shape
        (n_vehicles, n_axles, 2) (left, right; a single contact point repeats its force)."""
        return np.array([m.static_wheel_loads(self.gravity) for m in self.vehicle_models])


def member_output(problem: VBIProblem, name: str, group: str, element: int, xi: float,
                  component: str) -> MemberOutput:
    """The section force ``component`` of element ``element`` of ``group`` at ``xi`` (0 at
    end i, 1 at end j) of the problem's FE model, as a :class:`MemberOutput` named
    ``name``, with its :class:`RailSegment` when the element joins two consecutive nodes
    of a rail line of ``problem.track``.

    Raises
    ------
    InputError
        No FE model, or what :func:`bridge_fem.member_forces.section_functionals` refuses.
    """
    model = problem.fe_model
    if model is None:
        raise InputError(f"member output {name}: the problem has no FE model")
    try:
        rows = section_functionals(model, group, [element], xi, [component])
    except FEModelError as exc:
        raise InputError(f"member output {name}: {exc}") from None
    unit = "N m" if component in ("T", "My", "Mz") else "N"
    found = next(g for g in model.groups if g.name == group)
    segment = None
    if found.kind == "beam" and component in ("Vy", "Vz", "My", "Mz"):
        node_i, node_j = (int(n) for n in found.connectivity[element])
        on = [_joins(rail, node_i, node_j) for rail in (problem.track.left,
                                                         problem.track.right)]
        if any(on):
            ends = model.nodes[[node_i, node_j]]
            assert found.ref_vector is not None  # add_beams always sets it
            axes = beam_local_axes(ends[None], found.ref_vector[element][None])[0]
            axis = axes[2] if component in ("Vz", "My") else axes[1]
            length = float(np.linalg.norm(ends[1] - ends[0]))
            segment = RailSegment(
                float(ends[0, 0]), 1.0 if ends[1, 0] > ends[0, 0] else -1.0, length,
                float(xi) * length, component,
                (float(axis[0]), float(axis[1]), float(axis[2])), on[0], on[1])
    return MemberOutput(name, rows.dofs[0], rows.weights[0], unit, segment)


def _joins(rail: RailLine, node_i: int, node_j: int) -> bool:
    """True when nodes i and j are consecutive nodes of ``rail``."""
    where = {int(n): k for k, n in enumerate(rail.nodes)}
    return node_i in where and node_j in where and abs(where[node_i] - where[node_j]) == 1


def arch_problem(bridge: Any, modal: ModalBridge, train: AnyTrain, speed: float, dt: float,
                 track: int = 0, **options: Any) -> VBIProblem:
    """A problem on the arch bridge (:class:`bridge_fem.arch.ArchBridge`), loaded track
    ``track``, with the default output points.

    Output points (``bridge_points``, unless given): ``midspan_uz`` / ``midspan_uy`` at
    the deck centre at midspan (the same names as a beam's midspan,
    :func:`beam_problem`), and ``midspan_left_rail_uz`` / ``_uy`` and
    ``midspan_right_rail_uz`` / ``_uy`` at the midspan node under each rail of the loaded
    track. (Results written before this naming call the deck-centre point
    ``midspan_centre_uz`` / ``_uy``; :func:`vbi_exudyn.results.points.midspan_point`
    finds either.)

    Parameters
    ----------
    bridge : bridge_fem.arch.ArchBridge
        The FE arch (:func:`bridge_fem.arch.build_arch_bridge`).
    modal : ModalBridge
        Its modes (e.g. :func:`vbi_exudyn.io.cache.cached_modal_analysis`).
    train : Train, SprungMassTrain or AxleLoads
        The train.
    speed : float
        Train speed [m/s], > 0.
    dt : float
        Time step [s], > 0.
    track : int
        Index of the loaded track (0 = the first of ``bridge.rail_y``).
    **options
        Passed to :class:`VBIProblem`, e.g. ``run_in``: the distance of the FIRST axle
        before the bridge start at t = 0 [m] (default 0: the first axle at the deck
        joint), ``irregularity``, ``tail_time``, ``rail_foundation``. A scenario file's
        ``[run] approach_length`` is a different length: the rigid approach on which the
        WHOLE train stands at t = 0, i.e. ``run_in = approach_length - train length``
        (:mod:`vbi_exudyn.studies.build`). The other defaults are those of a scenario
        file (:mod:`vbi_exudyn.defaults`).

    Returns
    -------
    VBIProblem
    """
    left, right = arch_rails(bridge, track)
    mid_left, mid_right = bridge.midspan_rail_nodes(track)
    points = tuple(BridgePoint(f"{where}_{dof}", node, dof)
                   for where, node in (("midspan", bridge.midspan_node),
                                       ("midspan_left_rail", mid_left),
                                       ("midspan_right_rail", mid_right))
                   for dof in ("uz", "uy"))
    options.setdefault("bridge_points", points)
    options.setdefault("fe_model", bridge.model)
    return VBIProblem(bridge=modal, track=BridgeTrack.from_rails(left, right, modal),
                      train=train, speed=speed, dt=dt, **options)


def arch_rails(bridge: Any, track: int = 0) -> tuple[RailLine, RailLine]:
    """The left and right rail lines of track ``track`` of an arch
    (:class:`bridge_fem.arch.ArchBridge`), over its deck nodes (the rails of
    :func:`arch_problem`)."""
    if not 0 <= track < len(bridge.rail_y):
        raise InputError(f"track: must be in 0..{len(bridge.rail_y) - 1}, got {track!r}")
    y_left, y_right = bridge.rail_y[track]
    left, right = rail_lines(bridge.model, [(y_left, 0.0), (y_right, 0.0)],
                             nodes=bridge.deck_nodes.ravel(), names=("left", "right"))
    return left, right


def beam_rail(beam: Any) -> RailLine:
    """The rail line of a beam bridge (:class:`bridge_fem.simple.BeamBridge`): the beam's
    deck line, both rails of :func:`beam_problem`."""
    return RailLine.from_nodes(beam.model, beam.deck_nodes, name="beam")


def beam_problem(beam: Any, modal: ModalBridge, train: AnyTrain, speed: float, dt: float,
                 **options: Any) -> VBIProblem:
    """A problem on a beam bridge (:class:`bridge_fem.simple.BeamBridge`): both rails are
    the beam line.

    Output points (``bridge_points``, unless given): ``midspan_uz`` and ``midspan_uy`` at
    the deck node nearest the middle of the first span (the names of the arch's
    deck-centre midspan point, :func:`arch_problem`).

    Parameters
    ----------
    beam : bridge_fem.simple.BeamBridge
        The FE beam (:func:`bridge_fem.simple.simply_supported_beam`, a beam file).
    modal : ModalBridge
        Its modes.
    train : Train, SprungMassTrain or AxleLoads
        The train.
    speed : float
        Train speed [m/s], > 0.
    dt : float
        Time step [s], > 0.
    **options
        As for :func:`arch_problem`; ``run_in`` is the distance of the first axle before
        the bridge start at t = 0 [m] (default 0).

    Returns
    -------
    VBIProblem
    """
    line = beam_rail(beam)
    x = beam.model.nodes[beam.deck_nodes, 0]
    first_span_mid = 0.5 * (beam.support_x[0] + beam.support_x[1])
    mid = int(beam.deck_nodes[np.argmin(np.abs(x - first_span_mid))])
    options.setdefault("bridge_points", (BridgePoint("midspan_uz", mid, "uz"),
                                         BridgePoint("midspan_uy", mid, "uy")))
    options.setdefault("fe_model", beam.model)
    return VBIProblem(bridge=modal, track=BridgeTrack.from_rails(line, line, modal),
                      train=train, speed=speed, dt=dt, **options)


def modal_file_problem(model_file: ModalModelFile, modal: ModalBridge, train: AnyTrain,
                       speed: float, dt: float, track: int = 0,
                       **options: Any) -> VBIProblem:
    """A problem on an imported modal model (:mod:`bridge_fem.modal_import`): ``modal``
    built from ``model_file`` (mass-normalised and cut to the same modes) by
    :func:`~bridge_fem.modal_import.modal_bridge_from_file`; the rails of track ``track``
    (:func:`~bridge_fem.modal_import.track_pairs`: one rail line is both rails, else the
    rails in pairs (left, right) in file order) with tables from the sampled values and
    slopes; output points: the file's ``points`` (virtual node k = point k). A pair of
    identical rail lines (a beam's line given twice) shares one table, as a beam
    problem's one line does. There is no FE model (``fe_model`` None). ``options`` as
    for :func:`arch_problem`."""
    pairs = track_pairs(model_file)
    if not 0 <= track < len(pairs):
        raise InputError(f"track: must be in 0..{len(pairs) - 1} (the file's "
                         f"{len(model_file.rails)} rail line(s)), got {track!r}")
    left_name, right_name = pairs[track]
    left_shapes, right_shapes = model_file.rails[left_name], model_file.rails[right_name]
    left = rail_table_from_shapes(left_name, left_shapes)
    same = left_name == right_name or fields_equal(left_shapes, right_shapes)
    right = left if same else rail_table_from_shapes(right_name, right_shapes)
    points = model_file.points
    if points is not None:
        options.setdefault("bridge_points", tuple(
            BridgePoint(name, k, dof) for k, (name, dof) in enumerate(zip(points.names,
                                                                           points.dof))))
    return VBIProblem(bridge=modal, track=BridgeTrack(left.rail, right.rail, left, right),
                      train=train, speed=speed, dt=dt, **options)
