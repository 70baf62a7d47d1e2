"""``vbi modal``: modal table of a bridge, optionally written to VTK."""
from __future__ import annotations

from pathlib import Path

from bridge_fem.arch import arch_modal_analysis, build_arch_bridge, load_arch_parameters
from bridge_fem.errors import FEModelError
from bridge_fem.io import write_mesh, write_modes
from bridge_fem.modal import modal_analysis
from bridge_fem.simple import continuous_beam, simply_supported_beam

_BRIDGES = {
    "simple": lambda: simply_supported_beam(),
    "continuous": lambda: continuous_beam([25.0, 25.0, 25.0]),
}

#: arch bridges by CLI name: the packaged defaults and their physical variant
_ARCHES = {
    "arch": lambda: load_arch_parameters(),
    "arch-realistic": lambda: load_arch_parameters().physical(),
}


def run_modal(bridge: str = "arch", n_modes: int = 20, vtk_path: str | None = None) -> str:
    """Modal analysis of a named bridge; returns the printed table.

    Parameters
    ----------
    bridge : {'arch', 'arch-realistic', 'simple', 'continuous'}
        'arch': the paper's steel-truss arch (bridge_fem.arch defaults, the equivalent
        model fitted to the paper's modes); 'arch-realistic': the same members with
        physical stiffness and mass (equivalent-model factors 1.0); 'simple': the
        25 m Yang & Yau simply supported beam; 'continuous': three 25 m spans of it.
    n_modes : int
        Modes to compute (>= 1).
    vtk_path : str, optional
        Write the mesh to this ``.vtu`` (suffix added if missing) and the mode shapes as
        a ``.pvd`` series beside it (``<stem>_modes.pvd``).
    """
    if bridge not in _BRIDGES and bridge not in _ARCHES:
        raise FEModelError(f"--bridge: unknown bridge {bridge!r}; choose from "
                           f"{sorted(_ARCHES) + sorted(_BRIDGES)}")
    if n_modes < 1:
        raise FEModelError(f"--modes must be >= 1, got {n_modes}")
    if vtk_path is not None:
        vtk_path = Path(vtk_path)
        if vtk_path.suffix == "":
            vtk_path = vtk_path.with_suffix(".vtu")
        if vtk_path.suffix != ".vtu":
            raise FEModelError(f"--vtk {str(vtk_path)!r}: give a name ending in .vtu or no suffix")
    if bridge in _ARCHES:
        arch = build_arch_bridge(_ARCHES[bridge]())
        model = arch.model
        modal = arch_modal_analysis(arch, n_modes=n_modes)
    else:
        beam = _BRIDGES[bridge]()
        model = beam.model
        modal = modal_analysis(model, n_modes=n_modes, deck_nodes=beam.deck_nodes,
                               half_width=beam.half_width)
    text = f"bridge: {bridge} ({model.n_dof} DOF, {model.n_nodes} nodes)\n"
    text += modal.table()
    if vtk_path is not None:
        mesh = write_mesh(vtk_path, model)
        series = write_modes(mesh.with_name(mesh.stem + "_modes.pvd"), model, modal)
        text += f"\nwrote {mesh} and {series}"
    return text
