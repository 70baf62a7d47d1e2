"""results.h5 as a labelled netCDF-4 dataset (vbi_exudyn.results.dataset, results.file).

* xarray opens a written file: named dimensions, coordinates, units on every variable,
  provenance attributes;
* the midspan deflection rebuilt from the stored Φ rows and modal coordinates equals the
  stored history to 1e-12 (modal solver);
* a file of the first format (plain HDF5, one dataset per field, written here by that
  format's rules) still reads;
* docs/results-format.md lists every variable.
"""
from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest
import xarray as xr
from scenario_texts import HSLM_BEAM, TWO_VEHICLES_ON_BEAM

from vbi_exudyn import build_problem, parse_scenario, read_result, solve, write_result
from vbi_exudyn.results.dataset import DIMENSIONS, FORMAT, VARIABLES, dataset_result

DOC = Path(__file__).resolve().parents[2] / "docs" / "results-format.md"


@pytest.fixture(scope="module", params=["vehicles", "moving_forces"])
def result(request):
    text = TWO_VEHICLES_ON_BEAM if request.param == "vehicles" else HSLM_BEAM
    return solve(build_problem(parse_scenario(text)), "condensed")


def test_xarray_opens_the_file_with_named_dims_coords_and_units(tmp_path, result):
    path = write_result(tmp_path / "results.h5", result)
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert ds.attrs["format"] == FORMAT and ds.attrs["solver"] == result.solver
        assert float(ds.attrs["speed_kmh"]) in (200.0, 300.0)
        assert ds.attrs["train"] in ("2 x pioneer_m", "HSLM-A1")
        for name, (dims, units, long_name) in VARIABLES.items():
            if name == "time" or (name == "point_mode_shapes" and name not in ds):
                continue
            assert ds[name].dims == dims, name
            assert ds[name].attrs["units"] == units, name
            assert ds[name].attrs["long_name"] == long_name, name
        assert ds["time"].attrs["units"] == "s"
        assert not [d for d in ds.dims if d.startswith("phony_dim")]
        assert list(ds["point"].values) == list(result.bridge_point_names)
        assert list(ds["point_dof"].values) == ["uz", "uy"]
        assert list(ds["side"].values) == list(DIMENSIONS["side"])
        assert ds.sizes["mode"] == result.modal_displacement.shape[1]
        n_dof = result.vehicle_displacement.shape[2]
        assert ds.sizes["vehicle_dof"] == n_dof
        if n_dof == 31:
            assert ds["vehicle_dof"].values[0].startswith("carbody.")
        np.testing.assert_array_equal(ds["wheel_normal_force"].values,
                                      result.wheel_normal_force)
        back = dataset_result(ds)
    np.testing.assert_array_equal(back.on_bridge, result.on_bridge)
    assert back.bridge_point_names == result.bridge_point_names


def test_midspan_deflection_rebuilt_from_stored_phi_and_q(tmp_path, result):
    path = write_result(tmp_path / "results.h5", result)
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        q = ds["modal_displacement"].values
        phi = ds["point_mode_shapes"].sel(point="midspan_uz").values
        stored = ds["bridge_displacement"].sel(point="midspan_uz").values
    rebuilt = q @ phi
    np.testing.assert_allclose(rebuilt, stored, rtol=0,
                               atol=1e-12 * max(np.abs(stored).max(), 1e-300))
    assert np.abs(stored).max() > 1e-5


def _write_first_format(path: Path, result) -> None:
    """A file as the first format wrote it (one gzip dataset per array field, metadata
    as root attributes; see the module docstring of vbi_exudyn.results.file)."""
    with h5py.File(path, "w") as h5:
        for name in VARIABLES:
            if name in ("member_force", "point_mode_shapes") or name.startswith("rail_"):
                continue                                     # not in that format
            h5.create_dataset(name, data=np.asarray(getattr(result, name)),
                              compression="gzip")
        h5.attrs.update({
            "solver": result.solver, "scenario_text": result.scenario_text,
            "bridge_point_names": json.dumps(list(result.bridge_point_names)),
            "seed": json.dumps(result.seed), "versions": json.dumps(result.versions),
            "wall_time": result.wall_time, "bridge_span": result.bridge_span,
            "diagnostics": json.dumps(result.diagnostics.as_dict()),
            "mode_class": json.dumps(list(result.mode_class)),
            "storage_dtype": "float64", "storage_decimate": 1,
            "n_steps_computed": result.time.shape[0], "format": "vbi-exudyn result 1"})


def test_first_format_files_still_read(tmp_path, result):
    path = tmp_path / "old.h5"
    _write_first_format(path, result)
    back = read_result(path)
    for name in ("time", "modal_displacement", "bridge_displacement", "wheel_normal_force",
                 "on_bridge", "static_wheel_load"):
        np.testing.assert_array_equal(getattr(back, name), getattr(result, name), name)
    assert back.member_force.shape == (result.time.shape[0], 0)
    assert back.point_mode_shapes.shape == (0, 0)
    assert back.rail_x.shape == (0, 0) and back.rail_vertical_mode_shapes.shape == (0, 0, 0)
    assert back.bridge_point_names == result.bridge_point_names


def test_the_format_page_lists_every_variable():
    text = DOC.read_text(encoding="utf-8")
    for name, (dims, units, _) in VARIABLES.items():
        assert f"| `{name}` | {', '.join(dims)} | {units} |" in text, name
    for dim in ("time", "mode", "point", "member", "vehicle", "vehicle_dof", "axle",
                "rail", "rail_sample", *DIMENSIONS):
        assert f"| `{dim}` |" in text, dim
