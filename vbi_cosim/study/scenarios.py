"""The scenario set of the study: one :class:`Case` per scenario.

Two variants of every scenario:

- ``default``: the corrected model (the preset's modes, static reference with the
  full axle loads W_i, the preset's roughness band);
- ``default``: the base scenario's tyre contact (``Run.contact``, unilateral
  unless the configuration says otherwise: wheels may lift off);
- ``paper``: the paper's choices made explicit: static reference without the axle
  masses (``Run.static_loads = "sprung-only"``), 2 modes, the roughness band of
  eq. 30 as printed (dn = 1/L, n_max = 1/B, the sum from i = 1) and its linear
  tyres (``Run.contact = "linear"``: a tyre may pull the deck up).

Kinds: ``rough`` (N seeded realisations), ``smooth`` (the smooth deck, one run),
``moving-loads`` (constant axle forces, no interaction), ``cosim`` (one rough
realisation by co-simulation) and ``traffic`` (several vehicles, ``Case.traffic``
names the traffic; built by ``traffic.traffic_study_cases``, default variant only).

Seeds: realisation i of every rough scenario uses the road seed
``SeedSequence([base_seed, i]).generate_state(1)[0]``: common random numbers, so
that the difference between two speeds, classes or variants is the effect of the
parameter and not of a different draw (a class's profile is then the same shape
scaled by sqrt(Gd(n0)); in the paper variant the band, hence the profile, differs).
Seeds depend only on (base_seed, i), never on the executor or the worker count.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, replace


from ..config import scenario_to_dict
from ..core.params import KMH, Scenario
from ..core.road import realisation_seeds
from .settings import StudySettings

CACHE_VERSION = 4
"""Bumped when the content of a case's result changes."""

VARIANTS = ("default", "paper")
KINDS = ("rough", "smooth", "moving-loads", "cosim", "traffic")


@dataclass(frozen=True)
class Case:
    """One scenario of the study and how to run it."""

    variant: str
    kind: str
    road_class: str
    """Road class (``none`` for the smooth deck and the moving loads)."""
    speed_kmh: float
    scenario: Scenario
    """Base scenario of the case (its road seed is replaced per realisation)."""
    seeds: tuple
    """Road seeds of the realisations (one entry, unused, for a smooth deck)."""
    options: tuple = ()
    """Solver options as (name, value) pairs (the co-simulation's)."""
    traffic: str = ""
    """Name of the traffic of a ``traffic`` case (``single``, ``convoy 2``, ...);
    empty for the other kinds."""

    @property
    def key(self) -> str:
        key = f"{self.variant}/{self.kind}/{self.road_class}/{self.speed_kmh:g}kmh"
        return f"{key}/{self.traffic}" if self.traffic else key

    @property
    def label(self) -> str:
        label = f"{self.variant} {self.kind} {self.road_class} {self.speed_kmh:g} km/h"
        return f"{label} {self.traffic}" if self.traffic else label

    def config_hash(self) -> str:
        """Hash of everything the case's result depends on, including the content
        of the files the scenario names (a measured profile, a modes file), so an
        edited file is not mistaken for the cached one."""
        doc = {"version": CACHE_VERSION, "key": self.key, "kind": self.kind,
               "scenario": scenario_to_dict(self.scenario, presets=False),
               "files": input_file_digests(self.scenario), "seeds": list(self.seeds),
               "options": [list(o) for o in self.options]}
        text = json.dumps(doc, sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()[:20]

    def realisation(self, i: int) -> Scenario:
        """The scenario of realisation i (its road seed set)."""
        return replace(self.scenario, road=replace(self.scenario.road, seed=self.seeds[i]))


def input_file_digests(scenario: Scenario) -> dict:
    """{path: sha256 of its bytes} of the road profile and modes file the scenario
    reads (a missing file: None; the scenario's own check reports it)."""
    out = {}
    for path in (scenario.road.profile, getattr(scenario.bridge, "modes_file", None)):
        if path is None:
            continue
        try:
            with open(path, "rb") as f:
                out[path] = hashlib.sha256(f.read()).hexdigest()
        except OSError:
            out[path] = None
    return out


def variant_scenario(base: Scenario, variant: str, settings: StudySettings) -> Scenario:
    """The base scenario in the ``default`` or ``paper`` variant."""
    if variant == "default":
        return base
    if variant != "paper":
        raise ValueError(f"variant {variant!r}: allowed: {', '.join(VARIANTS)}")
    b = base.bridge
    bridge = replace(b, modes=settings.paper_modes)
    n_max = 1.0 / settings.paper_sampling_interval
    spacing = min(base.road.sample_spacing, 0.4 * settings.paper_sampling_interval)
    road = replace(base.road, wavenumber_min=1.0 / settings.paper_profile_length,
                   wavenumber_max=n_max, sample_spacing=spacing)
    run = replace(base.run, static_loads="sprung-only", contact="linear")
    return replace(base, bridge=bridge, road=road, run=run)


def at_speed(s: Scenario, road_class: str, speed_kmh: float, vbi: bool = True) -> Scenario:
    """``s`` on ``road_class`` at ``speed_kmh`` [km/h], by the monolithic method."""
    return replace(s, road=replace(s.road, road_class=road_class),
                   run=replace(s.run, speed=speed_kmh * KMH, vbi=vbi, method="monolithic"))


def study_cases(base: Scenario, settings: StudySettings,
                paper_variant: bool | None = None) -> list[Case]:
    """All cases of the study, in a fixed order; ``paper_variant`` (default:
    ``settings.paper_variant``) adds the paper-compatible variant."""
    seeds = realisation_seeds(settings.seed, settings.realisations)
    if paper_variant is None:
        paper_variant = settings.paper_variant
    variants = VARIANTS if paper_variant else ("default",)
    cases: list[Case] = []
    for variant in variants:
        s = variant_scenario(base, variant, settings)
        rough = [(settings.speed_class, v) for v in settings.speeds_kmh]
        rough += [(c, settings.class_speed_kmh) for c in settings.classes
                  if (c, settings.class_speed_kmh) not in rough]
        for road_class, v in rough:
            cases.append(Case(variant, "rough", road_class, v, at_speed(s, road_class, v),
                              seeds))
        speeds = list(settings.speeds_kmh)
        if settings.class_speed_kmh not in speeds:
            speeds.append(settings.class_speed_kmh)
        for v in speeds:
            cases.append(Case(variant, "smooth", "none", v, at_speed(s, "none", v), (0,)))
        v = settings.class_speed_kmh
        cases.append(Case(variant, "moving-loads", "none", v,
                          at_speed(s, "none", v, vbi=False), (0,)))
    if settings.cosim:
        v = settings.class_speed_kmh
        step = settings.cosim_step or base.run.time_step
        cases.append(Case("default", "cosim", settings.speed_class, v,
                          at_speed(base, settings.speed_class, v), seeds[:1],
                          options=(("coupling", settings.cosim_coupling), ("step", step))))
    return cases
