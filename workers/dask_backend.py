"""dask ``distributed``: a ``LocalCluster`` started for the run, or an existing scheduler.

Nothing is registered on the workers: a task brings its plan along the first time a worker
needs it (:mod:`aspect_dist.continuation.tasks`), so a worker killed at any moment, and the fresh one its
nanny starts, only cost the tasks dask then runs again.
"""

from __future__ import annotations

import logging
import time

from aspect_dist.continuation.tasks import run_task, warm_up
from aspect_dist.errors import InvalidInputError, SolveError

from .base import Backend, TaskStream, outcome

CONNECT_TIMEOUT = "15s"    # to reach the scheduler, and for its first worker to join
WAIT_SECONDS = 0.002        # how often a wait for tasks looks for finished ones
POLL_SECONDS = 1.0          # how often it looks at the cluster's health
WORKERLESS_SECONDS = 60     # a cluster without a worker for this long ends the run


def local_cluster(n_workers: int):
    """A ``LocalCluster`` of single-threaded worker processes on this machine."""
    import dask
    from distributed import LocalCluster

    # the workers' statistical profiler samples the tracking thread every 10 ms: not here
    with dask.config.set({"distributed.worker.profile.enabled": False}):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            dashboard_address=None, silence_logs=logging.ERROR)


class DaskStream(TaskStream):
    """A batch's tasks as dask futures; a wait for them looks at the cluster's health every
    :data:`POLL_SECONDS`."""

    def __init__(self, backend: "DaskBackend"):
        from distributed import as_completed

        self._backend = backend
        self._futures: dict = {}            # future -> task id
        try:
            self._finished = as_completed(loop=backend.client.loop)
        except Exception as exc:
            raise backend.lost(exc) from None
        self._ready: list = []

    def submit(self, task_id, task, plan):
        try:
            future = self._backend.client.submit(run_task, task, plan, pure=False)
            self._finished.add(future)
        except Exception as exc:
            raise self._backend.lost(exc) from None
        self._futures[future] = task_id

    def next(self):
        checked, workerless_since = time.monotonic(), None
        while not self._ready:
            if self._finished.has_ready():
                self._ready.extend(self._finished.next_batch(block=False))
                break
            time.sleep(WAIT_SECONDS)
            if time.monotonic() - checked > POLL_SECONDS:
                workerless_since, checked = self._backend.check_health(workerless_since), time.monotonic()
        future = self._ready.pop(0)
        return self._futures.pop(future), outcome(future.result)

    def close(self):
        for future in self._futures:
            future.cancel()
        self._futures.clear()


class DaskBackend(Backend):
    """Tasks run on dask workers.

    Args:
        n_workers: workers of the ``LocalCluster`` started when no ``address`` is given.
        address: ``tcp://HOST:PORT`` of a running ``dask scheduler``.

    A worker lost in the middle of a task is handled by dask itself (the task runs again on
    another worker); a task that still fails is reported to the scheduler, which retries it.
    A scheduler that goes away, or a cluster left without workers, ends the run with a
    :class:`~aspect_dist.errors.SolveError`.
    """

    name = "dask"
    task_seconds = 3e-3

    def __init__(self, n_workers: int | None = None, address: str | None = None):
        self.address = address
        self.n_workers = n_workers or 2
        self._cluster = None
        self._client = None

    def start(self) -> None:
        from distributed import Client

        # a lost scheduler is reported once, as the SolveError of a stream, not logged as well
        # (by the client, or by its batched stream when a send finds the connection closed)
        for name in ("distributed.client", "distributed.batched"):
            logging.getLogger(name).setLevel(logging.CRITICAL)
        self.pools += 1
        if self.address is None:
            self._cluster = local_cluster(self.n_workers)
            self._client = Client(self._cluster, set_as_default=False)
            self._warm_up()
            return
        try:
            self._client = Client(self.address, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise InvalidInputError(f"scheduler: cannot connect to {self.address!r} ({exc})") from None
        try:                      # a cluster started beside the command may not have its workers yet
            self._client.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
        except TimeoutError:
            self.close()
            raise InvalidInputError(f"scheduler: {self.address!r} has no workers "
                                    f"(none joined within {CONNECT_TIMEOUT})") from None
        workers = self._client.scheduler_info()["workers"]
        self.n_workers = sum(w.get("nthreads", 1) for w in workers.values())
        self._warm_up()

    def _warm_up(self) -> None:
        """Load the kernels on the workers there now (a worker that joins later, or one whose
        warm-up fails, loads them with its first task)."""
        try:
            self._client.run(warm_up)
        except Exception:                 # nothing is lost: only time
            pass

    def _where(self) -> str:
        return f"the connection to {self.address}" if self.address else "the local cluster"

    def stream(self) -> "DaskStream":
        return DaskStream(self)

    @property
    def client(self):
        return self._client

    def lost(self, exc: BaseException) -> SolveError:
        return SolveError(f"scheduler: lost {self._where()} ({exc.__class__.__name__})")

    def check_health(self, workerless_since):
        """Raise when the scheduler is gone or has had no worker for too long."""
        client = self._client
        if client.status not in ("running", "connecting"):
            raise SolveError(f"scheduler: lost {self._where()} (client {client.status})")
        try:
            n = len(client.scheduler_info()["workers"])
        except Exception as exc:
            raise self.lost(exc) from None
        if n:
            return None
        now = time.monotonic()
        if workerless_since is not None and now - workerless_since > WORKERLESS_SECONDS:
            raise SolveError(f"scheduler: {self._where()} has had no worker for {WORKERLESS_SECONDS} s")
        return workerless_since or now

    def close(self) -> None:
        if self._client is not None:
            try:
                self._client.close(timeout=10)
            except Exception:             # a scheduler already gone: nothing left to release
                pass
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None
