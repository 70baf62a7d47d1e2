"""Test-wide settings and shared fixtures: caches go into a temporary folder, never into
the user's home; the 25 m Yang & Yau beam and its modes for the solver tests."""
import pytest

from bridge_fem.modal import modal_analysis
from bridge_fem.simple import simply_supported_beam


@pytest.fixture(autouse=True, scope="session")
def _private_cache_dir(tmp_path_factory):
    import os

    old = os.environ.get("VBI_CACHE_DIR")
    os.environ["VBI_CACHE_DIR"] = str(tmp_path_factory.mktemp("vbi-cache"))
    yield
    if old is None:
        os.environ.pop("VBI_CACHE_DIR", None)
    else:
        os.environ["VBI_CACHE_DIR"] = old


@pytest.fixture(scope="module")
def beam():
    """The 25 m Yang & Yau simply supported beam (soft: for sprung masses), one per module."""
    return simply_supported_beam()


@pytest.fixture(scope="module")
def beam_modes(beam):
    """Every mode of the beam up to 200 Hz (5 % Rayleigh damping on modes 1, 2)."""
    return modal_analysis(beam.model, n_modes=None, f_max_hz=200.0, deck_nodes=beam.deck_nodes)
