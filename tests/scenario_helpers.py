"""Helpers shared by the test suites: a cheaper Teesta crossing and error norms."""
from __future__ import annotations

import dataclasses

import numpy as np

from vbi_cosim.core.params import KMH


def short(scenario, speed_kmh=80.0, time_step=2e-3, approach=10.0, road_class="none",
          seed=0, modes=6):
    """A cheaper Teesta crossing (coarser step, short approach, fewer modes)."""
    return dataclasses.replace(
        scenario,
        bridge=dataclasses.replace(scenario.bridge, modes=modes),
        road=dataclasses.replace(scenario.road, approach=approach, road_class=road_class,
                                 seed=seed),
        run=dataclasses.replace(scenario.run, speed=speed_kmh * KMH, time_step=time_step))


def relative_error(a, b):
    """Largest error per column relative to that column's largest magnitude."""
    a, b = np.asarray(a), np.asarray(b)
    scale = np.abs(b).max(axis=0)
    err = np.abs(a - b).max(axis=0)
    return float(np.max(np.where(scale > 0, err / np.where(scale > 0, scale, 1), err)))


def results_close(a, b, tol=1e-12):
    """Every array of result a equals b's to ``tol`` relative to b's largest value."""
    for name in a.keys():
        scale = np.abs(b[name]).max()
        assert np.abs(a[name] - b[name]).max() <= tol * max(scale, 1e-300), name


def rows(out, name: str) -> list[dict]:
    """The rows of the study table ``<out>/tables/<name>.csv`` as dicts (strings)."""
    import csv
    import os
    with open(os.path.join(out, "tables", f"{name}.csv"), newline="") as f:
        return list(csv.DictReader(f))
