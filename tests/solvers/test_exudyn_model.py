"""The Exudyn model for Exudyn users (build_exudyn_model): named items, vehicles in the
ground frame, the user's own sensors and settings, the solution file read back by
Exudyn's loader, the deck graphics against X + s Φ q, and (under Xvfb, -m slow) a
rendered frame that is not blank."""
import os
import shutil
import subprocess
import sys
import textwrap

import exudyn as exu
import numpy as np
import pytest
from exudyn import itemInterface as ei
from exudyn.utilities import LoadSolutionFile

from bridge_fem.assembly import DOF_PER_NODE
from vbi_exudyn.errors import SolverError
from vbi_exudyn.problem import beam_problem
from vbi_exudyn.solvers import solve
from vbi_exudyn.solvers.exudyn import ExudynOptions, build_exudyn_model
from vbi_exudyn.solvers.exudyn.graphics import DeckGraphics, body_graphics
from vbi_exudyn.vehicles import dof_index
from vbi_exudyn.vehicles.dofs import BODY_KEYS
from vbi_exudyn.vehicles.trains import paper_train

SPEED = 25.0          # [m/s]
DT = 2e-3             # [s]


@pytest.fixture(scope="module")
def two_vehicles(beam, beam_modes):
    """Two 31-DOF vehicles at 90 km/h over the 25 m beam (rail foundation on)."""
    return beam_problem(beam, beam_modes, paper_train(2), speed=SPEED, dt=DT, run_in=2.0)


def _names(mbs, kind):
    count = {"Node": mbs.systemData.NumberOfNodes, "Object": mbs.systemData.NumberOfObjects,
             "Marker": mbs.systemData.NumberOfMarkers, "Load": mbs.systemData.NumberOfLoads}
    get = getattr(mbs, f"Get{kind}")
    return [get(i)["name"] for i in range(count[kind]())]


@pytest.mark.parametrize("kind", ["Node", "Object", "Marker", "Load"])
def test_every_item_is_named_once(two_vehicles, kind):
    mbs = build_exudyn_model(two_vehicles).mbs
    names = _names(mbs, kind)
    assert len(set(names)) == len(names)
    default = [n for n in names if n.lower().startswith(kind.lower()) and n[len(kind):].isdigit()]
    assert default == []


@pytest.mark.parametrize("name", ["bridge", "train_motion", "vehicle1_carbody",
                                  "vehicle2_wheelset4", "vehicle2_bogie1",
                                  "vehicle1_axle3_ground", "vehicle2_axle4_bridge"])
def test_objects_found_by_name(two_vehicles, name):
    mbs = build_exudyn_model(two_vehicles).mbs
    assert mbs.GetObject(mbs.GetObjectNumber(name))["name"] == name


@pytest.fixture(scope="module")
def sensor_run(two_vehicles):
    """build_exudyn_model with a sensor of the user's own on vehicle 2's car body (its
    displacement, stored internally), run: (simulation, sensor, result)."""
    sim = build_exudyn_model(two_vehicles)
    carbody = sim.mbs.GetNodeNumber("vehicle2_carbody")
    sensor = sim.mbs.AddSensor(ei.SensorNode(
        nodeNumber=carbody, storeInternal=True, writeToFile=False,
        outputVariableType=exu.OutputVariableType.Displacement))
    sim.settings.solution.sensors.active = True
    return sim, sensor, sim.run()


@pytest.fixture(scope="module")
def solution_file_run(two_vehicles, tmp_path_factory):
    """solve(..., "exudyn") writing Exudyn's solution file: (path, a model of the same
    problem for its coordinate numbering, result)."""
    path = tmp_path_factory.mktemp("solution") / "solution" / "run.txt"
    result = solve(two_vehicles, "exudyn", options=ExudynOptions(solution_file=str(path)))
    return path, build_exudyn_model(two_vehicles).model, result


def test_own_sensor_and_ground_frame_positions(two_vehicles, sensor_run):
    """A sensor the user adds records the car body's z as the result does; the bodies
    travel with the train: wheelset centres above their contact points in the ground
    frame, at the rails' lateral position."""
    sim, sensor, result = sensor_run
    mbs = sim.mbs
    data = mbs.GetSensorStoredData(sensor)           # t, dx, dy, dz every writePeriod
    rows = np.rint(data[:, 0] / DT).astype(int)
    assert data.shape[0] > 100 and rows[-1] == two_vehicles.n_steps
    z = result.vehicle_displacement[rows, 1, dof_index("carbody", None, "z")]
    np.testing.assert_allclose(data[:, 3], z, rtol=0, atol=1e-12)
    # x displacement = the train's travel
    np.testing.assert_allclose(data[:, 1], SPEED * data[:, 0], rtol=1e-12, atol=1e-9)
    for j in (1, 2):
        for a in (1, 4):
            node = mbs.GetNodeNumber(f"vehicle{j}_wheelset{a}")
            p = mbs.GetNodeOutput(node, exu.OutputVariableType.Position)
            assert p[0] == pytest.approx(result.contact_x[-1, j - 1, a - 1], abs=1e-9)
            assert p[1] == pytest.approx(two_vehicles.track.left.y, abs=1e-6)


def test_same_result_as_the_solver(sensor_run, solution_file_run):
    """build_exudyn_model(...).run() (with a sensor) is what solve(..., 'exudyn') (with a
    solution file) returns: neither changes the numbers."""
    a, b = sensor_run[2], solution_file_run[2]
    np.testing.assert_array_equal(a.wheel_normal_force, b.wheel_normal_force)
    np.testing.assert_array_equal(a.modal_displacement, b.modal_displacement)


def test_solution_file_read_by_exudyn(solution_file_run):
    """The solution file Exudyn writes (vbi run --solution-file) loads with Exudyn's
    LoadSolutionFile; its rows are the run's states every 10 ms."""
    path, model, result = solution_file_run
    sol = LoadSolutionFile(str(path), verbose=False)
    assert sol["columnsExported"][0] == model.mbs.systemData.ODE2Size() == sol["nColumns"]
    data = sol["data"]
    times = data[:, 0]
    np.testing.assert_allclose(np.diff(times), 0.01, rtol=1e-9)
    assert times[0] == 0.0 and times[-1] == pytest.approx(result.time[-1], abs=1e-9)
    rows = np.rint(times / DT).astype(int)
    index = model.dof_index[0, dof_index("carbody", None, "z")]
    np.testing.assert_allclose(data[:, 1 + index],
                               result.vehicle_displacement[rows, 0,
                                                           dof_index("carbody", None, "z")],
                               rtol=0, atol=1e-9)


def test_interrupted_run_leaves_no_solution_file(two_vehicles, tmp_path, monkeypatch):
    """Ctrl-C during the integration: KeyboardInterrupt, and neither the solution file
    nor a temporary of it is left (Exudyn wrote to a temporary beside it)."""
    path = tmp_path / "run.txt"
    sim = build_exudyn_model(two_vehicles, ExudynOptions(solution_file=str(path)))
    update = sim.model.update_loads

    def interrupt_at_half(t):
        if t > 0.5:
            raise KeyboardInterrupt
        update(t)

    monkeypatch.setattr(sim.model, "update_loads", interrupt_at_half)
    with pytest.raises(KeyboardInterrupt):
        sim.run()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("entry", ["build_exudyn_model", "solve"])
def test_rail_end_warning_names_the_callers_line(beam, beam_modes, entry):
    """The warning about bare rail ends points at the line that called the API."""
    problem = beam_problem(beam, beam_modes, paper_train(1), speed=SPEED, dt=0.01,
                           run_in=0.5, rail_foundation=None, rail_transition_length=0.0)
    with pytest.warns(UserWarning, match="rail_transition_length is 0") as caught:
        if entry == "solve":
            solve(problem, "exudyn")
        else:
            build_exudyn_model(problem)
    assert {w.filename for w in caught if "rail_transition" in str(w.message)} == {__file__}


def test_changed_time_stepping_is_refused(two_vehicles):
    sim = build_exudyn_model(two_vehicles)
    sim.settings.timeIntegration.numberOfSteps = 10
    with pytest.raises(SolverError, match="settings.timeIntegration: must keep"):
        sim.run()


def test_deck_graphics_is_reference_plus_scaled_modal_displacement(two_vehicles):
    """The drawn nodes are X + s Φ_t q: checked node by node against the FE model's
    coordinates and the translational rows of Φ."""
    problem = two_vehicles
    model, phi = problem.fe_model, problem.bridge.phi
    q = np.random.default_rng(3).normal(size=problem.bridge.n_modes) * 1e-3
    deck = DeckGraphics(problem, node=0, scale=50.0)
    points = deck.points(q)
    for node in (0, 7, model.n_nodes - 1):
        u = phi[DOF_PER_NODE * node:DOF_PER_NODE * node + 3] @ q
        np.testing.assert_allclose(points[node], model.nodes[node] + 50.0 * u, rtol=1e-13)
    kinds = [g["type"] for g in deck.graphics(q)]
    assert "Line" in kinds


@pytest.mark.parametrize("key", BODY_KEYS)
def test_every_body_has_graphics(key):
    vehicle = paper_train(1).vehicles[0]
    assert body_graphics(vehicle, key)


FRAME_SCRIPT = textwrap.dedent("""
    import sys
    import numpy as np
    from bridge_fem.modal import modal_analysis
    from bridge_fem.simple import simply_supported_beam
    from vbi_exudyn.problem import beam_problem
    from vbi_exudyn.solvers.exudyn import build_exudyn_model, render_frame
    from vbi_exudyn.vehicles.trains import paper_train
    beam = simply_supported_beam()
    modes = modal_analysis(beam.model, n_modes=None, f_max_hz=60.0,
                           deck_nodes=beam.deck_nodes)
    problem = beam_problem(beam, modes, paper_train(1), speed=25.0, dt=2e-3, run_in=2.0)
    sim = build_exudyn_model(problem)
    sim.run()
    image = render_frame(sim.SC, sys.argv[1])
    np.save(sys.argv[1] + ".npy", image)
""")


@pytest.mark.slow    # a subprocess under Xvfb; CI's slow run
@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="no xvfb-run on this machine")
def test_rendered_frame_is_not_blank(tmp_path):
    """Exudyn's renderer under Xvfb: the frame after the run shows the bridge and the
    vehicle (many non-background pixels in several colours), not a blank window."""
    png = tmp_path / "frame.png"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    run = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", sys.executable,
                          "-c", FRAME_SCRIPT, str(png)], capture_output=True, text=True,
                         timeout=240, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    assert png.stat().st_size > 10_000
    image = np.load(str(png) + ".npy")
    assert image.shape == (720, 1280, 3)
    body = image[100:650]                      # without the text lines at top and bottom
    drawn = np.any(body < 235, axis=2)         # not the white background
    assert drawn.mean() > 0.01
    colours = np.unique(body[drawn].reshape(-1, 3) // 32, axis=0)
    assert len(colours) >= 5
