"""The interface every execution backend provides."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Iterator, Mapping


class Backend(ABC):
    """Runs path-tracking tasks (:func:`workers.tasks.run_task`) on some workers.

    A backend must provide:

    1. ``n_workers`` — how many tasks it runs at once.
    2. :meth:`start` — put the plan on every worker, once per worker; on a backend whose
       processes all run the same program (MPI), return only on the scheduling process and set
       ``is_root`` to False on the others after they have served their tasks.
    3. :meth:`run` — run a batch of tasks and yield ``(task id, result bytes)`` as each
       completes, or ``(task id, exception)`` for a task that raised or whose worker was lost;
       one task's failure never stops the others.
    4. :meth:`close` — release what :meth:`start` acquired (pools, clusters it started).
    5. :meth:`share` — after :meth:`close`, hand the scheduling process's value to every process
       of the run (the identity where only one process runs the program).
    """

    name = "backend"
    is_root = True
    rank = 0
    n_workers = 1

    @abstractmethod
    def start(self, plan_bytes: bytes) -> None: ...

    @abstractmethod
    def run(self, tasks: Mapping[int, bytes]) -> Iterator[tuple[int, bytes | BaseException]]: ...

    def close(self) -> None:
        """Nothing to release by default."""

    def share(self, value):
        """The scheduling process's ``value``, on every process of the run."""
        return value

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def completed(futures: dict, as_completed) -> Iterator[tuple[int, bytes | BaseException]]:
    """``(task id, result or exception)`` for each of ``futures`` (future → task id) as it
    completes, ``as_completed`` being the executor's own iterator over finished futures."""
    for future in as_completed(futures):
        try:
            yield futures[future], future.result()
        except Exception as exc:      # reported to the scheduler, which retries the task
            yield futures[future], exc
