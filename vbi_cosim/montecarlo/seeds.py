"""The realisations of given seeds on the batched Monte Carlo: ``simulate_seeds``
runs ``road.random_profiles`` of the seeds through the function of ``runs`` for
the output kind asked for."""
from __future__ import annotations

from .runs import (Maxima, simulate_maxima, simulate_maxima_and_series,
                   simulate_results, simulate_series)
from ..core.params import Scenario
from ..core.road import RoadProfile, random_profiles

__all__ = ["OUTPUTS", "Maxima", "profiles_for_seeds", "simulate_realisations",
           "simulate_seeds"]

OUTPUTS = ("result", "series", "maxima", "maxima+series")


def profiles_for_seeds(scenario: Scenario, seeds) -> list[RoadProfile]:
    """``road.random_profiles`` of the scenario's road."""
    return random_profiles(scenario.road, seeds)


def simulate_realisations(scenario: Scenario, profiles, output: str = "result", seeds=None,
                          n_series: int = 1, **options):
    """``montecarlo.simulate_results`` ("result"), ``simulate_series`` ("series"),
    ``simulate_maxima`` ("maxima") or ``simulate_maxima_and_series``
    ("maxima+series", with ``n_series``); ValueError for another ``output``."""
    if output not in OUTPUTS:
        raise ValueError(f"output {output!r}: unknown; allowed: {', '.join(OUTPUTS)}")
    if output == "maxima+series":
        return simulate_maxima_and_series(scenario, profiles, n_series=n_series, seeds=seeds,
                                          **options)
    solve = {"result": simulate_results, "series": simulate_series,
             "maxima": simulate_maxima}[output]
    return solve(scenario, profiles, seeds=seeds, **options)


def simulate_seeds(scenario: Scenario, seeds, output: str = "result", **options):
    """``simulate_realisations`` over the random profiles of the given seeds (the
    results carry each seed in their info)."""
    seeds = [int(s) for s in seeds]
    return simulate_realisations(scenario, profiles_for_seeds(scenario, seeds),
                                 output=output, seeds=seeds, **options)
