"""Ctrl-C and SIGKILL of the real command in a subprocess (issue 13, class 6).

SIGINT goes to the whole process group (as Ctrl-C in a terminal does) once the progress
bar shows on stderr: exit 130, one line ``vbi <command>: interrupted``, no traceback, no
result file; a sweep's running case is not recorded and a resume runs it. SIGKILL leaves
no complete-looking output, and the temporary files a killed writer leaves are removed by
the next writer.

Each run is the 25 m beam with two paper vehicles at a fine time step (a few seconds of
solving, interrupted after well under one).
"""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from scenario_texts import TWO_VEHICLES_ON_BEAM

from bridge_fem.atomic import TMP_PREFIX

#: runs of a few seconds; the condensed one through its reference step (its compiled loop
#: finishes this run in a fraction of a second, before the interrupt arrives)
LONG = {solver: TWO_VEHICLES_ON_BEAM.replace("dt = 0.002", f'dt = 0.0005\nsolver = "{solver}"')
        + ("\n[solver.condensed]\ncompiled = false\n" if solver == "condensed" else "")
        for solver in ("condensed", "exudyn")}


def _start(argv: list[str], cwd: Path) -> subprocess.Popen[bytes]:
    return subprocess.Popen([sys.executable, "-m", "vbi_exudyn.cli", *argv], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, env=os.environ.copy())


def _wait_for_progress(process: subprocess.Popen[bytes], timeout: float = 60.0,
                       marker: bytes = b"step/s", delay: float = 0.3) -> bytes:
    """Read stderr until ``marker`` (a progress bar) shows, then ``delay`` seconds longer;
    returns what was read."""
    assert process.stderr is not None
    os.set_blocking(process.stderr.fileno(), False)
    seen = b""
    start = time.monotonic()
    while marker not in seen and time.monotonic() - start < timeout:
        if process.poll() is not None:
            break
        time.sleep(0.05)
        seen += process.stderr.read() or b""
    assert marker in seen, f"no progress within {timeout} s: {seen!r}"
    time.sleep(delay)
    return seen + (process.stderr.read() or b"")


def _interrupt(process: subprocess.Popen[bytes], sig: int = signal.SIGINT,
               **wait: object) -> tuple[int, str]:
    seen = _wait_for_progress(process, **wait)  # type: ignore[arg-type]
    os.killpg(process.pid, sig)
    _, err = process.communicate(timeout=60)
    return process.returncode, (seen + err).decode(errors="replace")


def _message_lines(err: str) -> list[str]:
    """stderr without the progress bars (tqdm redraws with carriage returns)."""
    parts = [re.split(r"/s\]|/case\]", p)[-1].strip()
             for line in err.splitlines() for p in line.split("\r")]
    return [p for p in parts if p]


@pytest.mark.parametrize("solver", ["condensed", "exudyn"])
def test_ctrl_c_during_a_run_exits_130_in_one_line(tmp_path, solver):
    (tmp_path / "s.toml").write_text(LONG[solver])
    out = tmp_path / "out"
    status, err = _interrupt(_start(["run", "s.toml", "--out", str(out)], tmp_path))
    assert status == 130, err
    assert "Traceback" not in err
    assert _message_lines(err) == ["vbi run: interrupted"], err
    assert not out.exists() or not list(out.iterdir())


@pytest.mark.parametrize("workers", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_ctrl_c_during_a_sweep_records_no_case(tmp_path, workers):
    _ctrl_c_during_a_sweep(tmp_path, workers)


def _ctrl_c_during_a_sweep(tmp_path, workers=1):
    """In this process, and on a local Dask cluster of two (whose workers, started with
    SIGINT ignored, neither die nor print tracebacks: the client closes them)."""
    (tmp_path / "base.toml").write_text(LONG["condensed"])
    (tmp_path / "sweep.toml").write_text(
        '[sweep]\nscenario = "base.toml"\n[sweep.vary]\n"run.speed_kmh" = [200.0, 210.0]\n')
    out = tmp_path / "out"
    process = _start(["sweep", "sweep.toml", "--out", str(out), "--workers", str(workers)],
                     tmp_path)
    # the sweep's bar shows when the cases start; a case takes seconds
    status, err = _interrupt(process, marker=b"0/2", delay=1.5)
    assert status == 130, err
    assert "Traceback" not in err and _message_lines(err)[-1] == "vbi sweep: interrupted", err
    recorded = sorted(p.name for p in (out / "cases").glob("*.json"))
    assert len(recorded) < 2 and not (out / "sweep.json").exists()
    for path in (out / "cases").glob("*.json"):  # a case finished before the interrupt
        assert json.loads(path.read_text())["status"] == "ok"


@pytest.mark.slow
def test_resume_after_ctrl_c_runs_the_interrupted_case(tmp_path, monkeypatch):
    from vbi_exudyn.cli import main

    _ctrl_c_during_a_sweep(tmp_path)
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "sweep.toml", "--out", "out", "--quiet"]) == 0
    assert len(list((tmp_path / "out" / "cases").glob("*.json"))) == 2


def test_sigkill_leaves_nothing_complete_and_the_next_writer_cleans(tmp_path):
    (tmp_path / "s.toml").write_text(LONG["condensed"])
    out = tmp_path / "out"
    process = _start(["run", "s.toml", "--out", str(out)], tmp_path)
    status, _ = _interrupt(process, signal.SIGKILL)
    assert status == -signal.SIGKILL
    assert not (out / "summary.json").exists() and not (out / "results.h5").exists()
    # what a writer killed between creating and renaming its temporary leaves behind
    import socket

    host = socket.gethostname().split(".")[0]
    out.mkdir(exist_ok=True)
    stale = out / f"{TMP_PREFIX}{host}.{process.pid}.0123456789ab.results.h5.h5"
    stale.write_bytes(b"half an HDF5 file")
    from bridge_fem.atomic import write_text_atomically

    write_text_atomically(out / "note.txt", "next writer")
    assert not stale.exists()
    assert sorted(p.name for p in out.iterdir()) == ["note.txt"]
