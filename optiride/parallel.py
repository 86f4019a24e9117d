"""Parallel evaluation back-ends for the batch simulator.

A back-end evaluates one population against a simulator's prepared conditions and
returns the same arrays as the in-process kernel, bit for bit: every candidate's lane
of the kernel does the same floating-point operations wherever it runs, so the result
does not depend on how the population is split, on the number of workers, or on the
back-end (tests/test_parallel.py).

* ``threads`` (default): numba threads inside the compiled kernel, ``n_jobs`` of them.
* ``processes``: joblib (loky) worker processes over chunks of the population, each
  worker's kernel on one thread (joblib caps a worker's threads; not both at once).
  Each worker watches the process that started it and exits within a second of its
  death (``optiride.watchdog``): a run killed with SIGKILL leaves no workers behind.
* ``dask``: chunks of each generation on a ``dask.distributed`` cluster, the prepared
  conditions (wave forces, plant) scattered to the workers once per simulator, not per
  chunk (dask's memory manager may keep a single replica; a generation that finds it
  lost re-scatters once). ``DaskBackend(scheduler="tcp://host:8786")`` joins an existing cluster;
  without an address a ``LocalCluster`` is started on the loopback interface. Lost
  workers: dask re-runs the chunks they held; each chunk's result is gathered once, so
  a generation is neither lost nor counted twice. The workers of a ``LocalCluster``
  exit by themselves when the run's process dies (``distributed`` holds a pipe from
  each to it), also when it is killed while they start (tests/test_robust_orphans.py).
  If the cluster cannot finish a generation the error says so (``ClusterError``) and
  the study keeps its checkpoint.
"""

from __future__ import annotations

import math
import os

import numba
import numpy as np

from . import kernel
from .simulate import evaluate_chunk
from .watchdog import watch_parent

BACKENDS = ("threads", "processes", "dask")


class ClusterError(RuntimeError):
    """The distributed engine could not complete an evaluation."""


def _check_count(name, value, allow_all=False):
    """A positive whole number (or -1 for 'all' where allowed), else ValueError."""
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, bool) and \
        (value >= 1 or (allow_all and value == -1))
    if not ok:
        raise ValueError(f"{name} must be a whole number >= 1{' or -1 (all cores)' if allow_all else ''}, "
                         f"got {value!r}")


def split_population(n, n_parts, vector=None):
    """Slices of ``range(n)`` in at most ``n_parts`` pieces, each a whole number of
    the kernel's vectors (``vector`` lanes; None: ``kernel.vector_lanes("f64")``, the
    f32 kernel's ``kernel.vector_lanes("f32")``; the last may be shorter)."""
    vector = kernel.vector_lanes("f64") if vector is None else int(vector)
    n_parts = max(1, int(n_parts))
    per = max(1, math.ceil(n / n_parts))
    per = math.ceil(per / vector) * vector
    return [slice(lo, min(lo + per, n)) for lo in range(0, n, per)]


def _evaluate_one_thread(loops, gains, precision="f64"):
    """A worker's unit of work: one chunk, the kernel on one thread in ``precision``."""
    numba.set_num_threads(1)
    return evaluate_chunk(loops, gains, precision)


def _assemble(n, n_cond, parts):
    parts = list(parts)
    names = list(parts[0][1][0]) if parts else []
    metrics = {k: np.empty((n, n_cond)) for k in names}
    diverged = np.zeros((n, n_cond), dtype=bool)
    for sl, (m, d) in parts:
        for k in names:
            metrics[k][sl] = m[k]
        diverged[sl] = d
    return metrics, diverged


class ThreadBackend:
    """numba threads in this process. n_jobs: threads (-1: all cores)."""

    name = "threads"

    def __init__(self, n_jobs=1):
        self.n_jobs = n_jobs

    def evaluate(self, prepared, gains, precision="f64"):
        from .simulate import numba_threads

        with numba_threads(self.n_jobs):
            return evaluate_chunk(prepared, gains, precision)

    def close(self):
        pass


class ProcessBackend:
    """joblib (loky) processes over chunks of the population; n_jobs workers."""

    name = "processes"

    def __init__(self, n_jobs=2):
        from joblib import Parallel, cpu_count

        _check_count("n_jobs", n_jobs, allow_all=True)
        self.n_jobs = cpu_count() if n_jobs == -1 else int(n_jobs)
        # Arrays above 64 kB (the wave forces) go to workers as memory maps, not pickles.
        # Every worker watches this process and exits if it dies (optiride.watchdog).
        self._parallel = Parallel(n_jobs=self.n_jobs, backend="loky", max_nbytes="64K",
                                  initializer=watch_parent, initargs=(os.getpid(),))
        self._parallel.__enter__()           # keep the worker pool across generations

    def evaluate(self, prepared, gains, precision="f64"):
        from joblib import delayed

        parts = split_population(gains.shape[0], self.n_jobs, kernel.vector_lanes(precision))
        out = self._parallel(delayed(_evaluate_one_thread)(prepared, gains[sl], precision)
                             for sl in parts)
        return _assemble(gains.shape[0], len(prepared), zip(parts, out))

    def close(self):
        self._parallel.__exit__(None, None, None)


class DaskBackend:
    """A dask.distributed cluster. scheduler: address of a running scheduler, or None
    to start a LocalCluster of ``n_workers`` single-threaded worker processes on
    127.0.0.1. chunks_per_worker: how finely each generation is split."""

    name = "dask"

    def __init__(self, scheduler=None, n_workers=2, chunks_per_worker=2, timeout_s=60):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise ValueError("the dask back-end needs dask[distributed]: "
                             "pip install 'optiride[dask]'") from None
        if not scheduler:
            _check_count("n_workers", n_workers)
        _check_count("chunks_per_worker", chunks_per_worker)
        self.timeout_s = float(timeout_s)
        self._cluster = None
        try:
            if scheduler:
                self.client = Client(scheduler, timeout=timeout_s)
            else:
                self._cluster = LocalCluster(n_workers=int(n_workers), threads_per_worker=1,
                                             processes=True, host="127.0.0.1",
                                             dashboard_address=None)
                self.client = Client(self._cluster)
        except (OSError, TimeoutError) as exc:
            if self._cluster is not None:
                self._cluster.close()
            raise ClusterError(f"cannot reach the dask scheduler {scheduler!r}: {exc}") from None
        self.chunks_per_worker = int(chunks_per_worker)
        self._scattered = {}

    def _data(self, prepared):
        key = id(prepared)
        if key not in self._scattered:
            # Sent once per simulator (broadcast to every worker), then referenced.
            self._scattered[key] = (prepared, self.client.scatter(prepared, broadcast=True,
                                                                  hash=False))
        return self._scattered[key][1]

    def n_workers(self):
        return max(1, len(self.client.scheduler_info()["workers"]))

    def evaluate(self, prepared, gains, precision="f64"):
        for attempt in (1, 2):
            futures = []
            try:
                self.client.wait_for_workers(1, timeout=self.timeout_s)
                parts = split_population(gains.shape[0],
                                         self.n_workers() * self.chunks_per_worker,
                                         kernel.vector_lanes(precision))
                data = self._data(prepared)
                futures = [self.client.submit(_evaluate_one_thread, data, gains[sl],
                                              precision, pure=False, retries=2)
                           for sl in parts]
                out = self.client.gather(futures)
                return _assemble(gains.shape[0], len(prepared), zip(parts, out))
            except Exception as exc:  # no workers, a lost scattered replica, a failed worker
                self._scattered.pop(id(prepared), None)
                for f in futures:
                    f.cancel()
                if attempt == 2:
                    raise ClusterError(f"the dask cluster could not evaluate the generation: "
                                       f"{type(exc).__name__}: {exc}") from None

    def close(self):
        self._scattered.clear()
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_backend(name="threads", n_jobs=1, scheduler=None):
    """A back-end by name: 'threads', 'processes' or 'dask'."""
    if name == "threads":
        return ThreadBackend(n_jobs)
    if name == "processes":
        return ProcessBackend(n_jobs)
    if name == "dask":
        return DaskBackend(scheduler, n_workers=(2 if n_jobs in (-1, 1, None) else n_jobs))
    raise ValueError(f"unknown backend {name!r}; choose from {', '.join(BACKENDS)}")
