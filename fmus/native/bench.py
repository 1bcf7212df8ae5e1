"""Step cost of the native FMUs against their pythonfmu twins, side by side.

:func:`step_costs` drives each FMU of a scenario's system (``system_plan.plan``:
for the half-car a PlanarVehicle, a ModalBridge and a RoadProfile of two points)
open loop, per communication step one SetReal of
every input, one DoStep and one GetReal of every output, the wheels moving at
the run's speed:

- ``native``, ``twin``: through the master's fmpy slave (what one co-simulation
  step of our master costs an FMU, the Python host's call overhead included),
  median CPU time of ``repeats`` runs, both kinds in the same run;
- ``native_c``: the native FMU in a C host (``bench_host.c``, compiled with the
  kernel's compiler and cached beside it): the FMU's own cost;
- ``twin_own``: the twin's cost less the Python host's overhead per step, as the
  native FMU shows it (``native - native_c``); ``ratio`` = twin_own / native_c.

CPU microseconds per step."""
from __future__ import annotations

import dataclasses
import os
import statistics
import subprocess
import tempfile
import time
import zipfile
from pathlib import Path


def _cost(path, parameters, signals, outputs, steps, h, repeats) -> float:
    from vbi_cosim.master.fmu_slaves import fmu_slave
    slave = fmu_slave(str(path), "bench")
    info = slave.info
    try:
        slave.setup(0.0)
        slave.set_parameters(parameters)
        slave.enter_initialization()
        in_vrs = [info.variable(k).vr for k in signals]
        out_vrs = [info.variable(k).vr for k in outputs]
        slave.set_real(in_vrs, [f(0.0) for f in signals.values()])
        slave.exit_initialization()
        values = [[f(k * h) for f in signals.values()] for k in range(steps * repeats + 1)]
        runs = []
        k = 0
        for _ in range(repeats):
            start = time.process_time()
            for _ in range(steps):
                k += 1
                slave.set_real(in_vrs, values[k])
                slave.do_step((k - 1) * h, h)
                slave.get_real(out_vrs)
            runs.append((time.process_time() - start) / steps * 1e6)
        slave.terminate()
    finally:
        slave.free()
    return statistics.median(runs)


def c_host() -> Path:
    """The compiled ``bench_host.c`` (cached beside the kernel)."""
    from . import build
    library = build.kernel_library("2")
    exe = library.parent / "bench_host"
    if not exe.is_file():
        source = Path(__file__).with_name("bench_host.c")
        tmp = exe.with_name(f".bench_host-{os.getpid()}")
        subprocess.run([build.compiler(), "-std=c99", "-O2", f"-I{build.fmi_headers()}",
                        str(source), "-o", str(tmp), "-ldl", "-lm"], check=True,
                       capture_output=True)
        os.replace(tmp, exe)
    return exe


def _c_cost(fmu, steps: int, h: float, work: Path) -> float:
    folder = work / Path(fmu).stem
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    done = subprocess.run([str(c_host()), str(folder), str(steps), repr(h)], check=True,
                          capture_output=True, text=True)
    return float(done.stdout.split()[0])


def _signals(part, vbi, scenario) -> dict:
    """{input: f(t)} of one component: its contact points moving with their axle
    at the run's speed, static axle loads, a sagging deck and a rough road."""
    from vbi_cosim.core.crossing import traffic_model
    model, _, _ = traffic_model(scenario)
    tv = {f"vehicle{k}" if len(scenario.vehicles) > 1 else "vehicle": tv
          for k, tv in enumerate(scenario.vehicles, start=1)}
    moving = {}
    for j, w in enumerate(vbi.wheels):
        x0, v, d = tv[w.vehicle].start, tv[w.vehicle].speed, tv[w.vehicle].direction
        off, load = float(model.axle_offset[j]), float(model.static_loads[j])
        moving[("bridge", w.point)] = (x0, v, d, off, load)
        moving[(w.road, w.road_point)] = (x0, v, d, off, load)
    out = {}
    for v in part.variables:
        if v.kind != "input":
            continue
        head, _, rest = v.name.partition("_")
        if part.name.startswith("vehicle"):
            out[v.name] = {"deck_deflection": lambda t: -1e-3, "road_elevation": lambda t: 1e-3,
                           "deck_deflection_rate": lambda t: 1e-3}.get(rest, lambda t: 0.0)
            continue
        x0, speed, d, off, load = moving[(part.name, int(head[1:]))]
        out[v.name] = (lambda t, x0=x0, s=speed, d=d, o=off: x0 + d * (s * t - o)) \
            if rest == "position" else (lambda t, load=load: load)
    return out


def step_costs(scenario=None, steps: int = 2000, repeats: int = 3, fmu_dir=None) -> dict:
    """{component's model: {"native", "twin", "native_c", "twin_own", "ratio"}}
    (module docstring) for the FMUs of the scenario's system
    (``system_plan.plan``; default: the Teesta half-car on a class A-B road)."""
    from vbi_cosim.core import presets
    from vbi_cosim.fmus import system_plan
    from vbi_cosim.fmus.build import ensure_specs

    from . import system
    if scenario is None:
        s = presets.teesta()
        scenario = dataclasses.replace(s, road=dataclasses.replace(s.road, road_class="A-B"))
    h = scenario.run.time_step
    vbi = system_plan.plan(scenario, "fmu")
    twins = ensure_specs(list({p.spec.name: p.spec for p in vbi.parts}.values()), fmu_dir,
                         quiet=True)
    out = {}
    with tempfile.TemporaryDirectory(prefix="vbi-bench-native-") as tmp:
        natives = system.build_fmus(scenario, tmp, "2")
        for part in vbi.parts:
            signals = _signals(part, vbi, scenario)
            outputs = [v.name for v in part.variables if v.kind == "output"]
            native = _cost(natives[part.name], part.parameters, signals, outputs, steps, h,
                           repeats)
            twin = _cost(twins[part.spec.name], part.parameters, signals, outputs, steps, h,
                         repeats)
            native_c = _c_cost(natives[part.name], 50 * steps, h, Path(tmp))
            twin_own = twin - (native - native_c)
            out[f"{part.spec.model} ({part.name})"] = {
                "native": native, "twin": twin, "native_c": native_c, "twin_own": twin_own,
                "ratio": twin_own / native_c}
    return out


def host_costs(steps: int = 4000) -> dict:
    """{host: CPU us per co-simulation step} of the default scenario's native SSP
    (``export-ssp --native``: Teesta, half-car, class A-B, h = 1 ms), ``steps``
    Jacobi steps from t = 0 in each host in this process, after a short warm-up
    run of the same host (imports, first loads): our master (``master.Execution``)
    recording every output (its default) and recording one, fmpy.ssp and libcosim
    (libcosimpy; left out where it is not installed). Each figure includes
    instantiation and initialisation, so it bounds the stepping cost from above;
    the FMUs' own share is the native C-host figures of :func:`step_costs`."""
    from vbi_cosim.core import presets
    from vbi_cosim.master.archive import safe_extract

    from .ssp import write_native_ssp
    s = presets.teesta()
    scenario = dataclasses.replace(s, road=dataclasses.replace(s.road, road_class="A-B"))
    h = scenario.run.time_step
    with tempfile.TemporaryDirectory(prefix="vbi-bench-hosts-") as tmp:
        tmp = Path(tmp)
        ssp = write_native_ssp(tmp / "native.ssp", scenario)
        runs = {"our master, every output recorded":
                lambda n, k: _run_ours(ssp, h, n, tmp / f"all{k}"),
                "our master, one output recorded":
                lambda n, k: _run_ours(ssp, h, n, tmp / f"one{k}",
                                       record=["bridge.midspan_deflection"]),
                "fmpy.ssp": lambda n, k: _run_fmpy_ssp(ssp, h, n)}
        try:
            import libcosimpy  # noqa: F401
            folder = safe_extract(ssp, tmp / "libcosim")
            runs["libcosim"] = lambda n, k: _run_libcosim(folder, h, n)
        except ImportError:
            pass
        out = {}
        for host, run in runs.items():
            run(50, "warm")
            out[host] = _host_cpu(lambda: run(steps, "timed"), steps)
    return out


def _host_cpu(run, steps: int) -> float:
    start = time.process_time()
    run()
    return (time.process_time() - start) / steps * 1e6


def _run_ours(ssp, h: float, steps: int, work: Path, record=None) -> None:
    from vbi_cosim.master.execution import Execution
    from vbi_cosim.master.ssp import load_ssp
    Execution(load_ssp(ssp, work), step=h, stop_time=steps * h, record=record).run()


def _run_fmpy_ssp(ssp, h: float, steps: int) -> None:
    from fmpy.ssp.simulation import simulate_ssp
    # its loop is `while time < stop_time` in floats: stop half a step early
    simulate_ssp(str(ssp), stop_time=(steps - 0.5) * h, step_size=h)


def _run_libcosim(folder: Path, h: float, steps: int) -> None:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(folder), int(round(h * 1e9)))
    execution.step(steps)
    execution.stop()


def main() -> int:
    """Print the step costs of the native FMUs of the default scenario beside their
    pythonfmu twins, and whether each native step is at least 20x cheaper than
    its twin's own cost (issue target)."""
    from vbi_cosim.bench import target
    print("us/step (CPU)          native via fmpy  pythonfmu via fmpy  native in C  "
          "pythonfmu own  own ratio")
    costs = step_costs()
    for model, c in costs.items():
        print(f"{model:22s} {c['native']:15.2f} {c['twin']:19.2f} {c['native_c']:12.3f} "
              f"{c['twin_own']:14.2f} {c['ratio']:10.0f}")
    for model, c in costs.items():
        print(f"{model}: native step {c['ratio']:.0f} x cheaper than its twin's own cost   "
              + target(">= 20 x", c["ratio"] >= 20.0))
    print("co-simulation of the native SSP (3 FMUs, Jacobi, h = 1 ms, 4000 steps with "
          "instantiation, after a warm-up run), CPU us per step:")
    hosts = host_costs()
    for host, us in hosts.items():
        print(f"  {host:34s} {us:8.1f}")
    fmus_own = sum(c["native_c"] for c in costs.values())
    ours = hosts["our master, one output recorded"] - fmus_own
    print(f"our master's own overhead (one output recorded, less the FMUs' {fmus_own:.1f} us): "
          f"{ours:.1f} us per step   " + target("<= 20 us", ours <= 20.0))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
