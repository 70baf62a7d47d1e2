"""Running a sweep (:mod:`~vbi_exudyn.studies.sweep_spec` has the file format): the
cases on a Dask cluster or in this process (:mod:`~vbi_exudyn.studies.cluster`), each
case written once, atomically, by this process as its outcome arrives.

Cases and outputs
-----------------
Case ids are the case number and the swept (and sampled) values, e.g.
``007_speed_kmh=135``. :func:`compute_case` runs one case where a worker has it and
returns a :class:`CaseOutcome`: the case record and, when results are kept, the
:class:`~vbi_exudyn.results.result.SimulationResult` itself (workers write nothing).
The client writes ``cases/<case_id>.h5`` (kept results, in the sweep's
:class:`~vbi_exudyn.results.file.ResultStorage`) and then ``cases/<case_id>.json``: the
case's parameters, group and sample, its scenario text, seeds, package versions, solver,
wall times (``wall_time`` the time integration, ``case_time`` the whole case on its
worker; ``started_at`` / ``finished_at`` its start and end, seconds since the epoch on
the worker's clock), the worker (``host:pid``), status (``"ok"`` | ``"failed"``) with a
one-line reason, the peaks of :data:`~vbi_exudyn.studies.sweep_summary.PEAK_UNITS`, the
peaks of every bridge point and member output (``output_peaks``,
:func:`vbi_exudyn.results.points.output_peaks`), the case's warnings and the result
file's name. A case fails if building or solving its
problem raises (the message is the reason), or if its result is invalid — the
rigid-contact assumption breaks anywhere in the run (a wheel unloads, P <= 0, or a
wheelset slides, abs(Q) > mu P) or the solver flagged it — the same rule and reason text
as ``vbi run``'s exit status 3 (:func:`vbi_exudyn.studies.outputs.invalid_reasons`); its
peaks are then kept for diagnosis but it is not a valid result. A failed case does not
stop the others. A case whose worker died on every attempt
(:class:`~vbi_exudyn.studies.cluster.WorkerLost`) is reported as failed but not written,
so a rerun of the sweep tries it again.

Interrupts: a case interrupted by Ctrl-C (SIGINT; also when the solver wrapped the
``KeyboardInterrupt`` into its own error, :mod:`vbi_exudyn._util.interrupts`) is never
recorded: no case JSON, so a resume runs it. The interrupt propagates (the CLI exits
130); the cases finished before it are kept.

After all cases (:func:`~vbi_exudyn.studies.sweep_summary.write_summary`): ``sweep.csv``
(one row per case), ``sweep.json``, with samples ``stats.csv`` (one row per group) and
``convergence.png``, ``peaks.png`` (peaks against the swept parameter), and ``fig5.png``
for a speed sweep, ``fig6.png`` for a wind sweep with kept results.

Resume: a case whose JSON exists and reads as a complete record is skipped (also when it
failed: runs are deterministic), unless ``force``; a case JSON that is not JSON, or lacks
a field, or has a field of the wrong type, or whose kept result file is missing when
results are kept, is computed again. An existing JSON written for a different scenario
text (the sweep or its base changed) is an input error, so one folder never mixes inputs.
"""
from __future__ import annotations

import json
import os
import socket
import time
import traceback
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bridge_fem.errors import FEModelError
from vbi_exudyn._util.checks import check_integer
from vbi_exudyn._util.files import check_output_dir, write_text_atomically
from vbi_exudyn._util.interrupts import case_running, is_interrupt
from vbi_exudyn._util.malloc import restore_heap
from vbi_exudyn.errors import InputError
from vbi_exudyn.io.jsonout import json_text
from vbi_exudyn.results.file import ResultStorage, write_result
from vbi_exudyn.results.points import output_peaks
from vbi_exudyn.results.result import SimulationResult, package_versions
from vbi_exudyn.studies.build import build_problem, check_problem_size
from vbi_exudyn.studies.cluster import ClusterOptions, WorkerLost, connect, run_cases
from vbi_exudyn.studies.outputs import invalid_reasons
from vbi_exudyn.studies.resonance import ResonanceSpeeds, resonance_speeds
from vbi_exudyn.studies.run import solve_scenario
from vbi_exudyn.studies.schema import parse_scenario, scenario_toml
from vbi_exudyn.studies.sweep_spec import (
    SPEED_KEY,
    Sweep,
    SweepCase,
    check_scheduler_address,
    load_sweep,
    parse_sweep,
)
from vbi_exudyn.studies.sweep_summary import (
    KEY_UNITS,
    PEAK_UNITS,
    CaseRecord,
    case_peaks,
    write_summary,
)

__all__ = ["CaseOutcome", "compute_case", "SweepResult", "run_sweep",
           # the file format and the summaries, for one import
           "SPEED_KEY", "Sweep", "SweepCase", "load_sweep", "parse_sweep", "scenario_toml",
           "KEY_UNITS", "PEAK_UNITS", "CaseRecord", "case_peaks", "write_summary"]


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


@dataclass(frozen=True, eq=False)
class CaseOutcome:
    """What a worker sends back for one case.

    Attributes
    ----------
    record : dict
        The case JSON record (module docstring).
    result : SimulationResult or None
        The result, when results are kept and the case got as far as one.
    """

    record: dict[str, Any]
    result: SimulationResult | None

    @property
    def failed(self) -> bool:
        return bool(self.record["status"] != "ok")


def compute_case(case: SweepCase, base_path: str, keep_result: bool = False) -> CaseOutcome:
    """Run one case (on a worker, or in this process); writes nothing. Never raises for a
    failing case: the record says why. ``KeyboardInterrupt`` propagates (never a result).
    The warnings the case raised (e.g. accuracy warnings of its problem) go into the
    record's ``"warnings"`` (one line each, each once), not onto a worker's stderr.
    """
    record: dict[str, Any] = {"format": "vbi-exudyn sweep case 2", "case_id": case.case_id,
              "index": case.index, "group": case.group, "sample": case.sample,
              "parameters": dict(case.parameters), "status": "ok",
              "reason": "", "scenario_text": case.scenario_text, "seeds": {},
              "solver": None, "versions": package_versions(), "n_steps": None,
              "wall_time": None, "case_time": None, "peaks": None, "units": PEAK_UNITS,
              "output_peaks": None,
              "result_file": None, "worker": f"{socket.gethostname()}:{os.getpid()}"}
    restore_heap()  # a Dask worker's allocator (vbi_exudyn._util.malloc)
    record["started_at"] = time.time()
    start = time.perf_counter()
    result = None
    try:
        with case_running(), warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                result = _solve_case(case, base_path, record)
            finally:
                record["warnings"] = list(dict.fromkeys(
                    _one_line(f"{w.category.__name__}: {w.message}") for w in caught))
    except KeyboardInterrupt:
        raise  # never a case result: no JSON, a resume runs the case
    except (InputError, FEModelError) as exc:
        if is_interrupt(exc):
            raise KeyboardInterrupt from None
        record["status"], record["reason"] = "failed", _one_line(exc)
    except Exception as exc:  # a case must not kill the sweep; keep the traceback
        if is_interrupt(exc):  # e.g. Exudyn's solver error wrapping the KeyboardInterrupt
            raise KeyboardInterrupt from None
        record["status"] = "failed"
        record["reason"] = _one_line(f"{type(exc).__name__}: {exc}")
        record["traceback"] = traceback.format_exc()
    record["case_time"] = time.perf_counter() - start
    record["finished_at"] = time.time()
    return CaseOutcome(record, result if keep_result else None)


def _solve_case(case: SweepCase, base_path: str, record: dict[str, Any]) -> SimulationResult:
    """Build and solve ``case``, filling ``record`` (raises on a failure)."""
    scenario = parse_scenario(case.scenario_text, Path(base_path))
    record["seeds"] = {"irregularity": scenario.seed,
                       "wind": scenario.wind.seed if scenario.wind else None}
    record["solver"] = scenario.solver
    problem = build_problem(scenario)
    record["n_steps"] = problem.n_steps
    result = solve_scenario(scenario, problem)
    record["wall_time"] = result.wall_time
    record["versions"] = result.versions
    record["peaks"] = case_peaks(result)
    record["output_peaks"] = output_peaks(result)
    reasons = invalid_reasons(result)
    if reasons:
        record["status"] = "failed"
        record["reason"] = "; ".join(reasons)
    return result


def _write_case(folder: Path, outcome: CaseOutcome, storage: ResultStorage) -> dict[str, Any]:
    """Write a case's result file (if sent) and then its JSON; returns the record."""
    record = dict(outcome.record)
    if outcome.result is not None:
        name = f"{record['case_id']}.h5"
        write_result(folder / name, outcome.result, storage)
        record["result_file"] = f"{folder.name}/{name}"
        record["storage"] = storage.as_dict()
    write_text_atomically(folder / f"{record['case_id']}.json", json_text(record))
    return record


def _lost_record(case: SweepCase, lost: WorkerLost) -> dict[str, Any]:
    """The (unwritten) record of a case whose worker died on every attempt."""
    return {"status": "failed", "peaks": None, "seeds": {}, "solver": None,
            "wall_time": None, "reason": f"its worker died on each of {lost.attempts} "
            f"attempts (last: {lost.reason}); not recorded: run the sweep again to retry"}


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
        The summary files written (sweep.csv, sweep.json, figures).
    startup_time : float
        Wall time to start the local cluster or connect to the scheduler, workers
        warmed up [s] (0 in this process).
    cases_time : float
        Wall time from the first case submitted to the last one written [s].
    cases_started_at : float
        When the first case was submitted [s since the epoch] (compare with the cases'
        ``started_at``).
    """

    sweep: Sweep
    out_dir: Path
    records: tuple[CaseRecord, ...]
    resonance: ResonanceSpeeds | None
    files: tuple[Path, ...]
    startup_time: float = 0.0
    cases_time: float = 0.0
    cases_started_at: float = float("nan")

    @property
    def n_skipped(self) -> int:
        """Cases read from an earlier run instead of computed."""
        return sum(not r.computed for r in self.records)

    @property
    def failed(self) -> tuple[CaseRecord, ...]:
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
        return max(ok, key=lambda r: r.peak(name))


def _check_record(data: dict[str, Any]) -> None:
    """Raise ValueError unless ``data`` is a complete case record (module docstring)."""
    if data.get("status") not in ("ok", "failed") or not isinstance(data["reason"], str):
        raise ValueError("bad status or reason")
    if not isinstance(data["scenario_text"], str) or not isinstance(data["seeds"], dict):
        raise ValueError("bad scenario_text or seeds")
    peaks = data["peaks"]
    if peaks is None:
        if data["status"] == "ok":
            raise ValueError("an ok case without peaks")
        return
    if not isinstance(peaks, dict):
        raise ValueError("bad peaks")
    for name in PEAK_UNITS:
        value = peaks[name]
        if value is not None and not isinstance(value, (int, float)):
            raise ValueError(f"bad peak {name}")


def _existing_records(sweep: Sweep, cases_dir: Path, force: bool,
                      keep: bool) -> dict[int, Any]:
    """Case index -> JSON data of the cases done by an earlier run (validated; with
    ``keep``, a case that should have a result file and has none is not done)."""
    done: dict[int, Any] = {}
    if force or not cases_dir.is_dir():
        return done
    for case in sweep.cases:
        path = cases_dir / f"{case.case_id}.json"
        if not path.is_file():
            continue
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            text = data["scenario_text"]
            CaseRecord.from_json(case, data, computed=False)  # every field it needs
            _check_record(data)
            if keep and data["peaks"] is not None and not (
                    data.get("result_file") and (cases_dir.parent / data["result_file"]).is_file()):
                continue  # its result is wanted and missing: compute the case again
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            continue  # unreadable or incomplete: compute the case again
        if text != case.scenario_text:
            raise InputError(f"{path}: was computed for another scenario text (the sweep or "
                             "its base scenario changed); use --force or another --out")
        done[case.index] = data
    return done


def _predict(sweep: Sweep) -> tuple[ResonanceSpeeds | None, str]:
    """Resonance speeds from the first case (also puts its modal basis in the cache
    before the workers start), unless a bridge or train key is swept."""
    if any(key.split(".")[0] in ("bridge", "train") for key in sweep.varying):
        return None, "resonance speeds: not predicted (the bridge or the train is swept)"
    try:
        problem = build_problem(parse_scenario(sweep.cases[0].scenario_text, sweep.base_path))
        prediction = resonance_speeds(problem)
    except (InputError, FEModelError) as exc:
        return None, f"resonance speeds: not predicted ({_one_line(exc)})"
    return prediction, prediction.describe()


def run_sweep(sweep: Sweep, out_dir: str | Path, workers: int | None = None, force: bool = False,
              save_results: bool | None = None, progress: bool = False,
              log: Callable[[str], None] | None = None, scheduler: str | None = None,
              storage: ResultStorage | None = None) -> SweepResult:
    """Run every case of a sweep not done yet, then write the summary files.

    Parameters
    ----------
    sweep : Sweep
    out_dir : str or Path
        Output folder (``cases/``, sweep.csv, sweep.json, figures).
    workers : int, optional
        Local Dask workers (default ``sweep.workers``); 1 runs the cases in this process.
    force : bool
        Recompute cases whose JSON exists.
    save_results : bool, optional
        Also keep each case's results as ``cases/<case_id>.h5`` (default
        ``sweep.save_results``).
    progress : bool
        tqdm bar of the cases on stderr.
    log : callable, optional
        Receives progress messages (skipped cases, predicted speeds).
    scheduler : str, optional
        Address of an existing Dask scheduler (default ``sweep.scheduler``); the cases
        run on its workers instead of a local cluster.
    storage : ResultStorage, optional
        dtype and decimation of the kept results (default: the sweep's
        ``result_dtype`` / ``result_decimate``).

    Raises
    ------
    InputError
        Bad ``workers`` or ``scheduler``, ``out_dir`` not a folder, below a file or not
        writable (:func:`vbi_exudyn._util.files.check_output_dir`), stale case files, or a
        case too large to run (:func:`~vbi_exudyn.studies.build.check_problem_size`), all
        before anything is written; a scheduler that does not answer.
    KeyboardInterrupt
        Ctrl-C: the running cases are not recorded (module docstring).
    """
    log = log or (lambda message: None)
    out_dir = Path(out_dir)
    workers = check_integer(sweep.workers if workers is None else workers,
                            f"{sweep.path}: --workers", 1)
    scheduler = sweep.scheduler if scheduler is None else check_scheduler_address(
        scheduler, f"{sweep.path}: --scheduler")
    keep = sweep.save_results if save_results is None else bool(save_results)
    storage = storage or ResultStorage(sweep.result_dtype, sweep.result_decimate)
    options = ClusterOptions(workers=workers, scheduler=scheduler, retries=sweep.retries)
    try:
        check_output_dir(out_dir, "--out")
    except InputError as exc:
        raise InputError(f"{sweep.path}: {exc}") from None
    cases_dir = out_dir / "cases"
    done = _existing_records(sweep, cases_dir, force, keep)
    pending = [c for c in sweep.cases if c.index not in done]
    log(f"{sweep.name}: {len(sweep.cases)} cases, {len(done)} skipped (done before), "
        f"{len(pending)} to run on {options.describe(len(pending))}")
    for case in pending:      # every case's size before any work (one line, exit 2)
        try:
            check_problem_size(parse_scenario(case.scenario_text, sweep.base_path))
        except InputError as exc:
            raise InputError(f"{sweep.path}: case {case.case_id}: {exc}") from None
    prediction, message = _predict(sweep)
    log(message)
    records = {i: CaseRecord.from_json(sweep.cases[i], data, computed=False)
               for i, data in done.items()}
    function = compute_case  # looked up at call time (tests replace it)
    warned: list[str] = []   # the first case with warnings: shown
    start = time.perf_counter()
    with connect(options, len(pending)) as client:   # before anything is written
        cases_dir.mkdir(parents=True, exist_ok=True)
        started, started_at = time.perf_counter(), time.time()
        for case, outcome in run_cases(pending, function, (str(sweep.base_path), keep),
                                       client, sweep.retries, progress, sweep.name):
            if isinstance(outcome, WorkerLost):
                records[case.index] = CaseRecord.from_json(
                    case, _lost_record(case, outcome), computed=True)
                continue
            data = _write_case(cases_dir, outcome, storage)
            records[case.index] = CaseRecord.from_json(case, data, computed=True)
            if data.get("warnings") and not warned:
                warned.append(case.case_id)
                for line in data["warnings"]:
                    log(f"warning: case {case.case_id}: {line}")
        finished = time.perf_counter()
    ordered = tuple(records[c.index] for c in sweep.cases)
    if warned:
        log("warnings of each case: \"warnings\" in its case JSON")
    files = write_summary(sweep, ordered, prediction, out_dir, storage if keep else None)
    return SweepResult(sweep=sweep, out_dir=out_dir, records=ordered, resonance=prediction,
                       files=files, startup_time=started - start,
                       cases_time=finished - started, cases_started_at=started_at)
