"""Open-loop drivers of one FMU: the same input signals into a native FMU and
into its pythonfmu twin (run in this process by the master's InProcessSlave),
outputs read after every step."""
from __future__ import annotations

import numpy as np


def drive(slave, parameters: dict, signals: dict, outputs, h: float, n: int, t0: float = 0.0):
    """Outputs (n + 1, len(outputs)) of ``slave`` (a master slave) driven by
    ``signals`` {input: f(t)}: set to f(t0) in initialisation, then to f(t + h)
    before each step from t (the FMUs take inputs as their values at the end of
    the step); row 0 at t0."""
    info = slave.info
    try:
        slave.setup(t0)
        slave.set_parameters(parameters)
        slave.enter_initialization()
        in_vrs = [info.variable(k).vr for k in signals]
        out_vrs = [info.variable(k).vr for k in outputs]
        slave.set_real(in_vrs, [f(t0) for f in signals.values()])
        slave.exit_initialization()
        rows = [slave.get_real(out_vrs)]
        for k in range(1, n + 1):
            slave.set_real(in_vrs, [f(t0 + k * h) for f in signals.values()])
            slave.do_step(t0 + (k - 1) * h, h)
            rows.append(slave.get_real(out_vrs))
        slave.terminate()
    finally:
        slave.free()
    return np.array(rows)


def native_slave(path, name="native"):
    from vbi_cosim.master.fmu_slaves import fmu_slave
    return fmu_slave(str(path), name)


def twin_slave(slave_class, name="twin", resources=None):
    from vbi_cosim.master.in_process import InProcessSlave
    return InProcessSlave(slave_class, name, resources=resources)


def outputs_of(variables):
    return [v.name for v in variables if v.kind == "output"]
