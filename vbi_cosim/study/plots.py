"""The study's figures (matplotlib, Agg backend): PNG files, labelled axes with units
(front-axle position in m, deflection in mm downward, force in kN, IM in %).

The time-series figures show realisation 0 of each scenario (seeds in the report);
the statistics figures show all realisations. Reference values from elsewhere (the
paper's, when its scenario ran) come in as ``overlays``: per figure, a list of
(label, marker, points); this module knows no scenario's numbers.
"""
from __future__ import annotations

import os

import numpy as np

from .. import codes
from .analysis import Results


def _pyplot():
    import matplotlib
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path: str) -> None:
    from .. import io
    with io.atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")      # constrained layout: one draw
    fig.clf()


def _on_span(case: dict, span: float, wheelbase: float):
    """(mask, x): the front-axle positions x [m] of the case's series and where an
    axle is on the span."""
    x = np.asarray(case["series"][f"{_wheels(case)[0]}_position"])
    return (x >= 0.0) & (x <= span + wheelbase), x


def _wheels(r: dict) -> list:
    """The wheel names of a case, front to rear."""
    return list(r["wheels"])


def _plot_on_span(ax, case, key, scale, span, wheelbase, **style) -> None:
    """One case's series ``key`` (times ``scale``) vs front-axle position, while
    an axle is on the span."""
    on, x = _on_span(case, span, wheelbase)
    ax.plot(x[on], scale * np.asarray(case["series"][key])[on], **style)


def _label(ax, xlabel, ylabel, title, **legend) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(**legend)


def _per_speed_per_wheel(plt, res: Results, settings):
    """The rough class-``speed_class`` case of each speed that has a series, its
    wheels, and a figure with one axis per wheel."""
    cases = [res.get("default", "rough", settings.speed_class, v) for v in settings.speeds_kmh]
    cases = [c for c in cases if c and c.get("series")]
    wheels = _wheels(cases[0]) if cases else ["front"]
    fig, axes = plt.subplots(len(wheels), 1, figsize=(8, 3.2 * len(wheels)), squeeze=False,
                             layout="constrained")
    return cases, wheels, fig, axes


def contact_force(res: Results, settings, span, wheelbase, path) -> None:
    """Contact force vs front-axle position, per speed."""
    plt = _pyplot()
    cases, wheels, fig, axes = _per_speed_per_wheel(plt, res, settings)
    for ax, w in zip(axes[:, 0], wheels):
        for c in cases:
            _plot_on_span(ax, c, f"{w}_force", 1e-3, span, wheelbase, lw=0.9,
                          label=f"{c['speed_kmh']:g} km/h")
        if cases:
            ax.axhline(1e-3 * cases[0]["static_axle_loads_n"][wheels.index(w)], color="k",
                       ls="--", lw=0.8, label="static axle load")
        _label(ax, "front-axle position [m]", f"{w} contact force [kN]",
               f"{w} wheel, class {settings.speed_class}, realisation 0", fontsize=8, ncol=3)
    _save(fig, path)
    plt.close(fig)


def deflection_under_wheels(res: Results, settings, span, wheelbase, path) -> None:
    """Deck deflection under each wheel vs front-axle position, per speed."""
    plt = _pyplot()
    cases, wheels, fig, axes = _per_speed_per_wheel(plt, res, settings)
    for ax, w in zip(axes[:, 0], wheels):
        for c in cases:
            _plot_on_span(ax, c, f"{w}_displacement", -1e3, span, wheelbase, lw=0.9,
                          label=f"{c['speed_kmh']:g} km/h")
        _label(ax, "front-axle position [m]", f"deflection under {w} wheel [mm, down]",
               f"under the {w} wheel, class {settings.speed_class}, realisation 0",
               fontsize=8, ncol=4)
    _save(fig, path)
    plt.close(fig)


def with_without_vbi(res: Results, settings, span, wheelbase, static_env, path) -> None:
    """Midspan deflection with and without interaction. The smooth-deck and the
    constant-force curves nearly coincide: drawn dashed and dotted over a wider line
    so that each stays visible."""
    plt = _pyplot()
    v = settings.class_speed_kmh
    fig, ax = plt.subplots(figsize=(8, 3.6), layout="constrained")
    curves = ((f"with interaction, class {settings.speed_class} (realisation 0)",
               res.get("default", "rough", settings.speed_class, v),
               dict(lw=1.0, color="C0", zorder=2)),
              ("without interaction (moving constant forces)",
               res.get("default", "moving-loads", "none", v),
               dict(lw=3.0, color="C1", alpha=0.6, zorder=3)),
              ("with interaction, smooth deck", res.get("default", "smooth", "none", v),
               dict(lw=1.2, color="C2", ls=(0, (4, 2)), zorder=4)))
    for label, c, style in curves:
        if c and c.get("series"):
            _plot_on_span(ax, c, "midspan_displacement", -1e3, span, wheelbase,
                          label=label, **style)
    if static_env is not None:
        ax.plot(static_env["front_position"], 1e3 * static_env["midspan_full"], "k:", lw=1.0,
                zorder=5, label="quasi-static (full axle loads)")
    _label(ax, "front-axle position [m]", "midspan deflection [mm, down]",
           f"{v:g} km/h: with and without vehicle-bridge interaction", fontsize=8)
    _save(fig, path)
    plt.close(fig)


def road_classes(res: Results, settings, span, wheelbase, path) -> None:
    """Deflection under the front wheel per road class."""
    plt = _pyplot()
    v = settings.class_speed_kmh
    fig, ax = plt.subplots(figsize=(8, 3.6), layout="constrained")
    front = (res.wheels() or ["front"])[0]
    for cls in settings.classes:
        c = res.get("default", "rough", cls, v)
        if c and c.get("series"):
            _plot_on_span(ax, c, f"{front}_displacement", -1e3, span, wheelbase, lw=0.9,
                          label=f"class {cls}")
    _label(ax, "front-axle position [m]", f"deflection under {front} wheel [mm, down]",
           f"{v:g} km/h, realisation 0 of each class", fontsize=8)
    _save(fig, path)
    plt.close(fig)


def im_vs_speed(res: Results, settings, scenario, path, overlays=()) -> None:
    """Mean IM (bars: 5th-95th percentile) vs speed with the codes' values (and the
    overlays' points)."""
    plt = _pyplot()
    speeds = np.array(settings.speeds_kmh)
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    wheels = res.wheels()
    offsets = {"midspan": -0.8}                     # the front and the rear wheel
    offsets.update({w: dx for w, dx in zip((wheels[0], wheels[-1]), (0.0, 0.8))}
                   if wheels else {})
    for resp, dx in offsets.items():
        st = [res.stat("default", "rough", settings.speed_class, v, f"im_{resp}")
              for v in speeds]
        if any(s is None for s in st):
            continue
        mean = np.array([100 * s["mean"] for s in st])
        lo = mean - np.array([100 * s["p5"] for s in st])
        hi = np.array([100 * s["p95"] for s in st]) - mean
        ax.errorbar(speeds + dx, mean, yerr=[lo, hi], marker="o", capsize=3,
                    label=f"ours, {resp} (mean, 5-95 %)")
    sm = [res.stat("default", "smooth", "none", v, "im_midspan") for v in speeds]
    if all(s is not None for s in sm):
        ax.plot(speeds, [100 * s["mean"] for s in sm], "k:", marker=".",
                label="ours, smooth deck, midspan")
    pc = [res.stat("paper", "rough", settings.speed_class, v, "im_front") for v in speeds]
    if all(s is not None for s in pc):
        ax.plot(speeds, [100 * s["mean"] for s in pc], ls="-.", marker="s", ms=4,
                label="paper-compatible variant, front (mean)")
    for label, marker, pts in overlays:
        if pts:
            ax.plot(*zip(*pts), ls="none", marker=marker, color="k", label=label)
    styles = iter(["--", "-.", ":", (0, (5, 1)), (0, (1, 3))])
    values = codes.reference_code_values(scenario)
    for name, value in values.items():
        ax.axhline(100 * value, color="grey", ls=next(styles, "--"), lw=0.9)
    placed = []                      # labels of nearly equal values above one another
    for name, value in sorted(values.items(), key=lambda kv: kv[1]):
        y = 100 * value
        if placed and y - placed[-1] < 1.2:
            y = placed[-1] + 1.2
        placed.append(y)
        ax.text(speeds.max() + 2, y, name, fontsize=7, va="center")
    ax.set_xlim(speeds.min() - 5, speeds.max() + 22)
    ax.set_xlabel("vehicle speed [km/h]")
    ax.set_ylabel("impact factor IM [%]")
    first = res.stat("default", "rough", settings.speed_class, speeds[0], "im_midspan")
    n = f", {first['n']} realisations" if first else ""
    ax.set_title(f"IM vs speed, class {settings.speed_class}{n}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    _save(fig, path)
    plt.close(fig)


def im_distribution(res: Results, settings, path, overlays=()) -> None:
    """IM over the realisations per road class: box = quartiles, whiskers = 5th-95th
    percentile, white diamond = mean, dots = the realisations (overlays: the
    panel of the front wheel)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    plt = _pyplot()
    v = settings.class_speed_kmh
    responses = ["midspan"] + res.wheels()
    fig, axes = plt.subplots(1, len(responses), figsize=(3.7 * len(responses), 4),
                             layout="constrained", squeeze=False)
    mean_style = dict(marker="D", markerfacecolor="white", markeredgecolor="k", markersize=6)
    for ax, resp in zip(axes[0], responses):
        data, labels = [], []
        for cls in settings.classes:
            c = res.get("default", "rough", cls, v)
            if c and c.get("records"):
                data.append([100 * r["im"][resp] for r in c["records"] if resp in r["im"]])
                labels.append(cls)
        if not data or not all(data):
            continue
        ax.boxplot(data, whis=(5, 95), showmeans=True, meanprops=mean_style,
                   showfliers=False, medianprops=dict(color="C1"))
        ax.set_xticks(range(1, len(labels) + 1), labels)
        for i, d in enumerate(data):
            ax.plot(np.full(len(d), i + 1) + np.linspace(-0.15, 0.15, len(d)), d, ".",
                    ms=3, alpha=0.5, color="C0", zorder=1)
        handles = [Patch(facecolor="none", edgecolor="k", label="quartiles (box)"),
                   Line2D([], [], color="C1", label="median"),
                   Line2D([], [], color="k", label="5th-95th percentile (whiskers)"),
                   Line2D([], [], ls="none", label="mean", **mean_style),
                   Line2D([], [], ls="none", marker=".", color="C0", alpha=0.5,
                          label="realisations")]
        if len(responses) > 1 and resp == responses[1]:            # the front wheel
            for label, marker, pts in overlays:
                pts = [(labels.index(c) + 1, y) for c, y in pts if c in labels]
                if pts:
                    handles.append(ax.plot(*zip(*pts), ls="none", marker=marker, color="k",
                                           label=label)[0])
        ax.legend(handles=handles, fontsize=7)
        ax.set_xlabel("road class (ISO 8608)")
        ax.set_ylabel(f"IM {resp} [%]")
        ax.set_title(f"{resp}, {v:g} km/h")
        ax.grid(alpha=0.3)
    _save(fig, path)
    plt.close(fig)


def static_envelope(envelopes: list, path, overlays=()) -> None:
    """The envelope of the quasi-static deflection over the span, per static
    reference (labelled with its loads and its mode count)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 3.4), layout="constrained")
    for env in envelopes:
        ax.plot(env["x"], 1e3 * env["envelope"], label=f"{env['label']}, {env['modes']} "
                f"modes: max {1e3 * env['envelope'].max():.2f} mm")
    for label, _, value in overlays:
        ax.axhline(1e3 * value, color="k", ls=":", lw=0.8, label=label)
    ax.set_xlabel("position along the span [m]")
    ax.set_ylabel("max static deflection [mm, down]")
    ax.set_title("static envelope over all vehicle positions")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, path)
    plt.close(fig)


def static_envelope_data(scenario, points: int = 201) -> dict:
    """Envelope over all front-axle positions of the quasi-static deflection along the
    span [m, down positive] of the scenario's static reference loads
    (``run.static_loads``) on its modal basis, and the midspan history."""
    from ..core.modal import modal_basis
    from ..core.vehicle import static_axle_loads, vehicle_model

    basis = modal_basis(scenario.bridge)
    veh = vehicle_model(scenario.vehicle)
    span, a = scenario.bridge.span, scenario.vehicle.wheelbase
    x = np.linspace(0.0, span, points)
    front = np.linspace(0.0, span + a, 4 * points)
    pos = front[:, None] - veh.axle_offset
    sprung = scenario.run.static_loads == "sprung-only"
    loads = np.broadcast_to(static_axle_loads(scenario.vehicle, sprung_only=sprung), pos.shape)
    w = basis.static_deflection(x, pos, loads)                    # (n_pos, n_x)
    mid = basis.static_deflection(np.array([span / 2]), pos, loads)[:, 0]
    return {"x": x, "front_position": front, "modes": basis.n_modes,
            "label": "sprung-only loads" if sprung else "full axle loads W_i",
            "envelope": np.max(-w, axis=0), "midspan": -mid}


def all_figures(res: Results, settings, scenario, folder: str, overlays=None,
                variants=None) -> dict:
    """Write every figure into ``folder``; returns {name: file name}. ``variants``:
    {variant: scenario} of the variants that ran (default: the scenario alone)."""
    overlays = overlays or {}
    variants = variants or {"default": scenario}
    os.makedirs(folder, exist_ok=True)
    span, a = scenario.bridge.span, scenario.vehicle.wheelbase
    envelopes = [static_envelope_data(s) for s in variants.values()]
    env = dict(envelopes[0], midspan_full=envelopes[0]["midspan"])
    files = {
        "contact_force": "contact_force_vs_position.png",
        "deflection": "deflection_under_wheels.png",
        "vbi": "with_without_vbi.png",
        "classes": "road_classes.png",
        "im_speed": "im_vs_speed.png",
        "im_distribution": "im_distribution.png",
        "static": "static_envelope.png",
    }
    p = lambda k: os.path.join(folder, files[k])  # noqa: E731
    contact_force(res, settings, span, a, p("contact_force"))
    deflection_under_wheels(res, settings, span, a, p("deflection"))
    with_without_vbi(res, settings, span, a, env, p("vbi"))
    road_classes(res, settings, span, a, p("classes"))
    im_vs_speed(res, settings, scenario, p("im_speed"), overlays.get("im_speed", ()))
    im_distribution(res, settings, p("im_distribution"),
                    overlays.get("im_distribution_front", ()))
    static_envelope(envelopes, p("static"), overlays.get("static", ()))
    return files
