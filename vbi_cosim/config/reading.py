"""Scenarios from TOML: the sections ``[bridge]``, ``[vehicle]`` (``vehicles``),
``[road]`` and ``[run]``, files read relative to their folder, and a preset
overridden by a file (``resolve_scenario``)."""
from __future__ import annotations

import os
from dataclasses import fields

import tomllib

from ..core.params import Bridge, Girder, Road, Run, Scenario, Segment
from ..core.presets import preset
from .messages import ConfigError, road_class_name, user_message
from .tables import build_from_table, field_map, speed_from_kmh
from .vehicles import TRAFFIC_SECTION, traffic_from_list, vehicle_from_table


_SECTIONS = ("bridge", "vehicle", "road", "run")
_STUDY_SECTION = "study"
"""Read by ``vbi-cosim study`` only (``vbi_cosim.study.settings``); a scenario ignores
it, so one file serves both commands."""
_ROAD_RENAME = {"class": "road_class"}


def scenario_from_dict(doc: dict, base: Scenario | None = None) -> Scenario:
    """A Scenario from a parsed TOML document; sections missing from ``doc`` are
    taken from ``base`` (required if any section is missing)."""
    if not isinstance(doc, dict):
        raise ConfigError("configuration: expected a table")
    doc = {k: v for k, v in doc.items() if k != _STUDY_SECTION}
    traffic_doc = doc.pop(TRAFFIC_SECTION, None)
    for key in doc:
        if key not in _SECTIONS:
            raise ConfigError(f"[{key}]: unknown section; allowed: "
                              f"{', '.join(_SECTIONS + (_STUDY_SECTION,))}, [[{TRAFFIC_SECTION}]]")
        if not isinstance(doc[key], dict):
            raise ConfigError(f"{key}: expected a [{key}] table")
    for section in _SECTIONS:
        if section not in doc and base is None \
                and not (section == "vehicle" and traffic_doc is not None):
            raise ConfigError(f"[{section}]: missing section")
    try:
        bridge = _bridge(doc["bridge"], None if base is None else base.bridge) \
            if "bridge" in doc else base.bridge
        vehicle = vehicle_from_table(doc["vehicle"], base) if "vehicle" in doc \
            else None if base is None else base.vehicle
        if "road" in doc:
            if "road_class" in doc["road"]:
                raise ConfigError("[road] road_class: unknown key; the key is 'class'")
            shown = [next((k for k, f in _ROAD_RENAME.items() if f == n), n)
                     for n in field_map(Road)]
            for key in doc["road"]:
                if key not in shown:
                    raise ConfigError(f"[road] {key}: unknown key; allowed: {', '.join(shown)}")
            road_vals = {_ROAD_RENAME.get(k, k): v for k, v in doc["road"].items()}
            if "road_class" in road_vals:
                road_vals["road_class"] = road_class_name(road_vals["road_class"])
            road = build_from_table(Road, "road", road_vals, None if base is None else base.road)
        else:
            road = base.road
        run = _run(doc["run"], base) if "run" in doc else base.run
        if traffic_doc is not None:
            traffic = traffic_from_list(traffic_doc, vehicle, base)
            try:
                return Scenario(bridge=bridge, vehicle=traffic[0].vehicle, road=road,
                                run=run, traffic=traffic)
            except ValueError as exc:
                raise ConfigError(f"[[{TRAFFIC_SECTION}]]: {exc}") from None
        traffic = () if base is None or "vehicle" in doc else base.traffic
        return Scenario(bridge=bridge, vehicle=vehicle, road=road, run=run, traffic=traffic)
    except TypeError as exc:                               # wrong value type in a field
        raise ConfigError(f"configuration: {exc}") from None


GIRDER_KEYS = ("spans", "segments", "end_supports", "modes_file", "girders", "lanes")
"""``[bridge]`` keys that make the bridge a ``Girder`` (as does a per-span list of
``flexural_rigidity`` or ``mass_per_length``)."""


def _bridge(values: dict, base: Bridge | None) -> Bridge:
    """The ``[bridge]`` section over ``base``: a ``Girder`` when any girder key is
    given (or the base is one that stays beyond a simple span), else a ``Bridge``.
    ``span`` alone replaces the base's spans (one span); ``spans`` alone derives the
    deck length. A modes file is read here, so a bad one is refused when the
    configuration is loaded (its line named)."""
    values = dict(values)
    given = set(values)
    known = field_map(Girder)
    for key in values:
        if key not in known:
            raise ConfigError(f"[bridge] {key}: unknown key; allowed: {', '.join(known)}")
    if "segments" in values and isinstance(values["segments"], (list, tuple)):
        values["segments"] = tuple(s if isinstance(s, Segment) else Segment.from_mapping(s)
                                   for s in values["segments"])
    for key in ("spans", "flexural_rigidity", "mass_per_length", "end_supports"):
        if isinstance(values.get(key), list):
            values[key] = tuple(values[key])
    girder = (any(k in values for k in GIRDER_KEYS)
              or isinstance(values.get("flexural_rigidity"), tuple)
              or isinstance(values.get("mass_per_length"), tuple)
              or isinstance(base, Girder))
    if not girder:
        return build_from_table(Bridge, "bridge", values, base)
    if base is not None:
        if "spans" in values and "span" not in values:
            values["span"] = None
        elif "span" in values and "spans" not in values:
            values["spans"] = ()
        base = base if isinstance(base, Girder) else \
            Girder(**{f.name: getattr(base, f.name) for f in fields(Bridge)})
        if values.get("girders") is not None:          # a deck: the girders' section
            values.setdefault("flexural_rigidity", None)
            values.setdefault("mass_per_length", None)
    bridge = build_from_table(Girder, "bridge", values, base)
    if bridge.is_simple and not given & set(GIRDER_KEYS):
        # one simple span: the plain Bridge it always was (TOML and FMU parameters)
        bridge = Bridge(**{f.name: getattr(bridge, f.name) for f in fields(Bridge)})
    if bridge.modes_file is not None:
        from ..core.modes_file import read_modes
        read_modes(bridge.modes_file, bridge)
    return bridge


def _run(values: dict, base: Scenario | None) -> Run:
    values = dict(values)
    if "speed" in values:
        raise ConfigError("[run] speed: unknown key; give speed_kmh [km/h]")
    known = ["speed_kmh"] + [n for n in field_map(Run) if n != "speed"]
    for key in values:
        if key not in known:
            raise ConfigError(f"[run] {key}: unknown key; allowed: {', '.join(known)}")
    if "speed_kmh" in values:
        values["speed"] = speed_from_kmh("[run] speed_kmh", values.pop("speed_kmh"))
    return build_from_table(Run, "run", values, None if base is None else base.run)


def read_toml(path: str) -> dict:
    """The parsed TOML document of a config file, errors as one line naming the
    file; a relative ``[road] profile`` path is made relative to the file's folder."""
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except FileNotFoundError:
        raise FileNotFoundError(f"config file {path!r}: not found") from None
    except IsADirectoryError:
        raise ConfigError(f"config file {path!r}: is a directory") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config file {path!r}: invalid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"config file {path!r}: not UTF-8 text") from None
    road = doc.get("road")
    if isinstance(road, dict) and isinstance(road.get("profile"), str) \
            and not os.path.isabs(road["profile"]):
        # a measured profile named in a config file is found beside that file
        road["profile"] = os.path.join(os.path.dirname(path), road["profile"])
    bridge = doc.get("bridge")
    if isinstance(bridge, dict) and isinstance(bridge.get("modes_file"), str) \
            and not os.path.isabs(bridge["modes_file"]):
        # likewise the imported modes file
        bridge["modes_file"] = os.path.join(os.path.dirname(path), bridge["modes_file"])
    return doc


def load_config(path: str, base: Scenario | None = None) -> Scenario:
    """Read a TOML file into a Scenario (missing sections from ``base``)."""
    doc = read_toml(path)
    try:
        return scenario_from_dict(doc, base)
    except ValueError as exc:
        raise ConfigError(f"{path}: {user_message(str(exc))}") from None


def resolve_scenario(config: str | None = None, preset_name: str = "teesta") -> Scenario:
    """The preset, overridden section by section by a config file if given."""
    base = preset(preset_name)
    return base if config is None else load_config(config, base)
