"""The records and summary files of a sweep: a case's peaks, sweep.csv, sweep.json, fig5.png."""
from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vbi_exudyn._util.files import write_text_atomically
from vbi_exudyn.io.jsonout import json_text
from vbi_exudyn.results.points import midspan_point
from vbi_exudyn.results.result import SimulationResult, package_versions
from vbi_exudyn.results.safety import safety_summary
from vbi_exudyn.studies.resonance import ResonanceSpeeds
from vbi_exudyn.studies.sweep_spec import SPEED_KEY, Sweep, SweepCase
from vbi_exudyn.viz.plots import speed_sweep_figure

__all__ = ["PEAK_UNITS", "KEY_UNITS", "case_peaks", "CaseRecord", "write_summary"]

#: The peaks recorded for every case, with their units. ``midspan_*``: the bridge's
#: midspan output point over the whole run (as summary.json of ``vbi run``); ``uplift``
#: is the largest upward displacement (0 if it never rises). Car-body accelerations are
#: the largest of centre and above both bogies while the vehicle is on the bridge, of
#: vehicle 1 or of all vehicles; derailment and offload factors are the maxima over the
#: wheels on the bridge (:func:`vbi_exudyn.results.safety.safety_summary`); the step counts are
#: those of :func:`vbi_exudyn.results.safety.contact_events` over the whole run.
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


def case_peaks(result: SimulationResult) -> dict[str, Any]:
    """The peaks of :data:`PEAK_UNITS` of one :class:`~vbi_exudyn.results.result.SimulationResult`
    (name -> float in the units there; the step counts as int)."""
    indices = safety_summary(result)
    name = midspan_point(result)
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
    peaks: dict[str, Any] | None
    seeds: dict[str, Any]
    solver: str | None
    wall_time: float | None
    computed: bool

    @classmethod
    def from_json(cls, case: SweepCase, data: dict[str, Any], computed: bool) -> CaseRecord:
        """The record of ``case`` from its JSON data."""
        return cls(case, data["status"], data["reason"], data["peaks"], data["seeds"],
                   data["solver"], data["wall_time"], computed)

    def peak(self, name: str) -> float:
        """Peak ``name`` of :data:`PEAK_UNITS` (NaN if the case failed before solving)."""
        if self.peaks is None or self.peaks[name] is None:
            return float("nan")
        return float(self.peaks[name])


def _column(key: str) -> str:
    unit = KEY_UNITS.get(key)
    return f"{key} [{unit}]" if unit else key


def _peak_array(records: tuple[CaseRecord, ...], name: str) -> np.ndarray:
    return np.array([np.nan if r.peaks is None else r.peaks[name] for r in records],
                    dtype=float)


def write_summary(sweep: Sweep, records: tuple[CaseRecord, ...],
                  prediction: ResonanceSpeeds | None, out_dir: Path) -> tuple[Path, ...]:
    """sweep.csv, sweep.json and (speed sweeps) fig5.png in ``out_dir``; returns the paths."""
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
    files = [write_text_atomically(out_dir / "sweep.csv", buffer.getvalue())]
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
    files.append(write_text_atomically(out_dir / "sweep.json", json_text(summary)))
    if sweep.is_speed_sweep:
        files.append(speed_sweep_figure(
            out_dir / "fig5.png", [r.case.value(SPEED_KEY) for r in records],
            _peak_array(records, "midspan_uz_max"),
            _peak_array(records, "carbody_az_max_vehicle1"),
            [r.status == "ok" for r in records],
            bridge_speeds_kmh=() if prediction is None else prediction.bridge_speeds_kmh,
            vehicle_speeds_kmh=() if prediction is None else prediction.vehicle_speeds_kmh,
            title=f"{sweep.name}: {sweep.base_path.name}"))
    return tuple(files)
