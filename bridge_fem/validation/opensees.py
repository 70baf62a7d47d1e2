r"""The OpenSees model builder: the same :class:`~bridge_fem.model.FEModel` in OpenSees.

An independent FE code for the modal cross-check of DESIGN.md's verification ladder
(rung 2): :func:`build_opensees_model` translates a model into OpenSees' domain (ndm 3,
ndf 6), :func:`opensees_modes` solves for its lowest modes in our DOF numbering, and
:func:`convention_matched_model` makes the copy of our model with OpenSees' mass
conventions that the comparison (:mod:`bridge_fem.validation.opensees_compare`) runs on.

openseespy is an optional dependency (the project's ``test`` extra): it is imported by
:func:`import_openseespy` inside the functions that need it, which raises an
``ImportError`` with the reason when it is missing or cannot be loaded. Everything else
here (and importing this module) needs numpy and scipy only.

Translation of the model
------------------------
------------------------
* nodes: tags in a bandwidth-reducing order (a small band for OpenSees' band eigen
  solver with its ``Plain`` numberer); supports from ``FEModel.support_mask``;
* beams: ``ElasticTimoshenkoBeam`` when the group has shear areas or includes the bending
  rotary inertia (a missing shear area becomes ``1e8 A``, i.e. rigid in shear: Φ ≈ 1e-9),
  otherwise ``elasticBeamColumn``; both with ``-cMass`` and mass per length ρA, and a
  ``geomTransf Linear`` with our ``ref_vector`` as ``vecxz``;
* rigid end offsets: **explicit rigid links** by default (an end node at node + offset,
  ``rigidLink beam`` to the node, ``constraints Transformation``), optionally ``-jntOffset``
  (``offsets='jntOffset'``). The reason is measured, not assumed: extracting the element
  matrices of openseespy 3.7.1.2 (``integrator GimmeMCK`` + ``printA``) for one skewed beam
  with offsets shows that with ``-jntOffset``

  - ``elasticBeamColumn``'s stiffness is exact (equal to ours to 1e-16), but its
    consistent mass is the mass of the flexible segment (length and axes between the
    offset ends) placed at the NODES without the rigid-link transformation (equal to that
    construction to 1e-13): the member's mass does not sit at its eccentric centroid;
  - ``ElasticTimoshenkoBeam`` ignores the links in the stiffness too (its stiffness equals
    the segment's placed at the nodes, 70 % off ours for that beam): no composite action.

  With explicit links both codes describe the same mechanics (``u_end = u_node + θ × d``).
  Consequence on the first 20 modes (``--offsets jntOffset``): the arch bridge differs by
  up to 19.5 % (7.8 % in its first ten modes; MAC down to 0.45), the examples by 10-16 %;
  with rigid links they agree (see Results below).
* trusses: ``Truss`` with ``-rho ρA -cMass 1`` (stiffness and consistent mass equal to
  ours to round-off);
* shells: ``ShellMITC4`` with ``ElasticMembranePlateSection(E, ν, t, ρ)`` (ρ is the
  density: the element's translational mass equals ours, ρ t ∫NᵀN dA, to round-off);
* point masses: ``mass`` at the node (m, m, m, Ixx, Iyy, Izz), duplicates summed.

Mass conventions and how they are matched
-----------------------------------------
The comparison runs on a *convention-matched* copy of our model
(:func:`convention_matched_model`), which differs from the native one only where the two
codes use different, documented mass conventions. Everything else (all stiffness, the
translational masses, offsets, point masses) is ours unchanged.

1. **Bending rotary inertia ρI of beams.** OpenSees' ``ElasticTimoshenkoBeam -cMass``
   includes it with the same Φ-dependent consistent matrix as ours (element matrices
   equal to 2e-16 with shear areas, ~2e-9 with the 1e8 A stand-in for rigid shear, once
   item 2 is matched); ``elasticBeamColumn -cMass`` does not include it at all. So a
   group with ``rotary_inertia=True`` goes to ``ElasticTimoshenkoBeam`` and a group with
   ``rotary_inertia=False`` and no shear areas to ``elasticBeamColumn``: both match our
   native mass, and no change is needed on our side. (A group with shear areas and
   ``rotary_inertia=False`` has no OpenSees equivalent; the matched copy switches its
   rotary inertia on.)
2. **Torsional mass inertia.** Ours is ρ Ip L/6 [[2, 1], [1, 2]] with the polar moment
   Ip = Iy + Iz (the true inertia of a rigid cross-section turning about its centroid);
   OpenSees' consistent beam mass uses ρ J L/6 [[2, 1], [1, 2]] with the St Venant
   constant J instead (measured; the lumped ``-mass`` has no rotational mass at all). The
   matched copy adds ΔM = ρ (J − Ip) L/6 [[2, 1], [1, 2]] ⊗ e eᵀ on the node rotations
   (e the beam axis; exact, since end rotations equal node rotations with or without
   offsets). For box sections J ≈ Ip, for I sections J ≪ Ip. Effect on our frequencies:
   at most 0.12 % on the arch bridge's first 20 modes, but up to 5 % on the deck example
   (I-section girders and crossbeams carry torsional modes there).
3. **Shell rotary inertia.** Ours has ρ t³/12 ∫NᵀN dA on the two bending rotations and on
   the drilling rotation; OpenSees' ShellMITC4 mass is translational only. The matched
   copy removes our rotary part (exactly: it is linear in ρ t³ at fixed ρ t and sits on
   the rotation DOFs only, so two evaluations of ``shell_matrices`` isolate it).
   Effect on our frequencies: at most 0.005 % on the arch bridge's first 20 modes
   (up to 0.4 % on the deck example's higher plate modes; it grows like
   (t / wavelength)²).

:func:`convention_effects` solves the native and the matched model and reports how much
2 and 3 move each frequency (in :mod:`bridge_fem.validation.opensees_compare`);
``python scenarios/validation/opensees_modal.py`` prints it.

Genuine formulation differences (not matched)

The libblas problem of openseespy 3.7.1.2
-----------------------------------------
Its bundled ``liblapack.so.3`` needs ``libblas.so.3`` from the same folder but cannot find
it, so ``import openseespy.opensees`` fails. :func:`import_openseespy` finds the package
folder from the installed distribution (``importlib.util.find_spec``, without importing
it), loads that ``libblas.so.3`` with ``RTLD_GLOBAL`` and then imports openseespy.
"""
from __future__ import annotations

import ctypes
import dataclasses
import importlib.util
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import TypeVar

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

from bridge_fem.assembly import DOF_PER_NODE, assemble, element_dofs
from bridge_fem.elements.beam import beam_local_axes
from bridge_fem.elements.shell import shell_matrices
from bridge_fem.errors import FEModelError
from bridge_fem.model import DOF_NAMES, ElementGroup, FEModel
from bridge_fem.sections import BeamSection, ShellSection, TrussSection

__all__ = ["RIGID_SHEAR_FACTOR", "OFFSET_TOLERANCE", "import_openseespy", "OpenSeesModel",
           "build_opensees_model", "node_bandwidth", "bandwidth_node_order", "OpenSeesModes",
           "opensees_modes", "ConventionMatchedModel", "torsion_mass_correction",
           "shell_rotary_mass", "convention_matched_model"]

RIGID_SHEAR_FACTOR = 1e8
#: Offsets shorter than this [m] count as zero.
OFFSET_TOLERANCE = 1e-12

_ops: ModuleType | None = None
_Section = TypeVar("_Section", BeamSection, ShellSection, TrussSection)


# ----------------------------------------------------------------------- import
def import_openseespy() -> ModuleType:
    """Import and return ``openseespy.opensees``, working around the libblas problem.

    Raises
    ------
    ImportError
        With the reason when openseespy is not installed or cannot be loaded.
    """
    global _ops
    if _ops is not None:
        return _ops
    if sys.platform.startswith("linux"):
        spec = importlib.util.find_spec("openseespylinux")
        if spec is None or not spec.submodule_search_locations:
            raise ImportError("openseespy is not installed (pip install openseespy, or the "
                              "project's test extra)")
        for folder in spec.submodule_search_locations:
            blas = Path(folder) / "lib" / "libblas.so.3"
            if blas.exists():
                try:
                    ctypes.CDLL(str(blas), mode=ctypes.RTLD_GLOBAL)
                except OSError as exc:
                    raise ImportError(f"cannot load openseespy's bundled {blas}: {exc}") from None
                break
    try:
        import openseespy.opensees as ops
    except (ImportError, RuntimeError) as exc:
        raise ImportError(f"openseespy cannot be imported: {exc}") from None
    _ops = ops
    return ops


# ------------------------------------------------------------- OpenSees model
@dataclass
class OpenSeesModel:
    """What :func:`build_opensees_model` built (the model itself lives in OpenSees' domain).

    Attributes
    ----------
    ops : module
        ``openseespy.opensees``.
    node_tags : (n_nodes,) int array
        OpenSees tag of each of our nodes.
    n_link_nodes : int
        Extra end nodes created for rigid links.
    n_elements : int
    offsets : str
        'rigidLink' or 'jntOffset'.
    element_types : dict
        OpenSees element type -> count.
    build_seconds : float
    """

    ops: ModuleType
    node_tags: np.ndarray
    n_link_nodes: int
    n_elements: int
    offsets: str
    element_types: dict[str, int]
    build_seconds: float


def _beam(group: ElementGroup) -> tuple[BeamSection, np.ndarray, np.ndarray, np.ndarray]:
    """Section, ref vectors and end offsets of a beam group (FEModel always sets them)."""
    sec, ref, off_i, off_j = group.section, group.ref_vector, group.offset_i, group.offset_j
    if not isinstance(sec, BeamSection) or ref is None or off_i is None or off_j is None:
        raise FEModelError(f"group {group.name!r}: not a complete beam group")
    return sec, ref, off_i, off_j


def _section(group: ElementGroup, kind: type[_Section]) -> _Section:
    if not isinstance(group.section, kind):
        raise FEModelError(f"group {group.name!r}: expected a {kind.__name__}")
    return group.section


def _uses_timoshenko(group: ElementGroup) -> bool:
    sec = _beam(group)[0]
    return bool(group.rotary_inertia or sec.shear_area_y is not None
                or sec.shear_area_z is not None)


def node_bandwidth(model: FEModel, order: np.ndarray) -> int:
    """Largest position difference of two nodes of one element when nodes are in ``order``."""
    position = np.empty(model.n_nodes, dtype=np.int64)
    position[order] = np.arange(model.n_nodes)
    return max(int(np.ptp(position[g.connectivity], axis=1).max()) for g in model.groups)


def bandwidth_node_order(model: FEModel) -> np.ndarray:
    """A node order with a small band: the better of reverse Cuthill–McKee on the element
    connectivity graph and a sort along the model's longest dimension."""
    rows, cols = [], []
    for g in model.groups:
        c = g.connectivity
        k = c.shape[1]
        rows.append(np.repeat(c, k, axis=1).ravel())
        cols.append(np.tile(c, (1, k)).ravel())
    n = model.n_nodes
    rows.append(np.arange(n))
    cols.append(np.arange(n))
    graph = sp.csr_matrix((np.ones(sum(r.size for r in rows)),
                           (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    rcm = np.asarray(reverse_cuthill_mckee(graph, symmetric_mode=True), dtype=np.int64)
    axes = np.argsort(-np.ptp(model.nodes, axis=0))
    along = np.lexsort(tuple(model.nodes[:, a] for a in axes[::-1])).astype(np.int64)
    return min((rcm, along), key=lambda order: node_bandwidth(model, order))


def build_opensees_model(model: FEModel, offsets: str = "rigidLink",
                         renumber: bool = True) -> OpenSeesModel:
    """Build ``model`` in OpenSees' domain (wiping whatever was there).

    Parameters
    ----------
    model : FEModel
    offsets : {'rigidLink', 'jntOffset'}
        How rigid end offsets are modelled (see the module docstring: ``'jntOffset'``
        misplaces the beam mass and, for ElasticTimoshenkoBeam, the stiffness).
    renumber : bool
        Give the nodes tags in a bandwidth-reducing order (:func:`bandwidth_node_order`),
        so that OpenSees' ``Plain`` numberer yields a small band for its band eigen
        solver (OpenSees' own ``RCM`` numberer leaves a wider band;
        ``scenarios/benchmarks/modal.py --variants`` times both). Otherwise tag = our
        node index + 1.
    """
    if offsets not in ("rigidLink", "jntOffset"):
        raise FEModelError(f"offsets must be 'rigidLink' or 'jntOffset', got {offsets!r}")
    ops = import_openseespy()
    t0 = time.perf_counter()
    ops.wipe()
    ops.model("basic", "-ndm", 3, "-ndf", 6)
    xyz = model.nodes
    tags = np.empty(model.n_nodes, dtype=np.int64)
    order = bandwidth_node_order(model) if renumber else np.arange(model.n_nodes)
    tags[order] = np.arange(1, model.n_nodes + 1)
    for i in order:
        ops.node(int(tags[i]), *map(float, xyz[i]))
    mask = model.support_mask
    for i in np.flatnonzero(mask.any(axis=1)):
        ops.fix(int(tags[i]), *map(int, mask[i]))

    next_node = model.n_nodes + 1
    link_nodes: dict[tuple[float, ...], int] = {}

    def end_node(node: int, d: np.ndarray) -> int:
        nonlocal next_node
        key = (float(node), *np.round(d, 12))
        tag = link_nodes.get(key)
        if tag is None:
            tag = next_node
            next_node += 1
            ops.node(tag, *map(float, xyz[node] + d))
            ops.rigidLink("beam", int(tags[node]), tag)
            link_nodes[key] = tag
        return tag

    transforms: dict[tuple[float, ...], int] = {}

    def transform(ref: np.ndarray, d_i: np.ndarray | None = None,
                  d_j: np.ndarray | None = None) -> int:
        key = tuple(np.round(ref, 14))
        args: list[float | str] = [float(v) for v in ref]
        if d_i is not None and d_j is not None:
            key += tuple(np.round(d_i, 12)) + tuple(np.round(d_j, 12))
            args += ["-jntOffset", *map(float, d_i), *map(float, d_j)]
        tag = transforms.get(key)
        if tag is None:
            tag = len(transforms) + 1
            ops.geomTransf("Linear", tag, *args)
            transforms[key] = tag
        return tag

    counts: dict[str, int] = {}
    ele = 0
    mat_tag = 0
    for group in model.groups:
        mat = group.material
        conn = group.connectivity
        ctags = tags[conn]
        if group.kind == "beam":
            sec, ref_vector, offset_i, offset_j = _beam(group)
            timo = _uses_timoshenko(group)
            kind = "ElasticTimoshenkoBeam" if timo else "elasticBeamColumn"
            big = RIGID_SHEAR_FACTOR * sec.area
            avy = big if sec.shear_area_y is None else sec.shear_area_y
            avz = big if sec.shear_area_z is None else sec.shear_area_z
            mass = ["-mass", mat.density * sec.area, "-cMass"] if mat.density > 0 else []
            has_i = np.abs(offset_i).max(axis=1) > OFFSET_TOLERANCE
            has_j = np.abs(offset_j).max(axis=1) > OFFSET_TOLERANCE
            for e in range(conn.shape[0]):
                d_i, d_j = offset_i[e], offset_j[e]
                if (has_i[e] or has_j[e]) and offsets == "jntOffset":
                    ti, tj = int(ctags[e, 0]), int(ctags[e, 1])
                    tr = transform(ref_vector[e], d_i, d_j)
                else:
                    ti = end_node(int(conn[e, 0]), d_i) if has_i[e] else int(ctags[e, 0])
                    tj = end_node(int(conn[e, 1]), d_j) if has_j[e] else int(ctags[e, 1])
                    tr = transform(ref_vector[e])
                ele += 1
                if timo:
                    ops.element(kind, ele, ti, tj, mat.E, mat.G, sec.area, sec.J, sec.Iy,
                                sec.Iz, avy, avz, tr, *mass)
                else:
                    ops.element(kind, ele, ti, tj, sec.area, mat.E, mat.G, sec.J, sec.Iy,
                                sec.Iz, tr, *mass)
            counts[kind] = counts.get(kind, 0) + conn.shape[0]
        elif group.kind == "truss":
            truss = _section(group, TrussSection)
            mat_tag += 1
            ops.uniaxialMaterial("Elastic", mat_tag, mat.E)
            mass = ["-rho", mat.density * truss.area, "-cMass", 1] if mat.density > 0 else []
            for e in range(conn.shape[0]):
                ele += 1
                ops.element("Truss", ele, int(ctags[e, 0]), int(ctags[e, 1]), truss.area,
                            mat_tag, *mass)
            counts["Truss"] = counts.get("Truss", 0) + conn.shape[0]
        elif group.kind == "shell":
            mat_tag += 1
            ops.section("ElasticMembranePlateSection", mat_tag, mat.E, mat.nu,
                        _section(group, ShellSection).thickness, mat.density)
            for e in range(conn.shape[0]):
                ele += 1
                ops.element("ShellMITC4", ele, *map(int, ctags[e]), mat_tag)
            counts["ShellMITC4"] = counts.get("ShellMITC4", 0) + conn.shape[0]
        else:  # pragma: no cover - FEModel only makes the three kinds
            raise FEModelError(f"group {group.name!r}: unknown kind {group.kind!r}")

    nodes, values = model.point_masses()
    if nodes.size:
        total = np.zeros((model.n_nodes, DOF_PER_NODE))
        np.add.at(total, nodes, values)
        for i in np.flatnonzero(total.any(axis=1)):
            ops.mass(int(tags[i]), *map(float, total[i]))
    return OpenSeesModel(ops, tags, len(link_nodes), ele, offsets, counts,
                         time.perf_counter() - t0)


@dataclass
class OpenSeesModes:
    """Modes computed by OpenSees, in OUR DOF numbering.

    Attributes
    ----------
    omega : (n,) array
        Circular frequencies [rad/s], ascending.
    phi : (n_dof, n) array
        Mode shapes at our nodes and DOFs (zeros at supports). Mass-normalised with the
        mass matrix passed to :func:`opensees_modes`, otherwise scaled to a largest
        translation of 1.
    eigen_seconds, build_seconds, read_seconds : float
        Wall time of ``eigen``, of building the model, of reading the eigenvectors.
    solver, offsets, numberer : str
    """

    omega: np.ndarray
    phi: np.ndarray
    eigen_seconds: float
    build_seconds: float
    read_seconds: float
    solver: str
    offsets: str
    numberer: str

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega / (2.0 * np.pi)


def opensees_modes(model: FEModel, n_modes: int, offsets: str = "rigidLink",
                   solver: str = "-genBandArpack", mass: sp.spmatrix | None = None,
                   numberer: str = "Plain") -> OpenSeesModes:
    """Lowest ``n_modes`` modes of ``model`` computed by OpenSees.

    Parameters
    ----------
    model : FEModel
    n_modes : int
    offsets : {'rigidLink', 'jntOffset'}
        See :func:`build_opensees_model`.
    solver : str
        OpenSees eigen solver flag ('-genBandArpack', the default, or '-fullGenLapack'
        for small models).
    mass : sparse (n_dof, n_dof) matrix, optional
        If given, the returned shapes are mass-normalised with it.
    numberer : str
        OpenSees DOF numberer: 'Plain' (default) keeps the bandwidth-reducing node order
        of :func:`build_opensees_model`; 'RCM' is OpenSees' own (then the model is built
        with tags = our node index + 1).
    """
    built = build_opensees_model(model, offsets, renumber=(numberer == "Plain"))
    ops = built.ops
    ops.wipeAnalysis()
    ops.constraints("Transformation" if built.n_link_nodes else "Plain")
    ops.numberer(numberer)
    ops.system("BandGeneral")
    t0 = time.perf_counter()
    values = np.asarray(ops.eigen(solver, int(n_modes)), dtype=float)
    t1 = time.perf_counter()
    if values.size < n_modes or not np.all(np.isfinite(values)):
        raise RuntimeError(f"OpenSees eigen returned {values.size} of {n_modes} eigenvalues")
    phi = np.zeros((model.n_dof, n_modes))
    shape = phi.reshape(model.n_nodes, DOF_PER_NODE, n_modes)
    node_tags = [int(t) for t in built.node_tags]
    for m in range(n_modes):
        for i, tag in enumerate(node_tags):
            shape[i, :, m] = ops.nodeEigenvector(tag, m + 1)
    phi[model.fixed_dofs] = 0.0
    t2 = time.perf_counter()
    order = np.argsort(values)
    values, phi = values[order], phi[:, order]
    if mass is not None:
        phi = phi / np.sqrt(np.einsum("ij,ij->j", phi, mass @ phi))
    else:
        trans = phi.reshape(model.n_nodes, DOF_PER_NODE, n_modes)[:, :3]
        phi = phi / np.abs(trans).max(axis=(0, 1))
    pivot = np.argmax(np.abs(phi), axis=0)
    phi = phi * np.sign(phi[pivot, np.arange(n_modes)])
    return OpenSeesModes(np.sqrt(np.maximum(values, 0.0)), phi, t1 - t0, built.build_seconds,
                         t2 - t1, solver, offsets, numberer)


# ------------------------------------------------------ convention matching
@dataclass
class ConventionMatchedModel(FEModel):
    """An :class:`FEModel` whose mass matrix carries a fixed sparse correction.

    Built by :func:`convention_matched_model`; ``assemble`` returns the native K and
    M + ``mass_correction`` (consistent mass only).
    """

    mass_correction: sp.csr_matrix | None = None

    def assemble(self, lumped_mass: bool = False) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        if lumped_mass:
            raise FEModelError("the convention-matched model is defined for consistent mass only")
        K, M = super().assemble(lumped_mass=False)
        if self.mass_correction is not None:
            M = (M + self.mass_correction).tocsr()
        return K, M


def torsion_mass_correction(model: FEModel) -> sp.csr_matrix:
    """ΔM = ρ (J − Ip) L/6 [[2, 1], [1, 2]] ⊗ e eᵀ on the node rotations of every beam.

    Turns our torsional inertia ρ (Iy + Iz) into OpenSees' ρ J.
    """
    parts = []
    pattern = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
    for g in model.groups:
        if g.kind != "beam" or g.material.density == 0:
            continue
        sec, ref_vector, offset_i, offset_j = _beam(g)
        ends = model.nodes[g.connectivity] + np.stack([offset_i, offset_j], axis=1)
        axis = beam_local_axes(ends, ref_vector)[:, 0]               # (n, 3)
        length = np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1)
        scale = g.material.density * (sec.J - (sec.Iy + sec.Iz)) * length
        n = g.n_elements
        m = np.zeros((n, 2, 6, 2, 6))
        ee = axis[:, :, None] * axis[:, None, :]
        m[:, :, 3:, :, 3:] = (scale[:, None, None, None, None] * pattern[None, :, None, :, None]
                              * ee[:, None, :, None, :])
        parts.append(assemble(element_dofs(g.connectivity), m.reshape(n, 12, 12), model.n_dof))
    return sum(parts[1:], parts[0]) if parts else sp.csr_matrix((model.n_dof, model.n_dof))


def shell_rotary_mass(model: FEModel) -> sp.csr_matrix:
    """Our shells' rotary mass ρ t³/12 ∫NᵀN dA (bending and drilling rotations), assembled.

    Isolated exactly from two evaluations of :func:`shell_matrices` at the same ρ t (the
    translational mass) and ρ t³ differing by a factor 4.
    """
    parts = []
    for g in model.groups:
        if g.kind != "shell" or g.material.density == 0:
            continue
        xyz = model.nodes[g.connectivity]
        t, rho, mat = _section(g, ShellSection).thickness, g.material.density, g.material
        _, m1 = shell_matrices(xyz, t, mat.E, mat.nu, rho)
        _, m2 = shell_matrices(xyz, 0.5 * t, mat.E, mat.nu, 2.0 * rho)
        parts.append(assemble(element_dofs(g.connectivity), (m1 - m2) / 0.75, model.n_dof))
    return sum(parts[1:], parts[0]) if parts else sp.csr_matrix((model.n_dof, model.n_dof))


def convention_matched_model(model: FEModel, torsion: bool = True,
                             shell_rotary: bool = True) -> ConventionMatchedModel:
    """Copy of ``model`` with OpenSees' mass conventions (module docstring, items 1-3).

    Parameters
    ----------
    torsion : bool
        Replace the torsional inertia ρ (Iy + Iz) by ρ J.
    shell_rotary : bool
        Remove the shells' rotary inertia ρ t³/12.
    """
    new = ConventionMatchedModel(model.nodes.copy(), model.coincidence_tolerance)
    for g in model.groups:
        if g.kind == "beam" and not g.rotary_inertia and _uses_timoshenko(g):
            g = dataclasses.replace(g, rotary_inertia=True)
        new.groups.append(g)
    nodes, values = model.point_masses()
    if nodes.size:
        new.add_point_masses(nodes, values[:, 0], values[:, 3:])
    mask = model.support_mask
    for k, name in enumerate(DOF_NAMES):
        if mask[:, k].any():
            new.fix(np.flatnonzero(mask[:, k]), (name,))
    correction = sp.csr_matrix((model.n_dof, model.n_dof))
    if torsion:
        correction = correction + torsion_mass_correction(model)
    if shell_rotary:
        correction = correction - shell_rotary_mass(model)
    new.mass_correction = correction.tocsr()
    return new
