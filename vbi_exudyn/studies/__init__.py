"""Studies: scenario files and what is run from them (the layer above solvers and viz).

``schema``         the scenario file format: TOML text → validated :class:`Scenario`
``build``          :func:`build_problem`: scenario → :class:`~vbi_exudyn.problem.VBIProblem`
``wind``           the scenario's wind as external loads of the problem
``run``            :func:`run_scenario` / :func:`solve_scenario` (through
                   :func:`vbi_exudyn.solvers.solve` with the scenario's solver options)
``outputs``        the standard outputs of a run (results.h5, summary.json, fig3.png)
``sweep_spec``     sweep files → the scenario text of every case
``sweep``          running a sweep (process pool, resume)
``sweep_summary``  case peaks, sweep.csv, sweep.json, fig5.png
``resonance``      predicted resonance speeds

The submodules are imported by name (``from vbi_exudyn.studies.schema import
load_scenario``) or through the front door (``from vbi_exudyn import load_scenario``).
"""
