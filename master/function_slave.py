"""A stateless, direct-feedthrough slave computed by a Python function.

It feeds signals a script computes itself into the system (``outputs =
fn(inputs)``, evaluated whenever outputs are read), e.g. a measured input
interpolated at a position another slave outputs. It is a
:class:`master.slave.SlaveBase` (the same lifecycle as an FMU), declares every
output as depending on every input, has no parameters, and its state is its
input vector (rollback is free).
"""
from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from vbi_cosim.master.errors import CosimError
from vbi_cosim.master.model import ModelInfo, Variable
from vbi_cosim.master.slave import SlaveBase


class FunctionSlave(SlaveBase):
    """``outputs = fn(inputs)`` as a slave.

    Args:
        name: instance name.
        inputs: input names (values at the time of the next output read).
        outputs: output names.
        fn: maps the input vector (numpy, in ``inputs`` order) to the output vector.
        units: optional unit per variable name.
        start: initial input values (default 0).
    """

    def __init__(self, name: str, inputs: Sequence[str], outputs: Sequence[str],
                 fn: Callable[[np.ndarray], Sequence[float]], units: dict | None = None,
                 start: Sequence[float] | None = None):
        super().__init__(name)
        self.fn = fn
        units = units or {}
        variables = {}
        for i, n in enumerate(inputs):
            variables[n] = Variable(n, i, "Real", "input", "continuous", None, units.get(n, ""))
        for j, n in enumerate(outputs):
            variables[n] = Variable(n, len(inputs) + j, "Real", "output", "continuous", None,
                                    units.get(n, ""))
        self.info = ModelInfo(model_name=name, guid="", model_identifier=name,
                              variables=variables,
                              dependencies={n: tuple(inputs) for n in outputs},
                              can_get_set_state=True, can_serialize_state=False)
        self._u = np.array(start, dtype=float) if start is not None else np.zeros(len(inputs))
        self._n_in = len(inputs)

    def _outputs(self) -> np.ndarray:
        try:
            y = np.asarray(self.fn(self._u.copy()), dtype=float)
        except Exception as exc:  # noqa: BLE001 - one error path
            raise CosimError(self.name, "fmi2GetReal", self.time, f"{type(exc).__name__}: {exc}",
                             status="exception", log=list(self.log)) from exc
        return y

    def setup(self, start_time, stop_time=None, tolerance=None):
        self.time = start_time

    def _enter_initialization(self):
        pass

    def _exit_initialization(self):
        pass

    _TYPES = {"Real": "Real"}

    def _call(self, function, fn, *args):
        return fn(*args)

    def _typed_function(self, verb, kind):
        return self.set_real if verb == "Set" else (lambda vrs: list(self.get_real(vrs)))

    def set_real(self, vrs, values):
        for vr, v in zip(vrs, values):
            self._u[vr] = float(v)

    def get_real(self, vrs):
        y = None
        out = np.empty(len(vrs))
        for k, vr in enumerate(vrs):
            if vr < self._n_in:
                out[k] = self._u[vr]
            else:
                y = self._outputs() if y is None else y
                out[k] = y[vr - self._n_in]
        return out

    def real_reader(self, vrs, out: np.ndarray):
        """A function filling ``out`` with the values ``vrs`` (one evaluation of
        ``fn`` per call when any output is asked)."""
        vrs = np.asarray(vrs, dtype=np.intp)
        n_in = self._n_in
        if (vrs >= n_in).all():
            pick = vrs - n_in

            def read():
                out[:] = self._outputs()[pick]
            return read
        return lambda: out.__setitem__(slice(None), self.get_real(list(vrs)))

    def real_writer(self, vrs):
        """A function writing a vector to the inputs ``vrs``."""
        vrs = np.asarray(vrs, dtype=np.intp)
        if vrs.size and (vrs >= self._n_in).any():
            raise ValueError(f"{self.name}: only inputs can be written")

        def write(values):
            self._u[vrs] = values
        return write

    def do_step(self, t, h):
        self.time = t + h

    def get_state(self):
        return self._u.copy()

    def set_state(self, state):
        self._u = np.array(state, dtype=float)

    def free_state(self, state):
        pass

    def serialize_state(self, state) -> bytes:
        return np.asarray(state, dtype=float).tobytes()

    def _terminate(self):
        pass

    def _free(self):
        pass
