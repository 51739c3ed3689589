"""MPI through ``mpi4py.futures``: ``mpiexec -n N python -m aspect_dist ... --backend mpi``.

Every rank runs the same program.  For the whole run rank 0 schedules and the other ``N - 1``
ranks serve tasks (``MPICommExecutor``): on them :meth:`MPIBackend.start` returns only when
rank 0 closes the run, and then ``is_root`` is False.  A task brings its plan along the first
time a rank needs it (:mod:`aspect_dist.continuation.tasks`).
"""

from __future__ import annotations

from aspect_dist.continuation.tasks import run_task
from aspect_dist.errors import InvalidInputError

from .base import Backend, FutureStream, prepare_worker


class MPIBackend(Backend):
    name = "mpi"
    task_seconds = 1e-3

    def __init__(self, n_workers: int | None = None):
        self._requested = n_workers
        self._context = None
        self._executor = None
        self._comm = None

    def start(self) -> None:
        from mpi4py import MPI
        from mpi4py.futures import MPICommExecutor

        comm = self._comm = MPI.COMM_WORLD
        self.rank = comm.Get_rank()
        if comm.Get_size() < 2:
            raise InvalidInputError("backend: mpi runs under `mpiexec -n N` with N >= 2 "
                                    "(rank 0 schedules, ranks 1..N-1 track paths)")
        self.n_workers = comm.Get_size() - 1
        if self._requested is not None and self._requested != self.n_workers:
            raise InvalidInputError(f"workers: mpiexec started {self.n_workers} worker ranks, "
                                    f"not {self._requested}")
        if self.rank != 0:
            prepare_worker()
        self.pools += 1
        self._context = MPICommExecutor(comm, root=0)
        self._executor = self._context.__enter__()    # worker ranks serve tasks inside, then return
        self.is_root = self._executor is not None

    def stream(self) -> FutureStream:
        return FutureStream(lambda task, plan: self._executor.submit(run_task, task, plan))

    def close(self) -> None:
        if self._context is not None:
            self._context.__exit__(None, None, None)
            self._context = None

    def share(self, value):
        return self._comm.bcast(value, root=0)
