"""The front door (``import vbi_exudyn as vbi``) for a script that builds its problem in
Python: the cached modal analysis and the irregularity generator are public, the standard
outputs are written without a scenario, and the deck-centre midspan point has one name on
every bridge (older arch files, ``midspan_centre_*``, are still found)."""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import vbi_exudyn as vbi
from vbi_exudyn.io.cache import cache_dir


def test_every_public_name_imports():
    for name in vbi.__all__:
        assert getattr(vbi, name) is not None, name
    for name in ("cached_modal_analysis", "generate_irregularity", "load_irregularity_csv",
                 "no_irregularity", "TrackIrregularity", "midspan_point"):
        assert name in vbi.__all__ and name in dir(vbi)


def test_cached_modal_analysis_of_a_bridge_is_stored_once_and_reloaded():
    from bridge_fem.simple import simply_supported_beam

    beam = simply_supported_beam()
    before = set(cache_dir().glob("modal-*.npz")) if cache_dir().is_dir() else set()
    first = vbi.cached_modal_analysis(beam, n_modes=3)
    entries = set(cache_dir().glob("modal-*.npz")) - before
    second = vbi.cached_modal_analysis(beam, n_modes=3)
    assert len(entries) <= 1  # one entry (none when an earlier test stored the same basis)
    assert first.n_modes == second.n_modes == 3
    np.testing.assert_array_equal(first.omega, second.omega)
    np.testing.assert_array_equal(first.phi, second.phi)
    # the bridge is its model with its deck nodes: the entry a scenario run uses
    by_model = vbi.cached_modal_analysis(beam.model, n_modes=3, deck_nodes=beam.deck_nodes)
    np.testing.assert_array_equal(by_model.phi, first.phi)
    assert by_model.mode_class == first.mode_class
    # the first bending frequency of the 25 m beam [Hz], and the paper's 5 % damping
    assert 4.0 < first.omega[0] / (2 * np.pi) < 6.0
    assert first.zeta[0] == pytest.approx(0.05)
    with pytest.raises(vbi.InputError, match="model: must be an FEModel"):
        vbi.cached_modal_analysis("beam", n_modes=3)


def test_generate_irregularity_is_reproducible_and_smooth():
    kwargs = dict(x_begin_m=-20.0, length_m=60.0, seed=5, min_wavelength_m=3.0,
                  max_wavelength_m=30.0, n_frequencies=200)
    a = vbi.generate_irregularity("german_low", **kwargs)
    b = vbi.generate_irregularity("german_low", **kwargs)
    assert isinstance(a, vbi.TrackIrregularity)
    x = np.linspace(-20.0, 40.0, 301)
    ra, rb = a.evaluate(x), b.evaluate(x)
    np.testing.assert_array_equal(ra.derivatives, rb.derivatives)  # same seed, same track
    vertical = ra.derivatives[0, 0]                    # r_v [m] at x
    assert 0.0 < np.abs(vertical).max() < 0.05         # millimetres, not metres
    ramped = a.with_run_in_ramp(-20.0, 10.0)           # flat before and at the ramp start
    assert np.all(ramped.evaluate(np.array([-20.0])).derivatives == 0.0)
    assert np.all(vbi.no_irregularity().evaluate(x).derivatives == 0.0)


@pytest.fixture(scope="module")
def beam_run():
    """One paper vehicle over the 25 m beam, built in Python (no scenario), condensed."""
    from bridge_fem.simple import simply_supported_beam

    beam = simply_supported_beam()
    modes = vbi.cached_modal_analysis(beam, n_modes=4)
    problem = vbi.beam_problem(beam, modes, vbi.paper_train(1), 30.0, 0.005, run_in=1.0)
    return problem, vbi.solve(problem, "condensed")


def test_write_run_outputs_without_a_scenario(tmp_path, beam_run):
    problem, result = beam_run
    summary = vbi.write_run_outputs(tmp_path / "out", None, result, title="my beam")
    for name in ("results.h5", "summary.json", "fig3.png"):
        assert (tmp_path / "out" / name).stat().st_size > 0, name
    on_disk = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert on_disk["scenario"] is None and summary["scenario"] is None
    assert on_disk["solver"] == "condensed" and on_disk["steps"] == problem.n_steps
    assert "deflection_midspan_uz" in {row["name"] for row in on_disk["checks"]}
    back = vbi.read_result(tmp_path / "out" / "results.h5")
    assert back.bridge_point_names == ("midspan_uz", "midspan_uy")
    np.testing.assert_array_equal(back.bridge_point("midspan_uz")[0],
                                  result.bridge_point("midspan_uz")[0])


def test_arch_and_beam_share_the_midspan_name_and_old_names_are_found(arch, beam_run):
    _, result = beam_run
    assert vbi.midspan_point(result) == "midspan_uz"
    assert vbi.midspan_point(result, "uy") == "midspan_uy"
    modes = vbi.cached_modal_analysis(arch, n_modes=2)
    problem = vbi.arch_problem(arch, modes, vbi.paper_train(1), 50.0, 0.01)
    names = [p.name for p in problem.bridge_points]
    assert names[:2] == ["midspan_uz", "midspan_uy"] and "midspan_left_rail_uz" in names
    # a result written before the rename (the arch's midspan_centre_*) still works
    old = dataclasses.replace(result, bridge_point_names=("midspan_centre_uz",
                                                          "midspan_centre_uy"))
    assert vbi.midspan_point(old) == "midspan_centre_uz"
    assert "deflection_midspan_centre_uz" in {r.name for r in vbi.check_table(old)}
    with pytest.raises(vbi.InputError, match="no midspan uz output point"):
        vbi.midspan_point(dataclasses.replace(result, bridge_point_names=("a_uz", "b_uy")))
