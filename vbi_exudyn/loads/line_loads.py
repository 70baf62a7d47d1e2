"""Consistent nodal loads of a distributed load along a line of FE nodes (:class:`LineLoadMap`).

The distributed load along a line of nodes (ordered by increasing x) is interpolated
linearly between the nodal values q_i and distributed on the nodes

* ``distribution="linear"`` (default): F_i = ∫ q N_i ds with the linear hat functions
  N_i along the line (per element of length h: h(2q_a + q_b)/6 and h(q_a + 2q_b)/6);
  no nodal moments. The resultant force AND the resultant moment about any point equal
  those of the piecewise-linear distributed load exactly (Σ N_i = 1, Σ N_i r_i = r).
  This suits the shell deck of the arch model, whose node lines are not beams.
* ``distribution="hermite"``: the beam-consistent load of a 2-node Euler–Bernoulli
  element for the load component perpendicular to the element axis e (forces
  h(7q_a + 3q_b)/20, h(3q_a + 7q_b)/20, end moments h²(3q_a + 2q_b)/60 (e × d) and
  −h²(2q_a + 3q_b)/60 (e × d), d the load direction) and the linear rule for the axial
  component: the work-equivalent load of a girder line of beam elements. Its resultant
  force and moment are also exact.

The distributed torque m_x is always spread with the linear rule onto the rx DOFs. Loads
on supported DOFs are kept in the vector (they go into the reactions; Φ is zero there).

"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from bridge_fem.model import FEModel
from vbi_exudyn._util.arrays import frozen_array
from vbi_exudyn.errors import InputError

__all__ = ["LineLoadMap", "line_load_map"]


@dataclass(frozen=True, eq=False)
class LineLoadMap:
    """Linear map from nodal values of distributed loads on a node line to nodal loads.

    ``F[dofs] = lateral @ q_y + vertical @ q_z + torsion @ m_x`` with q_y, q_z [N/m] and
    m_x [N m/m] the distributed loads at the line's nodes (linear in between).

    Attributes
    ----------
    nodes : (n,) int array
        FE nodes of the line, x strictly increasing.
    positions : (n, 3) array
        Their coordinates [m].
    dofs : (k,) int array
        Global DOFs that receive load.
    lateral, vertical, torsion : (k, n) arrays
        [m] for forces, [m²] for the hermite end moments.
    distribution : {"linear", "hermite"}
    n_dof : int
        Size of the model's DOF vector.
    """

    nodes: np.ndarray
    positions: np.ndarray
    dofs: np.ndarray
    lateral: np.ndarray
    vertical: np.ndarray
    torsion: np.ndarray
    distribution: str
    n_dof: int

    @property
    def x(self) -> np.ndarray:
        """Node positions along X [m]."""
        return self.positions[:, 0]

    @property
    def length(self) -> float:
        """Length of the line (sum of the element lengths) [m]."""
        return float(np.linalg.norm(np.diff(self.positions, axis=0), axis=1).sum())

    def loads(self, q_y: ArrayLike = 0.0, q_z: ArrayLike = 0.0,
              m_x: ArrayLike = 0.0) -> np.ndarray:
        """Nodal loads on :attr:`dofs` [N, N m] from nodal values (broadcast to (n,))."""
        n = self.nodes.size
        q_y, q_z, m_x = (np.broadcast_to(np.asarray(v, dtype=float), (n,))
                         for v in (q_y, q_z, m_x))
        return self.lateral @ q_y + self.vertical @ q_z + self.torsion @ m_x

    def vector(self, q_y: ArrayLike = 0.0, q_z: ArrayLike = 0.0,
               m_x: ArrayLike = 0.0) -> np.ndarray:
        """The full nodal load vector (n_dof,) [N, N m] in global DOF numbering."""
        out = np.zeros(self.n_dof)
        np.add.at(out, self.dofs, self.loads(q_y, q_z, m_x))
        return out


def _line_nodes(model: FEModel, nodes: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    nodes = np.asarray(nodes)
    if nodes.ndim != 1 or nodes.size < 2 or not np.issubdtype(nodes.dtype, np.integer):
        raise InputError("nodes: give a 1-D integer array of at least two node indices")
    if nodes.min() < 0 or nodes.max() >= model.n_nodes:
        raise InputError(f"nodes: indices must lie in 0..{model.n_nodes - 1}")
    xyz = np.asarray(model.nodes, dtype=float)[nodes]
    if not np.all(np.diff(xyz[:, 0]) > 0):
        raise InputError("nodes: must be ordered along the line with x strictly increasing "
                         "(spacing > 0)")
    return nodes.astype(np.int64), xyz


def line_load_map(model: FEModel, nodes: ArrayLike,
                  distribution: str = "linear") -> LineLoadMap:
    """Consistent nodal-load map of a node line (rules in the module docstring).

    Parameters
    ----------
    model : bridge_fem.model.FEModel
    nodes : (n,) int array
        Node indices along the line, x strictly increasing (e.g. ``ArchBridge.deck_line(0.0)``).
    distribution : {"linear", "hermite"}

    Returns
    -------
    LineLoadMap
    """
    if distribution not in ("linear", "hermite"):
        raise InputError(f"distribution: must be 'linear' or 'hermite', got {distribution!r}")
    nodes, xyz = _line_nodes(model, nodes)
    n = nodes.size
    seg = np.diff(xyz, axis=0)
    h = np.linalg.norm(seg, axis=1)
    e = seg / h[:, None]
    a, b = np.arange(n - 1), np.arange(1, n)
    maps: dict[str, np.ndarray] = {}
    for key, d in (("lateral", np.array([0.0, 1.0, 0.0])), ("vertical", np.array([0.0, 0.0, 1.0])),
                   ("torsion", None)):
        m = np.zeros((n, 6, n))  # node, local DOF, nodal value index
        lin_aa, lin_ab = h / 3.0, h / 6.0
        if d is None:  # distributed moment about X → rx, linear rule
            for (i, j, c) in ((a, a, lin_aa), (a, b, lin_ab), (b, a, lin_ab), (b, b, lin_aa)):
                np.add.at(m, (i, 3, j), c)  # type: ignore[arg-type]
        else:
            axial = (e @ d)[:, None] * e  # (n_el, 3)
            perp = d[None, :] - axial
            if distribution == "linear":
                perp_w = (lin_aa, lin_ab, lin_ab, lin_aa)
            else:
                perp_w = (7 * h / 20, 3 * h / 20, 3 * h / 20, 7 * h / 20)
            lin_w = (lin_aa, lin_ab, lin_ab, lin_aa)
            for (i, j), cp, cl in zip(((a, a), (a, b), (b, a), (b, b)), perp_w, lin_w):
                for comp in range(3):
                    np.add.at(m, (i, comp, j),  # type: ignore[arg-type]
                              cp * perp[:, comp] + cl * axial[:, comp])
            if distribution == "hermite":
                exd = np.cross(e, d)  # (n_el, 3)
                hh = h * h / 60.0
                for (i, j), c in (((a, a), 3 * hh), ((a, b), 2 * hh), ((b, a), -2 * hh),
                                  ((b, b), -3 * hh)):
                    for comp in range(3):
                        np.add.at(m, (i, 3 + comp, j),  # type: ignore[arg-type]
                                  c * exd[:, comp])
        maps[key] = m.reshape(6 * n, n)
    dofs_all = (6 * nodes[:, None] + np.arange(6)[None, :]).ravel()
    used = np.flatnonzero(np.any(np.stack([np.abs(v).sum(axis=1) for v in maps.values()]) > 0,
                                 axis=0))
    return LineLoadMap(nodes=nodes, positions=frozen_array(xyz), dofs=dofs_all[used],
                       lateral=frozen_array(maps["lateral"][used]),
                       vertical=frozen_array(maps["vertical"][used]),
                       torsion=frozen_array(maps["torsion"][used]), distribution=distribution,
                       n_dof=int(model.n_dof))
