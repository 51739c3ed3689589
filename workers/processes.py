"""A pool of local processes (``concurrent.futures.ProcessPoolExecutor``)."""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool

from .base import Backend, completed
from .tasks import install_plan, run_task


class ProcessBackend(Backend):
    """``n_workers`` forked processes; each installs the plan once, in its initializer.

    A worker that dies breaks the pool: the tasks it held are reported failed and the next
    :meth:`run` starts a fresh pool, so the scheduler's retry runs them again.
    """

    name = "processes"

    def __init__(self, n_workers: int):
        self.n_workers = n_workers
        self._plan = None
        self._pool = None

    def _fresh_pool(self):
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
        return ProcessPoolExecutor(self.n_workers, mp_context=context, initializer=install_plan,
                                   initargs=(self._plan,))

    def start(self, plan_bytes: bytes) -> None:
        self._plan = plan_bytes
        self._pool = self._fresh_pool()

    def run(self, tasks):
        futures = {self._pool.submit(run_task, task): task_id for task_id, task in tasks.items()}
        broken = False
        for task_id, outcome in completed(futures, as_completed):
            broken = broken or isinstance(outcome, BrokenProcessPool)
            yield task_id, outcome
        if broken:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = self._fresh_pool()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
