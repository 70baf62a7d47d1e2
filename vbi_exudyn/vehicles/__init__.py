"""Vehicles: parameters, DOFs, springs, linear matrices, statics, the library, modes, trains
and the :class:`~vbi_exudyn.vehicles.models.VehicleModel` contract the solvers use.

The vehicle
-----------
One car body, two bogies and four wheelsets, rigid bodies connected by linear
spring–dampers: the *primary* suspension between each bogie and its two wheelsets, the
*secondary* suspension between the car body and each bogie (paper, Section 2.1, after
Antolín et al. 2013). Bogie 1 and wheelsets 1, 2 are at the front (the vehicle moves in +X).

Vehicle frame and sign conventions
----------------------------------
The vehicle frame is parallel to the global axes (DESIGN.md): x forward (direction of
travel), y lateral to the *left* of a passenger facing forward, z up; right-handed. Its
origin is on the track centreline in the top-of-rail plane, vertically below the car-body
centre of mass. Rotations are right-handed small angles about the body axes through the
body's centre of mass: roll φ about +x (the left side, +y, goes up), pitch θ about +y (the
front, +x, goes *down*), yaw ψ about +z (the front turns to the left). A point at
``r`` from a body's centre of mass is displaced by ``u + θ × r`` with ``θ = (φ, θ, ψ)``.
"""
from vbi_exudyn.vehicles.dofs import (
                                      BODY_KEYS,
                                      CONTACT_LABELS,
                                      DOF_LABELS,
                                      GRAVITY,
                                      MODEL_31DOF,
                                      MODEL_SPRUNG_MASS,
                                      N_DOF_VEHICLE,
                                      body_dof_indices,
                                      body_key,
                                      contact_index,
                                      dof_index,
)
from vbi_exudyn.vehicles.library import (
                                      library_vehicle_names,
                                      library_vehicle_path,
                                      load_sprung_mass,
                                      load_vehicle,
                                      load_vehicle_parameters,
)
from vbi_exudyn.vehicles.matrices import (
                                      VehicleMatrices,
                                      contact_matrix,
                                      gravity_load,
                                      linear_matrices,
                                      mass_matrix,
)
from vbi_exudyn.vehicles.models import MovingAxleLoad, RigidBodyVehicle, SprungMass, VehicleModel
from vbi_exudyn.vehicles.parameters import SprungMassParameters, VehicleParameters
from vbi_exudyn.vehicles.springs import (
                                      SpringDamper,
                                      body_mass_properties,
                                      body_reference_positions,
                                      spring_dampers,
                                      spring_elongation_matrix,
)
from vbi_exudyn.vehicles.statics import StaticEquilibrium, constrained_statics, static_equilibrium
from vbi_exudyn.vehicles.trains import (
                                      AnyTrain,
                                      AxleLoads,
                                      HSLMTrain,
                                      SprungMassTrain,
                                      Train,
                                      hslm_a,
                                      paper_train,
)

__all__ = [
    "GRAVITY", "N_DOF_VEHICLE", "BODY_KEYS", "DOF_LABELS", "CONTACT_LABELS", "MODEL_31DOF",
    "MODEL_SPRUNG_MASS", "body_key", "dof_index", "body_dof_indices", "contact_index",
    "VehicleParameters", "SprungMassParameters", "SpringDamper", "VehicleMatrices",
    "StaticEquilibrium", "body_reference_positions", "body_mass_properties",
    "spring_dampers", "spring_elongation_matrix", "mass_matrix", "linear_matrices",
    "contact_matrix", "gravity_load", "constrained_statics", "static_equilibrium",
    "library_vehicle_names", "library_vehicle_path", "load_vehicle",
    "load_vehicle_parameters", "load_sprung_mass",
    "VehicleModel", "RigidBodyVehicle", "SprungMass", "MovingAxleLoad",
    "AnyTrain", "AxleLoads", "HSLMTrain", "SprungMassTrain", "Train", "hslm_a", "paper_train",
]
