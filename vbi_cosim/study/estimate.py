"""What a study will cost before it runs: crossings, run time and memory, and a
refusal of a request this machine cannot hold.

The run time follows a cost model of the batched solver measured on a 2-core
machine (per time step: a fixed overhead, the step operators ~ n^3 and the march
of the realisations ~ n^2 R for n = vehicle DOFs + modes), the memory the arrays a
case holds at once (the road profiles and the road under the wheels of every
realisation) and the records kept of every crossing. Both are estimates, to the
factor of a few, meant to catch a long or impossible run before it starts.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from ..core.crossing import step_count
from ..core.vehicle import vehicle_model
from .scenarios import Case

STEP_OVERHEAD_S = 3e-5
"""Fixed cost of one time step of a batched case [s]."""
OPERATOR_S_PER_N3 = 2.5e-8
"""Cost of the step operators per time step and n^3 [s]."""
MARCH_S_PER_N2 = 1.0e-9
"""Cost of the march per time step, n^2 and realisation [s]."""
COSIM_S_PER_STEP = 2e-4
"""Cost of one co-simulation macro step with the FMUs [s]."""
RECORD_BYTES = 4000
"""Memory kept per crossing (its record, its row of the tables, its JSON) [bytes]."""
LONG_RUN_S = 30.0
"""An estimate above this is printed before the run starts [s]."""
MAX_RUN_S = 7 * 24 * 3600.0
"""A study estimated above this (a week) is refused [s]."""


@dataclass(frozen=True)
class Estimate:
    """The estimated cost of a set of cases."""

    crossings: int
    """Crossings in all (a rough case has one per realisation)."""
    seconds: float
    """Wall time [s] on ``workers`` processes."""
    peak_bytes: float
    """Memory at the peak [bytes]: ``workers`` largest cases at once and every record."""
    workers: int

    def describe(self) -> str:
        return (f"{self.crossings} crossings, about {duration(self.seconds)} on "
                f"{self.workers} worker{'s' if self.workers > 1 else ''}, about "
                f"{self.peak_bytes / 1e9:.2g} GB of memory")


def duration(seconds: float) -> str:
    """A human duration: s, min, h or days."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.0f} days"


def _vehicle_sizes(s) -> tuple[int, int]:
    """(DOFs, wheels) of every vehicle of scenario ``s`` together."""
    models = [vehicle_model(tv.vehicle) for tv in s.vehicles]
    return sum(m.n_dof for m in models), sum(m.n_wheels for m in models)


def _runs(case: Case, realisations: int | None) -> int:
    return realisations if case.kind == "rough" and realisations else len(case.seeds)


def case_seconds(case: Case, realisations: int | None = None) -> float:
    """Estimated run time of one case [s] (with ``realisations`` in place of its
    seeds if given)."""
    s = case.scenario
    steps = step_count(s)
    if case.kind == "cosim":
        return steps * COSIM_S_PER_STEP
    n = s.bridge.modes + _vehicle_sizes(s)[0]
    r = _runs(case, realisations)
    return steps * (STEP_OVERHEAD_S + OPERATOR_S_PER_N3 * n**3 + MARCH_S_PER_N2 * n**2 * r)


def case_bytes(case: Case, realisations: int | None = None) -> float:
    """Arrays a case holds at once [bytes]: per realisation its sampled profile and
    the road under each wheel at every step."""
    s = case.scenario
    if case.kind not in ("rough", "traffic"):
        return 0.0
    profile = 1.0 / (s.road.wavenumber_min * s.road.sample_spacing)
    wheels = _vehicle_sizes(s)[1]
    return 8.0 * _runs(case, realisations) * (profile + 2 * wheels * step_count(s))


def estimate(cases: list, workers: int, realisations: int | None = None) -> Estimate:
    """The cost of running ``cases`` on ``workers`` processes; ``realisations``: the
    count per rough case if the cases were built with fewer seeds (a cheap probe)."""
    crossings = sum(_runs(c, realisations) for c in cases)
    seconds = sum(case_seconds(c, realisations) for c in cases) / max(1, min(workers,
                                                                             len(cases)))
    largest = sorted((case_bytes(c, realisations) for c in cases), reverse=True)[:workers]
    return Estimate(crossings, seconds, sum(largest) + RECORD_BYTES * crossings, workers)


def physical_memory() -> float | None:
    """This machine's physical memory [bytes], or None if unknown."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def check_feasible(est: Estimate, memory: float | None = None) -> None:
    """Raise ValueError (one line, naming the estimate) if the study needs more
    memory than this machine has or would run longer than a week."""
    memory = physical_memory() if memory is None else memory
    if memory is not None and est.peak_bytes > memory:
        raise ValueError(f"the study needs {est.describe()}; this machine has "
                         f"{memory / 1e9:.2g} GB: use fewer --realisations")
    if est.seconds > MAX_RUN_S:
        raise ValueError(f"the study needs {est.describe()}, more than a week: use "
                         "fewer --realisations or a cluster (--scheduler)")
