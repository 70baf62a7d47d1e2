"""Mode convergence of the Exudyn engine on the paper's ten-vehicle case.

The ten-vehicle case ``scenarios/paper_fig3_ten.toml`` (300 km/h, German low-interference
irregularity 3–150 m, dt = 1 ms, 3 m rail transition), loaded and built by the package,
is run with the scenario's mode cutoff (``[bridge] modes_cutoff_hz``) replaced by several
frequencies (the Rayleigh damping is fixed by modes 1 and 2, so the damping ratios of the
kept modes do not change with the cutoff). For each cutoff the script prints the number
of modes, the peak midspan deflection (deck centre) and its up-lift while the first axle
is on the first half span, the wheel-1 force (vehicle 1, wheelset 1, left wheel) as its
largest deviation from the static load on the bridge and its minimum, the peak car-body
vertical acceleration (vehicle 1 on the bridge, at the centre and above the bogies), the
peak midspan deck acceleration, the wall time, and the differences to the finest basis.
A first table gives the truncation error of the *static* midspan deflection under one
vehicle at midspan (modal sum against the FE static solution), which needs no time
integration.

    python scenarios/validation/mode_convergence.py [--cutoffs 10 15 20 25 30 40]
        [--vehicles 10] [--solver exudyn|condensed] [--static-correction N ...] [--fe]

``--static-correction N``: every cutoff but the finest is also run with N
static-correction vectors (``[bridge] static_correction``, :mod:`bridge_fem.ritz`);
``--fe`` (condensed solver): the full FE bridge is run too and is the reference.

Result (default arch after the issue-3 calibration, 254 modes up to 59.8 Hz; the wall
times are printed by the script)::

    static: cutoff 20 / 25 / 30 / 40 / 50 / 60 Hz -> 71 / 94 / 117 / 165 / 205 / 254 modes,
            error +3.8 / +2.4 / +0.5 / -0.3 / -0.5 / -0.4 %
    cutoff modes defl mm        |P1-P0| kN     a_cb m/s²      a_cb,bogie     a_deck m/s²
      20     71  2.920 (-0.0%)  16.04 (-1.1%)  0.194 (-1.1%)  0.802 (-0.4%)  0.192 (-10.8%)
      25     94  2.920 (-0.0%)  16.05 (-1.0%)  0.196 (-0.1%)  0.806 (+0.1%)  0.221 (+2.5%)
      30    117  2.919 (-0.1%)  16.09 (-0.8%)  0.196 (+0.1%)  0.806 (+0.1%)  0.231 (+7.3%)
      40    165  2.924 (+0.1%)  16.17 (-0.3%)  0.196 (-0.1%)  0.805 (+0.1%)  0.225 (+4.2%)
      50    205  2.920 (-0.0%)  16.18 (-0.2%)  0.196 (-0.0%)  0.805 (+0.0%)  0.214 (-0.8%)
      60    254  2.921          16.22          0.196          0.805          0.216

Recommendation: every mode up to **25 Hz** by default. Deflection, wheel force and
car-body accelerations are then within 1.0 % of the 254-mode basis; the deck acceleration,
the slowest quantity and not monotone in the cutoff (+7.3 % at 30 Hz, +4.2 % at 40 Hz),
within 2.5 %. The *static* deflection under a single vehicle converges more slowly
(+2.4 % at 25 Hz: local bending of the deck and stringers between the 10 m crossbeams,
which the moving train averages out); quasi-static checks against the FE solution use
every mode up to 40 Hz (tests/paper/test_exudyn_arch.py). For deck-acceleration checks against
EN 1990 A2 use the code's own rule, every mode up to max(30 Hz, 1.5 f1, f3).

Static-correction bases against the full FE bridge (issue 17; condensed solver, the same
scenario; the Rayleigh α, β come from modes 1 and 2, so every basis and the FE bridge
have the same damping matrix)::

    python scenarios/validation/mode_convergence.py --solver condensed \
        --cutoffs 15 20 25 60 --static-correction 64 128 --fe

    static: 15 / 20 / 25 / 60 Hz -> +4.4 / +3.8 / +2.4 / -0.4 %; with 64 vectors on
            15 / 20 / 25 Hz +0.03 / +0.02 / +0.04 %, with 128 vectors +0.02 / +0.02 / +0.01 %
    basis   modes  defl mm          uplift mm        |P1-P0| kN       a_cb m/s²
      a_cb,bogie       a_deck m/s²
    full FE 13030  2.917            0.1319           19.88            0.198
      0.804            0.228
         15    45  2.832 (-2.9%)    0.1310 (-0.7%)   19.94 (+0.3%)    0.193 (-2.4%)
      0.808 (+0.5%)    0.190 (-16.7%)
         20    71  2.916 (-0.0%)    0.1316 (-0.2%)   19.85 (-0.2%)    0.194 (-1.9%)
      0.801 (-0.4%)    0.189 (-17.2%)
         25    94  2.917 (+0.0%)    0.1412 (+7.1%)   19.76 (-0.6%)    0.197 (-0.4%)
      0.806 (+0.2%)    0.211 (-7.5%)
         60   254  2.918 (+0.0%)    0.1322 (+0.2%)   19.84 (-0.2%)    0.198 (+0.2%)
      0.804 (-0.0%)    0.206 (-9.7%)
      15+64   109  2.913 (-0.1%)    0.1314 (-0.4%)   19.89 (+0.0%)    0.198 (+0.2%)
      0.804 (-0.0%)    0.206 (-9.7%)
      25+64   158  2.916 (-0.0%)    0.1319 (+0.0%)   19.88 (-0.0%)    0.197 (-0.4%)
      0.804 (-0.0%)    0.218 (-4.5%)
      25+96   190  2.916 (-0.0%)    0.1318 (-0.1%)   19.87 (-0.1%)    0.198 (+0.0%)
      0.804 (+0.0%)    0.223 (-2.3%)
     20+128   199  2.916 (-0.0%)    0.1319 (+0.0%)   19.87 (-0.1%)    0.198 (+0.2%)
      0.804 (-0.0%)    0.225 (-1.4%)
     25+128   222  2.916 (-0.0%)    0.1319 (+0.0%)   19.87 (-0.1%)    0.198 (+0.2%)
      0.804 (-0.0%)    0.224 (-1.8%)

(25+96 from a separate run of the same scenario and solver; the rows 20+64 and 15+128 of
the run are left out: between their neighbours.) Wall time per run on the loaded 2-core
development machine: 25 Hz 8-12 s, 25+96 / 25+128 15-17 s, 60 Hz 18 s, full FE 177 s.

Recommendation (accuracy per cost; the defaults are left to the maintainers): every mode
up to **25 Hz plus 96 static-correction vectors** (``static_correction = 96``, 190
coordinates). Against the full FE bridge it is within 0.1 % on every peak but the deck
acceleration (-2.3 %), and within 0.15 % of the peak rail deflection under moving axle
forces (scenarios/validation/static_correction.py; the plain 25 Hz basis 4.0 %, the
plain 60 Hz basis 1.0 %), at about 1.5-2 times the step cost of the plain 25 Hz basis and
less than the 60 Hz basis. The plain bases do not converge to the FE bridge in the deck
acceleration (the 60 Hz basis is 9.7 % low: the 60 Hz reference of the table above is
not converged in it) nor in the up-lift under the first half span (+7.1 % at 25 Hz): both
carry the quasi-static local deck response that the correction adds. Lowering the cutoff
under the correction saves little (15 Hz + 64 misses 9.7 % of the deck acceleration); for
the deck acceleration within 1.5 %, 128 vectors (20 or 25 Hz).
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import time
from pathlib import Path

import numpy as np

import vbi_exudyn as vbi
from bridge_fem.statics import solve_static
from vbi_exudyn.vehicles import static_equilibrium
from vbi_exudyn.vehicles.trains import paper_train

SCENARIO = Path(__file__).resolve().parents[1] / "paper_fig3_ten.toml"


def run_metrics(result, problem, wall: float) -> dict:
    """Peaks of one run (units: mm, kN, m/s²)."""
    mid = result.bridge_point("midspan_uz")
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
        "wall": wall,
        "ratio": wall / (problem.n_steps * problem.dt),
    }


def _midspan_node(problem) -> int:
    return next(p.node for p in problem.bridge_points if p.name == "midspan_uz")


def static_truncation(problems: dict) -> list:
    """Relative error of the modal static midspan deflection under one vehicle at
    midspan, for each basis's problem (modal sum against the FE static solution)."""
    vehicle = paper_train(1).vehicles[0]
    loads = static_equilibrium(vehicle).wheel_loads
    first = next(iter(problems.values()))
    model, track = first.fe_model, first.track
    x = 0.5 * (track.x_start + track.x_end) + vehicle.axle_x
    F = np.zeros(model.n_dof)
    for a in range(4):
        F -= track.left.rows([x[a]]).vertical.toarray()[0] * loads[a, 0]
        F -= track.right.rows([x[a]]).vertical.toarray()[0] * loads[a, 1]
    dof = 6 * _midspan_node(first) + 2
    exact = solve_static(model, F)[dof]
    out = []
    for label, problem in problems.items():
        m = problem.bridge
        modal_static = m.phi[dof] @ ((m.phi.T @ F) / m.omega ** 2)
        out.append((label, m.n_modes, 1e3 * exact, 1e3 * modal_static,
                    modal_static / exact - 1))
    return out


def _label(fc: float, n: int) -> str:
    """Basis label: the cutoff [Hz], and '+N' static-correction vectors."""
    return f"{fc:g}" + (f"+{n}" if n else "")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cutoffs", type=float, nargs="+", default=[10, 15, 20, 25, 30, 40])
    parser.add_argument("--vehicles", type=int, default=10)
    parser.add_argument("--solver", choices=("exudyn", "condensed"), default="exudyn")
    parser.add_argument("--static-correction", type=int, nargs="*", default=[],
                        metavar="N", help="also run every cutoff but the finest with N "
                        "static-correction vectors ([bridge] static_correction)")
    parser.add_argument("--fe", action="store_true",
                        help="with --solver condensed: also the full FE bridge "
                        "(bridge_model = 'fe'), the reference of the differences")
    args = parser.parse_args()
    if args.fe and args.solver != "condensed":
        parser.error("--fe needs --solver condensed")
    cutoffs = sorted(args.cutoffs)
    scenario = vbi.override_scenario(vbi.load_scenario(SCENARIO),
                                     {"train.n_vehicles": args.vehicles})
    options = scenario.solver_options(args.solver)
    bases = [(fc, 0) for fc in cutoffs] + [(fc, n) for n in sorted(args.static_correction)
                                           for fc in cutoffs[:-1]]
    problems = {_label(fc, n): vbi.build_problem(vbi.override_scenario(
        scenario, {"bridge.modes_cutoff_hz": fc,
                   **({"bridge.static_correction": n} if n else {})}))
        for fc, n in bases}
    finest = _label(cutoffs[-1], 0)
    full = problems[finest].bridge
    vertical = full.frequencies_hz[full.modes_of_class("vertical")]
    print(f"arch: {full.n_modes} modes up to {full.frequencies_hz[-1]:.2f} Hz; "
          f"first vertical-class modes at "
          f"{', '.join(f'{f:.2f}' for f in vertical[:3])} Hz")

    print("\nstatic midspan deflection under one vehicle at midspan (FE static vs modal sum)")
    print(f"{'basis Hz':>9} {'modes':>5} {'FE mm':>8} {'modal mm':>9} {'error':>8}")
    for label, k, exact, approx, err in static_truncation(problems):
        print(f"{label:>9} {k:5d} {exact:8.4f} {approx:9.4f} {err:8.2%}")

    rows = {}
    for label, problem in problems.items():
        t0 = time.perf_counter()
        result = vbi.solve(problem, args.solver, options=options)
        rows[label] = run_metrics(result, problem, time.perf_counter() - t0)
        r = rows[label]
        print(f"  ran {label} Hz: {r['modes']} modes, wall {r['wall']:.1f} s", flush=True)
    ref, ref_name = rows[finest], f"{finest} Hz basis"
    if args.fe:  # the same problem (Rayleigh alpha, beta of modes 1, 2) on the FE bridge
        problem = problems[finest]
        t0 = time.perf_counter()
        result = vbi.solve(problem, "condensed",
                           options=dataclasses.replace(options, bridge_model="fe"))
        ref = rows["FE"] = {**run_metrics(result, problem, time.perf_counter() - t0),
                            "modes": problem.fe_model.free_dofs.size}
        ref_name = "full FE bridge (its free DOFs under 'modes')"
    print(f"\n{args.vehicles} vehicles, 300 km/h, German low irregularity, dt = 1 ms, "
          f"{args.solver} solver (differences to the {ref_name} in brackets; "
          f"'+N': N static-correction vectors; load {os.getloadavg()[0]:.2f})")
    head = (f"{'basis':>6} {'modes':>5} {'defl mm':>14} {'uplift mm':>9} {'|P1-P0| kN':>15} "
            f"{'P1 min kN':>9} {'a_cb m/s2':>15} {'a_cb,bogie':>15} {'a_deck m/s2':>15} "
            f"{'wall s':>7} {'s/s':>5}")
    print(head)
    for label, r in rows.items():
        def rel(key, r=r):
            return f"({(r[key] - ref[key]) / ref[key]:+6.1%})"
        print(f"{label:>6} {r['modes']:5d} {r['defl']:6.3f} {rel('defl')} {r['uplift']:9.4f} "
              f"{r['dP']:6.2f} {rel('dP')} {r['Pmin']:9.2f} {r['acc_cb']:6.3f} "
              f"{rel('acc_cb')} {r['acc_cb_bogie']:6.3f} {rel('acc_cb_bogie')} "
              f"{r['acc_deck']:6.3f} {rel('acc_deck')} {r['wall']:7.1f} "
              f"{r['ratio']:5.2f}")


if __name__ == "__main__":
    main()
