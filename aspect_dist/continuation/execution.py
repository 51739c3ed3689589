"""What the algorithms need from an executor, and the in-process default.

Every expensive step of the algorithm — the paths of a solve, the branches of a curve to march,
the views whose aspects are wanted — is a :class:`Batch`: one plan (plain data any process can
rebuild), a :class:`TaskKind` and *items*, rows of arrays that
are independent of each other.  An :class:`Executor` runs a batch and hands back one result row
per item; how the items are cut into tasks, where the tasks run, how failures are retried and
what is checkpointed is the executor's business, never the algorithm's.

:class:`InProcessExecutor` runs a batch in this process, in one piece: the single-machine
fallback of a plain library call.  The executors of other backends (local processes, dask, MPI)
are provided by the ``scheduler`` package through the ``aspect_dist.executors`` entry points and
opened by :func:`executor`; this package never imports them, so that the mathematics stays
independent of how it is distributed.
"""

from __future__ import annotations

import hashlib
import threading
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import Callable, Iterator

import msgpack
import numpy as np

from ..errors import InvalidInputError
from .plain import pack_array, unpack_array

ENTRY_POINTS = "aspect_dist.executors"


@dataclass(frozen=True)
class TaskKind:
    """One kind of task: its plan type and what a task of it computes.

    A kind is defined next to the mathematics it runs, as a module-level constant, and registers
    itself under its name when that module is imported; a task names its kind and the kind's
    module, which a worker imports to find it (:func:`aspect_dist.continuation.tasks.task_kind`).

    Attributes:
        name: the kind's name, unique among kinds.
        plan_type: a class with ``from_dict`` (a worker rebuilds the plan from plain data).
        run: ``run(plan, items, options) -> result columns``, one row per item; a row's value
            depends on that item alone, never on the items run beside it.
        max_items: items per task at most (None: as the executor chunks).
        min_items: items per task at least, where the batch has that many for each worker:
            below it the task's own vectorized work runs part-empty (None: as the executor
            chunks).
        prepare: ``prepare(plan) -> plan`` ready to run (once per process and plan).
    """

    name: str
    plan_type: type
    run: Callable
    max_items: int | None = None
    min_items: int | None = None
    prepare: Callable = lambda plan: plan      # noqa: E731

    def __post_init__(self):
        KINDS[self.name] = self

    @property
    def module(self) -> str:
        """The module defining the kind: that of its ``run``."""
        return self.run.__module__


KINDS: dict[str, TaskKind] = {}       # the kinds defined so far, by name


@dataclass
class Batch:
    """Items of one kind to run with one plan.

    Attributes:
        kind: a :class:`TaskKind`.
        plan: an object with ``to_dict()`` (plain data); workers rebuild it from that.
        items: arrays with a common first axis, one row per item.
        options: plain data every task of the batch receives.
        checkpoint: a file recording finished items (a rerun resumes from it), or None.
        progress: a label for a progress bar over the items (on a terminal), or None.
        stats: what the executor reports of the run: ``resumed`` (items read back from the
            checkpoint), ``seconds`` (spent in the tasks), ``tasks``.
    """

    kind: TaskKind
    plan: object
    items: dict
    options: dict = field(default_factory=dict)
    checkpoint: object = None
    progress: str | None = None
    stats: dict = field(default_factory=dict)

    def __post_init__(self):
        self.items = {k: np.asarray(v) for k, v in self.items.items()}
        sizes = {len(v) for v in self.items.values()}
        if len(sizes) != 1:
            raise ValueError(f"batch items of different lengths: {sorted(sizes)}")
        self.n_items = sizes.pop()
        self.plan_bytes = msgpack.packb({"kind": self.kind.name, "module": self.kind.module,
                                         "plan": self.plan.to_dict()})
        self.digest = hashlib.sha256(self.plan_bytes).hexdigest()   # names the plan everywhere

    def task(self, indices: np.ndarray) -> bytes:
        """The payload of a task running the items ``indices``."""
        return msgpack.packb({"kind": self.kind.name, "module": self.kind.module, "plan": self.digest,
                              "options": self.options,
                              "items": {k: pack_array(v[indices]) for k, v in self.items.items()}})


def pack_columns(columns: dict) -> dict:
    """Result columns as plain data: arrays packed, lists (one plain value per item) kept."""
    return {k: pack_array(v) if isinstance(v, np.ndarray) else list(v) for k, v in columns.items()}


def unpack_columns(packed: dict) -> dict:
    return {k: unpack_array(v) if isinstance(v, dict) else v for k, v in packed.items()}


def concatenate(parts: list[tuple[np.ndarray, dict]], n_items: int) -> dict:
    """The result columns of a whole batch, in item order, from ``(indices, columns)`` parts."""
    parts = [(np.asarray(i, dtype=np.int64), c) for i, c in parts]
    order = np.argsort(np.concatenate([i for i, _ in parts])) if parts else np.zeros(0, np.int64)
    if len(order) != n_items:
        raise RuntimeError(f"a batch of {n_items} items returned {len(order)} results")
    out = {}
    for key in (parts[0][1] if parts else {}):
        values = [c[key] for _, c in parts]
        if isinstance(values[0], np.ndarray):
            out[key] = np.concatenate(values)[order]
        else:
            flat = [v for vs in values for v in vs]
            out[key] = [flat[k] for k in order]
    return out


class Executor(ABC):
    """Runs batches of independent tasks.  An executor provides:

    1. ``n_workers`` — how many tasks it runs at once.
    2. :meth:`run` — every item of a batch, yielding ``(item indices, result columns)`` as
       each piece finishes (columns: arrays or lists with one row per item of the piece); a
       task that cannot be completed raises :class:`~aspect_dist.errors.SolveError`.
    3. ``rank`` and ``is_root`` — under MPI every process runs the program: only the root
       (rank 0) runs the algorithm and :meth:`run`, the others serve tasks.
    4. :meth:`share` — after :meth:`close`, the root's value on every process of the run.
    5. :meth:`close` (or leaving a ``with`` block) — release pools and clusters it started.
    6. ``batches``, ``tasks`` and ``task_seconds`` — how many batches and tasks it ran, and
       the seconds spent inside the tasks, summed over the workers.
    """

    name = "executor"
    n_workers = 1
    rank = 0
    is_root = True
    batches = tasks = 0
    task_seconds = 0.0

    @abstractmethod
    def run(self, batch: Batch) -> Iterator[tuple[np.ndarray, dict]]: ...

    def gather(self, batch: Batch) -> dict:
        """The result columns of every item of ``batch``, in item order."""
        return concatenate(list(self.run(batch)), batch.n_items)

    def share(self, value):
        return value

    def close(self) -> None:
        """Nothing to release by default."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


_COUNTING = threading.Lock()     # batches may come from several threads at once


class InProcessExecutor(Executor):
    """Runs each batch here, in one piece (no retries, no checkpoints)."""

    name = "serial"

    def run(self, batch: Batch):
        if batch.checkpoint is not None:
            raise InvalidInputError("checkpoint: needs a scheduled executor (for example "
                                    "aspect_dist.executor('serial'))")
        started = time.perf_counter()
        columns = batch.kind.run(batch.kind.prepare(batch.plan), batch.items, batch.options)
        seconds = time.perf_counter() - started
        batch.stats.update(seconds=seconds, tasks=1)
        with _COUNTING:
            self.batches, self.tasks, self.task_seconds = self.batches + 1, self.tasks + 1, self.task_seconds + seconds
        yield np.arange(batch.n_items), columns


def backends() -> dict:
    """The executors installed, by backend name (the ``aspect_dist.executors`` entry points)."""
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINTS)}


def executor(backend: str = "serial", workers: int | None = None, scheduler: str | None = None) -> Executor:
    """An executor of the named backend (a context manager: ``with ad.executor(...) as ex``).

    Args:
        backend: ``"serial"``, ``"processes"``, ``"dask"``, ``"mpi"`` or any other installed
            under the ``aspect_dist.executors`` entry points.
        workers: workers of a pool or local cluster (processes default 2; MPI: the ranks
            ``mpiexec`` started, less the root).
        scheduler: address ``tcp://HOST:PORT`` of a running dask scheduler.

    Raises:
        InvalidInputError: an unknown backend, a bad worker count, an unreachable scheduler.
    """
    known = backends()
    if backend not in known:
        names = ", ".join(sorted(known)) or "none: the scheduler package is not installed"
        raise InvalidInputError(f"backend: expected one of {names}, got {backend!r}")
    return known[backend].load()(workers=workers, scheduler=scheduler)


_open = executor      # the name ``executor`` is also the keyword argument of every algorithm


def check_executor(executor) -> None:
    """Raise unless ``executor`` is an executor (:func:`executor`)."""
    if not (hasattr(executor, "gather") and hasattr(executor, "is_root")):
        raise InvalidInputError(f"executor: expected an executor (aspect_dist.executor(...)), got {executor!r}")


def run_on(work: Callable[[Executor], object], executor: Executor | None = None, backend: str = "serial",
           workers: int | None = None, scheduler: str | None = None, scheduled: bool = False):
    """``work(ex)`` on the executor given, or on one opened for this call alone.

    With ``executor``, the call runs on it (under MPI only on the root; elsewhere None is
    returned).  Otherwise ``backend``/``workers``/``scheduler`` name an executor opened and
    closed around the call — the in-process one for a plain serial call that needs no
    scheduling (``scheduled``: retries, checkpoints, progress) — and the result, or the error,
    reaches every process of the run.
    """
    if executor is not None:
        check_executor(executor)
        if (backend, workers, scheduler) != ("serial", None, None):
            raise InvalidInputError("executor: give either executor= or backend=/workers=/scheduler=, not both")
        return work(executor) if executor.is_root else None
    if (backend, workers, scheduler, scheduled) == ("serial", None, None, False):
        return work(InProcessExecutor())
    outcome = None
    with _open(backend, workers, scheduler) as ex:
        if ex.is_root:
            try:
                outcome = work(ex)
            except Exception as exc:        # handed to every process below, then raised there
                outcome = exc
    outcome = ex.share(outcome)
    if isinstance(outcome, Exception):
        raise outcome
    return outcome
