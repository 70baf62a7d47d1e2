"""Example models for the OpenSees cross-check, and the paper's arch bridge.

Each exercises a part of the translation in :mod:`bridge_fem.validation.opensees`:
:func:`example_space_frame` (Timoshenko beams, rotated sections, rigid end offsets, point
masses with rotary inertia), :func:`example_deck` (shells on eccentric girders),
:func:`example_truss_arch` (trusses and beams, offsets, no slab) and the arch bridge.
:func:`example` returns one by name (:data:`EXAMPLES`) with the keyword arguments of
:func:`bridge_fem.modal.modal_analysis` it needs.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from bridge_fem import BeamSection, Material, ShellSection, TrussSection
from bridge_fem.arch import build_arch_bridge
from bridge_fem.errors import FEModelError
from bridge_fem.model import FEModel

__all__ = ["EXAMPLES", "example", "example_space_frame", "example_deck",
           "example_truss_arch", "arch_bridge"]

def _line(a: float, b: float, n: int) -> np.ndarray:
    return np.linspace(a, b, n + 1)


def example_space_frame() -> FEModel:
    """A two-storey space frame on a skewed (non-rectangular) plan.

    Columns (Timoshenko, rotated sections), floor beams hanging below the floor nodes on
    rigid end offsets (vertical eccentricity plus a horizontal one at the column faces),
    an inclined brace with a skewed ref vector, point masses with rotary inertia, base
    fixed. Members are split into 4 elements.
    """
    steel = Material(E=210e9, nu=0.3, density=7850.0, name="steel")
    plan = np.array([[0.0, 0.0], [6.0, 0.4], [6.8, 5.0], [-0.5, 4.2]])
    levels = [0.0, 3.5, 6.8]
    nodes: list[tuple[float, float, float]] = []
    index: dict[tuple[int, int], int] = {}
    for lv, z in enumerate(levels):
        for c, (x, y) in enumerate(plan):
            index[(lv, c)] = len(nodes)
            nodes.append((x, y, z))
    groups: dict[str, list[tuple[int, int]]] = {}

    def member(a: int, b: int, kind: str, n: int = 4) -> None:
        pa, pb = np.array(nodes[a]), np.array(nodes[b])
        ids = [a]
        for s in range(1, n):
            ids.append(len(nodes))
            nodes.append(tuple(pa + (pb - pa) * s / n))
        ids.append(b)
        groups.setdefault(kind, []).extend(zip(ids[:-1], ids[1:]))

    for lv in range(2):
        for c in range(4):
            member(index[(lv, c)], index[(lv + 1, c)], "columns")
    for lv in (1, 2):
        for c in range(4):
            member(index[(lv, c)], index[(lv, (c + 1) % 4)], "beams")
    member(index[(0, 0)], index[(1, 2)], "brace", n=5)
    model = FEModel(np.array(nodes))
    xyz = model.nodes
    col = np.array(groups["columns"])
    model.add_beams("columns", col,
                    BeamSection(area=1.2e-2, Iy=2.1e-4, Iz=0.8e-4, J=1.5e-6, shear_area_y=4e-3,
                                shear_area_z=6e-3, name="column"), steel,
                    ref_vector=(np.cos(0.3), np.sin(0.3), 0.0))
    beams = np.array(groups["beams"])
    d = xyz[beams[:, 1]] - xyz[beams[:, 0]]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    corner = set(index.values())
    face = 0.15  # column half-width: beams start at the column faces
    off_i = np.tile([0.0, 0.0, -0.25], (len(beams), 1))
    off_j = off_i.copy()
    first = np.array([b[0] in corner for b in beams])
    last = np.array([b[1] in corner for b in beams])
    off_i[first] += face * d[first]
    off_j[last] -= face * d[last]
    model.add_beams("beams", beams,
                    BeamSection(area=8e-3, Iy=1.6e-4, Iz=0.2e-4, J=4e-7, name="beam"), steel,
                    ref_vector=(0.0, 0.0, 1.0), offset_i=off_i, offset_j=off_j)
    model.add_beams("brace", np.array(groups["brace"]),
                    BeamSection(area=3e-3, Iy=1.2e-5, Iz=0.9e-5, J=2e-5, name="brace"), steel,
                    ref_vector=(0.3, -1.0, 0.4), rotary_inertia=False)
    top = [index[(2, c)] for c in range(4)]
    mid = [index[(1, c)] for c in range(4)]
    model.add_point_masses(mid, [2500.0, 1800.0, 2100.0, 2900.0],
                           rotary_inertia=(300.0, 250.0, 400.0))
    model.add_point_masses(top, 1500.0, rotary_inertia=(150.0, 120.0, 200.0))
    model.fix([index[(0, c)] for c in range(4)], "fixed")
    return model


def example_deck(length: float = 40.0, width: float = 8.0) -> FEModel:
    """A concrete shell deck on eccentric steel girders and crossbeams (coarse).

    Like ``scenarios/benchmarks/assembly.py``'s deck, 40 m x 8 m: shells 2 m x 1.33 m
    (rectangular, graded in x near the ends), three Euler–Bernoulli girders 0.9 m below
    the slab (rigid end offsets), crossbeams every 4 m 0.5 m below, ballast point masses,
    pinned at one end and on rollers at the other, the lateral restraint of the middle
    girder only.
    """
    x = np.concatenate([[0.0, 1.0], np.arange(2.0, length - 1.0, 2.0), [length - 1.0, length]])
    y = np.linspace(-width / 2, width / 2, 7)
    X, Y = np.meshgrid(x, y, indexing="ij")
    idx = np.arange(X.size).reshape(X.shape)
    model = FEModel(np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)]))
    concrete = Material(E=34e9, nu=0.2, density=2500.0, name="concrete")
    steel = Material(E=210e9, nu=0.3, density=7850.0, name="steel")
    quads = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1).reshape(-1, 4)
    model.add_shells("deck", quads, ShellSection(0.25), concrete)
    girder = BeamSection(area=0.06, Iy=0.045, Iz=0.004, J=2e-4, name="girder")
    for k, j in enumerate((0, 3, 6)):
        line = idx[:, j]
        model.add_beams(f"girder_{k}", np.column_stack([line[:-1], line[1:]]), girder, steel,
                        ref_vector=(0, 0, 1), offset_i=(0, 0, -0.9), offset_j=(0, 0, -0.9),
                        rotary_inertia=False)
    rows = idx[np.flatnonzero(np.isclose(np.mod(x, 4.0), 0.0))]
    model.add_beams("crossbeams", np.column_stack([rows[:, :-1].ravel(), rows[:, 1:].ravel()]),
                    BeamSection(area=0.02, Iy=0.006, Iz=0.0004, J=2e-5, name="cross"), steel,
                    ref_vector=(0, 0, 1), offset_i=(0, 0, -0.5), offset_j=(0, 0, -0.5))
    model.add_point_masses(idx[:, 2].ravel(), 1200.0)
    model.add_point_masses(idx[:, 4].ravel(), 900.0)
    model.fix(idx[0, [0, 3, 6]], ("uz",))
    model.fix(idx[0, 3], ("ux", "uy"))
    model.fix(idx[-1, [0, 3, 6]], ("uz",))
    model.fix(idx[-1, 3], ("uy",))
    return model


def example_truss_arch(span: float = 60.0, rise: float = 12.0, width: float = 8.0,
                       panels: int = 10) -> FEModel:
    """A tied arch of beams and trusses without a slab.

    Two parabolic ribs (Timoshenko box beams, 2 elements per panel), tie girders and
    crossbeams (the tie on rigid offsets below the deck nodes), vertical truss hangers,
    struts between the ribs, an off-centre track mass (so that the two planes are not
    mirror images), bearings as in the arch bridge.
    """
    steel = Material(E=210e9, nu=0.3, density=7850.0, name="steel")
    sub = 2
    x = np.linspace(0.0, span, panels * sub + 1)
    z = 4.0 * rise * x * (span - x) / span ** 2
    nodes: list[tuple[float, float, float]] = []
    deck = np.zeros((2, x.size), dtype=np.int64)
    rib = np.zeros((2, x.size), dtype=np.int64)
    for s, y in enumerate((-width / 2, width / 2)):
        for k, xk in enumerate(x):
            deck[s, k] = len(nodes)
            nodes.append((xk, y, 0.0))
        for k, xk in enumerate(x):
            if k in (0, x.size - 1):
                rib[s, k] = deck[s, k]
            else:
                rib[s, k] = len(nodes)
                nodes.append((xk, y, z[k]))
    model = FEModel(np.array(nodes))
    def along(line: np.ndarray) -> np.ndarray:
        return np.column_stack([line[:-1], line[1:]])

    tie = BeamSection(area=0.05, Iy=0.02, Iz=0.01, J=0.015, shear_area_y=0.02,
                      shear_area_z=0.025, name="tie")
    model.add_beams("ties", np.concatenate([along(deck[s]) for s in range(2)]), tie, steel,
                    ref_vector=(0, 0, 1), offset_i=(0, 0, -0.6), offset_j=(0, 0, -0.6))
    ribsec = BeamSection(area=0.04, Iy=0.012, Iz=0.009, J=0.012, shear_area_y=0.018,
                         shear_area_z=0.02, name="rib")
    conn = np.concatenate([along(rib[s]) for s in range(2)])
    off_i = np.zeros((conn.shape[0], 3))
    off_j = np.zeros((conn.shape[0], 3))
    n_el = x.size - 1
    for s in range(2):
        off_i[s * n_el] = (0, 0, -0.6)
        off_j[s * n_el + n_el - 1] = (0, 0, -0.6)
    model.add_beams("ribs", conn, ribsec, steel, ref_vector=(0, 1, 0), offset_i=off_i,
                    offset_j=off_j)
    stations = np.arange(sub, x.size - 1, sub)
    model.add_beams("crossbeams", np.column_stack([deck[0, ::sub], deck[1, ::sub]]),
                    BeamSection(area=0.015, Iy=0.003, Iz=2e-4, J=1e-5, name="cross"), steel,
                    ref_vector=(0, 0, 1), offset_i=(0, 0, -0.4), offset_j=(0, 0, -0.4))
    model.add_trusses("hangers", np.concatenate([np.column_stack([rib[s, stations],
                                                                  deck[s, stations]])
                                                 for s in range(2)]),
                      TrussSection(3e-3), steel)
    braced = stations[z[stations] > 0.6 * rise]
    model.add_beams("struts", np.column_stack([rib[0, braced], rib[1, braced]]),
                    BeamSection(area=0.01, Iy=6e-4, Iz=6e-4, J=9e-4, shear_area_y=4e-3,
                                shear_area_z=4e-3, name="strut"), steel, ref_vector=(0, 0, 1))
    model.add_point_masses(deck[0], 3000.0)
    model.add_point_masses(deck[1], 1500.0)
    model.fix(deck[0, 0], ("ux", "uy", "uz"))
    model.fix(deck[1, 0], ("ux", "uz"))
    model.fix(deck[0, -1], ("uy", "uz"))
    model.fix(deck[1, -1], ("uz",))
    return model


def arch_bridge() -> tuple[FEModel, dict[str, Any]]:
    """The paper's arch bridge at its default mesh: (FEModel, modal_analysis kwargs)."""
    bridge = build_arch_bridge()
    return bridge.model, {"deck_nodes": bridge.deck_nodes.ravel(),
                          "half_width": 0.5 * bridge.params.width}


def _example(name: str) -> tuple[FEModel, dict[str, Any]]:
    if name == "arch":
        return arch_bridge()
    builders = {"frame": example_space_frame, "deck": example_deck,
                "truss-arch": example_truss_arch}
    return builders[name](), {}


#: Names of the example models (see :func:`example`), for the test and the script.
EXAMPLES = ("frame", "deck", "truss-arch", "arch")


def example(name: str) -> tuple[FEModel, dict[str, Any]]:
    """(FEModel, modal_analysis kwargs) of an example model: one of :data:`EXAMPLES`."""
    if name not in EXAMPLES:
        raise FEModelError(f"unknown example {name!r}; choose from {EXAMPLES}")
    return _example(name)
