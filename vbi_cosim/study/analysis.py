"""The study's tables, built from the case results (``{case key: result}``).

Units at this edge: speeds km/h, deflections mm, forces kN, IM and force
increases in percent. Every table holds only numbers of the scenario that ran; the
comparison with the paper is in ``paper_comparison``.
"""
from __future__ import annotations

from .. import codes
from .statistics import case_statistics, describe, responses
from .tables import Table

RESPONSE_LABELS = {"midspan": "midspan", "front": "under front wheel",
                   "rear": "under rear wheel"}


class Results:
    """Lookup of case results by (variant, kind, class, speed)."""

    def __init__(self, results: dict):
        self.by_key = results
        self._stats = {}

    @staticmethod
    def key(variant, kind, road_class, speed_kmh) -> str:
        return f"{variant}/{kind}/{road_class}/{float(speed_kmh):g}kmh"

    def get(self, variant, kind, road_class, speed_kmh) -> dict | None:
        return self.by_key.get(self.key(variant, kind, road_class, speed_kmh))

    def stats(self, variant, kind, road_class, speed_kmh) -> dict:
        k = self.key(variant, kind, road_class, speed_kmh)
        if k not in self._stats:
            r = self.by_key.get(k)
            self._stats[k] = case_statistics(r) if r and r.get("records") else {}
        return self._stats[k]

    def stat(self, variant, kind, road_class, speed_kmh, response) -> dict | None:
        return self.stats(variant, kind, road_class, speed_kmh).get(response)

    def wheels(self) -> list:
        """The wheel names of the vehicle (``front``, ``rear`` for the half-car)."""
        for r in self.by_key.values():
            return list(r["wheels"])
        return []

    def variants(self) -> list:
        return sorted({r["variant"] for r in self.by_key.values()},
                      key=lambda v: (v != "default", v))

    def cases(self, variant=None, kind=None):
        return [r for r in self.by_key.values()
                if (variant is None or r["variant"] == variant)
                and (kind is None or r["kind"] == kind)]


def percent(d, field="mean"):
    return None if d is None else 100.0 * d[field]


def difference(ours, ref):
    return None if ours is None or ref is None else ours - ref


def response_label(name: str) -> tuple[str, str, float]:
    """(label, unit, scale from SI) of a response of ``statistics.responses``."""
    if name.startswith("im_"):
        return name, "%", 100.0
    if name.startswith("deflection_"):
        return f"deflection_max_{name[len('deflection_'):-2]}", "mm", 1e3
    if name.endswith("_n"):
        return f"force_max_{name[len('force_'):-2]}", "kN", 1e-3
    return f"force_increase_{name[len('force_'):]}", "%", 100.0


def statistics_table(res: Results) -> Table:
    """Every scenario, every response: n, mean, std, sem, percentiles, characteristic."""
    t = Table("scenario_statistics", "Statistics over the roughness realisations, per "
              "scenario and response (IM and force increase in %, maxima in mm and kN: "
              "column unit)",
              ["variant", "scenario", "road class", "speed [km/h]", "response", "unit",
               "n", "mean", "std", "sem", "p5", "p50", "p95", "char"],
              digits={c: 2 for c in ("mean", "std", "sem", "p5", "p50", "p95", "char")})
    for r in res.by_key.values():
        if not r.get("records"):
            continue
        for name, values in responses(r).items():
            label, unit, scale = response_label(name)
            d = describe([scale * v for v in values])
            t.add(r["variant"], r["kind"], r["road_class"], r["speed_kmh"], label, unit,
                  d["n"], d["mean"], d["std"], d["sem"], d["p5"], d["p50"], d["p95"], d["char"])
    return t


def im_summary_table(res: Results, variant: str) -> Table:
    """IM (%) and contact-force increase (%) per scenario: mean ± std, p5/p50/p95, char."""
    t = Table(f"im_summary_{variant}", f"IM and contact-force increase per scenario "
              f"({variant} variant), % over the realisations",
              ["scenario", "road class", "speed [km/h]", "response", "n", "mean [%]",
               "std [%]", "p5 [%]", "p50 [%]", "p95 [%]", "char [%]"],
              digits={"std [%]": 2})
    for r in res.cases(variant):
        if not r.get("records") or r["kind"] == "cosim":
            continue
        st = res.stats(variant, r["kind"], r["road_class"], r["speed_kmh"])
        for name in [k for k in st if k.startswith(("im_", "force_")) and
                     not k.endswith("_n")]:
            d = st[name]
            label = ("IM " + RESPONSE_LABELS.get(name[3:], name[3:])) if name.startswith("im_") \
                else f"force increase {name[6:]} wheel"
            t.add(r["kind"], r["road_class"], r["speed_kmh"], label, d["n"],
                  *(100 * d[k] for k in ("mean", "std", "p5", "p50", "p95", "char")))
    return t


def _series_columns(prefix: str) -> list:
    return [f"{prefix} mean [%]", f"{prefix} std [%]", f"{prefix} char [%]"]


def _series_cells(d) -> list:
    return [percent(d), percent(d, "std"), percent(d, "char")]


def _per_wheel_by_speed(res: Results, settings, name: str, title: str, key: str) -> Table:
    """Mean, std and char (%) of response ``key`` + wheel vs speed on the speed
    series' class, default variant, one column group per wheel."""
    wheels = res.wheels()
    cols = ["speed [km/h]"]
    for w in wheels:
        cols += _series_columns(w)
    t = Table(name, f"{title} vs speed, class {settings.speed_class}", cols)
    for v in settings.speeds_kmh:
        cells = []
        for w in wheels:
            cells += _series_cells(res.stat("default", "rough", settings.speed_class, v,
                                            f"{key}{w}"))
        t.add(v, *cells)
    return t


def im_wheels_table(res: Results, settings) -> Table:
    """IM under each wheel (%) vs speed on the speed series' class, default variant."""
    return _per_wheel_by_speed(res, settings, "im_under_wheels", "IM under the wheels", "im_")


def im_midspan_table(res: Results, settings) -> Table:
    """Midspan IM (%) vs speed: rough deck (mean, std, char) and smooth deck."""
    t = Table("im_midspan", f"IM at the reference midspan (the middle of the longest "
              f"span; deflection as the plain modal sum) vs speed, class "
              f"{settings.speed_class} and smooth deck",
              ["speed [km/h]"] + _series_columns(f"class {settings.speed_class}")
              + ["smooth deck [%]"])
    for v in settings.speeds_kmh:
        d = res.stat("default", "rough", settings.speed_class, v, "im_midspan")
        s = res.stat("default", "smooth", "none", v, "im_midspan")
        t.add(v, *_series_cells(d), percent(s))
    return t


def force_table(res: Results, settings) -> Table:
    """Contact-force increase max F_i / W_i - 1 (%) vs speed, default variant."""
    return _per_wheel_by_speed(res, settings, "force_by_speed", "Contact-force increase",
                               "force_")


def class_table(res: Results, settings) -> Table:
    """Mean IM and force increase (%) per road class at the class series' speed."""
    v, wheels = settings.class_speed_kmh, res.wheels()
    cols = (["road class", "IM midspan mean [%]", "IM midspan char [%]"]
            + [f"IM {w} mean [%]" for w in wheels]
            + [f"force {w} mean [%]" for w in wheels] + ["runs with lift-off"])
    t = Table("im_by_class", f"IM and contact-force increase per road class, {v:g} km/h",
              cols)
    for c in settings.classes:
        r = res.get("default", "rough", c, v)
        if not r or not r.get("records"):
            continue
        m = res.stat("default", "rough", c, v, "im_midspan")
        lift = sum(bool(x["lift_off"]) for x in r["records"])
        t.add(c, percent(m), percent(m, "char"),
              *(percent(res.stat("default", "rough", c, v, f"im_{w}")) for w in wheels),
              *(percent(res.stat("default", "rough", c, v, f"force_{w}")) for w in wheels),
              f"{lift} of {len(r['records'])}")
    return t


def lift_off_table(res: Results) -> Table:
    """Per coupled case (every variant, kind, class and speed): its tyre contact and
    how many realisations had a wheel lift off (unilateral: a wheel left the deck;
    linear: a contact force went negative, the tyre pulled the deck up)."""
    t = Table("lift_off", "Tyre contact and wheel lift-off per scenario",
              ["variant", "scenario", "road class", "speed [km/h]", "tyre contact",
               "realisations with lift-off", "realisations"])
    order = {"rough": 0, "smooth": 1}
    cases = [r for r in res.by_key.values() if r["kind"] in order and r.get("records")]
    for r in sorted(cases, key=lambda r: (r["variant"] != "default", r["variant"],
                                          order[r["kind"]], r["road_class"], r["speed_kmh"])):
        lifted = sum(bool(x["lift_off"]) for x in r["records"])
        t.add(r["variant"], r["kind"], r["road_class"], r["speed_kmh"],
              r.get("contact") or "linear", lifted, len(r["records"]))
    return t


def interaction_table(res: Results, settings) -> Table:
    """Midspan deflection with and without interaction at the class series' speed."""
    v, cls = settings.class_speed_kmh, settings.speed_class
    t = Table("with_without_vbi", f"With and without vehicle-bridge interaction, {v:g} km/h "
              "(midspan deflection)", ["case", "max mean [mm]", "IM mean [%]", "IM std [%]",
                                       "IM char [%]"], digits={"max mean [mm]": 3},
              note="Without interaction = the static axle loads W_i moving at constant "
                   "speed over the deck (no vehicle dynamics).")
    for label, kind, c in (("without interaction (moving constant forces)", "moving-loads",
                            "none"), ("with interaction, smooth deck", "smooth", "none"),
                           (f"with interaction, class {cls}", "rough", cls)):
        mx = res.stat("default", kind, c, v, "deflection_midspan_m")
        d = res.stat("default", kind, c, v, "im_midspan")
        if d is None:
            continue
        t.add(label, 1e3 * mx["mean"], *_series_cells(d))
    return t


def smooth_table(res: Results, settings) -> Table:
    """IM and contact-force increase (%) on the smooth deck, one run per speed."""
    wheels = res.wheels()
    keys = ["im_midspan"] + [f"im_{w}" for w in wheels] + [f"force_{w}" for w in wheels]
    t = Table("smooth_deck", "Smooth deck: IM and contact-force increase, one run per "
              "speed", ["variant", "speed [km/h]", "IM midspan [%]"]
              + [f"IM {w} [%]" for w in wheels] + [f"force {w} [%]" for w in wheels])
    for variant in res.variants():
        for r in sorted(res.cases(variant, "smooth"), key=lambda r: r["speed_kmh"]):
            st = res.stats(variant, "smooth", "none", r["speed_kmh"])
            t.add(variant, r["speed_kmh"], *(percent(st.get(k)) for k in keys))
    return t


def static_table(res: Results) -> Table:
    """The static maxima (per response) each variant divides by."""
    responses = ["midspan"] + res.wheels()
    cols = ["midspan [mm]"] + [f"under {w} [mm]" for w in res.wheels()]
    t = Table("static_reference", "Static reference: maximum quasi-static deflection of "
              "the truncated modal model", ["variant", "static loads", "modes"] + cols,
              digits={c: 3 for c in cols})
    seen, grids = set(), []
    for r in sorted(res.by_key.values(), key=lambda r: (r["variant"] != "default",
                                                        r["variant"], r["speed_kmh"])):
        k = (r["variant"], r["static_loads_option"], len(r["frequencies_hz"]))
        if k in seen:
            continue
        seen.add(k)
        grids.append(r)
        s = r["static_deflection_max_m"]
        t.add(*k, *(1e3 * s[w] for w in responses))
    if grids:
        r, dts = grids[0], sorted({(c["speed_kmh"], c["time_step_s"])
                                   for c in res.by_key.values()})
        step = lambda v, dt: f"{1e3 * v / 3.6 * dt:.0f} mm"  # noqa: E731
        t.note = ("The quasi-static crossing moves the static axle loads over the span "
                  "at the positions of a run's time steps, v dt apart "
                  f"({step(*dts[0])} at {dts[0][0]:g} km/h .. {step(*dts[-1])} at "
                  f"{dts[-1][0]:g} km/h); each IM divides by the static maximum of its own "
                  f"run. The table shows the {r['speed_kmh']:g} km/h one.")
    return t


def codes_table(scenario) -> Table:
    """Design-code dynamic allowances for the scenario's span and first frequency."""
    b = scenario.bridge
    span = codes.aashto_standard_length(b, b.reference_midspan, "deflection")
    f1 = codes.first_frequency_hz(b)
    t = Table("design_codes", f"Design-code dynamic allowances (span {span:g} m, f1 = "
              f"{f1:.2f} Hz, {codes.axle_count(scenario.vehicle)} axles)",
              ["code", "allowance [%]", "rule"],
              note="" if b.is_simple else "These are the values for the deflection of "
              "the reference midspan; the allowance for each effect at each point "
              "(per-effect length and frequency) is in tables im_governing and im_points.")
    for name, value in codes.reference_code_values(scenario).items():
        t.add(name, 100 * value, codes.RULES[name])
    return t


def cosim_table(res: Results) -> Table | None:
    cases = res.cases(kind="cosim")
    if not cases:
        return None
    r = cases[0]
    t = Table("cosim_check", f"Co-simulation cross-check: class {r['road_class']}, "
              f"{r['speed_kmh']:g} km/h, realisation 0 (seed {r['monolithic']['seed']})",
              ["response", "monolithic [%]", "co-simulation [%]", "difference [pp]"],
              digits={"monolithic [%]": 3, "co-simulation [%]": 3, "difference [pp]": 4})
    mono, co = r["monolithic"], r.get("cosim")
    for group, label in (("im", "IM"), ("force_increase", "force increase")):
        for k, v in mono[group].items():
            c = None if co is None else 100 * co[group][k]
            t.add(f"{label} {k}", 100 * v, c, difference(c, 100 * v))
    return t


def realisations_table(res: Results) -> Table:
    """Every run of the study: the numbers the statistics summarise."""
    wheels = None
    for r in res.by_key.values():
        if r.get("records"):
            wheels = list(r["records"][0]["force_increase"])
            ims = list(r["records"][0]["im"])
            break
    cols = ["variant", "scenario", "road class", "speed [km/h]", "realisation", "seed"]
    cols += [f"IM {k} [%]" for k in ims] + [f"force increase {w} [%]" for w in wheels]
    cols += [f"deflection max {k} [mm]" for k in ims] + [f"force max {w} [kN]" for w in wheels]
    cols += ["lift-off"]
    t = Table("realisations", "Every run", cols, digits={c: 3 for c in cols})
    for r in res.by_key.values():
        recs = r.get("records") or ([r["monolithic"]] if r.get("monolithic") else [])
        for i, rec in enumerate(recs):
            t.add(r["variant"], r["kind"] if r["kind"] != "cosim" else "cosim-monolithic",
                  r["road_class"], r["speed_kmh"], i, rec["seed"],
                  *(100 * rec["im"][k] for k in ims),
                  *(100 * rec["force_increase"][w] for w in wheels),
                  *(1e3 * rec["deflection_max_m"][k] for k in ims),
                  *(1e-3 * rec["force_max_n"][w] for w in wheels), rec["lift_off"])
        if r.get("cosim"):
            rec = r["cosim"]
            t.add(r["variant"], "cosim", r["road_class"], r["speed_kmh"], 0, rec["seed"],
                  *(100 * rec["im"][k] for k in ims),
                  *(100 * rec["force_increase"][w] for w in wheels),
                  *(1e3 * rec["deflection_max_m"][k] for k in ims),
                  *(1e-3 * rec["force_max_n"][w] for w in wheels), rec["lift_off"])
    return t


def seeds_table(seeds) -> Table:
    t = Table("seeds", "Road seeds of the realisations (the same in every rough scenario)",
              ["realisation", "seed"])
    for i, s in enumerate(seeds):
        t.add(i, s)
    return t
