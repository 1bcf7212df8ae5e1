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
   the road lookup and the mode shapes of two points beside ``np.interp`` and
   the first release's scalar rows; the pythonfmu co-simulation's CPU per step
   over a frozen copy of the first release's FMU-side kernels
   (:func:`first_release_kernels`) against the ratio the first release had
   (:data:`FIRST_RELEASE_RATIO`); the master's cost per step on three chained
   compiled FMUs beside a plain fmpy loop (``master.overhead_bench``, in a
   subprocess);
4. the whole default study as a user runs it (a ``vbi-cosim study --out TMP``
   subprocess), with and without the co-simulation check, if present;
5. the numerical kernels against their yardsticks (issue 23), each line a ratio
   of two figures measured in this run, interleaved, and its target met or
   MISSED: a crossing with 200 modes over the same crossing with 10
   (``many_modes``); the unilateral over the linear crossing with lift-offs at
   10 and 200 modes (same function); the default study over the first
   release's default study, and ``study --vehicle eu-5-axle`` over the default
   study (``study_yardsticks``; the first release runs from the python named by
   ``VBI_COSIM_BASELINE_PYTHON``, see ``BASELINE``).
"""
from __future__ import annotations

import sys

from ..core.presets import teesta
from .cosimulation import (FIRST_RELEASE_RATIO, cosim, cosim_against_first_release,
                           cosim_loop_cpu, first_release_kernels, master_overhead,
                           road_and_shapes, say_cosim_lines)
from .native import native_section
from .solvers import (BASELINE, batched_cases, contact_cost, kernel_section, many_modes,
                      monte_carlo, rough, single_crossing, study, study_command,
                      study_yardsticks, with_contact)
from .timing import LIBRARIES, LoopTimer, Timing, header, interleaved, measure, run_command, \
    target

__all__ = ["BASELINE", "FIRST_RELEASE_RATIO", "LIBRARIES", "LoopTimer", "SECTIONS", "Timing",
           "batched_cases", "contact_cost", "cosim", "cosim_against_first_release",
           "cosim_loop_cpu", "first_release_kernels", "header", "many_modes",
           "master_overhead", "measure", "monte_carlo", "report", "road_and_shapes",
           "run_command", "say_cosim_lines", "single_crossing", "study", "study_command",
           "study_yardsticks", "target", "with_contact", "interleaved", "native_section"]

SECTIONS = {1: "single crossing", 2: "Monte Carlo", 3: "co-simulation", 4: "study",
            5: "kernels against their yardsticks", 6: "native FMUs"}
"""The sections of ``report`` (``vbi-cosim bench --only N,..``)."""


def _t(t: Timing, scale: float, unit: str) -> str:
    return f"{t.wall * scale:10.1f} {unit} (cpu {t.cpu * scale:.1f})"


def report(quick: bool = False, sections=tuple(SECTIONS), out=sys.stdout) -> dict:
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
        class_ab = rough(base)
        r = monte_carlo(class_ab, quick)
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
            from ..core.crossing import crossing
            from ..core.monolithic import integrate_vbi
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
        results["cosim_yardsticks"] = say_cosim_lines(say, base, quick)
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
    if 5 in sections:
        kernel_section(quick, results, say)
    if 6 in sections:
        results["native"] = native_section(say)
    return results
