"""How the bench measures and marks: medians of repeated runs (wall clock and this
process's CPU time), interleaved runs whose ratios survive a changing load, the
co-simulation loop timer, the machine header and the met / MISSED marks."""
from __future__ import annotations

import dataclasses
import os
import platform
import resource
import statistics
import subprocess
import time
from importlib import metadata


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


def target(text: str, met: bool) -> str:
    """A target beside its figure, marked met or MISSED."""
    return f"(target: {text}: {'met' if met else 'MISSED'})"
