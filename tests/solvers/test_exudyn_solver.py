"""The Exudyn engine on beam bridges: start state and contact sign, the quasi-static check
against bridge_fem's static solution, the Yang & Yau moving sprung mass against an
independent Newmark modal series, external loads, lift-off steps, the linear-vehicle
switch, progress bar, no files written, input errors. (The moving force against Frýba's
series, for every solver: tests/solvers/test_contract.py.)"""
import os

import numpy as np
import pytest

from bridge_fem.modal import RayleighDamping, modal_analysis
from bridge_fem.statics import solve_static
from vbi_exudyn.errors import InputError
from vbi_exudyn.problem import ExternalLoads, SprungMassTrain, beam_problem
from vbi_exudyn.solvers import ExudynOptions, solve
from vbi_exudyn.track.irregularity import load_irregularity_csv
from vbi_exudyn.vehicles import GRAVITY, dof_index, load_sprung_mass
from vbi_exudyn.vehicles.trains import AxleLoads, paper_train

# Yang & Yau (1997) benchmark beam (bridge_fem.simple defaults)
L_BEAM, EI_BEAM, M_BEAM = 25.0, 2.87e9 * 2.9, 2303.0
STATIC_WHEEL_LOAD = 71122.5          # Pioneer M, (42400 + 2 3400 + 4 2200) 9.81 / 8 [N]
# runs without a rail transition (the contract's bare rails) warn about the slope jump at
# the supports; harmless here (crawling, or only the run-in is checked)
NO_TRANSITION = pytest.mark.filterwarnings("ignore:rail_transition_length is 0 and rail_foundation None")


@pytest.fixture(scope="module")
def beam_modes_undamped(beam):
    """Undamped modes up to 130 Hz: the first five vertical bending modes."""
    modal = modal_analysis(beam.model, n_modes=None, f_max_hz=130.0,
                           damping=RayleighDamping(zeta_a=0.0, zeta_b=0.0),
                           deck_nodes=beam.deck_nodes)
    assert len(modal.modes_of_class("vertical")) == 5
    return modal


@pytest.fixture(scope="module")
def crawl(beam, beam_modes):
    """The paper's vehicle crawling (1 m/s) over the 25 m beam, dt = 10 ms."""
    import warnings

    problem = beam_problem(beam, beam_modes, paper_train(1), speed=1.0, dt=0.01, run_in=1.0, rail_foundation=None, rail_transition_length=0.0)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "rail_transition_length is 0 and rail_foundation None")
        return problem, solve(problem, "exudyn")


# ----------------------------------------------------------------- start state, sign
@NO_TRANSITION
def test_start_state_contact_sign_and_fields(crawl):
    problem, r = crawl
    n_t = problem.n_steps + 1
    assert r.solver == "exudyn"
    assert r.time.shape == (n_t,) and np.isclose(r.time[-1], problem.n_steps * problem.dt)
    assert r.modal_displacement.shape == (n_t, problem.bridge.n_modes)
    assert r.vehicle_displacement.shape == (n_t, 1, 31)
    assert r.wheel_normal_force.shape == (n_t, 1, 4, 2)
    assert r.wheelset_lateral_force.shape == (n_t, 1, 4)
    assert r.carbody_acceleration.shape == (n_t, 1, 3, 2)
    assert r.bridge_displacement.shape == (n_t, 2)
    assert r.static_wheel_load.shape == (1, 4, 2)
    # on the rigid run-in (first 1 m, i.e. 1 s) the vehicle stays in static equilibrium:
    # the Exudyn multipliers, with the engine's sign, are the 71.12 kN wheel loads
    before = r.time < 0.9
    np.testing.assert_allclose(r.wheel_normal_force[before], STATIC_WHEEL_LOAD, rtol=1e-6)
    np.testing.assert_allclose(r.wheelset_lateral_force[before], 0.0, atol=1e-3)
    np.testing.assert_allclose(r.vehicle_displacement[before],
                               np.broadcast_to(r.vehicle_displacement[0],
                                               r.vehicle_displacement[before].shape),
                               atol=1e-9)
    np.testing.assert_allclose(r.modal_displacement[before], 0.0, atol=1e-15)
    # car body 0.3x m below its reference (springs compressed), bogie/wheelset roll zero
    assert -0.4 < r.vehicle_displacement[0, 0, dof_index("carbody", None, "z")] < -0.25
    assert r.constraint_drift.max() < 1e-12
    assert np.all(r.on_bridge == ((r.contact_x >= 0.0) & (r.contact_x <= L_BEAM)))
    np.testing.assert_allclose(r.contact_x[:, 0, 0], -1.0 + problem.speed * r.time)


# ------------------------------------------------------------------ quasi-static
@NO_TRANSITION
@pytest.mark.parametrize("fraction", [0.35, 0.5, 0.65])
def test_crawling_midspan_deflection_equals_static_solution(crawl, beam, fraction):
    """At 1 m/s the midspan deflection equals the static FE solution under the same wheel
    loads (the contact forces of that step) at the same positions, within 0.5 %."""
    problem, r = crawl
    k = int(fraction * problem.n_steps)
    loads = np.zeros(beam.model.n_dof)
    for a in range(4):
        x = r.contact_x[k, 0, a]
        if r.on_bridge[k, 0, a]:
            row = problem.track.left.rows([x]).vertical.toarray()[0]
            loads -= row * r.wheel_normal_force[k, 0, a].sum()
    u = solve_static(beam.model, loads)
    node = problem.bridge_points[0].node
    static = u[6 * node + 2]
    dynamic = r.bridge_displacement[k, 0]
    assert static < -5e-3
    assert abs(dynamic - static) <= 5e-3 * abs(static), (dynamic, static)


# ------------------------------------------------------------ Yang & Yau sprung mass
def sprung_mass_newmark(L, EI, m, Mv, kv, v, n_modes, dt, g=GRAVITY):
    """Independent reference: sprung mass on the simply supported beam in its sine modes,
    massless contact point eliminated (point deflection = beam deflection under it),
    average-acceleration Newmark at step dt. Unknowns y = (z, q_1..q_N), z from the
    unstressed spring, static equilibrium z = −Mv g / kv on the rigid ground at t = 0
    with the contact at x = 0.

    Returns t, midspan deflection, sprung-mass acceleration, contact force P.
    """
    n = np.arange(1, n_modes + 1)
    omega2 = ((n * np.pi / L) ** 2 * np.sqrt(EI / m)) ** 2
    amp = np.sqrt(2.0 / (m * L))
    N = n_modes + 1
    M = np.diag(np.r_[Mv, np.ones(n_modes)])
    F = np.zeros(N)
    F[0] = -Mv * g
    n_steps = int(round(L / v / dt))
    y = np.zeros(N)
    y[0] = -Mv * g / kv
    yd = np.zeros(N)
    t = dt * np.arange(n_steps + 1)

    def stiffness(time):
        x = v * time
        phi = amp * np.sin(n * np.pi * x / L) if 0.0 <= x <= L else np.zeros(n_modes)
        K = np.zeros((N, N))
        K[0, 0] = kv
        K[0, 1:] = -kv * phi
        K[1:, 0] = -kv * phi
        K[1:, 1:] = np.diag(omega2) + kv * np.outer(phi, phi)
        return K

    K0 = stiffness(0.0)
    ydd = np.linalg.solve(M, F - K0 @ y)
    mid = np.zeros(n_steps + 1)
    acc = np.zeros(n_steps + 1)
    force = np.zeros(n_steps + 1)
    force[0] = Mv * g
    phi_mid = amp * np.sin(n * np.pi / 2.0)
    beta, h = 0.25, dt
    for i in range(1, n_steps + 1):
        K = stiffness(t[i])
        y_pred = y + h * yd + (0.5 - beta) * h * h * ydd
        a = np.linalg.solve(M + beta * h * h * K, F - K @ y_pred)
        y_new = y_pred + beta * h * h * a
        yd = yd + 0.5 * h * (ydd + a)
        y, ydd = y_new, a
        mid[i] = phi_mid @ y[1:]
        acc[i] = a[0]
        x = v * t[i]
        w_c = amp * np.sin(n * np.pi * x / L) @ y[1:] if x <= L else 0.0
        force[i] = -kv * (y[0] - w_c)
    return t, mid, acc, force


@pytest.mark.parametrize("speed_kmh", [100.0, 200.0])
def test_yang_yau_sprung_mass_against_modal_series(beam, beam_modes_undamped, speed_kmh):
    """1-DOF sprung mass (library 'sprung_mass_1dof': 5750 kg on 1595 kN/m) on the Yang &
    Yau beam: peak midspan deflection and peak vehicle acceleration within 0.5 % of the
    Newmark modal series of the continuous beam (same five vertical modes)."""
    vehicle = load_sprung_mass("sprung_mass_1dof")
    assert vehicle.n_dof == 1 and vehicle.sprung_mass == 5750.0
    v = speed_kmh / 3.6
    problem = beam_problem(beam, beam_modes_undamped, SprungMassTrain((vehicle,), (0.0,)),
                           speed=v, dt=5e-4, run_in=0.0, rail_foundation=None, rail_transition_length=0.0)
    r = solve(problem, "exudyn")
    t, mid, acc, force = sprung_mass_newmark(L_BEAM, EI_BEAM, M_BEAM, vehicle.sprung_mass,
                                             vehicle.stiffness, v, n_modes=5, dt=2e-5)
    # (2e-5 s: > 400 steps per period of the fifth mode, 120 Hz; Newmark's period error
    # (ω h)² / 12 < 3e-5, far below the 0.5 % tolerance)
    on = r.time <= L_BEAM / v
    peak_mid = np.abs(r.bridge_displacement[on, 0]).max()
    peak_acc = np.abs(r.vehicle_acceleration[on, 0, 0]).max()
    ref_mid, ref_acc = np.abs(mid).max(), np.abs(acc).max()
    assert abs(peak_mid - ref_mid) <= 5e-3 * ref_mid, (peak_mid, ref_mid)
    assert abs(peak_acc - ref_acc) <= 5e-3 * ref_acc, (peak_acc, ref_acc)
    # the time histories agree too (the reference interpolated to the engine's times)
    ref_on_grid = np.interp(r.time[on], t, mid)
    assert np.sqrt(np.mean((r.bridge_displacement[on, 0] - ref_on_grid) ** 2)) \
        <= 5e-3 * np.sqrt(np.mean(ref_on_grid ** 2))
    np.testing.assert_allclose(r.wheel_normal_force[on, 0, 0, 0],
                               np.interp(r.time[on], t, force), rtol=5e-3)
    assert np.all(r.wheel_normal_force[..., 0] == r.wheel_normal_force[..., 1])
    np.testing.assert_allclose(r.carbody_acceleration[:, 0, :, 1],
                               np.repeat(r.vehicle_acceleration[:, 0, :1], 3, axis=1))


@NO_TRANSITION
def test_two_dof_sprung_mass_runs_with_its_axle_load(beam, beam_modes):
    vehicle = load_sprung_mass("sprung_unsprung_2dof")
    problem = beam_problem(beam, beam_modes, SprungMassTrain((vehicle,), (0.0,)),
                           speed=50.0, dt=1e-3, run_in=5.0, rail_foundation=None, rail_transition_length=0.0)
    r = solve(problem, "exudyn")
    assert r.vehicle_displacement.shape[-1] == 2
    before = r.time < 0.09
    np.testing.assert_allclose(r.wheel_normal_force[before, 0, 0, 0],
                               vehicle.static_contact_force(), rtol=1e-6)
    np.testing.assert_allclose(r.vehicle_displacement[0, 0],
                               [-vehicle.static_deflection(), 0.0], atol=1e-12)
    assert r.constraint_drift.max() < 1e-12
    assert r.bridge_displacement[:, 0].min() < -1e-3


# ------------------------------------------------------------------ external loads
@NO_TRANSITION
def test_external_vehicle_force_enters_static_state_and_run(beam, beam_modes):
    """A constant lateral force on the car body: the vehicle starts in equilibrium with
    it and the rails carry it (ΣQ = −F) as long as the vehicle is on rigid ground."""
    F = 20e3
    force = np.zeros((1, 31))
    force[0, dof_index("carbody", None, "y")] = F
    problem = beam_problem(beam, beam_modes, paper_train(1), speed=20.0, dt=2e-3,
                           run_in=2.0, external_loads=ExternalLoads(
                               vehicle_force=lambda t: force), rail_foundation=None, rail_transition_length=0.0)
    r = solve(problem, "exudyn")
    before = r.time < 0.09
    np.testing.assert_allclose(r.wheelset_lateral_force[before].sum(axis=-1), -F, rtol=1e-6)
    assert r.vehicle_displacement[0, 0, dof_index("carbody", None, "y")] > 1e-3
    # equilibrium at t = 0: nothing moves on the run-in
    np.testing.assert_allclose(r.vehicle_displacement[before], np.broadcast_to(
        r.vehicle_displacement[0], r.vehicle_displacement[before].shape), atol=1e-9)
    # the overturning moment of a force towards +y loads the left (+y) wheels
    assert np.all(r.wheel_normal_force[0, 0, :, 0] > r.wheel_normal_force[0, 0, :, 1] + 5e3)


def test_external_bridge_modal_force_is_applied(beam, beam_modes):
    """Linear superposition: (moving load + external modal force) − (moving load alone)
    is the response of the first mode to the external force, integrated independently."""
    omega, zeta = beam_modes.omega[0], beam_modes.zeta[0]
    f0, Omega = 50.0, 2.0 * np.pi * 3.0

    def modal_force(t):
        f = np.zeros(beam_modes.n_modes)
        f[0] = f0 * np.sin(Omega * t)
        return f

    loads = AxleLoads("one", [0.0], [1e3])
    common = dict(speed=25.0, dt=5e-4, run_in=0.0)
    plain = solve(beam_problem(beam, beam_modes, loads, **common, rail_foundation=None, rail_transition_length=0.0), "exudyn")
    loaded = solve(beam_problem(beam, beam_modes, loads, **common,
                                       external_loads=ExternalLoads(
                                           bridge_modal_force=modal_force), rail_foundation=None, rail_transition_length=0.0), "exudyn")
    dq = loaded.modal_displacement[:, 0] - plain.modal_displacement[:, 0]
    # reference: the damped oscillator, closed form from rest
    t = plain.time
    wd = omega * np.sqrt(1 - zeta ** 2)
    det = (omega ** 2 - Omega ** 2) ** 2 + (2 * zeta * omega * Omega) ** 2
    a_s, a_c = f0 * (omega ** 2 - Omega ** 2) / det, -f0 * 2 * zeta * omega * Omega / det
    A, B = -a_c, (zeta * omega * (-a_c) - Omega * a_s) / wd
    ref = (a_s * np.sin(Omega * t) + a_c * np.cos(Omega * t)
           + np.exp(-zeta * omega * t) * (A * np.cos(wd * t) + B * np.sin(wd * t)))
    assert np.abs(dq - ref).max() <= 5e-3 * np.abs(ref).max()
    np.testing.assert_allclose(loaded.modal_displacement[:, 1:], plain.modal_displacement[:, 1:],
                               atol=1e-9 * np.abs(ref).max())


# ------------------------------------------------------------------ lift-off steps
def test_exaggerated_irregularity_gives_lift_off_steps(beam, beam_modes, tmp_path):
    """A 10 mm, 3 m long dip on the beam at 300 km/h: the wheels unload completely, and
    the result shows the P <= 0 steps (rigid contact keeps them on the rail). A 2 m rail
    transition keeps the entry and exit of the deflected span smooth."""
    x = np.linspace(-40.0, 60.0, 2001)
    dip = np.where(np.abs(x - 12.5) < 1.5, -0.005 * (1 + np.cos(np.pi * (x - 12.5) / 1.5)), 0.0)
    path = tmp_path / "dip.csv"
    np.savetxt(path, np.column_stack([x, dip, np.zeros_like(x), np.zeros_like(x)]),
               delimiter=",", header="x_m,vertical_m,lateral_m,cross_level_m", comments="")
    problem = beam_problem(beam, beam_modes, paper_train(1), speed=300 / 3.6, dt=5e-4,
                           run_in=2.0, irregularity=load_irregularity_csv(path),
                           rail_foundation=None, rail_transition_length=2.0)
    r = solve(problem, "exudyn")
    P = r.wheel_normal_force
    assert P.min() <= 0.0
    steps = np.flatnonzero((P <= 0.0).any(axis=(1, 2, 3)))
    assert steps.size >= 2
    # the unloading happens where wheelsets cross the dip
    wheelset = np.argwhere((P[steps] <= 0.0).any(axis=-1))[:, 2]
    x_at = r.contact_x[steps[0], 0, wheelset[0]]
    assert 8.0 < x_at < 17.0
    assert r.constraint_drift.max() < 1e-9


# ------------------------------------------------------------- engine switches, I/O
@NO_TRANSITION
def test_linear_vehicle_switch_starts_identically(crawl, beam, beam_modes):
    problem, rigid = crawl
    linear = solve(problem, "exudyn", vehicle_model="linear")
    assert linear.solver == "exudyn-linear"
    np.testing.assert_allclose(linear.wheel_normal_force[:50], rigid.wheel_normal_force[:50],
                               rtol=1e-9)
    # quasi-static crossing: both vehicle models load the beam the same way
    np.testing.assert_allclose(linear.bridge_displacement[:, 0], rigid.bridge_displacement[:, 0],
                               atol=1e-3 * np.abs(rigid.bridge_displacement[:, 0]).max())


def test_progress_bar_on_stderr_and_no_files(beam, beam_modes, tmp_path, capsys,
                                             monkeypatch):
    monkeypatch.chdir(tmp_path)
    vehicle = load_sprung_mass("sprung_mass_1dof")
    problem = beam_problem(beam, beam_modes, SprungMassTrain((vehicle,), (0.0,)),
                           speed=50.0, dt=1e-3, rail_foundation=None, rail_transition_length=0.0)
    solve(problem, "exudyn", progress=True)
    captured = capsys.readouterr()
    assert "exudyn" in captured.err and "step" in captured.err
    assert captured.out == ""
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("kwargs", [dict(vehicle_model="fem"), dict(threads=0)])
def test_bad_engine_settings(kwargs):
    with pytest.raises(InputError):
        ExudynOptions(**kwargs)


@pytest.fixture(scope="module")
def both_newton_methods(beam, beam_modes):
    """One 31-DOF vehicle at 180 km/h over the beam (rail foundation on), dt = 2 ms, with
    the kept Jacobian and with a new Jacobian every step (the default)."""
    problem = beam_problem(beam, beam_modes, paper_train(1), speed=50.0, dt=2e-3, run_in=2.0)
    return (problem, solve(problem, "exudyn", options=ExudynOptions(jacobian_reuse=True)),
            solve(problem, "exudyn"))


def test_kept_jacobian_equals_a_new_jacobian_every_step(both_newton_methods):
    """jacobian_reuse (scaled contact equations, modified Newton over the steps) gives the
    default method's run: contact forces within 1 N (1.4e-5 of the wheel load), the
    bridge within 1e-6 of its peak deflection, the drift at rounding level, with a small
    fraction of the factorisations."""
    problem, kept, every = both_newton_methods
    np.testing.assert_allclose(kept.wheel_normal_force, every.wheel_normal_force, rtol=0,
                               atol=1.0)
    np.testing.assert_allclose(kept.wheelset_lateral_force, every.wheelset_lateral_force,
                               rtol=0, atol=1.0)
    w = every.bridge_displacement[:, 0]
    np.testing.assert_allclose(kept.bridge_displacement[:, 0], w, rtol=0,
                               atol=1e-6 * np.abs(w).max())
    assert kept.constraint_drift.max() < 1e-12
    assert every.diagnostics.factorisations == problem.n_steps
    assert kept.diagnostics.factorisations < problem.n_steps / 5


@pytest.mark.parametrize("kwargs", [dict(constraint_scale=0.0), dict(jacobian_reuse="yes")])
def test_bad_newton_settings(kwargs):
    with pytest.raises(InputError):
        ExudynOptions(**kwargs)
