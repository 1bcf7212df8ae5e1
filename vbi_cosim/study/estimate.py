"""What a study will cost before it runs: crossings, run time and memory, and a
refusal of a request this machine cannot hold.

Run time: a cost model of the batched solver per case (``case_seconds``, the CPU
time of one single-threaded process: a fixed set-up, and per time step the
composition of its step operators and the march of every realisation through
them, both counted in multiply-adds of the products the solver forms, from its
own block size ``montecarlo.operators.block_shape``), spread over the workers and
slowed by the machine's load (``contention``: the 1-minute load average and the
study's own workers sharing the cores), plus the unilateral re-runs of
realisations taken to lift off (``lifts_off``) and the study's fixed cost. Calibrated
on a 2-core machine shared with other jobs (load average 5-12): per case, the CPU
time of ``runner.run_case`` with one BLAS thread at 20 and 100 realisations (the
two-span 25 + 25 m girder with the 5-axle truck: single, convoys of 2-4, meeting,
18-42 DOFs; the model within 1.3x of each), then two whole studies on 2 workers:
the two-span one at 20 realisations (101 s, estimated 84-91 s at load 10-11) and
the default Teesta study (264 s, estimated 199-216 s). Memory: the arrays a case
holds at once (the road profiles and the road under the wheels of every
realisation, the composed step operators) and the records kept of every crossing.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from ..core.crossing import step_count
from ..core.load_effects import output_points
from ..core.vehicle import vehicle_model
from .scenarios import Case

STUDY_S = 8.0
"""What a study costs besides its cases [s of one core]: the imports of the
workers, the figures, the tables and the report (measured: the two-span study
below at 20 realisations, 101 s wall under a load of 11-12 on 2 cores, its cases'
model 12 s)."""
CASE_S = 0.05
"""Set-up of a case (crossing, modal basis, static crossing, load effects) [s]."""
STEP_S = 3e-6
"""Fixed cost of one time step of a batched case [s]."""
MOVING_LOADS_S_PER_STEP = 1.5e-5
"""A crossing of moving forces (independent modal equations), per step [s]."""
COMPOSE_S_PER_MADD = 1.7e-10
"""Composing the step operators: per multiply-add [s] (~6 G/s on one thread)."""
MARCH_S_PER_MADD = 0.9e-10
"""Marching the realisations: per multiply-add [s]."""
UNILATERAL_S_PER_STEP_N2 = 2.7e-7
"""A unilateral re-run of a realisation that lifts off, per step and (DOFs + modes)^2
[s] (the Teesta half-car on class D-E: ~0.25 s a crossing)."""
LIFTING_GD_N0 = 2048e-6
"""Realisations on a road at least this rough, Gd(n0) [m^3] (the boundary class D-E
on), are taken to lift off and be re-run with unilateral tyres (the default study:
100 of 100 at D-E, none at C-D)."""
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


def _runs(case: Case, realisations) -> int:
    """The crossings of a case: ``realisations`` (an int for the rough cases, or a
    pair: rough, traffic) in place of its seeds where given."""
    rough, traffic = realisations if isinstance(realisations, tuple) else \
        (realisations, None)
    if case.kind == "rough" and rough:
        return rough
    if case.kind == "traffic" and traffic:
        return traffic
    return len(case.seeds)


def march_sizes(s) -> dict:
    """The sizes of the batched march of scenario ``s``: ``p`` steps per composed
    product, the multiply-adds per time step of composing the operators
    (``compose``) and of marching one realisation (``march``), and the floats of
    the composed operators of one step (``floats``); as
    ``montecarlo.operators.compose`` and ``march`` form them (state m = 2 (DOFs +
    modes), n_out outputs = midspan, w and F per wheel, load effects; one input
    per wheel)."""
    from ..montecarlo.operators import BLOCK, block_shape
    dofs, wheels = _vehicle_sizes(s)
    m = 2 * (dofs + s.bridge.modes)
    n_in = wheels
    try:
        effects = sum(len(p.effects) for p in output_points(s.bridge))
    except ValueError:
        effects = 0
    n_out = 1 + 2 * wheels + effects
    p, _ = block_shape(BLOCK, n_out, m, n_in, limit=None)
    width = m + 1 + (p + 1) * n_in
    return {"p": p,
            "compose": (n_out + m) * (m + 1) * (m + 1 + (p / 2 + 1) * n_in),
            "march": (p * n_out + m) * width / p,
            "floats": (p * n_out + m) * width / p}


def case_seconds(case: Case, realisations: int | tuple | None = None,
                 composed: bool = False) -> float:
    """Estimated CPU time of one case on one thread [s] (with ``realisations`` in
    place of its seeds if given); ``composed``: its step operators are already
    built (a smooth deck after the rough cases of its speed: the executor shares
    them)."""
    s = case.scenario
    steps = step_count(s)
    if case.kind == "cosim":
        return CASE_S + steps * COSIM_S_PER_STEP
    if case.kind == "moving-loads":
        return CASE_S + steps * MOVING_LOADS_S_PER_STEP
    z = march_sizes(s)
    r = _runs(case, realisations)
    compose = 0.0 if composed else COMPOSE_S_PER_MADD * z["compose"]
    seconds = CASE_S + steps * (STEP_S + compose + MARCH_S_PER_MADD * z["march"] * r)
    if lifts_off(s):
        n = _vehicle_sizes(s)[0] + s.bridge.modes
        seconds += r * steps * UNILATERAL_S_PER_STEP_N2 * n**2
    return seconds


def lifts_off(s) -> bool:
    """Whether the estimate takes the realisations of scenario ``s`` to lift off
    and be re-run (unilateral tyres on a road of ``LIFTING_GD_N0`` or rougher)."""
    from ..core.road import gd_n0
    return (s.run.contact == "unilateral" and s.run.vbi and s.road.profile is None
            and gd_n0(s.road.road_class) >= LIFTING_GD_N0)


def sharing_key(case: Case):
    """Cases with the same key share their step operators (the executor's tasks:
    one variant and speed with interaction), None for a case of its own."""
    return (case.variant, case.speed_kmh) if case.kind in ("rough", "smooth") else None


def case_bytes(case: Case, realisations: int | tuple | None = None) -> float:
    """Arrays a case holds at once [bytes]: per realisation its sampled profile and
    the road under each wheel at every step, and the composed step operators."""
    s = case.scenario
    if case.kind not in ("rough", "traffic", "smooth"):
        return 0.0
    steps = step_count(s)
    profile = 1.0 / (s.road.wavenumber_min * s.road.sample_spacing)
    wheels = _vehicle_sizes(s)[1]
    operators = 8.0 * steps * march_sizes(s)["floats"]
    return operators + 8.0 * _runs(case, realisations) * (profile + 2 * wheels * steps)


def contention(workers: int, cores: int | None = None, load: float | None = None) -> float:
    """How much slower than its CPU time a worker runs [-]: the other jobs' load
    (the 1-minute load average) and the study's ``workers`` share the cores, each
    process getting cores / (load + workers) of one when that is below 1."""
    cores = cores or os.cpu_count() or 1
    if load is None:
        try:
            load = os.getloadavg()[0]
        except (OSError, AttributeError):
            load = 0.0
    return max(1.0, (load + workers) / cores)


def estimate(cases: list, workers: int, realisations: int | tuple | None = None,
             load: float | None = None) -> Estimate:
    """The cost of running ``cases`` on ``workers`` processes (``STUDY_S`` for the
    figures and the report included); ``realisations``: the
    count per rough case, or a pair (per rough case, per traffic case), if the cases
    were built with fewer seeds (a cheap probe); ``load``: the load average of
    other jobs (default: this machine's now)."""
    crossings = sum(_runs(c, realisations) for c in cases)
    built, cpu = set(), []
    for c in cases:
        key = sharing_key(c)
        cpu.append(case_seconds(c, realisations, composed=key is not None and key in built))
        built.add(key)
    used = max(1, min(workers, len(cases)))
    seconds = (STUDY_S + max(sum(cpu) / used, max(cpu, default=0.0))) \
        * contention(used, load=load)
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
