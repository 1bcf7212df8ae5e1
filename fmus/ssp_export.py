"""SSP 1.0 export of the VBI system: SystemStructure.ssd + the FMUs in resources/.

The system is that of ``fmus.system_plan.plan`` (any scenario, the lone half-car
included). The SSD lists its components with their connectors (unit on every
Real), the parameter values of the scenario as inline ParameterBindings, the
plan's connections, on request system output connectors (the midspan deflection
and every wheel's contact force) wired from the components, the SI units, a
DefaultExperiment (start 0, stop = the crossing time rounded up to a whole number
of steps) and the OMSimulator ``org.openmodelica`` fixed-step annotation.

The FMUs packed are built with their component's values as start values, so a
host that ignores the SSD's parameter bindings still runs the scenario the SSP
was exported for.
"""
from __future__ import annotations

import math
import os
import tempfile
import zipfile
from pathlib import Path
from xml.dom.minidom import parseString
from xml.etree.ElementTree import Element, SubElement, tostring

from . import interface, system_plan
from .build import add_entry, ensure_specs
from .native_host import link_libpython
from .specs import FmuSpec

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


def structure(components, connections, exposed, stop_time: float, step: float,
              name: str = "VBI") -> Element:
    """The SSD tree of a system: ``components`` [(name, source in the archive,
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


def system_outputs_of(vbi) -> list:
    """The system output connectors [(component, output, connector)] of a plan
    (``system_plan.plan``): the midspan deflection and every wheel's contact force
    under the monolithic result's wheel names (``write_ssp``'s ``system_outputs``)."""
    return [("bridge", "midspan_deflection", "midspan_deflection")] + [
        (w.vehicle, f"axle{w.axle}_contact_force", f"{w.name}_contact_force")
        for w in vbi.wheels]


def write_archive(out: Path, tree: Element, fmus: dict) -> Path:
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


def write_ssp(out: str | os.PathLike, scenario, *, with_road: bool = True,
              fmu_dir=None, system_outputs: bool = False,
              native_host: bool = False) -> Path:
    """Write the SSP archive of ``scenario`` (``system_plan.plan``) to ``out`` and
    return its path: a PlanarVehicle FMU per vehicle (``vehicle`` or ``vehicle1``
    ..), the ModalBridge with a contact point per axle, a RoadProfile FMU per lane
    (``road`` or ``road_lane{l}``; left out with ``with_road`` false, the road
    inputs then stay 0). Each FMU is built (or taken from the cache, or from
    ``fmu_dir``) with its component's values as start values (file
    ``<model>_<component>.fmu``), so a host that ignores the bindings runs the
    scenario too.

    ``system_outputs`` true adds system output connectors ``midspan_deflection``
    and ``<wheel>_contact_force`` of every wheel (the monolithic result's wheel
    names), wired by connections that end on the system (SSP 1.0: no
    ``endElement``): what the fmu-manipulation-toolbox's container exposes, but
    libcosim and ecos refuse such a file, so the default leaves them out.
    ``native_host`` packs copies of the FMUs made loadable by a host without
    Python of its own (:func:`native_host.link_libpython`, which says when that is
    safe; RuntimeError saying what is missing).

    The archive is written to a temporary file beside ``out`` and renamed, so a
    failure leaves no partial archive. Raises ValueError for a scenario the FMUs
    do not model.
    """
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
    exposed = system_outputs_of(vbi) if system_outputs else []
    stop = stop_time_on_grid(system_plan.crossing_time(scenario), scenario.run.time_step)
    tree = structure(components, wiring, exposed, stop, scenario.run.time_step)
    return write_archive(out, tree, {specs[name].file_name: data
                                     for name, data in packed.items()})
