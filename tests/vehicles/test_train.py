"""Trains: the paper's trains and the EN 1991-2 HSLM-A load models."""
from __future__ import annotations

import numpy as np
import pytest

from vbi_exudyn.errors import InputError
from vbi_exudyn.vehicles import load_vehicle_parameters
from vbi_exudyn.vehicles.trains import AxleLoads, Train, hslm_a, paper_train

# EN 1991-2 Table E.1 (typed in from the standard's table, as quoted in the project's
# reference/data-sources.md): N intermediate coaches, coach length D [m], bogie axle spacing
# d [m], axle load P [kN]. Expected axle count 2 N + 14 and first-to-last-axle length
# (N + 2) D + 37.525 m (Figure E.2: power car 3 + 11 + 3 m, 3.525 m to the end coach,
# articulated bogie centres D apart), worked out by hand here.
HSLM_EXPECTED = {
    #   N   D     d    P     axles  length [m]
    1: (18, 18.0, 2.0, 170.0, 50, 397.525),
    2: (17, 19.0, 3.5, 200.0, 48, 398.525),
    3: (16, 20.0, 2.0, 180.0, 46, 397.525),
    4: (15, 21.0, 3.0, 190.0, 44, 394.525),
    5: (14, 22.0, 2.0, 170.0, 42, 389.525),
    6: (13, 23.0, 2.0, 180.0, 40, 382.525),
    7: (13, 24.0, 2.0, 190.0, 40, 397.525),
    8: (12, 25.0, 2.5, 190.0, 38, 387.525),
    9: (11, 26.0, 2.0, 210.0, 36, 375.525),
    10: (11, 27.0, 2.0, 210.0, 36, 388.525),
}

# Axle positions [m] of HSLM-A1 and HSLM-A2 from the CALDINTAV tables (UPM; files a01.def,
# a02.def of github.com/SoftwareImpacts/SIMPAC-2024-175): first ten and last six axles.
CALDINTAV_HEAD_TAIL = {
    1: ([0.0, 3.0, 14.0, 17.0, 20.525, 22.525, 35.7625, 37.7625, 53.7625, 55.7625],
        [375.0, 377.0, 380.525, 383.525, 394.525, 397.525]),
    2: ([0.0, 3.0, 14.0, 17.0, 20.525, 24.025, 36.0125, 39.5125, 55.0125, 58.5125],
        [374.5, 378.0, 381.525, 384.525, 395.525, 398.525]),
}


@pytest.mark.parametrize("k", list(HSLM_EXPECTED))
def test_hslm_a_counts_lengths_and_loads(k):
    n, D, d, P_kN, n_axles, length = HSLM_EXPECTED[k]
    train = hslm_a(k)
    assert train.name == f"HSLM-A{k}"
    assert (train.n_intermediate_coaches, train.coach_length, train.bogie_axle_spacing) == (n, D, d)
    assert train.n_axles == n_axles
    assert train.length == pytest.approx(length, abs=1e-9)
    np.testing.assert_array_equal(train.loads, P_kN * 1e3)
    assert train.axle_load == P_kN * 1e3
    assert train.total_load == pytest.approx(n_axles * P_kN * 1e3)


@pytest.mark.parametrize("k", list(HSLM_EXPECTED))
def test_hslm_a_layout(k):
    n, D, d, _, _, _ = HSLM_EXPECTED[k]
    x = hslm_a(k).positions
    spacings = np.diff(x)
    # power cars: 3, 11, 3 m; then 3.525 m to the end coach; end-coach front bogie d
    np.testing.assert_allclose(spacings[:5], [3.0, 11.0, 3.0, 3.525, d], atol=1e-12)
    np.testing.assert_allclose(spacings[-5:], [d, 3.525, 3.0, 11.0, 3.0], atol=1e-12)
    # articulated bogies: N + 1 bogies of axle spacing d, centres D apart
    articulated = x[6:-6].reshape(-1, 2)
    assert articulated.shape[0] == n + 1
    np.testing.assert_allclose(articulated[:, 1] - articulated[:, 0], d, atol=1e-12)
    np.testing.assert_allclose(np.diff(articulated.mean(axis=1)), D, atol=1e-9)
    # first articulated bogie centre D + 3.525/2 behind the power car's last axle
    assert articulated[0].mean() - x[3] == pytest.approx(D + 1.7625, abs=1e-12)
    # the train is symmetric
    np.testing.assert_allclose(x[-1] - x[::-1], x, atol=1e-9)


@pytest.mark.parametrize("k", list(CALDINTAV_HEAD_TAIL))
def test_hslm_a_matches_the_caldintav_tables(k):
    head, tail = CALDINTAV_HEAD_TAIL[k]
    x = hslm_a(k).positions
    np.testing.assert_allclose(x[:10], head, atol=1e-9)
    np.testing.assert_allclose(x[-6:], tail, atol=1e-9)


@pytest.mark.parametrize("k", [0, 11, 2.0, "A1", True])
def test_hslm_a_rejects_bad_numbers(k):
    with pytest.raises(InputError, match="k:"):
        hslm_a(k)


@pytest.mark.parametrize("n_vehicles", [1, 10])
def test_paper_train(n_vehicles):
    train = paper_train(n_vehicles)
    assert train.n_vehicles == n_vehicles
    assert all(v.name == "pioneer_m" for v in train.vehicles)
    np.testing.assert_allclose(np.diff(train.vehicle_front_offsets), 25.0, atol=1e-12)
    offsets = train.axle_offsets
    assert offsets.shape == (n_vehicles, 4)
    # 24.775 m vehicle, bogie centres 18 m, wheelbase 2.5 m: first axle 2.1375 m behind
    np.testing.assert_allclose(offsets[0], [2.1375, 4.6375, 20.1375, 22.6375], atol=1e-12)
    expected = np.broadcast_to(25.0 * np.arange(n_vehicles)[:, None], offsets.shape)
    np.testing.assert_allclose(offsets - offsets[:1], expected, atol=1e-9)
    assert train.length == pytest.approx(25.0 * (n_vehicles - 1) + 24.775, abs=1e-9)
    loads = train.axle_loads()
    assert loads.n_axles == 4 * n_vehicles
    np.testing.assert_allclose(loads.loads, 2 * 71.12e3, rtol=1e-3)
    assert loads.positions[0] == 0.0


def test_train_axle_x_moves_with_the_front():
    train = paper_train(2)
    np.testing.assert_allclose(train.axle_x(100.0), 100.0 - train.axle_offsets, atol=0)


def test_mixed_train_with_trailer():
    m, r = load_vehicle_parameters("pioneer_m"), load_vehicle_parameters("pioneer_r")
    train = Train(vehicles=(m, r, m), coupling_gaps=(0.5, 0.5), name="MRM")
    np.testing.assert_allclose(train.vehicle_front_offsets, [0.0, 25.275, 50.55], atol=1e-12)
    loads = train.static_axle_loads()
    assert loads.shape == (3, 4)
    assert loads[1].sum() == pytest.approx(r.total_mass * 9.81, rel=1e-12)


@pytest.mark.parametrize("kwargs, key", [
    (dict(vehicles=()), "vehicles"),
    (dict(vehicles=("pioneer_m",)), "vehicles[0]"),
    (dict(vehicles=(None, None), coupling_gaps=(0.2,)), "vehicles[0]"),
    (dict(coupling_gaps=(0.2, 0.3)), "coupling_gaps"),
    (dict(coupling_gaps=(-0.2,)), "coupling_gaps[0]"),
])
def test_train_validation(kwargs, key):
    m = load_vehicle_parameters("pioneer_m")
    arguments = dict(vehicles=(m, m), coupling_gaps=(0.2,))
    arguments.update(kwargs)
    with pytest.raises(InputError) as info:
        Train(**arguments)
    assert str(info.value).startswith(key)


@pytest.mark.parametrize("n", [0, -3, 2.5, True])
def test_paper_train_rejects_bad_counts(n):
    with pytest.raises(InputError, match="n_vehicles"):
        paper_train(n)


@pytest.mark.parametrize("positions, loads, key", [
    ([1.0, 2.0], [1.0, 1.0], "positions"),
    ([0.0, 2.0, 1.0], [1.0, 1.0, 1.0], "positions"),
    ([0.0, 2.0], [1.0], "loads"),
    ([0.0, 2.0], [1.0, -1.0], "loads"),
    ([], [], "positions"),
])
def test_axle_loads_validation(positions, loads, key):
    with pytest.raises(InputError, match=f"^{key}"):
        AxleLoads(name="x", positions=positions, loads=loads)
