"""Shared by the tests of the condensed solver's fast paths against its reference step
(``CondensedOptions(compiled=False)``): the two-vehicle beam problem they run and the
comparison of two results field by field."""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pytest

from bridge_fem.modal import modal_analysis
from bridge_fem.simple import simply_supported_beam
from vbi_exudyn.problem import VBIProblem, beam_problem
from vbi_exudyn.results.result import SimulationResult
from vbi_exudyn.track.irregularity import generate_irregularity
from vbi_exudyn.vehicles.trains import paper_train

#: The result fields compared (whole histories).
FIELDS = ("modal_displacement", "modal_velocity", "modal_acceleration",
          "bridge_displacement", "bridge_acceleration", "vehicle_displacement",
          "vehicle_acceleration", "wheel_normal_force", "wheelset_lateral_force",
          "carbody_acceleration")


def two_vehicles_on_beam() -> VBIProblem:
    """Two 31-DOF vehicles over a 30 m beam (FE: 20 elements, 8 modes) on an irregular
    track: contacts enter and leave the bridge (events), up to 24 rows on it."""
    beam = simply_supported_beam(30.0, 20)
    modes = modal_analysis(beam.model, n_modes=8, deck_nodes=beam.deck_nodes)
    irregularity = generate_irregularity("german_low", x_begin_m=-120.0, length_m=220.0,
                                         seed=5).with_run_in_ramp(-110.0, 30.0)
    return beam_problem(beam, modes, paper_train(2), speed=60.0, dt=1e-3, run_in=60.0,
                        irregularity=irregularity)


def assert_same_results(a: SimulationResult, b: SimulationResult, rtol: float,
                        values_rtol: float, field_rtol: Mapping[str, float] | None = None
                        ) -> None:
    """``a`` equals the reference ``b``: every field of :data:`FIELDS` within ``rtol`` of
    its peak (``field_rtol`` overrides per field), the drift within 1e-12 m, the same
    events and factorisations, the diagnostic values within ``values_rtol``."""
    field_rtol = {} if field_rtol is None else field_rtol
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        scale = max(float(np.abs(y).max()), 1e-300)
        np.testing.assert_allclose(x, y, rtol=0, atol=field_rtol.get(name, rtol) * scale,
                                   err_msg=name)
    np.testing.assert_allclose(a.constraint_drift, b.constraint_drift, rtol=0, atol=1e-12)
    assert a.diagnostics.events == b.diagnostics.events
    assert a.diagnostics.factorisations == b.diagnostics.factorisations
    for key, value in b.diagnostics.values.items():
        assert a.diagnostics.values[key] == pytest.approx(value, rel=values_rtol,
                                                          abs=1e-15), key
