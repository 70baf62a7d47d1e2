"""Benchmark: build, assemble and solve 30 modes of a shell + beam deck model.

A 140 m x 16 m shell deck on four eccentric longitudinal girders (rigid end offsets),
transverse crossbeams every 5 m, supported at both ends. Prints the DOF count and the
wall time of each stage.

    python scenarios/benchmarks/assembly.py [--dx 0.8] [--modes 30]
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import scipy.sparse.linalg as spla

from bridge_fem import BeamSection, Material, ShellSection
from bridge_fem.modal import modal_analysis
from bridge_fem.model import FEModel
from bridge_fem.statics import reduce


def build(dx: float) -> FEModel:
    length, width = 140.0, 16.0
    nx, ny = int(round(length / dx)), int(round(width / dx))
    x = np.linspace(0, length, nx + 1)
    y = np.linspace(-width / 2, width / 2, ny + 1)
    X, Y = np.meshgrid(x, y, indexing="ij")
    nodes = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    idx = np.arange(X.size).reshape(X.shape)
    model = FEModel(nodes)
    concrete = Material(E=35e9, nu=0.2, density=2500.0, name="concrete")
    steel = Material(E=210e9, nu=0.3, density=7850.0, name="steel")
    quads = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1).reshape(-1, 4)
    model.add_shells("deck", quads, ShellSection(0.3), concrete)
    girder = BeamSection(area=0.12, Iy=0.35, Iz=0.05, J=0.01, name="girder")
    for k, yk in enumerate((-8.0, -2.5, 2.5, 8.0)):
        j = int(np.argmin(np.abs(y - yk)))
        line = idx[:, j]
        model.add_beams(f"girder_{k}", np.column_stack([line[:-1], line[1:]]), girder, steel,
                        ref_vector=(0, 0, 1), offset_i=(0, 0, -1.2), offset_j=(0, 0, -1.2))
    cross = BeamSection(area=0.05, Iy=0.03, Iz=0.005, J=0.001, name="crossbeam")
    step = max(1, int(round(5.0 / dx)))
    rows = idx[::step]
    model.add_beams("crossbeams", np.column_stack([rows[:, :-1].ravel(), rows[:, 1:].ravel()]),
                    cross, steel, ref_vector=(0, 0, 1), offset_i=(0, 0, -0.6),
                    offset_j=(0, 0, -0.6))
    model.fix(idx[0], ("ux", "uy", "uz"))
    model.fix(idx[-1], ("uy", "uz"))
    return model


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.8, help="mesh size [m]")
    parser.add_argument("--modes", type=int, default=30)
    args = parser.parse_args()

    t0 = time.perf_counter()
    model = build(args.dx)
    t1 = time.perf_counter()
    K, M = model.assemble()
    t2 = time.perf_counter()
    free = model.free_dofs
    K_ff, M_ff = reduce(K, free), reduce(M, free)
    t3 = time.perf_counter()
    spla.splu(K_ff - (-1.0) * M_ff)  # the factorisation inside shift-invert, on its own
    t4 = time.perf_counter()
    modal = modal_analysis(model, n_modes=args.modes)
    t5 = time.perf_counter()
    print(f"DOF: {model.n_dof} ({free.size} free), elements: "
          f"{sum(g.n_elements for g in model.groups)}, nnz(K) = {K.nnz}")
    for stage, dt in [("build model", t1 - t0), ("assemble K, M", t2 - t1),
                      ("apply supports", t3 - t2), ("factorise K - sigma M", t4 - t3),
                      (f"modal analysis ({args.modes} modes, incl. assembly)", t5 - t4)]:
        print(f"{stage:<45} {dt:8.3f} s")
    print(f"first frequencies [Hz]: {np.round(modal.frequencies_hz[:6], 3).tolist()}")


if __name__ == "__main__":
    main()
