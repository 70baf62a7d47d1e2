"""Spectral sampling of one irregularity direction: the cosine sum r(x) and its derivatives.

Spectra: :mod:`vbi_exudyn.track.spectra`; the smooth profile object built from three such
sums: :mod:`vbi_exudyn.track.irregularity`.

Spectral representation
-----------------------
A stationary Gaussian profile with one-sided PSD S(Ω) on the wavenumber band
[Ω_min, Ω_max] = [2π/λ_max, 2π/λ_min] is sampled by the spectral representation
(Shinozuka & Deodatis, Appl. Mech. Rev. 44 (1991))::

    r(x) = Σ_k a_k cos(Ω_k x + φ_k),   a_k = sqrt(2 S(Ω_k) ΔΩ),   ΔΩ = (Ω_max − Ω_min)/N

with φ_k independent and uniform on [0, 2π). Its variance is Σ a_k²/2 = Σ S(Ω_k) ΔΩ ≈
∫ S dΩ over the band. The wavenumbers are Ω_k = Ω_min + (k + u_k) ΔΩ, k = 0 … N−1:
with ``random_frequencies=True`` (default) u_k is uniform on [0, 1), one random
wavenumber inside each of the N equal strata, so the sum has NO period (the random
perturbation of the frequencies proposed by Shinozuka & Jan, J. Sound Vib. 25 (1972));
with ``random_frequencies=False`` u_k = 1/2 (midpoints) and the sum repeats its pattern
every ``2π/ΔΩ = 2π N / (Ω_max − Ω_min)`` metres (2017 m for the
default band 1–120 m and N = 2000), so a request longer than that is refused.
Derivatives are exact: r' = −Σ a_k Ω_k sin(·), r'' = −Σ a_k Ω_k² cos(·).

Randomness and reproducibility
------------------------------
Direction d (0 vertical, 1 alignment, 2 cross-level) draws from its own stream
``numpy.random.Generator(PCG64(SeedSequence(seed, spawn_key=(d,))))``: first the N
offsets u_k, then the N phases (the offsets are drawn even for the uniform grid, so both
grids share phases). Directions are thus independent, and a given seed gives the same
phases whatever the spectrum (common random numbers across a sweep). The wavenumbers,
amplitudes and phases are bit-identical on every machine (PCG64 and SeedSequence are
platform independent). Floating-point caveat: the EVALUATED profile goes through libm
cos/sin (numpy may use different SIMD kernels on different CPUs) and BLAS matrix
products, so values are bit-identical for the same seed on the same machine and numpy/
BLAS build, and agree across machines to round-off (~1e-13 relative), not bit for bit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from vbi_exudyn._util.arrays import frozen_array
from vbi_exudyn._util.checks import check_integer, check_number, check_seed
from vbi_exudyn.errors import InputError
from vbi_exudyn.track.spectra import DIRECTIONS, TrackSpectrum, track_spectrum

__all__ = ["SpectralComponents", "sample_spectral_components"]

_BLOCK_POINTS = 256  # points per block of the angle-addition tabulation
_DIRECT_CHUNK_POINTS = 2048  # points per chunk of the direct cosine sum


def check_band(min_wavelength_m: Any, max_wavelength_m: Any) -> tuple[float, float]:
    """The wavelength band [m], 0 < λ_min < λ_max; else an InputError."""
    min_wavelength_m = check_number(min_wavelength_m, "positive", "min_wavelength_m")
    max_wavelength_m = check_number(max_wavelength_m, "positive", "max_wavelength_m")
    if not min_wavelength_m < max_wavelength_m:
        raise InputError(
            f"max_wavelength_m: the wavelength band is empty or inverted "
            f"(min_wavelength_m = {min_wavelength_m} m, max_wavelength_m = {max_wavelength_m} m)"
        )
    return min_wavelength_m, max_wavelength_m


def resolve_spectrum(spectrum: str | TrackSpectrum) -> TrackSpectrum:
    """A spectrum object from a name (:func:`~vbi_exudyn.track.spectra.track_spectrum`)."""
    if isinstance(spectrum, TrackSpectrum):
        return spectrum
    return track_spectrum(spectrum)


@dataclass(frozen=True, eq=False)
class SpectralComponents:
    """Cosine sum r(x) = Σ_k a_k cos(Ω_k x + φ_k) of one irregularity direction.

    Attributes
    ----------
    direction : str
        ``"vertical"``, ``"alignment"`` or ``"cross_level"``.
    wavenumbers_rad_per_m : numpy.ndarray
        Ω_k [rad/m], shape (N,), increasing.
    amplitudes_m : numpy.ndarray
        a_k = sqrt(2 S(Ω_k) ΔΩ) [m], shape (N,).
    phases_rad : numpy.ndarray
        φ_k [rad], shape (N,), uniform on [0, 2π).
    wavenumber_step_rad_per_m : float
        ΔΩ [rad/m], width of each wavenumber stratum.
    """

    direction: str
    wavenumbers_rad_per_m: np.ndarray
    amplitudes_m: np.ndarray
    phases_rad: np.ndarray
    wavenumber_step_rad_per_m: float

    @property
    def variance_m2(self) -> float:
        """Ensemble (and long-record) variance Σ a_k²/2 [m²]."""
        return float(0.5 * np.sum(self.amplitudes_m**2))

    @property
    def repeat_length_m(self) -> float:
        """2π/ΔΩ [m]: period of the midpoint-grid sum; beyond it a jittered sum adds no
        new spectral resolution."""
        return 2.0 * math.pi / self.wavenumber_step_rad_per_m

    def derivatives(self, x_m: ArrayLike) -> np.ndarray:
        """r, r', r'' by direct summation (exact up to round-off).

        Parameters
        ----------
        x_m : float or array_like
            Positions [m].

        Returns
        -------
        numpy.ndarray
            Shape (3, *x.shape): r [m], r' [-], r'' [1/m].
        """
        x = np.asarray(x_m, dtype=float)
        flat = x.ravel()
        omega = self.wavenumbers_rad_per_m
        weights = np.stack(
            [self.amplitudes_m, self.amplitudes_m * omega, self.amplitudes_m * omega**2]
        )
        out = np.empty((3, flat.size))
        for begin in range(0, flat.size, _DIRECT_CHUNK_POINTS):
            chunk = flat[begin:begin + _DIRECT_CHUNK_POINTS]
            phase = np.multiply.outer(chunk, omega)
            phase += self.phases_rad
            cosine = np.cos(phase)
            sine = np.sin(phase)
            out[0, begin:begin + chunk.size] = cosine @ weights[0]
            out[1, begin:begin + chunk.size] = -(sine @ weights[1])
            out[2, begin:begin + chunk.size] = -(cosine @ weights[2])
        return out.reshape((3,) + x.shape)

    def on_uniform_grid(self, x_begin_m: float, spacing_m: float, n_points: int,
                        n_orders: int = 3) -> np.ndarray:
        """r and its derivatives at x_begin + j·spacing, j = 0 … n_points−1.

        Uses the angle-addition identity block by block (matrix products), about two
        orders of magnitude faster than :meth:`derivatives` for long grids; agrees with it
        to round-off (~1e-13 relative).

        Parameters
        ----------
        x_begin_m : float
            First grid position [m].
        spacing_m : float
            Grid spacing [m], > 0.
        n_points : int
            Number of grid points, > 0.
        n_orders : int, optional
            1 (r only), 2 (r, r') or 3 (r, r', r''; default).

        Returns
        -------
        numpy.ndarray
            Shape (n_orders, n_points).
        """
        x_begin_m = check_number(x_begin_m, "finite", "x_begin_m")
        spacing_m = check_number(spacing_m, "positive", "spacing_m")
        n_points = check_integer(n_points, "n_points", minimum=1)
        if n_orders not in (1, 2, 3):
            raise InputError(f"n_orders: must be 1, 2 or 3, got {n_orders!r}")
        omega = self.wavenumbers_rad_per_m
        amplitude = self.amplitudes_m
        block = min(_BLOCK_POINTS, n_points)
        n_blocks = -(-n_points // block)
        block_start = x_begin_m + np.arange(n_blocks) * (block * spacing_m)
        block_phase = np.multiply.outer(block_start, omega)
        block_phase += self.phases_rad
        cos_block, sin_block = np.cos(block_phase), np.sin(block_phase)
        offset_phase = np.multiply.outer(omega, np.arange(block) * spacing_m)
        offset_basis = np.concatenate([np.cos(offset_phase), np.sin(offset_phase)])
        # cos(θ+τ) = cosθ cosτ − sinθ sinτ;  sin(θ+τ) = sinθ cosτ + cosθ sinτ
        left_factors = (
            (cos_block * amplitude, -sin_block * amplitude),
            (-sin_block * (amplitude * omega), -cos_block * (amplitude * omega)),
            (-cos_block * (amplitude * omega**2), sin_block * (amplitude * omega**2)),
        )
        out = np.empty((n_orders, n_blocks * block))
        for order in range(n_orders):
            left = np.concatenate(left_factors[order], axis=1)
            out[order] = (left @ offset_basis).ravel()
        return out[:, :n_points]


def sample_spectral_components(spectrum: str | TrackSpectrum, direction: str, *, seed: int,
                               min_wavelength_m: float = 1.0, max_wavelength_m: float = 120.0,
                               n_frequencies: int = 2000,
                               random_frequencies: bool = True) -> SpectralComponents:
    """Sample the cosine sum of one direction from a spectrum.

    Parameters
    ----------
    spectrum : str or TrackSpectrum
        Spectrum name (``"german_low"``, ``"german_high"``, ``"fra_1"`` … ``"fra_6"``) or
        spectrum object.
    direction : {"vertical", "alignment", "cross_level"}
        Direction; selects the PSD and the random stream (module docstring).
    seed : int
        Non-negative seed of the PCG64 generator.
    min_wavelength_m, max_wavelength_m : float, optional
        Wavelength band [m], 0 < λ_min < λ_max (default 1–120 m).
    n_frequencies : int, optional
        Number N of cosines (default 2000).
    random_frequencies : bool, optional
        One random wavenumber per stratum (default, aperiodic) or stratum midpoints
        (periodic with period 2π/ΔΩ).

    Returns
    -------
    SpectralComponents
    """
    spectrum = resolve_spectrum(spectrum)
    if direction not in DIRECTIONS:
        raise InputError(
            f"direction: unknown irregularity direction {direction!r}; "
            f"expected one of {', '.join(DIRECTIONS)}"
        )
    min_wavelength_m, max_wavelength_m = check_band(min_wavelength_m, max_wavelength_m)
    n_frequencies = check_integer(n_frequencies, "n_frequencies", minimum=1)
    seed = check_seed(seed)
    omega_min = 2.0 * math.pi / max_wavelength_m
    omega_max = 2.0 * math.pi / min_wavelength_m
    step = (omega_max - omega_min) / n_frequencies
    stream = np.random.SeedSequence(seed, spawn_key=(DIRECTIONS.index(direction),))
    generator = np.random.Generator(np.random.PCG64(stream))
    offsets = generator.random(n_frequencies)
    phases = 2.0 * math.pi * generator.random(n_frequencies)
    if not random_frequencies:
        offsets = np.full(n_frequencies, 0.5)
    omega = omega_min + (np.arange(n_frequencies) + offsets) * step
    amplitudes = np.sqrt(2.0 * spectrum.psd(direction, omega) * step)
    return SpectralComponents(
        direction=direction,
        wavenumbers_rad_per_m=frozen_array(omega),
        amplitudes_m=frozen_array(amplitudes),
        phases_rad=frozen_array(phases),
        wavenumber_step_rad_per_m=step,
    )
