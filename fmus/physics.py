"""The physics the FMU classes run on.

Every module of ``fmus`` that an FMU runs reaches ``vbi_cosim`` through this
one. From the source tree or an installed vbi-cosim it is the installed
``vbi_cosim``. Inside an FMU, the build writes this module anew with each
``from vbi_cosim.core`` turned into ``from .core``: the private copy of the
physics core packed beside it under the FMU's own package name.
"""
from vbi_cosim.core import load_effects, modal, params, road, unilateral, vehicle
from vbi_cosim.core.modal import ModalBasis
from vbi_cosim.core.newmark import NewmarkCoefficients, State
from vbi_cosim.core.subsystems import BridgeSubsystem, VehicleContacts, VehicleSubsystem
from vbi_cosim.core.vehicle import VehicleModel

__all__ = ["BridgeSubsystem", "ModalBasis", "NewmarkCoefficients", "State",
           "VehicleContacts", "VehicleModel", "VehicleSubsystem", "load_effects", "modal",
           "params", "road", "unilateral", "vehicle"]
