"""vbi-cosim: the dynamic impact factor of road bridges by vehicle-bridge interaction.

The names below are what a script needs; they are imported on first use, so
``import vbi_cosim`` stays light. The physics core is ``vbi_cosim.core`` (numpy and
scipy only, no FMI library); the FMUs (``vbi_cosim.fmus``) and the co-simulation
master (``vbi_cosim.master``) build on it and are imported only when asked for::

    import vbi_cosim
    s = vbi_cosim.teesta()
    result = vbi_cosim.simulate(s)                        # monolithic, Run.contact's tyres
    result.midspan_displacement                           # (n_t,) [m], up positive
    vbi_cosim.impact_factors(result, vbi_cosim.static_crossing(s))   # fractions

    seeds = vbi_cosim.realisation_seeds(2021, 20)         # the study's seed rule
    maxima = vbi_cosim.simulate_maxima(s, vbi_cosim.random_profiles(s.road, seeds),
                                       seeds=seeds)       # batched Monte Carlo
    maxima.impact_factors(vbi_cosim.static_crossing(s))["midspan"]   # (20,)
"""
from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

__version__ = "0.1.0"

_EXPORTS = {
    "Bridge": "core.params", "HalfCar": "core.params", "SprungMass": "core.params", "Road": "core.params",
    "Run": "core.params", "Scenario": "core.params", "KMH": "core.params", "Girder": "core.params",
    "Axle": "core.params", "Body": "core.params", "PlanarVehicle": "core.params",
    "TrafficVehicle": "core.params",
    "continuous_3": "core.presets",
    "h20_44": "core.presets", "teesta": "core.presets", "teesta_bridge": "core.presets",
    "preset": "core.presets", "vehicle_preset": "core.presets", "VEHICLE_PRESETS": "core.presets",
    "load_config": "config", "scenario_from_dict": "config",
    "solve": "solvers",
    "simulate": "core.monolithic", "static_crossing": "core.monolithic",
    "simulate_maxima": "montecarlo", "simulate_results": "montecarlo",
    "random_profiles": "core.road", "realisation_seeds": "core.road",
    "Result": "core.results",
    "impact_factors": "metrics", "summary": "metrics",
}

__all__ = sorted(_EXPORTS) + ["__version__"]

if TYPE_CHECKING:
    from .config import load_config, scenario_from_dict
    from .metrics import impact_factors, summary
    from .core.monolithic import simulate, static_crossing
    from .montecarlo import simulate_maxima, simulate_results
    from .core.params import (KMH, Axle, Body, Bridge, Girder, HalfCar, PlanarVehicle, Road,
                              Run, Scenario, SprungMass, TrafficVehicle)
    from .core.presets import (VEHICLE_PRESETS, continuous_3, h20_44, preset, teesta,
                               teesta_bridge, vehicle_preset)
    from .core.results import Result
    from .core.road import random_profiles, realisation_seeds
    from .solvers import solve


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'vbi_cosim' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
