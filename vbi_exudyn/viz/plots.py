"""Report figures of VBI results (object-oriented matplotlib: no backend is set).

Every function takes plain values (results, arrays, numbers) and writes a PNG atomically
through :func:`vbi_exudyn.viz.figures.save_figure`; none imports the studies.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from vbi_exudyn.results.points import midspan_point
from vbi_exudyn.results.result import SimulationResult
from vbi_exudyn.viz.figures import new_figure, save_figure

__all__ = ["fig3", "overlay", "speed_sweep_figure"]

#: index of the car-body z DOF in the 31-DOF vector (DESIGN.md order)
_CARBODY_Z = 1


def fig3(result: SimulationResult, path: str | Path, title: str = "",
         lateral: bool = False) -> Path:
    """The panels of the paper's Fig. 3 for one run; writes a PNG.

    (a) midspan vertical displacement [mm]; (b) normal force of wheel 1 (front wheelset,
    left wheel) of the first vehicle [kN]; (c) its car-body vertical acceleration [m/s²];
    (d) its car-body vertical displacement [m]. With ``lateral`` (runs with wind, the
    paper's Fig. 6) two more: (e) midspan lateral displacement [mm] and (f) the first
    vehicle's car-body lateral acceleration [m/s²].
    """
    t = result.time
    midspan = midspan_point(result)
    uz, _ = result.bridge_point(midspan)
    fig = new_figure(8, 14 if lateral else 10)
    axes = fig.subplots(6 if lateral else 4, 1, sharex=True)
    axes[0].plot(t, uz * 1e3)
    axes[0].set_ylabel(f"{midspan} [mm]")
    axes[1].plot(t, result.wheel_normal_force[:, 0, 0, 0] / 1e3)
    axes[1].axhline(result.static_wheel_load[0, 0, 0] / 1e3, color="gray", lw=0.8, ls="--")
    axes[1].set_ylabel("wheel 1 normal force [kN]")
    axes[2].plot(t, result.carbody_acceleration[:, 0, 0, 1])
    axes[2].set_ylabel("car-body vert. acc. [m/s²]")
    if result.vehicle_displacement.shape[2] > _CARBODY_Z:
        axes[3].plot(t, result.vehicle_displacement[:, 0, _CARBODY_Z])
    else:
        axes[3].plot(t, result.vehicle_displacement[:, 0, 0] if
                     result.vehicle_displacement.shape[2] else np.zeros_like(t))
    axes[3].set_ylabel("car-body vert. disp. [m]")
    if lateral:
        name_y = midspan[:-2] + "uy"
        if name_y in result.bridge_point_names:
            axes[4].plot(t, result.bridge_point(name_y)[0] * 1e3)
        axes[4].set_ylabel(f"{name_y} [mm]")
        axes[5].plot(t, result.carbody_acceleration[:, 0, 0, 0])
        axes[5].set_ylabel("car-body lat. acc. [m/s²]")
    axes[-1].set_xlabel("time [s]")
    on = result.on_bridge[:, 0, :].any(axis=1)
    if on.any():
        for ax in axes:
            ax.axvspan(t[on][0], t[on][-1], color="tab:orange", alpha=0.08, lw=0)
    for ax in axes:
        ax.grid(True, lw=0.3)
    fig.suptitle(title or f"{result.solver}: first vehicle and midspan")
    return save_figure(fig, path)


def overlay(results: Sequence[SimulationResult], path: str | Path,
            labels: Sequence[str] | None = None) -> Path:
    """Overlay of midspan displacement, wheel-1 force and car-body acceleration of several
    results (e.g. two solvers on the same problem); writes a PNG."""
    labels = labels or [r.solver for r in results]
    fig = new_figure(8, 8)
    axes = fig.subplots(3, 1, sharex=True)
    for result, label in zip(results, labels):
        uz, _ = result.bridge_point(midspan_point(result))
        axes[0].plot(result.time, uz * 1e3, label=label)
        axes[1].plot(result.time, result.wheel_normal_force[:, 0, 0, 0] / 1e3, label=label)
        axes[2].plot(result.time, result.carbody_acceleration[:, 0, 0, 1], label=label)
    axes[0].set_ylabel("midspan uz [mm]")
    axes[1].set_ylabel("wheel 1 P [kN]")
    axes[2].set_ylabel("car-body vert. acc. [m/s²]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, lw=0.3)
        ax.legend(loc="upper right", fontsize=8)
    return save_figure(fig, path)


def speed_sweep_figure(path: str | Path, speed_kmh: ArrayLike, midspan_uz: ArrayLike,
                       carbody_az: ArrayLike, ok: ArrayLike, *,
                       bridge_speeds_kmh: Sequence[float] = (),
                       vehicle_speeds_kmh: Sequence[float] = (), title: str = "") -> Path:
    """The paper's Fig. 5 for a speed sweep: (a) peak midspan vertical displacement [mm],
    (b) peak car-body vertical acceleration of vehicle 1 [m/s²] against speed [km/h].

    Parameters
    ----------
    path : path
        The PNG (written atomically).
    speed_kmh : (n,) array
        Train speed of each case [km/h].
    midspan_uz, carbody_az : (n,) arrays
        The two peaks of each case [m], [m/s²]; NaN where a case has none.
    ok : (n,) bool array
        Cases that succeeded; failed cases with peaks are drawn as red crosses.
    bridge_speeds_kmh, vehicle_speeds_kmh : sequences of float
        Predicted resonance speeds (:class:`~vbi_exudyn.studies.resonance.ResonanceSpeeds`),
        drawn dashed (bridge modes) and dotted (vehicle bounce) where in range.
    title : str
    """
    speed = np.asarray(speed_kmh, dtype=float)
    ok = np.asarray(ok, dtype=bool)
    peaks = (np.asarray(midspan_uz, dtype=float), np.asarray(carbody_az, dtype=float))
    has = ~np.isnan(peaks[0])
    panels = ((1e3, "(a) peak midspan vertical displacement", "max |u_z| [mm]"),
              (1.0, "(b) peak car-body vertical acceleration of vehicle 1",
               "max |a_z| [m/s²]"))
    fig = new_figure(8, 7)
    axes = fig.subplots(2, 1, sharex=True)
    lo, hi = speed.min(), speed.max()
    for ax, values, (scale, label_title, label) in zip(axes, peaks, panels):
        value = values * scale
        ax.plot(speed[ok], value[ok], "o-", ms=3, color="tab:blue", label="sweep")
        if np.any(has & ~ok):
            ax.plot(speed[has & ~ok], value[has & ~ok], "x", color="tab:red",
                    label="failed (rigid contact broken)")
        for n, v in enumerate(bridge_speeds_kmh, 1):
            if lo <= v <= hi:
                ax.axvline(v, color="tab:green", ls="--", lw=1,
                           label=f"bridge mode {n}: {v:.0f} km/h")
        for i, v in enumerate(vehicle_speeds_kmh, 1):
            if lo <= v <= hi:
                ax.axvline(v, color="tab:purple", ls=":", lw=1.5,
                           label=f"vehicle bounce, i = {i}: {v:.0f} km/h")
        ax.set_ylabel(label)
        ax.set_title(label_title, fontsize=10, loc="left")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("train speed [km/h]")
    fig.suptitle(title)
    return save_figure(fig, path)
