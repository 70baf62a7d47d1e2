"""bridge_fem: a small 3D finite-element package for railway bridges.

Six DOF per node in the order (ux, uy, uz, rx, ry, rz); SI units (m, kg, s, N, rad).
The FE core depends on numpy and scipy only; the output modules use meshio (``io``,
VTK) and matplotlib (``figures``), the cross-check ``validation.opensees`` uses openseespy
(optional). It never imports vbi_exudyn (checked by import-linter in CI).

Layout
------
``model``, ``sections``, ``assembly``, ``statics``, ``modal``
    the model builder, cross-sections and materials, assembly, static solves and mode
    checks, modal analysis; ``ritz``: static-correction (load-dependent Ritz) vectors
    appended to a truncated modal basis for loads along the rails;
    ``member_forces``: element end and section forces (static or by mode superposition);
``elements/``
    the element kernels: ``beam``, ``truss``, ``shell``;
``arch``, ``simple``
    the model generators: the paper's tied-arch bridge (data in ``data/*.toml``) and the
    simply supported / continuous beams;
``track``
    rail lines along the deck and their modal rail tables;
``io``, ``figures``
    output: VTK files for ParaView, PNG figures;
``atomic``
    atomic file output (also used by vbi_exudyn);
``validation/``
    the independent OpenSees model builder (optional dependency).

The generators and output modules stay at the top level instead of the
``generators/`` and ``output/`` sub-packages sketched in the design notes: there are only
four such modules, each well under 600 lines, and their import paths
(``bridge_fem.arch``, ``bridge_fem.simple``, ``bridge_fem.io``, ``bridge_fem.figures``) are
used by the scenarios, tests and vbi_exudyn. Moving them would keep the old paths alive
only as re-export shims, two names for every module, which costs more than the folder
grouping gains.
"""
from bridge_fem.errors import FEModelError
from bridge_fem.ritz import StaticCorrection, static_correction_basis
from bridge_fem.sections import BeamSection, Material, ShellSection, TrussSection

__all__ = ["FEModelError", "Material", "BeamSection", "ShellSection", "TrussSection",
           "StaticCorrection", "static_correction_basis"]
