"""``vbi view SCENARIO SOLUTION_FILE``: replay a run's Exudyn solution file
(``vbi run --solver exudyn --solution-file FILE``) in ``exudyn.interactive.SolutionViewer``.

The viewer needs the model the file was written from: it is rebuilt from the scenario
(:func:`~vbi_exudyn.solvers.exudyn.build_exudyn_model`, with the scenario's Exudyn
options), and the file's column count is checked against it before the window opens.
``--frame PNG`` instead writes one image of the row nearest ``--time`` (no window; needs a
display such as Xvfb).
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

from vbi_exudyn._util.files import check_output_dir
from vbi_exudyn.cli._inputs import read_scenario
from vbi_exudyn.cli._warnings import release_warnings
from vbi_exudyn.errors import InputError
from vbi_exudyn.studies.build import build_problem

__all__ = ["add_parser", "command", "load_solution"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``vbi view`` to the sub-command parsers."""
    view = sub.add_parser("view", help="replay an Exudyn solution file in Exudyn's "
                                       "SolutionViewer")
    view.add_argument("scenario", help="the scenario TOML file of the run")
    view.add_argument("solution_file", help="the file of 'vbi run --solution-file'")
    view.add_argument("--frame", default=None, metavar="PNG",
                      help="write one image (the row nearest --time) instead of a window")
    view.add_argument("--time", type=float, default=None, metavar="SECONDS",
                      help="time of the --frame image [s] (default: the last row)")
    view.set_defaults(func=command)


def load_solution(path: str | Path, n_ode2: int) -> dict:
    """Exudyn's ``LoadSolutionFile`` of ``path``, checked: InputError naming the file
    when it is missing, unreadable or has not ``n_ode2`` coordinate columns."""
    from exudyn.utilities import LoadSolutionFile

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such solution file")
    try:
        solution = LoadSolutionFile(str(path), safeMode=True, verbose=False)
    except Exception as exc:                   # Exudyn's loader raises plain exceptions
        raise InputError(f"{path}: not an Exudyn solution file ({exc})") from None
    columns = solution.get("columnsExported", [None])[0]
    if columns != n_ode2 or solution.get("nRows", 0) < 1:
        raise InputError(f"{path}: has {columns} coordinate columns and "
                         f"{solution.get('nRows', 0)} rows; the scenario's model has "
                         f"{n_ode2} coordinates (a file of another scenario?)")
    return solution


def command(args: argparse.Namespace) -> int:
    """Run ``vbi view``; returns the exit status."""
    from exudyn import ConfigurationType
    from exudyn.utilities import SetSolutionState

    from vbi_exudyn.solvers.exudyn import build_exudyn_model, render_frame

    scenario = read_scenario(args.scenario)
    if args.time is not None and args.frame is None:
        raise InputError("--time: only with --frame")
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise InputError("vbi view: no display (DISPLAY is not set); the viewer and "
                         "--frame need one (e.g. xvfb-run vbi view ...)")
    if not Path(args.solution_file).is_file():
        raise InputError(f"{args.solution_file}: no such solution file")
    if args.frame is not None:
        check_output_dir(Path(args.frame).parent, "--frame")
    problem = build_problem(scenario)
    release_warnings()
    sim = build_exudyn_model(problem, scenario.solver_options("exudyn"))  # type: ignore[arg-type]
    solution = load_solution(args.solution_file, sim.mbs.systemData.ODE2Size())
    if args.frame is not None:
        times = solution["data"][:, 0]
        row = len(times) - 1 if args.time is None else int(np.argmin(np.abs(times
                                                                           - args.time)))
        SetSolutionState(sim.mbs, solution, row, configuration=ConfigurationType.Visualization)
        render_frame(sim.SC, args.frame, current=False)
        print(f"wrote {Path(args.frame).with_suffix('.png')} (t = {times[row]:g} s)")
        return 0
    from exudyn.interactive import SolutionViewer

    SolutionViewer(sim.mbs, solution)
    return 0
