"""Read-only observers of an execution.

An observer is told when the run starts, after every macro step and when it
ends; it may read ``execution.time``, ``execution.step_index`` and
``execution.wiring.outputs`` but never calls a slave. Observers never change
the run. The outputs an observer reads are those it names in ``ports``
("component.variable"; None: every output): the master reads those and the
connections' sources, nothing else.
"""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from vbi_cosim.master.model import FLOAT_TYPES, INTEGER_TYPES
from vbi_cosim.core.results import Result  # the one result type, shared with the monolithic solver


class Observer:
    """Base observer: all hooks do nothing, it reads no output."""

    #: the outputs this observer reads ("component.variable"); None: every output
    ports: list | tuple | None = ()

    def started(self, execution) -> None:
        pass

    def stepped(self, execution) -> None:
        pass

    def finished(self, execution, error: Exception | None) -> None:
        pass


class TimeSeriesRecorder(Observer):
    """Records every output (or the given ``ports``, "component.variable") at
    every communication point (every ``decimation``-th, and always the last).

    Columns keep their variable's type: float64 for floats, int64 for integers
    and enumerations, bool for Booleans, objects (str / bytes) for String and
    Binary.
    """

    def __init__(self, ports=None, decimation: int = 1):
        self.ports = list(ports) if ports is not None else None
        self.decimation = int(decimation)
        self.t: list[float] = []
        self.rows: list[np.ndarray] = []
        self.text_rows: list[list] = []
        self.columns: list[str] = []
        self.units: dict[str, str] = {}
        self.types: dict[str, str] = {}
        self._pick: list[tuple[str, int]] = []

    def started(self, execution):
        w = execution.wiring
        numeric = {f"{n}.{v}": (n, i) for n in w.names for i, v in enumerate(w.out_names[n])}
        text = {f"{n}.{v}": (n, v) for n in w.names for v in w.text_names[n]}
        ports = self.ports if self.ports is not None else list(numeric) + list(text)
        missing = [p for p in ports if p not in numeric and p not in text]
        if missing:
            raise ValueError(f"cannot record {', '.join(missing)}: not an output")
        self._numeric = [p for p in ports if p in numeric]
        self._text = [p for p in ports if p in text]
        self.columns = self._numeric + self._text
        self._pick = [numeric[p] for p in self._numeric]
        self._text_pick = [text[p] for p in self._text]
        self._flat = np.array([w.flat_index(n, i) for n, i in self._pick], dtype=np.intp)
        for p in self.columns:
            comp, var = p.split(".", 1)
            variable = w.slaves[comp].info.variables[var]
            self.units[p], self.types[p] = variable.unit, variable.type
        self.t, self.rows, self.text_rows = [], [], []
        self._record(execution)

    def _record(self, execution):
        w = execution.wiring
        self.t.append(execution.time)
        self.rows.append(w.y[self._flat])     # a copy (fancy index)
        if self._text_pick:
            self.text_rows.append([w.text[n][v] for n, v in self._text_pick])

    def stepped(self, execution):
        if execution.step_index % self.decimation == 0 or execution.done:
            self._record(execution)

    def arrays(self) -> dict[str, np.ndarray]:
        """The recorded series by port, one entry per recorded time."""
        data = np.array(self.rows).reshape(len(self.rows), len(self._numeric))
        out = {}
        for j, p in enumerate(self._numeric):
            column, type_ = data[:, j], self.types[p]
            if type_ in INTEGER_TYPES:
                column = column.astype(np.int64)
            elif type_ == "Boolean":
                column = column.astype(bool)
            elif type_ not in FLOAT_TYPES:  # pragma: no cover - every numeric type is listed
                raise TypeError(type_)
            out[p] = column
        for j, p in enumerate(self._text):
            column = np.empty(len(self.text_rows), dtype=object)
            column[:] = [row[j] for row in self.text_rows]
            out[p] = column
        return {p: out[p] for p in self.columns}

    def to_csv(self, path: str | Path) -> Path:
        """Write ``t`` and the recorded series to a CSV file (units in the header)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(["t [s]"] + [f"{p} [{self.units.get(p, '')}]" for p in self.columns])
            arrays = self.arrays()
            for i, t in enumerate(self.t):
                writer.writerow([repr(t)] + [_cell(arrays[p][i], self.types[p])
                                             for p in self.columns])
        return path


def _cell(value, type_: str) -> str:
    """One CSV cell: floats by repr (round-trip exact), others as written."""
    if type_ in FLOAT_TYPES:
        return repr(float(value))
    if type_ == "Boolean":
        return "true" if value else "false"
    if type_ in INTEGER_TYPES:
        return str(int(value))
    if isinstance(value, bytes):
        return value.hex()
    return "" if value is None else str(value)


class ProgressBar(Observer):
    """A tqdm progress bar over the macro steps (off when ``enabled`` is False)."""

    def __init__(self, enabled: bool = True, **tqdm_options):
        self.enabled = enabled
        self.options = tqdm_options
        self._bar = None

    def started(self, execution):
        if self.enabled:
            from tqdm import tqdm
            self._bar = tqdm(total=execution.n_steps, unit="step",
                             desc=self.options.pop("desc", "co-simulation"), **self.options)

    def stepped(self, execution):
        if self._bar is not None:
            self._bar.update(1)

    def finished(self, execution, error):
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def build_result(recorder: TimeSeriesRecorder, execution, error: Exception | None) -> Result:
    """The shared Result from a recorder; incomplete (success False, status -1,
    message = the error) if the run failed; ended early (success True,
    status 1, message naming the slave and the time) on a termination
    request. ``info`` holds the run statistics."""
    info = dict(execution.statistics())
    request = getattr(execution, "terminated_by", None)
    if error is not None:
        info["error"] = {"component": getattr(error, "component", ""),
                         "function": getattr(error, "function", ""),
                         "time": getattr(error, "time", None),
                         "log": list(getattr(error, "log", []))}
        success, status, message = False, -1, str(error)
    elif request is not None:
        info["terminated_by"] = {"component": request.component, "function": request.function,
                                 "time": request.time}
        success, status = True, 1
        message = f"{request}; results up to and including t = {request.time:.9g} s"
    else:
        success, status, message = True, 0, "completed"
    if getattr(execution, "cleanup_errors", None):
        info["cleanup_errors"] = list(execution.cleanup_errors)
    arrays = recorder.arrays() if recorder.rows else {p: np.empty(0) for p in recorder.columns}
    return Result(np.array(recorder.t), arrays, recorder.units,
                  success=success, status=status, message=message, info=info)
