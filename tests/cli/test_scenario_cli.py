"""Scenario validation through `vbi run`: exit status 2, one line naming the key, and
nothing written to the output folder."""
import numpy as np
import pytest
from scenario_texts import TWO_VEHICLES_ON_BEAM

from vbi_exudyn import build_problem, load_scenario, parse_scenario
from vbi_exudyn.cli import main
from vbi_exudyn.results.file import read_result

GOOD = TWO_VEHICLES_ON_BEAM


def test_good_scenario_parses(tmp_path):
    path = tmp_path / "good.toml"
    path.write_text(GOOD)
    scenario = load_scenario(path)
    assert scenario.speed == pytest.approx(200 / 3.6)
    assert scenario.seed == 3 and scenario.n_vehicles == 2


@pytest.mark.parametrize("case, text, key", [
    ("unknown key", GOOD.replace("dt = 0.002", "dt = 0.002\nspeed = 3.0"), "[run] speed"),
    ("unknown table", GOOD + "\n[wind]\nmean_speed = 3.0\n", "[wind]"),
    ("negative speed", GOOD.replace("speed_kmh = 200.0", "speed_kmh = -200.0"),
     "[run] speed_kmh"),
    ("missing speed", GOOD.replace("speed_kmh = 200.0", ""), "[run] speed_kmh"),
    ("zero dt", GOOD.replace("dt = 0.002", "dt = 0.0"), "[run] dt"),
    ("negative dt", GOOD.replace("dt = 0.002", "dt = -1e-3"), "[run] dt"),
    ("unknown vehicle", GOOD.replace('"pioneer_m"', '"pioneer_z"'), "[train] vehicle"),
    ("missing parameter file", GOOD.replace('type = "simple"',
                                            'type = "arch"\nparameters = "nope.toml"'),
     "[bridge] parameters"),
    ("approach too short", GOOD.replace("dt = 0.002", "dt = 0.002\napproach_length = 40.0"),
     "[run] approach_length"),
    ("no seed", GOOD.replace("seed = 3", ""), "[irregularity] seed"),
    ("unknown spectrum", GOOD.replace('"german_low"', '"german_mid"'), "[irregularity]"),
    ("bad solver", GOOD.replace("dt = 0.002", 'dt = 0.002\nsolver = "ansys"'),
     "[run] solver"),
    ("one damping mode", GOOD.replace("n_modes = 5", "n_modes = 5\ndamping_modes = [1]"),
     "[bridge] damping_modes"),
    ("equal damping modes", GOOD.replace("n_modes = 5", "n_modes = 5\ndamping_modes = [2, 2]"),
     "[bridge] damping_modes"),
    ("damping mode beyond the basis",
     GOOD.replace("n_modes = 5", "n_modes = 5\ndamping_modes = [1, 9]"), "[bridge] damping_modes"),
    ("damping ratio 1", GOOD.replace("n_modes = 5", "n_modes = 5\ndamping_ratio = 1.0"),
     "[bridge] damping_ratio"),
])
def test_bad_scenario_exits_2_with_one_line(tmp_path, capsys, case, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert key in err and str(path) in err, err
    assert not out.exists()


@pytest.mark.parametrize("modes, ratio", [((1, 2), 0.05), ((1, 3), 0.02), ((2, 5), 0.1)])
def test_damping_keys_reach_the_modal_basis(modes, ratio):
    """[bridge] damping_modes / damping_ratio: the two named modes of the basis get the
    ratio; every higher mode gets more (Rayleigh zeta grows beyond the upper anchor)."""
    text = GOOD.replace("n_modes = 5", f"n_modes = 5\ndamping_modes = {list(modes)}\n"
                                       f"damping_ratio = {ratio}")
    problem = build_problem(parse_scenario(text))
    zeta, omega = problem.bridge.zeta, problem.bridge.omega
    np.testing.assert_allclose(zeta[[modes[0] - 1, modes[1] - 1]], ratio, rtol=1e-12)
    above = np.arange(omega.size) > modes[1] - 1
    assert np.all(zeta[above] > ratio)


def test_missing_scenario_file(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(tmp_path / "nope.toml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "nope.toml" in err and "not found" in err and err.count("\n") == 1
    assert not out.exists()


@pytest.mark.parametrize("solver", ["condensed", "exudyn"])
def test_run_writes_results_summary_and_figure(tmp_path, capsys, solver):
    import json

    from vbi_exudyn.results.file import read_result

    path = tmp_path / "good.toml"
    path.write_text(GOOD.replace("dt = 0.002", f'dt = 0.002\nsolver = "{solver}"'))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["fig3.png", "results.h5", "summary.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["seed"] == 3 and summary["solver"] == solver
    rows = {row["name"]: row for row in summary["checks"]}
    assert rows["wheel_unloading"]["limit"] == 0.6
    assert rows["derailment_factor_2m"]["processing"] == "20 Hz + 2 m"
    assert summary["contact_events"]["unloading_steps"] == 0
    result = read_result(out / "results.h5")
    assert result.scenario_text == path.read_text()
    assert result.versions["exudyn"] != "not installed"


def test_exaggerated_irregularity_reports_unloading(tmp_path, capsys):
    """FRA class 1 down to 0.5 m wavelengths at 350 km/h: wheels unload (P <= 0); the
    summary and stderr report when, on which vehicle and which wheel."""
    import json

    text = (GOOD.replace('"german_low"', '"fra_1"').replace("speed_kmh = 200.0", "speed_kmh = 350.0")
            .replace("seed = 3", "seed = 3\nmin_wavelength = 0.5")
            .replace("dt = 0.002", 'dt = 0.001\nsolver = "condensed"'))
    path = tmp_path / "harsh.toml"
    path.write_text(text)
    out = tmp_path / "out"
    # the rigid contact breaks: results kept, flagged invalid, exit status 3
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 3

    def refuse(constant):
        raise ValueError(f"non-standard JSON constant {constant}")

    # standard JSON (RFC 8259: no Infinity / NaN): Y/Q of an unloaded wheel is undefined
    summary = json.loads((out / "summary.json").read_text(), parse_constant=refuse)
    rows = {row["name"]: row for row in summary["checks"]}
    for name in ("derailment_factor", "derailment_factor_2m"):
        assert rows[name]["value"] is None
        assert rows[name]["passed"] is False and rows[name]["status"] == "FAILED"
        assert "unloaded" in rows[name]["note"]
    assert rows["rigid_contact"]["passed"] is False
    events = summary["contact_events"]
    assert events["unloading_steps"] > 0
    assert events["first_unloading"]
    assert all("wheel unloads" in line and "vehicle" in line and "t = " in line
               for line in events["first_unloading"])
    assert "rigid contact broken" in capsys.readouterr().err


def test_compare_writes_overlay_and_table(tmp_path, capsys):
    import json

    path = tmp_path / "good.toml"
    path.write_text(GOOD)
    out = tmp_path / "cmp"
    assert main(["compare", str(path), "--out", str(out), "--quiet"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "compare.json", "compare.png", "results_condensed.h5", "results_exudyn.h5"]
    # both runs are kept, and compare.json (the mark of a complete comparison) is last
    kept = {name: read_result(out / f"results_{name}.h5") for name in ("exudyn", "condensed")}
    assert all(r.solver.startswith(name) for name, r in kept.items())
    assert all(r.time.size > 1 and r.time.shape == kept["exudyn"].time.shape
               for r in kept.values())
    last = (out / "compare.json").stat().st_mtime_ns
    assert all(p.stat().st_mtime_ns <= last for p in out.iterdir())
    rows = json.loads((out / "compare.json").read_text())["rows"]
    # a coarse case (dt = 2 ms): this checks the command; solver agreement at the
    # acceptance settings is tests/paper/test_cross_validation.py
    assert len(rows) == 3 and all(r["nrmse"] < 0.05 for r in rows)
    assert "NRMSE" in capsys.readouterr().out
