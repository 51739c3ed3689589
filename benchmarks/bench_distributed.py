"""Speed-up and scheduling overhead of the parallel backends on 1 and 2 workers, same run.

    python benchmarks/bench_distributed.py [cyclic7] [--workers 1 2]

Each configuration runs in a fresh process (MPI ones under ``mpiexec -n W+1``), after one
warm-up solve in that process so that no row pays for compiling the kernels; the fastest of
``--repeat`` runs is shown.  Columns:

* ``start`` — bringing the backend up (pool, ``LocalCluster``, MPI executor);
* ``run`` — from then to the merged result: what the speed-up is computed on;
* ``stop`` — shutting the backend down (closing a ``LocalCluster`` we started);
* ``tracking`` — seconds the workers spent inside path-tracking tasks, summed;
* ``overhead`` — ``run - tracking / workers``: time not spent tracking, per worker;
* ``bound`` — on the 1-worker row of each backend, what the machine gives two workers: two
  1-worker runs side by side take ``T_pair`` each (the mean of the two), and no scheduler can
  beat ``2 T_1 / T_pair`` on 2 workers; ``of bound`` is the 2-worker speed-up's share of it.
"""

from __future__ import annotations

import argparse
import json

from measured import launch, launch_together


def measure(backend: str, workers: int, name: str) -> dict | None:
    """Run in the measured process: warm up, open the executor, solve, close it; the run's
    statistics (on the scheduling process only)."""
    import time

    import aspect_dist as ad

    system = ad.example_system(name)
    ad.solve(ad.example_system("noon3"))
    started = time.perf_counter()
    with ad.executor(backend, workers=None if backend in ("serial", "mpi") else workers) as ex:
        ready = time.perf_counter()
        if not ex.is_root:             # an MPI worker rank
            return None
        result = ad.solve(system, executor=ex)
        finished = time.perf_counter()
    st = dict(result.stats, startup_seconds=ready - started, run_seconds=finished - ready,
              teardown_seconds=time.perf_counter() - finished, tasks=ex.tasks)
    st["roots"] = result.n_nonsingular + result.n_singular
    return st


def best(backend: str, workers: int, name: str, repeat: int) -> dict:
    """The fastest of ``repeat`` runs (this machine's timings vary by tens of percent)."""
    runs = [launch(__file__, [name, "--measure", backend, str(workers)], backend, workers) for _ in range(repeat)]
    return min(runs, key=lambda st: st["run_seconds"])


def pair(backend: str, name: str, repeat: int) -> float:
    """``T_pair``: the mean run time of two 1-worker runs side by side (the fastest pair of
    ``repeat``)."""
    runs = [launch_together(__file__, [name, "--measure", backend, "1"], backend, 1) for _ in range(repeat)]
    return min(sum(st["run_seconds"] for st in both) / len(both) for both in runs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("system", nargs="?", default="cyclic7")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--backends", nargs="+", default=["processes", "dask", "mpi"])
    parser.add_argument("--repeat", type=int, default=2, help="runs per configuration; the fastest counts")
    parser.add_argument("--measure", nargs=2, metavar=("BACKEND", "WORKERS"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        stats = measure(args.measure[0], int(args.measure[1]), args.system)
        if stats is not None:
            print(json.dumps(stats))
        return

    serial = best("serial", 1, args.system, args.repeat)
    print(f"{args.system}: serial reference {serial['run_seconds']:.2f} s, {serial['roots']} roots")
    print(f"{'backend':10} {'workers':>7} {'start s':>8} {'run s':>7} {'stop s':>7} {'tracking s':>10} "
          f"{'overhead s':>10} {'overhead %':>10} {'speed-up':>8} {'bound':>6} {'of bound':>8} {'roots':>6}")
    for backend in args.backends:
        base, bound = None, float("nan")
        for w in args.workers:
            st = best(backend, w, args.system, args.repeat)
            run = st["run_seconds"]
            overhead = run - st["tracking_seconds"] / st["workers"]
            base = run if base is None else base
            one = base if args.workers[0] == 1 else float("nan")
            if w == 1:
                bound = 2 * run / pair(backend, args.system, args.repeat)
            share = base / run / bound if w == 2 else float("nan")
            print(f"{backend:10} {st['workers']:7d} {st['startup_seconds']:8.2f} {run:7.2f} "
                  f"{st['teardown_seconds']:7.2f} {st['tracking_seconds']:10.2f} {overhead:10.2f} {100 * overhead / one:9.1f}% "
                  f"{base / run:8.2f} {bound if w == 1 else float('nan'):6.2f} {100 * share:7.0f}% {st['roots']:6d}")


if __name__ == "__main__":
    main()
