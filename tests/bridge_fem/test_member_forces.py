"""Element end forces and section forces (bridge_fem.member_forces).

* the simply supported Yang & Yau beam under a point load: bending moment and shear at
  every node against the closed forms, from the static solution;
* the same by mode superposition with every mode of the model (static modal coordinates
  q_i = φ_iᵀ F / ω_i²) for the load at every node: the midspan moment influence line and
  the moment under the load;
* the arch: equilibrium of every free node (sum of the element end forces in global axes
  = the applied load), and the hanger forces against their geometric elongation;
* truss bars against closed forms.
"""
from __future__ import annotations

import numpy as np
import pytest

from bridge_fem.arch import arch_modal_analysis, build_arch_bridge
from bridge_fem.assembly import element_dofs
from bridge_fem.elements.shell import shell_matrices
from bridge_fem.errors import FEModelError
from bridge_fem.member_forces import (
    SECTION_COMPONENTS,
    beam_lengths,
    clamped_section_forces,
    element_at,
    element_end_forces,
    end_forces_to_global,
    modal_element_forces,
    modal_truss_axial_forces,
    section_forces,
    section_functionals,
    superpose,
    truss_axial_forces,
)
from bridge_fem.modal import modal_analysis
from bridge_fem.model import FEModel
from bridge_fem.sections import Material, TrussSection
from bridge_fem.simple import simply_supported_beam
from bridge_fem.statics import solve_static

N_EL = 40
SPAN = 25.0
P = 1.0e5  # downward point load [N]
RTOL = 0.005  # the brief's 0.5 %
MY, VZ = 4, 2  # indices in SECTION_COMPONENTS


@pytest.fixture(scope="module")
def ss_beam():
    return simply_supported_beam(SPAN, N_EL)


@pytest.fixture(scope="module")
def ss_modes(ss_beam):
    """Every mode ARPACK gives (n_free − 2): all 2·N_EL vertical-plane modes included."""
    model = ss_beam.model
    return modal_analysis(model, n_modes=model.free_dofs.size - 2,
                          deck_nodes=ss_beam.deck_nodes)


def _nodal_moments_and_shears(model, u):
    """Section My, Vz at every node: xi = 0 of the element to the right of the node (the
    last node: xi = 1 of the last element); shear just right of each node."""
    f = element_end_forces(model, "girder", None, u)
    s0, s1 = section_forces(f, 0.0), section_forces(f, 1.0)
    My = np.concatenate([s0[:, MY], s1[-1:, MY]])
    return My, s0[:, VZ], s1


def _point_load(model, node):
    F = np.zeros(model.n_dof)
    F[model.dof(node, "uz")] = -P
    return F


def _closed_form_moment(x, a):
    """Sagging moment [N m] of a simply supported span under P at a."""
    b = SPAN - a
    return np.where(x <= a, P * b * x / SPAN, P * a * (SPAN - x) / SPAN)


# ------------------------------------------------------------------------- statics
@pytest.mark.parametrize("load_node", [1, 7, 13, 20, 29, 39])
def test_static_moment_and_shear_closed_form(ss_beam, load_node):
    model = ss_beam.model
    u = solve_static(model, _point_load(model, load_node), check_mechanism=False)
    My, Vz, s1 = _nodal_moments_and_shears(model, u)
    x = model.nodes[:, 0]
    a = x[load_node]
    M_exact = _closed_form_moment(x, a)
    # sagging is My < 0 (local z up, positive-face convention)
    assert -My[load_node] == pytest.approx(P * a * (SPAN - a) / SPAN, rel=RTOL)
    np.testing.assert_allclose(-My, M_exact, rtol=RTOL, atol=RTOL * M_exact.max())
    # shear: −P b / L left of the load (upward left reaction, positive-face sign), P a / L right
    left, right = x[:-1] < a, x[:-1] >= a
    np.testing.assert_allclose(Vz[left], -P * (SPAN - a) / SPAN, rtol=RTOL)
    np.testing.assert_allclose(Vz[right], P * a / SPAN, rtol=RTOL)
    # the moment is continuous at the nodes and linear along the element (dMy/dx = Vz)
    np.testing.assert_allclose(s1[:-1, MY], My[1:-1], atol=1e-9 * P * SPAN)
    L = beam_lengths(model, "girder")
    np.testing.assert_allclose((s1[:, MY] - My[:-1]) / L, Vz, atol=1e-9 * P)
    mid = section_forces(element_end_forces(model, "girder", None, u), 0.5)[:, MY]
    np.testing.assert_allclose(mid, 0.5 * (My[:-1] + My[1:]), atol=1e-9 * P * SPAN)


# ------------------------------------------------------------- mode superposition
def test_all_vertical_modes_present(ss_modes):
    assert ss_modes.mode_class.count("vertical") == 2 * N_EL


def test_modal_superposition_moving_force(ss_beam, ss_modes):
    """A slowly moving force, at every node in turn: static modal coordinates."""
    model = ss_beam.model
    positions = np.arange(1, N_EL)  # the interior nodes
    F = np.zeros((positions.size, model.n_dof))
    F[np.arange(positions.size), model.dof(positions, "uz")] = -P
    q = F @ ss_modes.phi / ss_modes.omega**2  # (n_positions, n_modes), mass-normalised
    modal = modal_element_forces(model, "girder", None, ss_modes.phi)
    assert modal.shape == (ss_modes.n_modes, N_EL, 12)
    forces = superpose(modal, q)  # (n_positions, n_el, 12)
    assert forces.shape == (positions.size, N_EL, 12)
    x = model.nodes[:, 0]
    a = x[positions]
    mid = N_EL // 2
    M_mid = -section_forces(forces[:, mid], 0.0)[:, MY]
    np.testing.assert_allclose(M_mid, P * np.minimum(a, SPAN - a) / 2.0, rtol=RTOL)
    # the moment under the load: P a b / L
    M_under = -section_forces(forces[np.arange(positions.size), positions], 0.0)[:, MY]
    np.testing.assert_allclose(M_under, P * a * (SPAN - a) / SPAN, rtol=RTOL)


def test_truncated_basis_misses_the_moment(ss_beam, ss_modes):
    """With the first vertical mode only, the moment under a quarter-span load is off by
    more than the tolerance: the full-basis check above is not vacuous."""
    model = ss_beam.model
    first = ss_modes.modes_of_class("vertical")[:1]
    node = N_EL // 4
    q = ss_modes.phi[:, first].T @ _point_load(model, node) / ss_modes.omega[first] ** 2
    f = superpose(modal_element_forces(model, "girder", [node], ss_modes.phi[:, first]), q)
    a = model.nodes[node, 0]
    M = -section_forces(f, 0.0)[0, MY]
    assert abs(M / (P * a * (SPAN - a) / SPAN) - 1.0) > 5 * RTOL


@pytest.mark.parametrize("load_node", [10, 20])
def test_modal_forces_equal_static_forces(ss_beam, ss_modes, load_node):
    model = ss_beam.model
    F = _point_load(model, load_node)
    u = solve_static(model, F, check_mechanism=False)
    static = element_end_forces(model, "girder", None, u)
    modal = superpose(modal_element_forces(model, "girder", None, ss_modes.phi),
                      ss_modes.phi.T @ F / ss_modes.omega**2)
    np.testing.assert_allclose(modal, static, atol=1e-8 * np.abs(static).max())


def test_modal_forces_one_mode_shape_each(ss_beam, ss_modes):
    """The vectorised modal forces equal element_end_forces of each mode shape."""
    model = ss_beam.model
    chosen = np.array([3, 17, 0, 39])
    modal = modal_element_forces(model, "girder", chosen, ss_modes.phi[:, :5])
    for i in range(5):
        np.testing.assert_allclose(
            modal[i], element_end_forces(model, "girder", chosen, ss_modes.phi[:, i]),
            rtol=1e-12, atol=1e-12 * np.abs(modal[i]).max())


# ------------------------------------------------------------------------- arch
@pytest.fixture(scope="module")
def arch():
    return build_arch_bridge()


def _deck_load(bridge, case):
    model = bridge.model
    F = np.zeros(model.n_dof)
    i_mid = int(np.argmin(np.abs(bridge.x - 0.5 * bridge.params.span)))
    i_q = int(np.argmin(np.abs(bridge.x - 0.3 * bridge.params.span)))
    if case == "midspan_vertical":
        F[model.dof(bridge.midspan_node, "uz")] = -P
    elif case == "girder_quarter_vertical":
        F[model.dof(int(bridge.deck_nodes[i_q, 0]), "uz")] = -P
    else:  # lateral and vertical at a stringer line near midspan
        node = int(bridge.deck_line(bridge.rail_y[0][0])[i_mid])
        F[model.dof(node, "uz")] = -P
        F[model.dof(node, "uy")] = 0.2 * P
    return F


@pytest.fixture(scope="module", params=["midspan_vertical", "girder_quarter_vertical",
                                        "rail_lateral"])
def arch_case(request, arch):
    F = _deck_load(arch, request.param)
    return F, solve_static(arch.model, F, check_mechanism=False)


def _nodal_sum(model, u):
    """Σ over the elements of the forces on the elements at the nodes (global), (n_dof,),
    and the largest element force component (the scale)."""
    total = np.zeros(model.n_dof)
    scale = 0.0
    for g in model.groups:
        dofs = element_dofs(g.connectivity)
        if g.kind == "beam":
            glob = end_forces_to_global(model, g, None, element_end_forces(model, g, None, u))
        elif g.kind == "truss":
            N = truss_axial_forces(model, g, None, u)
            xyz = model.nodes[g.connectivity]
            n = (xyz[:, 1] - xyz[:, 0]) / np.linalg.norm(xyz[:, 1] - xyz[:, 0], axis=1)[:, None]
            glob = np.zeros((g.n_elements, 12))
            glob[:, 0:3], glob[:, 6:9] = -N[:, None] * n, N[:, None] * n
        else:  # shells: K_e u_e (no member-force output for them)
            s = g.section
            K, _ = shell_matrices(model.nodes[g.connectivity], s.thickness,  # type: ignore[attr-defined]
                                  g.material.E, g.material.nu, g.material.density)
            glob = np.einsum("nij,nj->ni", K, u[dofs])
        np.add.at(total, dofs, glob)
        scale = max(scale, float(np.abs(glob).max()))
    return total, scale


def test_arch_nodal_equilibrium(arch, arch_case):
    """At every free node the element end forces (global axes) sum to the applied load."""
    F, u = arch_case
    model = arch.model
    total, scale = _nodal_sum(model, u)
    free = model.free_dofs
    assert scale > 0.1 * P
    np.testing.assert_allclose(total[free], F[free], rtol=0, atol=1e-6 * scale)
    # at the supports the sum is the applied load plus the reaction: the vertical
    # reactions balance the applied vertical load
    fixed = model.fixed_dofs
    uz_fixed = fixed[fixed % 6 == 2]
    assert total[uz_fixed].sum() == pytest.approx(-F[2::6].sum(), rel=1e-6)


@pytest.mark.parametrize("group", ["girders", "stringers", "crossbeams", "ribs"])
def test_arch_beam_forces_internal_equilibrium(arch, arch_case, group):
    """Each loaded beam is in equilibrium: f_j = −f_i for the forces, and the end moments
    balance the couple of the shear (section force linear along the element)."""
    _, u = arch_case
    model = arch.model
    f = element_end_forces(model, group, None, u)
    L = beam_lengths(model, group)
    scale = np.abs(f).max()
    np.testing.assert_allclose(f[:, 6:9], -f[:, 0:3], atol=1e-7 * scale)
    # ΣM about end i (local): M_i + M_j + L x × F_j = 0
    Fj = f[:, 6:9]
    couple = np.stack([np.zeros_like(L), -L * Fj[:, 2], L * Fj[:, 1]], axis=1)
    np.testing.assert_allclose(f[:, 3:6] + f[:, 9:12] + couple, 0.0, atol=1e-7 * scale * L.max())


def test_arch_hanger_force_from_elongation(arch, arch_case):
    """N = E A ΔL / L with ΔL the change of the deformed length (geometric, at a tiny
    load factor so that the quadratic terms vanish)."""
    _, u = arch_case
    model = arch.model
    g = next(gr for gr in model.groups if gr.name == "suspenders")
    N = truss_axial_forces(model, g, None, u)
    eps = 1e-6  # linear: scale the displacements down, then back up
    xyz = model.nodes[g.connectivity]
    disp = eps * u.reshape(-1, 6)[g.connectivity, :3]
    d = xyz[:, 1] - xyz[:, 0]
    delta = disp[:, 1] - disp[:, 0]
    L0 = np.linalg.norm(d, axis=1)
    L1 = np.linalg.norm(d + delta, axis=1)
    # L1 − L0 = (L1² − L0²) / (L1 + L0), free of cancellation
    dL = (2.0 * np.einsum("ni,ni->n", d, delta) + np.einsum("ni,ni->n", delta, delta)) \
        / (L1 + L0)
    EA = g.material.E * g.section.area  # type: ignore[attr-defined]
    expected = EA * dL / L0 / eps
    assert np.abs(N).max() > 1e-3 * P
    np.testing.assert_allclose(N, expected, rtol=1e-5, atol=1e-5 * np.abs(N).max())


def test_arch_modal_path_is_vectorised_static_path(arch, arch_case):
    """modal_element_forces over several vectors = element_end_forces of each."""
    _, u = arch_case
    model = arch.model
    vectors = np.stack([u, 2.0 * u, -u], axis=1)
    chosen = np.array([0, 5, 100, 223])
    modal = modal_element_forces(model, "girders", chosen, vectors)
    one = element_end_forces(model, "girders", chosen, u)
    np.testing.assert_allclose(modal, np.stack([one, 2 * one, -one]), rtol=1e-12,
                               atol=1e-12 * np.abs(one).max())
    N = modal_truss_axial_forces(model, "suspenders", None, vectors)
    N1 = truss_axial_forces(model, "suspenders", None, u)
    np.testing.assert_allclose(N, np.stack([N1, 2 * N1, -N1]), rtol=1e-12,
                               atol=1e-12 * np.abs(N1).max())
    q = np.array([[1.0, 0.5, 0.0], [0.0, 0.0, 2.0]])
    np.testing.assert_allclose(superpose(N, q), np.stack([2 * N1, -2 * N1]), rtol=1e-12,
                               atol=1e-12 * np.abs(N1).max())


@pytest.fixture(scope="module")
def arch_modes(arch):
    return arch_modal_analysis(arch, n_modes=60)


@pytest.mark.slow
def test_arch_modal_forces_with_static_correction(arch, arch_modes, arch_case):
    """60 modes of the arch: the mode-displacement forces plus the forces of the static
    correction (the displacement the truncated basis misses) give the static forces; the
    modes alone do not (force convergence is slow)."""
    F, u = arch_case
    model = arch.model
    modes = arch_modes
    q = modes.phi.T @ F / modes.omega**2
    u_res = u - modes.phi @ q
    chosen = np.arange(0, 224, 7)
    static = element_end_forces(model, "girders", chosen, u)
    modal = superpose(modal_element_forces(model, "girders", chosen, modes.phi), q)
    corrected = modal + element_end_forces(model, "girders", chosen, u_res)
    np.testing.assert_allclose(corrected, static, atol=1e-8 * np.abs(static).max())
    N = truss_axial_forces(model, "suspenders", None, u)
    N_modal = superpose(modal_truss_axial_forces(model, "suspenders", None, modes.phi), q)
    N_corr = N_modal + truss_axial_forces(model, "suspenders", None, u_res)
    np.testing.assert_allclose(N_corr, N, atol=1e-8 * np.abs(N).max())
    assert np.abs(modal - static).max() > 1e-3 * np.abs(static).max()


# ------------------------------------------------------------------------- trusses
STEEL = Material(E=2.1e11, nu=0.3, density=7850.0)
AREA = 0.01


def _truss_model(nodes, bars):
    model = FEModel(np.asarray(nodes, dtype=float))
    model.add_trusses("bars", bars, TrussSection(AREA), STEEL)
    model.fix(np.arange(model.n_nodes), ("rx", "ry", "rz"))
    return model


@pytest.mark.parametrize("load", [1.0e5, -2.5e5])
def test_truss_single_bar_axial_load(load):
    """One bar along a skew axis (x–z plane), pinned at node 0, loaded along its axis at
    node 1: N = load (tension positive), elongation = N L / (E A)."""
    n = np.array([3.0, 0.0, 4.0]) / 5.0
    # node 1 would be free across the bar in the x–z plane (a mechanism), so a second
    # bar, perpendicular to the first and ending at a fixed node, holds it; it carries no
    # force under a load along the first bar
    model = _truss_model([[0, 0, 0], 5.0 * n, 5.0 * n + 2.0 * np.array([-n[2], 0, n[0]])],
                         [[0, 1], [2, 1]])
    model.fix([0, 2], "pinned")
    model.fix(1, ("uy",))
    F = np.zeros(model.n_dof)
    F[6:9] = load * n
    u = solve_static(model, F, check_mechanism=False)  # too few DOFs for the eigen check
    N = truss_axial_forces(model, "bars", None, u)
    np.testing.assert_allclose(N, [load, 0.0], rtol=1e-9, atol=1e-9 * abs(load))
    elongation = load * 5.0 / (STEEL.E * AREA)
    assert u[6:9] @ n == pytest.approx(elongation, rel=1e-9)


@pytest.mark.parametrize("direction,expected", [
    ("down", lambda s, c: (-P / (2 * s), -P / (2 * s))),
    ("right", lambda s, c: (P / (2 * c), -P / (2 * c))),
])
def test_truss_two_bar_v(direction, expected):
    """Two bars from the supports (±3, 0, 0) to the apex (0, 0, 4): apex load P down
    gives N = −P / (2 sin α) in both; P along +x gives ±P / (2 cos α)."""
    model = _truss_model([[-3, 0, 0], [3, 0, 0], [0, 0, 4]], [[0, 2], [1, 2]])
    model.fix([0, 1], "pinned")
    model.fix(2, ("uy",))
    F = np.zeros(model.n_dof)
    F[model.dof(2, "uz" if direction == "down" else "ux")] = -P if direction == "down" else P
    u = solve_static(model, F, check_mechanism=False)  # too few DOFs for the eigen check
    N = truss_axial_forces(model, "bars", None, u)
    sin_a, cos_a = 4.0 / 5.0, 3.0 / 5.0
    np.testing.assert_allclose(N, expected(sin_a, cos_a), rtol=1e-9)


# ------------------------------------------------------------------------- errors
def test_errors(ss_beam):
    model = ss_beam.model
    with pytest.raises(FEModelError, match="no element group"):
        element_end_forces(model, "nope", None, np.zeros(model.n_dof))
    with pytest.raises(FEModelError, match="expected truss"):
        truss_axial_forces(model, "girder", None, np.zeros(model.n_dof))
    with pytest.raises(FEModelError, match="does not exist"):
        element_end_forces(model, "girder", [N_EL], np.zeros(model.n_dof))
    with pytest.raises(FEModelError, match="displacements must have shape"):
        element_end_forces(model, "girder", None, np.zeros(7))
    with pytest.raises(FEModelError, match="xi must lie"):
        section_forces(np.zeros((3, 12)), 1.5)
    with pytest.raises(FEModelError, match="q must have shape"):
        superpose(np.zeros((4, 3, 12)), np.zeros((2, 5)))


# ----------------------------------------------------------- functionals, clamped term
def test_section_functionals_equal_section_forces(ss_beam):
    """The functional rows give what section_forces of the end forces give, for every
    component at several positions (a random displacement field)."""
    model = ss_beam.model
    u = np.random.default_rng(3).normal(size=model.n_dof)
    elements = np.repeat([0, 7, 39], 6)
    comps = list(SECTION_COMPONENTS) * 3
    for xi in (0.0, 0.3, 1.0):
        rows = section_functionals(model, "girder", elements, xi, comps)
        expected = section_forces(element_end_forces(model, "girder", [0, 7, 39], u), xi)
        np.testing.assert_allclose(rows(u), expected.ravel(), rtol=1e-12, atol=1e-6)


@pytest.mark.parametrize("x, y, element, xi", [(0.0, 0.0, 0, 0.0), (12.5, 0.0, 19, 1.0),
                                              (13.1, 2.0, 20, 0.96), (25.0, 0.0, 39, 1.0)])
def test_element_at_beam(ss_beam, x, y, element, xi):
    k, at = element_at(ss_beam.model, "girder", x, y)
    assert k == element
    assert at == pytest.approx(xi, abs=1e-9)


@pytest.mark.parametrize("component", ["My", "Vz", "Mz", "Vy", "N", "T"])
@pytest.mark.parametrize("load_node", [3, 10, 17])
def test_clamped_section_forces_against_fine_fe(component, load_node):
    """The clamped-beam element-load term against a clamped beam of 20 elements with the
    unit load at a node: every section (element ends) to 1e-9 of the largest value.
    The load in local y (Vy, Mz) is checked through the symmetric load in +Y."""
    ell, n_el = 2.0, 20
    x = np.linspace(0.0, ell, n_el + 1)
    model = FEModel(np.column_stack([x, np.zeros_like(x), np.zeros_like(x)]))
    beam = simply_supported_beam(SPAN, N_EL).model.groups[0]
    conn = np.column_stack([np.arange(n_el), np.arange(1, n_el + 1)])
    model.add_beams("beam", conn, beam.section, beam.material, (0.0, 0.0, 1.0))
    model.fix([0, n_el], "fixed")
    load = np.zeros(model.n_dof)
    in_y = component in ("Vy", "Mz")
    load[6 * load_node + (1 if in_y else 2)] = 1.0   # local y = global Y here
    u = solve_static(model, load)
    f = element_end_forces(model, "beam", None, u)
    c = SECTION_COMPONENTS.index(component)
    a = x[load_node]
    # sections at the ends of each element: xi = 0.5 avoids the jump of the shear
    for k in range(n_el):
        s = x[k] + 0.5 * (x[k + 1] - x[k])
        fe = section_forces(f[k:k + 1], 0.5)[0, c]
        closed = clamped_section_forces(ell, a, s, component)
        assert closed == pytest.approx(fe, abs=1e-9 * max(1.0, np.abs(f).max()))


def test_clamped_section_forces_outside_the_element_is_zero():
    assert np.all(clamped_section_forces(2.0, [-0.1, 2.1], 1.0, "My") == 0.0)
