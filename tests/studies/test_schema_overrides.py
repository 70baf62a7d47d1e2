"""override_scenario: a scenario with changed keys whose text records the change (the
results of a run store the text, so a benchmark or study override must be in it)."""
import tomllib

import pytest

from vbi_exudyn import InputError, load_scenario, override_scenario
from vbi_exudyn.studies.schema import scenario_toml


@pytest.fixture(scope="module")
def ten(scenarios_dir):
    return load_scenario(scenarios_dir / "paper_fig3_ten.toml")


def test_overrides_change_the_fields_and_the_text(ten):
    changed = override_scenario(ten, {"bridge.modes_cutoff_hz": 20.0, "train.n_vehicles": 3,
                                      "solver.condensed": {"constraint_projection": "none"}})
    assert changed.modes_cutoff_hz == 20.0 and changed.n_vehicles == 3
    assert changed.solver_options("condensed").constraint_projection == "none"
    data = tomllib.loads(changed.text)
    assert data["bridge"]["modes_cutoff_hz"] == 20.0 and data["train"]["n_vehicles"] == 3
    # everything else is the original scenario
    original = tomllib.loads(ten.text)
    for table in ("run", "irregularity"):
        assert data[table] == original[table]
    assert changed.path == ten.path and changed.seed == ten.seed


def test_no_override_gives_the_same_scenario(ten):
    same = override_scenario(ten, {})
    assert tomllib.loads(same.text) == tomllib.loads(ten.text)
    assert same.speed == ten.speed and same.n_vehicles == ten.n_vehicles


@pytest.mark.parametrize("key, value, match", [
    ("modes_cutoff_hz", 20.0, "table.key"),
    ("bridge.nope", 1, r"\[bridge\] nope: unknown key"),
    ("run.speed_kmh", -5.0, r"\[run\] speed_kmh"),
], ids=["not dotted", "unknown key", "bad value"])
def test_bad_overrides_are_one_line_input_errors(ten, key, value, match):
    with pytest.raises(InputError, match=match):
        override_scenario(ten, {key: value})


def test_scenario_toml_round_trips_nested_tables():
    data = {"run": {"speed_kmh": 300.0, "solver": "exudyn"},
            "solver": {"exudyn": {"spectral_radius": 0.8}}, "wind": {"flag": True}}
    assert tomllib.loads(scenario_toml(data, "a header")) == data
