"""The ``--pinned-pattern`` diagnostic of ``scenarios/benchmarks/exudyn_ten_vehicles.py``:
its structural entries hold Exudyn's Jacobian pattern fixed from step to step, cover
every entry the rigid-body vehicles give, and change no result beyond the Newton
tolerance (the benchmark's claim that it measures the pattern re-analysis alone)."""
import numpy as np
import pytest

from tests.repo_scripts import load_script
from vbi_exudyn.problem import beam_problem
from vbi_exudyn.solvers.exudyn import ExudynOptions, build_exudyn_model
from vbi_exudyn.solvers.exudyn.model import VEHICLE_BUILDERS
from vbi_exudyn.vehicles.models import RigidBodyVehicle
from vbi_exudyn.vehicles.trains import paper_train

script = load_script("scenarios/benchmarks/exudyn_ten_vehicles.py")

#: sampled steps: wheels on the 25 m beam (run-in 2 m, 25 m/s, dt 2 ms)
START, STEPS = 400, 30
#: largest result difference, relative to the history's peak (forces: to the static wheel
#: load); Exudyn's Newton tolerance (relative 1e-8) bounds what the 1e-30 N/m entries
#: may change
RTOL = 1e-7


@pytest.fixture(scope="module")
def runs(beam, beam_modes):
    problem = beam_problem(beam, beam_modes, paper_train(2), speed=25.0, dt=2e-3,
                           run_in=2.0)
    plain = build_exudyn_model(problem, ExudynOptions())
    builder = VEHICLE_BUILDERS[RigidBodyVehicle]
    with script._pinned_rigid_vehicles():
        pinned = build_exudyn_model(problem, ExudynOptions())
    assert VEHICLE_BUILDERS[RigidBodyVehicle] is builder, "registry not restored"
    samplers = [script._JacobianSampler(sim, START, STEPS) for sim in (plain, pinned)]
    results = [sim.run() for sim in (plain, pinned)]
    on_beam = results[1].on_bridge[START:START + STEPS].any(axis=(1, 2))
    assert on_beam.all(), "no wheel on the beam in a sampled step"
    return samplers, results


def test_pattern_is_fixed_and_covers_every_rigid_body_entry(runs):
    (plain, pinned), _ = runs
    steps = sorted(pinned.jacobians)
    assert len(steps) == STEPS
    first = pinned.jacobians[steps[0]] != 0.0
    for k in steps:
        nonzero = pinned.jacobians[k] != 0.0
        assert np.array_equal(nonzero, first), f"pattern changed at step {k}"
        # the pinned pattern holds every entry of the plain model's Jacobian (the
        # extra objects add entries, no coordinates)
        assert np.all(nonzero | (plain.jacobians[k] == 0.0)), f"entry lost at step {k}"


@pytest.mark.parametrize("field, scale", [
    ("wheel_normal_force", "static wheel load"),
    ("wheelset_lateral_force", "static wheel load"),   # round-off only: a vertical case
    ("modal_displacement", "peak"),
    ("vehicle_displacement", "peak"),
])
def test_results_unchanged_within_the_newton_tolerance(runs, field, scale):
    _, (plain, pinned) = runs
    a, b = getattr(plain, field), getattr(pinned, field)
    assert a.shape == b.shape
    size = (np.abs(plain.static_wheel_load).max() if scale == "static wheel load"
            else np.abs(a).max())
    assert np.abs(b - a).max() <= RTOL * size, field
