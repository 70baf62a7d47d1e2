"""Track irregularities as smooth functions of the track coordinate x, with r, r', r''.

The rigid contact of DESIGN.md prescribes, per wheelset at position x,
``z_w ± b0 φ_w = z_rail(x, ±b0) + r_v(x) ± r_c(x)/2`` and ``y_w = y_rail(x) + r_a(x)``,
and its acceleration-level form needs the first and second derivatives along x (the
wheel sees r'(x) v and r''(x) v²). This module provides these three functions and their
derivatives for

* a random profile sampled from a one-sided PSD (:func:`generate_irregularity`; spectra in
  :mod:`vbi_exudyn.track.spectra`);
* a measured profile read from a CSV file (:func:`load_irregularity_csv`);
* a perfect track (:func:`no_irregularity`);

each optionally faded in by a C2-smooth run-in ramp (:meth:`TrackIrregularity.with_run_in_ramp`)
so that a run can start in static equilibrium on a perfect track, and optionally scaled per
direction (:meth:`TrackIrregularity.scaled`: sensitivity studies, a direction switched off
by a factor 0).

Scaling
-------
``scaled(vertical, alignment, cross_level)`` multiplies each direction (r, r', r'') by a
finite factor >= 0. It scales the stored data (the interpolation table's coefficients and
the cosine amplitudes), not the evaluation, so evaluating costs the same and the random
phases and wavenumbers are untouched: a factor 1 returns the profile unchanged
(bit-identical), 0 gives exactly zero in that direction, 0.5 exactly half (a power of two).

Units and signs
---------------
x [m] along the track (X of DESIGN.md); r_v [m] vertical, positive up (+Z); r_a [m]
alignment, positive in +Y; r_c [m] cross-level = height of the rail on the +Y side minus
that of the rail on the −Y side (+Y is the left rail looking in the direction of travel,
since X forward, Z up and the axes are right-handed). Hence the rail profiles are
``z(+b0) = r_v + r_c/2`` and ``z(−b0) = r_v − r_c/2``
(:attr:`IrregularityAtPoints.rail_vertical_plus_y` / ``rail_vertical_minus_y``).
Derivatives are with respect to x: r' [-], r'' [1/m].

The random profile of each direction is a cosine sum sampled from the spectrum
(:mod:`vbi_exudyn.track.sampling`: method, streams, reproducibility).

Evaluation
----------
The cosine sum costs O(N) per point (N = 2000 cosines per direction by default), too
slow for a contact update every time step. :func:`generate_irregularity` therefore
tabulates r, r', r'' once on a uniform grid (spacing ``table_spacing_m``, default λ_min/10)
and evaluates a C2 piecewise quintic Hermite interpolant that matches r, r', r'' at the
nodes (:mod:`vbi_exudyn.track._tables`); r' and r'' are the exact derivatives of the
interpolated r, and the relative errors against the cosine sum are about 3e-8 (r), 1e-6
(r') and 3e-5 (r'') (tests bound them by 1e-6, 1e-5, 1e-4). Points inside the run-in ramp
cost more (the product rule is applied). The table is built in blocks by the
angle-addition identity cos(Ω(X+t)+φ) = cos(ΩX+φ)cos(Ωt) − sin(ΩX+φ)sin(Ωt), which turns
the sum into matrix products. :meth:`TrackIrregularity.evaluate_exact` evaluates the
cosine sum directly.

Measured profiles
-----------------
:func:`load_irregularity_csv` reads a CSV file with a header line naming the columns
``x_m, vertical_m, lateral_m, cross_level_m`` (any order; lateral = alignment r_a;
all in metres; blank lines and lines starting with ``#`` are ignored) and interpolates
each column by a C2 cubic spline (scipy ``CubicSpline``, not-a-knot ends).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from vbi_exudyn._util.arrays import frozen_array
from vbi_exudyn._util.checks import check_integer, check_number, check_seed
from vbi_exudyn._util.text import read_text
from vbi_exudyn.errors import InputError
from vbi_exudyn.track import sampling as sampling_module
from vbi_exudyn.track._tables import _PiecewisePolynomialTable
from vbi_exudyn.track.sampling import (
    SpectralComponents,
    check_band,
    resolve_spectrum,
    sample_spectral_components,
)
from vbi_exudyn.track.spectra import DIRECTIONS, TrackSpectrum

__all__ = [
    "CSV_COLUMNS",
    "IrregularityAtPoints",
    "RunInRamp",
    "SpectralComponents",
    "TrackIrregularity",
    "generate_irregularity",
    "load_irregularity_csv",
    "no_irregularity",
    "sample_spectral_components",
]

#: Column names of a measured-profile CSV file: position, vertical profile r_v,
#: lateral alignment r_a, cross-level r_c (all metres).
CSV_COLUMNS: tuple[str, str, str, str] = ("x_m", "vertical_m", "lateral_m", "cross_level_m")

_MIN_CSV_ROWS = 4


# -------------------------------------------------------------------------- ramp
@dataclass(frozen=True)
class RunInRamp:
    """C2-smooth window w(x) rising from 0 to 1 over [start_m, start_m + length_m].

    w = s(t), t = (x − start_m)/length_m clipped to [0, 1], with the quintic smoothstep
    s(t) = 10t³ − 15t⁴ + 6t⁵, so w, w' and w'' are continuous everywhere
    (w' = w'' = 0 at both ends). A ramped profile is w·r, with derivatives by the product
    rule: (w r)' = w' r + w r', (w r)'' = w'' r + 2 w' r' + w r''.

    Attributes
    ----------
    start_m : float
        Position where the ramp starts [m]; the profile is exactly 0 before it.
    length_m : float
        Ramp length [m], > 0; the profile equals the raw one after start_m + length_m.
    """

    start_m: float
    length_m: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "start_m",
                           check_number(self.start_m, "finite", "ramp_start_m"))
        object.__setattr__(self, "length_m",
                           check_number(self.length_m, "positive", "ramp_length_m"))

    @property
    def end_m(self) -> float:
        """start_m + length_m [m]."""
        return self.start_m + self.length_m

    def window(self, x_m: ArrayLike) -> np.ndarray:
        """w, w' [1/m], w'' [1/m²] at x_m; shape (3, *x.shape)."""
        x = np.asarray(x_m, dtype=float)
        t = (x - self.start_m) * (1.0 / self.length_m)
        np.minimum(t, 1.0, out=t)
        np.maximum(t, 0.0, out=t)
        out = np.empty((3,) + x.shape)
        t_one_minus_t = t * (1.0 - t)
        out[0] = t * t * t * (10.0 + t * (6.0 * t - 15.0))
        out[1] = (30.0 / self.length_m) * t_one_minus_t * t_one_minus_t
        out[2] = (60.0 / self.length_m**2) * t_one_minus_t * (1.0 - 2.0 * t)
        return out


# ---------------------------------------------------------------- the profile object
@dataclass(frozen=True, eq=False)
class IrregularityAtPoints:
    """Irregularities and their x-derivatives at a set of positions.

    Attributes
    ----------
    derivatives : numpy.ndarray
        Shape (3 directions, 3 orders, *x.shape): directions in the order of
        :data:`~vbi_exudyn.track.spectra.DIRECTIONS` (vertical r_v, alignment r_a,
        cross-level r_c), orders (r [m], r' [-], r'' [1/m]).
    """

    derivatives: np.ndarray

    @property
    def vertical(self) -> np.ndarray:
        """r_v, r_v', r_v'' (shape (3, *x.shape))."""
        return self.derivatives[0]

    @property
    def alignment(self) -> np.ndarray:
        """r_a, r_a', r_a'' (shape (3, *x.shape)); lateral, positive in +Y."""
        return self.derivatives[1]

    @property
    def cross_level(self) -> np.ndarray:
        """r_c, r_c', r_c'' (shape (3, *x.shape)); z(+b0 rail) − z(−b0 rail)."""
        return self.derivatives[2]

    @property
    def rail_vertical_plus_y(self) -> np.ndarray:
        """Vertical irregularity of the rail at y = +b0 (left rail): r_v + r_c/2, with
        derivatives (shape (3, *x.shape))."""
        return self.derivatives[0] + 0.5 * self.derivatives[2]

    @property
    def rail_vertical_minus_y(self) -> np.ndarray:
        """Vertical irregularity of the rail at y = −b0 (right rail): r_v − r_c/2, with
        derivatives (shape (3, *x.shape))."""
        return self.derivatives[0] - 0.5 * self.derivatives[2]


@dataclass(frozen=True, eq=False)
class TrackIrregularity:
    """Vertical profile, alignment and cross-level as smooth functions of x.

    Build it with :func:`generate_irregularity`, :func:`load_irregularity_csv` or
    :func:`no_irregularity`; add a run-in ramp with :meth:`with_run_in_ramp`. Immutable.

    Attributes
    ----------
    description : str
        What the profile is (spectrum, band, N, seed; or the CSV file).
    x_range_m : tuple of float or None
        [x_begin, x_end] [m] where the profile is defined; None for the perfect track,
        defined everywhere. Evaluation outside raises :class:`InputError`.
    run_in_ramp : RunInRamp or None
        Window applied to all three directions.
    direction_scales : (float, float, float)
        Factors applied by :meth:`scaled` (vertical, alignment, cross-level), already in
        the data; (1, 1, 1) for an unscaled profile.
    spectral_components : tuple of SpectralComponents or None
        The cosine sums (vertical, alignment, cross-level) of a generated profile.
    """

    description: str
    x_range_m: tuple[float, float] | None
    run_in_ramp: RunInRamp | None = None
    direction_scales: tuple[float, float, float] = (1.0, 1.0, 1.0)
    spectral_components: tuple[SpectralComponents, ...] | None = field(default=None, repr=False)
    _table: _PiecewisePolynomialTable | None = field(default=None, repr=False)

    @property
    def shortest_wavelength_m(self) -> float | None:
        """Shortest wavelength in the profile [m]: 2π / the largest wavenumber of a
        generated profile (directions scaled to 0 left out); None for the perfect track
        and for a measured profile (its wavelength content is not known: the sample
        spacing only bounds it). The time-step accuracy rule of
        :class:`~vbi_exudyn.problem.VBIProblem` uses it."""
        if self.spectral_components is not None:
            largest = [float(np.max(c.wavenumbers_rad_per_m))
                       for c, scale in zip(self.spectral_components, self.direction_scales)
                       if scale != 0.0 and c.wavenumbers_rad_per_m.size]
            return 2 * math.pi / max(largest) if largest and max(largest) > 0 else None
        return None

    # ---- evaluation
    def _positions(self, x_m: ArrayLike) -> tuple[np.ndarray, np.ndarray, float, float]:
        x = np.asarray(x_m, dtype=float)
        flat = x.ravel()
        if not flat.size:
            return x, flat, math.nan, math.nan
        x_min, x_max = flat.min(), flat.max()
        if self.x_range_m is not None:
            low, high = self.x_range_m
            if not (low <= x_min and x_max <= high):
                raise InputError(
                    f"x_m: positions {x_min} … {x_max} m lie outside the irregularity's "
                    f"range [{low}, {high}] m ({self.description})"
                )
        elif not (math.isfinite(x_min) and math.isfinite(x_max)):
            raise InputError("x_m: positions must be finite")
        return x, flat, x_min, x_max

    def _apply_ramp(self, raw: np.ndarray, flat: np.ndarray, x_min: float,
                    x_max: float) -> np.ndarray:
        ramp = self.run_in_ramp
        if ramp is None or flat.size == 0:
            return raw
        if x_min >= ramp.end_m:  # all points on the full profile: w = 1, w' = w'' = 0
            return raw
        if x_max <= ramp.start_m:  # all points before the ramp: w = w' = w'' = 0
            return np.zeros_like(raw)
        w, w1, w2 = ramp.window(flat)
        r, r1, r2 = raw[:, 0], raw[:, 1], raw[:, 2]
        out = np.empty_like(raw)
        out[:, 0] = w * r
        out[:, 1] = w1 * r + w * r1
        out[:, 2] = w2 * r + 2.0 * w1 * r1 + w * r2
        return out

    def evaluate(self, x_m: ArrayLike) -> IrregularityAtPoints:
        """r, r', r'' of all three directions at x_m (fast, tabulated).

        Parameters
        ----------
        x_m : float or array_like
            Positions [m], inside :attr:`x_range_m`.

        Returns
        -------
        IrregularityAtPoints
            ``derivatives`` of shape (3 directions, 3 orders, *x.shape).
        """
        x, flat, x_min, x_max = self._positions(x_m)
        if self._table is None:
            raw = np.zeros((3, 3, flat.size))
        else:
            raw = self._table(flat)
        raw = self._apply_ramp(raw, flat, x_min, x_max)
        return IrregularityAtPoints(raw.reshape((3, 3) + x.shape))

    def evaluate_exact(self, x_m: ArrayLike) -> IrregularityAtPoints:
        """As :meth:`evaluate`, but summing the cosines directly (generated profiles;
        other profiles fall back to :meth:`evaluate`). Slow: O(N) per point."""
        if self.spectral_components is None:
            return self.evaluate(x_m)
        x, flat, x_min, x_max = self._positions(x_m)
        raw = np.stack([component.derivatives(flat) for component in self.spectral_components])
        raw = self._apply_ramp(raw, flat, x_min, x_max)
        return IrregularityAtPoints(raw.reshape((3, 3) + x.shape))

    def vertical(self, x_m: ArrayLike, order: int = 0) -> np.ndarray:
        """Vertical profile r_v [m] (order 0), r_v' [-] (1) or r_v'' [1/m] (2) at x_m."""
        return self.evaluate(x_m).vertical[_check_order(order)]

    def alignment(self, x_m: ArrayLike, order: int = 0) -> np.ndarray:
        """Alignment r_a [m] (order 0), r_a' [-] (1) or r_a'' [1/m] (2) at x_m."""
        return self.evaluate(x_m).alignment[_check_order(order)]

    def cross_level(self, x_m: ArrayLike, order: int = 0) -> np.ndarray:
        """Cross-level r_c [m] (order 0), r_c' [-] (1) or r_c'' [1/m] (2) at x_m."""
        return self.evaluate(x_m).cross_level[_check_order(order)]

    def rail_vertical(self, x_m: ArrayLike, side: int, order: int = 0) -> np.ndarray:
        """Vertical irregularity of one rail: r_v + side·r_c/2 and its derivatives.

        Parameters
        ----------
        x_m : float or array_like
            Positions [m].
        side : {+1, -1}
            +1 for the rail at y = +b0 (left), −1 for y = −b0 (right).
        order : {0, 1, 2}
            Derivative order.
        """
        if side not in (1, -1) or isinstance(side, bool):
            raise InputError(f"side: must be +1 (rail at y = +b0) or -1 (y = -b0), got {side!r}")
        at = self.evaluate(x_m)
        profile = at.rail_vertical_plus_y if side == 1 else at.rail_vertical_minus_y
        return profile[_check_order(order)]

    def with_run_in_ramp(self, ramp_start_m: float, ramp_length_m: float) -> TrackIrregularity:
        """Copy of this profile faded in by a :class:`RunInRamp` (replaces any ramp).

        Parameters
        ----------
        ramp_start_m : float
            Position [m] before which the profile is exactly zero.
        ramp_length_m : float
            Length [m] (> 0) over which the C2 window rises from 0 to 1.
        """
        ramp = RunInRamp(start_m=ramp_start_m, length_m=ramp_length_m)
        return dataclasses.replace(self, run_in_ramp=ramp)

    def scaled(self, vertical: float = 1.0, alignment: float = 1.0,
               cross_level: float = 1.0) -> TrackIrregularity:
        """Copy with each direction multiplied by a factor (module docstring, "Scaling").

        Parameters
        ----------
        vertical, alignment, cross_level : float
            Factors [-] on r_v, r_a, r_c and their derivatives; finite, >= 0 (0 switches
            the direction off). Factors compose: ``p.scaled(a).scaled(b)`` equals
            ``p.scaled(a * b)`` up to round-off.

        Returns
        -------
        TrackIrregularity
            ``self`` when every factor is 1; else a copy whose description and
            :attr:`direction_scales` record the factors. The run-in ramp is kept.
        """
        factors = tuple(check_number(value, "nonnegative", name) for name, value in
                        zip(("vertical", "alignment", "cross_level"),
                            (vertical, alignment, cross_level)))
        if factors == (1.0, 1.0, 1.0):
            return self
        table = None if self._table is None else self._table.scaled(np.array(factors))
        components = None
        if self.spectral_components is not None:
            components = tuple(
                dataclasses.replace(c, amplitudes_m=frozen_array(c.amplitudes_m * f))
                for c, f in zip(self.spectral_components, factors))
        total = (self.direction_scales[0] * factors[0], self.direction_scales[1] * factors[1],
                 self.direction_scales[2] * factors[2])
        base = self.description.split(" (scaled: ")[0]
        description = (f"{base} (scaled: vertical x{total[0]:g}, alignment x{total[1]:g}, "
                       f"cross-level x{total[2]:g})")
        return dataclasses.replace(self, description=description, direction_scales=total,
                                   spectral_components=components, _table=table)


def _check_order(order: int) -> int:
    if isinstance(order, bool) or order not in (0, 1, 2):
        raise InputError(f"order: derivative order must be 0, 1 or 2, got {order!r}")
    return order


# ------------------------------------------------------------------------ factories
#: version of the cached grids (part of their key: a new layout misses)
_GRID_FORMAT = "irregularity grid 1"


def _grid_derivatives(components: tuple[SpectralComponents, ...], x_begin_m: float,
                      spacing_m: float, n_points: int) -> np.ndarray:
    """r, r', r'' of every component at ``x_begin_m + j spacing_m``, j < ``n_points``
    (:meth:`SpectralComponents.on_uniform_grid`), shape (3, n_points, n_components),
    through the on-disk cache (:func:`vbi_exudyn.io.cache.cached_array`: a rerun of the
    same profile loads the grid). The key is everything the grid depends on: each
    component's wavenumbers, amplitudes and phases, the grid, the source of
    :mod:`vbi_exudyn.track.sampling` and the NumPy version."""
    from vbi_exudyn.io.cache import cached_array  # the cache (bridge_fem) only when used

    key = hashlib.sha256()
    key.update(_GRID_FORMAT.encode())
    key.update(Path(sampling_module.__file__).read_bytes())
    key.update(f"numpy {np.__version__}".encode())
    key.update(json.dumps([float(x_begin_m).hex(), float(spacing_m).hex(), int(n_points),
                           len(components)]).encode())
    for component in components:
        for array in (component.wavenumbers_rad_per_m, component.amplitudes_m,
                      component.phases_rad):
            array = np.ascontiguousarray(array, dtype=np.float64)
            key.update(repr(array.shape).encode())
            key.update(array.tobytes())

    def compute() -> np.ndarray:
        return np.stack([component.on_uniform_grid(x_begin_m, spacing_m, n_points)
                         for component in components], axis=-1)

    return cached_array("irregularity", key.hexdigest(), compute,
                        shape=(3, n_points, len(components)))


def no_irregularity() -> TrackIrregularity:
    """The perfect track: r_v = r_a = r_c = 0 (and derivatives) for every x."""
    return TrackIrregularity(description="no irregularity", x_range_m=None)


def generate_irregularity(spectrum: str | TrackSpectrum, *, x_begin_m: float, length_m: float,
                          seed: int,
                          min_wavelength_m: float = 1.0, max_wavelength_m: float = 120.0,
                          n_frequencies: int = 2000, random_frequencies: bool = True,
                          table_spacing_m: float | None = None) -> TrackIrregularity:
    """Random vertical profile, alignment and cross-level from a spectrum.

    A sample of the three track irregularities (r_v, r_a, r_c [m], module docstring for
    signs) over ``[x_begin_m, x_begin_m + length_m]`` of the track coordinate x [m] (the
    x of the bridge model: the deck starts at ``problem.track.x_start``). For a problem
    (``VBIProblem(irregularity=...)``, :func:`~vbi_exudyn.problem.arch_problem`) the
    range must cover every contact position of the run, ``problem.contact_x_range``; fade
    it in with :meth:`TrackIrregularity.with_run_in_ramp` so that the run starts on a
    perfect track (in static equilibrium), as a scenario run does.

    Parameters
    ----------
    spectrum : str or TrackSpectrum
        ``"german_low"``, ``"german_high"``, ``"fra_1"`` … ``"fra_6"``, or a spectrum
        object (:mod:`vbi_exudyn.track.spectra`).
    x_begin_m : float
        First position of the profile [m] (e.g. minus the run-in length).
    length_m : float
        Length of track covered [m], > 0; the profile is defined on
        [x_begin_m, x_begin_m + length_m].
    seed : int
        Non-negative seed; same seed, same profile (streams: :mod:`vbi_exudyn.track.sampling`).
    min_wavelength_m, max_wavelength_m : float, optional
        Wavelength band [m], 0 < λ_min < λ_max (default 1–120 m).
    n_frequencies : int, optional
        Number N of cosines per direction (default 2000).
    random_frequencies : bool, optional
        Random wavenumber in each stratum (default; aperiodic) or midpoints (period
        2π/ΔΩ; refused if shorter than ``length_m``).
    table_spacing_m : float, optional
        Spacing of the interpolation table [m], 0 < h ≤ λ_min/4 (default λ_min/10); the
        spacing used is length_m / ceil(length_m / h) ≤ h. The table holds 432 bytes
        per interval (≈ 4.3 MB per km at the default 0.1 m).
        Its nodal values (r, r', r'' of each direction, 72 bytes per node) are
        cached on disk with the modal bases (:func:`vbi_exudyn.io.cache.cache_dir`):
        the same profile generated again loads them (bit-identical).

    Returns
    -------
    TrackIrregularity
        r [m], r' [-] and r'' [1/m] of each direction at any x of the range
        (:meth:`TrackIrregularity.evaluate`).

    Raises
    ------
    InputError
        An unknown spectrum name or an invalid number (one line naming the argument).

    Examples
    --------
    >>> import vbi_exudyn as vbi
    >>> r = vbi.generate_irregularity("german_low", x_begin_m=-300.0, length_m=600.0,
    ...                               seed=1).with_run_in_ramp(-300.0, 50.0)
    """
    spectrum = resolve_spectrum(spectrum)
    min_wavelength_m, max_wavelength_m = check_band(min_wavelength_m, max_wavelength_m)
    x_begin_m = check_number(x_begin_m, "finite", "x_begin_m")
    length_m = check_number(length_m, "positive", "length_m")
    n_frequencies = check_integer(n_frequencies, "n_frequencies", minimum=1)
    seed = check_seed(seed)
    if table_spacing_m is None:
        table_spacing_m = min_wavelength_m / 10.0
    table_spacing_m = check_number(table_spacing_m, "positive", "table_spacing_m")
    if table_spacing_m > min_wavelength_m / 4.0:
        raise InputError(
            f"table_spacing_m: {table_spacing_m} m is coarser than min_wavelength_m/4 = "
            f"{min_wavelength_m / 4.0} m"
        )
    components = tuple(
        sample_spectral_components(
            spectrum, direction, seed=seed, min_wavelength_m=min_wavelength_m,
            max_wavelength_m=max_wavelength_m, n_frequencies=n_frequencies,
            random_frequencies=random_frequencies)
        for direction in DIRECTIONS
    )
    if not random_frequencies and components[0].repeat_length_m < length_m:
        raise InputError(
            f"n_frequencies: with random_frequencies=False the profile repeats every "
            f"{components[0].repeat_length_m:.1f} m, shorter than length_m = {length_m} m; "
            f"raise n_frequencies or use random frequencies"
        )
    n_intervals = max(1, math.ceil(length_m / table_spacing_m))
    spacing = length_m / n_intervals
    nodes = x_begin_m + spacing * np.arange(n_intervals + 1)
    nodes[-1] = x_begin_m + length_m
    node_derivatives = _grid_derivatives(components, x_begin_m, spacing, n_intervals + 1)
    table = _PiecewisePolynomialTable.quintic_hermite(nodes, node_derivatives)
    band = f"{min_wavelength_m:g}–{max_wavelength_m:g} m"
    grid = "random" if random_frequencies else "midpoint"
    return TrackIrregularity(
        description=(
            f"spectrum {spectrum.name}, band {band}, N = {n_frequencies} ({grid} wavenumbers), "
            f"seed {seed}"
        ),
        x_range_m=table.x_range_m,
        spectral_components=components,
        _table=table,
    )


def load_irregularity_csv(path: str | os.PathLike[str]) -> TrackIrregularity:
    """Measured profile from a CSV file, interpolated by C2 cubic splines.

    Parameters
    ----------
    path : str or os.PathLike
        CSV file with a header line naming the columns :data:`CSV_COLUMNS`
        (``x_m, vertical_m, lateral_m, cross_level_m``, any order, metres), then at least
        four data rows with strictly increasing, finite x_m and finite values. Blank lines
        and lines starting with ``#`` are ignored. Error messages name the file, the
        column and the row (its line number in the file).

    Returns
    -------
    TrackIrregularity
        Defined on [first x_m, last x_m].
    """
    path = Path(path)
    text = read_text(path, "irregularity CSV")
    lines = [
        (number, line.strip()) for number, line in enumerate(text.splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not lines:
        raise InputError(f"{path}: header: no header line (expected {', '.join(CSV_COLUMNS)})")
    header_number, header_line = lines[0]
    header = [name.strip() for name in header_line.split(",")]
    if all(_is_number(name) for name in header):
        raise InputError(
            f"{path}: header: line {header_number} holds numbers; the first line must name "
            f"the columns {', '.join(CSV_COLUMNS)}"
        )
    for name in header:
        if name not in CSV_COLUMNS:
            raise InputError(
                f"{path}: {name or '(empty)'}: unknown column (expected {', '.join(CSV_COLUMNS)})"
            )
        if header.count(name) > 1:
            raise InputError(f"{path}: {name}: column appears more than once")
    for name in CSV_COLUMNS:
        if name not in header:
            raise InputError(f"{path}: {name}: required column missing")
    rows = lines[1:]
    if len(rows) < _MIN_CSV_ROWS:
        raise InputError(
            f"{path}: x_m: {len(rows)} data rows; at least {_MIN_CSV_ROWS} are needed"
        )
    data = np.empty((len(rows), len(header)))
    for row_index, (number, line) in enumerate(rows):
        fields = [value.strip() for value in line.split(",")]
        if len(fields) != len(header):
            raise InputError(
                f"{path}: row {number}: {len(fields)} fields, the header names {len(header)}"
            )
        for column_index, value in enumerate(fields):
            try:
                number_value = float(value)
            except ValueError:
                raise InputError(
                    f"{path}: {header[column_index]}: row {number}: {value!r} is not a number"
                ) from None
            if not math.isfinite(number_value):
                raise InputError(
                    f"{path}: {header[column_index]}: row {number}: {value!r} is not finite"
                )
            data[row_index, column_index] = number_value
    x = data[:, header.index("x_m")]
    steps = np.diff(x)
    if np.any(steps <= 0.0):
        bad = int(np.argmax(steps <= 0.0)) + 1
        raise InputError(
            f"{path}: x_m: row {rows[bad][0]}: x = {x[bad]} m does not increase "
            f"(previous row x = {x[bad - 1]} m)"
        )
    values = np.stack(
        [data[:, header.index(name)] for name in ("vertical_m", "lateral_m", "cross_level_m")],
        axis=-1,
    )
    spline = CubicSpline(x, values, axis=0, bc_type="not-a-knot")
    # scipy PPoly: c[m, i] multiplies (x - x_i)**(3 - m); reorder to ascending powers
    value_coefficients = np.transpose(spline.c[::-1], (1, 0, 2))
    table = _PiecewisePolynomialTable.from_polynomials(x, value_coefficients)
    return TrackIrregularity(
        description=f"measured profile {path}", x_range_m=table.x_range_m, _table=table,
    )


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
