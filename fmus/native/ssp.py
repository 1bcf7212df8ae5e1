"""SSP 1.0 archives of a scenario over its native FMUs (``export-ssp --native``).

The same system structure as the pythonfmu export (``fmus.ssp_export``): the
components, their parameter bindings, the wiring, the system outputs and the
default experiment, with the native FMUs of :mod:`.system` packed instead; each
native FMU carries the scenario's values as its start values and baked data, so
a host that ignores the bindings runs the scenario too.
"""
from __future__ import annotations

import os
import tempfile
import zipfile
from pathlib import Path
from xml.dom.minidom import parseString
from xml.etree.ElementTree import tostring

from . import system as native_system


def write_native_ssp(out: str | os.PathLike, scenario, *, fmi_version: str = "2",
                     with_road: bool = True, system_outputs: bool = True) -> Path:
    """Write the SSP of ``scenario`` with native FMUs (FMI ``fmi_version``) to ``out``."""
    from vbi_cosim.fmus import interface, ssp_export, system_plan
    from vbi_cosim.fmus.build import add_entry
    out = Path(out)
    parts = native_system.scenario_models(scenario, with_road)
    step = scenario.run.time_step
    with tempfile.TemporaryDirectory(prefix="vbi-native-ssp-") as tmp:
        from .build import write_fmu
        files = {p.name: write_fmu(p.native, tmp, fmi_version) for p in parts}
        packed = {f"{p.native.name}.fmu": files[p.name].read_bytes() for p in parts}
    if native_system.is_half_car_system(scenario):
        params = {p.name: p.parameters for p in parts}
        stop = ssp_export.stop_time_on_grid(interface.crossing_time(scenario), step)
        tree = ssp_export.system_structure(params, stop, step, with_road,
                                           system_outputs=system_outputs)
    else:
        vbi = system_plan.plan(scenario, roughness_from="fmu")
        names = {p.name for p in parts}
        components = [(p.name, f"resources/{p.native.name}.fmu", p.native.variables,
                       p.parameters) for p in parts]
        wiring = [c for c in vbi.connections if c[0] in names and c[2] in names]
        exposed = [("bridge", "midspan_deflection", "midspan_deflection")] + [
            (w.vehicle, f"axle{w.axle}_contact_force", f"{w.name}_contact_force")
            for w in vbi.wheels] if system_outputs else []
        stop = ssp_export.stop_time_on_grid(system_plan.crossing_time(scenario), step)
        tree = ssp_export.structure(components, wiring, exposed, stop, step)
    xml = parseString(tostring(tree, "utf-8")).toprettyxml(indent="  ", encoding="UTF-8")
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f".{out.name}.partial")
    try:
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as zf:
            add_entry(zf, "SystemStructure.ssd", xml)
            for name, data in packed.items():
                add_entry(zf, f"resources/{name}", data)
        os.replace(partial, out)
    finally:
        partial.unlink(missing_ok=True)
    return out
