"""The master's own cost per step, beside a plain fmpy loop doing the same exchanges.

Three instances of one FMI 2.0 co-simulation FMU in a chain A -> B -> C, two
connections between neighbours (a Real and an Integer: four in all), step
h = 1 ms: our master (Jacobi; recording one variable, and every output) and a
plain loop over fmpy's ``FMU2Slave`` (per step: get and set each connected
value, step each FMU). Both drive the same binaries, so the difference is the
master's overhead. The runs are interleaved, CPU time of this process, medians.

Run as ``python -m vbi_cosim.master.overhead_bench FMU REAL_OUT REAL_IN INT_OUT
INT_IN``: prints one JSON object {"plain": us, "one": us, "all": us, "steps": n}
(microseconds per step). ``vbi-cosim bench`` runs it in a subprocess (the
physics package does not import the master).
"""
from __future__ import annotations

import json
import statistics
import sys
import time

STEP = 1e-3
STEPS = 2000
NAMES = ("A", "B", "C")


def chain(fmu, ports):
    """The System of the chain; ``ports`` = (real out, real in, int out, int in)."""
    from vbi_cosim.master import System
    real_out, real_in, int_out, int_in = ports
    system = System()
    for name in NAMES:
        system = system.add(name, fmu)
    for a, b in zip(NAMES, NAMES[1:]):
        system = system.connect(f"{a}.{real_out}", f"{b}.{real_in}")
        system = system.connect(f"{a}.{int_out}", f"{b}.{int_in}")
    return system


def ours(fmu, ports, record, steps: int = STEPS) -> float:
    """CPU seconds per step of our master's time loop (Jacobi)."""
    from vbi_cosim.master import Execution
    execution = Execution(chain(fmu, ports), step=STEP, stop_time=steps * STEP,
                          record=record)
    timer = _LoopTimer()
    execution.observers.append(timer)
    result = execution.run()
    if not result.success:
        raise RuntimeError(result.message)
    return timer.cpu / steps


class _LoopTimer:
    """Observer: the CPU time between the first and the last step."""

    ports = ()

    def started(self, execution):
        self._begin = time.process_time()

    def stepped(self, execution):
        if execution.done:
            self.cpu = time.process_time() - self._begin

    def finished(self, execution, error):
        pass


def plain(fmu, ports, steps: int = STEPS) -> float:
    """CPU seconds per step of a plain fmpy ``FMU2Slave`` loop, same exchanges."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(fmu))
    folder = extract(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    real_out, real_in, int_out, int_in = ([vr[p]] for p in ports)
    fmus = []
    for name in NAMES:
        f = FMU2Slave(guid=md.guid, unzipDirectory=folder,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        f.instantiate()
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.exitInitializationMode()
        fmus.append(f)
    pairs = list(zip(fmus, fmus[1:]))
    begin = time.process_time()
    for n in range(steps):
        t = n * STEP
        for a, b in pairs:
            b.setReal(real_in, a.getReal(real_out))
            b.setInteger(int_in, a.getInteger(int_out))
        for f in fmus:
            f.doStep(t, STEP)
    cpu = time.process_time() - begin
    for f in fmus:
        f.terminate()
        f.freeInstance()
    return cpu / steps


def measure(fmu, ports, repeat: int = 5) -> dict:
    """Medians of interleaved runs, microseconds per step: {"plain", "one", "all"}."""
    runs = {"plain": lambda: plain(fmu, ports),
            "one": lambda: ours(fmu, ports, [f"C.{ports[0]}"]),
            "all": lambda: ours(fmu, ports, None)}
    for fn in runs.values():
        fn()
    samples = {k: [] for k in runs}
    keys = list(runs)
    for i in range(repeat):
        for k in keys[i % 3:] + keys[:i % 3]:
            samples[k].append(runs[k]() * 1e6)
    return {**{k: statistics.median(v) for k, v in samples.items()}, "steps": STEPS}


if __name__ == "__main__":                              # pragma: no cover - a subprocess
    path, *names = sys.argv[1:]
    repeat = 3 if "--quick" in names else 5
    names = [n for n in names if n != "--quick"]
    print(json.dumps(measure(path, tuple(names), repeat)))
