"""The scheduled executor: batches cut into tasks, run on a backend, retried, checkpointed.

The result never depends on the backend or the number of workers: every item of a batch is
computed from the plan and its own row alone (:class:`aspect_dist.continuation.execution.TaskKind`), and
the items' results are put back in item order.
"""

from __future__ import annotations

import sys
import threading

import msgpack
import numpy as np

from aspect_dist.continuation.execution import Batch, Executor, unpack_columns
from aspect_dist.continuation.tasks import PlanMissing
from aspect_dist.errors import SolveError

from .checkpoint import Checkpoint

MAX_CHUNK = 20000         # items per task at most (memory)
MIN_CHUNK = 4             # items per task at least, where there are that many (batch efficiency)
CHUNKS_PER_WORKER = 2     # tasks per worker: load balance against the tracker's tail at the end of each task
CHECKPOINT_CHUNKS = 8     # tasks at least when a checkpoint is written: a kill loses at most this fraction
MAX_ATTEMPTS = 3          # a task that fails this many times fails the run
INLINE_PLAN_BYTES = 1 << 20   # plans up to this size travel with every task
FIRST_WAVE = 2                # tasks per worker that carry a larger plan the workers have not seen


def partition(indices: np.ndarray, n_workers: int, max_items: int | None = None,
              checkpointed: bool = False) -> list[np.ndarray]:
    """Split item indices into contiguous chunks: about ``CHUNKS_PER_WORKER`` per worker (at
    least ``CHECKPOINT_CHUNKS`` when checkpointed), each within ``[MIN_CHUNK, MAX_CHUNK]`` items
    where possible, and at most ``max_items``."""
    n = len(indices)
    if n == 0:
        return []
    largest = min(MAX_CHUNK, max_items or MAX_CHUNK)
    wanted = max(n_workers * CHUNKS_PER_WORKER, CHECKPOINT_CHUNKS if checkpointed else 1)
    count = max(1, min(wanted, n // MIN_CHUNK), -(-n // largest))
    return [c for c in np.array_split(np.asarray(indices, dtype=np.int64), count) if c.size]


def _progress_bar(label: str | None, total: int, initial: int):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit=label or "item", leave=False,
                disable=not (label and sys.stderr.isatty()))


class ScheduledExecutor(Executor):
    """An :class:`~aspect_dist.continuation.execution.Executor` on a :class:`workers.Backend`, for a run.

    Opening it (``with``, or the first batch) starts the backend — one pool, one cluster, one
    MPI executor for every batch of the run; under MPI the ranks other than 0 serve tasks
    there until rank 0 closes the run.  Each batch is cut into tasks (:func:`partition`); a
    plan of up to :data:`INLINE_PLAN_BYTES` travels with every task (a worker builds it once and
    keeps it), a larger one with the first tasks of a batch and again when a worker reports it
    missing; a failed task is retried up to :data:`MAX_ATTEMPTS` times; with a
    checkpoint every finished task is recorded and a rerun skips what was recorded.

    Attributes:
        batches, tasks: how many batches and tasks ran.
        plans_resent: tasks sent again with their plan, their worker having missed it.
        task_seconds: the seconds spent inside the tasks, summed over the workers.
    """

    def __init__(self, backend):
        self.backend = backend
        self.name = backend.name
        self.batches = self.tasks = self.plans_resent = 0
        self.task_seconds = 0.0
        self._started = False
        self._sent: set[str] = set()          # plans already sent to the workers
        self._lock = threading.Lock()         # batches may come from several threads at once

    @property
    def n_workers(self) -> int:
        return self.backend.n_workers

    @property
    def pools(self) -> int:
        """Pools, clusters or MPI executors started so far (a broken pool is replaced)."""
        return self.backend.pools

    @property
    def rank(self) -> int:
        return self.backend.rank

    @property
    def is_root(self) -> bool:
        return self.backend.is_root

    def __enter__(self):
        self._start()
        return self

    def _start(self) -> None:
        if not self._started:
            self.backend.start()
            self._started = True

    def close(self) -> None:
        if self._started:
            self.backend.close()
            self._started = False

    def share(self, value):
        return self.backend.share(value)

    def run(self, batch: Batch):
        with self._lock:
            self._start()
            self.batches += 1
        store = Checkpoint(batch.checkpoint, batch.digest, batch.n_items) if batch.checkpoint is not None else None
        try:
            yield from self._run(batch, store)
        finally:
            if store is not None:
                store.close()

    def _run(self, batch: Batch, store):
        done = np.zeros(batch.n_items, dtype=bool)
        if store is not None:
            store.open()
            for indices, columns in store.parts:
                done[indices] = True
                yield indices, columns
        resumed = int(done.sum())
        chunks = partition(np.flatnonzero(~done), self.n_workers, batch.kind.max_items, store is not None)
        batch.stats.update(resumed=resumed, tasks=len(chunks), seconds=0.0)
        with _progress_bar(batch.progress, batch.n_items, resumed) as bar:
            for task_id, result in self._tasks(batch, chunks):
                d = msgpack.unpackb(result)
                if store is not None:
                    store.add(chunks[task_id], d["columns"])
                batch.stats["seconds"] += float(d["seconds"])
                with self._lock:
                    self.tasks += 1
                    self.task_seconds += float(d["seconds"])
                bar.update(len(chunks[task_id]))
                yield chunks[task_id], unpack_columns(d["columns"])

    def _tasks(self, batch: Batch, chunks: list[np.ndarray]):
        """``(task id, result bytes)`` for each chunk, retrying failures."""
        payloads = {i: batch.task(c) for i, c in enumerate(chunks)}
        with self._lock:
            first = batch.digest not in self._sent
            self._sent.add(batch.digest)
        # a small plan rides with every task (cheaper than a worker's round trip to ask for it);
        # a large one with the first wave of a new plan, and again to a worker that misses it
        inline = len(batch.plan_bytes) <= INLINE_PLAN_BYTES
        pending = {i: (p, batch.plan_bytes if inline or (first and i < FIRST_WAVE * self.n_workers) else None)
                   for i, p in payloads.items()}
        failures = dict.fromkeys(payloads, 0)
        while pending:
            retry = {}
            for task_id, outcome in self.backend.submit(pending):
                if isinstance(outcome, PlanMissing):
                    retry[task_id] = (payloads[task_id], batch.plan_bytes)
                    with self._lock:
                        self.plans_resent += 1
                elif isinstance(outcome, BaseException):
                    failures[task_id] += 1
                    if failures[task_id] >= MAX_ATTEMPTS:
                        raise SolveError(f"task {task_id} ({batch.kind.name} items {chunks[task_id][0]}.."
                                         f"{chunks[task_id][-1]}) failed {MAX_ATTEMPTS} times; last error: "
                                         f"{outcome.__class__.__name__}: {outcome}")
                    retry[task_id] = (payloads[task_id], batch.plan_bytes)
                else:
                    yield task_id, outcome
            pending = retry
