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


def _fit_limits(ax: Any, nodes: np.ndarray, pad: float) -> None:
    """Axis limits of the undeformed box plus ``pad`` [m], box aspect true to scale."""
    lo, hi = nodes.min(axis=0) - pad, nodes.max(axis=0) + pad
    span = hi - lo
    span = np.maximum(span, 0.08 * span.max())
    centre = (lo + hi) / 2
    for setter, c, s in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, span):
        setter(c - s / 2, c + s / 2)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(3))
    ax.set_box_aspect(tuple(span), zoom=1.5)


def plot_deformed_shapes(model: FEModel, displacements: np.ndarray, titles: Sequence[str],
                         path: str | os.PathLike[str],
                         scale: float | None = None) -> tuple[Path, list[Any]]:
    """Grid of 3D views of the deformed model, one panel per row of ``displacements``.

    Each panel draws the undeformed model faintly and the deformed one on top,
    ``nodes + scale * translations``, with the same amplification factor in every panel;
    the factor is stated in the figure title.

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

    Returns
    -------
    (Path, list of Axes3D)
        The written file and the panels' axes (one per instant).
    """
    u = np.asarray(displacements, dtype=float)
    if u.ndim != 2 or u.shape[1] != model.n_dof or u.shape[0] < 1:
        raise FEModelError(f"displacements must have shape (n_panels, {model.n_dof}), "
                           f"got {u.shape}")
    titles = [str(t) for t in titles]
    if len(titles) != u.shape[0]:
        raise FEModelError(f"titles: need one per panel ({u.shape[0]}), got {len(titles)}")
    translations = u.reshape(u.shape[0], -1, DOF_PER_NODE)[:, :, :3]
    if scale is None:
        scale = amplification_factor(model, translations)
    elif not (np.isfinite(scale) and scale > 0):
        raise FEModelError(f"scale must be a positive amplification factor, got {scale!r}")
    scale = float(scale)
    pad = scale * float(np.abs(translations).max())
    n_cols = 1 if u.shape[0] == 1 else 2
    n_rows = -(-u.shape[0] // n_cols)
    fig = Figure(figsize=(7.0 * n_cols, 3.2 * n_rows))
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.93, wspace=0.0, hspace=0.1)
    axes = []
    for k, (shape, title) in enumerate(zip(translations, titles)):
        ax = fig.add_subplot(n_rows, n_cols, k + 1, projection="3d")
        _draw(ax, model, model.nodes, alpha=0.15, labels=False)
        _draw(ax, model, model.nodes + scale * shape, labels=False)
        _fit_limits(ax, model.nodes, pad)
        ax.set_title(title, fontsize=9)
        axes.append(ax)
    fig.suptitle(f"deformed shapes, displacements amplified x {scale:g} "
                 f"(largest translation {pad / scale * 1e3:.3g} mm)")
    return save_png(fig, path), axes
