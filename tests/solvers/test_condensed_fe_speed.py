"""The full-FE condensed path's ordinary steps (:meth:`CondensedSolver._finish_fe_step`:
the bridge vectors updated once per step, the re-seat on the rail DOFs) against the
reference step (``CondensedOptions(compiled=False)``), and the two bridge products it
uses against dense linear algebra."""
import dataclasses

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from condensed_reference import assert_same_results, two_vehicles_on_beam

from vbi_exudyn.solvers import CondensedOptions, CondensedSolver
from vbi_exudyn.solvers.condensed.bridge import FEBridgeOperator, Rows
from vbi_exudyn.solvers.condensed.kernel import rail_block_product, sparse_rows_product

#: round-off of the regrouped arithmetic, relative to each history's peak
RTOL = 1e-10
#: the bridge's point accelerations: the trapezoidal rule keeps the round-off of the FE
#: mesh's stiffest modes undamped (spectral radius -> 1 as omega h -> infinity), so
#: round-off differences there add up over the run (base17 against e09305f on the arch,
#: the same numerics regrouped: 6e-10 of the peak)
RTOL_BRIDGE_ACCELERATION = 1e-9


@pytest.fixture(scope="module")
def problem():
    return two_vehicles_on_beam()


def _assert_same(a, b):
    assert_same_results(a, b, rtol=RTOL, values_rtol=1e-8,
                        field_rtol={"bridge_acceleration": RTOL_BRIDGE_ACCELERATION})


@pytest.mark.parametrize("change", [{"constraint_projection": "every_step"},
                                    {"constraint_projection": "events"},
                                    {"constraint_projection": "none"},
                                    {"baumgarte_alpha": 50.0, "baumgarte_beta": 50.0}])
def test_fe_steps_equal_the_reference_step(problem, change):
    options = CondensedOptions(bridge_model="fe", **change)
    fast = CondensedSolver(problem, options)
    assert fast._fe_fast
    reference = CondensedSolver(problem, dataclasses.replace(options, compiled=False))
    assert not reference._fe_fast
    # 1300 steps: the first vehicle enters and leaves the beam, the second enters
    result, expected = fast.run(n_steps=1300), reference.run(n_steps=1300)
    if options.constraint_projection != "none":   # contacts enter and leave the beam
        assert expected.diagnostics.events
    _assert_same(result, expected)


def test_steps_outside_run_carry_no_deferred_corrections(problem):
    """:meth:`CondensedSolver.step` called on its own returns the bridge state itself
    (deferred corrections applied), that of the reference step."""
    options = CondensedOptions(bridge_model="fe")
    fast = CondensedSolver(problem, options)
    reference = CondensedSolver(problem, dataclasses.replace(options, compiled=False))
    st, ref = fast.initial_state(), reference.initial_state()
    for _ in range(800):                        # the first wheelsets on the beam
        st, ref = fast.step(st), reference.step(ref)
        assert st.bridge_pending is None
    assert fast.rows(800).idx.size
    for name in ("u_bridge", "v_bridge", "a_bridge", "forces", "u_vehicle"):
        x, y = getattr(st, name), getattr(ref, name)
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-10 * np.abs(y).max(), err_msg=name)


@pytest.mark.parametrize("contiguous", [True, False])
def test_rail_block_product_is_the_dense_product(contiguous):
    rng = np.random.default_rng(3)
    H = rng.standard_normal((60, 60))
    H = H + H.T
    rail = np.arange(10, 50) if contiguous else np.r_[2:15, 30:41, 55:60]
    B = np.zeros((7, rail.size))
    for i in range(B.shape[0]):                         # banded rows, as the contacts'
        start = rng.integers(0, rail.size - 6)
        B[i, start:start + 6] = rng.standard_normal(6)
    expected = B @ H[rail, :]
    np.testing.assert_allclose(rail_block_product(B, rail, H), expected, rtol=0,
                               atol=1e-13 * np.abs(expected).max())


def test_sparse_rows_product_is_the_dense_product():
    rng = np.random.default_rng(5)
    T = rng.standard_normal((9, 40))
    B = np.zeros((7, 40))
    for i in range(B.shape[0]):                         # banded rows, as the contacts'
        start = rng.integers(0, 34)
        B[i, start:start + 6] = rng.standard_normal(6)
    expected = B @ T.T
    np.testing.assert_allclose(sparse_rows_product(B, T), expected, rtol=0,
                               atol=1e-13 * np.abs(expected).max())


@pytest.mark.parametrize("max_rows", [0, 10_000])     # LU solve / rows of Zᵀ
def test_rail_solves_of_several_vectors(problem, max_rows):
    """``Z w = A_B⁻¹ E w`` for three vectors at once (:meth:`FEBridgeOperator.rail_solve`
    over every rail DOF, :meth:`~FEBridgeOperator.inv_rows_t` over some) equals a sparse
    direct solve of the Newmark matrix, column by column."""
    br = FEBridgeOperator(problem, 0.25, 0.5, problem.dt)
    br._max_product_rows = max_rows
    rail = np.arange(5, br.rail_free.size - 3)
    rows = Rows(np.zeros(0, dtype=int), np.zeros((3, 0, rail.size)), br.rail_free[rail],
                rail, np.zeros(0, dtype=bool))
    rng = np.random.default_rng(4)
    w_all = rng.standard_normal((3, br.rail_free.size))
    w_all[:, :5] = w_all[:, -3:] = 0.0
    got_all, got = br.rail_solve(w_all), br.inv_rows_t(w_all[:, rail], rows)
    h = problem.dt
    A = (br.M * (1.0 + 0.5 * h * br.alpha) + br.K * (0.5 * h * br.beta_r + 0.25 * h * h))
    for k in range(3):
        rhs = np.zeros(br.n)
        rhs[br.rail_free] = w_all[k]
        expected = spla.spsolve(A.tocsc(), rhs)
        for result in (got_all[k], got[k]):
            np.testing.assert_allclose(result, expected, rtol=0,
                                       atol=1e-10 * np.abs(expected).max())
