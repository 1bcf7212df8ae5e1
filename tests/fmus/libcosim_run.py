"""Run an SSP in libcosim (the Open Simulation Platform's master, via libcosimpy).

A third-party check of the exported SSP: libcosim loads the SystemStructure.ssd,
instantiates the FMUs in this process (pythonfmu FMUs run inside this Python),
applies the parameter bindings and connections, and steps them with its fixed-step
Jacobi-type algorithm (all FMUs stepped from the same communication point with the
outputs of the previous one). libcosim counts time in integer nanoseconds.
"""
from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from vbi_cosim.master.archive import safe_extract

NS = 1_000_000_000


def run_ssp(ssp: str | Path, step: float, stop_time: float,
            signals: dict[str, tuple[str, str]] | None = None) -> dict[str, np.ndarray]:
    """Run ``ssp`` with communication step ``step`` [s] to ``stop_time`` [s].

    ``signals`` = {label: (component, variable)}; default
    (:func:`default_signals`): the bridge's midspan deflection and every contact
    force of the vehicles. Returns {"t": times [s],
    label: values} sampled after each step (the t = 0 values are not recorded).
    """
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    step_ns = int(round(step * NS))
    n_steps = int(round(stop_time / step))
    with tempfile.TemporaryDirectory(prefix="vbi-ssp-") as tmp:
        folder = safe_extract(ssp, Path(tmp) / "ssp")
        execution = CosimExecution.from_ssp_file(str(folder), step_ns)
        observer = CosimObserver.create_time_series(buffer_size=n_steps + 10)
        execution.add_observer(observer)
        signals = signals or default_signals(execution)
        index = {}
        for label, (comp, var) in signals.items():
            slave = execution.slave_index_from_instance_name(comp)
            if slave is None:
                raise ValueError(f"SSP {ssp}: no component {comp!r}")
            refs = {v.name.decode(): v.reference for v in execution.slave_variables(slave)}
            if var not in refs:
                raise ValueError(f"SSP {ssp}: component {comp!r} has no variable {var!r}")
            index[label] = (slave, refs[var])
            observer.start_time_series(slave, refs[var], CosimVariableType.REAL)
        execution.step(n_steps)
        out: dict[str, np.ndarray] = {}
        for label, (slave, ref) in index.items():
            times, steps, values = observer.time_series_real_samples(
                slave, ref, from_step=1, sample_count=n_steps)
            out.setdefault("t", np.asarray(times, dtype=float) / NS)
            out[label] = np.asarray(values, dtype=float)
        execution.stop()
        del execution
    return out


def default_signals(execution) -> dict[str, tuple[str, str]]:
    """{label: (component, variable)}: ``bridge.midspan_deflection`` and every
    ``*_contact_force`` output of the components named ``vehicle*``, labelled by
    the variable's name (one vehicle) or ``<component>_<variable>``."""
    from libcosimpy.CosimEnums import CosimVariableCausality
    out = {"midspan_deflection": ("bridge", "midspan_deflection")}
    vehicles = [s.name.decode() for s in execution.slave_infos()
                if s.name.decode().startswith("vehicle")]
    for comp in sorted(vehicles):
        slave = execution.slave_index_from_instance_name(comp)
        for v in execution.slave_variables(slave):
            name = v.name.decode()
            if name.endswith("_contact_force") \
                    and CosimVariableCausality(v.causality) == CosimVariableCausality.OUTPUT:
                out[name if vehicles == ["vehicle"] else f"{comp}_{name}"] = (comp, name)
    return out
