"""The paper's arch bridge: member inventory, size, calibrated vertical modes, static
deflection under the paper's train, the up-lift of midspan under a first-half load, the
parameter file checks, VTK round trip and figures."""
import meshio
import numpy as np
import pytest

from bridge_fem.arch import (
    arch_modal_analysis,
    build_arch_bridge,
    load_arch_parameters,
)
from bridge_fem.errors import FEModelError
from bridge_fem.figures import plot_mode, plot_model
from bridge_fem.io import write_mesh, write_modes
from bridge_fem.statics import solve_static
from bridge_fem.track import rail_lines
from vbi_exudyn.vehicles import GRAVITY
from vbi_exudyn.vehicles.trains import paper_train

PAPER_VERTICAL_HZ = (2.04, 3.00, 4.03)
MEMBER_GROUPS = ("deck", "girders", "stringers", "crossbeams", "ribs", "upper_chords",
                 "end_posts", "rib_verticals", "rib_diagonals", "suspenders", "struts", "bracing")


@pytest.fixture(scope="module")
def bridge():
    return build_arch_bridge()


@pytest.fixture(scope="module")
def modal(bridge):
    return arch_modal_analysis(bridge, n_modes=20)


def test_every_member_type_present_and_model_size(bridge):
    groups = {g.name: g for g in bridge.model.groups}
    for name in MEMBER_GROUPS:
        assert name in groups and groups[name].n_elements > 0, name
    kinds = {g.kind for g in bridge.model.groups}
    assert kinds == {"beam", "truss", "shell"}
    assert groups["suspenders"].kind == "truss" and groups["deck"].kind == "shell"
    assert bridge.model.n_dof >= 10_000
    # eccentric members hang below the deck through end offsets
    for name in ("girders", "stringers", "crossbeams"):
        assert np.all(groups[name].offset_i[:, 2] < -0.5), name
    # one hanger per interior station (span / spacing - 1), on two ribs
    stations = round(bridge.params.span / bridge.params.suspender_spacing) - 1
    assert groups["suspenders"].n_elements == 2 * stations
    assert groups["rib_verticals"].n_elements == 2 * stations
    # 'N' web: one diagonal in every panel between interior stations
    assert groups["rib_diagonals"].n_elements == 2 * (stations - 1)


def test_x_web_pattern_doubles_the_diagonals():
    from dataclasses import replace
    params = replace(load_arch_parameters(), rib_web_pattern="X")
    groups = {g.name: g for g in build_arch_bridge(params).model.groups}
    stations = round(params.span / params.suspender_spacing) - 1
    assert groups["rib_diagonals"].n_elements == 4 * (stations - 1)
    # the two diagonals of a panel cross: the second runs between the other two corners
    # (its lower end at the station where the first one's upper end is)
    x = build_arch_bridge(params).model.nodes[groups["rib_diagonals"].connectivity][..., 0]
    n = 2 * (stations - 1)
    np.testing.assert_allclose(x[n:], x[:n, ::-1], atol=1e-9)
    assert np.all(np.abs(x[:n, 1] - x[:n, 0]) == pytest.approx(params.suspender_spacing))


def test_deck_lines_pass_under_every_rail(bridge):
    for pair in bridge.rail_y:
        for y in pair:
            assert np.any(np.isclose(bridge.y, y, atol=1e-12)), y
    assert np.max(np.diff(bridge.x)) <= bridge.params.element_size + 1e-9
    assert np.max(np.diff(bridge.y)) <= bridge.params.element_size + 1e-9


@pytest.mark.parametrize("k", [0, 1, 2])
def test_first_three_vertical_modes_match_the_paper(modal, k):
    """Paper section 3: 2.04 / 3.00 / 4.03 Hz; the issue allows 3 %."""
    vertical = modal.frequencies_hz[modal.modes_of_class("vertical")]
    assert vertical[k] == pytest.approx(PAPER_VERTICAL_HZ[k], rel=0.03)


@pytest.mark.parametrize("element_size", [2.0, 1.0])
def test_calibrated_modes_are_mesh_converged(modal, element_size):
    """The calibration is a property of the bridge, not of the 1.25 m mesh: a coarser
    (2 m) and a finer (1 m) deck mesh move the first three vertical modes by less than
    0.5 % (measured: +0.3 % / -0.2 % at most) and keep them within 3 % of the paper."""
    from dataclasses import replace
    params = replace(load_arch_parameters(), element_size=element_size)
    other = arch_modal_analysis(build_arch_bridge(params), n_modes=12)
    vertical = other.frequencies_hz[other.modes_of_class("vertical")][:3]
    default = modal.frequencies_hz[modal.modes_of_class("vertical")][:3]
    np.testing.assert_allclose(vertical, default, rtol=5e-3)
    np.testing.assert_allclose(vertical, PAPER_VERTICAL_HZ, rtol=0.03)


@pytest.mark.parametrize("stiffness_factor, mass_factor", [(1.0, 1.0), (2.0, 1.0),
                                                           (1.0, 0.5), (1.5, 1.3)])
def test_equivalent_model_factors_scale_frequencies_exactly(modal, stiffness_factor,
                                                             mass_factor):
    """K -> s K and M -> m M give omega -> sqrt(s / m) omega with unchanged mode shapes."""
    from dataclasses import replace
    params = replace(load_arch_parameters(), stiffness_factor=stiffness_factor,
                     mass_factor=mass_factor)
    reference = load_arch_parameters()
    scaled = arch_modal_analysis(build_arch_bridge(params), n_modes=6)
    ratio = np.sqrt(stiffness_factor / mass_factor
                    / (reference.stiffness_factor / reference.mass_factor))
    np.testing.assert_allclose(scaled.frequencies_hz, ratio * modal.frequencies_hz[:6],
                               rtol=1e-8)
    assert scaled.mode_class == modal.mode_class[:6]


def test_factors_reach_every_material_and_the_non_structural_mass():
    """The model's moduli carry stiffness_factor; densities and point masses mass_factor
    (total mass scales exactly); physical() is the same bridge with both factors 1."""
    from dataclasses import replace
    params = load_arch_parameters()
    physical = params.physical()
    assert (physical.stiffness_factor, physical.mass_factor) == (1.0, 1.0)
    assert replace(physical, stiffness_factor=params.stiffness_factor) == params
    default_groups = {g.name: g for g in build_arch_bridge(params).model.groups}
    physical_model = build_arch_bridge(physical).model
    for group in physical_model.groups:
        raw = params.concrete if group.name == "deck" else params.steel
        assert group.material.E == raw.E, group.name
        assert default_groups[group.name].material.E == pytest.approx(
            params.stiffness_factor * raw.E, rel=1e-15), group.name
    light = build_arch_bridge(replace(physical, mass_factor=0.5)).model
    assert light.total_mass() == pytest.approx(0.5 * physical_model.total_mass(), rel=1e-12)


def _train_load(bridge, model, x_front, n_vehicles):
    """Nodal load of the paper's train (71.12 kN per wheel) on track 0 through the rail rows."""
    train = paper_train(n_vehicles)
    axles = train.axle_x(x_front).ravel()
    wheel = train.static_axle_loads(GRAVITY).ravel() / 2.0
    plus, minus = rail_lines(model, [(bridge.rail_y[0][0], 0.0), (bridge.rail_y[0][1], 0.0)],
                             nodes=bridge.deck_nodes.ravel())
    load = np.zeros(model.n_dof)
    for rail in (plus, minus):
        rows = rail.rows(axles)
        load -= rows.vertical.T @ wheel
    return load, plus


def test_static_deflection_under_ten_vehicles(bridge):
    """The paper's dynamic maximum is ~3 mm; the static value must lie in 1.5-5 mm."""
    model = bridge.model
    train_length = paper_train(10).length
    load, plus = _train_load(bridge, model, 70.0 + train_length / 2, 10)
    u = solve_static(model, load)
    midspan_uz = u[model.dof(bridge.midspan_node, "uz")]
    assert -5e-3 < midspan_uz < -1.5e-3, midspan_uz


def test_vehicle_on_first_quarter_lifts_midspan(bridge):
    """The paper (Fig. 3a, b) sees the midspan move UP during the first 0.5 s at
    300 km/h, i.e. while the load is on the first ~40 m. One vehicle with all four axles
    on the first quarter span (centre at 17.5 m, axles 7.25-27.75 m) must lift midspan,
    and the deck under the vehicle must go down."""
    model = bridge.model
    train = paper_train(1)
    load, _ = _train_load(bridge, model, 17.5 + train.length / 2, 1)
    assert np.all((train.axle_x(17.5 + train.length / 2) > 0)
                  & (train.axle_x(17.5 + train.length / 2) < 35.0))
    u = solve_static(model, load)
    assert u[model.dof(bridge.midspan_node, "uz")] > 0.0
    under = bridge.deck_line(0.0)[np.argmin(np.abs(bridge.x - 17.5))]
    assert u[model.dof(under, "uz")] < 0.0


def test_single_track_option_on_centre_line():
    params = load_arch_parameters()
    from dataclasses import replace
    single = build_arch_bridge(replace(params, track_centre_lines=(0.0,)))
    assert single.rail_y == ((0.7465, -0.7465),)
    assert single.deck_line(0.7465).size == single.x.size


@pytest.mark.parametrize("mutate, message", [
    (lambda t: t.replace("span = 140.0", "span = -140.0"), "span must be > 0"),
    (lambda t: t.replace("rise = 30.4", "rise = 30.4\nheight = 3.0"), "unknown key 'height'"),
    (lambda t: t.replace("width = 16.0 ", "#"), "missing key 'width'"),
    (lambda t: t.replace("suspender_spacing = 10.0", "suspender_spacing = 6.0"), "integer"),
    (lambda t: t.replace("stiffness_factor = 2.035", "stiffness_factor = 0.0"),
     "stiffness_factor must be > 0"),
    (lambda t: t.replace("mass_factor = 1.0", ""), "missing key 'mass_factor'"),
    (lambda t: t.replace('pattern = "N"', 'pattern = "K"'), "rib_web_pattern must be one of"),
    (lambda t: t.replace("centre_lines = [-2.5, 2.5]", "centre_lines = [-7.5]"),
     "outside the deck"),
])
def test_bad_parameter_file_names_file_and_key(tmp_path, mutate, message):
    from importlib import resources
    text = resources.files("bridge_fem.data").joinpath("arch_default.toml").read_text()
    path = tmp_path / "bad_arch.toml"
    path.write_text(mutate(text))
    with pytest.raises(FEModelError, match=message) as info:
        load_arch_parameters(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_vtk_round_trip(bridge, modal, tmp_path):
    mesh_path = write_mesh(tmp_path / "arch.vtu", bridge.model)
    series = write_modes(tmp_path / "arch_modes.pvd", bridge.model, modal)
    mesh = meshio.read(mesh_path)
    assert mesh.points.shape == (bridge.model.n_nodes, 3)
    assert series.exists()
    for k in (0, modal.n_modes - 1):
        frame = meshio.read(tmp_path / f"arch_modes_{k:04d}.vtu")
        assert frame.points.shape[0] == bridge.model.n_nodes
        shape = modal.phi[:, k].reshape(-1, 6)[:, :3]
        written = frame.point_data["displacement"]
        scale = np.abs(written).max() / np.abs(shape).max()
        assert np.allclose(written, shape * scale, rtol=1e-6, atol=1e-9 * np.abs(written).max())
    group_ids = np.concatenate(mesh.cell_data["group_id"])
    assert set(np.unique(group_ids)) == set(range(len(bridge.model.groups)))


def test_figures_are_written(bridge, modal, tmp_path):
    assert plot_model(bridge.model, tmp_path / "arch.png").stat().st_size > 10_000
    assert plot_mode(bridge.model, modal, 1, tmp_path / "mode1.png").stat().st_size > 10_000
    with pytest.raises(FEModelError, match="png"):
        plot_model(bridge.model, tmp_path / "arch.jpg")
