"""Step cost of the native FMUs against their pythonfmu twins, side by side.

:func:`step_costs` drives each FMU of a lone half-car scenario (HalfCarVehicle,
ModalBridge, RoadProfile) open loop, per communication step one SetReal of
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


def step_costs(scenario=None, steps: int = 2000, repeats: int = 3, fmu_dir=None) -> dict:
    """{model: {"native", "twin", "native_c", "twin_own", "ratio"}} (module
    docstring) for the FMUs of a lone half-car on the simple span (default:
    Teesta on a class A-B road)."""
    from vbi_cosim.core import presets
    from vbi_cosim.fmus import interface
    from vbi_cosim.fmus.build import ensure_fmus

    from . import system
    if scenario is None:
        s = presets.teesta()
        scenario = dataclasses.replace(s, road=dataclasses.replace(s.road, road_class="A-B"))
    if not system.is_half_car_system(scenario):
        raise ValueError("step_costs: a lone half-car on a simple span")
    h = scenario.run.time_step
    params = interface.scenario_parameters(scenario)
    twins = ensure_fmus(fmu_dir, quiet=True, start_values=interface.start_values(scenario))
    v, x0 = scenario.run.speed, -scenario.road.approach
    a = scenario.vehicle.wheelbase
    move = {"front": lambda t: x0 + v * t, "rear": lambda t: x0 + v * t - a}
    signals = {
        interface.VEHICLE: {"front_deck_deflection": lambda t: -1e-3,
                            "rear_deck_deflection": lambda t: -1e-3,
                            "front_road_elevation": lambda t: 1e-3,
                            "rear_road_elevation": lambda t: -1e-3},
        interface.BRIDGE: {"front_axle_position": move["front"],
                           "rear_axle_position": move["rear"],
                           "front_contact_force": lambda t: 5e4,
                           "rear_contact_force": lambda t: 1.3e5},
        interface.ROAD: {"front_axle_position": move["front"],
                         "rear_axle_position": move["rear"]}}
    out = {}
    with tempfile.TemporaryDirectory(prefix="vbi-bench-native-") as tmp:
        natives = system.build_fmus(scenario, tmp, "2")
        for component, model in interface.COMPONENTS.items():
            outputs = interface.names(model, "output")
            native = _cost(natives[component], params[component], signals[model], outputs,
                           steps, h, repeats)
            twin = _cost(twins[model], params[component], signals[model], outputs, steps, h,
                         repeats)
            native_c = _c_cost(natives[component], 50 * steps, h, Path(tmp))
            twin_own = twin - (native - native_c)
            out[model] = {"native": native, "twin": twin, "native_c": native_c,
                          "twin_own": twin_own, "ratio": twin_own / native_c}
    return out


if __name__ == "__main__":
    print("us/step (CPU)    native via fmpy  pythonfmu via fmpy  native in C  pythonfmu own"
          "  own ratio")
    for model, c in step_costs().items():
        print(f"{model:16s} {c['native']:15.2f} {c['twin']:19.2f} {c['native_c']:12.3f} "
              f"{c['twin_own']:14.2f} {c['ratio']:10.0f}")
