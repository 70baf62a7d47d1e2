"""The paper's arch under a train of your own, built in Python (no scenario file).

Three Pioneer M vehicles (one every 25 m) at 250 km/h over the paper's steel-truss arch
on a smooth track, solved with the condensed solver. Writes results.h5, fig3.png and
summary.json (the check table) into OUT_DIR and prints the check table::

    python scenarios/examples/arch_custom_train.py OUT_DIR [--quick]

Without ``--quick``: every mode up to 25 Hz and dt = 1 ms (as the paper scenarios);
with it: 12 modes and dt = 5 ms (a few seconds).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import vbi_exudyn as vbi

SPEED_KMH = 250.0
N_VEHICLES = 3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=Path, help="output folder (created)")
    parser.add_argument("--quick", action="store_true", help="a small, coarse run")
    args = parser.parse_args()
    n_modes, f_max_hz, dt = (12, None, 0.005) if args.quick else (None, 25.0, 0.001)

    bridge = vbi.build_arch_bridge()          # the default (paper) arch parameters
    # modes with the paper's damping: Rayleigh, 5 % on modes 1 and 2
    modes = vbi.arch_modal_analysis(bridge, n_modes=n_modes, f_max_hz=f_max_hz)
    train = vbi.paper_train(N_VEHICLES)       # pioneer_m vehicles, 25 m apart
    speed = SPEED_KMH / 3.6                   # [m/s]
    # the first axle starts 0.5 s of travel before the bridge, on rigid flat ground
    problem = vbi.arch_problem(bridge, modes, train, speed, dt, run_in=0.5 * speed)
    result = vbi.solve(problem, "condensed")

    args.out_dir.mkdir(parents=True, exist_ok=True)
    vbi.write_result(args.out_dir / "results.h5", result)
    vbi.fig3(result, args.out_dir / "fig3.png",
             title=f"{N_VEHICLES} Pioneer M at {SPEED_KMH:g} km/h (condensed)")
    rows = vbi.check_table(result)
    summary = {"speed_kmh": SPEED_KMH, "n_vehicles": N_VEHICLES, "solver": result.solver,
               "checks": [row.as_dict() for row in rows]}
    (args.out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(vbi.format_table(rows))
    print(f"wrote {args.out_dir / 'results.h5'}, fig3.png, summary.json")


if __name__ == "__main__":
    main()
