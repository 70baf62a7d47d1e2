"""Test-wide settings and shared fixtures.

* Caches go into a temporary folder, never into the user's home (so every session starts
  with a cold cache, as CI does; within a session the modal bases are computed once).
* The 25 m Yang & Yau beam and its modes for the solver tests.
* The paper's cases, each built once per session from its scenario file
  (``scenarios/paper_fig3_single.toml``, ``paper_fig3_ten.toml``) through the package's
  scenario API, and each (scenario, solver, options) run done once per session: the
  contract test, the cross-validation and the paper checks share them.

This folder (``tests/``) is on ``sys.path`` through this file (pytest's default
``prepend`` import mode), so the test modules import ``reference_solutions`` directly;
test file basenames are unique across the sub-folders. The package is imported inside the
paper fixtures, so a broken import fails the tests that need it, not the whole session.
"""
from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from threadpoolctl import threadpool_limits

from bridge_fem.arch import ArchBridge, build_arch_bridge
from bridge_fem.modal import modal_analysis
from bridge_fem.simple import simply_supported_beam

#: BLAS thread limit of a parallel worker (kept alive for the session)
_WORKER_BLAS_LIMIT: list[Any] = []


def pytest_configure(config: pytest.Config) -> None:
    """In a pytest-xdist worker, one BLAS thread: two workers on two cores must not each
    start a thread per core."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        _WORKER_BLAS_LIMIT.append(threadpool_limits(limits=1))


#: The scenario files of the repository.
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
#: The paper's cases (scenario file stems).
PAPER_CASES = ("paper_fig3_single", "paper_fig3_ten")


@pytest.fixture(autouse=True, scope="session")
def _private_cache_dir(tmp_path_factory):
    old = os.environ.get("VBI_CACHE_DIR")
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        # parallel workers (pytest-xdist, the default run) share one cache folder of the
        # run: cache entries are written atomically, so a basis one worker computed is
        # reused by the other
        folder = base.parent / "vbi-cache"
        folder.mkdir(exist_ok=True)
    else:
        folder = tmp_path_factory.mktemp("vbi-cache")
    os.environ["VBI_CACHE_DIR"] = str(folder)
    yield
    if old is None:
        os.environ.pop("VBI_CACHE_DIR", None)
    else:
        os.environ["VBI_CACHE_DIR"] = old


@pytest.fixture(scope="session")
def beam():
    """The 25 m Yang & Yau simply supported beam (soft: for sprung masses)."""
    return simply_supported_beam()


@pytest.fixture(scope="session")
def beam_modes(beam):
    """Every mode of the beam up to 200 Hz (5 % Rayleigh damping on modes 1, 2)."""
    return modal_analysis(beam.model, n_modes=None, f_max_hz=200.0, deck_nodes=beam.deck_nodes)


@pytest.fixture(scope="session")
def scenarios_dir() -> Path:
    return SCENARIOS


@pytest.fixture(scope="session")
def arch() -> ArchBridge:
    """The paper's arch bridge at its default parameters (the scenario files' bridge)."""
    return build_arch_bridge()


@pytest.fixture(scope="session")
def arch_modes_40hz(_private_cache_dir, arch):
    """Every mode of the arch up to 40 Hz (the quasi-static checks: the static deflections
    converge more slowly than the dynamic response, scenarios/validation/
    mode_convergence.py)."""
    from vbi_exudyn.io.cache import cached_modal_analysis

    return cached_modal_analysis(arch.model, n_modes=None, f_max_hz=40.0,
                                 deck_nodes=arch.deck_nodes.ravel(),
                                 half_width=0.5 * arch.params.width)


@pytest.fixture(scope="session")
def paper_scenario() -> Callable[[str], Any]:
    """``paper_scenario(name)``: the parsed ``scenarios/<name>.toml``."""
    from vbi_exudyn import load_scenario

    return lambda name: load_scenario(SCENARIOS / f"{name}.toml")


@pytest.fixture(scope="session")
def paper_problem(_private_cache_dir, paper_scenario) -> Callable[[str], Any]:
    """``paper_problem(name)``: the VBIProblem of ``scenarios/<name>.toml``, built once."""
    from vbi_exudyn import build_problem

    cache: dict[str, Any] = {}

    def get(name: str):
        if name not in cache:
            cache[name] = build_problem(paper_scenario(name))
        return cache[name]

    return get


@pytest.fixture(scope="session")
def paper_run(paper_scenario, paper_problem) -> Callable[..., Any]:
    """``paper_run(name, method, **overrides)``: ``paper_problem(name)`` solved by
    ``method`` with the scenario's options for it (its ``[solver.<method>]`` table, as
    ``vbi run`` does), ``overrides`` replacing some; each distinct call runs once."""
    from vbi_exudyn import solve

    cache: dict[tuple, Any] = {}

    def run(name: str, method: str, **overrides: Any):
        key = (name, method, tuple(sorted(overrides.items())))
        if key not in cache:
            options = dataclasses.replace(paper_scenario(name).solver_options(method),
                                          **overrides)
            cache[key] = solve(paper_problem(name), method, options=options)
        return cache[key]

    return run
