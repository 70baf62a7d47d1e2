"""The paper's arch under a train of your own, built in Python (no scenario file).

Three Pioneer M vehicles (one every 25 m) at 250 km/h over the paper's steel-truss arch
on a smooth track, solved with the condensed solver. Writes the standard outputs of a
run, results.h5, fig3.png and summary.json (the check table), into OUT_DIR (no scenario
file needed) and prints the check table::

    python scenarios/examples/arch_custom_train.py OUT_DIR [--quick]

Without ``--quick``: every mode up to 25 Hz and dt = 1 ms (as the paper scenarios);
with it: 12 modes and dt = 5 ms (a few seconds). The modes are computed once and then
read from the modal cache (``$VBI_CACHE_DIR``, else ~/.cache/vbi-exudyn).
"""
from __future__ import annotations

import argparse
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
    # modes with the paper's damping (Rayleigh, 5 % on modes 1 and 2), through the cache
    modes = vbi.cached_modal_analysis(bridge, n_modes=n_modes, f_max_hz=f_max_hz)
    train = vbi.paper_train(N_VEHICLES)       # pioneer_m vehicles, 25 m apart
    speed = SPEED_KMH / 3.6                   # [m/s]
    # run_in: the FIRST axle starts 0.5 s of travel before the bridge, on rigid ground
    problem = vbi.arch_problem(bridge, modes, train, speed, dt, run_in=0.5 * speed)
    result = vbi.solve(problem, "condensed")

    # scenario None: a problem built in Python; the summary holds the check table
    vbi.write_run_outputs(args.out_dir, None, result,
                          title=f"{N_VEHICLES} Pioneer M at {SPEED_KMH:g} km/h")
    print(vbi.format_table(vbi.check_table(result)))
    print(f"wrote {args.out_dir / 'results.h5'}, fig3.png, summary.json")


if __name__ == "__main__":
    main()
