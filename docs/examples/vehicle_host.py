"""The native HalfCarVehicle FMU driven by fmpy with a prescribed deck deflection
and road elevation, the twin of ``vehicle_host.c`` (same signals, same input
timing, same CSV), for FMI 2.0 or 3.0:

    python vehicle_host.py HalfCarVehicle.fmu 2000 0.001 > forces.csv

w(x) = -W0 sin(pi x / L) on the deck 0 <= x <= L (0 off it), r(x) = R0 sin(2 pi x /
LAMBDA); the inputs of wheel i are w(x_i) and r(x_i) at the wheel's position x_i
(the FMU's own output), set before each step from t as their values at t + h.
"""
from __future__ import annotations

import math
import sys

L, W0, R0, LAMBDA = 50.0, 0.01, 0.005, 7.0
INPUTS = ("front_deck_deflection", "rear_deck_deflection", "front_road_elevation",
          "rear_road_elevation")
OUTPUTS = ("front_axle_position", "rear_axle_position", "front_contact_force",
           "rear_contact_force", "y_s")


def deck(x: float) -> float:
    return -W0 * math.sin(math.pi * x / L) if 0.0 <= x <= L else 0.0


def road(x: float) -> float:
    return R0 * math.sin(2.0 * math.pi * x / LAMBDA)


def run(fmu_path: str, steps: int, h: float):
    """Rows (t, outputs...) after each step, row 0 at t0 = 0."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmi3 = md.fmiVersion.startswith("3")
    cls = FMU3Slave if fmi3 else FMU2Slave
    fmu = cls(guid=md.guid, unzipDirectory=extract(fmu_path),
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName="car")
    fmu.instantiate()
    get = fmu.getFloat64 if fmi3 else fmu.getReal
    put = fmu.setFloat64 if fmi3 else fmu.setReal
    if fmi3:
        fmu.enterInitializationMode(startTime=0.0)
    else:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    inputs, outputs = [vr[n] for n in INPUTS], [vr[n] for n in OUTPUTS]
    x = get(outputs[:2])
    put(inputs, [deck(x[0]), deck(x[1]), road(x[0]), road(x[1])])
    fmu.exitInitializationMode()
    speed = get([vr["speed"]])[0]
    rows = []
    for k in range(steps + 1):
        t = k * h                                  # t = t0 + k h
        y = get(outputs)
        rows.append([t, *y])
        if k == steps:
            break
        front, rear = y[0] + speed * h, y[1] + speed * h
        put(inputs, [deck(front), deck(rear), road(front), road(rear)])
        fmu.doStep(t, h)
    fmu.terminate()
    fmu.freeInstance()
    return rows


if __name__ == "__main__":
    path, steps, h = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    print("t," + ",".join(OUTPUTS))
    for row in run(path, steps, h):
        print(",".join(repr(float(v)) for v in row))
