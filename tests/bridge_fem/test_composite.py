"""Composite action through rigid end offsets: shell flange + eccentric beam web.

A cantilever T-beam: the flange is a strip of shell elements at z = 0, the web a beam
line whose centroid lies e below the flange mid-surface, attached to the flange's
centre-line nodes through end offsets (0, 0, -e). Its tip deflection under a tip load
must give the bending stiffness of the composite section (parallel-axis theorem),
E I = E [I_f + A_f z_f² + I_w + A_w z_w²] about the composite neutral axis, within 2 %.
Poisson's ratio is 0 so that the flange acts in plane stress exactly like a beam flange.
"""
import numpy as np
import pytest

from bridge_fem import BeamSection, Material, ShellSection
from bridge_fem.model import FEModel
from bridge_fem.statics import solve_static

E = 30e9
MATERIAL = Material(E=E, nu=0.0, density=2500.0, name="concrete")
LENGTH = 20.0
FLANGE_WIDTH = 2.0
FLANGE_T = 0.2
WEB_AREA = 0.3          # e.g. 0.3 m x 1.0 m web
WEB_I = 0.3 * 1.0 ** 2 / 12


def composite_EI(e):
    A_f, A_w = FLANGE_WIDTH * FLANGE_T, WEB_AREA
    I_f = FLANGE_WIDTH * FLANGE_T ** 3 / 12
    z_n = (A_w * (-e)) / (A_f + A_w)
    return E * (I_f + A_f * z_n ** 2 + WEB_I + A_w * (e + z_n) ** 2)


def tbeam_tip_deflection(e, n_x=40, n_y=4, with_flange=True):
    x = np.linspace(0, LENGTH, n_x + 1)
    y = np.linspace(-FLANGE_WIDTH / 2, FLANGE_WIDTH / 2, n_y + 1)
    X, Y = np.meshgrid(x, y, indexing="ij")
    nodes = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    index = np.arange(X.size).reshape(X.shape)
    model = FEModel(nodes)
    if with_flange:
        quads = np.stack([index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]],
                         axis=-1).reshape(-1, 4)
        model.add_shells("flange", quads, ShellSection(FLANGE_T), MATERIAL)
    centre = index[:, n_y // 2]
    web = BeamSection(area=WEB_AREA, Iy=WEB_I, Iz=WEB_I, J=WEB_I, name="web")
    model.add_beams("web", np.column_stack([centre[:-1], centre[1:]]), web, MATERIAL,
                    ref_vector=(0, 0, 1), offset_i=(0, 0, -e), offset_j=(0, 0, -e))
    model.fix(index[0], "fixed")
    if not with_flange:  # only the web line carries stiffness; hold the idle flange nodes
        idle = np.setdiff1d(np.arange(X.size), centre)
        model.fix(idle, "fixed")
    load = np.zeros(model.n_dof)
    tip = index[-1] if with_flange else index[-1, n_y // 2:n_y // 2 + 1]
    force = -1.0e3
    load[model.dof(tip, "uz")] = force / tip.size
    u = solve_static(model, load)
    return -u[model.dof(index[-1, n_y // 2], "uz")] / abs(force)


@pytest.mark.parametrize("e", [0.4, 0.8, 1.2])
def test_tbeam_bending_stiffness_matches_parallel_axis(e):
    flexibility = tbeam_tip_deflection(e)
    EI_fe = LENGTH ** 3 / (3 * flexibility)
    assert EI_fe == pytest.approx(composite_EI(e), rel=0.02)


def test_web_alone_offset_does_not_change_its_stiffness():
    """Without the flange the offset web bends about its own axis: E I_w exactly."""
    flexibility = tbeam_tip_deflection(0.8, with_flange=False)
    assert LENGTH ** 3 / (3 * flexibility) == pytest.approx(E * WEB_I, rel=1e-8)


def test_composite_is_much_stiffer_than_coincident_nodes():
    """The simplification the issue warns about: e = 0 loses most of the stiffness."""
    ratio = tbeam_tip_deflection(0.0) / tbeam_tip_deflection(0.8)
    assert ratio > 3.0
