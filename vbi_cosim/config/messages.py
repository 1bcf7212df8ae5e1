"""User-facing words of the configuration: ``ConfigError``, validation messages
in the user's section and key names (``user_message``), road class spellings
(``road_class_name``)."""
from __future__ import annotations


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
    from ..core.params import ROAD_CLASSES
    if not isinstance(text, str):
        return text
    for spelling in (text.strip().lower(), text.strip().upper()):
        if spelling in ROAD_CLASSES:
            return spelling
    return text
