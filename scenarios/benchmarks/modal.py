"""Benchmark: modal analysis of the arch bridge at its default mesh, ours against OpenSees.

Times, on the paper's arch bridge (``bridge_fem.arch.build_arch_bridge()``):

* our assembly of K and M (``FEModel.assemble``),
* our modal analysis for 30 / 100 / 200 modes (``arch_modal_analysis``: assembly, supports,
  shift-invert Lanczos, normalisation, effective masses, classes — everything),
* openseespy's ``eigen`` for 30 modes on the same model (built by
  :func:`bridge_fem.validation.opensees.opensees_modes`: rigid links for the offsets,
  which the cross-check shows reproduce our frequencies; default solver '-genBandArpack'
  with a bandwidth-reducing node order and the ``Plain`` numberer),

and prints the ratio (our assembly + 30 modes) / (OpenSees eigen, 30 modes); the target
is at most 0.25. Our number is the whole ``arch_modal_analysis`` call (it assembles
itself), OpenSees' is the ``eigen`` call alone (model building not counted).

    python scenarios/benchmarks/modal.py [--repeat 1] [--variants]

``--variants`` also times OpenSees with its own RCM numberer (a wider band than the
bandwidth-reducing node order) and with ``-jntOffset`` offsets (faster, but a different
model: the beam mass is not at the offset centroid and ElasticTimoshenkoBeam ignores the
offsets; see :mod:`bridge_fem.validation.opensees`), and prints each ratio.
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

from bridge_fem.arch import arch_modal_analysis, build_arch_bridge
from bridge_fem.validation.opensees import import_openseespy, opensees_modes


def _best(fn, repeat: int):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1,
                        help="repeat each timing and keep the fastest (default 1)")
    parser.add_argument("--variants", action="store_true",
                        help="also time OpenSees' RCM numberer and -jntOffset offsets")
    args = parser.parse_args()

    t0 = time.perf_counter()
    bridge = build_arch_bridge()
    t_build = time.perf_counter() - t0
    model = bridge.model
    print(f"arch bridge: {model.n_dof} DOF ({model.free_dofs.size} free), "
          f"{sum(g.n_elements for g in model.groups)} elements; load average "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"{'build model (ours)':<50} {t_build:8.3f} s")
    t_asm, _ = _best(model.assemble, max(args.repeat, 3))
    print(f"{'assemble K, M (ours)':<50} {t_asm:8.3f} s")
    ours = {}
    for n in (30, 100, 200):
        dt, modal = _best(lambda n=n: arch_modal_analysis(bridge, n_modes=n), args.repeat)
        ours[n] = (dt, modal)
        print(f"{f'modal analysis, {n} modes (ours, incl. assembly)':<50} {dt:8.3f} s   "
              f"highest {modal.frequencies_hz[-1]:7.3f} Hz")

    try:
        import_openseespy()
    except ImportError as exc:
        print(f"OpenSees not timed: {exc}")
        return
    runs = [("rigidLink", "Plain")]
    if args.variants:
        runs += [("rigidLink", "RCM"), ("jntOffset", "Plain")]
    results = {}
    for offsets, numberer in runs:
        best = None
        for _ in range(args.repeat):
            theirs = opensees_modes(model, 30, offsets=offsets, numberer=numberer)
            if best is None or theirs.eigen_seconds < best.eigen_seconds:
                best = theirs
        results[(offsets, numberer)] = best
        label = f"OpenSees eigen, 30 modes ({offsets}, {numberer})"
        print(f"{label:<50} {best.eigen_seconds:8.3f} s   (model build "
              f"{best.build_seconds:.2f} s; f1 = {best.frequencies_hz[0]:.4f} Hz)")

    main_run = results[("rigidLink", "Plain")]
    f_ours = ours[30][1].frequencies_hz
    print(f"first 5 frequencies [Hz]: ours {np.round(f_ours[:5], 4).tolist()}, "
          f"OpenSees {np.round(main_run.frequencies_hz[:5], 4).tolist()}")
    ratio = ours[30][0] / main_run.eigen_seconds
    verdict = "meets" if ratio <= 0.25 else "MISSES"
    print(f"ratio (ours: assembly + 30 modes) / (OpenSees eigen, 30 modes) = {ratio:.3f} "
          f"-> {verdict} the target 0.25")
    for key, res in results.items():
        if key != ("rigidLink", "Plain"):
            print(f"  ratio against OpenSees {key[0]}/{key[1]}: "
                  f"{ours[30][0] / res.eigen_seconds:.3f}; OpenSees {key[0]}/{key[1]} eigen "
                  f"is {res.eigen_seconds / main_run.eigen_seconds:.2f} x rigidLink/Plain")


if __name__ == "__main__":
    main()
