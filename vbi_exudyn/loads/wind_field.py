"""Turbulent wind along a bridge deck: mean-speed profiles, spectra, coherence and a seeded
spectral-representation generator of the fluctuations u(t), w(t) at points along X.

Axes and components (DESIGN.md)
-------------------------------
X along the bridge, Y lateral, Z up. The mean wind blows horizontally across the bridge,
along ±Y (the paper, Sect. 3: "constantly along the lateral direction"). ``u`` is the
along-wind fluctuation (positive in the direction the wind blows, i.e. along the bridge's
±Y) and ``w`` the vertical fluctuation (positive up, +Z), both in m/s, at points
``x_1 < x_2 < ... < x_n`` along the deck. u and w are generated independently (no u–w
cross-spectrum); each is a zero-mean stationary Gaussian process in time with the same
one-sided auto-spectrum S(n) at every point (all points at the deck height z) and the
Davenport root-coherence between points j and k

    coh_jk(n) = exp(−C n |x_j − x_k| / U),

C the decay coefficient (typical range 7–16, ../shared/reference/data-sources.md; the
default 10 here is a mid-range choice, not a published value for this bridge).

Mean speed (:class:`WindProfile`)
---------------------------------
``U`` is the mean speed at deck height. Other heights (the arch ribs) scale it by a power
law ``U(z) ∝ z^α`` (default α = 0.16, open terrain), a log law ``U(z) ∝ ln(z/z0)``
(default z0 = 0.05 m) or a uniform profile. Heights are above ground (or water); the
deck height above ground is a parameter (default :data:`DEFAULT_DECK_HEIGHT`, an estimate:
the paper does not give it).

Spectra (one-sided, in Hz, reduced frequency f = n z / U; data-sources.md, "Wind")
---------------------------------------------------------------------------------
* u, ``"kaimal"``: n S_u / u*² = 102 f / (1 + 33 f)^(5/3) (the constants of Kaimal &
  Finnigan 1994; Kaimal et al. 1972 print 105); σ_u² = 4.64 u*² over all n;
* u, ``"simiu"``: n S_u / u*² = 200 f / (1 + 50 f)^(5/3) (Simiu & Scanlan); σ_u² = 6 u*²;
* w, ``"panofsky"``: n S_w / u*² = 6 f / (1 + 4 f)² (Panofsky & McCormick / Lumley &
  Panofsky); σ_w² = 1.5 u*²;
* w, ``"kaimal"``: n S_w / u*² = 2 f / (1 + 5 f^(5/3)); σ_w² ≈ 1.51 u*².

The turbulence level is given either as the friction velocity u* [m/s] or as the
along-wind turbulence intensity I_u = σ_u / U [-], σ_u taken over ALL frequencies of the
chosen u spectrum (u*² = (I_u U)² / (σ_u²/u*²)); the w spectrum uses the same u*.
:func:`friction_velocity_log_law` gives u* = κ U / ln(z / z0) from a roughness length.

Generation method
-----------------
Spectral representation with double-indexed frequencies (Deodatis, "Simulation of ergodic
multivariate stochastic processes", J. Eng. Mech. 122(8) (1996) 778–787) and the
closed-form Cholesky factor of Cao, Xiang & Zhou ("Simulation of stochastic wind velocity
field on long-span bridges", J. Eng. Mech. 126(1) (2000) 1–6), evaluated with the FFT.
This is the method the paper cites for its Fig. 6 (Cao, Xiang et al. 2000).

Cross-spectral matrix and its factor. With identical spectra and the exponential
(Davenport) coherence, S(n) R(n) with ``R_jk = exp(−a |x_j − x_k|)``, ``a = C n / U``. For
ordered points R is the covariance of a Markov chain along x, so its lower Cholesky
factor is explicit:

    G_jm = exp(−a (x_j − x_m)) · s_m   (m ≤ j),   G_jm = 0 (m > j),
    s_1 = 1,   s_m = sqrt(1 − exp(−2 a (x_m − x_{m−1})))   (m ≥ 2),

and R = G Gᵀ (telescoping sum). For equally spaced points, exp(−a (x_j − x_m)) =
C_Δ^(j−m) with C_Δ = exp(−a Δ), which is Cao–Xiang–Zhou's closed form; the expression
above extends it to unequal spacing (e.g. the deck's FE node x positions).
:func:`davenport_factor` returns G (tests compare G Gᵀ with R and G with
``numpy.linalg.cholesky``).

Simulation formula. The band [f_min, f_max] is cut into N blocks of width Δf; in block l
(l = 0 … N−1) point m owns the frequency ``f_ml = f_min + l Δf + m Δf / n`` (Deodatis'
double indexing, m = 1 … n). Then

    x_j(t) = Σ_{m=1..j} Σ_{l=0..N−1} sqrt(2 Δf S̄_l) G_jm(f̄_l) cos(2π f_ml t + φ_ml),

φ_ml independent, uniform on [0, 2π). Two documented departures from the textbook form,
both aimed at short records with coarse Δf:

* ``S̄_l Δf`` is the integral of S over block l (8-point Gauss–Legendre) instead of
  S(f_ml) Δf, so the variance of every point equals ∫ S dn over the band whatever Δf
  (a point value misrepresents the steep low-frequency part of S when Δf is
  coarse);
* G is evaluated at the block centre f̄_l, so Σ_m G_jm² = 1 exactly (each point has
  exactly the target spectrum block by block) and the block's cross-spectrum has exactly
  the Davenport coherence at f̄_l.

FFT evaluation (Deodatis 1996): with t_p = p Δt and Δf Δt = 1/M (M integer),

    x_j(t_p) = Re Σ_m exp(i 2π (f_min + m Δf / n) t_p) h_jm(p mod M),
    h_jm(p) = Σ_l B_jml exp(i 2π l p / M),   B_jml = sqrt(2 Δf S̄_l) G_jm(f̄_l) e^{iφ_ml},

one length-M FFT per pair m ≤ j (n(n+1)/2 FFTs). By default M is the smallest fast FFT
length ≥ the number of time samples, so Δf ≈ 1/duration (no finer structure is visible
in a record of that length); ``frequency_step_hz`` sets Δf explicitly (rounded so that
1/(Δf Δt) is an integer). The sample functions are periodic with period n/Δf and
ergodic in correlation over one period (Deodatis 1996); the first point, which has one
line per block, resolves the spectrum only to Δf. f_max may not exceed the Nyquist
frequency 1/(2Δt); the actual f_max is f_min + N Δf with N = floor((f_max − f_min)/Δf),
so it never exceeds the request (recorded in :class:`WindFieldSettings`).

Cost: n(n+1)/2 FFTs of length M ≈ duration/Δt per component. Measured on the 2-core
development machine (numpy 2, scipy pocketfft, one thread): 141 points (0–140 m at 1 m),
Δt = 0.01 s, u and w: 0.29 s for 10 s, 0.9 s for 30 s; with Δf = 0.01 Hz forced
(M = 10 000) 3 s.

Randomness and reproducibility
------------------------------
Component c (0 = u, 1 = w) draws its n × N phases, row m = 1 … n, from
``numpy.random.Generator(PCG64(SeedSequence(seed, spawn_key=(c,))))``. The phases are
bit-identical on every platform; the field goes through FFTs and libm exp/cos, so it is
bit-identical for the same seed on the same machine and library build, and agrees to
round-off elsewhere.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.integrate

from vbi_exudyn.datafile import check_number
from vbi_exudyn.errors import InputError

__all__ = [
    "VON_KARMAN",
    "DEFAULT_DECK_HEIGHT",
    "DEFAULT_COHERENCE_DECAY",
    "DEFAULT_F_MAX_HZ",
    "U_SPECTRA",
    "W_SPECTRA",
    "WindProfile",
    "friction_velocity_log_law",
    "spectrum",
    "variance_ratio",
    "band_variance",
    "friction_velocity_from_intensity",
    "davenport_coherence",
    "davenport_factor",
    "points_along",
    "WindFieldSettings",
    "WindField",
    "generate_wind_field",
]

#: von Kármán constant of the log law [-].
VON_KARMAN = 0.40
#: Default deck height above ground or water [m] — an estimate; the paper does not give it.
DEFAULT_DECK_HEIGHT = 20.0
#: Default Davenport decay coefficient C [-] (mid-range of 7–16, data-sources.md).
DEFAULT_COHERENCE_DECAY = 10.0
#: Default upper frequency of the simulated band [Hz] (capped at the Nyquist frequency).
DEFAULT_F_MAX_HZ = 10.0

#: Spectrum names for the along-wind component u.
U_SPECTRA = ("kaimal", "simiu")
#: Spectrum names for the vertical component w.
W_SPECTRA = ("panofsky", "kaimal")

_GAUSS_POINTS = 8  # Gauss–Legendre points per frequency block
_MAX_FFT_ELEMENTS = 4_000_000  # complex entries per FFT batch (memory bound)
# Threads of the batched FFTs: one, so that parallel sweeps (one case per process) do not
# oversubscribe the cores. pocketfft computes every 1-D transform the same way whatever
# the thread count (checked: bit-identical fields with 1 and 2 threads).
_FFT_WORKERS = 1


# ----------------------------------------------------------------------------- checks
def _number(value, rule: str, name: str) -> float:
    if isinstance(value, bool):
        raise InputError(f"{name}: must be a number, got {value!r}")
    return check_number(value, rule, name)


def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise InputError(f"seed: must be a non-negative integer, got {seed!r}")
    return int(seed)


def _component(component: str) -> str:
    if component not in ("u", "w"):
        raise InputError(f"component: must be 'u' or 'w', got {component!r}")
    return component


def _spectrum_name(component: str, name) -> str:
    allowed = U_SPECTRA if _component(component) == "u" else W_SPECTRA
    key = str(name).lower() if isinstance(name, str) else name
    if key not in allowed:
        raise InputError(f"{component}_spectrum: unknown spectrum {name!r}; choose from {allowed}")
    return key


def _freeze(array) -> np.ndarray:
    array = np.ascontiguousarray(array, dtype=float)
    array.setflags(write=False)
    return array


# ----------------------------------------------------------------------------- profile
@dataclass(frozen=True)
class WindProfile:
    """Mean wind speed as a function of height, scaled to a reference height.

    Parameters
    ----------
    kind : {"power", "log", "uniform"}
        ``U(z) = U_ref (z / z_ref)^α``, ``U(z) = U_ref ln(z / z0) / ln(z_ref / z0)`` or
        ``U(z) = U_ref``.
    exponent : float
        Power-law exponent α [-], >= 0 (default 0.16, open terrain).
    roughness_length : float
        Log-law roughness length z0 [m], > 0 (default 0.05 m, EN 1991-1-4 terrain II).
        Heights at or below z0 give zero speed.
    """

    kind: str = "power"
    exponent: float = 0.16
    roughness_length: float = 0.05

    def __post_init__(self) -> None:
        if self.kind not in ("power", "log", "uniform"):
            raise InputError(f"profile: unknown kind {self.kind!r}; choose 'power', 'log' "
                             "or 'uniform'")
        object.__setattr__(self, "exponent",
                           _number(self.exponent, "nonnegative", "profile.exponent"))
        object.__setattr__(self, "roughness_length", _number(
            self.roughness_length, "positive", "profile.roughness_length"))

    def speed(self, reference_speed: float, reference_height: float, height) -> np.ndarray:
        """Mean speed [m/s] at ``height`` (array, m above ground) given U at a reference.

        Parameters
        ----------
        reference_speed : float
            U at ``reference_height`` [m/s], >= 0.
        reference_height : float
            [m] above ground, > 0 (> z0 for the log law).
        height : float or array
            Heights [m] above ground; negative heights are an error.
        """
        u_ref = _number(reference_speed, "nonnegative", "mean_speed")
        z_ref = _number(reference_height, "positive", "reference_height")
        z = np.asarray(height, dtype=float)
        if not np.all(np.isfinite(z)) or np.any(z < 0):
            raise InputError("height: heights above ground must be finite and >= 0")
        if self.kind == "uniform":
            return np.full(z.shape, u_ref)
        if self.kind == "power":
            return u_ref * (z / z_ref) ** self.exponent
        z0 = self.roughness_length
        if z_ref <= z0:
            raise InputError(f"reference_height: {z_ref} m is not above the roughness "
                             f"length {z0} m")
        return u_ref * np.log(np.maximum(z, z0) / z0) / math.log(z_ref / z0)


def friction_velocity_log_law(mean_speed: float, height: float,
                              roughness_length: float) -> float:
    """Friction velocity u* = κ U / ln(z / z0) [m/s] of the neutral log law (κ = 0.40).

    Parameters
    ----------
    mean_speed : float
        U at ``height`` [m/s], >= 0.
    height : float
        [m] above ground, > z0.
    roughness_length : float
        z0 [m], > 0.
    """
    u = _number(mean_speed, "nonnegative", "mean_speed")
    z = _number(height, "positive", "height")
    z0 = _number(roughness_length, "positive", "roughness_length")
    if z <= z0:
        raise InputError(f"height: {z} m must exceed the roughness length {z0} m")
    return VON_KARMAN * u / math.log(z / z0)


# ----------------------------------------------------------------------------- spectra
def _reduced_shape(component: str, name: str, f: np.ndarray) -> np.ndarray:
    """g(f) with S(n) = u*² (z/U) g(f), i.e. n S / u*² = f g(f)."""
    if component == "u":
        a, b = (102.0, 33.0) if name == "kaimal" else (200.0, 50.0)
        return a / (1.0 + b * f) ** (5.0 / 3.0)
    if name == "panofsky":
        return 6.0 / (1.0 + 4.0 * f) ** 2
    return 2.0 / (1.0 + 5.0 * f ** (5.0 / 3.0))


def variance_ratio(component: str, name: str) -> float:
    """σ² / u*² of a spectrum integrated over all frequencies [-].

    Kaimal u 4.636, Simiu u 6.0, Panofsky w 1.5, Kaimal w 1.509 (closed forms).
    """
    component = _component(component)
    name = _spectrum_name(component, name)
    if component == "u":
        a, b = (102.0, 33.0) if name == "kaimal" else (200.0, 50.0)
        return 1.5 * a / b
    if name == "panofsky":
        return 1.5
    p = 5.0 / 3.0  # ∫ dx / (1 + x^p) = (π/p) / sin(π/p)
    return 2.0 * 5.0 ** (-1.0 / p) * (math.pi / p) / math.sin(math.pi / p)


def spectrum(component: str, name: str, frequency_hz, mean_speed: float, height: float,
             friction_velocity: float) -> np.ndarray:
    """One-sided auto-spectrum S(n) [m²/s² per Hz] of u or w (see the module docstring).

    Parameters
    ----------
    component : {"u", "w"}
    name : str
        One of :data:`U_SPECTRA` (u) or :data:`W_SPECTRA` (w).
    frequency_hz : float or array
        n [Hz], >= 0.
    mean_speed : float
        U [m/s], > 0.
    height : float
        z [m] above ground, > 0.
    friction_velocity : float
        u* [m/s], >= 0.
    """
    component = _component(component)
    name = _spectrum_name(component, name)
    u = _number(mean_speed, "positive", "mean_speed")
    z = _number(height, "positive", "height")
    u_star = _number(friction_velocity, "nonnegative", "friction_velocity")
    n = np.asarray(frequency_hz, dtype=float)
    return u_star ** 2 * (z / u) * _reduced_shape(component, name, n * z / u)


def band_variance(component: str, name: str, f_min_hz: float, f_max_hz: float,
                  mean_speed: float, height: float, friction_velocity: float) -> float:
    """∫ S dn over [f_min, f_max] [m²/s²] (closed form where one exists, else quadrature)."""
    component = _component(component)
    name = _spectrum_name(component, name)
    f_lo, f_hi = _check_band(f_min_hz, f_max_hz)
    u = _number(mean_speed, "positive", "mean_speed")
    z = _number(height, "positive", "height")
    u_star = _number(friction_velocity, "nonnegative", "friction_velocity")
    r_lo, r_hi = f_lo * z / u, f_hi * z / u  # ∫ S dn = u*² ∫ g(f) df
    if component == "u":
        a, b = (102.0, 33.0) if name == "kaimal" else (200.0, 50.0)
        prim = lambda r: -1.5 * a / b * (1.0 + b * r) ** (-2.0 / 3.0)  # noqa: E731
    elif name == "panofsky":
        prim = lambda r: -1.5 / (1.0 + 4.0 * r)  # noqa: E731
    else:
        value, _ = scipy.integrate.quad(lambda r: float(_reduced_shape(component, name, r)),
                                        r_lo, r_hi, limit=200, epsabs=0.0, epsrel=1e-10)
        return u_star ** 2 * value
    return u_star ** 2 * float(prim(r_hi) - prim(r_lo))


def _block_integrals(component: str, name: str, lower: np.ndarray, width: float) -> np.ndarray:
    """∫ g(f) df over blocks [lower_l, lower_l + width] (Gauss–Legendre)."""
    nodes, weights = np.polynomial.legendre.leggauss(_GAUSS_POINTS)
    f = lower[:, None] + 0.5 * width * (nodes[None, :] + 1.0)
    return 0.5 * width * (_reduced_shape(component, name, f) @ weights)


def friction_velocity_from_intensity(intensity: float, mean_speed: float,
                                     u_spectrum: str = "kaimal") -> float:
    """u* [m/s] from the along-wind turbulence intensity I_u = σ_u / U [-].

    σ_u is the standard deviation over all frequencies of ``u_spectrum``:
    u* = I_u U / sqrt(σ_u² / u*²).
    """
    i_u = _number(intensity, "nonnegative", "turbulence_intensity")
    u = _number(mean_speed, "nonnegative", "mean_speed")
    return i_u * u / math.sqrt(variance_ratio("u", u_spectrum))


# ----------------------------------------------------------------------------- coherence
def _check_points(x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 1:
        raise InputError("x: give a 1-D array of at least one point position [m]")
    if not np.all(np.isfinite(x)):
        raise InputError("x: point positions must be finite")
    if x.size > 1 and not np.all(np.diff(x) > 0):
        raise InputError("x: spacing must be > 0 (positions strictly increasing along X)")
    return x


def davenport_coherence(separation_m, frequency_hz, decay: float, mean_speed: float) -> np.ndarray:
    """Davenport root-coherence exp(−C n Δ / U) [-] (broadcast over Δ and n)."""
    c = _number(decay, "positive", "coherence_decay")
    u = _number(mean_speed, "positive", "mean_speed")
    return np.exp(-c * np.abs(np.asarray(separation_m, float))
                  * np.asarray(frequency_hz, float) / u)


def _factor_column(x: np.ndarray, m: int, a: np.ndarray) -> np.ndarray:
    """Rows j >= m of column m of the closed-form factor, for decay rates a = C n / U.

    Returns an array (n − m, len(a)): exp(−a (x_j − x_m)) s_m.
    """
    g = np.exp(-np.outer(x[m:] - x[m], a))
    if m > 0:
        g *= np.sqrt(-np.expm1(-2.0 * a * (x[m] - x[m - 1])))[None, :]
    return g


def davenport_factor(x, frequency_hz: float, decay: float, mean_speed: float) -> np.ndarray:
    """Closed-form lower Cholesky factor G of the Davenport coherence matrix at one frequency.

    ``G @ G.T`` equals ``exp(−C n |x_j − x_k| / U)`` (see the module docstring; for equal
    spacing this is the factor of Cao, Xiang & Zhou 2000).

    Parameters
    ----------
    x : (n,) array
        Point positions [m], strictly increasing.
    frequency_hz : float
        n [Hz], >= 0.
    decay : float
        C [-], > 0.
    mean_speed : float
        U [m/s], > 0.

    Returns
    -------
    (n, n) array
    """
    x = _check_points(x)
    c = _number(decay, "positive", "coherence_decay")
    u = _number(mean_speed, "positive", "mean_speed")
    f = _number(frequency_hz, "nonnegative", "frequency_hz")
    a = np.array([c * f / u])
    g = np.zeros((x.size, x.size))
    for m in range(x.size):
        g[m:, m] = _factor_column(x, m, a)[:, 0]
    return g


def points_along(x_start: float, x_end: float, spacing: float) -> np.ndarray:
    """Equally spaced points from ``x_start`` to ``x_end`` [m] (both included).

    The spacing is adjusted down so that it divides the length (141 points for 0–140 m at
    1 m).
    """
    x0 = _number(x_start, "finite", "x_start")
    x1 = _number(x_end, "finite", "x_end")
    h = _number(spacing, "positive", "spacing")
    if not x1 > x0:
        raise InputError(f"x_end: must exceed x_start ({x0} m), got {x1}")
    n = max(1, int(math.ceil((x1 - x0) / h - 1e-9)))
    return np.linspace(x0, x1, n + 1)


# ----------------------------------------------------------------------------- field
def _check_band(f_min_hz, f_max_hz) -> tuple[float, float]:
    f_lo = _number(f_min_hz, "nonnegative", "f_min_hz")
    f_hi = _number(f_max_hz, "positive", "f_max_hz")
    if not f_hi > f_lo:
        raise InputError(f"f_max_hz: the frequency band is empty (f_min_hz = {f_lo} Hz, "
                         f"f_max_hz = {f_hi} Hz)")
    return f_lo, f_hi


@dataclass(frozen=True)
class WindFieldSettings:
    """Inputs and derived discretisation of a generated :class:`WindField`.

    Attributes
    ----------
    mean_speed : float
        U at deck height [m/s].
    height : float
        Deck height above ground z [m] (enters the spectra).
    friction_velocity : float
        u* [m/s].
    u_spectrum, w_spectrum : str
    coherence_decay_u, coherence_decay_w : float
        Davenport C of u and w [-].
    f_min_hz, f_max_hz : float
        The simulated band [Hz]; f_max_hz is the actual upper edge f_min + N Δf.
    frequency_step_hz : float
        Δf [Hz], with Δf Δt = 1 / fft_length.
    n_blocks : int
        N, blocks of width Δf in the band.
    fft_length : int
        M.
    dt : float
        Time step [s].
    seed : int
    """

    mean_speed: float
    height: float
    friction_velocity: float
    u_spectrum: str
    w_spectrum: str
    coherence_decay_u: float
    coherence_decay_w: float
    f_min_hz: float
    f_max_hz: float
    frequency_step_hz: float
    n_blocks: int
    fft_length: int
    dt: float
    seed: int


@dataclass(frozen=True, eq=False)
class WindField:
    """Wind fluctuations u(t), w(t) at points along the deck, on a uniform time grid.

    Attributes
    ----------
    times : (n_t,) array
        0, Δt, …, (n_t − 1) Δt [s].
    points : (n_p, 3) array
        Point coordinates (x, y, z) in the model's axes [m] (x strictly increasing).
    u, w : (n_t, n_p) arrays
        Along-wind (positive downwind, i.e. along the wind direction ±Y) and vertical
        (positive up) fluctuations [m/s]; time is axis 0.
    settings : WindFieldSettings
    target_std_u, target_std_w : float
        sqrt(∫ S dn) over the simulated band [m/s]: the standard deviation every point
        has in the ensemble (and, over one period, in time).

    Notes
    -----
    :meth:`at` interpolates linearly in time (exact on the grid) and, for query positions,
    linearly along x between the points (this lowers the variance midway between points
    where adjacent points are weakly coherent, i.e. at high frequency; use points at the
    load nodes to avoid it).
    """

    times: np.ndarray
    points: np.ndarray
    u: np.ndarray
    w: np.ndarray
    settings: WindFieldSettings
    target_std_u: float
    target_std_w: float

    @property
    def x(self) -> np.ndarray:
        """Point positions along X [m]."""
        return self.points[:, 0]

    @property
    def n_points(self) -> int:
        return int(self.points.shape[0])

    @property
    def dt(self) -> float:
        return self.settings.dt

    @property
    def duration(self) -> float:
        """Last time of the grid [s]."""
        return float(self.times[-1])

    @property
    def mean_speed(self) -> float:
        """U at deck height [m/s]."""
        return self.settings.mean_speed

    @property
    def period(self) -> float:
        """Period of the sample functions, n_points / Δf [s]."""
        return self.n_points / self.settings.frequency_step_hz

    def time_weights(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Indices i and weights r with value(t) = (1 − r) v[i] + r v[i + 1].

        Raises
        ------
        InputError
            If a time lies outside [0, duration] (beyond a 1e-9 s tolerance).
        """
        t = np.asarray(t, dtype=float)
        end = self.duration
        if np.any(~np.isfinite(t)) or np.any(t < -1e-9) or np.any(t > end + 1e-9):
            raise InputError(f"t: outside the wind field's time range 0..{end:g} s; "
                             "generate a longer field")
        s = np.clip(t / self.dt, 0.0, self.times.size - 1)
        i = np.minimum(np.floor(s).astype(np.int64), max(self.times.size - 2, 0))
        return i, s - i

    def interpolation_matrix(self, x) -> np.ndarray:
        """(len(x), n_p) matrix of linear interpolation along X from the points to ``x``.

        Raises
        ------
        InputError
            If a position lies outside the points' x range (1e-9 m tolerance).
        """
        xq = np.atleast_1d(np.asarray(x, dtype=float))
        xp = self.x
        if np.any(~np.isfinite(xq)) or np.any(xq < xp[0] - 1e-9) or np.any(xq > xp[-1] + 1e-9):
            raise InputError(f"x: positions must lie within the wind field's points "
                             f"{xp[0]:g}..{xp[-1]:g} m")
        out = np.zeros((xq.size, xp.size))
        if xp.size == 1:
            out[:, 0] = 1.0
            return out
        k = np.clip(np.searchsorted(xp, xq, side="right") - 1, 0, xp.size - 2)
        r = np.clip((xq - xp[k]) / (xp[k + 1] - xp[k]), 0.0, 1.0)
        rows = np.arange(xq.size)
        out[rows, k] = 1.0 - r
        out[rows, k + 1] += r
        return out

    def at(self, t, x=None) -> tuple[np.ndarray, np.ndarray]:
        """u and w [m/s] at time(s) t (linear in time), at the points or at positions x.

        Parameters
        ----------
        t : float or array
            Time(s) [s] within [0, duration].
        x : array, optional
            Positions along X [m] (linear interpolation between the points).

        Returns
        -------
        u, w : arrays of shape t.shape + (n,)
        """
        i, r = self.time_weights(t)
        r = r[..., None]
        u = (1.0 - r) * self.u[i] + r * self.u[np.minimum(i + 1, self.times.size - 1)]
        w = (1.0 - r) * self.w[i] + r * self.w[np.minimum(i + 1, self.times.size - 1)]
        if x is not None:
            matrix = self.interpolation_matrix(x)
            u, w = u @ matrix.T, w @ matrix.T
        return u, w


def _synthesise(x: np.ndarray, amplitude: np.ndarray, a: np.ndarray, phases: np.ndarray,
                f_lo: float, df: float, fft_length: int, n_t: int, dt: float) -> np.ndarray:
    """x_j(t_p), shape (n_t, n): FFT evaluation of the double-indexed sum."""
    n = x.size
    out = np.zeros((n, n_t))
    p = np.arange(n_t)
    idx = None if n_t <= fft_length else p % fft_length
    t = p * dt
    rows_per_batch = max(1, _MAX_FFT_ELEMENTS // fft_length)
    for m in range(n):
        coeff = amplitude * np.exp(1j * phases[m])  # (N,)
        mod = np.exp(2j * np.pi * (f_lo + (m + 1) * df / n) * t)
        g = _factor_column(x, m, a)  # (n − m, N)
        for r0 in range(0, n - m, rows_per_batch):
            r1 = min(n - m, r0 + rows_per_batch)
            h = scipy.fft.ifft(g[r0:r1] * coeff, n=fft_length, axis=1, norm="forward",
                               overwrite_x=True, workers=_FFT_WORKERS)
            h = h[:, :n_t] if idx is None else h[:, idx]
            np.multiply(h, mod, out=h)
            out[m + r0:m + r1] += h.real
    return out.T


def generate_wind_field(x, *, mean_speed: float, duration: float, dt: float, seed: int,
                        turbulence_intensity: float | None = None,
                        friction_velocity: float | None = None,
                        height: float = DEFAULT_DECK_HEIGHT,
                        u_spectrum: str = "kaimal", w_spectrum: str = "panofsky",
                        coherence_decay_u: float = DEFAULT_COHERENCE_DECAY,
                        coherence_decay_w: float = DEFAULT_COHERENCE_DECAY,
                        f_min_hz: float = 0.0, f_max_hz: float | None = None,
                        frequency_step_hz: float | None = None,
                        y: float = 0.0, z: float = 0.0) -> WindField:
    """Generate u(t), w(t) at points along the deck (method: module docstring).

    Parameters
    ----------
    x : (n,) array
        Point positions along X [m], strictly increasing (spacing > 0), e.g.
        :func:`points_along` (0, 140, 1.0) or the x of the deck's load nodes.
    mean_speed : float
        U at deck height [m/s], >= 0. U = 0 gives an all-zero field.
    duration : float
        Record length [s], > 0; the grid is 0, Δt, …, ceil(duration/Δt) Δt.
    dt : float
        Time step Δt [s], > 0.
    seed : int
        >= 0; the phases of u and w come from independent PCG64 streams of this seed.
    turbulence_intensity : float, optional
        I_u = σ_u / U over all frequencies [-], >= 0. Give this or ``friction_velocity``.
    friction_velocity : float, optional
        u* [m/s], >= 0.
    height : float
        Deck height above ground z [m], > 0 (default :data:`DEFAULT_DECK_HEIGHT`).
    u_spectrum : {"kaimal", "simiu"}
    w_spectrum : {"panofsky", "kaimal"}
    coherence_decay_u, coherence_decay_w : float
        Davenport decay C of u and w [-], > 0.
    f_min_hz, f_max_hz : float
        Simulated band [Hz]; default 0 to min(:data:`DEFAULT_F_MAX_HZ`, 1/(2Δt)).
        f_max above the Nyquist frequency 1/(2Δt) is an error.
    frequency_step_hz : float, optional
        Δf [Hz], > 0; default ≈ 1/duration (the smallest fast FFT length M ≥ n_t, Δf =
        1/(M Δt)). Rounded so that 1/(Δf Δt) is an integer.
    y, z : float
        Model coordinates of the point line [m] (recorded in ``points``).

    Returns
    -------
    WindField

    Raises
    ------
    InputError
        Naming the argument: negative speed or intensity, both or neither of intensity
        and u*, unknown spectrum, decay <= 0, empty band, f_max above Nyquist, spacing <= 0.
    """
    x = _check_points(x)
    u_mean = _number(mean_speed, "nonnegative", "mean_speed")
    duration = _number(duration, "positive", "duration")
    dt = _number(dt, "positive", "dt")
    seed = _check_seed(seed)
    z_deck = _number(height, "positive", "height")
    u_spec = _spectrum_name("u", u_spectrum)
    w_spec = _spectrum_name("w", w_spectrum)
    c_u = _number(coherence_decay_u, "positive", "coherence_decay_u")
    c_w = _number(coherence_decay_w, "positive", "coherence_decay_w")
    y = _number(y, "finite", "y")
    z = _number(z, "finite", "z")
    if (turbulence_intensity is None) == (friction_velocity is None):
        raise InputError("turbulence_intensity: give either turbulence_intensity or "
                         "friction_velocity (exactly one)")
    if friction_velocity is None:
        u_star = friction_velocity_from_intensity(turbulence_intensity, u_mean, u_spec)
    else:
        u_star = _number(friction_velocity, "nonnegative", "friction_velocity")
    nyquist = 0.5 / dt
    f_hi_req = min(DEFAULT_F_MAX_HZ, nyquist) if f_max_hz is None else f_max_hz
    f_lo, f_hi_req = _check_band(f_min_hz, f_hi_req)
    if f_hi_req > nyquist * (1 + 1e-12):
        raise InputError(f"f_max_hz: {f_hi_req} Hz is above the Nyquist frequency "
                         f"1/(2 dt) = {nyquist:g} Hz")
    n_t = int(math.ceil(duration / dt - 1e-9)) + 1
    if frequency_step_hz is None:
        fft_length = scipy.fft.next_fast_len(n_t)
    else:
        step = _number(frequency_step_hz, "positive", "frequency_step_hz")
        fft_length = max(1, int(round(1.0 / (step * dt))))
    df = 1.0 / (fft_length * dt)
    n_blocks = int(math.floor((f_hi_req - f_lo) / df + 1e-9))
    while n_blocks > 0 and f_lo + n_blocks * df > nyquist * (1 + 1e-12):
        n_blocks -= 1
    if n_blocks < 1:
        raise InputError(f"f_max_hz: the band {f_lo:g}..{f_hi_req:g} Hz is narrower than "
                         f"the frequency step {df:g} Hz (empty band)")
    settings = WindFieldSettings(
        mean_speed=u_mean, height=z_deck, friction_velocity=u_star, u_spectrum=u_spec,
        w_spectrum=w_spec, coherence_decay_u=c_u, coherence_decay_w=c_w, f_min_hz=f_lo,
        f_max_hz=f_lo + n_blocks * df, frequency_step_hz=df, n_blocks=n_blocks,
        fft_length=fft_length, dt=dt, seed=seed)
    times = dt * np.arange(n_t)
    points = np.column_stack([x, np.full(x.size, y), np.full(x.size, z)])
    fields = []
    stds = []
    for c, (comp, name, decay) in enumerate((("u", u_spec, c_u), ("w", w_spec, c_w))):
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(c,))))
        phases = rng.uniform(0.0, 2.0 * np.pi, size=(x.size, n_blocks))
        if u_mean == 0.0 or u_star == 0.0:
            fields.append(np.zeros((n_t, x.size)))
            stds.append(0.0)
            continue
        scale = z_deck / u_mean  # f = n z / U
        lower = f_lo + df * np.arange(n_blocks)
        block_var = u_star ** 2 * _block_integrals(comp, name, lower * scale, df * scale)
        amplitude = np.sqrt(2.0 * block_var)
        a = decay * (lower + 0.5 * df) / u_mean
        fields.append(_synthesise(x, amplitude, a, phases, f_lo, df, fft_length, n_t, dt))
        stds.append(float(np.sqrt(block_var.sum())))
    return WindField(times=_freeze(times), points=_freeze(points), u=_freeze(fields[0]),
                     w=_freeze(fields[1]), settings=settings, target_std_u=stds[0],
                     target_std_w=stds[1])
