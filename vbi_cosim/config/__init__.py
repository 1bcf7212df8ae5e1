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
from .messages import ConfigError, road_class_name, user_message
from .profiles import DIFFERENCE_GAIN, FAR_OUTSIDE, ISO_GD_MAX, profile_roughness, profile_warning
from .reading import GIRDER_KEYS, load_config, read_toml, resolve_scenario, scenario_from_dict
from .vehicles import VEHICLE_CONFIG_MODELS, traffic_from_list, traffic_to_list, vehicle_to_dict
from .writing import UNITS, bridge_to_dict, scenario_to_dict, scenario_to_toml, toml_value

__all__ = ["GIRDER_KEYS", "ConfigError", "VEHICLE_CONFIG_MODELS", "bridge_to_dict",
           "load_config", "profile_roughness", "profile_warning", "read_toml",
           "resolve_scenario", "road_class_name",
           "scenario_from_dict", "scenario_to_dict", "scenario_to_toml", "toml_value",
           "traffic_from_list", "traffic_to_list", "user_message", "vehicle_to_dict"]
