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

__all__ = ["FIRST_RELEASE_RATIO", "LIBRARIES", "LoopTimer", "Timing", "batched_cases",
           "contact_cost", "cosim", "cosim_against_first_release", "cosim_loop_cpu", "first_release_kernels", "header",
           "master_overhead", "measure", "monte_carlo", "report", "road_and_shapes",
           "run_command", "say_cosim_lines", "single_crossing", "study", "study_command",
           "with_contact"]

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
    return results


# ------------------------------------------------- co-simulation: kernels, master
FIRST_RELEASE_RATIO = 2.2
"""The first release's (e3710df) co-simulation with the pythonfmu FMUs, CPU per
Jacobi step at h = dt, over :func:`first_release_kernels` in the same session:
2.1-2.3 on the machine of the issue (2 cores, 2026-12-22, alternating runs),
so a co-simulation at most this many times the frozen kernels costs at most
what the first release did."""


def _step_map(step, n_dof: int, n_input: int):
    """(A, B) with step(state, w) = A x + B w, x = [u, v, a] (the FMU-side tabulation)."""
    import numpy as np
    from .core.newmark import State
    eye = np.eye(3 * n_dof + n_input)
    cols = []
    for e in eye:
        s = step(State(e[:n_dof], e[n_dof:2 * n_dof], e[2 * n_dof:3 * n_dof]), e[3 * n_dof:])
        cols.append(np.concatenate([s.u, s.v, s.a]))
    m = np.column_stack(cols)
    return np.ascontiguousarray(m[:, :3 * n_dof]), np.ascontiguousarray(m[:, 3 * n_dof:])


def first_release_kernels(scenario):
    """A function running the first release's FMU-side kernels of a Jacobi
    co-simulation over the crossing at h = dt (frozen copies, the yardstick of
    the co-simulation lines): per step the road's ``np.interp`` of the positions
    modulo the period, the vehicle's tabulated step and contact forces, the
    bridge's mode shapes point by point in Python scalars, its tabulated step
    and its deflections, the exchanged values taken from the previous step.
    Returns (run, steps)."""
    import numpy as np
    from .core.crossing import crossing
    from .core.newmark import NewmarkCoefficients
    from .core.subsystems import BridgeSubsystem, VehicleSubsystem
    c = crossing(scenario)
    run = scenario.run
    co = NewmarkCoefficients(c.dt, run.beta, run.gamma)
    vehicle, basis, profile = c.vehicle, c.basis, c.profile
    nv, nw, nq = vehicle.n_dof, vehicle.n_wheels, basis.n_modes
    vs = VehicleSubsystem(vehicle, co)
    av, bv = _step_map(vs.step, nv, nw)
    zero = np.zeros(3 * nv)
    f0 = np.asarray(vehicle.contact_forces(zero[:nv], zero[:nv], np.zeros(nw), np.zeros(nw)))
    fx = np.column_stack([vehicle.contact_forces(e[:nv], e[nv:2 * nv], np.zeros(nw),
                                                 np.zeros(nw)) - f0 for e in np.eye(3 * nv)])
    fy = np.column_stack([vehicle.contact_forces(zero[:nv], zero[:nv], e, np.zeros(nw)) - f0
                          for e in np.eye(nw)])
    ab, bb = _step_map(BridgeSubsystem(basis, co).integrator.step, nq, nq)
    le, span, nodal, elements = basis.span / basis.elements, basis.span, basis.nodal, \
        basis.elements
    row_zero = np.zeros(nq)
    midspan = basis.shapes(scenario.bridge.reference_midspan)
    period = profile.period
    xp, fp = np.asarray(profile.x, dtype=float), np.asarray(profile.elevation_samples)
    if period is not None:
        xp = np.concatenate((xp[-1:] - period, xp, xp[:1] + period))
        fp = np.concatenate((fp[-1:], fp, fp[:1]))
    positions = c.positions

    def row(x):
        if not 0.0 <= x <= span:
            return row_zero
        e = min(int(x // le), elements - 1)
        xi = x / le - e
        xi2, xi3 = xi * xi, xi * xi * xi
        n = np.array([1 - 3 * xi2 + 2 * xi3, le * (xi - 2 * xi2 + xi3),
                      3 * xi2 - 2 * xi3, le * (-xi2 + xi3)])
        return n @ nodal[2 * e:2 * e + 4]

    def run_all():
        xv, xb = np.zeros(3 * nv), np.zeros(3 * nq)
        deck, force, road = np.zeros(nw), f0.copy(), np.zeros(nw)
        for j in range(1, positions.shape[0]):
            x = positions[j]
            y = deck + road                                   # the previous outputs
            xv = av @ xv + bv @ y
            shapes = np.array([row(p) for p in x.tolist()])
            xb = ab @ xb + bb @ -(force @ shapes)
            force = f0 + fx @ xv + fy @ y
            deck = shapes @ xb[:nq]
            midspan @ xb[:nq]
            road = np.interp(x % period if period is not None else x, xp, fp)
        return xv, xb
    return run_all, positions.shape[0] - 1


def road_and_shapes(scenario, repeat: int = 20000) -> dict:
    """Microseconds per call for two points: ``RoadProfile.elevation`` beside
    ``np.interp`` (on the profile's own samples) and ``ModalBasis.shapes`` of a
    tuple (the co-simulation's path) beside the first release's scalar rows
    (:func:`first_release_kernels`' ``row``), interleaved."""
    import numpy as np
    from .core.modal import modal_basis
    from .core.road import road_profile
    profile = road_profile(_rough(scenario).road)
    basis = modal_basis(scenario.bridge)
    x = np.array([12.34, 6.78])
    points = (12.34, 6.78)
    le, nodal = basis.span / basis.elements, basis.nodal

    def rows():
        out = []
        for p in points:
            e = min(int(p // le), basis.elements - 1)
            xi = p / le - e
            xi2, xi3 = xi * xi, xi * xi * xi
            out.append(np.array([1 - 3 * xi2 + 2 * xi3, le * (xi - 2 * xi2 + xi3),
                                 3 * xi2 - 2 * xi3, le * (-xi2 + xi3)])
                       @ nodal[2 * e:2 * e + 4])
        return np.array(out)

    def loop(fn):
        return lambda: [fn() for _ in range(repeat)]

    fns = {"elevation": loop(lambda: profile.elevation(x)),
           "interp": loop(lambda: np.interp(x, profile.x, profile.elevation_samples)),
           "shapes": loop(lambda: basis.shapes(points)),
           "rows": loop(rows)}
    t = interleaved(fns, 5)
    return {k: v.cpu / repeat * 1e6 for k, v in t.items()}


class LoopTimer:
    """An observer of a co-simulation (the master's hooks, duck-typed): the CPU
    seconds of its time loop, from the first to the last step (``cpu``); it
    reads no output."""

    ports = ()

    def __init__(self):
        self.cpu = None

    def started(self, execution):
        self._begin = time.process_time()

    def stepped(self, execution):
        if execution.done:
            self.cpu = time.process_time() - self._begin

    def finished(self, execution, error):
        pass


def cosim_loop_cpu(scenario, slaves: str = "fmu") -> float:
    """CPU seconds per step of the time loop of one Jacobi co-simulation at
    h = dt through the ``cosim`` solver (set-up and clean-up not counted)."""
    from .core.crossing import step_count
    from .solvers import solve
    timer = LoopTimer()
    solve(scenario, method="cosim", coupling="jacobi", step=scenario.run.time_step,
          slaves=slaves, observers=[timer])
    return timer.cpu / step_count(scenario)


def cosim_against_first_release(scenario, quick: bool, repeat: int | None = None) -> dict:
    """CPU seconds per step: the time loop of the co-simulation with the
    pythonfmu FMUs (:func:`cosim_loop_cpu`) and :func:`first_release_kernels`,
    interleaved, medians; {"error": ...} if no cosim solver is installed."""
    from .solvers import available
    if "cosim" not in available():
        return {"error": "no 'cosim' solver installed (entry-point group vbi_cosim.solvers)"}
    kernels, n = first_release_kernels(scenario)
    samples = {"fmu": [], "kernels": []}

    def timed_kernels():
        c = time.process_time()
        kernels()
        return (time.process_time() - c) / n
    runs = {"fmu": lambda: cosim_loop_cpu(scenario), "kernels": timed_kernels}
    try:
        for fn in runs.values():
            fn()
        for i in range(repeat or (2 if quick else 5)):
            for k in (("fmu", "kernels") if i % 2 == 0 else ("kernels", "fmu")):
                samples[k].append(runs[k]())
    except Exception as exc:                                # report, don't fail the bench
        return {"error": f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"}
    return {k: statistics.median(v) for k, v in samples.items()} | {"steps": n}


def _overhead_fmu():
    """(FMU, ports, what) for the master-overhead line: the Modelica Reference
    Feedthrough (FMI 2.0) under ``VBI_REFERENCE_FMUS`` if set, else the strict
    test FMU Strict2 built from a source checkout's ``tests/master`` (with a C
    compiler); None if neither is available."""
    from pathlib import Path
    root = os.environ.get("VBI_REFERENCE_FMUS")
    if root:
        for path in sorted(Path(root).rglob("Feedthrough.fmu")):
            if "fmiVersion=\"2.0\"" in _model_description(path):
                return path, ("Float64_continuous_output", "Float64_continuous_input",
                              "Int32_output", "Int32_input"), \
                    "Modelica Reference Feedthrough (FMI 2.0, VBI_REFERENCE_FMUS)"
    tests = Path(__file__).resolve().parents[1] / "tests" / "master"
    if not (tests / "strict_build.py").is_file():
        return None
    folder = tempfile.mkdtemp(prefix="vbi-bench-")
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import strict_build as s; "
            "why = s.why_not_buildable(); print(why or s.build('Strict2', sys.argv[2]))")
    done = subprocess.run([sys.executable, "-c", code, str(tests), folder],
                          capture_output=True, text=True)
    path = Path(done.stdout.strip())
    if done.returncode != 0 or not path.is_file():
        return None
    return path, ("y", "u", "n_out", "n_in"), "the strict test FMU Strict2 (FMI 2.0, C)"


def _model_description(path) -> str:
    import zipfile
    with zipfile.ZipFile(path) as z:
        return z.read("modelDescription.xml").decode("utf-8", "replace")


def master_overhead(quick: bool) -> dict:
    """Microseconds per step of three chained FMUs (``master.overhead_bench``, run
    in a subprocess: the physics package does not import the master): our
    master recording one variable / every output, and a plain fmpy loop doing
    the same exchanges; {"error": ...} if no FMU is available."""
    import json
    found = _overhead_fmu()
    if found is None:
        return {"error": "no FMU: set VBI_REFERENCE_FMUS to the built Modelica Reference "
                         "FMUs, or run from a source checkout with a C compiler"}
    path, ports, what = found
    done = subprocess.run([sys.executable, "-m", "vbi_cosim.master.overhead_bench", str(path),
                           *ports, *(["--quick"] if quick else [])],
                          capture_output=True, text=True)
    if done.returncode != 0:
        tail = (done.stderr.strip().splitlines() or [""])[-1]
        return {"error": f"exit status {done.returncode}: {tail}"}
    return {**json.loads(done.stdout), "fmu": what}


def say_cosim_lines(say, scenario, quick: bool) -> dict:
    """Print the co-simulation lines against their yardsticks; returns the figures."""
    out = {}
    r = out["kernels"] = road_and_shapes(scenario, 5000 if quick else 20000)
    say("    two points, us per call (cpu, interleaved):")
    say(f"      road: RoadProfile.elevation {r['elevation']:6.2f}, np.interp "
        f"{r['interp']:6.2f}   {r['elevation'] / r['interp']:.2f} x   "
        + target("<= 2 x np.interp (the wrap modulo the period beside it)",
                 r["elevation"] <= 2.0 * r["interp"]))
    say(f"      mode shapes: ModalBasis.shapes {r['shapes']:6.2f}, the first release's "
        f"scalar rows {r['rows']:6.2f}   {r['shapes'] / r['rows']:.2f} x   "
        + target("<= 1.2 x", r["shapes"] <= 1.2 * r["rows"]))
    r = out["first_release"] = cosim_against_first_release(scenario, quick)
    if "error" in r:
        say(f"    against the first release: not available: {r['error']}")
    else:
        ratio = r["fmu"] / r["kernels"]
        say(f"    pythonfmu FMUs, time loop cpu {r['fmu'] * 1e6:6.1f} us/step; the first "
            f"release's FMU-side kernels alone {r['kernels'] * 1e6:.1f}: {ratio:.2f} x   "
            + target(f"<= {FIRST_RELEASE_RATIO} x, the first release's", 
                     ratio <= FIRST_RELEASE_RATIO))
    r = out["master"] = master_overhead(quick)
    if "error" in r:
        say(f"    master overhead: not available: {r['error']}")
    else:
        ratio = r["one"] / r["plain"]
        say(f"    master, 3 chained FMUs ({r['fmu']}), 4 connections, h = 1 ms, cpu us/step:")
        say(f"      ours {r['one']:6.1f} (recording one output; every output {r['all']:.1f}), "
            f"a plain fmpy loop {r['plain']:.1f}: {ratio:.2f} x   "
            + target("<= 1.33 x the plain loop (20 us where it takes 15)", ratio <= 4 / 3))
    return out
