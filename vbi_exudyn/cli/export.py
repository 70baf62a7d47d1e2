"""``vbi export RESULT --csv OUT.csv``: chosen time histories of a result file as CSV.

Reads the result file (either format, :func:`vbi_exudyn.results.file.read_result`), labels
it (:func:`vbi_exudyn.results.dataset.result_dataset`) and writes one row per kept time
step and one column per scalar history, ``time`` first:

* by default every bridge point's displacement and acceleration and every member force
  (``midspan_uz displacement [m]``, ``midspan_uz acceleration [m/s2]``,
  ``girder_mid_My [N m]``);
* ``--vars NAME ...`` picks the time-history fields by name, in that order (the
  ``(time, ...)`` variables of :data:`~vbi_exudyn.results.dataset.VARIABLES`); a field
  with more dimensions than time gives one column per combination of their labels, the
  last dimension varying fastest, e.g. ``wheel_normal_force[vehicle=1,axle=2,side=left]
  [N]``;
* ``--points`` / ``--members`` keep only those bridge points / member outputs;
* ``--every N`` keeps the stored steps 0, N, 2N, ...

The header is one row of column names, each with its unit in brackets (a point whose name
ends in ``_r*`` is a rotation: rad, rad/s2), after ``#`` comment lines naming the result
file, the solver, the speed, the train, the irregularity, the seed and the rows kept, so
``pandas.read_csv(path, comment="#")`` reads it. Values are written as Python's shortest
round-trip repr (they read back bit for bit); ``on_bridge`` as 0 / 1.

Bad input is one line naming the argument or the file, exit status 2 and nothing written:
a missing or unreadable result file, an unknown variable, point or member (the valid ones
listed), a ``--vars`` field without values in the result (e.g. ``vehicle_displacement``
of moving forces), ``--points`` / ``--members`` when no chosen field has points /
members, ``--every`` not an integer >= 1, an output that cannot be written or is the
result file itself (checked before the result is read,
:func:`vbi_exudyn._util.files.check_output_file`). The CSV is written atomically
(:func:`vbi_exudyn._util.files.atomic_path`, its folder created), in blocks of rows.
"""
from __future__ import annotations

import argparse
import csv
import io
import itertools
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from vbi_exudyn._util.checks import check_integer
from vbi_exudyn._util.files import atomic_path, check_output_file
from vbi_exudyn.errors import InputError
from vbi_exudyn.results.dataset import VARIABLES, result_dataset
from vbi_exudyn.results.file import read_result
from vbi_exudyn.results.points import point_unit

__all__ = ["HISTORY_VARIABLES", "DEFAULT_VARIABLES", "Column", "plain_unit",
           "select_columns", "write_csv", "add_parser", "command"]

#: the variables ``--vars`` accepts: the time histories of a result (``time`` included)
HISTORY_VARIABLES = tuple(name for name, (dims, _, _) in VARIABLES.items()
                          if dims[:1] == ("time",))
#: the variables exported without ``--vars`` (after ``time``)
DEFAULT_VARIABLES = ("bridge_displacement", "bridge_acceleration", "member_force")
#: bridge point variables -> the word of their column names
_POINT_VARIABLES = {"bridge_displacement": "displacement",
                    "bridge_acceleration": "acceleration"}
_MEMBER_VARIABLE = "member_force"
#: vehicle DOF kinds (the part after the last "." of a label) that are rotations
_ROTATION_DOFS = ("roll", "pitch", "yaw")
#: rows formatted and written at a time
_ROWS_PER_BLOCK = 2000
#: a CF unit factor with a negative integer exponent ("s-2")
_DIVISOR = re.compile(r"([A-Za-z]+)-(\d+)")


@dataclass(frozen=True)
class Column:
    """One CSV column.

    Attributes
    ----------
    name : str
        Header text, the unit in brackets (``"midspan_uz displacement [m]"``).
    values : (n_rows,) array
        The history at the kept steps, in the unit of the name.
    """

    name: str
    values: np.ndarray


def plain_unit(cf_units: str) -> str:
    """A CF unit string in the notation of the CSV header: factors with a negative
    integer exponent go after a slash (``"m s-2"`` -> ``"m/s2"``, ``"kg0.5 m s-1"`` ->
    ``"kg0.5 m/s"``); others are kept (``"N m"``, ``"1"``)."""
    above, below = [], []
    for factor in cf_units.split():
        match = _DIVISOR.fullmatch(factor)
        if match is None:
            above.append(factor)
        else:
            base, power = match.groups()
            below.append(base if power == "1" else f"{base}{power}")
    text = " ".join(above) or "1"
    return f"{text}/{'/'.join(below)}" if below else text


def _vehicle_dof_unit(label: str, acceleration: bool) -> str:
    """The unit of a vehicle DOF from its label (``"carbody.pitch"``: rad; ``"bogie1.z"``,
    ``"z_sprung"``: m); ``"m or rad"`` for a label of neither kind."""
    kind = label.rsplit(".", 1)[-1]
    if kind in _ROTATION_DOFS:
        base = "rad"
    elif kind in ("x", "y", "z") or kind.startswith(("z_", "y_")):
        base = "m"
    else:
        return "m/s2 or rad/s2" if acceleration else "m or rad"
    return f"{base}/s2" if acceleration else base


def _choose(given: Sequence[str] | None, known: Sequence[str], arg: str,
            what: str) -> list[str]:
    """The names of ``given`` (duplicates dropped, order kept), all of ``known`` when
    None; InputError naming ``arg`` for a name not in ``known``."""
    if given is None:
        return list(known)
    unknown = [name for name in given if name not in known]
    if unknown:
        have = f"it has {list(known)}" if known else "it has none"
        raise InputError(f"{arg} {unknown[0]}: not {what} of the result; {have}")
    return list(dict.fromkeys(given))


def _labels(ds: xr.Dataset, dim: str) -> list[str]:
    return [str(v) for v in ds[dim].values]


def _variable_columns(ds: xr.Dataset, name: str) -> list[Column]:
    """The columns of a time-history variable without a per-label unit rule: one per
    combination of the labels of its other dimensions."""
    array = ds[name]
    dims = [str(d) for d in array.dims if d != "time"]
    values = np.asarray(array.transpose("time", *dims).values)
    values = values.reshape(values.shape[0], -1)
    labels = [_labels(ds, d) for d in dims]
    unit = plain_unit(VARIABLES[name][1])
    columns = []
    for k, combination in enumerate(itertools.product(*labels)):
        where = ",".join(f"{d}={label}" for d, label in zip(dims, combination))
        if "vehicle_dof" in dims:
            unit = _vehicle_dof_unit(combination[dims.index("vehicle_dof")],
                                     name.endswith("acceleration"))
        head = f"{name}[{where}]" if dims else name
        columns.append(Column(f"{head} [{unit}]", values[:, k]))
    return columns


def select_columns(ds: xr.Dataset, variables: Sequence[str] | None = None,
                   points: Sequence[str] | None = None,
                   members: Sequence[str] | None = None) -> list[Column]:
    """The columns of an export, ``time`` first.

    Parameters
    ----------
    ds : xarray.Dataset
        A result as labelled by :func:`~vbi_exudyn.results.dataset.result_dataset` (its
        ``time`` already cut to the rows to write).
    variables : sequence of str, optional
        Time-history variables (:data:`HISTORY_VARIABLES`), in column order; default
        :data:`DEFAULT_VARIABLES`.
    points, members : sequence of str, optional
        Bridge output points / member outputs to keep (default: all of them).

    Returns
    -------
    list of Column

    Raises
    ------
    InputError
        ``"--vars NAME: ..."`` for a variable that is not a time history of a result (the
        valid ones listed) or that has no values in this result; ``"--points NAME:
        ..."`` / ``"--members NAME: ..."`` for a name the result does not have (its names
        listed) or when no chosen variable has points / members.
    """
    chosen = list(DEFAULT_VARIABLES) if variables is None else list(variables)
    for name in chosen:
        if name not in HISTORY_VARIABLES:
            raise InputError(f"--vars {name}: not a time history of a result; choose from "
                             f"{list(HISTORY_VARIABLES)}")
    chosen = [name for name in dict.fromkeys(chosen) if name != "time"]
    if points is not None and not any(name in _POINT_VARIABLES for name in chosen):
        raise InputError(f"--points: only for {list(_POINT_VARIABLES)}, which --vars does "
                         f"not include")
    if members is not None and _MEMBER_VARIABLE not in chosen:
        raise InputError(f"--members: only for {_MEMBER_VARIABLE}, which --vars does not "
                         f"include")
    point_names = _choose(points, _labels(ds, "point"), "--points", "a bridge point")
    member_names = _choose(members, _labels(ds, "member"), "--members", "a member output")
    columns = [Column("time [s]", np.asarray(ds["time"].values))]
    for name in chosen:
        if name in _POINT_VARIABLES:
            values = ds[name].sel(point=point_names).values
            accel = name == "bridge_acceleration"
            new = [Column(f"{p} {_POINT_VARIABLES[name]} [{point_unit(p, accel)}]",
                          values[:, k]) for k, p in enumerate(point_names)]
        elif name == _MEMBER_VARIABLE:
            values = ds[name].sel(member=member_names).values
            units = ds["member_unit"].sel(member=member_names).values
            new = [Column(f"{m} [{units[k]}]", values[:, k])
                   for k, m in enumerate(member_names)]
        else:
            new = _variable_columns(ds, name)
        if not new and variables is not None:
            empty = [str(d) for d in ds[name].dims if ds.sizes[d] == 0]
            raise InputError(f"--vars {name}: has no values in this result (no "
                             f"{', '.join(empty) or 'labels'})")
        columns += new
    return columns


def _cells(values: np.ndarray) -> list[str]:
    """The CSV text of the values: shortest round-trip repr of floats, 0 / 1 for bools."""
    if values.dtype == np.bool_:
        return ["1" if v else "0" for v in values.tolist()]
    if np.issubdtype(values.dtype, np.integer):
        return [str(v) for v in values.tolist()]
    return [repr(v) for v in values.astype(np.float64).tolist()]


def write_csv(path: str | Path, columns: Sequence[Column],
              comments: Sequence[str] = ()) -> Path:
    """Write columns as CSV atomically: ``# comment`` lines, the header row (quoted where
    a name holds a comma), the rows.

    Parameters
    ----------
    path : str or Path
        The file (its folder is created; an existing file is replaced).
    columns : sequence of Column
        Of equal length.
    comments : sequence of str
        One line each (written after ``"# "``; line breaks become spaces).

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header = io.StringIO()
    for line in comments:
        header.write(f"# {' '.join(line.split())}\n")
    csv.writer(header, lineterminator="\n").writerow([c.name for c in columns])
    n_rows = len(columns[0].values) if columns else 0
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as out:
        out.write(header.getvalue())
        for start in range(0, n_rows, _ROWS_PER_BLOCK):
            block = [_cells(c.values[start:start + _ROWS_PER_BLOCK]) for c in columns]
            out.write("".join(",".join(row) + "\n" for row in zip(*block)))
    return path


def _ordinal(n: int) -> str:
    suffix = "th" if n % 100 in (11, 12, 13) else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def _comments(path: Path, ds: xr.Dataset, every: int, n_stored: int) -> list[str]:
    """The provenance lines above the header."""
    def attr(key: str) -> str:
        value = str(ds.attrs.get(key, ""))
        return value if value else "unknown"

    steps = "every stored time step" if every == 1 else \
        f"every {_ordinal(every)} stored time step"
    return [f"vbi export of {path}",
            f"solver: {attr('solver')}",
            f"speed_kmh: {attr('speed_kmh')}",
            f"train: {attr('train')}",
            f"irregularity: {attr('irregularity')}",
            f"seed: {attr('seed')}",
            f"rows: {steps} ({ds.sizes['time']} of {n_stored})"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``vbi export`` to the sub-command parsers."""
    export = sub.add_parser(
        "export", help="write time histories of a result file as CSV",
        description="Write chosen time histories of a result file (results.h5 of `vbi "
                    "run`) as CSV: time first, one column per scalar history, units in "
                    "the header.")
    export.add_argument("result", metavar="RESULT", help="result file (e.g. results.h5)")
    export.add_argument("--csv", required=True, metavar="OUT.csv", help="the CSV to write")
    export.add_argument("--vars", nargs="+", action="extend", default=None, metavar="NAME",
                        help="time-history fields to write, e.g. wheel_normal_force "
                             "carbody_acceleration contact_x (default: bridge_displacement "
                             "bridge_acceleration member_force)")
    export.add_argument("--points", nargs="+", action="extend", default=None,
                        metavar="NAME", help="only these bridge points (default: all)")
    export.add_argument("--members", nargs="+", action="extend", default=None,
                        metavar="NAME", help="only these member outputs (default: all)")
    export.add_argument("--every", default="1", metavar="N",
                        help="keep every N-th stored time step (default 1: all)")
    export.set_defaults(func=command)


def _every(text: str) -> int:
    """The ``--every`` stride (read here, not by argparse, so that a bad value is one
    line too)."""
    try:
        value = int(text)
    except ValueError:
        raise InputError(f"--every: must be an integer >= 1, got {text!r}") from None
    return check_integer(value, "--every", 1)


def command(args: argparse.Namespace) -> None:
    """Run ``vbi export``."""
    every = _every(args.every)
    result_path = Path(args.result)
    out = check_output_file(args.csv, "--csv")
    if out.resolve() == result_path.resolve():
        raise InputError(f"--csv {out}: is the result file itself")
    try:
        result = read_result(result_path)
    except InputError as exc:
        raise InputError(f"RESULT {exc}") from None
    full = result_dataset(result)
    ds = full.isel(time=slice(None, None, every))
    columns = select_columns(ds, args.vars, args.points, args.members)
    write_csv(out, columns, _comments(result_path, ds, every, full.sizes["time"]))
    print(f"wrote {out}: {ds.sizes['time']} rows x {len(columns)} columns")
