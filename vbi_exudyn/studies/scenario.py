"""Scenario files: TOML text → validated :class:`Scenario` → :class:`VBIProblem` → run.

A run is a pure function of its scenario text (and the seed inside it). Every problem in
the file is reported as one line ``"<file>: [table] key: what is wrong"`` by an
:class:`~vbi_exudyn.errors.InputError` before anything is computed or written.

Format (all tables optional unless marked; defaults in brackets)::

    [bridge]
    type = "arch"               # "arch" | "simple" (25 m Yang & Yau beam)   ["arch"]
    parameters = "my_arch.toml" # arch parameter file, relative to the scenario [packaged]
    track = 0                   # loaded track (index into the arch's track centre lines) [0]
    modes_cutoff_hz = 25.0      # keep every mode up to this frequency         [25.0]
                                #   (scenarios/validation/mode_convergence.py: at 25 Hz the
                                #   ten-vehicle peaks are within 1 % of 60 Hz, the deck
                                #   acceleration within 2.5 %)
    n_modes = 40                # or: keep this many modes (overrides the cutoff if given)
    rail_transition = 3.0       # C2 rail transition at each deck end [m]           [3.0]
                                #   (the rail spans the deck joint; VBIProblem docstring)
    damping_modes = [1, 2]      # Rayleigh damping: the two modes (1-based numbers of the
                                #   modal basis) that get damping_ratio    [[1, 2], paper]
    damping_ratio = 0.05        # their damping ratio [-], 0 <= ratio < 1    [0.05, paper]

    [train]
    kind = "paper"              # "paper" | "sprung_mass" | "hslm"              ["paper"]
    vehicle = "pioneer_m"       # library name or a TOML path ("paper", "sprung_mass")
    n_vehicles = 10             # ("paper")                                     [1]
    hslm = 1                    # HSLM-A number 1..10 ("hslm", moving forces)

    [run]                       # required
    speed_kmh = 300.0           # required, > 0
    dt = 0.001                  # time step [s]                                 [0.001]
    run_in = 400.0              # rigid approach on which the whole train stands at t = 0
                                #   [m] [train length + ramp length + 1 s of travel]; at
                                #   least train length + ramp length: every axle starts on
                                #   flat rails and the ramp ends before the bridge
    tail = 0.0                  # free vibration after the train leaves [s]     [0.0]
    solver = "exudyn"           # "exudyn" | "condensed"                       ["exudyn"]
    spectral_radius = 0.9       # generalized-alpha rho_inf (Exudyn)            [0.9]

    [irregularity]
    spectrum = "german_low"     # "none" | a spectrum name | "csv"             ["none"]
    seed = 1                    # required with a spectrum
    min_wavelength = 1.0        # [m]                                           [1.0]
    max_wavelength = 120.0      # [m]                                           [120.0]
    ramp_length = 50.0          # smooth run-in of the irregularity [m]         [50.0]
    file = "profile.csv"        # with spectrum = "csv", relative to the scenario

    [wind]                      # optional (no table: no wind); blows towards +Y
    mean_speed = 30.0           # required: mean wind speed U at deck height [m/s], >= 0
    turbulence_intensity = 0.1  # of u (w: spectrum ratio)                       [0.1]
    seed = 7                    # required with buffeting
    u_spectrum = "kaimal"       # "kaimal" | "simiu"                           ["kaimal"]
    w_spectrum = "panofsky"     # "panofsky" | "kaimal"                      ["panofsky"]
    buffeting = true            # fluctuating forces on the deck                [true]
    on_vehicles = true          # steady forces on the car bodies              [true]
    on_approach = false         # car bodies loaded before the bridge too      [false]
    deck_height = 20.0          # deck height above ground [m] (estimate)      [20.0]
    dt = 0.01                   # time step of the generated field [s]         [0.01]
    deck_coefficients = [1.18, 0.12, 0.21]   # C_D, C_L, C_M (paper)
    deck_slopes = [0.0, 0.0, 3.70]           # their slopes [1/rad] (paper)
    vehicle_coefficients = [0.30, 0.25, 0.30]  # side, lift, rolling moment (paper)

With wind the bridge starts in static equilibrium under the steady wind (both solvers);
the deck load acts on the deck centre line (arch) or the beam line.

Speeds are given in km/h only under ``speed_kmh`` (DESIGN.md).
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from bridge_fem.errors import FEModelError
from bridge_fem.modal import RayleighDamping
from vbi_exudyn.datafile import check_keys, check_number
from vbi_exudyn.errors import InputError

_TABLES = {
    "bridge": ((), ("type", "parameters", "track", "modes_cutoff_hz", "n_modes",
                    "rail_transition", "damping_modes", "damping_ratio")),
    "train": ((), ("kind", "vehicle", "n_vehicles", "hslm")),
    "run": (("speed_kmh",), ("dt", "run_in", "tail", "solver", "spectral_radius")),
    "irregularity": ((), ("spectrum", "seed", "min_wavelength", "max_wavelength",
                          "ramp_length", "file")),
    "wind": (("mean_speed",), ("turbulence_intensity", "seed", "u_spectrum", "w_spectrum",
                               "buffeting", "on_vehicles", "on_approach", "deck_height",
                               "dt", "deck_coefficients", "deck_slopes",
                               "vehicle_coefficients")),
}
SOLVERS = ("exudyn", "condensed")
#: default settling time on the approach after the irregularity ramp [s]
SETTLE_TIME = 1.0
#: default rail transition at the deck ends [m]: the arch's rail nodes at the deck ends lie
#: on the end crossbeam, which deflects, and any span's end slope jumps under load; the
#: rail itself is continuous over the joint, so its height blends from the abutment into
#: the deck over a few metres instead of jumping (a jump needs an impulse in a rigid
#: contact: force spikes)
DEFAULT_RAIL_TRANSITION = 3.0
BRIDGES = ("arch", "simple")
TRAIN_KINDS = ("paper", "sprung_mass", "hslm")


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (see the module docstring for the file format).

    Attributes
    ----------
    path : Path or None
        Where the text came from (relative paths inside resolve against its folder).
    text : str
        The TOML text (stored in results).
    bridge_type, bridge_parameters, track, modes_cutoff_hz, n_modes :
        Bridge choice, arch parameter file (Path or None), loaded track index, mode
        selection [Hz] / count.
    damping : RayleighDamping
        The bridge's Rayleigh damping (two modes and their ratio).
    train_kind, vehicle, n_vehicles, hslm :
        Train choice.
    speed : float
        [m/s] (from ``speed_kmh``).
    dt, run_in, tail, spectral_radius : float
        [s], [m], [s], [-]; ``run_in`` None means the default.
    solver : str
    spectrum, seed, min_wavelength, max_wavelength, ramp_length, irregularity_file :
        Irregularity settings.
    """

    path: Path | None
    text: str
    bridge_type: str
    bridge_parameters: Path | None
    track: int
    modes_cutoff_hz: float
    n_modes: int | None
    rail_transition: float | None
    train_kind: str
    vehicle: str
    n_vehicles: int
    hslm: int
    speed: float
    dt: float
    run_in: float | None
    tail: float
    solver: str
    spectral_radius: float
    spectrum: str
    seed: int | None
    min_wavelength: float
    max_wavelength: float
    ramp_length: float
    irregularity_file: Path | None
    damping: RayleighDamping = RayleighDamping()
    wind: dict | None = None

    @property
    def name(self) -> str:
        return self.path.stem if self.path is not None else "scenario"


def _choice(value, options, where):
    if value not in options:
        raise InputError(f"{where}: must be one of {list(options)}, got {value!r}")
    return value


def _integer(value, where, minimum=0):
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise InputError(f"{where}: must be an integer >= {minimum}, got {value!r}")
    return value


def parse_scenario(text: str, path: Path | None = None) -> Scenario:
    """Validate scenario TOML text (``path`` only names it in messages and resolves files)."""
    where = str(path) if path is not None else "<scenario>"
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{where}: invalid TOML: {' '.join(str(exc).split())}") from None
    check_keys(data, ["run"], [t for t in _TABLES if t != "run"],
               lambda key: f"{where}: [{key}]")
    tables = {}
    for name, (required, optional) in _TABLES.items():
        table = data.get(name, {})
        if not isinstance(table, dict):
            raise InputError(f"{where}: [{name}]: must be a table")
        if name in data:  # an absent optional table takes its defaults
            check_keys(table, required, optional, lambda key, n=name: f"{where}: [{n}] {key}")
        tables[name] = table
    folder = path.parent if path is not None else Path.cwd()

    def at(table, key):
        return f"{where}: [{table}] {key}"

    def resolve(table, key):
        if key not in tables[table]:
            return None
        value = tables[table][key]
        if not isinstance(value, str) or not value:
            raise InputError(f"{at(table, key)}: must be a file name, got {value!r}")
        file = (folder / value).resolve()
        if not file.is_file():
            raise InputError(f"{at(table, key)}: file not found: {file}")
        return file

    b, t, r, irr = tables["bridge"], tables["train"], tables["run"], tables["irregularity"]
    bridge_type = _choice(b.get("type", "arch"), BRIDGES, at("bridge", "type"))
    n_modes = b.get("n_modes")
    if n_modes is not None:
        n_modes = _integer(n_modes, at("bridge", "n_modes"), 1)
    train_kind = _choice(t.get("kind", "paper"), TRAIN_KINDS, at("train", "kind"))
    vehicle = t.get("vehicle", "pioneer_m" if train_kind == "paper" else "sprung_mass_1dof")
    if not isinstance(vehicle, str):
        raise InputError(f"{at('train', 'vehicle')}: must be a name, got {vehicle!r}")
    hslm = _integer(t.get("hslm", 1), at("train", "hslm"), 1)
    if hslm > 10:
        raise InputError(f"{at('train', 'hslm')}: must be 1..10, got {hslm}")
    spectrum = irr.get("spectrum", "none")
    if not isinstance(spectrum, str):
        raise InputError(f"{at('irregularity', 'spectrum')}: must be a name, got {spectrum!r}")
    seed = irr.get("seed")
    if spectrum not in ("none", "csv"):
        if seed is None:
            raise InputError(f"{at('irregularity', 'seed')}: required with a spectrum "
                             "(runs are reproducible only with an explicit seed)")
        seed = _integer(seed, at("irregularity", "seed"), 0)
    elif seed is not None:
        seed = _integer(seed, at("irregularity", "seed"), 0)
    csv_file = resolve("irregularity", "file")
    if spectrum == "csv" and csv_file is None:
        raise InputError(f"{at('irregularity', 'file')}: required with spectrum = 'csv'")
    run_in = r.get("run_in")
    if run_in is not None:
        run_in = check_number(run_in, "nonnegative", at("run", "run_in"))
    scenario = Scenario(
        path=path, text=text, bridge_type=bridge_type,
        bridge_parameters=resolve("bridge", "parameters"),
        track=_integer(b.get("track", 0), at("bridge", "track"), 0),
        modes_cutoff_hz=check_number(b.get("modes_cutoff_hz", 25.0), "positive",
                                     at("bridge", "modes_cutoff_hz")),
        n_modes=n_modes,
        rail_transition=(None if "rail_transition" not in b else
                         check_number(b["rail_transition"], "nonnegative",
                                      at("bridge", "rail_transition"))),
        train_kind=train_kind, vehicle=vehicle,
        n_vehicles=_integer(t.get("n_vehicles", 1), at("train", "n_vehicles"), 1),
        hslm=hslm,
        speed=check_number(r["speed_kmh"], "positive", at("run", "speed_kmh")) / 3.6,
        dt=check_number(r.get("dt", 1e-3), "positive", at("run", "dt")),
        run_in=run_in,
        tail=check_number(r.get("tail", 0.0), "nonnegative", at("run", "tail")),
        solver=_choice(r.get("solver", "exudyn"), SOLVERS, at("run", "solver")),
        spectral_radius=check_number(r.get("spectral_radius", 0.9), "nonnegative",
                                     at("run", "spectral_radius")),
        spectrum=spectrum, seed=seed,
        min_wavelength=check_number(irr.get("min_wavelength", 1.0), "positive",
                                    at("irregularity", "min_wavelength")),
        max_wavelength=check_number(irr.get("max_wavelength", 120.0), "positive",
                                    at("irregularity", "max_wavelength")),
        ramp_length=check_number(irr.get("ramp_length", 50.0), "positive",
                                 at("irregularity", "ramp_length")),
        irregularity_file=csv_file)
    scenario = replace(scenario, damping=_damping(b, at))
    if "wind" in data:
        scenario = _with_wind(scenario, tables["wind"], at)
    if scenario.spectral_radius > 1:
        raise InputError(f"{at('run', 'spectral_radius')}: must lie in [0, 1]")
    if scenario.min_wavelength >= scenario.max_wavelength:
        raise InputError(f"{at('irregularity', 'min_wavelength')}: must be below "
                         f"max_wavelength ({scenario.max_wavelength} m)")
    return scenario


def _damping(bridge: dict, at) -> RayleighDamping:
    """[bridge] damping_modes / damping_ratio -> RayleighDamping (defaults: the paper's)."""
    default = RayleighDamping()
    modes = bridge.get("damping_modes", [default.mode_a, default.mode_b])
    where = at("bridge", "damping_modes")
    if (not isinstance(modes, list) or len(modes) != 2
            or not all(isinstance(m, int) and not isinstance(m, bool) for m in modes)):
        raise InputError(f"{where}: must be a list of two mode numbers, got {modes!r}")
    if min(modes) < 1 or modes[0] == modes[1]:
        raise InputError(f"{where}: must be two distinct mode numbers >= 1, got {modes!r}")
    ratio = check_number(bridge.get("damping_ratio", default.zeta_a), "nonnegative",
                         at("bridge", "damping_ratio"))
    if ratio >= 1.0:
        raise InputError(f"{at('bridge', 'damping_ratio')}: must be < 1, got {ratio!r}")
    return RayleighDamping(modes[0], modes[1], ratio, ratio)


def _triple(value, where):
    if (not isinstance(value, list) or len(value) != 3
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        raise InputError(f"{where}: must be a list of three numbers, got {value!r}")
    return tuple(float(v) for v in value)


def _with_wind(scenario: Scenario, table: dict, at) -> Scenario:

    def flag(key, default):
        value = table.get(key, default)
        if not isinstance(value, bool):
            raise InputError(f"{at('wind', key)}: must be true or false, got {value!r}")
        return value

    wind = {
        "mean_speed": check_number(table["mean_speed"], "nonnegative", at("wind", "mean_speed")),
        "turbulence_intensity": check_number(table.get("turbulence_intensity", 0.1),
                                             "positive", at("wind", "turbulence_intensity")),
        "u_spectrum": _choice(table.get("u_spectrum", "kaimal"), ("kaimal", "simiu"),
                              at("wind", "u_spectrum")),
        "w_spectrum": _choice(table.get("w_spectrum", "panofsky"), ("panofsky", "kaimal"),
                              at("wind", "w_spectrum")),
        "buffeting": flag("buffeting", True),
        "on_vehicles": flag("on_vehicles", True),
        "on_approach": flag("on_approach", False),
        "deck_height": check_number(table.get("deck_height", 20.0), "positive",
                                    at("wind", "deck_height")),
        "dt": check_number(table.get("dt", 0.01), "positive", at("wind", "dt")),
        "deck_coefficients": _triple(table.get("deck_coefficients", [1.18, 0.12, 0.21]),
                                     at("wind", "deck_coefficients")),
        "deck_slopes": _triple(table.get("deck_slopes", [0.0, 0.0, 3.70]),
                               at("wind", "deck_slopes")),
        "vehicle_coefficients": _triple(table.get("vehicle_coefficients", [0.30, 0.25, 0.30]),
                                        at("wind", "vehicle_coefficients")),
        "seed": None,
    }
    if wind["buffeting"] and wind["mean_speed"] > 0:
        if "seed" not in table:
            raise InputError(f"{at('wind', 'seed')}: required with buffeting (runs are "
                             "reproducible only with an explicit seed)")
        wind["seed"] = _integer(table["seed"], at("wind", "seed"), 0)
    return replace(scenario, wind=wind)


def read_input_file(path: Path, what: str) -> str:
    """Text of an input file, or a one-line :class:`InputError` naming it (``what``:
    "scenario", "sweep", ...)."""
    try:
        return path.read_text()
    except FileNotFoundError:
        raise InputError(f"{path}: {what} file not found") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None


def load_scenario(path) -> Scenario:
    """Read and validate a scenario file."""
    path = Path(path)
    return parse_scenario(read_input_file(path, "scenario"), path)


def _train(scenario: Scenario):
    from vbi_exudyn.problem import SprungMassTrain
    from vbi_exudyn.train import hslm_a, paper_train
    from vbi_exudyn.vehicle import (SprungMassParameters, VehicleParameters, load_vehicle)

    where = f"{scenario.path or '<scenario>'}: [train]"
    if scenario.train_kind == "hslm":
        return hslm_a(scenario.hslm)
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


def build_problem(scenario: Scenario):
    """The :class:`~vbi_exudyn.problem.VBIProblem` of a scenario (bridge, modes, train,
    irregularity with its run-in ramp). Input problems raise one-line InputErrors."""
    from bridge_fem.arch import build_arch_bridge, load_arch_parameters
    from bridge_fem.simple import simply_supported_beam
    from vbi_exudyn.cache import cached_modal_analysis
    from vbi_exudyn.irregularity import generate_irregularity, load_irregularity_csv
    from vbi_exudyn.problem import IntegratorSettings, arch_problem, beam_problem

    where = str(scenario.path or "<scenario>")
    train = _train(scenario)
    # the whole train stands on the rigid approach (length run_in) at t = 0, on flat
    # rails: the irregularity ramp starts at the first axle and must end before the bridge
    offsets = np.asarray(train.positions if hasattr(train, "positions")
                         else train.axle_offsets, dtype=float)
    train_length = float(offsets.max() - offsets.min())
    need = train_length + scenario.ramp_length
    run_in = (need + scenario.speed * SETTLE_TIME if scenario.run_in is None
              else scenario.run_in)
    if run_in < need:
        raise InputError(f"{where}: [run] run_in: {run_in:g} m is too short for this train "
                         f"({train_length:.1f} m) and the {scenario.ramp_length:g} m "
                         f"irregularity ramp; need >= {need:.1f} m")
    selection = (dict(n_modes=scenario.n_modes) if scenario.n_modes is not None
                 else dict(n_modes=None, f_max_hz=scenario.modes_cutoff_hz))
    if scenario.bridge_type == "arch":
        try:
            params = load_arch_parameters(scenario.bridge_parameters)
            bridge = build_arch_bridge(params)
        except FEModelError as exc:
            raise InputError(f"{where}: [bridge] parameters: {exc}") from None
        if scenario.track >= len(bridge.rail_y):
            raise InputError(f"{where}: [bridge] track: the bridge has "
                             f"{len(bridge.rail_y)} track(s), got index {scenario.track}")
        classes = dict(deck_nodes=bridge.deck_nodes.ravel(),
                       half_width=0.5 * bridge.params.width)
    else:
        bridge = simply_supported_beam()
        classes = dict(deck_nodes=bridge.deck_nodes)
    try:
        modal = cached_modal_analysis(bridge.model, damping=scenario.damping, **classes,
                                      **selection)
    except FEModelError as exc:  # a damping mode beyond the basis
        raise InputError(f"{where}: [bridge] damping_modes: {exc}") from None

    try:
        probe = (arch_problem(bridge, modal, train, scenario.speed, scenario.dt,
                              track=scenario.track)
                 if scenario.bridge_type == "arch" else
                 beam_problem(bridge, modal, train, scenario.speed, scenario.dt))
    except InputError as exc:
        raise InputError(f"{where}: [run] {exc}") from None
    first_axle_run_in = run_in - probe.train_length
    x_start = probe.track.x_start - run_in          # rear axle at t = 0
    ramp_start = probe.track.x_start - first_axle_run_in
    if scenario.spectrum == "none":
        from vbi_exudyn.irregularity import no_irregularity
        irregularity = no_irregularity()
    elif scenario.spectrum == "csv":
        irregularity = load_irregularity_csv(scenario.irregularity_file)
        ramp_start = max(ramp_start, irregularity.x_range_m[0])
    else:
        length = (probe.track.x_end - x_start) + probe.train_length + 50.0 + \
            scenario.speed * scenario.tail
        try:
            irregularity = generate_irregularity(
                scenario.spectrum, x_begin_m=x_start - 10.0, length_m=length + 20.0,
                seed=scenario.seed, min_wavelength_m=scenario.min_wavelength,
                max_wavelength_m=scenario.max_wavelength)
        except InputError as exc:
            raise InputError(f"{where}: [irregularity] {exc}") from None
    if scenario.spectrum != "none":
        irregularity = irregularity.with_run_in_ramp(ramp_start, scenario.ramp_length)
    transition = scenario.rail_transition
    if transition is None:
        transition = DEFAULT_RAIL_TRANSITION
    options = dict(run_in=first_axle_run_in, irregularity=irregularity,
                   rail_transition_length=transition, tail_time=scenario.tail,
                   integrator=IntegratorSettings(spectral_radius=scenario.spectral_radius),
                   scenario_text=scenario.text, seed=scenario.seed)
    try:
        if scenario.bridge_type == "arch":
            problem = arch_problem(bridge, modal, train, scenario.speed, scenario.dt,
                                   track=scenario.track, **options)
        else:
            problem = beam_problem(bridge, modal, train, scenario.speed, scenario.dt, **options)
    except InputError as exc:
        raise InputError(f"{where}: [run] {exc}") from None
    if scenario.wind is not None and scenario.wind["mean_speed"] > 0:
        problem = _add_wind(problem, bridge, scenario, where)
    return problem


def _add_wind(problem, bridge, scenario: Scenario, where: str):
    """The scenario's wind as ExternalLoads of the problem (deck: steady + buffeting on
    the deck centre line; car bodies: steady, while on the bridge)."""

    from vbi_exudyn.problem import ExternalLoads
    from vbi_exudyn.train import Train
    from vbi_exudyn.wind import (DeckAerodynamics, VehicleAerodynamics,
                                 bridge_modal_force_function, carbody_centre_function,
                                 deck_wind_load, vehicle_force_function)
    from vbi_exudyn.wind_field import generate_wind_field

    w = scenario.wind
    model = problem.fe_model
    nodes = bridge.deck_line(0.0) if scenario.bridge_type == "arch" else bridge.deck_nodes
    drag, lift, moment = w["deck_coefficients"]
    drag_slope, lift_slope, moment_slope = w["deck_slopes"]
    deck = DeckAerodynamics(drag=drag, lift=lift, moment=moment, drag_slope=drag_slope,
                            lift_slope=lift_slope, moment_slope=moment_slope)
    try:
        field = None
        if w["buffeting"]:
            field = generate_wind_field(
                model.nodes[nodes, 0], mean_speed=w["mean_speed"],
                duration=problem.times[-1] + 2 * w["dt"], dt=w["dt"], seed=w["seed"],
                turbulence_intensity=w["turbulence_intensity"], height=w["deck_height"],
                u_spectrum=w["u_spectrum"], w_spectrum=w["w_spectrum"])
        load = deck_wind_load(model, nodes, mean_speed=w["mean_speed"], field=field,
                              aerodynamics=deck, buffeting=w["buffeting"])
        vehicle_force = None
        if w["on_vehicles"] and isinstance(problem.train, Train):
            side, lift_v, roll = w["vehicle_coefficients"]
            vehicle_force = vehicle_force_function(
                problem.train.vehicles, carbody_centre_function(problem),
                mean_speed=w["mean_speed"], train_speed=problem.speed,
                bridge_x=(problem.track.x_start, problem.track.x_end),
                on_approach=w["on_approach"],
                aerodynamics=VehicleAerodynamics(side=side, lift=lift_v, moment=roll))
    except InputError as exc:
        raise InputError(f"{where}: [wind] {exc}") from None
    loads = ExternalLoads(bridge_modal_force=bridge_modal_force_function(problem.bridge, load),
                          vehicle_force=vehicle_force)
    return replace(problem, external_loads=loads)


def solve(problem, solver: str, progress: bool = False):
    """Run ``problem`` with the named solver ('exudyn' or 'condensed')."""
    _choice(solver, SOLVERS, "solver")
    if solver == "exudyn":
        from vbi_exudyn.exudyn_solver import solve_exudyn
        return solve_exudyn(problem, progress=progress)
    from vbi_exudyn.condensed import solve_condensed
    return solve_condensed(problem, progress=progress)
