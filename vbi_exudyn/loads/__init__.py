"""External loads on the bridge and the vehicles: wind (field, deck, ribs, car bodies).

Modules (layer ``loads``: above vehicles and track, below the problem):

``wind_spectra``  mean-speed profiles, u/w spectra, Davenport coherence and its factor
``wind_field``    the seeded spectral-representation generator of u(t), w(t)
``line_loads``    consistent nodal loads of a distributed load along a node line
``wind``          deck forces (steady + buffeting), rib drag, modal projection; re-exports
                  the names of the other wind modules (the historical import path)
``vehicle_wind``  steady wind forces on the car bodies of 31-DOF vehicles

Every public name is importable from this package.
"""
from vbi_exudyn.loads._common import AIR_DENSITY
from vbi_exudyn.loads.line_loads import LineLoadMap, line_load_map
from vbi_exudyn.loads.vehicle_wind import (
    Coefficient,
    VehicleAerodynamics,
    VehicleWindForce,
    VehicleWindForces,
    carbody_centre_function,
    exposed_fraction,
    vehicle_force_function,
    vehicle_steady_forces,
)
from vbi_exudyn.loads.wind import (
    DEFAULT_DECK_DEPTH,
    PAPER_DECK_WIDTH,
    DeckAerodynamics,
    DeckForces,
    LineWindLoad,
    ModalWindForce,
    bridge_modal_force_function,
    deck_buffeting_forces,
    deck_steady_forces,
    deck_wind_load,
    rib_drag_load,
)
from vbi_exudyn.loads.wind_field import (
    DEFAULT_F_MAX_HZ,
    WindField,
    WindFieldSettings,
    generate_wind_field,
)
from vbi_exudyn.loads.wind_spectra import (
    DEFAULT_COHERENCE_DECAY,
    DEFAULT_DECK_HEIGHT,
    U_SPECTRA,
    VON_KARMAN,
    W_SPECTRA,
    WindProfile,
    band_variance,
    davenport_coherence,
    davenport_factor,
    friction_velocity_from_intensity,
    friction_velocity_log_law,
    points_along,
    spectrum,
    variance_ratio,
)

__all__ = [
    "AIR_DENSITY", "PAPER_DECK_WIDTH", "DEFAULT_DECK_DEPTH", "DEFAULT_DECK_HEIGHT",
    "DEFAULT_COHERENCE_DECAY", "DEFAULT_F_MAX_HZ", "VON_KARMAN", "U_SPECTRA", "W_SPECTRA",
    # spectra and field
    "WindProfile", "friction_velocity_log_law", "friction_velocity_from_intensity",
    "spectrum", "variance_ratio", "band_variance", "davenport_coherence",
    "davenport_factor", "points_along", "WindFieldSettings", "WindField",
    "generate_wind_field",
    # deck and ribs
    "LineLoadMap", "line_load_map", "DeckAerodynamics", "DeckForces", "deck_steady_forces",
    "deck_buffeting_forces", "LineWindLoad", "deck_wind_load", "rib_drag_load",
    "ModalWindForce", "bridge_modal_force_function",
    # vehicles
    "Coefficient", "VehicleAerodynamics", "VehicleWindForces", "vehicle_steady_forces",
    "exposed_fraction", "VehicleWindForce", "vehicle_force_function",
    "carbody_centre_function",
]
