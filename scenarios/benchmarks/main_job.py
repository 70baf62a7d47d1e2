"""Benchmark: the main job with both solvers, in one run (what ``vbi run`` spends).

The main job is ``scenarios/paper_fig3_ten.toml``: ten Pioneer M vehicles at 300 km/h
over the default arch bridge, German low-interference irregularity 3–150 m (seed 20161,
50 m run-in ramp), dt = 1 ms, every mode up to 25 Hz (94 modes), the rail on its
foundation over the deck joints. It is loaded and built by the package as ``vbi run``
does (:func:`vbi_exudyn.load_scenario`, :func:`vbi_exudyn.build_problem`) and solved with
the scenario's options for each solver; command-line overrides replace fields of it.

Printed:

- the set-up split: loading the scenario, building the problem (bridge, modal basis — from
  the cache after the first run —, rail tables, irregularity), and each solver's own
  set-up (``diagnostics.wall_time``);
- per solver: the wall time of ``solve()`` and of its time integration, per step and per
  simulated second (targets on the 2-core development machine: condensed <= 0.3, Exudyn
  <= 2 wall-s per simulated s), and the differences between the two solvers;
- the condensed solver with every step through its reference numpy step
  (``[solver.condensed] compiled = false``), the speed-up of the compiled loop and the
  largest difference of the results (fields ``COMPARED``, relative to each field's peak);
- ``--previous DIR``: the same solves run by the code checked out in DIR (an earlier
  commit, e.g. ``git worktree add /tmp/prev <commit>``) in a subprocess, the speed-up
  over it and the largest difference of the results from its;
- ``--fe``: the condensed solver on the full FE bridge (``bridge_model = "fe"``), ms per
  step (target <= 10), optionally for the first ``--fe-steps`` steps only; with
  ``--fe-reference`` also through the reference step (``compiled = false``: the bridge
  vectors formed in every step), its speed-up and the largest difference of the
  results;
- ``--opensees``: OpenSees on the same FE mesh under the same moving axle forces
  (:mod:`bridge_fem.validation.opensees_transient`), against our full-FE and modal
  condensed paths on the same moving-force problem: ms per step, the ratios, and how far
  our midspan histories are from OpenSees';
- ``--scaling``: the condensed solver's cost per step for 1 / 5 / 10 / 20 vehicles and
  50 / 94 / 200 modes, with the exponents of cost per step against the number of vehicles
  and of modes (least squares on the logarithms), next to the mean number of contact
  rows on the bridge (the work of a step grows with it and with the modes).

    python scenarios/benchmarks/main_job.py [--no-exudyn] [--previous DIR] [--fe]
        [--fe-steps N] [--fe-reference] [--opensees] [--opensees-steps N] [--scaling]
        [--cutoff HZ] [--vehicles N] [--dt S]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from main_job_scenario import SCENARIO, add_override_arguments, load_main_job

import vbi_exudyn as vbi
from vbi_exudyn.results.compare import nrmse

#: The solve timed in a subprocess with the code of ``--previous DIR`` (prints JSON).
_PREVIOUS = """
import json, sys, time
from pathlib import Path
import vbi_exudyn as vbi
assert Path(vbi.__file__).resolve().is_relative_to(Path.cwd().resolve()), vbi.__file__
import numpy as np
scenario = vbi.override_scenario(vbi.load_scenario(Path(sys.argv[1])), json.loads(sys.argv[2]))
problem = vbi.build_problem(scenario)
out, arrays = {}, {}
fields = json.loads(sys.argv[4])
for name in sys.argv[5:]:
    t0 = time.perf_counter()
    result = vbi.solve(problem, name, options=scenario.solver_options(name))
    out[name] = {"wall": time.perf_counter() - t0,
                 "integration": result.diagnostics.wall_time.get("integration")}
    arrays.update({f"{name}.{f}": getattr(result, f) for f in fields})
np.savez(sys.argv[3], **arrays)
print(json.dumps(out))
"""

#: Result fields compared between runs (whole histories, largest difference of the peak).
COMPARED = ("modal_displacement", "bridge_displacement", "bridge_acceleration",
            "vehicle_displacement", "vehicle_acceleration", "wheel_normal_force",
            "wheelset_lateral_force")


def _line(label: str, value: str) -> None:
    print(f"{label:<44}{value}")


def _report(result: vbi.SimulationResult, problem, wall: float, target: str) -> float:
    """Print one solver's timings; returns the integration wall time [s]."""
    diag = result.diagnostics
    steps, simulated = problem.n_steps, problem.n_steps * problem.dt
    integration = diag.wall_time.get("integration", wall)
    print(f"--- {result.solver}: {problem.bridge.n_modes} modes, {steps} steps "
          f"(dt = {problem.dt:g} s), simulated {simulated:.3f} s")
    for phase, seconds in diag.wall_time.items():
        _line(f"wall time, {phase}", f"{seconds:8.2f} s")
    _line("wall time, solve() in all", f"{wall:8.2f} s")
    _line("time integration per step", f"{1e3 * integration / steps:8.3f} ms")
    _line("time integration / simulated time", f"{integration / simulated:8.3f}{target}")
    _line("solve() / simulated time", f"{wall / simulated:8.3f}")
    _line("Newton iterations / factorisations",
          f"{diag.newton_iterations:8d} / {diag.factorisations}")
    return integration


def _solve(problem, name: str, options):
    t0 = time.perf_counter()
    result = vbi.solve(problem, name, options=options)
    return result, time.perf_counter() - t0


def _previous(directory: Path, changes: dict, solvers: list[str]
              ) -> tuple[dict, dict[str, np.ndarray]]:
    """The solves of ``solvers`` timed with the code in ``directory`` (subprocess), and
    their :data:`COMPARED` fields (``"<solver>.<field>"``)."""
    env = dict(os.environ, PYTHONPATH=str(directory))
    with tempfile.TemporaryDirectory() as folder:
        arrays = Path(folder) / "previous.npz"
        # run in that folder: ``python -c`` puts the working directory first on sys.path
        done = subprocess.run([sys.executable, "-c", _PREVIOUS, str(SCENARIO),
                               json.dumps(changes), str(arrays), json.dumps(COMPARED),
                               *solvers], env=env, check=True, capture_output=True,
                              text=True, cwd=directory)
        with np.load(arrays) as data:
            fields = {key: data[key] for key in data.files}
    return json.loads(done.stdout.strip().splitlines()[-1]), fields


def _largest_difference(result: vbi.SimulationResult, reference: dict[str, np.ndarray]
                        ) -> str:
    """The field of :data:`COMPARED` farthest from ``reference`` and its largest
    difference, relative to the reference field's peak."""
    worst, where = 0.0, COMPARED[0]
    for field in COMPARED:
        ref = reference[field]
        got = getattr(result, field)
        if got.shape != ref.shape:
            return f"{field}: shape {got.shape} against {ref.shape}"
        difference = float(np.abs(got - ref).max()) / max(float(np.abs(ref).max()), 1e-300)
        if difference >= worst:
            worst, where = difference, field
    return f"{worst:8.1e} of the peak ({where})"


def _rows_on_bridge(problem) -> tuple[float, float]:
    """Mean number of contact rows on the bridge per step, and the mean of its square
    (the Schur products of a step cost rows² x modes multiplications)."""
    layout = problem.contact_layout()
    x = layout.positions(problem.times).reshape(problem.times.size, -1)
    on = layout.on_bridge(x)
    rows = (on[:, layout.row_axle] if layout.n_rows else on).sum(axis=1)
    return float(rows.mean()), float((rows.astype(float) ** 2).mean())


def _scaling(scenario) -> None:
    """The cost-per-step table of the condensed solver and its exponents."""
    vehicles, modes = (1, 5, 10, 20), (50, 94, 200)
    table: dict[tuple[int, int], float] = {}
    rows: dict[int, tuple[float, float]] = {}
    print("--- scaling, condensed solver (time integration per step [ms]; mean contact "
          "rows on the bridge per step)")
    print(f"{'vehicles':>8} {'rows':>6} " + " ".join(f"{m:>4} modes" for m in modes))
    for nv in vehicles:
        cells = []
        for m in modes:
            case = vbi.override_scenario(scenario, {"train.n_vehicles": nv,
                                                    "bridge.n_modes": m})
            problem = vbi.build_problem(case)
            result, _ = _solve(problem, "condensed", case.solver_options("condensed"))
            table[nv, m] = result.diagnostics.wall_time["integration"] / problem.n_steps
            rows[nv] = _rows_on_bridge(problem)
            cells.append(f"{1e3 * table[nv, m]:10.3f}")
        print(f"{nv:>8} {rows[nv][0]:6.1f} " + " ".join(cells))

    def slope(x, y) -> float:
        return float(np.polyfit(np.log(x), np.log(y), 1)[0])

    for m in modes:
        _line(f"exponent vs vehicles, {m} modes",
              f"{slope(vehicles, [table[nv, m] for nv in vehicles]):6.2f}   (rows on the "
              f"bridge: {slope(vehicles, [rows[nv][0] for nv in vehicles]):.2f}, rows²: "
              f"{slope(vehicles, [rows[nv][1] for nv in vehicles]):.2f})")
    for nv in vehicles:
        _line(f"exponent vs modes, {nv} vehicles",
              f"{slope(modes, [table[nv, m] for m in modes]):6.2f}   (the Schur "
              "products: 1.00)")


def _opensees(n_steps: int | None) -> None:
    """OpenSees and our condensed paths on the moving-force version of the main job
    (``opensees_moving_forces.py`` in this folder)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from opensees_moving_forces import report

    print("--- OpenSees, condensed full FE and condensed modal under the moving axle forces")
    report(n_steps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_override_arguments(parser)
    parser.add_argument("--no-exudyn", action="store_true", help="condensed solver only")
    parser.add_argument("--previous", type=Path, default=None,
                        help="a checkout of earlier code: its solves are timed too")
    parser.add_argument("--fe", action="store_true", help="also the full-FE condensed path")
    parser.add_argument("--fe-reference", action="store_true",
                        help="with --fe: also the full-FE reference step")
    parser.add_argument("--fe-steps", type=int, default=None,
                        help="time only the first N steps of the full-FE path")
    parser.add_argument("--opensees", action="store_true",
                        help="OpenSees on the same mesh with moving forces")
    parser.add_argument("--opensees-steps", type=int, default=None)
    parser.add_argument("--scaling", action="store_true",
                        help="cost per step vs vehicles and modes (condensed)")
    args = parser.parse_args()
    if args.previous is not None and not (args.previous / "vbi_exudyn").is_dir():
        parser.error(f"--previous {args.previous}: no vbi_exudyn package in that folder")

    t0 = time.perf_counter()
    scenario, changes = load_main_job(args)
    t_load = time.perf_counter() - t0
    t0 = time.perf_counter()
    problem = vbi.build_problem(scenario)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    problem.contact_layout()            # rail tables through the foundation (cached)
    t_rails = time.perf_counter() - t0
    print("--- set-up")
    _line("load the scenario", f"{t_load:8.2f} s")
    _line("build_problem (bridge, modes, irregularity)", f"{t_build:8.2f} s")
    _line("rail tables and contact layout", f"{t_rails:8.2f} s")
    _line("vehicles / wheelsets", f"{problem.n_vehicles:8d} / {4 * problem.n_vehicles}")

    solvers = ["condensed"] + ([] if args.no_exudyn else ["exudyn"])
    results, walls = {}, {}
    for name in solvers:
        result, wall = _solve(problem, name, scenario.solver_options(name))
        target = "   (target <= 0.3)" if name == "condensed" else "   (target <= 2)"
        walls[name] = (wall, _report(result, problem, wall, target))
        results[name] = result
    reference = dataclasses.replace(scenario.solver_options("condensed"), compiled=False)
    result, wall = _solve(problem, "condensed", reference)
    integration = result.diagnostics.wall_time["integration"]
    print("--- condensed, every step through the reference numpy step (compiled = false)")
    _line("time integration per step", f"{1e3 * integration / problem.n_steps:8.3f} ms")
    _line("time integration / simulated time",
          f"{integration / (problem.n_steps * problem.dt):8.3f}")
    _line("speed-up of the compiled loop", f"{integration / walls['condensed'][1]:8.2f}")
    _line("compiled against reference, largest diff.", _largest_difference(
        results["condensed"], {f: getattr(result, f) for f in COMPARED}))
    if "exudyn" in results:
        condensed, exudyn = results["condensed"], results["exudyn"]
        print("--- exudyn against condensed")
        _line("wall time of solve(), exudyn / condensed",
              f"{walls['exudyn'][0] / walls['condensed'][0]:8.1f}")
        w_c, w_e = (r.bridge_point("midspan_uz")[0] for r in (condensed, exudyn))
        _line("peak midspan deflection", f"condensed {-w_c.min() * 1e3:.3f} mm, "
                                         f"exudyn {-w_e.min() * 1e3:.3f} mm")
        P_c, P_e = (r.wheel_normal_force[:, 0, 0, 0] for r in (condensed, exudyn))
        a_c, a_e = (r.carbody_acceleration[:, 0, 0, 1] for r in (condensed, exudyn))
        _line("NRMSE midspan deflection", f"{nrmse(w_c, w_e):8.2%}")
        _line("NRMSE wheel-1 force", f"{nrmse(P_c, P_e):8.2%}")
        _line("NRMSE car-body vertical acceleration", f"{nrmse(a_c, a_e):8.2%}")
        print("(NRMSE: RMS difference / range of the Exudyn history, as in the "
              "cross-validation tests)")
    if args.previous is not None:
        before, fields = _previous(args.previous, changes, solvers)
        print(f"--- previous code ({args.previous})")
        for name in solvers:
            _line(f"{name}: largest difference from it", _largest_difference(
                results[name], {f: fields[f"{name}.{f}"] for f in COMPARED}))
            wall, integration = before[name]["wall"], before[name]["integration"]
            _line(f"{name}: solve() then / now", f"{wall:8.2f} s / {walls[name][0]:.2f} s"
                                                 f"   speed-up {wall / walls[name][0]:.2f}")
            if integration:
                _line(f"{name}: time integration then / now",
                      f"{integration:8.2f} s / {walls[name][1]:.2f} s   speed-up "
                      f"{integration / walls[name][1]:.2f}")
    if args.fe:
        options = dataclasses.replace(scenario.solver_options("condensed"), bridge_model="fe")
        solver = vbi.METHODS["condensed"](problem, options)
        t0 = time.perf_counter()
        result = solver.run(n_steps=args.fe_steps)
        wall = time.perf_counter() - t0
        steps = result.diagnostics.n_steps
        print(f"--- condensed-fe: {steps} steps")
        _line("wall time, set-up (LU of the FE bridge)",
              f"{result.diagnostics.wall_time['setup']:8.2f} s")
        _line("time integration per step",
              f"{1e3 * result.diagnostics.wall_time['integration'] / steps:8.2f} ms"
              "   (target <= 10)")
        _line("run() in all", f"{wall:8.2f} s")
        if args.fe_reference:
            fast = result
            reference = vbi.METHODS["condensed"](
                problem, dataclasses.replace(options, compiled=False))
            result = reference.run(n_steps=args.fe_steps)
            integration = result.diagnostics.wall_time["integration"]
            _line("reference step (compiled = false), per step",
                  f"{1e3 * integration / steps:8.2f} ms   speed-up "
                  f"{integration / fast.diagnostics.wall_time['integration']:.2f}")
            _line("fast against reference, largest diff.", _largest_difference(
                fast, {f: getattr(result, f) for f in COMPARED}))
    if args.opensees:
        _opensees(args.opensees_steps)
    if args.scaling:
        _scaling(scenario)


if __name__ == "__main__":
    main()
