"""The hypotheses' results: tables against the paper's, and the conclusions drawn
from the numbers of the run (every number in the text is computed here)."""
from __future__ import annotations

import math
import os

import numpy as np

from ... import io
from ...core.params import Scenario
from ...core.vehicle import half_car_matrices
from .. import paper
from ..scenario_facts import natural_frequencies_hz
from ..tables import Table
from .models import HYPOTHESES, printed_half_car_matrices
from .solver import run_hypotheses


PAPER_ROWS = {"im_front": paper.TABLE3_FRONT_DEFLECTION,
              "im_rear": paper.TABLE6_REAR_DEFLECTION,
              "force_front": paper.TABLE2_FRONT_FORCE,
              "force_rear": paper.TABLE5_REAR_FORCE}
QUANTITIES = (("im_front", "IM front wheel", "Table 3"),
              ("im_rear", "IM rear wheel", "Table 6"),
              ("force_front", "front force increase", "Table 2"),
              ("force_rear", "rear force increase", "Table 5"))




def _mean_pct(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(100.0 * np.mean(x)) if np.all(np.isfinite(x)) else math.nan


def summary_rows(results: dict, hypotheses=HYPOTHESES, speeds=paper.SPEEDS_KMH) -> list[dict]:
    """One row per (variant, quantity): mean [%] per speed, change vs ``correct``
    [pp] averaged over the speeds, and the rise 40 -> 100 km/h [pp]."""
    rows = []
    ref = results.get("correct")
    for v in hypotheses:
        r = results[v.name]
        for q, title, _ in QUANTITIES:
            means = [_mean_pct(r[s][q]) for s in speeds]
            delta = (float(np.mean([m - _mean_pct(ref[s][q]) for m, s in zip(means, speeds)]))
                     if ref is not None else math.nan)
            gap = float(np.mean([PAPER_ROWS[q][int(s)][1] - m for m, s in zip(means, speeds)]))
            rows.append(dict(variant=v.name, hypothesis=v.hypothesis, label=v.label,
                             quantity=q, means=means, delta_pp=delta, gap_pp=gap,
                             rise_pp=means[-1] - means[0],
                             lift_off=sum(r[s]["lift_off"] for s in speeds)))
    return rows


def paper_row(q: str, speeds=paper.SPEEDS_KMH) -> list[float]:
    return [PAPER_ROWS[q][int(s)][1] for s in speeds]


def _f(x, digits=1):
    return "n/a" if not math.isfinite(x) else f"{x:.{digits}f}"


def markdown(results: dict, realisations: int, hypotheses=HYPOTHESES,
             speeds=paper.SPEEDS_KMH) -> str:
    """The hypotheses section: one table per quantity, hypotheses as rows."""
    rows = summary_rows(results, hypotheses, speeds)
    sp = " | ".join(f"{s:g} km/h" for s in speeds)
    out = []
    for q, title, table in QUANTITIES:
        out.append(f"**{title} [%], class {paper.SPEED_SERIES_CLASS}, mean over {realisations} "
                   f"realisations (paper: {table})**\n")
        out.append(f"| variant | hyp. | what changes | {sp} | vs correct [pp] | "
                   "paper - ours [pp] | rise 40-100 [pp] | runs with lift-off |")
        out.append("|---|---|---|" + "--:|" * (len(speeds) + 4))
        p = paper_row(q, speeds)
        out.append("| **paper** | | as printed | " + " | ".join(_f(x) for x in p)
                   + f" | | | {p[-1] - p[0]:.1f} | |")
        for r in rows:
            if r["quantity"] != q:
                continue
            out.append(f"| {r['variant']} | {r['hypothesis']} | {r['label']} | "
                       + " | ".join(_f(x) for x in r["means"])
                       + f" | {_f(r['delta_pp'])} | {_f(r['gap_pp'])} | {_f(r['rise_pp'])} "
                       f"| {r['lift_off']} |")
        out.append("")
    return "\n".join(out)


def hypotheses_table(results: dict, hypotheses=HYPOTHESES, speeds=paper.SPEEDS_KMH) -> Table:
    """Mean and std [%] of each quantity per hypothesis and speed, beside the paper's."""
    t = Table("hypotheses", "Hypotheses for the gap to the paper",
              ["variant", "hypothesis", "quantity", "speed_kmh", "mean_pct", "std_pct",
               "paper_pct", "lift_off_runs"])
    for v in hypotheses:
        r = results[v.name]
        for q, _, _ in QUANTITIES:
            for s in speeds:
                x = 100.0 * np.asarray(r[s][q])
                t.add(v.name, v.hypothesis, q, s, float(np.mean(x)),
                      float(np.std(x, ddof=1)) if x.size > 1 else 0.0,
                      PAPER_ROWS[q][int(s)][1], r[s]["lift_off"])
    return t


def _avg(results, name, q, speeds=paper.SPEEDS_KMH):
    return float(np.mean([_mean_pct(results[name][s][q]) for s in speeds]))


def conclusions(results: dict, base: Scenario, speeds=paper.SPEEDS_KMH) -> str:
    """What the numbers say, hypothesis by hypothesis (computed from ``results``)."""
    car = base.vehicle
    body = lambda mck: "/".join(f"{f:.2f}" for f in natural_frequencies_hz(mck[0], mck[2])[:2])  # noqa: E731,E501
    have = lambda *n: all(x in results for x in n)  # noqa: E731
    d = lambda n, q="im_front": _avg(results, n, q, speeds) - _avg(results, "correct", q, speeds)  # noqa: E731,E501
    rise = lambda n, q="im_front": (_mean_pct(results[n][speeds[-1]][q])  # noqa: E731
                                    - _mean_pct(results[n][speeds[0]][q]))
    p_rise = paper_row("im_front", speeds)[-1] - paper_row("im_front", speeds)[0]
    gap = float(np.mean(paper_row("im_front", speeds))) - _avg(results, "correct", "im_front",
                                                                speeds)
    out = [f"Changes are mean over the speeds {', '.join(f'{s:g}' for s in speeds)} km/h "
           f"against the corrected default (front-wheel IM unless stated); the paper is "
           f"{gap:.1f} pp above the default on average and its front-wheel IM rises "
           f"{p_rise:.1f} pp from {speeds[0]:g} to {speeds[-1]:g} km/h (ours "
           f"{rise('correct'):+.1f} pp). Nothing below is tuned to the paper: each variant "
           "is one reading of the printed text, run as printed."]
    if have("eqs-printed", "eq1-printed", "eq4-printed"):
        out.append(
            f"- **1. Eqs. 1-4 as printed** move the IM by {d('eqs-printed'):+.1f} pp "
            f"(eq. 1 alone {d('eq1-printed'):+.1f}, eq. 4 alone {d('eq4-printed'):+.1f}) and "
            f"the front force by {d('eqs-printed', 'force_front'):+.1f} pp: the typos "
            f"change the vehicle's body frequencies ({body(half_car_matrices(car))} Hz -> "
            f"{body(printed_half_car_matrices(car))} Hz) but not "
            "the size of the wheel forces the roughness excites, so they do not explain "
            "the gap. The printed matrices (eqs. 8-9) are the correct ones: that reading "
            "is our default, exactly.")
    if have("inertia"):
        out.append(
            f"- **6. Eq. 26 (inertia coupling) with eq. 28's load** is the same system "
            f"({d('inertia'):+.2f} pp): in that form the bridge rows need no roughness "
            "term, so eq. 28 is consistent with eq. 26"
            + (f"; with the printed eqs. 1-4 it gives {d('inertia-printed'):+.1f} pp"
               if have("inertia-printed") else "") + ".")
    if have("no-bridge-r", "rows-shifted", "rows-shifted-no-bridge-r"):
        out.append(
            f"- **2. Eq. 28 used with the stiffness coupling.** Leaving -phi k_t r out of "
            f"the bridge rows adds {d('no-bridge-r'):+.1f} pp (the deck then feels the tyre "
            f"stretched by the road, about k_t r); the roughness one row up (on theta and "
            f"y_t1) adds {d('rows-shifted'):+.1f} pp to the IM, and the forces of eqs. 20-21 "
            f"jump to {_avg(results, 'rows-shifted', 'force_front'):.0f} % (front) and "
            f"{_avg(results, 'rows-shifted', 'force_rear'):.0f} % (rear) at every speed (the "
            f"axles no longer follow the road under them); both together "
            f"{d('rows-shifted-no-bridge-r'):+.1f} pp. These move the IM toward the paper, "
            f"but it then falls or stays flat with speed (rise {rise('no-bridge-r'):+.1f} / "
            f"{rise('rows-shifted-no-bridge-r'):+.1f} pp) and the forces are flat in speed "
            "and too large, unlike the paper's Tables 2 and 5. Without the bridge-row term "
            "the deck is loaded by a force that is not the one eqs. 20-21 report.")
    if have("rest-at-entrance", "unloaded-at-entrance"):
        out.append(
            f"- **3. Start.** Released at rest at z = 0 on the entrance (no approach): "
            f"{d('rest-at-entrance'):+.1f} pp on the IM, "
            f"{d('rest-at-entrance', 'force_front'):+.1f} pp on the front force (the "
            "tyre starts off by r(0) only). Released with unloaded springs (gravity "
            f"applied at t = 0, the vehicle drops onto the deck): {d('unloaded-at-entrance'):+.1f}"
            f" pp on the IM, {d('unloaded-at-entrance', 'force_front'):+.1f} pp on the front "
            f"force, with wheel lift-off in "
            f"{sum(results['unloaded-at-entrance'][s]['lift_off'] for s in speeds)} runs; the "
            "front force then reaches the paper's order (Table 2; the rear, "
            f"{_avg(results, 'unloaded-at-entrance', 'force_rear'):.0f} %, overshoots Table 5), "
            "the IM rises only where the body's bounce peaks with the vehicle near midspan, "
            "so it does not rise steadily with speed.")
    names = [n for n in ("dt-dL/v-10", "dt-dL/v-20", "dt-dL/v-40") if n in results]
    if names:
        out.append(
            "- **4. dt = dL/v** (maxima sampled once per element, static reference on a "
            "1 ms grid): " + ", ".join(f"{n.split('-')[-1]} elements {d(n):+.1f} pp"
                                      for n in names) +
            ": a coarse step lowers the IM (it misses the peak and filters the roughness), "
            "it cannot raise it toward the paper.")
    if have("band-L100-B0.01"):
        out.append(
            f"- **5. Eq. 30 with B = 0.01 m, L = 100 m** ({d('band-L100-B0.01'):+.1f} pp on "
            f"the IM, {d('band-L100-B0.01', 'force_front'):+.1f} pp on the front force): the "
            f"wavelengths below {1 / base.road.wavenumber_max:.2g} m add axle-hop force that "
            f"the {base.bridge.first_frequency_hz:.1f} Hz deck filters out. "
            "The sum from i = 0 is not computable (n0 / (0 dn) is infinite); any finite "
            "constant term shifts the whole road and is absorbed by the equilibrium start.")
    if have("over-6.1mm", "paper-compatible"):
        out.append(
            f"- **Reference choices.** Dividing by the paper's "
            f"{1e3 * paper.PAPER_STATIC_DEFLECTION:g} mm: {d('over-6.1mm'):+.1f} pp; the "
            f"paper-compatible variant: {d('paper-compatible'):+.1f} pp (the static "
            "reference without the axle masses, explained in the comparison above)"
            + (f"; with the printed equations on top {d('paper+printed'):+.1f} pp"
               if have("paper+printed") else "")
            + (f"; with the unloaded start {d('paper+unloaded'):+.1f} pp"
               if have("paper+unloaded") else "")
            + (f"; with everything that moved the numbers up (unloaded start, eq. 28 "
               f"literally) {d('paper+all-movers'):+.1f} pp, rise "
               f"{rise('paper+all-movers'):+.1f} pp" if have("paper+all-movers") else "")
            + ".")
    out.append(
        "- **Conclusion.** Only readings that make the model inconsistent (the deck "
        "loaded by a tyre force without the road under it, the road input on the wrong "
        "rows, a vehicle dropped onto the deck) raise the IM by several pp; none "
        "reproduces the paper's steady doubling with speed, and the printed vehicle "
        "equations, the time step, the band and the inertia form do not move it. The "
        "remaining gap is not explained by any single printed error we can test; one "
        "unfavourable draw per row, or an error not visible in the text, remain possible.")
    return "\n".join(out) + "\n"


def section(results: dict, base: Scenario, realisations: int, seed: int,
            speeds=paper.SPEEDS_KMH) -> str:
    """The markdown section (tables and conclusions)."""
    return ("## Hypotheses for the remaining gap\n\n"
            f"Each hypothesis is a named variant of the model (vbi_cosim.study.hypotheses), "
            f"run on the same {realisations} roughness realisations (base seed {seed}, the "
            f"study's first {realisations}: common random numbers), class "
            f"{paper.SPEED_SERIES_CLASS}. IM against the static maximum of the same response "
            "of the variant's own static reference (1 ms grid), unless stated; forces: "
            "max F_i / W_i - 1 with F from eqs. 20-21. These are comparisons with the "
            "paper's tables, not a fit.\n\n"
            + conclusions(results, base, speeds) + "\n"
            + markdown(results, realisations, speeds=speeds))


def write(out: str, base: Scenario, realisations: int = 30, seed: int = 2021,
          progress: bool = False) -> str:
    """Run every hypothesis and write OUT/hypotheses.md and OUT/tables/hypotheses.csv
    (atomically); returns the section's markdown."""
    results = run_hypotheses(base, realisations, seed, progress=progress)
    text = section(results, base, realisations, seed)
    io.write_text(os.path.join(out, "hypotheses.md"), text)
    hypotheses_table(results).write_csv(os.path.join(out, "tables", "hypotheses.csv"))
    return text
