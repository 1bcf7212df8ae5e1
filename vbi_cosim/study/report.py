"""The study report, ``OUT/report.md``: every sentence and table computed from the
scenario that ran (its title, parameters, frequencies, static reference, IM tables,
figures, seeds, configuration and package versions). The comparison with the paper
is a section of its own (``paper_comparison``), passed in only when the scenario is
the paper's."""
from __future__ import annotations

import os
import platform
import subprocess
from importlib import metadata

from .. import codes
from ..config import UNITS
from ..core.presets import preset_name, vehicle_label
from ..core.params import KMH
from . import analysis, bridge_points
from .scenario_facts import speed_parameter, vehicle_frequencies_hz, vehicle_mass
from .statistics import CHARACTERISTIC

PACKAGES = ("vbi-cosim", "numpy", "scipy", "matplotlib", "tqdm", "dask", "distributed",
            "fmpy", "pythonfmu")

PHYSICS_DOC = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "docs", "physics.md")
"""The physics documentation of a source checkout (not part of an installed wheel)."""

FIGURE_CAPTIONS = {
    "contact_force": "Contact force vs front-axle position per speed",
    "deflection": "Deflection under the wheels vs front-axle position",
    "vbi": "Midspan deflection with and without interaction",
    "classes": "Deflection under the front wheel per road class",
    "im_speed": "IM vs speed with the design codes' values",
    "im_distribution": "IM distribution per road class",
}


def versions() -> dict:
    out = {"python": platform.python_version()}
    for p in PACKAGES:
        try:
            out[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            out[p] = "not installed"
    try:
        here = os.path.dirname(os.path.abspath(__file__))
        commit = subprocess.run(["git", "-C", here, "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True, timeout=5).stdout.strip()
        if commit:
            out["git commit"] = commit
    except (OSError, subprocess.SubprocessError):
        pass
    return out


def _table(t) -> str:
    return "" if t is None else t.report_block()


def scenario_title(base) -> str:
    """A title described from the scenario: span, first frequency, vehicle."""
    b = base.bridge
    total, _ = vehicle_mass(base)
    vehicle = (f"{vehicle_label(base.vehicle)} of {total / 1e3:.1f} t")
    return f"{bridge_points.bridge_title(b)}, {vehicle}"


def vehicle_rows(vehicle) -> list:
    """(key, value, unit) rows of the vehicle's parameters; a planar vehicle's per
    body (``body1 mass``) and per axle, numbered front to rear (``axle3 position``)."""
    from ..core.params import PlanarVehicle
    if not isinstance(vehicle, PlanarVehicle):
        return _field_rows(vehicle)
    rows = [(k, f"{getattr(vehicle, k):g}", UNITS.get(k, ""))
            for k in ("pin_tractor", "pin_trailer") if getattr(vehicle, k) is not None]
    n = 0
    for b, body in enumerate(vehicle.bodies, 1):
        rows += [(f"body{b} {k}", text, unit)
                 for k, text, unit in _field_rows(body, skip=("axles",))]
        for axle in body.axles:
            n += 1
            rows += [(f"axle{n} {k}", text, unit) for k, text, unit in _field_rows(axle)]
    return rows


def physics_link() -> str:
    if os.path.exists(PHYSICS_DOC):
        return f"[docs/physics.md]({PHYSICS_DOC})"
    return "`docs/physics.md` of the vbi-cosim source"


def _field_rows(obj, skip=()) -> list:
    from dataclasses import fields
    rows = []
    for f in fields(obj):
        if f.name in skip:
            continue
        v = getattr(obj, f.name)
        key = "class" if f.name == "road_class" else f.name
        text = ("-" if v is None else str(v).lower() if isinstance(v, bool)
                else f"{v:g}" if isinstance(v, float) else str(v))
        rows.append((key, text, UNITS.get(key, "")))
    return rows


def parameters_table(base) -> str:
    """Every parameter of the scenario, with its unit."""
    out = ["| group | parameter | value | unit |", "|---|---|--:|---|"]
    groups = (("bridge", bridge_points.parameter_rows(base.bridge)),
              (f"vehicle ({vehicle_label(base.vehicle)})", vehicle_rows(base.vehicle)),
              ("road", _field_rows(base.road, skip=("road_class", "seed"))),
              ("run", _field_rows(base.run, skip=("speed", "method", "vbi"))))
    for group, rows in groups:
        out += [f"| {group} | {k} | {v} | {u} |" for k, v, u in rows]
    return "\n".join(out) + "\n"


def scenario_facts(base, res: analysis.Results) -> str:
    """Frequencies, masses and static axle loads of the scenario."""
    total, unsprung = vehicle_mass(base)
    first = next((r for r in res.by_key.values() if r["variant"] == "default"), None)
    if first is None:
        return ""
    f = first["frequencies_hz"]
    loads = ", ".join(f"{w} {1e-3 * x:.2f} kN" for w, x in
                      zip(first["wheels"], first["static_axle_loads_n"]))
    b = base.bridge
    return (f"Bridge: {bridge_points.bridge_facts(b)}; "
            f"frequencies ({len(f)} modes): "
            + ", ".join(f"{x:.2f}" for x in f[:6]) + (" ..." if len(f) > 6 else "")
            + (f" Hz (analytic f1 = {b.first_frequency_hz:.3f} Hz). Vehicle "
               if b.is_simple else " Hz. Vehicle ")
            + f"({vehicle_label(base.vehicle)}): {total / 1e3:.2f} t"
            + (f", of which unsprung {unsprung / 1e3:.2f} t" if unsprung > 0 else "")
            + f"; static axle loads W_i: {loads}; frequencies on a rigid road (undamped): "
            + ", ".join(f"{x:.2f}" for x in vehicle_frequencies_hz(base)) + " Hz. "
            "Every parameter is listed under Parameters below."
            + vehicle_source(base.vehicle) + "\n")


def vehicle_source(vehicle) -> str:
    """A sentence naming the vehicle preset's source ('' for other vehicles)."""
    from ..core.presets import VEHICLE_PRESETS
    name = preset_name(vehicle)
    if name is None:
        return ""
    p = VEHICLE_PRESETS[name]
    return (f" The vehicle is the preset `{name}`, {p.description}; source: "
            f"{p.citation.rstrip('.')}.")


def contact_section(res: analysis.Results, tables: dict) -> list:
    """Which tyre contact each variant used and which runs had a wheel lift off."""
    t = tables.get("lift_off")
    if t is None or not t.rows:
        return []
    out = ["## Tyre contact and lift-off", ""]
    for variant in res.variants():
        contacts = sorted({row[4] for row in t.rows if row[0] == variant})
        for contact in contacts:
            out.append(f"- {variant} variant: **{contact}** tyre contact. " + (
                "A tyre only pushes: a wheel whose contact force reaches zero leaves the "
                "deck and flies until it touches down again; the IM of a run with lift-off "
                "is computed with the lift-off modelled (the flight and the landing "
                "included)." if contact == "unilateral" else
                "The tyre spring stays attached (a linear tyre): where its force "
                "would go negative it pulls the deck up, which a real tyre cannot; such "
                "runs count as lift-off below."))
    out.append("")
    lifted = [row for row in t.rows if row[5]]
    if lifted:
        out.append("Runs with lift-off: " + "; ".join(
            f"{row[0]} {row[1]} class {row[2]} at {row[3]:g} km/h ({row[4]}): {row[5]} of "
            f"{row[6]} realisations" for row in lifted) + ".\n")
    else:
        out.append("No wheel lifted off in any run.\n")
    out.append(_table(t))
    return out


def _negative_im_count(res: analysis.Results) -> tuple[int, int]:
    runs = [rec for r in res.by_key.values() for rec in (r.get("records") or [])]
    return sum(any(v < 0 for v in rec["im"].values()) for rec in runs), len(runs)


def definitions(base, settings, res: analysis.Results) -> str:
    negative, runs = _negative_im_count(res)
    speeds = [speed_parameter(base, v * KMH) for v in settings.speeds_kmh]
    text = [
        "Definitions. IM = max dynamic deflection / max static deflection - 1 of the "
        "same response (midspan, under each wheel), the static maximum from the "
        "quasi-static crossing of the static reference loads on the same modal basis. "
        "Contact-force increase = max F_i / W_i - 1 with the full static axle loads W_i. "
        "Statistics over the realisations: mean, std (ddof 1), 5th/50th/95th "
        f"percentiles; the **characteristic value (char) is {CHARACTERISTIC}**. "
        "Roughness classes are ISO 8608: a letter is the class's geometric mean, "
        "\"X-Y\" the boundary between two classes. The speed parameter alpha = "
        f"v / (2 f1 L) is {min(speeds):.3f} .. {max(speeds):.3f} here. The model, its "
        f"equations, the sign convention and the roughness model: {physics_link()}.",
        "",
        "A negative IM means that the dynamic maximum stayed below the static one: the "
        "deck's inertia and damping, or the vehicle's bounce unloading the wheels, can "
        "keep the deflection at the instant of the static maximum slightly below it. It "
        "is a result, not an error"
        + (f" ({negative} of the {runs} runs here have a negative IM for at least one "
           "response)." if negative else " (none of the runs here has one)."),
        "",
        "Start-up. Every crossing starts at rest in static equilibrium on the road at "
        f"x = -approach (front axle {base.road.approach:g} m before the left support, "
        "K(0) z0 = Q(0): the vehicle settled on the road under its wheels, the deck "
        "unloaded and at rest), so no start-up transient enters the IM; the speed is "
        "constant from t = 0."]
    return "\n".join(text) + "\n"


def summary(res: analysis.Results, settings) -> str:
    """The headline: the governing value of each effect over all output points
    (``bridge_points.governing_values``) on the speed series, where and at which
    speed it occurs and its IM, and the largest characteristic IM among them; for
    a bridge without load effects the largest characteristic IM at midspan or
    under a wheel."""
    top = bridge_points.governing_over_speeds(
        bridge_points.speed_series_governing(res, settings))
    if top:
        parts = []
        for g, (v, e) in top.items():
            dyn = bridge_points.value_text(e, e["dynamic"]["char"])
            parts.append(f"{g} {dyn} at {bridge_points.where(e)}, {v:g} km/h "
                         f"(IM {100 * e['im']['char']:.1f} %, mean {100 * e['im']['mean']:.1f} %)")
        gv, ge = max(((v, e["largest_im"]) for v, e in top.values()),
                     key=lambda x: x[1]["im"]["char"])
        n = next(iter(top.values()))[1]["im"]["n"]
        return (f"Governing values of the speed series (class {settings.speed_class}, "
                f"characteristic = mean + 1.645 std over {n} realisations, over every "
                "output point): " + "; ".join(parts) + ". Largest characteristic IM: "
                f"{100 * ge['im']['char']:.1f} % ({ge['group']} at {ge['point']}, "
                f"{gv:g} km/h).\n")
    best = None
    for v in settings.speeds_kmh:
        for resp in ["midspan"] + res.wheels():
            d = res.stat("default", "rough", settings.speed_class, v, f"im_{resp}")
            if d and (best is None or d["char"] > best[0]["char"]):
                best = (d, resp, v)
    if best is None:
        return ""
    d, resp, v = best
    where = "at midspan" if resp == "midspan" else f"under the {resp} wheel"
    return (f"Largest characteristic IM of the speed series (class {settings.speed_class}): "
            f"{100 * d['char']:.1f} % {where} at {v:g} km/h (mean {100 * d['mean']:.1f} %, "
            f"std {100 * d['std']:.1f} %, {d['n']} realisations).\n")


def codes_text(res: analysis.Results, base, settings) -> str:
    """Our characteristic IM of each effect's governing value, and the largest over
    its points, against each code's allowance for that effect at that point; for a
    bridge without load effects the midspan IM against the reference values."""
    series = bridge_points.speed_series_governing(res, settings)
    if series:
        return governing_codes_text(series, base, settings)
    chars = [(v, res.stat("default", "rough", settings.speed_class, v, "im_midspan"))
             for v in settings.speeds_kmh]
    chars = [(v, d["char"]) for v, d in chars if d]
    if not chars:
        return ""
    v_max, c_max = max(chars, key=lambda x: x[1])
    values = codes.reference_code_values(base)
    below = [n for n, x in values.items() if x < c_max]
    return (f"Our characteristic midspan IM on class {settings.speed_class} is "
            f"{100 * min(c for _, c in chars):.1f} .. {100 * c_max:.1f} % over "
            f"{', '.join(f'{v:g}' for v, _ in chars)} km/h (largest at {v_max:g} km/h); "
            + (f"it exceeds the allowance of {', '.join(below)}." if below else
               "it stays below every allowance listed.") + "\n")


def governing_codes_text(series: list, base, settings) -> str:
    """Per effect: the characteristic IM of its governing value over the speeds
    (range, where), and the allowances exceeded by the largest characteristic IM of
    the effect at any point (each code's value for that point's effect)."""
    from ..core.load_effects import output_points
    values = codes.effect_code_values(base.bridge, output_points(base.bridge),
                                      codes.axle_count(base.vehicle))
    speeds = ", ".join(f"{v:g}" for v, _ in series)
    parts = []
    for g in bridge_points.GROUPS:
        entries = [(v, groups[g]) for v, groups in series if g in groups]
        if not entries:
            continue
        chars = [100 * e["im"]["char"] for _, e in entries]
        points = sorted({e["point"] for _, e in entries})
        v_top, top = max(((v, e["largest_im"]) for v, e in entries),
                         key=lambda x: x[1]["im"]["char"])
        code = values.get(top["key"], {})
        below = [n for n, x in code.items() if n in codes.RULES and x < top["im"]["char"]]
        parts.append(
            f"{g}: {min(chars):.1f} .. {max(chars):.1f} % at {', '.join(points)}; its "
            f"largest, {100 * top['im']['char']:.1f} % at {top['point']} ({v_top:g} km/h), "
            + (f"exceeds the allowance of {', '.join(below)} for that effect" if below
               else "stays below every allowance for that effect"))
    return (f"Our characteristic IM on class {settings.speed_class} over {speeds} km/h, "
            "of the governing value of each effect (the per-point allowances: table "
            "im_governing and im_points): " + "; ".join(parts) + ".\n")


def cosim_section(res: analysis.Results, tables: dict) -> list:
    out = ["## Co-simulation cross-check", ""]
    cos = res.cases(kind="cosim")
    if not cos:
        return out + ["Not run (`cosim = false` in the study settings or `--no-cosim`).\n"]
    c = cos[0]
    if c["status"] == "unavailable":
        out.append(f"The co-simulation solver is not available: {c['message']}. "
                   "The monolithic numbers of the same realisation are in the table; "
                   "install the co-simulation solver (entry point `vbi_cosim.solvers`, "
                   "name `cosim`) and rerun with `--resume` to add it.\n")
    else:
        opts, info = c.get("options", {}), c.get("cosim_info", {})
        out.append(f"The same realisation (same seed) by FMI co-simulation, coupling "
                   f"{opts.get('coupling')}, communication step {opts.get('step'):g} s, "
                   "against the monolithic Newmark run: a non-iterative coupling "
                   "lags the exchanged inputs by one step, so the difference is the "
                   f"coupling error at that step. Status: {c['status']}"
                   f"{': ' + c['message'] if c['message'] else ''}.\n")
        facts = [("extrapolation of the inputs", info.get("extrapolation")),
                 ("macro steps", info.get("steps_taken")),
                 ("slaves", info.get("slaves")),
                 ("roughness evaluated by", info.get("roughness_from")),
                 ("wall time", None if info.get("wall_time_s") is None
                  else f"{info['wall_time_s']:.2f} s"),
                 ("wall time per macro step", None if info.get("seconds_per_step") is None
                  else f"{1e6 * info['seconds_per_step']:.0f} us")]
        out += [f"- {k}: {v}" for k, v in facts if v is not None] + [""]
    out.append(_table(tables["cosim_check"]))
    return out


def traffic_count(tables: dict) -> str:
    """' and N traffic cases (M crossings)' of the ``traffic`` table, '' without."""
    t = tables.get("traffic")
    if t is None or not t.rows:
        return ""
    runs = sum(t.column("realisations"))
    return f", and {len(t.rows)} traffic cases ({runs} crossings, section *Traffic* below)"


LONG_TABLE_ROWS = 40
"""A table longer than this stays in its CSV; the report gives a short summary."""


def long_table(t) -> str:
    """The table's report block, or for a table of more than ``LONG_TABLE_ROWS`` rows
    its title, row count and CSV link with the rows of the largest characteristic
    value per response (the whole table in the CSV)."""
    if t is None:
        return ""
    if len(t.rows) <= LONG_TABLE_ROWS or "char [%]" not in t.columns \
            or "response" not in t.columns:
        return t.report_block()
    from .tables import Table
    short = Table(t.name, f"{t.title}: the scenario of the largest characteristic value "
                  f"per response ({len(t.rows)} rows in all in the CSV)", t.columns,
                  digits=t.digits)
    resp, char = t.columns.index("response"), t.columns.index("char [%]")
    top = {}
    for row in t.rows:
        if row[resp] not in top or (row[char] or 0) > (top[row[resp]][char] or 0):
            top[row[resp]] = row
    for row in top.values():
        short.add(*row)
    return short.report_block()


def seeds_text(settings, seeds) -> str:
    """The rule of the road seeds, with the first and the last one as a check."""
    rows = seeds.rows
    ends = (f"realisation 0: {rows[0][1]}" + (f", ..., {rows[-1][0]}: {rows[-1][1]}"
                                             if len(rows) > 1 else "")) if rows else ""
    return (f"Base seed {settings.seed}; realisation i (i = 0 .. {len(rows) - 1}) of every "
            f"rough scenario uses the road seed `numpy.random.SeedSequence([{settings.seed}, "
            "i]).generate_state(1)[0]` (common random numbers across speeds, classes, "
            "variants and traffic; independent of the executor and the worker count): "
            f"{ends}. Every seed: "
            "[seeds.csv](tables/seeds.csv).")


def render(res: analysis.Results, tables: dict, figures: dict, base, settings,
           config_text: str, timing: dict, comparison: str | None = None,
           title: str | None = None, traffic: str = "") -> str:
    """The report; ``comparison``: the paper comparison section (paper scenario only);
    ``traffic``: the traffic section (``traffic.traffic_section``, empty: none);
    ``title``: the scenario's name (default: ``settings.title`` or described from
    the scenario)."""
    n = settings.realisations
    rough = [r for r in res.by_key.values() if r["kind"] == "rough"]
    runs = sum(len(r.get("records", [])) for r in res.by_key.values())
    name = settings.title or title or scenario_title(base)
    out = [f"# Impact-factor study: {name}", ""]
    out.append(
        f"{len(res.by_key)} scenarios ({len(rough)} rough scenarios with {n} roughness "
        f"realisations each, smooth decks, moving constant forces"
        f"{', a co-simulation cross-check' if res.cases(kind='cosim') else ''}), "
        f"{runs} crossings in all"
        f"{traffic_count(tables)}. Wall time {timing['wall_s']:.0f} s "
        f"(execution and figures {timing['execution_s']:.0f} s, summed run time "
        f"{timing['compute_s']:.0f} s, workers: {timing['workers'] or 'all cores'}, "
        f"scheduler: {timing['scheduler'] or 'local processes'}"
        f"{', resumed from the cache' if timing['resumed'] else ''}). Realisations solved "
        f"by: {', '.join(sorted({r.get('solver', '?') for r in rough})) or '-'}.")
    out += ["", summary(res, settings)]
    if comparison:
        out += ["The scenario is the seed paper's: the comparison with it is the section "
                "*Comparison with the paper* below; the rest of the report is ours alone.", ""]
    out += ["## Scenario", "", scenario_facts(base, res), definitions(base, settings, res)]
    out += ["## IM vs speed", "", _table(tables.get("im_governing")),
            _table(tables["im_under_wheels"]), _table(tables["im_midspan"]),
            _table(tables["force_by_speed"])]
    out += ["## Road classes", "", _table(tables["im_by_class"])]
    out += contact_section(res, tables)
    out += ["## With and without interaction", "", _table(tables["with_without_vbi"])]
    if traffic:
        out += [traffic]
    if comparison:
        out += [comparison]
    out += ["## Static reference", "", _table(tables["static_reference"]),
            f"![static envelope](figures/{figures['static']})", ""]
    out += ["## Smooth deck", "", _table(tables["smooth_deck"])]
    out += ["## Design codes", "", _table(tables["design_codes"]),
            codes_text(res, base, settings)]
    out += bridge_points.section(tables)
    out += cosim_section(res, tables)
    out += ["## Statistics per scenario", ""]
    for k in sorted(k for k in tables if k.startswith("im_summary_")):
        out.append(long_table(tables[k]))
    out += ["All responses (also the maxima in mm and kN, and the standard error of each "
            "mean) are in [scenario_statistics.csv](tables/scenario_statistics.csv); every "
            "single run in [realisations.csv](tables/realisations.csv).", ""]
    out += ["## Figures", ""]
    for k, cap in FIGURE_CAPTIONS.items():
        out += [f"### {cap}", "", f"![{cap}](figures/{figures[k]})", ""]
    out += ["The time-series figures show realisation 0 of each scenario. In the IM "
            "distribution, the box spans the quartiles, the whiskers the 5th to 95th "
            "percentile, the diamond is the mean and the dots are the realisations.", ""]
    out += ["## Parameters", "", parameters_table(base)]
    out += ["## Seeds", "", seeds_text(settings, tables["seeds"]), ""]
    out += ["## Configuration", "", "```toml", config_text.rstrip(), "```", ""]
    out += ["## Package versions", ""]
    out += [f"- {k}: {v}" for k, v in versions().items()]
    return "\n".join(out) + "\n"
