"""The native FMUs of a scenario: the system of ``fmus.system_plan.plan``.

:func:`scenario_models` gives, for every FMU component of the plan (a
PlanarVehicle per vehicle, the ModalBridge with a contact point per axle, a
RoadProfile per lane), its native model: the same model identifier, variables
(``part.variables``: names, value references, causalities, units, declared
dependencies) and parameter values (``part.parameters``) as the pythonfmu FMU
the plan builds, the values baked in as start values, so a host that sets
nothing runs the scenario. The FMU files are named as in the pythonfmu SSP
(``<model>_<component>.fmu``, :func:`file_stem`). :func:`simulate` runs them in
our master as the ``cosim`` solver runs the pythonfmu ones
(``master.vbi.cosim.general_system``) and returns the monolithic solver's
Result; :func:`ensure_fmus` keeps them in the FMU cache for
``solve(s, "cosim", fmus="native")``.

:func:`default_models` are the native twins of the default FMUs for other tools
(``fmus.build.ensure_fmus``: HalfCarVehicle, the front/rear ModalBridge and
RoadProfile with their published names), part of no plan.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

from . import build, models


@dataclass(frozen=True)
class NativePart:
    """One component: its instance name, native model and parameter values."""

    name: str
    native: models.NativeModel
    parameters: dict


def file_stem(part) -> str:
    """The FMU file stem of a plan part: ``<model>_<component>``, the name the
    pythonfmu SSP export gives the same component's FMU (one FMU per component:
    its data are baked)."""
    return f"{part.spec.model}_{part.name}"


def scenario_models(scenario, with_road: bool = True) -> tuple:
    """The :class:`NativePart` of every FMU component of
    ``system_plan.plan(scenario, "fmu")`` (without the roads if not
    ``with_road``). Raises ValueError for a scenario the FMUs do not model."""
    from vbi_cosim.core.crossing import lane_profiles
    from vbi_cosim.fmus import interface, system_plan
    vbi = system_plan.plan(scenario, "fmu")
    vehicles = iter(tv.vehicle for tv in scenario.vehicles)       # the plan's order
    profiles = lane_profiles(scenario)
    lanes = iter(sorted({tv.lane for tv in scenario.vehicles}))   # one road each
    parts = []
    for part in vbi.parts:
        model = part.spec.model
        if model == interface.PLANAR_VEHICLE:
            native = models.planar_vehicle(next(vehicles), part.parameters, file_stem(part))
        elif model == interface.BRIDGE:
            native = models.modal_bridge(scenario.bridge, part.parameters, part.spec.layout,
                                        file_stem(part))
        elif model == interface.ROAD:
            profile = profiles[next(lanes)]
            if not with_road:
                continue
            native = models.road_profile_model(profile, part.parameters, part.spec.layout,
                                              file_stem(part))
        else:
            raise ValueError(f"component {part.name}: no native model of {model}")
        if [v.name for v in native.variables] != [v.name for v in part.variables]:
            raise RuntimeError(f"native {model} of {part.name}: its variables are not the "
                               "plan's")
        parts.append(NativePart(part.name, native, dict(part.parameters)))
    return tuple(parts)


def build_fmus(scenario, out_dir, fmi_version: str = "2", with_road: bool = True) -> dict:
    """Write the scenario's native FMUs into ``out_dir``: {component: path}."""
    return {p.name: build.write_fmu(p.native, out_dir, fmi_version)
            for p in scenario_models(scenario, with_road)}


def ensure_fmus(scenario, fmi_version: str = "2", with_road: bool = True,
                out_dir=None) -> dict:
    """{component: path} of the scenario's native FMUs, written only if missing:
    into ``out_dir``, else into the FMU cache (``fmus.build.cache_root()``,
    folder ``native/<digest of the FMU's content>``)."""
    from vbi_cosim.fmus.build import cache_root
    out = {}
    for p in scenario_models(scenario, with_road):
        if out_dir is not None:
            out[p.name] = build.write_fmu(p.native, out_dir, fmi_version)
            continue
        entries = build.fmu_entries(p.native, str(fmi_version))
        digest = hashlib.sha256(entries["modelDescription.xml"]
                                + entries[f"resources/{models.DATA_FILE}"]).hexdigest()
        folder = cache_root() / "native" / f"fmi{fmi_version}-{digest[:16]}"
        path = folder / f"{p.native.name}.fmu"
        out[p.name] = path if path.is_file() else build.write_fmu(p.native, folder,
                                                                   fmi_version)
    return out


def default_models(scenario) -> dict:
    """{component: NativeModel} of the native twins of the default FMUs
    (HalfCarVehicle, the simple-span ModalBridge and the RoadProfile with the
    published front/rear names) with the values of ``scenario``, a lone half-car
    on a simple span (ValueError otherwise)."""
    from vbi_cosim.core import road as road_module
    from vbi_cosim.core.params import HalfCar
    from vbi_cosim.fmus import parameters
    if len(scenario.vehicles) != 1 or not isinstance(scenario.vehicle, HalfCar) \
            or not scenario.bridge.is_simple:
        raise ValueError("the default FMUs are a lone half-car on a simple span")
    params = parameters.scenario_parameters(scenario)
    road = dict(params["road"])
    if road.get("profile"):
        road["profile"] = str(Path(road["profile"]).resolve())
    return {"vehicle": models.half_car_vehicle(scenario.vehicle, params["vehicle"]),
            "bridge": models.modal_bridge(scenario.bridge, params["bridge"]),
            "road": models.road_profile_model(road_module.road_profile(scenario.road), road)}


def build_default_fmus(scenario, out_dir, fmi_version: str = "2") -> dict:
    """Write the :func:`default_models` of ``scenario`` into ``out_dir`` as
    HalfCarVehicle.fmu, ModalBridge.fmu, RoadProfile.fmu: {component: path}."""
    return {name: build.write_fmu(native, out_dir, fmi_version)
            for name, native in default_models(scenario).items()}


def simulate(scenario, paths: dict, *, coupling: str = "iterative", tolerance: float = 1e-10,
             max_iterations: int = 50, step: float | None = None):
    """Co-simulate the scenario with our master over its native FMUs ``paths``
    ({component: FMU}, :func:`build_fmus`), the roads included: the Result of
    ``master.vbi.cosim.simulate`` (same arrays and info)."""
    from vbi_cosim.fmus import system_plan
    from vbi_cosim.master.execution import Execution
    from vbi_cosim.master.vbi import cosim
    h = float(step if step is not None else scenario.run.time_step)
    vbi = system_plan.plan(scenario, "fmu")
    options = dict(coupling=coupling, extrapolation="constant", prefer="fmu")
    if coupling == "iterative":
        options.update(tolerance=tolerance, max_iterations=max_iterations,
                       acceleration="aitken", on_nonconvergence="error",
                       nominal=cosim.nominal_values(scenario, vbi))
    system = cosim.general_system(vbi, paths=paths)
    raw = Execution(system, step=h, stop_time=cosim.crossing_steps(scenario, h) * h,
                    **options).run()
    return cosim.plan_result(raw, scenario, vbi)
