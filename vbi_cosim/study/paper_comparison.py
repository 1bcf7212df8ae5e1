"""The comparison with the paper: written only when the scenario that ran is the
paper's (``paper.is_paper_scenario``). Its tables put the paper's Tables 2-8 beside
ours and the paper-compatible variant's; its text explains the differences with the
numbers of this run. Differences are ours - paper in percentage points (pp).
"""
from __future__ import annotations

from ..core.params import KMH
from . import paper
from .analysis import Results, difference, percent
from .scenario_facts import speed_parameter, vehicle_frequencies_hz, vehicle_mass
from .tables import Table


def _fmt(d, field="mean", digits=1) -> str:
    return "-" if d is None else f"{100 * d[field]:.{digits}f} %"


def _pm(d) -> str:
    return "-" if d is None else f"{100 * d['mean']:.1f} ± {100 * d['std']:.1f} %"


def _axle_loads_kn(res: Results) -> tuple[float, float]:
    r = next(iter(res.by_key.values()))
    loads = r["static_axle_loads_n"]
    return loads[0] / 1e3, loads[-1] / 1e3


def paper_im_table(res: Results, settings) -> Table:
    """IM under the wheels vs speed: the paper's Tables 3 and 6 beside ours (default
    and paper-compatible variant)."""
    cls = settings.speed_class
    t = Table("paper_im_by_speed", f"IM under the wheels vs speed, class {cls}: the paper "
              "and ours", ["speed [km/h]", "paper front (T3) [%]", "ours front mean [%]",
                           "paper-compatible front mean [%]", "paper rear (T6) [%]",
                           "ours rear mean [%]", "paper-compatible rear mean [%]"])
    for v in settings.speeds_kmh:
        t.add(v, paper.TABLE3_FRONT_DEFLECTION.get(int(v), (None, None))[1],
              percent(res.stat("default", "rough", cls, v, "im_front")),
              percent(res.stat("paper", "rough", cls, v, "im_front")),
              paper.TABLE6_REAR_DEFLECTION.get(int(v), (None, None))[1],
              percent(res.stat("default", "rough", cls, v, "im_rear")),
              percent(res.stat("paper", "rough", cls, v, "im_rear")))
    return t


def paper_design_table() -> Table:
    """The design value the paper quotes."""
    t = Table("paper_design_im", "The paper's design impact factor", ["source", "IM [%]"])
    t.add("the paper's eq. 31 (AASHTO 2005)", 100 * paper.PAPER_AASHTO_2005)
    return t


def comparison_tables(res: Results, settings) -> dict:
    """Every table of the comparison, by name."""
    tables = [paper_im_table(res, settings)] + paper_tables(res, settings) + [
        paper_design_table()]
    return {t.name: t for t in tables}


def figure_overlays(settings) -> dict:
    """The paper's values drawn into the study's figures: per figure, a list of
    (label, marker, points)."""
    speed = [(v, paper.TABLE3_FRONT_DEFLECTION[int(v)][1]) for v in settings.speeds_kmh
             if int(v) in paper.TABLE3_FRONT_DEFLECTION]
    rear = [(v, paper.TABLE6_REAR_DEFLECTION[int(v)][1]) for v in settings.speeds_kmh
            if int(v) in paper.TABLE6_REAR_DEFLECTION]
    classes = [(c, paper.TABLE8_CLASS_DEFLECTION[c][1]) for c in settings.classes
               if c in paper.TABLE8_CLASS_DEFLECTION]
    return {"im_speed": [("paper Table 3 (front)", "^", speed),
                         ("paper Table 6 (rear)", "v", rear)],
            "im_distribution_front": [("paper Table 8", "^", classes)],
            "static": [(f"paper {1e3 * paper.PAPER_STATIC_DEFLECTION:g} mm", ":",
                        paper.PAPER_STATIC_DEFLECTION)]}


def _compare(name, title, rows, unit, scale, note=""):
    """A paper-comparison table; rows = [(label, paper (max, %), default stat of the
    maximum, default stat of %, paper-compatible stat of %)]."""
    t = Table(name, title,
              ["case", f"paper max [{unit}]", "paper [%]", f"ours max mean [{unit}]",
               "ours mean [%]", "ours std [%]", "ours char [%]", "ours - paper [pp]",
               "paper-compatible mean [%]", "paper-compatible - paper [pp]"],
              digits={f"paper max [{unit}]": 2 if unit == "mm" else 1,
                      f"ours max mean [{unit}]": 2 if unit == "mm" else 1}, note=note)
    for label, (pmax, ppct), dmax, dpct, ppct_stat in rows:
        ours, compat = percent(dpct), percent(ppct_stat)
        t.add(label, None if pmax is None else pmax * scale, ppct,
              None if dmax is None else dmax["mean"] * scale, ours, percent(dpct, "std"),
              percent(dpct, "char"), difference(ours, ppct), compat, difference(compat, ppct))
    return t


def paper_tables(res: Results, settings) -> list[Table]:
    """The paper's Tables 2-8 next to ours and the paper-compatible variant."""
    cls, v80 = settings.speed_class, settings.class_speed_kmh
    out = []
    w_front, w_rear = _axle_loads_kn(res)

    def speed_rows(table, resp, maxkey):
        rows = []
        for v in settings.speeds_kmh:
            if int(v) not in table:
                continue
            rows.append((f"{v:g} km/h", table[int(v)],
                         res.stat("default", "rough", cls, v, maxkey),
                         res.stat("default", "rough", cls, v, resp),
                         res.stat("paper", "rough", cls, v, resp)))
        return rows

    out.append(_compare("paper_table2", f"Table 2: front-wheel contact force, class {cls}",
                        speed_rows(paper.TABLE2_FRONT_FORCE, "force_front", "force_front_n"),
                        "kN", 1e-3,
                        note=f"Increase = max F1 / W1 - 1 with W1 = {w_front:.2f} kN (paper "
                             f"{paper.PAPER_STATIC_FORCE['front'] / 1e3:.1f} kN)."))
    out.append(_compare("paper_table3", f"Table 3: IM under the front wheel, class {cls}",
                        speed_rows(paper.TABLE3_FRONT_DEFLECTION, "im_front",
                                   "deflection_front_m"), "mm", 1e3,
                        note="Ours: max dynamic / max static deflection under the front "
                             "wheel - 1 (static of the same response); the paper divides "
                             f"by {1e3 * paper.PAPER_STATIC_DEFLECTION:g} mm."))
    rows = [("without VBI", paper.TABLE4_VBI["without VBI"],
             res.stat("default", "moving-loads", "none", v80, "deflection_midspan_m"),
             res.stat("default", "moving-loads", "none", v80, "im_midspan"),
             res.stat("paper", "moving-loads", "none", v80, "im_midspan")),
            (f"with VBI, class {cls}", paper.TABLE4_VBI["with VBI"],
             res.stat("default", "rough", cls, v80, "deflection_midspan_m"),
             res.stat("default", "rough", cls, v80, "im_midspan"),
             res.stat("paper", "rough", cls, v80, "im_midspan")),
            ("with VBI, smooth deck", (None, None),
             res.stat("default", "smooth", "none", v80, "deflection_midspan_m"),
             res.stat("default", "smooth", "none", v80, "im_midspan"),
             res.stat("paper", "smooth", "none", v80, "im_midspan"))]
    out.append(_compare("paper_table4", f"Table 4: with and without VBI, {v80:g} km/h "
                        "(midspan deflection)", rows, "mm", 1e3,
                        note="Without VBI = constant axle forces W_i moving over the deck."))
    out.append(_compare("paper_table5", f"Table 5: rear-wheel contact force, class {cls}",
                        speed_rows(paper.TABLE5_REAR_FORCE, "force_rear", "force_rear_n"),
                        "kN", 1e-3, note=f"W2 = {w_rear:.2f} kN (paper "
                        f"{paper.PAPER_STATIC_FORCE['rear'] / 1e3:g} kN)."))
    out.append(_compare("paper_table6", f"Table 6: IM under the rear wheel, class {cls}",
                        speed_rows(paper.TABLE6_REAR_DEFLECTION, "im_rear",
                                   "deflection_rear_m"), "mm", 1e3))

    def class_rows(table, resp, maxkey):
        return [(f"class {c}", table[c], res.stat("default", "rough", c, v80, maxkey),
                 res.stat("default", "rough", c, v80, resp),
                 res.stat("paper", "rough", c, v80, resp))
                for c in settings.classes if c in table]

    out.append(_compare("paper_table7", f"Table 7: front-wheel contact force per road "
                        f"class, {v80:g} km/h",
                        class_rows(paper.TABLE7_CLASS_FORCE, "force_front", "force_front_n"),
                        "kN", 1e-3))
    out.append(_compare("paper_table8", f"Table 8: IM under the front wheel per road "
                        f"class, {v80:g} km/h",
                        class_rows(paper.TABLE8_CLASS_DEFLECTION, "im_front",
                                   "deflection_front_m"), "mm", 1e3))
    return out


def explanation(res: Results, base, settings, hypotheses: bool = False) -> str:
    """Why our numbers differ from the paper's, with the numbers of this run."""
    cls, v80 = settings.speed_class, settings.class_speed_kmh
    st = lambda *a: res.stat(*a)  # noqa: E731
    d_front = st("default", "rough", cls, v80, "im_front")
    d_mid = st("default", "rough", cls, v80, "im_midspan")
    s_mid = st("default", "smooth", "none", v80, "im_midspan")
    ml_mid = st("default", "moving-loads", "none", v80, "im_midspan")
    p_front = st("paper", "rough", cls, v80, "im_front")
    p_smooth = st("paper", "smooth", "none", v80, "im_front")
    f_front = st("default", "rough", cls, v80, "force_front")
    f_smooth = st("default", "smooth", "none", v80, "force_front")
    static_d = res.get("default", "rough", cls, v80)
    static_p = res.get("paper", "rough", cls, v80)
    lines = []
    total_t, unsprung_t = (m / 1e3 for m in vehicle_mass(base))
    p61 = f"{1e3 * paper.PAPER_STATIC_DEFLECTION:g} mm"
    if static_d:
        s = static_d["static_deflection_max_m"]
        lines.append(
            f"- **Static reference.** With the full axle loads W_i = "
            f"{static_d['static_axle_loads_n'][0] / 1e3:.2f} / "
            f"{static_d['static_axle_loads_n'][-1] / 1e3:.2f} kN and "
            f"{len(static_d['frequencies_hz'])} modes the largest static deflection is "
            f"{1e3 * s['midspan']:.2f} mm at midspan ({1e3 * s.get('front', 0):.2f} / "
            f"{1e3 * s.get('rear', 0):.2f} mm under the front / rear wheel)"
            + (f"; without the axle masses and with {len(static_p['frequencies_hz'])} modes "
               f"(the paper-compatible variant) it is "
               f"{1e3 * static_p['static_deflection_max_m']['midspan']:.2f} mm, the paper's "
               f"{p61}" if static_p else "") +
            ". Dividing a dynamic maximum that contains the axle masses by a static value "
            "that does not inflates the IM to about (1 + IM) W / W_sprung - 1, i.e. by "
            f"roughly {100 * unsprung_t / (total_t - unsprung_t):.0f} pp and more (the axle "
            f"masses are {unsprung_t:.1f} t of {total_t:.1f} t). Each of our IM uses the static "
            "maximum of the same response (midspan, under the front or rear wheel), the "
            f"paper one {p61} for all.")
    if d_mid and s_mid and ml_mid:
        f1 = base.bridge.first_frequency_hz
        alpha = [speed_parameter(base, v * KMH) for v in settings.speeds_kmh]
        hop = vehicle_frequencies_hz(base)[2:]
        t4 = paper.TABLE4_VBI["without VBI"][1]
        lines.append(
            f"- **Interaction and roughness.** At {v80:g} km/h the constant forces give "
            f"IM = {_fmt(ml_mid)} at midspan (paper {t4:g} % against its {p61}), the "
            f"interacting vehicle on the smooth deck {_fmt(s_mid)} and on class {cls} "
            f"{_pm(d_mid)} (mean ± std over {d_mid['n']} realisations). The speed "
            f"parameter alpha = v / (2 f1 L) is only {min(alpha):.2f} .. {max(alpha):.2f} "
            f"(f1 = {f1:.2f} Hz), so the moving load alone amplifies little; the IM comes "
            f"from the wheel forces the roughness excites, and the deck ({f1:.1f} Hz) "
            f"filters most of the axle-hop part ({hop.min():.1f}-{hop.max():.1f} Hz) of "
            "those forces.")
    if d_front and p_front and static_d and static_p:
        dyn = res.stat("default", "rough", cls, v80, "deflection_front_m")
        s_paper = static_p["static_deflection_max_m"]["front"]
        only_static = dyn["mean"] / s_paper - 1.0
        by_61 = dyn["mean"] / paper.PAPER_STATIC_DEFLECTION - 1.0
        lines.append(
            f"- **The paper-compatible variant** (sprung-only static reference, "
            f"{settings.paper_modes} modes, band dn = 1/L = {1 / settings.paper_profile_length:g}"
            f" cycle/m to n_max = 1/B = {1 / settings.paper_sampling_interval:g} cycle/m) "
            f"gives under the front wheel {_pm(p_front)} against {_pm(d_front)} for the "
            f"corrected default at {v80:g} km/h"
            + (f" (smooth deck: {_fmt(p_smooth)})" if p_smooth else "") +
            f". Which choice moves the number: our default dynamic maximum "
            f"({1e3 * dyn['mean']:.2f} mm) over the paper-compatible static reference "
            f"({1e3 * s_paper:.2f} mm) alone gives {100 * only_static:.1f} %, so the "
            f"static reference accounts for {100 * (only_static - d_front['mean']):.1f} pp "
            f"and the modes and the band together for "
            f"{100 * (p_front['mean'] - only_static):+.1f} pp; over the paper's single "
            f"{p61} it would be {100 * by_61:.1f} %.")
    if d_front:
        lines.append(
            f"- **One draw vs a distribution.** Roughness makes the IM a random variable: "
            f"under the front wheel at {v80:g} km/h the realisations span "
            f"{_fmt(d_front, 'p5')} .. {_fmt(d_front, 'p95')} (5th-95th percentile). "
            "The paper reports one profile per case without its seed, so its values are "
            "one sample of such a distribution; its smooth rise with speed suggests one "
            "profile reused for all speeds (we do the same: common random numbers).")
    if f_front and f_smooth:
        lift = []
        for c in settings.classes:
            r = res.get("default", "rough", c, v80)
            if r and r.get("records"):
                k = sum(bool(x["lift_off"]) for x in r["records"])
                lift.append(f"{c}: {k} of {len(r['records'])}")
        contact = (res.get("default", "rough", cls, v80) or {}).get("contact") or "linear"
        lines.append(
            f"- **Contact forces.** On the smooth deck the front-wheel force rises only "
            f"{_fmt(f_smooth)} (from the deck's own motion); on class {cls} by "
            f"{_pm(f_front)}, the same order as the paper's Table 2 but lower. An "
            "increase above 100 % means the force would swing below zero in the next "
            "half-cycle: the wheel leaves the deck. "
            + ("Our default variant represents it (unilateral tyre contact: the wheel "
               "flies and touches down again, see *Tyre contact and lift-off*); the "
               "paper's linear tyre, like our paper variant's, would pull the deck up "
               "instead. Runs in which a wheel lifted off"
               if contact == "unilateral" else
               "The linear tyre of this run, like the paper's, does not represent it (it "
               "pulls the deck up); runs with a negative contact force")
            + f" at {v80:g} km/h, per class: {'; '.join(lift)} (flag `lift-off` in "
            "realisations.csv)"
            + (f". The paper's D-E value ({paper.TABLE7_CLASS_FORCE['D-E'][1]:g} %) is in "
               "that regime and does not mention it." if "D-E" in settings.classes else "."))
    if d_front and p_front:
        top = max(settings.speeds_kmh)
        pt = res.stat("paper", "rough", cls, top, "im_front")
        ref = paper.TABLE3_FRONT_DEFLECTION.get(int(top))
        if pt and ref:
            lines.append(
                f"- **What remains.** Even the paper-compatible variant stays below the "
                f"paper (front wheel at {top:g} km/h: {_fmt(pt)} against {ref[1]:.1f} %), "
                "and our IM does not double from 40 to 100 km/h as the paper's does: with "
                "the stated inputs the vehicle-induced part of the IM is a few percent. "
                "The candidate causes (the paper's printed equations, its load vector, "
                "the start, the time step, the roughness band) are tested as named "
                "variants on common random numbers by `vbi-cosim study --paper-hypotheses`"
                + (" (section \"Hypotheses for the remaining gap\" below)." if hypotheses
                   else "; not run here."))
    return "\n".join(lines) + "\n"


def section(res: Results, tables: dict, base, settings, hypotheses: str | None = None) -> str:
    """The comparison with the paper, as report sections: the citation, the
    variants, the main comparison, why the numbers differ, the hypotheses (if run)
    and the paper's Tables 2-8 beside ours."""
    static_p = next((r for r in res.cases("paper") if r["kind"] == "rough"), None)
    variant = (" The paper-compatible variant was not run (`paper_variant = false` or "
               "`--no-paper-variant`): its columns show -." if static_p is None else
               " The **paper-compatible** variant makes the paper's choices explicit: "
               "static reference without the axle masses, "
               f"{settings.paper_modes} modes, the roughness band of its eq. 30 as printed "
               f"with L = {settings.paper_profile_length:g} m (dn = 1/L) and "
               f"B = {settings.paper_sampling_interval:g} m (n_max = 1/B), sum from i = 1; "
               "the **default** is the corrected model of the rest of this report.")
    out = ["## Comparison with the paper", "",
           f"This scenario is the one of the paper: {CITATION_MD}. The paper's numbers "
           "below are from its Tables 2-8 as printed; its class \"X-Y\" is the ISO 8608 "
           "boundary (Gd(n0) = 2^(2k-1) 1e-6 m^3, k = 3 for A-B). Differences are ours "
           "- paper in percentage points (pp)." + variant,
           "", tables["paper_im_by_speed"].report_block(),
           "### Why our numbers differ from the paper's", "",
           explanation(res, base, settings, hypotheses=bool(hypotheses))]
    if hypotheses:
        out.append(hypotheses)
    out += ["## The paper's Tables 2-8", ""]
    for k in sorted(k for k in tables if k.startswith("paper_table")):
        out.append(tables[k].report_block())
    out.append(tables["paper_design_im"].report_block())
    out += ["The figures correspond to the paper's: contact force Fig. 5 / 9, deflection "
            "under the wheels Fig. 6 / 10, with and without interaction Fig. 8, road "
            "classes Fig. 11, static envelope Fig. 7b.", ""]
    return "\n".join(out)


CITATION_MD = (f"{paper.AUTHORS}, *{paper.TITLE}*, {paper.YEAR} ({paper.DATES}; "
               f"[journal JCEC]({paper.URL}))")
