"""Analytic benchmarks of the VBI solvers (DESIGN.md verification rungs 3 and 4).

* A constant force moving over a simply supported beam against Frýba's closed-form modal
  series: the whole midspan deflection history (crossing + free vibration) within 0.5 %
  of the series, error normalised by the peak, at three speeds (α = v / v_cr = 0.2, 0.5
  and 1.0, the last one the resonance of the first mode, v_cr = ω₁ L / π) undamped, and
  at resonance with damping.
* The Yang & Yau moving sprung mass (L = 25 m, E = 2.87 GPa, I = 2.9 m⁴, m = 2303 kg/m,
  Mv = 5750 kg, kv = 1595 kN/m, 100 km/h, undamped) against an independent modal-series
  solution (sine modes, contact point eliminated, RK4): peak midspan deflection and peak
  vehicle acceleration within 0.5 %.

Every benchmark is parametrized over the solvers. The 'exudyn' case is skipped until
``vbi_exudyn.exudyn_solver.solve_exudyn`` exists and then runs automatically; it is
called as ``solve_exudyn(problem)`` on the same problem object.

The bridge is :func:`bridge_fem.simple.simply_supported_beam` (Euler–Bernoulli, no
rotary inertia, 20 elements) with its modes up to 200 Hz (its six vertical modes; the
lateral, torsional and axial modes in the basis are not excited); the reference series
use the same number of vertical sine modes.
"""
import importlib

import numpy as np
import pytest

from bridge_fem.modal import RayleighDamping, modal_analysis
from bridge_fem.simple import YANG_YAU_MATERIAL, YANG_YAU_SECTION
from reference_solutions import fryba_moving_force, sprung_mass_modal
from vbi_exudyn.condensed import solve_condensed
from vbi_exudyn.problem import SprungMassTrain, beam_problem
from vbi_exudyn.train import AxleLoads
from vbi_exudyn.vehicle import load_vehicle

L = 25.0
EI = YANG_YAU_MATERIAL.E * YANG_YAU_SECTION.Iy
MASS = YANG_YAU_MATERIAL.density * YANG_YAU_SECTION.area
F_MAX_HZ = 200.0
SOLVERS = ["condensed", "exudyn"]


def get_solver(name):
    """The solve function of a solver; skips the test while the Exudyn engine is missing."""
    if name == "condensed":
        return solve_condensed
    try:
        module = importlib.import_module("vbi_exudyn.exudyn_solver")
    except ImportError as error:
        pytest.skip(f"vbi_exudyn.exudyn_solver not importable yet ({error})")
    solve = getattr(module, "solve_exudyn", None)
    if solve is None:
        pytest.skip("vbi_exudyn.exudyn_solver.solve_exudyn not written yet")
    return solve


@pytest.fixture(scope="module")
def modes(beam):
    """Undamped and damped (ζ = 2 % on vertical modes 1 and 2) modal bases."""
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
    """Premise of the comparison: the FE vertical modes are the analytic ones."""
    bridge = modes["undamped"]
    vertical = bridge.modes_of_class("vertical")
    n = np.arange(1, vertical.size + 1)
    exact = (n * np.pi / L) ** 2 * np.sqrt(EI / MASS)
    np.testing.assert_allclose(bridge.omega[vertical], exact, rtol=1e-3)
    assert vertical.size == 6


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("alpha, damping", [(0.2, "undamped"), (0.5, "undamped"),
                                            (1.0, "undamped"), (1.0, "damped")])
def test_fryba_moving_force_midspan_history(beam, modes, solver, alpha, damping):
    solve = get_solver(solver)
    bridge = modes[damping]
    vertical = bridge.modes_of_class("vertical")
    v_cr = bridge.omega[vertical[0]] * L / np.pi
    speed = alpha * v_cr
    load = 1.0e5
    tail = 0.1
    problem = beam_problem(beam, bridge, AxleLoads("P", [0.0], [load]), speed, 1.0e-4,
                           tail_time=tail)
    result = solve(problem)
    w, _ = result.bridge_point("midspan_uz")
    reference = fryba_moving_force(L / 2, result.time, L=L, EI=EI, m=MASS, P=load, v=speed,
                                   n_modes=vertical.size, zeta=bridge.zeta[vertical])
    error = np.max(np.abs(w - reference)) / np.max(np.abs(reference))
    assert error <= 0.005, f"max error {error:.2e} of the peak"
    # the series is the reference, not a truncation artefact: more terms change the
    # peak by < 0.2 %
    converged = fryba_moving_force(L / 2, result.time, L=L, EI=EI, m=MASS, P=load, v=speed,
                                   n_modes=60, zeta=0.0 if damping == "undamped" else 0.02)
    assert np.max(np.abs(converged)) == pytest.approx(np.max(np.abs(reference)), rel=2e-3)
    np.testing.assert_allclose(result.wheel_normal_force[:, 0, 0, 0], load)


@pytest.mark.parametrize("solver", SOLVERS)
def test_yang_yau_moving_sprung_mass(beam, modes, solver):
    solve = get_solver(solver)
    bridge = modes["undamped"]
    vehicle = load_vehicle("sprung_mass_1dof")
    speed = 100.0 / 3.6
    problem = beam_problem(beam, bridge, SprungMassTrain((vehicle,), (0.0,)), speed, 2.0e-4)
    result = solve(problem)
    w, _ = result.bridge_point("midspan_uz")
    acc = result.vehicle_acceleration[:, 0, 0]
    ref = sprung_mass_modal(L=L, EI=EI, m=MASS, Mv=vehicle.sprung_mass,
                            kv=vehicle.stiffness, cv=vehicle.damping, v=speed,
                            n_modes=bridge.modes_of_class("vertical").size)
    assert np.min(w) == pytest.approx(np.min(ref["w"]), rel=0.005)
    assert np.max(np.abs(acc)) == pytest.approx(np.max(np.abs(ref["a"])), rel=0.005)
    # magnitude check: a little above the static deflection Mv g L³ / (48 EI) = 2.21 mm
    static = vehicle.sprung_mass * 9.81 * L ** 3 / (48.0 * EI)
    assert 1.0 < -np.min(w) / static < 1.2
    # static start: the contact force is the weight
    assert result.wheel_normal_force[0, 0, 0, 0] == pytest.approx(vehicle.sprung_mass * 9.81)
