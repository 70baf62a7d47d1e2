"""A :class:`~vbi_exudyn.results.result.SimulationResult` as a labelled xarray Dataset.

Every array field is a data variable of the same name, with named dimensions, CF-style
``units`` and a ``long_name`` (:data:`VARIABLES`). The dimensions and their coordinates:

==================  ===========================================================
``time``            the output times [s] (the ``time`` field itself)
``mode``            1-based mode number; coordinates ``mode_frequency_hz`` [Hz],
                    ``mode_damping_ratio`` [1], ``mode_class``
``point``           output point names (e.g. ``midspan_uz``); coordinates
                    ``point_dof`` (``ux`` .. ``rz``), ``point_unit`` (``m`` or ``rad``)
``member``          member output names (e.g. ``girder_mid_My``); ``member_unit``
``vehicle``         1-based vehicle number, front to rear
``vehicle_dof``     DOF labels (``carbody.z`` ...: vbi_exudyn.vehicles.dofs.DOF_LABELS)
``carbody_point``   ``centre``, ``bogie1``, ``bogie2``
``direction``       ``y``, ``z``
``axle``            1-based axle (wheelset) of a vehicle
``side``            ``left`` (+y), ``right``
``rail``            ``left`` (+y), ``right``: the two rails of the loaded track
                    (only with the rail fields; a beam's one line twice)
``rail_sample``     the samples along a rail line (the nodes of its rail table),
                    positions ``rail_x`` [m]
==================  ===========================================================

The attributes hold the provenance: ``solver``, ``scenario_text``, ``seed``, ``versions``
and ``diagnostics`` (JSON), the train ``speed_kmh`` and ``train``, the ``irregularity``
(read from the scenario text when there is one), ``bridge_span`` [m] and
``Conventions``. The rail fields (Φ along the rail lines, ``rail_*``) and the ``rail``
coordinate are left out for a result that does not have them (read from a file written
before they were stored). :func:`result_dataset` builds it, :func:`dataset_result` gives
the result back; the result file (:mod:`vbi_exudyn.results.file`) is this dataset
written as netCDF-4/HDF5.
"""
from __future__ import annotations

import json
import tomllib
from typing import TYPE_CHECKING, Any

import numpy as np

from vbi_exudyn.results.result import RAIL_FIELDS, Diagnostics, SimulationResult
from vbi_exudyn.vehicles.dofs import DOF_LABELS

if TYPE_CHECKING:  # xarray (with pandas and dask) is imported where a Dataset is made
    import xarray as xr

__all__ = ["VARIABLES", "DIMENSIONS", "RAILS", "result_dataset", "dataset_result", "FORMAT",
           "ResultVariable", "result_variables"]

#: one variable of :func:`result_dataset`: name, dimensions, values, attributes
ResultVariable = tuple[str, tuple[str, ...], np.ndarray, dict[str, Any]]

#: the ``format`` attribute of a result dataset / file
FORMAT = "vbi-exudyn result 2"
#: variable -> (dims, CF units, long name); units "see point_unit": per point
VARIABLES: dict[str, tuple[tuple[str, ...], str, str]] = {
    "time": (("time",), "s", "time"),
    "modal_displacement": (("time", "mode"), "kg0.5 m",
                           "bridge modal coordinate q (mass-normalised modes)"),
    "modal_velocity": (("time", "mode"), "kg0.5 m s-1", "bridge modal velocity"),
    "modal_acceleration": (("time", "mode"), "kg0.5 m s-2", "bridge modal acceleration"),
    "bridge_displacement": (("time", "point"), "m or rad (point_unit)",
                            "bridge displacement at the output points"),
    "bridge_acceleration": (("time", "point"), "m s-2 or rad s-2 (point_unit)",
                            "bridge acceleration at the output points"),
    "vehicle_displacement": (("time", "vehicle", "vehicle_dof"), "m or rad",
                             "vehicle coordinates from the reference configuration"),
    "vehicle_acceleration": (("time", "vehicle", "vehicle_dof"), "m s-2 or rad s-2",
                             "vehicle accelerations"),
    "carbody_acceleration": (("time", "vehicle", "carbody_point", "direction"), "m s-2",
                             "car-body acceleration at the centre and above the bogies"),
    "wheel_normal_force": (("time", "vehicle", "axle", "side"), "N",
                           "normal force of the rail on each wheel (pressing > 0)"),
    "wheelset_lateral_force": (("time", "vehicle", "axle"), "N",
                               "lateral force of the rails on each wheelset (+y)"),
    "contact_x": (("time", "vehicle", "axle"), "m",
                  "position of each contact point along the track"),
    "on_bridge": (("time", "vehicle", "axle"), "1", "contact point on the deck"),
    "constraint_drift": (("time",), "m", "largest contact position residual"),
    "member_force": (("time", "member"), "N or N m (member_unit)",
                     "section force of the member outputs (train and wind, local axes)"),
    "static_wheel_load": (("vehicle", "axle", "side"), "N",
                          "static wheel load on rigid rails"),
    "mode_frequency_hz": (("mode",), "Hz", "natural frequency of the mode"),
    "mode_damping_ratio": (("mode",), "1", "modal damping ratio"),
    "point_mode_shapes": (("point", "mode"), "kg-0.5 or rad kg-0.5 m-1 (point_unit)",
                          "mode shapes at the output points (Phi rows)"),
    "rail_x": (("rail", "rail_sample"), "m",
               "position along the track of the rail-line samples (NaN: padding)"),
    "rail_vertical_mode_shapes": (("rail", "rail_sample", "mode"), "kg-0.5",
                                  "vertical displacement of the rail line per unit modal "
                                  "coordinate (Phi)"),
    "rail_vertical_mode_slopes": (("rail", "rail_sample", "mode"), "kg-0.5 m-1",
                                  "x-derivative of rail_vertical_mode_shapes"),
    "rail_lateral_mode_shapes": (("rail", "rail_sample", "mode"), "kg-0.5",
                                 "lateral (+y) displacement of the rail line per unit "
                                 "modal coordinate (Phi)"),
    "rail_lateral_mode_slopes": (("rail", "rail_sample", "mode"), "kg-0.5 m-1",
                                 "x-derivative of rail_lateral_mode_shapes"),
}
#: the fixed labels of dimensions
DIMENSIONS = {"carbody_point": ("centre", "bogie1", "bogie2"), "direction": ("y", "z"),
              "side": ("left", "right")}
#: the labels of the ``rail`` dimension (present with the rail fields only)
RAILS = ("left", "right")
#: variables a result may not know (empty arrays): left out of the dataset then
_OPTIONAL = ("point_mode_shapes", "mode_frequency_hz", "mode_damping_ratio")
#: vehicle DOF labels of the 2-DOF sprung mass (1-DOF: the first)
_SPRUNG_DOFS = ("z_sprung", "z_unsprung")


def _dof_labels(n_dof: int) -> tuple[str, ...]:
    if n_dof == len(DOF_LABELS):
        return DOF_LABELS
    if n_dof <= len(_SPRUNG_DOFS):
        return _SPRUNG_DOFS[:n_dof]
    return tuple(f"dof{k + 1}" for k in range(n_dof))


def _scenario_attrs(text: str) -> dict[str, Any]:
    """Speed, train and irregularity from the scenario text ('' when not known)."""
    try:
        data = tomllib.loads(text) if text else {}
    except tomllib.TOMLDecodeError:
        data = {}
    run, train, irr = (data.get(k, {}) for k in ("run", "train", "irregularity"))
    if not all(isinstance(t, dict) for t in (run, train, irr)):
        return {"speed_kmh": "", "train": "", "irregularity": ""}
    kind = train.get("kind", "paper") if data else ""
    described = {"paper": f"{train.get('n_vehicles', 1)} x {train.get('vehicle', 'pioneer_m')}",
                 "hslm": f"HSLM-A{train.get('hslm', 1)}",
                 "axle_loads": str(train.get("train", "")),
                 "sprung_mass": str(train.get("vehicle", "sprung mass"))}.get(kind, "")
    spectrum = irr.get("spectrum", "none") if data else ""
    irregularity = (f"{spectrum}, seed {irr.get('seed')}" if spectrum not in ("none", "")
                    else spectrum)
    return {"speed_kmh": run.get("speed_kmh", ""), "train": described,
            "irregularity": irregularity}


def result_variables(result: SimulationResult
                     ) -> tuple[list[ResultVariable], list[ResultVariable], dict[str, Any]]:
    """The content of :func:`result_dataset` as plain NumPy arrays, without xarray: the
    data variables and the coordinates, each in dataset order, and the attributes (the
    result file's writer, :func:`vbi_exudyn.results.file.write_result`, writes them as
    they are; arrays are not copied).

    Returns
    -------
    data_vars, coords : list of (name, dims, values, attrs)
        Label coordinates are object arrays of str.
    attrs : dict
        The dataset attributes (module docstring).
    """
    n_v, n_a = np.asarray(result.static_wheel_load).shape[:2]
    n_dof = np.asarray(result.vehicle_displacement).shape[2]
    n_modes = np.asarray(result.modal_displacement).shape[1]
    points = tuple(result.bridge_point_names)
    has_rails = np.asarray(result.rail_x).size > 0
    data_vars: list[ResultVariable] = []
    for name, (dims, units, long_name) in VARIABLES.items():
        if name == "time":
            continue
        value = np.asarray(getattr(result, name))
        if name in _OPTIONAL and value.size == 0 and n_modes:
            continue                     # unknown (an older result): not stored
        if name in RAIL_FIELDS and not has_rails:
            continue
        data_vars.append((name, dims, value, {"units": units, "long_name": long_name}))

    def labels(values: Any) -> np.ndarray:
        return np.array(values, dtype=object)

    coords: list[ResultVariable] = [
        ("time", ("time",), np.asarray(result.time),
         {"units": "s", "long_name": "time", "standard_name": "time"}),
        ("mode", ("mode",), np.arange(1, n_modes + 1), {"long_name": "mode number"}),
        ("point", ("point",), labels(points), {"long_name": "output point"}),
        ("point_dof", ("point",), labels([p.rsplit("_", 1)[-1] for p in points]), {}),
        ("point_unit", ("point",), labels(["rad" if p.rsplit("_", 1)[-1].startswith("r")
                                           else "m" for p in points]), {}),
        ("member", ("member",), labels(result.member_force_names),
         {"long_name": "member output"}),
        ("member_unit", ("member",), labels(result.member_force_units), {}),
        ("vehicle", ("vehicle",), np.arange(1, n_v + 1), {"long_name": "vehicle, front first"}),
        ("vehicle_dof", ("vehicle_dof",), labels(_dof_labels(n_dof)), {}),
        ("axle", ("axle",), np.arange(1, n_a + 1), {"long_name": "axle of the vehicle"}),
        *((dim, (dim,), labels(values), {}) for dim, values in DIMENSIONS.items()),
    ]
    if has_rails:
        coords.append(("rail", ("rail",), labels(RAILS),
                       {"long_name": "rail of the loaded track, left = +y"}))
    if len(result.mode_class) == n_modes:
        coords.append(("mode_class", ("mode",), labels(result.mode_class), {}))
    attrs = {"format": FORMAT, "Conventions": "CF-1.8", "solver": result.solver,
             "scenario_text": result.scenario_text, "seed": json.dumps(result.seed),
             "versions": json.dumps(result.versions), "wall_time": result.wall_time,
             "diagnostics": json.dumps(result.diagnostics.as_dict()),
             "bridge_span": result.bridge_span, **_scenario_attrs(result.scenario_text)}
    return data_vars, coords, attrs


def result_dataset(result: SimulationResult) -> xr.Dataset:
    """The result as a labelled dataset (module docstring); arrays are not copied."""
    import xarray as xr

    data_vars, coords, attrs = result_variables(result)
    return xr.Dataset({name: (dims, value, var_attrs)
                       for name, dims, value, var_attrs in data_vars},
                      coords={name: (dims, value, var_attrs)
                              for name, dims, value, var_attrs in coords},
                      attrs=attrs)


def _labels(ds: xr.Dataset, dim: str) -> tuple[str, ...]:
    if dim not in ds.coords or ds.sizes.get(dim, 0) == 0:
        return ()
    return tuple(str(v) for v in ds[dim].values)


def dataset_result(ds: xr.Dataset) -> SimulationResult:
    """The :class:`SimulationResult` of a dataset of :func:`result_dataset` (float32
    variables come back as float64; ``on_bridge`` as bool)."""
    arrays: dict[str, Any] = {}
    for name in VARIABLES:
        if name not in ds.variables:
            continue
        value = np.asarray(ds[name].values)
        if name == "on_bridge":
            value = value.astype(bool)
        elif np.issubdtype(value.dtype, np.floating) and value.dtype != np.float64:
            value = value.astype(np.float64)
        arrays[name] = value
    return SimulationResult(
        solver=str(ds.attrs["solver"]),
        bridge_point_names=_labels(ds, "point"),
        scenario_text=str(ds.attrs.get("scenario_text", "")),
        seed=json.loads(ds.attrs.get("seed", "null")),
        versions=json.loads(ds.attrs.get("versions", "{}")),
        wall_time=float(ds.attrs.get("wall_time", float("nan"))),
        diagnostics=Diagnostics.from_dict(json.loads(ds.attrs.get("diagnostics", "{}"))),
        bridge_span=float(ds.attrs.get("bridge_span", float("nan"))),
        mode_class=(_labels(ds, "mode_class") if "mode_class" in ds.coords else ()),
        member_force_names=_labels(ds, "member"),
        member_force_units=_labels(ds, "member_unit"),
        **arrays)
