"""Vehicles: parameters, data files, spring list, linear matrices, static equilibrium."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from vbi_exudyn import cli
from vbi_exudyn.errors import InputError
from vbi_exudyn.vehicles import (
    BODY_KEYS,
    CONTACT_LABELS,
    DOF_LABELS,
    GRAVITY,
    N_DOF_VEHICLE,
    SprungMassParameters,
    VehicleParameters,
    body_mass_properties,
    body_reference_positions,
    contact_index,
    contact_matrix,
    dof_index,
    gravity_load,
    library_vehicle_names,
    library_vehicle_path,
    linear_matrices,
    load_sprung_mass,
    load_vehicle,
    load_vehicle_parameters,
    spring_dampers,
    static_equilibrium,
)
from vbi_exudyn.vehicles.models import SprungMass

VEHICLES_31DOF = ["pioneer_m", "pioneer_r"]


def scrambled_vehicle() -> VehicleParameters:
    """A vehicle with all-different values (and a negative offset) to catch index slips."""
    base = load_vehicle_parameters("pioneer_m")
    changes = {}
    for i, f in enumerate(dataclasses.fields(VehicleParameters)):
        if f.name.startswith(("m_", "I_", "k_", "c_")):
            changes[f.name] = getattr(base, f.name) * (1.0 + 0.037 * (i + 1)) + 10.0 * i
    changes.update(half_bogie_distance=8.7, half_wheelbase=1.35,
                   primary_lateral_half_spacing=1.07, secondary_lateral_half_spacing=1.21,
                   carbody_cg_above_secondary=0.93, secondary_above_bogie_cg=-0.12,
                   bogie_cg_above_axle=0.21, half_contact_spacing=0.751, wheel_radius=0.46,
                   length=23.9, name="scrambled")
    return dataclasses.replace(base, **changes)


def vehicle_by_name(name: str) -> VehicleParameters:
    return scrambled_vehicle() if name == "scrambled" else load_vehicle_parameters(name)


# ----------------------------------------------------------------------------- library

def test_library_lists_the_required_vehicles():
    names = library_vehicle_names()
    for name in ("pioneer_m", "pioneer_r", "sprung_mass_1dof", "sprung_unsprung_2dof"):
        assert name in names


@pytest.mark.parametrize("name", VEHICLES_31DOF)
def test_31dof_library_vehicle_loads(name):
    vehicle = load_vehicle(name)
    assert isinstance(vehicle, VehicleParameters)
    assert vehicle.name == name
    assert vehicle.half_contact_spacing == pytest.approx(0.7465, abs=1e-12)


def test_pioneer_m_values_from_antolin_2013():
    p = load_vehicle_parameters("pioneer_m")
    assert (p.m_carbody, p.m_bogie, p.m_wheelset) == (42400.0, 3400.0, 2200.0)
    assert (p.I_carbody_pitch, p.I_bogie_pitch) == (1.0644e6, 7200.0)
    assert (p.k_primary_z, p.c_primary_z, p.k_secondary_z, p.c_secondary_z) == \
        (1.04e6, 30e3, 0.40e6, 33e3)
    assert 2 * p.half_bogie_distance == 18.0 and 2 * p.half_wheelbase == 2.5


@pytest.mark.parametrize("name, mass, stiffness, damping, unsprung", [
    ("sprung_mass_1dof", 5750.0, 1595e3, 0.0, 0.0),
    ("sprung_unsprung_2dof", 10600.0, 335483.87, 33e3, 3900.0),
])
def test_sprung_mass_library_vehicles(name, mass, stiffness, damping, unsprung):
    vehicle = load_sprung_mass(name)
    assert isinstance(vehicle, SprungMassParameters)
    assert (vehicle.sprung_mass, vehicle.stiffness, vehicle.damping, vehicle.unsprung_mass) \
        == (mass, stiffness, damping, unsprung)
    assert vehicle.n_dof == (1 if unsprung == 0.0 else 2)
    assert vehicle.static_contact_force() == pytest.approx((mass + unsprung) * 9.81, rel=1e-14)
    f_expected = np.sqrt(stiffness / mass) / (2 * np.pi)
    assert vehicle.bounce_frequency_hz == pytest.approx(f_expected, rel=1e-14)
    mats = SprungMass(vehicle).matrices()
    assert np.allclose(mats.K, stiffness * np.array([[1, -1], [-1, 1]]), rtol=1e-14, atol=0)
    assert np.allclose(mats.M, np.diag([mass, unsprung]), rtol=1e-14, atol=0)


def test_two_dof_vehicle_is_one_axle_of_pioneer_m():
    """Its static axle load is two Pioneer M wheel loads; its frequency ~ the bounce mode."""
    two = load_sprung_mass("sprung_unsprung_2dof")
    assert two.static_contact_force() == pytest.approx(2 * 71122.5, rel=1e-12)
    assert two.bounce_frequency_hz == pytest.approx(0.895, abs=0.001)


def test_unknown_library_name_lists_available():
    with pytest.raises(InputError) as info:
        library_vehicle_path("pioneer_x")
    message = str(info.value)
    assert "pioneer_x" in message and "pioneer_m" in message and "\n" not in message


def test_wrong_model_kind_is_reported():
    with pytest.raises(InputError, match="sprung_mass_1dof.toml: model"):
        load_vehicle_parameters("sprung_mass_1dof")
    with pytest.raises(InputError, match="pioneer_m.toml: model"):
        load_sprung_mass("pioneer_m")


# ----------------------------------------------------------------------------- bad files

def _edit_pioneer(tmp_path: Path, edit) -> Path:
    text = library_vehicle_path("pioneer_m").read_text(encoding="utf-8")
    path = tmp_path / "bad_vehicle.toml"
    path.write_text(edit(text), encoding="utf-8")
    return path


def _replace_line(key: str, new_line: str | None):
    def edit(text: str) -> str:
        lines = []
        for line in text.splitlines():
            if line.split("=")[0].strip() == key:
                if new_line is not None:
                    lines.append(new_line)
            else:
                lines.append(line)
        return "\n".join(lines) + "\n"
    return edit


BAD_FILES = {
    "unknown key": (lambda t: t + "k_primary_w = 1.0e6\n", "k_primary_w", "unknown key"),
    "negative mass": (_replace_line("m_carbody", "m_carbody = -42400.0"), "m_carbody", "> 0"),
    "zero mass": (_replace_line("m_wheelset", "m_wheelset = 0"), "m_wheelset", "> 0"),
    "missing field": (_replace_line("I_bogie_yaw", None), "I_bogie_yaw", "missing"),
    "zero stiffness": (_replace_line("k_secondary_z", "k_secondary_z = 0.0"),
                       "k_secondary_z", "> 0"),
    "negative inertia": (_replace_line("I_carbody_roll", "I_carbody_roll = -1.0"),
                         "I_carbody_roll", "> 0"),
    "negative damping": (_replace_line("c_primary_z", "c_primary_z = -5.0"),
                         "c_primary_z", ">= 0"),
    "not a number": (_replace_line("m_bogie", 'm_bogie = "heavy"'), "m_bogie", "number"),
    "bad model": (_replace_line("model", 'model = "tram"'), "model", "rail_vehicle_31dof"),
    "missing model": (_replace_line("model", None), "model", "missing"),
    "overlapping bogies": (_replace_line("half_bogie_distance", "half_bogie_distance = 1.0"),
                           "half_bogie_distance", "half_wheelbase"),
    "invalid toml": (lambda t: t + "this is = = not toml\n", "invalid TOML", ""),
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bad_vehicle_file_gives_one_line_error_naming_file_and_key(tmp_path, case):
    edit, key, what = BAD_FILES[case]
    path = _edit_pioneer(tmp_path, edit)
    with pytest.raises(InputError) as info:
        load_vehicle(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: {key}"), message
    assert what in message


def test_bad_vehicle_file_through_cli(tmp_path, capsys):
    path = _edit_pioneer(tmp_path, _replace_line("m_carbody", "m_carbody = -1.0"))
    assert cli.main(["vehicle", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "m_carbody" in err and str(path) in err


def test_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        load_vehicle(tmp_path / "nothing.toml")


@pytest.mark.parametrize("field_name, value, what", [
    ("m_carbody", -1.0, "> 0"),
    ("k_primary_x", 0.0, "> 0"),
    ("c_secondary_y", -1.0, ">= 0"),
    ("length", 12.0, "outer axle spacing"),
    ("wheel_radius", float("nan"), "finite"),
])
def test_direct_construction_is_validated(field_name, value, what):
    base = load_vehicle_parameters("pioneer_m")
    with pytest.raises(InputError) as info:
        dataclasses.replace(base, **{field_name: value})
    assert field_name in str(info.value) and what in str(info.value)


def test_sprung_mass_construction_is_validated():
    with pytest.raises(InputError, match="sprung_mass"):
        SprungMassParameters(name="x", sprung_mass=-1.0, stiffness=1.0, damping=0.0)


# ----------------------------------------------------------------------------- DOF helpers

def test_dof_numbering_follows_design_order():
    assert len(DOF_LABELS) == N_DOF_VEHICLE == len(set(DOF_LABELS))
    assert DOF_LABELS[:5] == ("carbody.y", "carbody.z", "carbody.roll", "carbody.pitch",
                              "carbody.yaw")
    assert dof_index("bogie", 1, "z") == 6
    assert dof_index("bogie", 2, "yaw") == 14
    assert dof_index("wheelset", 1, "y") == 15
    assert dof_index("wheelset", 4, "yaw") == 30
    assert dof_index("carbody", None, "psi") == dof_index("carbody", None, "yaw")
    for label_index, label in enumerate(DOF_LABELS):
        body, dof = label.split(".")
        kind = body.rstrip("1234")
        number = None if kind == "carbody" else int(body[len(kind):])
        assert dof_index(kind, number, dof) == label_index


@pytest.mark.parametrize("args", [("wheelset", 1, "pitch"), ("bogie", 3, "z"),
                                  ("tender", 1, "z"), ("carbody", 2, "z")])
def test_dof_index_rejects_bad_requests(args):
    with pytest.raises(InputError):
        dof_index(*args)


def test_contact_labels_and_indices():
    assert len(CONTACT_LABELS) == 12
    assert CONTACT_LABELS[contact_index(3, "right")] == "wheelset3.normal_right"
    assert CONTACT_LABELS[contact_index(2, "lateral")] == "wheelset2.lateral"


# ----------------------------------------------------------------------------- spring list

@pytest.mark.parametrize("name", VEHICLES_31DOF + ["scrambled"])
def test_spring_points_coincide_in_reference_configuration(name):
    vehicle = vehicle_by_name(name)
    positions = body_reference_positions(vehicle)
    springs = spring_dampers(vehicle)
    assert len(springs) == 36 and len({s.name for s in springs}) == 36
    for s in springs:
        p_a = positions[s.body_a] + np.array(s.point_a)
        p_b = positions[s.body_b] + np.array(s.point_b)
        np.testing.assert_allclose(p_a, p_b, rtol=0, atol=1e-14, err_msg=s.name)
        level = "primary" if s.body_a.startswith("wheelset") else "secondary"
        assert s.level == level
        assert s.stiffness == getattr(vehicle, f"k_{level}_{s.axis}")
        assert s.damping == getattr(vehicle, f"c_{level}_{s.axis}")


def test_body_reference_positions_of_pioneer_m():
    p = load_vehicle_parameters("pioneer_m")
    positions = body_reference_positions(p)
    assert list(positions) == list(BODY_KEYS)
    np.testing.assert_allclose(positions["wheelset1"], [10.25, 0, 0.43], atol=1e-14)
    np.testing.assert_allclose(positions["wheelset4"], [-10.25, 0, 0.43], atol=1e-14)
    np.testing.assert_allclose(positions["bogie2"], [-9.0, 0, 0.57], atol=1e-14)
    np.testing.assert_allclose(positions["carbody"], [0, 0, 0.43 + 0.14 + 0.3 + 0.8], atol=1e-14)


# ----------------------------------------------------------------------------- matrices

@pytest.mark.parametrize("name", VEHICLES_31DOF + ["scrambled"])
def test_matrix_definiteness_and_symmetry(name):
    mats = linear_matrices(vehicle_by_name(name))
    for label, A in (("M", mats.M), ("C", mats.C), ("K", mats.K)):
        assert A.shape == (31, 31)
        assert np.array_equal(A, A.T), label
    assert np.linalg.eigvalsh(mats.M).min() > 0.0
    for label, A in (("C", mats.C), ("K", mats.K)):
        eigenvalues = np.linalg.eigvalsh(A)
        assert eigenvalues.min() >= -1e-9 * eigenvalues.max(), label


def test_stiffness_has_only_the_rigid_modes_of_a_vehicle_with_prescribed_x():
    """Free vehicle: y, z, roll and yaw of the whole vehicle are zero-energy motions
    (pitch is not: the bodies cannot move longitudinally, so longitudinal springs resist)."""
    K = linear_matrices(load_vehicle_parameters("pioneer_m")).K
    eigenvalues = np.linalg.eigvalsh(K)
    assert np.sum(eigenvalues < 1e-9 * eigenvalues.max()) == 4


def test_hand_computed_stiffness_entries_of_pioneer_m():
    p = load_vehicle_parameters("pioneer_m")
    K = linear_matrices(p).K
    i = lambda *a: dof_index(*a)  # noqa: E731
    assert K[i("carbody", None, "z"), i("carbody", None, "z")] == pytest.approx(4 * 0.40e6)
    # wheelset yaw: two longitudinal primary springs at lateral lever 1.0 m
    assert K[i("wheelset", 2, "yaw"), i("wheelset", 2, "yaw")] == \
        pytest.approx(2 * 8.5e7 * 1.0**2, rel=1e-14)
    # wheelset roll: two vertical primary springs at 1.0 m
    assert K[i("wheelset", 3, "roll"), i("wheelset", 3, "roll")] == \
        pytest.approx(2 * 1.04e6 * 1.0**2, rel=1e-14)
    # car-body pitch: vertical secondary at 9 m plus longitudinal secondary at 0.8 m
    assert K[i("carbody", None, "pitch"), i("carbody", None, "pitch")] == \
        pytest.approx(4 * 0.40e6 * 9.0**2 + 4 * 2.4e5 * 0.8**2, rel=1e-14)
    # coupling car-body yaw / bogie 1 lateral through the lateral secondary springs
    assert K[i("carbody", None, "yaw"), i("bogie", 1, "y")] == \
        pytest.approx(-2 * 2.4e5 * 9.0, rel=1e-14)
    M = linear_matrices(p).M
    assert M[i("wheelset", 4, "yaw"), i("wheelset", 4, "yaw")] == 1.2e3
    assert M[i("carbody", None, "roll"), i("carbody", None, "roll")] == 1.15e5


# Independent derivation: exact nonlinear rigid-body kinematics (rotation matrices) of the
# spring list; the generalised spring forces Q(q) = Σ (∂p/∂q)ᵀ f are analytic in q, so
# their Jacobian is taken by complex step (exact to round-off): K = -∂Q/∂q at q = 0 and
# C = -∂Q_damping/∂q̇. Nothing of vehicle.py's linearisation is used.

def _rotations(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll) and its three partial derivatives."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    dRx = np.array([[0, 0, 0], [0, -sr, -cr], [0, cr, -sr]])
    dRy = np.array([[-sp, 0, cp], [0, 0, 0], [-cp, 0, -sp]])
    dRz = np.array([[-sy, -cy, 0], [cy, -sy, 0], [0, 0, 0]])
    return Rz @ Ry @ Rx, (Rz @ Ry @ dRx, Rz @ dRy @ Rx, dRz @ Ry @ Rx)


_SLOT = {"y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}


def _body_columns():
    """For every body, the DOF index of each of its (x, y, z, roll, pitch, yaw) slots
    (None where the coordinate is not a DOF), read from the DOF labels."""
    columns = {key: [None] * 6 for key in BODY_KEYS}
    for index, label in enumerate(DOF_LABELS):
        body, dof = label.split(".")
        columns[body][_SLOT[dof]] = index
    return columns


def _point_state(vehicle, key, point, q, columns):
    """Position of a body point and its Jacobian ∂p/∂q (3 x 31), exact kinematics."""
    cols = columns[key]
    c = [q[i] if i is not None else 0.0 for i in cols]
    R, dR = _rotations(c[3], c[4], c[5])
    r = np.asarray(point, dtype=float)
    p = body_reference_positions(vehicle)[key] + np.array(c[:3]) + R @ r
    J = np.zeros((3, N_DOF_VEHICLE), dtype=q.dtype)
    for axis in range(3):
        if cols[axis] is not None:
            J[axis, cols[axis]] = 1.0
    for k in range(3):
        if cols[3 + k] is not None:
            J[:, cols[3 + k]] = dR[k] @ r
    return p, J


def _generalised_forces(vehicle, springs, q, qdot):
    """Q_spring(q) and Q_damper(q, q̇) of the whole spring list (Cartesian springs)."""
    columns = _body_columns()
    dtype = np.result_type(q, qdot)
    Q_spring = np.zeros(N_DOF_VEHICLE, dtype=dtype)
    Q_damper = np.zeros(N_DOF_VEHICLE, dtype=dtype)
    zero = np.zeros(N_DOF_VEHICLE)
    for s in springs:
        axis = "xyz".index(s.axis)
        pa, Ja = _point_state(vehicle, s.body_a, s.point_a, q, columns)
        pb, Jb = _point_state(vehicle, s.body_b, s.point_b, q, columns)
        pa0, _ = _point_state(vehicle, s.body_a, s.point_a, zero, columns)
        pb0, _ = _point_state(vehicle, s.body_b, s.point_b, zero, columns)
        delta = (pb[axis] - pa[axis]) - (pb0[axis] - pa0[axis])
        grad = Jb[axis] - Ja[axis]                       # ∂δ/∂q
        Q_spring -= s.stiffness * delta * grad           # force on B: -k δ d, on A: +k δ d
        Q_damper -= s.damping * (grad @ qdot) * grad
    return Q_spring, Q_damper


@pytest.mark.parametrize("name", VEHICLES_31DOF + ["scrambled"])
def test_linear_matrices_match_complex_step_jacobian_of_exact_kinematics(name):
    vehicle = vehicle_by_name(name)
    springs = spring_dampers(vehicle)
    h = 1e-30
    zero = np.zeros(N_DOF_VEHICLE)
    K_cs = np.zeros((N_DOF_VEHICLE, N_DOF_VEHICLE))
    C_cs = np.zeros((N_DOF_VEHICLE, N_DOF_VEHICLE))
    for j in range(N_DOF_VEHICLE):
        step = np.zeros(N_DOF_VEHICLE, dtype=complex)
        step[j] = 1j * h
        K_cs[:, j] = -_generalised_forces(vehicle, springs, step, zero)[0].imag / h
        C_cs[:, j] = -_generalised_forces(vehicle, springs, zero, step)[1].imag / h
    mats = linear_matrices(vehicle)
    k_error = np.abs(mats.K - K_cs).max() / np.abs(K_cs).max()
    c_error = np.abs(mats.C - C_cs).max() / np.abs(C_cs).max()
    assert k_error <= 1e-9, k_error
    assert c_error <= 1e-9, c_error


@pytest.mark.parametrize("name", ["pioneer_m", "scrambled"])
def test_generalised_spring_forces_central_difference_cross_check(name):
    """The same exact-kinematics forces, central differences (truncation O(ε²)) in a few
    directions: confirms the complex-step reference is a derivative of the forces."""
    vehicle = vehicle_by_name(name)
    springs = spring_dampers(vehicle)
    mats = linear_matrices(vehicle)
    zero = np.zeros(N_DOF_VEHICLE)
    eps = 1e-6
    for label in ("carbody.yaw", "bogie1.pitch", "wheelset3.roll", "bogie2.y"):
        j = DOF_LABELS.index(label)
        step = np.zeros(N_DOF_VEHICLE)
        step[j] = eps
        column = -(_generalised_forces(vehicle, springs, step, zero)[0]
                   - _generalised_forces(vehicle, springs, -step, zero)[0]) / (2 * eps)
        assert np.abs(column - mats.K[:, j]).max() <= 1e-8 * np.abs(mats.K).max(), label


@pytest.mark.parametrize("name", VEHICLES_31DOF + ["scrambled"])
def test_mass_matrix_from_body_masses_and_inertias(name):
    """Kinetic energy ½ m v² + ½ ωᵀ I ω at the reference (ω = angle rates there)."""
    vehicle = vehicle_by_name(name)
    props = body_mass_properties(vehicle)
    expected = np.zeros(N_DOF_VEHICLE)
    for i, label in enumerate(DOF_LABELS):
        body, dof = label.split(".")
        mass, inertia = props[body]
        expected[i] = {"y": mass, "z": mass, "roll": inertia[0], "pitch": inertia[1],
                       "yaw": inertia[2]}[dof]
    np.testing.assert_array_equal(linear_matrices(vehicle).M, np.diag(expected))
    assert sum(props[k][0] for k in BODY_KEYS) == pytest.approx(vehicle.total_mass)


# ----------------------------------------------------------------------------- statics

def test_pioneer_m_static_wheel_load_is_the_papers_71_12_kN():
    static = static_equilibrium(load_vehicle_parameters("pioneer_m"))
    assert static.gravity == GRAVITY == 9.81
    loads = static.wheel_loads
    assert loads.shape == (4, 2)
    np.testing.assert_allclose(loads, 71.12e3, rtol=1e-3)
    np.testing.assert_allclose(static.lateral_contact_forces, 0.0, atol=1e-6)


@pytest.mark.parametrize("name", VEHICLES_31DOF + ["scrambled"])
def test_static_equilibrium_satisfies_K_u_equals_F_plus_W_lambda(name):
    vehicle = vehicle_by_name(name)
    static = static_equilibrium(vehicle)
    K = linear_matrices(vehicle).K
    W = contact_matrix(vehicle)
    F = gravity_load(vehicle)
    residual = K @ static.displacements - F - W @ static.contact_forces
    assert np.abs(residual).max() <= 1e-10 * np.abs(F).max()
    assert np.abs(W.T @ static.displacements).max() <= 1e-14   # rails rigid and level
    assert static.wheel_loads.sum() == pytest.approx(vehicle.total_mass * GRAVITY, rel=1e-12)
    assert np.all(static.wheel_loads > 0.0)
    forces = np.array([s.stiffness for s in static.springs]) * static.spring_elongations
    np.testing.assert_allclose(static.spring_forces, forces, rtol=1e-14)


def test_pioneer_m_static_deflections_by_hand():
    p = load_vehicle_parameters("pioneer_m")
    static = static_equilibrium(p)
    secondary = p.m_carbody * 9.81 / 4 / p.k_secondary_z
    primary = (p.m_carbody + 2 * p.m_bogie) * 9.81 / 8 / p.k_primary_z
    np.testing.assert_allclose(static.secondary_vertical_compression, secondary, rtol=1e-10)
    np.testing.assert_allclose(static.primary_vertical_compression, primary, rtol=1e-10)
    assert static.displacement("carbody", None, "z") == pytest.approx(
        -(secondary + primary), rel=1e-10)
    assert static.displacement("bogie", 2, "z") == pytest.approx(-primary, rel=1e-10)


def test_static_equilibrium_rejects_bad_gravity():
    with pytest.raises(InputError, match="gravity"):
        static_equilibrium(load_vehicle_parameters("pioneer_m"), gravity=-9.81)
