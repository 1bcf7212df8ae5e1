"""Settings of the impact-factor study, and the study's TOML file.

A study file is a scenario file (sections ``[bridge]``, ``[vehicle]``, ``[road]``,
``[run]``, each overriding the preset's, see ``vbi_cosim.config``) plus an optional
``[study]`` section with the fields of :class:`StudySettings`. The scenario is the
base of every run: the study sets speed, road class, seed, VBI on/off and the
paper-compatible choices on top of it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from ..config import (ConfigError, read_toml, road_class_name, scenario_from_dict,
                      scenario_to_toml, toml_value, user_message)
from ..core.params import ROAD_CLASSES, Scenario
from ..core.presets import preset

DEFAULT_REALISATIONS = 100
"""Default roughness realisations per rough scenario: the standard error of a mean
IM is std / sqrt(100) = 0.1 std (about 0.2-0.3 pp on class A-B). The default
study (14 x 100 rough crossings) takes about 4 s on two cores with the batched
solver, about 1.5 minutes with the one-at-a-time monolithic fallback."""



@dataclass(frozen=True)
class StudySettings:
    """What the study runs (speeds in km/h at this edge, lengths in m)."""

    title: str = ""
    """Title of the report; empty: described from the scenario (span, vehicle)."""

    speeds_kmh: tuple = (40.0, 60.0, 80.0, 100.0)
    """Speeds of the speed series [km/h]."""
    speed_class: str = "A-B"
    """Road class of the speed series (the paper's Tables 2-6)."""
    classes: tuple = ("A-B", "B-C", "C-D", "D-E")
    """Road classes of the roughness series (the paper's Tables 7-8)."""
    class_speed_kmh: float = 80.0
    """Speed of the roughness series and of the run without interaction [km/h]."""
    realisations: int = DEFAULT_REALISATIONS
    """Roughness realisations per rough scenario [-]."""
    seed: int = 2021
    """Base seed; realisation i of every rough scenario uses the road seed
    ``SeedSequence([seed, i])`` (common random numbers, see ``scenarios``)."""
    paper_variant: bool = True
    """Also run the paper-compatible variant (sprung-only static reference,
    2 modes, the roughness band of eq. 30 as printed) when the scenario is the
    paper's (``paper.is_paper_scenario``); ignored for any other scenario."""
    paper_modes: int = 2
    """Modes of the paper-compatible variant [-]."""
    paper_profile_length: float = 50.0
    """L of the paper's eq. 30 [m]: harmonic spacing dn = 1/L (we take the span)."""
    paper_sampling_interval: float = 0.1
    """B of the paper's eq. 30 [m]: highest spatial frequency n_max = 1/B."""
    cosim: bool = True
    """Cross-check one rough scenario by co-simulation (if the solver is installed)."""
    cosim_coupling: str = "gauss-seidel"
    """Coupling algorithm of the co-simulation cross-check."""
    cosim_step: float = 0.0
    """Communication step [s] of the cross-check; 0 = the run's time step."""
    series_points: int = 1500
    """Points kept of each representative time series for the figures [-]."""
    traffic: bool = True
    """Also run the traffic case (``traffic``): convoys of 2, 3 and 4 of the study's
    vehicle in one lane and a meeting of two at the reference midspan, at the speeds
    of the speed series on its road class (default variant only)."""
    traffic_realisations: int | None = None
    """Roughness realisations per traffic case [-]: the first of the study's seeds
    (the same road under every traffic case and the single vehicle); None (not
    given): ``realisations``, so ``--realisations N`` caps every case."""

    @property
    def traffic_runs(self) -> int:
        """The realisations each traffic case runs: ``traffic_realisations`` if
        given, else ``realisations``."""
        return self.realisations if self.traffic_realisations is None \
            else self.traffic_realisations

    def __post_init__(self):
        for name in ("speeds_kmh", "classes"):
            value = getattr(self, name)
            if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
                raise ValueError(f"[study] {name} = {value!r}: expected a list")
            object.__setattr__(self, name, tuple(value))
            if not getattr(self, name):
                raise ValueError(f"[study] {name}: must not be empty")
        for v in self.speeds_kmh + (self.class_speed_kmh,):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0 \
                    or not math.isfinite(v):
                raise ValueError(f"[study] speed {v!r}: must be a number > 0 km/h")
        object.__setattr__(self, "speeds_kmh", tuple(float(v) for v in self.speeds_kmh))
        object.__setattr__(self, "class_speed_kmh", float(self.class_speed_kmh))
        object.__setattr__(self, "classes", tuple(road_class_name(c) for c in self.classes))
        object.__setattr__(self, "speed_class", road_class_name(self.speed_class))
        for c in self.classes + (self.speed_class,):
            if c not in ROAD_CLASSES or c == "none":
                raise ValueError(f"[study] road class {c!r}: allowed: "
                                 f"{', '.join(x for x in ROAD_CLASSES if x != 'none')}")
        for name in ("realisations", "seed", "paper_modes", "series_points",
                     "traffic_realisations"):
            v = getattr(self, name)
            if v is None and name == "traffic_realisations":
                continue
            low = 0 if name == "seed" else 1
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ValueError(f"[study] {name} = {v!r}: must be a whole number >= {low}")
        if self.series_points < 10:
            raise ValueError(f"[study] series_points = {self.series_points}: must be >= 10")
        for name in ("paper_profile_length", "paper_sampling_interval"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
                raise ValueError(f"[study] {name} = {v!r}: must be > 0 m")
        if self.paper_sampling_interval >= self.paper_profile_length:
            raise ValueError("[study] paper_sampling_interval: must be shorter than "
                             "paper_profile_length")
        if not isinstance(self.cosim_step, (int, float)) or self.cosim_step < 0:
            raise ValueError(f"[study] cosim_step = {self.cosim_step!r}: must be >= 0 s")
        if not isinstance(self.title, str) or "\n" in self.title:
            raise ValueError(f"[study] title = {self.title!r}: expected one line of text")
        for name in ("paper_variant", "cosim", "traffic"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"[study] {name}: expected true or false")


def settings_from_dict(values: dict, base: StudySettings | None = None) -> StudySettings:
    known = {f.name for f in fields(StudySettings)}
    for key in values:
        if key not in known:
            raise ConfigError(f"[study] {key}: unknown key; allowed: {', '.join(sorted(known))}")
    try:
        return replace(base or StudySettings(), **values)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


def load_study_config(path: str | None, preset_name: str = "teesta"
                      ) -> tuple[Scenario, StudySettings]:
    """The base scenario (preset overridden by the file's scenario sections) and the
    study settings (defaults overridden by its ``[study]`` section)."""
    base = preset(preset_name)
    if path is None:
        return base, StudySettings()
    doc = read_toml(path)
    study = doc.pop("study", {})
    if not isinstance(study, dict):
        raise ConfigError(f"{path}: study: expected a [study] table")
    try:
        scenario = scenario_from_dict(doc, base)
        settings = settings_from_dict(study)
    except ValueError as exc:
        raise ConfigError(f"{path}: {user_message(str(exc))}") from None
    return scenario, settings


UNITS = {"title": "empty: from the scenario", "speeds_kmh": "km/h",
         "speed_class": "road class of the speed series", "classes": "road classes",
         "class_speed_kmh": "km/h", "realisations": "per rough scenario",
         "seed": "base seed", "paper_variant": "only for the paper's scenario",
         "paper_modes": "-", "paper_profile_length": "m", "paper_sampling_interval": "m",
         "cosim": "true/false", "cosim_coupling": "jacobi, gauss-seidel or iterative",
         "cosim_step": "s (0 = the run's time step)", "series_points": "-",
         "traffic": "convoys of 2-4 and a meeting (true/false)",
         "traffic_realisations": "per traffic case (the first seeds); not given: "
                                 "realisations"}
"""Unit (or meaning) of each ``[study]`` key, written beside it."""


def study_to_toml(scenario: Scenario, settings: StudySettings, paper_keys: bool = True,
                  presets: bool = True) -> str:
    """The full study file: the base scenario and the ``[study]`` section (which
    ``vbi-cosim simulate`` ignores), each key's unit beside it; ``paper_keys``: also
    the ``paper_*`` keys (they act only for the paper's scenario); ``presets=False``:
    a preset vehicle with all its fields (``config.scenario_to_toml``)."""
    lines = [scenario_to_toml(scenario, presets=presets).rstrip("\n"), "",
             "[study]                                      # read by vbi-cosim study only"]
    for f in fields(settings):
        if f.name.startswith("paper_") and not paper_keys:
            continue
        v = getattr(settings, f.name)
        if v is None:                        # TOML has no None: the key stays unset
            lines.append(f"{f'# {f.name} = {settings.realisations}':<44} # {UNITS[f.name]}")
            continue
        if isinstance(v, tuple):
            text = "[" + ", ".join(toml_value(x) for x in v) + "]"
        else:
            text = toml_value(v)
        lines.append(f"{f'{f.name} = {text}':<44} # {UNITS[f.name]}")
    return "\n".join(lines) + "\n"
