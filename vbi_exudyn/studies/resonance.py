"""Predicted resonance speeds of a train on a bridge (bridge modes and vehicle bounce).

Used by the sweeps (:mod:`vbi_exudyn.studies.sweep`) to mark the paper's critical speeds on
Fig. 5; formulas and sources in :class:`ResonanceSpeeds`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vbi_exudyn.problem import AnyTrain, SprungMassTrain, VBIProblem
from vbi_exudyn.vehicles.modes import vehicle_modes
from vbi_exudyn.vehicles.trains import HSLMTrain, Train

__all__ = ["ResonanceSpeeds", "regular_spacing", "resonance_speeds"]


@dataclass(frozen=True)
class ResonanceSpeeds:
    """Predicted critical speeds of a train on a bridge.

    Bridge resonance: a train of loads repeating every d metres excites the bridge mode n
    of frequency f_n at v = f_n d / i (i = 1, 2, ...), i.e. ``3.6 f_n d`` km/h for i = 1.
    Vehicle resonance: the deflected bridge is a track wave of about the bridge length L
    for the vehicle, met at the frequency v / L; the car-body bounce f_v is excited at
    v = f_v L / i, ``3.6 f_v L / i`` km/h. The paper gives 227 km/h as the "second
    critical speed" of its vehicle (0.90 Hz) without the formula (it cites Zeng, Yang et
    al. 2015); 3.6 x 0.90 x 140 / 2 = 227 is this formula with i = 2, an inference
    (../shared/reference/data-sources.md, "Resonance formulas").

    Attributes
    ----------
    bridge_frequencies_hz : tuple of float
        The first vertical modes f_n of the bridge [Hz] (modal analysis of the case).
    spacing_m : float or None
        Regular load spacing d [m] (vehicle length of the paper's train, coach length D
        of an HSLM train); None if the train has no regular spacing.
    bridge_speeds_kmh : tuple of float
        3.6 f_n d [km/h] (empty without a spacing).
    vehicle_frequency_hz : float or None
        Car-body bounce frequency f_v of the first vehicle [Hz] (wheelsets held on rigid
        rails); None for moving forces.
    bridge_length_m : float
        L [m].
    vehicle_speeds_kmh : tuple of float
        3.6 f_v L / i for i = 1, 2 [km/h] (empty for moving forces).
    """

    bridge_frequencies_hz: tuple
    spacing_m: float | None
    bridge_speeds_kmh: tuple
    vehicle_frequency_hz: float | None
    bridge_length_m: float
    vehicle_speeds_kmh: tuple

    def describe(self) -> str:
        """The prediction in two lines of text."""
        if self.spacing_m is None:
            bridge = "bridge resonance: no regular load spacing, not predicted"
        else:
            bridge = (f"bridge resonance v = 3.6 f_n d, d = {self.spacing_m:g} m: " + ", ".join(
                f"{f:.3f} Hz -> {v:.1f} km/h" for f, v in
                zip(self.bridge_frequencies_hz, self.bridge_speeds_kmh)))
        if self.vehicle_frequency_hz is None:
            vehicle = "vehicle resonance: moving forces, none"
        else:
            vehicle = (f"vehicle resonance v = 3.6 f_v L / i, f_v = "
                       f"{self.vehicle_frequency_hz:.3f} Hz, L = {self.bridge_length_m:g} m: "
                       + ", ".join(f"i = {i}: {v:.1f} km/h"
                                   for i, v in enumerate(self.vehicle_speeds_kmh, 1)))
        return f"{bridge}\n{vehicle}"


def regular_spacing(train: AnyTrain) -> float | None:
    """The distance at which a train's loads repeat [m], or None.

    The coach length D of an HSLM-A train; the front-to-front distance of the vehicles of
    a :class:`~vbi_exudyn.vehicles.trains.Train` or of the contact points of a sprung-mass train
    when it is the same for every pair (at least two vehicles).
    """
    if isinstance(train, HSLMTrain):
        return float(train.coach_length)
    if isinstance(train, Train):
        steps = np.diff(train.vehicle_front_offsets)
    elif isinstance(train, SprungMassTrain):
        steps = np.diff(np.asarray(train.offsets, dtype=float))
    else:
        return None
    if steps.size and np.allclose(steps, steps[0], rtol=1e-9, atol=0.0) and steps[0] > 0:
        return float(steps[0])
    return None


def _bounce_frequency(train: AnyTrain) -> float | None:
    if isinstance(train, Train):
        return vehicle_modes(train.vehicles[0]).find("car-body bounce").frequency_hz
    if isinstance(train, SprungMassTrain):
        v = train.vehicles[0]
        return math.sqrt(v.stiffness / v.sprung_mass) / (2.0 * math.pi)
    return None


def resonance_speeds(problem: VBIProblem, n_modes: int = 3) -> ResonanceSpeeds:
    """Predicted resonance speeds of a problem's train on its bridge
    (:class:`ResonanceSpeeds`; the first ``n_modes`` vertical modes of its modal basis)."""
    vertical = problem.bridge.modes_of_class("vertical")[:n_modes]
    frequencies = tuple(float(f) for f in problem.bridge.frequencies_hz[vertical])
    spacing = regular_spacing(problem.train)
    length = float(problem.track.x_end - problem.track.x_start)
    bounce = _bounce_frequency(problem.train)
    return ResonanceSpeeds(
        bridge_frequencies_hz=frequencies, spacing_m=spacing,
        bridge_speeds_kmh=() if spacing is None else tuple(3.6 * f * spacing
                                                           for f in frequencies),
        vehicle_frequency_hz=bounce, bridge_length_m=length,
        vehicle_speeds_kmh=() if bounce is None else tuple(3.6 * bounce * length / i
                                                           for i in (1, 2)))
