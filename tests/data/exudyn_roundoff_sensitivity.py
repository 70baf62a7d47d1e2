"""How far a round-off change alone moves an Exudyn run (explains the redesign's 1e-9).

Runs ``scenarios/paper_fig3_single.toml`` with the Exudyn engine twice: as it is, and with
every rail row the contact objects receive moved by one unit in the last place
(``numpy.nextafter``). Prints the largest relative difference per result array. The
accelerations and multipliers of index-3 generalized-α are position differences divided
by β h² (≈ 3e-7 s² at dt = 1 ms), so a 1e-16 change in the rows shows up as ~1e-9 in the
wheel forces and ~1e-8 in the accelerations — the size of the differences between the
code before and after the redesign (which evaluates the same rows in another order).

Usage: ``python tests/data/exudyn_roundoff_sensitivity.py``
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from vbi_exudyn import build_problem, load_scenario, solve
from vbi_exudyn.track.layout import ContactLayout

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "paper_fig3_single.toml"


def main() -> None:
    problem = build_problem(load_scenario(SCENARIO))
    reference = solve(problem, "exudyn")
    rail_rows = ContactLayout.rail_rows

    def perturbed(self: ContactLayout, *args: object, **kwargs: object) -> np.ndarray:
        return np.nextafter(rail_rows(self, *args, **kwargs), np.inf)

    ContactLayout.rail_rows = perturbed  # type: ignore[method-assign]
    try:
        moved = solve(problem, "exudyn")
    finally:
        ContactLayout.rail_rows = rail_rows  # type: ignore[method-assign]
    for name in ("modal_displacement", "modal_acceleration", "bridge_displacement",
                 "bridge_acceleration", "vehicle_displacement", "vehicle_acceleration",
                 "wheel_normal_force", "wheelset_lateral_force"):
        a, b = getattr(moved, name), getattr(reference, name)
        print(f"{name:24s} {np.max(np.abs(a - b)) / np.max(np.abs(b)):.3e}")


if __name__ == "__main__":
    main()
