"""Parametric sweeps: the cases of a base scenario with some keys varied, run in parallel.

A run is a pure function of its scenario text (DESIGN.md), so a sweep is a list of
scenario texts: the base scenario with the swept keys overridden, one text per case of
the cartesian product. The texts are shipped to a process pool; every finished case is
written once, atomically, to ``<out>/cases/<case_id>.json``, so an interrupted sweep
resumes where it stopped.

Sweep file (TOML)::

    [sweep]
    scenario = "paper_fig3_ten.toml"   # base scenario, relative to this file (required)
    workers = 2                        # process pool size                          [1]

    [sweep.set]                        # optional: keys set in every case
    "run.solver" = "condensed"

    [sweep.vary]                       # required: the cartesian product of these keys
    "run.speed_kmh" = {start = 100.0, stop = 350.0, step = 10.0}   # stop included
    "irregularity.seed" = [1, 2]       # or an explicit list of values

Keys are ``"table.key"`` names of the scenario format (:mod:`vbi_exudyn.scenario`); the
unquoted dotted form ``run.speed_kmh = ...`` means the same. The last key varies
fastest. A range is ``start, start + step, ...`` up to ``stop`` (integers if all three are
integers). File names in the base scenario (``bridge.parameters``, ``irregularity.file``)
become absolute paths in the case texts, so each case text is a scenario that
``vbi run`` runs from anywhere; file names set by the sweep resolve against the sweep
file. Everything is validated before anything runs: every case text goes through
:func:`~vbi_exudyn.scenario.parse_scenario`, and a problem is one line naming the sweep
file and the key (:class:`~vbi_exudyn.errors.InputError`).

Cases and outputs
-----------------
Case ids are the case number and the swept values, e.g. ``007_speed_kmh=135``. Each case
JSON holds the case's parameters, its scenario text, seeds, package versions, solver,
wall time, status (``"ok"`` | ``"failed"``) with a one-line reason, and the peaks of
:data:`PEAK_UNITS`. A case fails if building or solving its problem raises (the message
is the reason), or if the rigid-contact assumption breaks anywhere in the run (a wheel
unloads, P <= 0, or a wheelset slides, abs(Q) > mu P: :func:`vbi_exudyn.safety.contact_events`);
its peaks are then kept for diagnosis but it is not a valid result. A failed case does
not stop the others.

After all cases: ``sweep.csv`` (one row per case: parameters, peaks, units in the header),
``sweep.json`` (the sweep, the predicted resonance speeds and every case record) and,
when the only swept key is ``run.speed_kmh``, ``fig5.png`` (the paper's Fig. 5: peak
midspan displacement and vehicle-1 car-body acceleration against speed, with the
predicted resonance speeds of :func:`vbi_exudyn.resonance.resonance_speeds`).

Resume: a case whose JSON exists is skipped (also when it failed: runs are
deterministic), unless ``force``. An existing JSON written for a different scenario text
(the sweep or its base changed) is an input error, so one folder never mixes inputs.
"""
from __future__ import annotations

import copy
import csv
import io
import itertools
import json
import math
import os
import re
import sys
import tempfile
import tomllib
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from bridge_fem.errors import FEModelError
from vbi_exudyn.datafile import check_keys, read_toml
from vbi_exudyn.errors import InputError
from vbi_exudyn.jsonout import json_text
from vbi_exudyn.resonance import ResonanceSpeeds, resonance_speeds

#: The peaks recorded for every case, with their units. ``midspan_*``: the bridge's
#: midspan output point over the whole run (as summary.json of ``vbi run``); ``uplift``
#: is the largest upward displacement (0 if it never rises). Car-body accelerations are
#: the largest of centre and above both bogies while the vehicle is on the bridge, of
#: vehicle 1 or of all vehicles; derailment and offload factors are the maxima over the
#: wheels on the bridge (:func:`vbi_exudyn.safety.safety_summary`); the step counts are
#: those of :func:`vbi_exudyn.safety.contact_events` over the whole run.
PEAK_UNITS = {
    "midspan_uz_max": "m",
    "midspan_uz_uplift": "m",
    "midspan_az_max": "m/s2",
    "carbody_az_max_vehicle1": "m/s2",
    "carbody_az_max": "m/s2",
    "carbody_ay_max": "m/s2",
    "derailment_factor_max": "-",
    "offload_factor_max": "-",
    "unloading_steps": "steps",
    "sliding_steps": "steps",
}
#: Units of the numeric scenario keys (CSV headers).
KEY_UNITS = {
    "run.speed_kmh": "km/h", "run.dt": "s", "run.run_in": "m", "run.tail": "s",
    "bridge.modes_cutoff_hz": "Hz", "bridge.rail_transition": "m",
    "irregularity.min_wavelength": "m", "irregularity.max_wavelength": "m",
    "irregularity.ramp_length": "m", "wind.mean_speed": "m/s", "wind.deck_height": "m",
    "wind.dt": "s",
}
SPEED_KEY = "run.speed_kmh"
_FILE_KEYS = (("bridge", "parameters"), ("irregularity", "file"))
_RANGE_KEYS = ("start", "stop", "step")


class SweepAborted(RuntimeError):
    """The sweep stopped before all cases ran (a worker process died)."""


# ------------------------------------------------------------------ the sweep spec
@dataclass(frozen=True)
class SweepCase:
    """One case of a sweep.

    Attributes
    ----------
    index : int
        0-based position in the cartesian product.
    case_id : str
        Stable file-name-safe id: the index and the swept values.
    parameters : tuple of (str, object)
        The swept ``"table.key"`` names and this case's values (TOML types).
    scenario_text : str
        The case's full scenario (TOML) text.
    """

    index: int
    case_id: str
    parameters: tuple
    scenario_text: str

    def value(self, key: str):
        """This case's value of the swept key ``key``."""
        return dict(self.parameters)[key]


@dataclass(frozen=True)
class Sweep:
    """A validated sweep file (format in the module docstring).

    Attributes
    ----------
    path : Path
        The sweep file.
    base_path : Path
        The base scenario (absolute).
    vary : tuple of (str, tuple)
        Swept keys and their values, in file order.
    fixed : tuple of (str, object)
        Keys set in every case (``[sweep.set]``).
    workers : int
        Process pool size from the file, >= 1.
    cases : tuple of SweepCase
    """

    path: Path
    base_path: Path
    vary: tuple
    fixed: tuple
    workers: int
    cases: tuple

    @property
    def name(self) -> str:
        return self.path.stem

    @property
    def varying(self) -> tuple:
        """The swept keys with more than one value."""
        return tuple(key for key, values in self.vary if len(values) > 1)

    @property
    def is_speed_sweep(self) -> bool:
        """True when ``run.speed_kmh`` is the only key that varies (Fig. 5)."""
        return self.varying == (SPEED_KEY,)


def _dotted(table: dict, where: str) -> dict:
    """``{"run.speed_kmh": v}`` from both the quoted and the unquoted dotted form."""
    out = {}
    for key, value in table.items():
        if "." not in key and isinstance(value, dict):
            items = {f"{key}.{sub}": v for sub, v in value.items()}
        else:
            items = {key: value}
        for name, v in items.items():
            parts = name.split(".")
            if len(parts) != 2 or not all(parts):
                raise InputError(f'{where} "{name}": must name a scenario key as '
                                 '"table.key" (e.g. "run.speed_kmh")')
            out[name] = v
    return out


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _range_values(spec: dict, where: str) -> tuple:
    check_keys(spec, _RANGE_KEYS, (), lambda k: f"{where} {k}")
    start, stop, step = (spec[k] for k in _RANGE_KEYS)
    for k in _RANGE_KEYS:
        if not _is_number(spec[k]) or not math.isfinite(spec[k]):
            raise InputError(f"{where} {k}: must be a number, got {spec[k]!r}")
    if not step > 0:
        raise InputError(f"{where} step: must be > 0, got {step!r}")
    if stop < start:
        raise InputError(f"{where}: empty range (stop {stop!r} < start {start!r})")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > 100_000:
        raise InputError(f"{where}: {n} values; at most 100000")
    if all(isinstance(spec[k], int) for k in _RANGE_KEYS):
        return tuple(start + k * step for k in range(n))
    return tuple(round(start + k * step, 10) for k in range(n))


def _values(value, where: str) -> tuple:
    if isinstance(value, dict):
        return _range_values(value, where)
    if not isinstance(value, list):
        raise InputError(f"{where}: must be a list of values or a {{start, stop, step}} "
                         f"range, got {value!r}")
    if not value:
        raise InputError(f"{where}: empty list (the sweep would have no case)")
    for v in value:
        if isinstance(v, dict):
            raise InputError(f"{where}: values must not be tables, got {v!r}")
    seen = []
    for v in value:
        if v in seen:
            raise InputError(f"{where}: value {v!r} is listed twice")
        seen.append(v)
    return tuple(value)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}"
                               for k, v in value.items()) + "}"
    raise InputError(f"value {value!r}: cannot be written to a scenario file")


def _toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


def scenario_toml(data: dict, header: str = "") -> str:
    """TOML text of a scenario's data (tables of values), with ``header`` comment lines.

    ``tomllib.loads`` of the text gives ``data`` back.
    """
    lines = [f"# {line}" for line in header.splitlines()]
    tables = {k: v for k, v in data.items() if isinstance(v, dict)}
    lines += [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in data.items() if k not in tables]
    for name, table in tables.items():
        lines += ["", f"[{_toml_key(name)}]"]
        lines += [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def _case_id(index: int, n_cases: int, parameters: tuple) -> str:
    last = [key.split(".")[1] for key, _ in parameters]
    parts = [f"{index:0{max(3, len(str(n_cases - 1)))}d}"]
    for (key, value), short in zip(parameters, last):
        name = short if last.count(short) == 1 else key
        if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
            text = str(int(value))
        elif isinstance(value, list):
            text = "-".join(map(str, value))
        elif isinstance(value, bool):
            text = "true" if value else "false"
        else:
            text = str(value)
        parts.append(f"{name}={re.sub(r'[^A-Za-z0-9._+-]', '-', text)}")
    return "_".join(parts)


def _absolute_file(table: str, key: str, value, folder: Path):
    """``value`` unchanged, except a file name of the scenario format made absolute
    (relative to ``folder``)."""
    if (table, key) in _FILE_KEYS and isinstance(value, str) and value:
        return str((folder / value).resolve())
    return value


def parse_sweep(text: str, path) -> Sweep:
    """Validate a sweep file's text and build every case's scenario text.

    Parameters
    ----------
    text : str
        The sweep TOML.
    path : str or Path
        The sweep file (names it in messages; the base scenario resolves against it).

    Raises
    ------
    InputError
        One line ``"<sweep file>: [sweep...] key: what is wrong"``; a case the scenario
        parser rejects is reported as ``"<sweep file>: case <id>: <scenario message>"``.
    """
    from vbi_exudyn.scenario import parse_scenario

    path = Path(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: invalid TOML: {' '.join(str(exc).split())}") from None
    check_keys(data, ["sweep"], [], lambda k: f"{path}: [{k}]")
    table = data["sweep"]
    if not isinstance(table, dict):
        raise InputError(f"{path}: [sweep]: must be a table")
    check_keys(table, ["scenario", "vary"], ["workers", "set"],
               lambda k: f"{path}: [sweep] {k}")
    workers = table.get("workers", 1)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"{path}: [sweep] workers: must be an integer >= 1, got {workers!r}")
    base = table["scenario"]
    if not isinstance(base, str) or not base:
        raise InputError(f"{path}: [sweep] scenario: must be a file name, got {base!r}")
    base_path = (path.parent / base).resolve()
    if not base_path.is_file():
        raise InputError(f"{path}: [sweep] scenario: file not found: {base_path}")
    base_data = read_toml(base_path)
    for name in ("vary", "set"):
        if not isinstance(table.get(name, {}), dict):
            raise InputError(f"{path}: [sweep.{name}]: must be a table")
    vary = _dotted(table["vary"], f"{path}: [sweep.vary]")
    if not vary:
        raise InputError(f"{path}: [sweep.vary]: no key to vary (the sweep would have no case)")
    fixed = _dotted(table.get("set", {}), f"{path}: [sweep.set]")
    for key, value in fixed.items():
        if isinstance(value, dict):
            raise InputError(f'{path}: [sweep.set] "{key}": must be a value, got a table')
        if key in vary:
            raise InputError(f'{path}: [sweep.set] "{key}": is also in [sweep.vary]')
    vary = tuple((key, _values(value, f'{path}: [sweep.vary] "{key}"'))
                 for key, value in vary.items())
    for table_name, key_name in _FILE_KEYS:
        if isinstance(base_data.get(table_name), dict) and key_name in base_data[table_name]:
            base_data[table_name][key_name] = _absolute_file(
                table_name, key_name, base_data[table_name][key_name], base_path.parent)
    combos = list(itertools.product(*(values for _, values in vary)))
    cases = []
    for index, combo in enumerate(combos):
        parameters = tuple((key, value) for (key, _), value in zip(vary, combo))
        case_id = _case_id(index, len(combos), parameters)
        case_data = copy.deepcopy(base_data)
        overrides = dict(fixed) | dict(parameters)
        for key, value in overrides.items():
            table_name, key_name = key.split(".")
            target = case_data.setdefault(table_name, {})
            if not isinstance(target, dict):
                raise InputError(f'{path}: "{key}": [{table_name}] of {base_path} is not a '
                                 "table")
            target[key_name] = _absolute_file(table_name, key_name, value, path.parent)
        header = "\n".join([f"sweep case {case_id}"]
                           + [f"{k} = {_toml_value(v)}" for k, v in overrides.items()])
        case_text = scenario_toml(case_data, header)
        try:
            parse_scenario(case_text, base_path)
        except InputError as exc:
            raise InputError(f"{path}: case {case_id}: {exc}") from None
        cases.append(SweepCase(index, case_id, parameters, case_text))
    return Sweep(path=path, base_path=base_path, vary=vary, fixed=tuple(fixed.items()),
                 workers=workers, cases=tuple(cases))


def load_sweep(path) -> Sweep:
    """Read and validate a sweep file (see :func:`parse_sweep`)."""
    from vbi_exudyn.scenario import read_input_file

    path = Path(path)
    return parse_sweep(read_input_file(path, "sweep"), path)


# ------------------------------------------------------------------- one case
def _midspan_uz_name(result) -> str:
    for name in ("midspan_centre_uz", "midspan_uz"):
        if name in result.bridge_point_names:
            return name
    raise InputError(f"no midspan output point in the result: {list(result.bridge_point_names)}")


def case_peaks(result) -> dict:
    """The peaks of :data:`PEAK_UNITS` of one :class:`~vbi_exudyn.result.SimulationResult`
    (name -> float in the units there; the step counts as int)."""
    from vbi_exudyn.safety import safety_summary

    indices = safety_summary(result)
    name = _midspan_uz_name(result)
    uz, _ = result.bridge_point(name)
    on = result.on_bridge[:, 0, :].any(axis=1)              # vehicle 1 on the bridge
    az_first = np.abs(result.carbody_acceleration[:, 0, :, 1])
    events = indices["contact_events"]
    return {
        "midspan_uz_max": indices[f"bridge_{name}_displacement"]["peak"],
        "midspan_uz_uplift": max(0.0, float(uz.max())),
        "midspan_az_max": indices[f"bridge_{name}_acceleration"]["peak"],
        "carbody_az_max_vehicle1": float(az_first[on].max()) if on.any() else 0.0,
        "carbody_az_max": indices["carbody_vertical_acceleration"]["peak"],
        "carbody_ay_max": indices["carbody_lateral_acceleration"]["peak"],
        "derailment_factor_max": indices["derailment_factor"]["peak"],
        "offload_factor_max": indices["offload_factor"]["peak"],
        "unloading_steps": int(events["unloading_steps"]),
        "sliding_steps": int(events["sliding_steps"]),
    }


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def write_atomically(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same folder and
    :func:`os.replace`, so readers see the old file or the whole new one, never a part."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def run_case(case: SweepCase, base_path: str, cases_dir: str,
             save_results: bool = False) -> dict:
    """Run one case and write ``<cases_dir>/<case_id>.json`` (and ``.h5`` with
    ``save_results``). Never raises for a failing case: the record says why.

    Returns
    -------
    dict
        The JSON record (module docstring).
    """
    from vbi_exudyn.result import package_versions, write_result
    from vbi_exudyn.safety import contact_events
    from vbi_exudyn.scenario import build_problem, parse_scenario, solve

    record = {"format": "vbi-exudyn sweep case 1", "case_id": case.case_id,
              "index": case.index, "parameters": dict(case.parameters), "status": "ok",
              "reason": "", "scenario_text": case.scenario_text, "seeds": {},
              "solver": None, "versions": package_versions(), "n_steps": None,
              "wall_time": None, "peaks": None, "units": PEAK_UNITS}
    folder = Path(cases_dir)
    try:
        scenario = parse_scenario(case.scenario_text, Path(base_path))
        record["seeds"] = {"irregularity": scenario.seed,
                           "wind": scenario.wind["seed"] if scenario.wind else None}
        record["solver"] = scenario.solver
        problem = build_problem(scenario)
        record["n_steps"] = problem.n_steps
        result = solve(problem, scenario.solver)
        record["wall_time"] = result.wall_time
        record["versions"] = result.versions
        peaks = record["peaks"] = case_peaks(result)
        if save_results:
            write_result(folder / f"{case.case_id}.h5", result)
        if peaks["unloading_steps"] + peaks["sliding_steps"]:
            first = contact_events(result)[0]
            record["status"] = "failed"
            record["reason"] = (f"rigid contact broken: {peaks['unloading_steps']} unloading "
                                f"and {peaks['sliding_steps']} sliding steps; first at "
                                f"{first.describe()}")
    except (InputError, FEModelError) as exc:
        record["status"], record["reason"] = "failed", _one_line(exc)
    except Exception as exc:  # a case must not kill the sweep; keep the traceback
        record["status"] = "failed"
        record["reason"] = _one_line(f"{type(exc).__name__}: {exc}")
        record["traceback"] = traceback.format_exc()
    write_atomically(folder / f"{case.case_id}.json", json_text(record))
    return record


# ------------------------------------------------------------------- the sweep run
@dataclass(frozen=True)
class CaseRecord:
    """The outcome of one case (what its JSON holds).

    Attributes
    ----------
    case : SweepCase
    status : {'ok', 'failed'}
    reason : str
        One line; empty when ok.
    peaks : dict or None
        :data:`PEAK_UNITS` names -> values (None if the case failed before solving).
    seeds : dict
        Irregularity and wind seeds.
    solver : str or None
    wall_time : float or None
        Time integration wall time [s].
    computed : bool
        False when the record was read from an earlier run (resume).
    """

    case: SweepCase
    status: str
    reason: str
    peaks: dict | None
    seeds: dict
    solver: str | None
    wall_time: float | None
    computed: bool

    @classmethod
    def from_json(cls, case: SweepCase, data: dict, computed: bool) -> "CaseRecord":
        return cls(case, data["status"], data["reason"], data["peaks"], data["seeds"],
                   data["solver"], data["wall_time"], computed)


@dataclass(frozen=True, eq=False)
class SweepResult:
    """The outcome of :func:`run_sweep`.

    Attributes
    ----------
    sweep : Sweep
    out_dir : Path
    records : tuple of CaseRecord
        In case order.
    resonance : ResonanceSpeeds or None
        Predicted from the first case when no bridge or train key is swept.
    files : tuple of Path
        The summary files written (sweep.csv, sweep.json[, fig5.png]).
    """

    sweep: Sweep
    out_dir: Path
    records: tuple
    resonance: ResonanceSpeeds | None
    files: tuple

    @property
    def n_skipped(self) -> int:
        """Cases read from an earlier run instead of computed."""
        return sum(not r.computed for r in self.records)

    @property
    def failed(self) -> tuple:
        """The failed cases' records."""
        return tuple(r for r in self.records if r.status != "ok")

    def parameter(self, key: str) -> np.ndarray:
        """Values of the swept key ``key``, one per case."""
        return np.array([r.case.value(key) for r in self.records])

    def peak(self, name: str) -> np.ndarray:
        """Peak ``name`` of :data:`PEAK_UNITS` per case (units there); NaN where a case
        failed before solving."""
        if name not in PEAK_UNITS:
            raise InputError(f"peak: unknown {name!r}; choose from {list(PEAK_UNITS)}")
        return np.array([np.nan if r.peaks is None else r.peaks[name] for r in self.records],
                        dtype=float)

    def peak_case(self, name: str) -> CaseRecord:
        """The ok case with the largest peak ``name``."""
        ok = [r for r in self.records if r.status == "ok"]
        if not ok:
            raise InputError("peak_case: no case succeeded")
        return max(ok, key=lambda r: r.peaks[name])


def _existing_records(sweep: Sweep, cases_dir: Path, force: bool) -> dict:
    """Case index -> JSON data of the cases done by an earlier run (validated)."""
    done = {}
    if force or not cases_dir.is_dir():
        return done
    for case in sweep.cases:
        path = cases_dir / f"{case.case_id}.json"
        if not path.is_file():
            continue
        try:
            data = json.loads(path.read_text())
            text = data["scenario_text"]
        except (OSError, ValueError, KeyError, TypeError):
            continue  # unreadable: compute the case again
        if text != case.scenario_text:
            raise InputError(f"{path}: was computed for another scenario text (the sweep or "
                             "its base scenario changed); use --force or another --out")
        done[case.index] = data
    return done


def _predict(sweep: Sweep) -> tuple[ResonanceSpeeds | None, str]:
    """Resonance speeds from the first case (also puts its modal basis in the cache
    before the workers start), unless a bridge or train key is swept."""
    from vbi_exudyn.scenario import build_problem, parse_scenario

    if any(key.split(".")[0] in ("bridge", "train") for key in sweep.varying):
        return None, "resonance speeds: not predicted (the bridge or the train is swept)"
    try:
        problem = build_problem(parse_scenario(sweep.cases[0].scenario_text, sweep.base_path))
        prediction = resonance_speeds(problem)
    except (InputError, FEModelError) as exc:
        return None, f"resonance speeds: not predicted ({_one_line(exc)})"
    return prediction, prediction.describe()


def _run_cases(pending: list, args: tuple, workers: int, progress: bool, name: str):
    """Yield ``(case, record)`` as the cases finish: in this process for one worker,
    else in a process pool; a tqdm bar of the cases on stderr with ``progress``."""
    from tqdm import tqdm

    if workers == 1 or len(pending) <= 1:
        with tqdm(total=len(pending), desc=name, unit="case", file=sys.stderr,
                  disable=not progress) as bar:
            for case in pending:
                yield case, run_case(case, *args)
                bar.update(1)
        return
    with ProcessPoolExecutor(max_workers=min(workers, len(pending))) as pool:
        try:
            # submitting starts the worker processes: before the bar's monitor thread
            futures = {pool.submit(run_case, case, *args): case for case in pending}
            with tqdm(total=len(pending), desc=name, unit="case", file=sys.stderr,
                      disable=not progress) as bar:
                for future in as_completed(futures):
                    yield futures[future], future.result()
                    bar.update(1)
        except BrokenProcessPool as exc:
            raise SweepAborted(f"a worker process died ({exc}); the finished cases are "
                               f"in {args[1]}: run again to resume") from None
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def run_sweep(sweep: Sweep, out_dir, workers: int | None = None, force: bool = False,
              save_results: bool = False, progress: bool = False,
              log: Callable[[str], None] | None = None) -> SweepResult:
    """Run every case of a sweep not done yet, then write the summary files.

    Parameters
    ----------
    sweep : Sweep
    out_dir : str or Path
        Output folder (``cases/``, sweep.csv, sweep.json, fig5.png).
    workers : int, optional
        Process pool size (default ``sweep.workers``); 1 runs the cases in this process.
    force : bool
        Recompute cases whose JSON exists.
    save_results : bool
        Also write each case's results.h5 as ``cases/<case_id>.h5``.
    progress : bool
        tqdm bar of the cases on stderr.
    log : callable, optional
        Receives progress messages (skipped cases, predicted speeds).

    Raises
    ------
    InputError
        Bad ``workers``, ``out_dir`` not a folder, or stale case files (before anything
        is written).
    SweepAborted
        A worker process died (finished cases are kept; run again to resume).
    """
    log = log or (lambda message: None)
    out_dir = Path(out_dir)
    workers = sweep.workers if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"{sweep.path}: --workers: must be an integer >= 1, got {workers!r}")
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"{sweep.path}: --out {out_dir}: exists and is not a folder")
    cases_dir = out_dir / "cases"
    done = _existing_records(sweep, cases_dir, force)
    pending = [c for c in sweep.cases if c.index not in done]
    log(f"{sweep.name}: {len(sweep.cases)} cases, {len(done)} skipped (done before), "
        f"{len(pending)} to run on {min(workers, max(len(pending), 1))} worker(s)")
    prediction, message = _predict(sweep)
    log(message)
    cases_dir.mkdir(parents=True, exist_ok=True)
    records = {i: CaseRecord.from_json(sweep.cases[i], data, computed=False)
               for i, data in done.items()}
    args = (str(sweep.base_path), str(cases_dir), save_results)
    for case, data in _run_cases(pending, args, workers, progress, sweep.name):
        records[case.index] = CaseRecord.from_json(case, data, computed=True)
    ordered = tuple(records[c.index] for c in sweep.cases)
    files = write_summary(sweep, ordered, prediction, out_dir)
    return SweepResult(sweep=sweep, out_dir=out_dir, records=ordered, resonance=prediction,
                       files=files)


# ------------------------------------------------------------------- summary files
def _column(key: str) -> str:
    unit = KEY_UNITS.get(key)
    return f"{key} [{unit}]" if unit else key


def write_summary(sweep: Sweep, records: tuple, prediction: ResonanceSpeeds | None,
                  out_dir: Path) -> tuple:
    """sweep.csv, sweep.json and (speed sweeps) fig5.png in ``out_dir``; returns the paths."""
    from vbi_exudyn.result import package_versions

    keys = [key for key, _ in sweep.vary]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["case_id", "status"] + [_column(k) for k in keys]
                    + [f"{name} [{unit}]" for name, unit in PEAK_UNITS.items()]
                    + ["wall_time [s]", "reason"])
    for r in records:
        values = [json.dumps(v) if isinstance(v, list) else v
                  for v in (r.case.value(k) for k in keys)]
        peaks = ["" if r.peaks is None or r.peaks[name] is None else repr(r.peaks[name])
                 for name in PEAK_UNITS]
        writer.writerow([r.case.case_id, r.status] + values + peaks
                        + ["" if r.wall_time is None else f"{r.wall_time:.3f}", r.reason])
    files = [write_atomically(out_dir / "sweep.csv", buffer.getvalue())]
    summary = {
        "format": "vbi-exudyn sweep 1", "sweep": str(sweep.path),
        "base_scenario": str(sweep.base_path),
        "vary": {key: list(values) for key, values in sweep.vary},
        "set": dict(sweep.fixed), "n_cases": len(records),
        "n_failed": sum(r.status != "ok" for r in records),
        "versions": package_versions(), "units": PEAK_UNITS,
        "resonance": None if prediction is None else {
            "bridge_frequencies_hz": prediction.bridge_frequencies_hz,
            "spacing_m": prediction.spacing_m,
            "bridge_speeds_kmh": prediction.bridge_speeds_kmh,
            "vehicle_frequency_hz": prediction.vehicle_frequency_hz,
            "bridge_length_m": prediction.bridge_length_m,
            "vehicle_speeds_kmh": prediction.vehicle_speeds_kmh},
        "cases": [{"case_id": r.case.case_id, "parameters": dict(r.case.parameters),
                   "status": r.status, "reason": r.reason, "seeds": r.seeds,
                   "solver": r.solver, "wall_time": r.wall_time, "peaks": r.peaks}
                  for r in records],
    }
    files.append(write_atomically(out_dir / "sweep.json", json_text(summary)))
    if sweep.is_speed_sweep:
        from vbi_exudyn.plots import speed_sweep_figure

        files.append(speed_sweep_figure(sweep, records, prediction, out_dir / "fig5.png"))
    return tuple(files)
