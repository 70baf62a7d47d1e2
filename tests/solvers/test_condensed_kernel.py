"""The condensed solver's compiled loop (:mod:`vbi_exudyn.solvers.condensed.kernel`)
against its reference, the numpy step (``CondensedOptions(compiled=False)``): the same
results to round-off on every output, whatever the projection, with events on and off
the bridge; the cases it does not cover run through the reference step."""
import dataclasses
from pathlib import Path

import numpy as np
import pytest
from condensed_reference import assert_same_results, two_vehicles_on_beam

import vbi_exudyn as vbi
from vbi_exudyn.errors import InputError
from vbi_exudyn.solvers import CondensedOptions, CondensedSolver

#: round-off of the regrouped arithmetic, relative to each history's peak
RTOL = 1e-11


@pytest.fixture(scope="module")
def problem():
    return two_vehicles_on_beam()


def _assert_same(a, b):
    assert_same_results(a, b, rtol=RTOL, values_rtol=1e-9)


@pytest.mark.parametrize("projection", ["every_step", "events", "none"])
def test_compiled_loop_equals_the_reference_step(problem, projection):
    options = CondensedOptions(constraint_projection=projection)
    compiled = CondensedSolver(problem, options)
    assert compiled._kernel_ready
    reference = CondensedSolver(problem, dataclasses.replace(options, compiled=False))
    assert not reference._kernel_ready
    _assert_same(compiled.run(), reference.run())


@pytest.mark.parametrize("change", [{"baumgarte_alpha": 50.0}, {"bridge_model": "fe"}])
def test_cases_outside_the_compiled_loop_use_the_reference_step(problem, change):
    assert not CondensedSolver(problem, CondensedOptions(**change))._kernel_ready


def test_the_compiled_option_is_validated():
    with pytest.raises(InputError, match="compiled: must be true or false"):
        CondensedOptions(compiled="yes")


@pytest.mark.slow
def test_compiled_loop_on_the_main_job():
    """The ten vehicles over the arch (scenarios/paper_fig3_ten.toml): 94 modes, up to
    ~80 contact rows on the bridge, 78 events."""
    scenario = vbi.load_scenario(Path(__file__).resolve().parents[2] / "scenarios"
                                 / "paper_fig3_ten.toml")
    problem = vbi.build_problem(scenario)
    options = scenario.solver_options("condensed")
    _assert_same(vbi.solve(problem, "condensed", options=options),
                 vbi.solve(problem, "condensed",
                           options=dataclasses.replace(options, compiled=False)))


def test_compiled_rail_rows_equal_the_layout_rows(problem):
    """The compiled row evaluator against ContactLayout.rows_on_bridge (the reference),
    on every (time, row) pair on the bridge of the run."""
    from vbi_exudyn.solvers.condensed.kernel import rail_rows

    layout = problem.contact_layout()
    X = layout.positions(problem.times).reshape(problem.times.size, -1)
    t_idx, r_idx, reference = layout.rows_on_bridge(X)
    t2, r2, x, comp, w_left, w_right = layout.pairs_on_bridge(X)
    np.testing.assert_array_equal(t2, t_idx)
    np.testing.assert_array_equal(r2, r_idx)
    left, right = layout.left_table, layout.right_table
    compiled = rail_rows(x, comp, w_left, w_right, left.x, left.coefficients, right.x,
                         right.coefficients)
    for d in range(3):
        np.testing.assert_allclose(compiled[d], reference[d], rtol=0,
                                   atol=1e-12 * np.abs(reference[d]).max(), err_msg=str(d))
