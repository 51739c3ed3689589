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
from .chunking import Chunker

MAX_ATTEMPTS = 3          # a task that fails this many times fails the run
INLINE_PLAN_BYTES = 1 << 20   # plans up to this size travel with every task
FIRST_WAVE = 2                # tasks per worker that carry a larger plan the workers have not seen
IN_FLIGHT = 1                 # tasks per worker kept submitted: a worker pulls its next chunk when one returns


def _progress_bar(label: str | None, total: int, initial: int):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit=label or "item", leave=False,
                disable=not (label and sys.stderr.isatty()))


class ScheduledExecutor(Executor):
    """An :class:`~aspect_dist.continuation.execution.Executor` on a :class:`workers.Backend`, for a run.

    Opening it (``with``, or the first batch) starts the backend — one pool, one cluster, one
    MPI executor for every batch of the run; under MPI the ranks other than 0 serve tasks
    there until rank 0 closes the run.  Each batch is cut into tasks as workers free up
    (:class:`~scheduler.chunking.Chunker`); a plan of up to :data:`INLINE_PLAN_BYTES` travels
    with every task (a worker builds it once and keeps it), a larger one with the first tasks
    of a batch and again when a worker reports it missing; a failed task is retried up to
    :data:`MAX_ATTEMPTS` times; with a checkpoint every finished task is recorded and a rerun
    skips what was recorded.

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
        self._streaming = 0                   # batches whose tasks are being handed out now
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
        chunker = Chunker(np.flatnonzero(~done), self.n_workers, self.backend.task_seconds, batch.kind.min_items,
                          batch.kind.max_items, store is not None)
        batch.stats.update(resumed=resumed, tasks=0, seconds=0.0)
        with _progress_bar(batch.progress, batch.n_items, resumed) as bar:
            for chunk, d in self._tasks(batch, chunker):
                if store is not None:
                    store.add(chunk, d["columns"])
                seconds = float(d["seconds"])
                chunker.record(len(chunk), seconds)
                batch.stats["seconds"] += seconds
                batch.stats["tasks"] += 1
                with self._lock:
                    self.tasks += 1
                    self.task_seconds += seconds
                bar.update(len(chunk))
                yield chunk, unpack_columns(d["columns"])

    def _tasks(self, batch: Batch, chunker: Chunker):
        """``(chunk, unpacked result)`` for each chunk the chunker hands out, as it completes:
        a new chunk is cut whenever fewer than :data:`IN_FLIGHT` per worker are submitted;
        failures are retried."""
        with self._lock:
            first = batch.digest not in self._sent
            self._sent.add(batch.digest)
        # a small plan rides with every task (cheaper than a worker's round trip to ask for it);
        # a large one with the first wave of a new plan, and again to a worker that misses it
        inline = len(batch.plan_bytes) <= INLINE_PLAN_BYTES
        chunks: dict[int, np.ndarray] = {}
        failures: dict[int, int] = {}
        retry: list[int] = []
        stream = self.backend.stream()
        with self._lock:
            self._streaming += 1
        try:
            while True:
                while len(chunks) - len(retry) < IN_FLIGHT * self.n_workers and (retry or chunker.remaining):
                    if retry:
                        task_id = retry.pop()
                        plan = batch.plan_bytes
                    else:
                        task_id = chunker.chunks
                        chunks[task_id] = chunker.next(shared=self._streaming > 1)
                        failures[task_id] = 0
                        plan = batch.plan_bytes if inline or (first and task_id < FIRST_WAVE * self.n_workers) else None
                    stream.submit(task_id, batch.task(chunks[task_id]), plan)
                if not chunks:
                    return
                task_id, outcome = stream.next()
                if isinstance(outcome, PlanMissing):
                    retry.append(task_id)
                    with self._lock:
                        self.plans_resent += 1
                elif isinstance(outcome, BaseException):
                    failures[task_id] += 1
                    chunk = chunks[task_id]
                    if failures[task_id] >= MAX_ATTEMPTS:
                        raise SolveError(f"task {task_id} ({batch.kind.name} items {chunk[0]}..{chunk[-1]}) "
                                         f"failed {MAX_ATTEMPTS} times; last error: "
                                         f"{outcome.__class__.__name__}: {outcome}")
                    retry.append(task_id)
                else:
                    yield chunks.pop(task_id), msgpack.unpackb(outcome)
        finally:
            with self._lock:
                self._streaming -= 1
            stream.close()
