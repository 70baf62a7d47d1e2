"""Benchmark: ``vbi run`` end to end, cold (empty cache) and warm, with the split by phase.

The command a user types, ``vbi run scenarios/paper_fig3_ten.toml --solver condensed``
(ten vehicles over the arch, dt = 1 ms), is run as a subprocess and timed from start to
exit:

* cold: with ``VBI_CACHE_DIR`` an empty temporary folder (the modal analysis, the rail
  tables through the foundation and the irregularity grid are computed and stored);
* warm: the same command again on that cache.

Then the split: the same command once more in a child process (``vbi_exudyn.cli.main``
called in-process, ``--quiet``) that times its phases by wrapping the functions
``vbi run`` calls: imports (the CLI and the sub-command), the problem set-up
(``build_problem``: modal analysis, irregularity, the rest), the rail tables through the
foundation (``VBIProblem._through_foundation``, called in the solver's set-up), the
solve (the solver's own ``diagnostics.wall_time``: set-up and integration), and the
outputs (``write_run_outputs``: results.h5, fig3.png, the rest). Cold and warm again.

Each phase is given as wall time and CPU time of the process (user + system; the
steadier number on a loaded machine), the end-to-end runs as wall time and the CPU time
of the subprocess. ``--compare DIR`` runs every measurement also with the code of
another checkout (``PYTHONPATH=DIR``, e.g. the baseline /work/base17), alternating with
this one, so both see the same machine load; ``--repeat N`` repeats the whole set and
prints the minimum and median of each number. Prints the load average with the numbers,
and the simulated time and the ratio wall / simulated.

    python scenarios/benchmarks/vbi_run.py [--scenario FILE] [--solver condensed]
                                           [--compare /work/base17] [--repeat 1]
                                           [--no-split]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

SCENARIO = Path(__file__).resolve().parents[1] / "paper_fig3_ten.toml"
#: this checkout (the code the benchmark measures unless ``--compare`` adds another)
HERE = Path(__file__).resolve().parents[2]


# ------------------------------------------------------------------ child: the phases
def _child(argv: list[str]) -> None:
    """Run ``vbi ARGV`` in this process with timers on its phases; print them as JSON."""
    t_start, cpu_start = time.perf_counter(), time.process_time()
    import vbi_exudyn.cli.run as cli_run  # the sub-command's module, as `vbi run` loads it
    from vbi_exudyn.cli.main import main as vbi_main  # (vbi_exudyn.cli.main: the function)
    t_imports = time.perf_counter() - t_start
    cpu_imports = time.process_time() - cpu_start

    import vbi_exudyn.studies.build as build
    import vbi_exudyn.studies.outputs as outputs
    from vbi_exudyn.problem import VBIProblem

    phases: dict[str, float] = {}
    solve_info: dict[str, Any] = {}

    def timed(owner: Any, name: str, label: str) -> None:
        real = getattr(owner, name)

        def wrapper(*args: Any, **kwargs: Any) -> Any:
            start, cpu = time.perf_counter(), time.process_time()
            try:
                return real(*args, **kwargs)
            finally:
                phases[label] = phases.get(label, 0.0) + time.perf_counter() - start
                key = f"{label} (CPU)"
                phases[key] = phases.get(key, 0.0) + time.process_time() - cpu
        setattr(owner, name, wrapper)

    timed(build, "cached_modal_analysis", "set-up: modal analysis")
    timed(build, "generate_irregularity", "set-up: irregularity")
    timed(cli_run, "build_problem", "set-up: build_problem")
    timed(VBIProblem, "_through_foundation", "solver set-up: rail tables (foundation)")
    timed(outputs, "write_result", "outputs: results.h5")
    timed(outputs, "fig3", "outputs: fig3.png")
    timed(cli_run, "write_run_outputs", "outputs: write_run_outputs")
    real_solve = cli_run.solve_scenario

    def solve(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        result = real_solve(*args, **kwargs)
        phases["solve"] = time.perf_counter() - start
        solve_info["wall_time"] = dict(result.diagnostics.wall_time)
        solve_info["simulated"] = float(result.time[-1] - result.time[0])
        return result
    cli_run.solve_scenario = solve

    t_main, cpu_main = time.perf_counter(), time.process_time()
    status = vbi_main(argv)
    phases["main()"] = time.perf_counter() - t_main
    phases["main() (CPU)"] = time.process_time() - cpu_main
    phases["imports"] = t_imports
    phases["imports (CPU)"] = cpu_imports
    print(json.dumps({"status": status, "phases": phases, **solve_info}))


def _run_child(tree: Path, cache: Path, out: Path, scenario: Path,
               solver: str) -> dict[str, Any]:
    argv = ["run", str(scenario), "--solver", solver, "--out", str(out), "--quiet"]
    env = dict(os.environ, VBI_CACHE_DIR=str(cache), PYTHONPATH=str(tree), MPLBACKEND="Agg")
    start = time.perf_counter()
    done = subprocess.run([sys.executable, __file__, "--child", *argv], env=env, cwd=tree,
                          capture_output=True, text=True, check=False)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"child failed ({tree}):\n{done.stderr[-2000:]}")
    record = json.loads(done.stdout.strip().splitlines()[-1])
    record["process"] = wall
    return record


# ------------------------------------------------------------------ parent
def _vbi_command() -> list[str]:
    """The ``vbi`` console script of this interpreter, else ``python -m vbi_exudyn.cli``
    (the same entry point)."""
    script = Path(sys.executable).with_name("vbi")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "vbi_exudyn.cli"]


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _run_vbi(tree: Path, cache: Path, out: Path, scenario: Path,
             solver: str) -> tuple[float, float]:
    """Wall time and CPU time (user + system) [s] of ``vbi run SCENARIO --solver SOLVER
    --out OUT`` as a user runs it (output captured, not shown). The CPU time is the
    steadier number on a loaded machine."""
    env = dict(os.environ, VBI_CACHE_DIR=str(cache), PYTHONPATH=str(tree), MPLBACKEND="Agg")
    command = [*_vbi_command(), "run", str(scenario), "--solver", solver, "--out", str(out)]
    cpu = _children_cpu()
    start = time.perf_counter()
    done = subprocess.run(command, env=env, cwd=tree, capture_output=True, text=True,
                          check=False)
    wall = time.perf_counter() - start
    if done.returncode not in (0, 3):       # 3: finished, results flagged invalid
        raise SystemExit(f"vbi run failed ({tree}):\n{done.stderr[-2000:]}")
    return wall, _children_cpu() - cpu


def _measure(tree: Path, scenario: Path, solver: str, split: bool,
             work: Path) -> dict[str, Any]:
    """Cold and warm end-to-end times, then the cold and warm split, of one checkout."""
    numbers: dict[str, Any] = {}
    cache = work / "cache-e2e"
    shutil.rmtree(cache, ignore_errors=True)
    cache.mkdir()
    numbers["cold"], numbers["cold cpu"] = _run_vbi(tree, cache, work / "out-cold", scenario,
                                                    solver)
    numbers["warm"], numbers["warm cpu"] = _run_vbi(tree, cache, work / "out-warm", scenario,
                                                    solver)
    numbers["load"] = os.getloadavg()[0]
    if split:
        cache = work / "cache-split"
        shutil.rmtree(cache, ignore_errors=True)
        cache.mkdir()
        numbers["split cold"] = _run_child(tree, cache, work / "out-split-cold", scenario,
                                           solver)
        numbers["split warm"] = _run_child(tree, cache, work / "out-split-warm", scenario,
                                           solver)
    return numbers


def _summary(values: list[float]) -> str:
    if len(values) == 1:
        return f"{values[0]:8.2f}"
    return f"{min(values):8.2f} {statistics.median(values):8.2f}"


def _split_rows(records: list[dict[str, Any]]) -> dict[str, list[float]]:
    rows: dict[str, list[float]] = {}
    for record in records:
        phases = dict(record["phases"])
        for phase, seconds in record.get("wall_time", {}).items():
            phases[f"solve: solver {phase}"] = seconds
        phases["process, start to exit"] = record["process"]
        for key, value in phases.items():
            rows.setdefault(key, []).append(value)
    return rows


def _cpu_keys(rows: dict[str, list[float]]) -> list[str]:
    return [key for key in rows if key.endswith(" (CPU)")]


_ORDER = ("process, start to exit", "imports", "set-up: build_problem",
          "set-up: modal analysis", "set-up: irregularity", "solve",
          "solve: solver setup", "solver set-up: rail tables (foundation)",
          "solve: solver integration", "outputs: write_run_outputs", "outputs: results.h5",
          "outputs: fig3.png", "main()")


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        _child(sys.argv[2:])
        return
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=SCENARIO)
    parser.add_argument("--solver", default="condensed")
    parser.add_argument("--compare", type=Path, action="append", default=[],
                        metavar="DIR", help="another checkout to measure alternately")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--no-split", action="store_true", help="end-to-end times only")
    args = parser.parse_args()
    trees = [HERE, *(p.resolve() for p in args.compare)]
    scenario = args.scenario.resolve()
    results: dict[Path, list[dict[str, Any]]] = {tree: [] for tree in trees}
    with tempfile.TemporaryDirectory(prefix="vbi-run-bench-") as tmp:
        for repeat in range(args.repeat):
            for k, tree in enumerate(trees):
                work = Path(tmp) / f"{k}-{repeat}"
                work.mkdir()
                numbers = _measure(tree, scenario, args.solver, not args.no_split, work)
                results[tree].append(numbers)
                print(f"[{repeat + 1}/{args.repeat}] {tree}: cold {numbers['cold']:.2f} s "
                      f"(CPU {numbers['cold cpu']:.2f} s), warm {numbers['warm']:.2f} s "
                      f"(CPU {numbers['warm cpu']:.2f} s), load {numbers['load']:.2f}",
                      flush=True)
    stat = "min / median [s]" if args.repeat > 1 else "[s]"
    print(f"\nvbi run {scenario.name} --solver {args.solver}: wall time {stat}; "
          f"load average now {os.getloadavg()}")
    simulated = None
    for tree in trees:
        runs = results[tree]
        print(f"\n=== {tree}")
        for which in ("cold", "warm"):
            label = f"end to end, {which}" + (" (empty cache)" if which == "cold" else "")
            print(f"{label + ', wall':<44}{_summary([r[which] for r in runs])}")
            print(f"{label + ', CPU (user + sys)':<44}"
                  f"{_summary([r[which + ' cpu'] for r in runs])}")
        for which in ("split cold", "split warm"):
            records = [r[which] for r in runs if which in r]
            if not records:
                continue
            simulated = records[0].get("simulated", simulated)
            print(f"--- {which} (in-process timers)")
            rows = _split_rows(records)
            print(f"  {'phase':<42}{'wall':>8} {'CPU':>8}")
            for key in (*_ORDER, *sorted(set(rows) - set(_ORDER) - set(_cpu_keys(rows)))):
                if key in rows:
                    cpu = rows.get(f"{key} (CPU)")
                    print(f"  {key:<42}{_summary(rows[key])}"
                          + (f" {_summary(cpu)}" if cpu else ""))
    if simulated:
        print(f"\nsimulated time {simulated:.3f} s; ratio wall / simulated (warm, end to end): "
              + ", ".join(f"{tree.name} {min(r['warm'] for r in results[tree]) / simulated:.2f}"
                          for tree in trees))


if __name__ == "__main__":
    main()
