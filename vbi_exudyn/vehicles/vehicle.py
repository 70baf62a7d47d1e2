"""Transitional alias of :mod:`vbi_exudyn.vehicles` (import from the package instead)."""
from vbi_exudyn.vehicles import *  # noqa: F401,F403
from vbi_exudyn.vehicles import __all__  # noqa: F401
