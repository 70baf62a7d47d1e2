"""The condensed direct solver: :class:`CondensedSolver` (``"condensed"``), its options
and bridge operators."""
from vbi_exudyn.solvers.condensed.bridge import (
                                                 BridgeOperator,
                                                 FEBridgeOperator,
                                                 ModalBridgeOperator,
)
from vbi_exudyn.solvers.condensed.options import CondensedOptions
from vbi_exudyn.solvers.condensed.solver import CondensedSolver, CondensedState

__all__ = ["CondensedSolver", "CondensedOptions", "CondensedState", "BridgeOperator",
           "ModalBridgeOperator", "FEBridgeOperator"]
