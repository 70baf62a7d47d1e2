"""vbi_exudyn: 3D train–bridge interaction (vehicles, track, loads, two solvers, studies).

The front door: the main API by name, imported lazily (PEP 562) so that ``import
vbi_exudyn`` stays cheap and the lower layers, which import ``vbi_exudyn.errors``, never
pull in the higher ones::

    import vbi_exudyn as vbi

    scenario = vbi.load_scenario("scenarios/paper_fig3_single.toml")
    problem = vbi.build_problem(scenario)
    result = vbi.solve(problem, "condensed", options=scenario.solver_options("condensed"))
    vbi.write_run_outputs("results/single", scenario, result)  # or None: no scenario
    print(vbi.format_table(vbi.check_table(result)))     # every check, value and limit

Layers (each imports only those before it): ``bridge_fem`` → ``_util`` / ``io`` →
``track`` → ``vehicles`` → ``loads`` → ``problem`` → ``results`` → ``solvers`` → ``viz``
→ ``studies`` → ``cli``.
"""
from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from vbi_exudyn.errors import InputError, SolverError

#: public name -> module that defines it
_LAZY = {
    "Scenario": "vbi_exudyn.studies.schema",
    "load_scenario": "vbi_exudyn.studies.schema",
    "parse_scenario": "vbi_exudyn.studies.schema",
    "override_scenario": "vbi_exudyn.studies.schema",
    "build_problem": "vbi_exudyn.studies.build",
    "run_scenario": "vbi_exudyn.studies.run",
    "solve_scenario": "vbi_exudyn.studies.run",
    "write_run_outputs": "vbi_exudyn.studies.outputs",
    "VBIProblem": "vbi_exudyn.problem",
    "arch_problem": "vbi_exudyn.problem",
    "beam_problem": "vbi_exudyn.problem",
    "paper_train": "vbi_exudyn.vehicles.trains",
    "build_arch_bridge": "bridge_fem.arch",
    "arch_modal_analysis": "bridge_fem.arch",
    "cached_modal_analysis": "vbi_exudyn.io.cache",
    "TrackIrregularity": "vbi_exudyn.track.irregularity",
    "generate_irregularity": "vbi_exudyn.track.irregularity",
    "load_irregularity_csv": "vbi_exudyn.track.irregularity",
    "no_irregularity": "vbi_exudyn.track.irregularity",
    "solve": "vbi_exudyn.solvers",
    "build_exudyn_model": "vbi_exudyn.solvers.exudyn",
    "ExudynOptions": "vbi_exudyn.solvers.exudyn",
    "CondensedOptions": "vbi_exudyn.solvers.condensed",
    "METHODS": "vbi_exudyn.solvers",
    "SimulationResult": "vbi_exudyn.results.result",
    "Diagnostics": "vbi_exudyn.results.result",
    "midspan_point": "vbi_exudyn.results.points",
    "read_result": "vbi_exudyn.results.file",
    "write_result": "vbi_exudyn.results.file",
    "safety_summary": "vbi_exudyn.results.safety",
    "check_table": "vbi_exudyn.results.checks",
    "format_table": "vbi_exudyn.results.checks",
    "find_row": "vbi_exudyn.results.checks",
    "Limits": "vbi_exudyn.results.checks",
    "contact_events": "vbi_exudyn.results.safety",
    "compare_results": "vbi_exudyn.results.compare",
    "format_comparison": "vbi_exudyn.results.compare",
    "fig3": "vbi_exudyn.viz.plots",
    "load_sweep": "vbi_exudyn.studies.sweep",
    "run_sweep": "vbi_exudyn.studies.sweep",
    "sample_statistics": "vbi_exudyn.studies.statistics",
    "open_sweep_dataset": "vbi_exudyn.studies.sweep_dataset",
    "ResultStorage": "vbi_exudyn.results.file",
}

__all__ = [
    "InputError", "SolverError",
    "Scenario", "load_scenario", "parse_scenario", "override_scenario", "build_problem",
    "run_scenario",
    "solve_scenario", "write_run_outputs",
    "VBIProblem", "arch_problem", "beam_problem", "solve", "METHODS",
    "build_exudyn_model", "ExudynOptions", "CondensedOptions",
    "paper_train", "build_arch_bridge", "arch_modal_analysis", "cached_modal_analysis",
    "TrackIrregularity", "generate_irregularity", "load_irregularity_csv", "no_irregularity",
    "SimulationResult", "Diagnostics", "midspan_point", "read_result", "write_result",
    "safety_summary", "contact_events", "check_table", "format_table", "find_row", "Limits",
    "compare_results", "format_comparison",
    "fig3",
    "load_sweep", "run_sweep", "sample_statistics", "open_sweep_dataset", "ResultStorage",
]

if TYPE_CHECKING:  # the same names for type checkers and IDEs
    from bridge_fem.arch import arch_modal_analysis, build_arch_bridge
    from vbi_exudyn.io.cache import cached_modal_analysis
    from vbi_exudyn.problem import VBIProblem, arch_problem, beam_problem
    from vbi_exudyn.results.checks import Limits, check_table, find_row, format_table
    from vbi_exudyn.results.compare import compare_results, format_comparison
    from vbi_exudyn.results.file import ResultStorage, read_result, write_result
    from vbi_exudyn.results.points import midspan_point
    from vbi_exudyn.results.result import Diagnostics, SimulationResult
    from vbi_exudyn.results.safety import contact_events, safety_summary
    from vbi_exudyn.solvers import METHODS, solve
    from vbi_exudyn.solvers.condensed import CondensedOptions
    from vbi_exudyn.solvers.exudyn import ExudynOptions, build_exudyn_model
    from vbi_exudyn.studies.build import build_problem
    from vbi_exudyn.studies.outputs import write_run_outputs
    from vbi_exudyn.studies.run import run_scenario, solve_scenario
    from vbi_exudyn.studies.schema import Scenario, load_scenario, override_scenario, parse_scenario
    from vbi_exudyn.studies.statistics import sample_statistics
    from vbi_exudyn.studies.sweep import load_sweep, run_sweep
    from vbi_exudyn.studies.sweep_dataset import open_sweep_dataset
    from vbi_exudyn.track.irregularity import (
        TrackIrregularity,
        generate_irregularity,
        load_irregularity_csv,
        no_irregularity,
    )
    from vbi_exudyn.vehicles.trains import paper_train
    from vbi_exudyn.viz.plots import fig3


def __getattr__(name: str) -> Any:
    """Import the module of a public name on first use (PEP 562)."""
    try:
        module = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'vbi_exudyn' has no attribute {name!r}") from None
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
