"""The exception family of vbi_exudyn: bad input and failed numerics.

``InputError``  bad user input (data file, scenario, argument); the CLI prints its
                one-line message and exits with status 2.
``SolverError`` the numerics failed (Newton did not converge, a singular system, a
                non-finite state); the CLI prints it and exits with status 1.
"""


class InputError(ValueError):
    """Bad user input (data file, scenario, argument).

    The message is a single line of the form ``"<file>: <key>: <what is wrong>"`` when a
    file is involved, else ``"<argument>: <what is wrong>"``. The CLI prints it and exits
    with status 2.
    """


class SolverError(RuntimeError):
    """A solver could not complete a run (no convergence, singular system, non-finite
    state); the message names the solver, the time step and what failed."""
