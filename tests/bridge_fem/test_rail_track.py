"""Rail lines (bridge_fem.track): Hermite rail rows, their derivatives, continuity, the
sign of ry against a static beam solution, the modal fast path and input errors.

Tolerances: exact-reproduction checks 1e-12 relative to the largest value of the checked
quantity (round-off of cubic evaluation); finite differences 1e-6 relative (central
differences with a step of 1e-5 m have a truncation error ~1e-10 and a round-off error
~1e-11 here); static beam solutions 1e-10 relative (the sparse solve).
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from bridge_fem.errors import FEModelError
from bridge_fem.modal import modal_analysis
from bridge_fem.model import FEModel
from bridge_fem.sections import BeamSection, Material
from bridge_fem.simple import YANG_YAU_MATERIAL, YANG_YAU_SECTION, simply_supported_beam
from bridge_fem.statics import solve_static
from bridge_fem.track import ModalRailTable, RailLine, hermite_basis, rail_lines

UY, UZ, RX, RY, RZ = 1, 2, 3, 4, 5
FIELDS = ("vertical", "vertical_dx", "vertical_dxx", "lateral", "lateral_dx", "lateral_dxx")
RAIL_Y, RAIL_Z = 1.2, 0.3
# non-uniform node spacing along the rail [m]
RAIL_X = np.array([0.0, 0.7, 1.9, 2.4, 4.1, 4.6, 6.3, 7.0, 8.8, 9.5])
HEIGHTS = [pytest.param(0.0, id="h=0"), pytest.param(0.6, id="h=0.6")]


def _line_model(seed: int = 0):
    """A node cloud with one rail line (nodes shuffled in the numbering), another line at
    -y and scattered nodes; returns (model, rail node indices in x order)."""
    rng = np.random.default_rng(seed)
    on_line = np.column_stack([RAIL_X, np.full(RAIL_X.size, RAIL_Y), np.full(RAIL_X.size, RAIL_Z)])
    other = np.column_stack([RAIL_X, np.full(RAIL_X.size, -RAIL_Y), np.full(RAIL_X.size, RAIL_Z)])
    scattered = np.column_stack([rng.uniform(0, 9.5, 8), rng.uniform(-3, 3, 8) + 5.0,
                                 rng.uniform(-2, 2, 8)])
    xyz = np.concatenate([on_line, other, scattered])
    perm = rng.permutation(len(xyz))
    model = FEModel(xyz[perm])
    inverse = np.argsort(perm)
    return model, inverse[:RAIL_X.size]


@pytest.fixture(scope="module")
def line():
    return _line_model()


def _rail(line, h=0.0):
    model, nodes = line
    return RailLine.from_nodes(model, nodes, rail_height=h, name="test")


def _random_x(rng, n, margin=0.0):
    """Random positions inside segments, at least ``margin`` (fraction of ℓ) from nodes."""
    seg = rng.integers(0, RAIL_X.size - 1, n)
    xi = rng.uniform(margin, 1.0 - margin, n)
    return RAIL_X[seg] + xi * np.diff(RAIL_X)[seg]


def _dense(rows, name):
    return getattr(rows, name).toarray()


# ---------------------------------------------------------------- exact cubic field
@pytest.mark.parametrize("h", HEIGHTS)
def test_imposed_cubic_field_is_reproduced(line, h):
    model, nodes = line
    rail = _rail(line, h)
    rng = np.random.default_rng(1)
    a = rng.uniform(-1e-3, 1e-3, 4)                 # w = a0 + a1 x + a2 x^2 + a3 x^3
    b = rng.uniform(-1e-3, 1e-3, 4)                 # v
    q = rng.uniform(-1e-3, 1e-3, 3)                 # twist rx, quadratic
    P = np.polynomial.polynomial
    w = lambda x, d=0: P.polyval(x, P.polyder(a, d) if d else a)      # noqa: E731
    v = lambda x, d=0: P.polyval(x, P.polyder(b, d) if d else b)      # noqa: E731
    rx = lambda x, d=0: P.polyval(x, P.polyder(q, d) if d else q)     # noqa: E731
    u = rng.standard_normal(model.n_dof)            # noise on every DOF not on the rail
    u[6 * nodes + UZ] = w(RAIL_X)
    u[6 * nodes + RY] = -w(RAIL_X, 1)               # dw/dx = -ry
    u[6 * nodes + UY] = v(RAIL_X)
    u[6 * nodes + RZ] = v(RAIL_X, 1)                # dv/dx = +rz
    u[6 * nodes + RX] = rx(RAIL_X)
    u[6 * nodes + 0] = rng.standard_normal(nodes.size)   # ux is never used
    x = np.concatenate([rng.uniform(RAIL_X[0], RAIL_X[-1], 200), RAIL_X])
    rows = rail.rows(x)
    expected = {"vertical": w(x), "vertical_dx": w(x, 1), "vertical_dxx": w(x, 2),
                "lateral": v(x) - h * rx(x), "lateral_dx": v(x, 1) - h * rx(x, 1),
                "lateral_dxx": v(x, 2) - h * rx(x, 2)}
    for name in FIELDS:
        got = getattr(rows, name) @ u
        scale = np.abs(expected[name]).max()
        err = np.abs(got - expected[name]).max() / scale
        assert err < 1e-12, f"{name}: relative error {err:.2e}"


def test_hermite_basis_partition_and_endpoint_values():
    ell = 1.7
    xi = np.array([0.0, 1.0])
    N, dN, ddN = hermite_basis(xi, ell)
    np.testing.assert_allclose(N, [[1, 0, 0, 0], [0, 0, 1, 0]], atol=1e-15)
    np.testing.assert_allclose(dN, [[0, 1, 0, 0], [0, 0, 0, 1]], atol=1e-15)
    # rigid translation and rotation: f = 1 and f = x reproduced everywhere
    xi = np.linspace(-0.2, 1.2, 15)
    N, dN, ddN = hermite_basis(xi, ell)
    np.testing.assert_allclose(N @ [1, 0, 1, 0], 1.0, rtol=1e-14)
    np.testing.assert_allclose(N @ [0, 1, ell, 1], xi * ell, atol=1e-14)
    np.testing.assert_allclose(ddN @ [0, 1, ell, 1], 0.0, atol=1e-14)


# ------------------------------------------------------------- finite differences
@pytest.mark.parametrize("h", HEIGHTS)
@pytest.mark.parametrize("direction", ["vertical", "lateral"])
def test_derivative_rows_match_finite_differences(line, direction, h):
    rail = _rail(line, h)
    rng = np.random.default_rng(2)
    x = _random_x(rng, 60, margin=0.01)              # keep x ± δ inside one segment
    delta = 1e-5
    plus, minus, mid = rail.rows(x + delta), rail.rows(x - delta), rail.rows(x)
    for value, deriv in ((direction, direction + "_dx"),
                         (direction + "_dx", direction + "_dxx")):
        fd = (_dense(plus, value) - _dense(minus, value)) / (2 * delta)
        exact = _dense(mid, deriv)
        err = np.abs(fd - exact).max() / np.abs(exact).max()
        assert err < 1e-6, f"d/dx {value} vs {deriv}: relative error {err:.2e}"


# ---------------------------------------------------------------------- continuity
@pytest.mark.parametrize("h", HEIGHTS)
@pytest.mark.parametrize("direction", ["vertical", "lateral"])
def test_value_and_slope_continuous_across_nodes(line, direction, h):
    model, _ = line
    rail = _rail(line, h)
    u = np.random.default_rng(3).standard_normal(model.n_dof)
    x = RAIL_X[1:-1]                                  # interior nodes
    left, right = rail.rows(x, side="left"), rail.rows(x, side="right")
    assert np.all(left.segment == np.arange(x.size)) and np.all(right.segment == left.segment + 1)
    for name in (direction, direction + "_dx"):
        a, b = getattr(left, name) @ u, getattr(right, name) @ u
        err = np.abs(a - b).max() / np.abs(a).max()
        assert err < 1e-13, f"{name} jumps across a node: relative {err:.2e}"
    # the test can see a jump: the curvature of a random field does jump (C1, not C2)
    jump = getattr(left, direction + "_dxx") @ u - getattr(right, direction + "_dxx") @ u
    assert np.abs(jump).max() > 1e-3 * np.abs(getattr(left, direction + "_dxx") @ u).max()


# ------------------------------------------------------- static beams: sign of ry
def _ss_point_load(x, a, L, P, EI):
    """Deflection w, slope, curvature of a simply supported beam, downward load P at a
    (w positive up, sagging curvature positive)."""
    b = L - a
    left = x <= a
    xl, xr = x, L - x
    w = np.where(left, -P * b * xl * (L**2 - b**2 - xl**2), -P * a * xr * (L**2 - a**2 - xr**2))
    dw = np.where(left, -P * b * (L**2 - b**2 - 3 * xl**2), P * a * (L**2 - a**2 - 3 * xr**2))
    ddw = np.where(left, 6 * P * b * xl, 6 * P * a * xr)
    return np.stack([w, dw, ddw]) / (6 * EI * L)


@pytest.mark.parametrize("direction", ["vertical", "lateral"])
def test_simply_supported_beam_static_deflection_line(direction):
    L, n_el = 25.0, 10
    bridge = simply_supported_beam(L, n_el)
    model = bridge.model
    rail = RailLine.from_nodes(model, bridge.deck_nodes)
    E = YANG_YAU_MATERIAL.E
    EI = E * (YANG_YAU_SECTION.Iy if direction == "vertical" else YANG_YAU_SECTION.Iz)
    loads = [(7.5, 2.0e5), (12.5, 1.0e5), (20.0, 3.0e5)]          # (a [m], P [N])
    f = np.zeros(model.n_dof)
    local = UZ if direction == "vertical" else UY
    sign = -1.0 if direction == "vertical" else 1.0   # vertical: downward; lateral: +Y
    for a, P in loads:
        node = int(np.argmin(np.abs(model.nodes[:, 0] - a)))
        f[6 * node + local] += sign * P
    u = solve_static(model, f)
    x = np.linspace(0.0, L, 401)
    expected = -sign * sum(_ss_point_load(x, a, P=P, L=L, EI=EI) for a, P in loads)
    rows = rail.rows(x)
    for d, suffix in enumerate(("", "_dx", "_dxx")):
        got = getattr(rows, direction + suffix) @ u
        err = np.abs(got - expected[d]).max() / np.abs(expected[d]).max()
        assert err < 1e-10, f"{direction}{suffix}: relative error {err:.2e}"
    # the sign stated in the module docstring, at the left bearing
    if direction == "vertical":
        assert u[6 * bridge.deck_nodes[0] + RY] > 0      # sagging: w' < 0, ry = -w' > 0
    else:
        assert u[6 * bridge.deck_nodes[0] + RZ] > 0      # bulging to +Y: v' = rz > 0


@pytest.mark.parametrize("direction", ["vertical", "lateral"])
def test_cantilever_tip_load_non_uniform_mesh(direction):
    x_nodes = np.array([0.0, 0.4, 1.5, 1.9, 3.2, 4.0, 5.5, 6.0])
    L, P = x_nodes[-1], 4.0e4
    material = Material(E=2.1e11, nu=0.3, density=7850.0)
    section = BeamSection(area=0.02, Iy=3e-4, Iz=1.2e-4, J=5e-5)
    nodes = np.column_stack([x_nodes, np.full(x_nodes.size, 0.8), np.full(x_nodes.size, -0.4)])
    model = FEModel(nodes)
    conn = np.column_stack([np.arange(x_nodes.size - 1), np.arange(1, x_nodes.size)])
    model.add_beams("cantilever", conn, section, material, ref_vector=(0, 0, 1),
                    rotary_inertia=False)
    model.fix(0, "fixed")
    f = np.zeros(model.n_dof)
    local, sign, I = (UZ, -1.0, section.Iy) if direction == "vertical" else (UY, 1.0, section.Iz)
    f[6 * (x_nodes.size - 1) + local] = sign * P
    u = solve_static(model, f)
    (rail,) = rail_lines(model, [(0.8, -0.4)])
    x = np.linspace(0.0, L, 301)
    c = sign * P / (6 * material.E * I)              # w = c x^2 (3L - x)
    expected = [c * x**2 * (3 * L - x), c * (6 * L * x - 3 * x**2), c * (6 * L - 6 * x)]
    rows = rail.rows(x)
    for d, suffix in enumerate(("", "_dx", "_dxx")):
        got = getattr(rows, direction + suffix) @ u
        err = np.abs(got - expected[d]).max() / np.abs(expected[d]).max()
        assert err < 1e-10, f"{direction}{suffix}: relative error {err:.2e}"


# ------------------------------------------------------------- modal fast path
@pytest.fixture(scope="module")
def ss_modes():
    bridge = simply_supported_beam(25.0, 16)
    return bridge, modal_analysis(bridge.model, n_modes=12)


def _check_table(rail, phi, x, side):
    table = ModalRailTable.from_modes(rail, phi)
    phi = getattr(phi, "phi", phi)
    fast = table.evaluate(x, side=side)
    rows = rail.rows(x, side=side)
    np.testing.assert_array_equal(fast.on_bridge, rows.on_bridge)
    for name in FIELDS:
        expected = getattr(rows, name) @ phi
        got = getattr(fast, name)
        assert got.shape == (x.size, phi.shape[1])
        err = np.abs(got - expected).max() / np.abs(expected).max()
        assert err < 1e-12, f"{name}: relative difference {err:.2e}"
    # the raw buffer behind evaluate
    m = phi.shape[1]
    on, full = table.stacked(x, side=side)
    assert full.shape == (x.size, 3, 2 * m)
    np.testing.assert_array_equal(on, fast.on_bridge)
    np.testing.assert_array_equal(full[:, 0, :m], fast.vertical)
    np.testing.assert_array_equal(full[:, 2, m:], fast.lateral_dxx)
    # the value-only (and value + slope) evaluation is the same rows
    for n in (1, 2):
        _, part = table.stacked(x, side=side, n_derivatives=n)
        assert part.shape == (x.size, n, 2 * m)
        np.testing.assert_allclose(part, full[:, :n], rtol=1e-14, atol=1e-14 * np.abs(full).max())


@pytest.mark.parametrize("side", ["right", "left"])
def test_modal_table_equals_rows_times_phi_beam_modes(ss_modes, side):
    bridge, modes = ss_modes
    rail = RailLine.from_nodes(bridge.model, bridge.deck_nodes)
    x = np.concatenate([np.random.default_rng(4).uniform(-3.0, 28.0, 80),
                        bridge.model.nodes[bridge.deck_nodes, 0]])
    _check_table(rail, modes, x, side)          # a ModalBridge is accepted directly


@pytest.mark.parametrize("h", HEIGHTS)
@pytest.mark.parametrize("side", ["right", "left"])
def test_modal_table_equals_rows_times_phi_random_shapes(line, h, side):
    model, _ = line
    rail = _rail(line, h)
    rng = np.random.default_rng(5)
    phi = rng.standard_normal((model.n_dof, 100))
    x = np.concatenate([rng.uniform(-1.0, 10.5, 40), RAIL_X])
    _check_table(rail, phi, x, side)


def test_modal_table_of_a_sparse_basis_equals_the_dense_one(line):
    """A sparse basis (the rail DOFs of a full FE model, as the condensed solver's FE
    bridge uses) gives the table of the same basis held densely."""
    model, _ = line
    rail = _rail(line, 0.0)
    columns = np.arange(0, model.n_dof, 3)
    dense = np.zeros((model.n_dof, columns.size))
    dense[columns, np.arange(columns.size)] = 1.0
    sparse_table = ModalRailTable.from_modes(rail, sp.csr_matrix(dense))
    np.testing.assert_array_equal(sparse_table.coefficients,
                                  ModalRailTable.from_modes(rail, dense).coefficients)


# --------------------------------------------------------------------- off bridge
def test_off_bridge_rows_are_zero(line):
    model, _ = line
    rail = _rail(line, 0.6)
    x = np.array([-5.0, -1e-9, RAIL_X[0], 3.0, RAIL_X[-1], RAIL_X[-1] + 1e-9, 50.0])
    rows = rail.rows(x)
    np.testing.assert_array_equal(rows.on_bridge, [False, False, True, True, True, False, False])
    np.testing.assert_array_equal(rows.segment[~rows.on_bridge], -1)
    off = np.flatnonzero(~rows.on_bridge)
    for name in FIELDS:
        matrix = getattr(rows, name)
        assert matrix.format == "csr" and matrix.shape == (x.size, model.n_dof)
        assert matrix[off].nnz == 0, name
        assert matrix[2:5].nnz > 0, name
    table = ModalRailTable.from_modes(rail, np.random.default_rng(6).standard_normal(
        (model.n_dof, 7)))
    fast = table.evaluate(x)
    np.testing.assert_array_equal(fast.on_bridge, rows.on_bridge)
    for name in FIELDS:
        assert np.all(getattr(fast, name)[off] == 0.0), name
    # all positions off the bridge
    empty = rail.rows(np.array([-2.0, 20.0]))
    assert all(getattr(empty, name).nnz == 0 for name in FIELDS)


def test_row_sparsity_pattern(line):
    model, nodes = line
    x = np.array([RAIL_X[4] + 0.3])                   # segment 4: nodes 4, 5
    seg_nodes = nodes[[4, 5]]
    rows0 = _rail(line, 0.0).rows(x)
    np.testing.assert_array_equal(np.sort(rows0.vertical.indices),
                                  np.sort(np.concatenate([6 * seg_nodes + UZ, 6 * seg_nodes + RY])))
    np.testing.assert_array_equal(np.sort(rows0.lateral.indices),
                                  np.sort(np.concatenate([6 * seg_nodes + UY, 6 * seg_nodes + RZ])))
    rows_h = _rail(line, 0.6).rows(x)
    rx_cols = np.sort(rows_h.lateral.indices[rows_h.lateral.indices % 6 == RX])
    np.testing.assert_array_equal(rx_cols, np.sort(6 * nodes[3:7] + RX))   # nodes i-1 .. j+1
    np.testing.assert_array_equal(rows_h.vertical.indices, rows0.vertical.indices)


# --------------------------------------------------------------- rail_lines helper
def test_rail_lines_finds_and_orders_nodes(line):
    model, nodes = line
    left, right = rail_lines(model, [(RAIL_Y, RAIL_Z), (-RAIL_Y, RAIL_Z)], names=["L", "R"])
    np.testing.assert_array_equal(left.nodes, nodes)
    np.testing.assert_allclose(left.x, RAIL_X)
    assert left.y == pytest.approx(RAIL_Y, abs=1e-12) and left.z == pytest.approx(RAIL_Z, abs=1e-12)
    assert left.name == "L"
    assert right.y == -RAIL_Y and right.n_nodes == RAIL_X.size
    assert left.x_start == RAIL_X[0] and left.x_end == RAIL_X[-1]
    # a candidate subset restricts the search
    (sub,) = rail_lines(model, [(RAIL_Y, RAIL_Z)], nodes=nodes[2:6])
    np.testing.assert_array_equal(sub.nodes, nodes[2:6])


# ------------------------------------------------------------------------- errors
def _bad_cases(model, nodes):
    return {
        "one node": (lambda: RailLine.from_nodes(model, nodes[:1]), "at least 2 nodes"),
        "no node": (lambda: RailLine.from_nodes(model, []), "at least 2 nodes"),
        "reversed": (lambda: RailLine.from_nodes(model, nodes[::-1]), "x must increase"),
        "repeated node": (lambda: RailLine.from_nodes(model, nodes[[0, 1, 1, 2]]),
                          "x must increase"),
        "y not constant": (lambda: RailLine.from_nodes(
            model, np.r_[nodes[:3], _other_line_node(model, 4.1)]), "y is not constant"),
        "z not constant": (lambda: RailLine.from_nodes(
            FEModel(np.column_stack([RAIL_X[:3], [0, 0, 0], [0, 0.01, 0]])), [0, 1, 2]),
            "z is not constant"),
        "missing node": (lambda: RailLine.from_nodes(model, [nodes[0], model.n_nodes]),
                         "not in the model"),
        "infinite height": (lambda: RailLine.from_nodes(model, nodes, rail_height=np.inf),
                            "rail_height"),
        "no node on line": (lambda: rail_lines(model, [(9.0, 9.0)]), "0 node"),
        "one node on line": (lambda: rail_lines(model, [(RAIL_Y, RAIL_Z)], nodes=nodes[:1]),
                             "1 node"),
        "nan position": (lambda: RailLine.from_nodes(model, nodes).rows([1.0, np.nan]),
                         "finite"),
        "bad side": (lambda: RailLine.from_nodes(model, nodes).rows([1.0], side="middle"),
                     "side"),
        "bad side, modal": (lambda: ModalRailTable.from_modes(
            RailLine.from_nodes(model, nodes), np.zeros((model.n_dof, 2))).evaluate([1.0], "up"),
            "side"),
        "phi shape": (lambda: ModalRailTable.from_modes(RailLine.from_nodes(model, nodes),
                                                       np.zeros((5, 3))), "mode shapes"),
    }


def _other_line_node(model, x):
    """Index of the node of the -y line nearest to x."""
    cand = np.flatnonzero(np.isclose(model.nodes[:, 1], -RAIL_Y))
    return cand[np.argmin(np.abs(model.nodes[cand, 0] - x))]


BAD = list(_bad_cases(*_line_model()).keys())


@pytest.mark.parametrize("case", BAD)
def test_bad_rail_definitions_raise_one_line_error(line, case):
    call, match = _bad_cases(*line)[case]
    with pytest.raises(FEModelError, match=match) as info:
        call()
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("h", HEIGHTS)
def test_two_node_rail(h):
    """One segment: cubic w and v reproduced, uniform twist (linear rx) too, modal path."""
    model = FEModel(np.array([[1.0, 0.5, 0.0], [3.5, 0.5, 0.0], [2.0, -1.0, 0.0]]))
    (rail,) = rail_lines(model, [(0.5, 0.0)], rail_height=h)
    np.testing.assert_array_equal(rail.nodes, [0, 1])
    a, b, kappa = np.array([1e-3, -2e-3, 5e-4, 3e-4]), np.array([0, 1e-3, -1e-3, 4e-4]), 2e-3
    P = np.polynomial.polynomial
    xn = np.array([1.0, 3.5])
    u = np.zeros(model.n_dof)
    u[[2, 8]] = P.polyval(xn, a)
    u[[4, 10]] = -P.polyval(xn, P.polyder(a))
    u[[1, 7]] = P.polyval(xn, b)
    u[[5, 11]] = P.polyval(xn, P.polyder(b))
    u[[3, 9]] = kappa * xn
    x = np.linspace(1.0, 3.5, 11)
    rows = rail.rows(x)
    np.testing.assert_allclose(rows.vertical @ u, P.polyval(x, a), rtol=1e-12, atol=0)
    np.testing.assert_allclose(rows.vertical_dxx @ u, P.polyval(x, P.polyder(a, 2)), rtol=1e-12)
    np.testing.assert_allclose(rows.lateral @ u, P.polyval(x, b) - h * kappa * x,
                               rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(rows.lateral_dx @ u, P.polyval(x, P.polyder(b)) - h * kappa,
                               rtol=1e-12, atol=1e-18)
    phi = np.random.default_rng(7).standard_normal((model.n_dof, 5))
    fast = ModalRailTable.from_modes(rail, phi).evaluate(np.r_[0.0, x, 4.0])
    slow = rail.rows(np.r_[0.0, x, 4.0])
    for name in FIELDS:
        np.testing.assert_allclose(getattr(fast, name), getattr(slow, name) @ phi,
                                   rtol=1e-12, atol=1e-12, err_msg=name)
