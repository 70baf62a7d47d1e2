"""``vbi check``: the EN 1991-2 6.4.6 dynamic check (vbi_exudyn.studies.en1991_check)."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse.linalg import splu

from bridge_fem.beam_file import load_beam_bridge
from bridge_fem.modal import modal_analysis
from vbi_exudyn import build_problem, parse_scenario, solve_scenario
from vbi_exudyn.cli.main import main
from vbi_exudyn.studies.en1991_check import (
    determinant_length,
    influence_line,
    load_check,
    phi2,
    phi3,
    static_deflection,
)
from vbi_exudyn.vehicles.trains import AxleLoads, hslm_a

BEAM = Path(__file__).resolve().parents[2] / "scenarios" / "beams" / "span15_composite.toml"
EI, L = 1.97e10, 15.0          # the values of that file
SPEC = f"""[check]
bridge = "{BEAM.as_posix()}"
material = "composite"
line_speed_kmh = 250.0
min_speed_kmh = 200.0
speed_step_kmh = 20.0
trains = ["hslm_a1", "hslm_a5"]
mass_factors = [1.0]
dt = 0.003
"""


@pytest.mark.parametrize("length", [3.0, 5.0, 15.0, 40.0, 100.0, 500.0])
def test_phi2_phi3_are_the_code_formulas_with_their_bounds(length):
    root = math.sqrt(length) - 0.2
    assert phi2(length) == pytest.approx(min(max(1.44 / root + 0.82, 1.0), 1.67))
    assert phi3(length) == pytest.approx(min(max(2.16 / root + 0.73, 1.0), 2.0))
    assert 1.0 <= phi2(length) <= 1.67 and 1.0 <= phi3(length) <= 2.0


def test_phi_values_and_determinant_length():
    assert phi2(15.0) == pytest.approx(1.44 / (math.sqrt(15.0) - 0.2) + 0.82)
    assert phi2(1.0) == 1.67 and phi3(1.0) == 2.0           # upper bounds
    assert phi2(1e6) == 1.0 and phi3(1e6) == 1.0            # lower bounds
    assert determinant_length([15.0]) == 15.0
    assert determinant_length([20.0, 20.0]) == pytest.approx(24.0)


def _closed_form_line(x: np.ndarray) -> np.ndarray:
    """Midspan deflection of a simply supported beam per unit load at x [m/N]."""
    a = np.minimum(x, L - x)
    return np.where((x >= 0) & (x <= L), a * (3 * L**2 - 4 * a**2) / (48 * EI), 0.0)


def test_static_deflection_of_one_axle_and_of_a_train():
    line = influence_line(load_beam_bridge(BEAM))
    P = 170e3
    single = AxleLoads("one", positions=[0.0], loads=[P])
    assert static_deflection(line, single) == pytest.approx(P * L**3 / (48 * EI), rel=5e-3)
    x0 = line.x[0]
    off_node = np.array([L / 3 + 0.1, 0.37 * L])              # between nodes: Hermite
    assert line(x0 + off_node) == pytest.approx(_closed_form_line(off_node), rel=5e-3)
    train = hslm_a(1)
    first = np.arange(0.0, L + train.length + 0.01, 0.01)
    expected = (_closed_form_line(first[:, None] - train.positions[None, :])
                @ train.loads).max()
    assert static_deflection(line, train) == pytest.approx(expected, rel=5e-3)


def test_small_check_end_to_end(tmp_path, capsys):
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(SPEC, encoding="utf-8")
    out = tmp_path / "out"
    status = main(["check", str(spec_path), "--out", str(out), "--workers", "1", "--quiet"])
    printed = capsys.readouterr().out
    for name in ("check.csv", "check.json", "envelope.png", "inputs/base.toml",
                 "inputs/sweep.toml", "sweep/sweep.csv"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "check.json").read_text(encoding="utf-8"))
    assert status == (0 if summary["passed"] else 1)
    assert "deck_acceleration" in printed and "deck_end_rotation" in printed
    assert "not computed" not in printed
    with open(out / "check.csv", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    spec = load_check(spec_path)
    assert len(rows) == 2 * len(spec.speeds_kmh) and spec.speeds_kmh[-1] == 300.0
    assert all(r["status"] == "ok" for r in rows)
    # the governing acceleration speed of HSLM-A1 is at a resonance 3.6 f1 D / k
    bridge = load_beam_bridge(BEAM)
    modal = modal_analysis(bridge.model, n_modes=10, deck_nodes=bridge.deck_nodes)
    f1 = float(modal.omega[[c == "vertical" for c in modal.mode_class]][0] / (2 * np.pi))
    a1 = [r for r in rows if r["train"] == "HSLM-A1"]
    best = max(a1, key=lambda r: float(r["deck_acceleration [m/s2]"]))
    speed = float(best["speed_kmh [km/h]"])
    predicted = [3.6 * f1 * 18.0 / k for k in range(1, 10)]
    assert min(abs(speed - v) for v in predicted) <= spec.speed_step_kmh
    peak = next(t for t in summary["train_peaks"] if t["train"] == "HSLM-A1")
    assert peak["speed_kmh"] == speed
    assert peak["predicted_kmh"] == pytest.approx(3.6 * f1 * 18.0 / peak["k"], rel=1e-3)
    assert abs(peak["difference_kmh"]) <= spec.speed_step_kmh
    governing = summary["governing"]["deck_acceleration"]
    assert governing["value"] == pytest.approx(max(float(r["deck_acceleration [m/s2]"])
                                                   for r in rows))
    assert [r["name"] for r in summary["table"]][:2] == ["deck_acceleration",
                                                         "dynamic_ratio_vs_Phi2"]
    ratio = float(best["dynamic_ratio [-]"])
    assert ratio == pytest.approx(float(best["y_dyn [m]"]) / float(best["y_stat [m]"]))
    _recompute_case(out, best, bridge)


def _recompute_case(out, row, bridge):
    """One case of the check run again by hand: the deck acceleration over EVERY deck
    node and the end rotations from the modal coordinates and Φ directly (not through
    the output points), the midspan deflection likewise; the check's values to 1e-9."""
    text = (out / "inputs" / "base.toml").read_text(encoding="utf-8")
    speed, train = float(row["speed_kmh [km/h]"]), int(row["train"].split("A")[1])
    text = text.replace("hslm = 1\n", f"hslm = {train}\n")
    text = text[:text.index("speed_kmh")] + f"speed_kmh = {speed!r}\n" + \
        text[text.index("\n", text.index("speed_kmh")) + 1:]
    scenario = parse_scenario(text, out / "inputs" / "again.toml")
    problem = build_problem(scenario)
    result = solve_scenario(scenario, problem)
    phi, nodes = problem.bridge.phi, np.asarray(bridge.deck_nodes)
    acc = result.modal_acceleration @ phi[6 * nodes + 2].T        # (n_t, n_nodes) a_z
    disp = result.modal_displacement @ phi[6 * nodes + 2].T
    rot = result.modal_displacement @ phi[6 * nodes + 4].T        # r_y
    x = bridge.model.nodes[nodes, 0]
    assert float(row["deck_acceleration [m/s2]"]) == pytest.approx(np.abs(acc).max(),
                                                                   rel=1e-9)
    k = int(np.argmax(np.abs(acc).max(axis=0)))
    assert float(row["deck_acceleration_x [m]"]) == pytest.approx(x[k])
    ends = [int(np.argmin(x)), int(np.argmax(x))]
    assert float(row["deck_end_rotation [rad]"]) == pytest.approx(
        np.abs(rot[:, ends]).max(), rel=1e-9)
    mid = int(np.argmin(np.abs(x - 0.5 * L)))
    assert float(row["y_dyn [m]"]) == pytest.approx(np.abs(disp[:, mid]).max(), rel=1e-9)


TWO_SPANS = """[beam]
spans = [12.0, 15.0]
elements_per_span = 12

[[beam.segment]]
EI = 1.97e10
mass = 8000.0
ballast_mass = 7000.0
"""


def test_two_span_beam_checks_each_span(tmp_path):
    """A two-span continuous beam: the deflection ratio is taken at both midspans (the
    governing span reported), y_stat of each span from its own influence line against
    an independent sum over the axles of the static FE deflection, and the points cover
    the whole deck."""
    beam = tmp_path / "two.toml"
    beam.write_text(TWO_SPANS, encoding="utf-8")
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(SPEC.replace(BEAM.as_posix(), beam.as_posix())
                         .replace('["hslm_a1", "hslm_a5"]', '["hslm_a1"]')
                         .replace("min_speed_kmh = 200.0", "min_speed_kmh = 280.0"),
                         encoding="utf-8")
    out = tmp_path / "out"
    assert main(["check", str(spec_path), "--out", str(out), "--quiet"]) in (0, 1)
    summary = json.loads((out / "check.json").read_text(encoding="utf-8"))
    bridge = load_beam_bridge(beam)
    with open(out / "check.csv", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert {r["span"] for r in rows} <= {"1", "2"}
    y_stat = summary["static_deflection_m"]["beam_mass_1.toml:HSLM-A1"]
    assert len(y_stat) == 2
    model, train = bridge.model, hslm_a(1)
    nodes = np.asarray(bridge.deck_nodes)
    x = model.nodes[nodes, 0]
    # the train crawling in 0.05 m steps, each axle as its consistent nodal loads
    # (cubic Hermite: exact for the Euler-Bernoulli elements), one factorisation
    first = x[0] + np.arange(0.0, np.ptp(x) + train.length + 0.05, 0.05)
    load = np.zeros((model.n_dof, first.size))
    for pos_all, P in zip((first[:, None] - train.positions[None, :]).T, train.loads):
        on = (pos_all >= x[0]) & (pos_all <= x[-1])
        col, pos = np.flatnonzero(on), pos_all[on]
        i = np.clip(np.searchsorted(x, pos, side="right") - 1, 0, x.size - 2)
        h = x[i + 1] - x[i]
        t = (pos - x[i]) / h
        for node, dof, value in ((nodes[i], 2, -(1 - 3 * t**2 + 2 * t**3)),
                                 (nodes[i], 4, h * (t - 2 * t**2 + t**3)),
                                 (nodes[i + 1], 2, -(3 * t**2 - 2 * t**3)),
                                 (nodes[i + 1], 4, h * (-t**2 + t**3))):
            np.add.at(load, (6 * node + dof, col), P * value)
    K, _ = model.assemble()
    free = model.free_dofs
    u = np.zeros_like(load)
    u[free] = splu(K[free][:, free].tocsc()).solve(load[free])
    for span, (a, b) in enumerate(zip(bridge.support_x[:-1], bridge.support_x[1:])):
        mid = nodes[np.argmin(np.abs(x - 0.5 * (a + b)))]
        # 1e-4: the two crawls step on different 0.05 m grids (the maximum between them)
        assert y_stat[span] == pytest.approx(-u[6 * mid + 2].min(), rel=1e-4)
    base = (out / "inputs" / "base.toml").read_text(encoding="utf-8")
    assert base.count("[[output.point]]") == (2 * 12 + 1 - 3) + 2   # not supports; ends
    for name in ("span1_mid", "span2_mid", "end_start", "end_end"):
        assert f'name = "{name}"' in base


@pytest.mark.parametrize("change, key", [
    (("dt = 0.003", "dt = 0.003\nspeed = 3.0"), "speed"),                       # unknown key
    ((BEAM.as_posix(), BEAM.with_name("nope.toml").as_posix()), "bridge"),     # missing file
    (('"composite"', '"wood"'), "material"),
    (("line_speed_kmh = 250.0", "line_speed_kmh = 0.0"), "line_speed_kmh"),
    (('"hslm_a5"', '"hslm_a11"'), "trains"),
])
def test_bad_spec_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, change, key):
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(SPEC.replace(*change), encoding="utf-8")
    out = tmp_path / "out"
    assert main(["check", str(spec_path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert str(spec_path) in err and f"[check] {key}:" in err
    assert not out.exists()


def test_two_mass_variants_run_in_one_sweep(tmp_path):
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(SPEC.replace("min_speed_kmh = 200.0", "min_speed_kmh = 280.0")
                         .replace('["hslm_a1", "hslm_a5"]', '["hslm_a1"]')
                         .replace("mass_factors = [1.0]", "mass_factors = [0.9, 1.1]"),
                         encoding="utf-8")
    out = tmp_path / "out"
    assert main(["check", str(spec_path), "--out", str(out), "--quiet"]) in (0, 1)
    for name in ("inputs/beam_mass_0.9.toml", "inputs/beam_mass_1.1.toml", "check.json",
                 "envelope.png", "sweep/peaks.png"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "check.json").read_text(encoding="utf-8"))
    f1 = [v["vertical_frequencies_hz"][0] for v in summary["bridge"]["variants"]]
    assert f1[0] > f1[1]                                   # less ballast: stiffer
    with open(out / "check.csv", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert sorted({r["mass_factor [-]"] for r in rows}) == ["0.9", "1.1"]
    assert len(rows) == 2 * 2
