"""Vehicles from and to TOML tables: ``[vehicle]`` (a preset, a half-car or
sprung-mass field by field, or a planar vehicle with ``[[vehicle.bodies]]`` and
``[[vehicle.bodies.axles]]``) and the ``[[vehicles]]`` traffic tables."""
from __future__ import annotations

from dataclasses import fields, replace
from types import SimpleNamespace

from ..core.params import VEHICLE_MODELS, Axle, Body, PlanarVehicle, Scenario, TrafficVehicle
from ..core.presets import VEHICLE_PRESETS, preset_name, vehicle_preset
from ..metrics import speed_kmh
from .messages import ConfigError
from .tables import build_from_table, speed_from_kmh


TRAFFIC_SECTION = "vehicles"
"""The ``[[vehicles]]`` array of tables (several vehicles, ``traffic_from_list``)."""


VEHICLE_CONFIG_MODELS = tuple(VEHICLE_MODELS) + ("planar",)
"""The ``[vehicle] model`` values a file may give."""


def vehicle_from_table(values: dict, base: Scenario | None):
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
    return build_from_table(VEHICLE_MODELS[model], "vehicle", values, base.vehicle if same else None)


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
    return build_from_table(type(vehicle), "vehicle", values, vehicle)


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
        built = tuple(build_from_table(Axle, f"vehicle.bodies.axles] {i}.{j}", a)
                      for j, a in enumerate(axles, 1))
        rest = {k: v for k, v in table.items() if k != "axles"}
        bodies.append(build_from_table(Body, f"vehicle.bodies] {i}", dict(rest, axles=built)))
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
        raise ConfigError(f"[[{TRAFFIC_SECTION}]]: expected one or more [[{TRAFFIC_SECTION}]] tables")
    return tuple(_traffic_vehicle(k + 1, table, vehicle, base)
                 for k, table in enumerate(tables))


def _traffic_vehicle(number: int, table: dict, vehicle, base) -> TrafficVehicle:
    where = f"[[{TRAFFIC_SECTION}]] {number}"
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
            chosen = vehicle_from_table(values, own)
        elif vehicle is not None:
            chosen = vehicle
        else:
            raise ConfigError(f"{where}: no vehicle; give preset = NAME or model = ...")
        kwargs = {k: v for k, v in motion.items() if k != "speed_kmh"}
        if "speed_kmh" in motion:
            kwargs["speed"] = speed_from_kmh(f"{where} speed_kmh", motion["speed_kmh"])
        return TrafficVehicle(chosen, **kwargs)
    except ConfigError as exc:
        message = str(exc)
        if "unknown key" in message:
            message += f"; a [[{TRAFFIC_SECTION}]] table also takes {', '.join(_TRAFFIC_KEYS)}"
        raise ConfigError(message if message.startswith(where) else f"{where}: {message}") \
            from None
    except ValueError as exc:
        raise ConfigError(f"{where}: {exc}") from None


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
