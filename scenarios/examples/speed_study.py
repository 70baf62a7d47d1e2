"""A speed study in a loop: build, solve and keep the peaks of each run.

The paper's ten vehicles over the arch (scenarios/paper_fig3_ten.toml, condensed solver)
at 150 to 350 km/h; prints a table of the peak midspan deflection, deck acceleration and
wheel unloading per speed and writes it as speed_study.csv into OUT_DIR. (``vbi sweep``
runs such a study from a sweep file, in parallel and resumable.)

    python scenarios/examples/speed_study.py OUT_DIR [--quick]

``--quick``: one vehicle at 250 and 300 km/h, 12 modes, dt = 5 ms.
"""
import argparse
import csv
from pathlib import Path

import numpy as np

import vbi_exudyn as vbi

SCENARIOS = Path(__file__).resolve().parents[1]
COLUMNS = ("speed_kmh", "deflection_mm", "deck_acceleration_m_s2", "wheel_unloading")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=Path, help="output folder (created)")
    parser.add_argument("--quick", action="store_true", help="a small, coarse run")
    args = parser.parse_args()
    base = vbi.load_scenario(SCENARIOS / "paper_fig3_ten.toml")
    speeds = np.arange(150.0, 351.0, 25.0)
    changes = {"run.solver": "condensed"}
    if args.quick:
        speeds = np.array([250.0, 300.0])
        changes.update({"train.n_vehicles": 1, "bridge.n_modes": 12, "run.dt": 0.005})
    rows = []
    for speed in speeds:
        scenario = vbi.override_scenario(base, {**changes, "run.speed_kmh": float(speed)})
        result = vbi.solve_scenario(scenario, vbi.build_problem(scenario))
        uz, az = result.bridge_point("midspan_uz")
        unloading = vbi.find_row(vbi.check_table(result), "wheel_unloading").value
        rows.append((speed, 1e3 * np.abs(uz).max(), np.abs(az).max(), unloading))
        print(f"{speed:g} km/h done", flush=True)
    print(" ".join(f"{c:>22}" for c in COLUMNS))
    for row in rows:
        print(" ".join(f"{v:>22.4g}" for v in row))
    args.out_dir.mkdir(parents=True, exist_ok=True)
    with open(args.out_dir / "speed_study.csv", "w", newline="") as file:
        writer = csv.writer(file)
        writer.writerow(COLUMNS)
        writer.writerows([f"{v:.6g}" for v in row] for row in rows)
    print(f"wrote {args.out_dir / 'speed_study.csv'}")


if __name__ == "__main__":
    main()
