"""The Exudyn model for Exudyn users: your own sensor and Exudyn's solution file.

Two Pioneer M vehicles at 200 km/h over the 25 m beam (or --scenario FILE): the model
from vbi.build_exudyn_model (named items, graphics, vehicles in the ground frame), a
sensor on vehicle 1's car body, the solution file, then the run::

    python scenarios/examples/exudyn_model.py OUT_DIR [--quick] [--scenario FILE]
    vbi view SCENARIO OUT_DIR/solution.txt     # replay in exudyn.interactive.SolutionViewer
"""
import argparse
import dataclasses
from pathlib import Path

import exudyn as exu
from exudyn import itemInterface as ei

import vbi_exudyn as vbi

BEAM = """[bridge]\ntype = "simple"\nn_modes = 5\n[train]\nkind = "paper"
vehicle = "pioneer_m"\nn_vehicles = 2\n[run]\nspeed_kmh = 200.0\ndt = 0.002
[irregularity]\nspectrum = "german_low"\nseed = 3\n"""

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("out_dir", type=Path, help="output folder (created)")
parser.add_argument("--quick", action="store_true", help="(the beam run is quick anyway)")
parser.add_argument("--scenario", type=Path, default=None, help="scenario file")
args = parser.parse_args()
scenario = vbi.load_scenario(args.scenario) if args.scenario else vbi.parse_scenario(BEAM)
problem = vbi.build_problem(scenario)
options = dataclasses.replace(scenario.solver_options("exudyn"),
                              solution_file=str(args.out_dir / "solution.txt"))
sim = vbi.build_exudyn_model(problem, options)   # sim.mbs, sim.settings, sim.updater
carbody = sim.mbs.GetNodeNumber("vehicle1_carbody")
sensor = sim.mbs.AddSensor(ei.SensorNode(
    nodeNumber=carbody, storeInternal=True, writeToFile=False,
    outputVariableType=exu.OutputVariableType.Position))
sim.settings.solution.sensors.active = True
result = sim.run()                               # the result of vbi.solve(problem, "exudyn")
t, x, y, z = sim.mbs.GetSensorStoredData(sensor).T
print(f"vehicle 1 car body: x from {x[0]:.1f} m to {x[-1]:.1f} m in {t[-1]:.2f} s, "
      f"z between {z.min():.4f} and {z.max():.4f} m")
uz = result.bridge_point("midspan_uz")[0]
print(f"peak midspan deflection: {1e3 * abs(uz).max():.3f} mm")
print(f"wrote {args.out_dir / 'solution.txt'}")
