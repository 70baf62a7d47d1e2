"""Options of the condensed solver (:class:`~vbi_exudyn.solvers.condensed.CondensedSolver`)."""
from __future__ import annotations

from dataclasses import dataclass

from vbi_exudyn._util.checks import check_choice, check_number
from vbi_exudyn.errors import InputError
from vbi_exudyn.solvers.base import SolverOptions

__all__ = ["CondensedOptions", "BRIDGE_MODELS", "PROJECTIONS"]

#: Bridge representations of the condensed solver.
BRIDGE_MODELS = ("modal", "fe")
#: Constraint projections after a step.
PROJECTIONS = ("every_step", "events", "none")


@dataclass(frozen=True)
class CondensedOptions(SolverOptions):
    """Numerical options of the condensed solver (scenario table ``[solver.condensed]``).

    Attributes
    ----------
    bridge_model : {'modal', 'fe'}
        ``'modal'`` (default): the modal bridge of the problem; ``'fe'``: the full FE
        model ``problem.fe_model`` (Rayleigh damping ``α M + β K`` with the modal
        bridge's coefficients, rail rows applied directly; verification runs).
    newmark_beta, newmark_gamma : float
        Newmark parameters (default: average acceleration, 1/4 and 1/2); must be
        unconditionally stable: γ >= 1/2, β >= (γ + 1/2)² / 4.
    baumgarte_alpha, baumgarte_beta : float
        Baumgarte stabilisation of the position drift [1/s], >= 0 (0 = off, the
        default): ``g̈ + 2 α ġ + β² g = 0``.
    constraint_projection : {'every_step', 'events', 'none'}
        Re-seat positions and velocities on the contact constraints after every step
        (default; the drift stays at round-off), only where contacts enter or leave the
        bridge, or never (the pure acceleration-level scheme).
    compiled : bool
        Run the ordinary steps of the common case (modal bridge without external load,
        vehicles under gravity, no Baumgarte terms) in the compiled loop of
        :mod:`vbi_exudyn.solvers.condensed.kernel` (default); False: every step through
        the reference numpy step (same results to round-off; the speed-up is what
        ``scenarios/benchmarks/main_job.py`` measures).
    """

    bridge_model: str = "modal"
    newmark_beta: float = 0.25
    newmark_gamma: float = 0.5
    baumgarte_alpha: float = 0.0
    baumgarte_beta: float = 0.0
    constraint_projection: str = "every_step"
    compiled: bool = True

    def __post_init__(self) -> None:
        check_choice(self.bridge_model, BRIDGE_MODELS, "bridge_model")
        beta = check_number(self.newmark_beta, "positive", "newmark_beta")
        gamma = check_number(self.newmark_gamma, "positive", "newmark_gamma")
        if not (gamma >= 0.5 and beta >= 0.25 * (gamma + 0.5) ** 2 - 1e-15):
            raise InputError("newmark_beta/newmark_gamma: not unconditionally stable "
                             "(need gamma >= 1/2, beta >= (gamma + 1/2)^2 / 4)")
        object.__setattr__(self, "newmark_beta", beta)
        object.__setattr__(self, "newmark_gamma", gamma)
        for name in ("baumgarte_alpha", "baumgarte_beta"):
            object.__setattr__(self, name, check_number(getattr(self, name),
                                                        "nonnegative", name))
        check_choice(self.constraint_projection, PROJECTIONS, "constraint_projection")
        if not isinstance(self.compiled, bool):
            raise InputError(f"compiled: must be true or false, got {self.compiled!r}")
