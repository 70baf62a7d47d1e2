"""The solver contract and registry (modelled on SciPy's ``solve_ivp``: ``METHODS``, ``OdeSolver``).

A solver is a class with

* a class attribute ``name`` (the registry key, e.g. ``"exudyn"``),
* a class attribute ``Options``: a frozen dataclass of :class:`SolverOptions` — every
  numerical knob of that solver, validated in ``__post_init__``, documented in its
  docstring, settable from a scenario's ``[solver.<name>]`` table
  (:meth:`SolverOptions.from_mapping`),
* ``__init__(problem, options=None)`` and ``run(progress=False) -> SimulationResult`` with
  ``result.diagnostics`` filled.

:func:`solve` is the one entry point: ``solve(problem, "condensed", bridge_model="fe")``
looks the method up in :data:`METHODS` (a name, or a :class:`Solver` subclass passed
directly) and builds its options from the keyword arguments. A solver never reads files
or scenarios; the problem carries the physics, the options the numerics.
"""
from __future__ import annotations

import dataclasses
import difflib
from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import Any, ClassVar, TypeVar

from vbi_exudyn.errors import InputError
from vbi_exudyn.problem import VBIProblem
from vbi_exudyn.results.result import SimulationResult

__all__ = ["SolverOptions", "Solver", "METHODS", "register", "solver_class", "solve"]

_S = TypeVar("_S", bound="type[Solver]")


@dataclasses.dataclass(frozen=True)
class SolverOptions:
    """Base of the options dataclass of a solver (no options of its own)."""

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], where: str = "options") -> SolverOptions:
        """Options from a mapping (a scenario table, keyword arguments).

        Unknown keys raise a one-line :class:`InputError` naming ``where``, the key and
        the close matches; value errors of ``__post_init__`` are prefixed with ``where``.
        """
        names = [f.name for f in dataclasses.fields(cls)]
        for key in values:
            if key not in names:
                close = difflib.get_close_matches(str(key), names, n=1)
                hint = (f"did you mean {close[0]!r}?" if close
                        else f"options: {', '.join(names) or 'none'}")
                raise InputError(f"{where} {key}: unknown option ({hint})")
        try:
            return cls(**values)
        except InputError as exc:
            raise InputError(f"{where} {exc}") from None


class Solver(ABC):
    """A VBI solver: ``Solver(problem, options).run(progress) -> SimulationResult``.

    Subclasses set :attr:`name` and :attr:`Options` and register themselves with
    :func:`register`.
    """

    #: registry key
    name: ClassVar[str]
    #: options dataclass
    Options: ClassVar[type[SolverOptions]] = SolverOptions

    def __init__(self, problem: VBIProblem, options: SolverOptions | None = None) -> None:
        if not isinstance(problem, VBIProblem):
            raise InputError(f"problem: must be a VBIProblem, got {type(problem).__name__}")
        if options is None:
            options = self.Options()
        if not isinstance(options, self.Options):
            raise InputError(f"options: the {self.name} solver takes "
                             f"{self.Options.__name__}, got {type(options).__name__}")
        self.problem = problem
        self.options = options

    @abstractmethod
    def run(self, progress: bool = False) -> SimulationResult:
        """Integrate the whole problem; ``progress`` shows a progress bar on stderr."""


#: The registered solvers by name (filled by :func:`register`; importing
#: :mod:`vbi_exudyn.solvers` registers the built-in ones).
METHODS: dict[str, type[Solver]] = {}


def register(cls: _S) -> _S:
    """Class decorator: add a :class:`Solver` subclass to :data:`METHODS` under its name."""
    if not (isinstance(cls, type) and issubclass(cls, Solver)):
        raise TypeError("register: expects a Solver subclass")
    if cls.name in METHODS and METHODS[cls.name] is not cls:
        raise TypeError(f"register: a solver named {cls.name!r} is already registered")
    METHODS[cls.name] = cls
    return cls


def solver_class(method: str | type[Solver]) -> type[Solver]:
    """The solver class of ``method``: a registered name or a :class:`Solver` subclass."""
    if isinstance(method, type) and issubclass(method, Solver):
        return method
    if isinstance(method, str) and method in METHODS:
        return METHODS[method]
    raise InputError(f"method: must be one of {sorted(METHODS)} or a Solver subclass, "
                     f"got {method!r}")


def solve(problem: VBIProblem, method: str | type[Solver] = "exudyn", *,
          progress: bool = False, options: SolverOptions | None = None,
          **option_values: Any) -> SimulationResult:
    """Run ``problem`` with a solver.

    Parameters
    ----------
    problem : VBIProblem
    method : str or Solver subclass
        A name of :data:`METHODS` (``"exudyn"``, ``"condensed"``) or a solver class.
    progress : bool
        Progress bar on stderr.
    options : SolverOptions, optional
        A ready options object of the solver; or give them as keyword arguments
        (``option_values``, validated by :meth:`SolverOptions.from_mapping`), not both.

    Returns
    -------
    SimulationResult
        With ``diagnostics`` filled.
    """
    cls = solver_class(method)
    if options is not None and option_values:
        raise InputError("options: give an options object or keyword options, not both")
    if options is None:
        options = cls.Options.from_mapping(option_values, where=f"{cls.name} option")
    return cls(problem, options).run(progress=progress)
