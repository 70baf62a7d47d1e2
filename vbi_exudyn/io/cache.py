"""On-disk cache of the bridge set-up (modal basis), keyed by a hash of its inputs.

A sweep runs the same bridge many times; the eigen solution of the arch costs seconds to
tens of seconds, the time integration of one case about as much. The cache key is a
SHA-256 of everything the modal basis depends on: node coordinates, every element group
(kind, connectivity, section, material, orientation, offsets, mass options), point
masses, supports, the modal-analysis options, and the source code of ``bridge_fem``
itself (so a change of an element formulation invalidates old entries).

The damping is NOT part of the key: the mode shapes and frequencies do not depend on it,
and ζ, α, β are recomputed from the stored ω by the requested damping model on every load
(:meth:`bridge_fem.modal.ModalBridge.with_damping`), so a changed damping can never return a
stale ζ and a damping study reuses one eigen solution.

Location: ``$VBI_CACHE_DIR`` if set, else ``~/.cache/vbi-exudyn``. Entries are written
atomically (:func:`vbi_exudyn._util.files.atomic_path`, whose first write in the folder
removes the temporaries of killed writers); any entry that cannot be read — empty
(``EOFError``), truncated (``BadZipFile``), an old format (``KeyError``), anything else
raised while reading it — is recomputed and replaced, never an error.
"""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np

import bridge_fem
from bridge_fem.arch import ArchBridge
from bridge_fem.modal import (
    BridgeDamping,
    ModalBridge,
    ModalDamping,
    ModalTruncation,
    RayleighDamping,
    modal_analysis,
)
from bridge_fem.model import FEModel
from bridge_fem.simple import BeamBridge
from vbi_exudyn._util.files import atomic_path
from vbi_exudyn.errors import InputError

__all__ = ["cache_dir", "model_key", "cached_modal_analysis", "mode_class_options"]


def cache_dir() -> Path:
    """The cache folder: ``$VBI_CACHE_DIR`` if set, else ``~/.cache/vbi-exudyn`` (created
    on the first write)."""
    return Path(os.environ.get("VBI_CACHE_DIR", Path.home() / ".cache" / "vbi-exudyn"))


def _source_digest() -> str:
    h = hashlib.sha256()
    for path in sorted(Path(bridge_fem.__file__).parent.rglob("*.py")):
        h.update(path.read_bytes())
    return h.hexdigest()


def model_key(model: FEModel, **options: Any) -> str:
    """SHA-256 of a model and the modal-analysis options (``damping`` is ignored: the
    cached basis is re-damped on load, see the module docstring)."""
    options.pop("damping", None)
    h = hashlib.sha256()
    h.update(_source_digest().encode())
    h.update(np.ascontiguousarray(model.nodes).tobytes())
    for g in model.groups:
        h.update(repr((g.name, g.kind, g.section, g.material, g.rotary_inertia)).encode())
        for arr in (g.connectivity, g.ref_vector, g.offset_i, g.offset_j):
            if arr is not None:
                h.update(np.ascontiguousarray(arr).tobytes())
    nodes, values = model.point_masses()
    h.update(nodes.tobytes())
    h.update(values.tobytes())
    h.update(model.support_mask.tobytes())
    h.update(json.dumps({k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v)
                         for k, v in sorted(options.items())}, sort_keys=True).encode())
    return h.hexdigest()


def mode_class_options(model: FEModel | ArchBridge | BeamBridge
                       ) -> tuple[FEModel, dict[str, Any]]:
    """The FE model of ``model`` and the mode-classification options of its bridge for
    :func:`~bridge_fem.modal.modal_analysis`: the deck nodes, and for the arch half the
    deck width (none for a bare FE model). Scenario runs
    (:func:`vbi_exudyn.studies.build.build_bridge`) and :func:`cached_modal_analysis` both
    take them from here, so they share cache entries."""
    if isinstance(model, FEModel):
        return model, {}
    if isinstance(model, ArchBridge):
        return model.model, dict(deck_nodes=model.deck_nodes.ravel(),
                                 half_width=0.5 * model.params.width)
    if isinstance(model, BeamBridge):
        return model.model, dict(deck_nodes=model.deck_nodes)
    raise InputError(f"model: must be an FEModel, ArchBridge or BeamBridge, got "
                     f"{type(model).__name__}")


def cached_modal_analysis(model: FEModel | ArchBridge | BeamBridge, use_cache: bool = True,
                          damping: BridgeDamping | None = None,
                          **options: Any) -> ModalBridge:
    """The modes of a bridge (:func:`bridge_fem.modal.modal_analysis`) through the
    on-disk cache: the eigen solution is computed once per model and options, later calls
    (other scripts, sweep cases, scenario runs of the same bridge) load it.

    Cache location: ``$VBI_CACHE_DIR`` if that variable is set, else
    ``~/.cache/vbi-exudyn`` (:func:`cache_dir`); one ``modal-<SHA-256>.npz`` per entry,
    keyed by the model, the options and the source of ``bridge_fem`` (module docstring).
    Delete the folder to clear it; an unreadable entry is recomputed.

    Parameters
    ----------
    model : FEModel, ArchBridge or BeamBridge
        The FE model, or a bridge of :mod:`bridge_fem` (:func:`bridge_fem.arch.
        build_arch_bridge`, :func:`bridge_fem.simple.simply_supported_beam`, a beam
        file): its model, with the deck nodes (and for the arch half the deck width) for
        the mode classes, as a scenario run passes them (the same cache entry).
    use_cache : bool
        False: solve without reading or writing the cache.
    damping : BridgeDamping, optional
        Applied to the basis on every call (not part of the key); default
        :class:`~bridge_fem.modal.RayleighDamping`: ζ = 5 % on modes 1 and 2, the paper's.
    **options
        Of :func:`~bridge_fem.modal.modal_analysis`: ``n_modes`` (default 10),
        ``f_max_hz`` (every mode up to this frequency [Hz]), ``deck_nodes``,
        ``half_width`` [m] (given ones replace a bridge's), ``lumped_mass``.

    Returns
    -------
    ModalBridge
        Circular frequencies ω [rad/s], mass-normalised shapes Φ (Φᵀ M Φ = I:
        kg^-1/2 on translations, kg^-1/2 m^-1 on rotations), damping ratios ζ [-] and the
        mode classes.

    Raises
    ------
    FEModelError
        As :func:`~bridge_fem.modal.modal_analysis` (also for a damping that does not fit
        the basis, e.g. a Rayleigh mode number beyond it).
    InputError
        ``model`` is none of the three.

    Examples
    --------
    >>> import vbi_exudyn as vbi
    >>> arch = vbi.build_arch_bridge()
    >>> modes = vbi.cached_modal_analysis(arch, n_modes=12)  # doctest: +SKIP
    """
    model, classes = mode_class_options(model)
    options = {**classes, **options}
    damping = RayleighDamping() if damping is None else damping
    if not use_cache:
        return modal_analysis(model, damping=damping, **options)
    path = cache_dir() / f"modal-{model_key(model, **options)}.npz"
    if path.is_file():
        loaded = None
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                loaded = ModalBridge(
                    omega=data["omega"], phi=data["phi"], zeta=np.zeros_like(data["omega"]),
                    rayleigh_alpha=float("nan"), rayleigh_beta=float("nan"),
                    mode_class=tuple(meta["classes"]), effective_mass=data["effective_mass"],
                    total_mass=data["total_mass"], truncation=ModalTruncation(**meta["truncation"]))
        except Exception:  # noqa: BLE001 - any unreadable entry (empty: EOFError, truncated:
            loaded = None  # BadZipFile, old format: KeyError, ...) is recomputed below
        if loaded is not None:
            return loaded.with_damping(damping)
    # the basis is computed and stored undamped, then damped: a damping that does not fit
    # it (a Rayleigh mode beyond the basis) fails after the eigen solution was saved
    modal = modal_analysis(model, damping=ModalDamping(0.0), **options)
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {"classes": list(modal.mode_class),
            "truncation": {f.name: getattr(modal.truncation, f.name)
                           for f in fields(ModalTruncation)}}
    with atomic_path(path, suffix=".npz") as tmp:
        np.savez(tmp, omega=modal.omega, phi=modal.phi,
                 effective_mass=modal.effective_mass, total_mass=modal.total_mass,
                 meta=json.dumps(meta))
    return modal.with_damping(damping)
