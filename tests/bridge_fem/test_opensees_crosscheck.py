"""Modal cross-check against an independent FE code: OpenSees through openseespy.

Runs the package's OpenSees builder (:mod:`bridge_fem.validation.opensees`, the comparison
in :mod:`bridge_fem.validation.opensees_compare`) on four models — a skewed space frame with
offsets and point masses, a shell deck on eccentric girders, a truss + beam tied arch and
the paper's arch bridge — and requires that each of our first 20 global modes (class not
'local') is paired with an OpenSees mode (one-to-one, by MAC) with

* MAC >= 0.9 — mass-weighted with the convention-matched mass matrix (all DOFs), see the
  module docstring of ``bridge_fem.validation.opensees``. For a mode in a cluster of nearly repeated modes
  (our frequencies within 1 % of each other) the individual vectors are not defined and
  the subspace MAC (share of our mode in the span of the OpenSees modes of the cluster)
  must reach 0.9 instead;
* |f_OpenSees / f_ours - 1| <= 1 %, except for modes whose shell strain-energy share is at
  least SHELL_SHARE = 0.25, which get 2 %.

Why 2 % and why 0.25: both codes use MITC4 bending (identical matrices on the rectangular
decks used here), but different membranes and drilling terms (ours QM6 + Hughes–Brezzi,
OpenSees' bilinear membrane + its drilling term). Measured on single elements, the
membrane blocks differ by up to 4 % and the drilling blocks by 8 % (of the largest
entry). To first order a mode with shell-energy share s moves by δf/f ≈ ½ s ε, so with
ε ≤ 8 % a mode with s < 0.25 stays within 1 % whatever the shell difference, and is held
to 1 %; only modes with s >= 0.25 can legitimately exceed 1 % because of the shells.
The largest difference seen is the deck model's first torsional mode, 1.5 % at s = 0.47,
a fifth of whose strain energy sits in the (fictitious) drilling term, i.e. a mode that
depends on the drilling formulation (our f moves from 3.46 to 4.38 to 5.00 Hz for
drilling penalties 1e-4 G, G, 10 G). On the arch bridge every mode agrees to < 0.2 %.

Models without shells solve the same discrete problem in both codes, so they must agree
to round-off: frequency within 1e-6 and MAC >= 0.999.

Skipped only when openseespy is not installed. The arch bridge case is ``-m slow``.
"""
from __future__ import annotations

import importlib.util

import pytest

from bridge_fem.modal import modal_analysis
from bridge_fem.validation.examples import example
from bridge_fem.validation.opensees import (
    convention_matched_model,
    import_openseespy,
    opensees_modes,
)
from bridge_fem.validation.opensees_compare import compare_modes, shell_energy_fraction

# openseespy is an optional dependency (the test extra): skipped when it is not installed;
# installed but not loadable is an error, not a skip
if importlib.util.find_spec("openseespy") is None:
    pytest.skip("openseespy is not installed (pip install -e '.[test]')",
                allow_module_level=True)
import_openseespy()

N_GLOBAL = 20          # global modes that must match
N_OURS = 26            # our modes computed (room for 'local' modes among the first ones)
N_OPENSEES = 32        # OpenSees modes computed (room for order changes)
MAC_MIN = 0.9
FREQ_TOL = 0.01
SHELL_FREQ_TOL = 0.02
SHELL_SHARE = 0.25

#: The models; each entry is a ``bridge_fem.validation.examples.example`` name.
MODELS = [
    "frame",
    "deck",
    "truss-arch",
    # the arch bridge (13 038 DOF): by far the longest case (OpenSees band eigen solve)
    pytest.param("arch", marks=pytest.mark.slow),
]


def comparison(name: str, arch):
    """Our modes of the convention-matched model against OpenSees' (the arch bridge: the
    session's, tests/conftest.py)."""
    if name == "arch":
        model = arch.model
        kwargs = {"deck_nodes": arch.deck_nodes.ravel(), "half_width": 0.5 * arch.params.width}
    else:
        model, kwargs = example(name)
    matched = convention_matched_model(model)
    _, M = matched.assemble()
    ours = modal_analysis(matched, n_modes=N_OURS, **kwargs)
    theirs = opensees_modes(model, N_OPENSEES, mass=M)
    shell = shell_energy_fraction(matched, ours.phi)
    print(f"\n{name}: {model.n_dof} DOF")
    result = compare_modes(ours, theirs, mass=M, shell_fraction=shell)
    has_shells = any(g.kind == "shell" for g in model.groups)
    return result, has_shells


@pytest.mark.parametrize("name", MODELS)
def test_first_global_modes_match_opensees(name, arch):
    result, has_shells = comparison(name, arch)
    global_modes = [k for k, c in enumerate(result.classes) if c != "local"][:N_GLOBAL]
    assert len(global_modes) == N_GLOBAL, (
        f"only {len(global_modes)} global modes among our first {N_OURS}; raise N_OURS")
    failures = []
    for k in global_modes:
        tol = SHELL_FREQ_TOL if result.shell_fraction[k] >= SHELL_SHARE else FREQ_TOL
        if not has_shells:
            tol = 1e-6
        clustered = result.cluster_size(k) > 1
        mac = result.subspace_mac[k] if clustered else result.mac[k]
        mac_min = MAC_MIN if has_shells else 0.999
        if mac < mac_min or abs(result.diff[k]) > tol:
            failures.append(
                f"mode {k + 1} ({result.classes[k]}, {result.f_ours[k]:.4f} Hz): OpenSees "
                f"mode {result.match[k] + 1} at {result.f_theirs[k]:.4f} Hz, diff "
                f"{100 * result.diff[k]:+.3f} % (tolerance {100 * tol:g} %, shell share "
                f"{result.shell_fraction[k]:.2f}), {'subspace ' if clustered else ''}MAC "
                f"{mac:.3f} (min {mac_min})")
    assert not failures, "\n".join(failures)
