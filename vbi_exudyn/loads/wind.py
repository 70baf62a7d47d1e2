"""Wind loads on the bridge deck, the arch ribs and the car bodies (quasi-steady).

The turbulent field u(t), w(t) comes from :mod:`vbi_exudyn.wind_field` (re-exported here).
This module turns the mean speed U and the fluctuations into

* distributed deck forces per unit length (steady + buffeting), then nodal load vectors
  on a node line of a :class:`bridge_fem.model.FEModel` (:func:`deck_wind_load`), their
  modal projection ``bridge_modal_force(t) = Φᵀ F(t)`` for a
  :class:`bridge_fem.modal.ModalBridge` (:func:`bridge_modal_force_function`), and an
  optional steady drag on the arch ribs (:func:`rib_drag_load`);
* steady side force, lift and rolling moment on every car body from the relative wind
  (:func:`vehicle_steady_forces`) and ``vehicle_force(t) -> (n_vehicles, 31)``
  (:func:`vehicle_force_function`),

ready for :class:`vbi_exudyn.problem.ExternalLoads`.

Sign convention (global axes of DESIGN.md)
------------------------------------------
The wind blows horizontally toward ``direction`` · Y (``direction`` = +1 by default: from
the −Y side toward +Y). Results are global components:

* drag (lateral force) F_y: along the wind, i.e. ``+direction`` · Y;
* lift F_z: +Z up;
* moment M_x: about +X (right-handed). The aerodynamic moment coefficient C_M and its
  slope follow the wind-tunnel convention: positive nose-up, i.e. the windward edge
  rises, with the angle of attack α positive nose-up (flow coming from below). Nose-up
  for wind toward +Y (windward edge at −Y) is a NEGATIVE rotation about +X, hence
  ``M_x = −direction · M_aero``. The vertical fluctuation w > 0 (upward) increases α by
  w / U for either direction.

Deck forces per unit length (data-sources.md "Wind"; the paper Sect. 3)
-----------------------------------------------------------------------
With q = ½ ρ U², B the reference width and H the reference depth:

* steady:  D = q H C_D,   L = q B C_L,   M = q B² C_M;
* buffeting:  D_b = q H (2 C_D u/U + C_D' w/U),
  L_b = q (B (2 C_L u/U + C_L' w/U) + H C_D w/U),
  M_b = q B² (2 C_M u/U + C_M' w/U),

defaults C_D, C_L, C_M = 1.18, 0.12, 0.21 and C_D', C_L', C_M' = 0, 0, 3.70 [1/rad]
(the paper, after Xu, Zhang & Xia 2004). Reference lengths: C_D is referred to H (as
the steady drag of data-sources.md), C_L and C_M to B. data-sources.md writes the
buffeting drag with B (``½ρU²B(2 C_D u/U + …)``) and ``(C_L' + C_D)`` in the lift; that
is the usual form when ALL coefficients are referred to B. With an H-referred C_D taken
literally it would make the drag fluctuation from u equal to (B/H) · 2 D u/U instead of
the quasi-steady 2 D u/U (a factor 6.5 for B = 16 m, H = 2.45 m), so here every drag
term uses H; with H = B the two forms coincide. The −C_L w/U term of some drag
buffeting formulas is not included (as in data-sources.md). Self-excited forces are
neglected (the paper, Sect. 3). Quasi-steady: no aerodynamic admittance.

Nodal loads on a node line (:class:`LineLoadMap`)
-------------------------------------------------
The distributed load along a line of nodes (ordered by increasing x) is interpolated
linearly between the nodal values q_i and distributed on the nodes

* ``distribution="linear"`` (default): F_i = ∫ q N_i ds with the linear hat functions
  N_i along the line (per element of length h: h(2q_a + q_b)/6 and h(q_a + 2q_b)/6);
  no nodal moments. The resultant force AND the resultant moment about any point equal
  those of the piecewise-linear distributed load exactly (Σ N_i = 1, Σ N_i r_i = r).
  This suits the shell deck of the arch model, whose node lines are not beams.
* ``distribution="hermite"``: the beam-consistent load of a 2-node Euler–Bernoulli
  element for the load component perpendicular to the element axis e (forces
  h(7q_a + 3q_b)/20, h(3q_a + 7q_b)/20, end moments h²(3q_a + 2q_b)/60 (e × d) and
  −h²(2q_a + 3q_b)/60 (e × d), d the load direction) and the linear rule for the axial
  component: the work-equivalent load of a girder line of beam elements. Its resultant
  force and moment are also exact.

The distributed torque m_x is always spread with the linear rule onto the rx DOFs. Loads
on supported DOFs are kept in the vector (they go into the reactions; Φ is zero there).

Vehicle forces (:func:`vehicle_steady_forces`)
----------------------------------------------
Relative wind on a vehicle running at v through a cross wind U: V_R² = U² + v², yaw angle
β = atan(U / v). Steady side force F_S = ½ ρ V_R² A C_S (along the wind), lift
F_L = ½ ρ V_R² A C_L (+Z), rolling moment M_R = ½ ρ V_R² A h C_R overturning toward
the leeward side, with the paper's C_S, C_L, C_R = 0.30, 0.25, 0.30 (Xu, Zhang & Xia
2004), A and h the vehicle's ``wind_reference_area`` / ``wind_reference_height``
(:class:`vbi_exudyn.vehicle.VehicleParameters`). A coefficient may instead be a function
of β [rad]. They act at the car-body centre of mass as generalised forces on the car-body
y, z and roll DOFs; roll φ is about +x with the +y side going up, so overturning toward
+Y (wind toward +Y) is a negative roll moment: ``M_φ = −direction · M_R``. U = 0 means no
wind: all vehicle forces are zero (constant coefficients would otherwise give a side force
½ ρ v² A C_S from the train's own speed; a β-dependent coefficient with C(0) = 0 is the
physical remedy).

Exposure: by default only the part of the car body over the bridge is loaded (force ×
the fraction of the car length between the bridge ends, so the load ramps on over one
car length); ``exposure="centre"`` switches it on fully while the centre is on the
bridge; ``on_approach=True`` also loads the vehicles before the bridge.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Union

import numpy as np

from vbi_exudyn.datafile import check_number
from vbi_exudyn.errors import InputError
from vbi_exudyn.vehicle import N_DOF_VEHICLE, VehicleParameters, dof_index
from vbi_exudyn.wind_field import (DEFAULT_COHERENCE_DECAY, DEFAULT_DECK_HEIGHT,
                                   U_SPECTRA, W_SPECTRA, WindField, WindFieldSettings,
                                   WindProfile, band_variance, davenport_coherence,
                                   davenport_factor, friction_velocity_from_intensity,
                                   friction_velocity_log_law, generate_wind_field,
                                   points_along, spectrum, variance_ratio)

__all__ = [
    "AIR_DENSITY",
    "PAPER_DECK_WIDTH",
    "DEFAULT_DECK_DEPTH",
    "DeckAerodynamics",
    "DeckForces",
    "deck_steady_forces",
    "deck_buffeting_forces",
    "LineLoadMap",
    "line_load_map",
    "LineWindLoad",
    "deck_wind_load",
    "rib_drag_load",
    "ModalWindForce",
    "bridge_modal_force_function",
    "VehicleAerodynamics",
    "VehicleWindForces",
    "vehicle_steady_forces",
    "exposed_fraction",
    "VehicleWindForce",
    "vehicle_force_function",
    "carbody_centre_function",
    # re-exported from vbi_exudyn.wind_field
    "WindField",
    "WindFieldSettings",
    "WindProfile",
    "generate_wind_field",
    "points_along",
    "spectrum",
    "band_variance",
    "variance_ratio",
    "friction_velocity_from_intensity",
    "friction_velocity_log_law",
    "davenport_coherence",
    "davenport_factor",
    "U_SPECTRA",
    "W_SPECTRA",
    "DEFAULT_COHERENCE_DECAY",
    "DEFAULT_DECK_HEIGHT",
]

#: Air density [kg/m³] (ISA sea level, 15 °C).
AIR_DENSITY = 1.225
#: The paper's bridge width [m] (deck reference width B).
PAPER_DECK_WIDTH = 16.0
#: Default deck reference depth H [m]: girder depth 2.2 m + slab 0.25 m of
#: bridge_fem/data/arch_default.toml — an estimate of the deck's projected depth (the paper
#: gives no value).
DEFAULT_DECK_DEPTH = 2.45


def _number(value, rule: str, name: str) -> float:
    if isinstance(value, bool):
        raise InputError(f"{name}: must be a number, got {value!r}")
    return check_number(value, rule, name)


def _direction(direction) -> int:
    if isinstance(direction, bool) or direction not in (1, -1):
        raise InputError(f"direction: must be +1 (wind toward +Y) or -1 (toward -Y), "
                         f"got {direction!r}")
    return int(direction)


def _freeze(array) -> np.ndarray:
    array = np.ascontiguousarray(array, dtype=float)
    array.setflags(write=False)
    return array


# ----------------------------------------------------------------------------- deck forces
@dataclass(frozen=True)
class DeckAerodynamics:
    """Quasi-steady aerodynamic data of the deck section.

    Parameters
    ----------
    width : float
        Reference width B [m] (lift and moment), > 0. Default the paper's 16 m.
    depth : float
        Reference depth H [m] (drag), > 0. Default :data:`DEFAULT_DECK_DEPTH` (estimate).
    drag, lift, moment : float
        C_D, C_L, C_M at zero angle of attack [-] (paper: 1.18, 0.12, 0.21).
    drag_slope, lift_slope, moment_slope : float
        dC/dα at α = 0 [1/rad] (paper: 0, 0, 3.70).
    air_density : float
        ρ [kg/m³], > 0.
    """

    width: float = PAPER_DECK_WIDTH
    depth: float = DEFAULT_DECK_DEPTH
    drag: float = 1.18
    lift: float = 0.12
    moment: float = 0.21
    drag_slope: float = 0.0
    lift_slope: float = 0.0
    moment_slope: float = 3.70
    air_density: float = AIR_DENSITY

    def __post_init__(self) -> None:
        for key in ("width", "depth", "air_density"):
            object.__setattr__(self, key, _number(getattr(self, key), "positive",
                                                  f"deck.{key}"))
        for key in ("drag", "lift", "moment", "drag_slope", "lift_slope", "moment_slope"):
            object.__setattr__(self, key, _number(getattr(self, key), "finite",
                                                  f"deck.{key}"))


@dataclass(frozen=True)
class DeckForces:
    """Deck forces per unit length in global components (see the module docstring).

    Attributes
    ----------
    lateral : float or array
        F_y [N/m] (drag; along the wind).
    vertical : float or array
        F_z [N/m] (lift; +Z up).
    torsion : float or array
        M_x [N m/m] (about +X).
    """

    lateral: Union[float, np.ndarray]
    vertical: Union[float, np.ndarray]
    torsion: Union[float, np.ndarray]


def deck_steady_forces(mean_speed: float, aerodynamics: DeckAerodynamics | None = None,
                       direction: int = 1) -> DeckForces:
    """Steady drag, lift and moment per unit length from the mean speed.

    Parameters
    ----------
    mean_speed : float
        U at deck height [m/s], >= 0.
    aerodynamics : DeckAerodynamics, optional
        Default: the paper's coefficients, B = 16 m, H = 2.45 m.
    direction : {+1, -1}
        The wind blows toward ``direction`` · Y.

    Returns
    -------
    DeckForces
        F_y = s ½ρU²H C_D [N/m], F_z = ½ρU²B C_L [N/m], M_x = −s ½ρU²B² C_M [N m/m].
    """
    a = DeckAerodynamics() if aerodynamics is None else aerodynamics
    u = _number(mean_speed, "nonnegative", "mean_speed")
    s = _direction(direction)
    q = 0.5 * a.air_density * u * u
    return DeckForces(lateral=s * q * a.depth * a.drag, vertical=q * a.width * a.lift,
                      torsion=-s * q * a.width ** 2 * a.moment)


def _buffeting_coefficients(mean_speed: float, a: DeckAerodynamics, s: int) -> np.ndarray:
    """(3, 2) array: rows F_y, F_z, M_x per unit u and per unit w [N/m per m/s]."""
    if mean_speed == 0.0:
        return np.zeros((3, 2))
    q_over_u = 0.5 * a.air_density * mean_speed  # ½ ρ U² / U
    b, h = a.width, a.depth
    return np.array([
        [s * q_over_u * h * 2.0 * a.drag, s * q_over_u * h * a.drag_slope],
        [q_over_u * b * 2.0 * a.lift, q_over_u * (b * a.lift_slope + h * a.drag)],
        [-s * q_over_u * b * b * 2.0 * a.moment, -s * q_over_u * b * b * a.moment_slope],
    ])


def deck_buffeting_forces(mean_speed: float, u, w, aerodynamics: DeckAerodynamics | None = None,
                          direction: int = 1) -> DeckForces:
    """Buffeting forces per unit length from the fluctuations u, w (linear in u, w).

    Parameters
    ----------
    mean_speed : float
        U [m/s], >= 0 (U = 0 gives zero).
    u, w : float or array
        Along-wind (positive downwind) and vertical (positive up) fluctuations [m/s].
    aerodynamics : DeckAerodynamics, optional
    direction : {+1, -1}

    Returns
    -------
    DeckForces
        Arrays shaped like ``u`` and ``w`` (broadcast) [N/m, N/m, N m/m].
    """
    a = DeckAerodynamics() if aerodynamics is None else aerodynamics
    k = _buffeting_coefficients(_number(mean_speed, "nonnegative", "mean_speed"), a,
                                _direction(direction))
    u = np.asarray(u, dtype=float)
    w = np.asarray(w, dtype=float)
    return DeckForces(lateral=k[0, 0] * u + k[0, 1] * w, vertical=k[1, 0] * u + k[1, 1] * w,
                      torsion=k[2, 0] * u + k[2, 1] * w)


# ----------------------------------------------------------------------------- nodal loads
@dataclass(frozen=True, eq=False)
class LineLoadMap:
    """Linear map from nodal values of distributed loads on a node line to nodal loads.

    ``F[dofs] = lateral @ q_y + vertical @ q_z + torsion @ m_x`` with q_y, q_z [N/m] and
    m_x [N m/m] the distributed loads at the line's nodes (linear in between).

    Attributes
    ----------
    nodes : (n,) int array
        FE nodes of the line, x strictly increasing.
    positions : (n, 3) array
        Their coordinates [m].
    dofs : (k,) int array
        Global DOFs that receive load.
    lateral, vertical, torsion : (k, n) arrays
        [m] for forces, [m²] for the hermite end moments.
    distribution : {"linear", "hermite"}
    n_dof : int
        Size of the model's DOF vector.
    """

    nodes: np.ndarray
    positions: np.ndarray
    dofs: np.ndarray
    lateral: np.ndarray
    vertical: np.ndarray
    torsion: np.ndarray
    distribution: str
    n_dof: int

    @property
    def x(self) -> np.ndarray:
        """Node positions along X [m]."""
        return self.positions[:, 0]

    @property
    def length(self) -> float:
        """Length of the line (sum of the element lengths) [m]."""
        return float(np.linalg.norm(np.diff(self.positions, axis=0), axis=1).sum())

    def loads(self, q_y=0.0, q_z=0.0, m_x=0.0) -> np.ndarray:
        """Nodal loads on :attr:`dofs` [N, N m] from nodal values (broadcast to (n,))."""
        n = self.nodes.size
        q_y, q_z, m_x = (np.broadcast_to(np.asarray(v, dtype=float), (n,))
                         for v in (q_y, q_z, m_x))
        return self.lateral @ q_y + self.vertical @ q_z + self.torsion @ m_x

    def vector(self, q_y=0.0, q_z=0.0, m_x=0.0) -> np.ndarray:
        """The full nodal load vector (n_dof,) [N, N m] in global DOF numbering."""
        out = np.zeros(self.n_dof)
        np.add.at(out, self.dofs, self.loads(q_y, q_z, m_x))
        return out


def _line_nodes(model, nodes) -> tuple[np.ndarray, np.ndarray]:
    nodes = np.asarray(nodes)
    if nodes.ndim != 1 or nodes.size < 2 or not np.issubdtype(nodes.dtype, np.integer):
        raise InputError("nodes: give a 1-D integer array of at least two node indices")
    if nodes.min() < 0 or nodes.max() >= model.n_nodes:
        raise InputError(f"nodes: indices must lie in 0..{model.n_nodes - 1}")
    xyz = np.asarray(model.nodes, dtype=float)[nodes]
    if not np.all(np.diff(xyz[:, 0]) > 0):
        raise InputError("nodes: must be ordered along the line with x strictly increasing "
                         "(spacing > 0)")
    return nodes.astype(np.int64), xyz


def line_load_map(model, nodes, distribution: str = "linear") -> LineLoadMap:
    """Consistent nodal-load map of a node line (rules in the module docstring).

    Parameters
    ----------
    model : bridge_fem.model.FEModel
    nodes : (n,) int array
        Node indices along the line, x strictly increasing (e.g. ``ArchBridge.deck_line(0.0)``).
    distribution : {"linear", "hermite"}

    Returns
    -------
    LineLoadMap
    """
    if distribution not in ("linear", "hermite"):
        raise InputError(f"distribution: must be 'linear' or 'hermite', got {distribution!r}")
    nodes, xyz = _line_nodes(model, nodes)
    n = nodes.size
    seg = np.diff(xyz, axis=0)
    h = np.linalg.norm(seg, axis=1)
    e = seg / h[:, None]
    a, b = np.arange(n - 1), np.arange(1, n)
    maps = {}
    for key, d in (("lateral", np.array([0.0, 1.0, 0.0])), ("vertical", np.array([0.0, 0.0, 1.0])),
                   ("torsion", None)):
        m = np.zeros((n, 6, n))  # node, local DOF, nodal value index
        lin_aa, lin_ab = h / 3.0, h / 6.0
        if d is None:  # distributed moment about X → rx, linear rule
            for (i, j, c) in ((a, a, lin_aa), (a, b, lin_ab), (b, a, lin_ab), (b, b, lin_aa)):
                np.add.at(m, (i, 3, j), c)
        else:
            axial = (e @ d)[:, None] * e  # (n_el, 3)
            perp = d[None, :] - axial
            if distribution == "linear":
                perp_w = (lin_aa, lin_ab, lin_ab, lin_aa)
            else:
                perp_w = (7 * h / 20, 3 * h / 20, 3 * h / 20, 7 * h / 20)
            lin_w = (lin_aa, lin_ab, lin_ab, lin_aa)
            for (i, j), cp, cl in zip(((a, a), (a, b), (b, a), (b, b)), perp_w, lin_w):
                for comp in range(3):
                    np.add.at(m, (i, comp, j), cp * perp[:, comp] + cl * axial[:, comp])
            if distribution == "hermite":
                exd = np.cross(e, d)  # (n_el, 3)
                hh = h * h / 60.0
                for (i, j), c in (((a, a), 3 * hh), ((a, b), 2 * hh), ((b, a), -2 * hh),
                                  ((b, b), -3 * hh)):
                    for comp in range(3):
                        np.add.at(m, (i, 3 + comp, j), c * exd[:, comp])
        maps[key] = m.reshape(6 * n, n)
    dofs_all = (6 * nodes[:, None] + np.arange(6)[None, :]).ravel()
    used = np.flatnonzero(np.any(np.stack([np.abs(v).sum(axis=1) for v in maps.values()]) > 0,
                                 axis=0))
    return LineLoadMap(nodes=nodes, positions=_freeze(xyz), dofs=dofs_all[used],
                       lateral=_freeze(maps["lateral"][used]),
                       vertical=_freeze(maps["vertical"][used]),
                       torsion=_freeze(maps["torsion"][used]), distribution=distribution,
                       n_dof=int(model.n_dof))


@dataclass(frozen=True, eq=False)
class LineWindLoad:
    """Wind load on one node line: steady part plus (optionally) buffeting from a field.

    ``F[load_map.dofs](t) = steady + per_u @ u_field(t) + per_w @ w_field(t)`` with
    u_field, w_field the field's values at its points.

    Attributes
    ----------
    load_map : LineLoadMap
    steady : (k,) array
        Steady nodal loads on ``load_map.dofs`` [N, N m].
    field : WindField or None
        Source of u, w (None: steady only).
    per_u, per_w : (k, n_points) arrays or None
        Nodal loads per unit u, w at the field points [N s/m, N m s/m].
    mean_speed : float
        U used [m/s].
    direction : int
    """

    load_map: LineLoadMap
    steady: np.ndarray
    field: WindField | None
    per_u: np.ndarray | None
    per_w: np.ndarray | None
    mean_speed: float
    direction: int

    @property
    def dofs(self) -> np.ndarray:
        return self.load_map.dofs

    def loads(self, t=None) -> np.ndarray:
        """Nodal loads on :attr:`dofs` at time(s) t [N, N m]: shape t.shape + (k,).

        ``t=None`` gives the steady part.
        """
        if t is None or self.field is None:
            base = self.steady
            return base if t is None else np.broadcast_to(base, np.shape(t) + base.shape).copy()
        u, w = self.field.at(t)
        return self.steady + u @ self.per_u.T + w @ self.per_w.T

    def vector(self, t=None) -> np.ndarray:
        """The full nodal load vector (n_dof,) at a scalar time t (None: steady) [N, N m]."""
        out = np.zeros(self.load_map.n_dof)
        np.add.at(out, self.dofs, self.loads(t))
        return out


def deck_wind_load(model, nodes, *, mean_speed: float | None = None,
                   field: WindField | None = None,
                   aerodynamics: DeckAerodynamics | None = None, direction: int = 1,
                   distribution: str = "linear", buffeting: bool = True) -> LineWindLoad:
    """Steady + buffeting deck wind load on a node line of ``model``.

    The whole deck's force per unit length (module docstring) is applied to the given
    line (e.g. the deck centre line ``ArchBridge.deck_line(0.0)``, or a girder line).

    Parameters
    ----------
    model : bridge_fem.model.FEModel
    nodes : (n,) int array
        Line nodes, x strictly increasing; they must lie within the field's x range.
    mean_speed : float, optional
        U [m/s]; default the field's. Required without a field.
    field : WindField, optional
        Fluctuations; interpolated linearly along x to the nodes.
    aerodynamics : DeckAerodynamics, optional
    direction : {+1, -1}
    distribution : {"linear", "hermite"}
    buffeting : bool
        False: steady part only, even with a field.

    Returns
    -------
    LineWindLoad
    """
    a = DeckAerodynamics() if aerodynamics is None else aerodynamics
    s = _direction(direction)
    if field is not None and not isinstance(field, WindField):
        raise InputError("field: must be a WindField")
    if mean_speed is None:
        if field is None:
            raise InputError("mean_speed: give mean_speed or a wind field")
        u_mean = field.mean_speed
    else:
        u_mean = _number(mean_speed, "nonnegative", "mean_speed")
        if field is not None and not math.isclose(u_mean, field.mean_speed, rel_tol=1e-12):
            raise InputError(f"mean_speed: {u_mean} m/s differs from the field's "
                             f"{field.mean_speed} m/s")
    lmap = line_load_map(model, nodes, distribution)
    steady_q = deck_steady_forces(u_mean, a, s)
    steady = lmap.loads(steady_q.lateral, steady_q.vertical, steady_q.torsion)
    per_u = per_w = None
    use_field = field if (buffeting and field is not None) else None
    if use_field is not None:
        interp = use_field.interpolation_matrix(lmap.x)  # (n_nodes, n_points)
        k = _buffeting_coefficients(u_mean, a, s)
        per_unit = [lmap.lateral * k[0, c] + lmap.vertical * k[1, c] + lmap.torsion * k[2, c]
                    for c in (0, 1)]
        per_u, per_w = (_freeze(p @ interp) for p in per_unit)
    return LineWindLoad(load_map=lmap, steady=_freeze(steady), field=use_field, per_u=per_u,
                        per_w=per_w, mean_speed=u_mean, direction=s)


def rib_drag_load(model, nodes, *, mean_speed: float, depth: float,
                  drag_coefficient: float = 2.0, deck_height: float = DEFAULT_DECK_HEIGHT,
                  deck_level_z: float = 0.0, profile: WindProfile | None = None,
                  air_density: float = AIR_DENSITY, direction: int = 1,
                  factor: float = 1.0) -> LineWindLoad:
    """Steady drag on an arch rib (or any member line) with the mean-speed height profile.

    Per unit length of the member: ``F_y = s · factor · ½ ρ U(z)² d C_D``, U(z) from
    ``profile`` scaled to U = ``mean_speed`` at the deck height, the node heights above
    ground being ``deck_height + (z_node − deck_level_z)``; linear distribution along the
    member (element lengths in 3D).

    Parameters
    ----------
    model : FEModel
    nodes : (n,) int array
        Member nodes, x strictly increasing (e.g. ``ArchBridge.rib_nodes[0]``).
    mean_speed : float
        U at deck height [m/s], >= 0.
    depth : float
        Member dimension facing the wind [m], > 0.
    drag_coefficient : float
        C_D of the member referred to ``depth`` [-]; default 2.0 (estimate for a box
        section, not from the paper).
    deck_height : float
        Deck height above ground [m], > 0.
    deck_level_z : float
        Model z of the deck [m] (0 for the arch model).
    profile : WindProfile, optional
        Default power law α = 0.16.
    air_density : float
        [kg/m³].
    direction : {+1, -1}
    factor : float
        >= 0, e.g. a shielding factor < 1 for the leeward rib.

    Returns
    -------
    LineWindLoad
        Steady only.
    """
    s = _direction(direction)
    u_mean = _number(mean_speed, "nonnegative", "mean_speed")
    d = _number(depth, "positive", "depth")
    c_d = _number(drag_coefficient, "finite", "drag_coefficient")
    z_deck = _number(deck_height, "positive", "deck_height")
    z_level = _number(deck_level_z, "finite", "deck_level_z")
    rho = _number(air_density, "positive", "air_density")
    fac = _number(factor, "nonnegative", "factor")
    profile = WindProfile() if profile is None else profile
    lmap = line_load_map(model, nodes, "linear")
    heights = z_deck + lmap.positions[:, 2] - z_level
    if np.any(heights < 0):
        raise InputError("deck_height: some member nodes would lie below the ground")
    speed = profile.speed(u_mean, z_deck, heights)
    q_y = s * fac * 0.5 * rho * speed ** 2 * d * c_d
    return LineWindLoad(load_map=lmap, steady=_freeze(lmap.loads(q_y=q_y)), field=None,
                        per_u=None, per_w=None, mean_speed=u_mean, direction=s)


class ModalWindForce:
    """``f(t) -> Φᵀ F(t)`` [(n_modes,) generalised forces] for :class:`ExternalLoads`.

    Built by :func:`bridge_modal_force_function`; ``steady`` holds Φᵀ F_steady. Accepts a
    scalar t (returns (n_modes,)) or an array (returns t.shape + (n_modes,)).
    """

    def __init__(self, steady: np.ndarray, terms: list) -> None:
        self.steady = _freeze(steady)
        self._terms = terms  # (field, P_u (n_modes, n_p), P_w)

    @property
    def n_modes(self) -> int:
        return int(self.steady.size)

    def __call__(self, t) -> np.ndarray:
        out = np.broadcast_to(self.steady, np.shape(t) + self.steady.shape).copy()
        for field, p_u, p_w in self._terms:
            u, w = field.at(t)
            out += u @ p_u.T + w @ p_w.T
        return out


def bridge_modal_force_function(modal, loads: LineWindLoad | Sequence[LineWindLoad]
                                ) -> ModalWindForce:
    """The modal wind force Φᵀ F(t) of one or several line loads on a ModalBridge.

    The mode-shape rows of the loaded DOFs are taken once; a call costs two small
    matrix–vector products per field (n_modes × n_points).

    Parameters
    ----------
    modal : bridge_fem.modal.ModalBridge
        Mass-normalised modes of the same model the loads were built on.
    loads : LineWindLoad or sequence of them
        E.g. ``[deck_wind_load(...), rib_drag_load(...), ...]``.

    Returns
    -------
    ModalWindForce
        Callable ``f(t) -> (n_modes,)``.
    """
    if isinstance(loads, LineWindLoad):
        loads = [loads]
    loads = list(loads)
    if not loads or not all(isinstance(x, LineWindLoad) for x in loads):
        raise InputError("loads: give one or more LineWindLoad")
    phi = np.asarray(modal.phi)
    steady = np.zeros(phi.shape[1])
    terms = []
    for load in loads:
        if load.load_map.n_dof != phi.shape[0]:
            raise InputError(f"loads: built on a model with {load.load_map.n_dof} DOFs, the "
                             f"modal bridge has {phi.shape[0]}")
        rows = phi[load.dofs]  # (k, n_modes)
        steady += rows.T @ load.steady
        if load.field is not None:
            terms.append((load.field, _freeze(rows.T @ load.per_u), _freeze(rows.T @ load.per_w)))
    return ModalWindForce(steady, terms)


# ----------------------------------------------------------------------------- vehicles
Coefficient = Union[float, Callable[[float], float]]


@dataclass(frozen=True)
class VehicleAerodynamics:
    """Aerodynamic coefficients of a car body (referred to A and h of the vehicle data).

    Parameters
    ----------
    side, lift, moment : float or callable
        C_S, C_L, C_R [-] (paper: 0.30, 0.25, 0.30), or functions of the yaw angle
        β [rad] returning them.
    air_density : float
        ρ [kg/m³], > 0.
    """

    side: Coefficient = 0.30
    lift: Coefficient = 0.25
    moment: Coefficient = 0.30
    air_density: float = AIR_DENSITY

    def __post_init__(self) -> None:
        for key in ("side", "lift", "moment"):
            value = getattr(self, key)
            if not callable(value):
                object.__setattr__(self, key, _number(value, "finite", f"vehicle.{key}"))
        object.__setattr__(self, "air_density",
                           _number(self.air_density, "positive", "vehicle.air_density"))

    def coefficients(self, yaw_angle: float) -> tuple[float, float, float]:
        """(C_S, C_L, C_R) at yaw angle β [rad]."""
        return tuple(float(c(yaw_angle)) if callable(c) else float(c)
                     for c in (self.side, self.lift, self.moment))


@dataclass(frozen=True)
class VehicleWindForces:
    """Steady wind forces on one car body in global components.

    Attributes
    ----------
    side_force : float
        F_y [N], along the wind.
    lift_force : float
        F_z [N], +Z up.
    roll_moment : float
        M_x [N m] about +X (negative for wind toward +Y: overturning to leeward).
    relative_speed : float
        V_R [m/s].
    yaw_angle : float
        β = atan(U / v) [rad].
    """

    side_force: float
    lift_force: float
    roll_moment: float
    relative_speed: float
    yaw_angle: float


def vehicle_steady_forces(mean_speed: float, train_speed: float, area: float, height: float,
                          aerodynamics: VehicleAerodynamics | None = None,
                          direction: int = 1) -> VehicleWindForces:
    """Steady side force, lift and rolling moment on a car body from the relative wind.

    Parameters
    ----------
    mean_speed : float
        Cross-wind speed U [m/s], >= 0 (0: no wind, all forces zero).
    train_speed : float
        v [m/s], >= 0.
    area : float
        Reference area A [m²], > 0.
    height : float
        Reference height h of the moment [m], > 0.
    aerodynamics : VehicleAerodynamics, optional
    direction : {+1, -1}

    Returns
    -------
    VehicleWindForces
        F_y = s ½ρV_R²A C_S, F_z = ½ρV_R²A C_L, M_x = −s ½ρV_R²A h C_R.
    """
    aero = VehicleAerodynamics() if aerodynamics is None else aerodynamics
    u = _number(mean_speed, "nonnegative", "mean_speed")
    v = _number(train_speed, "nonnegative", "train_speed")
    area = _number(area, "positive", "area")
    height = _number(height, "positive", "height")
    s = _direction(direction)
    v_r = math.hypot(u, v)
    beta = math.atan2(u, v)
    if u == 0.0:
        return VehicleWindForces(0.0, 0.0, 0.0, v_r, beta)
    c_s, c_l, c_r = aero.coefficients(beta)
    q = 0.5 * aero.air_density * v_r * v_r * area
    return VehicleWindForces(side_force=s * q * c_s, lift_force=q * c_l,
                             roll_moment=-s * q * height * c_r, relative_speed=v_r,
                             yaw_angle=beta)


def exposed_fraction(x_centre, length, x_from: float, x_to: float,
                     exposure: str = "length") -> np.ndarray:
    """Exposed share of a car body [-] in [0, 1].

    Parameters
    ----------
    x_centre : array
        Car-body centre x [m].
    length : float or array
        Car-body length [m], > 0 (broadcast against ``x_centre``).
    x_from, x_to : float
        Exposed stretch [m] (may be ±inf).
    exposure : {"length", "centre"}
        Fraction of the length inside [x_from, x_to], or 1 while the centre is inside.
    """
    xc = np.asarray(x_centre, dtype=float)
    if exposure == "centre":
        return ((xc >= x_from) & (xc <= x_to)).astype(float)
    if exposure != "length":
        raise InputError(f"exposure: must be 'length' or 'centre', got {exposure!r}")
    half = 0.5 * np.asarray(length, dtype=float)
    inside = np.minimum(xc + half, x_to) - np.maximum(xc - half, x_from)
    return np.clip(inside / (2.0 * half), 0.0, 1.0)


class VehicleWindForce:
    """``f(t) -> (n_vehicles, 31)`` wind generalised forces for :class:`ExternalLoads`.

    Built by :func:`vehicle_force_function`. ``per_vehicle`` (n_vehicles, 31) holds the
    fully exposed forces; a call scales row j by the exposure of vehicle j at t.
    Accepts a scalar t or an array (returns t.shape + (n_vehicles, 31)).
    """

    def __init__(self, per_vehicle: np.ndarray, lengths: np.ndarray,
                 carbody_x: Callable, x_from: float, x_to: float, exposure: str,
                 forces: tuple) -> None:
        self.per_vehicle = _freeze(per_vehicle)
        self.lengths = _freeze(lengths)
        self.carbody_x = carbody_x
        self.x_from = float(x_from)
        self.x_to = float(x_to)
        self.exposure = exposure
        self.forces = forces  # VehicleWindForces per vehicle

    def fraction(self, t) -> np.ndarray:
        """Exposure of every vehicle at t [-], shape t.shape + (n_vehicles,)."""
        x = np.asarray(self.carbody_x(t), dtype=float)
        expected = np.shape(t) + self.lengths.shape
        if x.shape != expected:
            raise InputError(f"carbody_x: returned shape {x.shape}, expected {expected}")
        return exposed_fraction(x, self.lengths, self.x_from, self.x_to, self.exposure)

    def __call__(self, t) -> np.ndarray:
        return self.fraction(t)[..., None] * self.per_vehicle


def vehicle_force_function(vehicles: Sequence[VehicleParameters], carbody_x: Callable, *,
                           mean_speed: float, train_speed: float,
                           bridge_x: tuple[float, float], on_approach: bool = False,
                           exposure: str = "length",
                           aerodynamics: VehicleAerodynamics | None = None,
                           direction: int = 1) -> VehicleWindForce:
    """Steady wind forces on the car bodies as ``vehicle_force(t) -> (n_vehicles, 31)``.

    Parameters
    ----------
    vehicles : sequence of VehicleParameters
        Front to rear; their ``wind_reference_area``, ``wind_reference_height`` and
        ``length`` are used.
    carbody_x : callable
        ``carbody_x(t) -> (n_vehicles,)`` car-body centre x [m] (t.shape + (n,) for an
        array t); e.g. :func:`carbody_centre_function`.
    mean_speed : float
        Cross-wind U at the vehicles [m/s], >= 0.
    train_speed : float
        v [m/s], >= 0.
    bridge_x : (float, float)
        x of the bridge ends [m] (the exposed stretch).
    on_approach : bool
        Also load vehicles before the bridge (exposed from −∞ to the bridge end).
    exposure : {"length", "centre"}
        See :func:`exposed_fraction`.
    aerodynamics : VehicleAerodynamics, optional
    direction : {+1, -1}

    Returns
    -------
    VehicleWindForce
        Generalised forces on the car-body y [N], z [N] and roll [N m] DOFs (indices from
        :func:`vbi_exudyn.vehicle.dof_index`), zero elsewhere.
    """
    vehicles = tuple(vehicles)
    if not vehicles or not all(isinstance(v, VehicleParameters) for v in vehicles):
        raise InputError("vehicles: give one or more VehicleParameters (31-DOF vehicles)")
    if not callable(carbody_x):
        raise InputError("carbody_x: must be a callable t -> (n_vehicles,) car-body x")
    try:
        x0, x1 = (float(v) for v in bridge_x)
    except (TypeError, ValueError):
        raise InputError("bridge_x: give (x_start, x_end) of the bridge [m]") from None
    if not (math.isfinite(x0) and math.isfinite(x1) and x1 > x0):
        raise InputError(f"bridge_x: need finite x_start < x_end, got {bridge_x!r}")
    if exposure not in ("length", "centre"):
        raise InputError(f"exposure: must be 'length' or 'centre', got {exposure!r}")
    i_y = dof_index("carbody", None, "y")
    i_z = dof_index("carbody", None, "z")
    i_r = dof_index("carbody", None, "roll")
    per = np.zeros((len(vehicles), N_DOF_VEHICLE))
    forces = []
    for j, veh in enumerate(vehicles):
        f = vehicle_steady_forces(mean_speed, train_speed, veh.wind_reference_area,
                                  veh.wind_reference_height, aerodynamics, direction)
        per[j, i_y], per[j, i_z], per[j, i_r] = f.side_force, f.lift_force, f.roll_moment
        forces.append(f)
    lengths = np.array([v.length for v in vehicles], dtype=float)
    return VehicleWindForce(per, lengths, carbody_x, -math.inf if on_approach else x0, x1,
                            exposure, tuple(forces))


def carbody_centre_function(problem) -> Callable:
    """``t -> (n_vehicles,)`` car-body centre x [m] of a VBIProblem with 31-DOF vehicles.

    Same kinematics as :meth:`vbi_exudyn.problem.VBIProblem.contact_x`: the first axle is
    ``run_in`` before the bridge start at t = 0 and everything moves at ``speed``.
    """
    from vbi_exudyn.train import Train

    train = getattr(problem, "train", None)
    if not isinstance(train, Train):
        raise InputError("problem: wind on car bodies needs a train of 31-DOF vehicles")
    behind_first_axle = (np.asarray(train.vehicle_centre_offsets, dtype=float)
                         - float(np.min(train.axle_offsets)))
    x_first0 = problem.track.x_start - problem.run_in
    v = problem.speed

    def carbody_x(t):
        t = np.asarray(t, dtype=float)
        return (x_first0 + v * t)[..., None] - behind_first_axle

    return carbody_x
