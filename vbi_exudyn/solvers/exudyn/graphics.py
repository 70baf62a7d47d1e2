"""Graphics of the Exudyn model: bodies as boxes and cylinders, the bridge deformed by its
modal coordinates, the scene, and one rendered frame.

Drawing only: nothing here changes the equations. Exudyn draws what this module hands it
in the renderer (``vbi run --render``), in ``exudyn.interactive.SolutionViewer`` and in
images saved with :func:`render_frame`.

* **Vehicles** (31-DOF ``RigidBodyVehicle``; :func:`body_graphics`, in each body's frame):
  the car body is a box of the vehicle's ``length``, :data:`CARBODY_WIDTH` wide and
  :data:`CARBODY_HEIGHT` high, from the secondary suspension level up; a bogie is a box
  over its two wheelsets (``2 (half_wheelbase + 0.5)`` long, the primary springs' lateral
  spacing + 0.4 m wide, :data:`BOGIE_HEIGHT` high); a wheelset is two wheels of the
  wheel radius at ``± half_contact_spacing`` on an axle. These sizes are for the eye
  only; the vehicle data hold masses and inertias, not shapes. Sprung masses, moving
  forces and the ``vehicle_model='linear'`` switch have no body graphics.
* **Bridge** (:class:`DeckGraphics`, the ``graphicsDataUserFunction`` of the modal
  object): each frame it reads the modal coordinates q of the drawn configuration
  (``ConfigurationType.Visualization``: the current step in the renderer, the loaded step
  in the SolutionViewer) and draws the FE mesh at ``X + s Φ_t q``, with Φ_t the
  translational rows of the mode shapes and s the deformation scale
  (``ExudynOptions.deformation_scale``, stated in the scene): shells as triangles (each
  quad split in two), beams and trusses as polylines (consecutive elements of a group
  chained). A bridge without a mesh (an imported modal file) is drawn as its two rails
  from the rail tables.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import exudyn as exu
import exudyn.graphics as gfx
import numpy as np
from exudyn.rigidBodyUtilities import RotXYZ2RotationMatrix

from bridge_fem.assembly import DOF_PER_NODE
from vbi_exudyn.problem import VBIProblem
from vbi_exudyn.vehicles.parameters import VehicleParameters

__all__ = ["CARBODY_WIDTH", "CARBODY_HEIGHT", "BOGIE_HEIGHT", "body_graphics",
           "DeckGraphics", "configure_scene", "render_frame", "show_current_state"]

#: drawn car-body width and height [m] (typical of a high-speed car; not in the data)
CARBODY_WIDTH = 3.0
CARBODY_HEIGHT = 3.0
#: drawn bogie frame height [m]
BOGIE_HEIGHT = 0.4
#: drawn wheel width and axle radius [m]
_WHEEL_WIDTH, _AXLE_RADIUS = 0.14, 0.08
#: samples per rail line when a bridge without mesh is drawn from its rail tables
_RAIL_SAMPLES = 400

_COLOURS = {"carbody": [0.85, 0.87, 0.90, 1.0], "bogie": [0.25, 0.25, 0.28, 1.0],
            "wheel": [0.55, 0.10, 0.10, 1.0], "axle": [0.3, 0.3, 0.3, 1.0],
            "shell": [0.72, 0.72, 0.68, 1.0], "beam": [0.16, 0.36, 0.62, 1.0],
            "truss": [0.10, 0.10, 0.10, 1.0], "rail": [0.35, 0.2, 0.1, 1.0],
            "text": [0.0, 0.0, 0.0, 1.0]}


def body_graphics(vehicle: VehicleParameters, key: str) -> list[dict[str, Any]]:
    """Graphics data of one body of a 31-DOF vehicle, in the body frame (origin at its
    centre of mass, x forward, z up); sizes as in the module docstring [m].

    Parameters
    ----------
    vehicle : VehicleParameters
    key : str
        A body key of :data:`~vbi_exudyn.vehicles.dofs.BODY_KEYS` (``'carbody'``,
        ``'bogie1'``, ..., ``'wheelset4'``).
    """
    if key == "carbody":
        bottom = -vehicle.carbody_cg_above_secondary
        return [gfx.Brick([0.0, 0.0, bottom + 0.5 * CARBODY_HEIGHT],
                          [vehicle.length, CARBODY_WIDTH, CARBODY_HEIGHT],
                          color=_COLOURS["carbody"], addEdges=True)]
    if key.startswith("bogie"):
        size = [2.0 * (vehicle.half_wheelbase + 0.5),
                2.0 * vehicle.primary_lateral_half_spacing + 0.4, BOGIE_HEIGHT]
        return [gfx.Brick([0.0, 0.0, 0.0], size, color=_COLOURS["bogie"])]
    if key.startswith("wheelset"):
        b0, r = vehicle.half_contact_spacing, vehicle.wheel_radius
        parts = [gfx.Cylinder([0.0, -b0 - _WHEEL_WIDTH, 0.0], [0.0, 2 * (b0 + _WHEEL_WIDTH),
                                                               0.0],
                              _AXLE_RADIUS, color=_COLOURS["axle"])]
        for side in (1.0, -1.0):
            parts.append(gfx.Cylinder([0.0, side * b0 - 0.5 * _WHEEL_WIDTH, 0.0],
                                      [0.0, _WHEEL_WIDTH, 0.0], r, color=_COLOURS["wheel"],
                                      nTiles=24))
        return parts
    raise ValueError(f"key: not a body key, got {key!r}")


class DeckGraphics:
    """The bridge drawn deformed by its modal coordinates (module docstring).

    An instance is the ``graphicsDataUserFunction(mbs, itemNumber)`` of the bridge's
    ``ObjectGenericODE2``; :meth:`points` gives the drawn node positions for given q. The
    geometry (reference positions, translational rows of Φ, triangles, polylines) is
    gathered on the first drawing, so a run without a renderer does not pay for it.

    Parameters
    ----------
    problem : VBIProblem
    node : int
        Exudyn node number of the modal coordinates.
    scale : float
        Deformation scale s [-] (drawn displacement = s × computed displacement).
    """

    def __init__(self, problem: VBIProblem, node: int, scale: float) -> None:
        self.node, self.scale = int(node), float(scale)
        self._problem = problem
        self._ready = False

    def _gather(self) -> None:
        """Reference positions, Φ_t, triangles and polylines (once)."""
        if self._ready:
            return
        problem = self._problem
        model = problem.fe_model
        self._triangles: np.ndarray = np.zeros((0, 3), dtype=np.int64)
        self._polylines: list[tuple[np.ndarray, str]] = []
        if model is not None and problem.bridge.phi.shape[0] == model.n_dof:
            self.reference = np.asarray(model.nodes, dtype=float)
            dofs = (DOF_PER_NODE * np.arange(model.n_nodes)[:, None]
                    + np.arange(3)).reshape(-1)
            self._phi_t = np.ascontiguousarray(problem.bridge.phi[dofs])   # (3 n, n_modes)
            quads = [g.connectivity for g in model.groups if g.kind == "shell"]
            if quads:
                q4 = np.concatenate(quads)
                self._triangles = np.concatenate([q4[:, [0, 1, 2]], q4[:, [0, 2, 3]]])
            for g in model.groups:
                if g.kind != "shell":
                    self._polylines += [(chain, g.kind) for chain in _chains(g.connectivity)]
        else:     # no mesh: the two rails from their tables
            self._rails_only(problem)
        self._ready = True

    def _rails_only(self, problem: VBIProblem) -> None:
        track = problem.track
        rails = [(track.left, track.left_table)]
        if track.right is not track.left:
            rails.append((track.right, track.right_table))
        points, phi, start = [], [], 0
        for rail, table in rails:
            x = np.linspace(rail.x_start, rail.x_end, _RAIL_SAMPLES)
            rows = table.evaluate(x)
            points.append(np.column_stack([x, np.full_like(x, rail.y),
                                           np.full_like(x, rail.z)]))
            block = np.zeros((x.size, 3, rows.vertical.shape[1]))
            block[:, 1], block[:, 2] = rows.lateral, rows.vertical
            phi.append(block.reshape(3 * x.size, -1))
            self._polylines.append((np.arange(start, start + x.size), "rail"))
            start += x.size
        self.reference = np.concatenate(points)
        self._phi_t = np.concatenate(phi)

    def points(self, q: np.ndarray) -> np.ndarray:
        """Drawn node positions ``X + s Φ_t q`` [m], shape (n_nodes, 3)."""
        self._gather()
        u = (self._phi_t @ np.asarray(q, dtype=float)).reshape(-1, 3)
        return self.reference + self.scale * u

    def graphics(self, q: np.ndarray) -> list[dict[str, Any]]:
        """Exudyn graphics data of the bridge for modal coordinates q, with the
        deformation scale written below the bridge's start."""
        p = self.points(q)
        low = self.reference.min(axis=0)
        span = float(np.ptp(self.reference[:, 0]))
        out: list[dict[str, Any]] = [gfx.Text(
            [float(low[0]), float(low[1]), float(low[2]) - 0.08 * span],
            f"bridge deformation x {self.scale:g}", color=_COLOURS["text"])]
        if self._triangles.size:
            out.append(gfx.FromPointsAndTrigs(p, self._triangles, color=_COLOURS["shell"]))
        for chain, kind in self._polylines:
            out.append(gfx.Lines(p[chain], color=_COLOURS[kind]))
        return out

    def __call__(self, mbs: Any, item_number: int) -> list[dict[str, Any]]:
        q = mbs.GetNodeOutput(self.node, exu.OutputVariableType.Coordinates,
                              configuration=exu.ConfigurationType.Visualization)
        return self.graphics(np.asarray(q))


def _chains(connectivity: np.ndarray) -> list[np.ndarray]:
    """Node chains of line elements: consecutive elements sharing end and start node are
    joined into one polyline (as listed; no reordering)."""
    conn = np.asarray(connectivity)[:, :2]
    if conn.size == 0:
        return []
    breaks = np.flatnonzero(conn[1:, 0] != conn[:-1, 1]) + 1
    return [np.append(part[:, 0], part[-1, 1]) for part in np.split(conn, breaks)]


def configure_scene(SC: Any, problem: VBIProblem) -> None:
    """Visualisation settings of the scene: a perspective view from the side above the
    bridge, nodes, markers, loads and connectors hidden, a white background."""
    vs = SC.visualizationSettings
    vs.view0.scene.drawCoordinateSystem = False
    vs.view0.scene.drawWorldBasis = False
    vs.general.backgroundColor = [1.0, 1.0, 1.0, 1.0]
    vs.general.useGradientBackground = False
    vs.view0.window.globalFontSize = 14
    vs.nodes.show = False
    vs.markers.show = False
    vs.loads.show = False
    vs.connectors.show = False
    vs.openGL.lineWidth = 2
    vs.view0.camera.perspective = 0.4
    vs.view0.window.renderWindowSize = [1280, 720]
    # camera: from -y and above (Tait-Bryan x-y-z angles); the scene fitted to the bridge
    # and the train at the start
    vs.openGL.advanced.initialModelRotation = RotXYZ2RotationMatrix(
        [1.15, 0.0, -0.35]).tolist()
    vs.general.autoFitScene = True


def render_frame(SC: Any, path: str | Path, timeout: float = 10.0,
                 current: bool = True) -> np.ndarray:
    """Render the state of the (first) system of ``SC`` to a PNG file, the view fitted to
    the scene, and return the image as an (height, width, 3) uint8 array.

    Starts Exudyn's renderer (an OpenGL window: needs a display, e.g. Xvfb) if it is
    not running, and stops it again if it started it.

    Parameters
    ----------
    SC : exudyn.SystemContainer
    path : str or Path
        PNG file to write (".png" added if missing).
    timeout : float
        Seconds to wait for the renderer to start.
    current : bool
        Draw the current state (e.g. after a run; :func:`show_current_state`); False:
        the visualisation state as it was set (e.g. by ``exudyn.utilities.
        SetSolutionState(..., configuration=ConfigurationType.Visualization)``).
    """
    path = Path(path).with_suffix(".png")
    vs = SC.visualizationSettings
    vs.exportImages.saveImageFileName = str(path.with_suffix(""))
    vs.exportImages.saveImageFormat = "PNG"
    vs.exportImages.saveImageSingleFile = True
    vs.general.rendererStartupTimeout = int(1000 * timeout)   # [ms]
    if current:
        show_current_state(SC.GetSystem(0))
    started = not SC.renderer.IsActive()
    if started and not SC.renderer.Start():
        raise RuntimeError("Exudyn's renderer did not start (no display?)")
    try:
        SC.renderer.DoIdleTasks(0.05)
        SC.renderer.ZoomAll()
        for _ in range(3):
            SC.renderer.DoIdleTasks(0.05)
        image = np.asarray(SC.renderer.RedrawAndGetImage())
        SC.renderer.RedrawAndSaveImage()
    finally:
        if started:
            SC.renderer.Stop()
    return image


def show_current_state(mbs: Any) -> None:
    """Make the current state (coordinates and time) of ``mbs`` the one drawn."""
    sd = mbs.systemData
    current, shown = exu.ConfigurationType.Current, exu.ConfigurationType.Visualization
    sd.SetODE2Coordinates(sd.GetODE2Coordinates(configuration=current), configuration=shown)
    sd.SetODE2Coordinates_t(sd.GetODE2Coordinates_t(configuration=current),
                            configuration=shown)
    sd.SetTime(sd.GetTime(configurationType=current), configurationType=shown)
    mbs.SendRedrawSignal()
