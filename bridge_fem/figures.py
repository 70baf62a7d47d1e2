"""Matplotlib 3D figures of a model, a mode shape and deformed shapes (PNG, for reports).

The figures are :class:`matplotlib.figure.Figure` objects drawn without pyplot, so no
backend is selected or changed (no display needed in batch runs, and the user's backend,
e.g. in Jupyter, is left alone). PNG files are written atomically
(:func:`bridge_fem.atomic.atomic_path`).
"""
from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

from bridge_fem.assembly import DOF_PER_NODE
from bridge_fem.atomic import atomic_path
from bridge_fem.errors import FEModelError
from bridge_fem.modal import ModalBridge
from bridge_fem.model import FEModel

_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
            "tab:pink", "tab:olive", "tab:cyan", "tab:gray")


def _draw(ax: Any, model: FEModel, xyz: np.ndarray, alpha: float = 1.0,
          labels: bool = True) -> None:
    for k, group in enumerate(model.groups):
        colour = _COLOURS[k % len(_COLOURS)]
        cells = xyz[group.connectivity]
        if group.kind == "shell":
            ax.add_collection3d(Poly3DCollection(cells, facecolor=colour, edgecolor="none",
                                                 alpha=0.25 * alpha))
        else:
            ax.add_collection3d(Line3DCollection(cells, colors=colour, linewidths=0.8,
                                                 alpha=alpha,
                                                 label=group.name if labels else None))
    lo, hi = xyz.min(axis=0), xyz.max(axis=0)
    centre, half = (lo + hi) / 2, (hi - lo).max() / 2
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_zlabel("Z [m]")


def save_png(fig: Figure, path: str | os.PathLike[str], dpi: int = 150,
             bbox_inches: str | None = "tight") -> Path:
    """Write ``fig`` as a PNG atomically (the one figure writer of both packages; readers
    see the old file or the whole new one); creates the folder; returns ``path``."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise FEModelError(f"figure {str(path)!r}: the file name must end in .png")
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches=bbox_inches)
    return path


def plot_model(model: FEModel, path: str | os.PathLike[str], title: str = "") -> Path:
    """3D view of the undeformed model, one colour per element group; writes a PNG."""
    fig = Figure(figsize=(10, 5))
    ax = fig.add_subplot(projection="3d")
    _draw(ax, model, model.nodes)
    ax.legend(loc="upper left", fontsize=7)
    ax.set_title(title or f"{model.n_nodes} nodes, {model.n_dof} DOF")
    return save_png(fig, path)


def plot_mode(model: FEModel, modal: ModalBridge, mode: int, path: str | os.PathLike[str],
              scale: float | None = None) -> Path:
    """3D view of mode ``mode`` (1-based) over the faint undeformed model; writes a PNG.

    Parameters
    ----------
    scale : float, optional
        Largest modal translation drawn [m] (default 5 % of the model's extent).
    """
    if not 1 <= mode <= modal.n_modes:
        raise FEModelError(f"mode must be in 1..{modal.n_modes}, got {mode}")
    shape = modal.phi[:, mode - 1].reshape(-1, DOF_PER_NODE)[:, :3]
    extent = float(np.ptp(model.nodes, axis=0).max())
    scale = 0.05 * extent if scale is None else float(scale)
    deformed = model.nodes + shape * scale / np.abs(shape).max()
    fig = Figure(figsize=(10, 5))
    ax = fig.add_subplot(projection="3d")
    _draw(ax, model, model.nodes, alpha=0.15, labels=False)
    _draw(ax, model, deformed)
    ax.set_title(f"mode {mode}: {modal.frequencies_hz[mode - 1]:.3f} Hz, "
                 f"{modal.mode_class[mode - 1]}")
    return save_png(fig, path)


def _nice_factor(value: float) -> float:
    """The largest of 1, 2, 5 x 10^k not above ``value`` (> 0)."""
    decade = 10.0 ** np.floor(np.log10(value))
    return float(max(m for m in (1.0, 2.0, 5.0, 10.0) if m * decade <= value * (1 + 1e-12))
                 * decade)


def amplification_factor(model: FEModel, translations: np.ndarray) -> float:
    """Default amplification of :func:`plot_deformed_shapes`: the largest translation
    [m] of all panels is drawn as about 12 % of the model's largest dimension (a few mm on
    a 140 m arch must show), the factor rounded down to 1, 2 or 5 x 10^k [-] so that it
    reads well; 1 if nothing moves."""
    peak = float(np.abs(translations).max()) if translations.size else 0.0
    if peak == 0.0:
        return 1.0
    extent = float(np.ptp(model.nodes, axis=0).max())
    return _nice_factor(0.12 * extent / peak)


def _fit_limits(ax: Any, nodes: np.ndarray, pad: float, zoom: float = 1.0) -> None:
    """Axis limits of the undeformed box plus ``pad`` [m], box aspect true to scale."""
    lo, hi = nodes.min(axis=0) - pad, nodes.max(axis=0) + pad
    span = hi - lo
    span = np.maximum(span, 0.08 * span.max())
    centre = (lo + hi) / 2
    for setter, c, s in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, span):
        setter(c - s / 2, c + s / 2)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(3))
    ax.set_box_aspect(tuple(span), zoom=zoom)


#: colour map of the displacement magnitude |u| in :func:`plot_deformed_shapes`
DEFORMED_CMAP = "viridis"
#: view of the deformed-shape panels [deg]: elevation and azimuth (the X axis, along the
#: bridge, runs almost across the panel)
DEFORMED_VIEW = (22.0, -72.0)
#: zoom of the deformed-shape panels: a 3D axes is square, the drawing (not clipped to it)
#: extends beyond it so that a long bridge fills its wide panel
DEFORMED_ZOOM = 1.5


def _draw_magnitude(ax: Any, model: FEModel, xyz: np.ndarray, magnitude: np.ndarray,
                    norm: Normalize, cmap: Any) -> None:
    """Draw the model at ``xyz``, every element coloured by the mean of ``magnitude``
    over its nodes (same units as ``norm``)."""
    for group in model.groups:
        cells = xyz[group.connectivity]
        values = magnitude[group.connectivity].mean(axis=1)
        if group.kind == "shell":
            collection = Poly3DCollection(cells, facecolors=cmap(norm(values)),
                                          edgecolor="none", alpha=0.45)
        else:
            collection = Line3DCollection(cells, cmap=cmap, norm=norm, linewidths=1.0)
            collection.set_array(values)
        ax.add_collection3d(collection)
        collection.set_clip_on(False)


def _deck_line(model: FEModel) -> np.ndarray:
    """Nodes of the deck line the axle markers sit on: of the lowest nodes (the deck
    level, within 1 % of the model's extent), those on the line nearest the centre in Y,
    sorted by X."""
    nodes = model.nodes
    extent = float(np.ptp(nodes, axis=0).max()) or 1.0
    low = np.flatnonzero(nodes[:, 2] <= nodes[:, 2].min() + 0.01 * extent)
    y_mid = 0.5 * (nodes[:, 1].min() + nodes[:, 1].max())
    y_line = nodes[low[np.argmin(np.abs(nodes[low, 1] - y_mid))], 1]
    line = low[np.abs(nodes[low, 1] - y_line) <= 1e-6 * extent]
    return line[np.argsort(nodes[line, 0], kind="stable")]


def _mark_axles(ax: Any, nodes: np.ndarray, xyz: np.ndarray, line: np.ndarray,
                x_axles: np.ndarray) -> None:
    """The train's extent on the deck between the first and last axle positions
    ``x_axles`` [m] (thick black line on the deformed deck) and the two axles (red
    triangles); NaN positions are left out."""
    x = np.sort(x_axles[np.isfinite(x_axles)])
    if x.size == 0:
        return
    x_nodes = nodes[line, 0]

    def on_deck(xs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return (xs + np.interp(xs, x_nodes, xyz[line, 0] - x_nodes),
                np.interp(xs, x_nodes, xyz[line, 1]), np.interp(xs, x_nodes, xyz[line, 2]))

    if x.size > 1:
        ax.plot(*on_deck(np.linspace(x[0], x[-1], 60)), color="black", lw=3.0,
                solid_capstyle="butt", zorder=10, clip_on=False)
    ax.plot(*on_deck(np.array([x[0], x[-1]])), ls="none", marker="v", ms=8,
            color="tab:red", markeredgecolor="black", zorder=11, clip_on=False)


def plot_deformed_shapes(model: FEModel, displacements: np.ndarray, titles: Sequence[str],
                         path: str | os.PathLike[str], scale: float | None = None,
                         axle_x: np.ndarray | Sequence[Sequence[float]] | None = None
                         ) -> tuple[Path, list[Any]]:
    """Grid of 3D views of the deformed model, one panel per row of ``displacements``.

    Each panel draws the undeformed model faintly (grey) and the deformed one on top,
    ``nodes + scale * translations``, every element coloured by the magnitude of its
    nodes' translation |u| [mm] on one colour scale for all panels (the colour bar on
    the right). The amplification factor is the same in every panel and stated once, in
    the figure title. With ``axle_x`` each panel also marks where the train is: the first
    and last axle on the bridge (red triangles) joined by a thick black line on the deck.

    Parameters
    ----------
    model : FEModel
    displacements : (n_panels, n_dof) array
        Nodal displacements in the model's DOF numbering [m, rad] (rotations not drawn).
    titles : sequence of str
        One title per panel (e.g. the time instant).
    path : str or Path
        PNG file to write.
    scale : float, optional
        Amplification factor [-], > 0 (default :func:`amplification_factor`).
    axle_x : (n_panels, k) array, optional
        Positions along the model's X axis [m] of the axles to mark in each panel, e.g.
        (first, last) axle on the bridge; NaN where a panel has none. The markers sit on
        the deformed deck (the lowest line of nodes nearest the centre in Y).

    Returns
    -------
    (Path, list of Axes3D)
        The written file and the panels' axes (one per instant); the colour bar's axes
        is ``axes[0].figure.axes[-1]``.
    """
    u = np.asarray(displacements, dtype=float)
    if u.ndim != 2 or u.shape[1] != model.n_dof or u.shape[0] < 1:
        raise FEModelError(f"displacements must have shape (n_panels, {model.n_dof}), "
                           f"got {u.shape}")
    titles = [str(t) for t in titles]
    if len(titles) != u.shape[0]:
        raise FEModelError(f"titles: need one per panel ({u.shape[0]}), got {len(titles)}")
    marks = None
    if axle_x is not None:
        marks = np.asarray(axle_x, dtype=float)
        if marks.ndim == 1:
            marks = marks[:, None]
        if marks.ndim != 2 or marks.shape[0] != u.shape[0]:
            raise FEModelError(f"axle_x: need one row of positions per panel "
                               f"({u.shape[0]}), got shape {np.shape(axle_x)}")
    translations = u.reshape(u.shape[0], -1, DOF_PER_NODE)[:, :, :3]
    if scale is None:
        scale = amplification_factor(model, translations)
    elif not (np.isfinite(scale) and scale > 0):
        raise FEModelError(f"scale must be a positive amplification factor, got {scale!r}")
    scale = float(scale)
    peak = float(np.abs(translations).max())
    pad = scale * peak
    magnitude_mm = np.linalg.norm(translations, axis=2) * 1e3
    norm = Normalize(0.0, float(magnitude_mm.max()) or 1.0)
    cmap = colormaps[DEFORMED_CMAP]
    line = _deck_line(model) if marks is not None else None
    n_cols = 1 if u.shape[0] == 1 else 2
    n_rows = -(-u.shape[0] // n_cols)
    cell_w, cell_h = 5.6, 2.8
    bar_w, title_h, bottom_h = 1.1, 0.6, 0.3                     # [in]
    width, height = cell_w * n_cols + bar_w, cell_h * n_rows + title_h + bottom_h
    fig = Figure(figsize=(width, height))
    right = cell_w * n_cols / width
    fig.subplots_adjust(left=0.0, right=right, bottom=bottom_h / height,
                        top=1.0 - title_h / height,
                        wspace=0.0, hspace=0.0)
    axes = []
    for k, (shape, title) in enumerate(zip(translations, titles)):
        ax = fig.add_subplot(n_rows, n_cols, k + 1, projection="3d")
        ax.view_init(*DEFORMED_VIEW)
        for collection in _undeformed(model):
            ax.add_collection3d(collection)
            collection.set_clip_on(False)
        deformed = model.nodes + scale * shape
        _draw_magnitude(ax, model, deformed, magnitude_mm[k], norm, cmap)
        if marks is not None and line is not None:
            _mark_axles(ax, model.nodes, deformed, line, marks[k])
        _fit_limits(ax, model.nodes, pad, zoom=DEFORMED_ZOOM)
        ax.set_xlabel("X [m]", labelpad=-4)
        ax.set_ylabel("Y [m]", labelpad=-4)
        ax.set_zlabel("Z [m]", labelpad=-4)
        ax.tick_params(labelsize=7, pad=-2)
        ax.set_title(title, fontsize=9, pad=0, y=0.98)
        axes.append(ax)
    cax = fig.add_axes((right + 0.25 * bar_w / width, 0.12, 0.18 * bar_w / width,
                        1.0 - title_h / height - 0.2))
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=cax,
                 label="displacement magnitude |u| [mm]")
    heading = (f"deformed shapes: displacements amplified x {scale:g} in every panel "
               f"(largest translation {peak * 1e3:.3g} mm); grey: undeformed")
    if marks is not None:
        heading += ("\nred triangles: first and last axle on the bridge, "
                    "black line: the train between them")
    fig.suptitle(heading, fontsize=10)
    return save_png(fig, path, bbox_inches=None), axes


def _undeformed(model: FEModel) -> list[Any]:
    """Faint grey collections of the undeformed model."""
    out: list[Any] = []
    for group in model.groups:
        cells = model.nodes[group.connectivity]
        if group.kind == "shell":
            out.append(Poly3DCollection(cells, facecolor="0.6", edgecolor="none",
                                        alpha=0.08))
        else:
            out.append(Line3DCollection(cells, colors="0.55", linewidths=0.6, alpha=0.35))
    return out
