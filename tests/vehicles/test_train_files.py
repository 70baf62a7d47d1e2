"""Trains as data files (``vbi_exudyn/data/trains``): library, HSLM-A files, real trains,
and one-line errors for bad files."""
from __future__ import annotations

import fnmatch
from pathlib import Path

import numpy as np
import pytest
from repo_scripts import load_script

from vbi_exudyn.errors import InputError
from vbi_exudyn.vehicles.dofs import GRAVITY
from vbi_exudyn.vehicles.train_files import (
    TRAIN_NAMES,
    library_train_path,
    load_train_file,
    train_source,
)
from vbi_exudyn.vehicles.trains import HSLM_A_TABLE, AxleLoads, hslm_a

REPO = Path(__file__).resolve().parents[2]
HSLM_NAMES = [f"hslm_a{k}" for k in sorted(HSLM_A_TABLE)]
REAL_TRAINS = ["ave"]


# ----------------------------------------------------------------------------- library

def test_library_lists_every_train_file() -> None:
    folder = REPO / "vbi_exudyn" / "data" / "trains"
    stems = sorted(p.stem for p in folder.glob("*.toml"))
    assert list(TRAIN_NAMES) == stems
    assert set(TRAIN_NAMES) == set(HSLM_NAMES) | set(REAL_TRAINS)
    # the data folder holds data only, and pyproject's package-data pattern ships it
    assert sorted(p.name for p in folder.iterdir() if p.name != "__pycache__") \
        == sorted(f"{s}.toml" for s in stems)
    for name in TRAIN_NAMES:
        relative = library_train_path(name).relative_to(REPO / "vbi_exudyn").as_posix()
        assert fnmatch.fnmatch(relative, "data/*/*.toml")


@pytest.mark.parametrize("name", TRAIN_NAMES)
def test_every_library_train_loads_and_names_its_source(name: str) -> None:
    train = load_train_file(name)
    assert isinstance(train, AxleLoads)
    assert train.positions[0] == 0.0 and np.all(np.diff(train.positions) >= 0.0)
    assert np.all(train.loads > 0.0)
    source = train_source(name)
    assert source.strip() and ("EN 1991-2" in source or "CALDINTAV" in source)


def test_path_and_name_give_the_same_train(tmp_path: Path) -> None:
    path = library_train_path("hslm_a3")
    by_name, by_path, by_str = (load_train_file("hslm_a3"), load_train_file(path),
                                load_train_file(str(path)))
    for other in (by_path, by_str):
        assert np.array_equal(other.positions, by_name.positions)
        assert np.array_equal(other.loads, by_name.loads)
    assert train_source(path) == train_source("hslm_a3")


# ----------------------------------------------------------------------------- HSLM-A

@pytest.mark.parametrize("k", sorted(HSLM_A_TABLE))
def test_hslm_file_equals_hslm_a_exactly(k: int) -> None:
    from_file, from_code = load_train_file(f"hslm_a{k}"), hslm_a(k)
    assert from_file.name == from_code.name == f"HSLM-A{k}"
    assert np.array_equal(from_file.positions, from_code.positions)
    assert np.array_equal(from_file.loads, from_code.loads)
    n, D, _, P_kN = HSLM_A_TABLE[k]
    # EN 1991-2 Annex E: 2N + 14 axles, all at P; (N + 2) D + 37.525 m first to last axle
    assert from_file.n_axles == 2 * n + 14
    assert from_file.length == pytest.approx((n + 2) * D + 37.525, abs=1e-12)
    assert np.all(from_file.loads == P_kN * 1e3)


def test_hslm_files_are_up_to_date_with_the_generating_script() -> None:
    module = load_script("scenarios/validation/make_hslm_train_files.py")
    assert module.main(["--check"]) == 0


# ----------------------------------------------------------------------------- real trains

# AVE: the table is CALDINTAV's caldintav/trains/ave.def (two coupled sets). Independent
# facts, Wikipedia "AVE Class 100" (infobox, 2017 revision): "Formation: 2 driving cars
# and 8 passenger cars per train set", "Train length 200.15 m", "Weight 392 tonnes"; and
# (same article's earlier text) "two ... power cars with two motorised bogies each and
# eight passenger cars with shared bogies" (TGV-type articulation: 8 trailers on 9 bogies).
AVE_SET_LENGTH = 200.15        # [m]
AVE_SET_TARE = 392e3           # [kg]
AVE_AXLES_PER_SET = 2 * 2 * 2 + (8 + 1) * 2   # power-car bogies + shared trailer bogies


def test_ave_is_two_class_100_sets() -> None:
    train = load_train_file("ave")
    assert train.n_axles == 2 * AVE_AXLES_PER_SET == 52
    first, second = (slice(0, AVE_AXLES_PER_SET), slice(AVE_AXLES_PER_SET, None))
    # the second set repeats the first one set length (200.15 m) behind it
    np.testing.assert_allclose(train.positions[second] - AVE_SET_LENGTH,
                               train.positions[first], atol=1e-9)
    np.testing.assert_array_equal(train.loads[second], train.loads[first])
    # 13 two-axle bogies per set (3 m wheelbase), power cars at both ends: symmetric set
    set_positions = train.positions[first]
    np.testing.assert_allclose(set_positions[1::2] - set_positions[0::2], 3.0, atol=1e-9)
    np.testing.assert_allclose(set_positions[-1] - set_positions[::-1], set_positions,
                               atol=1e-9)
    np.testing.assert_array_equal(train.loads[first], train.loads[first][::-1])
    # loaded axle loads carry at least the empty set's weight
    set_mass = train.loads[first].sum() / GRAVITY
    assert AVE_SET_TARE <= set_mass <= 1.15 * AVE_SET_TARE


def test_ave_values_in_newton_from_the_kn_file() -> None:
    train = load_train_file("ave")
    # ave.def lists 172100 N for the leading power-car axle and 131600 N for the first
    # trailer bogie (5th and 6th axles, 20.28 m and 23.28 m behind the first)
    assert train.loads[0] == pytest.approx(172100.0, rel=1e-12)
    assert train.loads[4] == pytest.approx(131600.0, rel=1e-12)
    assert train.positions[4] == 20.28 and train.positions[5] == 23.28
    assert train.length == pytest.approx(393.31, abs=1e-12)


# ----------------------------------------------------------------------------- bad files

GOOD = {"name": '"T"', "source": '"test"', "axle_positions": "[0.0, 3.0, 14.0]",
        "axle_loads": "[170.0, 170.0, 160.0]"}


def train_text(extra: str = "", drop: str = "", **values: str) -> str:
    table = {**GOOD, **values}
    lines = [f"{key} = {value}" for key, value in table.items() if key != drop]
    return "[train]\n" + "\n".join(lines) + "\n" + extra


BAD_FILES = [
    # (id, file text, message after "<file>: ")
    ("toml", "[train\nname = 1", "invalid TOML"),
    ("no_train_table", "name = 'x'\n", "name: unknown key"),
    ("empty", "", "train: missing required key"),
    ("train_not_table", "train = 3\n", "train: must be a table [train], got 3"),
    ("extra_table", train_text("[bogies]\nn = 2\n"), "bogies: unknown key"),
    ("unknown_key", train_text(speed="300.0"), "train.speed: unknown key"),
    ("misspelt_key", train_text(drop="axle_loads", axle_load="[1.0, 1.0, 1.0]"),
     "train.axle_load: unknown key (did you mean 'axle_loads'?)"),
    ("missing_source", train_text(drop="source"), "train.source: missing required key"),
    ("missing_positions", train_text(drop="axle_positions"),
     "train.axle_positions: missing required key"),
    ("empty_name", train_text(name='""'), "train.name: must be a non-empty string"),
    ("name_number", train_text(name="3"), "train.name: must be a non-empty string, got 3"),
    ("source_blank", train_text(source='"  "'), "train.source: must be a non-empty string"),
    ("lengths_differ", train_text(axle_loads="[170.0, 170.0]"),
     "train.axle_loads: must have one load per axle (3 positions), got 2"),
    ("positions_decrease", train_text(axle_positions="[0.0, 14.0, 3.0]"),
     "train.axle_positions[2]: positions must not decrease, got 3.0 after 14.0"),
    ("position_negative", train_text(axle_positions="[0.0, -3.0, 14.0]"),
     "train.axle_positions[1]: must be >= 0, got -3.0"),
    ("first_not_zero", train_text(axle_positions="[1.0, 3.0, 14.0]"),
     "train.axle_positions[0]: the first axle must be at 0, got 1.0"),
    ("load_zero", train_text(axle_loads="[170.0, 0.0, 160.0]"),
     "train.axle_loads[1]: must be > 0, got 0.0"),
    ("load_negative", train_text(axle_loads="[170.0, 170.0, -1]"),
     "train.axle_loads[2]: must be > 0, got -1"),
    ("load_string", train_text(axle_loads='["heavy", 170.0, 160.0]'),
     "train.axle_loads[0]: must be a number, got 'heavy'"),
    ("position_bool", train_text(axle_positions="[0.0, true, 14.0]"),
     "train.axle_positions[1]: must be a number, got True"),
    ("load_nan", train_text(axle_loads="[170.0, nan, 160.0]"),
     "train.axle_loads[1]: must be finite, got nan"),
    ("positions_not_list", train_text(axle_positions="3.0"),
     "train.axle_positions: must be a non-empty list of numbers, got 3.0"),
    ("loads_empty", train_text(axle_loads="[]"),
     "train.axle_loads: must be a non-empty list of numbers, got []"),
]


@pytest.mark.parametrize("text, message", [case[1:] for case in BAD_FILES],
                         ids=[case[0] for case in BAD_FILES])
def test_bad_train_file_one_line_error(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_train_file(path)
    text_of = str(info.value)
    assert "\n" not in text_of
    assert text_of.startswith(f"{path}: ")
    assert message in text_of


def test_good_file_text_loads(tmp_path: Path) -> None:
    path = tmp_path / "good.toml"
    path.write_text(train_text(), encoding="utf-8")
    train = load_train_file(path)
    assert train.name == "T" and train.n_axles == 3
    np.testing.assert_array_equal(train.loads, [170e3, 170e3, 160e3])
    assert train_source(path) == "test"


def test_unknown_library_name_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"^train: unknown train 'ice9' \(available: ave, "):
        load_train_file("ice9")
    with pytest.raises(InputError, match="train: unknown train"):
        train_source("ice9")
    missing = tmp_path / "nothing.toml"
    with pytest.raises(InputError) as info:
        load_train_file(missing)
    assert str(missing) in str(info.value) and "\n" not in str(info.value)
