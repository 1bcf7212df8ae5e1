"""Model parameters as frozen dataclasses, SI units throughout.

Every field is validated on construction; a bad value raises ``ValueError`` with a
message that names the field, its value and the allowed range. Variants are made
with ``dataclasses.replace``, which validates again.

Sign convention (``docs/physics.md``, section 2): vertical displacements positive
upward, pitch positive nose-up, contact forces positive when they push the deck
down.
"""
from __future__ import annotations

from .bridge import SUPPORTS, Bridge, Girder, Segment
from .deck import Girders, Lane
from .checks import (EI_RANGE, GRAVITY, KMH, LENGTH_RANGE, MASS_RANGE, MAX_DENSE_WORK,
                     MAX_ELEMENTS, MAX_PROFILE_SAMPLES, MAX_SPEED, MAX_STEP_MODES, MAX_STEPS,
                     STIFFNESS_RANGE)
from .run import CONTACTS, METHODS, ROAD_CLASSES, STATIC_LOADS, Road, Run
from .scenario import DIRECTIONS, Scenario, TrafficVehicle, field_names, travel_distance
from .vehicles import (VEHICLE_MODELS, Axle, Body, HalfCar, PlanarVehicle, SprungMass,
                       Vehicle)

__all__ = ["CONTACTS", "DIRECTIONS", "EI_RANGE", "GRAVITY", "KMH", "LENGTH_RANGE", "MASS_RANGE",
           "MAX_DENSE_WORK",
           "MAX_ELEMENTS", "MAX_PROFILE_SAMPLES", "MAX_SPEED", "MAX_STEPS",
           "MAX_STEP_MODES", "METHODS", "ROAD_CLASSES", "STATIC_LOADS",
           "STIFFNESS_RANGE", "SUPPORTS", "VEHICLE_MODELS", "Axle", "Body", "Bridge",
           "Girder", "Girders", "HalfCar", "Lane", "PlanarVehicle", "Road", "Run", "Scenario", "Segment",
           "SprungMass", "TrafficVehicle", "Vehicle", "field_names",
           "travel_distance"]
