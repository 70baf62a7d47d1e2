"""Benchmark: OpenSees on our arch mesh under the ten-vehicle train's moving axle forces.

The problem is ``scenarios/paper_fig3_ten.toml`` as ``vbi run`` builds it, with the train
replaced by its moving axle forces (the static axle loads of the ten Pioneer M vehicles,
40 axles, ``Train.axle_loads``; no irregularity acts on a moving force). Three runs on the
same problem:

* OpenSees (:func:`bridge_fem.validation.opensees_transient.opensees_newmark`): the FE
  model built by ``build_opensees_model``, Newmark average acceleration at the problem's
  dt, Rayleigh damping with the problem's α, β, loads = each axle load P pushing the left
  rail line down through the rail rows of our condensed full-FE path (nodal load
  ``−P × row``, :func:`moving_force_loads`);
* our condensed solver on the full FE bridge (``bridge_model="fe"``): the same mesh,
  scheme and loads, so its midspan history must equal OpenSees' to round-off and to
  the small mass-convention differences of the two codes
  (:mod:`bridge_fem.validation.opensees`: torsional and shell rotary inertia);
* our condensed solver on the modal bridge (the scenario's modes up to 25 Hz).

Prints the wall time per step and per simulated second of each, their ratios, and the
differences of our two midspan displacement histories (``midspan_uz``) from OpenSees'
(peak difference in % of OpenSees' peak, NRMSE, :func:`vbi_exudyn.results.compare.nrmse`).
``--steps N`` integrates only the first N steps in every run (the whole passage, about
6200 steps, takes OpenSees about ten minutes); ``--systems`` first times OpenSees' system
solvers and both ways of giving it the loads on 5 steps (all but SparseSYM re-factorise
in every step: seconds per step).

    python scenarios/benchmarks/opensees_moving_forces.py [--steps N] [--systems]

Other benchmarks can call :func:`opensees_moving_force_history` (this folder is on
``sys.path`` when a script in it runs).
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import time
from pathlib import Path

import numpy as np

import vbi_exudyn as vbi
from bridge_fem.validation.opensees_transient import (
    LOAD_INPUTS,
    SYSTEMS,
    OpenSeesTransient,
    opensees_newmark,
)
from vbi_exudyn.errors import InputError
from vbi_exudyn.problem import VBIProblem
from vbi_exudyn.results.compare import nrmse
from vbi_exudyn.solvers.condensed import CondensedOptions
from vbi_exudyn.solvers.condensed.bridge import FEBridgeOperator
from vbi_exudyn.solvers.condensed.solver import CondensedSolver
from vbi_exudyn.vehicles.trains import AxleLoads, Train

SCENARIO = Path(__file__).resolve().parents[1] / "paper_fig3_ten.toml"
DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")


def moving_force_problem(scenario_file: Path = SCENARIO) -> VBIProblem:
    """The scenario's problem with its train replaced by the train's moving axle forces
    (same speed, dt, run-in, bridge, modes, rail foundation and output points)."""
    problem = vbi.build_problem(vbi.load_scenario(scenario_file))
    train = problem.train
    if isinstance(train, AxleLoads):
        return problem
    if not isinstance(train, Train):
        raise InputError(f"{scenario_file}: [train] must be 31-DOF vehicles or axle loads")
    return dataclasses.replace(problem, train=train.axle_loads(problem.gravity))


def moving_force_loads(problem: VBIProblem, n_steps: int | None = None
                       ) -> tuple[np.ndarray, np.ndarray]:
    """The nodal loads of the problem's moving axle forces, as our condensed full-FE path
    applies them.

    At step n the axles on the bridge (``CondensedSolver.rows``) push the rail DOFs with
    ``−B_0ᵀ P`` (B_0 their rail rows in the FE basis, P the axle loads > 0): the load of
    the solver's Newmark step to t_n.

    Parameters
    ----------
    problem : VBIProblem
        A problem with moving axle forces (``AxleLoads``) and an FE model.
    n_steps : int, optional
        Only the first ``n_steps`` steps (default all).

    Returns
    -------
    dofs : (n_load,) int array
        Our DOF indices (node * 6 + component) of the loaded DOFs.
    loads : (n_steps + 1, n_load) array
        Nodal loads [N, N m] at t = 0, dt, ... .
    """
    if not isinstance(problem.train, AxleLoads):
        raise InputError("problem: the train must be moving axle forces (AxleLoads)")
    solver = CondensedSolver(problem, CondensedOptions(bridge_model="fe"))
    bridge = solver.bridge
    assert isinstance(bridge, FEBridgeOperator)   # bridge_model="fe"
    n_steps = problem.n_steps if n_steps is None else int(min(n_steps, problem.n_steps))
    rail_free, free = bridge.rail_free, bridge.free
    history = np.zeros((n_steps + 1, rail_free.size))
    for n in range(n_steps + 1):
        rows = solver.rows(n)
        if rows.idx.size:
            assert rows.rail is not None   # FE rows always carry their rail-DOF indices
            history[n, rows.rail] = -(solver.loads[rows.idx] @ rows.B[0])
    used = np.flatnonzero(np.any(history != 0.0, axis=0))
    return free[rail_free[used]], history[:, used]


def midspan_dof(problem: VBIProblem) -> int:
    """Our DOF index of the ``midspan_uz`` output point."""
    for point in problem.bridge_points:
        if point.name == "midspan_uz":
            return int(point.node) * len(DOF_NAMES) + DOF_NAMES.index(point.dof)
    raise InputError("problem: no 'midspan_uz' bridge point")


def opensees_run(problem: VBIProblem, n_steps: int | None = None, system: str = "SparseSYM",
                 load_input: str = "path") -> OpenSeesTransient:
    """OpenSees on the problem's FE model under its moving axle forces (midspan DOF)."""
    if problem.fe_model is None:
        raise InputError("problem: needs its FE model (fe_model)")
    dofs, loads = moving_force_loads(problem, n_steps)
    bridge = problem.bridge
    return opensees_newmark(problem.fe_model, dofs, loads, problem.dt, bridge.rayleigh_alpha,
                            bridge.rayleigh_beta, np.array([midspan_dof(problem)]),
                            system=system, load_input=load_input)


def opensees_moving_force_history(problem: VBIProblem, n_steps: int | None = None
                                  ) -> tuple[np.ndarray, np.ndarray, float]:
    """OpenSees' midspan history of a moving-force problem: (times [s], midspan_uz [m],
    wall time per step [s]); ``n_steps``: only the first steps (default all)."""
    run = opensees_run(problem, n_steps)
    return run.times, run.displacement[:, 0], run.wall_per_step


def _condensed(problem: VBIProblem, bridge_model: str, n_steps: int
               ) -> tuple[np.ndarray, float]:
    """Midspan history and integration wall time per step of our condensed solver."""
    result = CondensedSolver(problem, CondensedOptions(bridge_model=bridge_model)).run(
        n_steps=n_steps)
    return result.bridge_point("midspan_uz")[0], \
        result.diagnostics.wall_time["integration"] / max(n_steps, 1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=None,
                        help="integrate only the first N steps (default: the whole passage)")
    parser.add_argument("--systems", action="store_true",
                        help="first time OpenSees' system solvers and load inputs (5 steps)")
    args = parser.parse_args()
    report(args.steps, args.systems)


def report(steps: int | None = None, systems: bool = False) -> None:
    """The three runs on the first ``steps`` steps (default all) and their comparison
    (``systems``: first time OpenSees' system solvers and load inputs); also called by
    ``main_job.py --opensees``."""
    problem = moving_force_problem()
    n_steps = problem.n_steps if steps is None else min(steps, problem.n_steps)
    dt = problem.dt
    print(f"scenario {SCENARIO.name} with moving axle forces: {problem.n_vehicles} axles, "
          f"{problem.fe_model.n_dof if problem.fe_model else 0} FE DOFs, "
          f"{problem.bridge.n_modes} modes; {n_steps} of {problem.n_steps} steps, dt = {dt:g} s;"
          f" load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    if systems:
        short = min(5, n_steps)
        for system in SYSTEMS:
            for load_input in LOAD_INPUTS:
                if load_input == "step" and system != SYSTEMS[0]:
                    continue
                try:
                    run = opensees_run(problem, short, system, load_input)
                except RuntimeError as exc:
                    print(f"OpenSees {system:<12} loads {load_input:<5} failed: {exc}")
                    continue
                print(f"OpenSees {system:<12} loads {load_input:<5} "
                      f"{run.wall_per_step * 1e3:8.2f} ms/step  (setup {run.setup_seconds:.1f} s;"
                      f" load average {os.getloadavg()[0]:.2f})")
    t0 = time.perf_counter()
    run = opensees_run(problem, n_steps)
    print(f"OpenSees set-up {run.setup_seconds:.1f} s ({run.constraints}, {run.system}, "
          f"loads '{run.load_input}'), whole call {time.perf_counter() - t0:.1f} s")
    w_os = run.displacement[:, 0]
    w_fe, wall_fe = _condensed(problem, "fe", n_steps)
    w_modal, wall_modal = _condensed(problem, "modal", n_steps)
    walls = {"OpenSees": run.wall_per_step, "condensed full FE": wall_fe,
             "condensed modal": wall_modal}
    print(f"{'':<20}{'ms/step':>10}{'wall s / simulated s':>24}{'OpenSees / this':>18}")
    for name, wall in walls.items():
        print(f"{name:<20}{wall * 1e3:10.2f}{wall / dt:24.2f}{run.wall_per_step / wall:18.1f}")
    peak = float(np.abs(w_os).max())
    print(f"OpenSees peak midspan displacement {w_os[np.argmax(np.abs(w_os))] * 1e3:.4f} mm")
    for name, w in (("condensed full FE", w_fe), ("condensed modal", w_modal)):
        peak_diff = (float(np.abs(w).max()) - peak) / peak
        print(f"{name:<20} peak {peak_diff:+.4%} of OpenSees' peak, NRMSE {nrmse(w, w_os):.4%}, "
              f"largest difference {np.abs(w - w_os).max() / peak:.4%} of the peak")
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
