"""The ``vbi`` parser imports only the sub-command it is asked for, and parses its
arguments exactly as the parser with every sub-command does."""
import subprocess
import sys

import pytest

from vbi_exudyn.cli.main import build_parser


@pytest.mark.parametrize("argv", [
    ["run", "s.toml", "--solver", "condensed", "--out", "o", "--quiet"],
    ["run", "s.toml", "--vtk", "--vtk-step", "0.1"],
    ["report", "results/x", "--json"],
    ["export", "r.h5", "--out", "x.csv"],
    ["vehicle", "pioneer_m"],
    ["sweep", "w.toml", "--workers", "2"],
    ["check", "c.toml", "--quiet"],
    ["modal", "--bridge", "simple"],
])
def test_a_named_subcommand_parses_as_the_full_parser(argv):
    try:
        full = vars(build_parser().parse_args(argv))
    except SystemExit:           # an option this sub-command does not have: both refuse
        with pytest.raises(SystemExit):
            build_parser(argv).parse_args(argv)
        return
    assert vars(build_parser(argv).parse_args(argv)) == full


def test_no_or_an_unknown_subcommand_gets_every_subcommand():
    for argv in ([], ["--version"], ["-h"], ["nonsense", "x"]):
        sub = next(a for a in build_parser(argv)._actions if a.dest == "command")
        assert list(sub.choices) == ["modal", "run", "view", "report", "export", "compare",
                                     "vehicle", "sweep", "check"]


@pytest.mark.slow  # a fresh interpreter that imports what `vbi run` needs
def test_vbi_run_imports_neither_the_other_subcommands_nor_xarray_or_dask():
    code = ("import sys\n"
            "from vbi_exudyn.cli.main import build_parser\n"
            "build_parser(['run', 's.toml']).parse_args(['run', 's.toml'])\n"
            "import vbi_exudyn.studies.outputs\n"
            "print([m for m in ('vbi_exudyn.cli.check', 'vbi_exudyn.cli.sweep',"
            " 'vbi_exudyn.cli.compare', 'vbi_exudyn.cli.export', 'vbi_exudyn.cli.modal',"
            " 'vbi_exudyn.studies.en1991_check', 'vbi_exudyn.studies.sweep',"
            " 'vbi_exudyn.viz.deformed', 'xarray', 'pandas', 'dask') if m in sys.modules])\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "[]"
