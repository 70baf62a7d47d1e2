"""Result file storage: full float64 by default (as before), float32 and decimated
histories on request (ResultStorage), old files still read."""
import dataclasses

import h5py
import numpy as np
import pytest
from scenario_texts import sprung_mass_on_beam

from vbi_exudyn import parse_scenario
from vbi_exudyn.errors import InputError
from vbi_exudyn.results.file import (
    HISTORY_FIELDS,
    ResultStorage,
    attr_scalar,
    read_result,
    read_storage,
    write_result,
)
from vbi_exudyn.results.result import RAIL_FIELDS
from vbi_exudyn.studies.run import run_scenario

#: a sprung mass over the 25 m beam, three modes, condensed solver: 236 time samples
SPRUNG_MASS = sprung_mass_on_beam(dt=0.01, irregularity=False)


@pytest.fixture(scope="module")
def result():
    return run_scenario(parse_scenario(SPRUNG_MASS))


def _arrays(r):
    return {f.name: getattr(r, f.name) for f in dataclasses.fields(r)
            if isinstance(getattr(r, f.name), np.ndarray)}


def _metadata(r):
    return (r.solver, r.bridge_point_names, r.scenario_text, r.seed, r.versions, r.wall_time,
            r.diagnostics.as_dict(), r.bridge_span, r.mode_class)


def test_history_fields_are_the_time_axis_arrays(result):
    n_t = result.time.shape[0]
    assert HISTORY_FIELDS[0] == "time"
    assert set(HISTORY_FIELDS) == {name for name, a in _arrays(result).items()
                                   if name not in ("static_wheel_load", "mode_frequency_hz",
                                                   "mode_damping_ratio", "point_mode_shapes",
                                                   *RAIL_FIELDS)}
    assert all(getattr(result, name).shape[0] == n_t for name in HISTORY_FIELDS)


@pytest.mark.parametrize("storage", [None, ResultStorage()])
def test_default_round_trip_is_identical(tmp_path, result, storage):
    path = write_result(tmp_path / "r.h5", result, storage)
    back = read_result(path)
    original = _arrays(result)
    assert _arrays(back).keys() == original.keys()
    for name, value in _arrays(back).items():
        assert value.dtype == original[name].dtype, name
        np.testing.assert_array_equal(value, original[name], err_msg=name)
    assert _metadata(back) == _metadata(result)
    with h5py.File(path, "r") as h5:
        # one dataset per array field at the root, stored as computed (netCDF has no
        # bool: on_bridge is int8), gzip where it has data; plus the netCDF coordinates
        assert set(original) <= set(h5.keys())
        for name, value in original.items():
            stored = np.dtype(np.int8) if value.dtype == np.bool_ else value.dtype
            assert h5[name].dtype == stored, name
            if name != "time" and value.size:
                assert h5[name].compression == "gzip", name
        assert h5.attrs["storage_dtype"] == "float64"
        assert attr_scalar(h5.attrs["storage_decimate"]) == 1
        assert attr_scalar(h5.attrs["n_steps_computed"]) == result.time.shape[0]
    assert read_storage(path) == ResultStorage()


def test_float32_stores_histories_rounded_and_reads_float64(tmp_path, result):
    full = write_result(tmp_path / "full.h5", result)
    small = write_result(tmp_path / "small.h5", result, ResultStorage("float32"))
    back = read_result(small)
    with h5py.File(small, "r") as h5:
        for name in HISTORY_FIELDS:
            original = getattr(result, name)
            if name == "time" or original.dtype != np.float64:
                stored = np.dtype(np.int8) if original.dtype == np.bool_ else original.dtype
                assert h5[name].dtype == stored, name               # netCDF: bool as int8
            else:
                assert h5[name].dtype == np.float32, name
    for name in HISTORY_FIELDS:
        original = getattr(result, name)
        value = getattr(back, name)
        assert value.dtype == original.dtype, name           # float64 again (bool stays)
        if name == "time" or original.dtype != np.float64:
            np.testing.assert_array_equal(value, original, err_msg=name)
        else:
            np.testing.assert_array_equal(value, np.float32(original), err_msg=name)
    for name in ("static_wheel_load", "mode_frequency_hz", "mode_damping_ratio"):
        np.testing.assert_array_equal(getattr(back, name), getattr(result, name))
    assert _metadata(back) == _metadata(result)
    assert small.stat().st_size < full.stat().st_size
    assert read_storage(small) == ResultStorage("float32", 1)


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_decimate_keeps_every_third_step(tmp_path, result, dtype):
    n_t = result.time.shape[0]
    assert (n_t - 1) % 3 != 0                                # the last step is off the stride
    path = write_result(tmp_path / "d.h5", result, ResultStorage(dtype, 3))
    back = read_result(path)
    np.testing.assert_array_equal(back.time, result.time[::3])
    assert back.time.shape[0] == len(range(0, n_t, 3))
    assert back.time[-1] < result.time[-1]
    cast = np.float32 if dtype == "float32" else np.float64
    for name in HISTORY_FIELDS[1:]:
        original = getattr(result, name)[::3]
        expected = original if original.dtype != np.float64 else cast(original)
        np.testing.assert_array_equal(getattr(back, name), expected, err_msg=name)
    for name in ("static_wheel_load", "mode_frequency_hz", "mode_damping_ratio"):
        np.testing.assert_array_equal(getattr(back, name), getattr(result, name))
    assert _metadata(back) == _metadata(result)              # diagnostics: as computed
    assert read_storage(path) == ResultStorage(dtype, 3)
    with h5py.File(path, "r") as h5:
        assert h5.attrs["n_steps_computed"] == n_t


def test_a_file_without_storage_attributes_reads_as_default(tmp_path, result):
    path = write_result(tmp_path / "old.h5", result)
    with h5py.File(path, "a") as h5:
        for key in ("storage_dtype", "storage_decimate", "n_steps_computed"):
            del h5.attrs[key]
    assert read_storage(path) == ResultStorage()
    np.testing.assert_array_equal(read_result(path).wheel_normal_force,
                                  result.wheel_normal_force)


def test_read_storage_of_a_missing_or_foreign_file(tmp_path):
    with pytest.raises(InputError, match="no such result file"):
        read_storage(tmp_path / "none.h5")
    (tmp_path / "bad.h5").write_text("not hdf5")
    with pytest.raises(InputError, match="not a readable result file"):
        read_storage(tmp_path / "bad.h5")


@pytest.mark.parametrize("kwargs, field", [
    ({"dtype": "float16"}, "dtype"),
    ({"dtype": "f4"}, "dtype"),
    ({"dtype": 32}, "dtype"),
    ({"decimate": 0}, "decimate"),
    ({"decimate": -2}, "decimate"),
    ({"decimate": 2.0}, "decimate"),
    ({"decimate": True}, "decimate"),
    ({"decimate": "2"}, "decimate"),
])
def test_bad_storage_values_name_the_field(kwargs, field):
    with pytest.raises(InputError, match=rf"^ResultStorage\.{field}: ") as info:
        ResultStorage(**kwargs)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("storage, text", [
    (ResultStorage(), "float64, every step"),
    (ResultStorage("float32", 2), "float32, every 2nd step"),
    (ResultStorage("float64", 3), "float64, every 3rd step"),
    (ResultStorage("float32", 11), "float32, every 11th step"),
    (ResultStorage("float32", 21), "float32, every 21st step"),
])
def test_describe_and_dict(storage, text):
    assert storage.describe() == text
    assert ResultStorage.from_dict(storage.as_dict()) == storage
    assert storage.as_dict() == {"dtype": storage.dtype, "decimate": storage.decimate}
