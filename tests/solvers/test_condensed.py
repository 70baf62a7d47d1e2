"""Unit checks of the condensed solver (:mod:`vbi_exudyn.solvers.condensed.solver`).

* the derivation: a wheel rolling over a rigid sinusoidal profile follows it and is
  pressed with m (g + v² r''); the per-step Schur-complement solution equals a dense
  Newmark step of the paper's Eq. (5)–(6) built from C*, K*, F*; a vehicle crawling over
  the bridge deflects it statically under its wheel forces, which add up to its weight;
* the FE variant: its rail rows equal :meth:`bridge_fem.track.RailLine.rows`, and on the
  beam it agrees with the modal bridge;
* drift and stabilisation: the projections and Baumgarte;
* the result contract: every field, shape and unit convention, HDF5 round trip, the
  car-body output points, external loads, the progress bar and input errors.
"""
import dataclasses

import numpy as np
import pytest

from bridge_fem.modal import ModalDamping, modal_analysis
from bridge_fem.sections import BeamSection
from bridge_fem.simple import simply_supported_beam
from vbi_exudyn.errors import InputError
from vbi_exudyn.problem import ExternalLoads, SprungMassTrain, beam_problem
from vbi_exudyn.results.file import read_result, write_result
from vbi_exudyn.solvers import CondensedOptions, CondensedSolver, solve
from vbi_exudyn.track.irregularity import generate_irregularity, load_irregularity_csv
from vbi_exudyn.vehicles import (
    GRAVITY,
    SprungMassParameters,
    load_vehicle,
    static_equilibrium,
)
from vbi_exudyn.vehicles.trains import AxleLoads, paper_train

STIFF = BeamSection(area=1.0, Iy=60.0, Iz=80.0, J=50.0, name="stiff")


@pytest.fixture(scope="module")
def stiff_beam():
    """A 30 m beam stiff enough for a 31-DOF vehicle at speed (midspan ≈ 1 mm)."""
    return simply_supported_beam(30.0, 24, section=STIFF)


@pytest.fixture(scope="module")
def stiff_modes(stiff_beam):
    return modal_analysis(stiff_beam.model, n_modes=None, f_max_hz=300.0,
                          deck_nodes=stiff_beam.deck_nodes)


@pytest.fixture(scope="module")
def stiff_irregularity():
    """German low-interference profile, ramped in from x = -60 m over 30 m."""
    return generate_irregularity("german_low", x_begin_m=-100.0, length_m=200.0,
                                 seed=11).with_run_in_ramp(-60.0, 30.0)


def _nrmse(a, b):
    """RMS difference normalised by the peak of b."""
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.max(np.abs(b)))


# --------------------------------------------------------------------- derivation
@pytest.fixture(scope="module")
def sine_profile(tmp_path_factory):
    """A rigid sinusoidal vertical profile (2 mm, 8 m wavelength) from a CSV file."""
    x = np.arange(-150.0, 60.0, 0.02)
    r = 2e-3 * np.sin(2 * np.pi * x / 8.0) * (x > -100.0) * np.clip((x + 100.0) / 20.0, 0, 1) ** 3
    path = tmp_path_factory.mktemp("profile") / "sine.csv"
    with open(path, "w") as f:
        f.write("x_m,vertical_m,lateral_m,cross_level_m\n")
        for xi, ri in zip(x, r):
            f.write(f"{xi:.4f},{ri:.12e},0,0\n")
    return load_irregularity_csv(path)


@pytest.mark.parametrize("projection", ["every_step", "none"])
def test_wheel_follows_rigid_sinusoid_with_closed_form_force(beam, beam_modes, sine_profile,
                                                             projection):
    """Massless suspension: a 1000 kg wheel (sprung mass 1 g) on the rigid run-in."""
    wheel = SprungMassParameters("wheel", sprung_mass=1e-3, stiffness=1e3, damping=2.0,
                                 unsprung_mass=1000.0)
    speed = 20.0
    problem = beam_problem(beam, beam_modes, SprungMassTrain((wheel,), (0.0,)), speed, 1e-3,
                           run_in=140.0, irregularity=sine_profile,
                           rail_foundation=None, rail_transition_length=0.0)
    result = solve(problem, "condensed", constraint_projection=projection)
    ground = ~result.on_bridge[:, 0, 0]
    assert ground.sum() > 6000
    x = result.contact_x[ground, 0, 0]
    r, _, r2 = sine_profile.evaluate(x).vertical
    P = result.wheel_normal_force[ground, 0, 0, 0]
    expected = wheel.unsprung_mass * (GRAVITY + speed ** 2 * r2)
    assert np.ptp(expected) > 0.05 * expected.mean()      # the profile matters
    # + the 1 g sprung mass's weight (its inertia is below 1e-3 N)
    np.testing.assert_allclose(P, expected + wheel.sprung_mass * GRAVITY, rtol=0, atol=1e-3)
    z = result.vehicle_displacement[ground, 0, 1]
    tol = 1e-12 if projection == "every_step" else 1e-7   # Newmark error of the pure scheme
    np.testing.assert_allclose(z, r, rtol=0, atol=tol)
    assert result.constraint_drift[ground].max() < tol


@pytest.mark.parametrize("vehicle", ["pioneer_m", "sprung_unsprung_2dof"])
def test_schur_step_equals_dense_condensed_equations(stiff_beam, vehicle):
    """One Newmark step of M ü + C* u̇ + K* u = F* with the dense Eq. (6) matrices gives
    the accelerations of the solver's Schur-complement step (and its λ the G⁻¹ formula)."""
    bridge = modal_analysis(stiff_beam.model, n_modes=12, deck_nodes=stiff_beam.deck_nodes)
    irr = generate_irregularity("german_low", x_begin_m=-60.0, length_m=130.0,
                                seed=3).with_run_in_ramp(-30.0, 10.0)
    if vehicle == "pioneer_m":
        train = paper_train(1)
    else:
        train = SprungMassTrain((load_vehicle(vehicle),) * 2, (0.0, 6.0))
    problem = beam_problem(stiff_beam, bridge, train, 70.0, 2e-3, run_in=30.0,
                           irregularity=irr,
                           rail_foundation=None, rail_transition_length=0.0)
    solver = CondensedSolver(problem, CondensedOptions(constraint_projection="none"))
    state = solver.initial_state()
    n_check = int((30.0 + 12.0) / 70.0 / 2e-3)       # first axles well on the bridge
    for _ in range(n_check):
        state = solver.step(state)
    rows = solver.rows(n_check + 1)
    assert rows.idx.size >= 2
    new = solver.step(state.copy(), rows)
    M, Cs, Ks, Fs = solver.dense_condensed_system(n_check + 1)
    h, beta, gamma = problem.dt, solver.options.newmark_beta, solver.options.newmark_gamma
    u = np.r_[state.u_vehicle.ravel(), state.u_bridge]
    v = np.r_[state.v_vehicle.ravel(), state.v_bridge]
    a = np.r_[state.a_vehicle.ravel(), state.a_bridge]
    u_pred = u + h * v + (0.5 - beta) * h * h * a
    v_pred = v + (1.0 - gamma) * h * a
    a_dense = np.linalg.solve(M + gamma * h * Cs + beta * h * h * Ks,
                              Fs - Cs @ v_pred - Ks @ u_pred)
    a_schur = np.r_[new.a_vehicle.ravel(), new.a_bridge]
    np.testing.assert_allclose(a_schur, a_dense, rtol=0, atol=1e-10 * np.abs(a_dense).max())
    # λ = G⁻¹ [v² r'' − 2 v W'ᵀ u̇ − v² W''ᵀ u − Wᵀ M⁻¹ (F − C u̇ − K u)] at the new state
    nv, nd = solver.veh.M.shape[:2]
    n_all = nv * nd + bridge.n_modes
    W, W1, W2 = (np.zeros((n_all, solver.n_c)) for _ in range(3))
    from scipy.linalg import block_diag
    W[:nv * nd] = block_diag(*solver.veh.W)
    for Wd, Bd in zip((W, W1, W2), rows.B):
        Wd[nv * nd:, rows.idx] = -Bd.T
    u1 = np.r_[new.u_vehicle.ravel(), new.u_bridge]
    v1 = np.r_[new.v_vehicle.ravel(), new.v_bridge]
    C = block_diag(*solver.veh.C, np.diag(solver.bridge.c))
    K = block_diag(*solver.veh.K, np.diag(solver.bridge.k))
    F = np.r_[solver._vehicle_force(0.0).ravel(), np.zeros(bridge.n_modes)]
    Minv = np.linalg.inv(M)
    speed = problem.speed
    lam = np.linalg.solve(W.T @ Minv @ W,
                          speed ** 2 * solver.irr_c[n_check + 1][:, 2]
                          - 2 * speed * W1.T @ v1 - speed ** 2 * W2.T @ u1
                          - W.T @ Minv @ (F - C @ v1 - K @ u1))
    np.testing.assert_allclose(new.forces, lam, rtol=0, atol=1e-8 * np.abs(lam).max())


def test_crawling_vehicle_deflects_the_bridge_statically(beam, beam_modes):
    """At 1 m/s the 31-DOF vehicle's wheel forces add up to its weight, and the bridge
    takes the static deflection under those forces (same modal basis)."""
    problem = beam_problem(beam, beam_modes, paper_train(1), 1.0, 0.01, run_in=1.0, rail_foundation=None, rail_transition_length=0.0)
    result = solve(problem, "condensed")
    vehicle = paper_train(1).vehicles[0]
    total = result.wheel_normal_force.sum(axis=(1, 2, 3))
    weight = vehicle.total_mass * GRAVITY
    on = result.on_bridge[:, 0, :].any(axis=1)
    np.testing.assert_allclose(total[on], weight, rtol=2e-3)
    # static modal deflection under the computed forces at the current positions
    table = problem.track.left_table
    mid = problem.bridge_points[0]
    phi_mid = beam_modes.phi[6 * mid.node + 2]
    w_static = np.zeros(result.time.size)
    for k in range(4):
        rows = table.evaluate(result.contact_x[:, 0, k]).vertical       # (n_t, n_modes)
        P = result.wheel_normal_force[:, 0, k, :].sum(axis=1)
        w_static -= (rows * P[:, None]) @ (phi_mid / beam_modes.omega ** 2)
    w, _ = result.bridge_point("midspan_uz")
    assert _nrmse(w, w_static) < 5e-3
    # and the vehicle starts in its static equilibrium (71.12 kN per wheel)
    eq = static_equilibrium(vehicle)
    np.testing.assert_allclose(result.wheel_normal_force[0, 0], eq.wheel_loads, rtol=1e-9)
    np.testing.assert_allclose(result.vehicle_displacement[0, 0], eq.displacements,
                               atol=1e-12)
    np.testing.assert_allclose(result.static_wheel_load[0], eq.wheel_loads)


# -------------------------------------------------------------------- FE variant
def test_fe_rows_equal_rail_rows(stiff_beam, stiff_modes):
    """The FE bridge's contact rows (its ContactLayout in nodal DOFs, restricted to the
    DOFs they touch) are bridge_fem's RailLine.rows with the rows' rail weights."""
    problem = beam_problem(stiff_beam, stiff_modes, paper_train(1), 50.0, 1e-3, run_in=5.0,
                           rail_foundation=None, rail_transition_length=0.0)
    solver = CondensedSolver(problem, CondensedOptions(bridge_model="fe"))
    br = solver.bridge
    layout = br.layout
    x_axles = np.array([0.3, 7.77, 15.0, 29.9])          # the four wheelsets on the beam
    rows = np.arange(layout.n_rows)
    B = layout.rail_rows(x_axles, rows)
    B, cols, _ = br.restrict(B)
    for d, suffix in enumerate(("", "_dx", "_dxx")):
        dense = np.zeros((rows.size, br.n))
        dense[:, cols] = B[d]
        for c in rows:
            x = x_axles[layout.row_axle[c]]
            name = ("vertical" if layout.row_component[c] == 0 else "lateral") + suffix
            left = getattr(problem.track.left.rows([x]), name).toarray()[0]
            right = getattr(problem.track.right.rows([x]), name).toarray()[0]
            expected = layout.row_left[c] * left + layout.row_right[c] * right
            np.testing.assert_allclose(dense[c], expected[br.free], atol=1e-12)


@pytest.mark.parametrize("train", ["pioneer_m", "moving_forces", "sprung_unsprung_2dof"])
def test_fe_bridge_agrees_with_modal_bridge_on_beam(stiff_beam, stiff_modes,
                                                    stiff_irregularity, train):
    if train == "pioneer_m":
        tr, speed = paper_train(1), 250 / 3.6
    elif train == "moving_forces":
        tr, speed = paper_train(1).axle_loads(), 250 / 3.6
    else:
        tr, speed = SprungMassTrain((load_vehicle(train),), (0.0,)), 150 / 3.6
    problem = beam_problem(stiff_beam, stiff_modes, tr, speed, 1e-3, run_in=60.0,
                           irregularity=stiff_irregularity, tail_time=0.2, rail_foundation=None, rail_transition_length=0.0)
    modal = solve(problem, "condensed")
    fe = solve(problem, "condensed", bridge_model="fe")
    assert (modal.solver, fe.solver) == ("condensed", "condensed-fe")
    w_m, a_m = modal.bridge_point("midspan_uz")
    w_f, a_f = fe.bridge_point("midspan_uz")
    assert _nrmse(w_m, w_f) < 2e-3
    np.testing.assert_allclose(modal.modal_displacement, fe.modal_displacement, rtol=0,
                               atol=2e-3 * np.abs(fe.modal_displacement).max())
    P_m = modal.wheel_normal_force[:, 0, 0, 0]
    P_f = fe.wheel_normal_force[:, 0, 0, 0]
    assert np.sqrt(np.mean((P_m - P_f) ** 2)) < 5e-3 * P_f.mean()


# ---------------------------------------------------------- drift, stabilisation
@pytest.fixture(scope="module")
def drift_runs(stiff_beam, stiff_modes, stiff_irregularity):
    out = {}
    problem = beam_problem(stiff_beam, stiff_modes, paper_train(1), 300 / 3.6, 1e-3,
                           run_in=60.0, irregularity=stiff_irregularity, tail_time=0.05,
                           rail_foundation=None, rail_transition_length=0.0)
    for name, kw in {"every_step": dict(constraint_projection="every_step"),
                     "events": dict(constraint_projection="events"),
                     "none": dict(constraint_projection="none"),
                     "baumgarte": dict(constraint_projection="events", baumgarte_alpha=100.0,
                                       baumgarte_beta=100.0)}.items():
        out[name] = solve(problem, "condensed", **kw)
    return out


def test_default_projection_keeps_drift_at_round_off(drift_runs):
    result = drift_runs["every_step"]
    diag = result.diagnostics
    assert result.constraint_drift.max() < 1e-12
    # what the projection removed each step: the per-step drift of the pure scheme
    assert 0.0 < diag.values["max_position_correction_m"] < 1e-5
    assert len(diag.events) == 8          # 4 wheelsets on, 4 off the deck


def test_drift_of_the_pure_scheme_and_its_stabilisation(drift_runs):
    none, events, baum = (drift_runs[k].constraint_drift.max()
                          for k in ("none", "events", "baumgarte"))
    # the deck ends (slope jump of the span) make the unprojected drift grow linearly
    assert none > 1e-4
    # re-seating at the deck ends leaves the O(h) drift of the curvature jumps of the
    # C1 rail rows, which Baumgarte (α = β = 100 1/s) keeps down by > 10 x
    assert 1e-6 < events < none
    assert baum < events / 10
    # all stabilised variants give the same bridge and car-body response
    ref = drift_runs["every_step"]
    w_ref, _ = ref.bridge_point("midspan_uz")
    for key in ("events", "baumgarte"):
        res = drift_runs[key]
        assert _nrmse(res.bridge_point("midspan_uz")[0], w_ref) < 1e-3
        np.testing.assert_allclose(res.carbody_acceleration, ref.carbody_acceleration,
                                   atol=0.02 * np.abs(ref.carbody_acceleration).max())


# ------------------------------------------------------------------ result contract
def _problem(kind, beam, modes, **kw):
    if kind == "vehicles":
        train = paper_train(2)
    elif kind == "sprung_mass":
        train = SprungMassTrain((load_vehicle("sprung_mass_1dof"),
                                 load_vehicle("sprung_unsprung_2dof")), (0.0, 10.0))
    else:
        train = AxleLoads("two", [0.0, 3.0], [1e5, 2e5])
    return beam_problem(beam, modes, train, 30.0, 2e-3, run_in=5.0, tail_time=0.05,
                        rail_foundation=None, rail_transition_length=0.0, **kw)


@pytest.mark.parametrize("kind", ["vehicles", "sprung_mass", "moving_forces"])
def test_result_fields_shapes_and_round_trip(beam, beam_modes, kind, tmp_path):
    problem = _problem(kind, beam, beam_modes, scenario_text="# test", seed=7)
    result = solve(problem, "condensed")
    n_t, nv, n_ax = problem.n_steps + 1, problem.n_vehicles, problem.axle_offsets.shape[1]
    n_dof = {"vehicles": 31, "sprung_mass": 2, "moving_forces": 0}[kind]
    np.testing.assert_allclose(result.time, problem.times)
    assert result.modal_displacement.shape == (n_t, beam_modes.n_modes)
    assert result.modal_velocity.shape == result.modal_acceleration.shape == (
        n_t, beam_modes.n_modes)
    assert result.bridge_point_names == ("midspan_uz", "midspan_uy")
    assert result.bridge_displacement.shape == result.bridge_acceleration.shape == (n_t, 2)
    assert result.vehicle_displacement.shape == result.vehicle_acceleration.shape == (
        n_t, nv, n_dof)
    assert result.carbody_acceleration.shape == (n_t, nv, 3, 2)
    assert result.wheel_normal_force.shape == (n_t, nv, n_ax, 2)
    assert result.wheelset_lateral_force.shape == (n_t, nv, n_ax)
    np.testing.assert_allclose(result.contact_x, problem.contact_x(problem.times))
    assert result.on_bridge.dtype == bool and result.on_bridge.shape == (n_t, nv, n_ax)
    assert result.on_bridge.any() and not result.on_bridge[0].any()
    assert result.constraint_drift.shape == (n_t,)
    assert result.static_wheel_load.shape == (nv, n_ax, 2)
    assert (result.scenario_text, result.seed, result.solver) == ("# test", 7, "condensed")
    assert result.wall_time > 0
    for name in ("modal_displacement", "bridge_displacement", "wheel_normal_force"):
        assert np.all(np.isfinite(getattr(result, name)))
    # bridge points are the Φ rows times q
    mid = problem.bridge_points[0]
    np.testing.assert_allclose(result.bridge_displacement[:, 0],
                               result.modal_displacement @ beam_modes.phi[6 * mid.node + 2])
    # normal forces: pressing, static value at t = 0; single contacts repeat [..., 0]
    assert result.wheel_normal_force.min() > 0
    np.testing.assert_allclose(result.wheel_normal_force[0], result.static_wheel_load,
                               rtol=1e-9)
    if kind != "vehicles":
        np.testing.assert_array_equal(result.wheel_normal_force[..., 0],
                                      result.wheel_normal_force[..., 1])
    back = read_result(write_result(tmp_path / "r.h5", result))
    for f in dataclasses.fields(result):
        a, b = getattr(result, f.name), getattr(back, f.name)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b)
        else:
            assert a == b


def test_carbody_points_and_sprung_mass_slots(beam, beam_modes):
    result = solve(_problem("vehicles", beam, beam_modes), "condensed")
    lb = paper_train(1).vehicles[0].half_bogie_distance
    acc = result.vehicle_acceleration
    y, z, pitch, yaw = acc[..., 0], acc[..., 1], acc[..., 3], acc[..., 4]
    cb = result.carbody_acceleration
    np.testing.assert_allclose(cb[:, :, 0, 0], y)
    np.testing.assert_allclose(cb[:, :, 0, 1], z)
    np.testing.assert_allclose(cb[:, :, 1], np.stack([y + lb * yaw, z - lb * pitch], -1))
    np.testing.assert_allclose(cb[:, :, 2], np.stack([y - lb * yaw, z + lb * pitch], -1))
    sprung = solve(_problem("sprung_mass", beam, beam_modes), "condensed")
    for slot in range(3):
        np.testing.assert_array_equal(sprung.carbody_acceleration[:, :, slot, 1],
                                      sprung.vehicle_acceleration[:, :, 0])
    assert not sprung.carbody_acceleration[..., 0].any()


def test_external_loads_enter_both_bridge_models(stiff_beam, stiff_modes):
    """A car-body force adds to the wheel loads; a modal bridge force gives the same
    modal response in the modal and in the FE model (applied there as M Φ f)."""
    n_m = stiff_modes.n_modes
    k = int(stiff_modes.modes_of_class("torsional")[0])   # a mode the vehicle leaves alone
    f_bridge = np.zeros(n_m)
    f_bridge[k] = 2e3

    def vehicle_force(t):
        out = np.zeros((1, 31))
        out[0, 1] = -1e4                 # 10 kN down on the car body
        return out

    loads = ExternalLoads(bridge_modal_force=lambda t: f_bridge * min(t / 0.1, 1.0),
                          vehicle_force=vehicle_force)
    problem = beam_problem(stiff_beam, stiff_modes, paper_train(1), 60.0, 1e-3, run_in=5.0,
                           external_loads=loads, rail_foundation=None, rail_transition_length=0.0)
    modal = solve(problem, "condensed")
    fe = solve(problem, "condensed", bridge_model="fe")
    weight = paper_train(1).vehicles[0].total_mass * GRAVITY
    assert modal.wheel_normal_force[0].sum() == pytest.approx(weight + 1e4, rel=1e-9)
    static = f_bridge[k] / stiff_modes.omega[k] ** 2
    np.testing.assert_allclose(modal.modal_displacement[-100:, k], static, rtol=0.1)
    np.testing.assert_allclose(fe.modal_displacement[:, k], modal.modal_displacement[:, k],
                               atol=3e-3 * static)


def test_progress_bar_and_input_errors(beam, beam_modes, capsys):
    problem = _problem("moving_forces", beam, beam_modes)
    solve(problem, "condensed", progress=True)
    assert "condensed" in capsys.readouterr().err
    with pytest.raises(InputError, match="bridge_model"):
        solve(problem, "condensed", bridge_model="full")
    with pytest.raises(InputError, match="fe_model"):
        solve(dataclasses.replace(problem, fe_model=None), "condensed", bridge_model="fe")
    modal_damping = dataclasses.replace(
        problem, bridge=problem.bridge.with_damping(ModalDamping(0.01)))
    with pytest.raises(InputError, match="Rayleigh damping"):
        solve(modal_damping, "condensed", bridge_model="fe")
    with pytest.raises(InputError, match="constraint_projection"):
        CondensedOptions(constraint_projection="sometimes")
    with pytest.raises(InputError, match="projection"):
        solve(problem, "condensed", projection="every_step")      # unknown option name
    with pytest.raises(InputError, match="options"):
        CondensedSolver(problem, object())


@pytest.mark.parametrize("same", [True, False], ids=["one vehicle type", "mixed train"])
def test_per_vehicle_products_equal_the_batched_product(same):
    """The condensed solver's per-vehicle maps: one matrix product for a train of one
    vehicle type, a batched product otherwise; both equal the product vehicle by vehicle."""
    from vbi_exudyn.solvers.condensed.solver import _PerVehicle

    rng = np.random.default_rng(7)
    A = rng.standard_normal((4, 5, 3))
    if same:
        A[:] = A[0]
    x = rng.standard_normal((4, 3))
    expected = np.stack([A[j] @ x[j] for j in range(4)])
    np.testing.assert_allclose(_PerVehicle(A)(x), expected, rtol=1e-14, atol=1e-14)
    assert (_PerVehicle(A)._AT is not None) == same
