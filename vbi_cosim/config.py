"""Scenarios from and to TOML.

Sections ``[bridge]``, ``[vehicle]``, ``[road]`` and ``[run]``, all SI except
``run.speed_kmh``; several vehicles as ``[[vehicles]]`` tables
(``traffic_from_list``). The vehicle is a preset (``preset = "NAME"``, see
``presets.VEHICLE_PRESETS``; the half-car preset's fields may be overridden by
further keys), a model given field by field (``model = "half-car"`` or
``"sprung-mass"``), or a general planar vehicle (``model = "planar"`` with
``pin_tractor``/``pin_trailer`` for two bodies and nested ``[[vehicle.bodies]]``
tables of ``mass``, ``pitch_inertia`` and ``[[vehicle.bodies.axles]]``). Keys are the dataclass
field names, except ``road.class`` (field ``road_class``) and ``run.speed_kmh``
(field ``speed`` in m/s). Unknown keys are an error that names the key; missing
required keys likewise; every value is validated by the dataclasses.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import fields, replace
from types import SimpleNamespace

import tomllib

from .core.params import (KMH, MAX_SPEED, VEHICLE_MODELS, Axle, Body, Bridge, Girder,
                     PlanarVehicle, Road, Run, Scenario, Segment, TrafficVehicle)
from .core.presets import VEHICLE_PRESETS, preset, preset_name, vehicle_preset
from .metrics import speed_kmh

__all__ = ["GIRDER_KEYS", "ConfigError", "VEHICLE_CONFIG_MODELS", "bridge_to_dict",
           "load_config", "profile_roughness", "profile_warning", "read_toml",
           "resolve_scenario", "road_class_name",
           "scenario_from_dict", "scenario_to_dict", "scenario_to_toml", "toml_value",
           "traffic_from_list", "traffic_to_list", "user_message", "vehicle_to_dict"]

_SECTIONS = ("bridge", "vehicle", "road", "run")
_TRAFFIC = "vehicles"
"""The ``[[vehicles]]`` array of tables (several vehicles, ``traffic_from_list``)."""
_STUDY_SECTION = "study"
"""Read by ``vbi-cosim study`` only (``vbi_cosim.study.settings``); a scenario ignores
it, so one file serves both commands."""
_ROAD_RENAME = {"class": "road_class"}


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


class ConfigError(ValueError):
    """A configuration that cannot be used; the message names the key."""


_USER_SECTIONS = {"Bridge": "[bridge]", "Girder": "[bridge]", "Segment": "[bridge] segments",
                  "Road": "[road]", "Run": "[run]", "HalfCar": "[vehicle]",
                  "SprungMass": "[vehicle]", "PlanarVehicle": "[vehicle]",
                  "Body": "[[vehicle.bodies]]", "Axle": "[[vehicle.bodies.axles]]",
                  "TrafficVehicle": "[[vehicles]]"}
_USER_KEYS = {("Road", "road_class"): "class", ("Run", "speed"): "speed [m/s]"}
_FIELD_RE = None


def user_message(text: str, flags: dict | None = None) -> str:
    """A validation message in the words of the user: a field the command line set
    by a flag (``flags``: {"Road.road_class": "--road", ...}) named by that flag
    (``Road.road_class = 'b'`` -> ``--road 'b'``), any other field by its config
    section and key (``Bridge.damping_ratio`` -> ``[bridge] damping_ratio``,
    ``Road.road_class`` -> ``[road] class``). Text without a field name is returned
    unchanged."""
    import re
    global _FIELD_RE
    for field, flag in (flags or {}).items():
        text = text.replace(f"{field} = ", f"{flag} ").replace(f"{field}:", f"{flag}:")
    if _FIELD_RE is None:
        _FIELD_RE = re.compile(r"\b(" + "|".join(_USER_SECTIONS) + r")\.(\w+)")

    def section_key(m):
        cls, key = m.group(1), m.group(2)
        return f"{_USER_SECTIONS[cls]} {_USER_KEYS.get((cls, key), key)}"
    return _FIELD_RE.sub(section_key, text)


def road_class_name(text):
    """A road class as written by a user, in the model's spelling: ``b`` -> ``B``,
    ``a-b`` -> ``A-B``, ``None`` -> ``none``; anything else unchanged (the model's
    check then names it)."""
    from .core.params import ROAD_CLASSES
    if not isinstance(text, str):
        return text
    for spelling in (text.strip().lower(), text.strip().upper()):
        if spelling in ROAD_CLASSES:
            return spelling
    return text


def _fields(cls) -> dict:
    return {f.name: f for f in fields(cls)}


def _build(cls, section: str, values: dict, base=None):
    """``cls`` from a section's values (over ``base`` if given)."""
    known = _fields(cls)
    for key in values:
        if key not in known:
            raise ConfigError(f"[{section}] {key}: unknown key; allowed: {', '.join(known)}")
    if base is not None:
        return replace(base, **values)
    from dataclasses import MISSING
    missing = [n for n, f in known.items() if f.default is MISSING and n not in values]
    if missing:
        raise ConfigError(f"[{section}] {missing[0]}: missing")
    return cls(**values)


def scenario_from_dict(doc: dict, base: Scenario | None = None) -> Scenario:
    """A Scenario from a parsed TOML document; sections missing from ``doc`` are
    taken from ``base`` (required if any section is missing)."""
    if not isinstance(doc, dict):
        raise ConfigError("configuration: expected a table")
    doc = {k: v for k, v in doc.items() if k != _STUDY_SECTION}
    traffic_doc = doc.pop(_TRAFFIC, None)
    for key in doc:
        if key not in _SECTIONS:
            raise ConfigError(f"[{key}]: unknown section; allowed: "
                              f"{', '.join(_SECTIONS + (_STUDY_SECTION,))}, [[{_TRAFFIC}]]")
        if not isinstance(doc[key], dict):
            raise ConfigError(f"{key}: expected a [{key}] table")
    for section in _SECTIONS:
        if section not in doc and base is None \
                and not (section == "vehicle" and traffic_doc is not None):
            raise ConfigError(f"[{section}]: missing section")
    try:
        bridge = _bridge(doc["bridge"], None if base is None else base.bridge) \
            if "bridge" in doc else base.bridge
        vehicle = _vehicle(doc["vehicle"], base) if "vehicle" in doc \
            else None if base is None else base.vehicle
        if "road" in doc:
            if "road_class" in doc["road"]:
                raise ConfigError("[road] road_class: unknown key; the key is 'class'")
            shown = [next((k for k, f in _ROAD_RENAME.items() if f == n), n)
                     for n in _fields(Road)]
            for key in doc["road"]:
                if key not in shown:
                    raise ConfigError(f"[road] {key}: unknown key; allowed: {', '.join(shown)}")
            road_vals = {_ROAD_RENAME.get(k, k): v for k, v in doc["road"].items()}
            if "road_class" in road_vals:
                road_vals["road_class"] = road_class_name(road_vals["road_class"])
            road = _build(Road, "road", road_vals, None if base is None else base.road)
        else:
            road = base.road
        run = _run(doc["run"], base) if "run" in doc else base.run
        if traffic_doc is not None:
            traffic = traffic_from_list(traffic_doc, vehicle, base)
            try:
                return Scenario(bridge=bridge, vehicle=traffic[0].vehicle, road=road,
                                run=run, traffic=traffic)
            except ValueError as exc:
                raise ConfigError(f"[[{_TRAFFIC}]]: {exc}") from None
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
    known = _fields(Girder)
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
        return _build(Bridge, "bridge", values, base)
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
    bridge = _build(Girder, "bridge", values, base)
    if bridge.is_simple and not given & set(GIRDER_KEYS):
        # one simple span: the plain Bridge it always was (TOML and FMU parameters)
        bridge = Bridge(**{f.name: getattr(bridge, f.name) for f in fields(Bridge)})
    if bridge.modes_file is not None:
        from .core.modes_file import read_modes
        read_modes(bridge.modes_file, bridge)
    return bridge


VEHICLE_CONFIG_MODELS = tuple(VEHICLE_MODELS) + ("planar",)
"""The ``[vehicle] model`` values a file may give."""


def _vehicle(values: dict, base: Scenario | None):
    """The vehicle of a ``[vehicle]`` table: a preset (``preset = NAME``), or a
    model field by field over the base's vehicle of the same model."""
    values = dict(values)
    if "preset" in values:
        return _vehicle_preset(values)
    model = values.pop("model", None)
    if model is None:
        if base is None:
            raise ConfigError("[vehicle] model: missing (give preset = NAME or model = "
                              f"{' / '.join(VEHICLE_CONFIG_MODELS)})")
        model = base.vehicle.model
    if not isinstance(model, str) or model not in VEHICLE_CONFIG_MODELS:
        raise ConfigError(f"[vehicle] model = {model!r}: allowed: "
                          f"{', '.join(VEHICLE_CONFIG_MODELS)}")
    same = base is not None and base.vehicle.model == model
    if model == "planar":
        return _planar(values, base.vehicle if same else None)
    return _build(VEHICLE_MODELS[model], "vehicle", values, base.vehicle if same else None)


def _vehicle_preset(values: dict):
    """``[vehicle] preset = NAME``: the preset vehicle; a half-car's further keys
    override its fields (a planar preset takes none)."""
    name = values.pop("preset")
    if not isinstance(name, str) or name not in VEHICLE_PRESETS:
        raise ConfigError(f"[vehicle] preset = {name!r}: unknown; allowed: "
                          f"{', '.join(VEHICLE_PRESETS)}")
    vehicle = vehicle_preset(name)
    model = values.pop("model", vehicle.model)
    if model != vehicle.model:
        raise ConfigError(f"[vehicle] model = {model!r}: preset {name!r} is a "
                          f"{vehicle.model!r} vehicle")
    if not values:
        return vehicle
    if isinstance(vehicle, PlanarVehicle):
        raise ConfigError(f"[vehicle] {next(iter(values))}: preset {name!r} takes no "
                          "overrides; to change it give model = \"planar\" with its "
                          "[[vehicle.bodies]] tables")
    return _build(type(vehicle), "vehicle", values, vehicle)


_PLANAR_KEYS = ("name", "citation", "pin_tractor", "pin_trailer", "bodies")
_BODY_KEYS = ("mass", "pitch_inertia", "axles")


def _planar(values: dict, base: PlanarVehicle | None) -> PlanarVehicle:
    """A PlanarVehicle from ``[vehicle]`` keys and its ``[[vehicle.bodies]]`` (over
    ``base`` if given)."""
    for key in values:
        if key not in _PLANAR_KEYS:
            raise ConfigError(f"[vehicle] {key}: unknown key for model = \"planar\"; "
                              f"allowed: {', '.join(_PLANAR_KEYS)}")
    values = dict(values)
    if "bodies" in values:
        values["bodies"] = _bodies(values["bodies"])
    elif base is None:
        raise ConfigError("[vehicle] bodies: missing (model = \"planar\" needs one or "
                          "two [[vehicle.bodies]] tables)")
    try:
        return replace(base, **values) if base is not None else PlanarVehicle(**values)
    except ValueError as exc:
        raise ConfigError(f"[vehicle] {exc}") from None


def _bodies(tables) -> tuple:
    if not isinstance(tables, list) or not all(isinstance(b, dict) for b in tables):
        raise ConfigError(f"[vehicle] bodies = {tables!r}: expected [[vehicle.bodies]] "
                          "tables")
    bodies = []
    for i, table in enumerate(tables, 1):
        where = f"[[vehicle.bodies]] {i}"
        for key in table:
            if key not in _BODY_KEYS:
                raise ConfigError(f"{where}: {key}: unknown key; allowed: "
                                  f"{', '.join(_BODY_KEYS)}")
        axles = table.get("axles")
        if not isinstance(axles, list) or not axles \
                or not all(isinstance(a, dict) for a in axles):
            raise ConfigError(f"{where}: axles: expected one or more "
                              "[[vehicle.bodies.axles]] tables")
        built = tuple(_build(Axle, f"vehicle.bodies.axles] {i}.{j}", a)
                      for j, a in enumerate(axles, 1))
        rest = {k: v for k, v in table.items() if k != "axles"}
        bodies.append(_build(Body, f"vehicle.bodies] {i}", dict(rest, axles=built)))
    return tuple(bodies)


def vehicle_to_dict(vehicle, presets: bool = True) -> dict:
    """The ``[vehicle]`` table of a vehicle. A preset is written ``preset = NAME``
    (a half-car preset also with its fields, which a file may then edit) when
    ``presets``; a planar vehicle otherwise with nested ``bodies`` (lists of
    tables, each with its ``axles``); a pin that is None is left out."""
    name = preset_name(vehicle) if presets else None
    if isinstance(vehicle, PlanarVehicle):
        if name is not None:
            return {"preset": name}
        out = {"model": "planar"}
        out.update({k: getattr(vehicle, k) for k in ("name", "citation", "pin_tractor",
                                                     "pin_trailer")
                    if getattr(vehicle, k) not in (None, "")})
        out["bodies"] = [{"mass": b.mass, "pitch_inertia": b.pitch_inertia,
                          "axles": [{f.name: getattr(a, f.name) for f in fields(a)}
                                    for a in b.axles]} for b in vehicle.bodies]
        return out
    out = {} if name is None else {"preset": name}
    out["model"] = vehicle.model
    out.update({f.name: getattr(vehicle, f.name) for f in fields(vehicle)})
    return out


_TRAFFIC_KEYS = ("speed_kmh", "direction", "lane", "start", "headway")
"""The keys of a ``[[vehicles]]`` table beside its vehicle (``preset`` or ``model``
and the fields of ``[vehicle]``)."""


def traffic_from_list(tables, vehicle=None, base: Scenario | None = None) -> tuple:
    """``Scenario.traffic`` from the ``[[vehicles]]`` tables, in order. Each table
    gives its vehicle as ``preset = NAME`` (``presets.vehicle_preset``, no other
    vehicle keys), or ``model = ...`` and the fields of ``[vehicle]`` (over
    ``vehicle``'s fields when it is the same model), or no vehicle key at all
    (``vehicle``: the scenario's ``[vehicle]``); and optionally ``speed_kmh``
    [km/h], ``direction`` (1 or -1), ``lane`` (0, 1, ..), ``start`` [m] or
    ``headway`` [m] (``params.TrafficVehicle``). Raises ConfigError naming the
    table (1-based) and the key."""
    if not isinstance(tables, list) or not tables \
            or not all(isinstance(t, dict) for t in tables):
        raise ConfigError(f"[[{_TRAFFIC}]]: expected one or more [[{_TRAFFIC}]] tables")
    return tuple(_traffic_vehicle(k + 1, table, vehicle, base)
                 for k, table in enumerate(tables))


def _traffic_vehicle(number: int, table: dict, vehicle, base) -> TrafficVehicle:
    where = f"[[{_TRAFFIC}]] {number}"
    values = dict(table)
    motion = {k: values.pop(k) for k in _TRAFFIC_KEYS if k in values}
    try:
        if "preset" in values:
            name = values.pop("preset")
            if values:
                raise ConfigError(f"{where}: preset = {name!r} takes no vehicle keys, "
                                  f"found {', '.join(sorted(values))}")
            if not isinstance(name, str) or name not in VEHICLE_PRESETS:
                raise ConfigError(f"{where} preset = {name!r}: unknown; allowed: "
                                  f"{', '.join(VEHICLE_PRESETS)}")
            chosen = vehicle_preset(name)
        elif values:
            # the fields go over the scenario's vehicle of the same model, as in [vehicle]
            own = None if vehicle is None else SimpleNamespace(vehicle=vehicle)
            if "model" not in values and own is None:
                raise ConfigError(f"{where}: unknown key(s) {', '.join(sorted(values))}; "
                                  "allowed: preset, model and the fields of [vehicle], "
                                  f"{', '.join(_TRAFFIC_KEYS)}")
            chosen = _vehicle(values, own)
        elif vehicle is not None:
            chosen = vehicle
        else:
            raise ConfigError(f"{where}: no vehicle; give preset = NAME or model = ...")
        kwargs = {k: v for k, v in motion.items() if k != "speed_kmh"}
        if "speed_kmh" in motion:
            kwargs["speed"] = _speed_from_kmh(f"{where} speed_kmh", motion["speed_kmh"])
        return TrafficVehicle(chosen, **kwargs)
    except ConfigError as exc:
        message = str(exc)
        if "unknown key" in message:
            message += f"; a [[{_TRAFFIC}]] table also takes {', '.join(_TRAFFIC_KEYS)}"
        raise ConfigError(message if message.startswith(where) else f"{where}: {message}") \
            from None
    except ValueError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _speed_from_kmh(name: str, kmh) -> float:
    """A speed [m/s] from km/h, ConfigError naming ``name`` if not a valid speed."""
    if isinstance(kmh, bool) or not isinstance(kmh, (int, float)):
        raise ConfigError(f"{name} = {kmh!r}: expected a number")
    if not (0.0 < kmh <= MAX_SPEED / KMH):                 # False for NaN too
        raise ConfigError(f"{name} = {kmh!r}: must be > 0 and <= {MAX_SPEED / KMH:g} km/h")
    return kmh * KMH


def traffic_to_list(traffic) -> list:
    """The ``[[vehicles]]`` tables of ``Scenario.traffic`` (as given, unresolved): a
    vehicle equal to a preset's is written as ``preset``, any other field by field
    (a planar vehicle with its ``bodies`` as nested tables, ``vehicle_to_dict``);
    speed in km/h."""
    tables = []
    for tv in traffic:
        name = preset_name(tv.vehicle)
        table = {"preset": name} if name is not None \
            else vehicle_to_dict(tv.vehicle, presets=False)
        if tv.speed is not None:
            table["speed_kmh"] = speed_kmh(tv.speed)
        table.update(direction=tv.direction, lane=tv.lane)
        for key in ("start", "headway"):
            if getattr(tv, key) is not None:
                table[key] = getattr(tv, key)
        tables.append(table)
    return tables


def _run(values: dict, base: Scenario | None) -> Run:
    values = dict(values)
    if "speed" in values:
        raise ConfigError("[run] speed: unknown key; give speed_kmh [km/h]")
    known = ["speed_kmh"] + [n for n in _fields(Run) if n != "speed"]
    for key in values:
        if key not in known:
            raise ConfigError(f"[run] {key}: unknown key; allowed: {', '.join(known)}")
    if "speed_kmh" in values:
        values["speed"] = _speed_from_kmh("[run] speed_kmh", values.pop("speed_kmh"))
    return _build(Run, "run", values, None if base is None else base.run)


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
        doc[_TRAFFIC] = traffic_to_list(s.traffic)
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
        if section == _TRAFFIC:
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
        lines.append(f"\n[[{_TRAFFIC}]]")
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


ISO_GD_MAX = 4 * 131072e-6
"""The upper limit of ISO 8608's roughest class, H: Gd(n0) [m^3]."""
FAR_OUTSIDE = 4.0
"""A measured profile rougher than ``FAR_OUTSIDE`` times ``ISO_GD_MAX`` is warned of."""


DIFFERENCE_GAIN = 0.7737
"""2 * integral_0^1/2 sinc(u)^2 du: the variance of the difference quotient of a
white slope sampled at dx (band 0 .. 1/(2 dx)) over the slope's own variance."""


def profile_roughness(x, elevation) -> float:
    """An estimate of Gd(n0) [m^3] of a profile sampled at x [m]: with ISO 8608's
    Gd(n) = Gd(n0) (n/n0)^-2 the slope dr/dx is white, of PSD (2 pi n0)^2 Gd(n0), so
    its variance up to the Nyquist frequency 1/(2 dx) gives Gd(n0) = 2 dx var(slope)
    / (2 pi n0)^2 (dx the median spacing), the slope taken as the difference
    quotient of neighbouring samples, which averages it over dx: its variance is
    ``DIFFERENCE_GAIN`` times the slope's. A profile whose content stops below the
    Nyquist frequency comes out lower: the estimate errs on the smooth side."""
    import numpy as np

    from .core.road import N0
    x = np.asarray(x, dtype=float)
    r = np.asarray(elevation, dtype=float)
    dx = np.diff(x)
    slope = np.diff(r) / dx
    return float(2.0 * np.median(dx) * np.var(slope)
                 / (DIFFERENCE_GAIN * (2.0 * math.pi * N0) ** 2))


def profile_warning(path: str) -> str | None:
    """A warning (one line) when the measured profile ``path`` is far outside ISO
    8608: its roughness (``profile_roughness``) more than ``FAR_OUTSIDE`` times class
    H's upper limit, which is what elevations written in mm but read in m give; None
    otherwise. Raises as ``road.measured_profile``."""
    import numpy as np

    from .core.road import measured_profile
    p = measured_profile(path)
    gd = profile_roughness(p.x, p.elevation_samples)
    if gd <= FAR_OUTSIDE * ISO_GD_MAX:
        return None
    r = np.asarray(p.elevation_samples)
    trend = np.polyval(np.polyfit(p.x, r, 1), p.x)
    return (f"[road] profile {path!r}: roughness Gd(n0) ~ {gd:.3g} m^3 (from its slopes), "
            f"{gd / ISO_GD_MAX:.3g} x the upper limit of ISO 8608's roughest class H "
            f"({ISO_GD_MAX:g} m^3), elevations within {np.min(r - trend):+.3g} .. "
            f"{np.max(r - trend):+.3g} m of their trend: the columns are read as x [m], "
            "elevation [m] (a file in mm gives 1000 x the elevations)")


def resolve_scenario(config: str | None = None, preset_name: str = "teesta") -> Scenario:
    """The preset, overridden section by section by a config file if given."""
    base = preset(preset_name)
    return base if config is None else load_config(config, base)
