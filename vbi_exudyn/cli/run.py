"""``vbi run``: run a scenario file; results.h5, summary.json and fig3.png in ``--out``.

At the end it prints the check table (:func:`vbi_exudyn.studies.outputs.summary_lines`;
the same table as ``vbi report DIR``) unless ``--quiet``.

``--render`` shows the run in Exudyn's renderer (solver exudyn; needs a display) and
``--solution-file FILE`` writes Exudyn's solution file for
``exudyn.interactive.SolutionViewer`` (``vbi view SCENARIO FILE`` opens it); both are
checked before any work.

``--fig4`` adds fig4.png (the deformed bridge at six instants, the paper's Fig. 4);
``--vtk`` adds fig4.png, bridge.vtu and the deformed-shape series bridge_deformed.pvd.
These are opt-in: the default output set (:data:`vbi_exudyn.studies.outputs.RUN_FILES`)
stays what scripts and tests expect, and the series costs disk space (about 30 kB per
arch frame); at most :data:`MAX_VTK_FRAMES` frames (checked before the solve).

Before any work the output folder is checked (:func:`vbi_exudyn._util.files.check_output_dir`:
not a file, no file among its ancestors, writable). Exit status 3 when the run finished
but its results are invalid (:func:`vbi_exudyn.studies.outputs.invalid_reasons`: broken
rigid contact or a solver flag): the results are kept, summary.json says
``"valid": false`` and why, and one line on stderr says so (the contact warnings before
it unless ``--quiet``). Ctrl-C: ``vbi_exudyn.cli.main`` (exit 130, no summary.json).
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import time
from pathlib import Path

from vbi_exudyn._util.files import check_output_dir
from vbi_exudyn._util.interrupts import raise_if_interrupted
from vbi_exudyn.cli._inputs import read_scenario
from vbi_exudyn.cli._warnings import release_warnings
from vbi_exudyn.errors import InputError
from vbi_exudyn.problem import VBIProblem
from vbi_exudyn.results.result import SimulationResult
from vbi_exudyn.solvers import METHODS, solve
from vbi_exudyn.studies.build import build_problem
from vbi_exudyn.studies.outputs import (
    contact_warnings,
    invalid_reasons,
    member_lines,
    summary_lines,
    write_run_outputs,
)
from vbi_exudyn.studies.run import solve_scenario

__all__ = ["DEFAULT_VTK_STEP", "MAX_VTK_FRAMES", "INVALID", "add_parser", "command",
           "exudyn_extras"]

#: default spacing of the --vtk frames [s] (20 frames per second of simulated time)
DEFAULT_VTK_STEP = 0.05
#: the most --vtk frames a run writes (about 300 MB of arch frames)
MAX_VTK_FRAMES = 10_000
#: exit status of a finished run whose results are invalid (kept and flagged)
INVALID = 3


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``vbi run`` to the sub-command parsers."""
    run = sub.add_parser("run", help="run a scenario: results.h5, summary.json, fig3.png")
    run.add_argument("scenario", help="scenario TOML file")
    run.add_argument("--out", default=None, metavar="DIR",
                     help="output folder (default: results/<scenario name>)")
    run.add_argument("--solver", default=None, choices=list(METHODS),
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
    run.add_argument("--render", action="store_true",
                     help="show the run in Exudyn's renderer (solver exudyn; needs a "
                          "display; press space to start, close the window at the end)")
    run.add_argument("--solution-file", default=None, metavar="FILE",
                     help="write Exudyn's solution file (solver exudyn) for "
                          "exudyn.interactive.SolutionViewer: 'vbi view SCENARIO FILE'")
    run.add_argument("--solution-period", type=float, default=None, metavar="SECONDS",
                     help="time between the solution file's rows [s] (default 0.01)")
    run.set_defaults(func=command)


def _vtk_step(args: argparse.Namespace) -> float:
    """The validated ``--vtk-step`` [s] (InputError before anything is computed)."""
    if args.vtk_step is None:
        return DEFAULT_VTK_STEP
    if not args.vtk:
        raise InputError("--vtk-step: only with --vtk")
    if not (math.isfinite(args.vtk_step) and args.vtk_step > 0):
        raise InputError(f"--vtk-step: must be a positive number of seconds, "
                         f"got {args.vtk_step:g}")
    return args.vtk_step


def _check_vtk_frames(problem: VBIProblem, vtk_step: float) -> None:
    """Refuse a ``--vtk-step`` that gives more than :data:`MAX_VTK_FRAMES` frames over the
    run (before the solve)."""
    duration = problem.n_steps * problem.dt
    frames = math.floor(duration / vtk_step * (1 + 1e-12)) + 1
    if frames > MAX_VTK_FRAMES:
        raise InputError(f"--vtk-step {vtk_step:g}: gives {frames:.3g} frames over the "
                         f"{duration:g} s run; at most {MAX_VTK_FRAMES} (give --vtk-step >= "
                         f"{duration / (MAX_VTK_FRAMES - 1):.3g})")


def exudyn_extras(args: argparse.Namespace, solver: str) -> dict[str, object]:
    """The Exudyn options of ``--render``, ``--solution-file`` and ``--solution-period``,
    checked (InputError before any work): the solver must be exudyn, ``--render`` needs
    a display, the solution file a writable folder."""
    extras: dict[str, object] = {}
    if args.solution_period is not None:
        if args.solution_file is None:
            raise InputError("--solution-period: only with --solution-file")
        if not (math.isfinite(args.solution_period) and args.solution_period > 0):
            raise InputError(f"--solution-period: must be a positive number of seconds, "
                             f"got {args.solution_period:g}")
        extras["solution_period"] = float(args.solution_period)
    if args.solution_file is not None:
        path = Path(args.solution_file)
        if path.is_dir():
            raise InputError(f"--solution-file: {path} is a folder; give a file name")
        check_output_dir(path.parent, "--solution-file")
        extras["solution_file"] = str(path)
    if args.render:
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise InputError("--render: no display (DISPLAY is not set); write "
                             "--solution-file and open it with 'vbi view' where there is one")
        extras["render"] = True
    if extras and solver != "exudyn":
        flag = "--render" if args.render else "--solution-file"
        raise InputError(f"{flag}: needs the exudyn solver (this run uses {solver!r}; "
                         f"add --solver exudyn)")
    return extras


def _write_deformed_outputs(out_dir: Path, problem: VBIProblem, result: SimulationResult,
                            vtk_step: float | None, quiet: bool) -> list[Path]:
    """fig4.png (the paper's Fig. 4: six instants evenly spaced while the train is on the
    bridge, :func:`vbi_exudyn.viz.deformed.paper_instants`) and, with ``vtk_step`` [s],
    bridge.vtu and bridge_deformed.pvd with a frame every ``vtk_step`` over the run (the
    frames in the subfolder bridge_deformed/); returns the paths written."""
    # imported here: the VTK writer (meshio) only for the runs that ask for these files
    from vbi_exudyn.viz.deformed import write_deformed_series, write_fig4

    paths = [write_fig4(out_dir / "fig4.png", problem.fe_model, problem.bridge, result)]
    written = ["fig4.png"]
    if vtk_step is not None:
        start = time.perf_counter()
        mesh, series = write_deformed_series(out_dir, problem.fe_model, problem.bridge,
                                             result, vtk_step)
        paths += [mesh, series]
        written += ["bridge.vtu", f"{series.name} (frames in {series.stem}/, "
                    f"{time.perf_counter() - start:.1f} s)"]
    if not quiet:
        print(f"wrote {', '.join(written)}")
    return paths


def command(args: argparse.Namespace) -> int:
    """Run ``vbi run``; returns the exit status (0, or :data:`INVALID`)."""
    vtk_step = _vtk_step(args)
    scenario = read_scenario(args.scenario)
    solver = args.solver or scenario.solver
    extras = exudyn_extras(args, solver)
    out_dir = Path(args.out) if args.out else Path("results") / scenario.name
    check_output_dir(out_dir, "--out")
    problem = build_problem(scenario)
    if (args.fig4 or args.vtk) and problem.fe_model is None:
        raise InputError(f"{'--vtk' if args.vtk else '--fig4'}: needs the bridge's FE model; "
                         f"{scenario.path} has [bridge] type = {scenario.bridge_type!r} "
                         "(a modal file has no mesh)")
    if args.vtk:
        _check_vtk_frames(problem, vtk_step)
    release_warnings()      # the inputs are checked: their warnings come before the work
    if not args.quiet:
        print(f"{scenario.name}: {problem.n_vehicles} vehicle(s), {problem.bridge.n_modes} "
              f"modes ({problem.bridge.truncation.rule}), {problem.n_steps} steps of "
              f"{problem.dt:g} s, solver {solver}", flush=True)
    if extras:
        options = dataclasses.replace(scenario.solver_options("exudyn"), **extras)
        result = solve(problem, "exudyn", progress=not (args.quiet or args.render),
                       options=options)
    else:
        result = solve_scenario(scenario, problem, solver, progress=not args.quiet)
    raise_if_interrupted()  # a solver that swallowed Ctrl-C: write nothing

    def extra(folder: Path) -> list[Path]:
        if not (args.fig4 or args.vtk):
            return []
        return _write_deformed_outputs(folder, problem, result,
                                       vtk_step if args.vtk else None, args.quiet)

    summary = write_run_outputs(out_dir, scenario, result, extra=extra)
    if not args.quiet:
        print(f"wrote {out_dir / 'results.h5'}, summary.json, fig3.png")
        if "solution_file" in extras:
            print(f"wrote {extras['solution_file']} (view: vbi view {args.scenario} "
                  f"{extras['solution_file']})")
        for line in contact_warnings(result):
            print(line, file=sys.stderr)
        print("\n".join(summary_lines(summary) + member_lines(summary)))
    reasons = invalid_reasons(result)
    if reasons:
        print(f"vbi run: results INVALID (kept in {out_dir}, \"valid\": false in "
              f"summary.json): {'; '.join(reasons)}", file=sys.stderr)
        return INVALID
    return 0
