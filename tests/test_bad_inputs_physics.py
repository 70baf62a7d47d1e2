"""Bad physical inputs (issue 13, classes 3, 4, 8, 9): one line per input in a table — the
change to a fast scenario (or sweep, or CLI arguments), the expected exit status, the words
the one-line message must contain — each checked by the shared harness (exit status, no
traceback, one line naming the file and the key, nothing in the output folder).

Class 3: sizes that exhaust memory or never finish (vbi_exudyn._util.budget, the bounds of
         bridge_fem.modal.MAX_MODES and the sweep case bound).
Class 4: time steps that cannot resolve the bridge or the irregularity (the accuracy rules
         of vbi_exudyn.problem); divergence: tests/solvers/test_divergence.py.
Class 8: inputs silently reinterpreted (sweep keys twice, vehicle files, n_vehicles with
         other kinds, wind bounds, vehicle parameter ranges).
Class 9: misleading messages (speed, modes_cutoff_hz, folders, the run length).

Every row is refused before any time integration (the 25 m beam's modes come from the
on-disk cache after the first row).
"""
from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import pytest
from bad_input_harness import assert_clean_failure, run_vbi
from scenario_texts import TWO_VEHICLES_ON_BEAM

from vbi_exudyn.studies.schema import scenario_toml
from vbi_exudyn.vehicles.library import library_vehicle_path

GOOD = TWO_VEHICLES_ON_BEAM.replace("dt = 0.002", 'dt = 0.002\nsolver = "condensed"')
DROP = object()  # a value that removes the key


def _scenario(changes: dict[str, Any]) -> str:
    """GOOD with ``{"table.key": value}`` set (``DROP``: removed)."""
    data = tomllib.loads(GOOD)
    for key, value in changes.items():
        table, _, name = key.partition(".")
        target = data.setdefault(table, {})
        if value is DROP:
            target.pop(name, None)
        else:
            target[name] = value
    return scenario_toml(data)


def _vehicle_file(folder: Path, name: str, **changes: Any) -> Path:
    """A copy of the library's pioneer_m (or sprung_mass_1dof) with ``changes``."""
    source = library_vehicle_path(name)
    data = tomllib.loads(source.read_text())
    data.update(changes)
    path = folder / f"{name}_edited.toml"
    path.write_text(scenario_toml(data))
    return path


_WIND = {"wind.mean_speed": 20.0, "wind.seed": 1}

#: (id, changes to GOOD, expected exit status, words of the message)
SCENARIO_ROWS: list[tuple[str, dict[str, Any], int, tuple[str, ...]]] = [
    # class 3: sizes
    ("dt_1e-9", {"run.dt": 1e-9}, 2, ("[run] dt", "time steps", "bound")),
    ("approach_length_1e9", {"run.approach_length": 1e9}, 2,
     ("[run] approach_length", "time steps")),
    ("tail_1e7", {"run.tail": 1e7}, 2, ("[run] tail", "time steps")),
    ("speed_1e-300", {"run.speed_kmh": 1e-300}, 2, ("[run] speed_kmh", "time steps")),
    ("min_wavelength_1e-6", {"irregularity.min_wavelength": 1e-6}, 2,
     ("[irregularity] min_wavelength", "irregularity table", "GiB")),
    ("n_vehicles_100000", {"train.n_vehicles": 100000}, 2,
     ("[train] n_vehicles", "bound 100")),
    ("n_modes_1e6", {"bridge.n_modes": 1000000}, 2, ("[bridge] n_modes", "bound 2000")),
    ("n_modes_beyond_dofs", {"bridge.n_modes": 500}, 2, ("[bridge] n_modes", "free DOFs")),
    ("static_correction_1e9", {"bridge.static_correction": 10**9}, 2,
     ("[bridge] static_correction", "1000000000 vectors", "time histories", "GiB")),
    ("modes_cutoff_1e6", {"bridge.n_modes": DROP, "bridge.modes_cutoff_hz": 1e6}, 2,
     ("[bridge] modes_cutoff_hz", "Nyquist")),
    # class 4: accuracy
    ("dt_0.05_irregularity", {"run.dt": 0.05}, 2,
     ("[run] dt", "samples per shortest irregularity wavelength", "0.36")),
    ("dt_0.2_lowest_mode", {"run.dt": 0.2, "irregularity.spectrum": "none"}, 2,
     ("[run] dt", "lowest bridge mode", "4.778 Hz")),
    ("min_wavelength_0.05", {"irregularity.min_wavelength": 0.05}, 2,
     ("[run] dt", "wavelength", "aliasing")),
    ("speed_900_kmh_coarse", {"run.speed_kmh": 900.0, "run.dt": 0.01}, 2,
     ("[run] dt", "wavelength")),
    # class 8: silently reinterpreted
    ("n_vehicles_sprung_mass", {"train.kind": "sprung_mass", "train.vehicle": DROP,
                                "train.n_vehicles": 2}, 2,
     ("[train] n_vehicles", "only with kind = 'paper'")),
    ("n_vehicles_hslm", {"train.kind": "hslm", "train.vehicle": DROP,
                         "train.n_vehicles": 3}, 2, ("[train] n_vehicles", "only with kind")),
    ("vehicle_with_hslm", {"train.kind": "hslm", "train.n_vehicles": DROP}, 2,
     ("[train] vehicle", "only with kind")),
    ("wind_1e6", {**_WIND, "wind.mean_speed": 1e6}, 2, ("[wind] mean_speed", "100 m/s")),
    ("wind_150", {**_WIND, "wind.mean_speed": 150.0}, 2, ("[wind] mean_speed", "100 m/s")),
    ("wind_dt_100", {**_WIND, "wind.dt": 100.0}, 2, ("[wind] dt", "a tenth of the")),
    ("vehicle_missing_file", {"train.vehicle": "nowhere/v.toml"}, 2,
     ("[train] vehicle", "file not found", "nowhere")),
    # class 9: messages
    ("speed_1e308", {"run.speed_kmh": 1e308}, 2, ("[run] speed_kmh", "1000 km/h")),
    ("speed_2000", {"run.speed_kmh": 2000.0}, 2, ("[run] speed_kmh", "rail speed record")),
    ("modes_cutoff_0.5", {"bridge.n_modes": DROP, "bridge.modes_cutoff_hz": 0.5}, 2,
     ("[bridge] modes_cutoff_hz", "no mode")),
    ("modes_cutoff_5", {"bridge.n_modes": DROP, "bridge.modes_cutoff_hz": 5.0}, 2,
     ("[bridge] modes_cutoff_hz", "damping_modes needs mode 2")),
    ("csv_is_folder", {"irregularity.spectrum": "csv", "irregularity.seed": DROP,
                       "irregularity.file": "."}, 2,
     ("[irregularity] file", "is a folder")),
    ("parameters_is_folder", {"bridge.type": "arch", "bridge.parameters": "."}, 2,
     ("[bridge] parameters", "is a folder")),
    ("dt_coarse_quotes_run", {"run.dt": 0.5, "irregularity.spectrum": "none",
                              "run.approach_length": 200.0}, 2, ("[run] dt", "too coarse", "run-in")),
]


@pytest.mark.parametrize("changes, status, words",
                         [row[1:] for row in SCENARIO_ROWS],
                         ids=[row[0] for row in SCENARIO_ROWS])
def test_bad_scenario_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                 changes: dict[str, Any], status: int,
                                 words: tuple[str, ...]) -> None:
    scenario = tmp_path / "s.toml"
    scenario.write_text(_scenario(changes))
    out = tmp_path / "out"
    code, err = run_vbi(["run", scenario, "--out", out, "--quiet"], capsys)
    assert_clean_failure(code, err, status, ("s.toml",) + words, out)


#: (id, vehicle library file, changes to it, kind, words)
VEHICLE_ROWS = [
    ("k_1e300", "pioneer_m", {"k_primary_z": 1e300}, "paper",
     ("k_primary_z", "physical range", "N/m")),
    ("mass_1e9", "pioneer_m", {"m_carbody": 1e9}, "paper", ("m_carbody", "physical range")),
    ("length_1e4", "pioneer_m", {"length": 1e4}, "paper", ("length", "physical range")),
    ("sprung_stiffness_1e300", "sprung_mass_1dof", {"stiffness": 1e300}, "sprung_mass",
     ("stiffness", "physical range")),
]


@pytest.mark.parametrize("name, changes, kind, words", [row[1:] for row in VEHICLE_ROWS],
                         ids=[row[0] for row in VEHICLE_ROWS])
def test_vehicle_file_beside_the_scenario(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                          monkeypatch: pytest.MonkeyPatch, name: str,
                                          changes: dict[str, Any], kind: str,
                                          words: tuple[str, ...]) -> None:
    """``train.vehicle = "v.toml"`` resolves against the scenario's folder (not the working
    directory), and a parameter outside its physical range is refused."""
    folder = tmp_path / "case"
    folder.mkdir()
    vehicle = _vehicle_file(folder, name, **changes)
    scenario = folder / "s.toml"
    extra = {"train.n_vehicles": DROP} if kind != "paper" else {}
    scenario.write_text(_scenario({"train.kind": kind, "train.vehicle": vehicle.name, **extra}))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    out = tmp_path / "out"
    code, err = run_vbi(["run", scenario, "--out", out, "--quiet"], capsys)
    assert_clean_failure(code, err, 2, (vehicle.name,) + words, out)


#: (id, sweep [sweep.vary] / [sweep.set] text, words)
SWEEP_ROWS = [
    ("quoted_and_dotted", '[sweep.vary]\n"run.speed_kmh" = [100.0, 150.0]\n'
     "run.speed_kmh = [200.0]\n", ('"run.speed_kmh"', "given twice")),
    ("quoted_and_dotted_set", '[sweep.vary]\n"irregularity.seed" = [1, 2]\n[sweep.set]\n'
     '"run.dt" = 0.001\nrun.dt = 0.002\n', ('"run.dt"', "given twice")),
    ("four_million_cases", '[sweep.vary]\n"irregularity.seed" = {start = 0, stop = 1999, '
     'step = 1}\n"run.speed_kmh" = {start = 100.0, stop = 299.9, step = 0.1}\n',
     ("[sweep.vary]", "4000000 cases", "bound 10000", "run.speed_kmh")),
    ("case_speed_too_high", '[sweep.vary]\n"run.speed_kmh" = [200.0, 5000.0]\n',
     ("case 001", "[run] speed_kmh", "1000 km/h")),
    # every case's size is checked before the first case runs (studies.build.check_problem_size)
    ("case_too_many_steps", '[sweep.vary]\n"run.dt" = [0.002, 1e-9]\n',
     ("case 001", "[run] dt", "time steps")),
]


@pytest.mark.parametrize("vary, words", [row[1:] for row in SWEEP_ROWS],
                         ids=[row[0] for row in SWEEP_ROWS])
def test_bad_sweep_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str], vary: str,
                              words: tuple[str, ...]) -> None:
    (tmp_path / "base.toml").write_text(GOOD)
    sweep = tmp_path / "sw.toml"
    sweep.write_text('[sweep]\nscenario = "base.toml"\n' + vary)
    out = tmp_path / "out"
    code, err = run_vbi(["sweep", sweep, "--out", out], capsys)
    assert_clean_failure(code, err, 2, ("sw.toml",) + words, out)


#: (id, vbi modal arguments, words)
MODAL_ROWS = [
    ("modes_20000_beam", ["--bridge", "simple", "--modes", "20000"],
     ("--modes", "n_modes", "free DOFs")),
    ("modes_5000_arch", ["--bridge", "arch", "--modes", "5000"], ("n_modes", "bound")),
]


@pytest.mark.parametrize("argv, words", [row[1:] for row in MODAL_ROWS],
                         ids=[row[0] for row in MODAL_ROWS])
def test_modal_mode_count_is_bounded(capsys: pytest.CaptureFixture[str], argv: list[str],
                                     words: tuple[str, ...]) -> None:
    code, err = run_vbi(["modal", *argv], capsys)
    assert_clean_failure(code, err, 2, words)


def test_sweep_file_keys_resolve_the_vehicle_file(tmp_path: Path) -> None:
    """A vehicle file named by the base scenario becomes an absolute path in the case
    texts (each case runs from anywhere); a library name stays a name."""
    from vbi_exudyn.studies.sweep_spec import parse_sweep

    vehicle = _vehicle_file(tmp_path, "pioneer_m")
    (tmp_path / "base.toml").write_text(_scenario({"train.vehicle": vehicle.name}))
    sweep = parse_sweep('[sweep]\nscenario = "base.toml"\n[sweep.vary]\n'
                        '"irregularity.seed" = [1, 2]\n', tmp_path / "sw.toml")
    texts = [tomllib.loads(case.scenario_text) for case in sweep.cases]
    assert all(Path(t["train"]["vehicle"]) == vehicle.resolve() for t in texts)
    (tmp_path / "lib.toml").write_text(GOOD)
    sweep = parse_sweep('[sweep]\nscenario = "lib.toml"\n[sweep.vary]\n'
                        '"irregularity.seed" = [1, 2]\n', tmp_path / "sw.toml")
    assert tomllib.loads(sweep.cases[0].scenario_text)["train"]["vehicle"] == "pioneer_m"


def test_coarse_highest_mode_warns_with_the_numbers(tmp_path: Path) -> None:
    """dt above 1/(10 f_max) of the highest mode warns (period error), with the numbers."""
    from vbi_exudyn.studies.build import build_problem
    from vbi_exudyn.studies.schema import parse_scenario

    scenario = parse_scenario(_scenario({"run.dt": 0.01, "irregularity.spectrum": "none"}),
                              tmp_path / "s.toml")
    with pytest.warns(UserWarning, match=r"dt: 0.01 s gives 5.23 steps per period of the "
                                         r"highest mode .*19.11 Hz"):
        build_problem(scenario)


def test_static_correction_beyond_the_rank_warns_with_the_count(tmp_path: Path) -> None:
    """More static-correction vectors than the rail loads' residual flexibility has
    (bridge_fem.ritz keeps the rank) warns with the number actually added."""
    from vbi_exudyn.studies.build import build_problem
    from vbi_exudyn.studies.schema import parse_scenario

    scenario = parse_scenario(_scenario({"bridge.static_correction": 100000}),
                              tmp_path / "s.toml")
    with pytest.warns(UserWarning, match=r"\[bridge\] static_correction: 100000 vectors "
                                         r"asked, .* rank (\d+): \1 added") as caught:
        problem = build_problem(scenario)
    added = problem.bridge.truncation.static_correction
    assert 0 < added < 100000
    assert str(added) in str([w.message for w in caught])
