"""The Exudyn engine: :class:`ExudynSolver` (``"exudyn"``), its options and model;
:func:`build_exudyn_model` gives the model to Exudyn users (sensors, solution file,
renderer) before it runs."""
from vbi_exudyn.solvers.exudyn.graphics import render_frame
from vbi_exudyn.solvers.exudyn.model import ITEM_NAMES, ContactState, ExudynModel
from vbi_exudyn.solvers.exudyn.options import ExudynOptions
from vbi_exudyn.solvers.exudyn.solver import (
    ContactUpdater,
    ExudynSimulation,
    ExudynSolver,
    build_exudyn_model,
)

__all__ = ["ExudynSolver", "ExudynOptions", "ExudynModel", "ContactState", "ITEM_NAMES",
           "ExudynSimulation", "ContactUpdater", "build_exudyn_model", "render_frame"]
