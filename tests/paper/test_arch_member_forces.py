"""Member forces on the paper's arch from a run against bridge_fem's static element forces.

One 31-DOF vehicle crawls over the arch at 2 m/s (quasi-static) in the scenarios' modal
basis (every mode up to 25 Hz) with member outputs on girders, a stringer, a crossbeam,
a rib and two hangers (scenarios/validation/arch_member_forces.py, which also prints the
uncorrected values). At the step where the vehicle is centred at ``x_centre`` the
recorded section forces (mode superposition plus the static correction of the truncated
modes, :func:`vbi_exudyn.solvers.common.member_force_terms`) equal the section forces of
the FE static solution (13 038 DOF, :func:`bridge_fem.statics.solve_static`) under the
wheel loads of that step (:func:`bridge_fem.member_forces.element_end_forces`,
:func:`~bridge_fem.member_forces.truss_axial_forces`), to 0.5 % of the largest value the
member sees in the crossing (the issue's tolerance). The sections lie off the loaded rail
segments at those steps, so the static reference needs no element-load term.
"""

import numpy as np
import pytest
from repo_scripts import load_script

from bridge_fem.statics import solve_static
from vbi_exudyn.solvers import solve

RTOL = 0.005
script = load_script("scenarios/validation/arch_member_forces.py")


@pytest.fixture(scope="module")
def crawl(arch, paper_problem):
    problem, sections = script.crawl_problem(arch, paper_problem("paper_fig3_single").bridge)
    return problem, solve(problem, "condensed"), sections


@pytest.mark.parametrize("x_centre", [35.0, 70.0, 105.0])
def test_arch_member_forces_equal_static_element_forces(arch, crawl, x_centre):
    problem, result, sections = crawl
    k = int(np.argmin(np.abs(result.contact_x[:, 0, :].mean(axis=1) - x_centre)))
    u = solve_static(arch.model, script.static_loads(arch, problem, result, k),
                     check_mechanism=False)
    for section in sections:
        name = section[0]
        static = script.static_force(arch, section, u)
        history = result.member(name)
        peak = np.abs(history).max()
        assert peak > 0.0
        assert abs(history[k] - static) <= RTOL * peak, (name, history[k], static, peak)


def test_only_the_stringer_under_the_rail_carries_an_element_load_term(crawl):
    problem, _, sections = crawl
    assert [m.segment is not None for m in problem.member_outputs] == \
        [group == "stringers" for _, group, *_ in sections]
