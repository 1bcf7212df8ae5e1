"""Which slave instances are alive: what the tests and a debugging session ask.

Every slave registers itself when it is instantiated and unregisters when it is
freed (:class:`master.slave.SlaveBase`); an FMU slave whose instance may not be
freed (a PythonFMU FMU after a fatal status, see
:meth:`master.fmu_slaves.FmuSlave._free`) is recorded as withheld. Not part of
the master's API (``vbi_cosim.master``): a diagnostic, imported from here.
"""
from __future__ import annotations

__all__ = ["live_instances", "register", "unregister", "withheld_instances", "withhold"]

#: ids of slave instances instantiated and not yet freed (every kind) -> name
_LIVE: dict[int, str] = {}

#: names of PythonFMU instances whose fmi2FreeInstance was withheld after fatal
_WITHHELD: list[str] = []


def register(slave) -> None:
    """Count ``slave`` (with its ``name``) as instantiated."""
    _LIVE[id(slave)] = slave.name


def unregister(slave) -> None:
    """Count ``slave`` as freed (nothing if it was not registered)."""
    _LIVE.pop(id(slave), None)


def withhold(name: str) -> None:
    """Record that the instance ``name`` was not freed (see the module docstring)."""
    _WITHHELD.append(name)


def live_instances() -> list[str]:
    """Names of the slave instances currently instantiated and not freed."""
    return sorted(_LIVE.values())


def withheld_instances() -> list[str]:
    """PythonFMU instances not freed after a fatal status."""
    return list(_WITHHELD)
