"""Scenario files: TOML text → validated :class:`Scenario` (the file format is documented here).

A run is a pure function of its scenario text (and the seeds inside it). Every problem in
the file is reported as one line ``"<file>: [table] key: what is wrong"`` by an
:class:`~vbi_exudyn.errors.InputError` before anything is computed or written. Defaults
come from :mod:`vbi_exudyn.defaults`, the same values the Python API
(:func:`~vbi_exudyn.problem.arch_problem`, :func:`~vbi_exudyn.problem.beam_problem`) uses.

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
    solver = "exudyn"           # a registered solver: "exudyn" | "condensed"  ["exudyn"]
    spectral_radius = 0.9       # short for [solver.exudyn] spectral_radius     [0.9]

    [solver.exudyn]             # optional: options of the Exudyn engine
    spectral_radius = 0.9       #   (fields of vbi_exudyn.solvers.exudyn.options.ExudynOptions:
    newton_tolerance = 1e-10    #   spectral_radius, newton_tolerance, residual_force_scale,
                                #   vehicle_model, threads, display_timers)

    [solver.condensed]          # optional: options of the condensed solver
    bridge_model = "modal"      #   (fields of vbi_exudyn.solvers.condensed.options.
    constraint_projection = "every_step"  # CondensedOptions: bridge_model, newmark_beta,
                                #   newmark_gamma, baumgarte_alpha, baumgarte_beta,
                                #   constraint_projection)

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

A ``[solver.<name>]`` table exists for every registered solver
(:data:`vbi_exudyn.solvers.METHODS`); its keys are the fields of that solver's options
dataclass, validated by its ``from_mapping``. Only the options of the solver that runs
are used, but every table is validated. ``[run] spectral_radius`` is the older spelling of
``[solver.exudyn] spectral_radius``; giving both is an error.

With wind the bridge starts in static equilibrium under the steady wind (both solvers);
the deck load acts on the deck centre line (arch) or the beam line.

Speeds are given in km/h only under ``speed_kmh`` (DESIGN.md).
"""
from __future__ import annotations

import json
import re
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

from bridge_fem.modal import RayleighDamping
from vbi_exudyn import defaults
from vbi_exudyn._util.checks import (
    check_choice,
    check_integer,
    check_keys,
    check_number,
    check_seed,
)
from vbi_exudyn.errors import InputError
from vbi_exudyn.solvers import METHODS, SolverOptions, solver_class

__all__ = ["Scenario", "WindSettings", "parse_scenario", "load_scenario", "read_input_file",
           "override_scenario", "scenario_toml", "toml_value",
           "BRIDGES", "TRAIN_KINDS", "RUN_OPTION_KEYS"]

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
#: ``[solver]`` is a table of per-solver tables (checked against the registry)
_SOLVER_TABLE = "solver"
BRIDGES = ("arch", "simple")
TRAIN_KINDS = ("paper", "sprung_mass", "hslm")
#: ``[run]`` keys that are shorthands of a solver option: key -> solver name
RUN_OPTION_KEYS = {"spectral_radius": "exudyn"}


@dataclass(frozen=True)
class WindSettings:
    """The validated ``[wind]`` table (keys and units in the module docstring).

    ``seed`` is None when the run has no buffeting (or no wind).
    """

    mean_speed: float
    turbulence_intensity: float = 0.1
    u_spectrum: str = "kaimal"
    w_spectrum: str = "panofsky"
    buffeting: bool = True
    on_vehicles: bool = True
    on_approach: bool = False
    deck_height: float = 20.0
    dt: float = 0.01
    # the paper's coefficients (also the defaults of DeckAerodynamics, VehicleAerodynamics)
    deck_coefficients: tuple[float, float, float] = (1.18, 0.12, 0.21)
    deck_slopes: tuple[float, float, float] = (0.0, 0.0, 3.70)
    vehicle_coefficients: tuple[float, float, float] = (0.30, 0.25, 0.30)
    seed: int | None = None

    @property
    def blows(self) -> bool:
        """True when there is any wind (mean speed > 0)."""
        return self.mean_speed > 0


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
    rail_transition : float
        [m].
    damping : RayleighDamping
        The bridge's Rayleigh damping (two modes and their ratio).
    train_kind, vehicle, n_vehicles, hslm :
        Train choice.
    speed : float
        [m/s] (from ``speed_kmh``).
    dt, run_in, tail : float
        [s], [m], [s]; ``run_in`` None means the default.
    solver : str
        The registered solver that runs the scenario.
    options : tuple of (str, SolverOptions)
        The options of every registered solver (defaults where the file has no table);
        see :meth:`solver_options`.
    spectrum, seed, min_wavelength, max_wavelength, ramp_length, irregularity_file :
        Irregularity settings.
    wind : WindSettings or None
    """

    path: Path | None
    text: str
    bridge_type: str
    bridge_parameters: Path | None
    track: int
    modes_cutoff_hz: float
    n_modes: int | None
    rail_transition: float
    train_kind: str
    vehicle: str
    n_vehicles: int
    hslm: int
    speed: float
    dt: float
    run_in: float | None
    tail: float
    solver: str
    spectrum: str
    seed: int | None
    min_wavelength: float
    max_wavelength: float
    ramp_length: float
    irregularity_file: Path | None
    damping: RayleighDamping = RayleighDamping()
    wind: WindSettings | None = None
    options: tuple[tuple[str, SolverOptions], ...] = ()

    @property
    def name(self) -> str:
        """The file's stem ("scenario" for text without a file)."""
        return self.path.stem if self.path is not None else "scenario"

    @property
    def where(self) -> str:
        """The file name as error messages start ("<scenario>" for text without a file)."""
        return str(self.path) if self.path is not None else "<scenario>"

    @property
    def has_wind(self) -> bool:
        """True when the scenario has a ``[wind]`` table with a mean speed > 0."""
        return self.wind is not None and self.wind.blows

    def solver_options(self, name: str | None = None) -> SolverOptions:
        """The options of solver ``name`` (default: the scenario's solver): its
        ``[solver.<name>]`` table, else that solver's defaults."""
        cls = solver_class(self.solver if name is None else name)
        for key, options in self.options:
            if key == cls.name:
                return options
        return cls.Options()


def _table_key(table: str, key: str) -> str:
    return f"{table} {key}"


def _solver_options(data: dict, run: dict, where: str,
                    at: Callable[[str, str], str]) -> tuple[tuple[str, SolverOptions], ...]:
    """The ``[solver.<name>]`` tables (and the ``[run]`` shorthands) as options objects,
    one per registered solver."""
    tables = data.get(_SOLVER_TABLE, {})
    if not isinstance(tables, dict):
        raise InputError(f"{where}: [{_SOLVER_TABLE}]: must be a table")
    for name, table in tables.items():
        if name not in METHODS:
            check_keys({name: table}, (), METHODS, lambda key: f"{where}: [solver.{key}]")
        if not isinstance(table, dict):
            raise InputError(f"{where}: [solver.{name}]: must be a table")
    values = {name: dict(tables.get(name, {})) for name in METHODS}
    for key, name in RUN_OPTION_KEYS.items():
        if key not in run or name not in values:
            continue
        if key in values[name]:
            raise InputError(f"{at('run', key)}: also given as [solver.{name}] {key}; "
                             "give it once")
        METHODS[name].Options.from_mapping({key: run[key]}, where=f"{where}: [run]")
        values[name][key] = run[key]
    return tuple((name, METHODS[name].Options.from_mapping(
        table, where=f"{where}: [solver.{name}]")) for name, table in values.items())


def parse_scenario(text: str, path: Path | None = None) -> Scenario:
    """Validate scenario TOML text (``path`` only names it in messages and resolves files)."""
    where = str(path) if path is not None else "<scenario>"
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{where}: invalid TOML: {' '.join(str(exc).split())}") from None
    check_keys(data, ["run"], [t for t in _TABLES if t != "run"] + [_SOLVER_TABLE],
               lambda key: f"{where}: [{key}]")
    tables = {}
    for name, (required, optional) in _TABLES.items():
        table = data.get(name, {})
        if not isinstance(table, dict):
            raise InputError(f"{where}: [{name}]: must be a table")
        if name in data:  # an absent optional table takes its defaults
            check_keys(table, required, optional, partial(_table_key, f"{where}: [{name}]"))
        tables[name] = table
    folder = path.parent if path is not None else Path.cwd()

    def at(table: str, key: str) -> str:
        return f"{where}: [{table}] {key}"

    def resolve(table: str, key: str) -> Path | None:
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
    bridge_type = check_choice(b.get("type", "arch"), BRIDGES, at("bridge", "type"))
    n_modes = b.get("n_modes")
    if n_modes is not None:
        n_modes = check_integer(n_modes, at("bridge", "n_modes"), 1)
    train_kind = check_choice(t.get("kind", "paper"), TRAIN_KINDS, at("train", "kind"))
    vehicle = t.get("vehicle", "pioneer_m" if train_kind == "paper" else "sprung_mass_1dof")
    if not isinstance(vehicle, str):
        raise InputError(f"{at('train', 'vehicle')}: must be a name, got {vehicle!r}")
    hslm = check_integer(t.get("hslm", 1), at("train", "hslm"), 1)
    if hslm > 10:
        raise InputError(f"{at('train', 'hslm')}: must be 1..10, got {hslm}")
    spectrum = irr.get("spectrum", "none")
    if not isinstance(spectrum, str):
        raise InputError(f"{at('irregularity', 'spectrum')}: must be a name, got {spectrum!r}")
    seed = irr.get("seed")
    if spectrum not in ("none", "csv") and seed is None:
        raise InputError(f"{at('irregularity', 'seed')}: required with a spectrum "
                         "(runs are reproducible only with an explicit seed)")
    if seed is not None:
        seed = check_seed(seed, at("irregularity", "seed"))
    csv_file = resolve("irregularity", "file")
    if spectrum == "csv" and csv_file is None:
        raise InputError(f"{at('irregularity', 'file')}: required with spectrum = 'csv'")
    run_in = r.get("run_in")
    if run_in is not None:
        run_in = check_number(run_in, "nonnegative", at("run", "run_in"))
    solver = check_choice(r.get("solver", defaults.SOLVER), tuple(METHODS), at("run", "solver"))
    options = _solver_options(data, r, where, at)
    min_wavelength = check_number(irr.get("min_wavelength", defaults.MIN_WAVELENGTH_M),
                                  "positive", at("irregularity", "min_wavelength"))
    max_wavelength = check_number(irr.get("max_wavelength", defaults.MAX_WAVELENGTH_M),
                                  "positive", at("irregularity", "max_wavelength"))
    scenario = Scenario(
        path=path, text=text, bridge_type=bridge_type,
        bridge_parameters=resolve("bridge", "parameters"),
        track=check_integer(b.get("track", 0), at("bridge", "track"), 0),
        modes_cutoff_hz=check_number(b.get("modes_cutoff_hz", defaults.MODES_CUTOFF_HZ),
                                     "positive", at("bridge", "modes_cutoff_hz")),
        n_modes=n_modes,
        rail_transition=check_number(b.get("rail_transition", defaults.RAIL_TRANSITION_M),
                                     "nonnegative", at("bridge", "rail_transition")),
        train_kind=train_kind, vehicle=vehicle,
        n_vehicles=check_integer(t.get("n_vehicles", 1), at("train", "n_vehicles"), 1),
        hslm=hslm,
        speed=check_number(r["speed_kmh"], "positive", at("run", "speed_kmh")) / 3.6,
        dt=check_number(r.get("dt", defaults.DT_S), "positive", at("run", "dt")),
        run_in=run_in,
        tail=check_number(r.get("tail", 0.0), "nonnegative", at("run", "tail")),
        solver=solver,
        spectrum=spectrum, seed=seed,
        min_wavelength=min_wavelength, max_wavelength=max_wavelength,
        ramp_length=check_number(irr.get("ramp_length", defaults.IRREGULARITY_RAMP_M),
                                 "positive", at("irregularity", "ramp_length")),
        irregularity_file=csv_file,
        damping=_damping(b, at),
        wind=_wind(tables["wind"], at) if "wind" in data else None,
        options=options)
    if scenario.min_wavelength >= scenario.max_wavelength:
        raise InputError(f"{at('irregularity', 'min_wavelength')}: must be below "
                         f"max_wavelength ({scenario.max_wavelength} m)")
    return scenario


def _damping(bridge: dict, at: Callable[[str, str], str]) -> RayleighDamping:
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


def _triple(value: Any, where: str) -> tuple[float, float, float]:
    if (not isinstance(value, list) or len(value) != 3
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        raise InputError(f"{where}: must be a list of three numbers, got {value!r}")
    first, second, third = (float(v) for v in value)
    return first, second, third


def _wind(table: dict, at: Callable[[str, str], str]) -> WindSettings:
    """The ``[wind]`` table as :class:`WindSettings`."""
    default = WindSettings(mean_speed=0.0)

    def flag(key: str) -> bool:
        value = table.get(key, getattr(default, key))
        if not isinstance(value, bool):
            raise InputError(f"{at('wind', key)}: must be true or false, got {value!r}")
        return value

    def number(key: str, rule: str) -> float:
        return check_number(table.get(key, getattr(default, key)), rule, at("wind", key))

    def triple(key: str) -> tuple[float, float, float]:
        return _triple(table.get(key, list(getattr(default, key))), at("wind", key))

    wind = WindSettings(
        mean_speed=check_number(table["mean_speed"], "nonnegative", at("wind", "mean_speed")),
        turbulence_intensity=number("turbulence_intensity", "positive"),
        u_spectrum=check_choice(table.get("u_spectrum", default.u_spectrum),
                                ("kaimal", "simiu"), at("wind", "u_spectrum")),
        w_spectrum=check_choice(table.get("w_spectrum", default.w_spectrum),
                                ("panofsky", "kaimal"), at("wind", "w_spectrum")),
        buffeting=flag("buffeting"), on_vehicles=flag("on_vehicles"),
        on_approach=flag("on_approach"),
        deck_height=number("deck_height", "positive"), dt=number("dt", "positive"),
        deck_coefficients=triple("deck_coefficients"), deck_slopes=triple("deck_slopes"),
        vehicle_coefficients=triple("vehicle_coefficients"))
    if wind.buffeting and wind.mean_speed > 0:
        if "seed" not in table:
            raise InputError(f"{at('wind', 'seed')}: required with buffeting (runs are "
                             "reproducible only with an explicit seed)")
        wind = replace(wind, seed=check_seed(table["seed"], at("wind", "seed")))
    return wind


def read_input_file(path: Path, what: str) -> str:
    """Text of an input file, or a one-line :class:`InputError` naming it (``what``:
    "scenario", "sweep", ...)."""
    try:
        return path.read_text()
    except FileNotFoundError:
        raise InputError(f"{path}: {what} file not found") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file."""
    path = Path(path)
    return parse_scenario(read_input_file(path, "scenario"), path)


# ----------------------------------------------------------------- writing scenarios
def toml_value(value: Any) -> str:
    """A value in TOML syntax (booleans, numbers, strings, lists, inline tables)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {toml_value(v)}"
                               for k, v in value.items()) + "}"
    raise InputError(f"value {value!r}: cannot be written to a scenario file")


def _toml_key(key: str) -> str:
    """A bare TOML key, or a quoted one."""
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


def scenario_toml(data: dict[str, Any], header: str = "") -> str:
    """TOML text of a scenario's data (tables of values), with ``header`` comment lines.

    ``tomllib.loads`` of the text gives ``data`` back.
    """
    lines = [f"# {line}" for line in header.splitlines()]
    tables = {k: v for k, v in data.items() if isinstance(v, dict)}
    lines += [f"{_toml_key(k)} = {toml_value(v)}" for k, v in data.items() if k not in tables]
    for name, table in tables.items():
        lines += ["", f"[{_toml_key(name)}]"]
        lines += [f"{_toml_key(k)} = {toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def override_scenario(scenario: Scenario, overrides: Mapping[str, Any]) -> Scenario:
    """The scenario with ``{"table.key": value}`` overrides (e.g. ``{"bridge.modes_cutoff_hz":
    20.0}``), its TOML text rewritten and validated again, so that results record what was
    run (a :func:`dataclasses.replace` of the parsed fields would not change the text).

    Raises
    ------
    InputError
        A key not of the form ``table.key``, or an override the schema rejects.
    """
    data = tomllib.loads(scenario.text)
    for key, value in overrides.items():
        table, _, name = key.partition(".")
        if not table or not name or "." in name:
            raise InputError(f"{scenario.where}: override {key!r}: must be 'table.key'")
        target = data.setdefault(table, {})
        if not isinstance(target, dict):
            raise InputError(f"{scenario.where}: override {key!r}: [{table}] is not a table")
        target[name] = value
    header = "\n".join(["overrides of " + scenario.name]
                       + [f"{k} = {toml_value(v)}" for k, v in overrides.items()])
    return parse_scenario(scenario_toml(data, header), scenario.path)
