"""``[output]``: deck points by (x, y) and member forces chosen in the scenario, their
histories in the result and their peaks in summary.json.

Closed forms: a point load P crawling over the simply supported 25 m Yang & Yau beam
(1 m/s: quasi-static) gives at the section x_s the moment of the influence line,
``M = P a (L − x_s) / L`` for the load at ``a <= x_s`` and ``P x_s (L − a) / L`` beyond
(``P a b / L`` with the load AT the section), and the shear ``P a / L`` or
``−P (L − a) / L`` (positive-face convention: ``Vz = −V``). With the rail on its elastic
foundation (the default deck ends) the deck carries the spread load ``P g(a − s)``
(:class:`bridge_fem.track.RailFoundation`) and the reference is the influence line
integrated against it (trapezoid, 5001 points), an independent computation.
"""
from __future__ import annotations

import json

import numpy as np
import pytest
from scenario_texts import HSLM_BEAM

from bridge_fem.modal import modal_analysis
from bridge_fem.modal_file import from_fe_model, write_modal_file
from bridge_fem.simple import simply_supported_beam
from bridge_fem.track import RailFoundation, RailLine
from vbi_exudyn import InputError, build_problem, parse_scenario, solve, solve_scenario
from vbi_exudyn.cli.main import main
from vbi_exudyn.results.file import read_result, write_result
from vbi_exudyn.results.points import output_peaks
from vbi_exudyn.studies.build import build_bridge
from vbi_exudyn.studies.output_spec import locate_outputs
from vbi_exudyn.studies.outputs import run_summary

SPAN = 25.0
P = 1.0e5
RTOL = 0.005              # the 0.5 %

ONE_AXLE = """
[train]
name = "one axle"
source = "test"
axle_positions = [0.0]
axle_loads = [100.0]
"""

CRAWL = """
[bridge]
type = "simple"
modes_cutoff_hz = 30.0
{damping}
{deck_ends}

[train]
kind = "axle_loads"
train = "one_axle.toml"

[run]
speed_kmh = 3.6
dt = 0.003
approach_length = 20.0
solver = "{solver}"
{solver_table}

[irregularity]
ramp_length = 1.0

[output]
{correction}

[[output.point]]
name = "quarter"
x = 6.25
dofs = ["uz", "ry"]

[[output.point]]
name = "end"
x = 0.0
dofs = ["ry"]

[[output.member]]
name = "mid"
group = "girder"
x = 12.5

[[output.member]]
name = "quarter"
group = "girder"
x = 6.25
forces = ["My", "Vz", "N"]

[[output.member]]
name = "e16"
group = "girder"
element = 16
at = 0.4
"""

SECTIONS = {"mid": 12.5, "quarter": 6.25, "e16": (16 + 0.4) * SPAN / 20}


MODAL_DAMPING = 'damping = "modal"\ndamping_ratio = 0.02'


def _scenario(tmp_path, deck_ends='deck_ends = "none"', solver="condensed",
              solver_table="", correction="", damping=MODAL_DAMPING):
    (tmp_path / "one_axle.toml").write_text(ONE_AXLE)
    path = tmp_path / "crawl.toml"
    path.write_text(CRAWL.format(deck_ends=deck_ends, solver=solver, damping=damping,
                                 solver_table=solver_table, correction=correction))
    return parse_scenario(path.read_text(), path)


def _reference(a, x_s, foundation):
    """Moment and shear (positive-face Vz) at x_s for the load at positions a."""
    if foundation is None:
        moment = np.where(a <= x_s, P * a * (SPAN - x_s) / SPAN, P * x_s * (SPAN - a) / SPAN)
        shear = np.where(a < x_s, P * a / SPAN, -P * (SPAN - a) / SPAN)
        return moment, shear
    s = np.linspace(0.0, SPAN, 5001)
    w = np.full(s.size, s[1] - s[0])
    w[[0, -1]] *= 0.5
    line_m = np.where(s <= x_s, s * (SPAN - x_s) / SPAN, x_s * (SPAN - s) / SPAN)
    line_v = np.where(s < x_s, s / SPAN, -(SPAN - s) / SPAN)
    load = P * foundation.kernel(a[:, None] - s[None, :]) * w       # (n_a, n_s)
    return load @ line_m, load @ line_v


@pytest.fixture(scope="module")
def crawl_results(tmp_path_factory):
    out = {}
    for key, deck_ends in (("none", 'deck_ends = "none"'), ("foundation", "")):
        scenario = _scenario(tmp_path_factory.mktemp(key), deck_ends)
        out[key] = solve(build_problem(scenario), "condensed")
    return out


@pytest.mark.parametrize("deck_ends", ["none", "foundation"])
@pytest.mark.parametrize("section", ["mid", "quarter", "e16"])
def test_crawling_load_moment_and_shear_closed_form(crawl_results, deck_ends, section):
    """Moment at every load position to 0.5 % of its peak (the load passing over the
    section included); shear to 0.5 % of P away from its jump (±0.2 m)."""
    result = crawl_results[deck_ends]
    foundation = RailFoundation() if deck_ends == "foundation" else None
    a = result.contact_x[:, 0, 0]
    on = (a >= 0.0) & (a <= SPAN)
    on[np.flatnonzero(on)[1::3]] = False          # every third step: the reference is dense
    x_s = SECTIONS[section]
    moment, shear = _reference(a[on], x_s, foundation)
    my = result.member(f"{section}_My")[on]
    np.testing.assert_allclose(-my, moment, rtol=0, atol=RTOL * moment.max())
    if section == "mid":
        return
    vz = result.member(f"{section}_Vz")[on]
    away = np.abs(a[on] - x_s) > 0.2
    np.testing.assert_allclose(vz[away], shear[away], rtol=0, atol=RTOL * P)


def test_moment_under_the_load_is_pab_over_l(crawl_results):
    """The load at the section: M = P a b / L (midspan: P L / 4), to 0.5 %."""
    result = crawl_results["none"]
    a = result.contact_x[:, 0, 0]
    for section, x_s in SECTIONS.items():
        k = int(np.argmin(np.abs(a - x_s)))
        expected = P * a[k] * (SPAN - a[k]) / SPAN
        assert -result.member(f"{section}_My")[k] == pytest.approx(expected, rel=RTOL)


def test_axial_force_of_a_beam_without_axial_load_is_zero(crawl_results):
    n = crawl_results["none"].member("quarter_N")
    assert np.abs(n).max() < 1e-6 * P


def test_without_static_correction_the_truncated_modes_miss_the_moment(tmp_path,
                                                                       crawl_results):
    """The mode-displacement forces of the 30 Hz basis alone miss more than 5 % of the
    midspan moment: the correction is what makes the closed form hold."""
    scenario = _scenario(tmp_path, correction="static_correction = false")
    plain = solve(build_problem(scenario), "condensed")
    corrected = crawl_results["none"]
    peak = np.abs(corrected.member("mid_My")).max()
    assert np.abs(plain.member("mid_My") - corrected.member("mid_My")).max() > 0.05 * peak


def test_deck_point_by_position(crawl_results):
    """The point snaps to the node at x = 6.25 m. Its deflection is the mode-displacement
    solution of the basis (the vertical modes n = 1, 2 below 30 Hz; n = 3 is at 43 Hz):
    ``Σ_n 2 P L³ / (n⁴ π⁴ EI) sin(nπx/L) sin(nπa/L)``, to 0.5 % of the peak, for the
    load at every position (displacements get no static correction)."""
    result = crawl_results["none"]
    assert result.bridge_point_names[-3:] == ("quarter_uz", "quarter_ry", "end_ry")
    uz, _ = result.bridge_point("quarter_uz")
    a = result.contact_x[:, 0, 0]
    on = (a >= 0.0) & (a <= SPAN)
    EI, x = 8.323e9, 6.25
    expected = -sum(2 * P * SPAN ** 3 / (n ** 4 * np.pi ** 4 * EI)
                    * np.sin(n * np.pi * x / SPAN) * np.sin(n * np.pi * a[on] / SPAN)
                    for n in (1, 2))
    np.testing.assert_allclose(uz[on], expected, rtol=0, atol=RTOL * np.abs(expected).max())
    # the support rotation r_y = −du_z/dx at x = 0: Σ_n 2 P L² / (n³ π³ EI) sin(nπa/L)
    ry, _ = result.bridge_point("end_ry")
    expected = sum(2 * P * SPAN ** 2 / (n ** 3 * np.pi ** 3 * EI)
                   * np.sin(n * np.pi * a[on] / SPAN) for n in (1, 2))
    np.testing.assert_allclose(ry[on], expected, rtol=0, atol=RTOL * np.abs(expected).max())


def test_full_fe_path_gives_the_same_member_forces(tmp_path, crawl_results):
    """The condensed solver on the full FE bridge (exact nodal displacements, plus the
    same element-load term) against the corrected modal solution: 0.5 % of the peak."""
    # the FE bridge needs Rayleigh damping (quasi-static crawl: the damping does not matter)
    scenario = _scenario(tmp_path, solver_table='[solver.condensed]\nbridge_model = "fe"',
                         damping="damping_ratio = 0.02")
    fe = solve_scenario(scenario, build_problem(scenario))
    assert fe.solver == "condensed-fe"
    modal = crawl_results["none"]
    for name in ("mid_My", "quarter_Vz", "e16_My"):
        peak = np.abs(modal.member(name)).max()
        np.testing.assert_allclose(fe.member(name), modal.member(name), rtol=0,
                                   atol=RTOL * peak)


def test_exudyn_gives_the_condensed_member_forces(tmp_path):
    """Both solvers, the same member outputs: HSLM-A1 at 300 km/h over the beam (the
    cross-validation tolerance of the moving-force runs, 0.5 % of the peak)."""
    text = CRAWL.replace('kind = "axle_loads"\ntrain = "one_axle.toml"',
                         'kind = "hslm"\nhslm = 1').replace("speed_kmh = 3.6",
                                                            "speed_kmh = 300.0")
    text = text.replace("dt = 0.003", "dt = 0.001").replace("approach_length = 20.0\n", "")
    results = {}
    for solver in ("condensed", "exudyn"):
        path = tmp_path / f"{solver}.toml"
        path.write_text(text.format(deck_ends="", solver=solver, solver_table="",
                                    correction="", damping=MODAL_DAMPING))
        scenario = parse_scenario(path.read_text(), path)
        results[solver] = solve_scenario(scenario, build_problem(scenario))
    for name in ("mid_My", "quarter_Vz", "e16_My"):
        reference = results["condensed"].member(name)
        np.testing.assert_allclose(results["exudyn"].member(name), reference, rtol=0,
                                   atol=RTOL * np.abs(reference).max())


def test_result_file_and_summary_hold_the_outputs(tmp_path, crawl_results):
    result = crawl_results["none"]
    back = read_result(write_result(tmp_path / "r.h5", result))
    assert back.member_force_names == result.member_force_names
    assert back.member_force_units == result.member_force_units
    np.testing.assert_array_equal(back.member_force, result.member_force)
    peaks = output_peaks(result)
    mid = peaks["members"]["mid_My"]
    assert mid["unit"] == "N m"
    assert mid["abs_max"] == pytest.approx(np.abs(result.member("mid_My")).max())
    assert peaks["points"]["quarter_ry"]["displacement"]["unit"] == "rad"
    assert peaks["points"]["quarter_uz"]["acceleration"]["unit"] == "m/s2"
    scenario = _scenario(tmp_path)
    summary = json.loads(json.dumps(run_summary(scenario, result)))
    assert summary["outputs"]["members"]["quarter_Vz"]["unit"] == "N"


def test_arch_deck_point_is_the_nearest_deck_node():
    """On the arch a point at the deck centre of midspan is the bridge's own
    midspan node."""
    text = """
[bridge]
modes_cutoff_hz = 3.0
[train]
kind = "hslm"
hslm = 1
[run]
speed_kmh = 300.0
dt = 0.004
[output]
[[output.point]]
name = "mid"
x = 70.2
y = 0.1
dofs = ["uz"]
[[output.member]]
name = "hanger"
group = "suspenders"
x = 70.0
y = 5.0
"""
    scenario = parse_scenario(text)
    bridge, classes = build_bridge(scenario)
    located = locate_outputs(scenario.outputs, bridge.model, classes["deck_nodes"],
                             line=False, where="s")
    assert located.points[0].node == bridge.midspan_node
    name, group, element, _, force = located.members[0]
    assert (name, group, force) == ("hanger_N", "suspenders", "N")
    g = next(g for g in bridge.model.groups if g.name == "suspenders")
    mid = bridge.model.nodes[g.connectivity[element]].mean(axis=0)
    assert abs(mid[0] - 70.0) < 6.0 and mid[1] > 0


BAD = [
    ('[[output.member]]\nname = "m"\ngroup = "deck"\nx = 1.0',
     "[[output.member]] 1 (m) group"),
    ('[[output.member]]\nname = "m"\ngroup = "nope"\nx = 1.0', "(m) group"),
    ('[[output.member]]\nname = "m"\ngroup = "girder"\nx = 30.0', "(m) x"),
    ('[[output.member]]\nname = "m"\ngroup = "girder"\nelement = 40', "(m) element"),
    ('[[output.member]]\nname = "m"\ngroup = "girder"\nx = 1.0\nelement = 3', "(m) x"),
    ('[[output.member]]\nname = "m"\ngroup = "girder"\nelement = 3\ny = 1.0', "(m) y"),
    ('[[output.member]]\nname = "m"\ngroup = "girder"\nx = 3.0\nat = 0.2', "(m) at"),
    ('[[output.member]]\nname = "m"\ngroup = "girder"\nelement = 3\nat = 1.5', "(m) at"),
    ('[[output.member]]\nname = "m"\ngroup = "girder"\nx = 3.0\nforces = ["M"]',
     "(m) forces"),
    ('[[output.member]]\nname = "m"\ngroup = "girder"\nx = 3.0\nforces = []', "(m) forces"),
    ('[[output.member]]\nname = "m"\nx = 3.0', "[[output.member]] 1 group"),
    ('[[output.member]]\nname = "3m"\ngroup = "girder"\nx = 3.0', "[[output.member]] 1 name"),
    ('[[output.point]]\nname = "p"\nx = 26.0', "[[output.point]] 1 (p) x"),
    ('[[output.point]]\nname = "p"\nx = 6.0\ny = 1.0', "(p) y"),
    ('[[output.point]]\nname = "p"\nx = 6.0\ndofs = ["uw"]', "(p) dofs"),
    ('[[output.point]]\nname = "p"\nx = 6.0\ncolour = 1', "[[output.point]] 1 colour"),
    ('[[output.point]]\nname = "p"\nx = 6.0\n[[output.point]]\nname = "p"\nx = 7.0',
     "[[output.point]]: the name 'p'"),
    ('[[output.point]]\nname = "midspan"\nx = 6.0\ndofs = ["uz"]', "[output]"),
    ('[output]\nstatic_correction = "yes"', "[output] static_correction"),
    ('[output]\npoint = 3', "[[output.point]]"),
    ('[output]\ncolour = 3', "[output] colour"),
]


@pytest.mark.parametrize("table, key", BAD)
def test_bad_output_table_is_one_line_naming_the_key(tmp_path, table, key):
    text = HSLM_BEAM + table + "\n"
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        build_problem(parse_scenario(text, path))
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(path)), message
    assert key in message, message


def test_modal_file_bridge_refuses_outputs(tmp_path):
    text = """
[bridge]
type = "modal"
file = "model.h5"
[train]
kind = "hslm"
[run]
speed_kmh = 300.0
[[output.point]]
name = "p"
x = 6.0
"""
    path = tmp_path / "s.toml"
    path.write_text(text)
    beam = simply_supported_beam()
    modal = modal_analysis(beam.model, n_modes=3, deck_nodes=beam.deck_nodes)
    rail = RailLine.from_nodes(beam.model, beam.deck_nodes, name="beam")
    write_modal_file(tmp_path / "model.h5", from_fe_model(beam.model, modal, {"beam": rail}))
    with pytest.raises(InputError, match=r"\[\[output.point\]\].*type = 'modal'"):
        parse_scenario(text, path)


def test_vbi_run_prints_and_stores_the_member_peaks(tmp_path, capsys):
    scenario = _scenario(tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(scenario.path), "--out", str(out), "--solver", "condensed"]) == 0
    printed = capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    mid = summary["outputs"]["members"]["mid_My"]
    line = next(line for line in printed.splitlines() if line.startswith("mid_My "))
    assert f"{mid['min']:.5g}" in line and "N m" in line
    assert read_result(out / "results.h5").member_force_names == tuple(
        summary["outputs"]["members"])
