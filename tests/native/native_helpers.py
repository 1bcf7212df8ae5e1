"""Scenarios and helpers of the native FMU tests (module name unique in the suite)."""
from __future__ import annotations

import dataclasses
import shutil

import numpy as np
import pytest

from vbi_cosim.core import presets
from vbi_cosim.core.params import Bridge, Road, Run, Scenario, TrafficVehicle

needs_gcc = pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None,
                               reason="no C compiler")

SPEED, APPROACH, BUMP_AT, BUMP_LENGTH = 20.0, 8.0, -6.0, 0.8


def rel_error(a, b):
    scale = np.max(np.abs(b))
    diff = np.max(np.abs(np.asarray(a, dtype=float) - b))
    return diff / scale if scale > 0 else diff


def coarse_teesta(vehicle, road_class="none", **changes):
    """Teesta with 4 modes on 20 elements, 3 m approach, 100 km/h, dt = 10 ms."""
    s = presets.teesta()
    return dataclasses.replace(
        s, vehicle=vehicle, bridge=dataclasses.replace(s.bridge, modes=4, elements=20),
        road=dataclasses.replace(s.road, approach=3.0, road_class=road_class, seed=3),
        run=dataclasses.replace(s.run, time_step=0.01, speed=100 / 3.6), **changes)


def bump_scenario(tmp_path, height=0.12, dt=1e-3, vehicle=None):
    """A 12 cm cosine bump on a smooth road 6 m before a 10 m span: both wheels of
    the half-car leave the road (unilateral tyres)."""
    x = np.arange(-20.0, 30.0, 0.005)
    s = (x - BUMP_AT) / BUMP_LENGTH
    z = np.where((s > 0) & (s < 1), 0.5 * height * (1 - np.cos(2 * np.pi * s)), 0.0)
    path = tmp_path / f"bump-{height:g}.csv"
    np.savetxt(path, np.column_stack([x, z]), delimiter=",")
    bridge = Bridge(span=10.0, flexural_rigidity=6.96e10, mass_per_length=6818.5,
                    elements=10, modes=4)
    return Scenario(bridge, vehicle or presets.h20_44(), Road(approach=APPROACH, profile=str(path)),
                    Run(speed=SPEED, time_step=dt, contact="unilateral"))


def scenarios(tmp_path) -> dict:
    """The scenarios of issue 22, by name."""
    h = dataclasses.replace(presets.teesta(),
                            road=dataclasses.replace(presets.teesta().road, road_class="A-B",
                                                     seed=3))
    a, b = presets.vehicle_preset("hs20-44"), presets.vehicle_preset("eu-5-axle")
    return {
        "half-car-AB": dataclasses.replace(h, run=dataclasses.replace(h.run, time_step=0.01)),
        "eu-5-axle": coarse_teesta(b, "A-B"),
        "continuous-3": dataclasses.replace(coarse_teesta(presets.h20_44()),
                                            bridge=presets.continuous_3_bridge()),
        "two-lane-meeting": coarse_teesta(a, "A-B", traffic=(
            TrafficVehicle(a), TrafficVehicle(b, direction=-1, lane=1))),
        "bump-lift-off": bump_scenario(tmp_path),
    }


