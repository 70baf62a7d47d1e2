"""``vbi export RESULT --csv OUT.csv``: time histories of a result file as CSV."""
import csv
import itertools
import json

import h5py
import numpy as np
import pandas as pd
import pytest
from scenario_texts import HSLM_BEAM

from vbi_exudyn import build_problem, parse_scenario, solve
from vbi_exudyn.cli import main
from vbi_exudyn.cli.export import plain_unit
from vbi_exudyn.results.dataset import VARIABLES
from vbi_exudyn.results.file import read_result, write_result

#: HSLM-A1 over the 25 m beam (condensed solver) with a quarter-span point giving a
#: rotation, and a midspan member output: points in m and rad, members in N and N m
SCENARIO = HSLM_BEAM + """
[[output.point]]
name = "quarter"
x = 6.25
dofs = ["uz", "ry"]

[[output.member]]
name = "girder_mid"
group = "girder"
x = 12.5
"""
POINTS = ("midspan_uz", "midspan_uy", "quarter_uz", "quarter_ry")
MEMBERS = ("girder_mid_My", "girder_mid_Vz")


@pytest.fixture(scope="module")
def result_file(tmp_path_factory):
    """A result file of a short run (about 1500 steps, 50 moving axle loads)."""
    folder = tmp_path_factory.mktemp("export")
    result = solve(build_problem(parse_scenario(SCENARIO, folder / "hslm.toml")), "condensed")
    assert result.bridge_point_names == POINTS and result.member_force_names == MEMBERS
    return write_result(folder / "results.h5", result)


@pytest.fixture(scope="module")
def result(result_file):
    return read_result(result_file)


def _read_csv(path):
    """(comment lines, header, data rows as floats) of an exported file."""
    lines = path.read_text(encoding="utf-8").splitlines()
    comments = [line for line in lines if line.startswith("#")]
    rows = list(csv.reader(line for line in lines if not line.startswith("#")))
    assert lines[:len(comments)] == comments  # the comments come first
    data = np.array([[float(cell) for cell in row] for row in rows[1:]])
    return comments, rows[0], data


def test_default_export_has_every_point_and_member_with_units(result_file, result, tmp_path,
                                                              capsys):
    """Without --vars: time, every point's displacement and acceleration, every member
    force; the units in the header; the values read back bit for bit."""
    out = tmp_path / "sub" / "histories.csv"          # the folder is created
    assert main(["export", str(result_file), "--csv", str(out)]) == 0
    assert str(out) in capsys.readouterr().out
    comments, header, data = _read_csv(out)
    assert header == (["time [s]"]
                      + ["midspan_uz displacement [m]", "midspan_uy displacement [m]",
                         "quarter_uz displacement [m]", "quarter_ry displacement [rad]"]
                      + ["midspan_uz acceleration [m/s2]", "midspan_uy acceleration [m/s2]",
                         "quarter_uz acceleration [m/s2]", "quarter_ry acceleration [rad/s2]"]
                      + ["girder_mid_My [N m]", "girder_mid_Vz [N]"])
    expected = np.column_stack([result.time, result.bridge_displacement,
                                result.bridge_acceleration, result.member_force])
    assert data.shape == expected.shape == (result.time.size, 11)
    np.testing.assert_array_equal(data, expected)   # repr round trip: exact
    assert np.abs(result.member_force).max() > 0 and np.abs(result.bridge_displacement).max() > 0
    text = "\n".join(comments)
    assert "# solver: condensed" in text and "# speed_kmh: 300.0" in text
    assert "# train: HSLM-A1" in text and str(result_file) in text
    frame = pd.read_csv(out, comment="#")
    assert list(frame.columns) == header
    np.testing.assert_allclose(frame.to_numpy(), expected, rtol=1e-12, atol=0)


def test_every_keeps_every_nth_step(result_file, result, tmp_path):
    """--every 7: the stored steps 0, 7, 14, ... (the last one only on the stride)."""
    out = tmp_path / "every.csv"
    assert main(["export", str(result_file), "--csv", str(out), "--every", "7"]) == 0
    comments, header, data = _read_csv(out)
    assert data.shape[0] == len(range(0, result.time.size, 7))
    np.testing.assert_array_equal(data[:, 0], result.time[::7])
    np.testing.assert_array_equal(data[:, 1:5], result.bridge_displacement[::7])
    np.testing.assert_array_equal(data[:, -2:], result.member_force[::7])
    assert any("every 7th stored time step" in line for line in comments)


def test_vars_gives_one_column_per_label_combination(result_file, result, tmp_path):
    """A 3-D field (time, vehicle, axle, side) becomes vehicle x axle x side columns, the
    last dimension fastest, named by their labels; other fields follow in --vars order."""
    out = tmp_path / "wheels.csv"
    assert main(["export", str(result_file), "--csv", str(out), "--vars",
                 "wheel_normal_force", "contact_x", "on_bridge", "--every", "3"]) == 0
    _, header, data = _read_csv(out)
    n_t, n_v, n_a, _ = result.wheel_normal_force.shape
    assert (n_v, n_a) == (50, 1)
    combos = list(itertools.product(range(n_v), range(n_a), range(2)))
    names = [f"wheel_normal_force[vehicle={v + 1},axle={a + 1},side={('left', 'right')[s]}] [N]"
             for v, a, s in combos]
    names += [f"contact_x[vehicle={v + 1},axle={a + 1}] [m]"
              for v, a in itertools.product(range(n_v), range(n_a))]
    names += [f"on_bridge[vehicle={v + 1},axle={a + 1}] [1]"
              for v, a in itertools.product(range(n_v), range(n_a))]
    assert header == ["time [s]", *names]
    assert header[2] == "wheel_normal_force[vehicle=1,axle=1,side=right] [N]"
    np.testing.assert_array_equal(data[:, 0], result.time[::3])
    wheel = data[:, 1:1 + len(combos)]
    for k, (v, a, s) in enumerate(combos):
        np.testing.assert_array_equal(wheel[:, k], result.wheel_normal_force[::3, v, a, s])
    n_c = n_v * n_a
    np.testing.assert_array_equal(data[:, 1 + len(combos):1 + len(combos) + n_c],
                                  result.contact_x[::3].reshape(-1, n_c))
    on = data[:, 1 + len(combos) + n_c:]
    np.testing.assert_array_equal(on, result.on_bridge[::3].reshape(-1, n_c).astype(float))
    assert set(np.unique(on)) == {0.0, 1.0}


def test_vars_units_of_other_fields(result_file, result, tmp_path):
    """Units of CF strings in the header's notation; a 4-D field; time not repeated."""
    out = tmp_path / "other.csv"
    assert main(["export", str(result_file), "--csv", str(out), "--vars", "time",
                 "modal_velocity", "carbody_acceleration", "constraint_drift"]) == 0
    _, header, data = _read_csv(out)
    assert header[:4] == ["time [s]", "modal_velocity[mode=1] [kg0.5 m/s]",
                          "modal_velocity[mode=2] [kg0.5 m/s]",
                          "modal_velocity[mode=3] [kg0.5 m/s]"]
    assert header[4] == "carbody_acceleration[vehicle=1,carbody_point=centre,direction=y] [m/s2]"
    assert header[5] == "carbody_acceleration[vehicle=1,carbody_point=centre,direction=z] [m/s2]"
    assert header[-1] == "constraint_drift [m]"
    assert len(header) == 1 + 3 + 50 * 3 * 2 + 1
    np.testing.assert_array_equal(data[:, 1:4], result.modal_velocity)
    np.testing.assert_array_equal(data[:, 4:-1], result.carbody_acceleration.reshape(-1, 300))
    np.testing.assert_array_equal(data[:, -1], result.constraint_drift)


def test_points_and_members_restrict_the_columns(result_file, result, tmp_path):
    """--points / --members keep those, in the order given."""
    out = tmp_path / "some.csv"
    assert main(["export", str(result_file), "--csv", str(out), "--points", "quarter_ry",
                 "midspan_uz", "--members", "girder_mid_Vz", "--vars",
                 "bridge_acceleration", "member_force"]) == 0
    _, header, data = _read_csv(out)
    assert header == ["time [s]", "quarter_ry acceleration [rad/s2]",
                      "midspan_uz acceleration [m/s2]", "girder_mid_Vz [N]"]
    np.testing.assert_array_equal(data[:, 1], result.bridge_acceleration[:, 3])
    np.testing.assert_array_equal(data[:, 2], result.bridge_acceleration[:, 0])
    np.testing.assert_array_equal(data[:, 3], result.member_force[:, 1])


def test_a_first_format_file_exports_too(result, tmp_path, capsys):
    """A file of the first result format (plain HDF5 datasets, no member forces): its
    points export; asking for members says it has none."""
    old = tmp_path / "old.h5"
    with h5py.File(old, "w") as h5:
        for name in VARIABLES:
            if name not in ("member_force", "point_mode_shapes"):
                h5[name] = np.asarray(getattr(result, name))
        h5.attrs.update({"format": "vbi-exudyn result 1", "solver": result.solver,
                         "scenario_text": result.scenario_text, "seed": "null",
                         "versions": "{}", "wall_time": 0.0,
                         "bridge_point_names": json.dumps(list(POINTS))})
    out = tmp_path / "old.csv"
    assert main(["export", str(old), "--csv", str(out), "--every", "5"]) == 0
    _, header, data = _read_csv(out)
    assert len(header) == 1 + 2 * len(POINTS) and header[-1].startswith("quarter_ry accel")
    np.testing.assert_array_equal(data[:, 1:], np.column_stack(
        [result.bridge_displacement, result.bridge_acceleration])[::5])
    capsys.readouterr()
    assert main(["export", str(old), "--csv", str(out), "--members", "girder_mid_My"]) == 2
    assert "--members girder_mid_My" in capsys.readouterr().err


@pytest.mark.parametrize("cf, plain", [("s", "s"), ("m s-2", "m/s2"), ("kg0.5 m s-1", "kg0.5 m/s"),
                                       ("N m", "N m"), ("1", "1"), ("s-1", "1/s")])
def test_plain_unit(cf, plain):
    assert plain_unit(cf) == plain


#: (extra arguments, what the one line must contain); RESULT, OUT stand for the paths
BAD = [
    (["missing.h5", "--csv", "OUT"], ["RESULT", "missing.h5", "no such result file"]),
    (["junk.h5", "--csv", "OUT"], ["RESULT", "junk.h5", "not a readable result file"]),
    (["RESULT", "--csv", "OUT", "--vars", "nope"], ["--vars nope", "wheel_normal_force"]),
    (["RESULT", "--csv", "OUT", "--vars", "static_wheel_load"], ["--vars static_wheel_load"]),
    (["RESULT", "--csv", "OUT", "--vars", "vehicle_displacement"],
     ["--vars vehicle_displacement", "no values"]),
    (["RESULT", "--csv", "OUT", "--points", "nope"], ["--points nope", "quarter_ry"]),
    (["RESULT", "--csv", "OUT", "--members", "nope"], ["--members nope", "girder_mid_My"]),
    (["RESULT", "--csv", "OUT", "--vars", "contact_x", "--points", "midspan_uz"],
     ["--points", "bridge_displacement"]),
    (["RESULT", "--csv", "OUT", "--vars", "contact_x", "--members", "girder_mid_My"],
     ["--members", "member_force"]),
    (["RESULT", "--csv", "OUT", "--every", "0"], ["--every", "0"]),
    (["RESULT", "--csv", "OUT", "--every", "-2"], ["--every", "-2"]),
    (["RESULT", "--csv", "OUT", "--every", "two"], ["--every", "'two'"]),
    (["RESULT", "--csv", "a_folder"], ["--csv", "a_folder", "is a folder"]),
    (["RESULT", "--csv", "a_file/out.csv"], ["--csv", "a_file", "not a folder"]),
    (["RESULT", "--csv", "RESULT"], ["--csv", "the result file itself"]),
]


@pytest.mark.parametrize("argv, needles", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_is_one_line_exit_2_nothing_written(result_file, tmp_path, monkeypatch,
                                                      capsys, argv, needles):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "junk.h5").write_text("not HDF5")
    (tmp_path / "a_folder").mkdir()
    (tmp_path / "a_file").write_text("")
    before = sorted(p.name for p in tmp_path.rglob("*"))
    mtime = result_file.stat().st_mtime_ns
    args = [str(result_file) if a == "RESULT" else "out.csv" if a == "OUT" else a
            for a in argv]
    assert main(["export", *args]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and captured.err.startswith("vbi export: error: ")
    for needle in needles:
        assert needle in captured.err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before     # nothing written
    assert result_file.stat().st_mtime_ns == mtime
    assert not [p for p in result_file.parent.iterdir() if p.suffix == ".csv"]
