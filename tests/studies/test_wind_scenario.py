"""Wind through the solvers: the static check of issue 7, scenario keys, both solvers."""
import numpy as np
import pytest

from bridge_fem.arch import arch_modal_analysis
from bridge_fem.statics import solve_static
from vbi_exudyn import build_problem, parse_scenario, solve
from vbi_exudyn.cli import main
from vbi_exudyn.loads import bridge_modal_force_function, deck_wind_load
from vbi_exudyn.results.compare import nrmse


def _static_drag_check(bridge, modal, tolerance):
    """Modal static response q = Φᵀ F / ω² of the steady deck drag at U = 30 m/s against
    bridge_fem's static solution at midspan (lateral deck centre)."""
    model = bridge.model
    load = deck_wind_load(model, bridge.deck_line(0.0), mean_speed=30.0, buffeting=False)
    F = load.vector()
    u_fe = solve_static(model, F)
    q = bridge_modal_force_function(modal, load)(0.0) / modal.omega ** 2
    row = model.dof(bridge.midspan_node, "uy")
    # resultant: drag per metre ½ ρ U² H C_D (H = 2.45 m, C_D = 1.18) over the 140 m deck
    assert F[1::6].sum() == pytest.approx(0.5 * 1.225 * 30.0 ** 2 * 2.45 * 1.18 * 140.0,
                                          rel=1e-12)
    assert modal.phi[row] @ q == pytest.approx(u_fe[row], rel=tolerance)


@pytest.mark.slow
def test_static_lateral_deflection_under_steady_drag_matches_fe(arch):
    """With enough modes, every mode up to 60 Hz, within 0.5 % (-0.12 %). The lateral deck
    modes converge slowly and not monotonically: 25 / 30 / 40 / 50 Hz give -1.55 / +0.01 /
    -0.65 / -0.58 % (the default suite checks 25 Hz)."""
    _static_drag_check(arch, arch_modal_analysis(arch, n_modes=None, f_max_hz=60.0), 5e-3)


def test_static_lateral_deflection_under_steady_drag_paper_basis(arch, paper_problem):
    """The same check in the paper scenarios' basis (every mode up to 25 Hz, shared with
    the paper tests): -1.55 % of the FE static deflection, held to 2 %."""
    _static_drag_check(arch, paper_problem("paper_fig3_single").bridge, 2e-2)


BASE = """
[bridge]
type = "simple"
n_modes = 6

[train]
n_vehicles = 1

[run]
speed_kmh = 200.0
dt = 0.002

[wind]
mean_speed = 30.0
seed = 7
"""


@pytest.mark.parametrize("text, key", [
    (BASE.replace("seed = 7", "seed = 7\ngust = 3"), "[wind] gust"),
    (BASE.replace("mean_speed = 30.0", "mean_speed = -30.0"), "[wind] mean_speed"),
    (BASE.replace("seed = 7", ""), "[wind] seed"),
    (BASE.replace("seed = 7", 'seed = 7\nu_spectrum = "vonkarman"'), "[wind] u_spectrum"),
    (BASE.replace("seed = 7", "seed = 7\ndeck_slopes = [0, 3.7]"), "[wind] deck_slopes"),
])
def test_bad_wind_keys_exit_2(tmp_path, capsys, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert key in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_both_solvers_start_deflected_and_agree_with_wind(tmp_path):
    problem = build_problem(parse_scenario(BASE, tmp_path / "wind.toml"))
    steady = problem.external_loads.bridge_modal_force(0.0)
    results = [solve(problem, s) for s in ("exudyn", "condensed")]
    for r in results:
        uy = r.bridge_point("midspan_uy")[0]
        # at t = 0 the bridge sits in static equilibrium under the wind at t = 0
        static = problem.bridge.phi[6 * problem.bridge_points[1].node + 1] @ (
            steady / problem.bridge.omega ** 2)
        assert uy[0] == pytest.approx(static, rel=1e-6)
        assert abs(uy[0]) > 1e-4
    # lateral: the rigid-body vehicle carries the gravity-preload roll term (-m g h) that
    # the linear matrices omit (vbi_exudyn/solvers/exudyn/solver.py), so the lateral histories
    # differ by ~1-2 % by construction; the vertical ones agree to < 1e-4
    a, b = (r.bridge_point("midspan_uy")[0] for r in results)
    assert nrmse(a, b) < 0.02
    za, zb = (r.bridge_point("midspan_uz")[0] for r in results)
    assert nrmse(za, zb) < 1e-3
    lat = [r.carbody_acceleration[:, 0, 0, 0] for r in results]
    assert np.abs(lat[1]).max() > 0 and nrmse(lat[0], lat[1]) < 0.03


def test_run_with_wind_draws_lateral_panels(tmp_path):
    path = tmp_path / "wind.toml"
    path.write_text(BASE.replace("dt = 0.002", 'dt = 0.002\nsolver = "condensed"'))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    assert (out / "fig3.png").stat().st_size > 20_000
