"""The result of a crossing, for every solver alike.

Shaped like scipy's ``OdeResult``: ``t`` [s], named arrays (attribute or item
access), ``success``, ``status``, ``message``. Each named array has a unit in
``units``; ``info`` holds the run's metadata (method, step, ...).
"""
from __future__ import annotations

import numpy as np

__all__ = ["Result"]


class Result:
    """Time series of one crossing; arrays have len(t) rows."""

    def __init__(self, t, arrays: dict, units: dict, success: bool = True,
                 status: int = 0, message: str = "completed", info: dict | None = None):
        self.t = np.asarray(t, dtype=float)
        self.arrays = {k: np.asarray(v) for k, v in arrays.items()}
        self.units = dict(units)
        self.success = success
        self.status = status
        self.message = message
        self.info = dict(info or {})
        for name, value in self.arrays.items():
            if value.shape[:1] != self.t.shape:
                raise ValueError(f"Result array {name!r} has {value.shape[0]} rows, "
                                 f"t has {self.t.size}")

    def __getattr__(self, name):
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(f"Result has no array {name!r}")

    def __getitem__(self, name):
        return self.arrays[name]

    def __contains__(self, name):
        return name in self.arrays

    def keys(self):
        return self.arrays.keys()

    def __repr__(self):
        return (f"Result(success={self.success}, message={self.message!r}, "
                f"t=[{self.t[0] if self.t.size else ''}..{self.t[-1] if self.t.size else ''}] "
                f"({self.t.size}), arrays={list(self.arrays)})")

    def head(self, n: int, message: str) -> "Result":
        """The first n rows, marked incomplete (a run that stopped early)."""
        return Result(self.t[:n], {k: v[:n] for k, v in self.arrays.items()}, self.units,
                      success=False, status=-1, message=message, info=self.info)

    def columns(self):
        """(header, 2-D array) of the scalar series, each header with its unit:
        ``t_s``, then e.g. ``midspan_displacement_m``, ``q1``, ..."""
        headers = ["t_s"]
        cols = [self.t]
        for name, value in self.arrays.items():
            unit = self.units.get(name, "")
            suffix = f"_{unit.replace('/', 'per').replace('^', '')}" if unit else ""
            if value.ndim == 1:
                headers.append(name + suffix)
                cols.append(value)
            else:
                for j in range(value.shape[1]):
                    headers.append(f"{name}{j + 1}{suffix}")
                    cols.append(value[:, j])
        return headers, np.column_stack(cols)
