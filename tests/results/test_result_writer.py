"""The result file's writer (h5netcdf from plain arrays, no xarray) against an independent
writer: xarray's ``result_dataset(result).to_netcdf(engine="h5netcdf")`` with the same
filters. Both files must hold the same datasets in the same order with the same dtypes,
shapes, fill values, filters, chunks, attributes (dimension-scale references resolved to
names) and values, bit for bit, for every storage setting."""
from __future__ import annotations

import dataclasses
import json

import h5py
import numpy as np
import pytest
from scenario_texts import HSLM_BEAM, TWO_VEHICLES_ON_BEAM

import vbi_exudyn.results.file as file_module
from vbi_exudyn import build_problem, parse_scenario, solve
from vbi_exudyn.results.dataset import result_dataset
from vbi_exudyn.results.file import HISTORY_FIELDS, ResultStorage, write_result


def _norm(h5: h5py.File, value):
    """A comparable form of an HDF5 attribute or dataset value."""
    if isinstance(value, h5py.Reference):
        return ("ref", h5[value].name)
    if isinstance(value, np.ndarray):
        if value.dtype == object:
            return ("obj", value.shape, tuple(_norm(h5, x) for x in value.ravel().tolist()))
        if value.dtype.names:
            return ("rec", str(value.dtype), value.shape,
                    tuple(tuple(_norm(h5, y) for y in x) for x in value.tolist()))
        return ("arr", value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, tuple):
        return tuple(_norm(h5, x) for x in value)
    if isinstance(value, np.generic):
        return ("np", value.dtype.str, value.tobytes())
    return ("py", type(value).__name__, value)


def _describe(path) -> dict:
    out: dict = {}
    with h5py.File(path, "r") as h5:
        out["/attrs"] = [(k, _norm(h5, h5.attrs[k])) for k in h5.attrs.keys()]
        out["/order"] = list(h5.keys())
        for name, d in h5.items():
            out[name] = dict(
                dtype=str(d.dtype), shape=d.shape, chunks=d.chunks, compression=d.compression,
                opts=d.compression_opts, shuffle=d.shuffle, maxshape=d.maxshape,
                fill=(repr(d.fillvalue) if d.dtype == object
                      else _norm(h5, np.asarray(d.fillvalue))),
                attrs=[(k, _norm(h5, d.attrs[k])) for k in d.attrs.keys()],
                data=_norm(h5, np.asarray(d[()])))
    return out


def _xarray_file(path, result, storage: ResultStorage):
    """The file as xarray writes the result's dataset (the writer before issue 17), with
    the storage setting and the filters of today's writer."""
    ds = result_dataset(result)
    if not storage.is_default:
        ds = ds.isel(time=slice(None, None, storage.decimate))
        if storage.dtype == "float32":
            for name in HISTORY_FIELDS:
                if name in ds and name != "time" and np.issubdtype(ds[name].dtype,
                                                                   np.floating):
                    ds[name] = ds[name].astype(np.float32)
    ds.attrs.update({
        "bridge_point_names": json.dumps(list(result.bridge_point_names)),
        "mode_class": json.dumps(list(result.mode_class)),
        "member_force_names": json.dumps(list(result.member_force_names)),
        "member_force_units": json.dumps(list(result.member_force_units)),
        "storage_dtype": storage.dtype, "storage_decimate": storage.decimate,
        "n_steps_computed": int(np.asarray(result.time).shape[0])})
    encoding = {name: dict(file_module._COMPRESSION) for name in ds.data_vars
                if ds[name].size}
    ds.to_netcdf(path, engine="h5netcdf", encoding=encoding, invalid_netcdf=True)
    return path


@pytest.fixture(scope="module")
def solved():
    """One run of two vehicles and one of moving forces on a beam (condensed)."""
    return {name: solve(build_problem(parse_scenario(text)), "condensed")
            for name, text in (("vehicles", TWO_VEHICLES_ON_BEAM), ("moving forces", HSLM_BEAM))}


@pytest.fixture(params=["vehicles", "moving forces", "member forces", "no mode classes"])
def result(request, solved):
    if request.param in solved:
        return solved[request.param]
    base = solved["vehicles"]
    if request.param == "member forces":
        n_t = base.time.size
        return dataclasses.replace(
            base, member_force=np.random.default_rng(1).normal(size=(n_t, 2)),
            member_force_names=("a_My", "b_Vz"), member_force_units=("N m", "N"))
    return dataclasses.replace(base, mode_class=())


@pytest.mark.parametrize("storage", [ResultStorage(), ResultStorage("float32"),
                                     ResultStorage("float64", 3), ResultStorage("float32", 4)],
                         ids=str)
def test_the_file_is_the_one_xarray_writes(tmp_path, result, storage):
    ours = _describe(write_result(tmp_path / "ours.h5", result, storage))
    reference = _describe(_xarray_file(tmp_path / "xarray.h5", result, storage))
    assert ours.keys() == reference.keys()
    for key in ours:
        assert ours[key] == reference[key], key
