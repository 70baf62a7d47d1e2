"""Names of a result's standard bridge output points, and the peaks of every output."""
from __future__ import annotations

from typing import Any

import numpy as np

from vbi_exudyn.errors import InputError
from vbi_exudyn.results.result import SimulationResult

__all__ = ["MIDSPAN_POINTS", "midspan_point", "output_peaks", "point_unit"]

#: The stems of the deck-centre midspan output point, by preference (each name ends in
#: the DOF, ``_uz`` / ``_uy``): ``midspan``, the name every problem builder gives it
#: (:func:`~vbi_exudyn.problem.arch_problem`, :func:`~vbi_exudyn.problem.beam_problem`),
#: then ``midspan_centre``, the arch's name in results written before the names were
#: made the same on every bridge (old files keep their names: names are data).
MIDSPAN_POINTS = ("midspan", "midspan_centre")


def midspan_point(result: SimulationResult, dof: str = "uz") -> str:
    """The name of the result's deck-centre midspan output point of ``dof``.

    The one place that looks the midspan point up by name: ``midspan_<dof>`` (every
    bridge now), else ``midspan_centre_<dof>`` (an arch result written with the older
    name, :data:`MIDSPAN_POINTS`).

    Parameters
    ----------
    result : SimulationResult
        A result (new or read from an old file).
    dof : str
        ``"uz"`` (vertical, default) or ``"uy"`` (lateral).

    Returns
    -------
    str
        The point's name, e.g. ``"midspan_uz"``.

    Raises
    ------
    InputError
        The result has no midspan point of that DOF (its point names are listed).
    """
    for stem in MIDSPAN_POINTS:
        name = f"{stem}_{dof}"
        if name in result.bridge_point_names:
            return name
    raise InputError(f"result: no midspan {dof} output point (one of "
                     f"{[f'{s}_{dof}' for s in MIDSPAN_POINTS]}); it has "
                     f"{list(result.bridge_point_names)}")


def point_unit(name: str, acceleration: bool = False) -> str:
    """The unit of an output point's history from its DOF suffix (``..._uz``: m, or
    m/s2; ``..._ry``: rad, or rad/s2)."""
    rotation = name.rsplit("_", 1)[-1].startswith("r")
    base = "rad" if rotation else "m"
    return f"{base}/s2" if acceleration else base


def _peak(values: np.ndarray, time: np.ndarray, unit: str) -> dict[str, Any]:
    if values.size == 0:
        return {"unit": unit, "max": None, "min": None, "abs_max": None, "time_abs_max": None}
    k = int(np.argmax(np.abs(values)))
    return {"unit": unit, "max": float(values.max()), "min": float(values.min()),
            "abs_max": float(abs(values[k])), "time_abs_max": float(time[k])}


def output_peaks(result: SimulationResult) -> dict[str, dict[str, dict[str, Any]]]:
    """Peaks of every output over the whole run: for each bridge point its displacement
    and acceleration, for each member output its force, as ``{"unit", "max", "min",
    "abs_max", "time_abs_max"}`` (the time [s] of the largest absolute value).

    Returns
    -------
    dict
        ``{"points": {name: {"displacement": ..., "acceleration": ...}},
        "members": {name: ...}}``.
    """
    t = result.time
    points = {name: {"displacement": _peak(result.bridge_displacement[:, k], t,
                                           point_unit(name)),
                     "acceleration": _peak(result.bridge_acceleration[:, k], t,
                                           point_unit(name, acceleration=True))}
              for k, name in enumerate(result.bridge_point_names)}
    members = {name: _peak(result.member_force[:, k], t, unit)
               for k, (name, unit) in enumerate(zip(result.member_force_names,
                                                    result.member_force_units))}
    return {"points": points, "members": members}
