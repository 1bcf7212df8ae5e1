"""Co-simulation against the monolithic solver: error table and convergence orders.

For each coupling scheme, extrapolation and communication step h the VBI
crossing is co-simulated and compared with the monolithic Newmark solver

* at the same step (dt = h): the coupling error alone, whose order the
  theory gives (1, 2, 3 for constant, linear, quadratic extrapolation), and
* at the finest step: the total error (coupling + Newmark's own O(h^2)).

Errors are max relative errors over the crossing: max_t |y - y_mono| /
max_t |y_mono| for the midspan deflection, and the largest over the contact
forces of every wheel (any vehicle list). The iterated coupling is checked at
the finest step. Both solvers use the scenario's tyre contact (``Run.contact``).
"""
from __future__ import annotations

import dataclasses
from concurrent.futures import ProcessPoolExecutor

import numpy as np

SCHEMES = {
    "jacobi": ("jacobi", None),
    "gauss-seidel": ("gauss-seidel", "bridge-first"),
    "gauss-seidel vehicle-first": ("gauss-seidel", "vehicle-first"),
}
"""name -> (coupling, Gauss-Seidel order); "bridge-first": the roads, the bridge,
then every vehicle, so each vehicle gets the fresh deflection (the order the
theory's force orders need; the dependency graph's order puts the bridge last,
because its corrected load effects feed its contact-force inputs through);
"vehicle-first": every vehicle, then the roads, then the bridge (:func:`vehicle_first`)."""
EXTRAPOLATIONS = ("constant", "linear", "quadratic")


def with_step(scenario, h: float):
    return dataclasses.replace(scenario, run=dataclasses.replace(scenario.run, time_step=h))


def compared(result) -> dict:
    """The compared arrays of a run: the midspan deflection and every wheel's
    contact force (``info["wheel_names"]``, front to rear, vehicle by vehicle)."""
    names = ["midspan_displacement"] + [f"{w}_force" for w in result.info["wheel_names"]]
    return {k: np.asarray(result[k]) for k in names}


def _monolithic(scenario, h):
    from vbi_cosim.solvers import solve
    r = solve(with_step(scenario, h), "monolithic")     # the scenario's tyre contact
    return compared(r), r.t


def vehicle_first(scenario) -> list:
    """The Gauss-Seidel order of the co-simulation's components with every vehicle
    first, then the roads, then the bridge."""
    from vbi_cosim.fmus import system_plan
    parts = [p.name for p in system_plan.plan(scenario).parts]
    return ([n for n in parts if n.startswith("vehicle")]
            + [n for n in parts if n.startswith("road")] + ["bridge"])


def bridge_first(scenario) -> list:
    """The Gauss-Seidel order with the roads first, then the bridge, then every
    vehicle."""
    from vbi_cosim.fmus import system_plan
    parts = [p.name for p in system_plan.plan(scenario).parts]
    return ([n for n in parts if n.startswith("road")] + ["bridge"]
            + [n for n in parts if n.startswith("vehicle")])


def _cosim(job):
    scenario, scheme, extrapolation, h, slaves, fmu_dir = job
    from vbi_cosim.master.vbi.cosim import simulate
    coupling, order = SCHEMES.get(scheme, (scheme, None))
    opts = dict(coupling=coupling, step=h, extrapolation=extrapolation, slaves=slaves,
                fmu_dir=fmu_dir)
    if order is not None:
        opts["order"] = {"vehicle-first": vehicle_first,
                         "bridge-first": bridge_first}[order](scenario)
    r = simulate(with_step(scenario, h), **opts)
    if not r.success:
        raise RuntimeError(f"{scheme}/{extrapolation}/h={h}: {r.message}")
    return compared(r), r.t, r.info


def errors(cosim: dict, mono: dict, t_cosim, t_mono) -> tuple[float, float]:
    """(midspan error, contact-force error), max relative, on the co-sim grid; the
    force error is the largest over the wheels."""
    def rel(a, b):
        return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
    if len(t_mono) != len(t_cosim):  # finer reference: sample it on the co-sim grid
        stride = round((t_cosim[1] - t_cosim[0]) / (t_mono[1] - t_mono[0]))
        mono = {k: v[::stride][: len(t_cosim)] for k, v in mono.items()}
    forces = [k for k in mono if k != "midspan_displacement"]
    return (rel(cosim["midspan_displacement"], mono["midspan_displacement"]),
            max(rel(cosim[k], mono[k]) for k in forces))


def orders(errs) -> list:
    """Observed orders log(e_i / e_{i+1}) / log(h_i / h_{i+1}) for halved steps."""
    e = np.asarray(errs, dtype=float)
    return [float(x) for x in np.log2(e[:-1] / e[1:])]


def convergence_study(scenario, steps=(0.01, 0.005, 0.0025), schemes=tuple(SCHEMES),
                      extrapolations=EXTRAPOLATIONS, slaves="in-process", workers=2,
                      fmu_dir=None) -> dict:
    """Run the study; returns {"rows": [...], "orders": {...}, "iterative": {...}}.

    ``steps`` must halve from one to the next (orders are log2 ratios).
    """
    steps = sorted(steps, reverse=True)
    for a, b in zip(steps, steps[1:]):
        if abs(a / b - 2.0) > 1e-9:
            raise ValueError(f"steps must halve: got {a:g}, {b:g}")
    finest = steps[-1]
    mono = {h: _monolithic(scenario, h) for h in steps}
    jobs = [(scenario, s, e, h, slaves, fmu_dir) for s in schemes for e in extrapolations
            for h in steps]
    jobs.append((scenario, "iterative", "linear", finest, slaves, fmu_dir))
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            outs = list(pool.map(_cosim, jobs))
    else:
        outs = [_cosim(j) for j in jobs]
    rows = []
    for job, (series, t, info) in zip(jobs[:-1], outs[:-1]):
        _, s, e, h, _, _ = job
        same = errors(series, mono[h][0], t, mono[h][1])
        fine = errors(series, mono[finest][0], t, mono[finest][1])
        rows.append(dict(scheme=s, extrapolation=e, step=h, order_used=info.get("order"),
                         midspan_error=same[0], force_error=same[1],
                         midspan_error_vs_finest=fine[0], force_error_vs_finest=fine[1],
                         seconds_per_step=info["seconds_per_step"]))
    table_orders = {}
    for s in schemes:
        for e in extrapolations:
            sel = [r for r in rows if r["scheme"] == s and r["extrapolation"] == e]
            table_orders[f"{s}/{e}"] = {
                k: orders([r[k] for r in sel]) for k in
                ("midspan_error", "force_error", "midspan_error_vs_finest",
                 "force_error_vs_finest")}
    series, t, info = outs[-1]
    it_err = errors(series, mono[finest][0], t, mono[finest][1])
    iterative = dict(step=finest, midspan_error=it_err[0], force_error=it_err[1],
                     iterations=info["iterations"], seconds_per_step=info["seconds_per_step"])
    return {"steps": steps, "rows": rows, "orders": table_orders, "iterative": iterative}


def format_table(study: dict) -> str:
    """The error/convergence table as text."""
    lines = ["coupling error (vs monolithic at the same step) and total error (vs "
             f"monolithic at h = {study['steps'][-1]:g} s); max relative errors",
             f"{'scheme':27s} {'extrap.':9s} {'h [s]':>7s} {'midspan':>9s} {'order':>5s} "
             f"{'forces':>9s} {'order':>5s} | {'midspan':>9s} {'forces':>9s}"]
    prev = {}
    for r in study["rows"]:
        key = (r["scheme"], r["extrapolation"])
        p = prev.get(key)
        om = f"{np.log2(p['midspan_error'] / r['midspan_error']):5.2f}" if p else "     "
        of = f"{np.log2(p['force_error'] / r['force_error']):5.2f}" if p else "     "
        lines.append(f"{r['scheme']:27s} {r['extrapolation']:9s} {r['step']:7.4f} "
                     f"{r['midspan_error']:9.2e} {om} {r['force_error']:9.2e} {of} | "
                     f"{r['midspan_error_vs_finest']:9.2e} {r['force_error_vs_finest']:9.2e}")
        prev[key] = r
    it = study["iterative"]
    lines.append(f"{'iterative (Aitken)':27s} {'-':9s} {it['step']:7.4f} "
                 f"{it['midspan_error']:9.2e}       {it['force_error']:9.2e}       "
                 f"(mean {it['iterations']['mean']:.2f}, max {it['iterations']['max']} "
                 "iterations a step)")
    return "\n".join(lines)


def plot(study: dict, path) -> None:
    """The convergence figure (:func:`convergence_figure`) as a PNG at ``path``."""
    import matplotlib.pyplot as plt
    fig = convergence_figure(study)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def convergence_figure(study: dict):
    """Log-log coupling error vs step, midspan and contact forces. Each scheme has
    its colour and marker, each extrapolation its line style, so that series lying
    on top of each other stay visible; one legend below both panels, off the data.
    Returns the matplotlib Figure (Agg backend)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    combos = sorted({(r["scheme"], r["extrapolation"]) for r in study["rows"]})
    schemes = sorted({s for s, _ in combos})
    extrapolations = sorted({e for _, e in combos})
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    markers, styles = "osD^v<>", ("-", "--", ":", "-.")
    fig, axes = plt.subplots(1, 2, figsize=(10, 5.2), sharex=True, layout="constrained")
    for ax, key, title in ((axes[0], "midspan_error", "midspan deflection"),
                           (axes[1], "force_error", "contact forces")):
        for s, e in combos:
            i, j = schemes.index(s), extrapolations.index(e)
            sel = [r for r in study["rows"] if r["scheme"] == s and r["extrapolation"] == e]
            ax.loglog([r["step"] for r in sel], [r[key] for r in sel],
                      color=colours[i % len(colours)], marker=markers[i % len(markers)],
                      linestyle=styles[j % len(styles)], markersize=7 - 1.5 * i,
                      markerfacecolor="none" if i % 2 else None, label=f"{s}, {e}")
        h = np.array(study["steps"])
        for p in (1, 2, 3):
            ref = study["rows"][0][key] * (h / h[0]) ** p
            ax.loglog(h, ref, color="0.5", lw=0.8, linestyle=(0, (1, 3)))
            ax.annotate(f"h^{p}", (h[-1], ref[-1]), fontsize=8, color="0.4")
        ax.set_title(f"{title}: co-sim vs monolithic at same step")
        ax.set_xlabel("communication step h [s]")
        ax.set_ylabel("max relative error")
        ax.grid(True, which="both", alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=8)
    return fig
