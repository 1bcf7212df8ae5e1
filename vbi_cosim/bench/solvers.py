"""The solver lines of the bench: sections 1 (single crossing), 2 (Monte Carlo),
4 (the whole study as a subprocess) and 5 (the numerical kernels against their
yardsticks, each line a ratio of two figures measured in this run)."""
from __future__ import annotations

import dataclasses
import os
import sys
import tempfile

from ..core.presets import teesta
from .timing import Timing, interleaved, measure, run_command, target


BASELINE = "e3710df"
"""The first release, the yardstick of the study line of section 5. The bench
runs its study with the interpreter named by the environment variable
``VBI_COSIM_BASELINE_PYTHON``, one whose ``vbi_cosim`` is that commit, e.g.
``mkdir B && git archive e3710df | tar -x -C B && python3 -m venv
--system-site-packages V && V/bin/pip install --no-deps -e B`` (then
``VBI_COSIM_BASELINE_PYTHON=V/bin/python``)."""


def rough(scenario, road_class="A-B"):
    return dataclasses.replace(scenario, road=dataclasses.replace(scenario.road,
                                                                  road_class=road_class))


def single_crossing(scenario, quick: bool) -> dict:
    """us/step of the reference loop and of ``integrate_vbi``."""
    from ..core.crossing import crossing
    from ..core.monolithic import integrate_vbi, integrate_vbi_reference
    c = crossing(scenario)
    ref = measure(lambda: integrate_vbi_reference(c), 1 if quick else 3)
    fast = measure(lambda: integrate_vbi(c), 3 if quick else 9)
    return {"steps": c.n_steps, "reference": ref, "fast": fast}


def monte_carlo(scenario, quick: bool) -> dict:
    """Crossings per second: one at a time and batched (maxima, full results)."""
    from .. import montecarlo
    from ..core.crossing import crossing
    from ..core.modal import modal_basis
    from ..core.monolithic import simulate_vbi
    from ..core.road import random_profiles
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


def _seeded_maxima(scenario, n: int, share=None):
    """A call of ``montecarlo.simulate_maxima`` over the profiles of seeds 0 .. n-1
    (seeds -> profiles -> maxima, as the Monte Carlo line)."""
    from .. import montecarlo
    from ..core.modal import modal_basis
    from ..core.road import random_profiles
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
    from ..core.presets import continuous_3, vehicle_preset
    half = rough(teesta())
    truck = dataclasses.replace(half, vehicle=vehicle_preset("eu-5-axle"))
    girder = rough(continuous_3())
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
    from ..core.crossing import crossing
    if any(f.name == "contact" for f in dataclasses.fields(scenario.run)):
        from ..solvers import solve
        return (lambda: solve(scenario)), "solvers.solve"
    from ..core.monolithic import simulate_vbi
    from ..core.unilateral import simulate_vbi_unilateral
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
        s = with_contact(rough(teesta()), contact)
        fns["batched", contact] = _seeded_maxima(s, n, share={})
        fns["single", contact], out["how", contact] = _single_run(s)
    out.update(interleaved(fns, 3 if quick else 5))
    return out


def study_command(out_dir: str, *options: str) -> list[str]:
    """``vbi-cosim study --out OUT_DIR --quiet [options]`` with this interpreter."""
    return [sys.executable, "-m", "vbi_cosim.cli.main", "study", "--out", out_dir, "--quiet",
            *options]


def study(quick: bool) -> dict:
    """Wall time of the default study as a user runs it: a ``vbi-cosim study --out
    TMP`` subprocess (a fresh folder each run, so nothing is resumed), with and
    without the co-simulation check (``--no-cosim``). ``--quick``: one run of a
    reduced study (2 realisations per scenario, no co-simulation)."""
    try:
        from ..study import load_study_config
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


def many_modes(quick: bool) -> dict:
    """The eu-5-axle truck on Teesta (100 elements), 80 km/h, dt = 1 ms: one
    crossing (set-up with the modal basis given, solve, ``Result``) by
    ``solvers.solve``'s monolithic functions, interleaved runs: {(road class,
    modes, contact): Timing} for class A-B (no lift-off) linear at 10 and 200
    modes, and class D-E (wheels lift off) linear and unilateral at 10 and 200
    modes."""
    from ..core.crossing import crossing
    from ..core.modal import modal_basis
    from ..core.monolithic import simulate_vbi
    from ..core.presets import vehicle_preset
    from ..core.unilateral import simulate_vbi_unilateral
    base = dataclasses.replace(teesta(), vehicle=vehicle_preset("eu-5-axle"))
    fns = {}
    for modes in (10, 200):
        bridge = dataclasses.replace(base.bridge, elements=100, modes=modes)
        basis = modal_basis(bridge)
        for road_class, contacts in (("A-B", ("linear",)), ("D-E", ("linear", "unilateral"))):
            s = dataclasses.replace(rough(base, road_class), bridge=bridge)
            for contact in contacts:
                solve = simulate_vbi if contact == "linear" else simulate_vbi_unilateral
                fns[road_class, modes, contact] = \
                    lambda s=s, basis=basis, solve=solve: solve(crossing(s, basis=basis))
    return interleaved(fns, 1 if quick else 3)


def study_yardsticks(quick: bool) -> dict:
    """Wall and CPU time of whole studies as ``vbi-cosim study --out TMP``
    subprocesses, one round each, interleaved, after one untimed 2-realisation
    run of each (the FMU builds): "default" this version's default study,
    "eu-5-axle" its ``--vehicle eu-5-axle`` study, "first release" the default
    study of ``BASELINE`` (if ``VBI_COSIM_BASELINE_PYTHON`` is set; else a
    message). Not run with ``quick`` (a message)."""
    if quick:
        return {"error": "not run with --quick (whole studies, minutes)"}
    baseline = os.environ.get("VBI_COSIM_BASELINE_PYTHON")
    commands = {"default": (sys.executable, ()), "eu-5-axle": (sys.executable,
                                                               ("--vehicle", "eu-5-axle"))}
    out = {}
    if baseline:
        commands["first release"] = (baseline, ())
    else:
        out["first release"] = (f"set VBI_COSIM_BASELINE_PYTHON to a python running "
                                f"{BASELINE} (bench.BASELINE says how)")
    with tempfile.TemporaryDirectory() as tmp:
        count = iter(range(10**6))

        def fresh():
            return os.path.join(tmp, f"run{next(count)}")

        def command(python, options):
            return lambda d: [python, "-m", "vbi_cosim.cli.main", "study", "--out", d,
                              "--quiet", *options]

        for key, (python, options) in commands.items():
            try:
                run_command(command(python, ("--realisations", "2") + options), 1, fresh)
                out[key] = run_command(command(python, options), 1, fresh)
            except (OSError, RuntimeError) as exc:
                out[key] = f"{type(exc).__name__}: {exc}"
    return out


def _ratio_line(say, label: str, top, bottom, goal: float) -> None:
    """``label``: top / bottom (Timings, wall clock; CPU beside) against a
    target ratio, or why a figure is missing."""
    if not isinstance(top, Timing) or not isinstance(bottom, Timing):
        why = top if not isinstance(top, Timing) else bottom
        say(f"    {label:58s}not measured: {why}")
        return
    ratio = top.wall / bottom.wall
    say(f"    {label:58s}{ratio:6.2f} x (cpu {top.cpu / bottom.cpu:.2f} x; "
        f"{top.wall:.2f} / {bottom.wall:.2f} s)   " + target(f"<= {goal:g} x", ratio <= goal))


def kernel_section(quick: bool, results: dict, say) -> None:
    """Section 5: each line a ratio of two figures of this run and its target."""
    say("")
    say("(5) kernels against their yardsticks, measured in this run (wall ratios)")
    t = many_modes(quick)
    results["many_modes"] = t
    say("    eu-5-axle, Teesta (100 elements), one crossing with its set-up:")
    _ratio_line(say, "200 modes / 10 modes, class A-B, linear",
                t["A-B", 200, "linear"], t["A-B", 10, "linear"], 4.0)
    for modes in (10, 200):
        _ratio_line(say, f"unilateral / linear, class D-E (lift-offs), {modes} modes",
                    t["D-E", modes, "unilateral"], t["D-E", modes, "linear"], 2.0)
    r = study_yardsticks(quick)
    results["study_yardsticks"] = r
    say("    whole studies, `vbi-cosim study --out TMP` subprocesses, one interleaved run "
        "each:")
    if "error" in r:
        say(f"    not measured: {r['error']}")
        return
    _ratio_line(say, f"default study / first release's ({BASELINE})",
                r.get("default"), r.get("first release"), 1.5)
    _ratio_line(say, "study --vehicle eu-5-axle / default study", r.get("eu-5-axle"),
                r.get("default"), 3.0)
