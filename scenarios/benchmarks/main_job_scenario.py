"""The main job's scenario for the benchmarks of this folder (``main_job.py``,
``exudyn_ten_vehicles.py``): ``scenarios/paper_fig3_ten.toml`` with the command line's
overrides of the mode cutoff, the number of vehicles and the time step.

Imported by the scripts of this folder (a script's folder is first on ``sys.path``).
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

import vbi_exudyn as vbi

#: The main job.
SCENARIO = Path(__file__).resolve().parents[1] / "paper_fig3_ten.toml"


def add_override_arguments(parser: argparse.ArgumentParser) -> None:
    """``--cutoff``, ``--vehicles`` and ``--dt`` (default: the scenario's)."""
    parser.add_argument("--cutoff", type=float, default=None,
                        help="mode cutoff [Hz] (default: the scenario's)")
    parser.add_argument("--vehicles", type=int, default=None,
                        help="number of vehicles (default: the scenario's)")
    parser.add_argument("--dt", type=float, default=None, help="time step [s]")


def load_main_job(args: argparse.Namespace) -> tuple[Any, dict[str, Any]]:
    """The main job's scenario with the overrides of ``args`` (the scenario keys they
    change are returned with it), after printing its name, the overrides and the load
    average."""
    changes = {key: value for key, value in (("bridge.modes_cutoff_hz", args.cutoff),
                                             ("train.n_vehicles", args.vehicles),
                                             ("run.dt", args.dt))
               if value is not None}
    scenario = vbi.override_scenario(vbi.load_scenario(SCENARIO), changes)
    print(f"scenario {SCENARIO.name}" + (f", overrides {changes}" if changes else "")
          + f"; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    return scenario, changes
