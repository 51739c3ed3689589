"""The interface every execution backend provides."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Iterator, Mapping


class Backend(ABC):
    """Runs tasks (:func:`aspect_dist.continuation.tasks.run_task`) on some workers, for a whole run.

    A backend must provide:

    1. ``n_workers`` — how many tasks it runs at once.
    2. :meth:`start` — acquire the workers (a pool, a cluster, the MPI ranks), once per run.  On
       a backend whose processes all run the same program (MPI) it returns on the root only
       when the run is over elsewhere: the other processes serve tasks inside it, then return
       with ``is_root`` False.
    3. :meth:`submit` — run tasks ``{task id: (payload, plan bytes or None)}`` and yield
       ``(task id, result bytes)`` as each completes, or ``(task id, exception)`` for a task that
       raised or whose worker was lost; one task's failure never stops the others.  A backend
       that cannot go on at all (its scheduler gone, no worker left) raises
       :class:`~aspect_dist.errors.SolveError`.
    4. :meth:`close` — release what :meth:`start` acquired.
    5. :meth:`share` — after :meth:`close`, hand the root's value to every process of the run
       (the identity where only one process runs the program).
    """

    name = "backend"
    is_root = True
    rank = 0
    n_workers = 1
    pools = 0           # pools, clusters or MPI executors started so far

    @abstractmethod
    def start(self) -> None: ...

    @abstractmethod
    def submit(self, tasks: Mapping[int, tuple]) -> Iterator[tuple[int, bytes | BaseException]]: ...

    def close(self) -> None:
        """Nothing to release by default."""

    def share(self, value):
        """The root's ``value``, on every process of the run."""
        return value


def prepare_worker() -> None:
    """Make this process a worker: one BLAS thread (a machine's cores are shared out as
    workers, and a second BLAS thread per worker only competes with the others), and the
    compiled kernels loaded before the first task."""
    from threadpoolctl import threadpool_limits

    from aspect_dist.continuation.tasks import warm_up

    threadpool_limits(1)
    warm_up()


def completed(futures: dict, as_completed) -> Iterator[tuple[int, bytes | BaseException]]:
    """``(task id, result or exception)`` for each of ``futures`` (future → task id) as it
    completes, ``as_completed`` being the executor's own iterator over finished futures."""
    for future in as_completed(futures):
        try:
            yield futures[future], future.result()
        except Exception as exc:      # reported to the scheduler, which retries the task
            yield futures[future], exc
