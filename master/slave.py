"""The slave interface: what the master calls on one running model instance.

A :class:`Slave` is one model instance as the master sees it: FMI
co-simulation calls, typed value access and vector readers and writers
prepared once for the per-step path. :class:`SlaveBase` is what every
implementation shares: the log, the lifecycle state, typed access through one
checked call path, parameters, and terminate/free following the FMI state
machine. The implementations: FMUs through fmpy (:mod:`master.fmu_slaves`), a
pythonfmu class run in this process (:mod:`master.in_process`) and a Python
function (:mod:`master.function_slave`).

Every call goes through one checked path (``_call``) that raises
:class:`master.errors.CosimError` naming the component, the FMI function, the
communication time and the slave's log lines. A termination request of the
slave raises :class:`master.errors.TerminationRequest` from :meth:`do_step`.

The FMI state machine is followed on every path: ``terminate`` calls
fmi2Terminate / fmi3Terminate only in step mode (after a successful
initialisation and unless a call returned error or fatal, after which FMI
allows only freeing), ``free`` always frees the instance once.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from collections import deque
from typing import Protocol, Sequence, runtime_checkable

import numpy as np

from vbi_cosim.master import diagnostics
from vbi_cosim.master.errors import CosimError
from vbi_cosim.master.model import FLOAT_TYPES, ModelInfo

STATUS = {0: "ok", 1: "warning", 2: "discard", 3: "error", 4: "fatal", 5: "pending"}
_LOG_LINES = 200


@runtime_checkable
class Slave(Protocol):
    """One model instance driven by the master.

    Call order: ``setup`` -> ``set_parameters`` -> ``enter_initialization`` ->
    ``exit_initialization`` -> ``do_step`` ... -> ``close`` (``terminate``
    then ``free``; ``free`` is also valid in any state). Times in seconds;
    ``vrs`` are value references (sequence of int); values are SI numbers as
    in the model description. Every method raises
    :class:`master.errors.CosimError` on failure; ``do_step`` raises
    :class:`master.errors.TerminationRequest` when the model asks to stop.
    ``type`` names are the model description's (``"Real"``, ``"Int32"`` ...).

    The per-step path: ``real_reader(vrs, out)`` / ``value_reader(type, vrs,
    out)`` return a function of no argument that fills the float64 array
    ``out`` with the variables ``vrs`` (of one numeric type); ``real_writer(vrs)``
    / ``value_writer(type, vrs)`` return a function that writes a float64
    vector to them (integers rounded to the nearest, Booleans true where
    non-zero). Everything that can be prepared is prepared when they are made.
    """
    name: str
    info: ModelInfo
    log: Sequence[str]

    def setup(self, start_time: float, stop_time: float | None = None,
              tolerance: float | None = None) -> None: ...
    def set_parameters(self, values: dict) -> None: ...
    def enter_initialization(self) -> None: ...
    def exit_initialization(self) -> None: ...
    def set_real(self, vrs: Sequence[int], values: Sequence[float]) -> None: ...
    def get_real(self, vrs: Sequence[int]) -> np.ndarray: ...
    def set_values(self, type: str, vrs: Sequence[int], values: Sequence) -> None: ...
    def get_values(self, type: str, vrs: Sequence[int]) -> list: ...
    def real_reader(self, vrs: Sequence[int], out: np.ndarray): ...
    def real_writer(self, vrs: Sequence[int]): ...
    def value_reader(self, type: str, vrs: Sequence[int], out: np.ndarray): ...
    def value_writer(self, type: str, vrs: Sequence[int]): ...
    def do_step(self, t: float, h: float) -> None: ...
    def get_state(self) -> object: ...
    def set_state(self, state: object) -> None: ...
    def free_state(self, state: object) -> None: ...
    def serialize_state(self, state: object) -> bytes: ...
    def terminate(self) -> None: ...
    def free(self) -> None: ...
    def close(self) -> None: ...


def cast_values(type_: str, values) -> list:
    """Float values as the Python values of a numeric FMI type: bool for
    Boolean (non-zero is true), float for the float types, the nearest int
    (halves to even) for the integer types."""
    if type_ == "Boolean":
        return [bool(v) for v in values]
    if type_ in FLOAT_TYPES:
        return [float(v) for v in values]
    return [int(round(v)) for v in values]


class SlaveBase(ABC):
    """What every slave shares: the log, the time, the lifecycle state, typed
    access and parameters, vector readers and writers over them by default, and
    terminate/free following the FMI state machine. Subclasses implement the
    FMI calls: ``_typed_function(verb, kind)`` gives the callable that gets
    ("Get") or sets ("Set") variables of ``kind``, a value of ``_TYPES`` (the
    model description's type name -> the FMI function suffix)."""

    #: prefix of the FMI function names in messages ("fmi2", "fmi3")
    api = "fmi2"
    #: model description type -> FMI function suffix (fmiXGet<suffix>)
    _TYPES: dict = {}

    def __init__(self, name: str):
        self.name = name
        self.log: deque[str] = deque(maxlen=_LOG_LINES)
        self.time: float | None = None  # communication time of the last call
        #: "instantiated", "initialising", "stepping", "terminated" or "freed"
        self.state = "instantiated"
        #: "error" or "fatal" once a call returned it (then only free is allowed)
        self.failed: str | None = None
        diagnostics.register(self)

    def _fail(self, function: str, detail: str, status: str, time=None):
        if status in ("error", "fatal"):
            self.failed = self.failed or status
        raise CosimError(self.name, function, self.time if time is None else time,
                         detail, status=status, log=list(self.log))

    # -- the FMI calls of each kind of slave
    @abstractmethod
    def _call(self, function: str, fn, *args): ...

    @abstractmethod
    def _typed_function(self, verb: str, kind: str): ...

    @abstractmethod
    def _enter_initialization(self) -> None: ...

    @abstractmethod
    def _exit_initialization(self) -> None: ...

    @abstractmethod
    def _terminate(self) -> None: ...

    @abstractmethod
    def _free(self) -> None: ...

    # -- typed access: one path for every kind of slave
    def _accessor(self, verb: str, type: str):
        """(FMI function name, callable) getting or setting variables of ``type``."""
        kind = self._TYPES.get(type)
        if kind is None:
            raise CosimError(self.name, f"{self.api}{verb}", self.time,
                             f"variables of type {type} are not supported by this slave")
        return f"{self.api}{verb}{kind}", self._typed_function(verb, kind)

    def _set_typed(self, type: str, vrs: list, values: list) -> None:
        name, fn = self._accessor("Set", type)
        self._call(name, fn, vrs, values)

    def _get_typed(self, type: str, vrs: list) -> list:
        name, fn = self._accessor("Get", type)
        return self._call(name, fn, vrs)

    # -- lifecycle
    def enter_initialization(self) -> None:
        self._enter_initialization()
        self.state = "initialising"

    def exit_initialization(self) -> None:
        self._exit_initialization()
        self.state = "stepping"

    def set_values(self, type: str, vrs, values) -> None:
        """Set variables of one type (model description's type name)."""
        self._set_typed(type, list(vrs), list(values))

    def get_values(self, type: str, vrs) -> list:
        """Get variables of one type (model description's type name)."""
        values = self._get_typed(type, list(vrs))
        if type == "String":
            values = [v.decode("utf-8", "replace") if isinstance(v, bytes) else v
                      for v in values]
        return list(values)

    def set_real(self, vrs, values) -> None:
        self._set_typed(self.info_float_type, list(vrs), [float(v) for v in values])

    def get_real(self, vrs) -> np.ndarray:
        return np.array(self._get_typed(self.info_float_type, list(vrs)), dtype=float)

    @property
    def info_float_type(self) -> str:
        return "Float64" if self.api == "fmi3" else "Real"

    def real_reader(self, vrs, out: np.ndarray):
        """A function reading the double-precision reals ``vrs`` into ``out``."""
        vrs = list(vrs)

        def read():
            out[:] = self.get_real(vrs)
        return read

    def real_writer(self, vrs):
        """A function writing a float vector to the double-precision reals ``vrs``."""
        vrs = list(vrs)
        return lambda values: self.set_real(vrs, values)

    def value_reader(self, type: str, vrs, out: np.ndarray):
        """A function reading the numeric variables ``vrs`` of ``type`` into the
        float64 array ``out``."""
        vrs = list(vrs)
        name, fn = self._accessor("Get", type)
        call = self._call

        def read():
            out[:] = call(name, fn, vrs)
        return read

    def value_writer(self, type: str, vrs):
        """A function writing a float vector to the numeric variables ``vrs`` of
        ``type`` (see :func:`cast_values`)."""
        vrs = list(vrs)
        name, fn = self._accessor("Set", type)
        call = self._call
        return lambda values: call(name, fn, vrs, cast_values(type, values))

    def set_parameters(self, values: dict) -> None:
        """Set start values / parameters by variable name (before
        initialisation), each coerced to its type and checked against its
        declared bounds and variability (ValueError naming it)."""
        by_type: dict[str, tuple[list, list]] = {}
        for name, value in self.info.check_parameters(values).items():
            var = self.info.variable(name)
            vrs, vals = by_type.setdefault(var.type, ([], []))
            vrs.append(var.vr)
            vals.append(value)
        for type_, (vrs, vals) in by_type.items():
            self._set_typed(type_, vrs, vals)

    def terminate(self) -> None:
        """fmiXTerminate, only in step mode and not after error/fatal (the FMI
        state machine allows it nowhere else); idempotent."""
        if self.state != "stepping" or self.failed:
            return
        self.state = "terminated"
        self._terminate()

    def free(self) -> None:
        """fmiXFreeInstance; idempotent, always releases the instance and what
        the slave made for itself (see :meth:`_released`)."""
        if self.state == "freed":
            return
        self.state = "freed"
        try:
            self._free()
        finally:
            self._released()

    def _released(self) -> None:
        """The instance is gone: no longer live (an FMU slave also removes the
        folder it extracted its FMU into)."""
        self.state = "freed"
        diagnostics.unregister(self)

    def close(self) -> None:
        """terminate() then free(), the latter even if the former fails."""
        try:
            self.terminate()
        finally:
            self.free()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
