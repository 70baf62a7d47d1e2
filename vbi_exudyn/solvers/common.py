"""Work both solvers share: the static start, output points, car-body points, wheel forces,
the progress bar, phase timing, divergence detection and the assembly of the
:class:`SimulationResult`.

Divergence (:func:`divergence`): a recorded state with a non-finite value (bridge modal
coordinates, vehicle coordinates, contact forces) or a displacement above
:data:`DIVERGENCE_DISPLACEMENT` (vehicle DOFs from the reference configuration, bridge
output points: no rail vehicle or bridge moves 100 m) is a diverged run. Both solvers check
every recorded step (a few small reductions per step), stop there, keep the steps before
it (the result truncated to the last good step) and put the reason in
:attr:`~vbi_exudyn.results.result.Diagnostics.invalid_reasons`; they do not raise.

Everything here is numbers only (no Exudyn, no condensation), so the two solvers differ
only in how they integrate.
"""
from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from tqdm import tqdm

from bridge_fem.member_forces import clamped_section_forces
from bridge_fem.statics import reduce
from bridge_fem.track import ModalRailTable, RailFoundation
from vbi_exudyn.errors import InputError
from vbi_exudyn.problem import BRIDGE_DOFS, RailSegment, VBIProblem
from vbi_exudyn.results.result import Diagnostics, SimulationResult, rail_mode_shapes
from vbi_exudyn.track.layout import ContactLayout
from vbi_exudyn.vehicles.statics import constrained_statics

__all__ = ["VehicleBlocks", "vehicle_blocks", "static_start", "point_dof_index",
           "modal_point_rows", "output_matrix", "modal_output_rows", "n_outputs",
           "member_force_terms", "carbody_acceleration", "PhaseTimer", "progress_bar",
           "assemble_result", "DIVERGENCE_DISPLACEMENT", "divergence"]

#: Displacement [m] (or rotation [rad]) of a vehicle DOF or a bridge output point above
#: which a run has diverged (module docstring).
DIVERGENCE_DISPLACEMENT = 100.0


def divergence(step: int, t: float, forces: np.ndarray, vehicle: np.ndarray,
               bridge_points: np.ndarray, modal: np.ndarray) -> str | None:
    """The reason line when the state recorded at output ``step`` (time ``t``) has
    diverged (module docstring), else None.

    Parameters
    ----------
    forces : array
        Contact forces (multipliers) of the step [N].
    vehicle : array
        Vehicle coordinates [m, rad].
    bridge_points : array
        Bridge output-point displacements [m, rad].
    modal : array
        Bridge modal coordinates.
    """
    at = f"at t = {t:.6g} s, step {step}"
    # one max |x| per array: NaN or inf there is non-finite, else it is the peak
    for name, values, bounded in (("contact force", forces, False),
                                  ("vehicle coordinate", vehicle, True),
                                  ("bridge displacement", bridge_points, True),
                                  ("bridge modal coordinate", modal, False)):
        if not values.size:
            continue
        peak = float(np.abs(values).max())
        if not np.isfinite(peak):
            return f"diverged: non-finite {name} {at}"
        if bounded and peak > DIVERGENCE_DISPLACEMENT:
            return f"diverged: {name} {peak:.3g} m above {DIVERGENCE_DISPLACEMENT:g} m {at}"
    return None


@dataclass(frozen=True, eq=False)
class VehicleBlocks:
    """The vehicles of a problem as stacked arrays (every vehicle has the same model).

    Attributes
    ----------
    M, C, K : (n_vehicles, n_dof, n_dof) arrays
        Linear matrices of each vehicle.
    W : (n_vehicles, n_dof, n_rows) array
        Contact matrices (columns = the vehicle's contact rows).
    F : (n_vehicles, n_dof) array
        Gravity loads [N].
    n_reported : int
        Leading coordinates reported in results.
    axle_loads : (n_vehicles, n_axles) array
        Loads on the rail without a constraint (moving forces) [N].
    carbody_rows : (n_vehicles, 3, 2, n_dof) array
        Car-body point accelerations per unit DOF acceleration.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    W: np.ndarray
    F: np.ndarray
    n_reported: int
    axle_loads: np.ndarray
    carbody_rows: np.ndarray

    @property
    def n_vehicles(self) -> int:
        return int(self.M.shape[0])

    @property
    def n_dof(self) -> int:
        return int(self.M.shape[1])

    @property
    def n_rows(self) -> int:
        return int(self.W.shape[2])


def vehicle_blocks(problem: VBIProblem) -> VehicleBlocks:
    """Stack the vehicle models of ``problem`` (matrices evaluated once per distinct model)."""
    cache: dict[int, tuple[np.ndarray, ...]] = {}
    blocks = []
    for m in problem.vehicle_models:
        if id(m) not in cache:
            mats = m.matrices()
            cache[id(m)] = (mats.M, mats.C, mats.K, np.asarray(m.contact_matrix),
                            m.gravity_load(problem.gravity), np.asarray(m.axle_loads),
                            np.asarray(m.carbody_rows))
        blocks.append(cache[id(m)])
    M, C, K, W, F, loads, carbody = (np.stack([b[i] for b in blocks]) for i in range(7))
    n_reported = max(m.n_reported_dof for m in problem.vehicle_models)
    return VehicleBlocks(M, C, K, W, F, n_reported, loads, carbody)


def vehicle_external_force(problem: VBIProblem, blocks: VehicleBlocks, t: float) -> np.ndarray:
    """Gravity plus the external vehicle loads at time t [N], shape (n_vehicles, n_dof)."""
    F = blocks.F.copy()
    f = problem.external_loads.vehicle_force
    if f is not None and blocks.n_dof:
        ext = np.asarray(f(t), dtype=float)
        nv, nd = blocks.n_vehicles, blocks.n_dof
        if ext.ndim != 2 or ext.shape[0] != nv or ext.shape[1] not in (nd, blocks.n_reported):
            raise InputError(f"external_loads.vehicle_force: must return shape "
                             f"({nv}, {blocks.n_reported}), got {ext.shape}")
        F[:, :ext.shape[1]] += ext
    return F


def static_start(problem: VBIProblem, blocks: VehicleBlocks,
                 layout: ContactLayout) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Linear static state of every vehicle on the rigid approach at t = 0.

    Solves per vehicle ``K u = F + W λ``, ``Wᵀ u = r0`` and the quasi-static rate
    ``K u̇ = W λ̇``, ``Wᵀ u̇ = v r0'`` in one saddle-point solve
    (:func:`~vbi_exudyn.vehicles.statics.constrained_statics`); r0, r0' are the
    irregularity part of the rows and its slope at the t = 0 positions (zero with a
    run-in ramp). F includes the external vehicle loads at t = 0.

    Returns
    -------
    u, u_dot : (n_vehicles, n_dof) arrays
        Coordinates from the reference configuration [m, rad] and their rates.
    lam : (n_vehicles, n_rows) array
        Contact forces of the rows (rail on wheel) [N].
    """
    nv, nd, nr = blocks.n_vehicles, blocks.n_dof, blocks.n_rows
    u, ud, lam = np.zeros((nv, nd)), np.zeros((nv, nd)), np.zeros((nv, nr))
    if nr == 0:
        return u, ud, lam
    F = vehicle_external_force(problem, blocks, 0.0)
    x0 = layout.positions(0.0).reshape(-1)
    r = layout.irregularity(x0).reshape(nv, nr, 3)
    for j in range(nv):
        sol, lj = constrained_statics(
            blocks.K[j], blocks.W[j], np.column_stack([F[j], np.zeros(nd)]),
            np.column_stack([r[j, :, 0], layout.speed * r[j, :, 1]]))
        u[j], ud[j], lam[j] = sol[:, 0], sol[:, 1], lj[:, 0]
    return u, ud, lam


def point_dof_index(problem: VBIProblem) -> np.ndarray:
    """Full-model DOF index of every output point (6 per node: ux, uy, uz, rx, ry, rz)."""
    return np.array([6 * p.node + BRIDGE_DOFS.index(p.dof) for p in problem.bridge_points],
                    dtype=np.int64)


def modal_point_rows(problem: VBIProblem) -> np.ndarray:
    """Rows of Φ at the output points, shape (n_points, n_modes)."""
    idx = point_dof_index(problem)
    return problem.bridge.phi[idx] if idx.size else np.zeros((0, problem.bridge.n_modes))


def n_outputs(problem: VBIProblem) -> int:
    """Output points plus member outputs (the columns of :func:`output_matrix`)."""
    return len(problem.bridge_points) + len(problem.member_outputs)


def output_matrix(problem: VBIProblem) -> sp.csr_matrix:
    """Every bridge output as a row on the full DOFs, shape (n_points + n_members,
    n_dof): a 1 at the point's DOF (the output points first), then the weights of each
    member output (:class:`~vbi_exudyn.problem.MemberOutput`). A solver evaluates
    ``S u`` (full FE) or ``(S Φ) q`` (modal, :func:`modal_output_rows`)."""
    n_dof = problem.bridge.phi.shape[0]
    idx = point_dof_index(problem)
    rows = [np.arange(idx.size)] + [np.full(m.dofs.size, idx.size + k)
                                    for k, m in enumerate(problem.member_outputs)]
    cols = [idx] + [m.dofs for m in problem.member_outputs]
    vals = [np.ones(idx.size)] + [m.weights for m in problem.member_outputs]
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                 np.concatenate(cols))),
                         shape=(n_outputs(problem), n_dof))


def modal_output_rows(problem: VBIProblem) -> np.ndarray:
    """Rows of every output per modal coordinate, ``S Φ``, shape (n_outputs, n_modes)."""
    return np.asarray(output_matrix(problem) @ problem.bridge.phi)


def member_force_terms(problem: VBIProblem, blocks: VehicleBlocks, times: np.ndarray,
                       multipliers: np.ndarray, modal_basis: bool) -> np.ndarray:
    r"""What the member forces need beyond ``S u``, (n_t, n_members) [N, N m].

    1. **Element-load term** (every solver). Nodal displacements give the section forces
       of an element without loads on it. A member whose element lies along a rail line
       (:class:`~vbi_exudyn.problem.RailSegment`) carries the wheel loads directly; the
       clamped-beam forces of the loads on it are added
       (:func:`bridge_fem.member_forces.clamped_section_forces`): a point load at the
       contact, or with a rail foundation the load spread by its kernel,
       ``P g(x_c − x)`` (:class:`bridge_fem.track.RailFoundation`), integrated over the
       element (Gauss–Legendre, 16 points on each side of the section).
    2. **Static correction** (modal solvers, ``problem.member_static_correction``). The
       mode-displacement method converges slowly for section forces: a moment under a
       point load needs very many modes. The mode-acceleration method (Williams 1945;
       Craig & Kurdila, *Fundamentals of Structural Dynamics*, 2006, §14.2; Géradin &
       Rixen, *Mechanical Vibrations*, 2015, §4.5) adds the static response of the
       truncated modes to the loads at each time,

       .. math:: S u(t) \approx S \Phi q(t) + S \big(K^{-1} - \Phi \Omega^{-2}
                 \Phi^\mathsf T\big) f(t),

       exact in the quasi-static limit whatever the basis. With ``R = (K⁻¹ − Φ Ω⁻² Φᵀ)
       Sᵀ`` (one sparse factorisation of the FE stiffness, K symmetric) and the contact
       loads ``f(t) = −Bᵀ(t) λ(t)`` of the rows on the bridge (moving axle loads: their
       weights), the correction is ``−B_R(t)ᵀ λ(t)``, ``B_R`` the same rows on the
       columns of R: the rail tables of R through the same deck-end model
       (:meth:`~vbi_exudyn.problem.VBIProblem.contact_layout`). External bridge loads
       (wind) are given as modal forces only and get no correction.

    Parameters
    ----------
    problem : VBIProblem
    blocks : VehicleBlocks
    times : (n_t,) array
    multipliers : (n_t, n_rows) array
        Contact forces of the layout's rows [N] (ignored for moving axle loads).
    modal_basis : bool
        The bridge was integrated in its modal basis (term 2 applies).
    """
    members = problem.member_outputs
    n_t = times.size
    out = np.zeros((n_t, len(members)))
    correct = modal_basis and problem.member_static_correction
    segments = [(k, m.segment) for k, m in enumerate(members) if m.segment is not None]
    if not members or not (correct or segments):
        return out
    layout = problem.contact_layout(*_flexibility_tables(problem)) if correct else \
        problem.contact_layout()
    X = layout.positions(times).reshape(n_t, -1)
    if layout.n_rows == 0:       # moving axle loads: vertical, on the left rail line
        n = X.shape[1]
        force = np.broadcast_to(blocks.axle_loads.reshape(-1), (n_t, n))
        x_c, comp = X, np.zeros(n, dtype=np.int64)
        w_left, w_right = np.ones(n), np.zeros(n)
    else:
        force = multipliers
        x_c, comp = X[:, layout.row_axle], layout.row_component
        w_left, w_right = layout.row_left, layout.row_right
    force = np.where(layout.on_bridge(x_c), force, 0.0)              # (n_t, n)
    if correct:          # in blocks of steps: the rows are (steps, contacts, members)
        block = max(1, _ROWS_BLOCK_VALUES // max(1, force.shape[1] * len(members)))
        for k in range(0, n_t, block):
            B = layout.history_rows(X[k:k + block], n_derivatives=1)[0]
            out[k:k + block] -= np.einsum("tc,tcm->tm", force[k:k + block], B)
    # the force on the rail: −λ along Z (vertical rows) or Y (lateral rows)
    direction = np.where(comp[:, None] == 0, [0.0, 0.0, 1.0], [0.0, 1.0, 0.0])
    for j, seg in segments:
        weight = (w_left * seg.left + w_right * seg.right) * (direction @ np.asarray(seg.axis))
        if np.any(weight):
            unit = _element_load(seg, x_c, problem.rail_foundation)        # (n_t, n)
            out[:, j] -= np.sum(force * weight * unit, axis=1)
    return out


def _flexibility_tables(problem: VBIProblem) -> tuple[ModalRailTable, ModalRailTable]:
    """Rail tables of the residual flexibility ``R = (K⁻¹ − Φ Ω⁻² Φᵀ) Sᵀ`` of the member
    outputs (:func:`member_force_terms`)."""
    model = problem.fe_model
    assert model is not None  # VBIProblem requires it with member outputs
    K, _ = model.assemble()
    free = model.free_dofs
    S = output_matrix(problem)[len(problem.bridge_points):]          # (n_m, n_dof)
    flexible = np.zeros((model.n_dof, S.shape[0]))
    flexible[free] = spla.splu(reduce(K, free).tocsc()).solve(
        np.asarray(S[:, free].T.toarray()))
    phi = problem.bridge.phi
    R = flexible - phi @ ((phi.T @ S.T.toarray()) / problem.bridge.omega[:, None] ** 2)
    track = problem.track
    left = ModalRailTable.from_modes(track.left, R)
    right = left if track.right is track.left else ModalRailTable.from_modes(track.right, R)
    return left, right


#: rail-row values evaluated at once by member_force_terms (bounds its memory: 8 bytes each)
_ROWS_BLOCK_VALUES = 2_000_000
#: Gauss–Legendre points per side of the section for a load spread by a rail foundation
_SPREAD_POINTS = 16


def _element_load(seg: RailSegment, x_c: np.ndarray,
                  foundation: RailFoundation | None) -> np.ndarray:
    """Clamped-beam section force of ``seg`` per unit rail force at each contact x_c:
    a point load, or the load spread on the deck by ``foundation``."""
    if foundation is None:
        return clamped_section_forces(seg.length, seg.direction * (x_c - seg.x_i),
                                      seg.position, seg.component)
    gauss, weights = np.polynomial.legendre.leggauss(_SPREAD_POINTS)
    parts = []
    for lo, hi in ((0.0, seg.position), (seg.position, seg.length)):
        if hi > lo:
            a = lo + 0.5 * (hi - lo) * (gauss + 1.0)
            parts.append((a, 0.5 * (hi - lo) * weights))
    a = np.concatenate([p[0] for p in parts])
    w = np.concatenate([p[1] for p in parts])
    G = clamped_section_forces(seg.length, a, seg.position, seg.component)   # (n_q,)
    x_q = seg.x_i + seg.direction * a
    near = np.abs(x_c - seg.x_i) < foundation.reach + seg.length
    out = np.zeros(x_c.shape)
    g = foundation.kernel(x_c[near][:, None] - x_q[None, :])                 # (n, n_q)
    out[near] = g @ (w * G)
    return out


def carbody_acceleration(blocks: VehicleBlocks, u_tt: np.ndarray) -> np.ndarray:
    """Car-body point accelerations, (n_t, n_vehicles, 3, 2) [m/s²], from the vehicle
    accelerations (n_t, n_vehicles, n_dof) (:attr:`VehicleModel.carbody_rows`)."""
    return np.einsum("jpcd,tjd->tjpc", blocks.carbody_rows, u_tt)


class PhaseTimer:
    """Wall-clock time by phase: ``with timer("integration"): ...``; ``timer.times``."""

    def __init__(self) -> None:
        self.times: dict[str, float] = {}

    @contextmanager
    def __call__(self, phase: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        finally:
            self.times[phase] = self.times.get(phase, 0.0) + time.perf_counter() - start


def progress_bar(show: bool, total: int, name: str) -> tqdm | None:
    """A tqdm bar on stderr for ``total`` steps, or None."""
    if not show:
        return None
    return tqdm(total=total, file=sys.stderr, desc=name, unit="step", mininterval=0.5)


def assemble_result(problem: VBIProblem, layout: ContactLayout, blocks: VehicleBlocks, *,
                    solver: str, n_t: int, q: np.ndarray, q_t: np.ndarray,
                    q_tt: np.ndarray, point_displacement: np.ndarray,
                    point_acceleration: np.ndarray, u: np.ndarray, u_tt: np.ndarray,
                    multipliers: np.ndarray, drift: np.ndarray,
                    diagnostics: Diagnostics, modal_basis: bool = True) -> SimulationResult:
    """The :class:`SimulationResult` of a run (the first ``n_t`` output times).

    Parameters
    ----------
    point_displacement, point_acceleration : (n_t, n_outputs) arrays
        Every output of :func:`output_matrix` (points, then member outputs).
    modal_basis : bool
        The bridge was integrated in its modal basis: the member forces get the static
        correction of :func:`member_force_terms` if the problem asks for it (False: a
        full-FE solution); the element-load term is added in both cases.
    multipliers : (n_t, n_rows) array
        Contact forces of the layout's rows (rail on wheel) [N]; the wheel forces P, Q
        follow from :meth:`ContactLayout.wheel_forces`, plus the moving axle loads.
    u, u_tt : (n_t, n_vehicles, n_dof) arrays
        Vehicle coordinates and accelerations (the reported ones are kept).
    """
    times = problem.times[:n_t]
    n_p = len(problem.bridge_points)
    member = point_displacement[:, n_p:]
    if problem.member_outputs:
        member = member + member_force_terms(problem, blocks, times, multipliers,
                                             modal_basis)
    P, Q = layout.wheel_forces(multipliers)
    P = P + blocks.axle_loads[None, :, :, None]
    x = layout.positions(times)
    nr = blocks.n_reported
    return SimulationResult(
        solver=solver, time=np.array(times), modal_displacement=q, modal_velocity=q_t,
        modal_acceleration=q_tt,
        bridge_point_names=tuple(p.name for p in problem.bridge_points),
        bridge_displacement=np.ascontiguousarray(point_displacement[:, :n_p]),
        bridge_acceleration=np.ascontiguousarray(point_acceleration[:, :n_p]),
        member_force_names=tuple(m.name for m in problem.member_outputs),
        member_force_units=tuple(m.unit for m in problem.member_outputs),
        member_force=np.ascontiguousarray(member),
        vehicle_displacement=np.ascontiguousarray(u[..., :nr]),
        vehicle_acceleration=np.ascontiguousarray(u_tt[..., :nr]),
        carbody_acceleration=carbody_acceleration(blocks, u_tt),
        wheel_normal_force=np.ascontiguousarray(P), wheelset_lateral_force=Q,
        contact_x=x, on_bridge=problem.on_deck(x), constraint_drift=drift,
        static_wheel_load=problem.static_wheel_loads(),
        bridge_span=problem.track.x_end - problem.track.x_start,
        mode_frequency_hz=np.array(problem.bridge.frequencies_hz, dtype=float),
        mode_damping_ratio=np.array(problem.bridge.zeta, dtype=float),
        mode_class=tuple(problem.bridge.mode_class),
        point_mode_shapes=modal_point_rows(problem),
        **rail_mode_shapes((problem.track.left_table, problem.track.right_table)),
        scenario_text=problem.scenario_text, seed=problem.seed,
        wall_time=diagnostics.wall_time.get("integration", float("nan")),
        diagnostics=diagnostics)
