"""Modal analysis: eigen solution, effective masses, mode classes, modal damping.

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

Damping
-------
Every damping model implements :class:`BridgeDamping`: ``ratios(omega)`` gives ζ per mode
from the circular frequencies of the basis, ``coefficients(omega)`` the Rayleigh α, β
(NaN for a model that is not Rayleigh), ``describe()`` one line for reports.
:func:`modal_analysis` and :meth:`ModalBridge.with_damping` only call these methods.

* :class:`RayleighDamping` (two mode numbers) and :class:`RayleighFrequencyDamping` (two
  frequencies [Hz]): C = α M + β K with ζ(ω) = α/(2ω) + βω/2, α and β solved from the two
  anchors (Chopra, sec. 11.4). ζ grows without bound above the upper anchor.
* :class:`ModalDamping`: one constant ζ for every mode (the form EN 1991-2 §6.4.6.3.1
  prescribes; :func:`en1991_damping_ratio` gives its Table 6.6 lower bounds). It is a
  diagonal modal damping matrix C_modal = diag(2 ζ ω), not a Rayleigh matrix, so
  α = β = NaN.

:func:`damping_overview` states the ζ the vertical modes actually get and warns about
modes damped far more than the first vertical one (DESIGN.md: "a run states the ζ its
vertical modes actually get").
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from bridge_fem.assembly import DOF_PER_NODE
from bridge_fem.errors import FEModelError
from bridge_fem.model import FEModel
from bridge_fem.statics import check_mechanisms, check_zero_stiffness, lowest_eigenpairs, reduce

#: Class of the static-correction vectors appended to a basis (:mod:`bridge_fem.ritz`).
STATIC_CORRECTION_CLASS = "static_correction"
#: Mode classes: the four global classes and 'local' of :func:`classify_modes`, then the
#: class of added static-correction vectors (not a natural mode).
MODE_CLASSES = ("vertical", "lateral", "torsional", "longitudinal", "local",
                STATIC_CORRECTION_CLASS)

#: Materials of EN 1991-2 Table 6.6, with (ζ [%] for L >= 20 m, increase [%/m] below 20 m)
EN1991_DAMPING: dict[str, tuple[float, float]] = {
    "steel": (0.5, 0.125),
    "composite": (0.5, 0.125),
    "prestressed_concrete": (1.0, 0.07),
    "reinforced_concrete": (1.5, 0.07),
    "filler_beam": (1.5, 0.07),
}
#: The material names accepted by :func:`en1991_damping_ratio`.
EN1991_MATERIALS: tuple[str, ...] = tuple(EN1991_DAMPING)


def en1991_damping_ratio(material: str, span_m: float) -> float:
    """Lower-bound damping ratio ζ [-] of EN 1991-2 §6.4.6.3.1, Table 6.6.

    ================================  ==========================  ==========
    bridge type                       ζ [%], span L < 20 m         L >= 20 m
    ================================  ==========================  ==========
    steel and composite               0.5 + 0.125 (20 − L)         0.5
    prestressed concrete              1.0 + 0.07 (20 − L)          1.0
    filler beam, reinforced concrete  1.5 + 0.07 (20 − L)          1.5
    ================================  ==========================  ==========

    Parameters
    ----------
    material : {'steel', 'composite', 'prestressed_concrete', 'reinforced_concrete', \
'filler_beam'}
        Bridge type of the table.
    span_m : float
        Span length L [m], > 0 (EN 1991-2 uses the span of the member considered).

    Returns
    -------
    float
        ζ as a ratio (0.005 for 0.5 %), the same in every mode.

    Raises
    ------
    FEModelError
        For an unknown ``material`` or a ``span_m`` that is not a finite number > 0.
    """
    if material not in EN1991_DAMPING:
        raise FEModelError(f"material: unknown EN 1991-2 Table 6.6 material {material!r}; "
                           f"choose from {list(EN1991_MATERIALS)}")
    if (isinstance(span_m, bool) or not isinstance(span_m, (int, float, np.number))
            or not math.isfinite(span_m) or not span_m > 0):
        raise FEModelError(f"span_m: must be a finite number > 0 [m], got {span_m!r}")
    base, slope = EN1991_DAMPING[material]
    percent = base + slope * (20.0 - float(span_m)) if span_m < 20.0 else base
    return percent / 100.0


@runtime_checkable
class BridgeDamping(Protocol):
    """What the modal analysis needs from a damping model (no kind strings).

    Implemented by :class:`RayleighDamping`, :class:`RayleighFrequencyDamping` and
    :class:`ModalDamping`; any object with these methods works.
    """

    def ratios(self, omega: np.ndarray) -> np.ndarray:
        """ζ [-] of each mode, given the circular frequencies ω [rad/s] of the basis."""
        ...

    def coefficients(self, omega: np.ndarray) -> tuple[float, float]:
        """Rayleigh α [1/s], β [s] (C = α M + β K); (NaN, NaN) if not a Rayleigh model."""
        ...

    def describe(self) -> str:
        """The model in one line (reports)."""
        ...


def _check_ratio(value: float, where: str) -> None:
    if (isinstance(value, bool) or not isinstance(value, (int, float, np.number))
            or not (0.0 <= value < 1.0)):
        raise FEModelError(f"{where} must lie in [0, 1), got {value!r}")


def _rayleigh_from_anchors(wa: float, wb: float, zeta_a: float,
                           zeta_b: float) -> tuple[float, float]:
    """α, β with ζ(wa) = zeta_a and ζ(wb) = zeta_b."""
    A = np.array([[1.0 / (2.0 * wa), wa / 2.0], [1.0 / (2.0 * wb), wb / 2.0]])
    alpha, beta = np.linalg.solve(A, [zeta_a, zeta_b])
    return float(alpha), float(beta)


def rayleigh_ratios(alpha: float, beta: float, omega: ArrayLike) -> np.ndarray:
    """ζ(ω) = α/(2ω) + βω/2 [-] of Rayleigh damping C = α M + β K (ω in rad/s)."""
    omega = np.asarray(omega, dtype=float)
    return np.asarray(alpha / (2.0 * omega) + beta * omega / 2.0)


@dataclass(frozen=True)
class RayleighDamping:
    """Rayleigh damping fixed by two modes (1-based numbers of the basis) and their ratios.

    The paper uses ζ = 0.05 for the first two modes (its section 2.2). Mode numbers count
    every mode of the basis, whatever its class: in the paper's arch modes 1 and 2 are
    lateral sway modes, so the vertical modes get more (:func:`damping_overview`).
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
            _check_ratio(getattr(self, key), f"RayleighDamping.{key}")

    def coefficients(self, omega: np.ndarray) -> tuple[float, float]:
        """α [1/s] and β [s] from the circular frequencies ω [rad/s] of the basis."""
        n = len(omega)
        if max(self.mode_a, self.mode_b) > n:
            raise FEModelError(f"RayleighDamping: mode {max(self.mode_a, self.mode_b)} "
                               f"requested but only {n} modes were computed")
        wa, wb = omega[self.mode_a - 1], omega[self.mode_b - 1]
        if np.isclose(wa, wb, rtol=1e-9):
            raise FEModelError("RayleighDamping: the two target modes have equal frequencies")
        return _rayleigh_from_anchors(wa, wb, self.zeta_a, self.zeta_b)

    def ratios(self, omega: np.ndarray) -> np.ndarray:
        """ζ(ω) = α/(2ω) + βω/2 [-] per mode."""
        return rayleigh_ratios(*self.coefficients(omega), omega)

    def describe(self) -> str:
        return (f"Rayleigh, zeta = {100 * self.zeta_a:.3g} % / {100 * self.zeta_b:.3g} % "
                f"at modes {self.mode_a} / {self.mode_b}")


@dataclass(frozen=True)
class RayleighFrequencyDamping:
    """Rayleigh damping fixed by two frequencies [Hz] and the ratios there.

    Unlike :class:`RayleighDamping` the anchors do not move when the basis changes (a
    different cutoff, a new local mode): choose them around the band that matters, e.g.
    the first and the last vertical mode of interest; ζ lies below the anchor value
    between them and rises outside.

    Attributes
    ----------
    f_a_hz, f_b_hz : float
        Anchor frequencies [Hz], finite, > 0 and distinct.
    zeta_a, zeta_b : float
        ζ [-] at f_a_hz and f_b_hz, in [0, 1).
    """

    f_a_hz: float
    f_b_hz: float
    zeta_a: float = 0.05
    zeta_b: float = 0.05

    def __post_init__(self) -> None:
        for key in ("f_a_hz", "f_b_hz"):
            value = getattr(self, key)
            if (isinstance(value, bool) or not isinstance(value, (int, float, np.number))
                    or not math.isfinite(value) or not value > 0):
                raise FEModelError(f"RayleighFrequencyDamping.{key} must be a finite "
                                   f"frequency > 0 [Hz], got {value!r}")
        if math.isclose(self.f_a_hz, self.f_b_hz, rel_tol=1e-9):
            raise FEModelError(f"RayleighFrequencyDamping: f_a_hz and f_b_hz must differ, got "
                               f"{self.f_a_hz!r}, {self.f_b_hz!r}")
        for key in ("zeta_a", "zeta_b"):
            _check_ratio(getattr(self, key), f"RayleighFrequencyDamping.{key}")

    def coefficients(self, omega: np.ndarray) -> tuple[float, float]:
        """α [1/s] and β [s] (independent of the basis ``omega``)."""
        return _rayleigh_from_anchors(2.0 * math.pi * self.f_a_hz, 2.0 * math.pi * self.f_b_hz,
                                      self.zeta_a, self.zeta_b)

    def ratios(self, omega: np.ndarray) -> np.ndarray:
        """ζ(ω) = α/(2ω) + βω/2 [-] per mode."""
        return rayleigh_ratios(*self.coefficients(omega), omega)

    def describe(self) -> str:
        return (f"Rayleigh, zeta = {100 * self.zeta_a:.3g} % / {100 * self.zeta_b:.3g} % "
                f"at {self.f_a_hz:g} / {self.f_b_hz:g} Hz")


@dataclass(frozen=True)
class ModalDamping:
    """Constant modal damping: the same ζ in every mode (EN 1991-2 §6.4.6.3.1).

    The damping matrix is diagonal in the modal basis, C_modal = diag(2 ζ ω); there is no
    Rayleigh matrix, so :meth:`coefficients` returns (NaN, NaN) and
    :attr:`ModalBridge.rayleigh_alpha` / ``rayleigh_beta`` are NaN. A solver that needs a
    physical damping matrix C on the FE DOFs cannot use α, β then.

    Attributes
    ----------
    zeta : float
        ζ [-] of every mode, in [0, 1).
    source : str
        Where ζ comes from, for reports (e.g. ``"EN 1991-2 Table 6.6, steel, L = 140 m"``).
    """

    zeta: float
    source: str = ""

    def __post_init__(self) -> None:
        _check_ratio(self.zeta, "ModalDamping.zeta")

    @classmethod
    def en1991(cls, material: str, span_m: float) -> ModalDamping:
        """The Table 6.6 lower bound of EN 1991-2 (:func:`en1991_damping_ratio`)."""
        zeta = en1991_damping_ratio(material, span_m)
        return cls(zeta, f"EN 1991-2 Table 6.6, {material}, L = {float(span_m):g} m")

    def coefficients(self, omega: np.ndarray) -> tuple[float, float]:
        """(NaN, NaN): constant modal damping is not a Rayleigh model."""
        return math.nan, math.nan

    def ratios(self, omega: np.ndarray) -> np.ndarray:
        """ζ, the same for every mode."""
        return np.full(np.shape(omega), float(self.zeta))

    def describe(self) -> str:
        text = f"constant modal, zeta = {100 * self.zeta:.3g} % in every mode"
        return f"{text} ({self.source})" if self.source else text


def _mode_list(numbers: Sequence[int]) -> str:
    """1-based mode numbers as ranges: [3, 4, 5, 9] -> '3-5, 9'."""
    runs: list[list[int]] = []
    for n in numbers:
        if runs and n == runs[-1][-1] + 1:
            runs[-1].append(n)
        else:
            runs.append([n])
    return ", ".join(f"{r[0]}" if len(r) == 1 else f"{r[0]}-{r[-1]}" for r in runs)


def damping_overview(frequencies_hz: np.ndarray, zeta: np.ndarray, mode_class: Sequence[str],
                     n_vertical: int = 3) -> tuple[list[str], list[str]]:
    """The damping the vertical modes actually get, and the modes damped far more.

    Parameters
    ----------
    frequencies_hz : (n_modes,) array
        Natural frequencies of the basis [Hz].
    zeta : (n_modes,) array
        Damping ratio of each mode [-].
    mode_class : sequence of str
        Class of each mode (:data:`MODE_CLASSES`).
    n_vertical : int
        Number of vertical modes to state (>= 1).

    Returns
    -------
    lines : list of str
        One line per vertical mode, the first ``n_vertical`` of them (fewer if the basis
        has fewer): mode number (1-based in the basis), frequency [Hz], ζ [%].
    warnings : list of str
        One warning naming every mode whose ζ exceeds twice the ζ of the first vertical
        mode (how many, their numbers, frequency range and largest ζ), if any; one warning
        if the basis has no vertical mode.

    Raises
    ------
    FEModelError
        If the three sequences differ in length or ``n_vertical`` < 1.
    """
    f = np.asarray(frequencies_hz, dtype=float).ravel()
    z = np.asarray(zeta, dtype=float).ravel()
    classes = list(mode_class)
    if not (f.size == z.size == len(classes)):
        raise FEModelError(f"damping_overview: frequencies_hz, zeta and mode_class must have "
                           f"the same length, got {f.size}, {z.size}, {len(classes)}")
    if isinstance(n_vertical, bool) or not isinstance(n_vertical, (int, np.integer)) \
            or n_vertical < 1:
        raise FEModelError(f"damping_overview: n_vertical must be an integer >= 1, "
                           f"got {n_vertical!r}")
    vertical = [i for i, c in enumerate(classes) if c == "vertical"]
    if not vertical:
        return [], [f"no vertical mode in the basis of {f.size} modes: the damping of the "
                    f"vertical response cannot be stated"]
    lines = [f"vertical mode {i + 1:>3} ({f[i]:7.3f} Hz): zeta = {100 * z[i]:.2f} %"
             for i in vertical[:n_vertical]]
    first = vertical[0]
    limit = 2.0 * z[first]
    over = np.flatnonzero(z > limit)
    warnings = []
    if over.size:
        top = int(over[np.argmax(z[over])])
        warnings.append(
            f"{over.size} mode(s) damped more than twice the first vertical mode "
            f"(mode {first + 1}, {100 * z[first]:.2f} %): modes {_mode_list((over + 1).tolist())}, "
            f"{f[over].min():.3f}-{f[over].max():.3f} Hz, largest zeta "
            f"{100 * z[top]:.1f} % (mode {top + 1}, {f[top]:.3f} Hz)")
    return lines, warnings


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
    static_correction : int
        Static-correction vectors appended after the modes (:mod:`bridge_fem.ritz`;
        counted in ``n_modes``, ``highest_frequency_hz`` is then their highest
        pseudo-frequency); 0 for a plain modal basis.
    """

    n_modes_requested: int | None
    f_max_hz: float | None
    n_modes: int
    highest_frequency_hz: float
    rule: str
    static_correction: int = 0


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
        Modal damping ratios [-] (``damping.ratios(omega)``).
    rayleigh_alpha, rayleigh_beta : float
        Rayleigh coefficients [1/s], [s] of C = α M + β K; NaN when the damping is not
        a Rayleigh model (:class:`ModalDamping`: only ``zeta`` is defined).
    mode_class : tuple of str
        One of :data:`MODE_CLASSES` per mode.
    effective_mass : (n_modes, 3) array
        Effective modal mass in X, Y, Z [kg].
    total_mass : (3,) array
        Total translational mass rᵀ M r in X, Y, Z [kg] (supported nodes included).
    truncation : ModalTruncation
    damping : BridgeDamping or None
        The damping model ``zeta`` comes from (None: unknown, e.g. built by hand).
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
    damping: BridgeDamping | None = None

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
        lines.append(f"truncation: {self.truncation.rule}")
        described = self.damping.describe() if self.damping is not None else "given zeta"
        if math.isfinite(self.rayleigh_alpha) and math.isfinite(self.rayleigh_beta):
            described += (f"; Rayleigh alpha = {self.rayleigh_alpha:.4g} 1/s, "
                          f"beta = {self.rayleigh_beta:.4g} s")
        lines.append(f"damping: {described}")
        return "\n".join(lines)

    def with_damping(self, damping: BridgeDamping) -> ModalBridge:
        """This basis with ζ, α, β recomputed from ω by ``damping`` (the modes are kept).

        Raises
        ------
        FEModelError
            If ``damping`` does not fit the basis (e.g. a Rayleigh mode beyond it).
        """
        alpha, beta = damping.coefficients(self.omega)
        zeta = np.asarray(damping.ratios(self.omega), dtype=float)
        if zeta.shape != self.omega.shape or not np.all(np.isfinite(zeta)):
            raise FEModelError(f"damping {damping.describe()}: ratios() must give one finite "
                               f"zeta per mode ({self.n_modes}), got shape {zeta.shape}")
        return dataclasses.replace(self, zeta=zeta, rayleigh_alpha=alpha, rayleigh_beta=beta,
                                   damping=damping)

    def damping_overview(self, n_vertical: int = 3) -> tuple[list[str], list[str]]:
        """:func:`damping_overview` of this basis: ζ of the first vertical modes, warnings."""
        return damping_overview(self.frequencies_hz, self.zeta, self.mode_class, n_vertical)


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


#: Most modes one modal analysis computes: ARPACK's Lanczos basis is twice the mode count,
#: so 2000 modes of the paper's arch (13 038 DOFs) are ~0.4 GB of vectors and minutes of
#: work, and no VBI run needs them (the paper's 25 Hz cutoff keeps about 60).
MAX_MODES = 2000


def _max_modes(n_free: int) -> int:
    """Largest mode count of a model with ``n_free`` free DOFs (ARPACK needs k < n - 1)."""
    return max(1, min(MAX_MODES, n_free - 2))


def modal_analysis(model: FEModel, n_modes: int | None = 10, f_max_hz: float | None = None,
                   damping: BridgeDamping | None = None,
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
    damping : BridgeDamping, optional
        :class:`RayleighDamping`, :class:`RayleighFrequencyDamping`, :class:`ModalDamping`
        or any object of the :class:`BridgeDamping` protocol. Default: Rayleigh with
        ζ = 0.05 on modes 1 and 2 of the basis, as in the paper.
    deck_nodes : int array, optional
        Nodes used to classify the modes (default: every node).
    half_width : float
        Half the deck width for the torsion measure [m].
    lumped_mass : bool
        Lumped instead of consistent beam/truss mass.

    Raises
    ------
    FEModelError
        If the supported model is a mechanism (the message names the DOFs that move);
        ``n_modes`` beyond the model's free DOFs or :data:`MAX_MODES`; ``f_max_hz`` that
        needs more than that many modes, or that no mode reaches.
    """
    if n_modes is None and f_max_hz is None:
        raise FEModelError("modal_analysis: give n_modes, f_max_hz or both")
    if n_modes is not None and n_modes < 1:
        raise FEModelError(f"modal_analysis: n_modes must be >= 1, got {n_modes}")
    if f_max_hz is not None and not f_max_hz > 0:
        raise FEModelError(f"modal_analysis: f_max_hz must be > 0, got {f_max_hz}")
    damping = RayleighDamping() if damping is None else damping
    free = model.free_dofs
    limit = _max_modes(free.size)
    if n_modes is not None and n_modes > limit:
        raise FEModelError(f"n_modes: {n_modes} modes, more than this model gives: at most "
                           f"{limit} ({free.size} free DOFs; bound MAX_MODES = {MAX_MODES})")
    K, M = model.assemble(lumped_mass=lumped_mass)
    K_ff, M_ff = reduce(K, free), reduce(M, free)
    check_zero_stiffness(model, K_ff, free)

    k = n_modes if n_modes is not None else min(30, limit)
    while True:
        values, vectors = lowest_eigenpairs(K_ff, M_ff, k)
        check_mechanisms(model, values, vectors, free)
        f_last = np.sqrt(values[-1]) / (2 * np.pi)
        reached = f_max_hz is None or f_last > f_max_hz
        if reached or k >= limit:
            if not reached and f_max_hz is not None and k >= MAX_MODES:
                raise FEModelError(
                    f"f_max_hz: {f_max_hz:g} Hz needs more than {k} modes (the {k}th is "
                    f"at {f_last:.4g} Hz; bound MAX_MODES = {MAX_MODES}); lower it")
            break
        # grow the basis: the mode count of a plate-like structure grows about linearly
        # with frequency, so extrapolate (with a margin) instead of doubling blindly
        assert f_max_hz is not None  # else `reached` above
        k = min(max(2 * k, int(np.ceil(1.3 * k * f_max_hz / f_last)) + 10), limit)
    omega = np.sqrt(values)
    keep = omega.size
    if f_max_hz is not None:
        keep = max(int(np.searchsorted(omega / (2 * np.pi), f_max_hz, side="right")),
                   n_modes or 0)
        keep = min(keep, omega.size)
        if keep == 0:
            raise FEModelError(f"f_max_hz: no mode at or below {f_max_hz:g} Hz (the lowest "
                               f"is at {omega[0] / (2 * np.pi):.4g} Hz)")
    omega, vectors = omega[:keep], vectors[:, :keep]

    phi = np.zeros((model.n_dof, keep))
    phi[free] = vectors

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
    undamped = ModalBridge(omega, phi, np.zeros_like(omega), math.nan, math.nan, classes,
                           effective, total, truncation)
    return undamped.with_damping(damping)
