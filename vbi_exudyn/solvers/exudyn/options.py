"""Options of the Exudyn engine (:class:`~vbi_exudyn.solvers.exudyn.ExudynSolver`)."""
from __future__ import annotations

from dataclasses import dataclass

from vbi_exudyn._util.checks import check_choice, check_integer, check_number
from vbi_exudyn.errors import InputError
from vbi_exudyn.solvers.base import SolverOptions

__all__ = ["ExudynOptions", "VEHICLE_MODELS"]

#: Vehicle representations of the Exudyn engine.
VEHICLE_MODELS = ("rigid_body", "linear")


@dataclass(frozen=True)
class ExudynOptions(SolverOptions):
    """Numerical options of the Exudyn engine (scenario table ``[solver.exudyn]``).

    Attributes
    ----------
    spectral_radius : float
        Generalized-α spectral radius at infinite frequency ρ∞, in [0, 1] (DESIGN.md:
        0.8–0.9; ρ∞ = 1 makes the contact forces oscillate once wheelsets have mass).
        Also ``[run] spectral_radius`` in a scenario.
    newton_tolerance : float
        Relative Newton tolerance [-], > 0.
    residual_force_scale : float or None
        With ``jacobian_reuse=False``: scale [N] of Newton's absolute tolerance
        ``newton_tolerance × scale``, which
        Exudyn compares with the residual norm divided by the number of coordinates
        (~10³ here); default (None) 10⁴ × the largest static contact force (or axle
        load), i.e. 1e-6 of a wheel load per coordinate with the default tolerance. The
        equations are linear up to the small rotations of the rigid bodies, so one Newton
        update per step (Jacobian of the step) reaches this; a 10⁴ times tighter
        tolerance changes the ten-vehicle wheel forces by < 3e-3 N and needs a second,
        polishing iteration in most steps.
    vehicle_model : {'rigid_body', 'linear'}
        ``'rigid_body'`` (default): seven Exudyn rigid bodies and spring–dampers per
        31-DOF vehicle. ``'linear'``: each vehicle as one ``ObjectGenericODE2`` with its
        linear M, C, K — a verification switch (the linear model lacks the geometric
        stiffness of the spring preloads).
    threads : int
        Exudyn worker threads (``parallel.numberOfThreads``), >= 1.
    display_timers : bool
        Print Exudyn's computation-time breakdown after the run (benchmarks).
    deformation_scale : float
        Scale of the drawn bridge deformation [-], > 0 (graphics only: renderer,
        SolutionViewer, :func:`~vbi_exudyn.solvers.exudyn.graphics.render_frame`).
    solution_file : str or None
        Write Exudyn's solution file (coordinates of every node, text format, for
        ``exudyn.utilities.LoadSolutionFile`` and ``exudyn.interactive.SolutionViewer``)
        to this path; None (default): no file. ``vbi run --solution-file``.
    solution_period : float or None
        Time between the rows of the solution file [s], > 0; default (None) the larger
        of 10 ms and the time step.
    render : bool
        Show the run in Exudyn's renderer while it integrates (needs a display) and
        wait for the window to be closed at the end. ``vbi run --render``.
    jacobian_reuse : bool
        False (default): a new Jacobian and sparse LU every step (one Newton update per
        step). True: modified Newton keeps its factorised Jacobian over the steps and
        renews it only when the iterations stop contracting (Exudyn's
        ``modifiedNewtonContractivity``) or a contact moves between its ground and
        bridge object; the contact equations are multiplied by :attr:`constraint_scale`
        so that Newton's residual norm also bounds their drift. Same results to ~0.01 N
        and drift below 1e-12 m; faster while few wheelsets are on the bridge, about
        as fast as the default on the ten-vehicle crossing (3–5 iterations per step,
        each dominated by the reaction forces of the bridge contact objects).
    constraint_scale : float
        Factor [N/m] of the contact equations with ``jacobian_reuse``, > 0: a drift of
        1e-12 m weighs like a residual force of ``1e-12 × scale`` N. The default 1e12
        keeps the drift below 1e-12 m and the contact forces within ~0.01 N of the
        every-step Jacobian on the ten-vehicle case; 1e10 lets drifts of ~1e-11 m pass.
    """

    spectral_radius: float = 0.9
    newton_tolerance: float = 1e-10
    residual_force_scale: float | None = None
    vehicle_model: str = "rigid_body"
    threads: int = 1
    display_timers: bool = False
    deformation_scale: float = 200.0
    solution_file: str | None = None
    solution_period: float | None = None
    render: bool = False
    jacobian_reuse: bool = False
    constraint_scale: float = 1e12

    def __post_init__(self) -> None:
        radius = check_number(self.spectral_radius, "nonnegative", "spectral_radius")
        if radius > 1.0:
            raise InputError(f"spectral_radius: must lie in [0, 1], got {radius!r}")
        object.__setattr__(self, "spectral_radius", radius)
        object.__setattr__(self, "newton_tolerance",
                           check_number(self.newton_tolerance, "positive", "newton_tolerance"))
        if self.residual_force_scale is not None:
            object.__setattr__(self, "residual_force_scale", check_number(
                self.residual_force_scale, "positive", "residual_force_scale"))
        check_choice(self.vehicle_model, VEHICLE_MODELS, "vehicle_model")
        object.__setattr__(self, "threads", check_integer(self.threads, "threads", 1))
        for flag in ("display_timers", "render", "jacobian_reuse"):
            if not isinstance(getattr(self, flag), bool):
                check_choice(getattr(self, flag), (True, False), flag)
        object.__setattr__(self, "constraint_scale", check_number(
            self.constraint_scale, "positive", "constraint_scale"))
        object.__setattr__(self, "deformation_scale", check_number(
            self.deformation_scale, "positive", "deformation_scale"))
        if self.solution_file is not None and (not isinstance(self.solution_file, str)
                                               or not self.solution_file):
            raise InputError(f"solution_file: must be a file path, got "
                             f"{self.solution_file!r}")
        if self.solution_period is not None:
            object.__setattr__(self, "solution_period", check_number(
                self.solution_period, "positive", "solution_period"))
