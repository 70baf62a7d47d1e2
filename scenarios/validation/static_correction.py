"""Rail deflection under moving axle forces: plain modal basis, static-correction basis, FE.

The ten-vehicle case ``scenarios/paper_fig3_ten.toml`` (300 km/h over the default arch,
Rayleigh damping on modes 1 and 2) with the train replaced by its static axle forces
(:meth:`~vbi_exudyn.vehicles.trains.Train.axle_loads`, 40 moving forces: no vehicle
dynamics, no irregularity effect; the solvers put each force on the left rail line) is
solved by the condensed solver on

(a) the plain modal basis of the scenario (every mode up to ``--cutoff`` Hz),
(b) the same basis with N static-correction vectors (``[bridge] static_correction = N``,
    :mod:`bridge_fem.ritz`), for each N of ``--vectors``,
(c) the full FE model (``CondensedOptions(bridge_model="fe")``, the same Rayleigh C).

Measure: the vertical rail deflection under every axle on both rails of the loaded track
at every step, from the rail nodes' uz and ry (output points; the rail row of each axle
position, :meth:`bridge_fem.track.RailLine.rows`, applied to them); printed: max |modal −
FE| / max |FE| for (a) and (b), the basis size, and the wall time per step of the time
integration. Acceptance (tests/bridge_fem/test_ritz.py, slow): (b) with
:data:`ACCEPTANCE_VECTORS` vectors within 0.5 % of the peak FE rail deflection.

    python scenarios/validation/static_correction.py [--vectors 32 64 128] [--cutoff 25]
        [--plain-cutoffs 40 60] [--fe-cache /tmp/fe_rail.npz]

The FE run (~60 s of time steps) is stored in ``--fe-cache`` (a file under /tmp by
default) and reused when the scenario and the options are the same.

Result (default arch, 6226 steps; peak FE rail deflection under the axles 3.772 mm; the
wall times per step are printed by the script)::

    basis            coordinates   max |modal - FE| / max |FE|
    25 Hz                     94   4.00 %
    25 Hz + 32 SC            126   1.54 %
    25 Hz + 64 SC            158   0.67 %
    25 Hz + 80 SC            174   0.31 %
    25 Hz + 96 SC            190   0.15 %
    25 Hz + 128 SC           222   0.10 %
    40 Hz                    165   2.02 %
    60 Hz                    254   0.99 %

The residual flexibility of the deck under the rails is local (the stringers and deck
between the 10 m crossbeams) and so of high rank: its eigenvalues fall slowly (the 64th
is 9 % of the first), and 80-96 vectors are needed for 0.5 %; the pseudo-frequencies
then run from 26.8 Hz to 160-220 Hz. Per coordinate they are still worth far more than
natural modes: 96 vectors on the 25 Hz basis (190 coordinates) are 7 times more accurate
than the 60 Hz basis (254 modes).
"""
from __future__ import annotations

import argparse
import hashlib
import os
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import vbi_exudyn as vbi
from vbi_exudyn.problem import BridgePoint, VBIProblem

SCENARIO = Path(__file__).resolve().parents[1] / "paper_fig3_ten.toml"
#: acceptance: max |modal - FE| under the axles / max |FE| of the corrected basis
TOLERANCE = 0.005
#: static-correction vectors of the acceptance test (tests/bridge_fem/test_ritz.py)
ACCEPTANCE_VECTORS = 96


def moving_force_problem(cutoff_hz: float, n_vectors: int) -> VBIProblem:
    """The ten-vehicle case as moving axle forces, with the rail nodes as output points."""
    overrides: dict = {"bridge.modes_cutoff_hz": cutoff_hz, "run.solver": "condensed"}
    if n_vectors:
        overrides["bridge.static_correction"] = n_vectors
    scenario = vbi.override_scenario(vbi.load_scenario(SCENARIO), overrides)
    problem = vbi.build_problem(scenario)
    rails = (problem.track.left, problem.track.right)
    points = tuple(BridgePoint(f"{rail.name}_{k}_{dof}", int(node), dof)
                   for rail in rails for k, node in enumerate(rail.nodes)
                   for dof in ("uz", "ry"))
    return replace(problem, train=problem.train.axle_loads(), bridge_points=points)


def rail_deflection(result, problem: VBIProblem) -> np.ndarray:
    """Vertical rail deflection [m] under every axle, (n_t, 2 rails, n_axles)."""
    x = result.contact_x.reshape(result.contact_x.shape[0], -1)
    out = np.zeros((x.shape[0], 2, x.shape[1]))
    for r, rail in enumerate((problem.track.left, problem.track.right)):
        uz = np.stack([result.bridge_point(f"{rail.name}_{k}_uz")[0]
                       for k in range(rail.n_nodes)], axis=1)
        ry = np.stack([result.bridge_point(f"{rail.name}_{k}_ry")[0]
                       for k in range(rail.n_nodes)], axis=1)
        u = np.zeros((x.shape[0], rail.n_dof))
        u[:, 6 * rail.nodes + 2] = uz
        u[:, 6 * rail.nodes + 4] = ry
        for t in range(x.shape[0]):
            out[t, r] = rail.rows(x[t]).vertical @ u[t]
    return out


def run(problem: VBIProblem, **options) -> tuple[np.ndarray, float]:
    """Rail deflection under the axles and the integration wall time per step [s]."""
    result = vbi.solve(problem, "condensed", **options)
    per_step = result.diagnostics.wall_time.get("integration", float("nan")) / problem.n_steps
    return rail_deflection(result, problem), per_step


def fe_reference(problem: VBIProblem, cache: Path) -> tuple[np.ndarray, float]:
    """(c), stored in ``cache`` keyed by the problem's scenario text and time axis."""
    key = hashlib.sha256((problem.scenario_text + repr((problem.dt, problem.n_steps,
                                                        problem.speed))).encode()).hexdigest()
    if cache.is_file():
        with np.load(cache) as data:
            if str(data["key"]) == key:
                return data["deflection"], float(data["per_step"])
    deflection, per_step = run(problem, bridge_model="fe")
    cache.parent.mkdir(parents=True, exist_ok=True)
    np.savez(cache, key=key, deflection=deflection, per_step=per_step)
    return deflection, per_step


def compare(vectors: list[int], cutoff_hz: float, cache: Path,
            plain_cutoffs: tuple[float, ...] = ()) -> list[dict]:
    """Rows of the table: basis, size, error against FE, wall time per step (FE, the
    plain basis, each number of vectors, then the plain bases of ``plain_cutoffs``)."""
    plain = moving_force_problem(cutoff_hz, 0)
    t0 = time.perf_counter()
    fe, fe_step = fe_reference(plain, cache)
    print(f"  FE reference: {time.perf_counter() - t0:.1f} s", flush=True)
    peak = float(np.abs(fe).max())
    rows = [dict(basis="FE", size=plain.fe_model.free_dofs.size, error=0.0, per_step=fe_step)]
    bases = [(cutoff_hz, n) for n in [0, *vectors]] + [(fc, 0) for fc in plain_cutoffs]
    for fc, n in bases:
        problem = plain if (fc, n) == (cutoff_hz, 0) else moving_force_problem(fc, n)
        deflection, per_step = run(problem)
        rows.append(dict(basis=f"{fc:g} Hz" + (f" + {n} SC" if n else ""),
                         size=problem.bridge.n_modes,
                         error=float(np.abs(deflection - fe).max()) / peak, per_step=per_step,
                         rule=problem.bridge.truncation.rule))
        print(f"  {rows[-1]['basis']}: {rows[-1]['size']} coordinates, error "
              f"{rows[-1]['error']:.3%}", flush=True)
    print(f"peak FE rail deflection under the axles: {1e3 * peak:.3f} mm")
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vectors", type=int, nargs="+", default=[32, 64, 128])
    parser.add_argument("--cutoff", type=float, default=25.0)
    parser.add_argument("--plain-cutoffs", type=float, nargs="*", default=[],
                        help="also the plain bases of these cutoffs [Hz], for comparison")
    parser.add_argument("--fe-cache", type=Path,
                        default=Path("/tmp") / f"vbi-static-correction-fe-{os.getuid()}.npz")
    args = parser.parse_args()
    rows = compare(sorted(args.vectors), args.cutoff, args.fe_cache,
                   tuple(sorted(args.plain_cutoffs)))
    print(f"\nten vehicles as moving axle forces, 300 km/h, condensed solver "
          f"(load {os.getloadavg()[0]:.2f})")
    print(f"{'basis':>16} {'size':>6} {'max|err|/max|FE|':>17} {'ms/step':>8}")
    for r in rows:
        print(f"{r['basis']:>16} {r['size']:>6} {r['error']:>17.3%} {1e3 * r['per_step']:>8.2f}")
    for r in rows[1:]:
        print(f"{r['basis']}: {r['rule']}")


if __name__ == "__main__":
    main()
