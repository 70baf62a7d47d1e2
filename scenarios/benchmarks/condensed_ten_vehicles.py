"""Benchmark: the condensed solver (and the Exudyn engine) on the ten-vehicle case.

The same problem object as ``scenarios/benchmarks/exudyn_ten_vehicles.py`` (its
``ten_vehicle_problem``): ten Pioneer M vehicles at 300 km/h over the default arch bridge,
German low-interference irregularity (3-150 m band, seed 20161) with a 50 m run-in ramp
and one second of settling on the approach, dt = 1 ms, every mode up to the cutoff
(default here 20 Hz), 3 m rail transition at the bridge ends.

Prints, per solver: modes, steps, wall time of the time integration, simulated time and
their ratio. Target for the condensed solver: at most 1 wall second per simulated second
on the 2-core development machine. When both solvers ran, also their differences on the
midspan displacement, wheel-1 force and car-body vertical acceleration.

    python scenarios/benchmarks/condensed_ten_vehicles.py [--cutoff 20] [--no-exudyn]
                                                          [--fe]
"""
from __future__ import annotations

import argparse
import importlib.util
import time
from pathlib import Path

import numpy as np



def _exudyn_benchmark():
    """scenarios/benchmarks/exudyn_ten_vehicles.py as a module (its ten_vehicle_problem is
    the one problem definition both benchmarks and mode_convergence.py run)."""
    path = Path(__file__).with_name("exudyn_ten_vehicles.py")
    spec = importlib.util.spec_from_file_location("exudyn_ten_vehicles", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _report(name, problem, result, extra=""):
    simulated = problem.n_steps * problem.dt
    print(f"--- {name}")
    print(f"modes                           {problem.bridge.n_modes:8d}   "
          f"({problem.bridge.truncation.rule})")
    print(f"steps                           {problem.n_steps:8d}   (dt = {problem.dt:g} s)")
    print(f"simulated time                  {simulated:8.3f} s")
    print(f"wall time (time integration)    {result.wall_time:8.2f} s")
    print(f"ratio wall / simulated          {result.wall_time / simulated:8.2f}{extra}")
    print(f"max constraint drift            {result.constraint_drift.max():8.1e} m")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cutoff", type=float, default=20.0, help="mode cutoff [Hz]")
    parser.add_argument("--vehicles", type=int, default=10)
    parser.add_argument("--dt", type=float, default=1e-3)
    parser.add_argument("--no-exudyn", action="store_true", help="condensed solver only")
    parser.add_argument("--fe", action="store_true",
                        help="also the condensed solver on the full FE bridge (slow)")
    args = parser.parse_args()

    from vbi_exudyn.compare import nrmse
    from vbi_exudyn.condensed import CondensedSolver
    from vbi_exudyn.exudyn_solver import solve_exudyn

    t0 = time.perf_counter()
    problem = _exudyn_benchmark().ten_vehicle_problem(args.cutoff, args.vehicles, args.dt)
    print(f"problem set-up (bridge, modes cached, irregularity)  "
          f"{time.perf_counter() - t0:.2f} s")
    print(f"vehicles / wheelsets            {problem.n_vehicles:8d} / {4 * problem.n_vehicles}")

    t0 = time.perf_counter()
    solver = CondensedSolver(problem)
    setup = time.perf_counter() - t0
    condensed, diag = solver.run()
    _report("condensed (modal bridge)", problem, condensed, "   (target <= 1)")
    print(f"solver set-up                   {setup:8.2f} s   "
          f"(projection '{solver.projection}', {len(diag.events)} deck entry/exit events)")

    if args.fe:
        fe, _ = CondensedSolver(problem, "fe").run()
        _report("condensed (full FE bridge)", problem, fe)

    if args.no_exudyn:
        return
    exudyn = solve_exudyn(problem)
    _report("exudyn", problem, exudyn)
    print(f"--- exudyn / condensed wall time  {exudyn.wall_time / condensed.wall_time:.1f}")
    w_c = condensed.bridge_point("midspan_centre_uz")[0]
    w_e = exudyn.bridge_point("midspan_centre_uz")[0]
    print(f"peak midspan displacement       condensed {w_c.min() * 1e3:.3f} mm, "
          f"exudyn {w_e.min() * 1e3:.3f} mm")
    P_c, P_e = (r.wheel_normal_force[:, 0, 0, 0] for r in (condensed, exudyn))
    a_c, a_e = (r.carbody_acceleration[:, 0, 0, 1] for r in (condensed, exudyn))
    per_static = np.sqrt(np.mean((P_c - P_e) ** 2)) / condensed.static_wheel_load[0, 0, 0]
    print(f"NRMSE midspan displacement      {nrmse(w_c, w_e):8.2%}")
    print(f"NRMSE wheel-1 force             {nrmse(P_c, P_e):8.2%}   "
          f"(RMS difference / static load {per_static:.2%})")
    print(f"NRMSE car-body vertical acc.    {nrmse(a_c, a_e):8.2%}")
    print("(NRMSE: RMS difference / range of the Exudyn history, vbi_exudyn.compare.nrmse, "
          "as in the cross-validation tests)")


if __name__ == "__main__":
    main()
