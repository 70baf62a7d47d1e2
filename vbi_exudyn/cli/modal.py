"""``vbi modal``: modal table of a bridge, optionally written to VTK."""
from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bridge_fem.arch import arch_modal_analysis, build_arch_bridge, load_arch_parameters
from bridge_fem.io import write_mesh, write_modes
from bridge_fem.modal import modal_analysis
from bridge_fem.simple import continuous_beam, simply_supported_beam
from vbi_exudyn.errors import InputError

__all__ = ["add_parser", "command", "run_modal"]

_BRIDGES: dict[str, Callable[[], Any]] = {
    "simple": lambda: simply_supported_beam(),
    "continuous": lambda: continuous_beam([25.0, 25.0, 25.0]),
}

#: arch bridges by CLI name: the packaged defaults and their physical variant
_ARCHES: dict[str, Callable[[], Any]] = {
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
        raise InputError(f"--bridge: unknown bridge {bridge!r}; choose from "
                           f"{sorted(_ARCHES) + sorted(_BRIDGES)}")
    if n_modes < 1:
        raise InputError(f"--modes must be >= 1, got {n_modes}")
    if vtk_path is not None:
        vtk_file = Path(vtk_path)
        if vtk_file.suffix == "":
            vtk_file = vtk_file.with_suffix(".vtu")
        if vtk_file.suffix != ".vtu":
            raise InputError(f"--vtk {str(vtk_file)!r}: give a name ending in .vtu or no suffix")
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
        mesh = write_mesh(vtk_file, model)
        series = write_modes(mesh.with_name(mesh.stem + "_modes.pvd"), model, modal)
        text += f"\nwrote {mesh} and {series}"
    return text


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``vbi modal`` to the sub-command parsers."""
    modal = sub.add_parser("modal", help="print the modal table of a bridge")
    modal.add_argument("--bridge", default="arch",
                       choices=["arch", "arch-realistic", "simple", "continuous"],
                       help="the paper's arch (default; equivalent model fitted to the "
                            "paper's modes), the same arch with physical stiffness and "
                            "mass, or a benchmark beam bridge")
    modal.add_argument("--modes", type=int, default=20, help="number of modes (default 20)")
    modal.add_argument("--vtk", default=None, metavar="FILE",
                       help="write mesh (FILE.vtu) and mode shapes (FILE_modes.pvd series)")
    modal.set_defaults(func=command)


def command(args: argparse.Namespace) -> None:
    """Print the modal table (and write the VTK files with ``--vtk``)."""
    print(run_modal(bridge=args.bridge, n_modes=args.modes, vtk_path=args.vtk))
