"""The figure of the EN 1991-2 dynamic check (:mod:`vbi_exudyn.studies.en1991_check`):
``envelope.png``, the deck acceleration, y_dyn / y_stat and (when given) the deck end
rotation against speed per train, with the limit lines and the predicted resonance speeds
(object-oriented matplotlib, :mod:`vbi_exudyn.viz.figures`)."""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vbi_exudyn.viz.figures import new_figure, save_figure

__all__ = ["EnvelopeSeries", "envelope_figure"]

_LINESTYLES = ("-", "--", ":", "-.")


@dataclass(frozen=True, eq=False)
class EnvelopeSeries:
    """One line of the figure: a train (``group``, one colour) on one mass variant
    (``variant``, one line style); NaN values (failed cases) are gaps."""

    label: str
    group: str
    variant: int
    speeds_kmh: np.ndarray
    acceleration: np.ndarray
    ratio: np.ndarray
    rotation: np.ndarray | None = None     # deck end rotation [rad] (third panel)


def envelope_figure(series: Sequence[EnvelopeSeries], acceleration_limit: float,
                    factors: Mapping[str, float], resonances: Mapping[str, Sequence[float]],
                    path: str | Path, title: str = "") -> Path:
    """Write the check figure to ``path`` and return it.

    Parameters
    ----------
    series : sequence of EnvelopeSeries
    acceleration_limit : float
        Deck acceleration limit [m/s²] (a horizontal line on the top panel).
    factors : mapping
        Static dynamic factors (e.g. {"Φ2": 1.2, "Φ3": 1.4}), lines on the bottom panel.
    resonances : mapping
        Group (train) -> predicted resonance speeds [km/h], vertical lines in its colour.
    """
    with_rotation = any(s.rotation is not None for s in series)
    fig = new_figure(10.0, 11.0 if with_rotation else 8.0)
    axes = fig.subplots(3 if with_rotation else 2, 1, sharex=True)
    top, bottom = axes[0], axes[1]
    third = axes[2] if with_rotation else None
    groups = list(dict.fromkeys(s.group for s in series))
    colours = {g: f"C{i % 10}" for i, g in enumerate(groups)}
    for s in series:
        style = _LINESTYLES[s.variant % len(_LINESTYLES)]
        top.plot(s.speeds_kmh, s.acceleration, style, color=colours[s.group], lw=1.2,
                 marker=".", ms=3, label=s.label)
        bottom.plot(s.speeds_kmh, s.ratio, style, color=colours[s.group], lw=1.2,
                    marker=".", ms=3, label=s.label)
        if third is not None and s.rotation is not None:
            third.plot(s.speeds_kmh, 1e3 * s.rotation, style, color=colours[s.group], lw=1.2,
                       marker=".", ms=3, label=s.label)
    for variant in sorted({s.variant for s in series}):
        mine = [s for s in series if s.variant == variant]
        if len({s.speeds_kmh.size for s in mine}) != 1:
            continue
        for ax, name in ((top, "acceleration"), (bottom, "ratio")):
            values = np.stack([getattr(s, name) for s in mine])
            finite = np.isfinite(values)
            if finite.any(axis=0).all():
                ax.plot(mine[0].speeds_kmh, np.where(finite, values, -np.inf).max(axis=0),
                        _LINESTYLES[variant % len(_LINESTYLES)], color="k", lw=2.0,
                        alpha=0.35, label=f"envelope {variant + 1}")
    top.axhline(acceleration_limit, color="r", lw=1.5,
                label=f"limit {acceleration_limit:g} m/s²")
    for i, (name, value) in enumerate(factors.items()):
        bottom.axhline(value, color="r", lw=1.5, ls=_LINESTYLES[i % len(_LINESTYLES)],
                       label=f"{name} = {value:.3f}")
    for group, speeds_kmh in resonances.items():
        colour = colours.get(group, "0.5")
        for v in speeds_kmh:
            for ax in axes:
                ax.axvline(v, color=colour, lw=0.8, ls=":", alpha=0.8)
    top.set_ylabel("peak deck acceleration [m/s²]\n(whole deck)")
    bottom.set_ylabel("y_dyn / y_stat = 1 + φ'_dyn [-]")
    axes[-1].set_xlabel("speed [km/h]   (dotted: 3.6 f1 D / k)")
    top.legend(fontsize=7, ncol=3, loc="upper left")
    bottom.legend(fontsize=7, ncol=3, loc="upper left")
    if third is not None:
        third.set_ylabel("peak deck end rotation [mrad]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    if title:
        top.set_title(title, fontsize=10)
    return save_figure(fig, path)
