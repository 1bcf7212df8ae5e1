"""Parameter values for the FMUs of ``fmus.interface``: those of each default FMU
for a ``vbi_cosim.core.params.Scenario`` and the structural ones of a PlanarVehicle
FMU for a vehicle. SI units.

Read by the system plan, the native builds and the tests; not packed into the FMUs.
"""
from __future__ import annotations

from .interface import BRIDGE_VARIABLES, ROAD_VARIABLES, VEHICLE_VARIABLES

def scenario_parameters(scenario) -> dict[str, dict[str, object]]:
    """Parameter values of each component for a ``vbi_cosim.core.params.Scenario`` with a
    half-car vehicle: {component: {parameter name: value}}, SI units.

    The vehicle starts at x = -approach, like the monolithic solver; the Newmark
    constants are the run's; one sub-step per communication step.
    """
    vehicle, bridge, road, run = (scenario.vehicle, scenario.bridge, scenario.road,
                                  scenario.run)
    newmark = {"beta": run.beta, "gamma": run.gamma, "substeps": 1}
    out = {
        "vehicle": {v.name: getattr(vehicle, v.name) for v in VEHICLE_VARIABLES
                    if v.kind == "parameter" and hasattr(vehicle, v.name)},
        "bridge": {v.name: getattr(bridge, v.name) for v in BRIDGE_VARIABLES
                   if v.kind == "parameter" and hasattr(bridge, v.name)},
        "road": {v.name: getattr(road, v.name) for v in ROAD_VARIABLES
                 if v.kind == "parameter" and hasattr(road, v.name)},
    }
    out["vehicle"].update(speed=run.speed, initial_front_axle_position=-road.approach,
                          unilateral_contact=run.contact == "unilateral", **newmark)
    out["bridge"].update(newmark)
    out["road"]["profile"] = road.profile or ""
    return out


def planar_vehicle_parameters(vehicle) -> dict[str, object]:
    """The flat structural parameters of the PlanarVehicle FMU for ``vehicle`` (a
    ``params.PlanarVehicle`` or ``HalfCar``): body{b}_..., axle{i}_..., the pins
    (SI units). Speed, direction, start and the run's settings are not in it."""
    v = vehicle.as_planar() if hasattr(vehicle, "as_planar") else vehicle
    out = {}
    for b, body in enumerate(v.bodies, start=1):
        out[f"body{b}_mass"] = float(body.mass)
        out[f"body{b}_pitch_inertia"] = float(body.pitch_inertia)
    for i, axle in enumerate(v.axles, start=1):
        out[f"axle{i}_position_on_body"] = float(axle.position)
        for field in ("mass", "suspension_stiffness", "suspension_damping",
                      "tyre_stiffness", "tyre_damping"):
            out[f"axle{i}_{field}"] = float(getattr(axle, field))
    if len(v.bodies) == 2:
        out.update(pin_tractor=float(v.pin_tractor), pin_trailer=float(v.pin_trailer))
    return out

