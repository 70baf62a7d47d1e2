"""The records and summary files of a sweep: a case's peaks, sweep.csv, sweep.json,
stats.csv and the figures.

Files (:func:`write_summary`)
-----------------------------
- ``sweep.csv``: one row per case (case id, status, group and sample with samples, the
  swept values, every peak of :data:`PEAK_UNITS`, wall time, reason); units in the header.
- ``sweep.json``: the sweep, the storage of kept results, the predicted resonance speeds,
  every case record (with its ``group``, ``sample`` and ``result_file``) and, with samples,
  the statistics of every group.
- with ``[sweep.samples]``: ``stats.csv``, one row per group: the swept values, the
  number of samples and of failed ones, and for each peak of :data:`STATISTICS_PEAKS` the
  :class:`~vbi_exudyn.studies.statistics.SampleStatistics` (mean, standard deviation, the
  characteristic value mean + 1.645 σ with its 90 % confidence interval, the empirical
  95 % quantile with its distribution-free interval). The statistics are those of the
  *valid* samples (status ok): a failed sample broke the model's assumptions, so its
  peaks are not a response; a group with failed samples says so (``n_failed`` > 0), as
  its valid samples alone understate the tail. ``convergence.png``: the running mean,
  characteristic value and quantile against the number of samples, per group.
- ``peaks.png``: the peaks of :data:`FIGURE_PEAKS` against the first swept key that
  varies (lines for the combinations of the other swept keys; with samples the mean, the
  min–max band and the characteristic value).
- ``fig5.png`` for a speed sweep without samples (the paper's Fig. 5), ``fig6.png`` for a
  wind sweep with kept results (the paper's Fig. 6: the histories of the first sample of
  each wind speed).
"""
from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vbi_exudyn._util.files import write_text_atomically
from vbi_exudyn.errors import InputError
from vbi_exudyn.io.jsonout import json_text
from vbi_exudyn.results.checks import CheckRow, check_table, contact_events, find_row
from vbi_exudyn.results.file import ResultStorage, read_result
from vbi_exudyn.results.points import midspan_point
from vbi_exudyn.results.result import SimulationResult, package_versions
from vbi_exudyn.studies.resonance import ResonanceSpeeds
from vbi_exudyn.studies.statistics import running_statistics, sample_statistics
from vbi_exudyn.studies.sweep_spec import SPEED_KEY, WIND_SPEED_KEY, Sweep, SweepCase
from vbi_exudyn.viz.plots import speed_sweep_figure
from vbi_exudyn.viz.study_plots import (
    ConvergenceLine,
    ConvergencePanel,
    convergence_figure,
    fig6,
    sweep_peaks_figure,
)

__all__ = ["PEAK_UNITS", "KEY_UNITS", "STATISTICS_PEAKS", "FIGURE_PEAKS", "case_peaks",
           "CaseRecord", "group_statistics", "write_summary"]

#: The peaks recorded for every case, with their units: values of the check table
#: (:func:`vbi_exudyn.results.checks.check_table`, default limits, contacts and vehicles
#: on the bridge). ``midspan_*``: the bridge's midspan output point over the whole run
#: (its deflection and deck-acceleration rows); ``uplift`` is the largest upward
#: displacement (0 if it never rises), ``midspan_uy_max`` the largest abs(u_y) of the
#: midspan's lateral point (None where the bridge has none). ``carbody_az_max_vehicle1``
#: is vehicle 1's largest vertical acceleration of centre and above both bogies while it
#: is on the bridge, ``carbody_az_max`` / ``carbody_ay_max`` the largest of the car-body
#: rows (all vehicles). ``derailment_factor`` is Y/Q per wheel, raw (``_max``) and EN 14363
#: 20 Hz + 2 m (``_2m_max``); ``track_shift_force`` |ΣY| [kN]; ``offload_factor`` the
#: wheel unloading ΔQ/Q0 (unloading only), raw and 20 Hz; ``wheel_load_reduction``
#: ΔP/P̄, raw and 20 Hz; ``sperling_*_max`` the largest Wz of the vehicles. An undefined
#: index (a judged wheel unloaded) or one that could not run is None (empty in the CSV).
#: The step counts are those of :func:`vbi_exudyn.results.safety.contact_events` over
#: the whole run.
PEAK_UNITS = {
    "midspan_uz_max": "m",
    "midspan_uz_uplift": "m",
    "midspan_uy_max": "m",
    "midspan_az_max": "m/s2",
    "carbody_az_max_vehicle1": "m/s2",
    "carbody_az_max": "m/s2",
    "carbody_ay_max": "m/s2",
    "derailment_factor_max": "-",
    "derailment_factor_2m_max": "-",
    "track_shift_force_max": "kN",
    "track_shift_force_2m_max": "kN",
    "offload_factor_max": "-",
    "offload_factor_20hz_max": "-",
    "wheel_load_reduction_max": "-",
    "wheel_load_reduction_20hz_max": "-",
    "sperling_vertical_max": "-",
    "sperling_lateral_max": "-",
    "unloading_steps": "steps",
    "sliding_steps": "steps",
}
#: the peaks whose statistics over samples go into stats.csv (not the step counts)
STATISTICS_PEAKS = tuple(name for name, unit in PEAK_UNITS.items() if unit != "steps")
#: the peaks of peaks.png and convergence.png: name, label, unit, scale
FIGURE_PEAKS = (
    ("midspan_uz_max", "peak midspan vertical displacement", "mm", 1e3),
    ("midspan_uy_max", "peak midspan lateral displacement", "mm", 1e3),
    ("midspan_az_max", "peak midspan deck acceleration", "m/s²", 1.0),
    ("carbody_az_max", "peak car-body vertical acceleration", "m/s²", 1.0),
    ("carbody_ay_max", "peak car-body lateral acceleration", "m/s²", 1.0),
    ("derailment_factor_max", "derailment factor Y/Q (Q/P)", "-", 1.0),
    ("wheel_load_reduction_max", "wheel-load reduction ΔP/P̄", "-", 1.0),
)
#: the check-table row behind each peak taken from one row
_FROM_ROW = {
    "derailment_factor_max": "derailment_factor",
    "derailment_factor_2m_max": "derailment_factor_2m",
    "track_shift_force_max": "track_shift_force",
    "track_shift_force_2m_max": "track_shift_force_2m",
    "offload_factor_max": "wheel_unloading",
    "offload_factor_20hz_max": "wheel_unloading_20hz",
    "wheel_load_reduction_max": "wheel_load_reduction",
    "wheel_load_reduction_20hz_max": "wheel_load_reduction_20hz",
}
#: Units of the numeric scenario keys (CSV headers).
KEY_UNITS = {
    "run.speed_kmh": "km/h", "run.dt": "s", "run.run_in": "m", "run.approach_length": "m",
    "run.tail": "s",
    "bridge.modes_cutoff_hz": "Hz", "bridge.rail_transition": "m",
    "irregularity.min_wavelength": "m", "irregularity.max_wavelength": "m",
    "irregularity.ramp_length": "m", "wind.mean_speed": "m/s", "wind.deck_height": "m",
    "wind.dt": "s",
}


def _largest(rows: tuple[CheckRow, ...], prefix: str) -> float | None:
    """The largest value of the rows whose name starts with ``prefix`` (None if one of
    them is undefined, or none has a value)."""
    chosen = [r for r in rows if r.name.startswith(prefix)]
    if any(r.passed is False and r.value is None for r in chosen):
        return None
    values = [r.value for r in chosen if r.value is not None]
    return max(values) if values else None


def _largest_lateral(result: SimulationResult) -> float | None:
    """max abs(u_y) of the midspan's lateral output point [m] (None: no such point)."""
    try:
        uy, _ = result.bridge_point(midspan_point(result, "uy"))
    except InputError:
        return None
    return float(np.abs(uy).max())


def case_peaks(result: SimulationResult) -> dict[str, Any]:
    """The peaks of :data:`PEAK_UNITS` of one :class:`~vbi_exudyn.results.result.SimulationResult`
    (name -> float in the units there, None if undefined; the step counts as int)."""
    rows = check_table(result)
    name = midspan_point(result)
    uz, _ = result.bridge_point(name)
    on = result.on_bridge[:, 0, :].any(axis=1)              # vehicle 1 on the bridge
    az_first = np.abs(result.carbody_acceleration[:, 0, :, 1])
    events = contact_events(result)
    peaks: dict[str, Any] = {
        "midspan_uz_max": find_row(rows, f"deflection_{name}").value,
        "midspan_uz_uplift": max(0.0, float(uz.max())),
        "midspan_uy_max": _largest_lateral(result),
        "midspan_az_max": find_row(rows, f"deck_acceleration_{name}").value,
        "carbody_az_max_vehicle1": float(az_first[on].max()) if on.any() else 0.0,
        "carbody_az_max": _largest(rows, "carbody_vertical_"),
        "carbody_ay_max": _largest(rows, "carbody_lateral_"),
    }
    peaks.update({key: find_row(rows, row).value for key, row in _FROM_ROW.items()})
    peaks["sperling_vertical_max"] = _largest(rows, "sperling_vertical_")
    peaks["sperling_lateral_max"] = _largest(rows, "sperling_lateral_")
    peaks["unloading_steps"] = sum(e.kind == "unloading" for e in events)
    peaks["sliding_steps"] = sum(e.kind == "sliding" for e in events)
    return {key: peaks[key] for key in PEAK_UNITS}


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
    case_time : float or None
        Wall time of the whole case (problem build and solve) on its worker [s].
    result_file : str or None
        The kept result file, relative to the sweep folder.
    output_peaks : dict or None
        Peaks of every bridge point and member output
        (:func:`vbi_exudyn.results.points.output_peaks`; None if the case failed before
        solving or its record predates them).
    """

    case: SweepCase
    status: str
    reason: str
    peaks: dict[str, Any] | None
    seeds: dict[str, Any]
    solver: str | None
    wall_time: float | None
    computed: bool
    case_time: float | None = None
    result_file: str | None = None
    output_peaks: dict[str, Any] | None = None

    @classmethod
    def from_json(cls, case: SweepCase, data: dict[str, Any], computed: bool) -> CaseRecord:
        """The record of ``case`` from its JSON data."""
        return cls(case, data["status"], data["reason"], data["peaks"], data["seeds"],
                   data["solver"], data["wall_time"], computed, data.get("case_time"),
                   data.get("result_file"), data.get("output_peaks"))

    def peak(self, name: str) -> float:
        """Peak ``name`` of :data:`PEAK_UNITS` (NaN if the case failed before solving)."""
        if self.peaks is None or self.peaks[name] is None:
            return float("nan")
        return float(self.peaks[name])


def _column(key: str) -> str:
    unit = KEY_UNITS.get(key)
    return f"{key} [{unit}]" if unit else key


def _peak_array(records: tuple[CaseRecord, ...], name: str) -> np.ndarray:
    return np.array([np.nan if r.peaks is None or r.peaks[name] is None else r.peaks[name]
                     for r in records], dtype=float)


def _valid_peaks(records: tuple[CaseRecord, ...], name: str) -> np.ndarray:
    """Peak ``name`` per case, NaN where a case failed (the samples of the statistics)."""
    values = _peak_array(records, name)
    values[[r.status != "ok" for r in records]] = np.nan
    return values


def group_statistics(sweep: Sweep, records: tuple[CaseRecord, ...]) -> list[dict[str, Any]]:
    """Per group of samples: its swept values, ``n_samples``, ``n_failed`` and, per peak of
    :data:`STATISTICS_PEAKS`, the :meth:`SampleStatistics.as_dict` of its valid samples
    (module docstring)."""
    groups = []
    for group in range(sweep.n_groups):
        chosen = records[group * sweep.n_samples:(group + 1) * sweep.n_samples]
        first = chosen[0].case
        groups.append({
            "group": group,
            "parameters": {key: first.value(key) for key, _ in sweep.vary},
            "n_samples": len(chosen), "n_failed": sum(r.status != "ok" for r in chosen),
            "statistics": {name: sample_statistics(_valid_peaks(chosen, name)).as_dict()
                           for name in STATISTICS_PEAKS}})
    return groups


def _csv_text(rows: list[list[Any]]) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerows(rows)
    return buffer.getvalue()


def _csv_value(value: Any) -> Any:
    return json.dumps(value) if isinstance(value, list) else value


def _sweep_csv(sweep: Sweep, records: tuple[CaseRecord, ...]) -> str:
    keys = [key for key, _ in sweep.vary] + [key for key, _ in sweep.samples]
    grouping = ["group", "sample"] if sweep.samples else []
    rows: list[list[Any]] = [["case_id", "status"] + grouping + [_column(k) for k in keys]
                             + [f"{name} [{unit}]" for name, unit in PEAK_UNITS.items()]
                             + ["wall_time [s]", "reason"]]
    for r in records:
        peaks = ["" if r.peaks is None or r.peaks[name] is None else repr(r.peaks[name])
                 for name in PEAK_UNITS]
        rows.append([r.case.case_id, r.status]
                    + ([r.case.group, r.case.sample] if sweep.samples else [])
                    + [_csv_value(r.case.value(k)) for k in keys] + peaks
                    + ["" if r.wall_time is None else f"{r.wall_time:.3f}", r.reason])
    return _csv_text(rows)


#: the columns of stats.csv per peak (keys of SampleStatistics.as_dict)
_STATISTICS_COLUMNS = ("n", "mean", "std", "characteristic", "characteristic_low",
                       "characteristic_high", "quantile", "quantile_low", "quantile_high")


def _stats_csv(sweep: Sweep, groups: list[dict[str, Any]]) -> str:
    keys = [key for key, _ in sweep.vary]
    header = (["group"] + [_column(k) for k in keys] + ["n_samples", "n_failed"]
              + [f"{name} {column}" + ("" if column == "n" else f" [{PEAK_UNITS[name]}]")
                 for name in STATISTICS_PEAKS for column in _STATISTICS_COLUMNS])
    rows: list[list[Any]] = [header]
    for g in groups:
        stats = [g["statistics"][name][column] for name in STATISTICS_PEAKS
                 for column in _STATISTICS_COLUMNS]
        rows.append([g["group"]] + [_csv_value(g["parameters"][k]) for k in keys]
                    + [g["n_samples"], g["n_failed"]]
                    + ["" if isinstance(v, float) and not np.isfinite(v) else repr(v)
                       for v in stats])
    return _csv_text(rows)


def _group_label(sweep: Sweep, case: SweepCase, skip: str | None = None) -> str:
    """``"speed_kmh = 300, seed = 2"``: the case's values of the keys that vary (of every
    swept key when none varies)."""
    keys = sweep.varying or tuple(key for key, _ in sweep.vary)
    parts = [f"{key.split('.')[1]} = {case.value(key)}" for key in keys if key != skip]
    return ", ".join(parts) or sweep.name


def _figure_quantities(records: tuple[CaseRecord, ...]) -> list[tuple[str, str, str, float]]:
    """The peaks of :data:`FIGURE_PEAKS` that some case has (moving forces have no car
    body, a vehicle-free run no contact forces)."""
    return [q for q in FIGURE_PEAKS if np.any(np.nan_to_num(_peak_array(records, q[0])) > 0)]


def _peaks_figure(sweep: Sweep, records: tuple[CaseRecord, ...], path: Path) -> Path | None:
    """peaks.png (module docstring); None when no key varies or no case has peaks."""
    quantities = _figure_quantities(records)
    if not sweep.varying or not quantities:
        return None
    key = sweep.varying[0]
    firsts = [sweep.group_cases(g)[0] for g in range(sweep.n_groups)]
    numeric = all(isinstance(c.value(key), (int, float)) and not isinstance(c.value(key), bool)
                  for c in firsts)
    ticks = None
    if numeric:
        x = np.array([float(c.value(key)) for c in firsts])
    else:  # categories: positions 0, 1, ... and one tick label per group
        values = list(dict.fromkeys(str(c.value(key)) for c in firsts))
        x = np.array([float(values.index(str(c.value(key)))) for c in firsts])
        ticks = [str(c.value(key)) for c in firsts]
    lines = ([_group_label(sweep, c, skip=key) for c in firsts]
             if len(sweep.varying) > 1 else None)
    n = sweep.n_samples
    arrays = [_valid_peaks(records, name).reshape(sweep.n_groups, n)
              for name, *_ in quantities]
    unit = KEY_UNITS.get(key, "")
    return sweep_peaks_figure(path, f"{key} [{unit}]" if unit else key, x,
                              [(label, unit_, scale) for _, label, unit_, scale in quantities],
                              arrays, line_labels=lines, x_ticklabels=ticks,
                              title=f"{sweep.name}: {sweep.base_path.name}"
                              + (f", {n} samples per point" if n > 1 else ""))


def _convergence_figure(sweep: Sweep, records: tuple[CaseRecord, ...], path: Path) -> Path:
    panels = []
    for name, label, unit, scale in _figure_quantities(records) or FIGURE_PEAKS[:1]:
        lines = []
        for group in range(sweep.n_groups):
            chosen = records[group * sweep.n_samples:(group + 1) * sweep.n_samples]
            running = running_statistics(_valid_peaks(chosen, name))
            lines.append(ConvergenceLine(_group_label(sweep, chosen[0].case),
                                         running.n_samples, running.mean,
                                         running.characteristic, running.quantile))
        panels.append(ConvergencePanel(label, unit, scale, lines))
    return convergence_figure(path, panels, title=f"{sweep.name}: convergence over "
                              f"{sweep.n_samples} samples per group")


def _fig6(sweep: Sweep, records: tuple[CaseRecord, ...], out_dir: Path) -> Path | None:
    """fig6.png from the kept results of the first sample of each wind speed."""
    chosen = [records[g * sweep.n_samples] for g in range(sweep.n_groups)]
    if not all(r.result_file for r in chosen):
        return None
    results, labels = [], []
    for r in chosen:
        try:
            results.append(read_result(out_dir / str(r.result_file)))
        except InputError:
            return None
        labels.append(f"U = {r.case.value(WIND_SPEED_KEY):g} m/s")
    return fig6(out_dir / "fig6.png", results, labels,
                title=f"{sweep.name}: per wind speed (base {sweep.base_path.name})")


def write_summary(sweep: Sweep, records: tuple[CaseRecord, ...],
                  prediction: ResonanceSpeeds | None, out_dir: Path,
                  storage: ResultStorage | None = None) -> tuple[Path, ...]:
    """Write the summary files of the module docstring into ``out_dir``; returns their
    paths. ``storage``: that of the kept results (None: none kept)."""
    files = [write_text_atomically(out_dir / "sweep.csv", _sweep_csv(sweep, records))]
    groups = group_statistics(sweep, records) if sweep.samples else None
    summary = {
        "format": "vbi-exudyn sweep 2", "sweep": str(sweep.path),
        "base_scenario": str(sweep.base_path),
        "vary": {key: list(values) for key, values in sweep.vary},
        "samples": {key: list(values) for key, values in sweep.samples},
        "set": dict(sweep.fixed), "n_cases": len(records),
        "n_failed": sum(r.status != "ok" for r in records),
        "versions": package_versions(), "units": PEAK_UNITS,
        "storage": None if storage is None else storage.as_dict(),
        "resonance": None if prediction is None else {
            "bridge_frequencies_hz": prediction.bridge_frequencies_hz,
            "spacing_m": prediction.spacing_m,
            "bridge_speeds_kmh": prediction.bridge_speeds_kmh,
            "vehicle_frequency_hz": prediction.vehicle_frequency_hz,
            "bridge_length_m": prediction.bridge_length_m,
            "vehicle_speeds_kmh": prediction.vehicle_speeds_kmh},
        "statistics": groups,
        "cases": [{"case_id": r.case.case_id, "parameters": dict(r.case.parameters),
                   "group": r.case.group, "sample": r.case.sample,
                   "status": r.status, "reason": r.reason, "seeds": r.seeds,
                   "solver": r.solver, "wall_time": r.wall_time, "case_time": r.case_time,
                   "result_file": r.result_file, "peaks": r.peaks,
                   "output_peaks": r.output_peaks}
                  for r in records],
    }
    files.append(write_text_atomically(out_dir / "sweep.json", json_text(summary)))
    if groups is not None:
        files.append(write_text_atomically(out_dir / "stats.csv", _stats_csv(sweep, groups)))
        files.append(_convergence_figure(sweep, records, out_dir / "convergence.png"))
    peaks = _peaks_figure(sweep, records, out_dir / "peaks.png")
    if peaks is not None:
        files.append(peaks)
    if sweep.is_speed_sweep and not sweep.samples:
        files.append(speed_sweep_figure(
            out_dir / "fig5.png", [r.case.value(SPEED_KEY) for r in records],
            _peak_array(records, "midspan_uz_max"),
            _peak_array(records, "carbody_az_max_vehicle1"),
            [r.status == "ok" for r in records],
            bridge_speeds_kmh=() if prediction is None else prediction.bridge_speeds_kmh,
            vehicle_speeds_kmh=() if prediction is None else prediction.vehicle_speeds_kmh,
            title=f"{sweep.name}: {sweep.base_path.name}"))
    if sweep.is_wind_sweep:
        figure = _fig6(sweep, records, out_dir)
        if figure is not None:
            files.append(figure)
    return tuple(files)
