"""Shared constants and checks of the wind loads (deck and vehicles)."""
from __future__ import annotations

from typing import Any

from vbi_exudyn.errors import InputError

__all__ = ["AIR_DENSITY", "check_direction"]

#: Air density [kg/m³] (ISA sea level, 15 °C).
AIR_DENSITY = 1.225


def check_direction(direction: Any) -> int:
    """The wind direction: +1 (toward +Y) or −1 (toward −Y); else an InputError."""
    if isinstance(direction, bool) or direction not in (1, -1):
        raise InputError(f"direction: must be +1 (wind toward +Y) or -1 (toward -Y), "
                         f"got {direction!r}")
    return int(direction)
