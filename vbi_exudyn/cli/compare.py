"""``vbi compare``: run a scenario with both solvers; both results, overlay figure and
table of differences."""
from __future__ import annotations

import argparse
from pathlib import Path

from vbi_exudyn._util.files import check_output_dir, write_text_atomically
from vbi_exudyn.cli._inputs import read_scenario
from vbi_exudyn.cli._warnings import release_warnings
from vbi_exudyn.io.jsonout import json_text
from vbi_exudyn.results.compare import compare_results, format_comparison
from vbi_exudyn.results.file import write_result
from vbi_exudyn.studies.build import build_problem
from vbi_exudyn.studies.run import solve_scenario
from vbi_exudyn.viz.plots import overlay

__all__ = ["COMPARED", "add_parser", "command", "result_file_name"]

#: the solvers compared: the result and the reference of the table
COMPARED = ("exudyn", "condensed")


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``vbi compare`` to the sub-command parsers."""
    compare = sub.add_parser("compare", help="run both solvers and compare them")
    compare.add_argument("scenario", help="scenario TOML file")
    compare.add_argument("--out", default=None, metavar="DIR",
                         help="output folder (default: results/<scenario name>_compare)")
    compare.add_argument("--quiet", action="store_true", help="no progress bars")
    compare.set_defaults(func=command)


def command(args: argparse.Namespace) -> None:
    """Run ``vbi compare``: each solver's result (results_<solver>.h5,
    :func:`vbi_exudyn.results.file.write_result`), compare.png and compare.json in
    ``--out`` (checked before any work: :func:`vbi_exudyn._util.files.check_output_dir`),
    the table on stdout. compare.json is written last, so its presence marks a complete
    comparison."""
    scenario = read_scenario(args.scenario)
    out_dir = Path(args.out) if args.out else Path("results") / f"{scenario.name}_compare"
    check_output_dir(out_dir, "--out")  # before the two solves
    problem = build_problem(scenario)
    release_warnings()      # the inputs are checked: their warnings come before the work
    results = [solve_scenario(scenario, problem, name, progress=not args.quiet)
               for name in COMPARED]
    rows = compare_results(*results)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "compare.json").unlink(missing_ok=True)
    for name, result in zip(COMPARED, results):
        write_result(out_dir / result_file_name(name), result)
    overlay(results, out_dir / "compare.png")
    write_text_atomically(out_dir / "compare.json", json_text(
        {"scenario": str(scenario.path), "rows": rows,
         "wall_time": {name: r.wall_time for name, r in zip(COMPARED, results)}}, indent=2))
    print(format_comparison(rows, COMPARED))
    print(f"wrote {out_dir / 'compare.png'}, "
          f"{', '.join(result_file_name(name) for name in COMPARED)} and compare.json")


def result_file_name(solver: str) -> str:
    """The file of one solver's result in a comparison folder: ``results_<solver>.h5``."""
    return f"results_{solver}.h5"
