"""A pool of local processes (``concurrent.futures.ProcessPoolExecutor``), one for the whole run."""

from __future__ import annotations

import multiprocessing
import threading
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from aspect_dist.continuation.tasks import run_task

from .base import Backend, FutureStream, prepare_worker


class ProcessStream(FutureStream):
    """A batch's tasks on the pool; a task lost with its worker breaks the pool, which is
    replaced at once so that the scheduler's retry runs on a fresh one."""

    def __init__(self, backend: "ProcessBackend"):
        super().__init__(lambda task, plan: backend.pool.submit(run_task, task, plan))
        self._backend = backend
        self._pool_of: dict[int, object] = {}      # task id -> the pool it was submitted to

    def submit(self, task_id, task, plan):
        self._pool_of[task_id] = self._backend.pool
        super().submit(task_id, task, plan)

    def next(self):
        task_id, outcome = super().next()
        pool = self._pool_of.pop(task_id)
        if isinstance(outcome, BrokenProcessPool):
            self._backend.replace(pool)
        return task_id, outcome


class ProcessBackend(Backend):
    """``n_workers`` forked processes, kept for the run; each builds a plan the first time a
    task brings it and keeps it (:mod:`aspect_dist.continuation.tasks`).

    A worker that dies breaks the pool: the tasks it held are reported failed and a fresh pool
    replaces it, so the scheduler's retry runs them again.  Several threads may submit at once.
    """

    name = "processes"
    task_seconds = 0.2e-3

    def __init__(self, n_workers: int):
        self.n_workers = n_workers
        self._pool = None
        self._lock = threading.Lock()      # batches may come from several threads at once

    def _fresh_pool(self):
        """A pool whose workers are forked now, by the thread that makes it: a pool forks them
        all at its first task, and a first task sent by one of a run's threads (its traces run
        side by side) forks them while another thread may hold a lock — numba's compiler lock,
        in the middle of a compile — which the workers then wait on forever."""
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
        self.pools += 1
        pool = ProcessPoolExecutor(self.n_workers, mp_context=context, initializer=prepare_worker)
        pool.submit(_nothing)
        return pool

    def start(self) -> None:
        self._pool = self._fresh_pool()

    def stream(self) -> ProcessStream:
        return ProcessStream(self)

    @property
    def pool(self):
        return self._pool

    def replace(self, broken) -> None:
        """Replace the pool ``broken`` by a fresh one, unless another stream already did."""
        with self._lock:
            if self._pool is broken:
                broken.shutdown(wait=False, cancel_futures=True)
                self._pool = self._fresh_pool()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


def _nothing() -> None:
    """The task that makes a pool fork its workers."""
