"""The study on any bridge: its description, the load effects at the output points
of every run, the governing value of each effect over all points
(``governing_values``: what the report leads with), their IM tables beside the code
values per effect, and the convergence of the quasi-static moment with the number
of modes.

Per case (``case_effects``): the static extremes [max, min] of each effect
``<point>_<effect>`` (``load_effects.output_points``; SI) of the static crossing,
and per realisation the dynamic extremes; from the batched Monte Carlo they are
``Maxima.effects`` (R, 2), from one-at-a-time runs the ``load_effects`` arrays of
each Result. IM of a realisation: ``load_effects.governing_ratio`` (the sign of
the larger static extreme governs: a hogging pier moment is a minimum).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from .. import codes
from ..core.load_effects import (effect_arrays, effect_extremes, governing_ratio, load_effects,
                            output_points)
from .statistics import describe
from .tables import Table

EFFECT_SCALE = {"deflection": ("mm", 1e3), "moment": ("kN m", 1e-3),
                "reaction": ("kN", 1e-3)}
"""Report unit and scale from SI of each effect."""

CONVERGENCE_MODES = (2, 3, 5, 10, 20, 30)
"""Mode counts of the convergence table of the quasi-static moments."""


def bridge_title(b) -> str:
    """A short description: ``50 m simply supported span (f1 = 2.06 Hz)`` or
    ``continuous girder 30 + 40 + 30 m (f1 = 4.16 Hz)``, imported modes named."""
    f1 = codes.first_frequency_hz(b)
    if b.is_simple:
        return f"{b.span:g} m simply supported span (f1 = {f1:.2f} Hz)"
    spans = " + ".join(f"{s:g}" for s in b.span_lengths)
    kind = "continuous girder" if len(b.span_lengths) > 1 else "girder"
    source = ", imported modes" if b.modes_file is not None else ""
    return f"{kind} {spans} m{source} (f1 = {f1:.2f} Hz)"


def _section_text(value, unit: str, fmt: str) -> str:
    if value is None:
        return "-"
    if isinstance(value, tuple):
        return "(" + ", ".join(format(v, fmt) for v in value) + f") {unit} per span"
    return f"{format(value, fmt)} {unit}"


def bridge_facts(b) -> str:
    """A sentence of the bridge's properties for the report (SI)."""
    if b.is_simple:
        return (f"simply supported span of {b.span:g} m, EI = {b.flexural_rigidity:.4g} "
                f"N m^2, {b.mass_per_length:g} kg/m, damping ratio {b.damping_ratio:g}")
    parts = [f"spans {' + '.join(f'{s:g}' for s in b.span_lengths)} m",
             f"end supports {b.end_supports[0]}/{b.end_supports[1]}"]
    if b.modes_file is not None:
        parts.append(f"modes imported from {b.modes_file}")
    else:
        parts.append(f"EI = {_section_text(b.flexural_rigidity, 'N m^2', '.4g')}")
    parts.append(f"m = {_section_text(b.mass_per_length, 'kg/m', 'g')}")
    if b.segments:
        parts.append("segments " + "; ".join(
            f"{s.start:g}-{s.end:g} m: EI {s.flexural_rigidity:.4g} N m^2, "
            f"{s.mass_per_length:g} kg/m" for s in b.segments))
    parts.append(f"damping ratio {b.damping_ratio:g}")
    return ", ".join(parts)


def parameter_rows(b) -> list:
    """(key, value text, unit) of each ``[bridge]`` key as a config file gives it
    (``config.bridge_to_dict``: spans instead of the derived span, segments as
    tables, girder keys only where they differ from a simple span)."""
    from ..config import UNITS, bridge_to_dict

    def text(v):
        if isinstance(v, bool):
            return str(v).lower()
        if isinstance(v, float):
            return f"{v:g}"
        if isinstance(v, list):
            return "[" + ", ".join(text(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k} = {text(x)}" for k, x in v.items()) + "}"
        return str(v)
    return [(k, text(v), UNITS.get(k, "")) for k, v in bridge_to_dict(b).items()]


# --- per case: static and dynamic extremes of every effect ---------------------------

def _operators(crossing):
    """(LoadEffects, corrected) of a crossing, or (None, reason)."""
    try:
        effects = load_effects(crossing.scenario.bridge, crossing.basis)
    except ValueError as exc:
        return None, str(exc)
    return effects, effects.adjoint is not None


def extremes(effects, result, corrected: bool) -> dict:
    """{key: [max, min]} [SI] of every effect of a Result (a run or a static
    crossing)."""
    return {k: list(effect_extremes(v))
            for k, v in effect_arrays(effects, result, corrected).items()}


def case_effects(crossing, static, source) -> dict:
    """The load-effect entries of a case result: ``points`` (name, x_m, effects),
    ``effects_method``, ``static_effects`` {key: [max, min]} and
    ``effect_records`` (one {key: [max, min]} per realisation, in the order of the
    records) from ``source``: a list of Results or a ``montecarlo.Maxima`` with
    ``effects``. Empty when the bridge has no load effects, or the Maxima has none
    (``effects_method`` then says why)."""
    from ..metrics import EFFECTS_CORRECTED, EFFECTS_IMPORTED
    effects, corrected = _operators(crossing)
    if effects is None:
        return {"effects_method": f"not computed: {corrected}"}
    if isinstance(source, list):
        records = [extremes(effects, r, corrected) for r in source]
    else:
        found = getattr(source, "effects", None) or {}
        if not found:
            return {"effects_method": "not computed: the batched solver returned no "
                                      "load effects (Maxima.effects)"}
        n = len(next(iter(found.values())))
        records = [{k: [float(v[i, 0]), float(v[i, 1])] for k, v in found.items()}
                   for i in range(n)]
    return {"points": [{"name": p.name, "x_m": float(p.x), "effects": list(p.effects)}
                       for p in effects.points],
            "effects_method": EFFECTS_CORRECTED if corrected else EFFECTS_IMPORTED,
            "static_effects": extremes(effects, static, corrected),
            "effect_records": records}


def run_effects(scenario, basis, static, source, seeds) -> dict:
    """``case_effects`` of a case run on ``scenario`` with ``basis`` (its first
    realisation), its static crossing and the realisations' ``source``. A batched
    Maxima without load effects (a solver without ``Maxima.effects``) is replaced
    by one monolithic run per seed for a bridge other than a simple span (whose
    deflection IMs the study already has); for a simple span the entries are
    then left out."""
    from ..core.crossing import crossing
    from ..core.monolithic import simulate_vbi
    base = crossing(scenario, basis=basis)
    if isinstance(source, list) or getattr(source, "effects", None) \
            or scenario.bridge.is_simple:
        return case_effects(base, static, source)
    runs = [simulate_vbi(crossing(replace(scenario, road=replace(scenario.road, seed=s)),
                                  basis=basis)) for s in seeds]
    out = case_effects(base, static, runs)
    out["effects_method"] += ("; the realisations rerun one at a time by the monolithic "
                              "solver (the batched solver gave no Maxima.effects)")
    return out


def effect_impact_factors(case: dict) -> dict:
    """{key: [IM of each realisation]} (fractions) of a case result with
    ``case_effects`` entries (governing sign)."""
    static = case.get("static_effects") or {}
    out = {}
    for key, (s_max, s_min) in static.items():
        out[key] = [governing_ratio(rec[key][0], rec[key][1], s_max, s_min)
                    for rec in case.get("effect_records", [])]
    return out


# --- governing values -------------------------------------------------------------------

GROUPS = ("deflection", "sagging moment", "hogging moment", "reaction")
"""The effects whose governing value the study reports: a moment point is sagging
or hogging by the sign of its larger static extreme (a pier's moment hogs)."""


def effect_group(effect: str, s_max: float, s_min: float) -> str:
    """The ``GROUPS`` entry of an effect at a point from its static extremes."""
    if effect == "moment":
        return "hogging moment" if abs(s_min) > abs(s_max) else "sagging moment"
    return effect


def point_values(case: dict) -> list:
    """Per output point and effect of a case result with ``case_effects`` entries:
    ``group``, ``point``, ``x_m``, ``effect``, ``key``, ``static`` (the static extreme
    of the governing sign, signed SI), ``dynamic`` (``describe`` of the magnitudes of
    the dynamic extremes of that sign over the realisations, SI) and ``im``
    (``describe`` of the IMs, fractions); [] without load effects. A point whose
    effect is zero under the static loads (nothing to divide by) is left out."""
    static = case.get("static_effects") or {}
    records = case.get("effect_records") or []
    if not static or not records:
        return []
    out = []
    for p, e, key in _point_effects(case):
        s_max, s_min = static[key]
        down = abs(s_min) > abs(s_max)
        s = s_min if down else s_max
        if s == 0.0:
            continue
        dyn = [abs(rec[key][1] if down else rec[key][0]) for rec in records]
        ims = [governing_ratio(rec[key][0], rec[key][1], s_max, s_min) for rec in records]
        out.append({"group": effect_group(e, s_max, s_min), "point": p["name"],
                    "x_m": float(p["x_m"]), "effect": e, "key": key, "static": s,
                    "dynamic": describe(dyn), "im": describe(ims)})
    return out


def governing_values(case: dict) -> dict:
    """{group: entry} of a case result (``GROUPS`` order, the groups its bridge
    has): the governing value of each effect over all output points, the point
    whose characteristic dynamic extreme (mean + 1.645 std of the magnitudes over
    the realisations) is largest, as a ``point_values`` entry, plus ``largest_im``:
    the entry of the group's largest characteristic IM (it may be another point,
    where the effect is smaller). {} without load effects."""
    by_group: dict = {}
    for entry in point_values(case):
        by_group.setdefault(entry["group"], []).append(entry)
    out = {}
    for g in GROUPS:
        entries = by_group.get(g)
        if entries:
            top = max(entries, key=lambda x: x["dynamic"]["char"])
            out[g] = dict(top, largest_im=max(entries, key=lambda x: x["im"]["char"]))
    return out


def scaled(entry: dict, value: float) -> tuple[float, str]:
    """(value in the report's unit, unit) of an effect's SI value."""
    unit, scale = EFFECT_SCALE[entry["effect"]]
    return scale * value, unit


def value_text(entry: dict, value: float) -> str:
    """An effect's SI value in the report's unit, to about four figures:
    ``2.731 mm``, ``1620 kN m``."""
    x, unit = scaled(entry, value)
    digits = 0 if abs(x) >= 100 else 1 if abs(x) >= 10 else 3
    return f"{x:.{digits}f} {unit}"


def where(entry: dict) -> str:
    """``midspan_2 (x = 37.5 m)``."""
    return f"{entry['point']} (x = {entry['x_m']:g} m)"


def speed_series_governing(res, settings) -> list:
    """[(speed, {group: entry})] of the speed series (default variant, rough, the
    series' class), speeds without load effects left out."""
    out = []
    for v in settings.speeds_kmh:
        c = res.get("default", "rough", settings.speed_class, v)
        g = governing_values(c) if c else {}
        if g:
            out.append((v, g))
    return out


def governing_over_speeds(series: list) -> dict:
    """{group: (speed, entry)}: per group the speed of the largest characteristic
    governing value of ``speed_series_governing``."""
    out = {}
    for v, groups in series:
        for g, entry in groups.items():
            if g not in out or entry["dynamic"]["char"] > out[g][1]["dynamic"]["char"]:
                out[g] = (v, entry)
    return {g: out[g] for g in GROUPS if g in out}


def governing_table(res, settings, base) -> Table | None:
    """The governing value of each effect (``governing_values``) vs speed on the
    speed series' class (default variant): where it occurs, its static and
    characteristic dynamic value, its IM (mean, std, char), the smooth deck's IM at
    the same point, the group's largest characteristic IM and its point, and the
    design-code allowances for the governing point's effect
    (``codes.effect_code_values``). None without load effects."""
    series = speed_series_governing(res, settings)
    if not series:
        return None
    values = codes.effect_code_values(base.bridge, output_points(base.bridge),
                                      codes.axle_count(base.vehicle))
    t = Table("im_governing", f"Governing value of each effect over all output points vs "
              f"speed, class {settings.speed_class}: where it occurs, its IM and the "
              "design-code allowances for that effect",
              ["speed [km/h]", "effect", "point", "x [m]", "unit", "static",
               "dynamic char", "n", "IM mean [%]", "IM std [%]", "IM char [%]",
               "smooth deck IM [%]", "largest IM char [%]", "largest IM at",
               "AASHTO Std [%]", "AASHTO LRFD [%]", "CSA S6 [%]", "JTG [%]"],
              digits={"static": 3, "dynamic char": 3, "IM std [%]": 2})
    for v, groups in series:
        smooth = res.get("default", "smooth", "none", v)
        smooth_points = {e["key"]: e for e in point_values(smooth)} if smooth else {}
        for g, e in groups.items():
            static, unit = scaled(e, e["static"])
            dyn, _ = scaled(e, e["dynamic"]["char"])
            sm = smooth_points.get(e["key"])
            top = e["largest_im"]
            code = values.get(e["key"], {})
            t.add(v, g, e["point"], e["x_m"], unit, abs(static), dyn, e["im"]["n"],
                  100 * e["im"]["mean"], 100 * e["im"]["std"], 100 * e["im"]["char"],
                  None if sm is None else 100 * sm["im"]["mean"], 100 * top["im"]["char"],
                  top["point"], *(None if n not in code else 100 * code[n] for n in
                                  ("AASHTO Standard", "AASHTO LRFD", "CSA S6",
                                   "JTG D60-2015")))
    t.note = ("Governing value = the largest characteristic dynamic extreme (mean + 1.645 "
              "std of the magnitudes over the realisations) of the effect's governing sign "
              "over every output point (every midspan, every support); static and "
              "dynamic as magnitudes, in mm, kN m and kN. Its IM is the IM at that point; "
              "the largest IM of the effect may occur at another point, where the effect "
              "itself is smaller: it is given beside it. Per-point values: table "
              "im_points.")
    return t


# --- tables ---------------------------------------------------------------------------

def _point_effects(case: dict):
    for p in case.get("points", []):
        for e in p["effects"]:
            yield p, e, f"{p['name']}_{e}"


def _sign_word(effect: str, s_max: float, s_min: float) -> str:
    if abs(s_min) > abs(s_max):
        return {"deflection": "down", "moment": "hogging", "reaction": "uplift"}[effect]
    return {"deflection": "up", "moment": "sagging", "reaction": "bearing"}[effect]


def points_im_table(res, settings, base) -> Table | None:
    """IM of each effect at each output point vs speed on the speed series' class
    (default variant): mean, std and characteristic (%) over the realisations, the
    governing sign and the static extreme, beside the code values per effect
    (``codes.effect_code_values``: AASHTO Standard with its per-effect length,
    AASHTO LRFD, CSA S6, JTG D60 with its per-effect frequency)."""
    cases = [res.get("default", "rough", settings.speed_class, v) for v in settings.speeds_kmh]
    cases = [c for c in cases if c and c.get("static_effects")]
    if not cases:
        return None
    values = codes.effect_code_values(base.bridge, output_points(base.bridge),
                                      codes.axle_count(base.vehicle))
    t = Table("im_points", f"IM of each load effect at each output point vs speed, class "
              f"{settings.speed_class} (governing sign; static extreme in mm, kN m, kN), "
              "with the design-code allowances computed for each effect",
              ["point", "x [m]", "effect", "sign", "static", "unit", "speed [km/h]", "n",
               "IM mean [%]", "IM std [%]", "IM char [%]", "AASHTO Std L [m]",
               "AASHTO Std [%]", "AASHTO LRFD [%]", "CSA S6 [%]", "JTG f [Hz]", "JTG [%]"],
              digits={"static": 3, "IM std [%]": 2, "JTG f [Hz]": 2})
    for c in cases:
        ims = effect_impact_factors(c)
        for p, e, key in _point_effects(c):
            if key not in values:
                continue
            s_max, s_min = c["static_effects"][key]
            unit, scale = EFFECT_SCALE[e]
            d = describe(ims[key])
            v = values[key]
            t.add(p["name"], p["x_m"], e, _sign_word(e, s_max, s_min),
                  scale * (s_min if abs(s_min) > abs(s_max) else s_max), unit,
                  c["speed_kmh"], d["n"], 100 * d["mean"], 100 * d["std"], 100 * d["char"],
                  v["aashto_length_m"], 100 * v["AASHTO Standard"], 100 * v["AASHTO LRFD"],
                  100 * v["CSA S6"], v["jtg_frequency_hz"], 100 * v["JTG D60-2015"])
    t.note = ("IM = dynamic extreme / static extreme - 1 of the same effect, the extreme "
              "of the sign of the larger static extreme (a hogging pier moment is a "
              "minimum). Effects: " + cases[0].get("effects_method", "") + ". Code "
              "lengths and frequencies per effect: see vbi_cosim.codes (AASHTO Standard "
              "Art. 3.8.2.2: the span for a midspan, the mean of the adjacent spans over a "
              "pier; JTG D60-2015 4.3.2: f1, f2 for a pier moment).")
    return t


def moment_convergence(bridge, vehicle, mode_counts=CONVERGENCE_MODES, step: float = 0.05):
    """Rows (modes, point, M_FE [N m], plain error, corrected error) of the
    quasi-static envelope of each moment: the static axle loads of ``vehicle``
    moved over the deck every ``step`` m; the plain modal sum
    sum_n M_n q_n (q_n = p_n / omega_n^2) and the mode-acceleration form against
    the exact FE static moment (the largest magnitude of its governing sign),
    errors as fractions of it. Mode counts above the mesh's are skipped."""
    from ..core.modal import modal_basis
    from ..core.vehicle import static_axle_loads, vehicle_model
    loads = static_axle_loads(vehicle)
    offsets = np.asarray(vehicle_model(vehicle).axle_offset)
    front = np.arange(0.0, bridge.span + offsets[-1] + step / 2, step)
    positions = front[:, None] - offsets[None, :]
    forces = np.broadcast_to(loads, positions.shape)
    rows = []
    for n in mode_counts:
        try:
            b = replace(bridge, modes=n)
        except ValueError:
            continue
        basis = modal_basis(b)
        effects = load_effects(b, basis)
        exact = effects.static(positions, forces)
        q = -np.einsum("tin,ti->tn", basis.shapes(positions), forces) / basis.omega**2
        plain = effects.response(q, positions, forces, corrected=False)
        fixed = effects.response(q, positions, forces, corrected=True)
        for j, (point, effect) in enumerate(effects.keys):
            if effect != "moment":
                continue
            col = exact[:, j]
            k = int(np.argmax(np.abs(col)))
            ref = col[k]
            gov = np.max(col) if ref > 0 else np.min(col)

            def err(series):
                return ((np.max(series) if ref > 0 else np.min(series)) - gov) / abs(gov)
            rows.append((n, point, float(gov), float(err(plain[:, j])), float(err(fixed[:, j]))))
    return rows


def convergence_table(base) -> Table | None:
    """The quasi-static moment at each moment point vs the number of modes, plain
    modal sum and mode-acceleration form, against the FE static moment (beam
    bridges only: imported modes carry no static flexibility)."""
    if base.bridge.modes_file is not None:
        return None
    counts = sorted(set(CONVERGENCE_MODES) | {base.bridge.modes})
    rows = moment_convergence(base.bridge, base.vehicle, counts)
    if not rows:
        return None
    t = Table("moment_convergence", "Quasi-static moment vs number of modes: error of the "
              "plain modal sum and of the mode-acceleration form against the FE static "
              "moment (envelope of the static axle loads, governing sign)",
              ["modes", "point", "FE static moment [kN m]", "plain modal sum error [%]",
               "mode-acceleration error [%]"],
              digits={"plain modal sum error [%]": 2, "mode-acceleration error [%]": 4})
    for n, point, gov, plain, fixed in rows:
        t.add(n, point, 1e-3 * gov, 100 * plain, 100 * fixed)
    worst = max(abs(r[4]) for r in rows if r[0] == base.bridge.modes) \
        if any(r[0] == base.bridge.modes for r in rows) else None
    t.note = ("Requirement: at the default mode count the quasi-static moment equals the "
              "FE static moment to 0.5 %. The mode-acceleration form meets it at any mode "
              "count by construction (its quasi-static part is the FE static response; "
              "the modes carry only the dynamic remainder), the plain modal sum only "
              "slowly. " + (
                  f"At the scenario's {base.bridge.modes} modes the largest "
                  f"mode-acceleration error is {100 * worst:.2g} %."
                  if worst is not None else ""))
    return t


def tables(res, settings, base) -> dict:
    """The study's bridge tables (``im_governing``, ``im_points``,
    ``moment_convergence``) by name, those that apply."""
    out = [governing_table(res, settings, base), points_im_table(res, settings, base),
           convergence_table(base)]
    return {t.name: t for t in out if t is not None}


def section(tables_: dict) -> list:
    """The report's lines for the load effects (empty if none)."""
    blocks = [tables_.get("im_points"), tables_.get("moment_convergence")]
    if not any(blocks):
        return []
    out = ["## Load effects at the output points", "",
           "Deflection and bending moment at each midspan, moment over each interior "
           "support (and at a fixed end), reaction at each support; SI inside, mm, kN m "
           "and kN here. The design-code allowances beside each IM are computed for that "
           "effect (per-effect span or frequency, see docs/physics.md).", ""]
    out += [b.report_block() for b in blocks if b is not None]
    return out
