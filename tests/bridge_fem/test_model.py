"""FEModel input checks and mechanism detection: clear one-line errors, never a zero mode."""
import numpy as np
import pytest

from bridge_fem import BeamSection, FEModelError, Material, ShellSection, TrussSection
from bridge_fem.modal import modal_analysis
from bridge_fem.model import FEModel
from bridge_fem.simple import simply_supported_beam
from bridge_fem.statics import solve_static

STEEL = Material(E=210e9, nu=0.3, density=7850.0, name="steel")
SECTION = BeamSection(area=0.01, Iy=1e-4, Iz=2e-4, J=1e-4, name="box")


def line_nodes(n=5, length=10.0):
    x = np.linspace(0.0, length, n)
    return np.column_stack([x, np.zeros(n), np.zeros(n)])


def line_beam(n=5):
    model = FEModel(line_nodes(n))
    model.add_beams("g", np.column_stack([np.arange(n - 1), np.arange(1, n)]), SECTION, STEEL,
                    ref_vector=(0, 0, 1))
    return model


@pytest.mark.parametrize("case, build, match", [
    ("coincident nodes", lambda: FEModel([[0, 0, 0], [1, 0, 0], [1, 0, 1e-9]]),
     "nodes 1 and 2 coincide"),
    ("non-finite node", lambda: FEModel([[0, 0, 0], [np.nan, 0, 0]]), "node 1"),
    ("missing node", lambda: FEModel(line_nodes(3)).add_beams(
        "g", [[0, 1], [1, 7]], SECTION, STEEL, (0, 0, 1)), "element 1 refers to missing node"),
    ("repeated node", lambda: FEModel(line_nodes(3)).add_beams(
        "g", [[0, 1], [1, 1]], SECTION, STEEL, (0, 0, 1)), "element 1 repeats a node"),
    ("zero length after offsets", lambda: FEModel(line_nodes(3)).add_beams(
        "g", [[0, 1]], SECTION, STEEL, (0, 0, 1), offset_i=(5.0, 0, 0)), "zero length"),
    ("ref parallel to axis", lambda: FEModel(line_nodes(3)).add_beams(
        "g", [[0, 1]], SECTION, STEEL, (1, 0, 0)), "parallel"),
    ("negative area", lambda: BeamSection(area=-1.0, Iy=1, Iz=1, J=1), "area must be > 0"),
    ("zero Iy", lambda: BeamSection(area=1.0, Iy=0.0, Iz=1, J=1), "Iy must be > 0"),
    ("zero shear area", lambda: BeamSection(1.0, 1, 1, 1, shear_area_y=0.0), "shear_area_y"),
    ("zero E", lambda: Material(E=0.0, nu=0.3, density=1.0), "E must be > 0"),
    ("bad nu", lambda: Material(E=1.0, nu=0.5, density=1.0), "nu must lie"),
    ("negative density", lambda: Material(E=1.0, nu=0.3, density=-1.0), "density"),
    ("zero thickness", lambda: ShellSection(thickness=0.0), "thickness"),
    ("zero truss area", lambda: TrussSection(area=0.0), "area"),
    ("bad dof name", lambda: line_beam().fix(0, ("uz", "wz")), "unknown DOF 'wz'"),
    ("support on missing node", lambda: line_beam().fix(99), "missing node 99"),
    ("duplicate group name", lambda: line_beam().add_beams("g", [[0, 1]], SECTION, STEEL,
                                                            (0, 0, 1)), "used twice"),
    ("zero-area shell", lambda: FEModel(line_nodes(4)).add_shells(
        "deck", [[0, 1, 2, 3]], ShellSection(0.2), STEEL), "zero area"),
])
def test_bad_input_gives_one_line_error(case, build, match):
    with pytest.raises(FEModelError, match=match) as info:
        build()
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("first_support, last_support, carrier", [
    (("uy", "uz", "rx"), ("uy", "uz", "rx"), "ux"),        # no longitudinal bearing
    (("ux", "uy", "uz"), ("uy", "uz"), "rx"),              # nothing restrains torsion
    (("ux", "uy", "uz", "rx"), ("uz", "rx"), "uy"),        # rigid rotation about Z
])
def test_missing_support_is_reported_as_mechanism(first_support, last_support, carrier):
    model = line_beam()
    model.fix(0, first_support)
    model.fix(4, last_support)
    with pytest.raises(FEModelError, match="unsupported mechanism") as info:
        modal_analysis(model, n_modes=4)
    message = str(info.value)
    assert carrier in message and "\n" not in message
    with pytest.raises(FEModelError, match="unsupported mechanism"):
        solve_static(model, np.zeros(model.n_dof))


def test_truss_only_node_rotations_are_reported():
    nodes = [[0, 0, 0], [1, 0, 0], [0.5, 0.0, 1.0]]
    model = FEModel(nodes)
    model.add_trusses("bars", [[0, 2], [1, 2]], TrussSection(1e-3), STEEL)
    model.fix([0, 1], "fixed")
    model.fix(2, ("uy",))
    with pytest.raises(FEModelError, match="no stiffness.*node 2 rx"):
        solve_static(model, np.zeros(model.n_dof))


def test_assembled_matrices_symmetric_and_mass_total():
    model = line_beam(7)
    model.add_point_masses([2, 3], 150.0, rotary_inertia=(1.0, 2.0, 3.0))
    K, M = model.assemble()
    for A in (K, M):
        assert abs(A - A.T).max() <= 1e-12 * abs(A).max()
    expected = STEEL.density * SECTION.area * 10.0 + 300.0
    assert model.total_mass() == pytest.approx(expected, rel=1e-12)


def test_free_and_fixed_dofs_partition():
    beam = simply_supported_beam(n_elements=4)
    model = beam.model
    assert np.array_equal(np.sort(np.concatenate([model.free_dofs, model.fixed_dofs])),
                          np.arange(model.n_dof))
    assert set(model.fixed_dofs) == {0, 1, 2, 3, 6 * 4 + 1, 6 * 4 + 2, 6 * 4 + 3}
