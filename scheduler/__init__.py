"""Scheduling on top of the execution backends: batches cut into tasks sized by their measured
cost (:class:`Chunker`), retries, checkpoints, progress (:class:`ScheduledExecutor`).

The functions below are the ``aspect_dist.executors`` entry points: ``aspect_dist.executor(name,
workers=..., scheduler=...)`` finds them by backend name.
"""

from workers import BACKENDS, make_backend

from .checkpoint import Checkpoint, CheckpointError
from .chunking import Chunker
from .executor import ScheduledExecutor


def open_executor(backend: str, workers: int | None = None, scheduler: str | None = None) -> ScheduledExecutor:
    """A scheduled executor on the named backend (validated now, started when opened)."""
    return ScheduledExecutor(make_backend(backend, workers, scheduler))


def serial_executor(workers=None, scheduler=None) -> ScheduledExecutor:
    return open_executor("serial", workers, scheduler)


def processes_executor(workers=None, scheduler=None) -> ScheduledExecutor:
    return open_executor("processes", workers, scheduler)


def dask_executor(workers=None, scheduler=None) -> ScheduledExecutor:
    return open_executor("dask", workers, scheduler)


def mpi_executor(workers=None, scheduler=None) -> ScheduledExecutor:
    return open_executor("mpi", workers, scheduler)


__all__ = ["BACKENDS", "Checkpoint", "CheckpointError", "Chunker", "ScheduledExecutor", "open_executor"]
