"""The study's traffic case: convoys of two to four trucks and two trucks meeting
at midspan, the governing value of each load effect over every output point beside
that of one truck (``traffic_governing_table``), and the IM at the reference
midspan (``traffic_table``).

Traffic, of the study's vehicle (``traffic_cases``):

- ``single``: the vehicle alone (the study's usual crossing);
- ``convoy N`` (N = 2, 3, 4): N identical vehicles in lane 0 at the same speed,
  each ``CLEAR_GAP`` = 15.24 m (50 ft) from the rear axle of the vehicle ahead to
  its own front axle: the minimum spacing of AASHTO LRFD Art. 3.6.1.3.1 for two
  design trucks in one lane ("a minimum distance of 50.0 ft between the lead axle
  of one truck and the rear axle of the other"). That clause is a design load for
  negative moment; here it is an assumption of close-following traffic (at speed
  real gaps are longer, so this is a severe convoy);
- ``meeting``: two identical vehicles in lanes 0 and 1 (independent roughness,
  ``road.lane_road``), opposite directions, same speed, timed so that the middles
  of their wheelbases pass ``Bridge.reference_midspan`` at the same instant.

The study runs each traffic at every speed of its speed series on that series'
road class (``traffic_study_cases``, kind ``traffic``, default variant only), over
the first ``settings.traffic_runs`` of the study's road seeds (common random
numbers: every traffic, the single vehicle included, sees the same lane-0 road,
so the difference to the single vehicle is a paired one). The IM of an effect is
its dynamic extreme / the extreme of the quasi-static crossing of the same traffic
- 1, per realisation (``bridge_points``); the runs are the study's
(``runner.run_case``: the batched Monte Carlo, maxima and load effects only, with
the run's tyre contact). SI inside; km/h, mm, kN m, kN and % only in the tables.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..core.params import Scenario, TrafficVehicle
from ..core.presets import vehicle_label
from ..core.road import realisation_seeds
from .scenarios import Case, at_speed
from .statistics import CHARACTERISTIC, describe
from .tables import Table

__all__ = ["CLEAR_GAP", "CONVOY_SIZES", "TRAFFIC", "convoy", "governing_traffic", "meeting",
           "traffic_cases", "traffic_governing_table", "traffic_section",
           "traffic_study_cases", "traffic_table"]

CLEAR_GAP = 15.24
"""Rear axle of a truck to the front axle of the next [m]: 50 ft, AASHTO LRFD Art.
3.6.1.3.1 (the minimum spacing of two design trucks in one lane)."""
CONVOY_SIZES = (2, 3, 4)
TRAFFIC = ("single",) + tuple(f"convoy {n}" for n in CONVOY_SIZES) + ("meeting",)
"""Names of the traffic of one vehicle, in the order of the table."""


def convoy(base: Scenario, truck, n: int, gap: float = CLEAR_GAP) -> Scenario:
    """``n`` copies of ``truck`` in lane 0 toward +x at the run's speed, the first
    from -approach, each next one ``truck.wheelbase + gap`` [m] behind the front
    axle of the one ahead."""
    if n < 1:
        raise ValueError(f"convoy: n = {n!r}: at least one truck")
    headway = truck.wheelbase + gap
    traffic = (TrafficVehicle(truck),) + tuple(TrafficVehicle(truck, headway=headway)
                                               for _ in range(n - 1))
    return replace(base, vehicle=truck, traffic=traffic)


def meeting_starts(base: Scenario, truck) -> tuple[float, float]:
    """Front-axle starts [m] of the meeting's two vehicles (toward +x, toward -x),
    each at least ``approach`` off the deck, their wheelbase middles at x_m =
    ``Bridge.reference_midspan`` together at t_m. The first's middle is at
    s1 - a/2 + v t, the second's at s2 + a/2 - v t (a the wheelbase), so
    s1 = x_m + a/2 - v t_m and s2 = x_m - a/2 + v t_m, with the shortest run-in
    v t_m = approach + a/2 + max(x_m, L - x_m): for x_m >= L/2 (a simple span)
    s1 = -approach and s2 = 2 x_m + approach; else s2 = L + approach and the
    first starts further back."""
    x_m, span, a = base.bridge.reference_midspan, base.bridge.span, truck.wheelbase
    run_in = base.road.approach + 0.5 * a + max(x_m, span - x_m)
    return x_m + 0.5 * a - run_in, x_m - 0.5 * a + run_in


def meeting(base: Scenario, truck) -> Scenario:
    """Two copies of ``truck``: lane 0 toward +x, lane 1 toward -x, both at the run's
    speed from ``meeting_starts``, the middles of their wheelbases at
    ``Bridge.reference_midspan`` at the same time."""
    first, second = meeting_starts(base, truck)
    return replace(base, vehicle=truck, traffic=(
        TrafficVehicle(truck, start=first),
        TrafficVehicle(truck, direction=-1, lane=1, start=second)))


def traffic_cases(base: Scenario, truck) -> dict:
    """{name: Scenario} of one truck, in ``TRAFFIC`` order: single, convoy 2..4,
    meeting."""
    cases = {"single": replace(base, vehicle=truck, traffic=())}
    for n in CONVOY_SIZES:
        cases[f"convoy {n}"] = convoy(base, truck, n)
    cases["meeting"] = meeting(base, truck)
    return cases


def traffic_study_cases(base: Scenario, settings) -> list[Case]:
    """The study's traffic cases (kind ``traffic``, variant ``default``): every
    traffic of ``base.vehicle`` at each speed of ``settings.speeds_kmh`` on
    ``settings.speed_class``, over ``realisation_seeds(settings.seed,
    settings.traffic_runs)``; [] if ``settings.traffic`` is off. Raises
    ValueError as the scenarios do."""
    if not settings.traffic:
        return []
    seeds = realisation_seeds(settings.seed, settings.traffic_runs)
    cases = []
    for v in settings.speeds_kmh:
        at = at_speed(replace(base, traffic=()), settings.speed_class, v)
        for name, scenario in traffic_cases(at, base.vehicle).items():
            cases.append(Case("default", "traffic", settings.speed_class, v, scenario,
                              seeds, traffic=name))
    return cases


def _im(result: dict) -> np.ndarray:
    return np.array([r["im"]["midspan"] for r in result["records"]])


def _seeds(result: dict) -> list:
    return [r["seed"] for r in result["records"]]


def traffic_table(results) -> Table | None:
    """The table ``traffic`` of the traffic case results (``runner.run_case`` of
    ``traffic_study_cases``; None if there are none): per speed and traffic, the
    static midspan deflection [mm], the mean dynamic maximum [mm], the midspan IM
    [%] (mean, std, characteristic), the single vehicle's beside it, the mean
    paired difference IM - IM(single) with its standard error [percentage points],
    and the realisations in which a wheel lifted off. Raises ValueError if a case
    and its single vehicle do not share their seeds."""
    results = [r for r in results if r.get("kind") == "traffic" and r.get("records")]
    if not results:
        return None
    t = Table("traffic", "Traffic: IM at the reference midspan (the middle of the longest "
              "span) of convoys and a meeting, beside the single vehicle (same road seeds)",
              ["speed [km/h]", "traffic", "static midspan [mm]", "max midspan mean [mm]",
               "IM mean [%]", "IM std [%]", "IM char [%]", "single IM mean [%]",
               "single IM char [%]", "difference mean [pp]", "difference sem [pp]",
               "realisations with lift-off", "realisations"],
              digits={"static midspan [mm]": 2, "max midspan mean [mm]": 2,
                      "difference mean [pp]": 2, "difference sem [pp]": 2})
    order = {name: i for i, name in enumerate(TRAFFIC)}
    results = sorted(results, key=lambda r: (r["speed_kmh"], order.get(r["traffic"], 99)))
    singles = {r["speed_kmh"]: r for r in results if r["traffic"] == "single"}
    for r in results:
        single = singles.get(r["speed_kmh"])
        if single is not None and _seeds(single) != _seeds(r):
            raise ValueError(f"traffic {r['traffic']} at {r['speed_kmh']:g} km/h: its "
                             "road seeds differ from the single vehicle's")
        im = describe(100.0 * _im(r))
        s = None if single is None else describe(100.0 * _im(single))
        d = None if single in (None, r) else describe(100.0 * (_im(r) - _im(single)))
        t.add(r["speed_kmh"], r["traffic"], 1e3 * r["static_deflection_max_m"]["midspan"],
              1e3 * float(np.mean([x["deflection_max_m"]["midspan"] for x in r["records"]])),
              im["mean"], im["std"], im["char"],
              None if s is None else s["mean"], None if s is None else s["char"],
              None if d is None else d["mean"], None if d is None else d["sem"],
              sum(bool(x["lift_off"]) for x in r["records"]), len(r["records"]))
    return t


def _lanes_text(bridge) -> str:
    """Where the lanes load the deck: a beam's axis, or a deck's lane lines."""
    lines = bridge.lane_lines
    if not lines:
        return "The deck is a beam: both lanes load it on its axis (no transverse distribution)."
    where = ", ".join(f"lane {k} on y = {y:g} m" for k, y in enumerate(lines))
    return (f"The deck is a grillage of {bridge.girders.count} girders ({where}); the "
            "midspan deflection is that of the first vehicle's lane line.")


def traffic_governing_table(results) -> Table | None:
    """The table ``traffic_governing`` of the traffic case results (None if they
    carry no load effects): per speed, traffic and effect
    (``bridge_points.GROUPS``) the governing value over every output point
    (``bridge_points.governing_values``: where, static, characteristic dynamic, IM)
    beside the single vehicle's governing value of the same effect at the same
    speed, and their ratio (characteristic dynamic over the single vehicle's)."""
    from . import bridge_points
    results = [r for r in results if r.get("kind") == "traffic" and r.get("records")]
    governing = {id(r): bridge_points.governing_values(r) for r in results}
    if not any(governing.values()):
        return None
    t = Table("traffic_governing", "Traffic: the governing value of each effect over "
              "every output point, beside the single vehicle's (same road seeds)",
              ["speed [km/h]", "traffic", "effect", "point", "unit", "static",
               "dynamic char", "IM mean [%]", "IM char [%]", "single point",
               "single dynamic char", "single IM char [%]", "ratio to single [-]",
               "realisations"],
              digits={"static": 3, "dynamic char": 3, "single dynamic char": 3,
                      "ratio to single [-]": 3})
    order = {name: i for i, name in enumerate(TRAFFIC)}
    results = sorted(results, key=lambda r: (r["speed_kmh"], order.get(r["traffic"], 99)))
    singles = {r["speed_kmh"]: governing[id(r)] for r in results if r["traffic"] == "single"}
    for r in results:
        single = singles.get(r["speed_kmh"], {})
        for g, e in governing[id(r)].items():
            static, unit = bridge_points.scaled(e, e["static"])
            dyn, _ = bridge_points.scaled(e, e["dynamic"]["char"])
            s = single.get(g)
            s_dyn = None if s is None else bridge_points.scaled(s, s["dynamic"]["char"])[0]
            t.add(r["speed_kmh"], r["traffic"], g, e["point"], unit, abs(static), dyn,
                  100 * e["im"]["mean"], 100 * e["im"]["char"],
                  None if s is None else s["point"], s_dyn,
                  None if s is None else 100 * s["im"]["char"],
                  None if not s_dyn else dyn / s_dyn, len(r["records"]))
    t.note = ("Governing value: the largest characteristic dynamic extreme (mean + 1.645 "
              "std of the magnitudes) of the effect's governing sign over every midspan "
              "and support, in mm, kN m and kN (static and dynamic as magnitudes); IM at "
              "that point against the static crossing of the same traffic. Ratio: the "
              "traffic's governing value over the single vehicle's.")
    return t


def governing_traffic(table: Table | None) -> str:
    """A sentence: per effect, the traffic of the largest governing value and its
    ratio to the single vehicle at the same speed (``traffic_governing_table``)."""
    if table is None or not table.rows:
        return ""
    rows = [dict(zip(table.columns, r)) for r in table.rows]
    parts = []
    for g in dict.fromkeys(r["effect"] for r in rows):
        top = max((r for r in rows if r["effect"] == g), key=lambda r: r["dynamic char"])
        ratio = top["ratio to single [-]"]
        digits = 0 if top["dynamic char"] >= 100 else 1 if top["dynamic char"] >= 10 else 3
        parts.append(f"{g} {top['dynamic char']:.{digits}f} {top['unit']} at {top['point']}, "
                     f"{top['traffic']} at {top['speed [km/h]']:g} km/h"
                     + ("" if top["traffic"] == "single" or ratio is None
                        else f" ({ratio:.2f} x the single vehicle's)"))
    return "Governing traffic per effect (characteristic): " + "; ".join(parts) + ".\n"


def traffic_section(table: Table | None, base: Scenario, settings, results=(),
                    governing: Table | None = None) -> str:
    """The report section of the ``traffic_table`` (empty if there is none): what
    each traffic is (gap rule, meeting timing), how its IM is defined, its tyre
    contact and solver (from ``results``), the largest midspan deflection, and the
    table."""
    if table is None:
        return ""
    n = settings.traffic_runs
    a = base.vehicle.wheelbase
    x_m = base.bridge.reference_midspan
    starts = meeting_starts(base, base.vehicle)
    contacts = sorted({r.get("contact") or "linear" for r in results
                       if r.get("kind") == "traffic"})
    solvers = sorted({r.get("solver", "?") for r in results if r.get("kind") == "traffic"})
    rows = [dict(zip(table.columns, row)) for row in table.rows]
    lifted = [r for r in rows if r["realisations with lift-off"]]
    text = [
        "## Traffic: convoys and a meeting at midspan", "",
        f"The study's vehicle ({vehicle_label(base.vehicle)}) in traffic, on class "
        f"{settings.speed_class} at the speeds of the speed series, over {n} roughness "
        f"realisation{'s' if n != 1 else ''}: the first {n} of the study's road seeds, "
        "the same in every traffic and for the single vehicle (common random numbers), "
        "so the difference to the single vehicle is a paired one, given with its "
        "standard error.",
        "",
        f"- **Convoys** of 2, 3 and 4 identical vehicles in one lane at the same speed, "
        f"{CLEAR_GAP:g} m (50 ft) from the rear axle of one to the front axle of the "
        f"next (front axles {a + CLEAR_GAP:g} m apart): the minimum spacing of two "
        "design trucks in one lane of AASHTO LRFD Art. 3.6.1.3.1. That clause is a "
        "design load for negative moment; here it is an **assumption of close "
        "following** (at speed real gaps are longer, so these convoys are severe).",
        f"- **Meeting**: two identical vehicles in lanes 0 and 1, opposite directions, "
        f"the same speed, timed so that the middles of their wheelbases pass the "
        f"reference midspan x_m = {x_m:g} m at the same instant t_m = (approach + a/2 "
        f"+ max(x_m, L - x_m)) / v (a = {a:g} m the wheelbase; the front axles start at "
        f"{starts[0]:g} m and {starts[1]:g} m, each at least the approach off the deck). "
        "Lane 1 has its own roughness "
        "realisation, drawn from the same seed (`road.lane_road`). " + _lanes_text(base.bridge),
        "",
        "IM = max midspan deflection / max midspan deflection of the quasi-static "
        "crossing of the same traffic (the static reference loads of every vehicle on "
        "the same modal basis) - 1, per realisation; static: that maximum. Statistics "
        f"over the realisations; char = {CHARACTERISTIC}. Tyre contact: "
        f"{', '.join(contacts)}; solved by {', '.join(solvers)} (maxima only). "
        + ("Realisations with lift-off: " + "; ".join(
            f"{r['traffic']} at {r['speed [km/h]']:g} km/h: "
            f"{r['realisations with lift-off']} of {r['realisations']}" for r in lifted) + "."
           if lifted else "No wheel lifted off in any traffic run."),
        ""]
    if governing is not None:
        text.append(governing_traffic(governing))
        text.append(governing.report_block())
    text.append(largest_deflection(rows))
    text.append(table.report_block())
    return "\n".join(text) + "\n"


def largest_deflection(rows: list) -> str:
    """A sentence: the traffic with the largest mean midspan maximum, against the
    single vehicle at the same speed (``rows``: the table's rows as dicts)."""
    big, im = "max midspan mean [mm]", "IM mean [%]"
    rows = [r for r in rows if r[big] is not None and math.isfinite(r[big])]
    if not rows:
        return ""
    top = max(rows, key=lambda r: r[big])
    single = next((r for r in rows if r["speed [km/h]"] == top["speed [km/h]"]
                   and r["traffic"] == "single"), None)
    beside = "" if single is None or single is top else (
        f", against {single[big]:.2f} mm for the single vehicle (IM {top[im]:.1f} % "
        f"against {single[im]:.1f} %"
        + ("; more load, a smaller fraction of it dynamic)" if top[im] < single[im]
           else ")"))
    return (f"Largest midspan deflection (mean of the maxima): {top[big]:.2f} mm, "
            f"{top['traffic']} at {top['speed [km/h]']:g} km/h{beside}.\n")
