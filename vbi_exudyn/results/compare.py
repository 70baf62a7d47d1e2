"""Comparison of two results of the same problem (e.g. the Exudyn and condensed solvers).

NRMSE here is the root-mean-square difference of two histories divided by the range
(max − min) of the reference history — the usual normalised RMS error; it does not
flatter a signal with a large mean (a wheel force oscillating about 71 kN).
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from vbi_exudyn.errors import InputError
from vbi_exudyn.results.points import midspan_point
from vbi_exudyn.results.result import SimulationResult

__all__ = ["nrmse", "compare_results", "format_comparison"]


def nrmse(values: ArrayLike, reference: ArrayLike) -> float:
    """rms(values − reference) / (max(reference) − min(reference))."""
    values, reference = np.asarray(values, float), np.asarray(reference, float)
    span = float(np.ptp(reference))
    rms = float(np.sqrt(np.mean((values - reference) ** 2)))
    return rms / span if span > 0 else rms


def compare_results(result: SimulationResult, reference: SimulationResult) -> list[dict[str, Any]]:
    """Rows (quantity, peak of each, relative peak difference, NRMSE) for the histories of
    the paper's Fig. 3: midspan displacement, wheel-1 force, car-body vertical
    acceleration and displacement of the first vehicle."""
    if result.time.shape != reference.time.shape or not np.allclose(result.time,
                                                                    reference.time):
        raise InputError("compare_results: the two results have different time axes")
    name = midspan_point(reference)
    pairs = [
        (f"{name} [m]", result.bridge_point(name)[0], reference.bridge_point(name)[0]),
        ("wheel 1 normal force [N]", result.wheel_normal_force[:, 0, 0, 0],
         reference.wheel_normal_force[:, 0, 0, 0]),
        ("car-body vertical acceleration [m/s2]", result.carbody_acceleration[:, 0, 0, 1],
         reference.carbody_acceleration[:, 0, 0, 1]),
    ]
    rows = []
    for label, a, b in pairs:
        peak_a, peak_b = float(np.abs(a).max()), float(np.abs(b).max())
        rows.append({"quantity": label, "peak": peak_a, "peak_reference": peak_b,
                     "peak_difference": (peak_a - peak_b) / peak_b if peak_b else 0.0,
                     "nrmse": nrmse(a, b)})
    return rows


def format_comparison(rows: list[dict[str, Any]],
                      names: Sequence[str] = ("result", "reference")) -> str:
    """Plain-text table of :func:`compare_results` rows."""
    head = (f"{'quantity':<40} {'peak ' + names[0]:>14} {'peak ' + names[1]:>14} "
            f"{'peak diff':>10} {'NRMSE':>9}")
    lines = [head]
    for r in rows:
        lines.append(f"{r['quantity']:<40} {r['peak']:>14.6g} {r['peak_reference']:>14.6g} "
                     f"{r['peak_difference']:>10.3%} {r['nrmse']:>9.3%}")
    return "\n".join(lines)
