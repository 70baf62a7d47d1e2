"""`FEModel`: nodes, element groups, point masses, supports and DOF numbering.

The model is a small builder: nodes and groups are added with ``add_*`` methods, each of
which validates its input at once (missing nodes, zero-length elements, non-positive
properties) and raises :class:`~bridge_fem.errors.FEModelError` with a one-line message.
Matrices are assembled on demand: :meth:`FEModel.assemble` returns the stiffness and mass
matrices (all DOFs, supports not applied).

DOFs: 6 per node, ``dof = 6 * node + local`` with local order (ux, uy, uz, rx, ry, rz).
Supports remove DOFs; :attr:`FEModel.free_dofs` lists the remaining ones.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

from bridge_fem.assembly import DOF_PER_NODE, assemble, element_dofs
from bridge_fem.elements.beam import beam_matrices
from bridge_fem.elements.shell import shell_matrices
from bridge_fem.elements.truss import truss_matrices
from bridge_fem.errors import FEModelError
from bridge_fem.sections import BeamSection, Material, ShellSection, TrussSection

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")
_SUPPORT_PRESETS = {
    "fixed": DOF_NAMES,
    "pinned": ("ux", "uy", "uz"),
}


def dof_local_indices(dofs: str | Sequence[str]) -> tuple[int, ...]:
    """Local DOF indices (0..5) from a preset name ('fixed', 'pinned') or DOF names."""
    if isinstance(dofs, str):
        if dofs in _SUPPORT_PRESETS:
            dofs = _SUPPORT_PRESETS[dofs]
        else:
            dofs = (dofs,)
    out = []
    for name in dofs:
        if name not in DOF_NAMES:
            raise FEModelError(
                f"unknown DOF {name!r}: use 'fixed', 'pinned' or names from {DOF_NAMES}")
        out.append(DOF_NAMES.index(name))
    return tuple(sorted(set(out)))


@dataclass(frozen=True)
class ElementGroup:
    """One group of elements of the same kind, section and material.

    Attributes
    ----------
    name : str
        Group label (used in messages and as VTK cell data).
    kind : {'beam', 'truss', 'shell'}
    connectivity : (n_el, n_nodes) int array
        Node indices.
    material : Material
    section : BeamSection | TrussSection | ShellSection
    ref_vector : (n_el, 3) float array or None
        Beams only: vector in the local x–z plane [-].
    offset_i, offset_j : (n_el, 3) float arrays or None
        Beams only: rigid end offsets from node to beam end, global axes [m].
    rotary_inertia : bool
        Beams only: include the bending rotary inertia ρ I in the mass.
    """

    name: str
    kind: str
    connectivity: np.ndarray
    material: Material
    section: object
    ref_vector: np.ndarray | None = None
    offset_i: np.ndarray | None = None
    offset_j: np.ndarray | None = None
    rotary_inertia: bool = True

    @property
    def n_elements(self) -> int:
        return int(self.connectivity.shape[0])


@dataclass
class FEModel:
    """A 3D finite-element model with 6 DOF per node.

    Parameters
    ----------
    nodes : (n_nodes, 3) array_like
        Node coordinates [m] in global axes (X along the bridge, Y lateral, Z up).
    coincidence_tolerance : float
        Two nodes closer than this [m] are an error (default 1e-6 m).
    """

    nodes: np.ndarray
    coincidence_tolerance: float = 1e-6
    groups: list[ElementGroup] = field(default_factory=list)
    _point_nodes: list[np.ndarray] = field(default_factory=list, repr=False)
    _point_mass: list[np.ndarray] = field(default_factory=list, repr=False)
    _fixed: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 3 or nodes.shape[0] == 0:
            raise FEModelError(f"nodes must have shape (n, 3) with n >= 1, got {nodes.shape}")
        if not np.all(np.isfinite(nodes)):
            bad = int(np.flatnonzero(~np.isfinite(nodes).all(axis=1))[0])
            raise FEModelError(f"node {bad} has a non-finite coordinate")
        pairs = cKDTree(nodes).query_pairs(self.coincidence_tolerance, output_type="ndarray")
        if len(pairs):
            i, j = sorted(pairs[0])
            raise FEModelError(
                f"nodes {i} and {j} coincide (distance < {self.coincidence_tolerance} m); "
                f"{len(pairs)} coincident pair(s) in all")
        self.nodes = nodes
        self._fixed = np.zeros((nodes.shape[0], DOF_PER_NODE), dtype=bool)

    # ------------------------------------------------------------------ sizes
    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def n_dof(self) -> int:
        return DOF_PER_NODE * self.n_nodes

    def dof(self, node: ArrayLike, name: str) -> np.ndarray | int:
        """Global DOF number(s) of ``name`` ('ux', ..., 'rz') at node index(es)."""
        (local,) = dof_local_indices((name,))
        return DOF_PER_NODE * np.asarray(node) + local

    @property
    def support_mask(self) -> np.ndarray:
        """(n_nodes, 6) bool array: True where a DOF is supported (a copy)."""
        return self._fixed.copy()

    def point_masses(self) -> tuple[np.ndarray, np.ndarray]:
        """All point masses: node indices (n,) and values (n, 6) = (m, m, m, Ixx, Iyy, Izz)
        [kg, kg m^2]; a node may appear more than once (values add up)."""
        if not self._point_nodes:
            return np.zeros(0, dtype=np.int64), np.zeros((0, DOF_PER_NODE))
        return np.concatenate(self._point_nodes), np.concatenate(self._point_mass)

    @property
    def fixed_dofs(self) -> np.ndarray:
        """Sorted global numbers of the supported DOFs."""
        return np.flatnonzero(self._fixed.ravel())

    @property
    def free_dofs(self) -> np.ndarray:
        """Sorted global numbers of the unsupported DOFs."""
        return np.flatnonzero(~self._fixed.ravel())

    # ------------------------------------------------------------- building
    def _check_connectivity(self, name: str, connectivity, n_nodes_per_el: int) -> np.ndarray:
        conn = np.asarray(connectivity, dtype=np.int64)
        if conn.ndim == 1 and conn.size == n_nodes_per_el:
            conn = conn[None, :]
        if conn.ndim != 2 or conn.shape[1] != n_nodes_per_el or conn.shape[0] == 0:
            raise FEModelError(
                f"group {name!r}: connectivity must have shape (n_el, {n_nodes_per_el}), "
                f"got {np.shape(connectivity)}")
        bad = np.flatnonzero(((conn < 0) | (conn >= self.n_nodes)).any(axis=1))
        if bad.size:
            e = int(bad[0])
            raise FEModelError(
                f"group {name!r}: element {e} refers to missing node(s) "
                f"{[int(n) for n in conn[e] if n < 0 or n >= self.n_nodes]} "
                f"(model has nodes 0..{self.n_nodes - 1})")
        repeated = np.flatnonzero([len(set(row)) < n_nodes_per_el for row in conn])
        if repeated.size:
            e = int(repeated[0])
            raise FEModelError(f"group {name!r}: element {e} repeats a node: {conn[e].tolist()}")
        if any(g.name == name for g in self.groups):
            raise FEModelError(f"group name {name!r} is used twice")
        return conn

    @staticmethod
    def _per_element_vectors(name: str, key: str, value, n_el: int) -> np.ndarray:
        arr = np.asarray(value, dtype=float)
        if arr.shape == (3,):
            arr = np.broadcast_to(arr, (n_el, 3)).copy()
        if arr.shape != (n_el, 3):
            raise FEModelError(f"group {name!r}: {key} must have shape (3,) or ({n_el}, 3), "
                               f"got {arr.shape}")
        return arr

    def _check_lengths(self, name: str, xyz: np.ndarray) -> None:
        lengths = np.linalg.norm(xyz[:, 1] - xyz[:, 0], axis=1)
        bad = np.flatnonzero(lengths <= self.coincidence_tolerance)
        if bad.size:
            raise FEModelError(f"group {name!r}: element {int(bad[0])} has zero length")

    def add_beams(self, name: str, connectivity: ArrayLike, section: BeamSection,
                  material: Material, ref_vector: ArrayLike, offset_i: ArrayLike | None = None,
                  offset_j: ArrayLike | None = None,
                  rotary_inertia: bool = True) -> ElementGroup:
        """Add a group of 3D beams.

        Parameters
        ----------
        name : str
            Group label.
        connectivity : (n_el, 2) int array_like
            Node pairs (i, j).
        section : BeamSection
        material : Material
        ref_vector : (3,) or (n_el, 3) array_like
            Vector in the beam's local x–z plane (global axes); for a horizontal girder
            ``(0, 0, 1)`` makes Iy the vertical-bending inertia.
        offset_i, offset_j : (3,) or (n_el, 3) array_like, optional
            Rigid end offsets from each node to the beam end [m], e.g. ``(0, 0, -0.9)``
            for a girder whose centroid lies 0.9 m below the deck node.
        rotary_inertia : bool
            Include the bending rotary inertia ρ I in the mass (default True; False for
            the Euler–Bernoulli benchmarks, see :func:`~bridge_fem.elements.beam.beam_matrices`).
        """
        if not isinstance(section, BeamSection):
            raise FEModelError(f"group {name!r}: section must be a BeamSection")
        if not isinstance(material, Material):
            raise FEModelError(f"group {name!r}: material must be a Material")
        conn = self._check_connectivity(name, connectivity, 2)
        n_el = conn.shape[0]
        ref = self._per_element_vectors(name, "ref_vector", ref_vector, n_el)
        off_i = self._per_element_vectors(name, "offset_i", np.zeros(3) if offset_i is None
                                          else offset_i, n_el)
        off_j = self._per_element_vectors(name, "offset_j", np.zeros(3) if offset_j is None
                                          else offset_j, n_el)
        ends = self.nodes[conn] + np.stack([off_i, off_j], axis=1)
        self._check_lengths(name, ends)
        axis = ends[:, 1] - ends[:, 0]
        axis /= np.linalg.norm(axis, axis=1, keepdims=True)
        ref_norm = np.linalg.norm(ref, axis=1)
        sin_angle = (np.linalg.norm(np.cross(ref, axis), axis=1)
                     / np.where(ref_norm > 0, ref_norm, 1))
        bad = np.flatnonzero((ref_norm == 0) | (sin_angle < 1e-6))
        if bad.size:
            raise FEModelError(
                f"group {name!r}: element {int(bad[0])} ref_vector {ref[bad[0]].tolist()} is "
                f"zero or parallel to the beam axis")
        group = ElementGroup(name, "beam", conn, material, section, ref, off_i, off_j,
                             bool(rotary_inertia))
        self.groups.append(group)
        return group

    def add_trusses(self, name: str, connectivity: ArrayLike, section: TrussSection,
                    material: Material) -> ElementGroup:
        """Add a group of axial bars (node pairs), e.g. suspenders."""
        if not isinstance(section, TrussSection):
            raise FEModelError(f"group {name!r}: section must be a TrussSection")
        if not isinstance(material, Material):
            raise FEModelError(f"group {name!r}: material must be a Material")
        conn = self._check_connectivity(name, connectivity, 2)
        self._check_lengths(name, self.nodes[conn])
        group = ElementGroup(name, "truss", conn, material, section)
        self.groups.append(group)
        return group

    def add_shells(self, name: str, connectivity: ArrayLike, section: ShellSection,
                   material: Material) -> ElementGroup:
        """Add a group of 4-node flat shells (counter-clockwise node order seen from +normal)."""
        if not isinstance(section, ShellSection):
            raise FEModelError(f"group {name!r}: section must be a ShellSection")
        if not isinstance(material, Material):
            raise FEModelError(f"group {name!r}: material must be a Material")
        conn = self._check_connectivity(name, connectivity, 4)
        xyz = self.nodes[conn]
        area2 = np.linalg.norm(np.cross(xyz[:, 2] - xyz[:, 0], xyz[:, 3] - xyz[:, 1]), axis=1)
        bad = np.flatnonzero(area2 <= self.coincidence_tolerance ** 2)
        if bad.size:
            raise FEModelError(f"group {name!r}: element {int(bad[0])} has zero area")
        group = ElementGroup(name, "shell", conn, material, section)
        self.groups.append(group)
        return group

    def add_point_masses(self, nodes: ArrayLike, mass: ArrayLike,
                         rotary_inertia: ArrayLike | None = None) -> None:
        """Add lumped (non-structural) masses at nodes.

        Parameters
        ----------
        nodes : int array_like
            Node indices.
        mass : float or array_like
            Translational mass at each node [kg], >= 0.
        rotary_inertia : (3,) or (n, 3) array_like, optional
            Mass moments of inertia about the global X, Y, Z axes through the node [kg m^2].
        """
        nodes = np.atleast_1d(np.asarray(nodes, dtype=np.int64))
        bad = nodes[(nodes < 0) | (nodes >= self.n_nodes)]
        if bad.size:
            raise FEModelError(f"point mass refers to missing node {int(bad[0])}")
        mass = np.broadcast_to(np.asarray(mass, dtype=float), nodes.shape)
        inertia = np.zeros((nodes.size, 3)) if rotary_inertia is None else np.broadcast_to(
            np.asarray(rotary_inertia, dtype=float), (nodes.size, 3))
        values = np.concatenate([np.repeat(mass[:, None], 3, axis=1), inertia], axis=1)
        if not np.all(np.isfinite(values)) or np.any(values < 0):
            raise FEModelError("point masses and rotary inertias must be finite and >= 0")
        self._point_nodes.append(nodes)
        self._point_mass.append(values)

    def fix(self, nodes: ArrayLike, dofs: str | Sequence[str] = "fixed") -> None:
        """Support DOFs at nodes.

        Parameters
        ----------
        nodes : int or int array_like
            Node indices.
        dofs : str or sequence of str
            'fixed' (all 6), 'pinned' (ux, uy, uz) or DOF names, e.g. ('uy', 'uz', 'rx').
        """
        nodes = np.atleast_1d(np.asarray(nodes, dtype=np.int64))
        bad = nodes[(nodes < 0) | (nodes >= self.n_nodes)]
        if bad.size:
            raise FEModelError(f"support refers to missing node {int(bad[0])}")
        local = np.array(dof_local_indices(dofs), dtype=np.int64)
        self._fixed[np.ix_(nodes, local)] = True

    # ------------------------------------------------------------ assembly
    def _element_matrices(self, group: ElementGroup,
                          lumped: bool) -> tuple[np.ndarray, np.ndarray]:
        xyz = self.nodes[group.connectivity]
        mat = group.material
        sec: Any = group.section  # the section class matching group.kind
        if group.kind == "beam":
            assert group.ref_vector is not None  # add_beams always sets it
            return beam_matrices(
                xyz, group.ref_vector, mat.E, mat.G, mat.density, sec.area, sec.Iy, sec.Iz,
                sec.J, shear_area_y=sec.shear_area_y, shear_area_z=sec.shear_area_z,
                offset_i=group.offset_i, offset_j=group.offset_j, lumped=lumped,
                rotary_inertia=group.rotary_inertia)
        if group.kind == "truss":
            return truss_matrices(xyz, mat.E, sec.area, mat.density, lumped=lumped)
        return shell_matrices(xyz, sec.thickness, mat.E, mat.nu, mat.density)

    def assemble(self, lumped_mass: bool = False) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        """Global stiffness and mass matrices (all DOFs, supports not applied).

        Parameters
        ----------
        lumped_mass : bool
            Lumped instead of consistent mass for beams and trusses (shells always
            consistent).

        Returns
        -------
        K, M : scipy.sparse.csr_matrix, (n_dof, n_dof), symmetric
            Stiffness [N/m, N, N m] and mass [kg, kg m, kg m^2].
        """
        if not self.groups:
            raise FEModelError("the model has no elements")
        k_parts, m_parts = [], []
        for group in self.groups:
            K_el, M_el = self._element_matrices(group, lumped_mass)
            dofs = element_dofs(group.connectivity)
            k_parts.append(assemble(dofs, K_el, self.n_dof))
            m_parts.append(assemble(dofs, M_el, self.n_dof))
        K = sum(k_parts[1:], k_parts[0])
        M = sum(m_parts[1:], m_parts[0])
        if self._point_nodes:
            nodes, values = self.point_masses()
            dofs = (DOF_PER_NODE * nodes[:, None] + np.arange(DOF_PER_NODE)).ravel()
            M = M + sp.csr_matrix((values.ravel(), (dofs, dofs)), shape=M.shape)
        # symmetrise round-off of the element transformations
        K = ((K + K.T) * 0.5).tocsr()
        M = ((M + M.T) * 0.5).tocsr()
        return K, M

    def total_mass(self) -> float:
        """Total translational mass [kg] (from the consistent mass matrix, X direction)."""
        _, M = self.assemble()
        ones = np.zeros(self.n_dof)
        ones[0::DOF_PER_NODE] = 1.0
        return float(ones @ (M @ ones))

    def describe_dofs(self, global_dofs: Iterable[Any]) -> str:
        """Human-readable 'node 3 uz, node 4 rx' for a list of global DOF numbers."""
        parts = [f"node {int(d) // DOF_PER_NODE} {DOF_NAMES[int(d) % DOF_PER_NODE]}"
                 for d in global_dofs]
        return ", ".join(parts)
