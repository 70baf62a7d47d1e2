"""Member forces on the paper's arch: a run's section forces against the FE statics.

One Pioneer vehicle crawls over the arch at 2 m/s (condensed solver, the scenarios' basis:
every mode up to 25 Hz) with member outputs on girders, a stringer under the loaded rail,
a crossbeam, a rib and two hangers. For the vehicle centred at x = 35, 70 and 105 m the
script prints, per member, the difference between the recorded force and the section force
of the FE static solution under that step's wheel loads, in % of the member's peak over
the crossing: with the static correction of the truncated modes (the default) and without
it (mode superposition alone). tests/paper/test_arch_member_forces.py asserts the
corrected values to 0.5 %.

Usage: ``python scenarios/validation/arch_member_forces.py`` (about a minute).
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from bridge_fem.arch import build_arch_bridge
from bridge_fem.member_forces import (
    SECTION_COMPONENTS,
    element_at,
    element_end_forces,
    section_forces,
    truss_axial_forces,
)
from bridge_fem.statics import solve_static
from vbi_exudyn import build_problem, load_scenario, solve
from vbi_exudyn.problem import arch_problem, member_output
from vbi_exudyn.vehicles.trains import paper_train

#: (name, group, x, y, component); y None: the left rail of track 0
MEMBERS = (("girder_mid", "girders", 70.3, -6.0, "My"),
           ("girder_mid_shear", "girders", 70.3, -6.0, "Vz"),
           ("girder_quarter", "girders", 35.3, 6.0, "My"),
           ("stringer", "stringers", 52.3, None, "My"),
           ("crossbeam", "crossbeams", 80.0, 0.0, "My"),
           ("rib", "ribs", 40.0, -6.0, "My"),
           ("hanger_mid", "suspenders", 70.0, -6.0, "N"),
           ("hanger_quarter", "suspenders", 35.0, 6.0, "N"))
SCENARIO = Path(__file__).resolve().parents[1] / "paper_fig3_single.toml"


def crawl_problem(arch, modes):
    """The crawl of one vehicle at 2 m/s with the member outputs of :data:`MEMBERS`, and
    the sections as (name, group, element, xi, component)."""
    problem = arch_problem(arch, modes, paper_train(1), speed=2.0, dt=0.02, run_in=1.0,
                           rail_foundation=None, rail_transition_length=3.0)
    y_rail = float(problem.track.left.y)
    sections = [(name, group, *element_at(arch.model, group, x, y_rail if y is None else y),
                 component) for name, group, x, y, component in MEMBERS]
    outputs = tuple(member_output(problem, *s) for s in sections)
    return replace(problem, member_outputs=outputs), sections


def static_loads(arch, problem, result, k):
    """The nodal loads of the wheel forces of step ``k`` on both rails."""
    loads = np.zeros(arch.model.n_dof)
    for a in range(result.contact_x.shape[2]):
        for side, rail in enumerate((problem.track.left, problem.track.right)):
            row = rail.rows([result.contact_x[k, 0, a]]).vertical.toarray()[0]
            loads -= row * result.wheel_normal_force[k, 0, a, side]
    return loads


def static_force(arch, section, u):
    """The section force of the FE static displacements ``u``."""
    _, group, element, xi, component = section
    if component == "N":
        return float(truss_axial_forces(arch.model, group, [element], u)[0])
    forces = element_end_forces(arch.model, group, [element], u)
    return float(section_forces(forces, xi)[0, SECTION_COMPONENTS.index(component)])


def main() -> None:
    arch = build_arch_bridge()
    problem, sections = crawl_problem(arch, build_problem(load_scenario(SCENARIO)).bridge)
    runs = {flag: solve(replace(problem, member_static_correction=flag), "condensed")
            for flag in (True, False)}
    result = runs[True]
    centre = result.contact_x[:, 0, :].mean(axis=1)
    print("difference from the FE statics [% of the member's peak]: corrected "
          "(uncorrected)")
    for x_centre in (35.0, 70.0, 105.0):
        k = int(np.argmin(np.abs(centre - x_centre)))
        u = solve_static(arch.model, static_loads(arch, problem, result, k),
                         check_mechanism=False)
        parts = []
        for section in sections:
            name, static = section[0], static_force(arch, section, u)
            peak = np.abs(result.member(name)).max()
            with_c, without = (100 * (runs[f].member(name)[k] - static) / peak
                               for f in (True, False))
            parts.append(f"{name} {with_c:+.3f} ({without:+.2f})")
        print(f"vehicle at x = {x_centre:g} m: " + "; ".join(parts))


if __name__ == "__main__":
    main()
