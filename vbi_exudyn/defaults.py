"""Defaults of a run, in one place: the scenario schema and the Python API use these.

A scenario file that leaves a key out and an API call that leaves the argument out
describe the same problem (e.g. :func:`vbi_exudyn.problem.arch_problem` and a scenario
without ``[bridge] rail_transition`` both get the 3 m rail transition).
"""

#: Rail transition at each deck end [m]: the arch's rail nodes at the deck ends lie on the
#: end crossbeam, which deflects, and any span's end slope jumps under load; the rail
#: itself is continuous over the joint, so its height blends from the abutment into the
#: deck over a few metres instead of jumping (a jump needs an impulse in a rigid contact:
#: force spikes). VBIProblem docstring.
RAIL_TRANSITION_M = 3.0
#: Settling time on the approach after the irregularity ramp [s] (default run-in).
SETTLE_TIME_S = 1.0
#: Time step [s].
DT_S = 1e-3
#: Mode selection: every mode up to this frequency [Hz] (scenarios/validation/
#: mode_convergence.py: at 25 Hz the ten-vehicle peaks are within 1 % of 60 Hz).
MODES_CUTOFF_HZ = 25.0
#: Irregularity wavelength band [m] and run-in ramp length [m].
MIN_WAVELENGTH_M = 1.0
MAX_WAVELENGTH_M = 120.0
IRREGULARITY_RAMP_M = 50.0
#: Solver of a scenario without ``[run] solver``.
SOLVER = "exudyn"
