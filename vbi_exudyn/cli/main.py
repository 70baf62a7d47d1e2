"""The ``vbi`` command line: the parser, :func:`main` and its error handling.

Sub-commands (one module each in :mod:`vbi_exudyn.cli`)
-------------------------------------------------------
``vbi modal``    modal table of the arch (or a benchmark beam; ``--vtk FILE`` writes VTK).
``vbi run``      run a scenario file: results.h5, summary.json and fig3.png in --out DIR;
                 ``--fig4`` adds fig4.png (the deformed bridge at six instants, the
                 paper's Fig. 4), ``--vtk`` adds fig4.png, bridge.vtu and the
                 deformed-shape series bridge_deformed.pvd (its frames in
                 bridge_deformed/).
                 With the exudyn solver, ``--render`` shows the run in Exudyn's renderer
                 and ``--solution-file FILE`` writes Exudyn's solution file.
``vbi view``     replay an Exudyn solution file of ``vbi run --solution-file`` in Exudyn's
                 SolutionViewer (or one image with ``--frame``).
``vbi export``   chosen time histories of a results.h5 as CSV with units in the header.
``vbi compare``  run a scenario with both solvers: both results, overlay figure and table
                 of differences.
``vbi vehicle``  eigen-analysis of a library vehicle with wheelsets held on rigid rails.
``vbi report``   print the check table (running safety, comfort, bridge) of a run's
                 results.h5 (:mod:`vbi_exudyn.results.checks`).
``vbi sweep``    run a parametric sweep or Monte Carlo file (:mod:`vbi_exudyn.studies.sweep`)
                 in this process, on a local Dask cluster (``--workers N``) or an existing
                 one (``--scheduler``): one JSON per case, sweep.csv, sweep.json,
                 stats.csv (samples) and figures in --out DIR; exit status 1 if a case
                 failed.
``vbi check``    EN 1991-2 6.4.6 dynamic check of a beam bridge under HSLM-A (sweep engine,
                 :mod:`vbi_exudyn.studies.en1991_check`); exit 1 if a check or case failed.

Exit statuses (the same for every sub-command)
---------------------------------------------
``0``    ok.
``1``    the numerics failed (:class:`~vbi_exudyn.errors.SolverError`, one line), or, for
         ``vbi sweep``, a case failed (also: its worker died on every attempt).
``2``    bad input (an :class:`~vbi_exudyn.errors.InputError` or
         :class:`~bridge_fem.errors.FEModelError`): one line naming the file and the key
         or the argument, no traceback, nothing written (output locations are checked
         before any work, :func:`vbi_exudyn._util.files.check_output_dir`).
``3``    ``vbi run``: the run finished but its results are INVALID — the rigid-contact
         assumption broke (a wheel unloads or a wheelset slides) or the solver flagged
         the result (``Diagnostics.invalid_reasons``). The results are kept, summary.json
         says ``"valid": false`` and why (``"invalid_reasons"``), and one line on stderr
         says so. (``vbi sweep`` records such a case as failed, with the same reason,
         and exits 1.)
``130``  interrupted (Ctrl-C / SIGINT): one line ``vbi <command>: interrupted``, no
         traceback, no output file that looks complete (summary.json is written last and
         only for a complete run), and no sweep case recorded for the running cases.
"""
from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from importlib import import_module, metadata

from bridge_fem.errors import FEModelError
from vbi_exudyn._util.interrupts import handle_interrupts, is_interrupt, raise_if_interrupted
from vbi_exudyn.cli._warnings import deferred_warnings, release_warnings
from vbi_exudyn.errors import InputError, SolverError

__all__ = ["INTERRUPTED", "build_parser", "main"]

#: the sub-command modules of :mod:`vbi_exudyn.cli`, in the order of ``vbi --help``;
#: imported only when needed (:func:`build_parser`): ``vbi run`` does not load the
#: modules of ``vbi check`` or ``vbi sweep`` (the EN 1991 check, Dask, ...)
_COMMANDS = ("modal", "run", "view", "report", "export", "compare", "vehicle", "sweep",
             "check")


def _version() -> str:
    """The installed version of the distribution ``vbi-exudyn`` ("unknown" if it is not
    installed, e.g. run from a bare source tree)."""
    try:
        return metadata.version("vbi-exudyn")
    except metadata.PackageNotFoundError:
        return "unknown"


def _named_command(argv: Sequence[str]) -> str | None:
    """The sub-command ``argv`` names: its first argument that is not an option, if it
    is one of :data:`_COMMANDS` (the only options before it, ``-h`` and ``--version``,
    take no value), else None."""
    for arg in argv:
        if not arg.startswith("-"):
            return arg if arg in _COMMANDS else None
    return None


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The ``vbi`` argument parser.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments it will parse. When they name a sub-command, only that sub-command's
        module is imported and added (the parser parses ``argv`` exactly as the full one);
        otherwise (None, no or an unknown sub-command: ``vbi --help``, ``vbi --version``,
        the usage error) every sub-command is.

    Returns
    -------
    argparse.ArgumentParser
    """
    parser = argparse.ArgumentParser(prog="vbi", description="3D vehicle-bridge interaction")
    parser.add_argument("--version", action="version", version=f"vbi-exudyn {_version()}",
                        help="print the package version and exit")
    sub = parser.add_subparsers(dest="command", required=True)
    named = None if argv is None else _named_command(argv)
    for name in _COMMANDS if named is None else (named,):
        import_module(f"vbi_exudyn.cli.{name}").add_parser(sub)
    return parser


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


#: the exit status of an interrupted command (128 + SIGINT, as a shell reports it)
INTERRUPTED = 130


def main(argv: list[str] | None = None) -> int:
    """Run the ``vbi`` command; returns the exit status (module docstring: 0 ok, 1
    failed, 2 bad input, 3 invalid results, 130 interrupted)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(argv).parse_args(argv)
    with handle_interrupts(), deferred_warnings(args.command) as held:
        try:
            status = args.func(args)
            raise_if_interrupted()   # a Ctrl-C that a callback swallowed
        except BaseException as exc:  # noqa: BLE001 - classified below, else re-raised
            status = _failure_status(args.command, exc)
            if status == 2:          # bad input: its one line only
                held.clear()
            release_warnings()
            return status
        release_warnings()
    return status or 0


def _failure_status(command: str, exc: BaseException) -> int:
    """The exit status of ``exc`` after printing its one line (or re-raise it)."""
    if is_interrupt(exc):
        print(f"vbi {command}: interrupted", file=sys.stderr)
        return INTERRUPTED
    if isinstance(exc, (InputError, FEModelError)):
        print(f"vbi {command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    if isinstance(exc, SolverError):
        print(f"vbi {command}: solver failed: {_one_line(exc)}", file=sys.stderr)
        return 1
    if isinstance(exc, BrokenPipeError):  # output piped into `head`: not an error
        sys.stderr.close()
        return 0
    raise exc

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
