"""The file of a :class:`~vbi_exudyn.results.result.SimulationResult`: netCDF-4/HDF5.

Layout: the labelled dataset of :func:`vbi_exudyn.results.dataset.result_dataset` (named
dimensions, coordinates, CF ``units`` and ``long_name`` on every variable, provenance in
the attributes) written with h5netcdf, so xarray (``xr.open_dataset(path,
engine="h5netcdf")``), h5py, MATLAB and ParaView open it; every variable is an HDF5
dataset of the field's name at the root. The root attributes also hold the point and
member names, the mode classes and the storage as in the first format (``bridge_point_names``
... as JSON), so h5py readers need no netCDF. :func:`read_result` restores an equal object
from files of either format (``format`` ``"vbi-exudyn result 2"``, or ``1`` before). The
variables are listed in docs/results-format.md. Written atomically
(:func:`vbi_exudyn._util.files.atomic_path`).

Storage (:class:`ResultStorage`)
--------------------------------
By default every array is stored in full, float64, as computed. For long runs and sweeps
with many cases a smaller file can be asked for: the time histories (:data:`HISTORY_FIELDS`, the
arrays whose axis 0 is time, ``time`` included) keep every ``decimate``-th step,
``[::decimate]`` — steps 0, d, 2d, ...; the last computed step is kept only if its index
is a multiple of ``d`` — and their float arrays are stored as float32 if asked
(``time`` itself stays float64: it is one value per step, and the axis every history is
located on). The other arrays (static wheel loads, mode frequencies and damping ratios,
the mode shapes at the points and along the rails) and the metadata are stored
unchanged. The root attributes ``storage_dtype`` and ``storage_decimate`` record the
storage (also for the default), ``n_steps_computed`` the number of time samples the
solver produced (``len(result.time)`` before decimation, i.e.
``SimulationResult.n_steps + 1``). A single run asks for it in its scenario
(``[output] result_dtype``, ``result_decimate``: :mod:`vbi_exudyn.studies.output_spec`).
:func:`read_result` returns float64 arrays in every case (float32 values cast back, so
they carry float32 rounding: about 7 significant digits); :func:`read_storage` tells how
a file was stored. The solver's :class:`~vbi_exudyn.results.result.Diagnostics`
(``n_steps`` included) describe the run as computed, not as stored.

Files written before ``bridge_span``, ``mode_frequency_hz``, ``mode_damping_ratio``,
``mode_class``, the member forces, ``point_mode_shapes`` and the rail mode shapes
(``rail_x``, ``rail_vertical_mode_shapes`` ...) were stored still read: those fields get
their defaults (NaN, empty), and
the checks that need them say they cannot run. Files written before the storage
attributes read as the default storage (full, float64).
"""
from __future__ import annotations

import json
import numbers
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import h5netcdf  # type: ignore[import-untyped]  # (no stubs; pyproject lists h5py, not it)
import h5py
import numpy as np

from vbi_exudyn._util.files import atomic_path
from vbi_exudyn.errors import InputError
from vbi_exudyn.results.dataset import ResultVariable, result_variables
from vbi_exudyn.results.result import (
    _NOT_TIME_AXIS,
    RAIL_FIELDS,
    Diagnostics,
    SimulationResult,
)

__all__ = ["HISTORY_FIELDS", "ResultStorage", "write_result", "read_result", "read_storage",
           "attr_scalar"]

_METADATA = ("solver", "bridge_point_names", "scenario_text", "seed", "versions",
             "wall_time", "diagnostics", "bridge_span", "mode_class", "member_force_names",
             "member_force_units")
_ARRAY_FIELDS = tuple(f.name for f in fields(SimulationResult) if f.name not in _METADATA)
#: array fields added after the first format: optional on reading (defaults when absent)
_OPTIONAL_ARRAYS = ("mode_frequency_hz", "mode_damping_ratio", "member_force",
                    "point_mode_shapes", *RAIL_FIELDS)
#: The time-history array fields of a result (axis 0 is time; ``time`` first), in file
#: order: the arrays that :class:`ResultStorage` decimates and may store as float32.
HISTORY_FIELDS = tuple(name for name in _ARRAY_FIELDS if name not in _NOT_TIME_AXIS)
#: histories always stored in float64 (the time axis itself)
_FLOAT64_HISTORIES = ("time",)
_DTYPES = ("float64", "float32")
#: HDF5 filters of every data variable with data: gzip (deflate) at level 1 after the
#: byte shuffle. Time histories of float64 noise hardly compress (the ten-vehicle paper
#: run: 57.6 MB raw, 43.1 MB at gzip level 4 without shuffle, 41.3 MB like this), so the
#: fastest deflate level costs nothing in size once the bytes are shuffled; every HDF5
#: reader (h5py, netCDF-4, MATLAB) has both filters built in.
_COMPRESSION = {"compression": "gzip", "compression_opts": 1, "shuffle": True}


def _ordinal(n: int) -> str:
    """``2`` -> ``"2nd"``, ``11`` -> ``"11th"``, ``23`` -> ``"23rd"``."""
    suffix = "th" if n % 100 in (11, 12, 13) else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


@dataclass(frozen=True)
class ResultStorage:
    """How a result's time histories are stored (see the module docstring).

    Parameters
    ----------
    dtype : {'float64', 'float32'}
        Storage type of the float time histories (``time`` always float64). float32
        halves their size and keeps about 7 significant digits.
    decimate : int
        Keep every ``decimate``-th time step (``[::decimate]``, from step 0; the last
        step only if it falls on the stride), >= 1; 1 keeps every step.

    Raises
    ------
    InputError
        ``"ResultStorage.dtype: ..."`` or ``"ResultStorage.decimate: ..."`` for a value
        out of range or of the wrong type.
    """

    dtype: str = "float64"
    decimate: int = 1

    def __post_init__(self) -> None:
        if not isinstance(self.dtype, str) or self.dtype not in _DTYPES:
            raise InputError(f"ResultStorage.dtype: must be one of {list(_DTYPES)}, "
                             f"got {self.dtype!r}")
        decimate: object = self.decimate
        if isinstance(decimate, bool) or not isinstance(decimate, numbers.Integral):
            raise InputError(f"ResultStorage.decimate: must be an integer >= 1, "
                             f"got {decimate!r}")
        if int(decimate) < 1:
            raise InputError(f"ResultStorage.decimate: must be an integer >= 1, "
                             f"got {int(decimate)}")
        object.__setattr__(self, "decimate", int(decimate))

    @property
    def is_default(self) -> bool:
        """True for full float64 storage (every step, as computed)."""
        return self == ResultStorage()

    def describe(self) -> str:
        """One-line description, e.g. ``"float32, every 2nd step"``,
        ``"float64, every step"``."""
        steps = "every step" if self.decimate == 1 else f"every {_ordinal(self.decimate)} step"
        return f"{self.dtype}, {steps}"

    def as_dict(self) -> dict[str, Any]:
        """Plain-JSON form ``{"dtype": ..., "decimate": ...}``."""
        return {"dtype": self.dtype, "decimate": self.decimate}

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None) -> ResultStorage:
        """Inverse of :meth:`as_dict` (None or missing keys: the defaults)."""
        data = {} if data is None else data
        return cls(data.get("dtype", "float64"), data.get("decimate", 1))


def write_result(path: str | Path, result: SimulationResult,
                 storage: ResultStorage | None = None) -> Path:
    """Write a result to HDF5 atomically (temporary file, then rename).

    Parameters
    ----------
    path : str or Path
        The file (its folder is created).
    result : SimulationResult
        What to write.
    storage : ResultStorage, optional
        How to store the time histories (default: every step, float64, as computed).

    Returns
    -------
    Path
        ``path``.
    """
    storage = ResultStorage() if storage is None else storage
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data_vars, coords, attrs = result_variables(result)
    if not storage.is_default:         # the histories as stored (decimated, float32)
        data_vars, coords = (
            [_as_stored(variable, storage) for variable in variables]
            for variables in (data_vars, coords))
    # the root attributes of the first format too: h5py readers find the names there
    attrs.update({
        "bridge_point_names": json.dumps(list(result.bridge_point_names)),
        "mode_class": json.dumps(list(result.mode_class)),
        "member_force_names": json.dumps(list(result.member_force_names)),
        "member_force_units": json.dumps(list(result.member_force_units)),
        "storage_dtype": storage.dtype, "storage_decimate": storage.decimate,
        "n_steps_computed": int(np.asarray(result.time).shape[0])})
    with atomic_path(path, suffix=".h5") as tmp:
        _write_netcdf(tmp, data_vars, coords, attrs)
    return path


def _as_stored(variable: ResultVariable, storage: ResultStorage) -> ResultVariable:
    """A variable as ``storage`` keeps it: every ``decimate``-th step along ``time``, the
    float histories (not ``time``) as float32 if asked."""
    name, dims, value, attrs = variable
    if "time" in dims and storage.decimate != 1:
        steps = [slice(None)] * value.ndim
        steps[dims.index("time")] = slice(None, None, storage.decimate)
        value = value[tuple(steps)]
    if (storage.dtype == "float32" and name in HISTORY_FIELDS
            and name not in _FLOAT64_HISTORIES and np.issubdtype(value.dtype, np.floating)):
        value = value.astype(np.float32)
    return name, dims, value, attrs


def _write_netcdf(path: Path, data_vars: list[ResultVariable], coords: list[ResultVariable],
                  attrs: dict[str, Any]) -> None:
    """Write the dataset of :func:`~vbi_exudyn.results.dataset.result_variables` as
    netCDF-4 with h5netcdf, as xarray's ``Dataset.to_netcdf(engine="h5netcdf",
    invalid_netcdf=True)`` writes it with the encoding :data:`_COMPRESSION` on every data
    variable with data (the same datasets, dimension scales, attributes and values),
    without importing xarray (and with it pandas and dask) for a file of plain arrays.

    The CF encoding of that writer, for these variables: float variables get the fill
    value NaN (and its ``_FillValue`` attribute), integer and label variables none; bool
    is stored as int8 with the attribute ``dtype = "bool"``; labels (object arrays of
    str) as variable-length UTF-8 strings, an empty label array as float64; each variable
    that spans the dimensions of a non-dimension coordinate (``point_dof``, ``mode_class``
    ...) names them, sorted, in its ``coordinates`` attribute (one not spanned by any
    variable in the root ``coordinates``); dimensions in the order of first use.
    """
    variables = [(*variable, True) for variable in data_vars] + \
        [(*variable, False) for variable in coords]
    sizes: dict[str, int] = {}
    for _, dims, value, _, _ in variables:
        for dim, size in zip(dims, value.shape):
            sizes.setdefault(dim, int(size))
    coordinate_dims = {name: dims for name, dims, _, _ in coords if (name,) != tuple(dims)}
    unattached = set(coordinate_dims)
    named: dict[str, list[str]] = {}
    for name, dims, _, _, _ in variables:
        if name in coordinate_dims or name in dims:
            continue
        spanned = sorted(c for c, c_dims in coordinate_dims.items() if set(c_dims) <= set(dims))
        if spanned:
            named[name] = spanned
            unattached.difference_update(spanned)
    root = dict(attrs)
    if unattached:
        root["coordinates"] = " ".join(sorted(unattached))
    with h5netcdf.File(path, mode="w", invalid_netcdf=True, decode_vlen_strings=True,
                       format="NETCDF4") as file:
        for key, attr in root.items():
            file.attrs[key] = attr
        for dim, size in sizes.items():
            file.dimensions[dim] = size
        for name, dims, value, var_attrs, is_data in variables:
            var_attrs = dict(var_attrs)
            fill = None
            dtype: Any = value.dtype
            if value.dtype == object:
                if value.size == 0:
                    value = value.astype(np.float64)
                    dtype = value.dtype
                else:
                    value = value.astype(str)
                    dtype = h5py.string_dtype()
            elif value.dtype == np.bool_:
                value = value.astype(np.int8)
                dtype = value.dtype
                var_attrs["dtype"] = "bool"
            elif value.dtype.kind == "f":
                fill = value.dtype.type(np.nan)
            if name in named:
                var_attrs["coordinates"] = " ".join(named[name])
            filters = _COMPRESSION if is_data and value.size and value.shape else {}
            variable = file.create_variable(name, dimensions=dims, dtype=dtype,
                                            fillvalue=fill, **filters)
            for key, attr in var_attrs.items():
                variable.attrs[key] = attr
            variable[...] = value


def attr_scalar(value: Any) -> Any:
    """A numeric HDF5 attribute as a Python scalar (netCDF stores numbers as 1-element
    arrays, the first format as scalars)."""
    array = np.asarray(value)
    return array.reshape(-1)[0].item() if array.size == 1 else value


def _checked(path: Path) -> Path:
    if not path.is_file():
        raise InputError(f"{path}: no such result file")
    return path


def _unreadable(path: Path, exc: Exception) -> InputError:
    detail = " ".join(str(exc).split()) or type(exc).__name__
    return InputError(f"{path}: not a readable result file ({detail})")


def read_result(path: str | Path) -> SimulationResult:
    """Read a result written by :func:`write_result`.

    A file stored decimated gives the stored steps (``time`` too); float32 histories
    are returned as float64 (their values float32-rounded), so every float array of the
    result is float64.

    Raises
    ------
    InputError
        ``"<path>: no such result file"``, or ``"<path>: not a readable result file
        (...)"`` for an empty, truncated or foreign file or a missing field.
    """
    path = _checked(Path(path))
    try:
        return _read(path)
    except (OSError, KeyError, ValueError, TypeError) as exc:  # h5py: OSError, JSON: ValueError
        raise _unreadable(path, exc) from None


def read_storage(path: str | Path) -> ResultStorage:
    """How a result file was stored (a file without the storage attributes, written
    before they existed: the default, full float64).

    Raises
    ------
    InputError
        As :func:`read_result`; also for storage attributes out of range.
    """
    path = _checked(Path(path))
    try:
        with h5py.File(path, "r") as h5:
            return _storage(h5.attrs)
    except (OSError, KeyError, ValueError, TypeError) as exc:  # InputError is a ValueError
        raise _unreadable(path, exc) from None


def _storage(attrs: Any) -> ResultStorage:
    dtype = attrs.get("storage_dtype", "float64")
    dtype = dtype.decode() if isinstance(dtype, bytes) else str(dtype)
    decimate = attr_scalar(attrs.get("storage_decimate", 1))
    return ResultStorage(dtype, decimate.item() if isinstance(decimate, np.generic)
                         else decimate)


def _as_float64(value: np.ndarray) -> np.ndarray:
    if np.issubdtype(value.dtype, np.floating) and value.dtype != np.float64:
        return value.astype(np.float64)
    return value


def _read(path: Path) -> SimulationResult:
    with h5py.File(path, "r") as h5:
        arrays = {name: _as_float64(h5[name][()]) for name in _ARRAY_FIELDS
                  if name in h5 or name not in _OPTIONAL_ARRAYS}
        arrays["on_bridge"] = np.asarray(arrays["on_bridge"], dtype=bool)  # netCDF: int8
        return SimulationResult(
            solver=str(h5.attrs["solver"]),
            bridge_point_names=tuple(json.loads(h5.attrs["bridge_point_names"])),
            scenario_text=str(h5.attrs["scenario_text"]),
            seed=json.loads(h5.attrs["seed"]),
            versions=json.loads(h5.attrs["versions"]),
            wall_time=float(attr_scalar(h5.attrs["wall_time"])),
            diagnostics=Diagnostics.from_dict(json.loads(h5.attrs.get("diagnostics", "{}"))),
            bridge_span=float(attr_scalar(h5.attrs.get("bridge_span", float("nan")))),
            mode_class=tuple(json.loads(h5.attrs.get("mode_class", "[]"))),
            member_force_names=tuple(json.loads(h5.attrs.get("member_force_names", "[]"))),
            member_force_units=tuple(json.loads(h5.attrs.get("member_force_units", "[]"))),
            **arrays)
