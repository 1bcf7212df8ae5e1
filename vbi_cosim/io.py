"""Atomic output: every file is written to a temporary name in its folder and
renamed into place, so a crash never leaves a truncated file behind. The file is
created with the mode an ordinary ``open(path, "w")`` gives it (0666 less the
process's umask), not the 0600 of a temporary file."""
from __future__ import annotations

import json
import os
import tempfile
import threading
from contextlib import contextmanager

import numpy as np

from .core.results import Result

__all__ = ["atomic_path", "write_csv", "write_json", "write_outputs", "write_text",
           "write_timeseries"]


_UMASK_LOCK = threading.Lock()


def current_umask() -> int:
    """The process's file-mode creation mask (read by setting it and restoring it at
    once: the only portable way; a lock keeps two threads of ours from racing)."""
    with _UMASK_LOCK:
        mask = os.umask(0o077)
        os.umask(mask)
    return mask


@contextmanager
def atomic_path(path: str):
    """Yield a temporary path beside ``path``, created with mode 0666 & ~umask (what
    ``open(path, "w")`` would give); rename it to ``path`` on success, delete it on
    failure."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp",
                               dir=folder)
    try:
        # mkstemp creates 0600 whatever the umask: a shared output folder must be
        # readable by whom the umask allows
        os.fchmod(fd, 0o666 & ~current_umask())
    finally:
        os.close(fd)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text(path: str, text: str) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)


def _finite_json(obj):
    if isinstance(obj, float) and not np.isfinite(obj):
        raise ValueError(f"refusing to write a non-finite number ({obj!r}) to JSON")
    if isinstance(obj, dict):
        return {k: _finite_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite_json(v) for v in obj]
    if isinstance(obj, np.generic):
        return _finite_json(obj.item())
    return obj


def write_json(path: str, obj) -> None:
    write_text(path, json.dumps(_finite_json(obj), indent=2, allow_nan=False) + "\n")


def write_csv(path: str, header: list[str], rows: np.ndarray, fmt: str = "%.10g") -> None:
    with atomic_path(path) as tmp:
        np.savetxt(tmp, rows, delimiter=",", header=",".join(header), comments="", fmt=fmt)


def write_timeseries(path: str, result: Result) -> None:
    """The named scalar series of a result as CSV, one column each, units in names."""
    header, rows = result.columns()
    write_csv(path, header, rows)


def write_outputs(folder: str, result: Result, summary: dict) -> None:
    """``folder/timeseries.csv`` and ``folder/summary.json`` together: both are
    written to temporary names first and renamed only when both are complete, so a
    failure (a non-finite number in the summary, a full disk) leaves neither."""
    text = json.dumps(_finite_json(summary), indent=2, allow_nan=False) + "\n"
    header, rows = result.columns()
    with atomic_path(os.path.join(folder, "timeseries.csv")) as csv_tmp, \
            atomic_path(os.path.join(folder, "summary.json")) as json_tmp:
        np.savetxt(csv_tmp, rows, delimiter=",", header=",".join(header), comments="",
                   fmt="%.10g")
        with open(json_tmp, "w", encoding="utf-8") as f:
            f.write(text)
