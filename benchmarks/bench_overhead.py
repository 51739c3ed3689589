"""The fixed costs of each executor: per run, per batch and per task, on 1 and 2 workers.

    python benchmarks/bench_overhead.py [--backends serial,processes,dask,mpi] [--tasks 400]

Each backend runs in a fresh process (MPI under ``mpiexec -n W+1``).  Measured there:

* ``open s`` — starting the executor (pool, ``LocalCluster``, MPI executor) and closing it;
* ``per task ms`` — a batch of ``--tasks`` tasks that each track one path of a tiny system
  (``x^2 - 1``), less the seconds spent inside the tasks, per task and per worker: the cost of
  sending a task, running the task function's envelope and receiving its result;
* ``per batch ms`` — 100 batches of one such task each (a new plan every time, so each batch
  also ships its plan): the latency of one round trip through the executor.

With ``--kind-cost``, instead: the fixed cost of a tracking task itself, in this process —
cyclic-7's paths tracked in one piece and in 16, three times each, interleaved; the difference
of the medians per extra task (the lanes of a task running part-empty while its last paths
finish).  These are the inputs of the speed-up model in the README
(``benchmarks/scaling_model.py``).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace

from measured import launch


def measure(backend: str, workers: int, n_tasks: int) -> dict | None:
    import numpy as np

    import aspect_dist as ad
    from aspect_dist.continuation.execution import Batch
    from aspect_dist.continuation.solve import TRACK, make_plan

    ad.solve(["x^2 - 1"])                                   # the kernels, compiled or loaded
    _, plan = make_plan(["x^2 - 1"])
    started = time.perf_counter()
    with ad.executor(backend, workers=None if backend in ("serial", "mpi") else workers) as ex:
        opened = time.perf_counter() - started
        if not ex.is_root:
            return None
        ex.gather(Batch(TRACK, plan, {"paths": np.zeros(2 * ex.n_workers, np.int64)}))   # warm workers
        # one path per task: the batch's items are cut into one task each
        batch = Batch(replace(TRACK, max_items=1), plan, {"paths": np.zeros(n_tasks, np.int64)})
        t = time.perf_counter()
        ex.gather(batch)
        wall = time.perf_counter() - t
        per_task = (wall - batch.stats["seconds"] / ex.n_workers) / n_tasks * ex.n_workers
        t = time.perf_counter()
        for k in range(100):
            _, other = make_plan(["x^2 - 1"], seed=k + 1)         # a plan the workers have not seen
            ex.gather(Batch(TRACK, other, {"paths": np.zeros(1, np.int64)}))
        per_batch = (time.perf_counter() - t) / 100
        closing = time.perf_counter()
    return {"backend": backend, "workers": ex.n_workers, "open_seconds": opened + time.perf_counter() - closing,
            "per_task_ms": 1e3 * per_task, "per_batch_ms": 1e3 * per_batch}


def kind_cost(pieces: int = 16, repeat: int = 3) -> dict:
    """Seconds a tracking task costs beyond its paths (see the module's text)."""
    import statistics

    import numpy as np

    from aspect_dist import example_system
    from aspect_dist.continuation.solve import make_plan, track_items

    _, plan = make_plan(example_system("cyclic7"))
    paths = np.arange(plan.n_paths)
    track_items(plan, {"paths": paths[:8]}, {})
    times: dict[int, list[float]] = {1: [], pieces: []}
    for _ in range(repeat):
        for k in times:
            t = time.perf_counter()
            for chunk in np.array_split(paths, k):
                track_items(plan, {"paths": chunk}, {})
            times[k].append(time.perf_counter() - t)
    one, many = statistics.median(times[1]), statistics.median(times[pieces])
    return {"paths": len(paths), "one_piece_s": one, "per_path_ms": 1e3 * one / len(paths),
            "per_task_ms": 1e3 * (many - one) / (pieces - 1)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backends", default="serial,processes,dask,mpi")
    parser.add_argument("--workers", default="1,2")
    parser.add_argument("--tasks", type=int, default=400)
    parser.add_argument("--kind-cost", action="store_true",
                        help="the fixed cost of a tracking task instead")
    parser.add_argument("--measure", nargs=2, metavar=("BACKEND", "WORKERS"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.kind_cost:
        st = kind_cost()
        print(f"cyclic-7, {st['paths']} paths: {st['one_piece_s']:.2f} s in one task, "
              f"{st['per_path_ms']:.2f} ms a path, {st['per_task_ms']:.1f} ms more per extra task")
        return
    if args.measure:
        st = measure(args.measure[0], int(args.measure[1]), args.tasks)
        if st is not None:
            print(json.dumps(st))
        return
    print(f"{'backend':10} {'workers':>7} {'open s':>7} {'per task ms':>11} {'per batch ms':>12}")
    for backend in args.backends.split(","):
        for w in ([1] if backend == "serial" else map(int, args.workers.split(","))):
            st = launch(__file__, ["--measure", backend, str(w), "--tasks", str(args.tasks)], backend, w)
            print(f"{backend:10} {st['workers']:7d} {st['open_seconds']:7.2f} {st['per_task_ms']:11.2f} "
                  f"{st['per_batch_ms']:12.2f}", flush=True)


if __name__ == "__main__":
    main()
