"""Running one case: its realisations, their metrics and a representative series.

``run_case`` is a pure, picklable top-level function (it runs in worker processes
or on Dask workers) that returns plain JSON-able data. All realisations of a case
go through :func:`simulate_realisations`, the one place to switch to a batched
Monte Carlo solver.
"""
from __future__ import annotations

import io
import time
from contextlib import redirect_stderr
from dataclasses import replace

import numpy as np

from ..core.crossing import crossing
from ..metrics import (contact_force_increase, deflection_maxima, force_maxima,
                       impact_factors, wheel_lift_off, wheel_names)
from ..core.modal import modal_basis
from ..core.monolithic import simulate_moving_loads, simulate_vbi, static_crossing
from ..core.results import Result
from ..core.unilateral import simulate_vbi_unilateral
from . import bridge_points
from .scenarios import Case


USE_BATCHED = True
"""Use ``vbi_cosim.montecarlo.seeds`` when it is installed (same numbers to round-off)."""


def simulate_realisations(scenario, seeds, basis, share: dict | None = None,
                          series: bool = True):
    """Coupled crossings of ``scenario`` over the road profiles of ``seeds``, sharing
    one modal basis: ``(records_source, first)`` where ``first`` is the Result of the
    first seed (with at least the arrays the metrics read; None from the batched
    solver if not ``series``: maxima only) and ``records_source`` either a
    ``batched.Maxima`` of every seed or the list of every seed's Result.

    The one switch point between solvers: the batched Monte Carlo solver
    (``vbi_cosim.montecarlo.seeds.simulate_seeds``: all realisations of one speed share the
    time-varying matrices, roughness only in the load) when available, otherwise
    one monolithic crossing after the other. The batched solver returns the maxima
    of every realisation and the series of the first only (the one plotted), from one
    march; ``share`` (a dict kept across the cases of one speed) reuses its step
    operators, which do not depend on the road. Threads of the batched solver are
    kept to 1: the study parallelises over scenarios. Both honour
    ``scenario.run.contact`` (the batched solver re-runs the realisations that
    lift off with the unilateral solver; ``Maxima.lift_off`` marks them).
    """
    if USE_BATCHED:
        try:
            from ..montecarlo.seeds import simulate_seeds
        except ImportError:
            pass
        else:
            if not series:
                return simulate_seeds(scenario, seeds, output="maxima", basis=basis,
                                      workers=1, share=share), None
            maxima, first = simulate_seeds(scenario, seeds, output="maxima+series",
                                           basis=basis, workers=1, share=share, n_series=1)
            return maxima, first[0]
    results = [coupled_run(crossing(replace(scenario, road=replace(scenario.road, seed=s)),
                                    basis=basis)) for s in seeds]
    return results, results[0]


def coupled_run(c) -> Result:
    """The coupled crossing ``c`` with its run's tyre contact (``Run.contact``)."""
    if c.scenario.run.contact == "unilateral":
        return simulate_vbi_unilateral(c)
    return simulate_vbi(c)


def solver_name() -> str:
    """Which solver ``simulate_realisations`` uses (for the report)."""
    if USE_BATCHED:
        try:
            from ..montecarlo.seeds import simulate_seeds  # noqa: F401
            return "batched (vbi_cosim.montecarlo.seeds.simulate_seeds)"
        except ImportError:
            pass
    return "monolithic, one realisation at a time"


def record(result: Result, static: Result) -> dict:
    """The numbers of one run (SI, fractions)."""
    return {"seed": result.info.get("seed"),
            "im": impact_factors(result, static),
            "force_increase": contact_force_increase(result),
            "deflection_max_m": deflection_maxima(result),
            "force_max_n": force_maxima(result),
            "lift_off": any(v is not None for v in wheel_lift_off(result).values()),
            "success": bool(result.success)}


def records_from_maxima(maxima, static: Result) -> list:
    """``record`` of every realisation of a ``batched.Maxima`` (the same numbers:
    maxima are exact, the ratios the same floating-point operations)."""
    im = maxima.impact_factors(static)
    fi = maxima.contact_force_increase()
    names = list(maxima.wheel_names)
    out = []
    for i in range(len(maxima)):
        out.append({"seed": None if maxima.seeds is None else maxima.seeds[i],
                    "im": {k: float(v[i]) for k, v in im.items()},
                    "force_increase": {w: float(fi[w][i]) for w in names},
                    "deflection_max_m": {"midspan": float(maxima.midspan[i]),
                                         **{w: float(maxima.deflection[w][i]) for w in names}},
                    "force_max_n": {w: float(maxima.force[w][i]) for w in names},
                    "lift_off": bool(maxima.lift_off[i]),
                    "success": bool(np.isfinite(maxima.midspan[i]))})
    return out


def realisation_records(source, static: Result) -> list:
    """``record`` of every realisation from what ``simulate_realisations``
    returned: a list of Results, or a ``Maxima`` (whose lifted realisations are
    already the run's tyre contact: the batched solver re-runs them)."""
    if isinstance(source, list):
        return [record(r, static) for r in source]
    return records_from_maxima(source, static)


def series(result: Result, points: int) -> dict:
    """A representative time series, thinned to about ``points`` samples (always
    keeping the sample of each response's maximum) for the figures."""
    n = result.t.size
    keep = set(np.linspace(0, n - 1, min(points, n)).astype(int).tolist())
    names = ["midspan_displacement"]
    for w in wheel_names(result):
        names += [f"{w}_position", f"{w}_displacement", f"{w}_force"]
    for name in names:
        if name.endswith(("displacement", "force")):
            v = np.asarray(result[name])
            keep.add(int(np.argmin(v)) if name.endswith("displacement") else int(np.argmax(v)))
    idx = np.array(sorted(keep))
    out = {"t": result.t[idx].tolist()}
    out.update({name: np.asarray(result[name])[idx].tolist() for name in names})
    return out


def run_case(case: Case, points: int = 1500, share: dict | None = None) -> dict:
    """Run every realisation of ``case``; returns its records and metadata.
    ``share``: a dict kept across calls for the modal bases and step operators."""
    start = time.perf_counter()
    bases = share.setdefault("bases", {}) if share is not None else {}
    bkey = repr(case.scenario.bridge)
    basis = bases.get(bkey)
    if basis is None:
        basis = bases[bkey] = modal_basis(case.scenario.bridge)
    first = case.realisation(0)
    static = static_crossing(crossing(first, basis=basis))
    out = {"key": case.key, "solver": solver_name(), "hash": case.config_hash(), "variant": case.variant,
           "kind": case.kind, "road_class": case.road_class, "speed_kmh": case.speed_kmh,
           "wheels": wheel_names(static),
           "static_loads_option": case.scenario.run.static_loads,
           "contact": case.scenario.run.contact if case.scenario.run.vbi else None,
           "time_step_s": case.scenario.run.time_step,
           "static_axle_loads_n": static.info["static_axle_loads"],
           "static_deflection_max_m": deflection_maxima(static),
           "frequencies_hz": basis.frequencies_hz.tolist(),
           "status": "ok", "message": ""}
    if case.kind == "cosim":
        out.update(_cosim(case, basis, static, points))
    elif case.kind == "moving-loads":
        result = simulate_moving_loads(crossing(first, basis=basis))
        out["records"] = [record(result, static)]
        out["series"] = series(result, points)
        out.update(bridge_points.run_effects(first, basis, static, [result], None))
    elif case.kind == "traffic":
        ops = share.setdefault("operators", {}) if share is not None else None
        source, _ = simulate_realisations(first, case.seeds, basis, share=ops, series=False)
        out["records"] = realisation_records(source, static)
        out.update(traffic=case.traffic, vehicles=len(case.scenario.vehicles))
        out.update(bridge_points.run_effects(first, basis, static, source, case.seeds))
    else:
        ops = share.setdefault("operators", {}) if share is not None else None
        source, result0 = simulate_realisations(first, case.seeds, basis, share=ops)
        out["records"] = realisation_records(source, static)
        out["series"] = series(result0, points)
        out.update(bridge_points.run_effects(first, basis, static, source, case.seeds))
    out["elapsed_s"] = time.perf_counter() - start
    return out


def _cosim(case: Case, basis, static, points) -> dict:
    """The co-simulated run next to the monolithic one of the same realisation."""
    from ..solvers import solve

    s = case.realisation(0)
    mono = coupled_run(crossing(s, basis=basis))
    out = {"monolithic": record(mono, static), "options": dict(case.options)}
    printed = io.StringIO()
    try:
        with redirect_stderr(printed):          # e.g. the FMU build: the parent prints it
            result = solve(s, method="cosim", **dict(case.options))
    except Exception as exc:                              # noqa: BLE001 - reported, not fatal
        out.update(status="unavailable",
                   message=f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}")
        return out
    finally:
        out["messages"] = [x for x in printed.getvalue().splitlines() if x.strip()]
    out["cosim"] = record(result, static)
    out["series"] = series(result, points)
    out["monolithic_series"] = series(mono, points)
    info = {k: v for k, v in result.info.items()
            if isinstance(v, (int, float, str, bool)) and k not in ("seed",)}
    out["cosim_info"] = info
    if not result.success:
        out.update(status="incomplete", message=result.message)
    return out
