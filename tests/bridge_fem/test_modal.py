"""Modal analysis against closed forms: simply supported 3D beam, effective mass, damping."""
import numpy as np
import pytest
import scipy.linalg

from bridge_fem import BeamSection, Material
from bridge_fem.modal import RayleighDamping, modal_analysis
from bridge_fem.simple import continuous_beam, simply_supported_beam
from bridge_fem.statics import reduce

L = 20.0
N_EL = 20
STEEL = Material(E=210e9, nu=0.3, density=7850.0, name="steel")
# slender: radius of gyration 1 cm on a 20 m span, rotary inertia negligible (< 1e-4)
SLENDER = BeamSection(area=0.01, Iy=1.0e-6, Iz=2.0e-6, J=1.5e-6, name="slender")


def bending_hz(n, EI, m):
    return (n * np.pi / L) ** 2 * np.sqrt(EI / m) / (2 * np.pi)


def discrete_bar_hz(k, wave_speed, h):
    """Exact eigenfrequency of a chain of 2-node consistent-mass bar elements (wavenumber k)."""
    c = np.cos(k * h)
    return np.sqrt(6.0 * wave_speed ** 2 / h ** 2 * (1 - c) / (2 + c)) / (2 * np.pi)


@pytest.fixture(scope="module")
def slender_modes():
    beam = simply_supported_beam(L, N_EL, SLENDER, STEEL)
    return beam, modal_analysis(beam.model, n_modes=50, deck_nodes=beam.deck_nodes)


def expected_by_class(n):
    m = STEEL.density * SLENDER.area
    h = L / N_EL
    torsion_speed = np.sqrt(STEEL.G * SLENDER.J / (STEEL.density * SLENDER.polar_inertia))
    axial_speed = np.sqrt(STEEL.E / STEEL.density)
    return {
        "vertical": bending_hz(n, STEEL.E * SLENDER.Iy, m),
        "lateral": bending_hz(n, STEEL.E * SLENDER.Iz, m),
        # fork supports at both ends: k = n pi / L; ux fixed at one end only: (2n-1) pi / 2L
        "torsional": discrete_bar_hz(n * np.pi / L, torsion_speed, h),
        "longitudinal": discrete_bar_hz((2 * n - 1) * np.pi / (2 * L), axial_speed, h),
    }


@pytest.mark.parametrize("mode_class, n, rtol", [
    ("vertical", 1, 1e-3), ("vertical", 2, 1e-3), ("vertical", 3, 1e-3),
    ("lateral", 1, 1e-3), ("lateral", 2, 1e-3),
    ("torsional", 1, 1e-8), ("torsional", 2, 1e-8),
    ("longitudinal", 1, 1e-8),
])
def test_classified_frequencies_match_closed_forms(slender_modes, mode_class, n, rtol):
    _, modal = slender_modes
    found = modal.frequencies_hz[modal.modes_of_class(mode_class)]
    assert found.size >= n, f"only {found.size} {mode_class} modes among {modal.mode_class}"
    assert found[n - 1] == pytest.approx(expected_by_class(n)[mode_class], rel=rtol)


def test_modes_mass_normalised_and_deterministic(slender_modes):
    beam, modal = slender_modes
    K, M = beam.model.assemble()
    gram = modal.phi.T @ (M @ modal.phi)
    assert np.allclose(gram, np.eye(modal.n_modes), atol=1e-9)
    stiff = modal.phi.T @ (K @ modal.phi)
    assert np.allclose(stiff, np.diag(modal.omega ** 2), rtol=1e-8,
                       atol=1e-8 * modal.omega[-1] ** 2)
    again = modal_analysis(beam.model, n_modes=50, deck_nodes=beam.deck_nodes)
    assert np.array_equal(again.phi, modal.phi)


def test_first_vertical_effective_mass_is_8_over_pi2(slender_modes):
    _, modal = slender_modes
    first_vertical = modal.modes_of_class("vertical")[0]
    m_total = STEEL.density * SLENDER.area * L
    assert modal.effective_mass[first_vertical, 2] == pytest.approx(8 / np.pi ** 2 * m_total,
                                                                    rel=1e-6)


def test_effective_masses_against_dense_eigen_solution():
    """Small model, every mode by a dense solver: the effective masses of the computed
    modes agree, their sum over ALL modes is (M r)_f^T M_ff^-1 (M r)_f (completeness of
    the M-orthonormal basis) and the total mass is rho A L."""
    beam = simply_supported_beam(L, 4, SLENDER, STEEL, rotary_inertia=True)
    model = beam.model
    K, M = model.assemble()
    free = model.free_dofs
    K_ff, M_ff = reduce(K, free).toarray(), reduce(M, free).toarray()
    values, vectors = scipy.linalg.eigh(K_ff, M_ff)
    n = free.size - 2
    modal = modal_analysis(model, n_modes=n)
    assert np.allclose(modal.omega ** 2, values[:n], rtol=1e-8)
    for d in range(3):
        r = np.zeros(model.n_dof)
        r[d::6] = 1.0
        load = (M @ r)[free]
        dense = (vectors.T @ load) ** 2
        assert np.allclose(modal.effective_mass[:, d], dense[:n], rtol=1e-7,
                           atol=1e-9 * dense.sum())
        assert dense.sum() == pytest.approx(load @ np.linalg.solve(M_ff, load), rel=1e-10)
        assert modal.total_mass[d] == pytest.approx(STEEL.density * SLENDER.area * L, rel=1e-12)
        assert dense.sum() <= modal.total_mass[d]


@pytest.mark.parametrize("damping", [RayleighDamping(), RayleighDamping(1, 3, 0.02, 0.04)])
def test_rayleigh_damping_hits_targets(slender_modes, damping):
    beam, modal = slender_modes
    modal = modal_analysis(beam.model, n_modes=8, damping=damping)
    assert modal.zeta[damping.mode_a - 1] == pytest.approx(damping.zeta_a, rel=1e-12)
    assert modal.zeta[damping.mode_b - 1] == pytest.approx(damping.zeta_b, rel=1e-12)
    K, M = beam.model.assemble()
    C = modal.rayleigh_alpha * M + modal.rayleigh_beta * K
    modal_c = modal.phi.T @ (C @ modal.phi)
    assert np.allclose(np.diag(modal_c), 2 * modal.zeta * modal.omega, rtol=1e-8)


def test_cutoff_frequency_keeps_every_mode_below_it(slender_modes):
    beam, full = slender_modes
    f_cut = 0.5 * (full.frequencies_hz[9] + full.frequencies_hz[10])
    modal = modal_analysis(beam.model, n_modes=None, f_max_hz=f_cut)
    assert modal.n_modes == 10
    assert modal.truncation.f_max_hz == f_cut
    assert np.allclose(modal.frequencies_hz, full.frequencies_hz[:10], rtol=1e-10)


def test_continuous_beam_first_mode_equals_single_span():
    """Equal spans: the first mode of a continuous beam equals the simply supported one."""
    beam = continuous_beam([L, L, L], N_EL, SLENDER, STEEL)
    modal = modal_analysis(beam.model, n_modes=12, deck_nodes=beam.deck_nodes)
    vertical = modal.frequencies_hz[modal.modes_of_class("vertical")]
    m = STEEL.density * SLENDER.area
    assert vertical[0] == pytest.approx(bending_hz(1, STEEL.E * SLENDER.Iy, m), rel=1e-3)


@pytest.mark.parametrize("rotary_inertia", [False, True])
@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_stocky_beam_euler_bernoulli_and_rayleigh_closed_forms(rotary_inertia, n):
    """Yang & Yau beam (r = 1.7 m on 25 m): without rotary inertia the Euler–Bernoulli
    frequencies; with it the simply supported Rayleigh beam,
    ω_n² = ω_EB,n² / (1 + (nπ r / L)²) (Rayleigh, Theory of Sound, sec. 186)."""
    beam = simply_supported_beam(25.0, 20, rotary_inertia=rotary_inertia)
    modal = modal_analysis(beam.model, n_modes=30, deck_nodes=beam.deck_nodes)
    section, material = beam.model.groups[0].section, beam.model.groups[0].material
    m = material.density * section.area
    f_eb = (n * np.pi / 25.0) ** 2 * np.sqrt(material.E * section.Iy / m) / (2 * np.pi)
    r2 = section.Iy / section.area
    expected = f_eb / np.sqrt(1 + (n * np.pi) ** 2 * r2 / 25.0 ** 2) if rotary_inertia else f_eb
    vertical = modal.frequencies_hz[modal.modes_of_class("vertical")]
    assert vertical[n - 1] == pytest.approx(expected, rel=1e-3)
