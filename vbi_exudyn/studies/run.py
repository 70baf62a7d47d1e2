"""Running a scenario: build its problem and solve it with its solver and options."""
from __future__ import annotations

from vbi_exudyn.problem import VBIProblem
from vbi_exudyn.results.result import SimulationResult
from vbi_exudyn.solvers import solve, solver_class
from vbi_exudyn.studies.build import build_problem
from vbi_exudyn.studies.schema import Scenario

__all__ = ["run_scenario", "solve_scenario"]


def solve_scenario(scenario: Scenario, problem: VBIProblem, solver: str | None = None,
                   progress: bool = False) -> SimulationResult:
    """Solve ``problem`` (built from ``scenario``) with ``solver`` (default: the scenario's
    ``[run] solver``) and the options of the scenario's ``[solver.<name>]`` table."""
    name = solver_class(scenario.solver if solver is None else solver).name
    return solve(problem, name, progress=progress, options=scenario.solver_options(name))


def run_scenario(scenario: Scenario, solver: str | None = None,
                 progress: bool = False) -> SimulationResult:
    """Build and solve a scenario (:func:`~vbi_exudyn.studies.build.build_problem`, then
    :func:`solve_scenario`)."""
    return solve_scenario(scenario, build_problem(scenario), solver, progress)
