"""The VBI system of any scenario as data: which FMUs, their parameters, the wiring
and where each result array comes from.

One vehicle FMU per vehicle of ``Scenario.vehicles`` (``PlanarVehicle``, built
for its layout; the half-car is one body on two axles), one ``ModalBridge`` with
N contact points (N = all axles, vehicle 1's first, ``fmus.specs.bridge_spec``)
and one road per lane in use (the RoadProfile FMU with a point per axle of that
lane, or a function slave of the lane's profile evaluated by the master; lane k's
roughness is ``vbi_cosim.core.road.lane_road(road, k)``). A vehicle with tyre dashpots
also takes the rates of the deck and road under its wheels (the bridge's
``p{k}_deflection_rate``, ``p{k}_slope`` and the road's ``p{k}_slope``), so the
partitioned scheme has the terms the monolithic one has.

This plan is the one system of every scenario, the lone half-car included (one
body on two axles, a ModalBridge with two contact points): the master
(``vbi_cosim.master.vbi``) and the SSP export (``fmus.ssp_export``) both build
their system from it. The default FMUs of ``build.ensure_fmus``
(``HalfCarVehicle``, the front/rear ``ModalBridge`` and ``RoadProfile``) are
FMUs for other tools, not part of any plan.

Component names: ``vehicle`` (one) or ``vehicle1`` .. (several), ``bridge``,
``road`` (one lane) or ``road_lane{l}``. Result names are the monolithic
solver's: ``{wheel}_position|road|displacement|force|contact`` per wheel
(``front``/``rear`` for two axles, ``axle{i}``, ``v{k}_...`` for several
vehicles), the DOFs by name, ``body_acceleration`` (vehicle 1's body),
``midspan_displacement`` and the bridge's load effects ``{point}_{effect}``
(:data:`WHEEL_RESULTS` says which FMU variable each comes from).
"""
from __future__ import annotations

import functools
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Wheel:
    """Where one wheel's signals are: its result name, its vehicle component and
    axle number there (1-based), its contact point on the bridge and its road
    component and point there (1-based)."""

    name: str
    vehicle: str
    axle: int
    point: int
    road: str
    road_point: int


@dataclass(frozen=True)
class Part:
    """One component: instance name, the FMU's build spec, the pythonfmu class
    (or callable) that runs it in this process, parameters (SI units) and the
    FMU's variables (``fmus.interface.Variable``). ``function`` set: a road
    evaluated by the master (no FMU)."""

    name: str
    spec: object
    slave_class: object
    parameters: dict
    variables: tuple
    function: object = None


@dataclass(frozen=True)
class VbiPlan:
    """The parts, the connections ((source, output, target, input)) and the
    result map ({result name: "component.variable"}, units)."""

    parts: tuple
    connections: tuple
    results: dict
    units: dict
    wheels: tuple


def _check_vehicles(scenario) -> None:
    from vbi_cosim.core.params import HalfCar, PlanarVehicle
    for k, tv in enumerate(scenario.vehicles):
        if not isinstance(tv.vehicle, (HalfCar, PlanarVehicle)):
            raise ValueError(f"vehicle {k + 1} ({tv.vehicle.model}): the vehicle FMUs model "
                             "planar vehicles and the half-car; a sprung mass runs "
                             "monolithic only")


def vehicle_spec(vehicle, start: dict | None = None):
    """The ``FmuSpec`` of the PlanarVehicle FMU for ``vehicle`` (its layout;
    ``start`` values built in)."""
    from vbi_cosim.fmus import interface, layouts, specs
    layout = layouts.planar_layout(vehicle)
    name = "PlanarVehicle_" + "_".join(map(str, layout["axles_per_body"])) \
        + ("_rates" if layout["contact_rates"] else "")
    return specs.FmuSpec(interface.PLANAR_VEHICLE, module=interface.PLANAR_VEHICLE_MODULE,
                         start=start or {}, layout=layout, name=name)


def bridge_spec(bridge, points: int, contact_rates: bool, start: dict | None = None):
    """The ``FmuSpec`` of the ModalBridge with ``points`` contact points
    (``fmus.specs.bridge_spec``), with the deck rates when ``contact_rates``."""
    from vbi_cosim.fmus import specs
    name = f"ModalBridge_{points}" + ("_rates" if contact_rates else "")
    spec = specs.bridge_spec(bridge, points, start=start, name=name)
    if not contact_rates:
        return spec
    return specs.FmuSpec(spec.model, start=spec.start, resources=spec.resources,
                         layout={**spec.layout, "contact_rates": True}, name=name)


def road_spec(points: int, slopes: bool, start: dict | None = None):
    """The ``FmuSpec`` of a RoadProfile FMU with ``points`` points."""
    from vbi_cosim.fmus import interface, specs
    return specs.FmuSpec(interface.ROAD, start=start or {},
                         layout={"points": points, "slopes": slopes},
                         name=f"RoadProfile_{points}" + ("_slopes" if slopes else ""))


def vehicle_parameters(tv, run) -> dict:
    """The PlanarVehicle parameters of a resolved ``TrafficVehicle`` in a run."""
    from vbi_cosim.fmus import parameters
    return {**parameters.planar_vehicle_parameters(tv.vehicle), "speed": float(tv.speed),
            "direction": int(tv.direction), "initial_front_axle_position": float(tv.start),
            "beta": run.beta, "gamma": run.gamma, "substeps": 1,
            "unilateral_contact": run.contact == "unilateral"}


def road_parameters(road, lane: int) -> dict:
    """The RoadProfile parameters of lane ``lane`` of ``road`` (``lane_road``)."""
    from vbi_cosim.fmus import interface
    from vbi_cosim.core.road import lane_road
    lane_params = lane_road(road, lane)
    out = {v.name: getattr(lane_params, v.name) for v in interface.ROAD_VARIABLES
           if v.kind == "parameter" and v.name != "profile"}
    out["profile"] = str(Path(road.profile).resolve()) if road.profile else ""
    return out


def plan(scenario, roughness_from: str = "master") -> VbiPlan:
    """The :class:`VbiPlan` of a scenario with any vehicles (module docstring).
    Raises ValueError for a vehicle the FMUs do not model."""
    from vbi_cosim.core.crossing import lane_profiles, traffic_model
    from vbi_cosim.fmus import interface, layouts
    from vbi_cosim.fmus.bridge_fmu import ModalBridge
    from vbi_cosim.fmus.planar_vehicle_fmu import with_layout
    from vbi_cosim.fmus.road_fmu import RoadProfile

    _check_vehicles(scenario)
    vehicles = scenario.vehicles
    model, dof_slices, wheel_slices = traffic_model(scenario)
    several = len(vehicles) > 1
    lanes = sorted({tv.lane for tv in vehicles})
    road_names = {lane: "road" if len(lanes) == 1 else f"road_lane{lane}" for lane in lanes}
    parts, wheels, connections = [], [], []
    per_lane = {lane: 0 for lane in lanes}
    rates_of_lane = {lane: False for lane in lanes}
    point = 0
    for k, (tv, wheel_slice) in enumerate(zip(vehicles, wheel_slices), start=1):
        name = f"vehicle{k}" if several else "vehicle"
        spec = vehicle_spec(tv.vehicle)
        parts.append(Part(name, spec, with_layout(spec.layout),
                          vehicle_parameters(tv, scenario.run),
                          interface.planar_vehicle_variables(spec.layout)))
        rates_of_lane[tv.lane] |= spec.layout["contact_rates"]
        for i, wheel_name in enumerate(model.wheel_names[wheel_slice], start=1):
            point += 1
            per_lane[tv.lane] += 1
            wheels.append(Wheel(wheel_name, name, i, point, road_names[tv.lane],
                                per_lane[tv.lane]))
    rates = {part.name: part.spec.layout["contact_rates"] for part in parts}
    any_rates = any(rates.values())
    run = scenario.run
    bridge_start = {"beta": run.beta, "gamma": run.gamma, "substeps": 1}
    bspec = bridge_spec(scenario.bridge, point, any_rates, bridge_start)
    parts.append(Part("bridge", bspec, functools.partial(ModalBridge, layout=bspec.layout),
                      dict(bspec.start), interface.bridge_variables(bspec.layout)))
    profiles = lane_profiles(scenario)
    for lane in lanes:
        n, slopes = per_lane[lane], rates_of_lane[lane]
        rspec = road_spec(n, slopes)
        variables = interface.road_variables(rspec.layout)
        function = None
        if roughness_from == "master":
            function = road_function(profiles[lane], n, slopes)
        parts.append(Part(road_names[lane], rspec,
                          functools.partial(RoadProfile, layout=rspec.layout),
                          road_parameters(scenario.road, lane), variables, function))
    part_layouts = {part.name: part.spec.layout for part in parts}
    for w in wheels:
        axle = functools.partial(layouts.axle_port, w.axle)
        position, force, deflection = layouts.contact_point_names(bspec.layout, w.point)
        at, elevation, slope = layouts.road_point_names(part_layouts[w.road], w.road_point)
        connections += [
            (w.vehicle, axle("position"), "bridge", position),
            (w.vehicle, axle("contact_force"), "bridge", force),
            ("bridge", deflection, w.vehicle, axle("deck_deflection")),
            (w.vehicle, axle("position"), w.road, at),
            (w.road, elevation, w.vehicle, axle("road_elevation"))]
        if rates[w.vehicle]:
            rate, deck_slope = layouts.deck_rate_names(w.point)
            connections += [
                ("bridge", rate, w.vehicle, axle("deck_deflection_rate")),
                ("bridge", deck_slope, w.vehicle, axle("deck_slope")),
                (w.road, slope, w.vehicle, axle("road_slope"))]
    results, units = _result_map(wheels, model, dof_slices, parts, part_layouts)
    return VbiPlan(tuple(parts), tuple(connections), results, units, tuple(wheels))


WHEEL_RESULTS = {
    # Result array {wheel}_<key>: (component, the FMU quantity it comes from)
    "position": ("vehicle", "position"),           # PlanarVehicle axle{i}_position
    "road": ("road", "elevation"),                 # RoadProfile p{k}_elevation
    "displacement": ("bridge", "deflection"),      # ModalBridge p{k}_deflection
    "force": ("vehicle", "contact_force"),         # PlanarVehicle axle{i}_contact_force
    "contact": ("vehicle", "contact"),             # PlanarVehicle axle{i}_contact
}
"""The one table where a ``Result`` name (the monolithic solver's, also the CSV
columns and summary keys of ``simulate``) differs from the FMU variable it comes
from: per wheel (the FMUs number axles and contact points, the Result names
wheels), and ``midspan_displacement`` = the ModalBridge's ``midspan_deflection``
(:data:`MIDSPAN`). The DOFs, ``body_acceleration`` and the load effects
``{point}_{effect}`` carry the FMU's names (a DOF prefixed by its vehicle's
``v{k}_`` when there are several)."""
MIDSPAN = ("midspan_displacement", "midspan_deflection")
"""(Result name, ModalBridge output) of the deflection at the reference midspan."""


def _wheel_port(w: Wheel, key: str, part_layouts: dict) -> str:
    from vbi_cosim.fmus import layouts
    component, quantity = WHEEL_RESULTS[key]
    if component == "vehicle":
        return f"{w.vehicle}.{layouts.axle_port(w.axle, quantity)}"
    if component == "bridge":
        names = layouts.contact_point_names(part_layouts["bridge"], w.point)
        return "bridge." + dict(zip(("position", "contact_force", "deflection"), names))[quantity]
    names = layouts.road_point_names(part_layouts[w.road], w.road_point)
    return f"{w.road}." + dict(zip(("position", "elevation", "slope"), names))[quantity]


def _result_map(wheels, model, dof_slices, parts, part_layouts):
    """{Result name: "component.variable"} and {Result name: unit} (``WHEEL_RESULTS``)."""
    from vbi_cosim.fmus import layouts
    results, units = {MIDSPAN[0]: f"bridge.{MIDSPAN[1]}"}, {MIDSPAN[0]: "m"}
    wheel_units = {"position": "m", "road": "m", "displacement": "m", "force": "N",
                   "contact": ""}
    for w in wheels:
        for key in WHEEL_RESULTS:
            results[f"{w.name}_{key}"] = _wheel_port(w, key, part_layouts)
            units[f"{w.name}_{key}"] = wheel_units[key]
    vehicle_parts = [p for p in parts if p.name.startswith("vehicle")]
    for part, dofs in zip(vehicle_parts, dof_slices):
        names = model.dof_names[dofs]
        own = layouts.planar_dof_names(part.spec.layout)
        for combined, local, unit in zip(names, own, model.dof_units[dofs]):
            results[combined] = f"{part.name}.{local}"
            units[combined] = unit
    results["body_acceleration"] = f"{vehicle_parts[0].name}.body_acceleration"
    units["body_acceleration"] = "m/s2"
    bridge = next(p for p in parts if p.name == "bridge")
    points = {name for w in wheels for name in (
        layouts.contact_point_names(bridge.spec.layout, w.point)[2],
        *layouts.deck_rate_names(w.point))}
    for v in bridge.variables:                   # the load effects at named points
        if v.kind == "output" and v.name not in points and v.name != MIDSPAN[1]:
            results[v.name] = f"bridge.{v.name}"
            units[v.name] = v.unit
    return results, units


def road_function(profile, points: int, slopes: bool):
    """outputs = [r(x_1..x_N), (dr/dx(x_1..x_N))] of a ``vbi_cosim.core.road.RoadProfile``:
    the core's own ``elevation`` and ``slope``, the one road interpolation."""
    if slopes:
        return lambda x: np.concatenate([profile.elevation(x), profile.slope(x)])
    return profile.elevation


def resources_folder(spec) -> Path:
    """A folder holding the resource files of ``spec`` (``FmuSpec.resources``), for
    its class run in this process without building the FMU: written once into
    the build cache under the spec's digest (``fmus.build.cache_root``)."""
    from vbi_cosim.fmus.build import cache_root
    folder = cache_root() / "resources" / spec.digest()[:16]
    if not folder.is_dir():
        folder.parent.mkdir(parents=True, exist_ok=True)
        tmp = spec.write_resources(tempfile.mkdtemp(prefix=".resources-", dir=folder.parent))
        try:
            tmp.rename(folder)
        except OSError:                  # written by another process meanwhile
            shutil.rmtree(tmp, ignore_errors=True)
    return folder


def crossing_time(scenario) -> float:
    """Time [s] until the last axle of every vehicle has left the deck, plus the
    run's extra time (the monolithic solver's rule, ``crossing.step_count``)."""
    from vbi_cosim.core.params import travel_distance
    span = scenario.bridge.span
    return max(travel_distance(tv, span) / tv.speed for tv in scenario.vehicles) \
        + scenario.run.extra_time
