"""A sweep's saved histories as one lazy, labelled :class:`xarray.Dataset` (case × step).

:func:`open_sweep_dataset` reads a sweep folder (``sweep.json`` and the per-case result
files, :func:`vbi_exudyn.results.file.write_result`) without loading any history: every
variable is a :mod:`dask.array` over the HDF5 datasets, read when computed
(``.compute()``, ``.values``, a reduction followed by ``.compute()``). The files stay
open, read-only, while the dataset is in use; ``ds.close()`` (or ``with
open_sweep_dataset(...) as ds:``) closes them. Compute with dask's local (threaded or
synchronous) scheduler: open HDF5 files cannot be shipped to the workers of a
distributed cluster.

Contents
--------
Data variables, one per time-history field of
:class:`~vbi_exudyn.results.result.SimulationResult` (``time`` is a coordinate), with
dims ``("case", "step", ...)`` (:data:`HISTORY_DIMS`) and the ``units`` of the field's
documentation (left out where it gives none: ``modal_velocity``, ``modal_acceleration``,
``on_bridge``; mixed translation / rotation fields give both, e.g. ``"m or rad"``):

=========================================================  =====================================
``modal_displacement`` / ``_velocity`` / ``_acceleration``   case, step, mode
``bridge_displacement`` / ``_acceleration``                  case, step, point
``vehicle_displacement`` / ``_acceleration``                 case, step, vehicle, vehicle_dof
``carbody_acceleration``                                     case, step, vehicle, carbody_point,
                                                             direction
``wheel_normal_force``                                       case, step, vehicle, axle, side
``wheelset_lateral_force``, ``contact_x``, ``on_bridge``     case, step, vehicle, axle
``constraint_drift``                                         case, step
=========================================================  =====================================

Coordinates: ``case`` (the case ids, the index); along ``case`` every swept parameter
under its key (e.g. ``"run.speed_kmh"``, ``units`` where the sweep format knows them;
a case without the key: NaN / None; list values as JSON text), ``status``, ``group``,
``sample`` (NaN where null), ``n_steps`` (the stored time samples of the case) and
``n_steps_computed`` (before decimation); ``time`` (case, step) [s]; ``point`` (the
bridge point names), ``carbody_point`` (``"centre"``, ``"bogie1"``, ``"bogie2"``),
``direction`` (``"y"``, ``"z"``) and ``side`` (``"left"``, ``"right"``). ``step`` is the
index of the stored sample (``step * decimate`` is the computed step).

Cases may differ in length (a speed sweep) or in size (a sweep over ``n_modes`` or the
train): every array is padded to the largest case, lazily, with NaN (``on_bridge``:
False); ``n_steps`` marks the valid steps, and ``time`` is NaN in the padding. Bridge
points and member outputs are aligned by name (the union of the cases' names, in order of
appearance).
Cases that saved no result file (``"result_file": null``) are left out and listed in
``ds.attrs["cases_without_results"]``. Float32 files (:class:`ResultStorage`) give
float32 variables (their exact stored values; :func:`read_result` returns the same values
as float64).

Attributes: ``sweep_file`` (the path of sweep.json), ``storage`` (JSON of the files'
:class:`~vbi_exudyn.results.file.ResultStorage`, or of the case id -> storage mapping
when the files differ), ``cases_without_results`` (list of case ids).
"""
from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import dask.array as da
import h5py
import numpy as np
import xarray as xr
from dask.base import tokenize

from vbi_exudyn.errors import InputError
from vbi_exudyn.results.file import HISTORY_FIELDS, attr_scalar, read_storage
from vbi_exudyn.studies.sweep_summary import KEY_UNITS

__all__ = ["HISTORY_DIMS", "HISTORY_UNITS", "open_sweep_dataset", "close_sweep_dataset"]

#: The dimensions after ``("case", "step")`` of each history variable (from the field
#: docs of :class:`~vbi_exudyn.results.result.SimulationResult`).
HISTORY_DIMS: dict[str, tuple[str, ...]] = {
    "modal_displacement": ("mode",),
    "modal_velocity": ("mode",),
    "modal_acceleration": ("mode",),
    "bridge_displacement": ("point",),
    "bridge_acceleration": ("point",),
    "vehicle_displacement": ("vehicle", "vehicle_dof"),
    "vehicle_acceleration": ("vehicle", "vehicle_dof"),
    "carbody_acceleration": ("vehicle", "carbody_point", "direction"),
    "wheel_normal_force": ("vehicle", "axle", "side"),
    "wheelset_lateral_force": ("vehicle", "axle"),
    "contact_x": ("vehicle", "axle"),
    "on_bridge": ("vehicle", "axle"),
    "constraint_drift": (),
    "member_force": ("member",),
}
#: dims labelled by name (the result's name attribute): cases are aligned on their union
_NAMED_DIMS = {"point": "bridge_point_names", "member": "member_force_names"}
#: The units of the history variables, as documented in
#: :class:`~vbi_exudyn.results.result.SimulationResult` (absent where it gives none).
HISTORY_UNITS: dict[str, str] = {
    "time": "s",
    "modal_displacement": "kg^0.5 m",
    "bridge_displacement": "m or rad",
    "bridge_acceleration": "m/s2 or rad/s2",
    "vehicle_displacement": "m or rad",
    "vehicle_acceleration": "m/s2 or rad/s2",
    "carbody_acceleration": "m/s2",
    "wheel_normal_force": "N",
    "wheelset_lateral_force": "N",
    "contact_x": "m",
    "constraint_drift": "m",
    "member_force": "N or N m",
}
_UNITS_NOTE = {
    "bridge_displacement": "m for a translation point (u*), rad for a rotation (r*)",
    "bridge_acceleration": "m/s2 for a translation point (u*), rad/s2 for a rotation (r*)",
    "vehicle_displacement": "m for translation DOFs, rad for rotations (DESIGN.md order)",
    "vehicle_acceleration": "m/s2 for translation DOFs, rad/s2 for rotations",
}
#: labels of the dimensions of fixed size
_LABELS: dict[str, tuple[str, ...]] = {
    "carbody_point": ("centre", "bogie1", "bogie2"),
    "direction": ("y", "z"),
    "side": ("left", "right"),
}
_VARIABLES = tuple(name for name in HISTORY_FIELDS if name != "time")
#: histories added after the first format (absent in older files: no columns)
_OPTIONAL_HISTORIES = ("member_force",)
#: target size of one dask chunk (a run of steps of one case) [bytes]
_CHUNK_BYTES = 16 * 2 ** 20


def _dims(name: str, ndim: int) -> tuple[str, ...]:
    """The dims after ``step`` of history ``name`` (a field unknown here: ``<name>_dim1``...)."""
    dims = HISTORY_DIMS.get(name)
    if dims is None or len(dims) != ndim - 1:
        return tuple(f"{name}_dim{k}" for k in range(1, ndim))
    return dims


def _fill(dtype: np.dtype[Any]) -> tuple[np.dtype[Any], Any]:
    """The dtype a padded array gets and its padding value (NaN; bool: False)."""
    if dtype == np.bool_:
        return dtype, False
    if np.issubdtype(dtype, np.inexact):
        return dtype, np.nan
    return np.dtype(np.float64), np.nan


def _pad(array: da.Array, shape: Sequence[int], fill: Any) -> da.Array:
    """``array`` padded at the end of every axis to ``shape`` with ``fill`` (lazily)."""
    for axis, size in enumerate(shape):
        missing = size - array.shape[axis]
        if missing > 0:
            block = list(array.shape)
            block[axis] = missing
            array = da.concatenate([array, da.full(tuple(block), fill, dtype=array.dtype)],
                                   axis=axis)
    return array


def _align_points(array: da.Array, names: tuple[str, ...], union: tuple[str, ...],
                  fill: Any) -> da.Array:
    """The (step, name) ``array`` of a case with the labels ``names`` (output points,
    member outputs) on the labels ``union``."""
    if names == union[:len(names)]:
        return array
    columns = [array[:, names.index(p)] if p in names
               else da.full(array.shape[:1], fill, dtype=array.dtype) for p in union]
    return da.stack(columns, axis=1)


def _read_sweep(path: Path) -> list[dict[str, Any]]:
    """The case records of sweep.json (one-line InputError naming the file)."""
    if not path.is_file():
        raise InputError(f"{path}: no such sweep file")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise InputError(f"{path}: not readable JSON ({detail})") from None
    cases = data.get("cases") if isinstance(data, dict) else None
    if not isinstance(cases, list):
        raise InputError(f"{path}: cases: missing, or not a list of case records")
    for k, case in enumerate(cases):
        if not isinstance(case, dict) or not isinstance(case.get("case_id"), str):
            raise InputError(f"{path}: cases[{k}]: not a case record with a case_id")
        for key, kind in (("parameters", dict), ("result_file", str)):
            if case.get(key) is not None and not isinstance(case[key], kind):
                raise InputError(f"{path}: cases[{k}] ({case['case_id']}): {key}: "
                                 f"not a {kind.__name__}")
    ids = [case["case_id"] for case in cases]
    if len(set(ids)) != len(ids):
        twice = sorted({i for i in ids if ids.count(i) > 1})
        raise InputError(f"{path}: cases: case ids listed twice: {twice}")
    return cases


class _Case:
    """One case's open result file: its histories as dask arrays."""

    def __init__(self, record: dict[str, Any], path: Path, sweep_file: Path,
                 files: list[h5py.File]) -> None:
        self.record = record
        where = f"case {record['case_id']} of {sweep_file}"
        if not path.is_file():
            raise InputError(f"{path}: no such result file ({where})")
        try:
            h5 = h5py.File(path, "r")
        except OSError as exc:
            detail = " ".join(str(exc).split()) or type(exc).__name__
            raise InputError(f"{path}: not a readable result file ({where}; "
                             f"{detail})") from None
        files.append(h5)
        try:
            self.storage = read_storage(path)
        except InputError as exc:
            raise InputError(f"{exc} ({where})") from None
        try:
            self.labels = {dim: tuple(json.loads(h5.attrs.get(attr, "[]")))
                           for dim, attr in _NAMED_DIMS.items()}
            missing = [name for name in HISTORY_FIELDS
                       if name not in h5 and name not in _OPTIONAL_HISTORIES]
            if missing:
                raise KeyError(f"no dataset {missing[0]!r}")
            self.n_steps = int(h5["time"].shape[0])
            self.n_steps_computed = int(attr_scalar(h5.attrs.get("n_steps_computed",
                                                                 self.n_steps)))
            stat = os.stat(path)
            token = tokenize(str(path.resolve()), stat.st_mtime_ns, stat.st_size)
            self.arrays = {name: (self._lazy(h5[name], f"{name}-{token}") if name in h5
                                  else da.zeros((self.n_steps, 0)))
                           for name in HISTORY_FIELDS}
        except (OSError, KeyError, ValueError, TypeError) as exc:
            detail = " ".join(str(exc).split()) or type(exc).__name__
            raise InputError(f"{path}: not a readable result file ({where}; "
                             f"{detail})") from None
        for name, array in self.arrays.items():
            if array.shape[0] != self.n_steps:
                raise InputError(f"{path}: not a readable result file ({where}; {name} "
                                 f"has {array.shape[0]} steps, time {self.n_steps})")

    @staticmethod
    def _lazy(dataset: h5py.Dataset, name: str) -> da.Array:
        rest = tuple(int(s) for s in dataset.shape[1:])
        row_bytes = dataset.dtype.itemsize * max(1, math.prod(rest))
        rows = max(1, _CHUNK_BYTES // row_bytes)
        if dataset.chunks is not None:            # whole HDF5 chunks per dask chunk
            rows = max(dataset.chunks[0], rows // dataset.chunks[0] * dataset.chunks[0])
        chunks = (max(1, min(rows, int(dataset.shape[0]))),) + rest
        # meta given: dask would otherwise read an empty slice to learn the array type
        meta = np.empty((0,) * len(dataset.shape), dtype=dataset.dtype)
        return da.from_array(dataset, chunks=chunks, lock=True, name=name, meta=meta)


def _coordinate_values(values: list[Any]) -> np.ndarray:
    """One value per case as an array: numbers (None -> NaN), else objects (lists and
    dicts as JSON text)."""
    def numeric(v: Any) -> bool:
        return isinstance(v, (int, float)) and not isinstance(v, bool)

    if all(v is None or numeric(v) for v in values):
        if any(v is None for v in values):
            return np.array([np.nan if v is None else float(v) for v in values], dtype=float)
        return np.asarray(values)
    if all(isinstance(v, bool) for v in values) or all(isinstance(v, str) for v in values):
        return np.asarray(values)
    return np.array([json.dumps(v) if isinstance(v, (list, dict)) else v for v in values],
                    dtype=object)


def _storage_attr(cases: list[_Case]) -> str:
    storages = {c.storage for c in cases}
    if len(storages) == 1:
        return json.dumps(next(iter(storages)).as_dict())
    return json.dumps({c.record["case_id"]: c.storage.as_dict() for c in cases})


def _variables(cases: list[_Case], labels: dict[str, tuple[str, ...]]
               ) -> dict[str, tuple[tuple[str, ...], da.Array]]:
    """Every history stacked over the cases (padded to the longest, named dims aligned)."""
    n_step = max(c.n_steps for c in cases)
    sizes: dict[str, int] = {dim: len(names) for dim, names in labels.items()}
    for c in cases:
        for name, array in c.arrays.items():
            for dim, size in zip(_dims(name, array.ndim), array.shape[1:]):
                if dim not in labels:
                    sizes[dim] = max(sizes.get(dim, 0), int(size))
    stacked: dict[str, tuple[tuple[str, ...], da.Array]] = {}
    for name in HISTORY_FIELDS:
        dims = _dims(name, cases[0].arrays[name].ndim)
        dtype = np.result_type(*(c.arrays[name].dtype for c in cases))
        dtype, fill = _fill(dtype)
        shape = (n_step,) + tuple(sizes[d] for d in dims)
        per_case = []
        for c in cases:
            array = c.arrays[name].astype(dtype)
            if len(dims) == 1 and dims[0] in labels:
                array = _align_points(array, c.labels[dims[0]], labels[dims[0]], fill)
            per_case.append(_pad(array, shape, fill))
        stacked[name] = (("case", "step") + dims, da.stack(per_case, axis=0))
    return stacked


def open_sweep_dataset(out_dir: str | Path) -> xr.Dataset:
    """The saved histories of a sweep as one lazy, labelled dataset (module docstring).

    Parameters
    ----------
    out_dir : str or Path
        The sweep's output folder (``sweep.json``, the result files it lists).

    Returns
    -------
    xarray.Dataset
        Dims ``case``, ``step`` and those of :data:`HISTORY_DIMS`; dask-backed (nothing
        is read before it is computed). ``ds.close()`` closes the result files.

    Raises
    ------
    InputError
        One line naming the file: no ``sweep.json``, ``sweep.json`` not readable JSON or
        without a list of case records, a listed result file missing or not readable, no
        case with a result file.
    """
    out_dir = Path(out_dir)
    sweep_file = out_dir / "sweep.json"
    records = _read_sweep(sweep_file)
    files: list[h5py.File] = []
    try:
        cases = [_Case(r, out_dir / r["result_file"], sweep_file, files)
                 for r in records if r.get("result_file") is not None]
        if not cases:
            raise InputError(f"{sweep_file}: no case has a result file")
        return _dataset(cases, records, sweep_file, _closer(files))
    except BaseException:
        _closer(files)()
        raise


def _closer(files: list[h5py.File]) -> Callable[[], None]:
    def close() -> None:
        for h5 in files:
            h5.close()
    return close


def _dataset(cases: list[_Case], records: list[dict[str, Any]], sweep_file: Path,
             close: Callable[[], None]) -> xr.Dataset:
    labels = {dim: tuple(dict.fromkeys(name for c in cases for name in c.labels[dim]))
              for dim in _NAMED_DIMS}
    stacked = _variables(cases, labels)
    _, time = stacked.pop("time")
    coords: dict[str, Any] = {
        "case": ("case", np.array([c.record["case_id"] for c in cases], dtype=object)),
        "time": (("case", "step"), time, {"units": HISTORY_UNITS["time"]}),
        "status": ("case", _coordinate_values([c.record.get("status") for c in cases])),
        "group": ("case", _coordinate_values([c.record.get("group") for c in cases])),
        "sample": ("case", _coordinate_values([c.record.get("sample") for c in cases])),
        "n_steps": ("case", np.array([c.n_steps for c in cases], dtype=np.int64)),
        "n_steps_computed": ("case", np.array([c.n_steps_computed for c in cases],
                                              dtype=np.int64)),
        **{dim: (dim, np.array(names, dtype=object)) for dim, names in labels.items()},
    }
    for dim, fixed in _LABELS.items():
        if any(dim in dims and array.shape[dims.index(dim)] == len(fixed)
               for dims, array in stacked.values()):
            coords[dim] = (dim, np.array(fixed, dtype=object))
    keys = list(dict.fromkeys(k for c in cases for k in (c.record.get("parameters") or {})))
    for key in keys:
        if key in coords or key in stacked:
            raise InputError(f"{sweep_file}: parameter {key!r} has the name of a "
                             f"dataset coordinate or variable")
        values = [(c.record.get("parameters") or {}).get(key) for c in cases]
        attrs = {"units": KEY_UNITS[key]} if key in KEY_UNITS else {}
        coords[key] = ("case", _coordinate_values(values), attrs)
    data_vars = {name: (dims, array, {"units": HISTORY_UNITS[name],
                                      **({"units_note": _UNITS_NOTE[name]}
                                         if name in _UNITS_NOTE else {})}
                        if name in HISTORY_UNITS else {})
                 for name, (dims, array) in stacked.items()}
    with_results = {c.record["case_id"] for c in cases}
    ds = xr.Dataset(data_vars, coords=coords, attrs={
        "sweep_file": str(sweep_file),
        "storage": _storage_attr(cases),
        "cases_without_results": [r["case_id"] for r in records
                                  if r["case_id"] not in with_results],
    })
    ds.set_close(close)
    return ds


def close_sweep_dataset(ds: xr.Dataset) -> None:
    """Close the result files behind ``ds`` (same as ``ds.close()``)."""
    ds.close()
