"""Running-safety and comfort indices as pure functions of a :class:`SimulationResult`.

Definitions and limits (../shared/reference/data-sources.md, "Limits used to judge a run"):

* derailment factor Q/P per wheel: the wheelset's lateral force over the wheel's normal
  force; limit 0.8 (China's Ministry of Railways 2009, as used by the paper);
* offload factor ΔP/P = (P_static − P) / P_static per wheel; limit 0.6 (same source);
* lateral wheelset force |Q| ≤ 10 + P0/3 kN, P0 the static axle load in kN (commonly
  quoted Chinese value);
* car-body vertical acceleration ≤ 1.3 m/s² (the paper quotes 1.2–1.3; 1.3 is the upper
  value), lateral ≤ 1.0 m/s²;
* deck vertical acceleration ≤ 3.5 m/s² (ballasted) or 5 m/s² (direct fastening), EN 1990
  Annex A2; midspan deflection ≤ L/800 (the paper).

Only contact points on the bridge are judged by default (the paper studies the vehicles
while they cross the bridge); ``on_bridge_only=False`` judges the whole run.

The rigid-contact model assumes no separation and no sliding; :func:`contact_events`
reports every step where a wheel unloads (P ≤ 0) or the lateral force exceeds friction
(|Q| > μ P), with time, vehicle and wheel.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from vbi_exudyn.errors import InputError
from vbi_exudyn.results.result import SimulationResult


@dataclass(frozen=True)
class Limits:
    """Code limits used to judge a run (see the module docstring for sources).

    Attributes
    ----------
    derailment_factor, offload_factor : float
        Q/P and ΔP/P limits [-].
    carbody_vertical_acceleration, carbody_lateral_acceleration : float
        [m/s²].
    deck_vertical_acceleration : float
        [m/s²] (3.5 ballasted; 5.0 for direct fastening).
    deflection_span_ratio : float
        Midspan deflection limit as span / ratio (800).
    """

    derailment_factor: float = 0.8
    offload_factor: float = 0.6
    carbody_vertical_acceleration: float = 1.3
    carbody_lateral_acceleration: float = 1.0
    deck_vertical_acceleration: float = 3.5
    deflection_span_ratio: float = 800.0

    def lateral_wheelset_force(self, static_axle_load: np.ndarray) -> np.ndarray:
        """Limit 10 kN + P0/3 with P0 the static axle load, both in N [N]."""
        return 10e3 + np.asarray(static_axle_load) / 3.0


@dataclass(frozen=True)
class ContactEvent:
    """One time step where the rigid-contact assumption breaks.

    Attributes
    ----------
    kind : {'unloading', 'sliding'}
        P ≤ 0 (wheel lifts / unloads), or |Q| > μ P (the wheelset would slide).
    time : float
        [s].
    vehicle, wheelset : int
        1-based numbers (front to rear).
    wheel : str
        'left', 'right' (unloading) or 'both' (sliding uses the wheelset's total P).
    normal_force, lateral_force : float
        P of the wheel (or of the wheelset) and Q of the wheelset at that step [N].
    mu : float
        Friction coefficient the sliding check used [-].
    """

    kind: str
    time: float
    vehicle: int
    wheelset: int
    wheel: str
    normal_force: float
    lateral_force: float
    mu: float = 0.3

    def describe(self) -> str:
        if self.kind == "unloading":
            return (f"t = {self.time:.4f} s: vehicle {self.vehicle} wheelset {self.wheelset} "
                    f"{self.wheel} wheel unloads, P = {self.normal_force / 1e3:.2f} kN")
        return (f"t = {self.time:.4f} s: vehicle {self.vehicle} wheelset {self.wheelset} "
                f"slides, |Q| = {abs(self.lateral_force) / 1e3:.2f} kN > mu P = "
                f"{self.mu:g} x {self.normal_force / 1e3:.2f} kN")


def _judged(result: SimulationResult, on_bridge_only: bool) -> np.ndarray:
    return result.on_bridge if on_bridge_only else np.ones_like(result.on_bridge, dtype=bool)


def derailment_factor(result: SimulationResult) -> np.ndarray:
    """|Q| / P per wheel, shape (n_t, n_vehicles, n_axles, 2); NaN where P ≤ 0."""
    P = result.wheel_normal_force
    Q = np.abs(result.wheelset_lateral_force)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        factor: np.ndarray = np.where(P > 0, Q / P, np.nan)
    return factor


def offload_factor(result: SimulationResult) -> np.ndarray:
    """(P_static − P) / P_static per wheel, shape (n_t, n_vehicles, n_axles, 2)."""
    static = result.static_wheel_load[None]
    factor: np.ndarray = (static - result.wheel_normal_force) / static
    return factor


def contact_events(result: SimulationResult, mu: float = 0.3,
                   on_bridge_only: bool = False) -> tuple[ContactEvent, ...]:
    """Every step with P ≤ 0 at a wheel or |Q| > μ ΣP at a wheelset.

    Parameters
    ----------
    mu : float
        Wheel–rail friction coefficient [-], > 0 (0.3 is a common dry-rail value).
    on_bridge_only : bool
        Only check contact points on the bridge (default: the whole run, rigid ground
        included, because a broken assumption anywhere invalidates the run).
    """
    if not (np.isfinite(mu) and mu > 0):
        raise InputError(f"mu: must be > 0, got {mu!r}")
    judged = _judged(result, on_bridge_only)
    P = result.wheel_normal_force
    Q = result.wheelset_lateral_force
    events = []
    for t, v, a, w in zip(*np.nonzero((P <= 0) & judged[..., None])):
        events.append(ContactEvent("unloading", float(result.time[t]), int(v) + 1, int(a) + 1,
                                   ("left", "right")[w], float(P[t, v, a, w]),
                                   float(Q[t, v, a]), mu))
    total = P.sum(axis=-1)
    for t, v, a in zip(*np.nonzero((np.abs(Q) > mu * total) & (total > 0) & judged)):
        events.append(ContactEvent("sliding", float(result.time[t]), int(v) + 1, int(a) + 1,
                                   "both", float(total[t, v, a]), float(Q[t, v, a]), mu))
    events.sort(key=lambda e: (e.time, e.vehicle, e.wheelset, e.kind))
    return tuple(events)


def _peak(values: np.ndarray, mask: np.ndarray) -> float:
    values = np.where(mask, np.abs(values), np.nan)
    return float(np.nanmax(values)) if np.any(mask) else 0.0


def safety_summary(result: SimulationResult, limits: Limits = Limits(), mu: float = 0.3,
                   span: float | None = None, on_bridge_only: bool = True) -> dict[str, Any]:
    """Peaks of every index with its limit and whether it holds (a JSON-ready dict).

    An index that is undefined because a judged wheel unloaded (Q/P with P <= 0) has
    ``"peak": None``, ``"ok": False`` and a ``"note"`` (standard JSON has no infinity).

    Parameters
    ----------
    span : float, optional
        Bridge span [m] for the L/800 deflection check (skipped if None).
    """
    judged = _judged(result, on_bridge_only)
    vehicle_on = np.asarray(judged.any(axis=-1))             # (n_t, n_vehicles)
    wheel_mask = np.broadcast_to(judged[..., None], result.wheel_normal_force.shape)
    out: dict[str, Any] = {}

    def entry(name: str, value: float, limit: float | None, unit: str) -> None:
        if not np.isfinite(value):  # Q/P where a judged wheel unloaded (P <= 0)
            out[name] = {"peak": None, "limit": limit, "unit": unit, "ok": False,
                         "note": "undefined: a wheel unloaded (P <= 0), see contact_events"}
            return
        out[name] = {"peak": value, "limit": limit, "unit": unit,
                     "ok": bool(limit is None or value <= limit)}

    entry("derailment_factor", _peak(np.nan_to_num(derailment_factor(result), nan=np.inf),
                                     wheel_mask), limits.derailment_factor, "-")
    entry("offload_factor", _peak(offload_factor(result), wheel_mask),
          limits.offload_factor, "-")
    static_axle = result.static_wheel_load.sum(axis=-1)
    lateral_ratio = (np.abs(result.wheelset_lateral_force)
                     / limits.lateral_wheelset_force(static_axle)[None])
    entry("lateral_wheelset_force_ratio", _peak(lateral_ratio, judged), 1.0, "-")
    acc = result.carbody_acceleration
    veh_mask = np.broadcast_to(vehicle_on[..., None], acc.shape[:3])
    entry("carbody_vertical_acceleration", _peak(acc[..., 1], veh_mask),
          limits.carbody_vertical_acceleration, "m/s2")
    entry("carbody_lateral_acceleration", _peak(acc[..., 0], veh_mask),
          limits.carbody_lateral_acceleration, "m/s2")
    for k, name in enumerate(result.bridge_point_names):
        entry(f"bridge_{name}_displacement", float(np.abs(result.bridge_displacement[:, k]).max()),
              span / limits.deflection_span_ratio if (span and name.endswith("uz")) else None,
              "m")
        entry(f"bridge_{name}_acceleration", float(np.abs(result.bridge_acceleration[:, k]).max()),
              limits.deck_vertical_acceleration if name.endswith("uz") else None, "m/s2")
    events = contact_events(result, mu)
    out["contact_events"] = {
        "mu": mu,
        "unloading_steps": sum(e.kind == "unloading" for e in events),
        "sliding_steps": sum(e.kind == "sliding" for e in events),
        "first_unloading": [e.describe() for e in events if e.kind == "unloading"][:20],
        "first_sliding": [e.describe() for e in events if e.kind == "sliding"][:20],
    }
    return out
