"""Benchmark: the Exudyn engine on the paper's ten-vehicle case, as ``vbi run`` runs it.

The problem is ``scenarios/paper_fig3_ten.toml`` (ten Pioneer M vehicles at 300 km/h over
the default arch bridge, German low-interference irregularity 3–150 m, seed 20161, 50 m
run-in ramp, dt = 1 ms, every mode up to 25 Hz, the rail on its foundation over the deck
joints), loaded and built by
the package (:func:`vbi_exudyn.load_scenario`, :func:`vbi_exudyn.build_problem`) and
solved with the scenario's Exudyn options (:func:`vbi_exudyn.solve_scenario`). Overrides
on the command line replace fields of the loaded scenario.

Prints the problem set-up time (bridge, modes — cached on disk after the first run —
irregularity), the solver's diagnostics (wall time per phase, Newton iterations,
factorisations), the simulated time, and the ratio wall / simulated (target: at most 2
wall seconds per simulated second on the 2-core development machine); ``--timers`` also
prints Exudyn's computation-time breakdown. Then, unless ``--no-compare``, the same
problem with the other Newton method (``ExudynOptions.jacobian_reuse`` switched): its
time, the speed-up of the scenario's method over it and the largest differences of the
results.

    python scenarios/benchmarks/exudyn_ten_vehicles.py [--cutoff 25] [--vehicles 10]
                                                       [--dt 0.001] [--timers]
                                                       [--no-compare]
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import time
from pathlib import Path

import vbi_exudyn as vbi

SCENARIO = Path(__file__).resolve().parents[1] / "paper_fig3_ten.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cutoff", type=float, default=None,
                        help="mode cutoff [Hz] (default: the scenario's)")
    parser.add_argument("--vehicles", type=int, default=None,
                        help="number of vehicles (default: the scenario's)")
    parser.add_argument("--dt", type=float, default=None, help="time step [s]")
    parser.add_argument("--timers", action="store_true", help="Exudyn timers")
    parser.add_argument("--no-compare", action="store_true",
                        help="skip the run with jacobian_reuse switched")
    args = parser.parse_args()

    scenario = vbi.load_scenario(SCENARIO)
    changes = {key: value for key, value in (("bridge.modes_cutoff_hz", args.cutoff),
                                             ("train.n_vehicles", args.vehicles),
                                             ("run.dt", args.dt))
               if value is not None}
    scenario = vbi.override_scenario(scenario, changes)
    print(f"scenario {SCENARIO.name}" + (f", overrides {changes}" if changes else "")
          + f"; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    t0 = time.perf_counter()
    problem = vbi.build_problem(scenario)
    setup = time.perf_counter() - t0
    options = dataclasses.replace(scenario.solver_options("exudyn"),
                                  display_timers=args.timers)
    t0 = time.perf_counter()
    result = vbi.solve(problem, "exudyn", options=options)
    wall = time.perf_counter() - t0
    simulated = problem.n_steps * problem.dt
    on = result.on_bridge.any(axis=(1, 2))
    diag = result.diagnostics
    print(f"problem set-up (build_problem)  {setup:8.2f} s")
    print(f"modes                           {problem.bridge.n_modes:8d}   "
          f"({problem.bridge.truncation.rule})")
    print(f"vehicles / contacts             {problem.n_vehicles:8d} / {4 * problem.n_vehicles}")
    print(f"steps                           {problem.n_steps:8d}   (dt = {problem.dt:g} s)")
    print(f"simulated time                  {simulated:8.3f} s   "
          f"(train on the bridge {on.sum() * problem.dt:.3f} s)")
    for phase, seconds in diag.wall_time.items():
        print(f"wall time, {phase:<21}{seconds:8.2f} s")
    print(f"wall time, solve() in all       {wall:8.2f} s")
    print(f"ratio wall / simulated          {wall / simulated:8.2f}   (target <= 2)")
    print(f"Newton iterations               {diag.newton_iterations:8d}")
    print(f"factorisations                  {diag.factorisations:8d}")
    for name, value in diag.values.items():
        print(f"{name:<32}{value:10.3g}")
    print(f"max constraint drift            {result.constraint_drift.max():8.1e} m")
    w = result.bridge_point("midspan_uz")[0]
    print(f"peak midspan deflection         {-1e3 * w.min():8.3f} mm")
    if args.no_compare:
        return
    other = dataclasses.replace(options, jacobian_reuse=not options.jacobian_reuse)
    t0 = time.perf_counter()
    before = vbi.solve(problem, "exudyn", options=other)
    wall_before = time.perf_counter() - t0
    w0 = before.bridge_point("midspan_uz")[0]
    print(f"jacobian_reuse={other.jacobian_reuse} (load average "
          f"{os.getloadavg()[0]:.2f})")
    print(f"  wall time, solve() in all     {wall_before:8.2f} s")
    print(f"  ratio wall / simulated        {wall_before / simulated:8.2f}")
    print(f"  Newton iterations             {before.diagnostics.newton_iterations:8d}")
    print(f"  factorisations                {before.diagnostics.factorisations:8d}")
    print(f"  max constraint drift          {before.constraint_drift.max():8.1e} m")
    print(f"  peak midspan deflection       {-1e3 * w0.min():8.3f} mm")
    print(f"speed-up of solve() over it     {wall_before / wall:8.2f}")
    print(f"max |difference| wheel force    "
          f"{abs(result.wheel_normal_force - before.wheel_normal_force).max():8.2e} N")
    print(f"max |difference| midspan        {abs(w - w0).max():8.2e} m")


if __name__ == "__main__":
    main()
