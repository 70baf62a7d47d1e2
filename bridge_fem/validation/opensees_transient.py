r"""Transient response of an :class:`~bridge_fem.model.FEModel` in OpenSees under given nodal loads.

A benchmark and an independent check of our full-FE time integration: the model is built
in OpenSees by :func:`~bridge_fem.validation.opensees.build_opensees_model` (the same mesh,
element matrices equal to ours to round-off, see that module) and integrated with the
same scheme as our condensed solver's full-FE path: Newmark average acceleration
(γ = 1/2, β = 1/4), the bridge at rest at t = 0, Rayleigh damping ``C = α M + β K``, a
linear algorithm that factorises the effective matrix once. The nodal loads are given as a
history on our DOFs (e.g. the moving axle loads of a VBI problem pushed through its rail
rows, ``scenarios/benchmarks/opensees_moving_forces.py``); :func:`opensees_newmark`
returns the history of chosen DOFs and the wall time per step.

Settings, and why (measured on openseespy 3.7.1.2 with the arch bridge)
---------------------------------------------------------------------------
* Constraint handler ``Penalty`` when the model has rigid links (``Plain`` otherwise):
  ``Transformation``, fine for the modes, gives wrong transients where a link's retained
  node is partly supported (the arch bearings: the midspan response 7.9 % low under one
  vehicle).
* Rayleigh damping with the *initial* stiffness, ``rayleigh α 0 β 0`` (``betaKinit``):
  for this linear model it is the same matrix as with the current stiffness and three
  times faster per step. OpenSees' ``Truss`` takes no Rayleigh damping unless it is made
  with ``-doRayleigh 1``: :func:`opensees_newmark` re-creates the builder's trusses so
  (same tags, nodes, area, material and consistent mass).
* The DOF numberer ``Plain`` keeps the builder's bandwidth-reducing node order; the system
  solver is a parameter, ``SparseSYM`` by default: the only one of openseespy 3.7.1.2's
  whose factorisation ``algorithm Linear -factorOnce`` really keeps (arch, 20 steps with
  the train entering: SparseSYM 134 ms/step, UmfPack 1.9 s, ProfileSPD 30 s; BandSPD
  calls LAPACK ``dpbsv``, factorisation and solve, in every step). On small models all
  agree to round-off.
* Loads: one ``Path`` time series per loaded DOF with the whole history (``-dt``), or
  (``load_input='step'``) one constant pattern whose nodal loads are re-created before
  every step; the benchmark script times both.

openseespy is imported only by :func:`opensees_newmark`
(:func:`~bridge_fem.validation.opensees.import_openseespy`).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from bridge_fem.assembly import DOF_PER_NODE
from bridge_fem.errors import FEModelError
from bridge_fem.model import FEModel
from bridge_fem.sections import TrussSection
from bridge_fem.validation.opensees import OpenSeesModel, build_opensees_model

__all__ = ["SYSTEMS", "LOAD_INPUTS", "OpenSeesTransient", "opensees_newmark"]

#: OpenSees system solvers :func:`opensees_newmark` accepts (symmetric positive definite
#: band, profile and sparse solvers, and the general sparse UMFPACK).
SYSTEMS = ("SparseSYM", "BandSPD", "ProfileSPD", "UmfPack", "BandGeneral")
#: How the load history reaches OpenSees (module docstring).
LOAD_INPUTS = ("path", "step")
#: Penalty factor of the rigid links (``constraints Penalty``), relative to the largest
#: diagonal entry of our stiffness matrix.
PENALTY_FACTOR = 1e8

#: First tag of the truss materials re-created with Rayleigh damping (far above the
#: builder's material tags, which count the groups).
_TRUSS_MATERIAL_TAG = 1_000_000


@dataclass
class OpenSeesTransient:
    """What :func:`opensees_newmark` computed.

    Attributes
    ----------
    times : (n_steps + 1,) array
        0, dt, ..., n_steps dt [s].
    displacement : (n_steps + 1, n_out) array
        Displacements of the output DOFs [m, rad] (row 0: the rest state).
    output_dofs : (n_out,) int array
        Our DOF indices of the columns.
    wall_per_step : float
        Wall time of ``analyze`` and reading the outputs per step [s].
    setup_seconds : float
        Building the model, the loads and the analysis [s].
    system, load_input, constraints : str
        The settings used.
    """

    times: np.ndarray
    displacement: np.ndarray
    output_dofs: np.ndarray
    wall_per_step: float
    setup_seconds: float
    system: str
    load_input: str
    constraints: str


def _damped_trusses(ops: ModuleType, model: FEModel, built: OpenSeesModel) -> int:
    """Re-create the builder's ``Truss`` elements with ``-doRayleigh 1`` (same tags in the
    builder's order: groups in order, elements in order); returns how many."""
    tag = 0
    mat_tag = _TRUSS_MATERIAL_TAG
    count = 0
    for group in model.groups:
        conn = group.connectivity
        if group.kind != "truss":
            tag += conn.shape[0]
            continue
        section = group.section
        if not isinstance(section, TrussSection):
            raise FEModelError(f"group {group.name!r}: a truss group needs a TrussSection")
        mat = group.material
        mat_tag += 1
        ops.uniaxialMaterial("Elastic", mat_tag, mat.E)
        mass = ["-rho", mat.density * section.area, "-cMass", 1] if mat.density > 0 else []
        for nodes in built.node_tags[conn]:
            tag += 1
            i, j = int(nodes[0]), int(nodes[1])
            if [int(n) for n in ops.eleNodes(tag)] != [i, j]:
                raise FEModelError(f"group {group.name!r}: OpenSees element {tag} is not the "
                                   "truss the builder should have made there")
            ops.remove("ele", tag)
            ops.element("Truss", tag, i, j, section.area, mat_tag, *mass, "-doRayleigh", 1)
            count += 1
    return count


def opensees_newmark(model: FEModel, load_dofs: np.ndarray, loads: np.ndarray, dt: float,
                     rayleigh_alpha: float, rayleigh_beta: float, output_dofs: np.ndarray,
                     n_steps: int | None = None, system: str = "SparseSYM",
                     load_input: str = "path") -> OpenSeesTransient:
    """Newmark average-acceleration response of ``model`` in OpenSees under nodal loads.

    Parameters
    ----------
    model : FEModel
        Built in OpenSees with rigid links (:func:`build_opensees_model`, its default).
    load_dofs : (n_load,) int array
        Our DOF indices (node * 6 + component) of the loaded DOFs, unique, not fixed.
    loads : (n_t, n_load) array
        Nodal loads [N, N m] at times k dt, k = 0 .. n_t - 1; ``loads[0]`` must be zero
        (the bridge starts at rest with zero acceleration).
    dt : float
        Time step [s], > 0.
    rayleigh_alpha, rayleigh_beta : float
        Rayleigh damping ``C = α M + β K`` [1/s, s].
    output_dofs : (n_out,) int array
        Our DOF indices whose displacement history is returned.
    n_steps : int, optional
        Integrate only the first ``n_steps`` steps (default ``n_t - 1``).
    system : str
        OpenSees system solver, one of :data:`SYSTEMS`.
    load_input : {'path', 'step'}
        How the loads are given to OpenSees (module docstring).

    Returns
    -------
    OpenSeesTransient

    Raises
    ------
    FEModelError
        Bad argument (one line naming it).
    ImportError
        openseespy is missing or cannot be loaded.
    """
    load_dofs = np.asarray(load_dofs, dtype=np.int64).reshape(-1)
    output_dofs = np.asarray(output_dofs, dtype=np.int64).reshape(-1)
    loads = np.asarray(loads, dtype=float)
    if loads.ndim != 2 or loads.shape[1] != load_dofs.size or loads.shape[0] < 2:
        raise FEModelError(f"loads: must have shape (n_t >= 2, {load_dofs.size}), got "
                           f"{loads.shape}")
    if not np.all(np.isfinite(loads)) or np.any(loads[0] != 0.0):
        raise FEModelError("loads: must be finite and zero at t = 0 (the bridge starts at rest)")
    for name, dofs in (("load_dofs", load_dofs), ("output_dofs", output_dofs)):
        if dofs.size and (dofs.min() < 0 or dofs.max() >= model.n_dof):
            raise FEModelError(f"{name}: a DOF is not in the model (0..{model.n_dof - 1})")
    if np.unique(load_dofs).size != load_dofs.size:
        raise FEModelError("load_dofs: must be unique")
    if np.any(model.support_mask.reshape(-1)[load_dofs]):
        raise FEModelError("load_dofs: a loaded DOF is fixed")
    if not (np.isfinite(dt) and dt > 0.0):
        raise FEModelError(f"dt: must be > 0, got {dt!r}")
    for name, value in (("rayleigh_alpha", rayleigh_alpha), ("rayleigh_beta", rayleigh_beta)):
        if not np.isfinite(value):
            raise FEModelError(f"{name}: must be finite, got {value!r}")
    n_max = loads.shape[0] - 1
    n_steps = n_max if n_steps is None else int(n_steps)
    if not 0 <= n_steps <= n_max:
        raise FEModelError(f"n_steps: must be in 0..{n_max} (the load history), got {n_steps}")
    if system not in SYSTEMS:
        raise FEModelError(f"system: must be one of {SYSTEMS}, got {system!r}")
    if load_input not in LOAD_INPUTS:
        raise FEModelError(f"load_input: must be one of {LOAD_INPUTS}, got {load_input!r}")

    t0 = time.perf_counter()
    built = build_opensees_model(model, "rigidLink")
    ops = built.ops
    _damped_trusses(ops, model, built)
    ops.rayleigh(float(rayleigh_alpha), 0.0, float(rayleigh_beta), 0.0)
    tags = built.node_tags
    load_nodes = [int(t) for t in tags[load_dofs // DOF_PER_NODE]]
    load_comp = load_dofs % DOF_PER_NODE
    if load_input == "path":
        for j, (node, comp) in enumerate(zip(load_nodes, load_comp)):
            ops.timeSeries("Path", j + 1, "-dt", float(dt),
                           "-values", *map(float, loads[:n_steps + 1, j]))
            ops.pattern("Plain", j + 1, j + 1)
            unit = [0.0] * DOF_PER_NODE
            unit[int(comp)] = 1.0
            ops.load(node, *unit)
    else:
        ops.timeSeries("Constant", 1)
        ops.pattern("Plain", 1, 1)
        by_node = {node: np.flatnonzero(np.asarray(load_nodes) == node) for node in load_nodes}
    ops.wipeAnalysis()
    if built.n_link_nodes:
        K, _ = model.assemble()
        penalty = PENALTY_FACTOR * float(np.abs(K.diagonal()).max())
        ops.constraints("Penalty", penalty, penalty)
        constraints = f"Penalty {penalty:.3g}"
    else:
        ops.constraints("Plain")
        constraints = "Plain"
    ops.numberer("Plain")
    ops.system(system)
    ops.algorithm("Linear", "-factorOnce")
    ops.integrator("Newmark", 0.5, 0.25)
    ops.analysis("Transient")
    out_nodes = [int(t) for t in tags[output_dofs // DOF_PER_NODE]]
    out_comp = [int(c) + 1 for c in output_dofs % DOF_PER_NODE]
    disp = np.zeros((n_steps + 1, output_dofs.size))
    setup = time.perf_counter() - t0

    t1 = time.perf_counter()
    for k in range(1, n_steps + 1):
        if load_input == "step":
            ops.remove("loadPattern", 1)
            ops.pattern("Plain", 1, 1)
            for node, cols in by_node.items():
                values = [0.0] * DOF_PER_NODE
                for c in cols:
                    values[int(load_comp[c])] = float(loads[k, c])
                ops.load(node, *values)
        if ops.analyze(1, float(dt)) != 0:
            raise RuntimeError(f"OpenSees analyze failed at step {k} (t = {k * dt:.6g} s)")
        disp[k] = [ops.nodeDisp(node, comp) for node, comp in zip(out_nodes, out_comp)]
    wall = time.perf_counter() - t1
    return OpenSeesTransient(dt * np.arange(n_steps + 1), disp, output_dofs,
                             wall / max(n_steps, 1), setup, system, load_input, constraints)
