r"""Comparison of our modes with OpenSees': MAC pairing, subspace MAC, shell energy.

:func:`cross_check` runs the whole check on a model: the convention-matched copy
(:func:`bridge_fem.validation.opensees.convention_matched_model`), our modes, OpenSees'
modes (:func:`bridge_fem.validation.opensees.opensees_modes`, needs openseespy) and the
table of :func:`compare_modes`. The mass conventions matched before the comparison are
described in :mod:`bridge_fem.validation.opensees`; the differences left are these.

Genuine formulation differences (not matched)
---------------------------------------------
* **Shell membrane.** Ours is QM6 (Wilson incompatible modes, Taylor's correction) plus a
  Hughes–Brezzi drilling penalty γ = G; OpenSees' ShellMITC4 membrane is the bilinear
  quad with its own drilling stiffness. On a single element the in-plane (u, v) blocks
  differ by ~4 % and the drilling blocks by ~8 % (of the largest entry). The bilinear quad
  is stiffer in in-plane bending, so in-plane (lateral) deck modes and composite modes
  come out higher in OpenSees (0.1 % on the arch bridge, up to 1.5 % on the coarse deck
  example).
* **Drilling.** Where beams hang below the slab on vertical offsets, their rotation about
  the vertical axis is the deck node's drilling rotation, so the fictitious drilling
  stiffness carries real load: in the deck example's first torsional mode a fifth of the
  strain energy sits in the drilling term, and that frequency moves from 3.46 to 4.38 to
  5.00 Hz for drilling penalties 1e-4 G, G and 10 G (this mode shows the largest
  difference to OpenSees, 1.5 %). On the arch bridge the drilling share is at most 1.3 %
  and its torsional modes move by about 1 % between penalties G and 10 G.
* **Shell bending** (MITC4 in both) is identical on rectangular elements (1e-16), but
  differs on distorted quads (3 % of the largest entry for a trapezoid-like element).
* Beams, trusses and offsets have no formulation difference once the conventions above
  are matched.

The share of each mode's strain energy stored in shell elements,
:func:`shell_energy_fraction`, says how much a mode can feel the shell difference: to
first order δf/f ≈ ½ s ε for a shell-energy share s and a relative shell-stiffness
difference ε. With ε ≤ 8 % (the largest single-element block difference) a mode with
s < 0.25 cannot move by 1 % because of the shells; the test gives the modes with
s ≥ 0.25 a 2 % frequency tolerance and all others 1 %.

Mode pairing
------------
:func:`compare_modes` pairs our modes one-to-one with OpenSees modes so that the summed
MAC is largest (for well-separated modes: the partner of largest MAC). The MAC is
**mass-weighted with the mass matrix of the matched model** (all DOFs),

.. math:: \mathrm{MAC}(a, b) = \frac{(a^T M b)^2}{(a^T M a)(b^T M b)},

which is the cross-orthogonality of the two bases: two different modes of the same
model have MAC = 0 even when their translations look alike. Without a mass matrix the
plain MAC on the translational DOFs of the model's nodes is used. A pair of modes with
(nearly) equal frequencies spans a plane in which each code may pick any basis; for
those the table also shows the *subspace* MAC (the part of our mode that lies in the span
of the OpenSees modes paired with its cluster or within ``cluster_tol`` of its
frequencies).

Results (openseespy 3.7.1.2, first 20 modes, rigid links, matched conventions): the
beam/truss examples agree to 1e-10 in frequency and MAC = 1 to 1e-12 (the same discrete
problem); the arch bridge to 0.11 % with MAC ≥ 0.9999; the coarse shell deck to 1.5 %
(MAC ≥ 0.998, subspace MAC 1.000 for one near-repeated lateral pair).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linear_sum_assignment

from bridge_fem.assembly import DOF_PER_NODE, assemble, element_dofs
from bridge_fem.elements.shell import shell_matrices
from bridge_fem.errors import FEModelError
from bridge_fem.modal import ModalBridge, modal_analysis
from bridge_fem.model import FEModel
from bridge_fem.sections import ShellSection
from bridge_fem.validation.opensees import OpenSeesModes, convention_matched_model, opensees_modes

__all__ = ["shell_energy_fraction", "mac_matrix", "subspace_share", "ModeComparison",
           "compare_modes", "convention_effects", "cross_check"]

def shell_energy_fraction(model: FEModel, phi: np.ndarray) -> np.ndarray:
    """Share of each mode's strain energy stored in shell elements, (n_modes,) in [0, 1]."""
    K, _ = FEModel.assemble(model)
    total = np.einsum("ij,ij->j", phi, K @ phi)
    shell = np.zeros_like(total)
    for g in model.groups:
        if g.kind != "shell":
            continue
        mat = g.material
        section = g.section
        if not isinstance(section, ShellSection):
            raise FEModelError(f"group {g.name!r}: expected a ShellSection")
        k, _ = shell_matrices(model.nodes[g.connectivity], section.thickness, mat.E, mat.nu,
                              mat.density)
        Ks = assemble(element_dofs(g.connectivity), k, model.n_dof)
        shell += np.einsum("ij,ij->j", phi, Ks @ phi)
    return shell / total


def mac_matrix(a: np.ndarray, b: np.ndarray, mass: sp.spmatrix | None = None,
               n_nodes: int | None = None) -> np.ndarray:
    """MAC between the columns of ``a`` and ``b`` (n_dof, ·).

    Mass-weighted (aᵀ M b)² / (aᵀ M a · bᵀ M b) when ``mass`` is given, else the plain MAC
    on the translational DOFs (``n_nodes`` nodes of 6 DOFs).
    """
    if mass is not None:
        Mb = mass @ b
        cross = a.T @ Mb
        na = np.einsum("ij,ij->j", a, mass @ a)
        nb = np.einsum("ij,ij->j", b, Mb)
    else:
        n_nodes = a.shape[0] // DOF_PER_NODE if n_nodes is None else n_nodes
        sel = (DOF_PER_NODE * np.arange(n_nodes)[:, None] + np.arange(3)).ravel()
        a, b = a[sel], b[sel]
        cross = a.T @ b
        na, nb = np.einsum("ij,ij->j", a, a), np.einsum("ij,ij->j", b, b)
    return cross ** 2 / np.outer(na, nb)


def subspace_share(a: np.ndarray, b: np.ndarray,
                   mass: sp.spmatrix | None = None) -> np.ndarray:
    """Share of each column of ``a`` lying in the span of the columns of ``b``, in [0, 1].

    ‖P a‖² / ‖a‖² with P the orthogonal projection on span(b), in the M inner product when
    ``mass`` is given, else in the Euclidean one on the translational DOFs. For a single
    column b it equals the MAC.
    """
    if mass is None:
        sel = (DOF_PER_NODE * np.arange(a.shape[0] // DOF_PER_NODE)[:, None]
               + np.arange(3)).ravel()
        a, b = a[sel], b[sel]
        Ma, Mb = a, b
    else:
        Ma, Mb = mass @ a, mass @ b
    gram = b.T @ Mb
    coef = np.linalg.solve(gram, b.T @ Ma)
    projected = np.einsum("ij,ij->j", coef, b.T @ Ma)
    return np.clip(projected / np.einsum("ij,ij->j", a, Ma), 0.0, 1.0)


@dataclass
class ModeComparison:
    """Mode-by-mode comparison (row k: our mode k).

    Attributes
    ----------
    f_ours, f_theirs : (n,) arrays [Hz]
        Our frequency and that of the paired OpenSees mode.
    match : (n,) int array
        0-based index of the paired OpenSees mode (one-to-one).
    mac : (n,) array
        MAC of the pair.
    best_mac : (n,) array
        Largest MAC of our mode with any OpenSees mode.
    subspace_mac : (n,) array
        Share of our mode in the span of the OpenSees modes paired with its cluster or
        lying in the cluster's frequency window (≥ ``mac``).
    cluster : (n,) int array
        Cluster label: our modes whose frequencies chain within ``cluster_tol`` share it.
    diff : (n,) array
        (f_theirs − f_ours) / f_ours [-].
    classes : tuple of str
        Our mode classes.
    shell_fraction : (n,) array or None
        Shell strain-energy share of our modes.
    weighting : str
        'mass' or 'translational'.
    """

    f_ours: np.ndarray
    f_theirs: np.ndarray
    match: np.ndarray
    mac: np.ndarray
    best_mac: np.ndarray
    subspace_mac: np.ndarray
    cluster: np.ndarray
    diff: np.ndarray
    classes: tuple[str, ...]
    shell_fraction: np.ndarray | None
    weighting: str

    def cluster_size(self, k: int) -> int:
        """Number of our modes in the cluster of mode k (1 for an isolated mode)."""
        return int(np.count_nonzero(self.cluster == self.cluster[k]))

    def table(self) -> str:
        head = (f"{'ours':>4} {'f ours [Hz]':>11} {'OS':>4} {'f OS [Hz]':>10} {'diff %':>8} "
                f"{'MAC':>6} {'subMAC':>6} {'shell E':>7}  class")
        lines = [head]
        for k in range(self.f_ours.size):
            shell = "" if self.shell_fraction is None else f"{self.shell_fraction[k]:>7.3f}"
            mark = f"  (cluster of {self.cluster_size(k)})" if self.cluster_size(k) > 1 else ""
            lines.append(f"{k + 1:>4} {self.f_ours[k]:>11.4f} {self.match[k] + 1:>4} "
                         f"{self.f_theirs[k]:>10.4f} {100 * self.diff[k]:>8.3f} "
                         f"{self.mac[k]:>6.3f} {self.subspace_mac[k]:>6.3f} {shell:>7}  "
                         f"{self.classes[k]}{mark}")
        lines.append(f"MAC weighting: {self.weighting}; max |diff| = "
                     f"{100 * np.abs(self.diff).max():.3f} %, min MAC = {self.mac.min():.4f}, "
                     f"min subspace MAC = {self.subspace_mac.min():.4f}")
        return "\n".join(lines)


def compare_modes(ours: ModalBridge, theirs: OpenSeesModes, mass: sp.spmatrix | None = None,
                  n_modes: int | None = None, cluster_tol: float = 0.01,
                  shell_fraction: np.ndarray | None = None,
                  verbose: bool = True) -> ModeComparison:
    """Pair our modes with OpenSees' by MAC and print the table.

    The pairing is one-to-one and maximises the summed MAC (``linear_sum_assignment``),
    so two of our modes never claim the same OpenSees mode; for well-separated modes it
    is the largest-MAC partner.

    Parameters
    ----------
    ours : ModalBridge
    theirs : OpenSeesModes
        Should hold a few more modes than are compared, so that a mode moved in the order
        is still found.
    mass : sparse matrix, optional
        Mass matrix for the mass-weighted MAC (use the matched model's); without it the
        translational MAC is used.
    n_modes : int, optional
        Compare our first ``n_modes`` modes (default: all).
    cluster_tol : float
        Our modes whose frequencies chain within this relative gap form a cluster of
        (nearly) repeated modes; the subspace MAC uses the OpenSees modes paired with the
        cluster and those within ``cluster_tol`` of its frequency range.
    shell_fraction : (n,) array, optional
        Shell strain-energy share of our modes (shown in the table).
    verbose : bool
        Print the table.
    """
    n = ours.n_modes if n_modes is None else min(n_modes, ours.n_modes)
    if theirs.phi.shape[1] < n:
        raise FEModelError(f"OpenSees has {theirs.phi.shape[1]} modes, fewer than the {n} compared")
    a = ours.phi[:, :n]
    mac = mac_matrix(a, theirs.phi, mass)
    rows, cols = linear_sum_assignment(-mac)
    match = np.empty(n, dtype=np.int64)
    match[rows] = cols
    pair = mac[np.arange(n), match]
    f_ours = ours.frequencies_hz[:n]
    f_theirs = theirs.frequencies_hz
    gaps = np.diff(f_ours) / f_ours[:-1] > cluster_tol
    cluster = np.concatenate([[0], np.cumsum(gaps)])
    sub = pair.copy()
    for c in np.unique(cluster):
        members = np.flatnonzero(cluster == c)
        lo, hi = f_ours[members].min(), f_ours[members].max()
        window = np.flatnonzero((f_theirs >= lo * (1 - cluster_tol))
                                & (f_theirs <= hi * (1 + cluster_tol)))
        span = np.union1d(window, match[members])
        sub[members] = subspace_share(a[:, members], theirs.phi[:, span], mass)
    result = ModeComparison(f_ours, f_theirs[match], match, pair, mac.max(axis=1),
                            np.maximum(sub, pair), cluster, (f_theirs[match] - f_ours) / f_ours,
                            tuple(ours.mode_class[:n]),
                            None if shell_fraction is None else np.asarray(shell_fraction)[:n],
                            "mass" if mass is not None else "translational")
    if verbose:
        print(result.table())
    return result


def convention_effects(model: FEModel, n_modes: int = 20, **modal_kwargs: Any) -> str:
    """Table of how the matched conventions (torsion ρJ, no shell rotary mass) move our
    frequencies: native f, with ρJ torsion only, fully matched, and the changes [%]."""
    native = modal_analysis(model, n_modes=n_modes, **modal_kwargs)
    tors = modal_analysis(convention_matched_model(model, shell_rotary=False),
                          n_modes=n_modes, **modal_kwargs)
    full = modal_analysis(convention_matched_model(model), n_modes=n_modes, **modal_kwargs)
    _, M = convention_matched_model(model).assemble()
    lines = [f"{'mode':>4} {'f native':>10} {'torsion %':>10} {'+shell rot %':>12}"]
    for k in range(native.n_modes):
        j1 = int(np.argmax(mac_matrix(native.phi[:, [k]], tors.phi, M)))
        j2 = int(np.argmax(mac_matrix(native.phi[:, [k]], full.phi, M)))
        f0 = native.frequencies_hz[k]
        lines.append(f"{k + 1:>4} {f0:>10.4f} {100 * (tors.frequencies_hz[j1] / f0 - 1):>10.3f} "
                     f"{100 * (full.frequencies_hz[j2] / f0 - 1):>12.3f}")
    return "\n".join(lines)


def cross_check(model: FEModel, n_modes: int = 20, offsets: str = "rigidLink", extra: int = 10,
                verbose: bool = True, **modal_kwargs: Any) -> ModeComparison:
    """Cross-check ``model``: matched conventions, our modes, OpenSees' modes, the table.

    Parameters
    ----------
    model : FEModel
        The native model (OpenSees gets it as it is; our side solves the matched copy).
    n_modes : int
        Our modes compared.
    offsets : {'rigidLink', 'jntOffset'}
        See :func:`bridge_fem.validation.opensees.build_opensees_model`.
    extra : int
        OpenSees modes computed beyond ``n_modes`` (room for order changes).
    verbose : bool
        Print the table.
    **modal_kwargs
        Passed to :func:`bridge_fem.modal.modal_analysis` (deck nodes, half width).

    Raises
    ------
    ImportError
        When openseespy cannot be imported.
    """
    matched = convention_matched_model(model)
    _, M = matched.assemble()
    ours = modal_analysis(matched, n_modes=n_modes, **modal_kwargs)
    theirs = opensees_modes(model, n_modes + extra, offsets=offsets, mass=M)
    return compare_modes(ours, theirs, mass=M, shell_fraction=shell_energy_fraction(
        matched, ours.phi), verbose=verbose)
