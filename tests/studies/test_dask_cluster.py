"""A sweep on a real Dask cluster: a scheduler and two workers started as separate
processes on 127.0.0.1 (the ``dask scheduler`` / ``dask worker`` commands), the sweep
run by ``vbi sweep --scheduler``, one worker killed with SIGKILL while it holds a case.

Checked: the case it held is rerun on the other worker, every case is finished and
written once, and every peak and every stored history is bitwise equal to the same sweep
run locally in the test process (``run_sweep(..., workers=1)``; test_sweep.py checks a
local cluster against one process). Also: a scheduler nobody runs, one without workers
and a malformed address are one line and exit 2.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from scenario_texts import sprung_mass_on_beam

from vbi_exudyn.cli import main
from vbi_exudyn.results.dataset import VARIABLES
from vbi_exudyn.studies.sweep import load_sweep, run_sweep

#: a sprung mass over the 25 m beam: about a second per case (long enough to be killed in)
BASE = sprung_mass_on_beam(dt=0.001)
SWEEP = """[sweep]
scenario = "base.toml"
save_results = true
retries = 2

[sweep.vary]
"run.speed_kmh" = [150.0, 250.0]

[sweep.samples]
"irregularity.seed" = {count = 2, first = 1}
"""
DASK = shutil.which("dask") or str(Path(sys.executable).parent / "dask")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _wait(condition, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


@pytest.fixture
def dask_cluster(tmp_path):
    """``dask scheduler`` and two ``dask worker`` processes (no nanny: a killed worker
    stays dead) on 127.0.0.1; yields (address, client)."""
    from distributed import Client

    address = f"tcp://127.0.0.1:{_free_port()}"
    logs = tmp_path / "dask-logs"
    logs.mkdir()
    processes = [subprocess.Popen(
        [DASK, "scheduler", "--host", "127.0.0.1", "--port", address.rsplit(":", 1)[1],
         "--no-dashboard", "--dashboard-address", ":0"], stdout=subprocess.DEVNULL,
        stderr=(logs / "scheduler.log").open("w"))]
    client = None
    try:
        for i in range(2):
            processes.append(subprocess.Popen(
                [DASK, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                 "--name", f"worker-{i}"], stdout=subprocess.DEVNULL,
                stderr=(logs / f"worker-{i}.log").open("w")))
        client = Client(address, timeout=60, set_as_default=False)
        _wait(lambda: len(client.nthreads()) == 2, 90, "two workers")
        yield address, client
    finally:
        if client is not None:
            client.close()
        for process in processes:
            process.kill()
            process.wait()


def _held_case(client):
    """(worker address, case key) of a worker processing a sweep case, or None."""
    for worker, keys in client.processing().items():
        for key in keys:
            if str(key).startswith("vbi-case-"):
                return worker, str(key)
    return None


def _histories(path: Path) -> dict:
    """Every array of the result file as stored (the field datasets; the netCDF
    coordinate datasets of labels are not results)."""
    with h5py.File(path, "r") as h5:
        return {name: h5[name][()] for name in VARIABLES if name in h5}


@pytest.mark.slow  # about 20 s: three Dask processes, two sweeps
def test_a_killed_worker_loses_nothing_and_the_results_equal_a_local_run(tmp_path,
                                                                          dask_cluster):
    address, client = dask_cluster
    (tmp_path / "base.toml").write_text(BASE)
    (tmp_path / "sweep.toml").write_text(SWEEP)
    sweep = load_sweep(tmp_path / "sweep.toml")
    local = run_sweep(sweep, tmp_path / "local", workers=1)   # also fills the modal cache

    out = tmp_path / "remote"
    process = subprocess.Popen(
        [sys.executable, "-m", "vbi_exudyn.cli", "sweep", str(tmp_path / "sweep.toml"),
         "--scheduler", address, "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        held = None

        def holding():
            nonlocal held
            held = _held_case(client)
            return held is not None

        _wait(holding, 60, "a worker holding a case")
        time.sleep(0.2)   # inside the case (a worker's first case also imports the package)
        worker, key = held
        pid = client.run(os.getpid, workers=[worker])[worker]
        os.kill(pid, signal.SIGKILL)
        stdout, stderr = process.communicate(timeout=240)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0, stderr
    assert "Traceback" not in stderr

    summary = json.loads((out / "sweep.json").read_text())
    ids = [c["case_id"] for c in summary["cases"]]
    assert ids == [c.case_id for c in sweep.cases]            # every case, once
    assert all(c["status"] == "ok" for c in summary["cases"])
    killed_case = key.split("vbi-case-")[1].rsplit("-", 2)[0]
    rerun = json.loads((out / "cases" / f"{killed_case}.json").read_text())
    assert rerun["worker"].rsplit(":", 1)[1] != str(pid)     # finished by the other worker
    assert sorted(p.name for p in (out / "cases").iterdir()) == sorted(
        [f"{i}.json" for i in ids] + [f"{i}.h5" for i in ids])    # no temporaries, no extras

    for record in local.records:
        case_id = record.case.case_id
        remote = json.loads((out / "cases" / f"{case_id}.json").read_text())
        assert remote["peaks"] == record.peaks, case_id        # bitwise: == on floats
        ours = _histories(tmp_path / "local" / "cases" / f"{case_id}.h5")
        theirs = _histories(out / "cases" / f"{case_id}.h5")
        assert ours.keys() == theirs.keys()
        for name in ours:
            assert ours[name].dtype == theirs[name].dtype, (case_id, name)
            assert np.array_equal(ours[name], theirs[name], equal_nan=True), (case_id, name)


def test_a_scheduler_nobody_runs_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("vbi_exudyn.studies.cluster.CONNECT_TIMEOUT", 2.0)
    (tmp_path / "base.toml").write_text(BASE)
    (tmp_path / "sweep.toml").write_text(SWEEP)
    address = f"tcp://127.0.0.1:{_free_port()}"
    status = main(["sweep", str(tmp_path / "sweep.toml"), "--scheduler", address,
                   "--out", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1, err
    assert address in err and "no Dask scheduler answers" in err
    assert not (tmp_path / "out" / "sweep.json").exists()


@pytest.mark.parametrize("address", ["127.0.0.1:8786", "tcp://host", "tcp://host:99999",
                                     "http://host:8786"])
def test_a_malformed_scheduler_address_is_one_line_and_exit_2(tmp_path, capsys, address):
    (tmp_path / "base.toml").write_text(BASE)
    (tmp_path / "sweep.toml").write_text(SWEEP)
    status = main(["sweep", str(tmp_path / "sweep.toml"), "--scheduler", address,
                   "--out", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "--scheduler" in err, err
    assert not (tmp_path / "out").exists()


def test_a_scheduler_without_workers_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("vbi_exudyn.studies.cluster.CONNECT_TIMEOUT", 2.0)
    (tmp_path / "base.toml").write_text(BASE)
    (tmp_path / "sweep.toml").write_text(SWEEP)
    address = f"tcp://127.0.0.1:{_free_port()}"
    scheduler = subprocess.Popen(
        [DASK, "scheduler", "--host", "127.0.0.1", "--port", address.rsplit(":", 1)[1],
         "--no-dashboard", "--dashboard-address", ":0"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        from distributed import Client

        _wait(lambda: _answers(Client, address), 60, "the scheduler")
        status = main(["sweep", str(tmp_path / "sweep.toml"), "--scheduler", address,
                       "--out", str(tmp_path / "out"), "--quiet"])
    finally:
        scheduler.kill()
        scheduler.wait()
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1, err
    assert "has no worker" in err and address in err
    assert not (tmp_path / "out" / "cases").exists()


def _answers(client_class, address) -> bool:
    try:
        client_class(address, timeout=1, set_as_default=False).close()
    except (OSError, TimeoutError):
        return False
    return True
