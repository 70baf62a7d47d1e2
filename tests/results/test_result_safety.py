"""SimulationResult HDF5 round trip, contact events, figures and the comparison table on
hand-made histories (the code checks: test_checks.py)."""
import numpy as np
import pytest

from vbi_exudyn.results.checks import check_table, find_row
from vbi_exudyn.results.file import read_result, write_result
from vbi_exudyn.results.result import SimulationResult
from vbi_exudyn.results.safety import contact_events, safety_summary

N_T, N_V, N_A = 5, 2, 4
P0 = 71.12e3


def synthetic_result(**changes):
    rng = np.random.default_rng(3)
    P = np.full((N_T, N_V, N_A, 2), P0)
    Q = np.zeros((N_T, N_V, N_A))
    fields = dict(
        solver="test", time=np.linspace(0, 0.4, N_T),
        modal_displacement=rng.normal(size=(N_T, 3)), modal_velocity=rng.normal(size=(N_T, 3)),
        modal_acceleration=rng.normal(size=(N_T, 3)),
        bridge_point_names=("midspan_uz", "midspan_uy"),
        bridge_displacement=rng.normal(size=(N_T, 2)) * 1e-3,
        bridge_acceleration=rng.normal(size=(N_T, 2)),
        vehicle_displacement=rng.normal(size=(N_T, N_V, 31)),
        vehicle_acceleration=rng.normal(size=(N_T, N_V, 31)),
        carbody_acceleration=rng.normal(size=(N_T, N_V, 3, 2)) * 0.1,
        wheel_normal_force=P, wheelset_lateral_force=Q,
        contact_x=rng.normal(size=(N_T, N_V, N_A)),
        on_bridge=np.ones((N_T, N_V, N_A), dtype=bool),
        constraint_drift=np.zeros(N_T), static_wheel_load=np.full((N_V, N_A, 2), P0),
        bridge_span=25.0, mode_frequency_hz=np.array([4.8, 9.1, 19.1]),
        mode_damping_ratio=np.array([0.05, 0.05, 0.083]),
        mode_class=("vertical", "lateral", "vertical"),
        scenario_text="[train]\nvehicles = 2\n", seed=7)
    fields.update(changes)
    return SimulationResult(**fields)


def test_hdf5_round_trip_keeps_every_array_and_metadata(tmp_path):
    result = synthetic_result()
    path = write_result(tmp_path / "out" / "results.h5", result)
    back = read_result(path)
    for name in ("time", "modal_displacement", "modal_velocity", "modal_acceleration",
                 "bridge_displacement", "bridge_acceleration", "vehicle_displacement",
                 "vehicle_acceleration", "carbody_acceleration", "wheel_normal_force",
                 "wheelset_lateral_force", "contact_x", "on_bridge", "constraint_drift",
                 "static_wheel_load", "mode_frequency_hz", "mode_damping_ratio"):
        assert np.array_equal(getattr(back, name), getattr(result, name)), name
    assert back.bridge_span == 25.0 and back.mode_class == result.mode_class
    assert back.scenario_text == result.scenario_text
    assert back.seed == 7 and back.solver == "test"
    assert back.bridge_point_names == result.bridge_point_names
    assert back.versions == result.versions and "numpy" in back.versions
    assert [p.name for p in tmp_path.joinpath("out").iterdir()] == ["results.h5"]


def test_result_rejects_wrong_time_axis():
    with pytest.raises(ValueError, match="constraint_drift"):
        synthetic_result(constraint_drift=np.zeros(N_T + 1))


def test_a_file_without_the_bridge_fields_still_reads(tmp_path):
    """Files written before bridge_span and the modal basis were stored read with the
    defaults, and the checks that need them say they cannot run (never 'ok')."""
    import h5py

    path = write_result(tmp_path / "results.h5", synthetic_result())
    with h5py.File(path, "a") as h5:
        for name in ("mode_frequency_hz", "mode_damping_ratio"):
            del h5[name]
        for name in ("bridge_span", "mode_class"):
            del h5.attrs[name]
    back = read_result(path)
    assert np.isnan(back.bridge_span) and back.mode_class == ()
    assert back.mode_frequency_hz.shape == (0,) == back.mode_damping_ratio.shape
    rows = check_table(back)
    deflection = find_row(rows, "deflection_midspan_uz")
    assert deflection.passed is None and "cannot run" in deflection.note
    assert find_row(rows, "modal_basis_range").warning


def test_modal_fields_are_not_time_histories():
    """mode_frequency_hz / mode_damping_ratio have one value per mode, not per step."""
    synthetic_result(mode_frequency_hz=np.arange(1.0, 8.0), mode_damping_ratio=np.zeros(7),
                     mode_class=("vertical",) * 7)
    with pytest.raises(ValueError, match="one value per mode"):
        synthetic_result(mode_damping_ratio=np.zeros(2))


def test_contact_events_report_time_vehicle_and_wheel():
    P = np.full((N_T, N_V, N_A, 2), P0)
    P[3, 0, 1, 1] = -10.0             # vehicle 1, wheelset 2, right wheel lifts at t = 0.3
    Q = np.zeros((N_T, N_V, N_A))
    Q[1, 1, 0] = 0.5 * 2 * P0         # vehicle 2, wheelset 1 slides at t = 0.1 (mu = 0.3)
    result = synthetic_result(wheel_normal_force=P, wheelset_lateral_force=Q)
    events = contact_events(result, mu=0.3)
    assert [(e.kind, round(e.time, 12), e.vehicle, e.wheelset, e.wheel) for e in events] == [
        ("sliding", 0.1, 2, 1, "both"), ("unloading", 0.3, 1, 2, "right")]
    assert "vehicle 1 wheelset 2 right wheel unloads" in events[1].describe()
    summary = safety_summary(result)
    assert summary["contact_events"]["unloading_steps"] == 1
    assert summary["contact_events"]["sliding_steps"] == 1


def test_fig3_and_overlay_are_written(tmp_path):
    from vbi_exudyn.viz.plots import fig3, overlay

    result = synthetic_result()
    assert fig3(result, tmp_path / "fig3.png").stat().st_size > 10_000
    assert overlay([result, result], tmp_path / "o.png", ["a", "b"]).stat().st_size > 10_000


def test_comparison_table():
    """Two hand-built results with known differences: the rows give the peaks, their
    relative difference and the NRMSE (rms difference / range of the reference)."""
    from vbi_exudyn.errors import InputError
    from vbi_exudyn.results.compare import compare_results, format_comparison, nrmse

    w_ref = np.array([0.0, -1.0, -2.0, -1.0, 0.0]) * 1e-3           # range 2 mm, peak 2 mm
    P_ref = np.full((N_T, N_V, N_A, 2), P0)
    P_ref[:, 0, 0, 0] = P0 + np.array([0.0, 2e3, -2e3, 2e3, 0.0])    # range 4 kN
    acc_ref = np.zeros((N_T, N_V, 3, 2))
    acc_ref[:, 0, 0, 1] = [0.0, 0.5, -0.5, 0.25, 0.0]               # range 1 m/s², peak 0.5
    bd_ref = np.column_stack([w_ref, np.zeros(N_T)])
    reference = synthetic_result(bridge_displacement=bd_ref, wheel_normal_force=P_ref,
                                 carbody_acceleration=acc_ref)
    # result: midspan 0.1 mm lower everywhere, wheel 1 +1 kN at one step, car body x 1.2
    bd = bd_ref.copy()
    bd[:, 0] -= 1e-4
    P = P_ref.copy()
    P[1, 0, 0, 0] += 1e3
    result = synthetic_result(bridge_displacement=bd, wheel_normal_force=P,
                              carbody_acceleration=1.2 * acc_ref)
    rows = {r["quantity"]: r for r in compare_results(result, reference)}
    mid = rows["midspan_uz [m]"]
    assert mid["peak"] == pytest.approx(2.1e-3) and mid["peak_reference"] == pytest.approx(2e-3)
    assert mid["peak_difference"] == pytest.approx(0.05)
    assert mid["nrmse"] == pytest.approx(1e-4 / 2e-3)                 # constant offset
    wheel = rows["wheel 1 normal force [N]"]
    assert wheel["peak_difference"] == pytest.approx(1e3 / (P0 + 2e3))
    assert wheel["nrmse"] == pytest.approx(np.sqrt(1e6 / N_T) / 4e3)   # one step differs
    body = rows["car-body vertical acceleration [m/s2]"]
    assert body["peak_difference"] == pytest.approx(0.2)
    assert body["nrmse"] == pytest.approx(0.2 * np.sqrt(np.mean(acc_ref[:, 0, 0, 1] ** 2)))
    table = format_comparison(list(rows.values()), names=("a", "b"))
    assert "midspan_uz" in table and "5.000%" in table and "peak a" in table
    with pytest.raises(InputError, match="time axes"):
        compare_results(result, synthetic_result(time=np.linspace(0, 0.8, N_T)))
    ref = np.array([0.0, 1.0, 0.0, -1.0])
    assert nrmse(ref + 0.1, ref) == pytest.approx(0.1 / 2.0)
