"""Benchmark: the condensed solver (and the Exudyn engine) on the ten-vehicle case.

The problem is ``scenarios/paper_fig3_ten.toml`` as ``vbi run`` builds it (ten Pioneer M
vehicles at 300 km/h over the default arch bridge, German low-interference irregularity
3–150 m, seed 20161, 50 m run-in ramp, dt = 1 ms, every mode up to the scenario's 25 Hz,
the rail on its foundation over the deck joints), solved with the scenario's options for
each solver. Overrides on the command line replace fields of the loaded scenario.

Prints, per solver: modes, steps, the diagnostics (wall time per phase, Newton iterations,
factorisations, solver values, number of events), the simulated time and the ratio
wall / simulated. Target for the condensed solver: at most 1 wall second per simulated
second on the 2-core development machine. When both solvers ran, also their differences
on the midspan displacement, wheel-1 force and car-body vertical acceleration.

    python scenarios/benchmarks/condensed_ten_vehicles.py [--cutoff 25] [--vehicles 10]
                                                          [--dt 0.001] [--no-exudyn] [--fe]
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import time
from pathlib import Path

import numpy as np

import vbi_exudyn as vbi
from vbi_exudyn.results.compare import nrmse

SCENARIO = Path(__file__).resolve().parents[1] / "paper_fig3_ten.toml"


def _run(name, problem, options, target=""):
    """Solve, time the whole call and print the report; returns the result."""
    t0 = time.perf_counter()
    result = vbi.solve(problem, name, options=options)
    wall = time.perf_counter() - t0
    simulated = problem.n_steps * problem.dt
    diag = result.diagnostics
    print(f"--- {result.solver}")
    print(f"modes                           {problem.bridge.n_modes:8d}   "
          f"({problem.bridge.truncation.rule})")
    print(f"steps                           {problem.n_steps:8d}   (dt = {problem.dt:g} s)")
    print(f"simulated time                  {simulated:8.3f} s")
    for phase, seconds in diag.wall_time.items():
        print(f"wall time, {phase:<21}{seconds:8.2f} s")
    print(f"wall time, solve() in all       {wall:8.2f} s")
    print(f"ratio wall / simulated          {wall / simulated:8.2f}{target}")
    print(f"Newton iterations / factorisations {diag.newton_iterations:5d} / "
          f"{diag.factorisations}")
    for key, value in diag.values.items():
        print(f"{key:<32}{value:10.3g}")
    print(f"events                          {len(diag.events):8d}")
    print(f"max constraint drift            {result.constraint_drift.max():8.1e} m")
    return result, wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cutoff", type=float, default=None,
                        help="mode cutoff [Hz] (default: the scenario's)")
    parser.add_argument("--vehicles", type=int, default=None)
    parser.add_argument("--dt", type=float, default=None)
    parser.add_argument("--no-exudyn", action="store_true", help="condensed solver only")
    parser.add_argument("--fe", action="store_true",
                        help="also the condensed solver on the full FE bridge (slow)")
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
    print(f"problem set-up (build_problem: bridge, modes cached, irregularity)  "
          f"{time.perf_counter() - t0:.2f} s")
    print(f"vehicles / wheelsets            {problem.n_vehicles:8d} / {4 * problem.n_vehicles}")

    condensed_options = scenario.solver_options("condensed")
    condensed, wall_c = _run("condensed", problem, condensed_options, "   (target <= 1)")
    if args.fe:
        _run("condensed", problem, dataclasses.replace(condensed_options, bridge_model="fe"))
    if args.no_exudyn:
        return
    exudyn, wall_e = _run("exudyn", problem, scenario.solver_options("exudyn"))
    print(f"--- exudyn / condensed wall time  {wall_e / wall_c:.1f}")
    w_c = condensed.bridge_point("midspan_uz")[0]
    w_e = exudyn.bridge_point("midspan_uz")[0]
    print(f"peak midspan displacement       condensed {w_c.min() * 1e3:.3f} mm, "
          f"exudyn {w_e.min() * 1e3:.3f} mm")
    P_c, P_e = (r.wheel_normal_force[:, 0, 0, 0] for r in (condensed, exudyn))
    a_c, a_e = (r.carbody_acceleration[:, 0, 0, 1] for r in (condensed, exudyn))
    per_static = np.sqrt(np.mean((P_c - P_e) ** 2)) / condensed.static_wheel_load[0, 0, 0]
    print(f"NRMSE midspan displacement      {nrmse(w_c, w_e):8.2%}")
    print(f"NRMSE wheel-1 force             {nrmse(P_c, P_e):8.2%}   "
          f"(RMS difference / static load {per_static:.2%})")
    print(f"NRMSE car-body vertical acc.    {nrmse(a_c, a_e):8.2%}")
    print("(NRMSE: RMS difference / range of the Exudyn history, "
          "vbi_exudyn.results.compare.nrmse, as in the cross-validation tests)")


if __name__ == "__main__":
    main()
