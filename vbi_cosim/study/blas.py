"""The thread count of the OpenBLAS libraries numpy and scipy load: the one adapter
to OpenBLAS's C API (``<prefix>openblas_{get,set}_num_threads<suffix>``), used to
run the study's cases with single-threaded BLAS.

Why: the study runs one case per worker process, as many processes as cores. The
batched solver's products are mid-sized (an 8-DOF truck convoy of four on ten modes:
133 x 85 by 85 x 185), where OpenBLAS threads a product, and threaded products in
every worker oversubscribe the cores: measured on 2 cores (load ~5), composing the
step operators of that case took 177-434 ms per 64 steps with OpenBLAS's threads
and 15 ms with one (``OPENBLAS_NUM_THREADS=1``), the whole case 17 s against ~2 s.

Linux: the libraries are found in ``/proc/self/maps``; elsewhere nothing is changed
(``set_threads`` returns {}). ``tests/study/test_blas.py`` fails if the symbols
change.
"""
from __future__ import annotations

import ctypes
from contextlib import contextmanager

__all__ = ["get_threads", "set_threads", "single_threaded"]

_NAMES = ("scipy_openblas{}_num_threads64_", "scipy_openblas{}_num_threads",
          "openblas{}_num_threads64_", "openblas{}_num_threads")
"""The names of the getter/setter in the OpenBLAS builds numpy and scipy ship
(scipy-openblas, 64- and 32-bit integers) and in a system OpenBLAS."""


def _libraries() -> dict:
    """{path: (get, set)} of the OpenBLAS libraries loaded in this process."""
    try:
        with open("/proc/self/maps", encoding="utf-8") as f:
            paths = sorted({line.split()[-1] for line in f
                            if "openblas" in line.lower() and ".so" in line})
    except OSError:
        return {}
    out = {}
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for name in _NAMES:
            get = getattr(lib, name.format("_get"), None)
            put = getattr(lib, name.format("_set"), None)
            if get is not None and put is not None:
                get.restype = ctypes.c_int
                out[path] = (get, put)
                break
    return out


def get_threads() -> dict:
    """{library path: its thread count} of the loaded OpenBLAS libraries."""
    return {path: int(get()) for path, (get, _) in _libraries().items()}


def set_threads(counts) -> dict:
    """Set the thread count of every loaded OpenBLAS library: ``counts`` an int for
    all, or {path: count} (as ``get_threads`` returns); returns the counts before."""
    before = {}
    for path, (get, put) in _libraries().items():
        n = counts if isinstance(counts, int) else counts.get(path)
        if n is None:
            continue
        before[path] = int(get())
        put(ctypes.c_int(int(n)))
    return before


@contextmanager
def single_threaded():
    """Run the block with one OpenBLAS thread, restoring the counts after."""
    import numpy  # noqa: F401 - load numpy's OpenBLAS before its count is set
    before = set_threads(1)
    try:
        yield
    finally:
        set_threads(before)
