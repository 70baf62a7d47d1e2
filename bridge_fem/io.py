"""VTK output of the mesh, mode shapes and deformed-shape series (meshio, for ParaView).

* :func:`write_mesh` — one ``.vtu`` with beams and trusses as lines, shells as quads and
  the element group as cell data (``group_id``; names in the file's field data).
* :func:`write_series` — one ``.vtu`` per frame (beside the ``.pvd`` or in a subfolder
  next to it) plus a ``.pvd`` collection, each frame carrying the nodal displacement
  (translations) as point data ``displacement`` and the rotations as ``rotation``; use
  ParaView's *Warp By Vector* filter.
* :func:`write_modes` — the mode shapes as such a series (frame k = mode k).

Every file is written to a temporary name in the target folder and renamed when
complete (:func:`bridge_fem.atomic.atomic_path`), so an interrupted or failed export
leaves nothing half-written; files get the permissions of an ordinary ``open``.
"""
from __future__ import annotations

import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from bridge_fem.assembly import DOF_PER_NODE
from bridge_fem.atomic import atomic_path, write_text_atomically
from bridge_fem.errors import FEModelError
from bridge_fem.modal import ModalBridge
from bridge_fem.model import FEModel

PathLike = str | os.PathLike[str]


def _cells(model: FEModel) -> tuple[list[Any], list[np.ndarray], dict[str, np.ndarray]]:
    blocks, group_ids = [], []
    for gid, group in enumerate(model.groups):
        kind = "quad" if group.kind == "shell" else "line"
        blocks.append(meshio.CellBlock(kind, group.connectivity))
        group_ids.append(np.full(group.n_elements, gid, dtype=np.int32))
    field_data = {g.name: np.array([gid, 1 if g.kind != "shell" else 2])
                  for gid, g in enumerate(model.groups)}
    return blocks, group_ids, field_data


def _write_vtu(path: Path, mesh: meshio.Mesh) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path, suffix=".vtu") as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


def _vtu_path(path: PathLike) -> Path:
    path = Path(path)
    if path.suffix not in (".vtu", ".pvd"):
        raise FEModelError(f"VTK output {str(path)!r}: the file name must end in .vtu or .pvd")
    return path.with_suffix(".vtu")


def write_mesh(path: PathLike, model: FEModel) -> Path:
    """Write the undeformed mesh to ``path`` (.vtu); returns the path."""
    path = _vtu_path(path)
    blocks, group_ids, field_data = _cells(model)
    _write_vtu(path, meshio.Mesh(model.nodes, blocks, cell_data={"group_id": group_ids},
                                    field_data=field_data))
    return path


def write_series(path: PathLike, model: FEModel, displacements: np.ndarray,
                 times: np.ndarray | None = None,
                 names: Sequence[str] | None = None,
                 frame_folder: str | None = None) -> Path:
    """Write a deformed-shape series: one ``.vtu`` per frame and a ``.pvd`` collection.

    Parameters
    ----------
    path : str or Path
        The ``.pvd`` file (frames go beside it as ``<stem>_0000.vtu`` ..., or into
        ``frame_folder``).
    model : FEModel
    displacements : (n_frames, n_dof) array
        Nodal displacements in the model's DOF numbering [m, rad].
    times : (n_frames,) array, optional
        Time (or any frame parameter) of each frame [s]; default 0, 1, 2, ...
    names : sequence of str, optional
        A label per frame stored as field data (e.g. 'mode 3, 2.04 Hz').
    frame_folder : str, optional
        Name of a subfolder next to the ``.pvd`` (created if needed) that receives the
        frames; the ``.pvd`` refers to them by the relative path ``<frame_folder>/...``,
        so the folder and the ``.pvd`` move together. Frames ``<stem>_NNNN.vtu`` left in
        it by an earlier, longer series are removed. Default: the ``.pvd``'s own folder.

    Returns
    -------
    Path of the ``.pvd`` file.

    Raises
    ------
    FEModelError
        For displacements or times of the wrong shape, or a ``frame_folder`` that is not
        one plain folder name or exists as a file.
    """
    path = Path(path).with_suffix(".pvd")
    u = np.asarray(displacements, dtype=float)
    if u.ndim != 2 or u.shape[1] != model.n_dof:
        raise FEModelError(f"displacements must have shape (n_frames, {model.n_dof}), "
                           f"got {u.shape}")
    times = np.arange(u.shape[0], dtype=float) if times is None else np.asarray(times, float)
    if times.shape != (u.shape[0],):
        raise FEModelError(f"times must have shape ({u.shape[0]},), got {times.shape}")
    if frame_folder is not None and (frame_folder in ("", ".", "..")
                                     or Path(frame_folder).name != frame_folder):
        raise FEModelError(f"frame_folder {frame_folder!r}: must be one folder name")
    frames_dir = path.parent if frame_folder is None else path.parent / frame_folder
    if frames_dir.exists() and not frames_dir.is_dir():
        raise FEModelError(f"VTK frame folder {str(frames_dir)!r}: exists and is not a folder")
    blocks, group_ids, field_data = _cells(model)
    entries = []
    for k in range(u.shape[0]):
        per_node = u[k].reshape(-1, DOF_PER_NODE)
        frame_fields = dict(field_data)
        if names is not None:
            frame_fields = {**field_data, str(names[k]): np.array([k, 0])}
        mesh = meshio.Mesh(model.nodes, blocks, cell_data={"group_id": group_ids},
                           point_data={"displacement": per_node[:, :3],
                                       "rotation": per_node[:, 3:]},
                           field_data=frame_fields)
        frame = frames_dir / f"{path.stem}_{k:04d}.vtu"
        _write_vtu(frame, mesh)
        relative = frame.name if frame_folder is None else f"{frame_folder}/{frame.name}"
        entries.append(f'    <DataSet timestep="{times[k]:.9g}" group="" part="0" '
                       f'file={quoteattr(relative)}/>')
    text = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
            "  <Collection>\n" + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    written = write_text_atomically(path, text)
    if frame_folder is not None:  # after the new .pvd: the old one still found its frames
        _remove_frames_beyond(frames_dir, path.stem, u.shape[0])
    return written


def _remove_frames_beyond(folder: Path, stem: str, n_frames: int) -> None:
    """Remove the frames ``<stem>_NNNN.vtu`` with NNNN >= ``n_frames`` in ``folder``
    (left by an earlier, longer series)."""
    pattern = re.compile(rf"^{re.escape(stem)}_(\d{{4,}})\.vtu$")
    for frame in folder.iterdir():
        match = pattern.match(frame.name)
        if match is not None and int(match[1]) >= n_frames and frame.is_file():
            try:
                frame.unlink()
            except OSError:  # pragma: no cover - not removable: leave it
                pass


def write_modes(path: PathLike, model: FEModel, modal: ModalBridge,
                scale: float | None = None) -> Path:
    """Write the mode shapes of ``modal`` as a series (frame k = mode k, time = f_k [Hz]).

    Parameters
    ----------
    scale : float, optional
        Each mode is scaled so that its largest translation equals ``scale`` [m]
        (default: 5 % of the model's largest dimension).
    """
    extent = float(np.ptp(model.nodes, axis=0).max())
    scale = 0.05 * extent if scale is None else float(scale)
    phi = modal.phi.T.copy()
    peak = np.abs(phi.reshape(modal.n_modes, -1, DOF_PER_NODE)[:, :, :3]).max(axis=(1, 2))
    phi *= (scale / np.where(peak > 0, peak, 1.0))[:, None]
    names = [f"mode {i + 1}: {f:.4f} Hz {c}" for i, (f, c) in
             enumerate(zip(modal.frequencies_hz, modal.mode_class))]
    return write_series(path, model, phi, times=modal.frequencies_hz, names=names)
