"""Input extrapolation on the fixed communication grid.

The value an input gets for the step t_n -> t_{n+1} is predicted from the
source output at the last communication points y_n, y_{n-1}, y_{n-2}
(equidistant, so the Lagrange weights are constants):

    constant  (order 0): y_n                      error O(h)
    linear    (order 1): 2 y_n - y_{n-1}          error O(h^2)
    quadratic (order 2): 3 y_n - 3 y_{n-1} + y_{n-2}   error O(h^3)

With fewer points in the history (start-up) the order drops to what is
available. The global coupling error of a non-iterative scheme is then
O(h^(p+1)) for order p, provided the interface signals start smoothly (for a
system starting at rest the start-up steps do not lower the order).
"""
from __future__ import annotations

import numpy as np

ORDERS = {"constant": 0, "linear": 1, "quadratic": 2}
_WEIGHTS = {0: (1.0,), 1: (2.0, -1.0), 2: (3.0, -3.0, 1.0)}


def order_of(name: str) -> int:
    try:
        return ORDERS[name]
    except KeyError:
        raise ValueError(f"extrapolation {name!r} is not one of {', '.join(ORDERS)}") from None


class Extrapolator:
    """History of a vector of interface values, one entry per communication point.

    The history is a preallocated ring of three rows (a push writes one row);
    ``predict`` is a fixed combination of the newest rows (same arithmetic, in
    the same order, as ``sum(w_k y_k)`` over the Lagrange weights).

    Args:
        orders: extrapolation order (0, 1, 2) per component of the vector.
    """

    def __init__(self, orders):
        self.orders = np.asarray(orders, dtype=int)
        self._h = np.zeros((3, self.orders.size))
        self._count = 0
        self._newest = 0          # the ring row of the newest point
        self._groups = [(int(p), self.orders == p) for p in np.unique(self.orders)]
        self._uniform = len(self._groups) <= 1

    def _row(self, k: int) -> np.ndarray:
        """The k-th newest point (k = 0, 1, 2), a view."""
        return self._h[(self._newest - k) % 3]

    @property
    def history(self) -> list[np.ndarray]:
        """The recorded points, newest first (at most 3)."""
        return [self._row(k).copy() for k in range(self._count)]

    def push(self, values) -> None:
        """Record the values at the newest communication point."""
        self._newest = (self._newest + 1) % 3
        self._h[self._newest] = values
        self._count = min(self._count + 1, 3)

    def push_from(self, source: np.ndarray, index: np.ndarray) -> None:
        """``push(source[index])`` without the intermediate array."""
        self._newest = (self._newest + 1) % 3
        source.take(index, out=self._h[self._newest])
        self._count = min(self._count + 1, 3)

    def _combine(self, q: int, mask=None) -> np.ndarray:
        rows = [self._row(k) if mask is None else self._row(k)[mask] for k in range(q + 1)]
        if q == 0:
            return rows[0].copy()
        w = _WEIGHTS[q]
        acc = w[0] * rows[0]
        acc += w[1] * rows[1]
        if q == 2:
            acc += w[2] * rows[2]
        return acc

    def predict(self) -> np.ndarray:
        """Values extrapolated one step ahead (a new array)."""
        if not self._count:
            raise RuntimeError("extrapolation without any history")
        available = self._count - 1
        if self._uniform:
            p = self._groups[0][0] if self._groups else 0
            return self._combine(min(p, available))
        out = np.empty(self.orders.size)
        for p, mask in self._groups:
            out[mask] = self._combine(min(p, available), mask)
        return out
