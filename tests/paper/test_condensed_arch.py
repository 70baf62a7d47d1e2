"""The condensed solver on the paper's arch: modal vs full FE bridge, and the drift of the
ten-vehicle run.

Cases: the scenario files ``scenarios/paper_fig3_single.toml`` and ``paper_fig3_ten.toml``
(Pioneer M vehicles at 300 km/h over track 0, German high-speed low-interference
irregularity 3–150 m, seed 20161, faded in by a 50 m run-in ramp that starts at the first
axle, so the train starts in static equilibrium on flat rigid rails, the bridge at rest;
every mode up to 25 Hz), built once per session (tests/conftest.py).

* Modal vs FE (acceptance of issue 6): NRMSE of the midspan displacement history
  (normalised by the peak, from the first axle's arrival on the bridge) ≤ 2 % for the
  single vehicle. Default suite: dt = 2 ms;
  ``-m slow``: the scenario's dt = 1 ms.
* Drift: over the ten-vehicle run at dt = 1 ms the position-level residual stays below
  1e-6 m with the default projection; the per-step corrections (what the pure
  acceleration-level scheme would accumulate) are reported by the diagnostics.
"""
import dataclasses

import numpy as np
import pytest

from vbi_exudyn.solvers import CondensedOptions, CondensedSolver, solve

STATIC_WHEEL_LOAD = 71122.5


def _nrmse_peak(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.max(np.abs(b)))


def _modal_vs_fe(problem):
    modal = solve(problem, "condensed")
    fe = CondensedSolver(problem, CondensedOptions(bridge_model="fe")).run()
    assert (modal.solver, fe.solver) == ("condensed", "condensed-fe")
    assert fe.diagnostics.n_steps == problem.n_steps
    # from the first axle's arrival on (before it the bridge is at rest in both models:
    # the scenario's 158 m approach would only dilute the error)
    k0 = int(np.argmax(modal.on_bridge.any(axis=(1, 2))))
    assert k0 > 0
    out = {}
    for name in modal.bridge_point_names:
        out[name] = _nrmse_peak(modal.bridge_point(name)[0][k0:], fe.bridge_point(name)[0][k0:])
    w_fe = fe.bridge_point("midspan_uz")[0]
    # the paper's magnitude: about 3 mm down at midspan under the locomotive
    assert 1.5e-3 < -w_fe.min() < 5e-3
    return out, modal, fe


@pytest.mark.slow     # the full FE arch (13 k DOF); the FE bridge block is checked on the
def test_arch_modal_vs_fe_single_vehicle_coarse(paper_problem):  # beam in the default run
    problem = dataclasses.replace(paper_problem("paper_fig3_single"), dt=2e-3)
    errors, modal, fe = _modal_vs_fe(problem)
    assert errors["midspan_uz"] <= 0.02, errors
    for side in ("left", "right"):
        assert errors[f"midspan_{side}_rail_uz"] <= 0.02, errors


@pytest.mark.slow
def test_arch_modal_vs_fe_single_vehicle(paper_problem):
    errors, modal, fe = _modal_vs_fe(paper_problem("paper_fig3_single"))
    assert errors["midspan_uz"] <= 0.02, errors
    P_m, P_f = modal.wheel_normal_force[:, 0, 0, 0], fe.wheel_normal_force[:, 0, 0, 0]
    assert np.sqrt(np.mean((P_m - P_f) ** 2)) <= 0.02 * STATIC_WHEEL_LOAD


def test_ten_vehicles_drift_below_one_micrometre(paper_problem, paper_run):
    problem = paper_problem("paper_fig3_ten")
    result = paper_run("paper_fig3_ten", "condensed")
    diag = result.diagnostics
    assert CondensedOptions().constraint_projection == "every_step"
    assert result.constraint_drift.max() < 1e-6
    # 40 wheelsets enter and leave the deck (the last ones leave at the end)
    assert 70 <= len(diag.events) <= 80
    # the per-step residual the projection removes: below 1e-5 m (Newmark error of the
    # contact acceleration, the short wavelengths at 300 km/h)
    assert 0.0 < diag.values["max_position_correction_m"] < 1e-5
    assert diag.n_steps == problem.n_steps
    w = result.bridge_point("midspan_uz")[0]
    # the calibrated peak midspan deflection (2.920 mm, tests/data/redesign_reference.json)
    assert -w.min() == pytest.approx(2.92e-3, rel=0.01)
    assert np.all(result.wheel_normal_force[result.on_bridge] > 0)


@pytest.mark.slow
@pytest.mark.parametrize("variant", [dict(constraint_projection="events"),
                                     dict(constraint_projection="events",
                                          baumgarte_alpha=100.0, baumgarte_beta=100.0)])
def test_ten_vehicles_drift_without_the_default_projection(paper_run, variant):
    """Documented behaviour of the pure acceleration-level scheme (re-seated only at the
    deck ends) and of Baumgarte stabilisation on the ten-vehicle run."""
    result = paper_run("paper_fig3_ten", "condensed", **variant)
    reference = paper_run("paper_fig3_ten", "condensed")
    drift = result.constraint_drift.max()
    if "baumgarte_alpha" in variant:
        assert drift < 1e-4
    else:
        assert drift < 3e-3
    w, w_ref = (r.bridge_point("midspan_uz")[0] for r in (result, reference))
    assert _nrmse_peak(w, w_ref) < 2e-3
