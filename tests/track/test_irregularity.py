"""Acceptance tests of the track-irregularity generator (issue 4, item 4).

Tolerances (all explicit below):
* PSD: Welch estimate of a long sample vs the target, |exp(mean log(est/target)) − 1| ≤ 0.10
  over the Welch bins strictly inside the band (3 bins away from each edge), and the same
  bound on each of four log-spaced sub-bands (so a tilted spectrum cannot hide in the mean).
* standard deviation of the sample vs sqrt(∫ S dΩ) over the band (scipy quad): ≤ 5 %.
* finite differences (central, step 1e-3 m): |FD − analytic| ≤ 1e-4 · max|analytic| for
  r' and r''.
* table vs direct cosine sum: ≤ 1e-6 (r), 1e-5 (r'), 1e-4 (r'') relative to max|·|.
"""
from __future__ import annotations

import functools
import math
import time

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import welch

from vbi_exudyn.errors import InputError
from vbi_exudyn.track.irregularity import (
    CSV_COLUMNS,
    RunInRamp,
    generate_irregularity,
    load_irregularity_csv,
    no_irregularity,
    sample_spectral_components,
)
from vbi_exudyn.track.spectra import (
    DIRECTIONS,
    FRA_CLASS_TABLE,
    SPECTRUM_NAMES,
    fra_spectrum,
    track_spectrum,
)

MIN_WAVELENGTH_M = 1.0
MAX_WAVELENGTH_M = 120.0
SAMPLE_SPACING_M = 0.25  # Nyquist 2 cycles/m, twice the band's top (1 cycle/m)
SAMPLE_POINTS = 2**16  # 16.4 km per seed
WELCH_SEGMENT_POINTS = 4096  # 1024 m segments, resolution 1/1024 cycles/m
SEEDS = (0, 1, 2)
PSD_TOLERANCE = 0.10
STD_TOLERANCE = 0.05
FD_STEP_M = 1e-3
FD_TOLERANCE = 1e-4

CASES = [(name, direction) for name in SPECTRUM_NAMES for direction in DIRECTIONS]
CASE_IDS = [f"{name}-{direction}" for name, direction in CASES]


@functools.cache
def long_samples(name: str, direction: str) -> tuple[np.ndarray, ...]:
    """One 16.4 km record per seed, default band and N, sampled every 0.25 m."""
    records = []
    for seed in SEEDS:
        components = sample_spectral_components(
            name, direction, seed=seed,
            min_wavelength_m=MIN_WAVELENGTH_M, max_wavelength_m=MAX_WAVELENGTH_M)
        records.append(components.on_uniform_grid(0.0, SAMPLE_SPACING_M, SAMPLE_POINTS, n_orders=1)[0])
    return tuple(records)


def band_variance(name: str, direction: str) -> float:
    spectrum = track_spectrum(name)
    value, _ = quad(lambda omega: float(spectrum.psd(direction, omega)),
                    2.0 * math.pi / MAX_WAVELENGTH_M, 2.0 * math.pi / MIN_WAVELENGTH_M,
                    limit=200, epsabs=0.0, epsrel=1e-10)
    return value


# ------------------------------------------------------------------ spectra themselves
@pytest.mark.parametrize("name, direction", CASES, ids=CASE_IDS)
def test_welch_psd_matches_target(name, direction):
    fs = 1.0 / SAMPLE_SPACING_M  # samples per metre
    estimates = []
    for record in long_samples(name, direction):
        frequency, psd_per_cycle = welch(
            record, fs=fs, window="hann", nperseg=WELCH_SEGMENT_POINTS,
            noverlap=WELCH_SEGMENT_POINTS // 2, detrend=False)
        estimates.append(psd_per_cycle)
    # S_Ω(Ω) = S_f(f) / (2π) at Ω = 2π f: m²/(cycle/m) -> m²/(rad/m)
    estimate = np.mean(estimates, axis=0) / (2.0 * math.pi)
    step = frequency[1] - frequency[0]
    inside = ((frequency > 1.0 / MAX_WAVELENGTH_M + 3 * step)
              & (frequency < 1.0 / MIN_WAVELENGTH_M - 3 * step))
    assert inside.sum() > 900
    log_ratio = np.log(estimate[inside] / track_spectrum(name).psd(direction, 2 * math.pi * frequency[inside]))
    assert abs(math.exp(log_ratio.mean()) - 1.0) <= PSD_TOLERANCE
    # the same bound on four log-spaced sub-bands: the shape, not only the level
    edges = np.geomspace(frequency[inside][0], frequency[inside][-1] * (1 + 1e-12), 5)
    for low, high in zip(edges[:-1], edges[1:]):
        sub = (frequency[inside] >= low) & (frequency[inside] < high)
        assert sub.sum() >= 3
        assert abs(math.exp(log_ratio[sub].mean()) - 1.0) <= PSD_TOLERANCE, (low, high)


@pytest.mark.parametrize("name, direction", CASES, ids=CASE_IDS)
def test_standard_deviation_matches_band_integral(name, direction):
    target = math.sqrt(band_variance(name, direction))
    records = long_samples(name, direction)
    pooled = math.sqrt(np.mean([np.var(record) for record in records]))
    assert abs(pooled / target - 1.0) <= STD_TOLERANCE
    for record in records:  # each 16 km record on its own, too
        assert abs(np.std(record) / target - 1.0) <= STD_TOLERANCE


@pytest.mark.parametrize("name, direction", CASES, ids=CASE_IDS)
def test_sum_of_component_variances_matches_integral(name, direction):
    components = sample_spectral_components(name, direction, seed=11)
    assert abs(components.variance_m2 / band_variance(name, direction) - 1.0) <= 0.01


def test_german_formulas_and_cross_level_units():
    omega = np.geomspace(0.05, 6.0, 7)
    c, r, s, b = 0.8246, 0.0206, 0.4380, 0.75
    for name, (a_v, a_a) in {"german_low": (4.032e-7, 2.119e-7),
                             "german_high": (1.080e-6, 6.125e-7)}.items():
        spectrum = track_spectrum(name)
        base = c**2 / ((omega**2 + r**2) * (omega**2 + c**2))
        np.testing.assert_allclose(spectrum.psd("vertical", omega), a_v * base, rtol=1e-14)
        np.testing.assert_allclose(spectrum.psd("alignment", omega), a_a * base, rtol=1e-14)
        published_angle = (a_v / b**2) * c**2 * omega**2 / (
            (omega**2 + r**2) * (omega**2 + c**2) * (omega**2 + s**2))
        np.testing.assert_allclose(spectrum.cross_level_angle_psd(omega, 0.75), published_angle, rtol=1e-14)
        # height difference between the rails = (2b)^2 x angle PSD
        np.testing.assert_allclose(spectrum.psd("cross_level", omega), 4 * b**2 * published_angle, rtol=1e-14)


@pytest.mark.parametrize("track_class", sorted(FRA_CLASS_TABLE))
def test_fra_formulas_and_si_conversion(track_class):
    a_v_cm2, a_a_cm2, omega_s = FRA_CLASS_TABLE[track_class]
    spectrum = fra_spectrum(track_class)
    assert spectrum is not None and track_spectrum(f"fra_{track_class}") == spectrum
    assert spectrum.vertical_roughness_m2_rad_per_m == pytest.approx(a_v_cm2 * 1e-4, rel=1e-15)
    assert spectrum.alignment_roughness_m2_rad_per_m == pytest.approx(a_a_cm2 * 1e-4, rel=1e-15)
    omega = np.geomspace(0.05, 6.0, 7)
    k, c = 0.25, 0.8245
    np.testing.assert_allclose(spectrum.psd("vertical", omega),
                               k * a_v_cm2 * 1e-4 * c**2 / (omega**2 * (omega**2 + c**2)), rtol=1e-14)
    np.testing.assert_allclose(spectrum.psd("alignment", omega),
                               k * a_a_cm2 * 1e-4 * c**2 / (omega**2 * (omega**2 + c**2)), rtol=1e-14)
    np.testing.assert_allclose(spectrum.psd("cross_level", omega),
                               4 * k * a_v_cm2 * 1e-4 * c**2 / ((omega**2 + c**2) * (omega**2 + omega_s**2)),
                               rtol=1e-14)


def test_fra_table_as_published():
    assert FRA_CLASS_TABLE == {
        1: (1.2107, 3.3634, 0.6046), 2: (1.0181, 1.2107, 0.9308), 3: (0.6816, 0.4128, 0.8520),
        4: (0.5376, 0.3027, 1.1312), 5: (0.2095, 0.0762, 0.8209), 6: (0.0339, 0.0339, 0.4380)}


# ------------------------------------------------------------ the generated profile
@functools.cache
def generated(name: str = "german_high", seed: int = 7, length_m: float = 400.0):
    return generate_irregularity(name, x_begin_m=-100.0, length_m=length_m, seed=seed)


@pytest.mark.parametrize("name", SPECTRUM_NAMES)
def test_derivatives_match_finite_differences(name):
    irregularity = generated(name)
    x = np.linspace(-99.0, 299.0, 1501) + 0.0123
    at = irregularity.evaluate(x).derivatives
    plus = irregularity.evaluate(x + FD_STEP_M).derivatives
    minus = irregularity.evaluate(x - FD_STEP_M).derivatives
    for index, direction in enumerate(DIRECTIONS):
        r, r1, r2 = at[index]
        first = (plus[index, 0] - minus[index, 0]) / (2 * FD_STEP_M)
        second_from_slope = (plus[index, 1] - minus[index, 1]) / (2 * FD_STEP_M)
        second_from_value = (plus[index, 0] - 2 * r + minus[index, 0]) / FD_STEP_M**2
        assert np.max(np.abs(first - r1)) <= FD_TOLERANCE * np.max(np.abs(r1)), direction
        assert np.max(np.abs(second_from_slope - r2)) <= FD_TOLERANCE * np.max(np.abs(r2)), direction
        assert np.max(np.abs(second_from_value - r2)) <= FD_TOLERANCE * np.max(np.abs(r2)), direction


@pytest.mark.parametrize("name", ["german_low", "fra_1", "fra_6"])
def test_exact_cosine_sum_derivatives_match_finite_differences(name):
    irregularity = generated(name)
    x = np.linspace(-90.0, 290.0, 301)
    at = irregularity.evaluate_exact(x).derivatives
    plus = irregularity.evaluate_exact(x + FD_STEP_M).derivatives
    minus = irregularity.evaluate_exact(x - FD_STEP_M).derivatives
    first = (plus[:, 0] - minus[:, 0]) / (2 * FD_STEP_M)
    second = (plus[:, 1] - minus[:, 1]) / (2 * FD_STEP_M)
    scale1 = np.max(np.abs(at[:, 1]), axis=1, keepdims=True)
    scale2 = np.max(np.abs(at[:, 2]), axis=1, keepdims=True)
    assert np.all(np.abs(first - at[:, 1]) <= FD_TOLERANCE * scale1)
    assert np.all(np.abs(second - at[:, 2]) <= FD_TOLERANCE * scale2)


@pytest.mark.parametrize("name", SPECTRUM_NAMES)
def test_table_matches_direct_cosine_sum(name):
    irregularity = generated(name)
    x = np.random.default_rng(5).uniform(-100.0, 300.0, 600)
    x[:2] = irregularity.x_range_m  # both ends of the table
    table = irregularity.evaluate(x).derivatives
    exact = irregularity.evaluate_exact(x).derivatives
    scale = np.max(np.abs(exact), axis=2, keepdims=True)
    error = np.max(np.abs(table - exact), axis=2, keepdims=True) / scale
    assert np.all(error[:, 0] <= 1e-6)
    assert np.all(error[:, 1] <= 1e-5)
    assert np.all(error[:, 2] <= 1e-4)


def test_same_seed_is_bit_identical_and_different_seed_differs():
    x = np.linspace(-100.0, 300.0, 4001)
    first = generate_irregularity("fra_4", x_begin_m=-100.0, length_m=400.0, seed=123)
    again = generate_irregularity("fra_4", x_begin_m=-100.0, length_m=400.0, seed=123)
    other = generate_irregularity("fra_4", x_begin_m=-100.0, length_m=400.0, seed=124)
    a, b, c = (item.evaluate(x).derivatives for item in (first, again, other))
    assert np.array_equal(a, b)
    assert np.array_equal(first.evaluate_exact(x[:50]).derivatives, again.evaluate_exact(x[:50]).derivatives)
    for component, repeat in zip(first.spectral_components, again.spectral_components):
        assert np.array_equal(component.phases_rad, repeat.phases_rad)
        assert np.array_equal(component.wavenumbers_rad_per_m, repeat.wavenumbers_rad_per_m)
    assert not np.array_equal(a, c)
    for direction in range(3):  # different seeds: practically uncorrelated profiles
        assert abs(np.corrcoef(a[direction, 0], c[direction, 0])[0, 1]) < 0.5


def test_directions_use_independent_streams():
    phases = [sample_spectral_components("german_low", d, seed=3).phases_rad for d in DIRECTIONS]
    assert not np.array_equal(phases[0], phases[1]) and not np.array_equal(phases[1], phases[2])
    # a seed's phases do not depend on the spectrum (common random numbers)
    assert np.array_equal(phases[0], sample_spectral_components("fra_2", "vertical", seed=3).phases_rad)


def test_uniform_grid_repeats_and_random_grid_does_not():
    uniform = sample_spectral_components("german_low", "vertical", seed=1, n_frequencies=200,
                                         random_frequencies=False)
    jittered = sample_spectral_components("german_low", "vertical", seed=1, n_frequencies=200)
    period = uniform.repeat_length_m
    assert period == pytest.approx(2 * math.pi * 200 / (2 * math.pi - 2 * math.pi / 120))
    x = np.linspace(0.0, 50.0, 501)
    # the midpoint grid is periodic up to one global phase shift: the envelope repeats
    def envelope(components, shift):
        phase = np.multiply.outer(x + shift, components.wavenumbers_rad_per_m) + components.phases_rad
        return np.abs(np.exp(1j * phase) @ components.amplitudes_m)
    np.testing.assert_allclose(envelope(uniform, period), envelope(uniform, 0.0), rtol=1e-8)
    assert np.max(np.abs(envelope(jittered, period) - envelope(jittered, 0.0))) > 0.1 * np.max(
        envelope(jittered, 0.0))


def test_rail_profiles_and_shapes():
    irregularity = generated()
    x = np.linspace(0.0, 10.0, 12).reshape(3, 4)
    at = irregularity.evaluate(x)
    assert at.derivatives.shape == (3, 3, 3, 4)
    np.testing.assert_array_equal(at.rail_vertical_plus_y, at.vertical + 0.5 * at.cross_level)
    np.testing.assert_array_equal(at.rail_vertical_minus_y, at.vertical - 0.5 * at.cross_level)
    np.testing.assert_array_equal(irregularity.rail_vertical(x, +1, order=2), at.rail_vertical_plus_y[2])
    np.testing.assert_array_equal(irregularity.rail_vertical(x, -1, order=1), at.rail_vertical_minus_y[1])
    np.testing.assert_array_equal(irregularity.vertical(x, 1), at.vertical[1])
    np.testing.assert_array_equal(irregularity.alignment(x), at.alignment[0])
    np.testing.assert_array_equal(irregularity.cross_level(x, 2), at.cross_level[2])
    assert irregularity.evaluate(3.0).derivatives.shape == (3, 3)


def test_no_irregularity_is_zero_everywhere():
    flat = no_irregularity()
    x = np.array([-1e4, 0.0, 5.5, 1e5])
    assert np.array_equal(flat.evaluate(x).derivatives, np.zeros((3, 3, 4)))
    assert np.array_equal(flat.with_run_in_ramp(0.0, 10.0).evaluate(x).derivatives, np.zeros((3, 3, 4)))


def test_evaluation_is_fast_for_forty_contact_points():
    irregularity = generated()
    x = np.linspace(50.0, 80.0, 40)
    irregularity.evaluate(x)
    calls = 300
    start = time.perf_counter()
    for _ in range(calls):
        irregularity.evaluate(x)
    per_call = (time.perf_counter() - start) / calls
    assert per_call < 500e-6  # typically ~15 µs; a loose bound so a loaded machine passes


# ------------------------------------------------------------------------- run-in ramp
RAMP_START_M, RAMP_LENGTH_M = 20.0, 50.0


def test_ramp_window_is_c2_with_exact_ends():
    ramp = RunInRamp(RAMP_START_M, RAMP_LENGTH_M)
    w = ramp.window(np.array([-5.0, RAMP_START_M, ramp.end_m, 200.0]))
    np.testing.assert_array_equal(w[0], [0.0, 0.0, 1.0, 1.0])
    np.testing.assert_array_equal(np.abs(w[1:]), 0.0)
    x = np.linspace(RAMP_START_M - 5, ramp.end_m + 5, 701)
    h = 1e-4
    np.testing.assert_allclose((ramp.window(x + h)[0] - ramp.window(x - h)[0]) / (2 * h), ramp.window(x)[1],
                               atol=1e-7 * np.max(ramp.window(x)[1]))
    np.testing.assert_allclose((ramp.window(x + h)[1] - ramp.window(x - h)[1]) / (2 * h), ramp.window(x)[2],
                               atol=1e-6 * np.max(np.abs(ramp.window(x)[2])))


def test_ramped_profile_zero_before_equal_after_and_continuous():
    raw = generated("fra_3")
    ramped = raw.with_run_in_ramp(RAMP_START_M, RAMP_LENGTH_M)
    end = RAMP_START_M + RAMP_LENGTH_M
    before = np.linspace(-100.0, RAMP_START_M, 400)
    after = np.linspace(end, 300.0, 400)
    assert np.array_equal(ramped.evaluate(before).derivatives, np.zeros((3, 3, before.size)))
    assert np.array_equal(ramped.evaluate(after).derivatives, raw.evaluate(after).derivatives)
    mixed = np.concatenate([before[-5:], after[:5]])  # the general (window) branch too
    mixed_values = ramped.evaluate(mixed).derivatives
    assert np.array_equal(mixed_values[..., :5], np.zeros((3, 3, 5)))
    assert np.array_equal(mixed_values[..., 5:], raw.evaluate(after[:5]).derivatives)
    # C0, C1, C2 at both ends of the ramp: jumps across ±1e-7 m vanish with the gap
    scale = np.max(np.abs(raw.evaluate(np.linspace(-100, 300, 4001)).derivatives), axis=2)
    for edge in (RAMP_START_M, end):
        gap = 1e-7
        jump = np.abs(ramped.evaluate(edge + gap).derivatives - ramped.evaluate(edge - gap).derivatives)
        assert np.all(jump <= 1e-5 * scale), edge
    # inside the ramp the product rule agrees with finite differences
    x = np.linspace(RAMP_START_M + 0.3, end - 0.3, 900)
    at = ramped.evaluate(x).derivatives
    plus = ramped.evaluate(x + FD_STEP_M).derivatives
    minus = ramped.evaluate(x - FD_STEP_M).derivatives
    for order in (1, 2):
        fd = (plus[:, order - 1] - minus[:, order - 1]) / (2 * FD_STEP_M)
        assert np.all(np.abs(fd - at[:, order]) <= FD_TOLERANCE * scale[:, order:order + 1])


# --------------------------------------------------------------------------------- CSV
CSV_AMPLITUDE_M = 2e-3
CSV_WAVENUMBER = 2 * math.pi / 10.0


def analytic_profile(x):
    k, a = CSV_WAVENUMBER, CSV_AMPLITUDE_M
    vertical = np.stack([a * np.sin(k * x), a * k * np.cos(k * x), -a * k**2 * np.sin(k * x)])
    lateral = np.stack([a * np.cos(k * x), -a * k * np.sin(k * x), -a * k**2 * np.cos(k * x)])
    cross = np.stack([0.5 * a * np.sin(2 * k * x + 0.3), a * k * np.cos(2 * k * x + 0.3),
                      -2 * a * k**2 * np.sin(2 * k * x + 0.3)])
    return np.stack([vertical, lateral, cross])


def test_csv_round_trip(tmp_path):
    x = np.arange(0.0, 60.0 + 1e-9, 0.1)
    values = analytic_profile(x)[:, 0]
    path = tmp_path / "profile.csv"
    lines = ["# measured profile, metres", "cross_level_m, x_m, lateral_m, vertical_m"]  # any order
    lines += [f"{float(c)!r},{float(xi)!r},{float(lat)!r},{float(v)!r}"
              for xi, v, lat, c in zip(x, *values)]
    lines.insert(5, "")  # blank lines are ignored
    path.write_text("\n".join(lines) + "\n")
    measured = load_irregularity_csv(path)
    assert measured.x_range_m == (0.0, 60.0)
    probe = np.random.default_rng(2).uniform(0.0, 60.0, 3000)
    got = measured.evaluate(probe).derivatives
    want = analytic_profile(probe)
    amplitude = np.max(np.abs(want), axis=2)
    interior = (probe > 1.0) & (probe < 59.0)
    error = np.max(np.abs(got - want), axis=2) / amplitude
    error_interior = np.max(np.abs(got - want)[..., interior], axis=2) / amplitude
    # cubic spline, node spacing h = 0.1 m, wavelengths 10 m and 5 m (Ωh ≤ 0.13):
    # measured max errors 2.8e-6 (r), 5.7e-5 (r'), 2.7e-3 (r''; 1.3e-3 away from the ends)
    assert np.all(error[:, 0] <= 1e-5)
    assert np.all(error[:, 1] <= 1e-4)
    assert np.all(error[:, 2] <= 5e-3)
    assert np.all(error_interior[:, 2] <= 2e-3)
    # the nodes are reproduced exactly (to round-off)
    np.testing.assert_allclose(measured.evaluate(x).derivatives[:, 0], values, rtol=0, atol=1e-15)


def write(path, text):
    path.write_text(text)
    return path


HEADER = ",".join(CSV_COLUMNS)
GOOD_ROWS = "0,0,0,0\n1,0.001,0,0\n2,0,0.001,0\n3,0,0,0.001\n"

BAD_CSV_CASES = {
    "missing-column": ("x_m,vertical_m,lateral_m\n0,0,0\n1,0,0\n2,0,0\n3,0,0\n", ["cross_level_m", "missing"]),
    "extra-column": (HEADER + ",gauge_m\n" + GOOD_ROWS.replace("\n", ",0\n"), ["gauge_m", "unknown column"]),
    "duplicate-column": ("x_m,vertical_m,lateral_m,cross_level_m,x_m\n", ["x_m", "more than once"]),
    "no-header": (GOOD_ROWS, ["header", "x_m"]),
    "empty-file": ("# only a comment\n", ["header"]),
    "non-increasing-x": (HEADER + "\n0,0,0,0\n1,0,0,0\n1,0,0,0\n3,0,0,0\n", ["x_m", "row 4", "does not increase"]),
    "decreasing-x": (HEADER + "\n0,0,0,0\n2,0,0,0\n1,0,0,0\n3,0,0,0\n", ["x_m", "row 4"]),
    "nan-value": (HEADER + "\n0,0,0,0\n1,nan,0,0\n2,0,0,0\n3,0,0,0\n", ["vertical_m", "row 3", "not finite"]),
    "inf-value": (HEADER + "\n0,0,0,0\n1,0,0,inf\n2,0,0,0\n3,0,0,0\n", ["cross_level_m", "row 3", "not finite"]),
    "nan-x": (HEADER + "\n0,0,0,0\nnan,0,0,0\n2,0,0,0\n3,0,0,0\n", ["x_m", "row 3", "not finite"]),
    "not-a-number": (HEADER + "\n0,0,0,0\n1,0,abc,0\n2,0,0,0\n3,0,0,0\n", ["lateral_m", "row 3", "not a number"]),
    "missing-field": (HEADER + "\n0,0,0,0\n1,0,0\n2,0,0,0\n3,0,0,0\n", ["row 3", "fields"]),
    "too-few-rows": (HEADER + "\n0,0,0,0\n1,0,0,0\n", ["x_m", "at least"]),
}


@pytest.mark.parametrize("case", sorted(BAD_CSV_CASES))
def test_bad_csv_gives_one_line_error_naming_file_and_problem(tmp_path, case):
    text, expected = BAD_CSV_CASES[case]
    path = write(tmp_path / f"{case}.csv", text)
    with pytest.raises(InputError) as error:
        load_irregularity_csv(path)
    message = str(error.value)
    assert "\n" not in message
    assert message.startswith(str(path) + ": ")
    for fragment in expected:
        assert fragment in message, (fragment, message)


def test_missing_csv_file(tmp_path):
    path = tmp_path / "nowhere.csv"
    with pytest.raises(InputError, match="file not found") as error:
        load_irregularity_csv(path)
    assert str(path) in str(error.value) and "\n" not in str(error.value)


def test_csv_outside_range_and_with_ramp(tmp_path):
    path = write(tmp_path / "ok.csv", HEADER + "\n" + GOOD_ROWS)
    measured = load_irregularity_csv(path)
    with pytest.raises(InputError, match=r"^x_m: "):
        measured.evaluate(3.5)
    ramped = measured.with_run_in_ramp(0.0, 3.0)
    assert np.array_equal(ramped.evaluate(0.0).derivatives, np.zeros((3, 3)))
    np.testing.assert_array_equal(ramped.evaluate(3.0).derivatives, measured.evaluate(3.0).derivatives)


# --------------------------------------------------------------------- bad requests
GOOD = dict(x_begin_m=0.0, length_m=100.0, seed=1)
BAD_REQUESTS = {
    "unknown-spectrum": ("spectrum", dict(spectrum="german_medium")),
    "fra-class-7": ("spectrum", dict(spectrum="fra_7")),
    "fra-class-0": ("spectrum", dict(spectrum="fra_0")),
    "zero-min-wavelength": ("min_wavelength_m", dict(min_wavelength_m=0.0)),
    "negative-min-wavelength": ("min_wavelength_m", dict(min_wavelength_m=-1.0)),
    "nan-max-wavelength": ("max_wavelength_m", dict(max_wavelength_m=float("nan"))),
    "inverted-band": ("max_wavelength_m", dict(min_wavelength_m=10.0, max_wavelength_m=5.0)),
    "empty-band": ("max_wavelength_m", dict(min_wavelength_m=5.0, max_wavelength_m=5.0)),
    "zero-length": ("length_m", dict(length_m=0.0)),
    "negative-length": ("length_m", dict(length_m=-5.0)),
    "zero-frequencies": ("n_frequencies", dict(n_frequencies=0)),
    "negative-frequencies": ("n_frequencies", dict(n_frequencies=-3)),
    "fractional-frequencies": ("n_frequencies", dict(n_frequencies=2.5)),
    "negative-seed": ("seed", dict(seed=-1)),
    "float-seed": ("seed", dict(seed=1.5)),
    "zero-table-spacing": ("table_spacing_m", dict(table_spacing_m=0.0)),
    "coarse-table-spacing": ("table_spacing_m", dict(table_spacing_m=0.5)),
    "uniform-grid-repeats": ("n_frequencies", dict(length_m=5000.0, n_frequencies=500, random_frequencies=False)),
    "nan-begin": ("x_begin_m", dict(x_begin_m=float("inf"))),
}


@pytest.mark.parametrize("case", sorted(BAD_REQUESTS))
def test_bad_generation_request_names_the_argument(case):
    argument, changes = BAD_REQUESTS[case]
    request = dict(GOOD, spectrum="german_low") | changes
    spectrum = request.pop("spectrum")
    with pytest.raises(InputError) as error:
        generate_irregularity(spectrum, **request)
    message = str(error.value)
    assert message.startswith(argument + ": "), message
    assert "\n" not in message


@pytest.mark.parametrize("ramp_start_m, ramp_length_m, argument", [
    (0.0, 0.0, "ramp_length_m"), (0.0, -10.0, "ramp_length_m"), (float("nan"), 10.0, "ramp_start_m"),
    (0.0, float("inf"), "ramp_length_m")])
def test_bad_ramp_names_the_argument(ramp_start_m, ramp_length_m, argument):
    with pytest.raises(InputError, match=rf"^{argument}: "):
        no_irregularity().with_run_in_ramp(ramp_start_m, ramp_length_m)


@pytest.mark.parametrize("call, argument", [
    (lambda: fra_spectrum(7), "track_class"),
    (lambda: fra_spectrum(0), "track_class"),
    (lambda: track_spectrum("fra_class_1"), "spectrum"),
    (lambda: track_spectrum("german_low").psd("lateral", 1.0), "direction"),
    (lambda: track_spectrum("german_low").psd("vertical", 0.0), "wavenumber_rad_per_m"),
    (lambda: sample_spectral_components("fra_1", "gauge", seed=1), "direction"),
    (lambda: generated().evaluate(1000.0), "x_m"),
    (lambda: generated().vertical(0.0, order=3), "order"),
    (lambda: generated().rail_vertical(0.0, side=0), "side"),
])
def test_other_bad_requests_name_the_argument(call, argument):
    with pytest.raises(InputError) as error:
        call()
    assert str(error.value).startswith(argument + ": ") and "\n" not in str(error.value)
