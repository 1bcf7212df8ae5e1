"""Section 3 of the bench, co-simulation: us per macro step through the ``cosim``
solver, the road lookup and mode shapes beside their yardsticks, the pythonfmu
co-simulation over a frozen copy of the first release's FMU-side kernels, and
the master's overhead on chained compiled FMUs."""
from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time

from .solvers import rough
from .timing import LoopTimer, interleaved, measure, target


def cosim(scenario, quick: bool, mono_us: float) -> dict:
    """us per macro step of a Jacobi co-simulation, FMU and in-process slaves."""
    from ..core.crossing import step_count
    from ..solvers import available, solve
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


FIRST_RELEASE_RATIO = 4.3
"""The CPU time of the first release's (e3710df) co-simulation time loop with the
pythonfmu FMUs (Jacobi, h = dt, default scenario) over :func:`first_release_kernels`
in the same session: median 104 us over 24.4 us per step, six runs of each
alternating, on the issue's machine (2 cores, load 9-12, 2026-12-22). A
co-simulation at most this many times the frozen kernels costs at most what the
first release did; the ratio moves with the load (about 3.5 on a quieter
machine, 5.5 at load 11), so a line near it is a draw, not a verdict."""


def _step_map(step, n_dof: int, n_input: int):
    """(A, B) with step(state, w) = A x + B w, x = [u, v, a] (the FMU-side tabulation)."""
    import numpy as np
    from ..core.newmark import State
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
    from ..core.crossing import crossing
    from ..core.newmark import NewmarkCoefficients
    from ..core.subsystems import BridgeSubsystem, VehicleSubsystem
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
    from ..core.modal import modal_basis
    from ..core.road import road_profile
    profile = road_profile(rough(scenario).road)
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


def cosim_loop_cpu(scenario, slaves: str = "fmu") -> float:
    """CPU seconds per step of the time loop of one Jacobi co-simulation at
    h = dt through the ``cosim`` solver (set-up and clean-up not counted)."""
    from ..core.crossing import step_count
    from ..solvers import solve
    timer = LoopTimer()
    solve(scenario, method="cosim", coupling="jacobi", step=scenario.run.time_step,
          slaves=slaves, observers=[timer])
    return timer.cpu / step_count(scenario)


def cosim_against_first_release(scenario, quick: bool, repeat: int | None = None) -> dict:
    """CPU seconds per step: the time loop of the co-simulation with the
    pythonfmu FMUs (:func:`cosim_loop_cpu`) and :func:`first_release_kernels`,
    interleaved, medians; {"error": ...} if no cosim solver is installed."""
    from ..solvers import available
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
    tests = Path(__file__).resolve().parents[2] / "tests" / "master"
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
