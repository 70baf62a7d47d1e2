"""Modal analysis: eigen solution, effective masses, mode classes, Rayleigh damping.

The result is a :class:`ModalBridge`, the bridge as the VBI solvers see it: circular
frequencies ω, mass-normalised mode shapes Φ (all DOFs, zeros at supports), modal damping
ratios ζ and a record of how the basis was truncated.

Formulas
--------
* Generalised eigenproblem K φ = ω² M φ on the free DOFs, solved by shift-invert Lanczos
  (ARPACK through ``scipy.sparse.linalg.eigsh``) with a fixed start vector, φᵀ M φ = 1.
* Effective modal mass in direction d: m_eff = (φᵀ M r_d)², r_d the unit rigid
  translation of every node, supports included (the influence vector of a support
  translation; Chopra, *Dynamics of Structures*, sec. 13.2). Summed over all modes it
  equals the total mass minus the share that rides on the supports,
  (M r)_fᵀ M_ff⁻¹ (M r)_f ≤ rᵀ M r; the table reports it as a fraction of the total
  translational mass rᵀ M r.
* Rayleigh damping C = α M + β K with ζ(ω) = α/(2ω) + βω/2, α and β from two target
  modes and ratios (Chopra, sec. 11.4).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from bridge_fem.assembly import DOF_PER_NODE
from bridge_fem.errors import FEModelError
from bridge_fem.model import FEModel
from bridge_fem.statics import check_mechanisms, check_zero_stiffness, lowest_eigenpairs, reduce

MODE_CLASSES = ("vertical", "lateral", "torsional", "longitudinal", "local")


@dataclass(frozen=True)
class RayleighDamping:
    """Rayleigh damping fixed by two modes (1-based numbers) and their damping ratios.

    The paper uses ζ = 0.05 for the first two modes (its section 2.2).
    """

    mode_a: int = 1
    mode_b: int = 2
    zeta_a: float = 0.05
    zeta_b: float = 0.05

    def __post_init__(self) -> None:
        if self.mode_a < 1 or self.mode_b < 1 or self.mode_a == self.mode_b:
            raise FEModelError(f"RayleighDamping: mode_a and mode_b must be distinct mode "
                               f"numbers >= 1, got {self.mode_a}, {self.mode_b}")
        for key in ("zeta_a", "zeta_b"):
            if not (0.0 <= getattr(self, key) < 1.0):
                raise FEModelError(f"RayleighDamping.{key} must lie in [0, 1)")

    def coefficients(self, omega: np.ndarray) -> tuple[float, float]:
        """α [1/s] and β [s] from the circular frequencies ω [rad/s] of the basis."""
        n = len(omega)
        if max(self.mode_a, self.mode_b) > n:
            raise FEModelError(f"RayleighDamping: mode {max(self.mode_a, self.mode_b)} "
                               f"requested but only {n} modes were computed")
        wa, wb = omega[self.mode_a - 1], omega[self.mode_b - 1]
        if np.isclose(wa, wb, rtol=1e-9):
            raise FEModelError("RayleighDamping: the two target modes have equal frequencies")
        A = np.array([[1.0 / (2.0 * wa), wa / 2.0], [1.0 / (2.0 * wb), wb / 2.0]])
        alpha, beta = np.linalg.solve(A, [self.zeta_a, self.zeta_b])
        return float(alpha), float(beta)


@dataclass(frozen=True)
class ModalTruncation:
    """How the modal basis was cut.

    Attributes
    ----------
    n_modes_requested : int or None
        Number of modes asked for.
    f_max_hz : float or None
        Cut-off frequency asked for [Hz]: every mode up to it is kept.
    n_modes : int
        Modes kept.
    highest_frequency_hz : float
        Frequency of the last kept mode [Hz].
    rule : str
        The rule in words, for reports.
    """

    n_modes_requested: int | None
    f_max_hz: float | None
    n_modes: int
    highest_frequency_hz: float
    rule: str


@dataclass(frozen=True)
class ModalBridge:
    """A bridge in modal coordinates.

    Attributes
    ----------
    omega : (n_modes,) array
        Circular frequencies [rad/s], ascending.
    phi : (n_dof, n_modes) array
        Mass-normalised mode shapes in the model's full DOF numbering (zeros at supports)
        [m/√kg for translations, rad/√kg for rotations].
    zeta : (n_modes,) array
        Modal damping ratios [-] (from the Rayleigh coefficients).
    rayleigh_alpha, rayleigh_beta : float
        Rayleigh coefficients [1/s], [s].
    mode_class : tuple of str
        One of :data:`MODE_CLASSES` per mode.
    effective_mass : (n_modes, 3) array
        Effective modal mass in X, Y, Z [kg].
    total_mass : (3,) array
        Total translational mass rᵀ M r in X, Y, Z [kg] (supported nodes included).
    truncation : ModalTruncation
    """

    omega: np.ndarray
    phi: np.ndarray
    zeta: np.ndarray
    rayleigh_alpha: float
    rayleigh_beta: float
    mode_class: tuple
    effective_mass: np.ndarray
    total_mass: np.ndarray
    truncation: ModalTruncation

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies [Hz]."""
        return self.omega / (2.0 * np.pi)

    def modes_of_class(self, name: str) -> np.ndarray:
        """0-based indices of the modes classified as ``name``."""
        if name not in MODE_CLASSES:
            raise FEModelError(f"unknown mode class {name!r}; choose from {MODE_CLASSES}")
        return np.array([i for i, c in enumerate(self.mode_class) if c == name], dtype=int)

    def table(self) -> str:
        """Modal table: number, frequency, class, effective-mass ratios per direction."""
        ratio = self.effective_mass / np.where(self.total_mass > 0, self.total_mass, 1.0)
        lines = [f"{'mode':>4} {'f [Hz]':>9} {'zeta':>6}  {'class':<12} "
                 f"{'m_eff X':>8} {'m_eff Y':>8} {'m_eff Z':>8}"]
        for i in range(self.n_modes):
            lines.append(f"{i + 1:>4} {self.frequencies_hz[i]:>9.4f} {self.zeta[i]:>6.3f}  "
                         f"{self.mode_class[i]:<12} {ratio[i, 0]:>8.1%} {ratio[i, 1]:>8.1%} "
                         f"{ratio[i, 2]:>8.1%}")
        cum = ratio.sum(axis=0)
        lines.append(f"{'sum':>4} {'':>9} {'':>6}  {'':<12} {cum[0]:>8.1%} {cum[1]:>8.1%} "
                     f"{cum[2]:>8.1%}")
        lines.append(f"truncation: {self.truncation.rule}; Rayleigh alpha = "
                     f"{self.rayleigh_alpha:.4g} 1/s, beta = {self.rayleigh_beta:.4g} s")
        return "\n".join(lines)


def rigid_translation(n_dof: int, direction: int) -> np.ndarray:
    """Influence vector of a unit rigid translation along global axis 0, 1 or 2."""
    r = np.zeros(n_dof)
    r[direction::DOF_PER_NODE] = 1.0
    return r


def classify_modes(phi: np.ndarray, nodes: np.ndarray, deck_nodes: np.ndarray,
                   half_width: float, local_ratio: float = 0.1) -> tuple:
    """Class of each mode from the modal displacement of chosen deck nodes.

    At the deck nodes, four measures of the mode are summed over the nodes:
    longitudinal Σ ux², lateral Σ uy² + Σ (b rz)², vertical Σ w² + Σ (b ry)², torsional
    Σ (b θ)², where the deck
    nodes are grouped into cross-sections by their x coordinate; in a cross-section
    with several nodes at different y, uz is fitted by w + θ (y − ȳ) (least squares),
    in a cross-section of one node θ is the node's rotation rx; b = ``half_width``
    turns the twist into a displacement at the deck edge. The class is the largest
    measure, or 'local' when the deck nodes move less than ``local_ratio`` times the
    largest motion anywhere in the mode (translations, and rotations times b) (a mode of
    the arch ribs, a suspender, ...).

    Parameters
    ----------
    phi : (n_dof, n_modes) array
    nodes : (n_nodes, 3) array
        Node coordinates [m].
    deck_nodes : int array
        Indices of the deck nodes that define the global classes.
    half_width : float
        Half the deck width [m] (for the torsion measure).
    local_ratio : float
        Threshold of the 'local' class [-].
    """
    deck_nodes = np.asarray(deck_nodes, dtype=np.int64)
    if deck_nodes.size == 0:
        raise FEModelError("classify_modes: deck_nodes is empty")
    if not half_width > 0:
        raise FEModelError("classify_modes: half_width must be > 0")
    n_modes = phi.shape[1]
    shape = phi.reshape(-1, DOF_PER_NODE, n_modes)           # (node, dof, mode)
    deck = shape[deck_nodes]
    x = np.round(nodes[deck_nodes, 0], 6)
    y = nodes[deck_nodes, 1]
    sections, inverse = np.unique(x, return_inverse=True)
    vertical = np.zeros(n_modes)
    torsional = np.zeros(n_modes)
    for s in range(sections.size):  # loop over cross-sections, vectorised over modes
        members = np.flatnonzero(inverse == s)
        uz = deck[members, 2, :]
        dy = y[members] - y[members].mean()
        if members.size > 1 and np.ptp(dy) > 1e-9:
            theta = (dy @ uz) / (dy @ dy)
            w = uz.mean(axis=0)
            vertical += members.size * w ** 2
            torsional += members.size * (half_width * theta) ** 2
        else:
            vertical += (uz ** 2).sum(axis=0)
            torsional += ((half_width * deck[members, 3, :]) ** 2).sum(axis=0)
    # bending rotations at the deck nodes, as displacements at the deck edge, count to
    # the vertical (ry) and lateral (rz) measures: a beam-line mode with rotations only
    # (the element-level bending mode of a fine mesh) is vertical, not unclassified
    vertical += ((half_width * deck[:, 4, :]) ** 2).sum(axis=0)
    lateral = (deck[:, 1, :] ** 2).sum(axis=0) + ((half_width * deck[:, 5, :]) ** 2).sum(axis=0)
    longitudinal = (deck[:, 0, :] ** 2).sum(axis=0)
    measures = np.stack([vertical, lateral, torsional, longitudinal])
    scaled = shape.copy()
    scaled[:, 3:, :] *= half_width
    deck_peak = np.abs(scaled[deck_nodes]).max(axis=(0, 1))
    all_peak = np.abs(scaled).max(axis=(0, 1))
    classes = []
    for m in range(n_modes):
        if deck_peak[m] < local_ratio * all_peak[m]:
            classes.append("local")
        else:
            classes.append(MODE_CLASSES[int(np.argmax(measures[:, m]))])
    return tuple(classes)


def modal_analysis(model: FEModel, n_modes: int | None = 10, f_max_hz: float | None = None,
                   damping: RayleighDamping | None = None,
                   deck_nodes: ArrayLike | None = None,
                   half_width: float = 1.0, lumped_mass: bool = False) -> ModalBridge:
    """Modes of a supported :class:`~bridge_fem.model.FEModel`.

    Parameters
    ----------
    model : FEModel
    n_modes : int or None
        Number of lowest modes to keep. With ``f_max_hz`` as well, the larger basis wins.
    f_max_hz : float or None
        Keep every mode up to this frequency [Hz] (the basis grows until it passes it).
    damping : RayleighDamping, optional
        Default: ζ = 0.05 on modes 1 and 2, as in the paper.
    deck_nodes : int array, optional
        Nodes used to classify the modes (default: every node).
    half_width : float
        Half the deck width for the torsion measure [m].
    lumped_mass : bool
        Lumped instead of consistent beam/truss mass.

    Raises
    ------
    FEModelError
        If the supported model is a mechanism (the message names the DOFs that move).
    """
    if n_modes is None and f_max_hz is None:
        raise FEModelError("modal_analysis: give n_modes, f_max_hz or both")
    if n_modes is not None and n_modes < 1:
        raise FEModelError(f"modal_analysis: n_modes must be >= 1, got {n_modes}")
    if f_max_hz is not None and not f_max_hz > 0:
        raise FEModelError(f"modal_analysis: f_max_hz must be > 0, got {f_max_hz}")
    damping = RayleighDamping() if damping is None else damping
    K, M = model.assemble(lumped_mass=lumped_mass)
    free = model.free_dofs
    K_ff, M_ff = reduce(K, free), reduce(M, free)
    check_zero_stiffness(model, K_ff, free)

    k = n_modes if n_modes is not None else 30
    while True:
        values, vectors = lowest_eigenpairs(K_ff, M_ff, k)
        check_mechanisms(model, values, vectors, free)
        f_last = np.sqrt(values[-1]) / (2 * np.pi)
        reached = f_max_hz is None or f_last > f_max_hz
        if reached or k >= free.size - 2:
            break
        # grow the basis: the mode count of a plate-like structure grows about linearly
        # with frequency, so extrapolate (with a margin) instead of doubling blindly
        assert f_max_hz is not None  # else `reached` above
        k = min(max(2 * k, int(np.ceil(1.3 * k * f_max_hz / f_last)) + 10), free.size - 2)
    omega = np.sqrt(values)
    keep = omega.size
    if f_max_hz is not None:
        keep = max(int(np.searchsorted(omega / (2 * np.pi), f_max_hz, side="right")),
                   n_modes or 0)
        keep = min(keep, omega.size)
    omega, vectors = omega[:keep], vectors[:, :keep]

    phi = np.zeros((model.n_dof, keep))
    phi[free] = vectors
    alpha, beta = damping.coefficients(omega)
    zeta = alpha / (2.0 * omega) + beta * omega / 2.0

    M_phi = M @ phi
    effective = np.stack([(rigid_translation(model.n_dof, d) @ M_phi) ** 2 for d in range(3)],
                         axis=1)
    total = np.array([rigid_translation(model.n_dof, d) @ (M @ rigid_translation(model.n_dof, d))
                      for d in range(3)])

    deck = np.arange(model.n_nodes) if deck_nodes is None else np.asarray(deck_nodes)
    classes = classify_modes(phi, model.nodes, deck, half_width)
    parts = []
    if n_modes is not None:
        parts.append(f"{n_modes} lowest modes")
    if f_max_hz is not None:
        parts.append(f"every mode up to {f_max_hz:g} Hz")
    truncation = ModalTruncation(n_modes, f_max_hz, keep, float(omega[-1] / (2 * np.pi)),
                                 " and ".join(parts) + f" -> {keep} modes, highest "
                                 f"{omega[-1] / (2 * np.pi):.3f} Hz")
    return ModalBridge(omega, phi, zeta, alpha, beta, classes, effective, total, truncation)
