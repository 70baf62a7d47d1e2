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
from collections.abc import Callable, Sequence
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
from bridge_fem.ritz import static_correction_basis
from bridge_fem.simple import BeamBridge
from bridge_fem.track import ModalRailTable, RailFoundation, RailLine
from vbi_exudyn._util.files import atomic_path
from vbi_exudyn.errors import InputError

__all__ = ["cache_dir", "model_key", "cached_modal_analysis", "mode_class_options",
           "foundation_table_key", "cached_foundation_table", "cached_array"]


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
                          damping: BridgeDamping | None = None, static_correction: int = 0,
                          rails: Sequence[RailLine] = (),
                          static_correction_directions: Sequence[str] = ("vertical",),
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
    static_correction : int
        Number of static-correction vectors to append (:func:`bridge_fem.ritz.
        static_correction_basis`: the residual flexibility of the truncated modes under
        rail loads along ``rails``); 0 (default): the plain modal basis. The augmented
        basis is its own cache entry (the key adds the count, the rail nodes and heights
        and the directions); the plain basis it starts from is cached as without it.
    rails : sequence of RailLine
        The rail lines of the loads (required with ``static_correction``).
    static_correction_directions : sequence of {'vertical', 'lateral'}
        Rail load directions of the correction (default vertical forces).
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
        ``model`` is none of the three; ``static_correction`` not an integer >= 0, or
        given without ``rails``.

    Examples
    --------
    >>> import vbi_exudyn as vbi
    >>> arch = vbi.build_arch_bridge()
    >>> modes = vbi.cached_modal_analysis(arch, n_modes=12)  # doctest: +SKIP
    """
    model, classes = mode_class_options(model)
    options = {**classes, **options}
    damping = RayleighDamping() if damping is None else damping
    if (isinstance(static_correction, bool) or not isinstance(static_correction, (int, np.integer))
            or static_correction < 0):
        raise InputError(f"static_correction: must be an integer >= 0 (number of vectors), "
                         f"got {static_correction!r}")
    key_options = dict(options)

    def solve(solve_damping: BridgeDamping) -> ModalBridge:
        """The basis without the cache (the plain basis through it when correcting)."""
        if not static_correction:
            return modal_analysis(model, damping=solve_damping, **options)
        plain = cached_modal_analysis(model, use_cache, ModalDamping(0.0), **options)
        return static_correction_basis(
            model, plain, rails, int(static_correction), static_correction_directions,
            damping=solve_damping, lumped_mass=bool(options.get("lumped_mass", False))).bridge

    if static_correction:
        if not rails:
            raise InputError("rails: static_correction needs the rail lines of the loads")
        key_options.update(
            static_correction=int(static_correction),
            static_correction_directions=list(static_correction_directions),
            static_correction_rails=[[np.asarray(r.nodes).tolist(), r.rail_height]
                                     for r in rails])
    if not use_cache:
        return solve(damping)
    path = cache_dir() / f"modal-{model_key(model, **key_options)}.npz"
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
    modal = solve(ModalDamping(0.0))
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {"classes": list(modal.mode_class),
            "truncation": {f.name: getattr(modal.truncation, f.name)
                           for f in fields(ModalTruncation)}}
    with atomic_path(path, suffix=".npz") as tmp:
        np.savez(tmp, omega=modal.omega, phi=modal.phi,
                 effective_mass=modal.effective_mass, total_mass=modal.total_mass,
                 meta=json.dumps(meta))
    return modal.with_damping(damping)


#: version of the foundation-table entries (part of their key: a new layout misses)
_FOUNDATION_FORMAT = "rail-foundation-table 1"


def foundation_table_key(table: ModalRailTable, foundation: RailFoundation,
                         spacing: float | None = None) -> str:
    """SHA-256 of everything :meth:`ModalRailTable.on_foundation
    <bridge_fem.track.ModalRailTable.on_foundation>` depends on: the deck table (its node
    x [m] and its coefficients, i.e. the modal basis along the rail), the foundation's
    E I [N m²] and k [N/m²], the grid spacing [m] (None: the method's default), and the
    source of ``bridge_fem`` and the NumPy and SciPy versions (the code that computes
    it)."""
    import scipy

    h = hashlib.sha256()
    h.update(_FOUNDATION_FORMAT.encode())
    h.update(_source_digest().encode())
    h.update(f"numpy {np.__version__} scipy {scipy.__version__}".encode())
    for array in (np.asarray(table.x, dtype=float), np.asarray(table.coefficients)):
        h.update(repr((array.dtype.str, array.shape)).encode())
        h.update(np.ascontiguousarray(array).tobytes())
    h.update(json.dumps([float(foundation.bending_stiffness).hex(),
                         float(foundation.foundation_modulus).hex(),
                         None if spacing is None else float(spacing).hex()]).encode())
    return h.hexdigest()


def _load_foundation_table(path: Path, table: ModalRailTable) -> ModalRailTable | None:
    """The entry at ``path`` as a table of ``table``'s rail, or None when it is missing,
    unreadable or does not fit (then it is recomputed and replaced)."""
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            nodes = np.array(data["nodes"])
            coefficients = np.array(data["coefficients"])
    except Exception:  # noqa: BLE001 - any unreadable entry (empty: EOFError, truncated:
        return None    # BadZipFile, other layout: KeyError, ...) is recomputed
    n_columns = np.asarray(table.coefficients).shape[2]
    if (nodes.ndim != 1 or nodes.dtype != np.float64 or coefficients.dtype != np.float64
            or coefficients.shape != (nodes.size, 4, n_columns)):
        return None
    coefficients.setflags(write=False)
    return ModalRailTable(table.rail, coefficients, nodes)


def cached_foundation_table(table: ModalRailTable, foundation: RailFoundation,
                            spacing: float | None = None,
                            use_cache: bool = True) -> ModalRailTable:
    """The rail table seen through a rail foundation, ``table.on_foundation(foundation,
    spacing)`` (:meth:`bridge_fem.track.ModalRailTable.on_foundation`: the convolution
    of the deck's rail rows with the foundation's Green's function), through the on-disk
    cache: computed once per modal basis, rail, foundation and spacing, loaded by later
    runs (bit-identical: the stored float64 arrays).

    Cache location: :func:`cache_dir`, next to the modal bases; one
    ``rail-<SHA-256>.npz`` per entry, keyed by :func:`foundation_table_key` (the table's
    node x and coefficients, so a changed basis, rail or foundation parameter never
    returns a stale table). An unreadable entry is recomputed and replaced; a cache
    folder that cannot be written leaves the table computed and uncached.

    Parameters
    ----------
    table : ModalRailTable
        The deck's rail table (modal rows along one rail).
    foundation : RailFoundation
        Bending stiffness E I [N m²] and foundation modulus k [N/m²] of the rail.
    spacing : float, optional
        Target grid spacing [m] of the result (default: the method's).
    use_cache : bool
        False: compute without reading or writing the cache.

    Returns
    -------
    ModalRailTable
        Of ``table``'s rail, on the uniform grid of ``on_foundation``.

    Raises
    ------
    FEModelError
        As :meth:`~bridge_fem.track.ModalRailTable.on_foundation` (not a RailFoundation,
        a spacing that is not positive).
    """
    def compute() -> ModalRailTable:
        if spacing is None:
            return table.on_foundation(foundation)
        return table.on_foundation(foundation, spacing)

    if not use_cache or not isinstance(foundation, RailFoundation):
        return compute()
    path = cache_dir() / f"rail-{foundation_table_key(table, foundation, spacing)}.npz"
    loaded = _load_foundation_table(path, table)
    if loaded is not None:
        return loaded
    result = compute()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path, suffix=".npz") as tmp:
            np.savez(tmp, nodes=np.asarray(result.x, dtype=float),
                     coefficients=np.asarray(result.coefficients))
    except OSError:  # an unwritable cache costs the next run the convolution, no more
        pass
    return result


def cached_array(kind: str, key: str, compute: Callable[[], np.ndarray],
                 shape: tuple[int, ...] | None = None) -> np.ndarray:
    """A float64 array through the on-disk cache: ``<kind>-<key>.npy`` in
    :func:`cache_dir`, loaded if present and readable (and of ``shape`` if given), else
    ``compute()``, stored atomically and returned (a cache folder that cannot be written
    leaves it computed and uncached). Loading returns the stored bytes: bit-identical to
    computing.

    Parameters
    ----------
    kind : str
        Prefix of the file name (what the array is, e.g. ``"irregularity"``).
    key : str
        Hex digest of EVERYTHING the array depends on (the caller's responsibility: a
        key that misses an input returns stale arrays).
    compute : callable
        Computes the array (float64) on a miss.
    shape : tuple of int, optional
        The shape the array must have (an entry of another shape is recomputed).

    Returns
    -------
    numpy.ndarray
    """
    if not (kind.isidentifier() and all(c in "0123456789abcdef" for c in key) and key):
        raise InputError(f"cached_array: kind must be a name and key a hex digest, got "
                         f"{kind!r}, {key!r}")
    path = cache_dir() / f"{kind}-{key}.npy"
    if path.is_file():
        try:
            loaded = np.load(path, allow_pickle=False)
        except Exception:  # noqa: BLE001 - any unreadable entry is recomputed
            loaded = None
        if (isinstance(loaded, np.ndarray) and loaded.dtype == np.float64
                and (shape is None or loaded.shape == tuple(shape))):
            return loaded
    array = np.asarray(compute(), dtype=np.float64)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path, suffix=".npy") as tmp:
            np.save(tmp, array, allow_pickle=False)
    except OSError:  # an unwritable cache costs the next run the computation, no more
        pass
    return array
