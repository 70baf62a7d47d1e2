"""Results of a run: the container, its file, and what is computed from it.

``result``   :class:`~vbi_exudyn.results.result.SimulationResult` (frozen, named arrays,
             time axis 0, units in the field docs) and its
             :class:`~vbi_exudyn.results.result.Diagnostics`
``file``     the HDF5 file (``write_result``, ``read_result``)
``safety``   running-safety and comfort indices, contact events
``compare``  differences between two results (NRMSE, peaks)

Layer: below ``solvers`` (which build results) — the container must be importable by the
solvers, so it sits under them, not above as a post-processing step would.
"""
