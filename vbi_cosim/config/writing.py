"""Scenarios to TOML: the document (``scenario_to_dict``, ``bridge_to_dict``) and
its text with each key's unit beside it (``scenario_to_toml``)."""
from __future__ import annotations

import json
import math
from dataclasses import fields

from ..core.params import Bridge, Scenario
from ..core.presets import VEHICLE_PRESETS
from ..metrics import speed_kmh
from .reading import GIRDER_KEYS
from .vehicles import TRAFFIC_SECTION, traffic_to_list, vehicle_to_dict


UNITS = {
    "span": "m", "spans": "m, left to right (a girder continuous over interior supports)",
    "flexural_rigidity": "N m^2 (one number, or one per span)",
    "mass_per_length": "kg/m (one number, or one per span)",
    "segments": "{from [m], to [m], flexural_rigidity [N m^2], mass_per_length [kg/m]}",
    "end_supports": "pinned or fixed, or [left, right]",
    "modes_file": "CSV of imported modes (docs/modes-file.md), relative to this file",
    "girders": "a deck: {count, spacing [m], flexural_rigidity [N m^2], mass_per_length "
               "[kg/m] per girder, torsional_rigidity [N m^2], torsional_inertia [kg m], "
               "slab_flexural_rigidity, slab_torsional_rigidity [N m^2/m], ...}",
    "lanes": "[{y = m from the deck axis}, ...]: vehicle lane k runs on lanes[k]",
    "damping_ratio": "-", "elements": "-", "modes": "-", "condense_rotations": "true/false",
    "body_mass": "kg", "pitch_inertia": "kg m^2", "front_axle_mass": "kg",
    "rear_axle_mass": "kg", "front_suspension_stiffness": "N/m",
    "rear_suspension_stiffness": "N/m", "front_suspension_damping": "N s/m",
    "rear_suspension_damping": "N s/m", "front_tyre_stiffness": "N/m",
    "rear_tyre_stiffness": "N/m", "front_axle_distance": "m (centre of gravity to front axle)",
    "rear_axle_distance": "m (centre of gravity to rear axle)",
    "mass": "kg", "stiffness": "N/m", "damping": "N s/m",
    "preset": ", ".join(VEHICLE_PRESETS), "model": "half-car, sprung-mass or planar",
    "name": "-", "citation": "where the numbers come from",
    "pin_tractor": "m (fifth-wheel pin ahead (+) of the tractor's centre of mass)",
    "pin_trailer": "m (fifth-wheel pin ahead (+) of the trailer's centre of mass)",
    "position": "m (axle ahead (+) of its body's centre of mass)",
    "suspension_stiffness": "N/m", "suspension_damping": "N s/m",
    "tyre_stiffness": "N/m", "tyre_damping": "N s/m",
    "class": "none, A..H (ISO 8608 geometric mean) or A-B..G-H (boundary)",
    "seed": "-", "approach": "m (run on the road before the front axle enters the span)",
    "wavenumber_min": "cycle/m", "wavenumber_max": "cycle/m", "sample_spacing": "m",
    "profile": "CSV of x [m], elevation [m]; x = 0 at the left support, approach at x < 0",
    "speed_kmh": "km/h", "time_step": "s", "method": "monolithic or cosim",
    "vbi": "true/false (false: moving constant axle forces)", "extra_time": "s",
    "beta": "- (Newmark)", "gamma": "- (Newmark)", "static_loads": "full or sprung-only",
    "direction": "1 (toward +x) or -1 (toward -x)", "lane": "0, 1, .. (own roughness)",
    "start": "m (front axle at t = 0)", "headway": "m (behind the previous front axle)",
    "contact": "unilateral (a wheel may lift off) or linear (the tyre may pull the deck)",
}
"""Unit (or allowed values) of each scenario key, written beside it by
``scenario_to_toml`` and shown in the report."""


def toml_value(v) -> str:
    """A TOML value: bool, number, string, array (list/tuple) or inline table
    (mapping)."""
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write {v!r} to TOML")
        return repr(v)
    if isinstance(v, int):
        return str(v)
    return json.dumps(str(v))


def scenario_to_dict(s: Scenario, presets: bool = True) -> dict:
    """The TOML document of a scenario (SI, speed in km/h); ``presets``: write a
    preset vehicle as ``preset = NAME`` (see ``vehicle_to_dict``)."""
    bridge = bridge_to_dict(s.bridge)
    vehicle = vehicle_to_dict(s.vehicle, presets)
    road = {("class" if f.name == "road_class" else f.name): getattr(s.road, f.name)
            for f in fields(s.road) if getattr(s.road, f.name) is not None}
    run = {"speed_kmh": speed_kmh(s.run.speed)}
    run.update({f.name: getattr(s.run, f.name) for f in fields(s.run) if f.name != "speed"})
    doc = {"bridge": bridge, "vehicle": vehicle, "road": road, "run": run}
    if s.traffic:                    # the tables name every vehicle, the first included
        del doc["vehicle"]
        doc[TRAFFIC_SECTION] = traffic_to_list(s.traffic)
    return doc


def bridge_to_dict(b: Bridge) -> dict:
    """The ``[bridge]`` table of a bridge: its fields, None skipped; a girder of
    several spans gives ``spans`` (not the derived ``span``), its segments as inline
    tables {from, to, flexural_rigidity, mass_per_length}, only the girder keys
    that differ from a simple span."""
    out = {}
    for f in sorted(fields(b), key=lambda f: f.name != "spans"):
        v = getattr(b, f.name)
        if v is None or (f.name == "span" and getattr(b, "spans", ())):
            continue
        if f.name in GIRDER_KEYS and v == getattr(Bridge, f.name):
            continue
        if f.name == "segments":
            v = [{"from": g.start, "to": g.end, "flexural_rigidity": g.flexural_rigidity,
                  "mass_per_length": g.mass_per_length} for g in v]
        elif f.name == "end_supports" and v[0] == v[1]:
            v = v[0]
        elif f.name == "girders":
            v = {g.name: getattr(v, g.name) for g in fields(v) if getattr(v, g.name) != ""}
        elif f.name == "lanes":
            v = [{"y": lane.y} for lane in v]
        out[f.name] = list(v) if isinstance(v, tuple) else v
    return out


_BRIDGE_EXAMPLES = {"spans": "[25.0, 25.0]",
                    "segments": "[{from = 20.0, to = 30.0, flexural_rigidity = 5e10, "
                                "mass_per_length = 12000.0}]",
                    "end_supports": '"pinned"', "modes_file": '"modes.csv"'}
"""An example value of each girder key a simple span leaves out, shown commented."""


def scenario_to_toml(s: Scenario, presets: bool = True) -> str:
    """The scenario as TOML, each key's unit in a comment beside it; a measured
    profile is written as ``profile``, else the key is shown commented out, as are
    the girder keys a simple span does not use (``spans``, ``segments``,
    ``end_supports``, ``modes_file``, with example values). A preset vehicle's
    description and citation open ``[vehicle]`` as comments; ``presets=False``
    writes it with all its fields instead of ``preset = NAME``; a planar vehicle's
    bodies and axles follow as ``[[vehicle.bodies]]`` and ``[[vehicle.bodies.axles]]``
    tables."""
    lines = ["# vbi-cosim scenario: SI units except run.speed_kmh [km/h]"]
    for section, values in scenario_to_dict(s, presets=presets).items():
        if section == TRAFFIC_SECTION:
            lines += _traffic_toml(values)
            continue
        lines.append(f"\n[{section}]")
        if section == "vehicle":
            lines += _preset_comments(values.get("preset"))
        lines += [_with_unit(f"{k} = {toml_value(v)}", k) for k, v in values.items()
                  if not (section == "vehicle" and k == "bodies")]
        if section == "road" and "profile" not in values:
            lines.append(_with_unit('# profile = "measured.csv"', "profile"))
        if section == "bridge":
            lines += [_with_unit(f"# {k} = {example}", k)
                      for k, example in _BRIDGE_EXAMPLES.items() if k not in values]
        for body in values.get("bodies", []) if section == "vehicle" else []:
            lines.append("\n[[vehicle.bodies]]")
            lines += [_with_unit(f"{k} = {toml_value(v)}", k) for k, v in body.items()
                      if k != "axles"]
            for axle in body["axles"]:
                lines.append("[[vehicle.bodies.axles]]")
                lines += [_with_unit(f"{k} = {toml_value(v)}", k) for k, v in axle.items()]
    return "\n".join(lines) + "\n"


def _traffic_toml(tables: list) -> list:
    """The lines of the ``[[vehicles]]`` tables, units beside the keys."""
    lines = []
    for table in tables:
        lines.append(f"\n[[{TRAFFIC_SECTION}]]")
        lines += [_with_unit(f"{k} = {toml_value(v)}", k) for k, v in table.items()]
    return lines


def _preset_comments(name: str | None) -> list:
    """Comment lines naming a vehicle preset, its description and its source."""
    import textwrap
    if name is None:
        return []
    p = VEHICLE_PRESETS[name]
    return ([f"# {name}: {p.description}"]
            + textwrap.wrap(f"Source: {p.citation}", 86, initial_indent="# ",
                            subsequent_indent="#   "))


def _with_unit(line: str, key: str) -> str:
    unit = UNITS.get(key)
    return line if unit is None else f"{line:<44} # {unit}"
