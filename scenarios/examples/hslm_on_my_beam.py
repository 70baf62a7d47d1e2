"""HSLM-A4 over a two-span beam of your own: a beam file and a scenario text.

Writes my_beam.toml (20 m + 20 m, continuous; format: bridge_fem/beam_file.py) and
scenario.toml into OUT_DIR, runs them (HSLM-A4 axle loads at 300 km/h, condensed solver),
writes results.h5 and prints the peaks at midspan of span 1: deflection, deck acceleration,
bending moment (``[[output.member]]``). ``--quick``: 4 modes, dt = 5 ms (else 30 Hz, 1 ms).
"""
import argparse
from pathlib import Path

import numpy as np

import vbi_exudyn as vbi

BEAM = """[beam]
spans = [20.0, 20.0]
segment = [{EI = 3.0e10, mass = 9000.0, ballast_mass = 6000.0}]   # [N m2], [kg/m]
"""
SCENARIO = """[bridge]
type = "beam"
file = "my_beam.toml"
damping = "modal"
material = "prestressed_concrete"   # EN 1991-2 Table 6.6 zeta
{modes}
[train]
kind = "axle_loads"
train = "hslm_a4"
[run]
speed_kmh = 300.0
dt = {dt}
solver = "condensed"
[[output.member]]
name = "span1_mid"
group = "girder"
x = 10.0
forces = ["My"]
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=Path, help="output folder (created)")
    parser.add_argument("--quick", action="store_true", help="a small, coarse run")
    args = parser.parse_args()
    modes, dt = ("n_modes = 4", 0.005) if args.quick else ("modes_cutoff_hz = 30.0", 0.001)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    (args.out_dir / "my_beam.toml").write_text(BEAM)
    (args.out_dir / "scenario.toml").write_text(SCENARIO.format(modes=modes, dt=dt))
    scenario = vbi.load_scenario(args.out_dir / "scenario.toml")  # files resolve beside it
    result = vbi.run_scenario(scenario)
    vbi.write_result(args.out_dir / "results.h5", result)
    uz, az = result.bridge_point("midspan_uz")
    print(f"peak midspan deflection: {1e3 * np.abs(uz).max():.3f} mm")
    print(f"peak midspan deck acceleration: {np.abs(az).max():.3f} m/s2")
    print(f"peak midspan bending moment My: "    # sagging: My < 0
          f"{1e-3 * np.abs(result.member('span1_mid_My')).max():.1f} kN m")


if __name__ == "__main__":
    main()
