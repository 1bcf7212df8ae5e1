"""Impact factors and contact-force increases: pure functions of results.

IM = max dynamic response / max static response - 1 (a fraction), per response:
midspan deflection and deck deflection under each wheel. Deflections are
downward magnitudes, max(-w) with w up positive. The static reference is a
quasi-static crossing (``monolithic.static_crossing``) on the same modal basis.
"""
from __future__ import annotations

import numpy as np

from .core.results import Result

__all__ = ["EFFECTS_CORRECTED", "EFFECTS_IMPORTED", "axle_summary", "contact_force_increase",
           "deflection_maxima", "force_maxima", "impact_factors", "max_deflection",
           "point_effects", "speed_kmh", "summary", "wheel_flights", "wheel_lift_off",
           "wheel_names"]

EFFECTS_CORRECTED = ("mode-acceleration: the exact FE static response to the contact "
                     "forces plus the modal dynamic remainder (load_effects)")
EFFECTS_IMPORTED = ("plain modal sums of the imported modes (deflections from the "
                    "shapes, moments from the file's modal moments); no static "
                    "correction: the file carries no static flexibility")
"""The ``effects_method`` of summary.json for beam bridges and for imported modes."""


def speed_kmh(speed: float) -> float:
    """A speed [m/s] in km/h as the user wrote it: ``v * KMH`` converted back and
    rounded to 12 significant digits, so 60 km/h reads 60.0 (not
    60.00000000000001); any speed given with up to 12 digits comes back exactly."""
    from .core.params import KMH
    return float(f"{speed / KMH:.12g}")


def max_deflection(displacement) -> float:
    """Largest downward deflection [m] of an up-positive displacement history."""
    return float(np.max(-np.asarray(displacement)))


def wheel_names(result: Result) -> list[str]:
    return list(result.info.get("wheel_names", ["front", "rear"]))


def deflection_maxima(result: Result) -> dict:
    """Downward maxima [m] at midspan and under each wheel."""
    out = {"midspan": max_deflection(result["midspan_displacement"])}
    for w in wheel_names(result):
        out[w] = max_deflection(result[f"{w}_displacement"])
    return out


def force_maxima(result: Result) -> dict:
    """Largest contact force [N] per wheel."""
    return {w: float(np.max(result[f"{w}_force"])) for w in wheel_names(result)}


def impact_factors(result: Result, static: Result) -> dict:
    """IM (fraction) at midspan and under each wheel: the dynamic maximum of each
    response over the static maximum of the same response in ``static`` (a static
    crossing), minus 1. Keys "midspan" and the wheel names."""
    dyn, sta = deflection_maxima(result), deflection_maxima(static)
    return {k: dyn[k] / sta[k] - 1.0 for k in dyn}


def contact_force_increase(result: Result, static_loads=None) -> dict:
    """max F_i / W_i - 1 per wheel (fraction); W defaults to the run's axle loads."""
    loads = result.info["static_axle_loads"] if static_loads is None else static_loads
    fmax = force_maxima(result)
    return {w: fmax[w] / float(loads[i]) - 1.0 for i, w in enumerate(wheel_names(result))}


def wheel_lift_off(result: Result) -> dict:
    """Per wheel: the first time [s] the contact force went negative (linear tyre)
    or the wheel left the road (unilateral tyre, ``<wheel>_contact`` = 0), or None."""
    out = {}
    for w in wheel_names(result):
        if f"{w}_contact" in result:
            neg = np.flatnonzero(np.asarray(result[f"{w}_contact"]) == 0.0)
        else:
            neg = np.flatnonzero(np.asarray(result[f"{w}_force"]) < 0.0)
        out[w] = float(result.t[neg[0]]) if neg.size else None
    return out


CONTACT_EVENTS = "contact_events"
"""The Result field of located contact switches: ``info[CONTACT_EVENTS]`` =
[(time [s], wheel name, ``"lift-off"`` or ``"touchdown"``), ...] in time order (the
unilateral solvers'). ``wheel_flights`` reads it when a result carries it and
otherwise falls back to the ``<wheel>_contact`` samples."""


def wheel_flights(result: Result) -> dict | None:
    """Per wheel (front to rear) its flights with unilateral tyres: ``lift_off_s``
    and ``touchdown_s`` (lists of times [s], a touchdown None for a flight still
    going at the end of the run), ``airborne_s`` (total time in the air [s]) and
    ``times_from``: ``located events`` (``info[CONTACT_EVENTS]``, the solver's
    located switching instants) or ``contact samples`` (the ``<wheel>_contact``
    arrays, else, for a unilateral run without them such as a co-simulation's, the
    contact forces, exactly 0 while airborne: a flight from the first sample off
    the road to the first sample back on it, so to the step resolution). None for
    a run without unilateral contact (linear tyres, moving loads)."""
    names = wheel_names(result)
    events = result.info.get(CONTACT_EVENTS)
    samples = {w: f"{w}_contact" for w in names}
    if not all(k in result for k in samples.values()) \
            and result.info.get("contact") == "unilateral":
        samples = {w: f"{w}_force" for w in names}
    if events is not None:
        source = "located events"
        switches = {w: [(float(t), kind) for t, wheel, kind in events if wheel == w]
                    for w in names}
    elif all(k in result for k in samples.values()):
        source = "contact samples"
        switches = {}
        for w in names:
            on = np.asarray(result[samples[w]]) > (0.5 if samples[w].endswith("_contact")
                                                   else 0.0)
            flips = np.flatnonzero(on[1:] != on[:-1]) + 1
            switches[w] = [(float(result.t[k]), "touchdown" if on[k] else "lift-off")
                           for k in flips]
            if on.size and not on[0]:
                switches[w].insert(0, (float(result.t[0]), "lift-off"))
    else:
        return None
    end = float(result.t[-1])
    out = {}
    for w in names:
        lifts, downs = [], []
        for t, kind in switches[w]:
            if kind == "lift-off":
                lifts.append(t)
                downs.append(None)
            elif lifts and downs[-1] is None:
                downs[-1] = t
        airborne = sum((end if d is None else d) - t for t, d in zip(lifts, downs))
        out[w] = {"lift_off_s": lifts, "touchdown_s": downs, "airborne_s": float(airborne),
                  "times_from": source}
    return out


def axle_summary(result: Result, static_loads=None) -> list:
    """Per axle, front to rear: ``name``, ``offset_m`` (distance behind the front
    axle; None if the run did not record it), ``static_load_n`` (W),
    ``max_contact_force_n``, ``contact_force_increase`` (max F / W - 1, a fraction)
    and ``lift_off`` (the contact force reached zero: the linear tyre would pull
    the deck up). W defaults to the run's axle loads."""
    info = result.info
    loads = info["static_axle_loads"] if static_loads is None else static_loads
    offsets = info.get("axle_offsets")
    out = []
    for i, w in enumerate(wheel_names(result)):
        force = np.asarray(result[f"{w}_force"])
        fmax = float(np.max(force))
        out.append({"name": w,
                    "offset_m": None if offsets is None else float(offsets[i]),
                    "static_load_n": float(loads[i]),
                    "max_contact_force_n": fmax,
                    "contact_force_increase": fmax / float(loads[i]) - 1.0,
                    "lift_off": bool(np.min(force) <= 0.0
                                     or (f"{w}_contact" in result
                                         and np.min(result[f"{w}_contact"]) == 0.0))})
    return out


def point_effects(crossing, result: Result, static: Result) -> tuple:
    """(points, effects_method) of a run of ``crossing`` and its static crossing:
    the ``points`` entry of summary.json (``load_effects.point_summary``: per
    output point ``x_m`` and per effect max, min, static_max, static_min [SI] and
    the governing-sign impact_factor) and how the effects were computed. A result
    without modal coordinates ``q`` (the co-simulation's) has them re-integrated
    from its contact forces on the crossing's time grid (the deck is linear in
    them: ``monolithic.integrate_modal``). (None, reason) when the effects cannot
    be computed (a single span with an odd number of elements has no midspan node;
    a co-simulation on another time grid)."""
    from .core.load_effects import crossing_load_effects
    from .core.monolithic import integrate_modal

    method = EFFECTS_IMPORTED if crossing.scenario.bridge.modes_file is not None \
        else EFFECTS_CORRECTED
    if "q" not in result:
        if result.t.shape != crossing.t.shape or not np.allclose(result.t, crossing.t):
            return None, ("not computed: the result has no modal coordinates and its "
                          "time grid is not the crossing's (give the co-simulation step "
                          "= Run.time_step)")
        forces = np.column_stack([result[f"{w}_force"] for w in wheel_names(result)])
        q, _, _ = integrate_modal(crossing, forces)
        result = Result(result.t, dict(result.arrays, q=q), dict(result.units, q="m_sqrtkg"),
                        info=result.info)
        method += "; modal coordinates re-integrated from the co-simulated contact forces"
    try:
        _, _, points = crossing_load_effects(crossing, result, static)
    except ValueError as exc:
        return None, f"not computed: {exc}"
    return points, method


def summary(result: Result, static: Result, crossing=None) -> dict:
    """The summary of a run (SI units, fractions), as written to summary.json; with
    the run's ``crossing``, also ``points`` and ``effects_method``
    (``point_effects``)."""
    info = result.info
    wheels = wheel_names(result)
    dyn = deflection_maxima(result)
    dynamic = {f"{k}_max_m": v for k, v in dyn.items()}
    dynamic.update({f"{w}_force_max_n": v for w, v in force_maxima(result).items()})
    lift = wheel_lift_off(result)
    out = {
        "method": info.get("method"),
        "speed_kmh": speed_kmh(info["speed"]),
        "road_class": info.get("road_class"),
        "seed": info.get("seed"),
        "time_step": info.get("time_step"),
        "vbi": info.get("vbi", True),
        "frequencies_hz": list(info.get("frequencies_hz", [])),
        "static_axle_loads_n": dict(zip(wheels, info["static_axle_loads"])),
        "static_reference_loads": static.info.get("static_loads_option", "full"),
        "static": {f"{k}_max_m": v for k, v in deflection_maxima(static).items()},
        "dynamic": dynamic,
        "impact_factor": impact_factors(result, static),
        "contact_force_increase": contact_force_increase(result),
        "wheel_lift_off": any(v is not None for v in lift.values()),
        "wheel_lift_off_time_s": lift,
        "wheel_flights": wheel_flights(result),
        "axles": axle_summary(result),
        "success": bool(result.success),
        "message": result.message,
    }
    if crossing is not None:
        out["points"], out["effects_method"] = point_effects(crossing, result, static)
    return out
