"""The EN 1991-2 §6.4.6 dynamic check of a beam bridge under HSLM-A, on the sweep engine.

``vbi check SPEC.toml`` (:mod:`vbi_exudyn.cli.check`) runs every train of the spec at
every speed of the range on the bridge of a beam file (:mod:`bridge_fem.beam_file`) as
moving axle forces, with :func:`~vbi_exudyn.studies.sweep.run_sweep` (in this process, a
local Dask cluster or an existing one), and judges the peaks.

Spec file (TOML; defaults in brackets)::

    [check]
    bridge = "beams/span15_composite.toml"  # beam file, relative to the spec (required)
    material = "composite"       # EN 1991-2 Table 6.6 bridge type (required): "steel" |
                                 #   "composite" | "prestressed_concrete" |
                                 #   "reinforced_concrete" | "filler_beam"
    line_speed_kmh = 350.0       # maximum line speed (required, > 0): speeds up to 1.2 x
    min_speed_kmh = 144.0        # lowest speed [km/h], > 0             [144 = 40 m/s]
    speed_step_kmh = 5.0         # speed step [km/h], > 0                          [5]
    trains = ["hslm_a1", "hslm_a5"]   # or "hslm" = HSLM-A1..A10               ["hslm"]
    deck = "ballasted"           # or "ballastless": deck acceleration limit
                                 #   3.5 / 5 m/s2 (EN 1990 A2.4.4.2.1)     ["ballasted"]
    mass_factors = [0.9, 1.1]    # lower and upper bound of the mass   [[0.9, 1.1]]
    mass_scaling = "ballast"     # what the factors scale: "ballast" (ballast_mass of
                                 #   every segment) or "all" (mass and ballast_mass)
                                 #   ["ballast"]
    maintenance = "careful"      # track maintenance of the static factor Phi compared:
                                 #   "careful" (Phi2) or "standard" (Phi3)   ["careful"]
    workers = 2                  # local Dask workers (1: this process)            [1]
    scheduler = "tcp://head:8786"  # an existing Dask scheduler instead        [local]
    dt = 0.001                   # time step [s], > 0                 [see below]

What the check builds (the choices where the code leaves them)
-------------------------------------------------------------
* Speeds: ``min_speed_kmh``, ``+ speed_step_kmh``, ... up to 1.2 x ``line_speed_kmh``
  (EN 1991-2 6.4.6.2: up to 1.2 x the maximum line speed); 1.2 x line speed itself is
  appended when the step does not land on it. A minimum above that top speed is refused.
* Mass variants (EN 1991-2 6.4.6.3.2: the lower bound of the mass for the peak
  acceleration and the highest resonance speed, the upper bound for the lowest). Each
  factor is one beam-file variant written into ``<out>/inputs/beam_mass_<factor>.toml``
  with, by default, the ``ballast_mass`` of every segment scaled (the ballast density
  and depth are the uncertain masses; the steel and concrete are not); ``mass_scaling =
  "all"`` scales ``mass`` as well. The default 0.9 / 1.1 is about the spread of the
  commonly quoted dry (1700 kg/m3) and saturated (2100 kg/m3) ballast densities around
  their mean; give the bounds of the real deck. All variants run in ONE sweep
  (``bridge.file`` is a swept key), so one cluster serves them.
* Damping: ``damping = "modal"``, the same ζ in every mode, EN 1991-2 Table 6.6 lower
  bound for ``material`` and the LONGEST span of the beam (Table 6.6 uses the span of
  the member; for a continuous beam the longest span gives the smallest, i.e. safe, ζ).
* Modal basis: every mode up to max(30 Hz, 1.5 f1, f3) (EN 1990 A2.4.4.2.1), f1 and f3
  the first and third VERTICAL modes of the beam (largest over the mass variants),
  times 1.001 so that f3 itself stays in the basis. ``modes_cutoff_hz`` is set to it.
* Time step (when ``dt`` is not given): the smaller of 1/(10 f_cut) (ten steps per
  period of the highest mode kept, the period-error rule of :mod:`vbi_exudyn.problem`)
  and d_min / (10 v_max) (ten steps while a force travels the shortest axle spacing
  d_min of the trains, 2 m for most HSLM-A, at the top speed).
* Solver ``condensed`` (the modal bridge), ``[train] kind = "hslm"`` (moving forces),
  no irregularity, default run-in, no tail.

Output points of every case (``[[output.point]]`` of the base scenario,
:func:`deck_points`): every deck node that is not a support (``deck_<j>``, u_z), the
midspan node of every span (``span<k>_mid``, u_z) and the two deck ends (``end_start``,
``end_end``, r_y).

Quantities per train, speed and mass variant
--------------------------------------------
* ``deck_acceleration``: the peak |a_z| over the whole run and over EVERY deck point
  (EN 1990 A2.4.4.2.1: the deck acceleration anywhere; a mode's antinode lies at one of
  the nodes to the mesh's resolution), with the point's ``deck_acceleration_x`` [m].
* ``y_dyn``: peak |u_z| at the midspan of each span [m]; the check uses the span with
  the largest y_dyn / y_stat (``span``, 1-based).
* ``y_stat``: the largest static deflection of the same point as the train crawls over
  the bridge: the influence line of the point (Maxwell: the deflection line of a unit
  load AT the point, :func:`bridge_fem.statics.solve_static` of the FE beam), between
  nodes the cubic Hermite interpolation of the nodal deflections and rotations (exact
  for the Euler–Bernoulli elements under nodal loads), superposed over the axles
  (:func:`static_deflection`), with the first axle stepped by at most 0.05 m.
* ``deck_end_rotation``: the peak |r_y| of the two deck ends [rad], an envelope (the
  code's end-rotation limits are not applied: informative row).
* ``dynamic_ratio`` = y_dyn / y_stat. In EN 1991-2 6.4.6.5 φ'_dyn = max|y_dyn/y_stat| − 1,
  so ``dynamic_ratio`` is 1 + φ'_dyn (``phi_dyn`` in check.csv). It is compared with the
  static dynamic factor Φ of EN 1991-2 6.4.5.2 (:func:`phi2`, :func:`phi3`) with the
  determinant length L_Φ of EN 1991-2 Table 6.2 (:func:`determinant_length`): the
  dynamic increment of the real trains must not exceed what the static design with Φ
  already covers. This is a screening of the deflection only: the full rule of 6.4.6.5
  compares (1 + φ'_dyn + φ''/2) x HSLM with Φ x LM71 "α" load effects, which needs LM71
  and is not done here.

Check table (``check.json`` ``"table"``; printed by the CLI)
------------------------------------------------------------
``deck_acceleration`` (limit 3.5 or 5 m/s2), ``dynamic_ratio`` (limit Φ2 or Φ3 as
``maintenance``; the other Φ is an informative row), ``deck_end_rotation``
(informative), ``f1_limits`` (informative: f1 inside the EN 1991-2 Figure 6.10 band,
n0 upper 94.76 L^-0.748, lower 80/L for 4 <= L <= 20 m and 23.58 L^-0.592 for
20 < L <= 100 m; outside that band or for other span lengths the code asks for a
dynamic analysis anyway), ``cases`` (every case ok). The check passes when every row
with a limit passes; informative rows never fail it.

Files in the output folder
--------------------------
``inputs/`` (base scenario, beam-file variants, the sweep file), ``sweep/`` (the sweep's
own output: cases, sweep.csv, sweep.json, figures; rerunning the check resumes it),
``check.csv`` (one row per train x speed x mass variant, units in the header),
``check.json`` (spec, bridge data, table, governing cases, envelopes, and per train the
speed of its largest deck acceleration against the nearest 3.6 f1 D / k,
:func:`train_peaks`) and
``envelope.png`` (:func:`vbi_exudyn.viz.check_plots.envelope_figure`).

Errors: every problem with the spec is one :class:`~vbi_exudyn.errors.InputError` line
naming the spec file and the key, raised before anything is written.
"""
from __future__ import annotations

import csv
import io
import math
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bridge_fem.beam_file import parse_beam_bridge
from bridge_fem.errors import FEModelError
from bridge_fem.modal import EN1991_DAMPING, en1991_damping_ratio, modal_analysis
from bridge_fem.model import DOF_NAMES
from bridge_fem.simple import BeamBridge
from bridge_fem.statics import solve_static
from vbi_exudyn._util.checks import check_integer, check_keys
from vbi_exudyn._util.files import check_output_dir, write_text_atomically
from vbi_exudyn._util.text import read_text
from vbi_exudyn.errors import InputError
from vbi_exudyn.io.datafile import parse_toml
from vbi_exudyn.io.jsonout import json_text
from vbi_exudyn.studies.schema import parse_scenario, toml_value
from vbi_exudyn.studies.sweep import SweepResult, run_sweep
from vbi_exudyn.studies.sweep_spec import check_scheduler_address, parse_sweep
from vbi_exudyn.vehicles.trains import HSLM_A_TABLE, AxleLoads, hslm_a
from vbi_exudyn.viz.check_plots import EnvelopeSeries, envelope_figure

__all__ = ["CheckSpec", "parse_check", "load_check", "phi2", "phi3", "determinant_length",
           "InfluenceLine", "influence_line", "static_deflection", "CheckResult",
           "train_peaks", "deck_points", "span_midspan_nodes",
           "run_check", "check_table_text", "DECK_LIMITS", "FILE_KEY", "TRAIN_KEY",
           "SPEED_KEY"]

#: deck acceleration limits [m/s2] (EN 1990 A2.4.4.2.1(4)P)
DECK_LIMITS = {"ballasted": 3.5, "ballastless": 5.0}
_MAINTENANCE = ("careful", "standard")
_SCALING = ("ballast", "all")
_REQUIRED = ("bridge", "material", "line_speed_kmh")
_OPTIONAL = ("min_speed_kmh", "speed_step_kmh", "trains", "deck", "mass_factors",
             "mass_scaling", "maintenance", "workers", "scheduler", "dt")
#: the swept keys of the check's sweep
FILE_KEY, TRAIN_KEY, SPEED_KEY = "bridge.file", "train.hslm", "run.speed_kmh"
#: largest step of the first axle when the train crawls over the influence line [m]
CRAWL_STEP_M = 0.05
#: the output point is the midspan of the first span (vbi_exudyn.problem.beam_problem)
_UZ, _RY = DOF_NAMES.index("uz"), DOF_NAMES.index("ry")


# ------------------------------------------------------------------- code formulas
def phi2(length_m: float) -> float:
    """Φ2 = 1.44 / (sqrt(L_Φ) − 0.2) + 0.82, 1.00 <= Φ2 <= 1.67: the dynamic factor of
    EN 1991-2 6.4.5.2(3), eq. (6.4), for carefully maintained track."""
    value = 1.44 / (math.sqrt(length_m) - 0.2) + 0.82
    return float(min(max(value, 1.0), 1.67))


def phi3(length_m: float) -> float:
    """Φ3 = 2.16 / (sqrt(L_Φ) − 0.2) + 0.73, 1.00 <= Φ3 <= 2.0: EN 1991-2 6.4.5.2(3),
    eq. (6.5), standard maintenance."""
    value = 2.16 / (math.sqrt(length_m) - 0.2) + 0.73
    return float(min(max(value, 1.0), 2.0))


#: EN 1991-2 Table 6.2 case 5.1 (continuous main girders, n spans): L_Φ = k L_m
_CONTINUOUS_K = {2: 1.2, 3: 1.3, 4: 1.4}


def determinant_length(spans: Sequence[float]) -> float:
    """L_Φ [m] of EN 1991-2 6.4.5.3, Table 6.2: the span of a simply supported beam
    (case 5.1, one span); for a continuous beam of n spans k x L_m, L_m the mean span,
    k = 1.2, 1.3, 1.4, 1.5 for n = 2, 3, 4, >= 5, and at least the longest span (as
    the table is commonly quoted; verify against the code for a continuous deck)."""
    spans = [float(s) for s in spans]
    if len(spans) == 1:
        return spans[0]
    k = _CONTINUOUS_K.get(len(spans), 1.5)
    return max(k * float(np.mean(spans)), max(spans))


def figure_6_10_limits(span_m: float) -> tuple[float, float] | None:
    """(lower, upper) f1 limits [Hz] of EN 1991-2 Figure 6.10 for a span of 4..100 m
    (as commonly quoted: upper 94.76 L^-0.748; lower 80/L up to 20 m, 23.58 L^-0.592
    above), None outside that range."""
    if not 4.0 <= span_m <= 100.0:
        return None
    lower = 80.0 / span_m if span_m <= 20.0 else 23.58 * span_m ** -0.592
    return lower, 94.76 * span_m ** -0.748


# ------------------------------------------------------------------------ the spec
@dataclass(frozen=True)
class CheckSpec:
    """A validated check spec (format in the module docstring).

    Attributes
    ----------
    path, bridge_path : Path
        The spec and its beam file (absolute).
    bridge_text : str
        The beam file's text.
    material, deck, mass_scaling, maintenance : str
    line_speed_kmh, min_speed_kmh, speed_step_kmh : float
    trains : tuple of int
        HSLM-A numbers.
    mass_factors : tuple of float
    workers : int
    scheduler : str or None
    dt : float or None
    """

    path: Path
    bridge_path: Path
    bridge_text: str
    material: str
    line_speed_kmh: float
    min_speed_kmh: float = 144.0
    speed_step_kmh: float = 5.0
    trains: tuple[int, ...] = tuple(range(1, 11))
    deck: str = "ballasted"
    mass_factors: tuple[float, ...] = (0.9, 1.1)
    mass_scaling: str = "ballast"
    maintenance: str = "careful"
    workers: int = 1
    scheduler: str | None = None
    dt: float | None = None

    @property
    def name(self) -> str:
        return self.path.stem

    @property
    def max_speed_kmh(self) -> float:
        """1.2 x the line speed (EN 1991-2 6.4.6.2)."""
        return round(1.2 * self.line_speed_kmh, 10)

    @property
    def speeds_kmh(self) -> tuple[float, ...]:
        """The speeds of the check (module docstring)."""
        top = self.max_speed_kmh
        n = int(math.floor((top - self.min_speed_kmh) / self.speed_step_kmh + 1e-9)) + 1
        speeds = [round(self.min_speed_kmh + k * self.speed_step_kmh, 10) for k in range(n)]
        if top - speeds[-1] > 1e-6:
            speeds.append(top)
        return tuple(speeds)

    @property
    def acceleration_limit(self) -> float:
        return DECK_LIMITS[self.deck]


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or not value > 0:
        raise InputError(f"{where}: must be a finite number > 0, got {value!r}")
    return float(value)


def _trains(value: Any, where: str) -> tuple[int, ...]:
    if value == "hslm":
        return tuple(sorted(HSLM_A_TABLE))
    if not isinstance(value, list) or not value:
        raise InputError(f'{where}: must be "hslm" or a non-empty list like ["hslm_a1", '
                         f'"hslm_a5"], got {value!r}')
    names = {f"hslm_a{k}": k for k in HSLM_A_TABLE}
    out: list[int] = []
    for item in value:
        if not isinstance(item, str) or item.lower() not in names:
            raise InputError(f"{where}: unknown train {item!r}; choose from "
                             f"hslm_a1 .. hslm_a10 (or trains = \"hslm\")")
        if names[item.lower()] in out:
            raise InputError(f"{where}: train {item!r} is listed twice")
        out.append(names[item.lower()])
    return tuple(out)


def _choice(table: dict, key: str, choices: Sequence[str], default: str, at: str) -> str:
    value = table.get(key, default)
    if value not in choices:
        raise InputError(f"{at} {key}: must be one of {', '.join(choices)}, got {value!r}")
    return str(value)


def parse_check(text: str, path: str | Path) -> CheckSpec:
    """Validate a check spec's text (``path`` names it and resolves the beam file); the
    beam file is read and parsed here.

    Raises
    ------
    InputError
        One line ``"<spec>: [check] key: what is wrong"``.
    """
    path = Path(path)
    data = parse_toml(text, path)
    check_keys(data, ["check"], [], lambda k: f"{path}: [{k}]")
    table = data["check"]
    at = f"{path}: [check]"
    if not isinstance(table, dict):
        raise InputError(f"{at}: must be a table")
    check_keys(table, _REQUIRED, _OPTIONAL, lambda k: f"{at} {k}")
    bridge = table["bridge"]
    if not isinstance(bridge, str) or not bridge:
        raise InputError(f"{at} bridge: must be a beam file name, got {bridge!r}")
    bridge_path = (path.parent / bridge).resolve()
    if not bridge_path.is_file():
        raise InputError(f"{at} bridge: file not found: {bridge_path}")
    try:
        bridge_text = read_text(bridge_path, "beam bridge")
        parse_beam_bridge(bridge_text, bridge_path)
    except (InputError, FEModelError) as exc:
        raise InputError(f"{at} bridge: {' '.join(str(exc).split())}") from None
    material = table["material"]
    if material not in EN1991_DAMPING:
        raise InputError(f"{at} material: unknown EN 1991-2 Table 6.6 material "
                         f"{material!r}; choose from {', '.join(EN1991_DAMPING)}")
    line = _number(table["line_speed_kmh"], f"{at} line_speed_kmh")
    low = _number(table.get("min_speed_kmh", 144.0), f"{at} min_speed_kmh")
    step = _number(table.get("speed_step_kmh", 5.0), f"{at} speed_step_kmh")
    if low > 1.2 * line:
        raise InputError(f"{at} min_speed_kmh: {low:g} km/h is above 1.2 x line_speed_kmh "
                         f"= {1.2 * line:g} km/h")
    factors = table.get("mass_factors", [0.9, 1.1])
    if not isinstance(factors, list) or not factors:
        raise InputError(f"{at} mass_factors: must be a non-empty list of factors, got "
                         f"{factors!r}")
    mass = tuple(_number(f, f"{at} mass_factors") for f in factors)
    if len(set(mass)) != len(mass):
        raise InputError(f"{at} mass_factors: a factor is listed twice: {factors!r}")
    scheduler = table.get("scheduler")
    if scheduler is not None:
        scheduler = check_scheduler_address(scheduler, f"{at} scheduler")
    dt = table.get("dt")
    spec = CheckSpec(
        path=path, bridge_path=bridge_path, bridge_text=bridge_text, material=material,
        line_speed_kmh=line, min_speed_kmh=low, speed_step_kmh=step,
        trains=_trains(table.get("trains", "hslm"), f"{at} trains"),
        deck=_choice(table, "deck", tuple(DECK_LIMITS), "ballasted", at),
        mass_factors=mass,
        mass_scaling=_choice(table, "mass_scaling", _SCALING, "ballast", at),
        maintenance=_choice(table, "maintenance", _MAINTENANCE, "careful", at),
        workers=check_integer(table.get("workers", 1), f"{at} workers", 1),
        scheduler=scheduler, dt=None if dt is None else _number(dt, f"{at} dt"))
    if len(spec.speeds_kmh) * len(spec.trains) * len(spec.mass_factors) > 10_000:
        raise InputError(f"{at} speed_step_kmh: more than 10000 cases; use a larger step")
    return spec


def load_check(path: str | Path) -> CheckSpec:
    """Read and validate a check spec (see :func:`parse_check`)."""
    path = Path(path)
    return parse_check(read_text(path, "check spec"), path)


# --------------------------------------------------------------- bridge variants
def _factor_text(factor: float) -> str:
    return f"{factor:g}".replace("-", "m")


def variant_text(bridge_text: str, factor: float, scaling: str, where: str) -> str:
    """The beam file with the segments' ``ballast_mass`` (``scaling = "ballast"``) or
    ``mass`` and ``ballast_mass`` (``"all"``) times ``factor``."""
    data = tomllib.loads(bridge_text)
    beam = data["beam"]
    lines = [f"# {where}: mass variant x {factor:g} ({scaling})", "[beam]"]
    lines += [f"{k} = {toml_value(v)}" for k, v in beam.items()
              if k not in ("segment", "supports")]
    if "supports" in beam:
        lines += ["", "[beam.supports]"]
        lines += [f"{k} = {toml_value(v)}" for k, v in beam["supports"].items()]
    for segment in beam["segment"]:
        seg = dict(segment)
        seg["ballast_mass"] = float(seg.get("ballast_mass", 0.0)) * factor
        if scaling == "all":
            seg["mass"] = float(seg["mass"]) * factor
        lines += ["", "[[beam.segment]]"] + [f"{k} = {toml_value(v)}" for k, v in seg.items()]
    return "\n".join(lines) + "\n"


@dataclass(frozen=True, eq=False)
class InfluenceLine:
    """The static vertical deflection of the output point under a unit downward load
    moving over the deck (module docstring): node x [m], deflection [m/N] and slope
    d(deflection)/dx [1/N] at the deck nodes, Hermite-interpolated between them."""

    x: np.ndarray
    w: np.ndarray
    slope: np.ndarray

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Deflection [m/N] (downward positive) for a unit load at ``x`` (0 off the deck)."""
        x = np.asarray(x, dtype=float)
        out = np.zeros_like(x)
        on = (x >= self.x[0]) & (x <= self.x[-1])
        xs = x[on]
        i = np.clip(np.searchsorted(self.x, xs, side="right") - 1, 0, self.x.size - 2)
        h = self.x[i + 1] - self.x[i]
        s = (xs - self.x[i]) / h
        h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
        h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
        out[on] = (h00 * self.w[i] + h10 * h * self.slope[i] + h01 * self.w[i + 1]
                   + h11 * h * self.slope[i + 1])
        return out


def span_midspan_nodes(bridge: BeamBridge) -> tuple[int, ...]:
    """The deck node nearest the middle of each span."""
    x = bridge.model.nodes[bridge.deck_nodes, 0]
    mids = [0.5 * (a + b) for a, b in zip(bridge.support_x[:-1], bridge.support_x[1:])]
    return tuple(int(bridge.deck_nodes[np.argmin(np.abs(x - m))]) for m in mids)


def deck_points(bridge: BeamBridge) -> tuple[str, dict[str, float]]:
    """The ``[[output.point]]`` entries of the check (module docstring) and the x [m] of
    each point's history (``"deck_3_uz"`` -> x)."""
    model = bridge.model
    nodes = np.asarray(bridge.deck_nodes)
    x = model.nodes[nodes, 0]
    order = np.argsort(x)
    mids = set(span_midspan_nodes(bridge))
    supports = np.asarray(bridge.support_x, dtype=float)
    tol = 1e-9 * max(1.0, float(np.ptp(x)))
    lines: list[str] = []
    where: dict[str, float] = {}
    for k, node in enumerate(span_midspan_nodes(bridge)):
        lines += ["[[output.point]]", f'name = "span{k + 1}_mid"',
                  f"x = {toml_value(float(model.nodes[node, 0]))}", 'dofs = ["uz"]', ""]
        where[f"span{k + 1}_mid_uz"] = float(model.nodes[node, 0])
    j = 0
    for node, xn in zip(nodes[order], x[order]):
        if int(node) in mids or np.any(np.abs(supports - xn) <= tol):
            continue
        j += 1
        lines += ["[[output.point]]", f'name = "deck_{j}"', f"x = {toml_value(float(xn))}",
                  'dofs = ["uz"]', ""]
        where[f"deck_{j}_uz"] = float(xn)
    for name, xn in (("end_start", x.min()), ("end_end", x.max())):
        lines += ["[[output.point]]", f'name = "{name}"', f"x = {toml_value(float(xn))}",
                  'dofs = ["ry"]', ""]
    return "\n".join(lines), where


def influence_line(bridge: BeamBridge, node: int | None = None) -> InfluenceLine:
    """The influence line of the deflection of ``node`` (default: the first span's
    midspan; Maxwell–Betti: the deflection line of a unit load at that node)."""
    model = bridge.model
    node = span_midspan_nodes(bridge)[0] if node is None else node
    load = np.zeros(model.n_dof)
    load[int(model.dof(node, "uz"))] = -1.0    # 1 N downwards
    u = solve_static(model, load)
    nodes = np.asarray(bridge.deck_nodes)
    x = model.nodes[nodes, 0]
    order = np.argsort(x)
    nodes, x = nodes[order], x[order]
    w = -u[nodes * len(DOF_NAMES) + _UZ]                      # downward positive
    slope = u[nodes * len(DOF_NAMES) + _RY]     # d(-u_z)/dx = +r_y (u_z' = -r_y)
    return InfluenceLine(x, w, slope)


def static_deflection(line: InfluenceLine, train: AxleLoads,
                      step: float = CRAWL_STEP_M) -> float:
    """The largest static deflection [m] of the point of ``line`` as ``train`` crawls
    over the deck: max over the first axle's position of sum P_i eta(x_i)."""
    length = line.x[-1] - line.x[0]
    n = int(math.ceil((length + train.length) / step)) + 1
    first = line.x[0] + np.linspace(0.0, length + train.length, n)
    positions = first[:, None] - np.asarray(train.positions)[None, :]
    values = line(positions.ravel()).reshape(positions.shape) @ np.asarray(train.loads)
    return float(values.max())


@dataclass(frozen=True)
class _Variant:
    factor: float
    file: str                  # its name in inputs/
    text: str
    spans: tuple[float, ...]
    f_vertical: tuple[float, ...]
    required_hz: float
    lines: tuple[InfluenceLine, ...] = field(repr=False)   # per span midspan
    points: str = field(repr=False, default="")            # [[output.point]] entries
    point_x: dict[str, float] = field(repr=False, default_factory=dict)


def _variant(spec: CheckSpec, factor: float) -> _Variant:
    name = f"beam_mass_{_factor_text(factor)}.toml"
    text = variant_text(spec.bridge_text, factor, spec.mass_scaling, str(spec.bridge_path))
    where = f"{spec.path}: [check] bridge (mass x {factor:g})"
    try:
        bridge = parse_beam_bridge(text, name)
        modal = None
        for n in (30, 60, 120):
            modal = modal_analysis(bridge.model, n_modes=min(n, bridge.model.free_dofs.size - 2),
                                   deck_nodes=bridge.deck_nodes, half_width=bridge.half_width)
            f = modal.omega[[c == "vertical" for c in modal.mode_class]] / (2 * np.pi)
            if f.size >= 3:
                break
        lines = tuple(influence_line(bridge, node) for node in span_midspan_nodes(bridge))
    except FEModelError as exc:
        raise InputError(f"{where}: {' '.join(str(exc).split())}") from None
    f = np.sort(f)
    if f.size < 3:
        raise InputError(f"{where}: fewer than three vertical modes; refine "
                         "elements_per_span")
    spans = tuple(float(b - a) for a, b in zip(bridge.support_x[:-1], bridge.support_x[1:]))
    required = float(max(30.0, 1.5 * f[0], f[2]))
    return _Variant(factor, name, text, spans, tuple(float(v) for v in f[:3]), required,
                    lines, *deck_points(bridge))


# ------------------------------------------------------------------- the scenario
def _base_scenario(spec: CheckSpec, file: str, span: float, cutoff: float, dt: float,
                   train: int, speed: float, points: str) -> str:
    return "\n".join([
        f"# vbi check {spec.path.name}: base scenario of the EN 1991-2 6.4.6 check",
        "[bridge]", 'type = "beam"', f"file = {toml_value(file)}", 'damping = "modal"',
        f"material = {toml_value(spec.material)}", f"span = {toml_value(span)}",
        f"modes_cutoff_hz = {toml_value(cutoff)}", "", "[train]", 'kind = "hslm"',
        f"hslm = {train}", "", "[run]", f"speed_kmh = {toml_value(float(speed))}",
        f"dt = {toml_value(dt)}", 'solver = "condensed"', "", points])


def _sweep_text(spec: CheckSpec, variants: Sequence[_Variant]) -> str:
    """The sweep file; the speed is the FIRST key (the sweep's peaks.png plots against
    the first key that varies, which must be a number), the trains vary fastest."""
    return "\n".join([
        f"# vbi check {spec.path.name}: trains x speeds x mass variants",
        "[sweep]", 'scenario = "base.toml"', "", "[sweep.vary]",
        f'"{SPEED_KEY}" = {toml_value([float(s) for s in spec.speeds_kmh])}',
        f'"{FILE_KEY}" = {toml_value([v.file for v in variants])}',
        f'"{TRAIN_KEY}" = {toml_value(list(spec.trains))}', ""])


def default_dt(cutoff_hz: float, trains: Sequence[int], max_speed_kmh: float) -> float:
    """min(1/(10 f_cut), d_min/(10 v_max)) [s], rounded down to 4 significant digits."""
    d_min = min(float(np.diff(hslm_a(k).positions)[np.diff(hslm_a(k).positions) > 0].min())
                for k in trains)
    dt = min(1.0 / (10.0 * cutoff_hz), d_min / (10.0 * max_speed_kmh / 3.6))
    digits = 3 - int(math.floor(math.log10(dt)))
    return math.floor(dt * 10**digits) / 10**digits


# ---------------------------------------------------------------------- the check
@dataclass(frozen=True, eq=False)
class CheckResult:
    """The outcome of :func:`run_check`.

    Attributes
    ----------
    spec : CheckSpec
    rows : list of dict
        One per train x speed x mass variant (the columns of check.csv).
    table : list of dict
        The check rows: name, value, limit, unit, passed (None: informative), note.
    governing : dict
        Quantity -> the row (train, speed, mass factor, value) with the largest value.
    envelopes : list of dict
        Per mass factor and speed: the largest acceleration and ratio over the trains
        and the trains that give them.
    sweep : SweepResult
    files : tuple of Path
    """

    spec: CheckSpec
    rows: list[dict[str, Any]]
    table: list[dict[str, Any]]
    governing: dict[str, Any]
    envelopes: list[dict[str, Any]]
    sweep: SweepResult
    files: tuple[Path, ...]

    @property
    def n_failed_cases(self) -> int:
        return sum(r["status"] != "ok" for r in self.rows)

    @property
    def passed(self) -> bool:
        """Every check row (``"check": true``) passes; informative rows never fail."""
        return all(row["passed"] is True for row in self.table if row["check"])


#: the columns of check.csv: name, unit
COLUMNS = (("train", ""), ("coach_length_D", "m"), ("bogie_axle_spacing_d", "m"),
           ("axle_load_P", "kN"), ("speed_kmh", "km/h"), ("mass_factor", "-"),
           ("bridge_file", ""), ("f1", "Hz"), ("damping_ratio", "-"), ("status", ""),
           ("deck_acceleration", "m/s2"), ("deck_acceleration_x", "m"),
           ("acceleration_limit", "m/s2"), ("span", ""), ("y_dyn", "m"), ("y_stat", "m"),
           ("dynamic_ratio", "-"), ("phi_dyn", "-"),
           ("Phi2", "-"), ("Phi3", "-"), ("deck_end_rotation", "rad"), ("reason", ""))


def _nan_max(values: Sequence[float]) -> float:
    finite = [v for v in values if v is not None and math.isfinite(v)]
    return max(finite) if finite else float("nan")


def _resonances(spec: CheckSpec, f1: float) -> dict[str, list[float]]:
    """Predicted resonance speeds 3.6 f1 D / k [km/h] of each train inside the range."""
    top, low = spec.max_speed_kmh, spec.min_speed_kmh
    out = {}
    for k in spec.trains:
        D = HSLM_A_TABLE[k][1]
        speeds = [3.6 * f1 * D / i for i in range(1, 50)]
        out[f"HSLM-A{k}"] = [round(v, 3) for v in speeds if low <= v <= top]
    return out


def run_check(spec: CheckSpec, out_dir: str | Path, workers: int | None = None,
              scheduler: str | None = None, progress: bool = False,
              log: Callable[[str], None] | None = None) -> CheckResult:
    """Run the check of ``spec``: write the inputs, run the sweep, write check.csv,
    check.json and envelope.png into ``out_dir`` (module docstring).

    Raises
    ------
    InputError
        Bad ``workers``/``scheduler``, an output folder that cannot be written, a bridge
        whose modal analysis or static solution fails: before anything is written.
    """
    log = log or (lambda message: None)
    out_dir = Path(out_dir)
    where = str(spec.path)
    workers = check_integer(spec.workers if workers is None else workers,
                            f"{where}: --workers", 1)
    scheduler = spec.scheduler if scheduler is None else check_scheduler_address(
        scheduler, f"{where}: --scheduler")
    try:
        check_output_dir(out_dir, "--out")
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None
    variants = [_variant(spec, f) for f in spec.mass_factors]
    spans = variants[0].spans
    span = max(spans)
    zeta = en1991_damping_ratio(spec.material, span)
    cutoff = round(1.001 * max(v.required_hz for v in variants), 6)
    dt = spec.dt if spec.dt is not None else default_dt(cutoff, spec.trains,
                                                        spec.max_speed_kmh)
    # every input validated in memory before anything is written
    if len({v.points for v in variants}) != 1:  # the mass variants share the mesh
        raise InputError(f"{where}: the mass variants have different deck meshes")
    points = variants[0].points
    base = _base_scenario(spec, variants[0].file, span, cutoff, dt, spec.trains[0],
                          spec.speeds_kmh[0], points)
    inputs = out_dir / "inputs"
    for speed in (spec.speeds_kmh[0], spec.speeds_kmh[-1]):
        text = _base_scenario(spec, str(spec.bridge_path), span, cutoff, dt,
                              spec.trains[0], speed, points)
        try:
            parse_scenario(text, inputs / "base.toml")
        except InputError as exc:
            raise InputError(f"{where}: {' '.join(str(exc).split())}") from None
    log(f"{spec.name}: span(s) {', '.join(f'{s:g}' for s in spans)} m, zeta = "
        f"{100 * zeta:.3g} % (Table 6.6, {spec.material}, L = {span:g} m), modes up to "
        f"{cutoff:.4g} Hz, dt = {dt:g} s; f1 = "
        + ", ".join(f"{v.f_vertical[0]:.3f} Hz (mass x {v.factor:g})" for v in variants))
    inputs.mkdir(parents=True, exist_ok=True)
    for v in variants:
        write_text_atomically(inputs / v.file, v.text)
    write_text_atomically(inputs / "base.toml", base)
    sweep_path = inputs / "sweep.toml"
    sweep_text = _sweep_text(spec, variants)
    write_text_atomically(sweep_path, sweep_text)
    sweep = parse_sweep(sweep_text, sweep_path)
    result = run_sweep(sweep, out_dir / "sweep", workers=workers, scheduler=scheduler,
                       progress=progress, log=log)
    by_file = {v.file: v for v in variants}
    y_stat = {(v.file, k): tuple(static_deflection(line, hslm_a(k)) for line in v.lines)
              for v in variants for k in spec.trains}
    L_phi = determinant_length(spans)
    p2, p3 = phi2(L_phi), phi3(L_phi)
    rows = []
    for record in result.records:
        file, k, speed = (record.case.value(key) for key in (FILE_KEY, TRAIN_KEY, SPEED_KEY))
        v = by_file[file]
        n, D, d, P = HSLM_A_TABLE[k]
        peaks = (_case_peaks(record.output_peaks, len(spans), v.point_x)
                 if record.status == "ok" and record.output_peaks is not None else None)
        nan = float("nan")
        ys = y_stat[(file, k)]
        if peaks is not None:
            ratios = [y / s for y, s in zip(peaks["y_dyn"], ys)]
            span_k = int(np.argmax(ratios))
            y_dyn, ratio = peaks["y_dyn"][span_k], ratios[span_k]
        else:
            span_k, y_dyn, ratio = 0, nan, nan
        rows.append({"train": f"HSLM-A{k}", "coach_length_D": D, "bogie_axle_spacing_d": d,
                     "axle_load_P": P, "speed_kmh": float(speed), "mass_factor": v.factor,
                     "bridge_file": file, "f1": v.f_vertical[0], "damping_ratio": zeta,
                     "status": record.status,
                     "deck_acceleration": peaks["acceleration"] if peaks else nan,
                     "deck_acceleration_x": peaks["acceleration_x"] if peaks else nan,
                     "acceleration_limit": spec.acceleration_limit, "span": span_k + 1,
                     "y_dyn": y_dyn, "y_stat": ys[span_k], "dynamic_ratio": ratio,
                     "phi_dyn": ratio - 1.0, "Phi2": p2, "Phi3": p3,
                     "deck_end_rotation": peaks["end_rotation"] if peaks else nan,
                     "reason": record.reason})
    envelopes = _envelopes(rows)
    governing = {q: _governing(rows, q) for q in ("deck_acceleration", "y_dyn",
                                                  "dynamic_ratio", "deck_end_rotation")}
    table = _table(spec, rows, governing, variants, L_phi, p2, p3)
    resonance = {_factor_text(v.factor): _resonances(spec, v.f_vertical[0]) for v in variants}
    files: tuple[Path, ...] = (
        _write_csv(out_dir / "check.csv", rows),
        _write_figure(spec, rows, variants, p2, p3, out_dir / "envelope.png"))
    summary = {"format": "vbi-exudyn en1991 check 1", "spec": str(spec.path),
               "bridge": {"file": str(spec.bridge_path), "spans_m": list(spans),
                          "material": spec.material, "damping_ratio": zeta,
                          "damping_span_m": span, "modes_cutoff_hz": cutoff, "dt_s": dt,
                          "determinant_length_m": L_phi, "Phi2": p2, "Phi3": p3,
                          "output_points": "every deck node (acceleration), each "
                                           "span's midspan (deflection), the deck ends "
                                           "(rotation)",
                          "variants": [{"mass_factor": v.factor, "file": v.file,
                                        "mass_scaling": spec.mass_scaling,
                                        "vertical_frequencies_hz": list(v.f_vertical),
                                        "required_frequency_hz": v.required_hz}
                                       for v in variants]},
               "speeds_kmh": list(spec.speeds_kmh), "trains": [f"HSLM-A{k}" for k in spec.trains],
               "deck": spec.deck, "maintenance": spec.maintenance,
               "passed": all(r["passed"] is True for r in table if r["check"]), "table": table,
               "governing": governing, "envelopes": envelopes,
               "resonance_speeds_kmh": resonance,
               "train_peaks": train_peaks(rows, variants),
               "static_deflection_m": {f"{f}:HSLM-A{k}": list(y) for (f, k), y in
                                       y_stat.items()},
               "units": dict(COLUMNS), "sweep": str(out_dir / "sweep")}
    write_text_atomically(out_dir / "check.json", json_text(summary))
    files = files + (out_dir / "check.json",)
    return CheckResult(spec, rows, table, governing, envelopes, result, files)


def _case_peaks(output_peaks: dict[str, Any], n_spans: int,
                point_x: dict[str, float]) -> dict[str, Any]:
    """The check's peaks of one case from its output peaks (module docstring)."""
    points = output_peaks["points"]
    deck = {name: p for name, p in points.items()
            if name.startswith(("deck_", "span")) and name.endswith("_uz")}
    name = max(deck, key=lambda n: deck[n]["acceleration"]["abs_max"])
    return {"acceleration": deck[name]["acceleration"]["abs_max"],
            "acceleration_x": point_x.get(name, float("nan")),
            "y_dyn": [points[f"span{k + 1}_mid_uz"]["displacement"]["abs_max"]
                      for k in range(n_spans)],
            "end_rotation": max(points[f"{end}_ry"]["displacement"]["abs_max"]
                                for end in ("end_start", "end_end"))}


def _governing(rows: list[dict[str, Any]], quantity: str) -> dict[str, Any] | None:
    ok = [r for r in rows if r["status"] == "ok" and math.isfinite(r[quantity])]
    if not ok:
        return None
    best = max(ok, key=lambda r: r[quantity])
    return {"value": best[quantity], "train": best["train"], "speed_kmh": best["speed_kmh"],
            "mass_factor": best["mass_factor"]}


def train_peaks(rows: list[dict[str, Any]], variants: Sequence[_Variant]
                ) -> list[dict[str, Any]]:
    """Per mass variant and train: the speed of its largest deck acceleration and the
    predicted resonance 3.6 f1 D / k inside the speed range nearest to it (f1 of the
    variant, D the coach length; ``k`` and the difference in km/h; None when no
    resonance of the train lies in the range; ``at_range_end``: the peak is at the lowest
    or highest speed, the flank of a resonance outside the range), the check of the
    resonance formula."""
    out = []
    for v in variants:
        trains = dict.fromkeys(r["train"] for r in rows if r["mass_factor"] == v.factor)
        for train in trains:
            mine = [r for r in rows if r["mass_factor"] == v.factor and r["train"] == train
                    and r["status"] == "ok" and math.isfinite(r["deck_acceleration"])]
            if not mine:
                continue
            best = max(mine, key=lambda r: r["deck_acceleration"])
            f1, D = v.f_vertical[0], best["coach_length_D"]
            speeds = [r["speed_kmh"] for r in mine]
            inside = [(3.6 * f1 * D / k, k) for k in range(1, 50)
                      if min(speeds) <= 3.6 * f1 * D / k <= max(speeds)]
            entry = {"mass_factor": v.factor, "train": train, "f1_hz": f1,
                     "coach_length_m": D, "speed_kmh": best["speed_kmh"],
                     "deck_acceleration": best["deck_acceleration"], "k": None,
                     "predicted_kmh": None, "difference_kmh": None,
                     "at_range_end": best["speed_kmh"] in (min(speeds), max(speeds))}
            if inside:   # else: no resonance of this train in the range (a flank's end)
                predicted, k = min(inside, key=lambda pk: abs(best["speed_kmh"] - pk[0]))
                entry.update(k=k, predicted_kmh=predicted,
                             difference_kmh=best["speed_kmh"] - predicted)
            out.append(entry)
    return out


def _envelopes(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    keys = sorted({(r["mass_factor"], r["speed_kmh"]) for r in rows})
    for factor, speed in keys:
        here = [r for r in rows if r["mass_factor"] == factor and r["speed_kmh"] == speed
                and r["status"] == "ok"]
        entry: dict[str, Any] = {"mass_factor": factor, "speed_kmh": speed}
        for q in ("deck_acceleration", "dynamic_ratio"):
            best = max(here, key=lambda r: r[q]) if here else None
            entry[q] = best[q] if best else None
            entry[f"{q}_train"] = best["train"] if best else None
        out.append(entry)
    return out


def _table(spec: CheckSpec, rows: list[dict[str, Any]], governing: dict[str, Any],
           variants: Sequence[_Variant], L_phi: float, p2: float,
           p3: float) -> list[dict[str, Any]]:
    def where(q: str) -> str:
        g = governing[q]
        return "" if g is None else (f"{g['train']} at {g['speed_kmh']:g} km/h, mass x "
                                     f"{g['mass_factor']:g}")

    def row(name: str, value: float | None, limit: float | None, unit: str,
            check: bool, note: str) -> dict[str, Any]:
        passed = None
        if value is not None and limit is not None and math.isfinite(value):
            passed = bool(value <= limit)
        return {"name": name, "value": value, "limit": limit, "unit": unit,
                "passed": passed, "check": check, "note": note}

    acc = governing["deck_acceleration"]["value"] if governing["deck_acceleration"] else None
    ratio = governing["dynamic_ratio"]["value"] if governing["dynamic_ratio"] else None
    rotation = (governing["deck_end_rotation"]["value"] if governing["deck_end_rotation"]
                else None)
    chosen, other = (("Phi2", p2), ("Phi3", p3)) if spec.maintenance == "careful" \
        else (("Phi3", p3), ("Phi2", p2))
    table = [
        row("deck_acceleration", acc, spec.acceleration_limit, "m/s2", True,
            f"EN 1990 A2.4.4.2.1, {spec.deck}; {where('deck_acceleration')}"),
        row(f"dynamic_ratio_vs_{chosen[0]}", ratio, chosen[1], "-", True,
            f"y_dyn/y_stat = 1 + phi'_dyn vs {chosen[0]} (EN 1991-2 6.4.5.2, L_Phi = "
            f"{L_phi:g} m); {where('dynamic_ratio')}"),
        row(f"dynamic_ratio_vs_{other[0]}", ratio, other[1], "-", False,
            f"informative ({'standard' if other[0] == 'Phi3' else 'careful'} maintenance)"),
        row("deck_end_rotation", rotation, None, "rad", False,
            f"informative envelope of both deck ends; {where('deck_end_rotation')}"),
    ]
    for v in variants:
        limits = figure_6_10_limits(max(v.spans))
        inside = None if limits is None else bool(limits[0] <= v.f_vertical[0] <= limits[1])
        note = ("span outside 4..100 m" if limits is None else
                f"Figure 6.10 band {limits[0]:.3g}..{limits[1]:.3g} Hz: "
                + ("inside" if inside else "OUTSIDE"))
        table.append({"name": f"f1_limits_mass_{_factor_text(v.factor)}",
                      "value": v.f_vertical[0], "limit": None, "unit": "Hz",
                      "passed": None, "check": False, "note": f"informative; {note}"})
    n_failed = sum(r["status"] != "ok" for r in rows)
    table.append({"name": "cases", "value": n_failed, "limit": 0, "unit": "failed",
                  "passed": n_failed == 0, "check": True,
                  "note": f"{len(rows) - n_failed} of {len(rows)} cases ok"})
    return table


def _csv_value(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, float) and not math.isfinite(value):
        return ""
    return value


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> Path:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([f"{name} [{unit}]" if unit else name for name, unit in COLUMNS])
    for r in rows:
        writer.writerow([_csv_value(r[name]) for name, _ in COLUMNS])
    write_text_atomically(path, buffer.getvalue())
    return path


def _write_figure(spec: CheckSpec, rows: list[dict[str, Any]], variants: Sequence[_Variant],
                  p2: float, p3: float, path: Path) -> Path:
    series = []
    for v in variants:
        for k in spec.trains:
            mine = sorted((r for r in rows if r["train"] == f"HSLM-A{k}"
                           and r["mass_factor"] == v.factor), key=lambda r: r["speed_kmh"])
            label = f"HSLM-A{k}" + (f", mass x {v.factor:g}" if len(variants) > 1 else "")
            series.append(EnvelopeSeries(
                label=label, group=f"HSLM-A{k}", variant=variants.index(v),
                speeds_kmh=np.array([r["speed_kmh"] for r in mine]),
                acceleration=np.array([r["deck_acceleration"] for r in mine]),
                ratio=np.array([r["dynamic_ratio"] for r in mine]),
                rotation=np.array([r["deck_end_rotation"] for r in mine])))
    f1 = variants[0].f_vertical[0]
    resonances = {name: speeds for name, speeds in _resonances(spec, f1).items()}
    return envelope_figure(series, spec.acceleration_limit, {"Φ2": p2, "Φ3": p3},
                           resonances, path,
                           title=f"{spec.name}: EN 1991-2 6.4.6 (f1 = {f1:.3g} Hz, mass x "
                                 f"{variants[0].factor:g} for the resonance marks)")


def check_table_text(result: CheckResult) -> str:
    """The check table as text (one line per row, then PASS or FAIL)."""
    lines = [f"{'check':<28} {'value':>12} {'limit':>10} {'unit':<7} result  note"]
    for r in result.table:
        value = "not computed" if r["value"] is None else f"{r['value']:.4g}"
        limit = "" if r["limit"] is None else f"{r['limit']:.4g}"
        verdict = {True: "pass", False: "FAIL", None: "-"}[r["passed"]]
        lines.append(f"{r['name']:<28} {value:>12} {limit:>10} {r['unit']:<7} "
                     f"{verdict:<7} {r['note']}")
    lines.append("check: " + ("PASS" if result.passed else "FAIL"))
    return "\n".join(lines)
