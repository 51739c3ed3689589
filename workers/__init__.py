"""Execution backends for tasks, chosen by name; each is imported only when used."""

from __future__ import annotations

from aspect_dist.errors import InvalidInputError

from .base import Backend

BACKENDS = ("serial", "processes", "dask", "mpi")


def make_backend(name: str, workers: int | None = None, scheduler: str | None = None) -> Backend:
    """The backend called ``name`` (not started).

    Raises:
        InvalidInputError: an unknown name, a bad worker count, a scheduler address given to a
            backend other than dask, or a backend whose package is missing.
    """
    if name not in BACKENDS:
        raise InvalidInputError(f"backend: expected one of {', '.join(BACKENDS)}, got {name!r}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InvalidInputError(f"workers: expected a positive integer, got {workers!r}")
    if scheduler is not None and name != "dask":
        raise InvalidInputError("scheduler: only the dask backend connects to a scheduler")
    if scheduler is not None and not (isinstance(scheduler, str) and "://" in scheduler):
        raise InvalidInputError(f"scheduler: expected an address like tcp://HOST:PORT, got {scheduler!r}")
    try:
        if name == "serial":
            from .serial import SerialBackend

            return SerialBackend()
        if name == "processes":
            from .processes import ProcessBackend

            return ProcessBackend(workers or 2)
        if name == "dask":
            from .dask_backend import DaskBackend

            return DaskBackend(workers, scheduler)
        from .mpi_backend import MPIBackend

        return MPIBackend(workers)
    except ImportError as exc:
        raise InvalidInputError(f"backend: {name} needs a package that is not installed ({exc.name})") from None


__all__ = ["BACKENDS", "Backend", "make_backend"]
