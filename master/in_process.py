"""A pythonfmu ``Fmi2Slave`` subclass run in this process, without the FMI layer.

:class:`InProcessSlave` calls the same Python methods the pythonfmu C wrapper
calls for each FMI call (so both give bit-identical numbers).
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from vbi_cosim.master import pythonfmu_adapter
from vbi_cosim.master.errors import CosimError
from vbi_cosim.master.model import read_slave_info
from vbi_cosim.master.slave import STATUS, SlaveBase

__all__ = ["InProcessSlave"]


class InProcessSlave(SlaveBase):
    """A pythonfmu ``Fmi2Slave`` subclass run directly in this process.

    Mirrors what the pythonfmu wrapper does for each FMI call: the same
    Python methods, ``do_step`` returning False -> status discard, a Python
    exception -> status fatal, log messages drained from ``log_queue``.

    Args:
        slave_class: the ``Fmi2Slave`` subclass.
        name: instance name.
        resources: the folder given to the slave as ``resources``.
    """

    def __init__(self, slave_class, name: str, *, resources: str | Path | None = None):
        super().__init__(name)
        self.slave_class = slave_class
        try:
            self._obj = slave_class(instance_name=name,
                                    resources=str(resources) if resources else None,
                                    visible=False)
            info = read_slave_info(self._obj)
        except Exception as exc:  # noqa: BLE001
            self._released()
            raise CosimError(name, "fmi2Instantiate", None, f"{type(exc).__name__}: {exc}",
                             status="fatal") from None
        self.info = dataclasses.replace(info, can_get_set_state=True, can_serialize_state=True)

    def _drain(self):
        queue = getattr(self._obj, "log_queue", None)
        if queue:
            for m in queue:
                status = getattr(m.status, "value", m.status)
                self.log.append(f"[{STATUS.get(status, status)}] {m.category}: {m.msg}"
                                .replace("\n", " | "))
            queue.clear()

    def _call(self, function: str, fn, *args):
        try:
            result = fn(*args)
        except Exception as exc:  # noqa: BLE001 - what the wrapper turns into fatal
            self._drain()
            self._fail(function, f"{type(exc).__name__}: {exc}", "fatal")
        self._drain()
        return result

    def setup(self, start_time, stop_time=None, tolerance=None):
        self.time = start_time
        self._call("fmi2SetupExperiment", self._obj.setup_experiment, start_time, stop_time, tolerance)

    def _enter_initialization(self):
        self._call("fmi2EnterInitializationMode", self._obj.enter_initialization_mode)

    def _exit_initialization(self):
        self._call("fmi2ExitInitializationMode", self._obj.exit_initialization_mode)

    def set_real(self, vrs, values):
        self._call("fmi2SetReal", self._obj.set_real, list(vrs), [float(v) for v in values])

    def get_real(self, vrs):
        return np.array(self._call("fmi2GetReal", self._obj.get_real, list(vrs)), dtype=float)

    def real_reader(self, vrs, out: np.ndarray):
        """A function reading the reals ``vrs`` into ``out`` (what the wrapper's
        fmi2GetReal does: the slave's ``get_real`` with a list of references)."""
        vrs = list(vrs)
        call, get = self._call, self._obj.get_real

        def read():
            out[:] = call("fmi2GetReal", get, vrs)
        return read

    def real_writer(self, vrs):
        """A function writing a vector to the reals ``vrs`` (as Python floats,
        like the wrapper's fmi2SetReal)."""
        vrs = list(vrs)
        call, put = self._call, self._obj.set_real
        return lambda values: call("fmi2SetReal", put, vrs, values.tolist())

    _TYPES = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer",
              "Boolean": "Boolean", "String": "String"}

    def _typed_function(self, verb, kind):
        return getattr(self._obj, f"{verb.lower()}_{kind.lower()}")

    def do_step(self, t, h):
        self.time = t
        ok = self._call("fmi2DoStep", self._obj.do_step, t, h)
        if ok is False:
            self._fail("fmi2DoStep", "returned discard", "discard")
        self.time = t + h

    def get_state(self):
        return self._call("fmi2GetFMUstate", pythonfmu_adapter.get_state, self._obj)

    def set_state(self, state):
        self._call("fmi2SetFMUstate", pythonfmu_adapter.set_state, self._obj, state)

    def free_state(self, state):
        pass

    def serialize_state(self, state) -> bytes:
        return self._call("fmi2SerializeFMUstate", pythonfmu_adapter.serialize_state,
                          self._obj, state)

    def deserialize_state(self, data: bytes):
        return self._call("fmi2DeSerializeFMUstate", pythonfmu_adapter.deserialize_state,
                          self._obj, data)

    def _terminate(self):
        self._call("fmi2Terminate", self._obj.terminate)

    def _free(self):
        self._obj = None
