"""The contact layout (vbi_exudyn.track.layout) and the rail transition of VBIProblem:
the rows both solvers use against the modal rail tables, the window's derivatives, the
wheel-force map, and the warning for rail jumps without a transition."""
import warnings

import numpy as np
import pytest

from bridge_fem.modal import modal_analysis
from vbi_exudyn.errors import InputError
from vbi_exudyn.problem import SprungMassTrain, beam_problem
from vbi_exudyn.solvers.exudyn import ExudynSolver
from vbi_exudyn.solvers.exudyn.solver import _warn_rail_ends
from vbi_exudyn.track.irregularity import generate_irregularity
from vbi_exudyn.track.layout import ContactRows
from vbi_exudyn.vehicles import AxleLoads, load_sprung_mass, paper_train


@pytest.fixture(scope="module")
def modes(beam):
    return modal_analysis(beam.model, n_modes=12, deck_nodes=beam.deck_nodes)


def _problem(beam, modes, transition, train=None, **kw):
    train = train or paper_train(1)
    irregularity = generate_irregularity("german_low", x_begin_m=-40.0, length_m=120.0,
                                         seed=3, min_wavelength_m=3.0)
    return beam_problem(beam, modes, train, speed=30.0, dt=1e-3, run_in=5.0,
                        irregularity=irregularity, rail_foundation=None,
                        rail_transition_length=transition, **kw)


@pytest.mark.parametrize("transition", [0.0, 3.0])
@pytest.mark.parametrize("t", [0.1, 0.3, 0.55, 0.9])
def test_layout_rows_are_the_windowed_modal_rail_rows(beam, modes, transition, t):
    """Every row of a 31-DOF train: left/right vertical rail row, mean lateral row, with
    the window's product rule; the irregularity part r_v ± r_c/2, r_a."""
    problem = _problem(beam, modes, transition)
    layout = problem.contact_layout()
    x = problem.contact_x(t).ravel()
    rows = layout.rail_rows(x, np.arange(layout.n_rows))          # (3, 12, n_modes)
    left, right = problem.rail_rows(x)
    for d, (lv, rv, ll, rl) in enumerate([
            (left.vertical, right.vertical, left.lateral, right.lateral),
            (left.vertical_dx, right.vertical_dx, left.lateral_dx, right.lateral_dx),
            (left.vertical_dxx, right.vertical_dxx, left.lateral_dxx, right.lateral_dxx)]):
        expected = np.concatenate([np.stack([lv, rv], axis=1).reshape(8, -1),
                                   0.5 * (ll + rl)])
        np.testing.assert_allclose(rows[d], expected, rtol=1e-12,
                                   atol=1e-12 * np.abs(expected).max())
    if transition == 0.0:
        table = problem.track.left_table.evaluate(x)
        np.testing.assert_array_equal(left.vertical, table.vertical)
        np.testing.assert_array_equal(left.lateral_dxx, table.lateral_dxx)
    at = problem.irregularity.evaluate(x)
    irr = layout.irregularity(x)                                   # (12, 3)
    np.testing.assert_allclose(irr[0:8:2, 0], at.rail_vertical_plus_y[0])
    np.testing.assert_allclose(irr[1:8:2, 0], at.rail_vertical_minus_y[0])
    np.testing.assert_allclose(irr[8:, 0], at.alignment[0])
    np.testing.assert_allclose(irr[8:, 2], at.alignment[2])


# steps 255 / 256: the last of a block of rows and the first of the next
# (ExudynModel._step_rows); 0.1234567: not an output time (rows evaluated on their own);
# block_bytes: blocks of 2 steps
@pytest.mark.parametrize("t, block_bytes", [(0.1, None), (0.255, None), (0.256, None),
                                            (0.55, None), (0.1234567, None), (0.255, 1),
                                            (0.55, 2)])
def test_exudyn_contact_state_groups_the_layout_rows_per_wheelset(beam, modes, t,
                                                                  block_bytes, monkeypatch):
    problem = _problem(beam, modes, 3.0)
    model = ExudynSolver(problem).build()
    if block_bytes is not None:
        from vbi_exudyn.solvers.exudyn import model as exudyn_model

        layout = problem.contact_layout()
        monkeypatch.setattr(exudyn_model, "_ROW_BLOCK_BYTES",
                            block_bytes * 8 * layout.n_rows * modes.n_modes)
    model.contact_state(t - 0.01)          # a block before t's, when t is an output time
    state = model.contact_state(t)
    x = problem.contact_x(t).ravel()
    left, right = problem.rail_rows(x)
    expected = np.stack([left.vertical, right.vertical, 0.5 * (left.lateral + right.lateral)],
                        axis=1)
    expected[~state.on_bridge.ravel()] = 0.0
    np.testing.assert_allclose(state.rows.reshape(expected.shape), expected,
                               atol=1e-12 * np.abs(modes.phi).max())
    at = problem.irregularity.evaluate(x)
    np.testing.assert_allclose(state.rhs[..., 0].ravel(), at.rail_vertical_plus_y[0])
    np.testing.assert_allclose(state.rhs[..., 1].ravel(), at.rail_vertical_minus_y[0])
    np.testing.assert_allclose(state.rhs[..., 2].ravel(), at.alignment[0])
    assert np.all(state.rows[~state.on_bridge] == 0.0)


def test_rail_window_shape_and_derivatives(beam, modes):
    problem = _problem(beam, modes, 4.0)
    x = np.linspace(-2.0, 27.0, 29001)
    s, s1, s2 = problem.rail_window(x)
    assert s[0] == 0.0 and s[-1] == 0.0
    np.testing.assert_allclose(s[(x >= 4.0) & (x <= 21.0)], 1.0)
    assert np.all((s >= 0.0) & (s <= 1.0))
    h = x[1] - x[0]
    np.testing.assert_allclose(np.gradient(s, h)[1:-1], s1[1:-1], atol=2e-5)
    np.testing.assert_allclose(np.gradient(s1, h)[1:-1], s2[1:-1], atol=5e-4)
    # C2: value, slope and curvature vanish at both ends of each transition
    ends = problem.rail_window(np.array([0.0, 4.0, 21.0, 25.0]))
    np.testing.assert_allclose(ends[1:], 0.0, atol=1e-14)
    # the windowed rows follow the product rule
    xs = np.array([1.3, 2.9, 23.4])
    left, _ = problem.rail_rows(xs)
    raw = problem.track.left_table.evaluate(xs)
    w = problem.rail_window(xs)
    np.testing.assert_allclose(left.vertical_dx, w[1, :, None] * raw.vertical
                               + w[0, :, None] * raw.vertical_dx)
    np.testing.assert_allclose(left.vertical_dxx, w[2, :, None] * raw.vertical
                               + 2 * w[1, :, None] * raw.vertical_dx
                               + w[0, :, None] * raw.vertical_dxx)


def test_rail_transition_validation(beam, modes):
    with pytest.raises(InputError, match="rail_transition_length"):
        _problem(beam, modes, -1.0)
    with pytest.raises(InputError, match="rail_transition_length"):
        _problem(beam, modes, 13.0)


def test_moving_loads_and_single_contact_rows(beam, modes):
    loads = AxleLoads("two", [0.0, 3.0], [1e5, 2e5])
    problem = beam_problem(beam, modes, loads, speed=20.0, dt=1e-3, run_in=0.0,
                           rail_foundation=None, rail_transition_length=2.0)
    model = ExudynSolver(problem).build()
    t = 0.6
    x = problem.contact_x(t).ravel()
    left, _ = problem.rail_rows(x)
    np.testing.assert_allclose(model.moving_load_modal_force(t),
                               -(np.array([1e5, 2e5]) @ left.vertical), rtol=1e-12)
    assert model.contact_state(t).rows.shape == (2, 1, 0, modes.n_modes)
    assert problem.contact_layout().n_rows == 0
    vehicle = load_sprung_mass("sprung_mass_1dof")
    problem = _problem(beam, modes, 0.0, train=SprungMassTrain((vehicle,), (0.0,)))
    state = ExudynSolver(problem).build().contact_state(0.4)
    x = problem.contact_x(0.4).ravel()
    left, _ = problem.rail_rows(x)
    np.testing.assert_allclose(state.rows[:, 0, 0], left.vertical)
    at = problem.irregularity.evaluate(x)
    np.testing.assert_allclose(state.rhs[:, :, 0].ravel(), at.rail_vertical_plus_y[0])


def test_wheel_forces_map_rows_to_wheels(beam, modes):
    """Row multipliers -> P (left, right) and Q per wheelset: a hand-made λ."""
    problem = beam_problem(beam, modes, paper_train(2), speed=30.0, dt=1e-3, run_in=5.0)
    layout = problem.contact_layout()
    lam = np.arange(1.0, 25.0)                    # 2 vehicles x 12 rows
    P, Q = layout.wheel_forces(lam[None])
    assert P.shape == (1, 2, 4, 2) and Q.shape == (1, 2, 4)
    np.testing.assert_array_equal(P[0, 0], lam[:8].reshape(4, 2))
    np.testing.assert_array_equal(Q[0, 1], lam[20:24])
    vehicle = load_sprung_mass("sprung_mass_1dof")
    problem = _problem(beam, modes, 0.0, train=SprungMassTrain((vehicle,), (0.0,)))
    P, Q = problem.contact_layout().wheel_forces(np.array([[7.0]]))
    np.testing.assert_array_equal(P[0, 0, 0], [7.0, 7.0])
    np.testing.assert_array_equal(Q, 0.0)


def test_rows_of_axle_groups_and_rejects_uneven_layouts():
    rows = ContactRows(("a", "b", "c", "d"), [0, 1, 0, 1], [0, 0, 1, 1], np.zeros((4, 2)),
                       np.zeros((4, 3)), np.zeros((4, 3)))
    np.testing.assert_array_equal(rows.rows_of_axle(2), [[0, 2], [1, 3]])
    uneven = ContactRows(("a", "b", "c"), [0, 1, 0], [0, 0, 1], np.zeros((3, 2)),
                         np.zeros((3, 3)), np.zeros((3, 3)))
    with pytest.raises(InputError, match="same number of rows"):
        uneven.rows_of_axle(2)


def test_warning_for_rail_jumps_without_transition(beam, modes):
    with pytest.warns(UserWarning, match="rail_transition_length"):
        _warn_rail_ends(_problem(beam, modes, 0.0), stacklevel=2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _warn_rail_ends(_problem(beam, modes, 3.0), stacklevel=2)
        vehicle = load_sprung_mass("sprung_mass_1dof")     # massless contact point
        _warn_rail_ends(_problem(beam, modes, 0.0, train=SprungMassTrain((vehicle,), (0.0,))), stacklevel=2)


# ------------------------------------------------- the rail on its foundation (default)
def test_default_deck_ends_are_the_rail_on_its_foundation(beam, modes):
    """The default problem rides on ModalRailTable.on_foundation of its track tables:
    contacts are coupled up to the foundation's reach beyond the deck ends, while a
    result's on_bridge stays the deck (bridge_fem.track.RailFoundation)."""
    from bridge_fem.track import RailFoundation

    problem = beam_problem(beam, modes, paper_train(1), speed=30.0, dt=1e-3, run_in=5.0)
    assert problem.rail_foundation == RailFoundation()
    table = problem.track.left_table.on_foundation(RailFoundation())
    layout = problem.contact_layout()
    x = np.array([-3.0, -0.4, 0.3, 12.5, 24.8, 25.0 + 0.5 * RailFoundation().reach])
    _, expected = table.stacked(x)
    left, right = problem.rail_rows(x)
    np.testing.assert_array_equal(left.vertical, expected[:, 0, :modes.n_modes])
    np.testing.assert_array_equal(left.vertical_dxx, expected[:, 2, :modes.n_modes])
    assert layout.on_bridge(x).all()
    np.testing.assert_array_equal(problem.on_deck(x), [False, False, True, True, True, False])
    assert np.abs(left.vertical[0]).max() > 0.0           # the rail bends onto the abutment
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _warn_rail_ends(problem, stacklevel=2)


def test_two_deck_end_models_are_refused(beam, modes):
    with pytest.raises(InputError, match="rail_foundation"):
        beam_problem(beam, modes, paper_train(1), speed=30.0, dt=1e-3, run_in=5.0,
                     rail_transition_length=3.0)
    with pytest.raises(InputError, match="rail_foundation"):
        beam_problem(beam, modes, paper_train(1), speed=30.0, dt=1e-3, run_in=5.0,
                     rail_foundation="stiff")


@pytest.mark.parametrize("transition", [0.0, 3.0])
@pytest.mark.parametrize("train", ["vehicles", "axle_loads"])
def test_rows_of_a_block_of_steps_are_the_rows_of_each_step(beam, modes, transition, train):
    """ContactLayout.rows_on_bridge (the condensed solver's block evaluation) gives, for
    every (time, row) pair on the bridge, exactly the rows rail_rows / load_rows give at
    that time alone (the same evaluation, batched)."""
    loads = AxleLoads("four", np.array([0.0, 2.5, 17.5, 20.0]), np.full(4, 1.7e5))
    problem = _problem(beam, modes, transition,
                       train=paper_train(1) if train == "vehicles" else loads)
    layout = problem.contact_layout()
    times = problem.times[::37]
    X = layout.positions(times).reshape(times.size, -1)
    t_idx, r_idx, B = layout.rows_on_bridge(X)
    assert 0 < t_idx.size and np.all(np.diff(t_idx) >= 0)
    for k in range(times.size):
        mine = t_idx == k
        on = layout.on_bridge(X[k])
        expected_idx = np.flatnonzero(on[layout.row_axle] if layout.n_rows else on)
        np.testing.assert_array_equal(r_idx[mine], expected_idx)
        one = (layout.rail_rows(X[k], expected_idx) if layout.n_rows
               else layout.load_rows(X[k], expected_idx))
        np.testing.assert_array_equal(B[:, mine], one)
