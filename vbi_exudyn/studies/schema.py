"""Scenario files: TOML text → validated :class:`Scenario` (the file format is documented here).

A run is a pure function of its scenario text (and the seeds inside it). Every problem in
the file is reported as one line ``"<file>: [table] key: what is wrong"`` by an
:class:`~vbi_exudyn.errors.InputError` before anything is computed or written. Defaults
come from :mod:`vbi_exudyn.defaults`, the same values the Python API
(:func:`~vbi_exudyn.problem.arch_problem`, :func:`~vbi_exudyn.problem.beam_problem`) uses.

Format (all tables optional unless marked; defaults in brackets)::

    [bridge]
    type = "arch"               # "arch" | "simple" (25 m Yang & Yau beam) | "beam"
                                #   (a beam of a beam file) | "modal" (an imported modal
                                #   model: [bridge] file is a bridge_fem.modal_file HDF5
                                #   file of any FE program)                    ["arch"]
    parameters = "my_arch.toml" # arch parameter file, relative to the scenario [packaged]
                                #   (type = "arch" only)
    file = "my_beam.toml"       # beam bridge file (format: bridge_fem.beam_file), relative
                                #   to the scenario; required with type = "beam" and only
                                #   there. The beam runs as type = "simple" does (beam
                                #   line as both rails, midspan of the first span as the
                                #   output point). With type = "modal" (and only
                                #   there) the modal model file ("model.h5"), also
                                #   required: its rails are the tracks, its points the
                                #   output points (bridge_fem.modal_import); no FE model,
                                #   so [solver.condensed] bridge_model = "fe", [wind] and
                                #   the deformed shape (--fig4, --vtk) are refused
    track = 0                   # loaded track (index into the arch's track centre lines) [0]
                                #   type = "modal": one rail line in the file is both rails
                                #   of track 0; else the file's rails in order, in pairs
                                #   (left, right): track k = rails 2k, 2k + 1
    modes_cutoff_hz = 25.0      # keep every mode up to this frequency         [25.0]
                                #   (scenarios/validation/mode_convergence.py: at 25 Hz the
                                #   ten-vehicle peaks are within 1 % of 60 Hz, the deck
                                #   acceleration within 2.5 %)
    n_modes = 40                # or: keep this many modes (overrides the cutoff if given)
    static_correction = 0       # static-correction vectors appended to the modes: the
                                #   residual flexibility of the truncated modes under
                                #   vertical loads on the loaded track's rails, compressed
                                #   to this many vectors with pseudo-frequencies, damped
                                #   by the damping keys (bridge_fem.ritz); 0: off. Not with
                                #   type = "modal" (needs the FE model)           [0]
    deck_ends = "rail_foundation"  # deck-end model (VBIProblem docstring):
                                #   "rail_foundation": the rail bends over the joint on its
                                #   elastic support; "window": C2 window of length
                                #   rail_transition; "none": raw rows   ["rail_foundation"]
    rail_foundation_modulus = 100e6  # support modulus k of one rail [N/m2] (UIC 60 rail;
                                #   50-100 MN/m2 typical)                         [100e6]
    rail_transition = 3.0       # window length at each deck end [m] ("window")    [3.0];
                                #   given without deck_ends it selects the window (0: none)
    damping = "rayleigh"        # "rayleigh" | "modal" (constant zeta) | "file" (the
                                #   damping_ratio of a type = "modal" file, one zeta per
                                #   mode; that type only)                  ["rayleigh"]
                                #   (type = "modal" takes these keys as the other types:
                                #   Rayleigh on the file's frequencies by default)
                                #   `vbi modal` prints the zeta the vertical modes get
    # damping = "rayleigh": C = alpha M + beta K fixed by two anchors, each given
    #   damping_ratio; zeta rises above the upper anchor (mode numbers count every mode
    #   of the basis: in the paper's arch modes 1-2 are lateral sway modes)
    damping_modes = [1, 2]      # the two anchor modes (1-based numbers of the basis)
                                #   [[1, 2], paper]; or:
    damping_frequencies = [2.0, 12.0]  # the two anchor frequencies [Hz], > 0, distinct
    damping_ratio = 0.05        # zeta at the anchors [-], 0 <= ratio < 1   [0.05, paper]
    # damping = "modal": the same zeta in every mode (EN 1991-2 6.4.6.3.1; the modal
    #   bridge only: not with [solver.condensed] bridge_model = "fe"), either
    # damping_ratio = 0.005     #   given, or from EN 1991-2 Table 6.6 (lower bound):
    material = "steel"          #   "steel" | "composite" | "prestressed_concrete" |
                                #   "reinforced_concrete" | "filler_beam"
    span = 140.0                #   span L for Table 6.6 [m], > 0       [deck length]

    [train]
    kind = "paper"              # "paper" | "sprung_mass" | "hslm" | "axle_loads" ["paper"]
    vehicle = "pioneer_m"       # library name or a TOML path ("paper", "sprung_mass"),
                                #   a path relative to the scenario like every file key
    n_vehicles = 10             # ("paper" only: refused with the other kinds, which
                                #   have one vehicle or the HSLM train) 1..100     [1]
    hslm = 1                    # HSLM-A number 1..10 ("hslm", moving forces)
    train = "hslm_a4"           # "axle_loads" only, and required there: moving forces of a
                                #   train data file (vbi_exudyn.vehicles.train_files), a
                                #   library name ("hslm_a1" .. "hslm_a10", "ave") or a
                                #   TOML path relative to the scenario; read and checked
                                #   here. A library HSLM-A file runs exactly as kind =
                                #   "hslm" with the same number. vehicle, n_vehicles and
                                #   hslm are refused with this kind, train with the others

    [run]                       # required
    speed_kmh = 300.0           # required, 0 < speed_kmh <= 1000 (rail record 574.8)
    dt = 0.001                  # time step [s]                                 [0.001]
    approach_length = 400.0     # length of the rigid approach on which the WHOLE train
                                #   stands at t = 0 [m]: the distance from the LAST axle
                                #   to the bridge start [train length + ramp length + 1 s
                                #   of travel]; at least train length + ramp length: every
                                #   axle starts on flat rails and the ramp ends before the
                                #   bridge. The first axle starts approach_length - train
                                #   length before the bridge: that is VBIProblem.run_in.
                                #   run_in is the older spelling of this key (the same
                                #   length; deprecated, a FutureWarning); giving both is
                                #   an error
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
    vertical_scale = 1.0        # factor on the vertical profile r_v [-], finite, >= 0;
                                #   0 switches the direction off              [1.0]
    alignment_scale = 1.0       # factor on the alignment r_a [-]              [1.0]
    cross_level_scale = 1.0     # factor on the cross-level r_c [-]            [1.0]
                                #   (generated and CSV profiles alike; the random phases
                                #   do not depend on the scales: same seed, same shape)

    [wind]                      # optional (no table: no wind); blows towards +Y
    mean_speed = 30.0           # required: mean wind speed U at deck height [m/s],
                                #   0 <= U <= 100 (above any design wind: EN 1991-1-4
                                #   basic winds are below 50 m/s, the strongest gust
                                #   measured 113 m/s)
    turbulence_intensity = 0.1  # of u (w: spectrum ratio)                       [0.1]
    seed = 7                    # required with buffeting
    u_spectrum = "kaimal"       # "kaimal" | "simiu"                           ["kaimal"]
    w_spectrum = "panofsky"     # "panofsky" | "kaimal"                      ["panofsky"]
    buffeting = true            # fluctuating forces on the deck                [true]
    on_vehicles = true          # steady forces on the car bodies              [true]
    on_approach = false         # car bodies loaded before the bridge too      [false]
    deck_height = 20.0          # deck height above ground [m] (estimate)      [20.0]
    dt = 0.01                   # time step of the generated field [s]         [0.01]
                                #   at most a tenth of the run (>= 10 field samples)
    deck_coefficients = [1.18, 0.12, 0.21]   # C_D, C_L, C_M (paper)
    deck_slopes = [0.0, 0.0, 3.70]           # their slopes [1/rad] (paper)
    vehicle_coefficients = [0.30, 0.25, 0.30]  # side, lift, rolling moment (paper)

    [output]                    # optional: deck points by (x, y) and section forces of
    [[output.point]]            #   chosen elements, histories in the result, peaks in
    [[output.member]]           #   summary.json; format and choices in
                                #   vbi_exudyn.studies.output_spec

A ``[solver.<name>]`` table exists for every registered solver
(:data:`vbi_exudyn.solvers.METHODS`); its keys are the fields of that solver's options
dataclass, validated by its ``from_mapping``. Only the options of the solver that runs
are used, but every table is validated. ``[run] spectral_radius`` is the older spelling of
``[solver.exudyn] spectral_radius``; giving both is an error. ``[run] run_in`` is the
older spelling of ``[run] approach_length`` (the same length, measured from the last axle;
accepted with a FutureWarning, both is an error): not the
:attr:`~vbi_exudyn.problem.VBIProblem.run_in` of the Python API, which is measured from
the first axle (``run_in = approach_length - train length``).

With wind the bridge starts in static equilibrium under the steady wind (both solvers);
the deck load acts on the deck centre line (arch) or the beam line.

Speeds are given in km/h only under ``speed_kmh`` (DESIGN.md).

Sizes and accuracy: a scenario whose run would not fit the machine or a stated bound
(:mod:`vbi_exudyn._util.budget`: time steps, vehicles, result memory, irregularity
samples, modes) or whose ``dt`` cannot resolve its highest mode or its shortest
irregularity wavelength (:mod:`vbi_exudyn.problem`, "Size and accuracy guards") is
refused before any work, naming the key; ``modes_cutoff_hz`` above 1/(2 dt) and
``n_modes`` above :data:`bridge_fem.modal.MAX_MODES` are refused here.
"""
from __future__ import annotations

import json
import re
import tomllib
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

from bridge_fem.beam_file import load_beam_bridge
from bridge_fem.errors import FEModelError
from bridge_fem.modal import (
    EN1991_MATERIALS,
    MAX_MODES,
    BridgeDamping,
    ModalDamping,
    RayleighDamping,
    RayleighFrequencyDamping,
)
from bridge_fem.modal_file import read_modal_file
from bridge_fem.modal_import import track_pairs
from bridge_fem.track import TRACK_FOUNDATION_MODULUS, RailFoundation
from vbi_exudyn import defaults
from vbi_exudyn._util.budget import MAX_VEHICLES
from vbi_exudyn._util.checks import (
    check_choice,
    check_integer,
    check_keys,
    check_number,
    check_seed,
)
from vbi_exudyn._util.text import read_text
from vbi_exudyn.errors import InputError
from vbi_exudyn.io.datafile import parse_toml
from vbi_exudyn.loads.wind import MAX_MEAN_WIND_SPEED
from vbi_exudyn.solvers import METHODS, SolverOptions, solver_class
from vbi_exudyn.studies.output_spec import OutputSpec, parse_outputs
from vbi_exudyn.vehicles.train_files import TRAIN_NAMES, load_train_file

__all__ = ["Scenario", "WindSettings", "DampingSettings", "parse_damping", "parse_scenario",
           "load_scenario", "read_input_file", "override_scenario", "scenario_toml", "toml_value",
           "BRIDGES", "TRAIN_KINDS", "RUN_OPTION_KEYS", "DAMPING_MODELS",
           "IRREGULARITY_SCALE_KEYS"]

_TABLES = {
    "bridge": ((), ("type", "parameters", "file", "track", "modes_cutoff_hz", "n_modes",
                    "static_correction", "rail_transition", "deck_ends",
                    "rail_foundation_modulus", "damping", "damping_modes",
                    "damping_frequencies", "damping_ratio", "material", "span")),
    "train": ((), ("kind", "vehicle", "n_vehicles", "hslm", "train")),
    "run": (("speed_kmh",), ("dt", "approach_length", "run_in", "tail", "solver",
                             "spectral_radius")),
    "irregularity": ((), ("spectrum", "seed", "min_wavelength", "max_wavelength",
                          "ramp_length", "file", "vertical_scale", "alignment_scale",
                          "cross_level_scale")),
    "wind": (("mean_speed",), ("turbulence_intensity", "seed", "u_spectrum", "w_spectrum",
                               "buffeting", "on_vehicles", "on_approach", "deck_height",
                               "dt", "deck_coefficients", "deck_slopes",
                               "vehicle_coefficients")),
}
#: ``[solver]`` is a table of per-solver tables (checked against the registry)
_SOLVER_TABLE = "solver"
#: ``[output]`` holds arrays of tables (vbi_exudyn.studies.output_spec)
_OUTPUT_TABLE = "output"
BRIDGES = ("arch", "simple", "beam", "modal")
TRAIN_KINDS = ("paper", "sprung_mass", "hslm", "axle_loads")
#: ``[run]`` keys that are shorthands of a solver option: key -> solver name
RUN_OPTION_KEYS = {"spectral_radius": "exudyn"}
#: ``[bridge] damping`` choices
DAMPING_MODELS = ("rayleigh", "modal", "file")
#: ``[irregularity]`` scale keys, in the order of the directions (vertical, alignment,
#: cross-level; :data:`vbi_exudyn.track.spectra.DIRECTIONS`)
IRREGULARITY_SCALE_KEYS = ("vertical_scale", "alignment_scale", "cross_level_scale")
#: Highest ``[run] speed_kmh`` [km/h] (the rail speed record is 574.8 km/h).
MAX_SPEED_KMH = 1000.0


def is_file_name(value: str) -> bool:
    """True when a ``[train] vehicle`` value names a file (ends in ``.toml`` or has a
    folder part), not a library vehicle."""
    return value.endswith(".toml") or "/" in value or "\\" in value


@dataclass(frozen=True)
class DampingSettings:
    """The validated damping keys of ``[bridge]`` (module docstring).

    Attributes
    ----------
    model : {'rayleigh', 'modal', 'file'}
        ('file': the ratios of a ``type = "modal"`` file; no other key)
    modes : (int, int) or None
        Rayleigh anchor modes (1-based numbers of the basis).
    frequencies_hz : (float, float) or None
        Rayleigh anchor frequencies [Hz] (instead of ``modes``).
    ratio : float or None
        ζ [-] at the Rayleigh anchors, or of every mode ('modal' without ``material``).
    material : str or None
        EN 1991-2 Table 6.6 material ('modal' only).
    span_m : float or None
        Span for Table 6.6 [m]; None: the deck length of the bridge.
    """

    model: str = "rayleigh"
    modes: tuple[int, int] | None = (1, 2)
    frequencies_hz: tuple[float, float] | None = None
    ratio: float | None = 0.05
    material: str | None = None
    span_m: float | None = None

    def bridge_damping(self, deck_length_m: float | None = None) -> BridgeDamping:
        """The damping model for :func:`bridge_fem.modal.modal_analysis`.

        Parameters
        ----------
        deck_length_m : float, optional
            Deck length [m], the Table 6.6 span when ``span_m`` is None (required then).

        Raises
        ------
        InputError
            Table 6.6 without a span (neither ``span_m`` nor ``deck_length_m``);
            ``'file'`` (the ratios of a modal model file: built with that file).
        """
        if self.model == "file":
            raise InputError("[bridge] damping: 'file' takes the damping_ratio of a modal "
                             "model file (type = 'modal' only)")
        if self.model == "modal":
            if self.material is None:
                assert self.ratio is not None  # parse_damping requires one of the two
                return ModalDamping(self.ratio)
            span = self.span_m if self.span_m is not None else deck_length_m
            if span is None:
                raise InputError("[bridge] span: needed for the Table 6.6 damping of "
                                 f"material {self.material!r} (no deck length known)")
            try:
                return ModalDamping.en1991(self.material, span)
            except FEModelError as exc:
                raise InputError(f"[bridge] span: {exc}") from None
        ratio = 0.05 if self.ratio is None else self.ratio
        if self.frequencies_hz is not None:
            return RayleighFrequencyDamping(*self.frequencies_hz, ratio, ratio)
        modes = (1, 2) if self.modes is None else self.modes
        return RayleighDamping(modes[0], modes[1], ratio, ratio)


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
    static_correction : int
        ``[bridge] static_correction``: static-correction vectors appended to the modal
        basis (:mod:`bridge_fem.ritz`), 0 = none.
    bridge_file : Path or None
        The beam bridge file of ``type = "beam"`` or the modal model file of
        ``type = "modal"`` (absolute), else None.
    rail_transition : float
        Window length [m] (0 unless ``deck_ends = "window"``).
    rail_foundation : bridge_fem.track.RailFoundation or None
        The rail on its foundation (``deck_ends = "rail_foundation"``), else None.
    damping : DampingSettings
        The bridge's damping keys (:meth:`DampingSettings.bridge_damping` gives the model).
    train_kind, vehicle, n_vehicles, hslm :
        Train choice.
    train : str or None
        ``[train] train`` of ``kind = "axle_loads"``: a library train name
        (:data:`~vbi_exudyn.vehicles.train_files.TRAIN_NAMES`) or the absolute path of the
        train file; None with the other kinds.
    speed : float
        [m/s] (from ``speed_kmh``).
    dt, tail : float
        Time step [s]; free vibration after the train leaves [s].
    approach_length : float or None
        ``[run] approach_length`` (or its older spelling ``run_in``): the rigid approach
        on which the whole train stands at t = 0, from the last axle to the bridge start
        [m]; None means the default (train length + ramp length + 1 s of travel,
        :mod:`vbi_exudyn.studies.build`). The problem's
        :attr:`~vbi_exudyn.problem.VBIProblem.run_in`, the first axle's distance, is this
        minus the train length.
    approach_key : str
        The key the file gave it under, ``"approach_length"`` or ``"run_in"`` (for
        messages).
    solver : str
        The registered solver that runs the scenario.
    options : tuple of (str, SolverOptions)
        The options of every registered solver (defaults where the file has no table);
        see :meth:`solver_options`.
    spectrum, seed, min_wavelength, max_wavelength, ramp_length, irregularity_file :
        Irregularity settings.
    irregularity_scales : (float, float, float)
        Factors on the vertical profile, alignment and cross-level [-] (``[irregularity]
        vertical_scale``, ``alignment_scale``, ``cross_level_scale``).
    wind : WindSettings or None
    outputs : OutputSpec
        The ``[output]`` table: deck points and member forces
        (:mod:`vbi_exudyn.studies.output_spec`).
    """

    path: Path | None
    text: str
    bridge_type: str
    bridge_parameters: Path | None
    track: int
    modes_cutoff_hz: float
    n_modes: int | None
    rail_transition: float
    rail_foundation: RailFoundation | None
    train_kind: str
    vehicle: str
    n_vehicles: int
    hslm: int
    speed: float
    dt: float
    approach_length: float | None
    tail: float
    solver: str
    spectrum: str
    seed: int | None
    min_wavelength: float
    max_wavelength: float
    ramp_length: float
    irregularity_file: Path | None
    damping: DampingSettings = DampingSettings()
    irregularity_scales: tuple[float, float, float] = (1.0, 1.0, 1.0)
    wind: WindSettings | None = None
    options: tuple[tuple[str, SolverOptions], ...] = ()
    bridge_file: Path | None = None
    train: str | None = None
    outputs: OutputSpec = OutputSpec()
    approach_key: str = "approach_length"
    static_correction: int = 0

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


#: the older spelling of ``[run] approach_length`` (the same length; deprecated)
_OLD_APPROACH_KEY = "run_in"


def _approach_length(run: dict, where: str, at: Callable[[str, str], str]
                     ) -> tuple[str, float | None]:
    """``[run] approach_length`` [m] (None: the default) and the key it was given under;
    the older spelling ``run_in`` means the same length and warns (FutureWarning)."""
    given = [key for key in ("approach_length", _OLD_APPROACH_KEY) if key in run]
    if len(given) == 2:
        raise InputError(f"{at('run', _OLD_APPROACH_KEY)}: the older spelling of "
                         "approach_length, which is also given; give approach_length only")
    if not given:
        return "approach_length", None
    key = given[0]
    if key == _OLD_APPROACH_KEY:
        warnings.warn(f"{where}: [run] run_in is deprecated: write approach_length (the "
                      "same length, from the last axle to the bridge start [m]; "
                      "VBIProblem.run_in is the FIRST axle's distance)", FutureWarning,
                      stacklevel=3)
    return key, check_number(run[key], "nonnegative", at("run", key))


def parse_scenario(text: str, path: Path | None = None) -> Scenario:
    """Validate scenario TOML text (``path`` only names it in messages and resolves files)."""
    where = str(path) if path is not None else "<scenario>"
    data = parse_toml(text, where)
    check_keys(data, ["run"], [t for t in _TABLES if t != "run"] + [_SOLVER_TABLE,
                                                                      _OUTPUT_TABLE],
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
        return _existing_file(folder, value, at(table, key))

    b, t, r, irr = tables["bridge"], tables["train"], tables["run"], tables["irregularity"]
    bridge_type = check_choice(b.get("type", "arch"), BRIDGES, at("bridge", "type"))
    bridge_file = _bridge_file(bridge_type, b, at, resolve)
    n_modes = b.get("n_modes")
    if n_modes is not None:
        n_modes = check_integer(n_modes, at("bridge", "n_modes"), 1)
    train_kind = check_choice(t.get("kind", "paper"), TRAIN_KINDS, at("train", "kind"))
    vehicle = t.get("vehicle", "pioneer_m" if train_kind == "paper" else "sprung_mass_1dof")
    if not isinstance(vehicle, str) or not vehicle:
        raise InputError(f"{at('train', 'vehicle')}: must be a name, got {vehicle!r}")
    if train_kind == "axle_loads":  # moving forces: no vehicle (before reading it)
        for key in ("vehicle", "n_vehicles"):
            if key in t:
                raise InputError(f"{at('train', key)}: only with kind = " + (
                    "'paper' or 'sprung_mass'" if key == "vehicle" else "'paper'")
                    + " (kind 'axle_loads' is the moving axle loads of [train] train); "
                    "remove it")
    if is_file_name(vehicle):  # a file resolves against the scenario, as every file key
        vehicle = str(_existing_file(folder, vehicle, at("train", "vehicle")))
    if train_kind != "paper":
        for key in ("n_vehicles",) + (("vehicle",) if train_kind == "hslm" else ()):
            if key in t:
                raise InputError(f"{at('train', key)}: only with kind = 'paper' (kind "
                                 f"{train_kind!r} " + ("is the HSLM-A train of [train] hslm"
                                                       if train_kind == "hslm" else
                                                       "is one vehicle") + "); remove it")
    train_file = _train_file(train_kind, t, at, folder)
    n_vehicles = check_integer(t.get("n_vehicles", 1), at("train", "n_vehicles"), 1)
    if n_vehicles > MAX_VEHICLES:
        raise InputError(f"{at('train', 'n_vehicles')}: {n_vehicles} vehicles, more than the "
                         f"bound {MAX_VEHICLES} (the longest trainsets have 32)")
    if n_modes is not None and n_modes > MAX_MODES:
        raise InputError(f"{at('bridge', 'n_modes')}: {n_modes} modes, more than the bound "
                         f"{MAX_MODES} (bridge_fem.modal.MAX_MODES)")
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
    approach_key, approach_length = _approach_length(r, where, at)
    solver = check_choice(r.get("solver", defaults.SOLVER), tuple(METHODS), at("run", "solver"))
    options = _solver_options(data, r, where, at)
    min_wavelength = check_number(irr.get("min_wavelength", defaults.MIN_WAVELENGTH_M),
                                  "positive", at("irregularity", "min_wavelength"))
    max_wavelength = check_number(irr.get("max_wavelength", defaults.MAX_WAVELENGTH_M),
                                  "positive", at("irregularity", "max_wavelength"))
    scenario = Scenario(
        path=path, text=text, bridge_type=bridge_type,
        bridge_parameters=resolve("bridge", "parameters"), bridge_file=bridge_file,
        track=check_integer(b.get("track", 0), at("bridge", "track"), 0),
        modes_cutoff_hz=check_number(b.get("modes_cutoff_hz", defaults.MODES_CUTOFF_HZ),
                                     "positive", at("bridge", "modes_cutoff_hz")),
        n_modes=n_modes,
        static_correction=check_integer(b.get("static_correction", 0),
                                        at("bridge", "static_correction"), 0),
        **_deck_ends(b, at),
        train_kind=train_kind, vehicle=vehicle,
        n_vehicles=n_vehicles,
        hslm=hslm,
        speed=_speed(r["speed_kmh"], at("run", "speed_kmh")) / 3.6,
        dt=check_number(r.get("dt", defaults.DT_S), "positive", at("run", "dt")),
        approach_length=approach_length, approach_key=approach_key,
        tail=check_number(r.get("tail", 0.0), "nonnegative", at("run", "tail")),
        solver=solver,
        spectrum=spectrum, seed=seed,
        min_wavelength=min_wavelength, max_wavelength=max_wavelength,
        ramp_length=check_number(irr.get("ramp_length", defaults.IRREGULARITY_RAMP_M),
                                 "positive", at("irregularity", "ramp_length")),
        irregularity_file=csv_file, train=train_file,
        irregularity_scales=_irregularity_scales(irr, at),
        damping=parse_damping(b, at),
        wind=_wind(tables["wind"], at) if "wind" in data else None,
        options=options,
        outputs=(parse_outputs(data[_OUTPUT_TABLE], where) if _OUTPUT_TABLE in data
                 else OutputSpec()))
    if scenario.damping.model == "file" and bridge_type != "modal":
        raise InputError(f"{at('bridge', 'damping')}: 'file' takes the damping_ratio of a "
                         f"modal model file: only with type = 'modal' (type is "
                         f"{bridge_type!r})")
    if bridge_type == "modal":
        for name, solver_options in scenario.options:
            if getattr(solver_options, "bridge_model", None) == "fe":
                raise InputError(f"{where}: [solver.{name}] bridge_model: 'fe' needs the "
                                 "FE model, and an imported modal model (type = 'modal') "
                                 "has none; use 'modal'")
        if scenario.static_correction:
            raise InputError(f"{at('bridge', 'static_correction')}: the static correction "
                             "needs the FE model, and an imported modal model (type = "
                             "'modal') has none; remove it")
        if "wind" in data:
            raise InputError(f"{where}: [wind]: the wind loads act on the FE deck nodes, "
                             "and an imported modal model (type = 'modal') has none; "
                             "remove the table")
        if not scenario.outputs.empty:
            kind = "point" if scenario.outputs.points else "member"
            raise InputError(f"{where}: [[output.{kind}]]: deck points and member forces "
                             "need the FE mesh, and an imported modal model (type = "
                             "'modal') has none (its file's points are its outputs); "
                             "remove them")
    if (scenario.damping.model == "modal"
            and getattr(scenario.solver_options(), "bridge_model", None) == "fe"):
        # the full-FE bridge of the condensed solver needs C = alpha M + beta K
        raise InputError(f"{at('bridge', 'damping')}: 'modal' has no damping matrix on the "
                         f"FE DOFs; [solver.{solver}] bridge_model = 'fe' needs "
                         "damping = 'rayleigh'")
    if scenario.min_wavelength >= scenario.max_wavelength:
        raise InputError(f"{at('irregularity', 'min_wavelength')}: must be below "
                         f"max_wavelength ({scenario.max_wavelength} m)")
    if scenario.n_modes is None and scenario.modes_cutoff_hz > 0.5 / scenario.dt:
        # every mode above 1/(2 dt) would be refused by the accuracy rule (VBIProblem)
        raise InputError(f"{at('bridge', 'modes_cutoff_hz')}: {scenario.modes_cutoff_hz:g} Hz "
                         f"is above 1/(2 dt) = {0.5 / scenario.dt:.4g} Hz for dt = "
                         f"{scenario.dt:g} s (such modes are beyond the Nyquist frequency "
                         "of the step); lower it or dt")
    return scenario


def _bridge_file(bridge_type: str, bridge: Mapping[str, Any], at: Callable[[str, str], str],
                 resolve: Callable[[str, str], Path | None]) -> Path | None:
    """``[bridge] file``: required with ``type = "beam"`` (a beam file) or ``"modal"`` (a
    modal model file) and only there; the file is read and checked here
    (:func:`bridge_fem.beam_file.load_beam_bridge`,
    :func:`bridge_fem.modal_file.read_modal_file`), so that a bad file is refused before
    any work."""
    if bridge_type not in ("beam", "modal"):
        if "file" in bridge:
            raise InputError(f"{at('bridge', 'file')}: only with type = 'beam' or 'modal' "
                             f"(type is {bridge_type!r}); remove it")
        return None
    if "parameters" in bridge:
        raise InputError(f"{at('bridge', 'parameters')}: the arch parameter file, not with "
                         f"type = {bridge_type!r} (the bridge is [bridge] file); remove it")
    file = resolve("bridge", "file")
    what = ("a beam bridge file, bridge_fem.beam_file" if bridge_type == "beam"
            else "a modal model file, bridge_fem.modal_file")
    if file is None:
        raise InputError(f"{at('bridge', 'file')}: required with type = {bridge_type!r} "
                         f"({what})")
    try:
        if bridge_type == "beam":
            load_beam_bridge(file)
        else:
            _check_modal_file(read_modal_file(file), bridge, at)
    except FEModelError as exc:
        raise InputError(f"{at('bridge', 'file')}: {exc}") from None
    return file


def _check_modal_file(model_file: Any, bridge: Mapping[str, Any],
                      at: Callable[[str, str], str]) -> None:
    """The keys of ``[bridge]`` that depend on a modal model file: ``track`` against its
    rail pairs, ``damping = "file"`` against its ``damping_ratio``."""
    pairs = track_pairs(model_file)
    track = bridge.get("track", 0)
    if isinstance(track, int) and not isinstance(track, bool) and track >= len(pairs):
        raise InputError(f"{at('bridge', 'track')}: the modal file has {len(pairs)} "
                         f"track(s) ({len(model_file.rails)} rail line(s): "
                         f"{', '.join(model_file.rails)}), got index {track}")
    if bridge.get("damping") == "file" and model_file.damping_ratio is None:
        raise InputError(f"{at('bridge', 'damping')}: 'file', but the modal file has no "
                         "damping_ratio dataset; give the damping keys")


def _train_file(kind: str, train: Mapping[str, Any], at: Callable[[str, str], str],
                folder: Path) -> str | None:
    """``[train] train``: required with ``kind = "axle_loads"`` and only there (``hslm``
    is refused with that kind); a library name, or a file resolved against the scenario
    (returned absolute). The train is read and checked here
    (:func:`~vbi_exudyn.vehicles.train_files.load_train_file`), so that a bad train file
    is refused before any work."""
    where = at("train", "train")
    if kind != "axle_loads":
        if "train" in train:
            raise InputError(f"{where}: only with kind = 'axle_loads' (kind is {kind!r}); "
                             "remove it")
        return None
    if "hslm" in train:
        raise InputError(f"{at('train', 'hslm')}: only with kind = 'hslm' (kind "
                         "'axle_loads' is the moving axle loads of [train] train); remove it")
    if "train" not in train:
        raise InputError(f"{where}: required with kind = 'axle_loads' (a library train: "
                         f"{', '.join(TRAIN_NAMES)}; or a train file)")
    value = train["train"]
    if not isinstance(value, str) or not value:
        raise InputError(f"{where}: must be a train name or a file name, got {value!r}")
    if is_file_name(value):  # a file resolves against the scenario, as every file key
        value = str(_existing_file(folder, value, where))
    elif value not in TRAIN_NAMES:
        raise InputError(f"{where}: unknown train {value!r} (available: "
                         f"{', '.join(TRAIN_NAMES)})")
    try:
        load_train_file(value)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None
    return value


def _existing_file(folder: Path, value: str, where: str) -> Path:
    """``folder / value`` resolved, or a one-line InputError (missing, or a folder)."""
    file = (folder / value).resolve()
    if file.is_dir():
        raise InputError(f"{where}: is a folder, not a file: {file}")
    if not file.is_file():
        raise InputError(f"{where}: file not found: {file}")
    return file


def _speed(value: Any, where: str) -> float:
    """``[run] speed_kmh``: 0 < v <= :data:`MAX_SPEED_KMH`."""
    speed = check_number(value, "positive", where)
    if speed > MAX_SPEED_KMH:
        raise InputError(f"{where}: {speed:g} km/h is above {MAX_SPEED_KMH:g} km/h (the rail "
                         "speed record is 574.8 km/h)")
    return speed


def _pair(value: Any, where: str, what: str) -> list[Any]:
    if not isinstance(value, list) or len(value) != 2:
        raise InputError(f"{where}: must be a list of two {what}, got {value!r}")
    return value


def parse_damping(bridge: Mapping[str, Any],
                  at: Callable[[str, str], str]) -> DampingSettings:
    """The damping keys of a ``[bridge]`` table (module docstring) as
    :class:`DampingSettings`; every bad combination is a one-line :class:`InputError`.

    Parameters
    ----------
    bridge : mapping
        The ``[bridge]`` table (other keys are ignored here).
    at : callable
        ``(table, key) -> "<file>: [table] key"``, the start of every message (the CLI
        passes one that names its options instead).
    """
    model = check_choice(bridge.get("damping", "rayleigh"), DAMPING_MODELS,
                         at("bridge", "damping"))
    given = [key for key in ("damping_modes", "damping_frequencies", "damping_ratio",
                             "material", "span") if key in bridge]
    ratio = None
    if "damping_ratio" in bridge:
        ratio = check_number(bridge["damping_ratio"], "nonnegative",
                             at("bridge", "damping_ratio"))
        if ratio >= 1.0:
            raise InputError(f"{at('bridge', 'damping_ratio')}: must be < 1, got {ratio!r}")
    if model == "rayleigh":
        for key in ("material", "span"):
            if key in given:
                raise InputError(f"{at('bridge', key)}: only with damping = 'modal' (Table "
                                 "6.6 gives constant modal damping); remove it or set "
                                 "damping = 'modal'")
        if "damping_modes" in given and "damping_frequencies" in given:
            raise InputError(f"{at('bridge', 'damping_frequencies')}: give damping_modes or "
                             "damping_frequencies, not both")
        ratio = 0.05 if ratio is None else ratio
        if "damping_frequencies" in given:
            where = at("bridge", "damping_frequencies")
            pair = _pair(bridge["damping_frequencies"], where, "frequencies [Hz]")
            f_a, f_b = (check_number(f, "positive", where) for f in pair)
            if f_a == f_b:
                raise InputError(f"{where}: must be two distinct frequencies, got {pair!r}")
            return DampingSettings("rayleigh", None, (f_a, f_b), ratio)
        where = at("bridge", "damping_modes")
        modes = _pair(bridge.get("damping_modes", [1, 2]), where, "mode numbers")
        if not all(isinstance(m, int) and not isinstance(m, bool) for m in modes):
            raise InputError(f"{where}: must be a list of two mode numbers, got {modes!r}")
        if min(modes) < 1 or modes[0] == modes[1]:
            raise InputError(f"{where}: must be two distinct mode numbers >= 1, got {modes!r}")
        return DampingSettings("rayleigh", (modes[0], modes[1]), None, ratio)
    if model == "file":
        for key in given:
            raise InputError(f"{at('bridge', key)}: not with damping = 'file' (the modal "
                             "file's damping_ratio gives every mode's zeta); remove it")
        return DampingSettings("file", None, None, None)
    for key in ("damping_modes", "damping_frequencies"):
        if key in given:
            raise InputError(f"{at('bridge', key)}: only with damping = 'rayleigh' (modal "
                             "damping has the same zeta in every mode); remove it")
    if "material" in given:
        if "damping_ratio" in given:
            raise InputError(f"{at('bridge', 'damping_ratio')}: give damping_ratio or "
                             "material (EN 1991-2 Table 6.6), not both")
        material = check_choice(bridge["material"], EN1991_MATERIALS, at("bridge", "material"))
        span = None
        if "span" in given:
            span = check_number(bridge["span"], "positive", at("bridge", "span"))
        return DampingSettings("modal", None, None, None, material, span)
    if "span" in given:
        raise InputError(f"{at('bridge', 'span')}: only with material (the Table 6.6 span); "
                         "remove it")
    if ratio is None:
        raise InputError(f"{at('bridge', 'damping')}: 'modal' needs damping_ratio (one zeta "
                         "for every mode) or material (EN 1991-2 Table 6.6)")
    return DampingSettings("modal", None, None, ratio)


def _irregularity_scales(table: Mapping[str, Any],
                         at: Callable[[str, str], str]) -> tuple[float, float, float]:
    """``[irregularity] vertical_scale, alignment_scale, cross_level_scale`` (>= 0)."""
    vertical, alignment, cross_level = (
        check_number(table.get(key, 1.0), "nonnegative", at("irregularity", key))
        for key in IRREGULARITY_SCALE_KEYS)
    return vertical, alignment, cross_level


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

    mean_speed = check_number(table["mean_speed"], "nonnegative", at("wind", "mean_speed"))
    if mean_speed > MAX_MEAN_WIND_SPEED:
        raise InputError(f"{at('wind', 'mean_speed')}: {mean_speed:g} m/s is above "
                         f"{MAX_MEAN_WIND_SPEED:g} m/s (beyond any design wind: EN 1991-1-4 "
                         "basic winds are below 50 m/s)")
    wind = WindSettings(
        mean_speed=mean_speed,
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
    "scenario", "sweep", ...): not found, a folder, not UTF-8
    (:func:`vbi_exudyn._util.text.read_text`)."""
    return read_text(path, what)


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


#: ``[bridge] deck_ends`` choices (VBIProblem docstring).
DECK_END_MODELS = ("rail_foundation", "window", "none")


def _deck_ends(bridge: dict, at: Callable[[str, str], str]) -> dict[str, Any]:
    """``rail_transition`` and ``rail_foundation`` of the scenario from ``[bridge]``."""
    given = "rail_transition" in bridge
    model = bridge.get("deck_ends", "window" if given else defaults.DECK_ENDS)
    model = check_choice(model, DECK_END_MODELS, at("bridge", "deck_ends"))
    if given and model != "window":
        raise InputError(f"{at('bridge', 'rail_transition')}: only with deck_ends = "
                         f"'window' (deck_ends is {model!r})")
    if "rail_foundation_modulus" in bridge and model != "rail_foundation":
        raise InputError(f"{at('bridge', 'rail_foundation_modulus')}: only with deck_ends "
                         f"= 'rail_foundation' (deck_ends is {model!r})")
    length = check_number(bridge.get("rail_transition", defaults.RAIL_TRANSITION_M),
                          "nonnegative", at("bridge", "rail_transition"))
    foundation = None
    if model == "rail_foundation":
        modulus = check_number(bridge.get("rail_foundation_modulus",
                                          TRACK_FOUNDATION_MODULUS),
                               "positive", at("bridge", "rail_foundation_modulus"))
        foundation = RailFoundation(foundation_modulus=modulus)
    return dict(rail_transition=length if model == "window" else 0.0,
                rail_foundation=foundation)
