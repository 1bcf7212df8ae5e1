"""vbi-cosim's general FMI 2.0 / 3.0 co-simulation master.

Concerns kept apart as in libcosim: slaves (the interface :mod:`master.slave`;
:mod:`master.fmu_slaves`, :mod:`master.in_process`, :mod:`master.function_slave`;
model descriptions in :mod:`master.model`),
system structure (:mod:`master.system`, :mod:`master.ssp`), coupling
algorithms (:mod:`master.algorithms`, :mod:`master.extrapolation`,
:mod:`master.graph`, connections in :mod:`master.wiring`), observers
(:mod:`master.observers`) and the run loop (:mod:`master.execution`).
fmpy's and pythonfmu's internals are touched only in
:mod:`master.fmpy_adapter` and :mod:`master.pythonfmu_adapter`. Nothing here
knows about bridges: the VBI system is :mod:`master.vbi`, which imports this
package, never the reverse. Names are imported lazily so that the CLI stays fast.
Which instances are alive (for tests and debugging) is :mod:`master.diagnostics`,
not part of this API.
"""
from __future__ import annotations

import importlib

_EXPORTS = {
    "System": "vbi_cosim.master.system", "Component": "vbi_cosim.master.system", "Connection": "vbi_cosim.master.system",
    "Execution": "vbi_cosim.master.execution", "simulate": "vbi_cosim.master.execution",
    "Jacobi": "vbi_cosim.master.algorithms", "GaussSeidel": "vbi_cosim.master.algorithms",
    "Iterative": "vbi_cosim.master.algorithms",
    "FmuSlave": "vbi_cosim.master.fmu_slaves", "Fmu3Slave": "vbi_cosim.master.fmu_slaves",
    "fmu_slave": "vbi_cosim.master.fmu_slaves", "InProcessSlave": "vbi_cosim.master.in_process",
    "SlaveBase": "vbi_cosim.master.slave", "Slave": "vbi_cosim.master.slave",
    "FunctionSlave": "vbi_cosim.master.function_slave",
    "TimeSeriesRecorder": "vbi_cosim.master.observers", "ProgressBar": "vbi_cosim.master.observers",
    "Observer": "vbi_cosim.master.observers",
    "CosimError": "vbi_cosim.master.errors", "AlgebraicLoopError": "vbi_cosim.master.errors",
    "ConvergenceError": "vbi_cosim.master.errors", "TerminationRequest": "vbi_cosim.master.errors",
    "load_ssp": "vbi_cosim.master.ssp",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'vbi_cosim.master' has no attribute {name!r}")
