"""OpenSees' Newmark transient on our mesh equals our condensed full-FE path (moving force).

A simply supported 30 m beam (24 elastic beam elements) crossed by one moving force at
250 km/h: our condensed solver on the full FE bridge (``bridge_model="fe"``) and OpenSees
(:func:`bridge_fem.validation.opensees_transient.opensees_newmark` on the model built by
``build_opensees_model``) integrate the same discrete equations — the same mesh (element
stiffness and consistent mass equal to round-off; the torsional-mass convention of the
two codes differs, but a force on the beam axis excites no torsion), the same Newmark
average-acceleration scheme and dt, the same Rayleigh damping, the same nodal loads (the
rail rows of our solver, ``moving_force_loads`` of the benchmark script). So the midspan
histories must agree to round-off: within 1e-10 of the peak at every step (measured:
8e-13 with each of OpenSees' system solvers BandSPD, ProfileSPD, SparseSYM, UmfPack).

Skipped only when openseespy is not installed.
"""
from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from repo_scripts import load_script

from bridge_fem.modal import RayleighDamping, modal_analysis
from bridge_fem.sections import BeamSection
from bridge_fem.simple import simply_supported_beam
from bridge_fem.validation.opensees import import_openseespy
from bridge_fem.validation.opensees_transient import opensees_newmark
from vbi_exudyn.problem import beam_problem
from vbi_exudyn.solvers import solve
from vbi_exudyn.vehicles.trains import AxleLoads

if importlib.util.find_spec("openseespy") is None:
    pytest.skip("openseespy is not installed (pip install -e '.[test]')",
                allow_module_level=True)
import_openseespy()

script = load_script("scenarios/benchmarks/opensees_moving_forces.py")

#: largest difference of the two midspan histories, relative to the peak
TOLERANCE = 1e-10


def test_opensees_newmark_equals_condensed_full_fe_on_a_beam():
    beam = simply_supported_beam(30.0, 24, section=BeamSection(area=1.0, Iy=60.0, Iz=80.0,
                                                               J=50.0, name="stiff"))
    modes = modal_analysis(beam.model, n_modes=None, f_max_hz=100.0,
                           deck_nodes=beam.deck_nodes)
    modes = modes.with_damping(RayleighDamping(1, 2, 0.02, 0.02))
    force = AxleLoads("one force", [0.0], [150e3])
    problem = beam_problem(beam, modes, force, 250 / 3.6, 1e-3, run_in=2.0, tail_time=0.1,
                           rail_foundation=None)
    assert np.isfinite(problem.bridge.rayleigh_alpha) and problem.bridge.rayleigh_beta > 0
    ours = solve(problem, "condensed", bridge_model="fe").bridge_point("midspan_uz")[0]
    dofs, loads = script.moving_force_loads(problem)
    run = opensees_newmark(beam.model, dofs, loads, problem.dt, problem.bridge.rayleigh_alpha,
                           problem.bridge.rayleigh_beta,
                           np.array([script.midspan_dof(problem)]))
    theirs = run.displacement[:, 0]
    assert theirs.shape == ours.shape
    peak = np.abs(ours).max()
    assert peak > 1e-4                       # the force did bend the beam
    assert np.abs(theirs - ours).max() <= TOLERANCE * peak
