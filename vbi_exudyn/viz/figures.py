"""Saving report figures: object-oriented matplotlib, atomic PNG output.

The figures are :class:`matplotlib.figure.Figure` objects made without pyplot, so no
backend is chosen or changed (plotting in Jupyter keeps working) and nothing is left in
pyplot's figure list.
"""
from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from bridge_fem.errors import FEModelError
from bridge_fem.figures import save_png
from vbi_exudyn.errors import InputError

__all__ = ["new_figure", "save_figure"]

#: resolution of the written PNGs [dots per inch]
DPI = 120


def new_figure(width: float, height: float) -> Figure:
    """A figure of ``width`` × ``height`` inches, without pyplot."""
    return Figure(figsize=(width, height))


def save_figure(fig: Figure, path: str | Path, tight: bool = True) -> Path:
    """Write ``fig`` as a PNG atomically (readers see the old file or the whole new one);
    creates the folder; returns ``path``."""
    if tight:
        fig.tight_layout()
    try:
        return save_png(fig, path, dpi=DPI, bbox_inches=None)
    except FEModelError as exc:
        raise InputError(str(exc)) from None
