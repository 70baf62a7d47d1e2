"""``vbi vehicle``: eigen-analysis of a library vehicle with wheelsets held on rigid rails."""
from __future__ import annotations

import argparse

from vbi_exudyn.vehicles.modes import format_vehicle_modes

__all__ = ["add_parser", "command"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``vbi vehicle`` to the sub-command parsers."""
    vehicle = sub.add_parser("vehicle", help="eigen-analysis of a library vehicle")
    vehicle.add_argument("name", help="vehicle name in the library (e.g. pioneer_m)")
    vehicle.set_defaults(func=command)


def command(args: argparse.Namespace) -> None:
    """Print the vehicle's modal table."""
    print(format_vehicle_modes(args.name))
