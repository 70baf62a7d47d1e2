"""One scenario, both solvers: the Exudyn engine against the condensed solver.

Builds the problem of a scenario once (default: the paper's one vehicle at 300 km/h over
the arch, scenarios/paper_fig3_single.toml), solves it with "exudyn" and "condensed",
writes exudyn.h5 and condensed.h5 into OUT_DIR, and prints the comparison of the Fig. 3
histories (peaks, NRMSE) and the largest midspan deflection difference::

    python scenarios/examples/compare_solvers.py OUT_DIR [--quick] [--scenario FILE]

``--quick``: 12 modes and dt = 5 ms instead of the scenario's own.
"""
import argparse
from pathlib import Path

import numpy as np

import vbi_exudyn as vbi

DEFAULT = Path(__file__).resolve().parents[1] / "paper_fig3_single.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=Path, help="output folder (created)")
    parser.add_argument("--quick", action="store_true", help="a small, coarse run")
    parser.add_argument("--scenario", type=Path, default=DEFAULT, help="scenario file")
    args = parser.parse_args()
    scenario = vbi.load_scenario(args.scenario)
    if args.quick:
        scenario = vbi.override_scenario(scenario, {"bridge.n_modes": 12, "run.dt": 0.005})
    problem = vbi.build_problem(scenario)      # one problem: the solvers see the same input
    args.out_dir.mkdir(parents=True, exist_ok=True)
    results = {}
    for name in ("exudyn", "condensed"):      # each with its [solver.<name>] options
        results[name] = vbi.solve_scenario(scenario, problem, name)
        vbi.write_result(args.out_dir / f"{name}.h5", results[name])
    exudyn, condensed = results["exudyn"], results["condensed"]
    print(vbi.format_comparison(vbi.compare_results(condensed, exudyn),
                                ("condensed", "exudyn")))
    point = "midspan_uz"                       # the deck centre at midspan, every bridge
    uz_exudyn, uz_condensed = exudyn.bridge_point(point)[0], condensed.bridge_point(point)[0]
    difference = np.abs(uz_condensed - uz_exudyn).max()
    peak = np.abs(uz_exudyn).max()
    print(f"midspan deflection ({point}): peak {1e3 * peak:.4f} mm (exudyn), largest "
          f"difference {1e3 * difference:.3g} mm ({difference / peak:.3%} of the peak)")


if __name__ == "__main__":
    main()
