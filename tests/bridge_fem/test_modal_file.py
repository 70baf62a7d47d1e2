"""The modal model file (bridge_fem.modal_file) and its converters.

* round trip write -> read, every field exactly equal: the Yang & Yau beam and the
  default arch bridge (modes up to 10 Hz, four rails, output points);
* the exported beam against the closed form of the simply supported Euler-Bernoulli
  beam: f_n = n^2 pi / (2 L^2) sqrt(EI / m) (0.1 %), mode 1 uz = A sin(pi x / L) at the
  nodes (1e-6) with A = sqrt(2 / (m L)) (0.1 %);
* the export is exact: the Hermite coefficients built from the file's values and slopes
  equal those of ModalRailTable.from_modes (the table the solvers use);
* OpenSees (skipped without openseespy): frequencies to the closed form (0.5 %), shapes
  equal to our export up to sign (1e-3 of the peak, MAC > 0.9999), modal masses 1;
* bad files: one-line FEModelError naming the file and the dataset.
"""
from __future__ import annotations

import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from bridge_fem.arch import build_arch_bridge
from bridge_fem.errors import FEModelError
from bridge_fem.modal import modal_analysis
from bridge_fem.modal_file import (
    ModalModelFile,
    RailShapes,
    fields_equal,
    from_fe_model,
    read_modal_file,
    write_modal_file,
)
from bridge_fem.simple import YANG_YAU_MATERIAL, YANG_YAU_SECTION, simply_supported_beam
from bridge_fem.track import ModalRailTable, RailLine, _hermite_coefficients, rail_lines

L = 25.0
EI = YANG_YAU_MATERIAL.E * YANG_YAU_SECTION.Iy
MASS = YANG_YAU_MATERIAL.density * YANG_YAU_SECTION.area      # kg/m


def closed_form_hz(n: int) -> float:
    return n ** 2 * math.pi / (2.0 * L ** 2) * math.sqrt(EI / MASS)


@pytest.fixture(scope="module")
def beam_case():
    beam = simply_supported_beam()
    modal = modal_analysis(beam.model, n_modes=None, f_max_hz=45.0,
                           deck_nodes=beam.deck_nodes, half_width=beam.half_width)
    rail = RailLine.from_nodes(beam.model, beam.deck_nodes, name="beam")
    exported = from_fe_model(beam.model, modal, {"beam": rail},
                             points=[("midspan_uz", 10, "uz"), ("midspan_uy", 10, "uy"),
                                     ("support_ry", 0, "ry")],
                             description="Yang & Yau beam, 20 elements")
    return beam, modal, rail, exported


@pytest.fixture(scope="module")
def beam_file(beam_case, tmp_path_factory) -> Path:
    return write_modal_file(tmp_path_factory.mktemp("modal") / "beam.h5", beam_case[3])


@pytest.fixture(scope="module")
def arch_case():
    arch = build_arch_bridge()
    modal = modal_analysis(arch.model, n_modes=None, f_max_hz=10.0,
                           deck_nodes=arch.deck_nodes.ravel(),
                           half_width=0.5 * arch.params.width)
    names = ("track 1 left", "track 1 right", "track 2 left", "track 2 right")
    rails = rail_lines(arch.model, [(y, 0.0) for pair in arch.rail_y for y in pair],
                       nodes=arch.deck_nodes.ravel(), names=names)
    plus, minus = arch.midspan_rail_nodes(0)
    points = [("midspan_uz", arch.midspan_node, "uz"),
              ("midspan_uy", arch.midspan_node, "uy"),
              ("midspan_left_rail_uz", plus, "uz"), ("midspan_right_rail_uz", minus, "uz")]
    return arch, modal, rails, from_fe_model(arch.model, modal, rails, points)


# ------------------------------------------------------------------- round trips
def _assert_identical(a: ModalModelFile, b: ModalModelFile) -> None:
    for name in ("frequency_hz", "modal_mass", "damping_ratio"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.mode_class == b.mode_class
    assert (a.source_program, a.description, a.units) == \
        (b.source_program, b.description, b.units)
    assert list(a.rails) == list(b.rails)
    for key, rail in a.rails.items():
        other = b.rails[key]
        for name in ("x", "y", "z", "uz", "uy", "rx", "duz_dx", "duy_dx"):
            np.testing.assert_array_equal(getattr(rail, name), getattr(other, name),
                                          err_msg=f"{key}/{name}")
        assert rail.rail_height == other.rail_height
    assert (a.points is None) == (b.points is None)
    if a.points is not None and b.points is not None:
        assert a.points.names == b.points.names and a.points.dof == b.points.dof
        np.testing.assert_array_equal(a.points.position, b.points.position)
        np.testing.assert_array_equal(a.points.shape, b.points.shape)
    assert fields_equal(a, b)


def test_beam_round_trip(beam_case, beam_file):
    back = read_modal_file(beam_file)
    _assert_identical(beam_case[3], back)
    assert back.source_program == "bridge_fem" and back.is_mass_normalised


def test_arch_round_trip(arch_case, tmp_path):
    arch, modal, rails, exported = arch_case
    assert exported.n_modes == modal.n_modes >= 5
    back = read_modal_file(write_modal_file(tmp_path / "sub" / "arch.h5", exported))
    _assert_identical(exported, back)
    assert list(back.rails) == [r.name for r in rails]     # creation order kept
    assert not list(tmp_path.joinpath("sub").glob(".vbi-tmp*"))


def test_export_is_the_solvers_rail_table(arch_case):
    """Values and slopes in the file rebuild ModalRailTable's coefficients exactly."""
    _, modal, rails, exported = arch_case
    for rail in rails:
        shapes = exported.rails[rail.name]
        table = ModalRailTable.from_modes(rail, modal)
        rebuilt = _hermite_coefficients(shapes.x, np.concatenate([shapes.uz, shapes.uy], 1),
                                        np.concatenate([shapes.duz_dx, shapes.duy_dx], 1))
        np.testing.assert_array_equal(rebuilt, table.coefficients)


def test_rail_height_enters_lateral_shape_and_z(beam_case):
    beam, modal, _, _ = beam_case
    rail = RailLine.from_nodes(beam.model, beam.deck_nodes, rail_height=0.5, name="high")
    shapes = from_fe_model(beam.model, modal, [rail]).rails["high"]
    rx = modal.phi[6 * beam.deck_nodes + 3]
    np.testing.assert_allclose(shapes.uy, modal.phi[6 * beam.deck_nodes + 1] - 0.5 * rx,
                               rtol=0, atol=1e-15)
    np.testing.assert_array_equal(shapes.z, 0.5)
    table = ModalRailTable.from_modes(rail, modal)
    rebuilt = _hermite_coefficients(shapes.x, np.concatenate([shapes.uz, shapes.uy], 1),
                                    np.concatenate([shapes.duz_dx, shapes.duy_dx], 1))
    np.testing.assert_array_equal(rebuilt, table.coefficients)


# ----------------------------------------------------------------- closed form
def test_beam_export_matches_closed_form(beam_case):
    exported = beam_case[3]
    vertical = [i for i, c in enumerate(exported.mode_class) if c == "vertical"]
    assert len(vertical) >= 3
    for n, i in enumerate(vertical, start=1):
        assert exported.frequency_hz[i] == pytest.approx(closed_form_hz(n), rel=1e-3)
    shapes = exported.rails["beam"]
    uz = shapes.uz[:, vertical[0]]
    uz = uz * np.sign(uz[np.argmax(np.abs(uz))])
    sine = np.sin(np.pi * shapes.x / L)
    amplitude = float(uz @ sine / (sine @ sine))
    np.testing.assert_allclose(uz, amplitude * sine, rtol=0, atol=1e-6 * amplitude)
    assert amplitude == pytest.approx(math.sqrt(2.0 / (MASS * L)), rel=1e-3)
    # slope -ry = A pi/L cos(pi x/L); the output point is the same DOF as the rail
    duz = shapes.duz_dx[:, vertical[0]] * np.sign(shapes.uz[10, vertical[0]])
    np.testing.assert_allclose(duz, amplitude * np.pi / L * np.cos(np.pi * shapes.x / L),
                               rtol=0, atol=1e-6 * amplitude * np.pi / L)
    assert exported.points is not None
    np.testing.assert_array_equal(exported.points.shape[0], shapes.uz[10])


def test_normalised_and_estimated_slopes(beam_case):
    exported = beam_case[3]
    c = np.linspace(2.0, 5.0, exported.n_modes)
    rails = {k: r.scaled(c) for k, r in exported.rails.items()}
    scaled = ModalModelFile(exported.frequency_hz, c ** 2, rails, None)
    assert not scaled.is_mass_normalised
    back = scaled.normalised()
    assert back.is_mass_normalised
    np.testing.assert_allclose(back.rails["beam"].uz, exported.rails["beam"].uz,
                               rtol=1e-14, atol=1e-18)
    stored = exported.rails["beam"]
    bare = RailShapes(stored.x, stored.y, stored.z, stored.uz, stored.uy)
    duz, _, was_stored = bare.slopes()
    assert not was_stored and stored.slopes()[2]
    m = exported.mode_class.index("vertical")
    scale = np.abs(stored.duz_dx[:, m]).max()
    np.testing.assert_allclose(duz[:, m], stored.duz_dx[:, m], rtol=0, atol=0.02 * scale)


# --------------------------------------------------------------------- OpenSees
@pytest.fixture(scope="module")
def opensees_file():
    from bridge_fem.validation.opensees import import_openseespy
    try:
        import_openseespy()
    except (ImportError, RuntimeError) as exc:
        pytest.skip(f"openseespy not importable: {exc}")
    from bridge_fem.validation.opensees_modal_file import opensees_beam_modal_file
    return opensees_beam_modal_file(simply_supported_beam(), n_modes=12)


def test_opensees_beam_export(opensees_file, beam_case, tmp_path):
    ours = beam_case[3]
    theirs = read_modal_file(write_modal_file(tmp_path / "opensees.h5", opensees_file))
    _assert_identical(opensees_file, theirs)
    assert theirs.source_program.startswith("OpenSees")
    np.testing.assert_allclose(theirs.modal_mass, 1.0, rtol=0, atol=1e-9)
    for cls in ("vertical", "lateral"):
        a = [i for i, c in enumerate(ours.mode_class) if c == cls]
        b = [i for i, c in enumerate(theirs.mode_class) if c == cls]
        pairs = list(zip(a, b))
        assert len(pairs) >= 2, cls
        for n, (i, j) in enumerate(pairs, start=1):
            if cls == "vertical":
                assert theirs.frequency_hz[j] == pytest.approx(closed_form_hz(n), rel=5e-3)
            assert theirs.frequency_hz[j] == pytest.approx(ours.frequency_hz[i], rel=1e-6)
            r_ours, r_theirs = ours.rails["beam"], theirs.rails["beam"]
            u = np.concatenate([r_ours.uz[:, i], r_ours.uy[:, i]])
            v = np.concatenate([r_theirs.uz[:, j], r_theirs.uy[:, j]])
            mac = (u @ v) ** 2 / ((u @ u) * (v @ v))
            assert mac > 0.9999, (cls, n, mac)
            sign = np.sign(u @ v)
            np.testing.assert_allclose(sign * v, u, rtol=0, atol=1e-3 * np.abs(u).max())
            for name in ("duz_dx", "duy_dx", "rx"):
                p = getattr(r_ours, name)[:, i]
                q = getattr(r_theirs, name)[:, j]
                np.testing.assert_allclose(sign * q, p, rtol=0,
                                           atol=1e-3 * max(np.abs(p).max(), 1e-12))


# --------------------------------------------------------------------- bad files
def _delete(name):
    def edit(h5):
        del h5[name]
    return edit


def _replace(name, value):
    def edit(h5):
        del h5[name]
        h5[name] = value
    return edit


def _set(name, index, value):
    def edit(h5):
        data = h5[name][()]
        data[index] = value
        h5[name][...] = data
    return edit


def _swap_frequencies(h5):
    f = h5["frequency_hz"][()]
    f[[0, 1]] = f[[1, 0]]
    h5["frequency_hz"][...] = f


def _del_attr(name):
    def edit(h5):
        del h5.attrs[name]
    return edit


BAD = {
    "missing dataset": (_delete("rails/beam/uz"), "rails/beam/uz"),
    "missing frequencies": (_delete("frequency_hz"), "frequency_hz"),
    "missing rails": (_delete("rails"), "rails"),
    "wrong shape": (_replace("modal_mass", np.ones(3)), "modal_mass"),
    "wrong rail shape": (_replace("rails/beam/uy", np.ones((21, 2))), "rails/beam/uy"),
    "negative mass": (_set("modal_mass", 0, -1.0), "modal_mass"),
    "non-ascending frequencies": (_swap_frequencies, "frequency_hz"),
    "zero frequency": (_set("frequency_hz", 0, 0.0), "frequency_hz"),
    "non-finite shape": (_set("rails/beam/uz", (3, 0), np.nan), "rails/beam/uz"),
    "x not increasing": (_set("rails/beam/x", 2, 0.0), "rails/beam/x"),
    "strings for numbers": (_replace("modal_mass", np.array(["a"] * 3, dtype=object)
                                     .astype(h5py.string_dtype())), "modal_mass"),
    "only one slope": (_delete("rails/beam/duy_dx"), "rails/beam/duy_dx"),
    "bad point dof": (_replace("points/dof", np.array(["uz", "uy", "uq"], dtype="S2")),
                      "points/dof"),
    "damping out of range": (_set("damping_ratio", 1, 1.5), "damping_ratio"),
    "no format version": (_del_attr("format_version"), "format_version"),
    "other units": (lambda h5: h5.attrs.__setitem__("units", "mm"), "units"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_file(case, beam_file, tmp_path):
    edit, dataset = BAD[case]
    path = tmp_path / f"{case.replace(' ', '_')}.h5"
    path.write_bytes(beam_file.read_bytes())
    with h5py.File(path, "r+") as h5:
        edit(h5)
    with pytest.raises(FEModelError) as info:
        read_modal_file(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: ")
    assert dataset in message


def test_not_hdf5_and_missing_file(tmp_path):
    text = tmp_path / "modes.h5"
    text.write_text("frequency_hz,modal_mass\n1.0,1.0\n")
    with pytest.raises(FEModelError, match=r"modes\.h5: not an HDF5 file") as info:
        read_modal_file(text)
    assert "\n" not in str(info.value)
    with pytest.raises(FEModelError, match="no such file"):
        read_modal_file(tmp_path / "absent.h5")


def test_constructor_checks(beam_case):
    exported = beam_case[3]
    with pytest.raises(FEModelError, match="rails: at least one"):
        ModalModelFile(exported.frequency_hz, exported.modal_mass, {})
    with pytest.raises(FEModelError, match=r"rails/beam/uz: shape"):
        rail = exported.rails["beam"]
        ModalModelFile(exported.frequency_hz[:2], exported.modal_mass[:2], {"beam": rail})
    with pytest.raises(FEModelError, match="mode_class"):
        ModalModelFile(exported.frequency_hz, exported.modal_mass, exported.rails,
                       mode_class=("vertical",))
