"""Monte Carlo over road roughness: many realisations of one scenario at once.

All realisations of a speed share the time grid, the wheel positions and so the
step operators (``batch_operators``); the road enters only the load, so one
matrix-matrix product per step serves a group of realisations
(``batch_march``). The numbers are those of ``monolithic.simulate_vbi`` run one
realisation at a time, to round-off (~1e-12 relative in the deflections and
forces; tests/equivalence bounds it).

One function per output kind, lightest last; each takes the scenario and one road
profile per realisation (``road.random_profiles`` for seeds):

- ``simulate_results``: a full ``Result`` per realisation (what ``simulate_vbi``
  returns);
- ``simulate_series``: a ``Result`` per realisation with only the arrays the metrics
  read (midspan and under-wheel deck displacements, contact forces, wheel positions
  and road, load effects), so ``metrics.summary`` and ``metrics.impact_factors``
  work unchanged;
- ``simulate_maxima``: one ``Maxima`` holding, per realisation, the maxima the
  impact factor needs, without any per-realisation Python object;
- ``simulate_maxima_and_series``: both from the same march, the series of the first
  ``n_series`` realisations only.

Common keywords: ``seeds`` label the results (default: the scenario's seed; one per
profile); ``basis`` reuses a modal basis; ``group``: realisations stepped together
(default 32 for full results, otherwise one group per worker of at most
``batch_operators.GROUP``, stepped in column blocks of ``MarchPlan.group``);
``workers``: threads stepping groups in parallel
(default ``batch_operators.default_workers()``, 1: see there why); ``share``: a dict the caller keeps
across calls (e.g. the road classes and the smooth deck of one speed), so the step
operators, which depend on the kinematics and never on the road, are built once
(the same numbers). Raises ValueError for a bad ``group`` or ``seeds`` count, or a
profile that does not cover the wheels' travel.

Load effects: where the bridge has output points (``load_effects.output_points``),
every output carries the mode-acceleration-corrected effects ``<point>_<effect>``
(plain modal sums for imported modes), as ``load_effects.crossing_load_effects``
adds them to a monolithic run: the results as arrays, ``Maxima.effects`` as their
extrema. They are output rows of the step operators (``batch_operators``).

Tyre contact (``Run.contact``): the march is linear. With ``"unilateral"``, the
realisations in which some linear contact force goes negative are run again one by
one with ``unilateral.simulate_vbi_unilateral`` and their outputs replaced: exact,
since the two models are the same until the first lift-off, and nothing else
changes where no wheel lifts off.
"""
from __future__ import annotations

import dataclasses
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np

from .march import Extrema, march_outputs, march_states, road_under_wheels
from .operators import (GROUP, BatchOperators, crossing_effects, default_workers,
                              operators_for)
from ..core.crossing import Crossing, crossing
from ..core.load_effects import effect_arrays, effect_extremes, with_load_effects
from ..metrics import deflection_maxima, force_maxima
from ..core.modal import ModalBasis
from ..core.monolithic import run_info, simulate_moving_loads, vbi_result
from ..core.params import Scenario
from ..core.results import Result
from ..core.road import RoadProfile, lane_seed, random_profiles
from ..core.unilateral import simulate_vbi_unilateral

__all__ = ["Maxima", "simulate_maxima", "simulate_maxima_and_series", "simulate_results",
           "simulate_series"]


@dataclass(frozen=True)
class Maxima:
    """Per-realisation maxima of a batch (arrays of shape (R,), SI units)."""

    wheel_names: tuple[str, ...]
    midspan: np.ndarray
    """Largest downward midspan deflection [m]."""
    deflection: dict
    """Wheel name -> largest downward deck deflection under that wheel [m]."""
    force: dict
    """Wheel name -> largest contact force [N]."""
    lift_off: np.ndarray
    """True where a wheel lifted off in the run kept: the linear contact force went
    negative (contact ``linear``), or the wheel left the road (``unilateral``)."""
    static_axle_loads: np.ndarray
    """W per wheel [N]."""
    seeds: tuple | None = None
    effects: dict = dataclasses.field(default_factory=dict)
    """``<point>_<effect>`` -> (R, 2) [max, min] of that load effect [SI]
    (``load_effects``: mode-acceleration corrected; plain modal sums for imported
    modes); empty for a bridge without output points."""
    lift_offs: np.ndarray | None = None
    """(R,) int: lift-offs in the run kept, over all wheels (``linear``: times a
    contact force went from >= 0 to < 0; ``unilateral``: the solver's count)."""
    contact: str = "linear"
    """The tyre contact of the runs kept (``Run.contact``)."""

    def __len__(self) -> int:
        return self.midspan.size

    def impact_factors(self, static: Result) -> dict:
        """IM (fraction) per realisation at midspan and under each wheel, each
        against the static maximum of the same response in ``static``
        (``monolithic.static_crossing``), as ``metrics.impact_factors``."""
        sta = deflection_maxima(static)
        out = {"midspan": self.midspan / sta["midspan"] - 1.0}
        for w in self.wheel_names:
            out[w] = self.deflection[w] / sta[w] - 1.0
        return out

    def contact_force_increase(self) -> dict:
        """max F_i / W_i - 1 per wheel and realisation (fraction)."""
        return {w: self.force[w] / float(self.static_axle_loads[i]) - 1.0
                for i, w in enumerate(self.wheel_names)}


class _Batch(NamedTuple):
    """A call's set-up: the crossing of the first profile, the profiles (lane 0's),
    their labels (seeds), the worker count, and every lane's profiles."""

    crossing: Crossing
    profiles: list[RoadProfile]
    labels: list
    labelled: bool
    workers: int
    lanes: dict
    """{lane: [one RoadProfile per realisation]} of the lanes the wheels use."""
    effects: tuple
    """(LoadEffects or None, corrected) of the bridge (``crossing_effects``)."""

    def lanes_of(self, a: int, b: int) -> dict:
        """``lanes`` of realisations a .. b-1."""
        return {k: v[a:b] for k, v in self.lanes.items()}


def _lanes(scenario: Scenario, base: Crossing, profiles: list, labels: list,
           labelled: bool) -> dict:
    """Every lane's profile per realisation: lane 0 the given profiles; lane k of
    realisation r that of ``road.lane_road(replace(road, seed=seeds[r]), k)`` on a
    random road (the same profile as ``crossing.crossing`` draws), lane 0's on a
    smooth or measured one. Raises ValueError for traffic in other lanes of a
    random road without ``seeds`` (the lanes' profiles follow from the seeds)."""
    lanes = {0: profiles}
    others = sorted(set(int(k) for k in base.wheel_lanes) - {0})
    road = scenario.road
    if not others:
        return lanes
    if road.smooth or road.profile is not None:
        return {0: profiles, **{k: profiles for k in others}}
    if not labelled:
        raise ValueError(f"traffic in lane(s) {others} on a random road: pass seeds= (the "
                         "profile of lane k of realisation r is that of "
                         "road.lane_road(road with seed seeds[r], k))")
    for k in others:
        lanes[k] = random_profiles(road, [lane_seed(s, k) for s in labels])
    return lanes


def _batch(scenario: Scenario, profiles, seeds, basis, workers) -> _Batch | None:
    profiles = list(profiles)
    if seeds is not None and len(seeds) != len(profiles):
        raise ValueError(f"seeds: {len(seeds)} given for {len(profiles)} profiles")
    if not profiles:
        return None
    base = crossing(scenario, profile=profiles[0], basis=basis)
    labels = [scenario.road.seed] * len(profiles) if seeds is None else list(seeds)
    workers = default_workers() if workers is None else max(1, int(workers))
    lanes = _lanes(scenario, base, profiles, labels, seeds is not None)
    return _Batch(base, profiles, labels, seeds is not None, workers, lanes,
                  crossing_effects(base))


def _start(scenario: Scenario, profiles, seeds, basis, workers):
    """(batch, None), or (None, the answer) when there is nothing to march: no
    profiles, or no interaction (every realisation the same moving-load run)."""
    batch = _batch(scenario, profiles, seeds, basis, workers)
    if batch is None:
        return None, []
    if not scenario.run.vbi:
        one = _with_effects(simulate_moving_loads(batch.crossing), batch)
        return None, _moving_load_results(batch, one)
    return batch, None


def _group(group: int | None, default: int) -> int:
    group = default if group is None else int(group)
    if group < 1:
        raise ValueError(f"group = {group}: must be >= 1")
    return group


def _scenario_for(base: Crossing, seed) -> Scenario:
    s = base.scenario
    if seed == s.road.seed:
        return s
    return dataclasses.replace(s, road=dataclasses.replace(s.road, seed=seed))


def _in_groups(work, jobs: list, workers: int) -> list:
    if workers > 1 and len(jobs) > 1:
        with ThreadPoolExecutor(workers) as pool:
            return list(pool.map(lambda job: work(*job), jobs))
    return [work(*job) for job in jobs]


def _moving_load_results(batch: _Batch, one: Result) -> list[Result]:
    """No interaction: the road does not enter, every realisation is the same run."""
    return [Result(one.t, one.arrays, one.units, info=dict(one.info, seed=seed, batched=True))
            for seed in batch.labels]


def _moving_load_maxima(batch: _Batch, one: Result) -> Maxima:
    r = len(batch.profiles)
    maxima = _result_maxima([one], batch)
    return dataclasses.replace(
        maxima, midspan=np.full(r, maxima.midspan[0]),
        deflection={w: np.full(r, v[0]) for w, v in maxima.deflection.items()},
        force={w: np.full(r, v[0]) for w, v in maxima.force.items()},
        effects={k: np.repeat(v, r, axis=0) for k, v in maxima.effects.items()},
        lift_off=np.zeros(r, dtype=bool), lift_offs=np.zeros(r, dtype=int),
        seeds=tuple(batch.labels))


def _with_effects(result: Result, batch: _Batch) -> Result:
    """``result`` with the load-effect arrays of its bridge (as
    ``load_effects.crossing_load_effects`` adds them), if it has any."""
    effects, corrected = batch.effects
    return result if effects is None else with_load_effects(result, effects, corrected)


def _result_maxima(results: list[Result], batch: _Batch) -> Maxima:
    """The ``Maxima`` of whole results of the batch's kinematics."""
    effects, corrected = batch.effects
    base = batch.crossing
    names = tuple(base.vehicle.wheel_names)
    dm = [deflection_maxima(r) for r in results]
    fm = [force_maxima(r) for r in results]
    ext = {}
    if effects is not None:
        per_run = [effect_arrays(effects, r, corrected) for r in results]
        ext = {k: np.array([effect_extremes(a[k]) for a in per_run]) for k in per_run[0]}
    lifts = np.array([_lift_offs(r) for r in results], dtype=int)
    return Maxima(wheel_names=names, midspan=np.array([d["midspan"] for d in dm]),
                  deflection={w: np.array([d[w] for d in dm]) for w in names},
                  force={w: np.array([f[w] for f in fm]) for w in names},
                  lift_off=np.array([bool(r.info.get("wheel_lift_off")) for r in results]),
                  static_axle_loads=base.vehicle.static_loads.copy(),
                  effects=ext, lift_offs=lifts,
                  contact=str(results[0].info.get("contact", "linear")) if results
                  else "linear")


def _lift_offs(result: Result) -> int:
    """Lift-offs of a run: the unilateral solver's count, else the times a linear
    contact force went from >= 0 to < 0 (over all wheels)."""
    if "lift_offs" in result.info:
        return int(result.info["lift_offs"])
    count = 0
    for w in result.info.get("wheel_names", ()):
        neg = np.asarray(result[f"{w}_force"]) < 0.0
        count += int(neg[0]) + int(np.count_nonzero(neg[1:] & ~neg[:-1]))
    return count


def _unilateral_runs(batch: _Batch, indices, operators: BatchOperators) -> dict:
    """index -> the unilateral monolithic run of that realisation (load effects
    added), for the realisations in which a linear contact force went negative;
    the linear step data (``BatchOperators.linear_chunks``: kinematics only) are
    built once for all of them."""
    base = batch.crossing
    out = {}
    for i in indices:
        one = crossing(_scenario_for(base, batch.labels[i]), profile=batch.profiles[i],
                       basis=base.basis)
        r = _with_effects(simulate_vbi_unilateral(one, chunks=operators.linear_chunks()), batch)
        r.info.update(batched=True, rerun="unilateral")
        out[int(i)] = r
    return out


def _as_unilateral(result: Result, wheel_names) -> Result:
    """A linear run in which no contact force went negative, labelled as the
    unilateral run it equals: every wheel on the road throughout."""
    ones = np.ones(result.t.size)
    for w in wheel_names:
        result.arrays[f"{w}_contact"] = ones
        result.units[f"{w}_contact"] = ""
    result.info.update(contact="unilateral", lift_offs=0, contact_events=[])
    return result


def _negative_force(result: Result, wheel_names) -> bool:
    return any(bool(np.any(result[f"{w}_force"] < 0.0)) for w in wheel_names)


def _keep_contact(batch: _Batch, operators: BatchOperators, results: list[Result],
                  keys=None) -> list[Result]:
    """The results of the run's contact: unchanged for ``linear``; for
    ``unilateral``, those with a negative linear contact force replaced by their
    unilateral run (only the arrays ``keys`` and the contact flags if given)."""
    if batch.crossing.scenario.run.contact != "unilateral" or not batch.crossing.scenario.run.vbi:
        return results
    names = batch.crossing.vehicle.wheel_names
    lifted = [i for i, r in enumerate(results) if _negative_force(r, names)]
    reruns = _unilateral_runs(batch, lifted, operators)
    return _replaced(results, reruns, names, keys)


def _replaced(results: list[Result], reruns: dict, names, keys=None) -> list[Result]:
    """``results`` with the reruns in their places (only the arrays ``keys`` and
    the contact flags of a rerun if given), the others labelled unilateral."""
    out = []
    for i, r in enumerate(results):
        if i not in reruns:
            out.append(_as_unilateral(r, names))
            continue
        u = reruns[i]
        if keys is not None:
            keep = set(keys) | {f"{w}_contact" for w in names}
            u = Result(u.t, {k: v for k, v in u.arrays.items() if k in keep},
                       {k: v for k, v in u.units.items() if k in keep},
                       info=dict(u.info, series_only=True))
        out.append(u)
    return out


def _full_results(batch: _Batch, operators: BatchOperators, lanes: dict,
                  labels) -> list[Result]:
    """Full results of a group (load effects added)."""
    road, rate = road_under_wheels(operators, lanes)
    x = march_states(operators, road, rate)
    n = operators.n
    out = []
    for i, seed in enumerate(labels):
        own = {k: v[i] for k, v in lanes.items()}
        one = dataclasses.replace(batch.crossing, scenario=_scenario_for(batch.crossing, seed),
                                  profile=own[0], profiles=own, road=road[..., i],
                                  road_rate=rate[..., i])
        out.append(_with_effects(vbi_result(one, x[:, :n, i], x[:, n:2 * n, i],
                                            x[:, 2 * n:3 * n, i], batched=True),
                                 batch))
    return out


def simulate_results(scenario: Scenario, profiles: Sequence[RoadProfile], *, seeds=None,
                     basis: ModalBasis | None = None, group: int | None = None,
                     workers: int | None = None, share: dict | None = None) -> list[Result]:
    """A full ``Result`` of the crossing of ``scenario`` over each profile (with the
    load-effect arrays of ``load_effects.with_load_effects`` where the bridge has
    output points)."""
    batch, answer = _start(scenario, profiles, seeds, basis, workers)
    if batch is None:
        return answer
    group = _group(group, 32)
    operators = operators_for(batch.crossing, share)
    jobs = [(batch, operators, batch.lanes_of(a, a + group), batch.labels[a:a + group])
            for a in range(0, len(batch.profiles), group)]
    if batch.workers > 1 and len(jobs) > 1:
        operators.chunks()                                 # built once, before the threads
    parts = _in_groups(_full_results, jobs, batch.workers)
    return _keep_contact(batch, operators, [r for part in parts for r in part])


def _series_results(batch: _Batch, operators: BatchOperators, y: np.ndarray,
                    count: int) -> list[Result]:
    """``Result``s of the series y (n_t, n_out, count) of ``march_outputs``, of
    the first ``count`` realisations."""
    base = batch.crossing
    vehicle = base.vehicle
    nw = vehicle.n_wheels
    units_of = {} if operators.effects is None else operators.effects.units
    out = []
    for i, seed in enumerate(batch.labels[:count]):
        arrays = {"midspan_displacement": y[:, 0, i]}
        units = {"midspan_displacement": "m"}
        for w, wheel in enumerate(vehicle.wheel_names):
            for name, value, unit in (("position", base.positions[:, w], "m"),
                                      ("road", None, "m"),
                                      ("displacement", y[:, 1 + w, i], "m"),
                                      ("force", y[:, 1 + nw + w, i], "N")):
                if value is None:
                    lane = batch.lanes[int(base.wheel_lanes[w])]
                    value = lane[i].elevation(base.positions[:, w])
                arrays[f"{wheel}_{name}"] = value
                units[f"{wheel}_{name}"] = unit
        for k, name in enumerate(operators.effect_names):
            arrays[name] = y[:, 1 + 2 * nw + k, i]
            units[name] = units_of[name]
        one = dataclasses.replace(base, scenario=_scenario_for(base, seed))
        lift = bool(np.any(y[:, 1 + nw:1 + 2 * nw, i] < 0.0))
        extra = {} if operators.effects is None else \
            {"load_effects_corrected": operators.corrected}
        out.append(Result(base.t, arrays, units,
                          info=run_info(one, "monolithic", vbi=True, wheel_lift_off=lift,
                                        batched=True, series_only=True, **extra)))
    return out


def _maxima(batch: _Batch, operators: BatchOperators, extrema: Extrema) -> Maxima:
    vehicle = batch.crossing.vehicle
    names = tuple(vehicle.wheel_names)
    peak_down = -extrema.deflection_min
    return Maxima(wheel_names=names, midspan=peak_down[0],
                  deflection={w: peak_down[1 + i] for i, w in enumerate(names)},
                  force={w: extrema.force_max[i] for i, w in enumerate(names)},
                  lift_off=(extrema.force_min < 0.0).any(axis=0),
                  static_axle_loads=vehicle.static_loads.copy(),
                  seeds=tuple(batch.labels) if batch.labelled else None,
                  effects={name: np.column_stack([extrema.effect_max[k],
                                                  extrema.effect_min[k]])
                           for k, name in enumerate(operators.effect_names)},
                  lift_offs=extrema.lift_offs.copy())


def _replace_rows(maxima: Maxima, rows, other: Maxima) -> Maxima:
    """``maxima`` with realisations ``rows`` taken from ``other`` (one per row)."""
    rows = np.asarray(rows, dtype=int)

    def put(a, b):
        a = a.copy()
        a[rows] = b
        return a

    return dataclasses.replace(
        maxima, midspan=put(maxima.midspan, other.midspan),
        deflection={w: put(v, other.deflection[w]) for w, v in maxima.deflection.items()},
        force={w: put(v, other.force[w]) for w, v in maxima.force.items()},
        effects={k: put(v, other.effects[k]) for k, v in maxima.effects.items()},
        lift_off=put(maxima.lift_off, other.lift_off),
        lift_offs=put(maxima.lift_offs, other.lift_offs))


def _unilateral_maxima(batch: _Batch, operators: BatchOperators,
                       maxima: Maxima) -> tuple[Maxima, dict]:
    """(maxima of contact ``unilateral``, the reruns by index): the realisations
    with a negative linear contact force replaced by their unilateral runs."""
    lifted = np.flatnonzero(maxima.lift_off)
    reruns = _unilateral_runs(batch, lifted, operators)
    maxima = dataclasses.replace(maxima, lift_off=np.zeros(len(maxima), dtype=bool),
                                 lift_offs=np.zeros(len(maxima), dtype=int),
                                 contact="unilateral")
    if not reruns:
        return maxima, reruns
    return _replace_rows(maxima, lifted,
                         _result_maxima([reruns[int(i)] for i in lifted], batch)), \
        reruns


def _march_groups(batch: _Batch, operators: BatchOperators, group,
                  keep_first: int | None) -> list:
    """``march_outputs`` of each group; ``keep_first=None``: every series."""
    operators.plan(batch.workers)                          # built once, before the threads
    group = _group(group, min(GROUP, -(-len(batch.profiles) // batch.workers)))
    starts = list(range(0, len(batch.profiles), group))
    keeps = [None if keep_first is None else max(0, min(group, keep_first - a))
             for a in starts]
    jobs = [(operators, batch.lanes_of(a, a + group), keep) for a, keep in zip(starts, keeps)]
    return _in_groups(march_outputs, jobs, batch.workers)


def simulate_series(scenario: Scenario, profiles: Sequence[RoadProfile], *, seeds=None,
                    basis: ModalBasis | None = None, group: int | None = None,
                    workers: int | None = None, share: dict | None = None) -> list[Result]:
    """A series-only ``Result`` of the crossing of ``scenario`` over each profile."""
    batch, answer = _start(scenario, profiles, seeds, basis, workers)
    if batch is None:
        return answer
    operators = operators_for(batch.crossing, share)
    parts = _march_groups(batch, operators, group, None)
    series = np.concatenate([p.series for p in parts], axis=-1)    # (n_t, n_out, R)
    results = _series_results(batch, operators, series, len(batch.profiles))
    return _keep_contact(batch, operators, results, keys=results[0].keys())


def simulate_maxima_and_series(scenario: Scenario, profiles: Sequence[RoadProfile], *,
                               n_series: int = 1, seeds=None,
                               basis: ModalBasis | None = None, group: int | None = None,
                               workers: int | None = None, share: dict | None = None
                               ) -> tuple[Maxima | None, list[Result]]:
    """(``Maxima`` of every profile, series-only ``Result`` of the first
    ``n_series``) from one march."""
    batch = _batch(scenario, profiles, seeds, basis, workers)
    if batch is None:
        return None, []
    k = max(0, min(int(n_series), len(batch.profiles)))
    if not scenario.run.vbi:
        one = _with_effects(simulate_moving_loads(batch.crossing), batch)
        return _moving_load_maxima(batch, one), _moving_load_results(batch, one)[:k]
    operators = operators_for(batch.crossing, share)
    parts = _march_groups(batch, operators, group, k)
    extrema = Extrema(*(np.concatenate(e, axis=-1) for e in zip(*(p.extrema for p in parts))))
    maxima = _maxima(batch, operators, extrema)
    ys = [p.series for p in parts if p.series is not None and p.series.shape[-1]]
    y = np.concatenate(ys, axis=-1) if ys else None
    series = _series_results(batch, operators, y, k) if k else []
    if scenario.run.contact != "unilateral":
        return maxima, series
    maxima, reruns = _unilateral_maxima(batch, operators, maxima)
    keys = series[0].keys() if series else None
    return maxima, _replaced(series, reruns, batch.crossing.vehicle.wheel_names, keys)


def simulate_maxima(scenario: Scenario, profiles: Sequence[RoadProfile], *, seeds=None,
                    basis: ModalBasis | None = None, group: int | None = None,
                    workers: int | None = None, share: dict | None = None) -> Maxima | None:
    """The ``Maxima`` of the crossing of ``scenario`` over each profile (None for no
    profiles)."""
    return simulate_maxima_and_series(scenario, profiles, n_series=0, seeds=seeds,
                                      basis=basis, group=group, workers=workers,
                                      share=share)[0]
