"""One-sided power spectral densities of track irregularities.

Three directions are described, with the symbols of the rigid-contact constraint in
DESIGN.md (z_w ± b0 φ_w = z_rail + r_v ± r_c/2, y_w = y_rail + r_a):

``"vertical"``
    vertical profile r_v [m] (mean of the two rails' vertical irregularities);
``"alignment"``
    alignment r_a [m] (lateral irregularity, positive in +Y);
``"cross_level"``
    cross-level r_c [m], the HEIGHT DIFFERENCE between the rail on the +Y side
    (left, looking in the direction of travel) and the rail on the −Y side. It is not
    an angle: the contact constraint adds +r_c/2 at y = +b0 and −r_c/2 at y = −b0.

Every PSD is one-sided, in wavenumber Ω [rad/m], with units m²/(rad/m): the variance of
an irregularity band-limited to [Ω1, Ω2] is ∫_{Ω1}^{Ω2} S(Ω) dΩ (no factor 2, no 2π).
A PSD given per cycle/m converts as S_Ω = S_f / (2π).

German high-speed spectra (low and high interference)
-----------------------------------------------------
With the constants Ωc = 0.8246, Ωr = 0.0206, Ωs = 0.4380 rad/m (as collected in the
project's ``reference/data-sources.md``, "Track irregularity spectra"; the constants,
roughness values and formulas below agree with several public VBI implementations found
with the project's search tools)::

    S_v(Ω) = A_v Ωc² / ((Ω² + Ωr²)(Ω² + Ωc²))
    S_a(Ω) = A_a Ωc² / ((Ω² + Ωr²)(Ω² + Ωc²))
    S_θ(Ω) = (A_v / b²) Ωc² Ω² / ((Ω² + Ωr²)(Ω² + Ωc²)(Ω² + Ωs²))      [rad²/(rad/m)]

low interference A_v = 4.032e-7, A_a = 2.119e-7 m²·rad/m (= m·rad); high interference
A_v = 1.080e-6, A_a = 6.125e-7 m²·rad/m. The published cross-level spectrum S_θ is the
spectrum of the cross-level ANGLE θ = r_c / (2b), with b = 0.75 m half the distance
between the rolling circles. Since this package uses the height difference r_c,
``psd("cross_level", Ω)`` returns S_rc = (2b)² S_θ = 4 A_v Ωc² Ω² / (...); b cancels, so
the height-difference PSD is exactly the one the angle spectrum was built from.
:meth:`TrackSpectrum.cross_level_angle_psd` returns S_θ for a chosen half spacing
(b = 0.75 m reproduces the published angle formula). Applying r_c at the contact points
±b0 = ±0.7465 m instead of ±0.75 m changes the roll angle by 0.5 %, which is far below
the spectrum's own uncertainty; we accept it and do not rescale.

FRA classes 1–6
---------------
From Hamid, A., Rasmussen, K., Baluja, M., Yang, T.-L. (1983), "Analytical descriptions of
track geometry variations", US Federal Railroad Administration report
DOT/FRA/ORD-83/03 (final report for May 1976 – July 1981)::

    S_v(Ω) = k A_v Ωc² / (Ω² (Ω² + Ωc²))
    S_a(Ω) = k A_a Ωc² / (Ω² (Ω² + Ωc²))
    S_c(Ω) = 4 k A_v Ωc² / ((Ω² + Ωc²)(Ω² + Ωs²))          (height difference, m²/(rad/m))

with k = 0.25, Ωc = 0.8245 rad/m and, per class (A in cm²·rad/m, converted here to
m²·rad/m by 1e-4; Ωs in rad/m):

=====  =======  =======  ======
class  A_v      A_a      Ωs
=====  =======  =======  ======
1      1.2107   3.3634   0.6046
2      1.0181   1.2107   0.9308
3      0.6816   0.4128   0.8520
4      0.5376   0.3027   1.1312
5      0.2095   0.0762   0.8209
6      0.0339   0.0339   0.4380
=====  =======  =======  ======

Source check (done with the project's search tools): the report's bibliographic record
(title, authors, FRA technical report) was found; its table itself was not in the stored
material. The class values of A_v (1.2107e-4 … 0.0339e-4 m²·rad/m), Ωc = 0.8245 rad/m,
k = 0.25 and the vertical formula agree with two independent public implementations
(Python and MATLAB VBI codes). A_a and Ωs are the values commonly quoted from the report
in the railway-dynamics literature; they could not be checked against the report itself.
The FRA vertical and alignment PSDs grow as 1/Ω² at long wavelengths, so their variance
depends strongly on the longest wavelength kept (λ_max).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from vbi_exudyn._util.checks import check_number
from vbi_exudyn.errors import InputError

__all__ = [
    "DIRECTIONS",
    "FRA_CLASS_TABLE",
    "GERMAN_HALF_ROLLING_CIRCLE_DISTANCE_M",
    "SPECTRUM_NAMES",
    "TrackSpectrum",
    "fra_spectrum",
    "track_spectrum",
]

#: Irregularity directions, in the order used by every array of this package.
DIRECTIONS: tuple[str, str, str] = ("vertical", "alignment", "cross_level")

#: Half the distance between the rolling circles used by the German cross-level
#: spectrum [m].
GERMAN_HALF_ROLLING_CIRCLE_DISTANCE_M = 0.75

_GERMAN_CUTOFF_WAVENUMBER = 0.8246  # Ωc [rad/m]
_GERMAN_ROLL_OFF_WAVENUMBER = 0.0206  # Ωr [rad/m]
_GERMAN_CROSS_LEVEL_WAVENUMBER = 0.4380  # Ωs [rad/m]
_GERMAN_ROUGHNESS_M2_RAD_PER_M = {  # (A_v, A_a) [m²·rad/m]
    "low": (4.032e-7, 2.119e-7),
    "high": (1.080e-6, 6.125e-7),
}

_FRA_CUTOFF_WAVENUMBER = 0.8245  # Ωc [rad/m]
_FRA_SAFETY_FACTOR = 0.25  # k [-]
_CM2_TO_M2 = 1.0e-4

#: FRA class table as published: class -> (A_v [cm²·rad/m], A_a [cm²·rad/m], Ωs [rad/m]).
FRA_CLASS_TABLE: dict[int, tuple[float, float, float]] = {
    1: (1.2107, 3.3634, 0.6046),
    2: (1.0181, 1.2107, 0.9308),
    3: (0.6816, 0.4128, 0.8520),
    4: (0.5376, 0.3027, 1.1312),
    5: (0.2095, 0.0762, 0.8209),
    6: (0.0339, 0.0339, 0.4380),
}

#: Every spectrum name accepted by :func:`track_spectrum`.
SPECTRUM_NAMES: tuple[str, ...] = ("german_low", "german_high") + tuple(
    f"fra_{track_class}" for track_class in FRA_CLASS_TABLE
)


def _check_direction(direction: str) -> int:
    if direction not in DIRECTIONS:
        raise InputError(
            f"direction: unknown irregularity direction {direction!r}; "
            f"expected one of {', '.join(DIRECTIONS)}"
        )
    return DIRECTIONS.index(direction)


def _as_wavenumbers(wavenumber_rad_per_m: ArrayLike) -> np.ndarray:
    wavenumber = np.asarray(wavenumber_rad_per_m, dtype=float)
    if not np.all(np.isfinite(wavenumber)) or np.any(wavenumber <= 0.0):
        raise InputError("wavenumber_rad_per_m: every wavenumber must be finite and > 0 rad/m")
    return wavenumber


@dataclass(frozen=True)
class TrackSpectrum:
    """A one-sided track-irregularity spectrum for the three directions.

    Build it with :func:`track_spectrum` or :func:`fra_spectrum`.

    Attributes
    ----------
    name : str
        Spectrum name, one of :data:`SPECTRUM_NAMES`.
    family : str
        ``"german"`` or ``"fra"``.
    vertical_roughness_m2_rad_per_m : float
        A_v [m²·rad/m].
    alignment_roughness_m2_rad_per_m : float
        A_a [m²·rad/m].
    cutoff_wavenumber_rad_per_m : float
        Ωc [rad/m].
    cross_level_wavenumber_rad_per_m : float
        Ωs [rad/m].
    roll_off_wavenumber_rad_per_m : float
        Ωr [rad/m] (German spectra only; 0 for FRA).
    fra_factor : float
        k [-] (FRA only; 1 for the German spectra).
    """

    name: str
    family: str
    vertical_roughness_m2_rad_per_m: float
    alignment_roughness_m2_rad_per_m: float
    cutoff_wavenumber_rad_per_m: float
    cross_level_wavenumber_rad_per_m: float
    roll_off_wavenumber_rad_per_m: float = 0.0
    fra_factor: float = 1.0

    def psd(self, direction: str, wavenumber_rad_per_m: ArrayLike) -> np.ndarray:
        """One-sided PSD S(Ω) of one direction.

        Parameters
        ----------
        direction : {"vertical", "alignment", "cross_level"}
            Irregularity direction; cross-level is the rail height difference r_c [m].
        wavenumber_rad_per_m : float or array_like
            Ω [rad/m], finite and > 0.

        Returns
        -------
        numpy.ndarray
            S(Ω) [m²/(rad/m)], same shape as the wavenumbers.
        """
        index = _check_direction(direction)
        omega2 = _as_wavenumbers(wavenumber_rad_per_m) ** 2
        cutoff2 = self.cutoff_wavenumber_rad_per_m**2
        cross2 = self.cross_level_wavenumber_rad_per_m**2
        a_v = self.vertical_roughness_m2_rad_per_m
        a_a = self.alignment_roughness_m2_rad_per_m
        if self.family == "german":
            base = cutoff2 / ((omega2 + self.roll_off_wavenumber_rad_per_m**2) * (omega2 + cutoff2))
            if index == 0:
                return a_v * base
            if index == 1:
                return a_a * base
            return 4.0 * a_v * base * omega2 / (omega2 + cross2)
        k = self.fra_factor
        if index == 0:
            return k * a_v * cutoff2 / (omega2 * (omega2 + cutoff2))
        if index == 1:
            return k * a_a * cutoff2 / (omega2 * (omega2 + cutoff2))
        return 4.0 * k * a_v * cutoff2 / ((omega2 + cutoff2) * (omega2 + cross2))

    def cross_level_angle_psd(self, wavenumber_rad_per_m: ArrayLike,
                              half_spacing_m: float) -> np.ndarray:
        """PSD of the cross-level angle θ = r_c / (2 half_spacing) [rad²/(rad/m)].

        Parameters
        ----------
        wavenumber_rad_per_m : float or array_like
            Ω [rad/m], finite and > 0.
        half_spacing_m : float
            Half the lateral distance over which r_c is measured [m] (0.75 m for the
            German spectra's rolling circles; 0.7465 m is half the contact spacing b0).
        """
        half = check_number(half_spacing_m, "positive", "half_spacing_m")
        return self.psd("cross_level", wavenumber_rad_per_m) / (2.0 * half) ** 2


def fra_spectrum(track_class: int) -> TrackSpectrum:
    """FRA track class 1 (worst) … 6 (best) spectrum, table of Hamid et al. (1983).

    Parameters
    ----------
    track_class : int
        FRA class, 1–6.
    """
    if isinstance(track_class, bool) or track_class not in FRA_CLASS_TABLE:
        raise InputError(
            f"track_class: FRA class {track_class!r} does not exist; FRA classes are 1-6"
        )
    a_v_cm2, a_a_cm2, cross_level_wavenumber = FRA_CLASS_TABLE[track_class]
    return TrackSpectrum(
        name=f"fra_{track_class}",
        family="fra",
        vertical_roughness_m2_rad_per_m=a_v_cm2 * _CM2_TO_M2,
        alignment_roughness_m2_rad_per_m=a_a_cm2 * _CM2_TO_M2,
        cutoff_wavenumber_rad_per_m=_FRA_CUTOFF_WAVENUMBER,
        cross_level_wavenumber_rad_per_m=cross_level_wavenumber,
        fra_factor=_FRA_SAFETY_FACTOR,
    )


def track_spectrum(name: str) -> TrackSpectrum:
    """Spectrum by name.

    Parameters
    ----------
    name : str
        ``"german_low"``, ``"german_high"`` (low / high interference) or ``"fra_1"`` …
        ``"fra_6"`` (FRA track classes).

    Returns
    -------
    TrackSpectrum
    """
    if isinstance(name, str) and name.startswith("german_"):
        level = name[len("german_"):]
        if level in _GERMAN_ROUGHNESS_M2_RAD_PER_M:
            a_v, a_a = _GERMAN_ROUGHNESS_M2_RAD_PER_M[level]
            return TrackSpectrum(
                name=name,
                family="german",
                vertical_roughness_m2_rad_per_m=a_v,
                alignment_roughness_m2_rad_per_m=a_a,
                cutoff_wavenumber_rad_per_m=_GERMAN_CUTOFF_WAVENUMBER,
                cross_level_wavenumber_rad_per_m=_GERMAN_CROSS_LEVEL_WAVENUMBER,
                roll_off_wavenumber_rad_per_m=_GERMAN_ROLL_OFF_WAVENUMBER,
            )
    if isinstance(name, str) and name.startswith("fra_"):
        suffix = name[len("fra_"):]
        if suffix.isdigit():
            if int(suffix) not in FRA_CLASS_TABLE:
                raise InputError(
                    f"spectrum: unknown FRA class {int(suffix)} in {name!r}; FRA classes are 1-6"
                )
            return fra_spectrum(int(suffix))
    raise InputError(
        f"spectrum: unknown spectrum {name!r}; expected one of {', '.join(SPECTRUM_NAMES)}"
    )
