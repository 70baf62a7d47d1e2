"""Names of a result's standard bridge output points."""
from __future__ import annotations

from vbi_exudyn.errors import InputError
from vbi_exudyn.results.result import SimulationResult

__all__ = ["MIDSPAN_POINTS", "midspan_point"]

#: The midspan output points of the problem builders, by preference: the arch's deck
#: centre (:func:`~vbi_exudyn.problem.arch_problem`), the beam's midspan
#: (:func:`~vbi_exudyn.problem.beam_problem`); each name ends in the DOF.
MIDSPAN_POINTS = ("midspan_centre", "midspan")


def midspan_point(result: SimulationResult, dof: str = "uz") -> str:
    """The name of the result's midspan output point of ``dof`` ("uz" or "uy"), e.g.
    ``"midspan_centre_uz"``.

    Raises
    ------
    InputError
        The result has no midspan point of that DOF (its point names are listed).
    """
    for stem in MIDSPAN_POINTS:
        name = f"{stem}_{dof}"
        if name in result.bridge_point_names:
            return name
    raise InputError(f"result: no midspan {dof} output point (one of "
                     f"{[f'{s}_{dof}' for s in MIDSPAN_POINTS]}); it has "
                     f"{list(result.bridge_point_names)}")
