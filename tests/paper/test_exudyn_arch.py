"""The Exudyn engine on the paper's arch bridge: quasi-static crossing against the FE
static solution, rigid-body vehicle against the linear 31-DOF matrices, and the paper's
ten-vehicle case (``scenarios/paper_fig3_ten.toml``: 300 km/h, German low-interference
irregularity 3–150 m, every mode up to 25 Hz) with each solver — the condensed run in the
default suite, the Exudyn run with ``-m slow`` (the single-vehicle case compares the two
solvers in the default suite: tests/solvers/test_contract.py, test_cross_validation.py).

The dynamic cases are the scenario files' problems, built and run once per session
(``paper_problem`` / ``paper_run`` in tests/conftest.py; the cross-validation against the
condensed solver uses the same runs).
"""
import numpy as np
import pytest

from bridge_fem.statics import solve_static
from vbi_exudyn.problem import arch_problem
from vbi_exudyn.solvers import solve
from vbi_exudyn.vehicles.trains import paper_train

#: the quasi-static checks need more modes than the dynamic default: the static midspan
#: deflection under one vehicle converges slowly (local deck bending between the 10 m
#: crossbeams; mode_convergence.py: +2.4 % at 25 Hz, +0.5 % at 30 Hz, -0.3 % at 40 Hz)
CRAWL_CUTOFF_HZ = 40.0           # the arch_modes_40hz fixture (tests/conftest.py)
TRANSITION = 3.0
STATIC_WHEEL_LOAD = 71122.5
#: the ten-vehicle peak midspan deflection (deck centre) of our calibration (both solvers:
#: 2.920 mm, tests/data/redesign_reference.json); the paper reports about 3 mm
TEN_VEHICLE_PEAK_M = 2.92e-3
PAPER_PEAK_M = 3.0e-3


def nrms(a, b):
    """Normalised RMS difference rms(a − b) / rms(b)."""
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b ** 2)))


# ------------------------------------------------------------------ quasi-static
def _crawl(arch, modes):
    problem = arch_problem(arch, modes, paper_train(1), speed=2.0, dt=0.02, run_in=1.0,
                           rail_foundation=None, rail_transition_length=TRANSITION)
    return problem, solve(problem, "exudyn")


@pytest.fixture(scope="module")
def arch_crawl(arch, paper_problem):
    """The crawl in the paper scenarios' basis (every mode up to 25 Hz, shared)."""
    return _crawl(arch, paper_problem("paper_fig3_single").bridge)


@pytest.fixture(scope="module")
def arch_crawl_40hz(arch, arch_modes_40hz):
    """The crawl in the 40 Hz basis (for the comparison with the FE static solution)."""
    return _crawl(arch, arch_modes_40hz)


def _crawl_step_loads(arch, problem, r, x_centre):
    centre = r.contact_x[:, 0, :].mean(axis=1)
    k = int(np.argmin(np.abs(centre - x_centre)))
    loads = np.zeros(arch.model.n_dof)
    for a in range(4):
        x = r.contact_x[k, 0, a]
        for side, rail in enumerate((problem.track.left, problem.track.right)):
            row = rail.rows([x]).vertical.toarray()[0]
            loads -= row * r.wheel_normal_force[k, 0, a, side]
    return k, loads


@pytest.mark.slow
def test_arch_crawling_midspan_deflection_equals_static_solution(arch, arch_crawl_40hz):
    """At 2 m/s, vehicle centred at midspan: the deck-centre midspan deflection equals the
    FE static solution (13 038 DOF, bridge_fem.statics) for the wheel loads of that step
    within 0.5 % (every mode up to 40 Hz; the truncation alone is -0.3 % there, see
    mode_convergence.py). Slow: it needs its own 40 Hz basis (165 modes) and crawl run."""
    problem, r = arch_crawl_40hz
    k, loads = _crawl_step_loads(arch, problem, r, 0.5 * arch.params.span)
    static = solve_static(arch.model, loads, check_mechanism=False)[6 * arch.midspan_node + 2]
    dynamic = r.bridge_point("midspan_uz")[0][k]
    assert static < -1e-3
    assert abs(dynamic - static) <= 5e-3 * abs(static), (dynamic, static)


@pytest.mark.parametrize("x_centre", [30.0, 50.0, 70.0, 100.0])
def test_arch_crawling_deflection_equals_modal_static_solution(arch, arch_crawl, x_centre):
    """Anywhere along the span the crawling midspan deflection equals the static solution
    in the same modal basis within 0.2 % of the crossing's peak deflection: the engine adds
    no error of its own (the modal truncation of the static deflection itself belongs to
    the basis; mode_convergence.py reports it)."""
    problem, r = arch_crawl
    k, loads = _crawl_step_loads(arch, problem, r, x_centre)
    modes = problem.bridge
    row = modes.phi[6 * arch.midspan_node + 2]
    modal_static = row @ ((modes.phi.T @ loads) / modes.omega ** 2)
    d = r.bridge_point("midspan_uz")[0]
    assert abs(d[k] - modal_static) <= 2e-3 * np.abs(d).max(), (d[k], modal_static)


# --------------------------------------------------- rigid-body vs linear vehicle
def test_rigid_body_vehicle_matches_linear_matrices(paper_run):
    """The paper's single-vehicle case with both vehicle models (Exudyn rigid bodies and
    spring-dampers vs one ObjectGenericODE2 with the linear 31-DOF M, C, K): normalised
    RMS difference <= 1 % for the midspan displacement and the wheel-1 force. (The lateral
    response differs more: the rigid-body model has the destabilising roll term of the
    spring preloads, about −m_carbody g 0.8 m, that the linear K omits.)"""
    rigid = paper_run("paper_fig3_single", "exudyn")
    linear = paper_run("paper_fig3_single", "exudyn", vehicle_model="linear")
    mid_r, mid_l = (res.bridge_point("midspan_uz")[0] for res in (rigid, linear))
    p_r, p_l = (res.wheel_normal_force[:, 0, 0, 0] for res in (rigid, linear))
    assert nrms(mid_r, mid_l) <= 0.01
    assert nrms(p_r, p_l) <= 0.01
    # stricter: the dynamic part of the wheel force alone
    assert nrms(p_r - STATIC_WHEEL_LOAD, p_l - STATIC_WHEEL_LOAD) <= 0.01
    # vertical car-body acceleration agrees as well; lateral within a few per cent
    assert nrms(rigid.carbody_acceleration[:, 0, 0, 1],
                linear.carbody_acceleration[:, 0, 0, 1]) <= 0.01
    assert nrms(rigid.carbody_acceleration[:, 0, 0, 0],
                linear.carbody_acceleration[:, 0, 0, 0]) <= 0.1


# ---------------------------------------------------------- the paper's ten vehicles
@pytest.fixture(scope="module",
                params=["condensed", pytest.param("exudyn", marks=pytest.mark.slow)])
def ten_vehicles(request, paper_problem, paper_run):
    """The ten-vehicle run of each solver: the condensed one in the default suite, the
    Exudyn one (the longest run of the suite) with ``-m slow``."""
    return paper_problem("paper_fig3_ten"), paper_run("paper_fig3_ten", request.param)


def test_ten_vehicles_wheel_force_oscillates_about_static_load(ten_vehicles, record_property):
    problem, r = ten_vehicles
    assert np.isclose(problem.static_wheel_loads()[0, 0, 0], STATIC_WHEEL_LOAD, rtol=1e-6)
    on = r.on_bridge[:, 0, 0]
    P1 = r.wheel_normal_force[on, 0, 0, 0]
    mean = P1.mean()
    record_property("wheel1_mean_kN", float(mean / 1e3))
    record_property("wheel1_range_kN", (float(P1.min() / 1e3), float(P1.max() / 1e3)))
    assert abs(mean - STATIC_WHEEL_LOAD) <= 0.01 * STATIC_WHEEL_LOAD
    assert P1.std() > 1e3                                     # it does oscillate
    crossings = np.count_nonzero(np.diff(np.sign(P1 - STATIC_WHEEL_LOAD)))
    assert crossings > 50
    assert r.wheel_normal_force.min() > 0.0                   # no contact loss
    assert r.constraint_drift.max() < 1e-12


def test_ten_vehicles_midspan_first_moves_up(ten_vehicles, record_property):
    """While the first axle is on the first half span, the midspan deck point rises."""
    problem, r = ten_vehicles
    d = r.bridge_point("midspan_uz")[0]
    x1 = r.contact_x[:, 0, 0]
    mid_x = 0.5 * (problem.track.x_start + problem.track.x_end)
    first_half = (x1 >= problem.track.x_start) & (x1 <= mid_x)
    record_property("uplift_mm", float(1e3 * d[first_half].max()))
    assert d[first_half].max() > 5e-5
    moving = np.flatnonzero(np.abs(d) > 2e-5)
    assert d[moving[0]] > 0.0 and first_half[moving[0]]


def test_ten_vehicles_peaks(ten_vehicles, record_property, capsys):
    """The maximum midspan deflection: 2.92 mm within 1 % (our calibration, both solvers)
    and the paper's ~3 mm within 5 %; car-body vertical acceleration below the paper's
    1.2 m/s²."""
    problem, r = ten_vehicles
    d = r.bridge_point("midspan_uz")[0]
    vehicle1_on = r.on_bridge[:, 0, :].any(axis=1)
    acc = r.carbody_acceleration[vehicle1_on, 0, :, 1]
    acc_all = np.abs(r.carbody_acceleration[..., 1]).max()
    record_property("max_deflection_mm", float(-1e3 * d.min()))
    record_property("carbody_acc_vehicle1_centre", float(np.abs(acc[:, 0]).max()))
    record_property("carbody_acc_vehicle1_max", float(np.abs(acc).max()))
    with capsys.disabled():
        print(f"\n[ten vehicles, {r.solver}, {problem.bridge.n_modes} modes] max midspan "
              f"deflection {-1e3 * d.min():.2f} mm; vehicle 1 car-body vertical acceleration on the "
              f"bridge {np.abs(acc[:, 0]).max():.3f} m/s² (centre), "
              f"{np.abs(acc).max():.3f} m/s² (over the bogies); all vehicles, whole run "
              f"{acc_all:.3f} m/s²")
    assert -d.min() == pytest.approx(TEN_VEHICLE_PEAK_M, rel=0.01)
    assert -d.min() == pytest.approx(PAPER_PEAK_M, rel=0.05)
    # the paper: car-body vertical accelerations below 1.2 m/s²
    assert np.abs(acc).max() < 1.2
