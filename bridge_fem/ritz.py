r"""Static-correction (load-dependent Ritz) vectors appended to a truncated modal basis.

A basis of the lowest modes Φ (mass-normalised, :math:`\Phi^T M \Phi = I`,
:math:`\Phi^T K \Phi = \Omega^2`) misses the quasi-static response of the truncated modes
to loads that act on the rails. :func:`static_correction_basis` adds a few vectors that
carry it, so that a modal solver reproduces the static deflection under any rail load
while the modal operator stays diagonal (the added vectors are ordinary modal coordinates
with "pseudo-frequencies" ω_r; no solver change).

Derivation
----------
1. Load space. A unit vertical force at position x on a rail line is the nodal load
   :math:`f(x) = W(x)^T`, the transpose of the rail row (:class:`~bridge_fem.track.RailLine`).
   The row is the Hermite combination :math:`W(x) = \sum_k N_k(x) E_k` of the rail's nodal
   value rows (:math:`w_k = u_{z,k}`) and slope rows (:math:`w'_k = -r_{y,k}`), the rows of
   :meth:`~bridge_fem.track.RailLine.nodal_matrices`. Every rail load therefore lies in
   the span of the columns of :math:`F = [E_k^T]` (2 n per rail and direction); the slope
   columns (nodal moments) are scaled by the rail-node spacing :math:`\ell_k` (the mean
   of the adjacent segment lengths) so that a unit force anywhere has coordinates of order
   one in every column (:math:`N_2, N_4 \le 4\ell/27`).
2. Residual flexibility. The exact static response is
   :math:`K^{-1} f = \Phi \Omega^{-2} \Phi^T f + G_r f` with the residual flexibility
   :math:`G_r = K^{-1} - \Phi\Omega^{-2}\Phi^T` (the flexibility of the truncated modes;
   the static correction of the mode-acceleration method, Craig & Kurdila, *Fundamentals
   of Structural Dynamics*, 2nd ed., Wiley 2006). The responses
   :math:`R = G_r F` are M-orthogonal to Φ, since :math:`\Phi^T M K^{-1} = \Omega^{-2}\Phi^T`,
   and K-orthogonal to Φ, since :math:`\Phi^T K = \Omega^2\Phi^T M`; numerically one
   Gram–Schmidt pass :math:`R \leftarrow R - \Phi\,\Phi^T M R` enforces the first.
3. Compression (the stated criterion). The Gram matrix of R in the energy norm is
   :math:`R^T K R = F^T G_r F` (because :math:`G_r K G_r = G_r`): the residual rail
   flexibility between the load columns [m/N]. Its eigenpairs :math:`(\lambda_i, v_i)`,
   λ descending, give the optimal rank-N approximation of :math:`R` in the energy norm
   and of the residual rail flexibility in the 2-norm (Eckart–Young). The vectors kept
   are :math:`R v_i/\sqrt{\lambda_i}` for the ``n_vectors`` largest λ_i; eigenvalues below
   :data:`RANK_TOLERANCE` × λ_1 are the null space of the load set (e.g. the value rows of
   supported nodes) and are never kept. With the N largest kept, the residual rail
   deflection left out under a load with column coordinates a is
   :math:`\sum_{i > N} \lambda_i (v_i^T a)\, v_i`, at most :math:`\lambda_{N+1} |a|^2` in
   its own coordinates; :attr:`StaticCorrection.captured` reports
   :math:`\sum_{i\le N}\lambda_i / \sum_i \lambda_i`.
4. Rayleigh–Ritz. On span[Φ, R_N] the projected stiffness and mass are block-diagonal
   (step 2): Φ stays as it is, and the small problem
   :math:`(R_N^T K R_N)\,y = \omega_r^2\,(R_N^T M R_N)\,y` gives the added vectors
   :math:`\Psi_r = R_N Y`, M-orthonormal and K-diagonal, with pseudo-frequencies
   :math:`\omega_r`. The augmented basis :math:`[\Phi, \Psi_r]` is the load-dependent Ritz
   idea (Wilson, Yuan & Dickens, *Dynamic analysis by direct superposition of Ritz
   vectors*, Earthq. Eng. Struct. Dyn. 10, 1982) started from the residual flexibility
   of the modal basis instead of from K⁻¹ f. Because the added vectors are M-orthogonal
   to the lowest n eigenvectors, their Rayleigh quotients are at least
   :math:`\omega_{n+1}^2` (Courant–Fischer): every ω_r lies above the highest kept mode, so
   the added coordinates come last and the frequencies stay ascending.
5. Static exactness. The static solution in the basis,
   :math:`u = [\Phi, \Psi_r]\,\mathrm{diag}(\omega^{-2})\,[\Phi, \Psi_r]^T f`, is the
   Galerkin projection of :math:`K^{-1} f` on the span; it equals :math:`K^{-1} f` for
   every rail load when all vectors of nonzero λ are kept, and misses the left-out part
   of step 3 otherwise.

Damping of the added coordinates
--------------------------------
The bridge's own damping model evaluated at ω_r
(:meth:`~bridge_fem.modal.ModalBridge.with_damping` on the augmented basis): for Rayleigh
damping C = α M + β K the projection :math:`\Psi^T C \Psi = \alpha I + \beta\,
\mathrm{diag}(\omega^2)` is exactly diagonal, so the added coordinates get
ζ_r = α/(2ω_r) + βω_r/2 (the same α, β: the anchor modes are unchanged), and the modal
solver damps them exactly as the full FE model with that C does; for constant modal
damping they get the same ζ. With stiffness-proportional damping ζ_r exceeds 1 for high
ω_r: such a coordinate is overdamped, as the FE model's high modes are.

Mode class: :data:`~bridge_fem.modal.STATIC_CORRECTION_CLASS` (``"static_correction"``).
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from bridge_fem.errors import FEModelError
from bridge_fem.modal import (
    STATIC_CORRECTION_CLASS,
    BridgeDamping,
    ModalBridge,
    rigid_translation,
)
from bridge_fem.model import FEModel
from bridge_fem.statics import reduce
from bridge_fem.track import RailLine

__all__ = ["StaticCorrection", "static_correction_basis", "rail_load_matrix",
           "RANK_TOLERANCE", "LOAD_DIRECTIONS"]

#: Eigenvalues of the residual rail flexibility below this fraction of the largest are
#: the null space of the load set and are never kept [-].
RANK_TOLERANCE = 1e-10
#: Rail load directions: the vertical or lateral rows of the rail lines.
LOAD_DIRECTIONS = ("vertical", "lateral")
#: Tolerance of the check that the given modes are mass-normalised for the model [-].
_MASS_NORMALISATION_TOLERANCE = 1e-6


@dataclass(frozen=True)
class StaticCorrection:
    """An augmented basis and the residual rail flexibility it was compressed from.

    Attributes
    ----------
    bridge : ModalBridge
        The modes followed by the added vectors (class ``"static_correction"``), damped by
        the damping model (module docstring).
    flexibility : (m,) array
        Eigenvalues λ of the residual rail flexibility :math:`F^T G_r F` [m/N], descending
        (m = number of load columns).
    n_added : int
        Number of vectors added (``n_vectors``, or the rank of the load set if smaller).
    """

    bridge: ModalBridge
    flexibility: np.ndarray
    n_added: int

    @property
    def captured(self) -> float:
        """Share of the residual rail flexibility (trace) carried by the added vectors [-]."""
        return _captured(self.flexibility, self.n_added)


def _node_spacing(rail: RailLine) -> np.ndarray:
    """Mean length of the rail segments adjacent to each node [m]."""
    steps = np.diff(rail.x)
    spacing = np.empty(rail.n_nodes)
    spacing[0], spacing[-1] = steps[0], steps[-1]
    spacing[1:-1] = 0.5 * (steps[:-1] + steps[1:])
    return spacing


def rail_load_matrix(rails: Sequence[RailLine],
                     directions: Sequence[str] = ("vertical",)) -> sp.csc_matrix:
    """Nodal loads spanning every unit rail load, (n_dof, m) sparse (module docstring, 1).

    Parameters
    ----------
    rails : sequence of RailLine
        The rail lines (of one model: the same ``n_dof``).
    directions : sequence of {'vertical', 'lateral'}
        The load directions.

    Returns
    -------
    scipy.sparse.csc_matrix
        Columns: per rail and direction the nodal value rows [N] and the slope rows scaled
        by the node spacing [N m], transposed.
    """
    if not rails:
        raise FEModelError("rails: at least one rail line is needed")
    directions = tuple(directions)
    if not directions or any(d not in LOAD_DIRECTIONS for d in directions) \
            or len(set(directions)) != len(directions):
        raise FEModelError(f"directions: distinct names from {LOAD_DIRECTIONS}, got "
                           f"{directions!r}")
    n_dof = rails[0].n_dof
    blocks = []
    for rail in rails:
        if not isinstance(rail, RailLine):
            raise FEModelError(f"rails: items must be RailLine, got {type(rail).__name__}")
        if rail.n_dof != n_dof:
            raise FEModelError(f"rails: rail {rail.name!r} has {rail.n_dof} DOFs, the first "
                               f"{n_dof}: not the same model")
        vertical, lateral = rail.nodal_matrices()
        scale = sp.diags(np.concatenate([np.ones(rail.n_nodes), _node_spacing(rail)]))
        for name, nodal in (("vertical", vertical), ("lateral", lateral)):
            if name in directions:
                blocks.append((scale @ nodal).T)
    return sp.hstack(blocks).tocsc()


def static_correction_basis(model: FEModel, modal: ModalBridge, rails: Sequence[RailLine],
                            n_vectors: int, directions: Sequence[str] = ("vertical",),
                            damping: BridgeDamping | None = None,
                            lumped_mass: bool = False) -> StaticCorrection:
    """The modal basis ``modal`` augmented by static-correction vectors for rail loads.

    Parameters
    ----------
    model : FEModel
        The FE model the modes belong to.
    modal : ModalBridge
        Its lowest modes, mass-normalised (:func:`~bridge_fem.modal.modal_analysis`).
    rails : sequence of RailLine
        The rail lines the loads move along (e.g. both rails of the loaded track).
    n_vectors : int
        Number of vectors to add, >= 1 (fewer if the load set has a smaller rank).
    directions : sequence of {'vertical', 'lateral'}
        Load directions (vertical rail forces by default).
    damping : BridgeDamping, optional
        Damping of the augmented basis; default ``modal.damping`` (module docstring).
    lumped_mass : bool
        As the modal analysis of ``modal`` (the mass matrix of the Ritz step).

    Returns
    -------
    StaticCorrection
        ``bridge``: ω, Φ of ``modal`` followed by the n_added pseudo-frequencies and
        vectors (M-orthonormal, K-diagonal); ``truncation.static_correction`` = n_added.

    Raises
    ------
    FEModelError
        ``n_vectors`` not an integer >= 1; ``modal`` not of this model (DOF count, mass
        normalisation) or already corrected; no damping model; a bad rail or direction.
    """
    if isinstance(n_vectors, bool) or not isinstance(n_vectors, (int, np.integer)) \
            or n_vectors < 1:
        raise FEModelError(f"n_vectors: must be an integer >= 1, got {n_vectors!r}")
    damping = modal.damping if damping is None else damping
    if damping is None:
        raise FEModelError("damping: modal has no damping model; give one")
    if modal.phi.shape[0] != model.n_dof:
        raise FEModelError(f"modal: {modal.phi.shape[0]} DOFs, the model has {model.n_dof}")
    if modal.truncation.static_correction:  # step 2 needs eigenvectors
        raise FEModelError(f"modal: already has {modal.truncation.static_correction} "
                           "static-correction vectors; start from the plain modal basis")
    F = rail_load_matrix(rails, directions)
    if F.shape[0] != model.n_dof:
        raise FEModelError(f"rails: {F.shape[0]} DOFs, the model has {model.n_dof}")
    K, M = model.assemble(lumped_mass=lumped_mass)
    free = model.free_dofs
    K_ff, M_ff = reduce(K, free), reduce(M, free)
    phi = modal.phi[free]
    gram = phi.T @ (M_ff @ phi)
    deviation = float(np.abs(gram - np.eye(modal.n_modes)).max())
    if deviation > _MASS_NORMALISATION_TOLERANCE:
        raise FEModelError(f"modal: the modes are not mass-normalised for this model "
                           f"(max |PhiT M Phi - I| = {deviation:.3g})")
    F_f = F[free].toarray()
    # 2. residual flexibility applied to the loads, M-orthogonal to the modes
    static = spla.splu(K_ff.tocsc()).solve(F_f)
    R = static - phi @ ((phi.T @ F_f) / modal.omega[:, None] ** 2)
    R -= phi @ (phi.T @ (M_ff @ R))
    # 3. compression by the eigenpairs of the residual rail flexibility R^T K R
    KR = K_ff @ R
    flex = R.T @ KR
    flex = 0.5 * (flex + flex.T)
    lam, V = np.linalg.eigh(flex)
    lam, V = lam[::-1], V[:, ::-1]
    rank = int(np.count_nonzero(lam > RANK_TOLERANCE * lam[0])) if lam[0] > 0 else 0
    n_added = min(int(n_vectors), rank)
    if n_added == 0:
        raise FEModelError("rails: the rail loads have no residual flexibility (every "
                           "load is carried by the modes or by the supports)")
    R_N = R @ (V[:, :n_added] / np.sqrt(lam[:n_added]))
    # 4. Rayleigh-Ritz on span R_N (decoupled from the modes, step 2)
    K_r = R_N.T @ (K_ff @ R_N)
    M_r = R_N.T @ (M_ff @ R_N)
    omega2, Y = sla.eigh(0.5 * (K_r + K_r.T), 0.5 * (M_r + M_r.T))
    added = R_N @ Y
    added /= np.sqrt(np.einsum("ij,ij->j", added, M_ff @ added))
    pivot = np.argmax(np.abs(added), axis=0)  # deterministic sign, as the eigen solution
    added *= np.sign(added[pivot, np.arange(n_added)])
    omega_r = np.sqrt(omega2)

    phi_added = np.zeros((model.n_dof, n_added))
    phi_added[free] = added
    M_added = M @ phi_added
    effective = np.stack([(rigid_translation(model.n_dof, d) @ M_added) ** 2
                          for d in range(3)], axis=1)
    names = " and ".join(directions)
    f_added = omega_r / (2 * math.pi)
    truncation = dataclasses.replace(
        modal.truncation, n_modes=modal.n_modes + n_added,
        highest_frequency_hz=float(f_added[-1]), static_correction=n_added,
        rule=(f"{modal.truncation.rule} + {n_added} static-correction vectors ({names} "
              f"loads on {len(rails)} rail(s), "
              f"{100 * _captured(lam, n_added):.4g} % of the residual rail flexibility; "
              f"pseudo-frequencies {f_added[0]:.4g}-{f_added[-1]:.4g} Hz)"))
    augmented = ModalBridge(
        omega=np.concatenate([modal.omega, omega_r]),
        phi=np.concatenate([modal.phi, phi_added], axis=1),
        zeta=np.zeros(modal.n_modes + n_added), rayleigh_alpha=math.nan,
        rayleigh_beta=math.nan,
        mode_class=tuple(modal.mode_class) + (STATIC_CORRECTION_CLASS,) * n_added,
        effective_mass=np.concatenate([modal.effective_mass, effective]),
        total_mass=modal.total_mass, truncation=truncation)
    return StaticCorrection(augmented.with_damping(damping), lam, n_added)


def _captured(lam: np.ndarray, n: int) -> float:
    """Share of the positive eigenvalues ``lam`` in the first ``n`` [-]."""
    total = float(lam[lam > 0].sum())
    return float(lam[:n].sum()) / total if total > 0 else 1.0

