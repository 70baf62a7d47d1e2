"""The standard outputs of a run: ``results.h5``, ``summary.json`` and ``fig3.png``.

:func:`write_run_outputs` writes them (each file atomically) and returns the summary;
:func:`summary_lines` (the check table) and :func:`contact_warnings` are the text
``vbi run`` prints. summary.json holds the check table as ``"checks"`` (one dict per
row, :meth:`vbi_exudyn.results.checks.table.CheckRow.as_dict`), the rigid-contact
events as ``"contact_events"`` (:func:`vbi_exudyn.results.safety.safety_summary`), and
``"valid"`` / ``"invalid_reasons"`` (:func:`invalid_reasons`), and the peaks of every
bridge point and member output as ``"outputs"``
(:func:`vbi_exudyn.results.points.output_peaks`).

Validity: a result is INVALID when an assumption of the run broke — the rigid contact
(anywhere in the run, with the default friction coefficient: a wheel unloads, P <= 0, or
a wheelset slides, abs(Q) > mu P; :func:`vbi_exudyn.results.checks.contact_events`) — or
when the solver flagged it (``Diagnostics.invalid_reasons``, e.g. a diverged state). It
is kept and flagged; ``vbi run`` exits 3 for it and ``vbi sweep`` records the case as
failed with the same reason.

Completeness: ``summary.json`` is written last, after every other file of the run, and
only when all of them were written; an exception or an interrupt while writing removes
the files this call wrote (and the summary.json of an earlier run in the same folder is
removed first), so a folder with a summary.json holds a complete run.
"""
from __future__ import annotations

import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vbi_exudyn._util.files import write_text_atomically
from vbi_exudyn.io.jsonout import json_text
from vbi_exudyn.results.checks import DEFAULT_LIMITS, CheckRow, format_table
from vbi_exudyn.results.file import write_result
from vbi_exudyn.results.points import output_peaks
from vbi_exudyn.results.result import SimulationResult
from vbi_exudyn.results.safety import contact_events, safety_summary
from vbi_exudyn.studies.schema import Scenario
from vbi_exudyn.viz.plots import fig3

__all__ = ["RUN_FILES", "SUMMARY_FILE", "run_summary", "write_run_outputs", "summary_lines",
           "member_lines",
           "contact_warnings", "invalid_reasons", "contact_reason"]

#: the files :func:`write_run_outputs` writes
RUN_FILES = ("results.h5", "summary.json", "fig3.png")
#: the file written last: its presence marks a complete output folder
SUMMARY_FILE = "summary.json"
#: contact events printed of each kind
_WARNINGS_PER_KIND = 5


def contact_reason(result: SimulationResult) -> str | None:
    """``"rigid contact broken: N unloading and M sliding steps; first at ..."`` when the
    rigid-contact assumption breaks anywhere in the run (module docstring), else None."""
    events = contact_events(result, DEFAULT_LIMITS.friction_coefficient)
    if not events:
        return None
    unloading = sum(e.kind == "unloading" for e in events)
    sliding = sum(e.kind == "sliding" for e in events)
    return (f"rigid contact broken: {unloading} unloading and {sliding} sliding steps; "
            f"first at {events[0].describe()}")


def invalid_reasons(result: SimulationResult) -> tuple[str, ...]:
    """Why ``result`` is not a valid result (empty: valid): the broken rigid contact
    (:func:`contact_reason`) and the solver's own flags (``Diagnostics.invalid_reasons``)."""
    reasons = [str(r) for r in getattr(result.diagnostics, "invalid_reasons", ())]
    contact = contact_reason(result)
    if contact is not None:
        reasons.append(contact)
    return tuple(reasons)


def _has_wind(scenario_text: str) -> bool:
    """True when a result's scenario text has a ``[wind]`` table with ``mean_speed`` > 0
    (:attr:`Scenario.has_wind` of that text; False without text or for text that is not
    TOML)."""
    try:
        wind = tomllib.loads(scenario_text).get("wind", {}) if scenario_text.strip() else {}
    except tomllib.TOMLDecodeError:
        return False
    speed = wind.get("mean_speed", 0.0) if isinstance(wind, dict) else 0.0
    return isinstance(speed, (int, float)) and speed > 0


def run_summary(scenario: Scenario | None, result: SimulationResult) -> dict[str, Any]:
    """The content of ``summary.json``: provenance, wall time, ``"valid"`` and
    ``"invalid_reasons"`` (:func:`invalid_reasons`), solver diagnostics, the check table
    (``"checks"``) and the contact events (``"contact_events"``) of
    :func:`~vbi_exudyn.results.safety.safety_summary`. ``"scenario"`` is the scenario's
    path (``"None"`` for a scenario from text), null without a scenario (a problem built
    in Python); everything else comes from the result."""
    reasons = invalid_reasons(result)
    where = None if scenario is None else str(scenario.path)
    return {"scenario": where, "solver": result.solver, "seed": result.seed,
            "steps": result.n_steps, "simulated_time": float(result.time[-1]),
            "wall_time": result.wall_time, "versions": result.versions,
            "valid": not reasons, "invalid_reasons": list(reasons),
            **safety_summary(result),
            "outputs": output_peaks(result),
            "diagnostics": result.diagnostics.as_dict()}


def write_run_outputs(out_dir: str | Path, scenario: Scenario | None,
                      result: SimulationResult,
                      extra: Callable[[Path], list[Path]] | None = None, *,
                      title: str | None = None) -> dict[str, Any]:
    """Write :data:`RUN_FILES` into ``out_dir`` (created); returns the summary.

    results.h5 is stored as the scenario's ``[output] result_dtype`` and
    ``result_decimate`` ask (default: float64, every step; fig3 and the summary use the
    full result). fig3.png has the lateral panels of the paper's Fig. 6 when the scenario
    has wind.
    ``extra(out_dir)`` writes further files (returning their paths) before summary.json,
    which is written last (module docstring: a folder with a summary.json is complete).

    Parameters
    ----------
    out_dir : str or Path
        The output folder (created).
    scenario : Scenario or None
        The run's scenario, or None for a problem built in Python (e.g. by
        :func:`~vbi_exudyn.problem.beam_problem`); then what the scenario gives is taken
        from the result: the summary's ``"scenario"`` is null, results.h5 is stored at the
        default (float64, every step), and fig3 has the wind panels when
        ``result.scenario_text`` has a ``[wind]`` table with a mean speed > 0 [m/s].
    result : SimulationResult
        The solved run.
    extra : callable, optional
        Writes further files into the folder, ``extra(out_dir) -> list of paths``.
    title : str, optional
        First line of fig3's title (default ``"<scenario name> (<solver>)"``; without a
        scenario, "VBI run"; :func:`~vbi_exudyn.viz.plots.fig3_title`).

    Returns
    -------
    dict
        The summary (:func:`run_summary`) as written to summary.json.
    """
    storage = None if scenario is None else scenario.outputs.storage
    if title is None:
        title = "" if scenario is None else f"{scenario.name} ({result.solver})"
    lateral = (_has_wind(result.scenario_text) if scenario is None
               else scenario.has_wind)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = run_summary(scenario, result)
    marker = out_dir / SUMMARY_FILE
    written: list[Path] = []
    try:
        marker.unlink(missing_ok=True)  # an earlier run's: this folder is now incomplete
        written.append(write_result(out_dir / "results.h5", result, storage))
        fig3(result, out_dir / "fig3.png", title=title, lateral=lateral)
        written.append(out_dir / "fig3.png")
        if extra is not None:
            written += extra(out_dir)
        write_text_atomically(marker, json_text(summary, indent=2))
    except BaseException:
        for path in written:
            if path.is_file():
                path.unlink()
        raise
    return summary


def summary_lines(summary: dict[str, Any]) -> list[str]:
    """The check table of a run summary (:func:`run_summary`), one line per row
    (:func:`~vbi_exudyn.results.checks.table.format_table`)."""
    rows = [CheckRow.from_dict(row) for row in summary["checks"]]
    return format_table(rows).splitlines()


def member_lines(summary: dict[str, Any]) -> list[str]:
    """The member-force peaks of a run summary (:func:`run_summary`), one line each
    (none when the scenario asked for no member outputs)."""
    members = summary["outputs"]["members"]
    if not members:
        return []
    lines = [f"{'member force':<28} {'min':>12} {'max':>12} {'unit':<5} t(|max|) [s]"]
    lines += [f"{name:<28} {p['min']:>12.5g} {p['max']:>12.5g} {p['unit']:<5} "
              f"{p['time_abs_max']:.3f}" for name, p in members.items()]
    return lines


def contact_warnings(result: SimulationResult) -> list[str]:
    """Warnings where the rigid-contact assumption breaks (the first few unloading and
    sliding steps, then the totals)."""
    events = contact_events(result)
    unloading = [e for e in events if e.kind == "unloading"]
    sliding = [e for e in events if e.kind == "sliding"]
    lines = [f"warning: rigid contact broken: {event.describe()}"
             for event in unloading[:_WARNINGS_PER_KIND] + sliding[:_WARNINGS_PER_KIND]]
    if len(events) > 2 * _WARNINGS_PER_KIND:
        lines.append(f"warning: {len(unloading)} unloading and {len(sliding)} sliding steps "
                     "in all (see summary.json)")
    return lines
