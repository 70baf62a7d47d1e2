"""Mode convergence of the Exudyn engine on the paper's ten-vehicle case.

The ten-vehicle case of ``scenarios/benchmarks/exudyn_ten_vehicles.py`` (300 km/h, German
low-interference irregularity 3–150 m, dt = 1 ms, 3 m rail transition) is run with the
modal basis of the default arch cut at several frequencies (one basis at the highest
cutoff, truncated: the Rayleigh damping ratios of the kept modes do not change). For each
cutoff the script prints the number of modes, the peak midspan deflection (deck centre)
and its up-lift while the first axle is on the first half span, the wheel-1 force
(vehicle 1, wheelset 1, left wheel) as its largest deviation from the static load on the
bridge and its minimum, the peak car-body vertical acceleration (vehicle 1 on the bridge,
at the centre and above the bogies), the peak midspan deck acceleration, the wall time,
and the differences to the finest basis. A first table gives the truncation error of the
*static* midspan deflection under one vehicle at midspan (modal sum against the FE static
solution), which needs no time integration.

    python scenarios/validation/mode_convergence.py [--cutoffs 10 15 20 25 30 40]
        [--vehicles 10]

Result (default arch after the issue-3 calibration, 254 modes up to 59.8 Hz, 2-core
machine shared with another job)::

    static: cutoff 20 / 25 / 30 / 40 / 50 / 60 Hz -> 71 / 94 / 117 / 165 / 205 / 254 modes,
            error +3.8 / +2.4 / +0.5 / -0.3 / -0.5 / -0.4 %
    cutoff modes defl mm        |P1-P0| kN     a_cb m/s²      a_cb,bogie     a_deck m/s²    s/s
      20     71  2.920 (-0.0%)  16.04 (-1.1%)  0.194 (-1.1%)  0.802 (-0.4%)  0.192 (-10.8%) 2.9
      25     94  2.920 (-0.0%)  16.05 (-1.0%)  0.196 (-0.1%)  0.806 (+0.1%)  0.221 (+2.5%)  3.4
      30    117  2.919 (-0.1%)  16.09 (-0.8%)  0.196 (+0.1%)  0.806 (+0.1%)  0.231 (+7.3%)  4.2
      40    165  2.924 (+0.1%)  16.17 (-0.3%)  0.196 (-0.1%)  0.805 (+0.1%)  0.225 (+4.2%)  6.1
      50    205  2.920 (-0.0%)  16.18 (-0.2%)  0.196 (-0.0%)  0.805 (+0.0%)  0.214 (-0.8%)  8.1
      60    254  2.921          16.22          0.196          0.805          0.216          11.7

Recommendation: every mode up to **25 Hz** by default. Deflection, wheel force and
car-body accelerations are then within 1.0 % of the 254-mode basis; the deck acceleration,
the slowest quantity and not monotone in the cutoff (+7.3 % at 30 Hz, +4.2 % at 40 Hz),
within 2.5 %. The *static* deflection under a single vehicle converges more slowly
(+2.4 % at 25 Hz: local bending of the deck and stringers between the 10 m crossbeams,
which the moving train averages out); quasi-static checks against the FE solution use
every mode up to 40 Hz (tests/test_exudyn_arch.py). For deck-acceleration checks against
EN 1990 A2 use the code's own rule, every mode up to max(30 Hz, 1.5 f1, f3).
"""
from __future__ import annotations

import argparse
import importlib.util
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from bridge_fem.arch import build_arch_bridge
from bridge_fem.modal import ModalTruncation
from bridge_fem.statics import solve_static
from vbi_exudyn.cache import cached_modal_analysis
from vbi_exudyn.exudyn_solver import solve_exudyn
from vbi_exudyn.problem import arch_problem
from vbi_exudyn.train import paper_train
from vbi_exudyn.vehicle import static_equilibrium

_BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "exudyn_ten_vehicles.py"


def _benchmark_module():
    spec = importlib.util.spec_from_file_location("exudyn_ten_vehicles", _BENCH)
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("exudyn_ten_vehicles", module)
    spec.loader.exec_module(module)
    return module


def truncate(modal, cutoff_hz: float):
    """The modes of ``modal`` up to ``cutoff_hz`` (a ModalBridge)."""
    k = int(np.searchsorted(modal.frequencies_hz, cutoff_hz, side="right"))
    f = float(modal.frequencies_hz[k - 1])
    return replace(modal, omega=modal.omega[:k], phi=modal.phi[:, :k], zeta=modal.zeta[:k],
                   mode_class=modal.mode_class[:k], effective_mass=modal.effective_mass[:k],
                   truncation=ModalTruncation(None, cutoff_hz, k, f,
                                              f"every mode up to {cutoff_hz:g} Hz -> {k} "
                                              f"modes, highest {f:.3f} Hz"))


def run_metrics(result, problem) -> dict:
    """Peaks of one run (units: mm, kN, m/s²)."""
    mid = result.bridge_point("midspan_centre_uz")
    d, a = mid
    p_static = problem.static_wheel_loads()[0, 0, 0]
    on = result.on_bridge[:, 0, 0]
    P1 = result.wheel_normal_force[:, 0, 0, 0]
    # the first half-span: first axle between the bridge start and midspan
    x1 = result.contact_x[:, 0, 0]
    half = (x1 >= problem.track.x_start) & (x1 <= 0.5 * (problem.track.x_start
                                                          + problem.track.x_end))
    vehicle1_on = result.on_bridge[:, 0, :].any(axis=1)
    cb = result.carbody_acceleration[vehicle1_on, 0, :, 1]
    return {
        "modes": problem.bridge.n_modes,
        "f_max": float(problem.bridge.frequencies_hz[-1]),
        "defl": 1e3 * float(-d.min()),
        "uplift": 1e3 * float(d[half].max()),
        "dP": 1e-3 * float(np.abs(P1[on] - p_static).max()),
        "Pmin": 1e-3 * float(P1.min()),
        "acc_cb": float(np.abs(cb[:, 0]).max()),
        "acc_cb_bogie": float(np.abs(cb[:, 1:]).max()),
        "acc_deck": float(np.abs(a).max()),
        "wall": result.wall_time,
        "ratio": result.wall_time / (problem.n_steps * problem.dt),
    }


def static_truncation(bridge, modal, cutoffs) -> list:
    """Relative error of the modal static midspan deflection under one vehicle."""
    vehicle = paper_train(1).vehicles[0]
    loads = static_equilibrium(vehicle).wheel_loads
    problem = arch_problem(bridge, modal, paper_train(1), 1.0, 0.1, run_in=0.0)
    x = 0.5 * bridge.params.span + vehicle.axle_x
    F = np.zeros(bridge.model.n_dof)
    for a in range(4):
        F -= problem.track.left.rows([x[a]]).vertical.toarray()[0] * loads[a, 0]
        F -= problem.track.right.rows([x[a]]).vertical.toarray()[0] * loads[a, 1]
    dof = 6 * bridge.midspan_node + 2
    exact = solve_static(bridge.model, F)[dof]
    out = []
    for fc in cutoffs:
        m = truncate(modal, fc)
        modal_static = m.phi[dof] @ ((m.phi.T @ F) / m.omega ** 2)
        out.append((fc, m.n_modes, 1e3 * exact, 1e3 * modal_static, modal_static / exact - 1))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cutoffs", type=float, nargs="+", default=[10, 15, 20, 25, 30, 40])
    parser.add_argument("--vehicles", type=int, default=10)
    args = parser.parse_args()
    cutoffs = sorted(args.cutoffs)
    bench = _benchmark_module()
    bridge = build_arch_bridge()
    full = cached_modal_analysis(bridge.model, n_modes=None, f_max_hz=cutoffs[-1],
                                 deck_nodes=bridge.deck_nodes.ravel(),
                                 half_width=0.5 * bridge.params.width)
    vertical = full.frequencies_hz[full.modes_of_class("vertical")]
    print(f"arch: {full.n_modes} modes up to {full.frequencies_hz[-1]:.2f} Hz; "
          f"first vertical-class modes at "
          f"{', '.join(f'{f:.2f}' for f in vertical[:3])} Hz")

    print("\nstatic midspan deflection under one vehicle at midspan (FE static vs modal sum)")
    print(f"{'cutoff Hz':>9} {'modes':>5} {'FE mm':>8} {'modal mm':>9} {'error':>8}")
    for fc, k, exact, approx, err in static_truncation(bridge, full, cutoffs):
        print(f"{fc:9.1f} {k:5d} {exact:8.4f} {approx:9.4f} {err:8.2%}")

    rows = []
    for fc in cutoffs:
        modal = truncate(full, fc)
        problem = bench.ten_vehicle_problem(fc, args.vehicles, bridge=bridge, modal=modal)
        rows.append(run_metrics(solve_exudyn(problem), problem))
        r = rows[-1]
        print(f"  ran {fc:g} Hz: {r['modes']} modes, wall {r['wall']:.1f} s", flush=True)
    ref = rows[-1]
    print(f"\n{args.vehicles} vehicles, 300 km/h, German low irregularity, dt = 1 ms "
          f"(differences to the {cutoffs[-1]:g} Hz basis in brackets)")
    head = (f"{'cutoff':>6} {'modes':>5} {'defl mm':>14} {'uplift mm':>9} {'|P1-P0| kN':>15} "
            f"{'P1 min kN':>9} {'a_cb m/s2':>15} {'a_cb,bogie':>15} {'a_deck m/s2':>15} "
            f"{'wall s':>7} {'s/s':>5}")
    print(head)
    for fc, r in zip(cutoffs, rows):
        def rel(key):
            return f"({(r[key] - ref[key]) / ref[key]:+6.1%})"
        print(f"{fc:6.1f} {r['modes']:5d} {r['defl']:6.3f} {rel('defl')} {r['uplift']:9.4f} "
              f"{r['dP']:6.2f} {rel('dP')} {r['Pmin']:9.2f} {r['acc_cb']:6.3f} "
              f"{rel('acc_cb')} {r['acc_cb_bogie']:6.3f} {rel('acc_cb_bogie')} "
              f"{r['acc_deck']:6.3f} {rel('acc_deck')} {r['wall']:7.1f} "
              f"{r['ratio']:5.2f}")


if __name__ == "__main__":
    main()
