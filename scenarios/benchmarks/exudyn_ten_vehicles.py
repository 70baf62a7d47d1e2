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

Two diagnostics of where the floor of this model lies (the same problem and options):

* ``--floor``: the same Exudyn model with every contact held on its rigid-ground object
  for the whole run (the bridge is built but no wheel touches it): the cost of the
  rigid-body vehicles, their suspension, travel and contacts alone, without the bridge
  coupling. Its wall time per simulated second is a lower bound for the main job with
  this vehicle model.
* ``--pattern``: over ``--pattern-steps`` steps from step ``--pattern-start``, how often
  the number of non-zeros of Exudyn's system Jacobian changes from one step to the next
  (Exudyn's sparse LU then analyses the pattern again instead of reusing it: it compares
  the counts), and the largest magnitude of an entry that is non-zero in some of these
  steps and exactly zero in others (round-off of the rigid bodies' numerical Jacobians).
  It reads the dense Jacobian in every sampled step: slow, not a timing run.
* ``--pinned-pattern``: the main job with the re-analysis removed, to measure what it
  costs. Every rigid-body vehicle gets one extra ``ObjectGenericODE2`` over its seven
  nodes whose stiffness matrix has an entry of ``PIN_STIFFNESS`` (1e-30 N/m or N m/rad,
  physically nothing) in every position of each body's 6 × 6 block and of the 6 × 6
  blocks of the body pairs a spring joins: every entry a rigid body or a spring can give
  is then structurally non-zero, and the pattern stays the same from step to step. Prints
  its time, the pattern count of ``--pattern`` over the same window (the sampling time
  taken out) and its largest differences from the main job's results.

    python scenarios/benchmarks/exudyn_ten_vehicles.py [--cutoff 25] [--vehicles 10]
                                                       [--dt 0.001] [--timers]
                                                       [--no-compare] [--floor]
                                                       [--pattern] [--pattern-start K]
                                                       [--pattern-steps N]
                                                       [--pinned-pattern]
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import time
from collections.abc import Iterator

import numpy as np
from main_job_scenario import add_override_arguments, load_main_job

import vbi_exudyn as vbi
from vbi_exudyn.solvers.exudyn import build_exudyn_model
from vbi_exudyn.solvers.exudyn.model import VEHICLE_BUILDERS, ContactState
from vbi_exudyn.vehicles.dofs import BODY_KEYS
from vbi_exudyn.vehicles.models import RigidBodyVehicle
from vbi_exudyn.vehicles.springs import spring_dampers

#: Stiffness of the structural entries of ``--pinned-pattern`` [N/m, N m/rad].
PIN_STIFFNESS = 1e-30


def _floor(problem, options, simulated: float) -> None:
    """The model with every contact on its ground object (module docstring)."""
    sim = build_exudyn_model(problem, options)
    model = sim.model
    contact_state = model.contact_state

    def on_ground(t: float) -> ContactState:
        s = contact_state(t)
        return ContactState(s.t, s.x, np.zeros_like(s.on_bridge), np.zeros_like(s.rows),
                            s.rhs)

    model.contact_state = on_ground        # type: ignore[method-assign]
    t0 = time.perf_counter()
    result = sim.run()
    wall = time.perf_counter() - t0
    integration = result.diagnostics.wall_time["integration"]
    print(f"--floor: every contact on rigid ground (load average "
          f"{os.getloadavg()[0]:.2f})")
    print(f"  wall time, integration        {integration:8.2f} s   "
          f"({1e3 * integration / problem.n_steps:.3f} ms/step)")
    print(f"  ratio integration / simulated {integration / simulated:8.2f}")
    print(f"  wall time, run() in all       {wall:8.2f} s")
    print(f"  max constraint drift          {result.constraint_drift.max():8.1e} m")


class _JacobianSampler:
    """A pre-step function that reads Exudyn's system Jacobian of steps
    ``start .. start + n_steps - 1`` (dense) and then calls the model's updater."""

    def __init__(self, sim, start: int, n_steps: int) -> None:
        self.updater, self.dt = sim.updater, float(sim.model.dt)
        self.start, self.n_steps = start, n_steps
        self.jacobians: dict[int, np.ndarray] = {}
        self.seconds = 0.0          # spent reading the Jacobians
        sim.mbs.SetPreStepUserFunction(self)

    def __call__(self, mbs, t: float) -> bool:
        k = int(round(t / self.dt))
        if self.start < k <= self.start + self.n_steps:
            t0 = time.perf_counter()
            solver = mbs.sys.get("dynamicSolver")
            if solver is not None:       # the Jacobian of step k - 1
                self.jacobians[k - 1] = np.asarray(solver.GetSystemJacobian())
            self.seconds += time.perf_counter() - t0
        return self.updater(mbs, t)

    def print_pattern(self) -> None:
        """Print the changes of the non-zero count and the entries that are zero in
        some of the sampled steps."""
        steps = sorted(self.jacobians)
        counts = np.array([np.count_nonzero(self.jacobians[k]) for k in steps])
        nonzero = np.array([self.jacobians[k] != 0.0 for k in steps])
        flipping = nonzero.any(axis=0) & ~nonzero.all(axis=0)
        largest = max((float(np.abs(self.jacobians[k][flipping]).max(initial=0.0))
                       for k in steps), default=0.0)
        print(f"  Jacobian size {self.jacobians[steps[0]].shape[0]}, steps "
              f"{steps[0]}..{steps[-1]}")
        print(f"  non-zeros per step            {counts.min()} .. {counts.max()}")
        print(f"  steps whose count changed     {int(np.count_nonzero(np.diff(counts)))} "
              f"of {counts.size - 1}")
        print(f"  entries zero in some steps    {int(flipping.sum())}   "
              f"(largest magnitude {largest:.1e})")


def _pattern(problem, options, start: int, n_steps: int) -> None:
    """Changes of the Jacobian's non-zero count over a window of steps (module
    docstring)."""
    sim = build_exudyn_model(problem, options)
    sampler = _JacobianSampler(sim, start, n_steps)
    sim.run()
    print("--pattern:")
    sampler.print_pattern()


@contextlib.contextmanager
def _pinned_rigid_vehicles() -> Iterator[None]:
    """Rigid-body vehicles built with the structural entries of ``--pinned-pattern``
    (module docstring), through the builder registry, while the context lasts."""
    build = VEHICLE_BUILDERS[RigidBodyVehicle]

    def pinned(model, j: int, vehicle: RigidBodyVehicle) -> None:
        build(model, j, vehicle)
        ei, exu, mbs = model.ei, model.exu, model.mbs
        body = {key: i for i, key in enumerate(BODY_KEYS)}
        pairs = {(i, i) for i in body.values()}
        for s in spring_dampers(vehicle.parameters):
            a, b = body[s.body_a], body[s.body_b]
            pairs |= {(a, b), (b, a)}
        local = np.arange(6)
        rows = np.concatenate([np.repeat(6 * a + local, 6) for a, _ in sorted(pairs)])
        cols = np.concatenate([np.tile(6 * b + local, 6) for _, b in sorted(pairs)])
        n = 6 * len(BODY_KEYS)
        stiffness = exu.MatrixContainer()
        stiffness.SetWithSparseMatrix(
            np.column_stack([rows, cols, np.full(rows.size, PIN_STIFFNESS)]).astype(float),
            numberOfRows=n, numberOfColumns=n, useDenseMatrix=False)
        nodes = [mbs.GetNodeNumber(f"vehicle{j + 1}_{key}") for key in BODY_KEYS]
        mbs.AddObject(ei.ObjectGenericODE2(
            nodeNumbers=nodes, stiffnessMatrix=stiffness, forceVector=np.zeros(n),
            name=f"vehicle{j + 1}_pattern", visualization=ei.VObjectGenericODE2(show=False)))

    VEHICLE_BUILDERS[RigidBodyVehicle] = pinned
    try:
        yield
    finally:
        VEHICLE_BUILDERS[RigidBodyVehicle] = build


def _pinned_pattern(problem, options, simulated: float, start: int, n_steps: int,
                    reference) -> None:
    """The main job with the pattern held fixed (module docstring)."""
    with _pinned_rigid_vehicles():
        sim = build_exudyn_model(problem, options)
    sampler = _JacobianSampler(sim, start, n_steps)
    result = sim.run()
    integration = result.diagnostics.wall_time["integration"] - sampler.seconds
    print(f"--pinned-pattern: every rigid-body entry structurally non-zero (load average "
          f"{os.getloadavg()[0]:.2f})")
    print(f"  wall time, integration        {integration:8.2f} s   "
          f"({1e3 * integration / problem.n_steps:.3f} ms/step; the Jacobian sampling "
          f"taken out)")
    print(f"  ratio integration / simulated {integration / simulated:8.2f}")
    sampler.print_pattern()
    w, w0 = (r.bridge_point("midspan_uz")[0] for r in (result, reference))
    print(f"  max |difference| wheel force  "
          f"{abs(result.wheel_normal_force - reference.wheel_normal_force).max():8.2e} N")
    print(f"  max |difference| midspan      {abs(w - w0).max():8.2e} m")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_override_arguments(parser)
    parser.add_argument("--timers", action="store_true", help="Exudyn timers")
    parser.add_argument("--no-compare", action="store_true",
                        help="skip the run with jacobian_reuse switched")
    parser.add_argument("--floor", action="store_true",
                        help="also the model with every contact on rigid ground")
    parser.add_argument("--pattern", action="store_true",
                        help="count the changes of the Jacobian's non-zero pattern")
    parser.add_argument("--pattern-start", type=int, default=2500)
    parser.add_argument("--pattern-steps", type=int, default=50)
    parser.add_argument("--pinned-pattern", action="store_true",
                        help="also the main job with the Jacobian's pattern held fixed")
    args = parser.parse_args()

    scenario, _ = load_main_job(args)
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
    integration = diag.wall_time["integration"]
    print(f"ratio integration / simulated   {integration / simulated:8.2f}   "
          f"({1e3 * integration / problem.n_steps:.3f} ms/step)")
    print(f"Newton iterations               {diag.newton_iterations:8d}")
    print(f"factorisations                  {diag.factorisations:8d}")
    for name, value in diag.values.items():
        print(f"{name:<32}{value:10.3g}")
    print(f"max constraint drift            {result.constraint_drift.max():8.1e} m")
    w = result.bridge_point("midspan_uz")[0]
    print(f"peak midspan deflection         {-1e3 * w.min():8.3f} mm")
    if args.floor:
        _floor(problem, options, simulated)
    if args.pattern:
        _pattern(problem, options, args.pattern_start, args.pattern_steps)
    if args.pinned_pattern:
        _pinned_pattern(problem, options, simulated, args.pattern_start, args.pattern_steps,
                        result)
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
