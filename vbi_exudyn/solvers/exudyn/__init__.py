"""The Exudyn engine: :class:`ExudynSolver` (``"exudyn"``), its options and model."""
from vbi_exudyn.solvers.exudyn.model import ContactState, ExudynModel
from vbi_exudyn.solvers.exudyn.options import ExudynOptions
from vbi_exudyn.solvers.exudyn.solver import ExudynSolver

__all__ = ["ExudynSolver", "ExudynOptions", "ExudynModel", "ContactState"]
