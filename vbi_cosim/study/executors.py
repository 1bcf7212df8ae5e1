"""Executing the cases: local processes (default), one process, or Dask.

Each finished case is stored at once, atomically, in ``OUT/cache/<hash>.json``
(the hash covers the case's full configuration), so an interrupted study
(Ctrl-C, a killed worker) resumes with ``resume=True`` without recomputing a
finished case. A result never depends on the executor: every case carries its
own seeds.

Tasks: the cases of one variant and speed (its rough road classes and smooth deck)
run as one task, so the batched solver builds its step operators once per speed;
the co-simulation check, the longest single case, is submitted first. The single
process executor still runs (and stores) case by case.

Every case runs with single-threaded BLAS (``blas.single_threaded``): the study
parallelises over processes, and BLAS threads inside them oversubscribe the cores.

Executors (``scheduler``):
- ``None``: ``concurrent.futures.ProcessPoolExecutor`` with ``workers`` processes
  (``workers == 1``: in this process, one case after the other);
- ``"local"``: a ``dask.distributed.LocalCluster`` of ``workers`` processes;
- any other string: the address of a running Dask scheduler (``tcp://host:8786``).
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
from contextlib import contextmanager

import numpy as np

from .. import io
from .blas import single_threaded
from .runner import run_case
from .scenarios import Case


def cache_path(out: str, case: Case) -> str:
    return os.path.join(out, "cache", f"{case.config_hash()}.json")


def load_cached(out: str, case: Case) -> dict | None:
    """The stored result of a case, or None (missing or unreadable)."""
    path = cache_path(out, case)
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        return None
    return data if data.get("hash") == case.config_hash() else None


def _plain(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def store(out: str, case: Case, result: dict) -> None:
    """Store a finished case atomically (never a half-written file; compact JSON,
    non-finite numbers refused); cases whose solver was unavailable are not stored,
    so a later run tries again."""
    if result.get("status") == "unavailable":
        return
    text = json.dumps(result, allow_nan=False, separators=(",", ":"), default=_plain)
    io.write_text(cache_path(out, case), text + "\n")


def default_workers() -> int:
    return max(1, os.cpu_count() or 1)


class _Serial:
    """The executor of one worker: the cases run here, in order, one at a time (each
    stored as soon as it is done), sharing a task's operators."""

    def map_unordered(self, fn, tasks):
        for task in tasks:
            share = {}
            for case in task:
                yield case, fn.one(case, share)


class _Processes:
    def __init__(self, workers: int):
        from concurrent.futures import ProcessPoolExecutor
        self.pool = ProcessPoolExecutor(max_workers=workers)

    def map_unordered(self, fn, tasks):
        from concurrent.futures import as_completed
        from concurrent.futures.process import BrokenProcessPool
        futures = {self.pool.submit(fn, task): task for task in tasks}
        try:
            for fut in as_completed(futures):
                try:
                    yield from zip(futures[fut], fut.result())
                except BrokenProcessPool:
                    raise RuntimeError("a worker process died; finished scenarios are "
                                       "stored, rerun with --resume") from None
        finally:
            for fut in futures:
                fut.cancel()

    def close(self):
        self.pool.shutdown(wait=False, cancel_futures=True)


class _Dask:
    def __init__(self, scheduler: str, workers: int):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise ValueError("--scheduler needs dask.distributed: "
                             "pip install 'vbi-cosim[dask]'") from None
        self.cluster = None
        if scheduler == "local":
            self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                        processes=True, dashboard_address=None)
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(scheduler, timeout=10)
            except (OSError, TimeoutError) as exc:
                raise ValueError(f"--scheduler {scheduler}: cannot connect: {exc}") from None

    def map_unordered(self, fn, tasks):
        from dask.distributed import as_completed
        futures = {}
        for task in tasks:
            digest = hashlib.sha256("".join(c.config_hash() for c in task).encode())
            fut = self.client.submit(fn, task, pure=False,
                                     key=f"cases-{digest.hexdigest()[:20]}")
            futures[fut.key] = (fut, task)
        try:
            for fut in as_completed([f for f, _ in futures.values()]):
                yield from zip(futures[fut.key][1], fut.result())
        finally:
            for fut, _ in futures.values():
                fut.cancel()

    def close(self):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


@contextmanager
def executor(workers: int | None = None, scheduler: str | None = None):
    workers = default_workers() if workers is None else workers
    if workers < 1:
        raise ValueError(f"--workers = {workers}: must be >= 1")
    if scheduler:
        ex = _Dask(scheduler, workers)
    elif workers == 1:
        ex = _Serial()
    else:
        ex = _Processes(workers)
    try:
        yield ex
    finally:
        if hasattr(ex, "close"):
            ex.close()


def _case_runner(points: int):
    return _PointsRunner(points)


class _PointsRunner:
    """Picklable runner of a task (a tuple of cases) with the series length bound."""

    def __init__(self, points: int):
        self.points = points

    def one(self, case: Case, share: dict) -> dict:
        with single_threaded():
            return run_case(case, self.points, share=share)

    def __call__(self, task) -> list:
        share = {}
        with single_threaded():
            return [run_case(case, self.points, share=share) for case in task]


def _cost(case: Case) -> float:
    """Relative cost of a case (steps x realisations); the co-simulation ~ 200
    batched realisations a step."""
    return (200.0 if case.kind == "cosim" else len(case.seeds)) / case.speed_kmh


def tasks_of(cases: list[Case]) -> list[tuple]:
    """The cases grouped into tasks (one variant and speed with interaction: its
    road classes and smooth deck share the step operators), longest first; the
    order inside a task is the cases' order. Grouping never changes a number."""
    groups: dict = {}
    for case in cases:
        if case.kind in ("rough", "smooth"):
            key = (case.variant, "vbi", case.speed_kmh)
        else:
            key = (case.variant, case.kind, case.key)
        groups.setdefault(key, []).append(case)
    tasks = [tuple(g) for g in groups.values()]
    tasks.sort(key=lambda t: -sum(_cost(c) for c in t))
    return tasks


def execute(cases: list[Case], out: str, *, resume: bool = False,
            workers: int | None = None, scheduler: str | None = None,
            points: int = 1500, progress: bool = True, when_done=()) -> dict:
    """Run the cases (skipping stored ones if ``resume``); returns {key: result}.

    The progress bar counts crossings done / total (a rough case has one per
    realisation) with the time left; lines a case printed to stderr (such as the
    FMU build of the co-simulation) are written above the bar.
    ``when_done``: (keys, fn) pairs; fn(results so far) is called here once every
    case of keys is done (e.g. the figures, while the co-simulation still runs)."""
    from tqdm import tqdm

    results, todo = {}, []
    for case in cases:
        cached = load_cached(out, case) if resume else None
        if cached is not None:
            results[case.key] = cached
        else:
            todo.append(case)
    hooks = [(set(keys), fn) for keys, fn in when_done]

    def fire():
        for hook in list(hooks):
            if hook[0] <= results.keys():
                hooks.remove(hook)
                hook[1](results)

    runs = {c.key: len(c.seeds) for c in cases}
    bar = tqdm(total=sum(runs.values()), initial=sum(runs[c.key] for c in cases
                                                     if c.key in results),
               unit="crossing", desc="study", disable=not progress, dynamic_ncols=True)
    try:
        fire()
        if todo:
            with executor(workers, scheduler) as ex:
                for case, result in ex.map_unordered(_case_runner(points), tasks_of(todo)):
                    for line in result.pop("messages", []):
                        bar.write(line, file=sys.stderr)
                    store(out, case, result)
                    results[case.key] = result
                    bar.set_postfix_str(case.label, refresh=False)
                    bar.update(runs[case.key])
                    fire()
    finally:
        bar.close()
    return {c.key: results[c.key] for c in cases}
