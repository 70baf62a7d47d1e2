"""The solver contract: every registered solver (``vbi_exudyn.solvers.METHODS``) on the same
problems, against references that do not come from the package (DESIGN.md rungs 3–5, 7).

Each test is parametrized over ``sorted(METHODS)``; adding a solver to the registry adds
it here with no change to this file.

* **Frýba moving force** (rung 3): a constant 100 kN force crossing the 25 m Yang & Yau
  beam (:func:`bridge_fem.simple.simply_supported_beam`, 20 Euler–Bernoulli elements,
  modes up to 200 Hz: six vertical modes) at α = v / v_cr = 0.2, 0.5 and 1.0 (the
  resonance of the first mode) undamped, and at resonance with 2 % Rayleigh damping on
  vertical modes 1 and 2. The whole midspan deflection history (crossing + 0.1 s of free
  vibration) must lie within 0.5 % of the peak of the closed-form series
  (:func:`reference_solutions.fryba_moving_force`)

  - cut to the solver's own six vertical modes (checks the solver), and
  - converged: 100 terms, shown converged by agreeing with 50 terms to 1e-5 of the peak
    (checks solver + truncation; the six-mode truncation itself is below 0.07 %).

  Damping of the converged series: the modal ζ of the FE basis for the first six
  modes, the Rayleigh law ζ = a / (2ω) + b ω / 2 through them beyond (clipped at 0.5 — the
  modes above the sixth respond quasi-statically, so their damping does not matter).
* **Yang & Yau sprung mass** (rung 4): 5750 kg on 1595 kN/m at 100 km/h over the same beam
  (undamped), against the independent modal-superposition solution
  (:func:`reference_solutions.sprung_mass_modal`: sine modes, contact point eliminated,
  RK4): peak midspan deflection, peak vehicle acceleration and the deflection history
  within 0.5 %, for the series cut to the solver's vertical modes and for the converged
  one (24 terms, within 0.05 % of 12 terms).
* **One vehicle on the arch** (rung 5; ``scenarios/paper_fig3_single.toml``): every solver
  against every other registered one (NRMSE of the midspan deflection ≤ 1 %, of the first
  wheel force ≤ 2 %, of the car-body vertical acceleration ≤ 3 %), and its peak midspan
  deflection within 1 % of the stored numbers of the redesign reference
  (``tests/data/redesign_reference.json``).

Every run also goes through :func:`check_result_contract`: shapes, the time axis, names,
positions, the Φ-row consistency of the bridge output points (units: metres from modal
coordinates), velocities and accelerations that are the time derivatives of the
displacements, and the diagnostics (``n_steps``, the integration wall time).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from reference_solutions import fryba_moving_force, sprung_mass_modal

from bridge_fem.modal import RayleighDamping, modal_analysis
from bridge_fem.simple import YANG_YAU_MATERIAL, YANG_YAU_SECTION
from vbi_exudyn.problem import SprungMassTrain, VBIProblem, beam_problem
from vbi_exudyn.results.compare import nrmse
from vbi_exudyn.results.result import Diagnostics, SimulationResult
from vbi_exudyn.solvers import METHODS, solve
from vbi_exudyn.vehicles import load_vehicle
from vbi_exudyn.vehicles.trains import AxleLoads, Train

L = 25.0
EI = YANG_YAU_MATERIAL.E * YANG_YAU_SECTION.Iy
MASS = YANG_YAU_MATERIAL.density * YANG_YAU_SECTION.area
F_MAX_HZ = 200.0
#: closed-form references: terms of the converged series and of its convergence check
FRYBA_TERMS, FRYBA_CHECK_TERMS = 100, 50
SPRUNG_TERMS, SPRUNG_CHECK_TERMS = 24, 12
#: tolerances (fractions of the reference peak)
TOLERANCE = 5e-3
CONVERGED = {"fryba": 1e-5, "sprung": 5e-4}
ARCH_LIMITS = {"midspan": 0.01, "wheel1": 0.02, "carbody_acc": 0.03}
REFERENCE = Path(__file__).resolve().parents[1] / "data" / "redesign_reference.json"
METHOD_NAMES = sorted(METHODS)
DOFS = ("ux", "uy", "uz", "rx", "ry", "rz")


# ------------------------------------------------------------------ the contract
def _n_vehicle_dof(problem: VBIProblem) -> int:
    train = problem.train
    if isinstance(train, AxleLoads):
        return 0
    if isinstance(train, Train):
        return 31
    return max(v.n_dof for v in train.vehicles)


def _derivative_error(f: np.ndarray, df: np.ndarray, h: float) -> float:
    """Largest difference of ``df`` and the central difference of ``f`` (axis 0) at the
    interior steps, relative to the largest |df|."""
    central = (f[2:] - f[:-2]) / (2.0 * h)
    return float(np.abs(central - df[1:-1]).max() / np.abs(df).max())


def check_result_contract(problem: VBIProblem, result: SimulationResult, method: str,
                          derivative_tol: float = 0.02) -> None:
    """The fields every solver fills, the same way (the shared part of SimulationResult)."""
    cls = METHODS[method]
    n_t = problem.n_steps + 1
    nv, n_ax = problem.axle_offsets.shape
    n_modes = problem.bridge.n_modes
    assert isinstance(result, SimulationResult)
    assert result.solver.startswith(cls.name)
    # time axis 0, the problem's output times
    assert result.time.shape == (n_t,)
    np.testing.assert_allclose(result.time, problem.times, rtol=0, atol=1e-12)
    for name in ("modal_displacement", "modal_velocity", "modal_acceleration"):
        assert getattr(result, name).shape == (n_t, n_modes), name
    names = tuple(p.name for p in problem.bridge_points)
    assert result.bridge_point_names == names
    assert result.bridge_displacement.shape == result.bridge_acceleration.shape == (
        n_t, len(names))
    n_dof = _n_vehicle_dof(problem)
    assert result.vehicle_displacement.shape == result.vehicle_acceleration.shape == (
        n_t, nv, n_dof)
    assert result.carbody_acceleration.shape == (n_t, nv, 3, 2)
    assert result.wheel_normal_force.shape == (n_t, nv, n_ax, 2)
    assert result.wheelset_lateral_force.shape == (n_t, nv, n_ax)
    assert result.constraint_drift.shape == (n_t,)
    assert result.static_wheel_load.shape == (nv, n_ax, 2)
    np.testing.assert_allclose(result.static_wheel_load, problem.static_wheel_loads(),
                               rtol=1e-12)
    # positions: x = x0 + v t, on the bridge between its ends
    np.testing.assert_allclose(result.contact_x, problem.contact_x(problem.times),
                               rtol=0, atol=1e-9)
    assert result.on_bridge.dtype == bool and result.on_bridge.shape == (n_t, nv, n_ax)
    inside = ((result.contact_x >= problem.track.x_start - 1e-9)
              & (result.contact_x <= problem.track.x_end + 1e-9))
    strictly = ((result.contact_x > problem.track.x_start + 1e-9)
                & (result.contact_x < problem.track.x_end - 1e-9))
    assert np.all(result.on_bridge <= inside) and np.all(strictly <= result.on_bridge)
    for name in ("modal_displacement", "modal_velocity", "modal_acceleration",
                 "bridge_displacement", "bridge_acceleration", "vehicle_displacement",
                 "wheel_normal_force", "wheelset_lateral_force", "carbody_acceleration",
                 "constraint_drift"):
        assert np.all(np.isfinite(getattr(result, name))), name
    # bridge points are the Φ rows times the modal coordinates [m], [m/s²]
    rows = np.array([problem.bridge.phi[6 * p.node + DOFS.index(p.dof)]
                     for p in problem.bridge_points])
    np.testing.assert_allclose(result.bridge_displacement, result.modal_displacement @ rows.T,
                               rtol=0, atol=1e-9 * np.abs(result.bridge_displacement).max())
    np.testing.assert_allclose(result.bridge_acceleration, result.modal_acceleration @ rows.T,
                               rtol=0, atol=1e-9 * np.abs(result.bridge_acceleration).max())
    # velocities and accelerations are the time derivatives (same units, same time axis)
    h = problem.dt
    q, qd, qdd = (result.modal_displacement, result.modal_velocity,
                  result.modal_acceleration)
    dominant = int(np.argmax(np.abs(q).max(axis=0)))
    assert _derivative_error(q[:, dominant], qd[:, dominant], h) < derivative_tol
    assert _derivative_error(qd[:, dominant], qdd[:, dominant], h) < derivative_tol
    # diagnostics
    diag = result.diagnostics
    assert isinstance(diag, Diagnostics)
    assert diag.n_steps == problem.n_steps
    assert diag.wall_time["integration"] > 0.0
    assert all(t >= 0.0 for t in diag.wall_time.values())
    assert diag.newton_iterations >= 0 and diag.factorisations >= 0


# ------------------------------------------------------------------ beam problems
@pytest.fixture(scope="module")
def modes(beam):
    """Undamped and damped (ζ = 2 % on vertical modes 1 and 2) modal bases of the beam."""
    undamped = modal_analysis(beam.model, n_modes=None, f_max_hz=F_MAX_HZ,
                              deck_nodes=beam.deck_nodes,
                              damping=RayleighDamping(zeta_a=0.0, zeta_b=0.0))
    vertical = undamped.modes_of_class("vertical")
    damped = modal_analysis(beam.model, n_modes=None, f_max_hz=F_MAX_HZ,
                            deck_nodes=beam.deck_nodes,
                            damping=RayleighDamping(mode_a=int(vertical[0]) + 1,
                                                    mode_b=int(vertical[1]) + 1,
                                                    zeta_a=0.02, zeta_b=0.02))
    return {"undamped": undamped, "damped": damped}


def test_beam_modes_are_the_sine_modes(modes):
    """Premise of the comparisons: the FE vertical modes are the analytic ones."""
    bridge = modes["undamped"]
    vertical = bridge.modes_of_class("vertical")
    n = np.arange(1, vertical.size + 1)
    exact = (n * np.pi / L) ** 2 * np.sqrt(EI / MASS)
    np.testing.assert_allclose(bridge.omega[vertical], exact, rtol=1e-3)
    assert vertical.size == 6


def _series_damping(bridge, n_terms: int) -> np.ndarray:
    """ζ_n of the reference series: the FE modes' ζ, then their Rayleigh law (≤ 0.5)."""
    vertical = bridge.modes_of_class("vertical")
    zeta_fe = bridge.zeta[vertical]
    if not np.any(zeta_fe):
        return np.zeros(n_terms)
    w = bridge.omega[vertical[:2]]
    a, b = np.linalg.solve(np.array([[0.5 / w[0], 0.5 * w[0]], [0.5 / w[1], 0.5 * w[1]]]),
                           zeta_fe[:2])
    n = np.arange(1, n_terms + 1)
    omega = (n * np.pi / L) ** 2 * np.sqrt(EI / MASS)
    zeta = np.minimum(a / (2.0 * omega) + b * omega / 2.0, 0.5)
    zeta[:vertical.size] = zeta_fe
    return zeta


FRYBA_CASES = [(0.2, "undamped"), (0.5, "undamped"), (1.0, "undamped"), (1.0, "damped")]


@pytest.fixture(scope="module")
def fryba_problems(beam, modes):
    """(problem, speed, bridge) per Frýba case; built once, shared by all solvers."""
    out = {}
    for alpha, damping in FRYBA_CASES:
        bridge = modes[damping]
        v_cr = bridge.omega[bridge.modes_of_class("vertical")[0]] * L / np.pi
        speed = alpha * v_cr
        problem = beam_problem(beam, bridge, AxleLoads("P", [0.0], [1.0e5]), speed, 1.0e-4,
                               tail_time=0.1, rail_foundation=None, rail_transition_length=0.0)
        out[alpha, damping] = (problem, speed, bridge)
    return out


@pytest.mark.filterwarnings("ignore:rail_transition_length is 0 and rail_foundation None")
@pytest.mark.parametrize("method", METHOD_NAMES)
@pytest.mark.parametrize("alpha, damping", FRYBA_CASES)
def test_fryba_moving_force_midspan_history(fryba_problems, method, alpha, damping):
    problem, speed, bridge = fryba_problems[alpha, damping]
    load = 1.0e5
    result = solve(problem, method)
    check_result_contract(problem, result, method)
    w, _ = result.bridge_point("midspan_uz")
    vertical = bridge.modes_of_class("vertical")

    def series(n_terms, zeta):
        return fryba_moving_force(L / 2, result.time, L=L, EI=EI, m=MASS, P=load, v=speed,
                                  n_modes=n_terms, zeta=zeta)

    # the solver against the series in its own six modes
    cut = series(vertical.size, bridge.zeta[vertical])
    error = np.max(np.abs(w - cut)) / np.max(np.abs(cut))
    assert error <= TOLERANCE, f"{method}: max error {error:.2e} of the peak (6 terms)"
    # the converged series: 100 terms, equal to 50 terms to 1e-5 of the peak
    full = series(FRYBA_TERMS, _series_damping(bridge, FRYBA_TERMS))
    half = series(FRYBA_CHECK_TERMS, _series_damping(bridge, FRYBA_CHECK_TERMS))
    peak = np.max(np.abs(full))
    assert np.max(np.abs(full - half)) <= CONVERGED["fryba"] * peak
    error = np.max(np.abs(w - full)) / peak
    assert error <= TOLERANCE, f"{method}: max error {error:.2e} of the peak (converged)"
    # magnitude: the static midspan deflection P L³ / (48 EI) is 4.1 mm; at resonance
    # the free vibration after the crossing is larger than the crossing's peak
    static = load * L ** 3 / (48.0 * EI)
    assert 0.9 < peak / static < 2.0
    assert np.all(result.vehicle_displacement.shape[-1] == 0)


@pytest.fixture(scope="module")
def sprung_case(beam, modes):
    """The Yang & Yau problem and its references (solver's modes; converged; check)."""
    bridge = modes["undamped"]
    vehicle = load_vehicle("sprung_mass_1dof")
    speed = 100.0 / 3.6
    problem = beam_problem(beam, bridge, SprungMassTrain((vehicle,), (0.0,)), speed, 2.0e-4,
                           rail_foundation=None, rail_transition_length=0.0)
    # RK4 with 10 000 steps over the crossing (h = 90 µs; 20 000 steps change the peaks by
    # < 1e-6 relative)
    kw = dict(L=L, EI=EI, m=MASS, Mv=vehicle.sprung_mass, kv=vehicle.stiffness,
              cv=vehicle.damping, v=speed, n_steps=10000)
    refs = {n: sprung_mass_modal(n_modes=n, **kw)
            for n in (bridge.modes_of_class("vertical").size, SPRUNG_CHECK_TERMS,
                      SPRUNG_TERMS)}
    return problem, vehicle, refs


def test_sprung_mass_reference_is_converged(sprung_case):
    _, _, refs = sprung_case
    full, half = refs[SPRUNG_TERMS], refs[SPRUNG_CHECK_TERMS]
    for key in ("w", "a"):
        peak = np.abs(full[key]).max()
        assert abs(np.abs(half[key]).max() - peak) <= CONVERGED["sprung"] * peak, key
    assert np.abs(full["w"] - half["w"]).max() <= CONVERGED["sprung"] * np.abs(full["w"]).max()


@pytest.mark.filterwarnings("ignore:rail_transition_length is 0 and rail_foundation None")
@pytest.mark.parametrize("method", METHOD_NAMES)
def test_yang_yau_moving_sprung_mass(sprung_case, method):
    problem, vehicle, refs = sprung_case
    result = solve(problem, method)
    check_result_contract(problem, result, method)
    w, _ = result.bridge_point("midspan_uz")
    acc = result.vehicle_acceleration[:, 0, 0]
    n_cut = problem.bridge.modes_of_class("vertical").size
    for n_terms in (n_cut, SPRUNG_TERMS):
        ref = refs[n_terms]
        assert np.min(w) == pytest.approx(np.min(ref["w"]), rel=TOLERANCE), n_terms
        assert np.max(np.abs(acc)) == pytest.approx(np.max(np.abs(ref["a"])), rel=TOLERANCE)
        on_grid = np.interp(result.time, ref["t"], ref["w"])
        assert np.abs(w - on_grid).max() <= TOLERANCE * np.abs(ref["w"]).max(), n_terms
    # magnitude: a little above the static deflection Mv g L³ / (48 EI) = 2.21 mm
    static = vehicle.sprung_mass * 9.81 * L ** 3 / (48.0 * EI)
    assert 1.0 < -np.min(w) / static < 1.2
    # the contact force is the spring force of the reference (not the static weight)
    on_grid = np.interp(result.time, refs[SPRUNG_TERMS]["t"], refs[SPRUNG_TERMS]["P"])
    np.testing.assert_allclose(result.wheel_normal_force[:, 0, 0, 0], on_grid,
                               rtol=TOLERANCE)
    assert np.ptp(on_grid) > 0.01 * vehicle.sprung_mass * 9.81      # it does vary


# ------------------------------------------------------------ one vehicle on the arch
def _arch_quantity(result: SimulationResult, quantity: str) -> np.ndarray:
    return {
        "midspan": lambda r: r.bridge_point("midspan_uz")[0],
        "wheel1": lambda r: r.wheel_normal_force[:, 0, 0, 0],
        "carbody_acc": lambda r: r.carbody_acceleration[:, 0, 0, 1],
    }[quantity](result)


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_one_vehicle_on_the_arch(paper_problem, paper_run, method):
    problem = paper_problem("paper_fig3_single")
    result = paper_run("paper_fig3_single", method)
    check_result_contract(problem, result, method)
    # wheel loads: pressing, the static 71.12 kN at the start on the rigid approach
    assert result.wheel_normal_force.min() > 0.0
    np.testing.assert_allclose(result.wheel_normal_force[0], result.static_wheel_load,
                               rtol=1e-6)
    # against every other registered solver
    for other in METHOD_NAMES:
        if other == method:
            continue
        theirs = paper_run("paper_fig3_single", other)
        for quantity, limit in ARCH_LIMITS.items():
            error = nrmse(_arch_quantity(result, quantity), _arch_quantity(theirs, quantity))
            assert error <= limit, f"{method} vs {other}, {quantity}: NRMSE {error:.4f}"
    # against the stored numbers of the redesign reference (both solvers)
    stored = json.loads(REFERENCE.read_text())
    peak = np.abs(_arch_quantity(result, "midspan")).max()
    for key, run in stored.items():
        if key.startswith("paper_fig3_single/"):
            ref = run["indices"]["bridge_midspan_uz_displacement"]["peak"]
            assert peak == pytest.approx(ref, rel=0.01), key
