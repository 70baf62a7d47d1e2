"""Record (or check) the reference of the redesign: the paper's Fig. 3 runs, both solvers.

Usage::

    python tests/data/make_redesign_reference.py record OUT_DIR   # run, keep results.h5,
                                                                  # write redesign_reference.json
    python tests/data/make_redesign_reference.py run OUT_DIR      # only run (later code)
    python tests/data/make_redesign_reference.py check OLD_DIR NEW_DIR  # every array, rel. diff

``record`` runs ``vbi run`` on ``scenarios/paper_fig3_single.toml`` and
``paper_fig3_ten.toml`` with ``--solver exudyn`` and ``--solver condensed``, keeps each
run's folder under OUT_DIR (results are generated files: never committed) and writes, next
to this script, the small summary committed with it: per run and per array of results.h5
its shape, sum, largest magnitude and SHA-256 of the bytes, and the peaks of the run
(``"indices"``, :func:`_indices`: ``bridge_<point>_displacement`` / ``_acceleration``
under the result's point names, e.g. ``bridge_midspan_uz_displacement``; the arch's
deck-centre point was called ``midspan_centre_uz`` when the file was first recorded, and
its keys were renamed, values unchanged).
``check`` compares every array of two such folders and prints the largest relative
difference max|a - b| / max|b| per array (exit 1 above 1e-12); the constraint drift, a
round-off quantity (~1e-16 m), is compared in absolute terms [m].
"""
from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
RUNS = [(scenario, solver) for scenario in ("paper_fig3_single", "paper_fig3_ten")
        for solver in ("exudyn", "condensed")]
TOLERANCE = 1e-12
#: provenance and timing fields that differ between any two runs
VOLATILE = ("wall_time", "versions", "scenario_text", "diagnostics")


def _arrays(path: Path) -> dict[str, np.ndarray]:
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "fiub":
                if not any(v in name for v in VOLATILE):
                    out[name] = np.asarray(obj[()])
        f.visititems(visit)
    return out


def _indices(summary: dict) -> dict:
    """The reference's ``"indices"`` from a run's summary.json: each bridge point's peak
    displacement and acceleration as ``bridge_<point>_<displacement|acceleration>`` ->
    ``{"peak", "unit"}`` (from ``"outputs"``; the point names are the result's, e.g.
    ``midspan_uz``), and each check row ``<name>`` -> ``{"peak", "limit", "ok", "unit"}``
    (from ``"checks"``; ``peak`` is the row's value, ``ok`` its ``passed``)."""
    out = {f"bridge_{name}_{kind}": {"peak": peaks[kind]["abs_max"], "unit": peaks[kind]["unit"]}
           for name, peaks in summary["outputs"]["points"].items()
           for kind in ("displacement", "acceleration")}
    for row in summary["checks"]:
        out.setdefault(row["name"], {"peak": row["value"], "limit": row["limit"],
                                     "ok": row["passed"], "unit": row["unit"]})
    return out


def run(out_dir: Path) -> None:
    for scenario, solver in RUNS:
        subprocess.run([sys.executable, "-m", "vbi_exudyn.cli", "run",
                        str(ROOT / "scenarios" / f"{scenario}.toml"), "--solver", solver,
                        "--out", str(out_dir / f"{scenario}_{solver}"), "--quiet"], check=True)


def record(out_dir: Path) -> None:
    summary = {}
    for scenario, solver in RUNS:
        run_dir = out_dir / f"{scenario}_{solver}"
        subprocess.run([sys.executable, "-m", "vbi_exudyn.cli", "run", str(ROOT / "scenarios" / f"{scenario}.toml"),
                        "--solver", solver, "--out", str(run_dir), "--quiet"], check=True)
        arrays = {name: {"shape": list(a.shape), "sum": float(np.sum(a, dtype=float)),
                         "max_abs": float(np.max(np.abs(a))) if a.size else 0.0,
                         "sha256": hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()}
                  for name, a in _arrays(run_dir / "results.h5").items()}
        indices = _indices(json.loads((run_dir / "summary.json").read_text()))
        summary[f"{scenario}/{solver}"] = {"arrays": arrays, "indices": indices}
    (Path(__file__).parent / "redesign_reference.json").write_text(
        json.dumps(summary, indent=1, sort_keys=True) + "\n")


def check(old_dir: Path, new_dir: Path) -> int:
    worst = 0.0
    for scenario, solver in RUNS:
        run = f"{scenario}_{solver}"
        old, new = (_arrays(d / run / "results.h5") for d in (old_dir, new_dir))
        if set(old) - set(new):
            print(f"{run}: arrays missing in the new run: {sorted(set(old) - set(new))}")
            worst = np.inf
        for name in sorted(set(old) & set(new)):
            a, b = new[name].astype(float), old[name].astype(float)
            if a.shape != b.shape:
                print(f"{run}/{name}: shape {a.shape} != {b.shape}")
                worst = np.inf
                continue
            diff = np.max(np.abs(a - b)) if a.size else 0.0
            if name == "constraint_drift":
                print(f"{run}/{name}: max abs. difference {diff:.3e} m")
                worst = max(worst, diff)
                continue
            scale = np.max(np.abs(b)) if b.size else 0.0
            rel = diff / scale if scale > 0 else diff
            worst = max(worst, rel)
            print(f"{run}/{name}: max rel. difference {rel:.3e}")
    print(f"largest relative difference: {worst:.3e} (tolerance {TOLERANCE:g})")
    return 0 if worst <= TOLERANCE else 1


if __name__ == "__main__":
    if sys.argv[1:2] == ["record"] and len(sys.argv) == 3:
        record(Path(sys.argv[2]))
    elif sys.argv[1:2] == ["run"] and len(sys.argv) == 3:
        run(Path(sys.argv[2]))
    elif sys.argv[1:2] == ["check"] and len(sys.argv) == 4:
        sys.exit(check(Path(sys.argv[2]), Path(sys.argv[3])))
    else:
        sys.exit(__doc__)
