"""The VBI system as one use of the general master, and the ``cosim`` solver.

``build_system(scenario)`` wires the system of ``fmus.system_plan.plan``, the one
description of every scenario's FMUs (the lone half-car included): a
PlanarVehicle FMU per vehicle, a ModalBridge with a contact point per axle and a
road per lane, either the RoadProfile FMU (``roughness_from="fmu"``) or a
:class:`master.function_slave.FunctionSlave` the master evaluates from the
``vbi_cosim.core.road`` profile of the scenario (``roughness_from="master"``).
Both road kinds sit at the same place in the graph (same ports, same
dependencies), so they give the same result. ``simulate(scenario, **options)``
runs it and returns the same :class:`vbi_cosim.core.results.Result` as the
monolithic solver, with its array names (``system_plan.WHEEL_RESULTS`` says which
FMU variable each comes from).
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from vbi_cosim.core.results import Result

from vbi_cosim.fmus import system_plan

OPTIONS = ("coupling", "step", "extrapolation", "tolerance", "roughness_from", "order",
           "max_iterations", "acceleration", "slaves", "fmu_dir", "progress", "observers",
           "on_nonconvergence", "fmus")


def build_system(scenario, *, fmu_dir=None, roughness_from: str = "master",
                 slaves: str = "fmu"):
    """The VBI :class:`master.system.System` of a ``Scenario`` with any vehicles:
    the system of ``fmus.system_plan.plan`` (one PlanarVehicle FMU per vehicle, a
    ModalBridge with a contact point per axle, a road per lane). Components carry both the
    FMU and its pythonfmu class, so the same system runs with FMU or in-process
    slaves; ``slaves`` "in-process" builds no FMU for it (the classes run here).
    ``fmu_dir``: where the FMUs are built (cached by digest, see ``fmus.build``).
    Raises ValueError for a scenario the FMUs cannot run.
    """
    _check_run(scenario, roughness_from)
    return general_system(system_plan.plan(scenario, roughness_from), fmu_dir=fmu_dir,
                          slaves=slaves)


def _check_run(scenario, roughness_from: str) -> None:
    if roughness_from not in ("master", "fmu"):
        raise ValueError(f"roughness_from {roughness_from!r} must be 'master' or 'fmu'")
    if not scenario.run.vbi:
        raise ValueError("the co-simulation couples vehicle and bridge; for moving constant "
                         "loads (vbi = false) use the monolithic method")


def general_system(vbi, *, fmu_dir=None, slaves: str = "fmu", paths: dict | None = None):
    """The System of a ``fmus.system_plan.VbiPlan`` (see :func:`build_system`);
    ``paths`` {component: FMU}: those FMUs (e.g. the native ones of
    ``fmus.native.system``) instead of the pythonfmu builds."""
    from vbi_cosim.fmus.build import ensure_specs
    from vbi_cosim.master.function_slave import FunctionSlave
    from vbi_cosim.master.system import System

    fmus = [part for part in vbi.parts if part.function is None]
    if paths is None:
        paths = {}
        if slaves == "fmu":          # vehicles of one layout share one FMU
            specs = {part.spec.name: part.spec for part in fmus}
            built = ensure_specs(list(specs.values()), fmu_dir, quiet=False)
            paths = {part.name: built[part.spec.name] for part in fmus}
    missing = [part.name for part in fmus if slaves == "fmu" and part.name not in paths]
    if missing:
        raise ValueError(f"paths: no FMU for component {missing[0]!r}")
    system = System()
    for part in vbi.parts:
        if part.function is not None:
            names = {kind: [v.name for v in part.variables if v.kind == kind]
                     for kind in ("input", "output")}
            units = {v.name: v.unit for v in part.variables if v.kind != "parameter"}
            system = system.add(part.name, factory=lambda name, part=part, names=names,
                                units=units: FunctionSlave(name, names["input"],
                                                           names["output"], part.function,
                                                           units=units))
            continue
        slave_class = part.slave_class
        if part.spec.resources:
            slave_class = _with_resources(part.slave_class, part.spec)
        system = system.add(part.name, paths.get(part.name), slave_class=slave_class,
                            **part.parameters)
    for src, out, dst, inp in vbi.connections:
        system = system.connect(f"{src}.{out}", f"{dst}.{inp}")
    return system


def _with_resources(slave_class, spec):
    """``slave_class`` called with a folder of the resource files of ``spec`` (its
    build-time files), whatever folder the master offers (in this process)."""
    def make(**kwargs):
        return slave_class(**{**kwargs, "resources": str(system_plan.resources_folder(spec))})
    return make


def crossing_steps(scenario, step: float) -> int:
    """Steps of size ``step`` until the last axle of every vehicle has left the
    deck (the monolithic solver's rule, so at step = time_step both grids
    coincide)."""
    return int(math.ceil(system_plan.crossing_time(scenario) / step - 1e-9))


def nominal_values(scenario, vbi) -> dict:
    """Scale floors of the ports of a ``VbiPlan`` for the iterated coupling's
    tolerance: positions ~ span,
    forces ~ the sum of the static axle loads, deflections ~ its static midspan
    deflection w = P L^3 / (48 EI), deck rates ~ 2 pi f_1 w, deck slopes ~ w / L,
    road elevations and slopes ~ 1e-3."""
    from vbi_cosim.core.monolithic import static_loads_for
    b = scenario.bridge
    load = float(np.sum(static_loads_for(dataclasses.replace(
        scenario, run=dataclasses.replace(scenario.run, static_loads="full")))))
    w = load * b.span ** 3 / (48.0 * b.flexural_rigidity)
    f1 = _frequencies_hz(b)[0]
    scale = {"position": b.span, "contact_force": load, "deflection": w,
             "deflection_rate": 2 * math.pi * f1 * w, "elevation": 1e-3}
    out = {}
    for src, port, _, _ in vbi.connections:
        kind = port.split("_", 1)[1]
        if kind == "slope":
            value = w / b.span if src == "bridge" else 1e-3
        else:
            value = scale[kind]
        out[f"{src}.{port}"] = value
    return out


@functools.lru_cache(maxsize=16)
def _frequencies_hz(bridge) -> tuple:
    """Natural frequencies [Hz] of a (frozen, hashable) bridge, computed once."""
    from vbi_cosim.core.modal import modal_basis
    return tuple(modal_basis(bridge).frequencies_hz.tolist())


def _contact_info(info: dict, scenario, forces, contacts) -> None:
    """``contact``, ``wheel_lift_off`` and, unilateral, ``lift_offs``: the lift-offs
    seen at the communication points (from the contact flags ``contacts``)."""
    contact = scenario.run.contact
    info["contact"] = contact
    if contact == "unilateral":
        info["wheel_lift_off"] = bool(any(np.any(f <= 0.0) for f in forces))
        info["lift_offs"] = int(sum(np.count_nonzero(np.diff(c) < 0) for c in contacts))
    else:
        info["wheel_lift_off"] = bool(any(np.any(f < 0.0) for f in forces))


def plan_result(raw: Result, scenario, vbi) -> Result:
    """The raw series of a ``VbiPlan`` system under the monolithic result's names
    (``VbiPlan.results``), with the monolithic run's info keys."""
    from vbi_cosim.core.crossing import traffic_model
    arrays = {name: raw[port] for name, port in vbi.results.items() if port in raw}
    units = {name: vbi.units[name] for name in arrays}
    model, _, _ = traffic_model(scenario)
    info = dict(raw.info)
    info.update(time_step=info.get("step"), speed=scenario.run.speed,
                road_class=scenario.road.road_class, seed=scenario.road.seed,
                frequencies_hz=list(_frequencies_hz(scenario.bridge)),
                static_axle_loads=model.static_loads.tolist(),
                wheel_names=list(model.wheel_names),
                axle_offsets=model.axle_offset.tolist(), vbi=True)
    forces = [arrays[f"{w.name}_force"] for w in vbi.wheels]
    contacts = [arrays[f"{w.name}_contact"] for w in vbi.wheels]
    _contact_info(info, scenario, forces, contacts)
    return Result(raw.t, arrays, units, success=raw.success, status=raw.status,
                  message=raw.message, info=info)


def simulate(scenario, *, coupling: str = "iterative", step: float | None = None,
             extrapolation: str = "constant", tolerance: float = 1e-10,
             roughness_from: str = "master", order=None, max_iterations: int = 50,
             acceleration: str = "aitken", slaves: str = "fmu", fmu_dir=None,
             progress: bool = False, observers=(), on_nonconvergence: str = "error",
             fmus: str = "pythonfmu") -> Result:
    """Co-simulate a scenario's crossing; the ``cosim`` solver entry point.

    Args:
        coupling: "jacobi", "gauss-seidel" or "iterative".
        step: communication step [s] (default: the scenario's time step).
        extrapolation: "constant", "linear" or "quadratic" (non-iterative
            schemes; the initial guess of the iterative one).
        tolerance: relative tolerance of the iterative scheme.
        roughness_from: "master" (profile evaluated by the master) or "fmu".
        order: Gauss-Seidel component order (default from the dependencies).
        slaves: "fmu" or "in-process".
        fmus: "pythonfmu" or "native" (the compiled FMUs of ``fmus.native``,
            FMI 2.0, same variables; with slaves "fmu").
        progress: show a tqdm progress bar.
    Returns the Result with the monolithic solver's array names; ``info``
    adds coupling, step, iteration statistics and timing. Raises ValueError
    if the scenario is refused before the first step (by the master's checks
    or by an FMU, whose log line is quoted).
    """
    from vbi_cosim.master.errors import CosimError
    from vbi_cosim.master.execution import Execution
    from vbi_cosim.master.observers import ProgressBar

    h = float(step if step is not None else scenario.run.time_step)
    if not h > 0:
        raise ValueError(f"step must be > 0, got {step}")
    n = crossing_steps(scenario, h)
    if slaves not in ("fmu", "in-process"):
        raise ValueError(f"slaves {slaves!r} must be 'fmu' or 'in-process'")
    _check_run(scenario, roughness_from)
    vbi = system_plan.plan(scenario, roughness_from)
    paths = None
    if fmus == "native":
        if slaves != "fmu":
            raise ValueError(f"fmus 'native' with slaves {slaves!r}: native FMUs run as "
                             "FMUs (slaves 'fmu')")
        from vbi_cosim.fmus.native.system import ensure_fmus
        paths = ensure_fmus(scenario, "2", with_road=roughness_from == "fmu", out_dir=fmu_dir)
    elif fmus != "pythonfmu":
        raise ValueError(f"fmus {fmus!r} must be 'pythonfmu' or 'native'")
    system = general_system(vbi, fmu_dir=fmu_dir, slaves=slaves, paths=paths)
    nominal = nominal_values(scenario, vbi)
    options = dict(coupling=coupling, extrapolation=extrapolation,
                   prefer=slaves,
                   observers=[*observers, *([ProgressBar()] if progress else [])])
    if coupling == "iterative":
        options.update(tolerance=tolerance, max_iterations=max_iterations,
                       acceleration=acceleration, on_nonconvergence=on_nonconvergence,
                       nominal=nominal)
    elif coupling == "gauss-seidel" and order is not None:
        options.update(order=list(order))
    try:
        raw = Execution(system, step=h, stop_time=n * h, **options).run()
    except CosimError as exc:    # an FMU refused the scenario before the first step
        first = str(exc).splitlines()[0]
        refused = [line.split(": ", 1)[-1] for line in exc.log
                   if "bad parameter" in line or "[error]" in line]
        quote = f" ({refused[-1]})" if refused and refused[-1] not in first else ""
        raise ValueError(f"the co-simulation could not start: {first}{quote}") from exc
    result = plan_result(raw, scenario, vbi)
    result.info["roughness_from"] = roughness_from
    result.info["slaves"] = slaves
    result.info["fmus"] = fmus
    return result

