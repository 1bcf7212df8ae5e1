"""SSP 1.0 export of the VBI system: SystemStructure.ssd + the FMUs in resources/.

The SSD lists the components (a lone half-car's three: HalfCarVehicle, ModalBridge,
RoadProfile; else a vehicle FMU per vehicle, the bridge and a road per lane) with
their connectors (unit on every Real), the parameter values of a scenario as
inline ParameterBindings, the connections of ``fmus.interface``, system output
connectors (midspan deflection and contact forces, ``interface.SYSTEM_OUTPUTS``)
wired from the components, the SI units, a DefaultExperiment (start 0, stop = the
crossing time rounded up to a whole number of steps) and the OMSimulator
``org.openmodelica`` fixed-step annotation.

The FMUs packed are built with the scenario's values as their start values
(``interface.start_values``), so a host that ignores the SSD's parameter bindings
still runs the scenario the SSP was exported for.
"""
from __future__ import annotations

import dataclasses
import math
import os
import tempfile
import zipfile
from pathlib import Path
from xml.dom.minidom import parseString
from xml.etree.ElementTree import Element, SubElement, tostring

from . import interface, system_plan
from .build import add_entry, ensure_fmu, ensure_fmus, ensure_specs
from .native_host import link_libpython
from .specs import FmuSpec, bridge_spec

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}


def _q(tag: str) -> str:
    prefix, name = tag.split(":")
    return f"{prefix}:{name}"


def _value(v: interface.Variable, value) -> tuple[str, str]:
    if v.type == "Real":
        return "Real", repr(float(value))
    if v.type == "Integer":
        return "Integer", str(int(value))
    if v.type == "Boolean":
        return "Boolean", "true" if value else "false"
    return "String", str(value)


def system_structure(parameters: dict, stop_time: float, step: float,
                     with_road: bool = True, name: str = "VBI",
                     system_outputs: bool = True, variables: dict | None = None,
                     vbi_connections: tuple | None = None) -> Element:
    """The SSD tree of the half-car system. ``parameters``: {component: {parameter:
    value}} (see ``interface.scenario_parameters``); ``system_outputs``: declare
    the system output connectors and connect them (SSP 1.0: a connection without
    ``endElement`` ends on the system). ``variables`` = {model: variables}
    replaces ``interface.VARIABLES`` of those models and ``vbi_connections`` the
    vehicle-bridge wiring ``interface.VBI_CONNECTIONS`` (a layout-built bridge,
    :func:`layout_bridge`)."""
    tables = {**interface.VARIABLES, **(variables or {})}
    components = [(comp, f"resources/{model}.fmu", tables[model], parameters.get(comp, {}))
                  for comp, model in interface.COMPONENTS.items()
                  if with_road or model != interface.ROAD]
    wiring = (interface.VBI_CONNECTIONS if vbi_connections is None else vbi_connections) \
        + (interface.ROAD_CONNECTIONS if with_road else ())
    exposed = [(comp, out, out) for comp, out in interface.SYSTEM_OUTPUTS] \
        if system_outputs else []
    return structure(components, wiring, exposed, stop_time, step, name)


def structure(components, connections, exposed, stop_time: float, step: float,
              name: str = "VBI") -> Element:
    """The SSD tree of any system: ``components`` [(name, source in the archive,
    variables (``interface.Variable``), {parameter: value})], ``connections``
    [(source, output, target, input)], ``exposed`` [(component, output, system
    connector name)] (system outputs), a DefaultExperiment to ``stop_time`` [s]
    and the fixed-step annotation of ``step`` [s]."""
    tables = {comp: {v.name: v for v in variables} for comp, _, variables, _ in components}
    root = Element(_q("ssd:SystemStructureDescription"),
                   {f"xmlns:{p}": uri for p, uri in NS.items()} | {"name": name,
                                                                    "version": "1.0"})
    system = SubElement(root, _q("ssd:System"), name=name)
    if exposed:
        outputs = SubElement(system, _q("ssd:Connectors"))
    for comp, out, connector in exposed:
        c = SubElement(outputs, _q("ssd:Connector"), name=connector, kind="output")
        SubElement(c, _q("ssc:Real"), unit=tables[comp][out].unit)
    elements = SubElement(system, _q("ssd:Elements"))
    for comp, source, variables, values in components:
        el = SubElement(elements, _q("ssd:Component"), name=comp,
                        type="application/x-fmu-sharedlibrary", source=source)
        connectors = SubElement(el, _q("ssd:Connectors"))
        for v in variables:
            c = SubElement(connectors, _q("ssd:Connector"), name=v.name, kind=v.kind)
            attrib = {"unit": v.unit} if v.type == "Real" else {}
            SubElement(c, _q(f"ssc:{v.type}"), attrib)
        if values:
            bindings = SubElement(el, _q("ssd:ParameterBindings"))
            binding = SubElement(bindings, _q("ssd:ParameterBinding"))
            pv = SubElement(binding, _q("ssd:ParameterValues"))
            pset = SubElement(pv, _q("ssv:ParameterSet"), version="1.0", name=comp)
            plist = SubElement(pset, _q("ssv:Parameters"))
            for pname, value in values.items():
                v = tables[comp][pname]
                kind, text = _value(v, value)
                p = SubElement(plist, _q("ssv:Parameter"), name=pname)
                attrib = {"value": text}
                if kind == "Real":
                    attrib["unit"] = v.unit
                SubElement(p, _q(f"ssv:{kind}"), attrib)
    wired = SubElement(system, _q("ssd:Connections"))
    for src, out, dst, inp in connections:
        SubElement(wired, _q("ssd:Connection"), startElement=src,
                   startConnector=out, endElement=dst, endConnector=inp)
    for comp, out, connector in exposed:             # no endElement: the system's
        SubElement(wired, _q("ssd:Connection"), startElement=comp,
                   startConnector=out, endConnector=connector)
    annotations = SubElement(system, _q("ssd:Annotations"))
    ann = SubElement(annotations, _q("ssc:Annotation"), type="org.openmodelica")
    oms = SubElement(ann, _q("oms:Annotations"))
    info = SubElement(oms, _q("oms:SimulationInformation"))
    SubElement(info, _q("oms:FixedStepMaster"), description="oms-ma",
               stepSize=repr(float(step)), absoluteTolerance="1e-4",
               relativeTolerance="1e-4")
    units = SubElement(root, _q("ssd:Units"))
    used = sorted({v.unit for _, _, variables, _ in components for v in variables
                   if v.type == "Real"})
    for u in used:
        unit = SubElement(units, _q("ssc:Unit"), name=u)
        SubElement(unit, _q("ssc:BaseUnit"), {k: str(e) for k, e in interface.UNITS[u].items()})
    SubElement(root, _q("ssd:DefaultExperiment"), startTime="0.0",
               stopTime=repr(float(stop_time)))
    return root


def _linked(model: str, data: bytes) -> bytes:
    """The bytes of an FMU after :func:`native_host.link_libpython`, done on a copy."""
    with tempfile.TemporaryDirectory(prefix="vbi-link-") as tmp:
        copy = Path(tmp) / f"{model}.fmu"
        copy.write_bytes(data)
        return link_libpython(copy).read_bytes()


def stop_time_on_grid(duration: float, step: float) -> float:
    """The smallest whole number of steps covering ``duration``, times ``step`` [s]
    (``duration / step`` within 1e-9 of an integer counts as that integer)."""
    n = duration / step
    steps = round(n) if abs(n - round(n)) <= 1e-9 * max(1.0, n) else math.ceil(n)
    return steps * step


def write_ssp(out: str | os.PathLike, scenario, fmus: dict | None = None, *,
              with_road: bool = True, fmu_dir=None, system_outputs: bool = True,
              native_host: bool = False) -> Path:
    """Write the SSP archive of ``scenario`` to ``out``: for a lone half-car the
    HalfCarVehicle system, for any other vehicle list :func:`write_plan_ssp`.

    ``system_outputs`` False leaves out the system output connectors, for hosts
    that cannot read connections ending on the system (libcosim 0.0.6 and ecos
    0.7.2 refuse the whole file). ``native_host`` packs copies of the FMUs made
    loadable by a host without Python of its own (:func:`native_host.link_libpython`,
    which says when that is safe; RuntimeError saying what is missing).

    ``fmus`` = {model identifier: FMU path} packs those FMUs as they are; by
    default the FMUs are built (or taken from the cache, or from ``fmu_dir``) with
    the scenario's values as start values. The archive is written to a temporary
    file beside ``out`` and renamed, so a failure leaves no partial archive.
    """
    out = Path(out)
    if not system_plan.is_legacy(scenario):
        if fmus is not None:
            raise ValueError("write_ssp: fmus = {...} packs the three default FMUs of a "
                             "lone half-car; this scenario's FMUs are built for it")
        return write_plan_ssp(out, scenario, with_road=with_road, fmu_dir=fmu_dir,
                              system_outputs=system_outputs, native_host=native_host)
    if fmus is None:
        starts = interface.start_values(scenario)
        if not scenario.bridge.is_simple:        # the layout build below replaces it
            starts.pop(interface.BRIDGE, None)
        fmus = ensure_fmus(fmu_dir, quiet=False, start_values=starts)
    params = interface.scenario_parameters(scenario)
    layout = {}
    if not scenario.bridge.is_simple:
        fmus, params, layout = layout_bridge(scenario, fmus, params, fmu_dir)
    if not with_road:
        params.pop("road")
    packed = {model: Path(path).read_bytes() for model, path in fmus.items()}
    if native_host:
        packed = {model: _linked(model, data) for model, data in packed.items()}
    stop = stop_time_on_grid(interface.crossing_time(scenario), scenario.run.time_step)
    tree = system_structure(params, stop, scenario.run.time_step, with_road,
                            system_outputs=system_outputs,
                            **(layout_bridge_structure(layout) if layout else {}))
    return _write_archive(out, tree, {f"{model}.fmu": packed[model]
                                      for comp, model in interface.COMPONENTS.items()
                                      if with_road or model != interface.ROAD})


def _write_archive(out: Path, tree: Element, fmus: dict) -> Path:
    """The SSP at ``out``: the SSD of ``tree`` and ``fmus`` ({file name: bytes}) in
    resources/, written beside ``out`` and renamed (no partial archive left)."""
    xml = parseString(tostring(tree, "utf-8")).toprettyxml(indent="  ", encoding="UTF-8")
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f".{out.name}.partial")
    try:
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as zf:
            add_entry(zf, "SystemStructure.ssd", xml)
            for name, data in fmus.items():
                add_entry(zf, f"resources/{name}", data)
        os.replace(partial, out)
    finally:
        partial.unlink(missing_ok=True)
    return out


def write_plan_ssp(out: str | os.PathLike, scenario, *, with_road: bool = True,
                   fmu_dir=None, system_outputs: bool = True,
                   native_host: bool = False) -> Path:
    """The SSP of any vehicle list (``system_plan.plan``): a PlanarVehicle FMU per
    vehicle (``vehicle`` or ``vehicle1`` ..), the ModalBridge with a contact point
    per axle, a RoadProfile FMU per lane (``road`` or ``road_lane{l}``; left out
    with ``with_road`` false, the road inputs then stay 0). Each FMU is built with
    its component's values as start values (file ``<model>_<component>.fmu``), so a
    host that ignores the bindings runs the scenario too. System outputs:
    ``midspan_deflection`` and ``<wheel>_contact_force`` of every wheel (the
    monolithic result's wheel names). Options as :func:`write_ssp`."""
    out = Path(out)
    vbi = system_plan.plan(scenario, roughness_from="fmu")
    parts = [p for p in vbi.parts if with_road or p.spec.model != interface.ROAD]
    specs = {p.name: FmuSpec(p.spec.model, module=p.spec.module, start=p.parameters,
                             layout=p.spec.layout, resources=p.spec.resources,
                             name=f"{p.spec.model}_{p.name}") for p in parts}
    paths = ensure_specs(list(specs.values()), fmu_dir, quiet=False)
    packed = {name: Path(paths[spec.name]).read_bytes() for name, spec in specs.items()}
    if native_host:
        packed = {name: _linked(specs[name].model, data) for name, data in packed.items()}
    names = {p.name for p in parts}
    components = [(p.name, f"resources/{specs[p.name].file_name}", p.variables,
                   p.parameters) for p in parts]
    wiring = [c for c in vbi.connections if c[0] in names and c[2] in names]
    exposed = [("bridge", "midspan_deflection", "midspan_deflection")] + [
        (w.vehicle, f"axle{w.axle}_contact_force", f"{w.name}_contact_force")
        for w in vbi.wheels] if system_outputs else []
    stop = stop_time_on_grid(system_plan.crossing_time(scenario), scenario.run.time_step)
    tree = structure(components, wiring, exposed, stop, scenario.run.time_step)
    return _write_archive(out, tree, {specs[name].file_name: data
                                      for name, data in packed.items()})


def layout_bridge(scenario, fmus: dict, params: dict, fmu_dir=None) -> tuple:
    """(fmus, params, layout) with the ModalBridge replaced by the layout build of
    ``scenario.bridge`` (any bridge but the simple span: ``specs.bridge_spec``,
    two contact points for the half-car) and its parameter values."""
    spec = bridge_spec(scenario.bridge, len(interface.HALF_CAR_CONTACT_POINTS))
    # a name of its own, so it never overwrites the default ModalBridge of fmu_dir
    spec = dataclasses.replace(spec, name=f"{interface.BRIDGE}_{spec.digest()[:12]}")
    fmus = dict(fmus)
    fmus[interface.BRIDGE] = ensure_fmu(spec, fmu_dir, quiet=False)
    params = dict(params)
    params["bridge"] = interface.layout_bridge_parameters(scenario.bridge, scenario.run,
                                                          spec.layout)
    return fmus, params, spec.layout


def layout_bridge_structure(layout: dict) -> dict:
    """The ``system_structure`` keywords of a layout-built bridge: its variables
    and the half-car's wiring to its contact points."""
    return {"variables": {interface.BRIDGE: interface.bridge_variables(layout)},
            "vbi_connections": interface.layout_bridge_connections()}
