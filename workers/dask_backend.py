"""dask ``distributed``: a ``LocalCluster`` started for the run, or an existing scheduler.

Nothing is registered on the workers: a task brings its plan along the first time a worker
needs it (:mod:`aspect_dist.continuation.tasks`), so a worker killed at any moment, and the fresh one its
nanny starts, only cost the tasks dask then runs again.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from concurrent.futures import Future, wait

from aspect_dist.continuation.tasks import run_task, warm_up
from aspect_dist.errors import InvalidInputError, SolveError

from .base import Backend, TaskStream, outcome

CONNECT_TIMEOUT = "15s"    # to reach the scheduler, and for its first worker to join
POLL_SECONDS = 1.0          # how often a wait for tasks that finds none looks at the cluster's health
WORKERLESS_SECONDS = 60     # a cluster without a worker for this long ends the run


def local_cluster(n_workers: int):
    """A ``LocalCluster`` of single-threaded worker processes on this machine.

    The cluster's own clocks are slowed down: on a machine whose cores all track paths, the
    cycles they take are the workers' (its scheduler and the nannies run in this process).
    Its workers are spawned, not forked: the nannies start them from a thread of this process
    while its event loop runs, and a fork there copies the locks other threads hold (a worker
    forked while a log line was being written hung before it joined).
    """
    import dask
    from distributed import LocalCluster

    settings = {
        "distributed.worker.multiprocessing-method": "spawn",
        "distributed.worker.profile.enabled": False,         # it samples the tracking thread every 10 ms
        "distributed.admin.tick.interval": "1s",               # event-loop health, every 20 ms by default
        "distributed.admin.system-monitor.interval": "2s",     # the dashboard's CPU and memory figures
        "distributed.worker.memory.monitor-interval": "1s",    # the memory limit, every 100 ms by default
    }
    with dask.config.set(settings):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            dashboard_address=None, silence_logs=logging.ERROR)


class DaskStream(TaskStream):
    """A batch's tasks as dask futures.  Each future puts itself on a queue when it finishes,
    and a wait blocks on that queue, looking at the cluster's health after every
    :data:`POLL_SECONDS` without a result."""

    def __init__(self, backend: "DaskBackend"):
        self._backend = backend
        self._futures: dict = {}            # future -> task id
        self._finished: queue.SimpleQueue = queue.SimpleQueue()

    def submit(self, task_id, task, plan):
        client = self._backend.client
        try:
            future = client.submit(run_task, task, plan, pure=False)
        except Exception as exc:
            raise self._backend.lost(exc) from None
        self._futures[future] = task_id
        future.add_done_callback(self._finished.put)

    def next(self):
        workerless_since = None
        while True:
            try:
                future = self._finished.get(timeout=POLL_SECONDS)
            except queue.Empty:
                workerless_since = self._backend.check_health(workerless_since)
                continue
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
        self._ready: Future | None = None   # the local cluster's start, while it runs in the background

    def start(self) -> None:
        """Connect to the scheduler at ``address``, or start a ``LocalCluster`` in the background:
        the run goes on (reading its input, building its first systems) while the spawned
        workers import and load the kernels, and its first use of the cluster waits for them."""
        from distributed import Client

        # a lost scheduler is reported once, as the SolveError of a stream, not logged as well
        # (by the client, or by its batched stream when a send finds the connection closed)
        for name in ("distributed.client", "distributed.batched"):
            logging.getLogger(name).setLevel(logging.CRITICAL)
        self.pools += 1
        if self.address is None:
            self._ready = Future()
            threading.Thread(target=self._start_local, name="local-cluster-start", daemon=True).start()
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

    def _start_local(self) -> None:
        """The ``LocalCluster``, its client and the workers' warm-up (in a thread of its own);
        ``_ready`` gets its outcome."""
        from distributed import Client

        try:
            self._cluster = local_cluster(self.n_workers)
            self._client = Client(self._cluster, set_as_default=False)
            self._warm_up()
        except Exception as exc:          # handed to the run's first use of the cluster
            self._ready.set_exception(SolveError(f"scheduler: the local cluster did not start "
                                                 f"({exc.__class__.__name__}: {exc})"))
        else:
            self._ready.set_result(None)

    def _warm_up(self) -> None:
        """Load the kernels on the workers there now (a worker that joins later, or one whose
        warm-up fails, loads them with its first task).  Their nannies start them with one
        BLAS thread (dask's ``distributed.nanny.pre-spawn-environ``)."""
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
        """The client, once the cluster is up (a failed start raises its error here)."""
        if self._ready is not None:
            self._ready.result()
        return self._client

    def lost(self, exc: BaseException) -> SolveError:
        return SolveError(f"scheduler: lost {self._where()} ({exc.__class__.__name__})")

    def check_health(self, workerless_since):
        """Raise when the scheduler is gone or has had no worker for too long."""
        client = self.client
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
        if self._ready is not None:       # a cluster still starting is waited for, then closed
            wait([self._ready])
            self._ready = None
        if self._client is not None:
            try:
                self._client.close(timeout=10)
            except Exception:             # a scheduler already gone: nothing left to release
                pass
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None
