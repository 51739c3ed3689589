"""MPI through ``mpi4py.futures``: ``mpiexec -n N python -m aspect_dist ... --backend mpi``.

Every rank runs the same program; during a solve rank 0 schedules and the other ``N - 1`` ranks
track paths (``MPICommExecutor``), and afterwards every rank receives the result, so that the
program goes on in step on all ranks (a curve trace makes many solves).  The plan reaches each
worker rank once per solve, through the pool's initializer.
"""

from __future__ import annotations

from concurrent.futures import as_completed

from aspect_dist.errors import InvalidInputError

from .base import Backend, completed
from .tasks import install_plan, run_task


class MPIBackend(Backend):
    name = "mpi"

    def __init__(self, n_workers: int | None = None):
        self._requested = n_workers
        self._context = None
        self._executor = None
        self._comm = None

    def start(self, plan_bytes: bytes) -> None:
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
        self._context = MPICommExecutor(comm, root=0, initializer=install_plan, initargs=(plan_bytes,))
        self._executor = self._context.__enter__()    # worker ranks serve tasks inside, then return
        self.is_root = self._executor is not None
        if self.is_root:
            self._executor.bootup(wait=True)            # workers run the initializer now, not on task 1

    def run(self, tasks):
        futures = {self._executor.submit(run_task, task): task_id for task_id, task in tasks.items()}
        return completed(futures, as_completed)

    def close(self) -> None:
        if self._context is not None:
            self._context.__exit__(None, None, None)
            self._context = None

    def share(self, value):
        return self._comm.bcast(value, root=0)
