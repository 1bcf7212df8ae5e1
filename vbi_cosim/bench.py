"""Benchmarks of the solvers: what ``vbi-cosim bench`` prints.

Every figure is the median of repeated runs (wall clock; the CPU time of this
process beside it, since a shared machine inflates wall time). Nothing here is a
test: the tests check the numbers, this measures the speed.

1. single crossing, monolithic: microseconds per step of the reference loop
   (``integrate_vbi_reference``) and of ``integrate_vbi``;
2. Monte Carlo: crossings per second one at a time (``simulate_vbi``) and batched
   (``montecarlo.simulate_maxima`` and ``simulate_results``); the batched maxima
   (with the load effects) of other cases, each beside its ratio to the half-car
   Teesta line of the same run (a shared machine inflates rates, not ratios): the
   eu-5-axle truck on Teesta, the continuous-3 girder with 30 modes, and the cost
   of the unilateral tyre on a class without lift-off (batched and one
   ``solvers.solve`` run, unilateral over linear);
3. co-simulation (Jacobi): microseconds per macro step with FMU and in-process
   slaves, through the ``cosim`` solver (``vbi_cosim.solvers``), if installed;
4. the whole default study as a user runs it (a ``vbi-cosim study --out TMP``
   subprocess), with and without the co-simulation check, if present.
"""
from __future__ import annotations

import dataclasses
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import metadata

from .core.presets import teesta

__all__ = ["LIBRARIES", "Timing", "batched_cases", "contact_cost", "cosim", "header",
           "measure", "monte_carlo", "report", "run_command", "single_crossing", "study",
           "study_command", "with_contact"]

LIBRARIES = ("numpy", "scipy", "fmpy", "pythonfmu", "numba")


@dataclasses.dataclass
class Timing:
    """Median wall and CPU seconds of ``repeat`` runs."""

    wall: float
    cpu: float
    repeat: int


def measure(fn, repeat: int) -> Timing:
    """Run fn() ``repeat`` times (after one untimed warm-up when repeat > 1)."""
    if repeat > 1:
        fn()
    walls, cpus = [], []
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        fn()
        cpus.append(time.process_time() - c)
        walls.append(time.perf_counter() - w)
    return Timing(statistics.median(walls), statistics.median(cpus), repeat)


def header() -> list[str]:
    versions = []
    for name in LIBRARIES:
        try:
            versions.append(f"{name} {metadata.version(name)}")
        except metadata.PackageNotFoundError:
            versions.append(f"{name} -")
    lines = [f"vbi-cosim bench: {platform.processor() or platform.machine()}, "
             f"{os.cpu_count()} CPUs, load average "
             + " ".join(f"{x:.1f}" for x in os.getloadavg()),
             f"python {platform.python_version()}; " + ", ".join(versions)]
    try:
        import numpy as np
        blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        lines.append(f"BLAS {blas.get('name')} {blas.get('version')}; OPENBLAS_CORETYPE="
                     f"{os.environ.get('OPENBLAS_CORETYPE', '(unset)')}")
    except Exception:                                        # pragma: no cover
        pass
    return lines


def _rough(scenario, road_class="A-B"):
    return dataclasses.replace(scenario, road=dataclasses.replace(scenario.road,
                                                                  road_class=road_class))


def single_crossing(scenario, quick: bool) -> dict:
    """us/step of the reference loop and of ``integrate_vbi``."""
    from .core.crossing import crossing
    from .core.monolithic import integrate_vbi, integrate_vbi_reference
    c = crossing(scenario)
    ref = measure(lambda: integrate_vbi_reference(c), 1 if quick else 3)
    fast = measure(lambda: integrate_vbi(c), 3 if quick else 9)
    return {"steps": c.n_steps, "reference": ref, "fast": fast}


def monte_carlo(scenario, quick: bool) -> dict:
    """Crossings per second: one at a time and batched (maxima, full results)."""
    from . import montecarlo
    from .core.crossing import crossing
    from .core.modal import modal_basis
    from .core.monolithic import simulate_vbi
    from .core.road import random_profiles
    basis = modal_basis(scenario.bridge)
    n_one = 3 if quick else 10
    n_batch = 512                  # a few tenths of a second: --quick keeps the full batch
    n_results = 16 if quick else 64

    def one_at_a_time():
        for seed in range(n_one):
            s = dataclasses.replace(scenario, road=dataclasses.replace(scenario.road, seed=seed))
            simulate_vbi(crossing(s, basis=basis))

    rep = 3 if quick else 5
    out = {"one": (measure(one_at_a_time, rep), n_one)}
    for output, solve in (("maxima", montecarlo.simulate_maxima),
                          ("result", montecarlo.simulate_results)):
        n = n_batch if output == "maxima" else n_results
        out[output] = (measure(lambda: solve(scenario, random_profiles(scenario.road, range(n)),
                                             seeds=list(range(n)), basis=basis), rep), n)
    return out


def interleaved(fns: dict, repeat: int) -> dict:
    """{key: Timing} of each fn(), the runs interleaved (one of each in turn, the
    order rotating from round to round, after one untimed warm-up each), so that a
    changing load on a shared machine weighs on every figure alike and their
    ratios stay meaningful."""
    for fn in fns.values():
        fn()
    walls = {k: [] for k in fns}
    cpus = {k: [] for k in fns}
    keys = list(fns)
    for i in range(repeat):
        for k in keys[i % len(keys):] + keys[:i % len(keys)]:
            fn = fns[k]
            w, c = time.perf_counter(), time.process_time()
            fn()
            cpus[k].append(time.process_time() - c)
            walls[k].append(time.perf_counter() - w)
    return {k: Timing(statistics.median(walls[k]), statistics.median(cpus[k]), repeat)
            for k in fns}


def _seeded_maxima(scenario, n: int, share=None):
    """A call of ``montecarlo.simulate_maxima`` over the profiles of seeds 0 .. n-1
    (seeds -> profiles -> maxima, as the Monte Carlo line)."""
    from . import montecarlo
    from .core.modal import modal_basis
    from .core.road import random_profiles
    basis = modal_basis(scenario.bridge)
    return lambda: montecarlo.simulate_maxima(scenario, random_profiles(scenario.road,
                                                                        range(n)),
                                              seeds=list(range(n)), basis=basis,
                                              share=share)


def batched_cases(quick: bool, n: int = 512) -> dict:
    """Batched maxima (load effects included), class A-B, dt = 1 ms, seeds ->
    profiles -> maxima of n crossings: {case: (Timing, Timing with the step
    operators shared, label)} for the half-car on Teesta (10 modes), the eu-5-axle
    truck on Teesta (10 modes) and the half-car on continuous-3 with 30 modes.
    Each call builds its operators (as a lone call does); "shared" reuses them
    (as the road classes of one speed do in a study)."""
    from .core.presets import continuous_3, vehicle_preset
    half = _rough(teesta())
    truck = dataclasses.replace(half, vehicle=vehicle_preset("eu-5-axle"))
    girder = _rough(continuous_3())
    girder = dataclasses.replace(girder, bridge=dataclasses.replace(girder.bridge, modes=30))
    cases = {"half-car": (half, "H20-44, Teesta, 10 modes"),
             "eu-5-axle": (truck, "eu-5-axle, Teesta, 10 modes"),
             "continuous-3": (girder, "H20-44, continuous-3, 30 modes, 12 effects")}
    fns = {}
    for key, (s, _) in cases.items():
        fns[key] = _seeded_maxima(s, n)
        fns[key, "shared"] = _seeded_maxima(s, n, share={})
    t = interleaved(fns, 2 if quick else 4)
    return {k: (t[k], t[k, "shared"], label) for k, (_, label) in cases.items()}


def with_contact(scenario, contact: str):
    """The scenario with ``Run.contact = contact``."""
    return dataclasses.replace(scenario, run=dataclasses.replace(scenario.run,
                                                                 contact=contact))


def _single_run(scenario):
    """(run, how): one monolithic run of the scenario with its ``Run.contact``:
    ``solvers.solve`` where ``params.Run`` has the field, else the solver function
    of the contact."""
    from .core.crossing import crossing
    if any(f.name == "contact" for f in dataclasses.fields(scenario.run)):
        from .solvers import solve
        return (lambda: solve(scenario)), "solvers.solve"
    from .core.monolithic import simulate_vbi
    from .core.unilateral import simulate_vbi_unilateral
    c = crossing(scenario)
    if scenario.run.contact == "unilateral":
        return (lambda: simulate_vbi_unilateral(c)), "simulate_vbi_unilateral"
    return (lambda: simulate_vbi(c)), "simulate_vbi"


def contact_cost(quick: bool, n: int = 512) -> dict:
    """Unilateral over linear tyre on the half-car, Teesta, class A-B (no wheel
    lifts off): {(kind, contact): Timing} of the batched maxima (n crossings,
    operators shared) and of one monolithic run, interleaved; ("how", contact):
    which monolithic function ran."""
    fns, out = {}, {}
    for contact in ("linear", "unilateral"):
        s = with_contact(_rough(teesta()), contact)
        fns["batched", contact] = _seeded_maxima(s, n, share={})
        fns["single", contact], out["how", contact] = _single_run(s)
    out.update(interleaved(fns, 3 if quick else 5))
    return out


def cosim(scenario, quick: bool, mono_us: float) -> dict:
    """us per macro step of a Jacobi co-simulation, FMU and in-process slaves."""
    from .core.crossing import step_count
    from .solvers import available, solve
    if "cosim" not in available():
        return {"error": "no 'cosim' solver installed (entry-point group vbi_cosim.solvers)"}
    n = step_count(scenario)
    out = {}
    for slaves in ("fmu", "in-process"):
        try:
            t = measure(lambda: solve(scenario, method="cosim", coupling="jacobi",
                                      step=scenario.run.time_step, slaves=slaves),
                        1 if quick else 3)
            out[slaves] = t
        except Exception as exc:                            # report, don't fail the bench
            out[slaves] = f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
    out["steps"] = n
    out["mono_us"] = mono_us
    return out


def study_command(out_dir: str, *options: str) -> list[str]:
    """``vbi-cosim study --out OUT_DIR --quiet [options]`` with this interpreter."""
    return [sys.executable, "-m", "vbi_cosim.cli.main", "study", "--out", out_dir, "--quiet",
            *options]


def run_command(cmd, repeat: int, fresh_dir) -> Timing:
    """Median wall and CPU seconds (the subprocess and its workers, from the
    children's resource usage) of running cmd(fresh output folder) ``repeat`` times;
    raises RuntimeError with the tail of stderr when it fails."""
    walls, cpus = [], []
    for _ in range(repeat):
        args = cmd(fresh_dir())
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        w = time.perf_counter()
        done = subprocess.run(args, capture_output=True, text=True)
        walls.append(time.perf_counter() - w)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
        if done.returncode != 0:
            tail = (done.stderr.strip().splitlines() or [""])[-1]
            raise RuntimeError(f"exit status {done.returncode}: {tail}")
    return Timing(statistics.median(walls), statistics.median(cpus), repeat)


def study(quick: bool) -> dict:
    """Wall time of the default study as a user runs it: a ``vbi-cosim study --out
    TMP`` subprocess (a fresh folder each run, so nothing is resumed), with and
    without the co-simulation check (``--no-cosim``). ``--quick``: one run of a
    reduced study (2 realisations per scenario, no co-simulation)."""
    try:
        from .study import load_study_config
    except ImportError as exc:
        return {"error": f"vbi_cosim.study not available ({exc})"}
    _, settings = load_study_config(None, "teesta")
    with tempfile.TemporaryDirectory() as tmp:
        count = iter(range(10**6))

        def fresh():
            return os.path.join(tmp, f"run{next(count)}")

        if quick:
            runs = {"no_cosim": ("quick: 2 realisations per scenario, --no-cosim",
                                 ("--realisations", "2", "--no-cosim"))}
            repeat = 1
        else:
            label = f"default ({settings.realisations} realisations per scenario)"
            runs = {"cosim": (f"{label}, with the co-simulation check", ()),
                    "no_cosim": (f"{label}, --no-cosim", ("--no-cosim",))}
            repeat = 3
        out = {"cpus": os.cpu_count()}
        for key, (label, options) in runs.items():
            try:
                t = run_command(lambda d: study_command(d, *options), repeat, fresh)
            except (OSError, RuntimeError) as exc:
                out[key] = (label, f"{type(exc).__name__}: {exc}")
                continue
            out[key] = (label, t)
        return out


def _t(t: Timing, scale: float, unit: str) -> str:
    return f"{t.wall * scale:10.1f} {unit} (cpu {t.cpu * scale:.1f})"


def target(text: str, met: bool) -> str:
    """A target beside its figure, marked met or MISSED."""
    return f"(target: {text}: {'met' if met else 'MISSED'})"


def report(quick: bool = False, sections=(1, 2, 3, 4), out=sys.stdout) -> dict:
    """Run the benchmarks and print the table; returns the raw figures."""
    def say(line=""):
        print(line, file=out, flush=True)

    for line in header():
        say(line)
    say(f"scenario: Teesta, H20-44, 80 km/h, dt = 1 ms, 10 modes{'  [--quick]' if quick else ''}")
    say("figures: medians of repeated runs, wall clock (this process's CPU time beside)")
    base = teesta()
    results = {}
    mono_us = None
    if 1 in sections:
        r = single_crossing(base, quick)
        results["single"] = r
        n = r["steps"]
        ref_us, fast_us = r["reference"].wall / n * 1e6, r["fast"].wall / n * 1e6
        mono_us = fast_us
        say("")
        say(f"(1) single crossing, monolithic ({n} steps)")
        say(f"    reference loop      {_t(r['reference'], 1e6 / n, 'us/step')}")
        say(f"    integrate_vbi       {_t(r['fast'], 1e6 / n, 'us/step')}")
        say(f"    speed-up            {ref_us / fast_us:10.1f} x   "
            + target("integrate_vbi <= 20 us/step", fast_us <= 20.0))
    if 2 in sections:
        rough = _rough(base)
        r = monte_carlo(rough, quick)
        results["monte_carlo"] = r
        rate = {k: v[1] / v[0].wall for k, v in r.items()}
        rate_cpu = {k: v[1] / v[0].cpu for k, v in r.items()}
        say("")
        say("(2) Monte Carlo, class A-B, seeds -> profiles -> crossings (crossings/s)")
        say(f"    one at a time       {rate['one']:10.0f} /s (cpu {rate_cpu['one']:.0f})"
            f"   [{r['one'][1]} crossings, simulate_vbi]")
        say(f"    batched, results    {rate['result']:10.0f} /s (cpu {rate_cpu['result']:.0f})"
            f"   [{r['result'][1]} crossings, full Result each]")
        say(f"    batched, maxima     {rate['maxima']:10.0f} /s (cpu {rate_cpu['maxima']:.0f})"
            f"   [{r['maxima'][1]} crossings, IM maxima only]")
        say(f"    speed-up            {rate['maxima'] / rate['one']:10.1f} x maxima, "
            f"{rate['result'] / rate['one']:.1f} x results   "
            + target("batched maxima >= 1000 /s", rate["maxima"] >= 1000.0))
        cases = batched_cases(quick)
        results["batched_cases"] = cases
        ref = 512 / cases["half-car"][0].wall
        say("    batched maxima + load effects, class A-B, seeds -> profiles -> maxima of 512 "
            "crossings, interleaved runs (operators built per call; shared: reused, as a "
            "study's road classes of one speed):")
        goals = {"eu-5-axle": 800.0, "continuous-3": 500.0}
        for key, (alone, shared, label) in cases.items():
            r = 512 / alone.wall
            line = (f"      {label:44s}{r:8.0f} /s (cpu {512 / alone.cpu:.0f}; "
                    f"{r / ref:.2f} x half-car; shared {512 / shared.wall:.0f} /s)")
            if key in goals:
                line += "   " + target(f">= {goals[key]:.0f} /s", r >= goals[key])
            say(line)
        cost = contact_cost(quick)
        results["contact"] = cost
        say("    unilateral / linear tyre, half-car, class A-B (no lift-off), wall time:")
        for kind, label in (("batched", "batched maxima, 512"),
                            ("single", f"one run, {cost[('how', 'unilateral')]}")):
            ratio = cost[(kind, "unilateral")].wall / cost[(kind, "linear")].wall
            say(f"      {label:44s}{ratio:8.2f} x   " + target("<= 1.2 x", ratio <= 1.2))
    if 3 in sections:
        if mono_us is None:
            from .core.crossing import crossing
            from .core.monolithic import integrate_vbi
            c = crossing(base)
            mono_us = measure(lambda: integrate_vbi(c), 3).wall / c.n_steps * 1e6
        r = cosim(base, quick, mono_us)
        results["cosim"] = r
        say("")
        say("(3) co-simulation, Jacobi, h = dt (us per macro step)")
        if "error" in r:
            say(f"    not available: {r['error']}")
        else:
            n = r["steps"]
            us = {}
            for slaves in ("fmu", "in-process"):
                t = r[slaves]
                if isinstance(t, Timing):
                    us[slaves] = t.wall / n * 1e6
                    say(f"    {slaves + ' slaves':20s}{_t(t, 1e6 / n, 'us/step')}"
                        f"   {us[slaves] / mono_us:.1f} x monolithic")
                else:
                    say(f"    {slaves + ' slaves':20s}not available: {t}")
            if len(us) == 2:
                ratio = us["fmu"] / us["in-process"]
                say(f"    fmu / in-process    {ratio:10.1f} x   "
                    + target("fmu <= 60 us, <= 3 x in-process",
                             us["fmu"] <= 60.0 and ratio <= 3.0))
    if 4 in sections:
        r = study(quick)
        results["study"] = r
        say("")
        say("(4) whole study, a `vbi-cosim study --out TMP` subprocess "
            "(wall; cpu: it and its workers)")
        if "error" in r:
            say(f"    not available: {r['error']}")
        else:
            for key in ("cosim", "no_cosim"):
                if key not in r:
                    continue
                label, t = r[key]
                if isinstance(t, Timing):
                    say(f"    {t.wall:6.1f} s (cpu {t.cpu:.1f}, median of {t.repeat})   {label}")
                else:
                    say(f"    failed: {t}   {label}")
            label, t = r.get("cosim", (None, None))
            if not quick and isinstance(t, Timing):
                say("    " + target("< 10 s at 100 realisations per scenario", t.wall < 10.0))
    return results
