"""The cached irregularity grid: a rerun loads exactly what generating computes, and any
changed input misses."""
import numpy as np
import pytest

from vbi_exudyn.io.cache import cached_array
from vbi_exudyn.track.irregularity import generate_irregularity
from vbi_exudyn.track.sampling import SpectralComponents

KWARGS = dict(x_begin_m=-20.0, length_m=60.0, seed=5, min_wavelength_m=3.0,
              max_wavelength_m=30.0, n_frequencies=200)
X = np.linspace(-19.0, 39.0, 581)  # inside every range below


@pytest.fixture(autouse=True)
def private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("VBI_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _entries(folder):
    return sorted(folder.glob("irregularity-*.npy")) if folder.is_dir() else []


def _bytes(profile):
    return profile.evaluate(X).derivatives.tobytes()


def test_a_rerun_loads_the_generated_grid_bit_for_bit(private_cache, monkeypatch):
    first = generate_irregularity("german_low", **KWARGS)         # computed and stored
    assert len(_entries(private_cache)) == 1

    def no_grid(*args, **kwargs):
        raise AssertionError("a cache hit must not tabulate")

    monkeypatch.setattr(SpectralComponents, "on_uniform_grid", no_grid)
    second = generate_irregularity("german_low", **KWARGS)        # loaded
    assert _bytes(second) == _bytes(first)
    monkeypatch.undo()
    # the grid as tabulated without any cache: the direct sum at the nodes, to round-off
    grid = np.load(_entries(private_cache)[0])
    nodes = -20.0 + 60.0 / (grid.shape[1] - 1) * np.arange(grid.shape[1])
    for k, component in enumerate(first.spectral_components):
        np.testing.assert_allclose(grid[:, :, k], component.derivatives(nodes),
                                   rtol=1e-9, atol=1e-12 * np.abs(grid[:, :, k]).max())


@pytest.mark.parametrize("changed", [dict(seed=6), dict(x_begin_m=-20.5),
                                     dict(length_m=61.0), dict(max_wavelength_m=31.0),
                                     dict(n_frequencies=201)])
def test_a_changed_input_misses(private_cache, changed):
    base = generate_irregularity("german_low", **KWARGS)
    other = generate_irregularity("german_low", **{**KWARGS, **changed})
    assert len(_entries(private_cache)) == 2
    assert _bytes(other) != _bytes(base)
    generate_irregularity("german_high", **KWARGS)
    assert len(_entries(private_cache)) == 3


@pytest.mark.parametrize("content", [b"", b"\x93NUMPY garbage", b"garbage" * 10])
def test_an_unreadable_entry_is_recomputed_and_replaced(private_cache, content):
    fresh = generate_irregularity("german_low", **KWARGS)
    (entry,) = _entries(private_cache)
    entry.write_bytes(content)
    again = generate_irregularity("german_low", **KWARGS)
    assert _bytes(again) == _bytes(fresh)
    assert entry.stat().st_size > 1000


def test_cached_array_checks_its_name_and_shape(private_cache):
    calls = []

    def compute():
        calls.append(1)
        return np.arange(6.0).reshape(2, 3)

    key = "ab" * 32
    assert cached_array("thing", key, compute, shape=(2, 3)).shape == (2, 3)
    assert cached_array("thing", key, compute, shape=(2, 3)).shape == (2, 3)
    assert len(calls) == 1
    assert cached_array("thing", key, compute, shape=(3, 2)).shape == (2, 3)  # recomputed
    assert len(calls) == 2
    with pytest.raises(ValueError, match="kind must be a name"):
        cached_array("../x", key, compute)
