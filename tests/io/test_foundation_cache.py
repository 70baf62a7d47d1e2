"""The cache of the rail tables through the rail foundation returns exactly what
``ModalRailTable.on_foundation`` computes, and keys on everything it depends on."""
import warnings

import numpy as np
import pytest

from bridge_fem.modal import modal_analysis
from bridge_fem.simple import simply_supported_beam
from bridge_fem.track import ModalRailTable, RailFoundation, RailLine
from vbi_exudyn.io.cache import cached_foundation_table, foundation_table_key
from vbi_exudyn.problem import beam_problem
from vbi_exudyn.vehicles.trains import paper_train


@pytest.fixture(autouse=True)
def private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("VBI_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.fixture(scope="module")
def beam():
    return simply_supported_beam(n_elements=10)


@pytest.fixture(scope="module")
def modes(beam):
    return modal_analysis(beam.model, n_modes=4, deck_nodes=beam.deck_nodes)


@pytest.fixture(scope="module")
def deck_table(beam, modes):
    line = RailLine.from_nodes(beam.model, beam.deck_nodes, name="beam")
    return ModalRailTable.from_modes(line, modes)


def _entries(folder):
    return sorted(folder.glob("rail-*.npz")) if folder.is_dir() else []


def _assert_identical(cached: ModalRailTable, computed: ModalRailTable) -> None:
    """Bit for bit: the same float64 arrays, the same rail, the same rows."""
    assert np.array_equal(cached.rail.nodes, computed.rail.nodes)
    for a, b in ((cached.x, computed.x), (cached.coefficients, computed.coefficients)):
        assert a.dtype == b.dtype == np.float64 and a.shape == b.shape
        assert a.tobytes() == b.tobytes()
    x = np.linspace(cached.x[0] - 1.0, cached.x[-1] + 1.0, 157)
    assert cached.stacked(x)[1].tobytes() == computed.stacked(x)[1].tobytes()


def test_a_miss_stores_and_a_hit_loads_the_computed_table(deck_table, private_cache,
                                                          monkeypatch):
    foundation = RailFoundation()
    computed = deck_table.on_foundation(foundation)
    first = cached_foundation_table(deck_table, foundation)
    assert len(_entries(private_cache)) == 1
    _assert_identical(first, computed)

    def no_convolution(*args, **kwargs):
        raise AssertionError("a cache hit must not convolve")

    monkeypatch.setattr(ModalRailTable, "on_foundation", no_convolution)
    second = cached_foundation_table(deck_table, foundation)
    _assert_identical(second, computed)
    assert not second.coefficients.flags.writeable  # as on_foundation's coefficients
    assert len(_entries(private_cache)) == 1


@pytest.mark.parametrize("changed", [
    dict(foundation=RailFoundation(foundation_modulus=60e6)),
    dict(foundation=RailFoundation(bending_stiffness=5.0e6)),
    dict(spacing=0.25),
])
def test_a_changed_foundation_or_spacing_misses(deck_table, private_cache, changed):
    cached_foundation_table(deck_table, RailFoundation())
    foundation = changed.get("foundation", RailFoundation())
    spacing = changed.get("spacing")
    table = cached_foundation_table(deck_table, foundation, spacing)
    assert len(_entries(private_cache)) == 2
    direct = (deck_table.on_foundation(foundation) if spacing is None
              else deck_table.on_foundation(foundation, spacing))
    _assert_identical(table, direct)


def test_a_changed_basis_or_rail_misses(beam, modes, deck_table):
    key = foundation_table_key(deck_table, RailFoundation())
    assert key == foundation_table_key(
        ModalRailTable.from_modes(deck_table.rail, modes), RailFoundation())
    fewer = ModalRailTable.from_modes(deck_table.rail, modes.phi[:, :3])
    scaled = ModalRailTable.from_modes(deck_table.rail, modes.phi * (1.0 + 1e-15))
    raised = RailLine.from_nodes(beam.model, beam.deck_nodes, name="beam", rail_height=0.5)
    higher = ModalRailTable.from_modes(raised, modes)  # lateral rows change with the height
    for other in (fewer, scaled, higher):
        assert foundation_table_key(other, RailFoundation()) != key
    assert foundation_table_key(deck_table, RailFoundation(), 0.125) != key  # given vs default


@pytest.mark.parametrize("content", [b"", b"PK\x03\x04" + b"\0" * 30, b"garbage" * 10])
def test_an_unreadable_entry_is_recomputed_and_replaced(deck_table, private_cache, content):
    fresh = cached_foundation_table(deck_table, RailFoundation())
    (entry,) = _entries(private_cache)
    entry.write_bytes(content)
    again = cached_foundation_table(deck_table, RailFoundation())
    _assert_identical(again, fresh)
    assert entry.stat().st_size > 1000


def test_an_unwritable_cache_still_gives_the_table(deck_table, tmp_path, monkeypatch):
    blocker = tmp_path / "a file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("VBI_CACHE_DIR", str(blocker / "cache"))
    table = cached_foundation_table(deck_table, RailFoundation())
    _assert_identical(table, deck_table.on_foundation(RailFoundation()))


def test_a_problem_rides_on_the_cached_tables(beam, modes, private_cache):
    def problem():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the coarse step's accuracy notes
            return beam_problem(beam, modes, paper_train(1), speed=20.0, dt=0.005)

    first = problem().rail_tables()
    assert len(_entries(private_cache)) == 1      # one line: both rails, one convolution
    second = problem().rail_tables()
    direct = problem().track.left_table.on_foundation(RailFoundation())
    for tables in (first, second):
        assert tables[0] is tables[1]
        _assert_identical(tables[0], direct)
