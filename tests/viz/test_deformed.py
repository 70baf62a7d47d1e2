"""Deformed shapes of a run (u = Φ q): against the result's own bridge points, against a
static FE solution for a crawling sprung mass, the VTK series and fig4.png of `vbi run`."""
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

from bridge_fem.errors import FEModelError
from bridge_fem.figures import amplification_factor, plot_deformed_shapes
from bridge_fem.io import write_series
from bridge_fem.statics import solve_static
from vbi_exudyn import build_problem, load_scenario, solve
from vbi_exudyn.cli import main
from vbi_exudyn.results.file import read_result
from vbi_exudyn.viz import deformed
from vbi_exudyn.viz.deformed import (
    nodal_displacements,
    panel_title,
    paper_instants,
    series_indices,
    vehicles_on_bridge,
    write_fig4,
)

# the 25 m Yang & Yau beam: E = 2.87 GPa, I = 2.9 m^4 (bridge_fem.simple)
SPAN, E, I = 25.0, 2.87e9, 2.9

BEAM_RUN = """
[bridge]
type = "simple"
n_modes = 6

[train]
kind = "sprung_mass"

[run]
speed_kmh = 100.0
dt = 0.002
approach_length = 2.0
tail = 0.1
solver = "condensed"

[irregularity]
ramp_length = 1.0
"""

# 1 m/s: speed parameter v / (2 f1 L) = 0.004, quasi-static
CRAWL = """
[bridge]
type = "simple"
n_modes = 20

[train]
kind = "sprung_mass"

[run]
speed_kmh = 3.6
dt = 0.01
approach_length = 1.0
solver = "condensed"

[irregularity]
ramp_length = 1.0
"""


def _problem_and_result(tmp_path, text, name="run"):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    problem = build_problem(load_scenario(path))
    return problem, solve(problem, "condensed")


@pytest.fixture(scope="module")
def beam_run(tmp_path_factory):
    return _problem_and_result(tmp_path_factory.mktemp("beam"), BEAM_RUN)


def test_midspan_shape_equals_the_results_midspan_point(beam_run):
    """Φ q at the midspan node (all DOFs of the mesh) = the solver's own midspan output
    (computed from the point's phi row), at every one of a few instants."""
    problem, result = beam_run
    point = next(p for p in problem.bridge_points if p.name == "midspan_uz")
    midspan_uz, _ = result.bridge_point("midspan_uz")
    indices = paper_instants(result)
    u = nodal_displacements(problem.bridge, result, indices)
    got = u[:, 6 * point.node + 2]
    assert np.all(np.abs(midspan_uz[indices]) > 0)
    np.testing.assert_allclose(got, midspan_uz[indices], rtol=1e-12, atol=0)


def test_crawling_sprung_mass_at_midspan_deflects_the_beam_statically(tmp_path):
    """A sprung mass crawling at 1 m/s, at midspan: the deformed beam equals the static
    FE solution under the same wheel load (P L^3 / 48 E I at midspan).

    Tolerance, relative to the static midspan deflection: the modal truncation plus the
    dynamic part. Truncation: the central load excites the odd vertical modes; the 20 kept
    modes contain n = 1 and 3, and the sine series of the static deflection
    (sum over odd n of sin(n pi x / L) / n^4, at most pi^4 / 96 at midspan) leaves at most
    1 - (1 + 1/81) / (pi^4 / 96) = 0.23 % anywhere along the span. Dynamic part: of the
    order of the speed parameter v / (2 f1 L) = 0.42 %. Separately, against the static
    solution in the same modal basis, Φ Ω^-2 Φ^T F, only the dynamic part remains.
    """
    problem, result = _problem_and_result(tmp_path, CRAWL, "crawl")
    model = problem.fe_model
    x = model.nodes[:, 0]
    mid = int(np.argmin(np.abs(x - SPAN / 2)))
    contact = result.contact_x[:, 0, 0] - problem.track.x_start
    k = int(np.argmin(np.abs(contact - x[mid])))
    assert abs(contact[k] - x[mid]) < 1e-9  # the load stands on the midspan node
    load = result.wheel_normal_force[k, 0, 0, 0]
    force = np.zeros(model.n_dof)
    force[6 * mid + 2] = -load
    static = solve_static(model, force)
    assert static[6 * mid + 2] == pytest.approx(-load * SPAN ** 3 / (48 * E * I), rel=1e-9)

    u = nodal_displacements(problem.bridge, result, [k])[0]
    peak = abs(static[6 * mid + 2])
    truncation = 1.0 - (1.0 + 1.0 / 81.0) / (np.pi ** 4 / 96.0)
    speed_parameter = problem.speed / (2 * problem.bridge.frequencies_hz[0] * SPAN)
    assert np.abs(u[2::6] - static[2::6]).max() <= (truncation + speed_parameter) * peak
    phi, omega = problem.bridge.phi, problem.bridge.omega
    modal_static = phi @ ((phi.T @ force) / omega ** 2)
    assert np.abs(u - modal_static).max() <= speed_parameter * peak


def test_series_indices_follow_the_step():
    time = np.arange(0, 1001) * 0.002  # 2 s
    idx = series_indices(time, 0.05)
    np.testing.assert_allclose(np.diff(time[idx]), 0.05, rtol=0, atol=1e-12)
    assert idx[0] == 0 and idx[-1] == 1000 and idx.size == 41
    assert series_indices(time, 1e-4).size == time.size  # finer than dt: every sample
    for bad in (0.0, -0.1, float("nan")):
        with pytest.raises(Exception, match="step"):
            series_indices(time, bad)


def test_paper_instants_lie_while_the_train_is_on_the_bridge(beam_run):
    _, result = beam_run
    indices = paper_instants(result)
    assert indices.size == 6 and np.all(np.diff(indices) > 0)
    assert all(vehicles_on_bridge(result, i) == 1 for i in indices)
    on = np.flatnonzero(result.on_bridge.reshape(result.time.size, -1).any(axis=1))
    spacing = np.diff(result.time[indices])
    np.testing.assert_allclose(spacing, (result.time[on[-1]] - result.time[on[0]]) / 7,
                               atol=result.time[1] - result.time[0])


def test_plot_deformed_shapes_six_panels_one_factor(beam_run, tmp_path):
    problem, result = beam_run
    u = nodal_displacements(problem.bridge, result, paper_instants(result))
    path, axes = plot_deformed_shapes(problem.fe_model, u, [f"panel {k}" for k in range(6)],
                                      tmp_path / "f.png")
    assert len(axes) == 6 and [ax.get_title() for ax in axes][2] == "panel 2"
    factor = amplification_factor(problem.fe_model, u.reshape(6, -1, 6)[:, :, :3])
    assert f"amplified x {factor:g}" in axes[0].figure._suptitle.get_text()
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(FEModelError, match="scale"):
        plot_deformed_shapes(problem.fe_model, u, ["t"] * 6, tmp_path / "g.png", scale=-1.0)
    with pytest.raises(FEModelError, match="titles"):
        plot_deformed_shapes(problem.fe_model, u, ["t"], tmp_path / "g.png")


def _markers(ax):
    """The axle markers of a panel: its lines drawn with triangles."""
    return [line for line in ax.get_lines() if line.get_marker() == "v"]


def test_plot_deformed_shapes_colour_bar_and_axle_markers(beam_run, tmp_path):
    """One colour bar of |u| [mm] from 0 to the largest translation; the first and last
    axle positions marked in every panel (at the given X, on the deck), none without
    axle_x; the amplification factor stated once, in the figure title only."""
    problem, result = beam_run
    model = problem.fe_model
    u = nodal_displacements(problem.bridge, result, paper_instants(result))
    axles = np.array([[2.0 + 3 * k, 5.0 + 3 * k] for k in range(6)])
    axles[5, 0] = np.nan                                   # one axle only in panel (f)
    _, axes = plot_deformed_shapes(model, u, [f"panel {k}" for k in range(6)],
                                   tmp_path / "f.png", axle_x=axles)
    fig = axes[0].figure
    bars = [ax for ax in fig.axes if ax not in axes]
    assert len(bars) == 1 and bars[0].get_ylabel() == "displacement magnitude |u| [mm]"
    peak_mm = 1e3 * np.linalg.norm(u.reshape(6, -1, 6)[:, :, :3], axis=2).max()
    assert bars[0].get_ylim() == pytest.approx((0.0, peak_mm))
    scale = amplification_factor(model, u.reshape(6, -1, 6)[:, :, :3])
    for k, ax in enumerate(axes):
        (marker,) = _markers(ax)
        xs, _, zs = marker.get_data_3d()
        wanted = axles[k][np.isfinite(axles[k])]
        np.testing.assert_allclose(np.sort(xs), [wanted.min(), wanted.max()],
                                   atol=scale * np.abs(u[k, 0::6]).max() + 1e-9)
        # on the deformed deck: below the undeformed beam (it sags under the load)
        assert np.all(zs <= model.nodes[:, 2].max() + 1e-9)
        assert "amplified" not in ax.get_title()
    assert fig._suptitle.get_text().count("amplified") == 1
    assert "first and last axle" in fig._suptitle.get_text()
    _, plain = plot_deformed_shapes(model, u, ["t"] * 6, tmp_path / "g.png")
    assert not any(_markers(ax) for ax in plain)
    with pytest.raises(FEModelError, match="axle_x"):
        plot_deformed_shapes(model, u, ["t"] * 6, tmp_path / "g.png", axle_x=axles[:2])


def test_write_fig4_marks_the_first_and_last_axle_on_the_bridge(beam_run, tmp_path,
                                                                monkeypatch):
    """write_fig4 passes, for every panel, the extreme positions of the contact points on
    the bridge at that instant; the panel titles state them."""
    problem, result = beam_run
    seen = {}
    original = deformed.plot_deformed_shapes

    def spy(model, displacements, titles, path, scale=None, axle_x=None):
        seen.update(titles=titles, axle_x=np.asarray(axle_x))
        return original(model, displacements, titles, path, scale=scale, axle_x=axle_x)

    monkeypatch.setattr(deformed, "plot_deformed_shapes", spy)
    path = write_fig4(tmp_path / "fig4.png", problem.fe_model, problem.bridge, result)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    indices = paper_instants(result)
    assert seen["axle_x"].shape == (indices.size, 2)
    for k, i in enumerate(indices):
        x = result.contact_x[i][result.on_bridge[i]]
        np.testing.assert_allclose(seen["axle_x"][k], [x.min(), x.max()])
        assert seen["titles"][k] == panel_title(result, i, "abcdef"[k])
        assert f"axle at x = {x.min():.1f} m" in seen["titles"][k]   # one contact point


def test_panel_title_without_axles_on_the_bridge(beam_run):
    _, result = beam_run
    assert panel_title(result, 0, "a") == (f"(a) t = {result.time[0]:.3f} s: 0 vehicles on "
                                           "the bridge")


def test_vbi_run_vtk_writes_the_series_and_fig4(tmp_path):
    scenario = tmp_path / "beam.toml"
    scenario.write_text(BEAM_RUN)
    out = tmp_path / "out"
    step = 0.02
    assert main(["run", str(scenario), "--out", str(out), "--quiet", "--vtk",
                 "--vtk-step", str(step)]) == 0
    problem = build_problem(load_scenario(scenario))
    result = read_result(out / "results.h5")
    model = problem.fe_model

    assert meshio.read(out / "bridge.vtu").points.shape == (model.n_nodes, 3)
    entries = ET.parse(out / "bridge_deformed.pvd").getroot().findall(".//DataSet")
    # the frames live in bridge_deformed/ next to the .pvd, named by relative path
    files = [e.get("file") for e in entries]
    assert files == [f"bridge_deformed/bridge_deformed_{k:04d}.vtu" for k in range(len(files))]
    assert sorted(p.name for p in (out / "bridge_deformed").iterdir()) == \
        [f.split("/")[1] for f in files]
    assert sorted(p.name for p in out.iterdir()) == [
        "bridge.vtu", "bridge_deformed", "bridge_deformed.pvd", "fig3.png", "fig4.png",
        "results.h5", "summary.json"]
    times = np.array([float(e.get("timestep")) for e in entries])
    np.testing.assert_allclose(np.diff(times), step, rtol=0, atol=1e-9)
    assert times[0] == result.time[0]
    assert times.size == int(np.floor(result.time[-1] / step + 1e-9)) + 1
    for k in (0, times.size // 2, times.size - 1):
        frame = meshio.read(out / entries[k].get("file"))
        assert frame.points.shape[0] == model.n_nodes
        i = int(np.argmin(np.abs(result.time - times[k])))
        expected = (problem.bridge.phi @ result.modal_displacement[i]).reshape(-1, 6)
        np.testing.assert_allclose(frame.point_data["displacement"], expected[:, :3],
                                   rtol=0, atol=1e-12 * max(np.abs(expected).max(), 1e-300))
        np.testing.assert_allclose(frame.point_data["rotation"], expected[:, 3:],
                                   rtol=0, atol=1e-12 * max(np.abs(expected).max(), 1e-300))

    png = (out / "fig4.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000


def test_vbi_run_fig4_alone_and_not_by_default(tmp_path):
    scenario = tmp_path / "beam.toml"
    scenario.write_text(BEAM_RUN)
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out), "--quiet", "--fig4"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["fig3.png", "fig4.png", "results.h5",
                                                    "summary.json"]
    plain = tmp_path / "plain"
    assert main(["run", str(scenario), "--out", str(plain), "--quiet"]) == 0
    assert not (plain / "fig4.png").exists()


@pytest.mark.parametrize("extra", [["--vtk", "--vtk-step", "0"],
                                   ["--vtk", "--vtk-step", "-0.05"],
                                   ["--vtk", "--vtk-step", "nan"],
                                   ["--vtk-step", "0.05"]])
def test_bad_vtk_step_exits_2_with_one_line(tmp_path, capsys, extra):
    scenario = tmp_path / "beam.toml"
    scenario.write_text(BEAM_RUN)
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out), "--quiet", *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--vtk-step" in err, err
    assert not out.exists()


def test_series_frames_in_a_subfolder_and_a_shorter_rerun(tmp_path, beam):
    """write_series(frame_folder=...): frames in the subfolder, the .pvd's relative paths
    read back by meshio from any working folder; a shorter series removes the surplus
    frames of the earlier one."""
    model = beam.model
    u = np.random.default_rng(1).normal(size=(3, model.n_dof))
    pvd = write_series(tmp_path / "s.pvd", model, u, frame_folder="s")
    entries = ET.parse(pvd).getroot().findall(".//DataSet")
    assert [e.get("file") for e in entries] == ["s/s_0000.vtu", "s/s_0001.vtu", "s/s_0002.vtu"]
    for k, entry in enumerate(entries):
        frame = meshio.read(pvd.parent / entry.get("file"))
        np.testing.assert_array_equal(frame.point_data["displacement"],
                                      u[k].reshape(-1, 6)[:, :3])
    write_series(tmp_path / "s.pvd", model, u[:1], frame_folder="s")
    assert [p.name for p in (tmp_path / "s").iterdir()] == ["s_0000.vtu"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s", "s.pvd"]
    with pytest.raises(FEModelError, match="frame_folder"):
        write_series(tmp_path / "t.pvd", model, u, frame_folder="a/b")
    (tmp_path / "f").write_text("a file")
    with pytest.raises(FEModelError, match="not a folder"):
        write_series(tmp_path / "t.pvd", model, u, frame_folder="f")
