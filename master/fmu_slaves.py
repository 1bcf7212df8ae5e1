"""FMUs driven through fmpy: FMI 2.0 (:class:`FmuSlave`) and 3.0 (:class:`Fmu3Slave`).

Both extract their FMU (checked against path traversal), read its model
description, log through the FMU's logger callback and call fmpy's classes
through the one checked path of :class:`master.slave.SlaveBase`. The per-step
path (readers, writers, fmiXDoStep) calls the raw C functions with value
reference and value arrays prepared once (``master.fmpy_adapter``), checking
the status itself: what fmpy's wrappers do, without their per-call objects.
"""
from __future__ import annotations

import ctypes
import functools
from pathlib import Path

import numpy as np

from vbi_cosim.master import diagnostics, fmpy_adapter, pythonfmu_adapter
from vbi_cosim.master.errors import CosimError, TerminationRequest
from vbi_cosim.master.model import INTEGER_TYPES, ModelInfo, read_fmu_info
from vbi_cosim.master.slave import STATUS, SlaveBase

__all__ = ["Fmu3Slave", "FmuSlave", "fmu_slave"]

#: the C type of each FMI function suffix whose values the raw path reads/writes
_C_TYPES = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int,
            "Float64": ctypes.c_double, "Float32": ctypes.c_float,
            "Int8": ctypes.c_int8, "UInt8": ctypes.c_uint8, "Int16": ctypes.c_int16,
            "UInt16": ctypes.c_uint16, "Int32": ctypes.c_int32, "UInt32": ctypes.c_uint32,
            "Int64": ctypes.c_int64, "UInt64": ctypes.c_uint64}
_C_TYPES_FMI3 = {**_C_TYPES, "Boolean": ctypes.c_bool}


def _extract(path, unzip_dir):
    from vbi_cosim.master.archive import safe_extract
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such FMU: {path}")
    return path, safe_extract(path, unzip_dir)


class _FmuSlaveBase(SlaveBase):
    """Extraction, model description, log and the one checked call path of
    an FMU driven through fmpy."""

    def __init__(self, path, name, unzip_dir, info):
        super().__init__(name)
        self._owned_dir = None
        try:
            self.path, self.unzip_dir = _extract(path, unzip_dir)
            if unzip_dir is None:
                self._owned_dir = self.unzip_dir
            self.info = info if info is not None else read_fmu_info(self.unzip_dir)
        except BaseException:
            self._released()
            raise
        self._python_fmu = pythonfmu_adapter.is_pythonfmu(self.info.generation_tool)
        self._lines = 0      # log lines received in all, to find those of one call

    def _released(self):
        """No longer live, and the folder the slave extracted its FMU into (if it
        made one; an extraction into a folder given by the caller is the
        caller's) removed."""
        super()._released()
        from vbi_cosim.master.archive import remove_folder
        if self._owned_dir is not None:
            remove_folder(self._owned_dir)
            self._owned_dir = None

    def _log_line(self, status, category, message):
        cat = category.decode("utf-8", "replace") if category else ""
        msg = message.decode("utf-8", "replace") if message else ""
        self._lines += 1
        self.log.append(f"[{STATUS.get(status, status)}] {cat}: {msg}".replace("\n", " | "))

    def _call(self, function: str, fn, *args):
        logged = self._lines
        try:
            return fn(*args)
        except fmpy_adapter.call_exception() as exc:
            if self._python_fmu:
                pythonfmu_adapter.clear_python_error()
            status = STATUS.get(exc.status, str(exc.status))
            self._fail(function, f"returned {status}{self._said(logged)}", status)
        except Exception as exc:  # noqa: BLE001 - any other failure of the call
            self._fail(function, f"{type(exc).__name__}: {exc}", "exception")

    def _said(self, logged: int) -> str:
        """': <message>' of the last warning-or-worse line the FMU logged after
        its ``logged``-th line (what it said during the failed call), or ''."""
        new = min(self._lines - logged, len(self.log))
        for line in reversed(list(self.log)[len(self.log) - new:] if new else []):
            tag, _, rest = line.partition("] ")
            if tag[1:] in ("warning", "discard", "error", "fatal"):
                return ": " + rest.split(": ", 1)[-1]
        return ""

    def _status(self, function: str, status: int) -> None:
        """Raise through the one error path for a status above warning."""
        if status > 1:
            self._fail(function, f"returned {STATUS.get(status, status)}",
                       STATUS.get(status, str(status)))

    def _instantiate_failed(self, exc):
        try:
            self._fmu.freeLibrary()
        except Exception:  # noqa: BLE001 - the library may not have loaded
            pass
        self._released()
        raise CosimError(self.name, f"{self.api}Instantiate", None,
                         f"{type(exc).__name__}: {exc}", status="error",
                         log=list(self.log)) from None

    # -- state and termination: the same fmpy calls in FMI 2.0 and 3.0, under
    #    the names each version gives them (``_STATE_CALLS``)
    def _state_call(self, key: str, *args):
        name = self._STATE_CALLS[key]
        method = name[0].lower() + name[1:]
        return self._call(f"{self.api}{name}", getattr(self._fmu, method), *args)

    def get_state(self):
        return self._state_call("get")

    def set_state(self, state):
        self._state_call("set", state)

    def free_state(self, state):
        self._state_call("free", state)

    def serialize_state(self, state) -> bytes:
        return self._state_call("serialize", state)

    def deserialize_state(self, data: bytes):
        return self._state_call("deserialize", data)

    def _terminate(self):
        self._call(f"{self.api}Terminate", self._fmu.terminate)

    def _typed_function(self, verb, kind):
        return getattr(self._fmu, f"{verb.lower()}{kind}")

    # -- the per-step path: the raw C functions on arrays prepared once
    def _raw_access(self, verb: str, type: str, vrs):
        """(FMI function name, raw function, C value references, n) of one type."""
        kind = self._TYPES.get(type)
        if kind not in self._C_TYPES:
            raise CosimError(self.name, f"{self.api}{verb}", self.time,
                             f"variables of type {type} are not supported by this master")
        name = f"{self.api}{verb}{kind}"
        n = len(vrs)
        return name, fmpy_adapter.raw_function(self._fmu, name), (ctypes.c_uint * n)(*vrs), n

    def _raw_call(self, fn, c_vrs, n, values):
        """The raw call on the prepared arguments (FMI 3.0 adds nValues), as
        functools.partial (a C-level call, no Python frame of its own)."""
        if self.api == "fmi3":
            return functools.partial(fn, self._fmu.component, c_vrs, n, values, n)
        return functools.partial(fn, self._fmu.component, c_vrs, n, values)

    def real_reader(self, vrs, out: np.ndarray):
        """A function reading the double-precision reals ``vrs`` into ``out`` (a
        float64 array, contiguous) with one raw call and no per-call objects."""
        if out.dtype != np.float64 or not out.flags.c_contiguous:
            raise ValueError("real_reader needs a contiguous float64 output array")
        name, fn, c_vrs, n = self._raw_access("Get", self.info_float_type, vrs)
        call = self._raw_call(fn, c_vrs, n, out.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        status = self._status

        def read():
            code = call()
            if code:
                status(name, code)
        return read

    def real_writer(self, vrs):
        """A function writing a float64 vector to the reals ``vrs`` with one raw
        call (values copied into a preallocated array)."""
        name, fn, c_vrs, n = self._raw_access("Set", self.info_float_type, vrs)
        buf = np.zeros(n)
        call = self._raw_call(fn, c_vrs, n, buf.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        status = self._status

        def write(values):
            buf[:] = values
            code = call()
            if code:
                status(name, code)
        return write

    def value_reader(self, type, vrs, out: np.ndarray):
        """A function reading the numeric variables ``vrs`` of ``type`` into the
        float64 array ``out``: one raw call into a C array prepared once, then
        one conversion."""
        if type in ("Real", "Float64"):
            return self.real_reader(vrs, out)
        name, fn, c_vrs, n = self._raw_access("Get", type, vrs)
        buf = (self._C_TYPES[self._TYPES[type]] * n)()
        view = np.ctypeslib.as_array(buf)
        call = self._raw_call(fn, c_vrs, n, buf)
        status = self._status

        def read():
            code = call()
            if code:
                status(name, code)
            out[:] = view
        return read

    def value_writer(self, type, vrs):
        """A function writing a float vector to the numeric variables ``vrs`` of
        ``type`` with one raw call (integers the nearest, halves to even;
        Booleans true where non-zero; Float32 rounded to it)."""
        if type in ("Real", "Float64"):
            return self.real_writer(vrs)
        name, fn, c_vrs, n = self._raw_access("Set", type, vrs)
        buf = (self._C_TYPES[self._TYPES[type]] * n)()
        view = np.ctypeslib.as_array(buf)
        call = self._raw_call(fn, c_vrs, n, buf)
        status = self._status
        cast = (np.rint if type in INTEGER_TYPES else
                (lambda v: np.not_equal(v, 0.0)) if type == "Boolean" else np.asarray)

        def write(values):
            view[:] = cast(values)
            code = call()
            if code:
                status(name, code)
        return write


class FmuSlave(_FmuSlaveBase):
    """An FMI 2.0 co-simulation FMU driven through fmpy's ``FMU2Slave``.

    Args:
        path: the ``.fmu`` file.
        name: instance name (unique in a system).
        unzip_dir: folder the FMU is (or is to be) extracted into; the archive
            is checked against path traversal before extraction.
        logging_on: ask the FMU to log all categories.
        info: the FMU's already read :class:`ModelInfo` (read again if None).

    Raises CosimError (function fmi2Instantiate) if the library does not load
    or the instance is not created.
    """

    api = "fmi2"
    _TYPES = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer",
              "Boolean": "Boolean", "String": "String"}
    _C_TYPES = _C_TYPES

    def __init__(self, path: str | Path, name: str, *, unzip_dir: str | Path | None = None,
                 logging_on: bool = True, info: ModelInfo | None = None):
        super().__init__(path, name, unzip_dir, info)
        from fmpy import calloc, free
        from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE,
                               fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                               fmi2CallbackLoggerTYPE)

        def logger(env, instance, status, category, message):
            self._log_line(status, category, message)

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._callbacks = callbacks  # keep the ctypes callbacks alive
        self._fmu = None
        try:
            self._fmu = FMU2Slave(guid=self.info.guid, unzipDirectory=str(self.unzip_dir),
                                  modelIdentifier=self.info.model_identifier, instanceName=name)
            self._fmu.instantiate(callbacks=callbacks, loggingOn=logging_on)
        except Exception as exc:  # noqa: BLE001 - fmpy raises a bare Exception here
            if self._fmu is None:
                self._released()
                raise CosimError(name, "fmi2Instantiate", None, f"{type(exc).__name__}: {exc}",
                                 status="error") from None
            self._instantiate_failed(exc)
        if self._python_fmu:
            pythonfmu_adapter.release_guard_first(
                self.unzip_dir / "binaries" / "linux64" / f"{self.info.model_identifier}.so")
        self._do_step = fmpy_adapter.raw_function(self._fmu, "fmi2DoStep")

    def setup(self, start_time, stop_time=None, tolerance=None):
        self.time = start_time
        self._call("fmi2SetupExperiment", self._fmu.setupExperiment, tolerance, start_time, stop_time)

    def _enter_initialization(self):
        self._call("fmi2EnterInitializationMode", self._fmu.enterInitializationMode)

    def _exit_initialization(self):
        self._call("fmi2ExitInitializationMode", self._fmu.exitInitializationMode)

    def do_step(self, t, h):
        self.time = t
        code = self._do_step(self._fmu.component, t, h, 1)
        if code:
            if code == 2:
                self._discarded(t, h)
            self._status("fmi2DoStep", code)
        self.time = t + h

    def _discarded(self, t, h):
        """After fmi2Discard: a termination request if fmi2Terminated is true
        (FMI 2.0, 4.2.3), then at lastSuccessfulTime if the FMU gives it.
        Not for PythonFMU FMUs, whose answer is true after every discard
        (see :func:`master.pythonfmu_adapter.discard_is_failure`)."""
        if self._python_fmu and pythonfmu_adapter.discard_is_failure():
            return
        code, terminated = fmpy_adapter.fmi2_boolean_status(self._fmu, fmpy_adapter.FMI2_TERMINATED)
        if code > 1 or not terminated:
            return
        code, last = fmpy_adapter.fmi2_real_status(self._fmu,
                                                   fmpy_adapter.FMI2_LAST_SUCCESSFUL_TIME)
        known = code <= 1
        self.time = last if known else t + h
        raise TerminationRequest(self.name, "fmi2DoStep", self.time,
                                 "fmi2DoStep returned discard with fmi2Terminated; "
                                 + ("fmi2LastSuccessfulTime" if known else
                                    "no fmi2LastSuccessfulTime, end of the step"))

    _STATE_CALLS = {"get": "GetFMUstate", "set": "SetFMUstate", "free": "FreeFMUstate",
                    "serialize": "SerializeFMUstate", "deserialize": "DeSerializeFMUstate"}

    def _free(self):
        """fmi2FreeInstance, then unload the library.

        PythonFMU 0.7 FMUs (run inside this interpreter) get two exceptions,
        both reproduced here (fatal doStep from a Python exception, then
        free, then gc.collect -> segfault): their library is never unloaded,
        and after a *fatal* status (a Python exception inside the FMU) their
        fmi2FreeInstance is withheld -- it corrupts the interpreter. Such an
        instance is dead (FMI allows no call after fatal but free) and is
        listed by :func:`master.diagnostics.withheld_instances`.
        """
        if self._python_fmu and self.failed == "fatal":
            diagnostics.withhold(self.name)
            return
        try:
            self._fmu.fmi2FreeInstance(self._fmu.component)
            if not self._python_fmu:
                self._fmu.freeLibrary()
        except Exception as exc:  # noqa: BLE001
            self._fail("fmi2FreeInstance", f"{type(exc).__name__}: {exc}", "exception")


class Fmu3Slave(_FmuSlaveBase):
    """An FMI 3.0 co-simulation FMU driven through fmpy's ``FMU3Slave``.

    Instantiated without event mode and without early return; scalar
    variables of every FMI 3.0 type but Clock (Binary as fmpy supports it);
    state get/set/serialise when the FMU declares it. Arguments as
    :class:`FmuSlave`.
    """

    api = "fmi3"
    _TYPES = {t: t for t in ("Float64", "Float32", "Int8", "UInt8", "Int16", "UInt16", "Int32",
                             "UInt32", "Int64", "UInt64", "Boolean", "String", "Binary")}
    _TYPES["Enumeration"] = "Int64"
    _C_TYPES = _C_TYPES_FMI3

    def __init__(self, path: str | Path, name: str, *, unzip_dir: str | Path | None = None,
                 logging_on: bool = True, info: ModelInfo | None = None):
        super().__init__(path, name, unzip_dir, info)
        from fmpy.fmi3 import FMU3Slave
        self._experiment = (None, 0.0, None)
        self._fmu = None
        try:
            self._fmu = FMU3Slave(guid=self.info.guid, unzipDirectory=str(self.unzip_dir),
                                  modelIdentifier=self.info.model_identifier, instanceName=name)
            self._fmu.instantiate(loggingOn=logging_on, logMessage=self._logger)
        except Exception as exc:  # noqa: BLE001 - fmpy raises a bare Exception here
            if self._fmu is None:
                self._released()
                raise CosimError(name, "fmi3InstantiateCoSimulation", None,
                                 f"{type(exc).__name__}: {exc}", status="error") from None
            self._instantiate_failed(exc)

    def _logger(self, env, status, category, message):
        self._log_line(status, category, message)

    def setup(self, start_time, stop_time=None, tolerance=None):
        """FMI 3.0 has no fmi3SetupExperiment: the values go to
        fmi3EnterInitializationMode."""
        self.time = start_time
        self._experiment = (tolerance, float(start_time), stop_time)

    def _enter_initialization(self):
        tol, start, stop = self._experiment
        self._call("fmi3EnterInitializationMode", self._fmu.enterInitializationMode, tol, start, stop)

    def _exit_initialization(self):
        self._call("fmi3ExitInitializationMode", self._fmu.exitInitializationMode)

    def do_step(self, t, h):
        self.time = t
        try:
            code, _event, terminate, _early, last = fmpy_adapter.fmi3_do_step(self._fmu, t, h)
        except Exception as exc:  # noqa: BLE001
            self._fail("fmi3DoStep", f"{type(exc).__name__}: {exc}", "exception")
        if terminate and code <= 2:
            self.time = last
            raise TerminationRequest(self.name, "fmi3DoStep", last,
                                     f"fmi3DoStep returned {STATUS[code]} with terminateSimulation")
        if code:
            self._status("fmi3DoStep", code)
        self.time = t + h

    _STATE_CALLS = {"get": "GetFMUState", "set": "SetFMUState", "free": "FreeFMUState",
                    "serialize": "SerializeFMUState", "deserialize": "DeserializeFMUState"}

    def _free(self):
        try:
            self._fmu.fmi3FreeInstance(self._fmu.component)
            self._fmu.freeLibrary()
        except Exception as exc:  # noqa: BLE001
            self._fail("fmi3FreeInstance", f"{type(exc).__name__}: {exc}", "exception")


def fmu_slave(path, name: str, *, unzip_dir=None, info: ModelInfo | None = None):
    """The slave of an FMU file, FMI 2.0 or 3.0 by its model description."""
    info = info if info is not None else read_fmu_info(path)
    cls = Fmu3Slave if info.fmi_version.startswith("3") else FmuSlave
    return cls(path, name, unzip_dir=unzip_dir, info=info)
