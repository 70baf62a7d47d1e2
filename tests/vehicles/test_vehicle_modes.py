"""Vehicle eigen-analysis with wheelsets held on rigid rails, and ``vbi vehicle NAME``."""
from __future__ import annotations

import numpy as np
import pytest

from vbi_exudyn import cli
from vbi_exudyn.errors import InputError
from vbi_exudyn.vehicles import dof_index, linear_matrices, load_vehicle_parameters
from vbi_exudyn.vehicles.modes import format_vehicle_modes, held_dof_indices, vehicle_modes

CARBODY_LABELS = ["car-body bounce", "car-body pitch", "car-body yaw", "car-body lower sway",
                  "car-body upper sway"]


def test_pioneer_m_bounce_is_the_papers_0_90_Hz():
    mode = vehicle_modes(load_vehicle_parameters("pioneer_m")).find("car-body bounce")
    assert mode.frequency_hz == pytest.approx(0.90, rel=0.02)


def test_bounce_matches_the_closed_form_two_mass_model():
    """Half car body on 2 secondary springs, over one bogie on 4 primary springs: the
    lower root of det(K - ω² M) = 0 of that 2-DOF chain (bounce is decoupled by symmetry)."""
    p = load_vehicle_parameters("pioneer_m")
    m1, m2 = p.m_carbody / 2, p.m_bogie
    k1, k2 = 2 * p.k_secondary_z, 4 * p.k_primary_z
    a, b, c = m1 * m2, -(k1 * m2 + (k1 + k2) * m1), k1 * k2
    omega2 = (-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)
    expected = np.sqrt(omega2) / (2 * np.pi)
    mode = vehicle_modes(p).find("car-body bounce")
    assert mode.frequency_hz == pytest.approx(expected, rel=1e-10)
    assert expected == pytest.approx(0.8935, abs=5e-4)


@pytest.mark.parametrize("name", ["pioneer_m", "pioneer_r"])
def test_modes_are_mass_orthonormal_and_satisfy_the_eigen_equation(name):
    p = load_vehicle_parameters(name)
    result = vehicle_modes(p)
    mats = linear_matrices(p)
    assert len(result.modes) == 31 - 12
    shapes = np.column_stack([m.shape for m in result.modes])
    held = list(held_dof_indices())
    assert np.all(shapes[held] == 0.0)
    np.testing.assert_allclose(shapes.T @ mats.M @ shapes, np.eye(19), atol=1e-10)
    free = [i for i in range(31) if i not in held]
    omega2 = (2 * np.pi * result.frequencies_hz) ** 2
    residual = (mats.K @ shapes - mats.M @ shapes * omega2)[free]
    assert np.abs(residual).max() <= 1e-8 * np.abs(mats.K).max()
    assert np.all(np.diff(result.frequencies_hz) >= 0.0)
    assert result.frequencies_hz.min() > 0.1


def test_wheelset_yaw_is_free_and_held_dofs_are_y_z_roll():
    held = set(held_dof_indices())
    for i in range(1, 5):
        assert dof_index("wheelset", i, "yaw") not in held
        for dof in ("y", "z", "roll"):
            assert dof_index("wheelset", i, dof) in held


@pytest.mark.parametrize("name", ["pioneer_m", "pioneer_r"])
@pytest.mark.parametrize("label", CARBODY_LABELS)
def test_car_body_modes_are_found(name, label):
    mode = vehicle_modes(load_vehicle_parameters(name)).find(label)
    assert 0.2 < mode.frequency_hz < 3.0


@pytest.mark.parametrize("name", ["pioneer_m", "pioneer_r"])
def test_sway_roll_centres(name):
    """Lower sway rolls about a centre above the car-body CG, upper sway below it."""
    p = load_vehicle_parameters(name)
    result = vehicle_modes(p)
    for label, above in (("car-body lower sway", True), ("car-body upper sway", False)):
        mode = result.find(label)
        y = mode.shape[dof_index("carbody", None, "y")]
        phi = mode.shape[dof_index("carbody", None, "roll")]
        centre = p.carbody_cg_height + y / phi
        assert bool(centre > p.carbody_cg_height) is above
        assert f"{centre:.2f} m above rail" in mode.detail


def test_bogie_and_wheelset_modes_are_labelled():
    labels = {m.label for m in vehicle_modes(load_vehicle_parameters("pioneer_m")).modes}
    for label in ("bogie bounce", "bogie pitch", "bogie roll", "bogie lateral", "bogie yaw",
                  "wheelset yaw"):
        assert label in labels
    details = {(m.label, m.detail) for m in vehicle_modes(
        load_vehicle_parameters("pioneer_m")).modes}
    assert ("bogie bounce", "in phase") in details and ("bogie bounce", "anti-phase") in details


def test_unknown_mode_label_is_an_input_error():
    with pytest.raises(InputError, match="no mode"):
        vehicle_modes(load_vehicle_parameters("pioneer_m")).find("car-body hop")


# ----------------------------------------------------------------------------- CLI

def test_cli_vehicle_pioneer_m_prints_the_table(capsys):
    assert cli.main(["vehicle", "pioneer_m"]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert "pioneer_m" in lines[0]
    assert "71.12" in out
    assert "wheelset yaw free" in out
    mode_lines = [line for line in lines if line.strip()[:1].isdigit()]
    assert len(mode_lines) == 19
    bounce = [line for line in mode_lines if "car-body bounce" in line]
    assert len(bounce) == 1 and float(bounce[0].split()[1]) == pytest.approx(0.90, rel=0.02)
    for label in CARBODY_LABELS:
        assert label in out


def test_cli_vehicle_unknown_name_returns_2_with_one_line(capsys):
    assert cli.main(["vehicle", "no_such_train"]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert len(err.splitlines()) == 1
    assert "no_such_train" in err and "pioneer_m" in err and "sprung_mass_1dof" in err
    assert captured.out == ""


def test_format_vehicle_modes_unknown_name_raises_input_error_listing_names():
    with pytest.raises(InputError) as info:
        format_vehicle_modes("tgv")
    assert "available" in str(info.value) and "pioneer_r" in str(info.value)


@pytest.mark.parametrize("name, frequency", [("sprung_mass_1dof", "2.651"),
                                             ("sprung_unsprung_2dof", "0.895")])
def test_cli_vehicle_sprung_mass(name, frequency, capsys):
    assert cli.main(["vehicle", name]) == 0
    out = capsys.readouterr().out
    assert "sprung-mass bounce" in out and frequency in out
