r"""Element end forces and section forces of chosen beam and truss elements, for a static
displacement field or by mode superposition.

Everything is linear in the nodal displacements, so each element's end forces are one
(12 × 12) operator applied to its global nodal DOFs:

.. math:: f_e = k_e\,B_e\,u_e, \qquad B_e = \Lambda_e T_e,

``k_e`` the local stiffness at the beam ends, ``Λ_e`` the global → local rotation of the
four 3-vectors, ``T_e`` the rigid-offset matrix (node → beam end), see
:mod:`bridge_fem.elements.beam`. For a truss ``N = (E A / L)\, n · (u_j − u_i)``
(Przemieniecki 1968, ch. 5; Cook et al. 2002, ch. 2).

Mode superposition
------------------
With the mass-normalised mode shapes Φ (:attr:`bridge_fem.modal.ModalBridge.phi`, all
DOFs, zeros at supports) the displacement is ``u(t) = Σ_i φ_i q_i(t)``; by linearity the
element forces are

.. math:: F(t) = \sum_i q_i(t)\,F_i, \qquad F_i = k_e B_e\,\varphi_{i,e},

the "modal end forces" :func:`modal_element_forces` (:func:`modal_truss_axial_forces`),
combined by :func:`superpose`. With *all* modes of the model and the static modal
coordinates ``q_i = φ_iᵀ F / ω_i²`` this reproduces the static forces exactly; with a
truncated basis it is the mode-displacement method, whose force error (slow convergence
of moments and shears) can be removed by a static correction (not provided here).

Sign conventions
----------------
*End forces* (:func:`element_end_forces`): the forces and moments the NODES EXERT ON THE
ELEMENT ends, components in the element's local axes (x from end i to end j, y, z as in
:func:`bridge_fem.elements.beam.beam_local_axes`), ordered ``(N, Vy, Vz, T, My, Mz)``
at end i (columns 0–5) then end j (6–11) [N, N·m]. Axial tension gives
``f[:, 6] = −f[:, 0] > 0``. :func:`end_forces_to_global` turns them into global
components at the NODES (the rigid offsets carry the moment ``d × F``).

*Section forces* (:func:`section_forces`): the stress resultants at a cut, acting on the
part of the element on the side of end i from the part on the side of end j (the
"positive face", normal +x), vector components in local axes, ordered
:data:`SECTION_COMPONENTS` = ``(N, Vy, Vz, T, My, Mz)``. ``N > 0`` is tension; the
bending stress is ``σ_x = N/A + My z / Iy − Mz y / Iz``; equilibrium of a load-free
segment gives ``dMy/dx = Vz`` and ``dMz/dx = −Vy``. Hence at end i the section force is
``−f_i`` and at end j ``+f_j``. For a girder along +X with ``ref_vector = (0, 0, 1)``
(local z up) a SAGGING moment is ``My < 0``, and left of a downward point load on a
simply supported span ``Vz = −P b / L`` (the upward reaction, with the positive-face sign).

Element loads
-------------
Only forces derived from nodal displacements are included. Loads applied along the
element (self-weight, a distributed line load) would add the fixed-end forces and a
parabolic moment between the ends; they are NOT part of the modal forces: the section
forces here are linear in the position along the element (the exact moment of a beam
without element loads, whose shear, axial force and torque are constant). Loads given
as nodal forces (the lumped equivalent of a distributed load) are fully included.

Everything is vectorised over the chosen elements (and modes / time steps).
Units: SI, N and N·m.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from bridge_fem.assembly import element_dofs
from bridge_fem.elements.beam import beam_end_forces, beam_local_axes
from bridge_fem.elements.truss import truss_axes
from bridge_fem.errors import FEModelError
from bridge_fem.model import ElementGroup, FEModel

#: Order of the six components of an end force or a section force.
SECTION_COMPONENTS = ("N", "Vy", "Vz", "T", "My", "Mz")

__all__ = ["SECTION_COMPONENTS", "element_end_forces", "truss_axial_forces",
           "modal_element_forces", "modal_truss_axial_forces", "superpose",
           "section_forces", "beam_lengths", "end_forces_to_global", "end_force_operator",
           "truss_axial_operator", "section_functionals", "element_at", "SectionFunctionals",
           "clamped_section_forces"]


# --------------------------------------------------------------------------- helpers
def _find(model: FEModel, group: ElementGroup | str) -> ElementGroup:
    """The group (by name: the model's group of that name)."""
    if isinstance(group, str):
        found = [g for g in model.groups if g.name == group]
        if not found:
            raise FEModelError(f"no element group {group!r}; the model has "
                               f"{[g.name for g in model.groups]}")
        group = found[0]
    return group


def _group(model: FEModel, group: ElementGroup | str, kind: str) -> ElementGroup:
    group = _find(model, group)
    if group.kind != kind:
        hint = (" (use truss_axial_forces)" if group.kind == "truss" else
                " (use element_end_forces)" if group.kind == "beam" else "")
        raise FEModelError(f"group {group.name!r} holds {group.kind} elements, "
                           f"expected {kind}{hint}")
    return group


def _line_group(model: FEModel, group: ElementGroup | str) -> ElementGroup:
    """A truss group, or else a beam group (shells are refused as :func:`_group` does)."""
    found = _find(model, group)
    return _group(model, found, "truss" if found.kind == "truss" else "beam")


def _elements(group: ElementGroup, elements: ArrayLike | None) -> np.ndarray:
    """0-based element indices within the group (None: all)."""
    if elements is None:
        return np.arange(group.n_elements)
    idx = np.atleast_1d(np.asarray(elements))
    if idx.ndim != 1 or not np.issubdtype(idx.dtype, np.integer):
        raise FEModelError(f"group {group.name!r}: elements must be a 1D array of integer "
                           f"indices, got {np.asarray(elements)!r}")
    bad = idx[(idx < -group.n_elements) | (idx >= group.n_elements)]
    if bad.size:
        raise FEModelError(f"group {group.name!r}: element {int(bad[0])} does not exist "
                           f"(the group has {group.n_elements})")
    return np.asarray(idx % group.n_elements, dtype=np.int64)


def _displacements(model: FEModel, u: ArrayLike, dofs: np.ndarray) -> np.ndarray:
    """Element DOF values: u (n_dof,) → (n_el, 12); u (n_dof, m) → (m, n_el, 12)."""
    u = np.asarray(u, dtype=float)
    if u.ndim not in (1, 2) or u.shape[0] != model.n_dof:
        raise FEModelError(f"displacements must have shape ({model.n_dof},) or "
                           f"({model.n_dof}, n_modes) (all DOFs), got {u.shape}")
    if u.ndim == 1:
        return u[dofs]
    return np.moveaxis(u[dofs], -1, 0)


def _beam_args(model: FEModel, group: ElementGroup, idx: np.ndarray) -> dict[str, Any]:
    mat, sec = group.material, group.section
    assert group.ref_vector is not None and group.offset_i is not None \
        and group.offset_j is not None  # add_beams always sets them
    s: Any = sec
    return dict(xyz=model.nodes[group.connectivity[idx]], ref_vector=group.ref_vector[idx],
                E=mat.E, G=mat.G, area=s.area, Iy=s.Iy, Iz=s.Iz, J=s.J,
                shear_area_y=s.shear_area_y, shear_area_z=s.shear_area_z,
                offset_i=group.offset_i[idx], offset_j=group.offset_j[idx])


# --------------------------------------------------------------------------- operators
def end_force_operator(model: FEModel, group: ElementGroup | str,
                       elements: ArrayLike | None = None) -> np.ndarray:
    """The (n_el, 12, 12) matrices ``S = k_local Λ T`` with ``f = S u_e`` (beams).

    ``u_e`` are the element's global nodal DOFs (``u[element_dofs]``); ``f`` the end
    forces of :func:`element_end_forces`. Built column by column from
    :func:`bridge_fem.elements.beam.beam_end_forces` with unit displacements.
    """
    g = _group(model, group, "beam")
    idx = _elements(g, elements)
    args = _beam_args(model, g, idx)
    eye = np.eye(12)
    cols = [beam_end_forces(u=np.broadcast_to(eye[k], (idx.size, 12)), **args)
            for k in range(12)]  # twelve unit DOFs, each vectorised over the elements
    return np.stack(cols, axis=-1)


def truss_axial_operator(model: FEModel, group: ElementGroup | str,
                         elements: ArrayLike | None = None) -> np.ndarray:
    """The (n_el, 12) rows ``s`` with the axial force ``N = s · u_e`` (trusses)."""
    g = _group(model, group, "truss")
    idx = _elements(g, elements)
    n, L = truss_axes(model.nodes[g.connectivity[idx]])
    s: Any = g.section
    ea_l = np.broadcast_to(np.asarray(g.material.E * np.asarray(s.area), dtype=float),
                           (idx.size,)) / L
    row = np.zeros((idx.size, 12))
    row[:, 0:3] = -ea_l[:, None] * n
    row[:, 6:9] = ea_l[:, None] * n
    return row


# --------------------------------------------------------------------------- forces
def element_end_forces(model: FEModel, group: ElementGroup | str,
                       elements: ArrayLike | None, u: ArrayLike) -> np.ndarray:
    """Local end forces of beam elements, (n_el, 12).

    Parameters
    ----------
    model : FEModel
    group : ElementGroup or str
        A beam group of ``model`` (or its name).
    elements : int array or None
        0-based element indices within the group (None: every element).
    u : (n_dof,) array
        Global displacements, all DOFs (e.g. from :func:`bridge_fem.statics.solve_static`).

    Returns
    -------
    (n_el, 12) array: ``(N, Vy, Vz, T, My, Mz)`` at end i, then at end j, the forces the
    nodes exert on the element, in local axes [N, N·m] (module docstring).
    """
    g = _group(model, group, "beam")
    idx = _elements(g, elements)
    u_e = _displacements(model, u, element_dofs(g.connectivity[idx]))
    if u_e.ndim != 2:
        raise FEModelError("element_end_forces takes one displacement vector (n_dof,); "
                           "use modal_element_forces for several")
    return beam_end_forces(u=u_e, **_beam_args(model, g, idx))


def truss_axial_forces(model: FEModel, group: ElementGroup | str,
                       elements: ArrayLike | None, u: ArrayLike) -> np.ndarray:
    """Axial forces N (n_el,) of truss elements [N], tension positive.

    ``N = (E A / L) n · (u_j − u_i)``, ``n`` the unit vector from node i to node j.
    """
    g = _group(model, group, "truss")
    idx = _elements(g, elements)
    u_e = _displacements(model, u, element_dofs(g.connectivity[idx]))
    if u_e.ndim != 2:
        raise FEModelError("truss_axial_forces takes one displacement vector (n_dof,); "
                           "use modal_truss_axial_forces for several")
    return np.einsum("ni,ni->n", truss_axial_operator(model, g, idx), u_e)


def modal_element_forces(model: FEModel, group: ElementGroup | str,
                         elements: ArrayLike | None, phi: ArrayLike) -> np.ndarray:
    """End forces of each mode shape, (n_modes, n_el, 12).

    ``phi`` is (n_dof, n_modes), all DOFs (:attr:`~bridge_fem.modal.ModalBridge.phi`);
    the result ``F_i`` per unit modal coordinate [N/√kg, N·m/√kg for mass-normalised
    modes], so that ``F(t) = Σ_i q_i(t) F_i`` (:func:`superpose`).
    """
    g = _group(model, group, "beam")
    idx = _elements(g, elements)
    phi = np.asarray(phi, dtype=float)
    if phi.ndim == 1:
        phi = phi[:, None]
    u_e = _displacements(model, phi, element_dofs(g.connectivity[idx]))  # (m, n_el, 12)
    return np.einsum("nij,mnj->mni", end_force_operator(model, g, idx), u_e)


def modal_truss_axial_forces(model: FEModel, group: ElementGroup | str,
                             elements: ArrayLike | None, phi: ArrayLike) -> np.ndarray:
    """Axial force of each mode shape, (n_modes, n_el), tension positive."""
    g = _group(model, group, "truss")
    idx = _elements(g, elements)
    phi = np.asarray(phi, dtype=float)
    if phi.ndim == 1:
        phi = phi[:, None]
    u_e = _displacements(model, phi, element_dofs(g.connectivity[idx]))
    return np.einsum("ni,mni->mn", truss_axial_operator(model, g, idx), u_e)


def superpose(modal_forces: ArrayLike, q: ArrayLike) -> np.ndarray:
    """Force histories ``F(t) = Σ_i q_i(t) F_i``.

    Parameters
    ----------
    modal_forces : (n_modes, ...) array
        From :func:`modal_element_forces` (n_modes, n_el, 12) or
        :func:`modal_truss_axial_forces` (n_modes, n_el).
    q : (n_t, n_modes) or (n_modes,) array
        Modal coordinates (one row per time step or load case).

    Returns
    -------
    (n_t, ...) array, or (...) for a 1D ``q``.
    """
    F = np.asarray(modal_forces, dtype=float)
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != F.shape[:1] or q.ndim not in (1, 2):
        raise FEModelError(f"q must have shape (n_t, {F.shape[0]}) or ({F.shape[0]},), "
                           f"got {q.shape}")
    return np.tensordot(q, F, axes=([-1], [0]))


# --------------------------------------------------------------------------- sections
def beam_lengths(model: FEModel, group: ElementGroup | str,
                 elements: ArrayLike | None = None) -> np.ndarray:
    """Lengths (n_el,) [m] between the beam ends (nodes + rigid offsets)."""
    g = _group(model, group, "beam")
    idx = _elements(g, elements)
    a = _beam_args(model, g, idx)
    ends = a["xyz"] + np.stack([a["offset_i"], a["offset_j"]], axis=1)
    return np.asarray(np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1))


def section_forces(end_forces: ArrayLike, xi: ArrayLike = 0.0) -> np.ndarray:
    """Section forces at the relative position ``xi`` along beam elements.

    Parameters
    ----------
    end_forces : (..., n_el, 12) array
        End forces from :func:`element_end_forces`, :func:`modal_element_forces` or
        :func:`superpose`.
    xi : float or (n_el,) array
        Position along each element, 0 at end i, 1 at end j (multiply by
        :func:`beam_lengths` for metres from end i).

    Returns
    -------
    (..., n_el, 6) array ``(N, Vy, Vz, T, My, Mz)`` in the positive-face convention
    (module docstring): ``−f_i`` at ``xi = 0``, ``f_j`` at ``xi = 1``, linear between,
    which is exact for an element without element loads (the moments are linear, the
    other components constant). Distributed element loads such as self-weight are not
    included.
    """
    f = np.asarray(end_forces, dtype=float)
    if f.ndim < 2 or f.shape[-1] != 12:
        raise FEModelError(f"end_forces must have shape (..., n_el, 12), got {f.shape}")
    xi = np.asarray(xi, dtype=float)
    if xi.ndim > 1 or (xi.ndim == 1 and xi.shape[0] != f.shape[-2]):
        raise FEModelError(f"xi must be a scalar or have shape ({f.shape[-2]},), "
                           f"got {xi.shape}")
    if np.any((xi < 0.0) | (xi > 1.0)):
        raise FEModelError("xi must lie in [0, 1] (0 at end i, 1 at end j)")
    w = xi[..., None] if xi.ndim == 1 else xi
    return np.asarray(-(1.0 - w) * f[..., 0:6] + w * f[..., 6:12])


def end_forces_to_global(model: FEModel, group: ElementGroup | str,
                         elements: ArrayLike | None, end_forces: ArrayLike) -> np.ndarray:
    """Local end forces (..., n_el, 12) → forces on the element at the NODES in global
    axes (..., n_el, 12), node-wise ``(Fx, Fy, Fz, Mx, My, Mz)``.

    ``F_node = Rᵀ F_end``, ``M_node = Rᵀ M_end + d × F_node`` (``d`` the rigid offset from
    node to beam end), i.e. ``Tᵀ Λᵀ f``. Summing them over the elements meeting at a node
    gives the force the node exerts on the structure's elements: the applied nodal load at
    a free node (equilibrium), the applied load plus the support reaction at a support.
    """
    g = _group(model, group, "beam")
    idx = _elements(g, elements)
    f = np.asarray(end_forces, dtype=float)
    if f.shape[-2:] != (idx.size, 12):
        raise FEModelError(f"end_forces must have shape (..., {idx.size}, 12), got {f.shape}")
    a = _beam_args(model, g, idx)
    ends = a["xyz"] + np.stack([a["offset_i"], a["offset_j"]], axis=1)
    R = beam_local_axes(ends, a["ref_vector"])  # rows: local axes; Rᵀ local → global
    blocks = f.reshape(f.shape[:-1] + (4, 3))
    glob = np.einsum("nji,...nbj->...nbi", R, blocks)
    for b, d in ((0, a["offset_i"]), (2, a["offset_j"])):
        glob[..., b + 1, :] += np.cross(d, glob[..., b, :])
    return np.asarray(glob.reshape(f.shape))


# --------------------------------------------------------------------------- functionals
@dataclass(frozen=True, eq=False)
class SectionFunctionals:
    """Section forces of chosen elements as linear functionals of the nodal displacements.

    Row ``k`` is ``S_k(u) = weights[k] · u[dofs[k]]``: one section-force component of one
    element at one position, exactly as :func:`section_forces` of
    :func:`element_end_forces` (beams) or :func:`truss_axial_forces` (trusses) give it.
    Being linear, the same row applied to a mode shape gives that mode's section force
    (``weights · phi[dofs]``), so a solver evaluates it like a displacement output.

    Attributes
    ----------
    dofs : (n, 12) int array
        Global DOF indices of the element's two nodes.
    weights : (n, 12) array
        Weights [N/m, N/rad; N·m/m, N·m/rad].
    components : tuple of str
        The component of each row (:data:`SECTION_COMPONENTS`).
    """

    dofs: np.ndarray
    weights: np.ndarray
    components: tuple[str, ...]

    def __call__(self, u: ArrayLike) -> np.ndarray:
        """Values (n,) for displacements u (n_dof,), or (n, m) for u (n_dof, m)."""
        u = np.asarray(u, dtype=float)
        return np.einsum("nk,nk...->n...", self.weights, u[self.dofs])


def section_functionals(model: FEModel, group: ElementGroup | str, elements: ArrayLike,
                        xi: ArrayLike, components: ArrayLike) -> SectionFunctionals:
    """The section-force functionals of one component per element (vectorised).

    Parameters
    ----------
    model : FEModel
    group : ElementGroup or str
        A beam or truss group of ``model``.
    elements : (n,) int array
        0-based element indices within the group (repeat an index for more components).
    xi : float or (n,) array
        Position along each element, 0 at end i, 1 at end j (beams; trusses have one
        constant axial force and ignore it).
    components : (n,) str array
        One of :data:`SECTION_COMPONENTS` per row (trusses: ``"N"`` only), in the
        positive-face convention of :func:`section_forces`.

    Returns
    -------
    SectionFunctionals
    """
    g = _line_group(model, group)
    idx = _elements(g, elements)
    comps = tuple(str(c) for c in np.atleast_1d(np.asarray(components)))
    if len(comps) != idx.size:
        raise FEModelError(f"group {g.name!r}: need one component per element, got "
                           f"{len(comps)} for {idx.size}")
    allowed = ("N",) if g.kind == "truss" else SECTION_COMPONENTS
    bad = [c for c in comps if c not in allowed]
    if bad:
        raise FEModelError(f"group {g.name!r} ({g.kind} elements): component {bad[0]!r} "
                           f"is not one of {list(allowed)}")
    dofs = element_dofs(g.connectivity[idx])
    if g.kind == "truss":
        return SectionFunctionals(dofs, truss_axial_operator(model, g, idx), comps)
    xi = np.broadcast_to(np.asarray(xi, dtype=float), (idx.size,))
    if np.any((xi < 0.0) | (xi > 1.0)):
        raise FEModelError("xi must lie in [0, 1] (0 at end i, 1 at end j)")
    S = end_force_operator(model, g, idx)                      # (n, 12, 12)
    c = np.array([SECTION_COMPONENTS.index(name) for name in comps])
    rows = np.arange(idx.size)
    weights = -(1.0 - xi)[:, None] * S[rows, c] + xi[:, None] * S[rows, 6 + c]
    return SectionFunctionals(dofs, weights, comps)


def element_at(model: FEModel, group: ElementGroup | str, x: float,
               y: float = 0.0) -> tuple[int, float]:
    """The element of a group at plan position (x, y) and the position along it.

    Beams: among the elements whose end nodes span ``x`` (in X), the one whose midpoint
    is nearest to ``(x, y)`` in plan; ``xi`` where it crosses ``x`` (0.5 for an element
    across the deck, whose ends have one X). Trusses (hangers): the element whose
    midpoint is nearest to ``(x, y)`` in plan, ``xi = 0.5``.

    Returns
    -------
    (element, xi) : (int, float)
        0-based index within the group and the relative position along it.

    Raises
    ------
    FEModelError
        No beam element of the group spans ``x`` (its X range is named).
    """
    g = _line_group(model, group)
    ends = model.nodes[g.connectivity][:, :, :2]               # (n_el, 2, 2) plan x, y
    mid = ends.mean(axis=1)
    distance = np.hypot(mid[:, 0] - x, mid[:, 1] - y)
    if g.kind == "truss":
        k = int(np.argmin(distance))
        return k, 0.5
    lo, hi = ends[:, :, 0].min(axis=1), ends[:, :, 0].max(axis=1)
    tol = 1e-9 * max(1.0, float(np.abs(ends[:, :, 0]).max()))
    spans = np.flatnonzero((lo - tol <= x) & (x <= hi + tol))
    if spans.size == 0:
        raise FEModelError(f"group {g.name!r}: no element spans x = {x:g} m (the group "
                           f"lies at x = {lo.min():g}..{hi.max():g} m)")
    k = int(spans[np.argmin(distance[spans])])
    x_i, x_j = ends[k, 0, 0], ends[k, 1, 0]
    xi = 0.5 if abs(x_j - x_i) <= tol else float(np.clip((x - x_i) / (x_j - x_i), 0, 1))
    return k, xi


def clamped_section_forces(length: float, a: ArrayLike, s: float,
                           component: str) -> np.ndarray:
    r"""Section force at ``s`` of a beam clamped at both ends under a unit transverse
    point force at ``a`` (the element-load term of a loaded element).

    The section forces of an element are those of its nodal displacements
    (:func:`section_forces`) plus the forces of the loads ON it with both ends held
    fixed (the fixed-end solution; Przemieniecki 1968, §5.10; any frame-analysis text).
    For a unit force at ``a`` (``b = ℓ − a``) in local +z the clamped beam has the end
    moment and shear (sagging positive, upward force ``P = −1``)

    .. math:: M_i = -P\,a b^2/\ell^2, \qquad R_i = P\,b^2 (3a + b)/\ell^3,
              \qquad M(s) = M_i + R_i s - P\langle s - a\rangle,

    and in the positive-face convention of :func:`section_forces` ``My = −M``,
    ``Vz = −(R_i − P H(s − a))`` (so that ``dMy/dx = Vz``); a unit force in local +y
    gives ``Mz = +M`` and ``Vy = −(R_i − P H(s − a))`` (``dMz/dx = −Vy``). Axial force
    and torque are not produced by a transverse force on the axis (0).

    Parameters
    ----------
    length : float
        Element length ℓ [m], > 0.
    a : array_like
        Load positions from end i [m]; outside [0, ℓ] the load is not on the element (0).
    s : float
        Section position from end i [m], in [0, ℓ].
    component : str
        One of :data:`SECTION_COMPONENTS`; the load is in local z for ``Vz``, ``My``
        and in local y for ``Vy``, ``Mz``.

    Returns
    -------
    array, shape of ``a``
        Section force per unit force [N/N, N·m/N].
    """
    if component not in SECTION_COMPONENTS:
        raise FEModelError(f"component must be one of {SECTION_COMPONENTS}, got "
                           f"{component!r}")
    a = np.asarray(a, dtype=float)
    ell = float(length)
    on = (a >= 0.0) & (a <= ell)
    if component in ("N", "T"):
        return np.zeros_like(a)
    P = -1.0                                  # unit force in the local +axis, downward P
    b = ell - a
    M_i = -P * a * b ** 2 / ell ** 2
    R_i = P * b ** 2 * (3.0 * a + b) / ell ** 3
    past = s > a                              # the section lies beyond the load
    moment = M_i + R_i * s - P * np.where(past, s - a, 0.0)
    shear = -(R_i - P * past)
    value = {"My": -moment, "Vz": shear, "Mz": moment, "Vy": shear}[component]
    return np.where(on, value, 0.0)
