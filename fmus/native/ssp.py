"""SSP 1.0 archives of a scenario over its native FMUs (``export-ssp --native``).

The SSD is the pythonfmu export's (``fmus.ssp_export.write_ssp``): the plan's
components under the same FMU file names (``resources/<model>_<component>.fmu``),
connectors, parameter bindings, connections, the default experiment and, on
request only, the system output connectors; the native FMUs of :mod:`.system`
are packed instead. Each carries the scenario's values as its start values and
baked data, so a host that ignores the bindings runs the scenario too.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from . import system as native_system


def write_native_ssp(out: str | os.PathLike, scenario, *, fmi_version: str = "2",
                     with_road: bool = True, system_outputs: bool = False) -> Path:
    """Write the SSP of ``scenario`` with native FMUs (FMI ``fmi_version``) to
    ``out`` (written beside it and renamed: no partial archive) and return its
    path. ``system_outputs``: as ``ssp_export.write_ssp``'s."""
    from vbi_cosim.fmus import system_plan
    from vbi_cosim.fmus.ssp_export import (stop_time_on_grid, structure, system_outputs_of,
                                           write_archive)
    out = Path(out)
    vbi = system_plan.plan(scenario, roughness_from="fmu")
    parts = {p.name: p for p in native_system.scenario_models(scenario, with_road)}
    plan_parts = [p for p in vbi.parts if p.name in parts]
    with tempfile.TemporaryDirectory(prefix="vbi-native-ssp-") as tmp:
        from .build import write_fmu
        packed = {f"{p.native.name}.fmu": write_fmu(p.native, tmp, fmi_version).read_bytes()
                  for p in parts.values()}
    components = [(p.name, f"resources/{parts[p.name].native.name}.fmu", p.variables,
                   p.parameters) for p in plan_parts]
    wiring = [c for c in vbi.connections if c[0] in parts and c[2] in parts]
    exposed = system_outputs_of(vbi) if system_outputs else []
    step = scenario.run.time_step
    stop = stop_time_on_grid(system_plan.crossing_time(scenario), step)
    tree = structure(components, wiring, exposed, stop, step)
    return write_archive(out, tree, packed)

