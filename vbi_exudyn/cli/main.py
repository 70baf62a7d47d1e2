"""The ``vbi`` command line.

Sub-commands
------------
``vbi modal``    modal table of the arch (or a benchmark beam; ``--vtk FILE`` writes VTK).
``vbi run``      run a scenario file: results.h5, summary.json and fig3.png in --out DIR;
                 ``--fig4`` adds fig4.png (the deformed bridge at six instants, the
                 paper's Fig. 4), ``--vtk`` adds fig4.png, bridge.vtu and the
                 deformed-shape series bridge_deformed.pvd.
``vbi compare``  run a scenario with both solvers: overlay figure and table of differences.
``vbi vehicle``  eigen-analysis of a library vehicle with wheelsets held on rigid rails.
``vbi sweep``    run a parametric sweep file (:mod:`vbi_exudyn.sweep`): one JSON per case,
                 sweep.csv, sweep.json and (speed sweeps) fig5.png in --out DIR; exit
                 status 1 if a case failed.

Bad input (an :class:`~vbi_exudyn.errors.InputError` or
:class:`~bridge_fem.errors.FEModelError`) prints one line to stderr and exits with
status 2, with no traceback.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bridge_fem.errors import FEModelError
from vbi_exudyn.errors import InputError


def _cmd_modal(args: argparse.Namespace) -> None:
    from vbi_exudyn.modal_cli import run_modal

    print(run_modal(bridge=args.bridge, n_modes=args.modes, vtk_path=args.vtk))


def _cmd_vehicle(args: argparse.Namespace) -> None:
    from vbi_exudyn.vehicle_modes import format_vehicle_modes

    print(format_vehicle_modes(args.name))


def _write_outputs(out_dir: Path, scenario, result, quiet: bool) -> None:
    from vbi_exudyn.jsonout import json_text
    from vbi_exudyn.plots import fig3
    from vbi_exudyn.result import write_result
    from vbi_exudyn.safety import contact_events, safety_summary

    out_dir.mkdir(parents=True, exist_ok=True)
    span = None
    summary = {"scenario": str(scenario.path), "solver": result.solver, "seed": result.seed,
               "steps": result.n_steps, "simulated_time": float(result.time[-1]),
               "wall_time": result.wall_time, "versions": result.versions,
               "indices": safety_summary(result, span=span)}
    write_result(out_dir / "results.h5", result)
    tmp = out_dir / ".summary.json.tmp"
    tmp.write_text(json_text(summary, indent=2))
    tmp.replace(out_dir / "summary.json")
    wind_on = scenario.wind is not None and scenario.wind["mean_speed"] > 0
    fig3(result, out_dir / "fig3.png", title=f"{scenario.name} ({result.solver})",
         lateral=wind_on)
    events = contact_events(result)
    if not quiet:
        idx = summary["indices"]
        for key in ("derailment_factor", "offload_factor", "carbody_vertical_acceleration",
                    "carbody_lateral_acceleration"):
            e = idx[key]
            peak = "undefined" if e["peak"] is None else f"{e['peak']:.4g}"
            print(f"{key:<32} {peak} (limit {e['limit']}) {'ok' if e['ok'] else 'EXCEEDED'}")
        uz = [k for k in idx if k.startswith("bridge_") and k.endswith("uz_displacement")]
        for key in uz:
            print(f"{key:<32} {idx[key]['peak'] * 1e3:.3f} mm")
        print(f"wrote {out_dir / 'results.h5'}, summary.json, fig3.png")
    unloading = [e for e in events if e.kind == "unloading"]
    sliding = [e for e in events if e.kind == "sliding"]
    for event in (unloading[:5] + sliding[:5]):
        print(f"warning: rigid contact broken: {event.describe()}", file=sys.stderr)
    if len(events) > 10:
        print(f"warning: {len(unloading)} unloading and {len(sliding)} sliding steps in all "
              "(see summary.json)", file=sys.stderr)


#: default spacing of the --vtk frames [s] (20 frames per second of simulated time)
DEFAULT_VTK_STEP = 0.05


def _vtk_step(args: argparse.Namespace) -> float:
    """The validated ``--vtk-step`` [s] (InputError before anything is computed)."""
    import math

    if args.vtk_step is None:
        return DEFAULT_VTK_STEP
    if not args.vtk:
        raise InputError("--vtk-step: only with --vtk")
    if not (math.isfinite(args.vtk_step) and args.vtk_step > 0):
        raise InputError(f"--vtk-step: must be a positive number of seconds, "
                         f"got {args.vtk_step:g}")
    return args.vtk_step


def _write_deformed_outputs(out_dir: Path, problem, result, vtk_step: float | None,
                            quiet: bool) -> None:
    """fig4.png (the paper's Fig. 4: the deformed bridge at six instants evenly spaced
    while the train is on it, :func:`vbi_exudyn.deformed.paper_instants`) and, with
    ``vtk_step`` [s], bridge.vtu and bridge_deformed.pvd with a frame every ``vtk_step``
    over the whole run.

    These are opt-in (``--fig4``, ``--vtk``): the default output set of ``vbi run``
    (results.h5, summary.json, fig3.png) stays what scripts and tests expect, and the
    series costs disk space (about 30 kB per arch frame)."""
    import time

    from vbi_exudyn.deformed import write_deformed_series, write_fig4

    write_fig4(out_dir / "fig4.png", problem.fe_model, problem.bridge, result)
    written = ["fig4.png"]
    if vtk_step is not None:
        start = time.perf_counter()
        _, series = write_deformed_series(out_dir, problem.fe_model, problem.bridge,
                                          result, vtk_step)
        written += ["bridge.vtu", f"{series.name} ({time.perf_counter() - start:.1f} s)"]
    if not quiet:
        print(f"wrote {', '.join(written)}")


def _cmd_run(args: argparse.Namespace) -> None:
    from vbi_exudyn.scenario import build_problem, load_scenario, solve

    vtk_step = _vtk_step(args)
    scenario = load_scenario(args.scenario)
    solver = args.solver or scenario.solver
    out_dir = Path(args.out) if args.out else Path("results") / scenario.name
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"--out {out_dir}: exists and is not a folder")
    problem = build_problem(scenario)
    if not args.quiet:
        print(f"{scenario.name}: {problem.n_vehicles} vehicle(s), {problem.bridge.n_modes} "
              f"modes ({problem.bridge.truncation.rule}), {problem.n_steps} steps of "
              f"{problem.dt:g} s, solver {solver}", flush=True)
    result = solve(problem, solver, progress=not args.quiet)
    _write_outputs(out_dir, scenario, result, args.quiet)
    if args.fig4 or args.vtk:
        _write_deformed_outputs(out_dir, problem, result, vtk_step if args.vtk else None,
                                args.quiet)


def _cmd_compare(args: argparse.Namespace) -> None:
    from vbi_exudyn.compare import compare_results, format_comparison
    from vbi_exudyn.plots import overlay
    from vbi_exudyn.scenario import build_problem, load_scenario, solve

    scenario = load_scenario(args.scenario)
    out_dir = Path(args.out) if args.out else Path("results") / f"{scenario.name}_compare"
    problem = build_problem(scenario)
    exudyn = solve(problem, "exudyn", progress=not args.quiet)
    condensed = solve(problem, "condensed", progress=not args.quiet)
    rows = compare_results(exudyn, condensed)
    out_dir.mkdir(parents=True, exist_ok=True)
    overlay([exudyn, condensed], out_dir / "compare.png")
    tmp = out_dir / ".compare.json.tmp"
    from vbi_exudyn.jsonout import json_text

    tmp.write_text(json_text({"scenario": str(scenario.path), "rows": rows,
                              "wall_time": {"exudyn": exudyn.wall_time,
                                            "condensed": condensed.wall_time}}, indent=2))
    tmp.replace(out_dir / "compare.json")
    print(format_comparison(rows, ("exudyn", "condensed")))
    print(f"wrote {out_dir / 'compare.png'} and compare.json")


def _cmd_sweep(args: argparse.Namespace) -> int:
    from vbi_exudyn.sweep import SweepAborted, load_sweep, run_sweep

    sweep = load_sweep(args.sweep)
    out_dir = Path(args.out) if args.out else Path("results") / sweep.name
    log = (lambda message: None) if args.quiet else (lambda message: print(message, flush=True))
    try:
        result = run_sweep(sweep, out_dir, workers=args.workers, force=args.force,
                           save_results=args.save_results, progress=not args.quiet, log=log)
    except SweepAborted as exc:
        print(f"vbi sweep: error: {exc}", file=sys.stderr)
        return 1
    if sweep.is_speed_sweep and len(result.failed) < len(result.records):
        for name, scale, unit in (("midspan_uz_max", 1e3, "mm"),
                                  ("carbody_az_max_vehicle1", 1.0, "m/s2")):
            best = result.peak_case(name)
            if best.peaks[name] > 0:  # moving forces have no car body
                log(f"largest {name}: {best.peaks[name] * scale:.4g} {unit} at "
                    f"{best.case.value('run.speed_kmh'):g} km/h")
    log(f"wrote {out_dir / 'cases'}/ ({len(result.records)} cases), "
        + ", ".join(path.name for path in result.files))
    for record in result.failed:
        print(f"vbi sweep: case {record.case.case_id} failed: {record.reason}", file=sys.stderr)
    if result.failed:
        print(f"vbi sweep: {len(result.failed)} of {len(result.records)} cases failed",
              file=sys.stderr)
        return 1
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="vbi", description="3D vehicle-bridge interaction")
    sub = parser.add_subparsers(dest="command", required=True)

    modal = sub.add_parser("modal", help="print the modal table of a bridge")
    modal.add_argument("--bridge", default="arch",
                       choices=["arch", "arch-realistic", "simple", "continuous"],
                       help="the paper's arch (default; equivalent model fitted to the "
                            "paper's modes), the same arch with physical stiffness and "
                            "mass, or a benchmark beam bridge")
    modal.add_argument("--modes", type=int, default=20, help="number of modes (default 20)")
    modal.add_argument("--vtk", default=None, metavar="FILE",
                       help="write mesh (FILE.vtu) and mode shapes (FILE_modes.pvd series)")
    modal.set_defaults(func=_cmd_modal)

    run = sub.add_parser("run", help="run a scenario: results.h5, summary.json, fig3.png")
    run.add_argument("scenario", help="scenario TOML file")
    run.add_argument("--out", default=None, metavar="DIR",
                     help="output folder (default: results/<scenario name>)")
    run.add_argument("--solver", default=None, choices=["exudyn", "condensed"],
                     help="override the scenario's solver")
    run.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    run.add_argument("--fig4", action="store_true",
                     help="also write fig4.png: the deformed bridge at six instants while "
                          "the train is on it (the paper's Fig. 4)")
    run.add_argument("--vtk", action="store_true",
                     help="also write fig4.png, bridge.vtu and the deformed-shape series "
                          "bridge_deformed.pvd (ParaView: Warp By Vector 'displacement')")
    run.add_argument("--vtk-step", type=float, default=None, metavar="SECONDS",
                     help=f"spacing of the --vtk frames [s] (default {DEFAULT_VTK_STEP:g})")
    run.set_defaults(func=_cmd_run)

    compare = sub.add_parser("compare", help="run both solvers and compare them")
    compare.add_argument("scenario", help="scenario TOML file")
    compare.add_argument("--out", default=None, metavar="DIR",
                         help="output folder (default: results/<scenario name>_compare)")
    compare.add_argument("--quiet", action="store_true", help="no progress bars")
    compare.set_defaults(func=_cmd_compare)

    vehicle = sub.add_parser("vehicle", help="eigen-analysis of a library vehicle")
    vehicle.add_argument("name", help="vehicle name in the library (e.g. pioneer_m)")
    vehicle.set_defaults(func=_cmd_vehicle)

    sweep = sub.add_parser("sweep", help="run a parametric sweep: one JSON per case, "
                                         "sweep.csv, sweep.json, fig5.png")
    sweep.add_argument("sweep", help="sweep TOML file ([sweep] scenario, [sweep.vary])")
    sweep.add_argument("--out", default=None, metavar="DIR",
                       help="output folder (default: results/<sweep name>); cases already "
                            "in it are skipped")
    sweep.add_argument("--workers", type=int, default=None, metavar="N",
                       help="process pool size (default: [sweep] workers of the file)")
    sweep.add_argument("--force", action="store_true", help="recompute every case")
    sweep.add_argument("--save-results", action="store_true",
                       help="also write each case's results as cases/<case_id>.h5")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar or messages")
    sweep.set_defaults(func=_cmd_sweep)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        status = args.func(args)
    except (InputError, FEModelError) as exc:
        print(f"vbi {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head`: not an error
        sys.stderr.close()
        return 0
    return status or 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
