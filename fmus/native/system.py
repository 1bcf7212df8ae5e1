"""The native FMUs of a scenario and the VBI system over them.

:func:`scenario_models` gives, for any scenario the pythonfmu FMUs run, the
native model of each component with the parameter values the master sets (the
same as the pythonfmu system's: ``interface.scenario_parameters`` for a lone
half-car on a simple span, ``fmus.system_plan.plan`` otherwise); each native FMU
is built with those values as its start values, so a host that sets nothing
runs the scenario. :func:`simulate` co-simulates the scenario with our master
over native FMUs and returns the monolithic solver's Result.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from . import build


@dataclass(frozen=True)
class NativePart:
    """One component: its instance name, native model and parameter values."""

    name: str
    native: build.NativeModel
    parameters: dict


def is_half_car_system(scenario) -> bool:
    """A lone half-car on the simple span: the HalfCarVehicle, ModalBridge and
    RoadProfile system with the twins' default interfaces (else the system of
    ``fmus.system_plan.plan``)."""
    from vbi_cosim.fmus import system_plan
    return system_plan.is_legacy(scenario) and scenario.bridge.is_simple


def scenario_models(scenario, with_road: bool = True) -> tuple:
    """The :class:`NativePart` of every FMU of the scenario's system (vehicles,
    bridge, roads), their FMU file stems distinct (one FMU per vehicle: its
    matrices are baked)."""
    from vbi_cosim.core import road as road_module
    from vbi_cosim.fmus import interface, system_plan
    if is_half_car_system(scenario):
        params = interface.scenario_parameters(scenario)
        parts = [NativePart("vehicle", build.half_car_vehicle(scenario.vehicle, params["vehicle"]),
                            params["vehicle"]),
                 NativePart("bridge", build.modal_bridge(scenario.bridge, params["bridge"]),
                            params["bridge"])]
        if with_road:
            road = dict(params["road"])
            if road.get("profile"):          # as the master sets it: an absolute path
                road["profile"] = str(Path(road["profile"]).resolve())
            parts.append(NativePart("road", build.road_profile_model(
                road_module.road_profile(scenario.road), road), road))
        return tuple(parts)
    from vbi_cosim.core.crossing import lane_profiles
    vbi = system_plan.plan(scenario, "fmu")
    profiles = lane_profiles(scenario)
    vehicles = {f"vehicle{k}" if len(scenario.vehicles) > 1 else "vehicle": tv
                for k, tv in enumerate(scenario.vehicles, start=1)}
    parts = []
    for part in vbi.parts:
        if part.name in vehicles:
            native = build.planar_vehicle(vehicles[part.name].vehicle, part.parameters,
                                          f"{part.spec.name}_{part.name}")
        elif part.name == "bridge":
            native = build.modal_bridge(scenario.bridge, part.parameters, part.spec.layout,
                                        part.spec.name)
        else:
            if not with_road:
                continue
            lane = next(tv.lane for tv in scenario.vehicles
                        if part.name in ("road", f"road_lane{tv.lane}"))
            native = build.road_profile_model(profiles[lane], part.parameters, part.spec.layout,
                                              f"{part.spec.name}_{part.name}")
        parts.append(NativePart(part.name, native, dict(part.parameters)))
    return tuple(parts)


def build_fmus(scenario, out_dir, fmi_version: str = "2", with_road: bool = True) -> dict:
    """Write the scenario's native FMUs into ``out_dir``: {component: path}."""
    return {p.name: build.write_fmu(p.native, out_dir, fmi_version)
            for p in scenario_models(scenario, with_road)}


def system(scenario, paths: dict):
    """The master's System of the scenario over the native FMUs ``paths``
    ({component: FMU}, from :func:`build_fmus`), wired as the pythonfmu one."""
    from vbi_cosim.fmus import interface, system_plan
    from vbi_cosim.master.system import System
    out = System()
    parts = scenario_models(scenario)
    for p in parts:
        out = out.add(p.name, str(paths[p.name]), **p.parameters)
    if is_half_car_system(scenario):
        connections = interface.VBI_CONNECTIONS + interface.ROAD_CONNECTIONS
    else:
        connections = system_plan.plan(scenario, "fmu").connections
    for src, port, dst, inp in connections:
        out = out.connect(f"{src}.{port}", f"{dst}.{inp}")
    return out


def simulate(scenario, paths: dict, *, coupling: str = "iterative", tolerance: float = 1e-10,
             max_iterations: int = 50, step: float | None = None):
    """Co-simulate the scenario with our master over the native FMUs ``paths``
    (``build_fmus``): the Result of ``master.vbi.cosim.simulate`` (same arrays)."""
    from vbi_cosim.fmus import system_plan
    from vbi_cosim.master.execution import Execution
    from vbi_cosim.master.vbi import cosim
    h = float(step if step is not None else scenario.run.time_step)
    n = int(math.ceil(system_plan.crossing_time(scenario) / h - 1e-9))
    vbi = None if is_half_car_system(scenario) else system_plan.plan(scenario, "fmu")
    nominal = cosim.nominal_values(scenario) if vbi is None \
        else cosim.plan_nominal_values(scenario, vbi)
    options = dict(coupling=coupling, extrapolation="constant", prefer="fmu")
    if coupling == "iterative":
        options.update(tolerance=tolerance, max_iterations=max_iterations,
                       acceleration="aitken", on_nonconvergence="error", nominal=nominal)
    raw = Execution(system(scenario, paths), step=h, stop_time=n * h, **options).run()
    return cosim.vbi_result(raw, scenario) if vbi is None else cosim.plan_result(raw, scenario, vbi)


def fmu_paths(folder) -> dict:
    return {p.stem: p for p in Path(folder).glob("*.fmu")}
