"""Report figures of VBI results (object-oriented matplotlib: no backend is set).

Every function takes plain values (results, arrays, numbers) and writes a PNG atomically
through :func:`vbi_exudyn.viz.figures.save_figure`; none imports the studies.
"""
from __future__ import annotations

import re
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from vbi_exudyn.results.points import midspan_point
from vbi_exudyn.results.result import SimulationResult
from vbi_exudyn.vehicles.dofs import N_DOF_VEHICLE, dof_index
from vbi_exudyn.viz.figures import new_figure, save_figure

__all__ = ["build_fig3", "build_speed_sweep_figure", "fig3", "fig3_title", "overlay",
           "point_label", "point_scale", "scenario_description", "speed_sweep_figure"]

#: what the last part of an output point's name measures: (quantity, unit as drawn, scale
#: from the stored m or rad)
_POINT_DOFS = {"ux": ("longitudinal displacement", "mm", 1e3),
               "uy": ("lateral displacement", "mm", 1e3),
               "uz": ("vertical deflection", "mm", 1e3),
               "rx": ("rotation about x", "mrad", 1e3),
               "ry": ("rotation about y", "mrad", 1e3),
               "rz": ("rotation about z", "mrad", 1e3)}

#: where on the cross-section a ``midspan_<where>`` point is: ``midspan_uz`` is the deck
#: centre on every bridge (``midspan_centre_uz``: the arch's name in older result files)
_MIDSPAN_WHERE = {"": "deck centre", "centre": "deck centre",
                  "left_rail": "under the left rail", "right_rail": "under the right rail"}

#: colours of fig3's shading: vehicle 1 on the bridge, any vehicle on the bridge
_BAND_VEHICLE1, _BAND_TRAIN = "tab:orange", "tab:gray"
#: top of fig5's y axes as a multiple of the largest peak (room for the legend)
_SWEEP_HEADROOM = 1.5
#: room for fig3's legend below the panels [in]
_FIG3_LEGEND_HEIGHT = 0.45


def point_label(name: str, unit: bool = True) -> str:
    """A reader's label of a bridge output point, from its name.

    ``"midspan_uz"`` -> ``"midspan vertical deflection, deck centre [mm]"`` (also
    ``"midspan_centre_uz"``, the arch's name in older result files),
    ``"midspan_left_rail_uy"`` -> ``"midspan lateral displacement, under the left rail
    [mm]"``, ``"span2_mid_uz"`` -> ``"vertical deflection, midspan of span 2 [mm]"``,
    ``"deck_3_uz"`` -> ``"vertical deflection, deck point 3 [mm]"``. A name without a
    DOF suffix (``_ux`` ... ``_rz``) is returned as it is.

    Parameters
    ----------
    name : str
        The point's name (``result.bridge_point_names``).
    unit : bool
        Append the unit as drawn ([mm] for translations, [mrad] for rotations; see
        :func:`point_scale`).
    """
    stem, _, dof = name.rpartition("_")
    if not stem or dof not in _POINT_DOFS:
        return name
    quantity, drawn, _ = _POINT_DOFS[dof]
    tail = f" [{drawn}]" if unit else ""
    if stem == "midspan" or stem.startswith("midspan_"):
        where = stem[len("midspan"):].lstrip("_")
        where = _MIDSPAN_WHERE.get(where, where.replace("_", " "))
        return f"midspan {quantity}" + (f", {where}" if where else "") + tail
    match = re.fullmatch(r"span(\d+)_mid", stem)
    if match:
        return f"{quantity}, midspan of span {match.group(1)}{tail}"
    match = re.fullmatch(r"deck_(\d+)", stem)
    if match:
        return f"{quantity}, deck point {match.group(1)}{tail}"
    return f"{quantity}, {stem.replace('_', ' ')}{tail}"


def point_scale(name: str) -> float:
    """Factor from a point's stored history [m or rad] to the unit of
    :func:`point_label` [mm or mrad] (1 for a name without a DOF suffix)."""
    dof = name.rpartition("_")[2]
    return _POINT_DOFS[dof][2] if dof in _POINT_DOFS else 1.0


def _plain(value: Any) -> str:
    """A scenario value for a title: file names by their stem."""
    text = str(value)
    return Path(text).stem if ("/" in text or text.endswith(".toml")
                               or text.endswith(".csv")) else text


def scenario_description(scenario_text: str) -> str:
    """One line naming the run's speed, train, irregularity (and wind) from its scenario
    (TOML) text, e.g. ``"300 km/h, 1 x pioneer_m, irregularity german_low (seed 20161)"``;
    ``""`` when the text is empty or not TOML. Missing keys take the scenario format's
    defaults (:mod:`vbi_exudyn.studies.schema`: train ``paper``, 1 ``pioneer_m``;
    no irregularity)."""
    try:
        data = tomllib.loads(scenario_text) if scenario_text.strip() else {}
    except tomllib.TOMLDecodeError:
        return ""
    if not data:
        return ""
    parts = []
    run, train = data.get("run", {}), data.get("train", {})
    if "speed_kmh" in run:
        parts.append(f"{float(run['speed_kmh']):g} km/h")
    kind = train.get("kind", "paper")
    if kind == "paper":
        parts.append(f"{int(train.get('n_vehicles', 1))} x "
                     f"{_plain(train.get('vehicle', 'pioneer_m'))}")
    elif kind == "hslm":
        parts.append(f"HSLM-A{int(train.get('hslm', 1))}")
    elif kind == "axle_loads":
        parts.append(f"axle loads {_plain(train.get('train', '?'))}")
    else:
        parts.append(str(kind).replace("_", " ")
                     + (f" {_plain(train['vehicle'])}" if "vehicle" in train else ""))
    irregularity = data.get("irregularity", {})
    spectrum = irregularity.get("spectrum", "none")
    if spectrum == "none":
        parts.append("no irregularity")
    elif spectrum == "csv":
        parts.append(f"irregularity from {Path(str(irregularity.get('file', '?'))).name}")
    else:
        seed = irregularity.get("seed")
        parts.append(f"irregularity {spectrum}" + (f" (seed {seed})" if seed is not None
                                                    else ""))
    wind = data.get("wind", {})
    if "mean_speed" in wind:
        parts.append(f"wind {float(wind['mean_speed']):g} m/s")
    return ", ".join(parts)


def fig3_title(result: SimulationResult, title: str = "") -> str:
    """fig3's title: ``title`` (e.g. the scenario name; default "VBI run"; a trailing
    "(<solver>)" is dropped) and, on a second line, the solver and
    :func:`scenario_description`."""
    head = title or "VBI run"
    suffix = f" ({result.solver})"
    if head.endswith(suffix) and len(head) > len(suffix):
        head = head[:-len(suffix)]
    details = scenario_description(result.scenario_text)
    return f"{head}\nsolver {result.solver}" + (f", {details}" if details else "")


def _carbody_z(result: SimulationResult) -> int | None:
    """Index of vehicle 1's car-body (sprung-mass) vertical DOF in
    ``result.vehicle_displacement``; None for moving forces (no DOF)."""
    n_dof = result.vehicle_displacement.shape[2]
    if n_dof == N_DOF_VEHICLE:
        return dof_index("carbody", None, "z")
    return 0 if n_dof else None


def _span(t: np.ndarray, on: np.ndarray) -> tuple[float, float] | None:
    """First and last time [s] at which ``on`` (n_t,) holds."""
    return (float(t[on][0]), float(t[on][-1])) if on.any() else None


def build_fig3(result: SimulationResult, title: str = "", lateral: bool = False) -> Figure:
    """The Figure of :func:`fig3` (not saved): inspect its texts, or save it."""
    t = result.time
    midspan = midspan_point(result)
    uz, _ = result.bridge_point(midspan)
    n_vehicles = result.on_bridge.shape[1]
    everyone = "all vehicles" if n_vehicles > 1 else "the vehicle"
    n_panels = 6 if lateral else 4
    fig = new_figure(8, 1.0 + 2.45 * n_panels)
    axes = fig.subplots(n_panels, 1, sharex=True)
    panels: list[tuple[str, str]] = []                     # (title, y label)

    axes[0].plot(t, uz * point_scale(midspan), color="tab:blue")
    panels.append((f"(a) {point_label(midspan)}, under {everyone} (+ up)", "u_z [mm]"))

    force = result.wheel_normal_force[:, 0, 0, 0] / 1e3
    static = result.static_wheel_load[0, 0, 0] / 1e3
    axes[1].plot(t, force, color="tab:blue")
    axes[1].axhline(static, color="0.3", lw=0.9, ls="--",
                    label=f"static wheel load P0 = {static:.1f} kN (b)")
    panels.append(("(b) vehicle 1: normal force on wheel 1 (front wheelset, left wheel) "
                   "[kN]", "P [kN]"))

    axes[2].plot(t, result.carbody_acceleration[:, 0, 0, 1], color="tab:blue")
    panels.append(("(c) vehicle 1: car-body vertical acceleration, centre [m/s²]",
                   "a_z [m/s²]"))

    k = _carbody_z(result)
    if k is None:
        axes[3].text(0.01, 0.9, "no car body (moving forces)", transform=axes[3].transAxes,
                     va="top", fontsize=8, color="tab:red")
    else:
        z = result.vehicle_displacement[:, 0, k]
        axes[3].plot(t, (z - z[0]) * 1e3, color="tab:blue")
    panels.append(("(d) vehicle 1: car-body vertical displacement from its static "
                   "position (at t = 0, on the rigid run-in; + up) [mm]", "z_c - z_c0 [mm]"))

    if lateral:
        name_y = midspan[:-2] + "uy"
        if name_y in result.bridge_point_names:
            axes[4].plot(t, result.bridge_point(name_y)[0] * point_scale(name_y),
                         color="tab:blue")
        else:
            axes[4].text(0.01, 0.9, f"no output point {name_y}",
                         transform=axes[4].transAxes, va="top", fontsize=8,
                         color="tab:red")
        panels.append((f"(e) {point_label(name_y)}, under {everyone}", "u_y [mm]"))
        axes[5].plot(t, result.carbody_acceleration[:, 0, 0, 0], color="tab:blue")
        panels.append(("(f) vehicle 1: car-body lateral acceleration, centre [m/s²]",
                       "a_y [m/s²]"))

    on_bridge = np.asarray(result.on_bridge, dtype=bool)
    vehicle1 = _span(t, np.asarray(on_bridge[:, 0, :].any(axis=1)))
    train = _span(t, np.asarray(on_bridge.reshape(t.size, -1).any(axis=1)))
    bridge_axes = {0, 4} if lateral else {0}
    for i, (ax, (panel_title, ylabel)) in enumerate(zip(axes, panels)):
        if n_vehicles > 1 and train is not None and i in bridge_axes:
            ax.axvspan(*train, color=_BAND_TRAIN, alpha=0.12, lw=0,
                       label=f"any of the {n_vehicles} vehicles on the bridge "
                             f"({'a, e' if lateral else 'a'})")
        if vehicle1 is not None:
            ax.axvspan(*vehicle1, color=_BAND_VEHICLE1, alpha=0.12, lw=0,
                       label="vehicle 1 on the bridge")
        ax.set_title(panel_title, fontsize=9, loc="left")
        ax.set_ylabel(ylabel)
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("time [s]")
    handles: dict[str, Any] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, handle)
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=2,
               fontsize=8, frameon=False)
    fig.suptitle(fig3_title(result, title), fontsize=11)
    fig.tight_layout(rect=(0.0, _FIG3_LEGEND_HEIGHT / fig.get_figheight(), 1.0, 1.0))
    return fig


def fig3(result: SimulationResult, path: str | Path, title: str = "",
         lateral: bool = False) -> Path:
    """The panels of the paper's Fig. 3 for one run; writes a PNG.

    (a) midspan vertical deflection under the whole train [mm]; (b) normal force of
    wheel 1 (front wheelset, left wheel) of vehicle 1 [kN] with its static load (dashed);
    (c) vehicle 1's car-body vertical acceleration at its centre [m/s²]; (d) vehicle 1's
    car-body vertical displacement from its static position (the value at t = 0, on the
    rigid run-in) [mm]. With ``lateral`` (runs with wind, the paper's Fig. 6) two more:
    (e) midspan lateral displacement [mm] and (f) vehicle 1's car-body lateral
    acceleration [m/s²]. Shaded: while vehicle 1 (orange) and, with several vehicles,
    any vehicle (grey, bridge panels) is on the bridge; the legend below the panels
    names the shading and the static wheel load.

    Parameters
    ----------
    result : SimulationResult
    path : path
        The PNG (written atomically).
    title : str
        First line of the title, e.g. the scenario name (default "VBI run"); a second
        line gives the solver, speed, train and irregularity (the last three from
        ``result.scenario_text``; :func:`fig3_title`).
    lateral : bool
        Add panels (e) and (f).
    """
    return save_figure(build_fig3(result, title, lateral), path, tight=False)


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

    Both y axes start at zero (a variation of a few per cent must not look like a sharp
    peak); each panel states the range of the successful cases' peaks and its size
    relative to the largest.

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
    return save_figure(build_speed_sweep_figure(
        speed_kmh, midspan_uz, carbody_az, ok, bridge_speeds_kmh=bridge_speeds_kmh,
        vehicle_speeds_kmh=vehicle_speeds_kmh, title=title), path)


def build_speed_sweep_figure(speed_kmh: ArrayLike, midspan_uz: ArrayLike,
                             carbody_az: ArrayLike, ok: ArrayLike, *,
                             bridge_speeds_kmh: Sequence[float] = (),
                             vehicle_speeds_kmh: Sequence[float] = (),
                             title: str = "") -> Figure:
    """The Figure of :func:`speed_sweep_figure` (not saved; same arguments but the
    path)."""
    speed = np.asarray(speed_kmh, dtype=float)
    ok = np.asarray(ok, dtype=bool)
    peaks = (np.asarray(midspan_uz, dtype=float), np.asarray(carbody_az, dtype=float))
    has = ~np.isnan(peaks[0])
    panels = ((1e3, "(a) peak midspan vertical displacement (all vehicles)", "max |u_z|",
               "mm"),
              (1.0, "(b) peak car-body vertical acceleration of vehicle 1", "max |a_z|",
               "m/s²"))
    fig = new_figure(8, 7)
    axes = fig.subplots(2, 1, sharex=True)
    lo, hi = speed.min(), speed.max()
    for ax, values, (scale, label_title, label, unit) in zip(axes, peaks, panels):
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
        finite = value[np.isfinite(value)]
        top = float(finite.max()) if finite.size else 0.0
        # zero-based: true proportions; the head room above the peaks holds the legend
        ax.set_ylim(0.0, _SWEEP_HEADROOM * top if top > 0 else 1.0)
        good = value[ok & np.isfinite(value)]
        if good.size and good.max() > 0:
            bottom, largest = float(good.min()), float(good.max())
            ax.text(0.99, 0.03, f"successful cases: {bottom:#.4g} ... {largest:#.4g} {unit}, "
                    f"a range of {(largest - bottom) / largest * 100:.2g} % of the largest",
                    transform=ax.transAxes, ha="right", va="bottom", fontsize=8,
                    bbox=dict(facecolor="white", edgecolor="none", alpha=0.8))
        ax.set_ylabel(f"{label} [{unit}]")
        ax.set_title(label_title, fontsize=10, loc="left")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8, loc="upper left", ncol=3)
    axes[-1].set_xlabel("train speed [km/h]")
    fig.suptitle(title)
    return fig
