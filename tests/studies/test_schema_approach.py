"""``[run] approach_length`` (the rigid approach the whole train stands on at t = 0,
measured from the LAST axle) against ``VBIProblem.run_in`` (the FIRST axle's distance
before the bridge): one meaning per name. The older scenario key ``run_in`` means the same
length as ``approach_length``: accepted with a FutureWarning, the same problem."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
from scenario_texts import TWO_VEHICLES_ON_BEAM

from vbi_exudyn import InputError, build_problem, parse_scenario
from vbi_exudyn.studies.build import approach_length, build_train


def _text(line: str) -> str:
    return TWO_VEHICLES_ON_BEAM.replace("dt = 0.002", f"dt = 0.002\n{line}")


def test_problem_run_in_is_the_approach_minus_the_train_length():
    scenario = parse_scenario(_text("approach_length = 150.0"))
    assert scenario.approach_length == 150.0 and scenario.approach_key == "approach_length"
    problem = build_problem(scenario)
    assert problem.run_in == pytest.approx(150.0 - problem.train_length)
    x0 = problem.contact_x(0.0)  # the last axle 150 m before the bridge, the first run_in
    assert x0.min() == pytest.approx(problem.track.x_start - 150.0)
    assert x0.max() == pytest.approx(problem.track.x_start - problem.run_in)


def test_default_approach_is_train_plus_ramp_plus_one_second():
    scenario = parse_scenario(TWO_VEHICLES_ON_BEAM)
    assert scenario.approach_length is None
    train = build_train(scenario)
    length = float(np.ptp(np.asarray(train.axle_offsets, dtype=float)))
    expected = length + scenario.ramp_length + scenario.speed * 1.0
    assert approach_length(scenario) == pytest.approx(expected)
    assert build_problem(scenario).run_in == pytest.approx(expected - length)


def test_old_key_run_in_warns_and_gives_the_same_problem():
    new = build_problem(parse_scenario(_text("approach_length = 150.0")))
    with pytest.warns(FutureWarning, match="run_in is deprecated: write approach_length"):
        old_scenario = parse_scenario(_text("run_in = 150.0"))
    assert old_scenario.approach_length == 150.0 and old_scenario.approach_key == "run_in"
    with warnings.catch_warnings():
        warnings.simplefilter("error", FutureWarning)  # building warns no more
        old = build_problem(old_scenario)
    assert old.run_in == new.run_in and old.duration == new.duration
    np.testing.assert_array_equal(old.contact_x(old.times), new.contact_x(new.times))
    x = np.linspace(*new.contact_x_range, 501)
    np.testing.assert_array_equal(old.irregularity.evaluate(x).derivatives,
                                  new.irregularity.evaluate(x).derivatives)


def test_messages_name_the_key_the_file_gave():
    with pytest.raises(InputError, match=r"\[run\] approach_length: 40 m is too short"):
        build_problem(parse_scenario(_text("approach_length = 40.0")))
    with pytest.warns(FutureWarning):
        old = parse_scenario(_text("run_in = 40.0"))
    with pytest.raises(InputError, match=r"\[run\] run_in: 40 m is too short"):
        build_problem(old)


def test_both_keys_are_an_error():
    with pytest.raises(InputError, match=r"\[run\] run_in: the older spelling of "
                                         r"approach_length, which is also given"):
        parse_scenario(_text("approach_length = 150.0\nrun_in = 150.0"))
