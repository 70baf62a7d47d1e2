"""The modal cache returns exactly what modal_analysis computes, and keys on the inputs."""
import numpy as np
import pytest

from bridge_fem import BeamSection
from bridge_fem.modal import modal_analysis
from bridge_fem.simple import simply_supported_beam
from vbi_exudyn.io.cache import cached_modal_analysis, model_key


@pytest.fixture(autouse=True)
def private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("VBI_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_cache_hit_equals_fresh_solution(private_cache):
    beam = simply_supported_beam(n_elements=10)
    first = cached_modal_analysis(beam.model, n_modes=6, deck_nodes=beam.deck_nodes)
    assert len(list(private_cache.glob("modal-*.npz"))) == 1
    second = cached_modal_analysis(beam.model, n_modes=6, deck_nodes=beam.deck_nodes)
    fresh = modal_analysis(beam.model, n_modes=6, deck_nodes=beam.deck_nodes)
    for modal in (first, second):
        assert np.array_equal(modal.phi, fresh.phi)
        assert np.array_equal(modal.omega, fresh.omega)
        assert modal.mode_class == fresh.mode_class
        assert modal.truncation == fresh.truncation
        assert modal.rayleigh_beta == fresh.rayleigh_beta


def test_key_changes_with_section_and_options():
    a = simply_supported_beam(n_elements=10)
    b = simply_supported_beam(n_elements=10, section=BeamSection(1.0, 3.0, 8.0, 5.0))
    assert model_key(a.model, n_modes=6) != model_key(b.model, n_modes=6)
    assert model_key(a.model, n_modes=6) != model_key(a.model, n_modes=7)
    assert model_key(a.model, n_modes=6) == model_key(simply_supported_beam(n_elements=10).model,
                                                      n_modes=6)
