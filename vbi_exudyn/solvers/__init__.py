"""Solvers of a :class:`~vbi_exudyn.problem.VBIProblem`: the contract, the registry and
the two built-in solvers.

``solve(problem, "exudyn" | "condensed" | SolverClass, **options)`` is the entry point
(:mod:`vbi_exudyn.solvers.base`); :data:`METHODS` lists the registered solvers. Importing
this package registers the Exudyn engine and the condensed solver.
"""
from vbi_exudyn.solvers.base import METHODS, Solver, SolverOptions, register, solve, solver_class
from vbi_exudyn.solvers.condensed import CondensedOptions, CondensedSolver
from vbi_exudyn.solvers.exudyn import ExudynOptions, ExudynSolver

__all__ = ["solve", "METHODS", "Solver", "SolverOptions", "register", "solver_class",
           "ExudynSolver", "ExudynOptions", "CondensedSolver", "CondensedOptions"]
