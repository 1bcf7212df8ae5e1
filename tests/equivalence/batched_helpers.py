"""Helpers of the batched equivalence tests: the monolithic reference of one
realisation, and a scenario with a given tyre contact."""
from __future__ import annotations

import dataclasses

from vbi_cosim.bench import with_contact  # noqa: F401  (the scenario with a Run.contact)
from vbi_cosim.core.crossing import crossing
from vbi_cosim.core.load_effects import crossing_load_effects
from vbi_cosim.core.monolithic import simulate_vbi, static_crossing
from vbi_cosim.core.unilateral import simulate_vbi_unilateral


def with_seed(scenario, seed):
    return dataclasses.replace(scenario, road=dataclasses.replace(scenario.road, seed=seed))


def monolithic_with_effects(scenario, unilateral: bool = False, **kwargs):
    """The monolithic run of the scenario (``simulate_vbi``, or
    ``simulate_vbi_unilateral``) with the load-effect arrays of
    ``load_effects.crossing_load_effects``."""
    c = crossing(scenario, **kwargs)
    run = simulate_vbi_unilateral(c) if unilateral else simulate_vbi(c)
    return crossing_load_effects(c, run, static_crossing(c))[0]
