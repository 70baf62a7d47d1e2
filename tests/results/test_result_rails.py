"""Φ along the rail lines in results.h5 (``rail_*``), and the storage keys of ``[output]``.

* the rail line under each rail, rebuilt at a time step from the stored rail Φ (cubic
  Hermite of the stored values and slopes) and the stored modal coordinates q, equals the
  problem's own rail-table evaluation to 1e-12 of its peak, at the samples and between;
* a result without the rail fields (older files) writes and reads without them; rails of
  unequal length are NaN-padded; wrong shapes are refused;
* ``[output] result_dtype`` / ``result_decimate`` reach the file of ``write_run_outputs``
  (recorded and read back); bad values give one line naming the key.
"""
from __future__ import annotations

import dataclasses

import h5py
import numpy as np
import pytest
import xarray as xr
from scenario_texts import HSLM_BEAM

from bridge_fem.track import ModalRailTable
from vbi_exudyn import build_problem, parse_scenario, read_result, solve, write_result
from vbi_exudyn.errors import InputError
from vbi_exudyn.results.file import ResultStorage, read_storage
from vbi_exudyn.results.result import RAIL_FIELDS, rail_mode_shapes
from vbi_exudyn.studies.outputs import write_run_outputs

#: relative tolerance of the rebuilt rail line (of its peak along the rail)
TOLERANCE = 1e-12


@pytest.fixture(scope="module")
def run():
    problem = build_problem(parse_scenario(HSLM_BEAM))
    return problem, solve(problem, "condensed")


def _hermite(x_nodes, values, slopes, x):
    """Cubic Hermite interpolation of (n_nodes, n_modes) values and slopes at x (n_x,)."""
    k = np.clip(np.searchsorted(x_nodes, x, side="right") - 1, 0, x_nodes.size - 2)
    h = x_nodes[k + 1] - x_nodes[k]
    t = ((x - x_nodes[k]) / h)[:, None]
    h00, h10 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t
    h01, h11 = -2 * t**3 + 3 * t**2, t**3 - t**2
    return (h00 * values[k] + h10 * h[:, None] * slopes[k] + h01 * values[k + 1]
            + h11 * h[:, None] * slopes[k + 1])


def test_rail_line_rebuilt_from_the_file_equals_the_rail_table(tmp_path, run):
    problem, result = run
    path = write_result(tmp_path / "results.h5", result)
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert ds["rail_vertical_mode_shapes"].dims == ("rail", "rail_sample", "mode")
        assert list(ds["rail"].values) == ["left", "right"]
        assert ds["rail_x"].attrs["units"] == "m"
        q_all = ds["modal_displacement"].values
        k = int(np.argmax(np.abs(q_all[:, 0])))                 # largest first-mode q
        q = q_all[k]
        rails = {name: ds[name].values for name in RAIL_FIELDS}
    no_foundation = dataclasses.replace(problem, rail_foundation=None)
    for r, table in enumerate((problem.track.left_table, problem.track.right_table)):
        x_nodes = rails["rail_x"][r]
        np.testing.assert_array_equal(x_nodes, table.x)
        # the samples, midway between them and off-grid positions on the deck
        x = np.concatenate([x_nodes, 0.5 * (x_nodes[1:] + x_nodes[:-1]),
                            np.linspace(x_nodes[0], x_nodes[-1], 37)[1:-1] + 0.0123])
        reference = table.evaluate(x)
        by_rows = no_foundation.rail_rows(x)[r]
        for direction in ("vertical", "lateral"):
            values = rails[f"rail_{direction}_mode_shapes"][r]
            slopes = rails[f"rail_{direction}_mode_slopes"][r]
            rebuilt = _hermite(x_nodes, values, slopes, x) @ q
            expected = getattr(reference, direction) @ q
            scale = np.abs(expected).max()
            assert scale > (1e-5 if direction == "vertical" else 0.0)
            np.testing.assert_allclose(rebuilt, expected, rtol=0, atol=TOLERANCE * scale)
            np.testing.assert_allclose(getattr(by_rows, direction) @ q, expected, rtol=0,
                                       atol=TOLERANCE * scale)
            # at the samples: the stored Φ times q, no interpolation
            np.testing.assert_allclose(values @ q, expected[:x_nodes.size], rtol=0,
                                       atol=TOLERANCE * scale)


def test_round_trip_and_a_result_without_rails(tmp_path, run):
    _, result = run
    back = read_result(write_result(tmp_path / "new.h5", result))
    for name in RAIL_FIELDS:
        np.testing.assert_array_equal(getattr(back, name), getattr(result, name), name)
    old = dataclasses.replace(result, **{name: np.zeros(0) for name in RAIL_FIELDS})
    assert old.rail_x.shape == (0, 0) and old.rail_lateral_mode_slopes.shape == (0, 0, 0)
    path = write_result(tmp_path / "old.h5", old)
    with h5py.File(path, "r") as h5:
        assert not [name for name in RAIL_FIELDS if name in h5] and "rail" not in h5
    back = read_result(path)
    assert back.rail_x.shape == (0, 0) and back.rail_vertical_mode_shapes.shape == (0, 0, 0)


def test_rails_of_unequal_length_are_padded_with_nan(tmp_path, run):
    _, result = run
    n_modes = result.modal_displacement.shape[1]
    rng = np.random.default_rng(1)
    tables = [ModalRailTable.from_samples(x, rng.normal(size=(x.size, 2 * n_modes)),
                                          rng.normal(size=(x.size, 2 * n_modes)))
              for x in (np.linspace(0.0, 25.0, 6), np.linspace(0.0, 25.0, 4))]
    fields = rail_mode_shapes(tables)
    assert fields["rail_x"].shape == (2, 6)
    assert np.isnan(fields["rail_x"][1, 4:]).all()
    assert np.isnan(fields["rail_lateral_mode_shapes"][1, 4:]).all()
    np.testing.assert_array_equal(fields["rail_vertical_mode_shapes"][1, :4],
                                  tables[1].evaluate(tables[1].x).vertical)
    back = read_result(write_result(tmp_path / "r.h5", dataclasses.replace(result, **fields)))
    np.testing.assert_array_equal(back.rail_vertical_mode_slopes,
                                  fields["rail_vertical_mode_slopes"])
    with pytest.raises(InputError, match="rail_vertical_mode_shapes: need shape"):
        dataclasses.replace(result, rail_vertical_mode_shapes=np.zeros((2, 6, n_modes + 1)),
                            **{k: v for k, v in fields.items()
                               if k != "rail_vertical_mode_shapes"})


def test_output_storage_keys_reach_the_run_file(tmp_path, run):
    _, result = run
    path = tmp_path / "scenario.toml"
    text = HSLM_BEAM + '\n[output]\nresult_dtype = "float32"\nresult_decimate = 3\n'
    scenario = parse_scenario(text, path)
    assert scenario.outputs.storage == ResultStorage("float32", 3)
    assert parse_scenario(HSLM_BEAM, path).outputs.storage.is_default
    write_run_outputs(tmp_path / "out", scenario, result)
    results = tmp_path / "out" / "results.h5"
    assert read_storage(results) == ResultStorage("float32", 3)
    with xr.open_dataset(results, engine="h5netcdf") as ds:
        assert ds["modal_displacement"].dtype == np.float32
        assert ds["rail_vertical_mode_shapes"].dtype == np.float64
        assert ds.attrs["storage_decimate"] == 3 and ds.attrs["storage_dtype"] == "float32"
    back = read_result(results)
    np.testing.assert_array_equal(back.time, result.time[::3])
    np.testing.assert_allclose(back.modal_displacement, result.modal_displacement[::3],
                               rtol=1e-6, atol=1e-6 * np.abs(result.modal_displacement).max())


@pytest.mark.parametrize("line, key", [
    ('result_dtype = "float16"', "[output] result_dtype"),
    ("result_dtype = 32", "[output] result_dtype"),
    ("result_decimate = 0", "[output] result_decimate"),
    ("result_decimate = 2.5", "[output] result_decimate"),
    ("result_decimate = true", "[output] result_decimate"),
    ("result_every = 2", "[output] result_every"),
])
def test_bad_storage_keys_are_one_line_naming_the_key(tmp_path, line, key):
    path = tmp_path / "bad.toml"
    with pytest.raises(InputError) as info:
        parse_scenario(f"{HSLM_BEAM}\n[output]\n{line}\n", path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(str(path)) and key in message, message
