"""Exudyn engine vs the condensed direct solver on the paper's 300 km/h cases (issue 6).

The same VBIProblem (the scenario files scenarios/paper_fig3_*.toml: arch with every mode
up to 25 Hz, German low-interference irregularity 3-150 m, dt = 1 ms) goes to both
solvers; the runs are shared with the other paper tests and the solver contract
(``paper_run`` in tests/conftest.py); the ten-vehicle case runs with ``-m slow``. NRMSE
is the RMS difference over the range of the condensed history
(vbi_exudyn.results.compare.nrmse).
"""
import numpy as np
import pytest

from vbi_exudyn.results.compare import nrmse

#: the ten-vehicle Exudyn run is the longest of the suite: ``-m slow``
CASES = ["paper_fig3_single", pytest.param("paper_fig3_ten", marks=pytest.mark.slow)]


@pytest.fixture(scope="module", params=CASES)
def both(request, paper_run):
    name = request.param
    return name, paper_run(name, "exudyn"), paper_run(name, "condensed")


def test_peak_midspan_displacement_within_1_percent(both):
    _, exudyn, condensed = both
    a = exudyn.bridge_point("midspan_uz")[0]
    b = condensed.bridge_point("midspan_uz")[0]
    assert np.abs(a).max() == pytest.approx(np.abs(b).max(), rel=0.01)


@pytest.mark.parametrize("quantity, limit", [
    ("midspan", 0.01), ("wheel1", 0.02), ("carbody_acc", 0.03)])
def test_histories_agree(both, quantity, limit):
    name, exudyn, condensed = both
    pick = {
        "midspan": lambda r: r.bridge_point("midspan_uz")[0],
        "wheel1": lambda r: r.wheel_normal_force[:, 0, 0, 0],
        "carbody_acc": lambda r: r.carbody_acceleration[:, 0, 0, 1],
    }[quantity]
    error = nrmse(pick(exudyn), pick(condensed))
    assert error <= limit, f"{name} {quantity}: NRMSE {error:.4f} > {limit}"
