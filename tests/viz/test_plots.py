"""Report figures of vbi_exudyn.viz.plots: fig3's quantity names, legend and title, the
point labels and scenario line it uses, and fig5's zero-based y axes."""
import numpy as np
import pytest

from vbi_exudyn.results.result import SimulationResult
from vbi_exudyn.viz.plots import (
    build_fig3,
    build_speed_sweep_figure,
    fig3,
    fig3_title,
    point_label,
    point_scale,
    scenario_description,
    speed_sweep_figure,
)

N_T, DT = 401, 0.01
#: car-body z in the 31-DOF vector (vbi_exudyn.vehicles.dofs.dof_index("carbody", None, "z"))
CARBODY_Z = 1
#: absolute car-body z from the reference configuration on the rigid run-in [m]
Z_STATIC = -0.318

SCENARIO = """
[bridge]
type = "arch"

[train]
kind = "paper"
vehicle = "pioneer_m"
n_vehicles = 2

[run]
speed_kmh = 300.0
solver = "condensed"

[irregularity]
spectrum = "german_low"
seed = 20161
"""


def hand_result(n_vehicles=2, n_dof=31, text=SCENARIO, lateral=True):
    """A hand-made result: vehicle 1 on the bridge from 1 s to 3 s, vehicle 2 from 1.5 s
    to 3.5 s; vehicle 1's car body 2 mm below its static position in the middle."""
    t = np.arange(N_T) * DT
    names = ("midspan_uz", "midspan_uy") if lateral else ("midspan_uz",)
    wave = np.sin(np.pi * np.clip(t - 1.0, 0.0, 2.5) / 2.5)
    disp = np.stack([-1.5e-3 * wave, 1e-4 * wave][:len(names)], axis=1)
    vehicle = np.zeros((N_T, n_vehicles, n_dof))
    if n_dof:
        k = CARBODY_Z if n_dof == 31 else 0
        vehicle[:, :, k] = Z_STATIC - 2e-3 * wave[:, None]
    on = np.zeros((N_T, n_vehicles, 4), dtype=bool)
    for v in range(n_vehicles):
        on[(t >= 1.0 + 0.5 * v) & (t <= 3.0 + 0.5 * v), v, :] = True
    x = np.zeros((N_T, n_vehicles, 4)) + (t * 50.0)[:, None, None]
    return SimulationResult(
        solver="condensed", time=t, modal_displacement=np.zeros((N_T, 2)),
        modal_velocity=np.zeros((N_T, 2)), modal_acceleration=np.zeros((N_T, 2)),
        bridge_point_names=names, bridge_displacement=disp,
        bridge_acceleration=np.zeros_like(disp), vehicle_displacement=vehicle,
        vehicle_acceleration=np.zeros_like(vehicle),
        carbody_acceleration=np.zeros((N_T, n_vehicles, 3, 2)),
        wheel_normal_force=np.full((N_T, n_vehicles, 4, 2), 7.1e4),
        wheelset_lateral_force=np.zeros((N_T, n_vehicles, 4)), contact_x=x, on_bridge=on,
        constraint_drift=np.zeros(N_T), static_wheel_load=np.full((n_vehicles, 4, 2), 7.1e4),
        scenario_text=text, versions={})


def legend_texts(fig):
    return [t.get_text() for legend in fig.legends for t in legend.get_texts()]


@pytest.mark.parametrize("name, label", [
    ("midspan_uz", "midspan vertical deflection, deck centre [mm]"),
    ("midspan_uy", "midspan lateral displacement, deck centre [mm]"),
    ("midspan_centre_uz", "midspan vertical deflection, deck centre [mm]"),  # older files
    ("midspan_left_rail_uz", "midspan vertical deflection, under the left rail [mm]"),
    ("span2_mid_uz", "vertical deflection, midspan of span 2 [mm]"),
    ("deck_3_uz", "vertical deflection, deck point 3 [mm]"),
    ("quarter_span_ry", "rotation about y, quarter span [mrad]"),
    ("whatever", "whatever"),
])
def test_point_label(name, label):
    assert point_label(name) == label
    assert point_label(name, unit=False) == label.rsplit(" [", 1)[0]


def test_point_scale():
    assert point_scale("midspan_uz") == 1e3 and point_scale("deck_1_rx") == 1e3
    assert point_scale("whatever") == 1.0


@pytest.mark.parametrize("text, expected", [
    (SCENARIO, "300 km/h, 2 x pioneer_m, irregularity german_low (seed 20161)"),
    ('[train]\nkind = "hslm"\nhslm = 4\n[run]\nspeed_kmh = 250\n',
     "250 km/h, HSLM-A4, no irregularity"),
    ('[train]\nkind = "sprung_mass"\n[run]\nspeed_kmh = 100.0\n'
     '[irregularity]\nramp_length = 1.0\n[wind]\nmean_speed = 20.0\n',
     "100 km/h, sprung mass, no irregularity, wind 20 m/s"),
    ('[train]\nkind = "axle_loads"\ntrain = "data/my_train.toml"\n'
     '[irregularity]\nspectrum = "csv"\nfile = "prof/profile.csv"\n',
     "axle loads my_train, irregularity from profile.csv"),
    ("", ""),
    ("not = [toml", ""),
])
def test_scenario_description(text, expected):
    assert scenario_description(text) == expected


def test_fig3_title_names_scenario_solver_speed_train_irregularity():
    result = hand_result()
    title = fig3_title(result, "paper_fig3_single (condensed)")
    assert title.splitlines() == ["paper_fig3_single", "solver condensed, 300 km/h, "
                                  "2 x pioneer_m, irregularity german_low (seed 20161)"]
    assert fig3_title(hand_result(text="")).splitlines() == ["VBI run", "solver condensed"]


def test_fig3_names_quantities_with_units_and_who_they_belong_to():
    fig = build_fig3(hand_result(), "paper_fig3_ten (condensed)")
    axes = fig.axes
    titles = [ax.get_title(loc="left") for ax in axes]
    assert len(axes) == 4
    assert titles[0] == ("(a) midspan vertical deflection, deck centre [mm], under all "
                         "vehicles (+ up)")
    assert titles[1].startswith("(b) vehicle 1: normal force on wheel 1") and "[kN]" in titles[1]
    assert titles[2] == "(c) vehicle 1: car-body vertical acceleration, centre [m/s²]"
    assert titles[3].startswith("(d) vehicle 1: car-body vertical displacement from its "
                                "static position") and titles[3].endswith("[mm]")
    assert "midspan_uz" not in " ".join(titles + [ax.get_ylabel() for ax in axes])
    assert [ax.get_ylabel() for ax in axes] == ["u_z [mm]", "P [kN]", "a_z [m/s²]",
                                                "z_c - z_c0 [mm]"]
    assert axes[-1].get_xlabel() == "time [s]"
    title = fig._suptitle.get_text()
    for part in ("paper_fig3_ten", "condensed", "300 km/h", "pioneer_m", "german_low",
                 "seed 20161"):
        assert part in title


def test_fig3_carbody_displacement_is_relative_to_static_in_mm():
    fig = build_fig3(hand_result())
    line = fig.axes[3].get_lines()[0]
    z = line.get_ydata()
    assert z[0] == 0.0
    assert z.min() == pytest.approx(-2.0, abs=1e-3)         # mm, not -0.318 m
    # a sprung mass: its only (first) DOF is the car body
    z = build_fig3(hand_result(n_dof=2)).axes[3].get_lines()[0].get_ydata()
    assert z[0] == 0.0 and z.min() == pytest.approx(-2.0, abs=1e-3)
    # moving forces: no car body, said so instead of a zero line
    ax = build_fig3(hand_result(n_dof=0)).axes[3]
    assert not ax.get_lines() and "no car body" in ax.texts[0].get_text()


def test_fig3_legend_names_the_shading_and_the_static_load():
    fig = build_fig3(hand_result())
    texts = legend_texts(fig)
    assert "vehicle 1 on the bridge" in texts
    assert "any of the 2 vehicles on the bridge (a)" in texts
    assert "static wheel load P0 = 71.0 kN (b)" in texts
    band = fig.axes[1].patches[0].get_x()                   # vehicle 1's band starts at 1 s
    assert band == pytest.approx(1.0)
    one = build_fig3(hand_result(n_vehicles=1))
    assert not any(t.startswith("any of") for t in legend_texts(one))
    assert "under the vehicle" in one.axes[0].get_title(loc="left")


def test_fig3_lateral_panels_and_png(tmp_path):
    fig = build_fig3(hand_result(), lateral=True)
    titles = [ax.get_title(loc="left") for ax in fig.axes]
    assert len(titles) == 6
    assert titles[4] == ("(e) midspan lateral displacement, deck centre [mm], under all "
                         "vehicles")
    assert titles[5] == "(f) vehicle 1: car-body lateral acceleration, centre [m/s²]"
    assert "any of the 2 vehicles on the bridge (a, e)" in legend_texts(fig)
    missing = build_fig3(hand_result(lateral=False), lateral=True)
    assert "no output point midspan_uy" in missing.axes[4].texts[0].get_text()
    path = fig3(hand_result(), tmp_path / "fig3.png", title="x", lateral=True)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


SPEEDS = np.arange(100.0, 351.0, 25.0)


def sweep(**kwargs):
    uz = 2.0e-3 * (1 + 0.008 * np.exp(-((SPEEDS - 275) / 20) ** 2))   # a 0.8 % bump
    az = 0.3 + 0.1 * np.exp(-((SPEEDS - 225) / 30) ** 2)
    ok = np.ones(SPEEDS.size, bool)
    ok[3] = False
    return build_speed_sweep_figure(SPEEDS, uz, az, ok, bridge_speeds_kmh=(184, 270),
                                    vehicle_speeds_kmh=(227,), **kwargs)


def test_fig5_y_axes_start_at_zero_and_state_the_range():
    fig = sweep(title="sweep")
    for ax in fig.axes:
        lo, hi = ax.get_ylim()
        values = ax.get_lines()[0].get_ydata()
        assert lo == 0.0 and hi >= values.max()
    assert fig.axes[0].get_ylabel() == "max |u_z| [mm]"
    assert "all vehicles" in fig.axes[0].get_title(loc="left")
    assert "vehicle 1" in fig.axes[1].get_title(loc="left")
    note = fig.axes[0].texts[0].get_text()
    assert "2.000 ... 2.016 mm" in note and "0.79 % of the largest" in note


def test_fig5_png_and_all_nan_panel(tmp_path):
    nan = np.full(3, np.nan)
    fig = build_speed_sweep_figure([100.0, 200.0, 300.0], nan, nan, [False] * 3)
    assert all(ax.get_ylim()[0] == 0.0 for ax in fig.axes)
    path = speed_sweep_figure(tmp_path / "fig5.png", SPEEDS, np.full(SPEEDS.size, 2e-3),
                              np.full(SPEEDS.size, 0.3), np.ones(SPEEDS.size, bool))
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
