"""The interface every execution backend provides."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections import deque
from concurrent.futures import FIRST_COMPLETED, wait


class TaskStream(ABC):
    """The tasks of one batch, submitted one at a time while earlier ones run.

    The scheduler submits a task when a worker is about to free up and sizes it by what the
    tasks before it measured (:mod:`scheduler.chunking`), so a stream never holds more tasks
    than the scheduler chose to keep in flight.
    """

    @abstractmethod
    def submit(self, task_id: int, task: bytes, plan: bytes | None) -> None:
        """Start running ``task`` (with ``plan``, the plan's bytes, or None where the workers
        should hold it already)."""

    @abstractmethod
    def next(self) -> tuple[int, bytes | BaseException]:
        """Block until a submitted task completes: ``(task id, result bytes)``, or ``(task id,
        exception)`` for a task that raised or whose worker was lost; one task's failure never
        stops the others.  A backend that cannot go on at all (its scheduler gone, no worker
        left) raises :class:`~aspect_dist.errors.SolveError`."""

    def close(self) -> None:
        """Drop the tasks still running (the batch failed); nothing to do by default."""


class Backend(ABC):
    """Runs tasks (:func:`aspect_dist.continuation.tasks.run_task`) on some workers, for a whole run.

    A backend must provide:

    1. ``n_workers`` — how many tasks it runs at once.
    2. ``task_seconds`` — its own cost of one task (sending the task, running the task
       function's envelope, receiving the result), as ``benchmarks/bench_overhead.py``
       measures it; the scheduler keeps each task many times longer than this.
    3. :meth:`start` — acquire the workers (a pool, a cluster, the MPI ranks), once per run.  On
       a backend whose processes all run the same program (MPI) it returns on the root only
       when the run is over elsewhere: the other processes serve tasks inside it, then return
       with ``is_root`` False.
    4. :meth:`stream` — a :class:`TaskStream` for the tasks of one batch; several batches may
       stream at once (from several threads), sharing the workers.
    5. :meth:`close` — release what :meth:`start` acquired.
    6. :meth:`share` — after :meth:`close`, hand the root's value to every process of the run
       (the identity where only one process runs the program).
    """

    name = "backend"
    is_root = True
    rank = 0
    n_workers = 1
    task_seconds = 0.0
    pools = 0           # pools, clusters or MPI executors started so far

    @abstractmethod
    def start(self) -> None: ...

    @abstractmethod
    def stream(self) -> TaskStream: ...

    def close(self) -> None:
        """Nothing to release by default."""

    def share(self, value):
        """The root's ``value``, on every process of the run."""
        return value


class FutureStream(TaskStream):
    """A :class:`TaskStream` on a ``concurrent.futures`` executor: ``submit(task, plan)``
    returns a future of ``run_task(task, plan)``, or raises where the executor is broken (the
    task is then reported failed, and the scheduler retries it)."""

    def __init__(self, submit):
        self._submit = submit
        self._futures: dict = {}           # future -> task id
        self._ready: deque = deque()       # (task id, outcome) known before any wait

    def submit(self, task_id, task, plan):
        try:
            self._futures[self._submit(task, plan)] = task_id
        except Exception as exc:           # a broken executor: reported, then retried
            self._ready.append((task_id, exc))

    def next(self):
        if not self._ready:
            done, _ = wait(self._futures, return_when=FIRST_COMPLETED)
            for future in done:
                self._ready.append((self._futures.pop(future), outcome(future.result)))
        return self._ready.popleft()

    def close(self):
        for future in self._futures:
            future.cancel()
        self._futures.clear()


def outcome(call):
    """``call()`` — a task's result — or the exception it raised, which is reported to the
    scheduler (it retries the task) rather than raised."""
    try:
        return call()
    except Exception as exc:
        return exc


def prepare_worker() -> None:
    """Make this process a worker: one BLAS thread (a machine's cores are shared out as
    workers, and a second BLAS thread per worker only competes with the others), and the
    compiled kernels loaded before the first task."""
    from threadpoolctl import threadpool_limits

    from aspect_dist.continuation.tasks import warm_up

    threadpool_limits(1)
    warm_up()
