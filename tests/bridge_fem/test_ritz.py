"""Static-correction vectors (bridge_fem.ritz): orthogonality, static exactness against the
FE static solution, damping of the added coordinates, the cache and the scenario key; the
acceptance run on the arch against the full FE model (slow)."""

import numpy as np
import pytest
from repo_scripts import load_script

from bridge_fem.errors import FEModelError
from bridge_fem.modal import (
    STATIC_CORRECTION_CLASS,
    ModalDamping,
    RayleighDamping,
    modal_analysis,
)
from bridge_fem.modal_file import from_fe_model, write_modal_file
from bridge_fem.ritz import static_correction_basis
from bridge_fem.simple import continuous_beam
from bridge_fem.statics import reduce
from bridge_fem.track import RailLine
from vbi_exudyn import InputError, build_problem, parse_scenario
from vbi_exudyn.io.cache import cached_modal_analysis

#: two unequal spans (20 + 25 m), 12 elements each: 150 free DOFs
SPANS = (20.0, 25.0)
#: arbitrary positions on the rail (not at nodes: 20/12 and 25/12 m element lengths)
POSITIONS = np.array([0.7, 3.3, 9.1, 17.45, 21.3, 27.1, 33.9, 41.9, 44.2])


@pytest.fixture(scope="module")
def beam():
    return continuous_beam(SPANS, elements_per_span=12)


@pytest.fixture(scope="module")
def modes(beam):
    return modal_analysis(beam.model, n_modes=None, f_max_hz=30.0, deck_nodes=beam.deck_nodes)


@pytest.fixture(scope="module")
def rail(beam):
    return RailLine.from_nodes(beam.model, beam.deck_nodes, name="beam")


@pytest.fixture(scope="module")
def matrices(beam):
    K, M = beam.model.assemble()
    free = beam.model.free_dofs
    return free, reduce(K, free).toarray(), reduce(M, free).toarray()


@pytest.fixture(scope="module")
def full_rank(beam, modes, rail):
    return static_correction_basis(beam.model, modes, [rail], 10_000)


def static_rail_deflection(basis, rows):
    """w(x) under a unit downward-free load at each x: rows Φ Ω⁻² Φᵀ rowsᵀ (diagonal)."""
    modal = rows @ basis.phi
    return np.einsum("ij,j,ij->i", modal, 1.0 / basis.omega ** 2, modal)


def fe_rail_deflection(matrices, rows):
    """The same from the FE static solution K⁻¹ f (dense solve on the free DOFs)."""
    free, K, _ = matrices
    f = rows[:, free]
    return np.einsum("ij,ji->i", f, np.linalg.solve(K, f.T))


def test_augmented_basis_is_mass_orthonormal_and_stiffness_diagonal(beam, modes, rail,
                                                                    matrices):
    free, K, M = matrices
    for n in (1, 4, 9):
        augmented = static_correction_basis(beam.model, modes, [rail], n).bridge
        phi = augmented.phi[free]
        assert augmented.n_modes == modes.n_modes + n
        assert np.abs(phi.T @ M @ phi - np.eye(augmented.n_modes)).max() < 1e-10
        off = phi.T @ K @ phi - np.diag(augmented.omega ** 2)
        assert np.abs(off).max() < 1e-10 * augmented.omega.max() ** 2
        # the modes are kept as they are, the added coordinates come last, ascending
        np.testing.assert_array_equal(augmented.phi[:, :modes.n_modes], modes.phi)
        assert np.all(np.diff(augmented.omega) > 0)
        assert augmented.omega[modes.n_modes] > modes.omega[-1]


def test_static_rail_deflection_equals_the_fe_solution(full_rank, modes, rail, matrices):
    """Every vector kept: the static deflection under a unit force at arbitrary rail
    positions is K⁻¹ f to 1e-9, where the 30 Hz modes alone miss more than 1 %."""
    rows = rail.rows(POSITIONS).vertical.toarray()
    exact = fe_rail_deflection(matrices, rows)
    plain = static_rail_deflection(modes, rows)
    corrected = static_rail_deflection(full_rank.bridge, rows)
    assert np.abs(plain - exact).max() > 0.01 * np.abs(exact).max()
    np.testing.assert_allclose(corrected, exact, rtol=1e-9)
    # a load elsewhere in the rail's load space: two forces and the deflection everywhere
    f = rows[1] - 0.4 * rows[6]
    free, K, _ = matrices
    u_exact = np.linalg.solve(K, f[free])
    b = full_rank.bridge
    u_modal = (b.phi @ ((b.phi.T @ f) / b.omega ** 2))[free]
    np.testing.assert_allclose(u_modal, u_exact, atol=1e-9 * np.abs(u_exact).max())


def test_fewer_vectors_approach_the_fe_deflection_from_below(beam, modes, rail, matrices):
    """The static solution in the basis is the Galerkin projection: the deflection under
    the load itself never exceeds K⁻¹ f and grows towards it with every vector added."""
    rows = rail.rows(POSITIONS).vertical.toarray()
    exact = fe_rail_deflection(matrices, rows)
    previous = static_rail_deflection(modes, rows)
    for n in (1, 2, 4, 8, 16):
        w = static_rail_deflection(static_correction_basis(beam.model, modes, [rail],
                                                           n).bridge, rows)
        assert np.all(w <= exact * (1 + 1e-12)) and np.all(w >= previous * (1 - 1e-12))
        previous = w
    assert np.abs(previous - exact).max() < 0.2 * np.abs(static_rail_deflection(
        modes, rows) - exact).max()


def test_lateral_loads(beam, modes, rail, matrices):
    lateral = static_correction_basis(beam.model, modes, [rail], 10_000,
                                      directions=("lateral",)).bridge
    rows = rail.rows(POSITIONS).lateral.toarray()
    np.testing.assert_allclose(static_rail_deflection(lateral, rows),
                               fe_rail_deflection(matrices, rows), rtol=1e-9)


def test_rayleigh_damping_of_the_added_coordinates(full_rank, modes, matrices):
    """ζ_r = α/(2ω_r) + βω_r/2 with the basis's α, β: the projection of C = αM + βK on the
    augmented basis is diag(2 ζ ω)."""
    free, K, M = matrices
    b = full_rank.bridge
    assert isinstance(b.damping, RayleighDamping)
    assert (b.rayleigh_alpha, b.rayleigh_beta) == (modes.rayleigh_alpha, modes.rayleigh_beta)
    phi = b.phi[free]
    C = phi.T @ (modes.rayleigh_alpha * M + modes.rayleigh_beta * K) @ phi
    np.testing.assert_allclose(np.diag(C), 2 * b.zeta * b.omega, rtol=1e-9)
    assert np.abs(C - np.diag(np.diag(C))).max() < 1e-9 * np.abs(np.diag(C)).max()
    np.testing.assert_array_equal(b.zeta[:modes.n_modes], modes.zeta)


def test_modal_damping_of_the_added_coordinates(beam, modes, rail):
    b = static_correction_basis(beam.model, modes, [rail], 3,
                                damping=ModalDamping(0.02)).bridge
    np.testing.assert_array_equal(b.zeta, np.full(b.n_modes, 0.02))


def test_class_table_and_overview(beam, modes, rail):
    correction = static_correction_basis(beam.model, modes, [rail], 3)
    b = correction.bridge
    np.testing.assert_array_equal(b.modes_of_class(STATIC_CORRECTION_CLASS),
                                  np.arange(modes.n_modes, modes.n_modes + 3))
    assert b.mode_class[:modes.n_modes] == modes.mode_class
    assert b.truncation.static_correction == 3 and modes.truncation.static_correction == 0
    assert "3 static-correction vectors" in b.truncation.rule
    assert STATIC_CORRECTION_CLASS in b.table()
    lines, _ = b.damping_overview()
    assert lines == modes.damping_overview()[0]
    assert 0 < correction.captured < 1
    # effective masses of an M-orthonormal basis never exceed the total mass
    assert np.all(b.effective_mass.sum(axis=0) <= b.total_mass * (1 + 1e-9))


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_vectors=0), "n_vectors"),
    (dict(n_vectors=2.5), "n_vectors"),
    (dict(n_vectors=2, directions=("up",)), "directions"),
    (dict(n_vectors=2, rails=[]), "rails"),
])
def test_bad_arguments(beam, modes, rail, kwargs, match):
    arguments = {"rails": [rail], **kwargs}
    with pytest.raises(FEModelError, match=match):
        static_correction_basis(beam.model, modes, **arguments)


def test_a_corrected_basis_is_not_corrected_again(beam, full_rank, rail):
    with pytest.raises(FEModelError, match="modal: already has"):
        static_correction_basis(beam.model, full_rank.bridge, [rail], 2)


def test_cache_keeps_bases_with_and_without_correction_apart(beam, rail, tmp_path,
                                                             monkeypatch):
    monkeypatch.setenv("VBI_CACHE_DIR", str(tmp_path))
    plain = cached_modal_analysis(beam, n_modes=6)
    corrected = cached_modal_analysis(beam, n_modes=6, static_correction=2, rails=[rail])
    again = cached_modal_analysis(beam, n_modes=6, static_correction=2, rails=[rail])
    assert (plain.n_modes, corrected.n_modes) == (6, 8)
    assert len(list(tmp_path.glob("modal-*.npz"))) == 2
    np.testing.assert_array_equal(again.phi, corrected.phi)
    assert again.truncation == corrected.truncation
    assert cached_modal_analysis(beam, n_modes=6).n_modes == 6
    with pytest.raises(InputError, match="static_correction"):
        cached_modal_analysis(beam, n_modes=6, static_correction=-1, rails=[rail])
    with pytest.raises(InputError, match="rails"):
        cached_modal_analysis(beam, n_modes=6, static_correction=2)


SCENARIO = """
[bridge]
type = "simple"
n_modes = 4
{correction}

[train]
kind = "hslm"
hslm = 1

[run]
speed_kmh = 300.0
dt = 0.004
solver = "condensed"

[irregularity]
ramp_length = 1.0
"""


@pytest.mark.filterwarnings("ignore:dt.*highest mode of the basis:UserWarning")
def test_scenario_key_adds_the_vectors(tmp_path, monkeypatch):
    """(The pseudo-frequencies lie above 1/(10 dt): the accuracy warning is expected.)"""
    monkeypatch.setenv("VBI_CACHE_DIR", str(tmp_path))
    plain = build_problem(parse_scenario(SCENARIO.format(correction="")))
    corrected = build_problem(parse_scenario(SCENARIO.format(
        correction="static_correction = 3")))
    assert corrected.bridge.n_modes == plain.bridge.n_modes + 3 == 7
    assert corrected.bridge.mode_class[-3:] == (STATIC_CORRECTION_CLASS,) * 3
    assert corrected.track.left_table.n_modes == 7


@pytest.mark.filterwarnings("ignore:dt.*highest mode of the basis:UserWarning")
def test_modal_file_keeps_the_class_and_refuses_the_key(tmp_path, monkeypatch):
    """An augmented basis exported to a modal model file comes back with its class; a
    ``type = "modal"`` scenario (no FE model) refuses the key."""
    monkeypatch.setenv("VBI_CACHE_DIR", str(tmp_path / "cache"))
    native = build_problem(parse_scenario(SCENARIO.format(correction="static_correction = 2")))
    rails = {"left": native.track.left, "right": native.track.right}
    write_modal_file(tmp_path / "model.h5", from_fe_model(native.fe_model, native.bridge,
                                                          rails, native.bridge_points))
    text = SCENARIO.replace('type = "simple"', 'type = "modal"\nfile = "model.h5"').replace(
        "n_modes = 4", "n_modes = 6")
    path = tmp_path / "imported.toml"
    path.write_text(text.format(correction=""))
    imported = build_problem(parse_scenario(path.read_text(), path)).bridge
    assert imported.mode_class == native.bridge.mode_class
    np.testing.assert_allclose(imported.omega, native.bridge.omega, rtol=1e-12)
    path.write_text(text.format(correction="static_correction = 2"))
    with pytest.raises(InputError, match=r"\[bridge\] static_correction: .*type = 'modal'"):
        parse_scenario(path.read_text(), path)


@pytest.mark.parametrize("value", ["-1", "2.5", '"yes"', "true"])
def test_scenario_key_refuses_bad_values(value):
    with pytest.raises(InputError, match=r"^<scenario>: \[bridge\] static_correction: "):
        parse_scenario(SCENARIO.format(correction=f"static_correction = {value}"))


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:dt.*highest mode of the basis:UserWarning")
def test_moving_forces_on_the_arch_match_the_full_fe_model(tmp_path):
    """The acceptance measurement (scenarios/validation/static_correction.py): the ten
    vehicles of paper_fig3_ten.toml as 40 moving axle forces over the default arch, rail
    deflection under every axle at every step against the full FE model (condensed
    solver, bridge_model = 'fe', the same Rayleigh damping): the 25 Hz basis misses more
    than 0.5 % of the peak, the basis with the script's static-correction vectors not."""
    script = load_script("scenarios/validation/static_correction.py")
    rows = script.compare([script.ACCEPTANCE_VECTORS], 25.0, tmp_path / "fe.npz")
    plain, corrected = rows[1], rows[2]
    assert corrected["size"] == plain["size"] + script.ACCEPTANCE_VECTORS
    assert corrected["error"] <= script.TOLERANCE < plain["error"]
