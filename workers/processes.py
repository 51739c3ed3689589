"""A pool of local processes (``concurrent.futures.ProcessPoolExecutor``), one for the whole run."""

from __future__ import annotations

import multiprocessing
import threading
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool

from aspect_dist.continuation.tasks import run_task

from .base import Backend, completed, prepare_worker


class ProcessBackend(Backend):
    """``n_workers`` forked processes, kept for the run; each builds a plan the first time a
    task brings it and keeps it (:mod:`aspect_dist.continuation.tasks`).

    A worker that dies breaks the pool: the tasks it held are reported failed and a fresh pool
    replaces it, so the scheduler's retry runs them again.  Several threads may submit at once.
    """

    name = "processes"

    def __init__(self, n_workers: int):
        self.n_workers = n_workers
        self._pool = None
        self._lock = threading.Lock()      # batches may come from several threads at once

    def _fresh_pool(self):
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
        self.pools += 1
        return ProcessPoolExecutor(self.n_workers, mp_context=context, initializer=prepare_worker)

    def start(self) -> None:
        self._pool = self._fresh_pool()

    def submit(self, tasks):
        pool, futures, broken = self._pool, {}, False
        for task_id, (task, plan) in tasks.items():
            try:
                futures[pool.submit(run_task, task, plan)] = task_id
            except (BrokenProcessPool, RuntimeError) as exc:    # replaced meanwhile: retried on the new one
                broken = True
                yield task_id, exc
        for task_id, outcome in completed(futures, as_completed):
            broken = broken or isinstance(outcome, BrokenProcessPool)
            yield task_id, outcome
        with self._lock:
            if broken and self._pool is pool:
                pool.shutdown(wait=False, cancel_futures=True)
                self._pool = self._fresh_pool()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
