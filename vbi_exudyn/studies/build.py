"""A validated scenario (:class:`~vbi_exudyn.studies.schema.Scenario`) → its problem
(:class:`~vbi_exudyn.problem.VBIProblem`).

The bridge (arch or beam) with its modal basis (through the on-disk cache), the train, the
run-in on rigid ground, the irregularity with its run-in ramp and the wind loads
(:mod:`vbi_exudyn.studies.wind`). Input problems raise one-line InputErrors naming the
file and the table.

Damping: ``[bridge]`` damping keys → :class:`~bridge_fem.modal.BridgeDamping`
(:func:`bridge_damping`; the EN 1991-2 Table 6.6 span defaults to the deck length, the x
extent of the deck nodes: 140 m for the paper's arch, 25 m for the simple beam, the
total length for a beam file's beam).

Bridges: ``type = "arch"`` (:mod:`bridge_fem.arch`), ``"simple"`` (the Yang & Yau beam)
and ``"beam"`` (a beam file, :mod:`bridge_fem.beam_file`); a beam of either kind is a
:class:`~bridge_fem.simple.BeamBridge` and takes the same path (modal analysis,
:func:`~vbi_exudyn.problem.beam_problem`, deck ends, wind on the beam line).
``"modal"`` (an imported modal model file, :mod:`bridge_fem.modal_file`) has no FE
model: its modes are the file's, mass-normalised and cut by ``n_modes`` /
``modes_cutoff_hz`` like a modal analysis (:mod:`bridge_fem.modal_import`), damped by the
damping keys (the Table 6.6 span defaults to the rails' x extent) or, with
``damping = "file"``, by the file's ``damping_ratio``; the problem is
:func:`~vbi_exudyn.problem.modal_file_problem` (deck ends as for the other bridges).

Approach and run-in (two lengths, two names): at t = 0 the whole train stands on the rigid
approach, of length ``[run] approach_length`` (older spelling ``run_in``, the same length;
:mod:`~vbi_exudyn.studies.schema`), on flat rails: its LAST axle is ``approach_length``
before the bridge start. The problem's :attr:`~vbi_exudyn.problem.VBIProblem.run_in` is
the distance of the FIRST axle, ``approach_length - train length``. The default approach
is the train length + the irregularity ramp + 1 s of travel
(:data:`vbi_exudyn.defaults.SETTLE_TIME_S`; :func:`approach_length`); the irregularity
ramp starts at the first axle and must end before the bridge, so the approach is at least
the train length + the ramp length.

Sizes (:mod:`vbi_exudyn._util.budget`) are checked from the scenario BEFORE the eigen
solution and before anything proportional to the run is allocated: the step count and the
result memory (naming ``[run] dt``, ``speed_kmh``, ``approach_length`` or ``tail``, whichever makes
the run long), the irregularity table (``[irregularity] min_wavelength``), the mode shapes
(``[bridge] n_modes``). The mode selection must give the Rayleigh anchor modes
(``damping_modes``): too few modes below ``modes_cutoff_hz`` names ``modes_cutoff_hz``.
"""
from __future__ import annotations

import warnings
from dataclasses import replace
from typing import Any

import numpy as np

from bridge_fem.arch import build_arch_bridge, load_arch_parameters
from bridge_fem.beam_file import load_beam_bridge
from bridge_fem.errors import FEModelError
from bridge_fem.modal import BridgeDamping, ModalBridge, ModalDamping, RayleighDamping
from bridge_fem.modal_file import ModalModelFile, read_modal_file
from bridge_fem.modal_import import (
    FileDamping,
    modal_bridge_from_file,
    rail_extent,
    select_modes,
)
from bridge_fem.model import FEModel
from bridge_fem.simple import simply_supported_beam
from vbi_exudyn import defaults
from vbi_exudyn._util.budget import MAX_STEPS, check_budget, memory_limit_bytes
from vbi_exudyn.errors import InputError
from vbi_exudyn.io.cache import cached_modal_analysis, mode_class_options
from vbi_exudyn.problem import (
    AnyTrain,
    SprungMassTrain,
    VBIProblem,
    arch_problem,
    arch_rails,
    beam_problem,
    beam_rail,
    modal_file_problem,
    result_bytes,
)
from vbi_exudyn.studies.output_spec import locate_outputs, problem_outputs
from vbi_exudyn.studies.schema import Scenario
from vbi_exudyn.studies.wind import add_wind
from vbi_exudyn.track.irregularity import (
    TrackIrregularity,
    generate_irregularity,
    load_irregularity_csv,
    no_irregularity,
)
from vbi_exudyn.vehicles import SprungMassParameters, VehicleParameters, load_vehicle
from vbi_exudyn.vehicles.train_files import load_train_file
from vbi_exudyn.vehicles.trains import hslm_a, paper_train

__all__ = ["build_problem", "check_problem_size", "build_train", "build_bridge", "bridge_damping",
           "deck_length", "approach_length"]

#: irregularity generated beyond the last contact position [m]
_IRREGULARITY_MARGIN_M = 50.0
#: bytes per interval of an irregularity table (track.irregularity.generate_irregularity)
_IRREGULARITY_BYTES_PER_INTERVAL = 432
#: copies of the mode shapes held at once (eigen vectors, phi, rail tables and the cache)
_MODE_SHAPE_COPIES = 4


def build_train(scenario: Scenario) -> AnyTrain:
    """The train of a scenario's ``[train]`` table."""
    where = f"{scenario.where}: [train]"
    if scenario.train_kind == "hslm":
        return hslm_a(scenario.hslm)
    if scenario.train_kind == "axle_loads":  # moving forces of a train data file
        assert scenario.train is not None  # the schema requires it with "axle_loads"
        try:
            return load_train_file(scenario.train)
        except InputError as exc:  # changed since the scenario was read
            raise InputError(f"{where} train: {exc}") from None
    try:
        vehicle = load_vehicle(scenario.vehicle)
    except InputError as exc:
        raise InputError(f"{where} vehicle: {exc}") from None
    if scenario.train_kind == "paper":
        if not isinstance(vehicle, VehicleParameters):
            raise InputError(f"{where} vehicle: {scenario.vehicle!r} is not a 31-DOF vehicle")
        return paper_train(scenario.n_vehicles, vehicle)
    if not isinstance(vehicle, SprungMassParameters):
        raise InputError(f"{where} vehicle: {scenario.vehicle!r} is not a sprung-mass vehicle")
    return SprungMassTrain((vehicle,), (0.0,))


def _train_length(train: AnyTrain) -> float:
    """First to last contact point [m] (as :attr:`VBIProblem.train_length`)."""
    offsets = np.asarray(train.axle_offsets, dtype=float)
    return float(offsets.max() - offsets.min())


def build_bridge(scenario: Scenario) -> tuple[Any, dict[str, Any]]:
    """The FE bridge and the mode-classification arguments of its modal analysis
    (``type = "modal"`` has no FE bridge: an InputError; :func:`build_problem` reads its
    file instead)."""
    where = scenario.where
    if scenario.bridge_type == "modal":
        raise InputError(f"{where}: [bridge] type: 'modal' is an imported modal model, "
                         "without an FE bridge (its modes are those of [bridge] file)")
    if scenario.bridge_type == "simple":
        beam = simply_supported_beam()
        return beam, mode_class_options(beam)[1]
    if scenario.bridge_type == "beam":  # the file-defined beam runs as the simple one
        assert scenario.bridge_file is not None  # the schema requires it with "beam"
        try:
            beam = load_beam_bridge(scenario.bridge_file)
        except FEModelError as exc:  # changed since the scenario was read
            raise InputError(f"{where}: [bridge] file: {exc}") from None
        return beam, mode_class_options(beam)[1]
    try:
        bridge = build_arch_bridge(load_arch_parameters(scenario.bridge_parameters))
    except FEModelError as exc:
        raise InputError(f"{where}: [bridge] parameters: {exc}") from None
    if scenario.track >= len(bridge.rail_y):
        raise InputError(f"{where}: [bridge] track: the bridge has "
                         f"{len(bridge.rail_y)} track(s), got index {scenario.track}")
    return bridge, mode_class_options(bridge)[1]


def deck_length(model: FEModel, deck_nodes: np.ndarray) -> float:
    """Deck length [m]: the x extent of the nodes ``deck_nodes`` of ``model``."""
    deck_x = model.nodes[np.asarray(deck_nodes, dtype=np.int64).ravel(), 0]
    return float(np.ptp(deck_x))


def bridge_damping(scenario: Scenario, model: FEModel, deck_nodes: np.ndarray) -> BridgeDamping:
    """The scenario's damping model; the EN 1991-2 Table 6.6 span defaults to the deck
    length (:func:`deck_length`) [m]."""
    try:
        return scenario.damping.bridge_damping(deck_length(model, deck_nodes))
    except InputError as exc:
        raise InputError(f"{scenario.where}: {exc}") from None


def _irregularity(scenario: Scenario, problem: VBIProblem, approach: float
                  ) -> TrackIrregularity:
    """The irregularity over the whole run, with its ramp from the first axle at t = 0
    (``approach``: the approach length [m], module docstring)."""
    where = scenario.where
    x_start = problem.track.x_start - approach           # rear axle at t = 0
    ramp_start = problem.track.x_start - (approach - problem.train_length)  # first axle
    if scenario.spectrum == "none":
        return no_irregularity()
    if scenario.spectrum == "csv":
        assert scenario.irregularity_file is not None  # the schema requires it with "csv"
        irregularity = load_irregularity_csv(scenario.irregularity_file)
        assert irregularity.x_range_m is not None  # a measured profile has a range
        ramp_start = max(ramp_start, irregularity.x_range_m[0])
    else:
        assert scenario.seed is not None  # the schema requires it with a spectrum
        length = ((problem.track.x_end - x_start) + problem.train_length
                  + _IRREGULARITY_MARGIN_M + scenario.speed * scenario.tail)
        try:
            irregularity = generate_irregularity(
                scenario.spectrum, x_begin_m=x_start - 10.0, length_m=length + 20.0,
                seed=scenario.seed, min_wavelength_m=scenario.min_wavelength,
                max_wavelength_m=scenario.max_wavelength)
        except InputError as exc:
            raise InputError(f"{where}: [irregularity] {exc}") from None
    irregularity = irregularity.scaled(*scenario.irregularity_scales)
    return irregularity.with_run_in_ramp(ramp_start, scenario.ramp_length)


def _check_size(scenario: Scenario, train: AnyTrain, approach: float, bridge_length: float,
                n_dof: int) -> None:
    """The size checks of the module docstring, from the scenario alone (no allocation)."""
    where = scenario.where
    v, dt = scenario.speed, scenario.dt
    crossing = (approach + bridge_length) / v
    duration = crossing + scenario.tail
    n_steps = duration / dt
    offsets = np.atleast_2d(np.asarray(train.axle_offsets, dtype=float))
    n_vehicles, n_axles = offsets.shape
    n_modes = scenario.n_modes or 0
    n_added = scenario.static_correction           # more bridge coordinates
    size = result_bytes(n_steps, n_modes + n_added, 6, n_vehicles, 31, n_axles)
    limit_steps = n_steps > MAX_STEPS
    try:
        check_budget(f"the time histories ({n_steps:.4g} steps)", size, "")
        memory = ""
    except InputError as exc:
        memory = str(exc).lstrip(": ")
    if (memory and not limit_steps and n_added
            and result_bytes(n_steps, n_modes, 6, n_vehicles, 31, n_axles)
            <= memory_limit_bytes()):
        raise InputError(f"{where}: [bridge] static_correction: {n_added} vectors: {memory}")
    if limit_steps or memory:
        if scenario.tail > 0.5 * duration:
            key = "tail"
        elif approach / v > 0.5 * duration and approach > 1000.0:
            key = scenario.approach_key
        elif duration > 3600.0:  # the crossing alone is long: the speed is tiny
            key = "speed_kmh"
        else:
            key = "dt"
        what = (f"more than the bound {MAX_STEPS} (vbi_exudyn._util.budget.MAX_STEPS)"
                if limit_steps else memory)
        raise InputError(f"{where}: [run] {key}: dt = {dt:g} s over a {duration:.4g} s run "
                         f"({scenario.approach_key} {approach:.4g} m + "
                         f"{bridge_length:.4g} m bridge at "
                         f"{3.6 * v:.4g} km/h, tail {scenario.tail:g} s) is {n_steps:.4g} "
                         f"time steps: {what}")
    if scenario.spectrum not in ("none", "csv"):
        length = approach + bridge_length + 2 * 50.0 + v * scenario.tail
        n_intervals = length / (scenario.min_wavelength / 10.0)
        check_budget(f"the irregularity table ({n_intervals:.4g} samples over "
                     f"{length:.4g} m at 1/10 of the shortest wavelength)",
                     _IRREGULARITY_BYTES_PER_INTERVAL * n_intervals,
                     f"{where}: [irregularity] min_wavelength: {scenario.min_wavelength:g} m")
    if scenario.n_modes is not None:
        check_budget(f"the mode shapes ({scenario.n_modes} modes x {n_dof} DOFs)",
                     _MODE_SHAPE_COPIES * 8.0 * scenario.n_modes * n_dof,
                     f"{where}: [bridge] n_modes: {scenario.n_modes}")
    if scenario.static_correction:
        check_budget(f"the static-correction vectors ({scenario.static_correction} x "
                     f"{n_dof} DOFs)",
                     _MODE_SHAPE_COPIES * 8.0 * scenario.static_correction * n_dof,
                     f"{where}: [bridge] static_correction: {scenario.static_correction}")


def _anchor_modes(damping: BridgeDamping) -> int:
    """Modes the damping model needs in the basis (the higher Rayleigh anchor mode)."""
    if isinstance(damping, RayleighDamping):
        return max(damping.mode_a, damping.mode_b)
    return 1


def approach_length(scenario: Scenario, train: AnyTrain | None = None) -> float:
    """The scenario's approach length [m] (module docstring): ``[run] approach_length``,
    else the default, the train length + the irregularity ramp length + 1 s of travel.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    train : Train, SprungMassTrain or AxleLoads, optional
        Its train (default: built from the scenario, :func:`build_train`).

    Returns
    -------
    float
        The distance of the LAST axle before the bridge start at t = 0 [m]; the problem's
        ``run_in`` (the first axle's) is this minus the train length.
    """
    if scenario.approach_length is not None:
        return scenario.approach_length
    train = build_train(scenario) if train is None else train
    return (_train_length(train) + scenario.ramp_length
            + scenario.speed * defaults.SETTLE_TIME_S)


def _sized_inputs(scenario: Scenario) -> tuple[AnyTrain, float, Any, dict[str, Any]]:
    """Train, run-in [m], FE bridge and its mode-class arguments of a scenario, with the
    run-in and size checks done (nothing large allocated yet)."""
    where = scenario.where
    train = build_train(scenario)
    train_length = _train_length(train)
    need = train_length + scenario.ramp_length
    approach = approach_length(scenario, train)
    if approach < need:
        raise InputError(f"{where}: [run] {scenario.approach_key}: {approach:g} m is too "
                         f"short for this train "
                         f"({train_length:.1f} m) and the {scenario.ramp_length:g} m "
                         f"irregularity ramp; need >= {need:.1f} m")
    bridge, classes = _bridge(scenario)
    _check_size(scenario, train, approach, *_bridge_size(bridge, classes))
    return train, approach, bridge, classes


def _bridge(scenario: Scenario) -> tuple[Any, dict[str, Any]]:
    """:func:`build_bridge`, or the modal model file of ``type = "modal"`` (no classes)."""
    if scenario.bridge_type != "modal":
        return build_bridge(scenario)
    assert scenario.bridge_file is not None  # the schema requires it with "modal"
    try:
        return read_modal_file(scenario.bridge_file), {}
    except FEModelError as exc:  # changed since the scenario was read
        raise InputError(f"{scenario.where}: [bridge] file: {exc}") from None


def _bridge_size(bridge: Any, classes: dict[str, Any]) -> tuple[float, int]:
    """Deck length [m] and DOF count (rows of the mode shapes) of :func:`_bridge`'s."""
    if isinstance(bridge, ModalModelFile):
        rows = sum(r.n_x for r in bridge.rails.values())
        rows += 0 if bridge.points is None else len(bridge.points.names)
        return rail_extent(bridge), 6 * rows
    return deck_length(bridge.model, classes["deck_nodes"]), bridge.model.n_dof


def check_problem_size(scenario: Scenario) -> None:
    """The size checks :func:`build_problem` makes before any large allocation or eigen
    solution (time steps, memory of the histories, irregularity and mode shapes), without
    building the problem: cheap enough to check every case of a sweep up front. (A run-in
    too short for the train is left to :func:`build_problem`: in a sweep it is a failed
    case, not a refused sweep.)

    Raises
    ------
    InputError
        One line naming the file and the key.
    """
    train = build_train(scenario)
    _check_size(scenario, train, approach_length(scenario, train),
                *_bridge_size(*_bridge(scenario)))


def _file_modes(scenario: Scenario, model_file: ModalModelFile
                ) -> tuple[ModalModelFile, ModalBridge]:
    """The modal file of ``type = "modal"`` mass-normalised and cut to the scenario's
    modes, and its damped :class:`~bridge_fem.modal.ModalBridge` (module docstring)."""
    where = scenario.where
    assert scenario.bridge_file is not None  # the schema requires it with "modal"
    name = scenario.bridge_file.name
    key = "n_modes" if scenario.n_modes is not None else "modes_cutoff_hz"
    try:
        cut, truncation = select_modes(
            model_file.normalised(), scenario.n_modes,
            None if scenario.n_modes is not None else scenario.modes_cutoff_hz, name)
    except FEModelError as exc:
        raise InputError(f"{where}: [bridge] {key}: {exc}") from None
    damping: BridgeDamping
    if scenario.damping.model == "file":
        if cut.damping_ratio is None:  # changed since the scenario was read
            raise InputError(f"{where}: [bridge] damping: 'file', but {name} has no "
                             "damping_ratio dataset")
        damping = FileDamping(tuple(cut.damping_ratio), name)
    else:
        try:
            damping = scenario.damping.bridge_damping(rail_extent(cut))
        except InputError as exc:
            raise InputError(f"{where}: {exc}") from None
    need = _anchor_modes(damping)
    if cut.n_modes < need:
        raise InputError(f"{where}: [bridge] {key}: keeps {cut.n_modes} mode(s) "
                         f"({truncation.rule}); the Rayleigh anchor damping_modes needs "
                         f"mode {need}: raise it")
    try:
        return cut, modal_bridge_from_file(cut, truncation, damping)
    except FEModelError as exc:  # a damping that does not fit the basis
        key = "damping_modes" if isinstance(damping, RayleighDamping) else "damping"
        raise InputError(f"{where}: [bridge] {key}: {exc}") from None


def _modal_file_problem(scenario: Scenario, model_file: ModalModelFile, train: AnyTrain,
                        approach: float) -> VBIProblem:
    """:func:`build_problem` of ``type = "modal"``."""
    where = scenario.where
    cut, modal = _file_modes(scenario, model_file)
    options = dict(rail_transition_length=scenario.rail_transition,
                   rail_foundation=scenario.rail_foundation, tail_time=scenario.tail,
                   scenario_text=scenario.text, seed=scenario.seed,
                   run_in=approach - _train_length(train))
    try:
        problem = modal_file_problem(cut, modal, train, scenario.speed, scenario.dt,
                                     track=scenario.track, **options)
    except InputError as exc:
        raise InputError(f"{where}: [run] {exc}") from None
    irregularity = _irregularity(scenario, problem, approach)
    try:
        return replace(problem, irregularity=irregularity)
    except InputError as exc:
        raise InputError(f"{where}: [run] {exc}") from None


def build_problem(scenario: Scenario) -> VBIProblem:
    """The :class:`~vbi_exudyn.problem.VBIProblem` of a scenario (bridge, modes, train,
    irregularity with its run-in ramp, wind). Input problems raise one-line InputErrors."""
    where = scenario.where
    train, approach, bridge, classes = _sized_inputs(scenario)
    if isinstance(bridge, ModalModelFile):
        return _modal_file_problem(scenario, bridge, train, approach)
    train_length = _train_length(train)
    selection = (dict(n_modes=scenario.n_modes) if scenario.n_modes is not None
                 else dict(n_modes=None, f_max_hz=scenario.modes_cutoff_hz))
    damping = bridge_damping(scenario, bridge.model, classes["deck_nodes"])
    located = locate_outputs(scenario.outputs, bridge.model, classes["deck_nodes"],
                             line=scenario.bridge_type != "arch", where=where)
    key = "n_modes" if scenario.n_modes is not None else "modes_cutoff_hz"
    correction: dict[str, Any] = {}
    if scenario.static_correction:  # for loads on the rails the problem builders use
        rails = (arch_rails(bridge, scenario.track) if scenario.bridge_type == "arch"
                 else (beam_rail(bridge),))
        correction = dict(static_correction=scenario.static_correction, rails=rails)
    try:  # the basis first (undamped), then the damping model on it
        modal = cached_modal_analysis(bridge.model, damping=ModalDamping(0.0), **classes,
                                      **selection)
    except FEModelError as exc:  # a mode count beyond the model or the bound
        raise InputError(f"{where}: [bridge] {key}: {exc}") from None
    need = _anchor_modes(damping)
    if modal.n_modes < need and scenario.n_modes is None:
        # the cutoff selects too few modes: the cutoff is what to change
        raise InputError(f"{where}: [bridge] modes_cutoff_hz: {scenario.modes_cutoff_hz:g} Hz "
                         f"keeps {modal.n_modes} mode(s) ({modal.truncation.rule}); the "
                         f"Rayleigh anchor damping_modes needs mode {need}: raise it")
    if correction:  # appended after the modes: the anchor mode numbers are unchanged
        try:
            modal = cached_modal_analysis(bridge.model, damping=ModalDamping(0.0),
                                          **classes, **selection, **correction)
        except FEModelError as exc:
            raise InputError(f"{where}: [bridge] static_correction: {exc}") from None
        added = modal.truncation.static_correction
        if added < scenario.static_correction:
            # bridge_fem.ritz keeps at most the rank of the rail loads' residual flexibility
            warnings.warn(f"{where}: [bridge] static_correction: {scenario.static_correction} "
                          f"vectors asked, but the residual flexibility of the rail loads "
                          f"has rank {added}: {added} added", stacklevel=3)
    try:
        modal = modal.with_damping(damping)
    except FEModelError as exc:  # a damping that does not fit the basis
        key = "damping_modes" if isinstance(damping, RayleighDamping) else "damping"
        raise InputError(f"{where}: [bridge] {key}: {exc}") from None
    # built once without irregularity, with the run-in (every check sees the whole run);
    # the irregularity needs the track ends and is put in by dataclasses.replace (which
    # validates the problem again)
    options = dict(rail_transition_length=scenario.rail_transition,
                   rail_foundation=scenario.rail_foundation, tail_time=scenario.tail,
                   scenario_text=scenario.text, seed=scenario.seed,
                   run_in=approach - train_length)  # the first axle's distance
    try:
        if scenario.bridge_type == "arch":
            problem = arch_problem(bridge, modal, train, scenario.speed, scenario.dt,
                                   track=scenario.track, **options)
        else:
            problem = beam_problem(bridge, modal, train, scenario.speed, scenario.dt, **options)
    except InputError as exc:
        raise InputError(f"{where}: [run] {exc}") from None
    irregularity = _irregularity(scenario, problem, approach)
    try:
        problem = replace(problem, irregularity=irregularity)
    except InputError as exc:
        raise InputError(f"{where}: [run] {exc}") from None
    if not scenario.outputs.empty or not scenario.outputs.static_correction:
        try:
            problem = replace(problem, **problem_outputs(located, problem))
        except InputError as exc:  # e.g. a name taken by the bridge's own points
            raise InputError(f"{where}: [output] {exc}") from None
    if scenario.wind is not None and scenario.wind.blows:
        deck_nodes = (bridge.deck_line(0.0) if scenario.bridge_type == "arch"
                      else bridge.deck_nodes)
        problem = add_wind(problem, deck_nodes, scenario.wind, where)
    return problem
