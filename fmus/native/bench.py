"""Step cost of the native FMUs against their pythonfmu twins, side by side.

:func:`step_costs` drives each FMU of a lone half-car scenario (HalfCarVehicle,
ModalBridge, RoadProfile) open loop through the master's fmpy slave: per
communication step one SetReal of every input, one DoStep and one GetReal of
every output, the wheels moving at the run's speed -- what one co-simulation
step costs an FMU, host overhead included. CPU time per step [us], median of
``repeats`` runs; both kinds of FMU in the same run, so the ratio holds on a
loaded machine."""
from __future__ import annotations

import dataclasses
import statistics
import tempfile
import time


def _cost(path, parameters, signals, outputs, steps, h, repeats) -> float:
    from vbi_cosim.master.slave import fmu_slave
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


def step_costs(scenario=None, steps: int = 2000, repeats: int = 3, fmu_dir=None) -> dict:
    """{model: (native us/step, pythonfmu us/step, ratio)} for the FMUs of a lone
    half-car on the simple span (default: Teesta on a class A-B road)."""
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
            out[model] = (native, twin, twin / native)
    return out


if __name__ == "__main__":
    for model, (native, twin, ratio) in step_costs().items():
        print(f"{model:16s} native {native:8.1f} us/step   pythonfmu {twin:8.1f} us/step   "
              f"ratio {ratio:6.1f}")
