"""Saving report figures: object-oriented matplotlib, atomic PNG output.

The figures are :class:`matplotlib.figure.Figure` objects made without pyplot, so no
backend is chosen or changed (plotting in Jupyter keeps working) and nothing is left in
pyplot's figure list.
"""
from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from vbi_exudyn._util.files import atomic_path

__all__ = ["new_figure", "save_figure"]

#: resolution of the written PNGs [dots per inch]
DPI = 120


def new_figure(width: float, height: float) -> Figure:
    """A figure of ``width`` × ``height`` inches, without pyplot."""
    return Figure(figsize=(width, height))


def save_figure(fig: Figure, path: str | Path, tight: bool = True) -> Path:
    """Write ``fig`` as a PNG atomically (readers see the old file or the whole new one);
    creates the folder; returns ``path``."""
    path = Path(path)
    if tight:
        fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=DPI)
    return path
