"""Report figures of VBI results (matplotlib, Agg backend: no display needed)."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vbi_exudyn.result import SimulationResult  # noqa: E402

#: index of the car-body z DOF in the 31-DOF vector (DESIGN.md order)
_CARBODY_Z = 1


def _save(fig, path) -> Path:
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _midspan_name(result: SimulationResult) -> str:
    for name in ("midspan_centre_uz", "midspan_uz"):
        if name in result.bridge_point_names:
            return name
    return result.bridge_point_names[0]


def fig3(result: SimulationResult, path, title: str = "", lateral: bool = False) -> Path:
    """The panels of the paper's Fig. 3 for one run; writes a PNG.

    (a) midspan vertical displacement [mm]; (b) normal force of wheel 1 (front wheelset,
    left wheel) of the first vehicle [kN]; (c) its car-body vertical acceleration [m/s²];
    (d) its car-body vertical displacement [m]. With ``lateral`` (runs with wind, the
    paper's Fig. 6) two more: (e) midspan lateral displacement [mm] and (f) the first
    vehicle's car-body lateral acceleration [m/s²].
    """
    t = result.time
    midspan = _midspan_name(result)
    uz, _ = result.bridge_point(midspan)
    fig, axes = plt.subplots(6 if lateral else 4, 1, figsize=(8, 14 if lateral else 10),
                             sharex=True)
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
    return _save(fig, path)


def overlay(results, path, labels=None) -> Path:
    """Overlay of midspan displacement, wheel-1 force and car-body acceleration of several
    results (e.g. two solvers on the same problem); writes a PNG."""
    labels = labels or [r.solver for r in results]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for result, label in zip(results, labels):
        uz, _ = result.bridge_point(_midspan_name(result))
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
    return _save(fig, path)


def speed_sweep_figure(sweep, records: tuple, prediction, path: Path) -> Path:
    """The paper's Fig. 5 for a speed sweep (a :class:`~vbi_exudyn.sweep.Sweep`, its
    case records and the :class:`~vbi_exudyn.resonance.ResonanceSpeeds` or None): (a) peak midspan vertical displacement [mm],
    (b) peak car-body vertical acceleration of vehicle 1 [m/s²] against speed [km/h];
    dashed lines at the predicted bridge resonance speeds, dotted at the vehicle's;
    failed cases (if they have peaks) as red crosses. Written atomically (PNG)."""
    from vbi_exudyn.sweep import SPEED_KEY

    speed = np.array([r.case.value(SPEED_KEY) for r in records], dtype=float)
    ok = np.array([r.status == "ok" for r in records])
    has = np.array([r.peaks is not None for r in records])
    panels = (("midspan_uz_max", 1e3, "(a) peak midspan vertical displacement",
               "max |u_z| [mm]"),
              ("carbody_az_max_vehicle1", 1.0,
               "(b) peak car-body vertical acceleration of vehicle 1", "max |a_z| [m/s²]"))
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    lo, hi = speed.min(), speed.max()
    for ax, (name, scale, title, label) in zip(axes, panels):
        value = np.array([np.nan if r.peaks is None else r.peaks[name] for r in records]) * scale
        ax.plot(speed[ok], value[ok], "o-", ms=3, color="tab:blue", label="sweep")
        if np.any(has & ~ok):
            ax.plot(speed[has & ~ok], value[has & ~ok], "x", color="tab:red",
                    label="failed (rigid contact broken)")
        if prediction is not None:
            for n, v in enumerate(prediction.bridge_speeds_kmh, 1):
                if lo <= v <= hi:
                    ax.axvline(v, color="tab:green", ls="--", lw=1,
                               label=f"bridge mode {n}: {v:.0f} km/h")
            for i, v in enumerate(prediction.vehicle_speeds_kmh, 1):
                if lo <= v <= hi:
                    ax.axvline(v, color="tab:purple", ls=":", lw=1.5,
                               label=f"vehicle bounce, i = {i}: {v:.0f} km/h")
        ax.set_ylabel(label)
        ax.set_title(title, fontsize=10, loc="left")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("train speed [km/h]")
    fig.suptitle(f"{sweep.name}: {sweep.base_path.name}")
    fig.tight_layout()
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".png", dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120)
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.remove(tmp)
    return path
