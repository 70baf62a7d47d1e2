"""Bridge deformed shapes from a run: u(t) = Φ q(t) at chosen instants.

A result stores the bridge's modal coordinates q(t) of the mass-normalised modes Φ
(:class:`~bridge_fem.modal.ModalBridge`, all 6 DOFs per node). The nodal displacements
at a stored instant are ``u = Φ q``; no interpolation in time is done: every shape is a
state the solver actually computed (the sample nearest to the instant asked for).

* :func:`nodal_displacements` — u = Φ q for chosen samples.
* :func:`series_indices` — samples every ``step`` seconds over the whole run (VTK series).
* :func:`paper_instants` — the six instants of the paper's Fig. 4: evenly spaced while
  the train is on the bridge.
* :func:`write_deformed_series` and :func:`write_fig4` — the ParaView series and the
  figure of a run.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from bridge_fem.figures import plot_deformed_shapes
from bridge_fem.io import write_mesh, write_series
from bridge_fem.modal import ModalBridge
from bridge_fem.model import FEModel
from vbi_exudyn.errors import InputError
from vbi_exudyn.results.result import SimulationResult

__all__ = ["FIG4_PANELS", "check_model", "nodal_displacements", "nearest_samples",
           "series_indices", "on_bridge_interval", "paper_instants", "vehicles_on_bridge",
           "panel_title", "write_deformed_series", "write_fig4"]

#: panels of the paper's Fig. 4 (a)-(f)
FIG4_PANELS = 6


def check_model(model: FEModel | None, bridge: ModalBridge) -> FEModel:
    """``model``, or an InputError unless the FE ``model`` is the one ``bridge.phi`` was
    computed on (same DOF count)."""
    if model is None:
        raise InputError("model: the FE model behind the modal bridge is needed "
                         "(problem.fe_model is None)")
    if bridge.phi.shape[0] != model.n_dof:
        raise InputError(f"model: has {model.n_dof} DOFs but the modal bridge's phi has "
                         f"{bridge.phi.shape[0]} rows (a different mesh)")
    return model


def nodal_displacements(bridge: ModalBridge, result: SimulationResult,
                        indices: Sequence[int] | np.ndarray) -> np.ndarray:
    """Nodal displacements u = Φ q at the result samples ``indices``.

    Parameters
    ----------
    bridge : ModalBridge
        The modal basis the run used (``problem.bridge``), phi of shape (n_dof, n_modes).
    result : SimulationResult
    indices : sequence of int
        Time-sample indices into ``result.time``.

    Returns
    -------
    (len(indices), n_dof) array
        Translations [m] and rotations [rad] in the model's DOF numbering.
    """
    q = np.asarray(result.modal_displacement, dtype=float)
    if q.shape[1] != bridge.phi.shape[1]:
        raise InputError(f"result: has {q.shape[1]} modal coordinates, the bridge "
                         f"{bridge.phi.shape[1]} modes")
    indices = np.asarray(indices, dtype=int)
    if indices.ndim != 1 or np.any(indices < 0) or np.any(indices >= q.shape[0]):
        raise InputError(f"indices: must be sample numbers in 0..{q.shape[0] - 1}")
    return q[indices] @ bridge.phi.T


def nearest_samples(time: ArrayLike, instants: ArrayLike) -> np.ndarray:
    """Indices of the samples of ``time`` [s] nearest to each of ``instants`` [s]."""
    time = np.asarray(time, dtype=float)
    instants = np.atleast_1d(np.asarray(instants, dtype=float))
    if time.size == 1:
        return np.zeros(instants.shape, dtype=int)
    right = np.clip(np.searchsorted(time, instants), 1, time.size - 1)
    left = right - 1
    return np.where(instants - time[left] <= time[right] - instants, left, right)


def series_indices(time: ArrayLike, step: float) -> np.ndarray:
    """Samples every ``step`` seconds from the first to the last sample of ``time``.

    Frame k is the sample nearest to ``time[0] + k step`` (exactly that instant when
    ``step`` is a multiple of the time step); a step finer than the time step gives every
    sample once.

    Parameters
    ----------
    time : (n_t,) array
        Sample times [s], ascending.
    step : float
        Frame spacing [s], > 0.
    """
    step = float(step)
    if not np.isfinite(step) or step <= 0:
        raise InputError(f"step: must be a positive number of seconds, got {step!r}")
    time = np.asarray(time, dtype=float)
    n_frames = int(np.floor((time[-1] - time[0]) / step * (1 + 1e-12))) + 1
    return np.unique(nearest_samples(time, time[0] + step * np.arange(n_frames)))


def on_bridge_interval(result: SimulationResult) -> tuple[int, int]:
    """First and last sample at which any contact point is on the bridge."""
    on = np.asarray(result.on_bridge).reshape(result.time.size, -1).any(axis=1)
    if not on.any():
        raise InputError("result: no contact point is ever on the bridge")
    samples = np.flatnonzero(on)
    return int(samples[0]), int(samples[-1])


def paper_instants(result: SimulationResult, n_panels: int = FIG4_PANELS) -> np.ndarray:
    """Samples for the paper's Fig. 4: ``n_panels`` instants evenly spaced while the train
    is on the bridge.

    With t_in the first sample with a contact on the bridge and t_out the last one, the
    instants are t_in + k (t_out - t_in) / (n_panels + 1), k = 1..n_panels: the two ends,
    where the bridge carries almost nothing, are left out, so the panels show the train
    entering, covering and leaving the bridge (different numbers of vehicles on it, as in
    the paper).
    """
    if isinstance(n_panels, bool) or not isinstance(n_panels, int) or n_panels < 1:
        raise InputError(f"n_panels: must be an integer >= 1, got {n_panels!r}")
    first, last = on_bridge_interval(result)
    t_in, t_out = result.time[first], result.time[last]
    k = np.arange(1, n_panels + 1)
    return nearest_samples(result.time, t_in + k * (t_out - t_in) / (n_panels + 1))


def vehicles_on_bridge(result: SimulationResult, index: int) -> int:
    """Number of vehicles with at least one contact point on the bridge at sample ``index``."""
    on = np.asarray(result.on_bridge[index])
    return int(on.reshape(on.shape[0], -1).any(axis=1).sum())


def panel_title(result: SimulationResult, index: int, label: str) -> str:
    """'(a) t = 6.120 s: 3 vehicles on the bridge, axles at x = 12.0 ... 140.0 m' for
    sample ``index``: the span along the track [m] from the rearmost to the front-most
    axle on the bridge ('axle at x = 3.6 m' when they coincide, e.g. a sprung mass; no
    axle part when no axle is on it)."""
    n = vehicles_on_bridge(result, index)
    text = (f"({label}) t = {result.time[index]:.3f} s: {n} vehicle{'s' if n != 1 else ''} "
            "on the bridge")
    on = np.asarray(result.on_bridge[index], dtype=bool).ravel()
    x = np.asarray(result.contact_x[index], dtype=float).ravel()[on]
    if x.size and f"{x.min():.1f}" == f"{x.max():.1f}":
        text += f", axle at x = {x.min():.1f} m"
    elif x.size:
        text += f", axles at x = {x.min():.1f} ... {x.max():.1f} m"
    return text


def write_deformed_series(out_dir: str | Path, model: FEModel | None, bridge: ModalBridge,
                          result: SimulationResult, step: float) -> tuple[Path, Path]:
    """Write ``<out_dir>/bridge.vtu`` (undeformed mesh) and the deformed-shape series
    ``<out_dir>/bridge_deformed.pvd`` with frames every ``step`` seconds [s] over the whole
    run (:func:`series_indices`; frame time = the sample's time).

    The frames go into the subfolder ``<out_dir>/bridge_deformed/``
    (``bridge_deformed_0000.vtu`` ...), which the ``.pvd`` names by relative path: keep
    the two together to open the series in ParaView.

    Returns
    -------
    (mesh path, pvd path)
    """
    model = check_model(model, bridge)
    indices = series_indices(result.time, step)
    out_dir = Path(out_dir)
    mesh = write_mesh(out_dir / "bridge.vtu", model)
    names = [f"t = {result.time[i]:.6g} s" for i in indices]
    series = write_series(out_dir / "bridge_deformed.pvd", model,
                          nodal_displacements(bridge, result, indices),
                          times=result.time[indices], names=names,
                          frame_folder="bridge_deformed")
    return mesh, series


def write_fig4(path: str | Path, model: FEModel | None, bridge: ModalBridge,
               result: SimulationResult, scale: float | None = None) -> Path:
    """The paper's Fig. 4 for a run: deformed bridge at the :func:`paper_instants`, one
    panel each, one amplification factor ``scale`` [-] for all (default: see
    :func:`bridge_fem.figures.plot_deformed_shapes`), coloured by |u| [mm] with a colour
    bar. Every panel marks the train: the rearmost and the front-most axle on the
    bridge at that instant (``result.contact_x`` where ``result.on_bridge``; the track's
    x is the model's X). Returns the PNG path."""
    model = check_model(model, bridge)
    indices = paper_instants(result)
    titles = [panel_title(result, i, chr(ord("a") + k)) for k, i in enumerate(indices)]
    axles = np.full((indices.size, 2), np.nan)      # [m]: (rearmost, front-most)
    for k, i in enumerate(indices):
        on = np.asarray(result.on_bridge[i], dtype=bool).ravel()
        x = np.asarray(result.contact_x[i], dtype=float).ravel()[on]
        if x.size:
            axles[k] = x.min(), x.max()
    written, _ = plot_deformed_shapes(model, nodal_displacements(bridge, result, indices),
                                      titles, path, scale=scale, axle_x=axles)
    return written
