"""`vbi run --solution-file / --render` and `vbi view`: the Exudyn solution file of a run,
read back by Exudyn's loader and replayed into one image under Xvfb; bad combinations
give one line and exit 2 before any work."""
import os
import shutil
import subprocess
import sys

import pytest
from exudyn.utilities import LoadSolutionFile
from scenario_texts import TWO_VEHICLES_ON_BEAM

from vbi_exudyn.cli import main

#: subprocesses under Xvfb (several seconds each): run with -m slow, skipped without
#: xvfb-run (tests/solvers/test_exudyn_model.py renders one frame in the default run)
XVFB = pytest.mark.skipif(shutil.which("xvfb-run") is None,
                          reason="no xvfb-run on this machine")

#: one vehicle (the cheapest Exudyn run of the beam)
EXUDYN_BEAM = TWO_VEHICLES_ON_BEAM.replace("dt = 0.002", 'dt = 0.002\nsolver = "exudyn"').replace(
    "n_vehicles = 2", "n_vehicles = 1")


def _scenario(tmp_path, text=EXUDYN_BEAM):
    path = tmp_path / "beam.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("args, message", [
    (["--solver", "condensed", "--solution-file", "s.txt"], "--solution-file: needs the exudyn"),
    (["--solution-period", "0.01"], "--solution-period: only with --solution-file"),
    (["--solution-file", "s.txt", "--solution-period", "-1"], "--solution-period: must be"),
    (["--render"], "--render: no display"),
])
def test_bad_exudyn_flags_exit_2_before_work(tmp_path, capsys, monkeypatch, args, message):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    code = main(["run", str(_scenario(tmp_path)), "--out", str(out), "--quiet", *args])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert not out.exists() and not (tmp_path / "s.txt").exists()


def test_view_without_display_exits_2(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    code = main(["view", str(_scenario(tmp_path)), str(tmp_path / "none.txt")])
    assert code == 2 and "no display" in capsys.readouterr().err


def test_view_of_a_missing_file_exits_2_before_work(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("DISPLAY", ":none")      # checked only for being set
    code = main(["view", str(_scenario(tmp_path)), str(tmp_path / "none.txt")])
    err = capsys.readouterr().err
    assert code == 2 and "none.txt: no such solution file" in err
    assert len(err.strip().splitlines()) == 1


@pytest.fixture(scope="module")
def solution_run(tmp_path_factory):
    """`vbi run --solution-file` of one vehicle on the beam with the exudyn solver."""
    tmp = tmp_path_factory.mktemp("solution")
    scenario = _scenario(tmp)
    path = tmp / "run" / "solution.txt"
    code = main(["run", str(scenario), "--out", str(tmp / "out"), "--quiet",
                 "--solution-file", str(path), "--solution-period", "0.02"])
    assert code == 0
    return scenario, path


def test_run_writes_a_solution_file_exudyn_reads(solution_run):
    _, path = solution_run
    solution = LoadSolutionFile(str(path), verbose=False)
    times = solution["data"][:, 0]
    assert times[0] == 0.0 and solution["nRows"] > 10
    assert times[1] == pytest.approx(0.02, rel=1e-9)


@pytest.mark.slow
@XVFB
def test_view_frame_under_xvfb(solution_run, tmp_path):
    """`vbi view --frame` sets the model to a row of the file and writes one image."""
    scenario, path = solution_run
    png = tmp_path / "frame.png"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    run = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", sys.executable,
                          "-m", "vbi_exudyn.cli", "view", str(scenario), str(path),
                          "--frame", str(png), "--time", "0.5"],
                         capture_output=True, text=True, timeout=240, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "t = 0.5 s" in run.stdout
    assert png.stat().st_size > 10_000


@pytest.mark.slow
@XVFB
def test_view_of_another_models_file_exits_2(solution_run, tmp_path):
    _, path = solution_run
    other = _scenario(tmp_path, EXUDYN_BEAM.replace("n_vehicles = 1", "n_vehicles = 2"))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    run = subprocess.run(["xvfb-run", "-a", sys.executable, "-m", "vbi_exudyn.cli", "view",
                          str(other), str(path), "--frame", str(tmp_path / "f.png")],
                         capture_output=True, text=True, timeout=240, env=env)
    assert run.returncode == 2, run.stderr[-2000:]
    assert "coordinate columns" in run.stderr and "Traceback" not in run.stderr


RENDER_WRAPPER = """
import sys
import exudyn as exu
calls = []
# the two waits for a person at the window (space to start, close at the end)
exu.MainSystem.WaitForUserToContinue = lambda self, *a, **k: calls.append("start")
exu.SystemContainer.WaitForRenderEngineStopFlag = lambda self, *a, **k: calls.append("end")
from vbi_exudyn.cli import main
code = main(sys.argv[1:])
print("waited:", ",".join(calls))
sys.exit(code)
"""


@pytest.mark.slow
@XVFB
def test_run_render_under_xvfb(tmp_path):
    """`vbi run --render` opens Exudyn's renderer, waits for the user at the start and the
    end (answered here), and writes the usual outputs."""
    scenario = _scenario(tmp_path)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    run = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", sys.executable,
                          "-c", RENDER_WRAPPER, "run", str(scenario), "--out",
                          str(tmp_path / "out"), "--quiet", "--render"],
                         capture_output=True, text=True, timeout=240, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "waited: start,end" in run.stdout
    assert (tmp_path / "out" / "results.h5").is_file()
