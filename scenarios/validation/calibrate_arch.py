"""Calibration of the arch bridge defaults to the paper's first three vertical modes.

The paper (section 3) reports 2.04, 3.00 and 4.03 Hz for the first three vertical modes
and, in its Fig. 3, about 3 mm midspan deflection under ten vehicles at 300 km/h. Only
span, width and member types are published. The calibration recorded in
``bridge_fem/data/arch_default.toml`` has two steps, both reproduced here:

1. **Ratios** (physical bridge, equivalent-model factors 1.0): bounded least squares
   over plausible member sizes and layout on the *spread* of log(f_i / f_target,i) about
   its mean, i.e. on the frequency ratios, with a penalty that keeps the midspan lifting
   (> 0.05 mm) under one vehicle on the first quarter span (the paper's Fig. 3 observation).
   ``--spacing`` sets the hanger / crossbeam / truss-panel spacing, a discrete choice
   (140 m / spacing must be an integer): 5 m leaves the ratios ±2.9 % off, 7 m ±1.8 %,
   10 m ±1.1 % (the default).
2. **Level**: one stiffness factor s = exp(2 mean log(f_target / f)) on every elastic
   modulus. No plausible member set reaches the level with a realistic mass (see the
   data file): the script also prints the bare-steel bound, the fitted members with a
   massless deck and no track or parapet mass; a uniform factor keeps mode shapes and
   frequency ratios and scales static deflections by 1/s, which lands the ten-vehicle
   static deflection near the paper's ~3 mm (printed).

    python scenarios/validation/calibrate_arch.py [--spacing 10] [--maxiter 25]

Measured (6 iterations, each with a 10-point finite-difference
Jacobian): started from the 10 m layout with the earlier members (1.391 / 2.013 / 2.750
Hz, ratios 1 : 1.447 : 1.977) the optimiser reached the packaged values (they are its
result, rounded): physical bridge 1.431 / 2.103 / 2.823
Hz, ratios 1 : 1.470 : 1.973, quarter-span uplift +0.17 mm; bare-steel bound 1.84 / 3.17 /
4.04 Hz; stiffness_factor 2.035 -> 2.041 / 3.000 / 4.027 Hz, ten-vehicle static midspan
-2.75 mm, uplift +0.082 mm.
"""
from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np
from scipy.optimize import least_squares

from bridge_fem.arch import arch_modal_analysis, build_arch_bridge, load_arch_parameters
from bridge_fem.statics import solve_static
from bridge_fem.track import rail_lines
from vbi_exudyn.vehicles import GRAVITY
from vbi_exudyn.vehicles.trains import paper_train

TARGET_HZ = np.array([2.04, 3.00, 4.03])
MIN_UPLIFT = 0.05e-3  # [m] midspan lift under one vehicle on the first quarter span


def _plate(member, attr):
    return (lambda p: getattr(getattr(p, member), attr),
            lambda p, v: replace(p, **{member: replace(getattr(p, member), **{attr: v})}))


def _thickness(member):
    """Both plate thicknesses of a member scaled together (web/flange ratio kept)."""
    def put(p, v):
        sec = getattr(p, member)
        return replace(p, **{member: replace(sec, t_flange=v, t_web=v * sec.t_web / sec.t_flange)})
    return (lambda p: getattr(p, member).t_flange), put


def _field(name):
    return (lambda p: getattr(p, name)), (lambda p, v: replace(p, **{name: v}))


#: tuned parameters: name, getter, setter, plausible bounds (steel members of a 140 m
#: railway tied arch: plates 20-80 mm, rib depth span/14-span/28, rise span/4.5-span/6)
TUNED = (
    ("rib.t_flange", *_thickness("rib"), (0.024, 0.08)),
    ("rib_upper.t_flange", *_thickness("rib_upper"), (0.02, 0.07)),
    ("rib_depth", *_field("rib_depth"), (5.0, 10.0)),
    ("rib_depth_springing", *_field("rib_depth_springing"), (4.0, 10.0)),
    ("rib_diagonal_area", *_field("rib_diagonal_area"), (0.01, 0.08)),
    ("rib_vertical_area", *_field("rib_vertical_area"), (0.01, 0.06)),
    ("girder.height", *_plate("girder", "height"), (1.6, 3.0)),
    ("suspender_area", *_field("suspender_area"), (0.006, 0.03)),
    ("rise", *_field("rise"), (23.0, 31.0)),
    ("deck_thickness", *_field("deck_thickness"), (0.2, 0.35)),
)


def _train_load(bridge, x_front, n_vehicles):
    model = bridge.model
    train = paper_train(n_vehicles)
    wheel = train.static_axle_loads(GRAVITY).ravel() / 2.0
    load = np.zeros(model.n_dof)
    for rail in rail_lines(model, [(y, 0.0) for y in bridge.rail_y[0]],
                           nodes=bridge.deck_nodes.ravel()):
        load -= rail.rows(train.axle_x(x_front).ravel()).vertical.T @ wheel
    return load


def evaluate(params):
    """First three vertical frequencies [Hz], quarter-span uplift and ten-vehicle
    static midspan deflection [m] of one parameter set."""
    bridge = build_arch_bridge(params)
    modal = arch_modal_analysis(bridge, n_modes=16)
    vertical = modal.frequencies_hz[modal.modes_of_class("vertical")][:3]
    midspan = bridge.model.dof(bridge.midspan_node, "uz")
    uplift = solve_static(bridge.model, _train_load(bridge, 17.5 + paper_train(1).length / 2,
                                                    1))[midspan]
    static = solve_static(bridge.model, _train_load(bridge, 70.0 + paper_train(10).length / 2,
                                                    10))[midspan]
    return vertical, uplift, static


def apply(base, z):
    p = base
    for (_, _, setter, (lo, hi)), v in zip(TUNED, np.exp(z)):
        p = setter(p, float(np.clip(v, lo, hi)))
    return p


def residuals(result):
    f, uplift, _ = result
    if f.size < 3:
        return np.ones(4)
    log_error = np.log(f / TARGET_HZ)
    return np.append(log_error - log_error.mean(), 2e4 * max(0.0, MIN_UPLIFT - uplift))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spacing", type=float, default=10.0,
                        help="hanger / crossbeam / truss-panel spacing [m]")
    parser.add_argument("--maxiter", type=int, default=25)
    args = parser.parse_args()
    base = replace(load_arch_parameters().physical(), suspender_spacing=args.spacing)
    lower = np.log([b[0] for *_, b in TUNED])
    upper = np.log([b[1] for *_, b in TUNED])
    z0 = np.clip(np.log([get(base) for _, get, _, _ in TUNED]), lower, upper)
    pool = ProcessPoolExecutor(2)
    cache = {}

    def results(zs):
        keys = [tuple(np.round(z, 12)) for z in zs]
        todo = [k for k in dict.fromkeys(keys) if k not in cache]
        for k, r in zip(todo, pool.map(evaluate, [apply(base, np.array(k)) for k in todo])):
            cache[k] = r
        return [cache[k] for k in keys]

    def fun(z):
        r = results([z])[0]
        print("  " + " ".join(f"{n}={get(apply(base, z)):.4g}" for n, get, _, _ in TUNED)
              + f" -> {np.round(r[0], 3)} uplift {r[1] * 1e3:+.3f} mm", flush=True)
        return residuals(r)

    def jac(z, step=0.03):
        trial = [np.minimum(z + step * e, upper) for e in np.eye(z.size)]
        r0 = residuals(results([z])[0])
        columns = [(residuals(r) - r0) / (t - z)[i] if (t - z)[i] else np.zeros(r0.size)
                   for i, (r, t) in enumerate(zip(results(trial), trial))]
        return np.column_stack(columns)

    t0 = time.perf_counter()
    fit = least_squares(fun, z0, jac=jac, bounds=(lower, upper), max_nfev=args.maxiter,
                        xtol=1e-3)
    print(f"optimiser: {fit.nfev} evaluations, wall time {time.perf_counter() - t0:.0f} s")
    physical = apply(base, fit.x)
    f, uplift, static = evaluate(physical)
    factor = float(np.exp(2.0 * np.mean(np.log(TARGET_HZ / f))))
    f_eq, uplift_eq, static_eq = evaluate(replace(physical, stiffness_factor=factor))
    bare = replace(physical, concrete=replace(physical.concrete, density=0.0),
                   track_mass_per_track=0.0, parapet_mass_per_edge=0.0)
    f_bare = evaluate(bare)[0]
    print("members:", ", ".join(f"{n} = {get(physical):.4g}" for n, get, _, _ in TUNED))
    print(f"physical bridge: {np.round(f, 3)} Hz, ratios {np.round(f / f[0], 3)} "
          f"(paper {np.round(TARGET_HZ / TARGET_HZ[0], 3)}), uplift {uplift * 1e3:+.3f} mm, "
          f"ten-vehicle static {static * 1e3:.2f} mm")
    print(f"bare-steel bound (massless deck, no track or parapets): {np.round(f_bare, 3)} Hz")
    print(f"stiffness_factor = {factor:.3f}: {np.round(f_eq, 3)} Hz "
          f"({np.round(100 * (f_eq / TARGET_HZ - 1), 2)} %), uplift {uplift_eq * 1e3:+.3f} mm, "
          f"ten-vehicle static {static_eq * 1e3:.2f} mm (paper: about 3 mm dynamic)")
    pool.shutdown()


if __name__ == "__main__":
    main()
