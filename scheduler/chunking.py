"""How a batch's items are cut into tasks: chunks sized by the cost the batch has measured.

A batch holds many more items than there are workers, and items differ in cost (a polyhedral
path whose cell has large exponents takes many more steps than most).  Cutting the batch into
one task per worker lets the slowest task set the pace; cutting it into tiny tasks pays each
task's fixed cost many times (a tracking task's lanes run part-empty while its last paths
finish: about ten paths' worth of time per task).  :class:`Chunker` hands out chunks one at a
time, as workers free up, by *guided self-scheduling* (Polychronopoulos and Kuck 1987) with a
small first wave:

* the items go out in the order given (by number: a polyhedral cell's exponents, the one
  predictor at hand, correlate only weakly with its paths' steps);
* the first ``n_workers`` chunks are small (a ``1 / FIRST_SHARE`` share of the batch per
  worker): they start every worker at once and measure the seconds an item takes;
* every later chunk takes ``1 / (FACTOR · n_workers)`` of what is left, so that chunks shrink
  as the batch drains and the last ones, finishing together, are small;
* no chunk is so small that the backend's own cost of a task (``task_seconds``) exceeds
  ``1 / OVERHEAD_RATIO`` of its measured work, nor smaller than the kind's ``min_items``
  (below which its own vectorized work runs part-empty; ``MIN_CHUNK`` for a kind without
  one), nor larger than ``max_items``;
* while other batches share the workers (the traces of a graph run side by side), a batch
  goes out in ``n_workers`` even chunks: the others' tasks keep every worker busy while its
  last chunk finishes, and each further chunk costs its own tail (on the dimpled ball's events,
  replayed in one process, the chunks cut for a lone batch took 10–17 % more seconds than the
  whole batches, one chunk per worker 1.5 % fewer; ``benchmarks/bench_graph.py`` measures
  what it gives a run);
* but a batch of fewer than ``min_items`` per worker still goes to every worker, in
  ``n_workers`` even chunks: its items may be few and long (the paths a solve tracks again
  with the conservative preset take a third of a second each on a tangent-crossing system,
  and one task of them kept one worker busy for seconds while the other waited), and on a
  worker that would wait anyway a part-empty lane costs nothing.

``benchmarks/bench_overhead.py`` measures both fixed costs; ``benchmarks/scaling_model.py`` puts
the policy's task counts into the README's speed-up model.

With one worker nothing needs balancing: the batch goes out in one task (in
``CHECKPOINT_CHUNKS`` when checkpointed, so that a kill loses at most that fraction).  The
chunking never changes a result: every item is computed from the plan and its own row alone.
"""

from __future__ import annotations

import math

import numpy as np

FIRST_SHARE = 4           # the first chunks: 1/4 of an even share each
FACTOR = 1                # each later chunk: 1/(FACTOR · workers) of what is left
OVERHEAD_RATIO = 20       # a chunk's work: at least 20 times the backend's cost of a task
MIN_CHUNK = 4             # items per task at least, where there are that many (kinds without min_items)
MAX_CHUNK = 20000         # items per task at most (memory)
CHECKPOINT_CHUNKS = 8     # tasks at least when a checkpoint is written


class Chunker:
    """Chunks of ``order`` (item indices, in the order they should run), one per call to
    :meth:`next`, sized by what :meth:`record` measured so far.

    Args:
        order: the items to run.
        n_workers: workers that run the chunks at once.
        task_seconds: the backend's own cost of one task.
        min_items, max_items: the task kind's bounds on items per task (None: no bound).
        checkpointed: a checkpoint records each finished chunk.
    """

    def __init__(self, order: np.ndarray, n_workers: int, task_seconds: float = 0.0,
                 min_items: int | None = None, max_items: int | None = None, checkpointed: bool = False):
        self.order = np.asarray(order, dtype=np.int64)
        self.n_workers = max(1, int(n_workers))
        self.task_seconds = float(task_seconds)
        self.smallest = max(1, min(min_items or MIN_CHUNK, len(self.order) // self.n_workers))
        self.largest = max(1, min(MAX_CHUNK, max_items or MAX_CHUNK))
        self.checkpointed = checkpointed
        self.given = 0                 # items handed out so far
        self.chunks = 0                # chunks handed out so far
        self.items_done = 0
        self.seconds_done = 0.0

    @property
    def remaining(self) -> int:
        return len(self.order) - self.given

    def record(self, n_items: int, seconds: float) -> None:
        """A chunk of ``n_items`` items took ``seconds`` inside its task."""
        self.items_done += n_items
        self.seconds_done += seconds

    def size(self, shared: bool = False) -> int:
        """The size of the next chunk (``shared``: other batches are running on the workers)."""
        n, left, w = len(self.order), self.remaining, self.n_workers
        if w == 1:
            share = -(-n // CHECKPOINT_CHUNKS) if self.checkpointed else n
        elif shared:
            share = -(-n // w)
        elif self.chunks < w:
            share = -(-n // (FIRST_SHARE * w))
        else:
            share = -(-left // (FACTOR * w))
            if self.checkpointed:
                share = min(share, -(-n // CHECKPOINT_CHUNKS))
        floor = self.smallest
        if self.items_done and self.seconds_done > 0:
            per_item = self.seconds_done / self.items_done
            floor = max(floor, math.ceil(OVERHEAD_RATIO * self.task_seconds / per_item))
        size = min(max(share, floor), self.largest, left)
        if left - size < self.smallest:          # no runt of a chunk at the end
            size = min(left, self.largest)
        if self.checkpointed:                    # a kill loses at most 1/CHECKPOINT_CHUNKS of the batch
            size = min(size, -(-n // CHECKPOINT_CHUNKS))
        return max(1, size)

    def next(self, shared: bool = False) -> np.ndarray | None:
        """The next chunk's item indices, or None when every item has been handed out
        (``shared``: other batches are running on the workers)."""
        if not self.remaining:
            return None
        size = self.size(shared)
        chunk = self.order[self.given:self.given + size]
        self.given += size
        self.chunks += 1
        return chunk
