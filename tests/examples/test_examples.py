"""The example scripts of ``scenarios/examples``: each runs with ``--quick`` into a
temporary folder (a subprocess, as a user runs it), exits 0, writes its files and prints
its results; every script there is covered here and stays short (<= 60 lines)."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES_DIR = Path(__file__).resolve().parents[2] / "scenarios" / "examples"
#: the longest example a user should have to read [lines, docstring included]
MAX_LINES = 60
#: script -> (files it writes into OUT_DIR, regular expressions its stdout matches)
EXAMPLES = {
    "arch_custom_train.py": (
        ("results.h5", "summary.json", "fig3.png"),
        (r"^deflection_midspan_uz\s+\S+\s+0\.175 m\s+ok", r"^wheel_unloading\s",
         r"^wrote .*results\.h5, fig3\.png, summary\.json$")),
    "hslm_on_my_beam.py": (
        ("my_beam.toml", "scenario.toml", "results.h5"),
        (r"^peak midspan deflection: (?P<deflection>[\d.]+) mm$",
         r"^peak midspan deck acceleration: (?P<acceleration>[\d.]+) m/s2$",
         r"^peak midspan bending moment My: (?P<moment>[\d.]+) kN m$")),
    "compare_solvers.py": (
        ("exudyn.h5", "condensed.h5"),
        (r"^quantity\s+peak condensed\s+peak exudyn",
         r"^midspan deflection \(midspan_uz\): peak [\d.]+ mm \(exudyn\), largest "
         r"difference \S+ mm \((?P<percent>[\d.]+)% of the peak\)$")),
    "exudyn_model.py": (
        ("solution.txt",),
        (r"^vehicle 1 car body: x from (?P<x0>-?[\d.]+) m to (?P<x1>-?[\d.]+) m in ",
         r"^peak midspan deflection: [\d.]+ mm$", r"^wrote .*solution\.txt$")),
    "speed_study.py": (
        ("speed_study.csv",),
        (r"^\s+speed_kmh\s+deflection_mm\s+deck_acceleration_m_s2\s+wheel_unloading$",
         r"^\s+250\s", r"^\s+300\s", r"^wrote .*speed_study\.csv$")),
}


def _run(script: str, out_dir: Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, MPLBACKEND="Agg")  # the modal cache: conftest's VBI_CACHE_DIR
    return subprocess.run([sys.executable, str(EXAMPLES_DIR / script), str(out_dir), "--quick"],
                          cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


#: the examples on the arch (several seconds each even with --quick) run with -m slow
ARCH_EXAMPLES = ("arch_custom_train.py", "compare_solvers.py", "speed_study.py")


@pytest.mark.parametrize("script", [
    pytest.param(s, marks=pytest.mark.slow) if s in ARCH_EXAMPLES else s
    for s in sorted(EXAMPLES)])
def test_example_runs_quick(script, tmp_path):
    out_dir = tmp_path / "out"
    run = _run(script, out_dir, tmp_path)
    assert run.returncode == 0, run.stderr[-3000:]
    files, patterns = EXAMPLES[script]
    for name in files:
        assert (out_dir / name).is_file() and (out_dir / name).stat().st_size > 0, name
    found = {}
    for pattern in patterns:
        match = re.search(pattern, run.stdout, re.MULTILINE)
        assert match, f"{script}: no line matches {pattern!r} in\n{run.stdout[-3000:]}"
        found.update(match.groupdict())
    if script == "arch_custom_train.py":
        summary = json.loads((out_dir / "summary.json").read_text())  # write_run_outputs
        assert summary["scenario"] is None and summary["solver"] == "condensed"
        assert "midspan_uz" in summary["outputs"]["points"]
        assert {row["name"] for row in summary["checks"]} >= {"wheel_unloading",
                                                              "deflection_midspan_uz"}
    if script == "hslm_on_my_beam.py":
        assert all(float(value) > 0 for value in found.values()), found
    if script == "compare_solvers.py":
        assert float(found["percent"]) < 1.0  # the solvers agree on the deflection
    if script == "exudyn_model.py":   # the car body crossed the 25 m beam
        assert float(found["x0"]) < 0.0 < 25.0 < float(found["x1"]), found
    if script == "speed_study.py":
        lines = (out_dir / "speed_study.csv").read_text().splitlines()
        assert lines[0].split(",")[0] == "speed_kmh" and len(lines) == 3
    # nothing written outside OUT_DIR (the working folder holds only it)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_every_example_is_covered_and_short():
    scripts = sorted(p.name for p in EXAMPLES_DIR.glob("*.py"))
    assert scripts == sorted(EXAMPLES)
    for name in scripts:
        n_lines = len((EXAMPLES_DIR / name).read_text(encoding="utf-8").splitlines())
        assert n_lines <= MAX_LINES, f"{name}: {n_lines} lines, more than {MAX_LINES}"
