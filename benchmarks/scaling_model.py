"""The speed-up model of the README: a run's time on W workers from measured inputs.

    python benchmarks/scaling_model.py

A run of ``P`` seconds of work in batches, ``B_chain`` of them one after the other, takes about

    T(W) = S + Σ_batches (P_b + k_b(W) · a) / min(W, k_b(W)) + k_b(W) · s  + B_chain · t_last(W) / 2

``S`` is what the scheduling process computes itself; each batch of ``n`` items is cut into
``k_b(W)`` tasks by the scheduler's own policy (:class:`scheduler.Chunker`, run here on items of
the measured mean cost); ``s`` is the backend's cost of a task, paid by the scheduling process
one task after the other (``benchmarks/bench_overhead.py``); ``a`` the fixed cost of a tracking
task inside its worker (its lanes running part-empty while the last paths finish: the
difference between tracking a batch in pieces and in one, measured with ``benchmarks/bench_overhead.py --kind-cost``);
``t_last`` the last chunk of a chained batch, which no other work hides.  A batch of ``k``
tasks keeps at most ``k`` workers busy.  The inputs below were measured on this project's
2-core machine (see the README); a quartic's graph is taken as the bean's: 72.2 s of tasks in
42 batches, here 42 equal batches of 1000 paths, 16 of them chained (the tangent-crossing trace).
"""

from __future__ import annotations

import numpy as np

from aspect_dist.continuation.solve import TRACK
from scheduler.chunking import Chunker
from workers.dask_backend import DaskBackend
from workers.mpi_backend import MPIBackend
from workers.processes import ProcessBackend

TASK_SECONDS = {"processes": ProcessBackend.task_seconds, "MPI": MPIBackend.task_seconds,
                "dask": DaskBackend.task_seconds}
FIXED = 0.012                       # a: seconds a tracking task costs beyond its paths

# (name, S, [(items, seconds) per batch], batches in the chain)
RUNS = [("cyclic-7", 0.05, [(924, 1.31)], 1),
        ("quartic's graph", 3.1, [(1000, 72.2 / 42)] * 42, 16)]


def chunk_times(n: int, seconds: float, workers: int, task_seconds: float) -> tuple[int, float]:
    """Tasks the scheduler cuts a batch of ``n`` items into, and its last chunk's seconds."""
    per_item = seconds / n
    chunker = Chunker(np.arange(n), workers, task_seconds, TRACK.min_items)
    sizes = []
    while (chunk := chunker.next()) is not None:
        sizes.append(len(chunk))
        chunker.record(len(chunk), per_item * len(chunk))
    return len(sizes), sizes[-1] * per_item


def time_on(workers: int, backend: str, S: float, batches, chain: int) -> float:
    s = TASK_SECONDS[backend]
    total = S
    for k, (n, seconds) in enumerate(batches):
        tasks, last = chunk_times(n, seconds, workers, s)
        total += (seconds + tasks * FIXED) / min(workers, tasks) + tasks * s
        if k < chain and workers > 1:
            total += last / 2
    return total


def main() -> None:
    widths = (1, 2, 8, 64, 512)
    print(f"{'run, backend':28}" + "".join(f"{w:>8}" for w in widths[1:]))
    for name, S, batches, chain in RUNS:
        for backend in TASK_SECONDS:
            one = time_on(1, backend, S, batches, chain)
            print(f"{name + ', ' + backend:28}" + "".join(f"{one / time_on(w, backend, S, batches, chain):7.1f}x"
                                                         for w in widths[1:]))


if __name__ == "__main__":
    main()
