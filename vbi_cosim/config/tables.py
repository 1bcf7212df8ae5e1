"""From a TOML table to a dataclass: the key checks every section shares
(``build_from_table``) and speeds given in km/h (``speed_from_kmh``)."""
from __future__ import annotations

from dataclasses import MISSING, fields, replace

from ..core.params import KMH, MAX_SPEED
from .messages import ConfigError


def field_map(cls) -> dict:
    return {f.name: f for f in fields(cls)}


def build_from_table(cls, section: str, values: dict, base=None):
    """``cls`` from a section's values (over ``base`` if given)."""
    known = field_map(cls)
    for key in values:
        if key not in known:
            raise ConfigError(f"[{section}] {key}: unknown key; allowed: {', '.join(known)}")
    if base is not None:
        return replace(base, **values)
    missing = [n for n, f in known.items() if f.default is MISSING and n not in values]
    if missing:
        raise ConfigError(f"[{section}] {missing[0]}: missing")
    return cls(**values)


def speed_from_kmh(name: str, kmh) -> float:
    """A speed [m/s] from km/h, ConfigError naming ``name`` if not a valid speed."""
    if isinstance(kmh, bool) or not isinstance(kmh, (int, float)):
        raise ConfigError(f"{name} = {kmh!r}: expected a number")
    if not (0.0 < kmh <= MAX_SPEED / KMH):                 # False for NaN too
        raise ConfigError(f"{name} = {kmh!r}: must be > 0 and <= {MAX_SPEED / KMH:g} km/h")
    return kmh * KMH
