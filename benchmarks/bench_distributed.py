"""Speed-up and scheduling overhead of the parallel backends on 1 and 2 workers, same run.

    python benchmarks/bench_distributed.py [cyclic7] [--backends processes dask mpi] [--wall]

Each configuration runs in a fresh process (MPI ones under ``mpiexec -n W+1``), after one
warm-up solve in that process so that no row pays for compiling the kernels.  ``--repeat``
rounds each run the 1-worker solve, two 1-worker solves side by side and the 2-worker solve, in
that order, and the fastest of each kind is shown.  Columns:

* ``start`` — bringing the backend up (pool, ``LocalCluster``, MPI executor);
* ``run`` — from then to the merged result: what the speed-up is computed on;
* ``stop`` — shutting the backend down (closing a ``LocalCluster`` we started);
* ``tracking`` — seconds the workers spent inside path-tracking tasks, summed;
* ``overhead`` — ``run - tracking / workers``: time not spent tracking, per worker;
* ``bound`` — on the 1-worker row of each backend, what the machine gives two workers: two
  1-worker runs side by side take ``T_pair`` each (the mean of the two), and no scheduler can
  beat ``2 T_1 / T_pair`` on 2 workers; ``of bound`` is the 2-worker speed-up's share of it.

With ``--wall`` the same rounds time the command a user types, ``aspect-dist solve SYSTEM
--backend B --workers W`` (under ``mpiexec -n W+1`` for MPI), from its start to its exit: the
speed-up and the bound then count Python's start, the imports and the backend's start and stop.
"""

from __future__ import annotations

import argparse
import json
import sys

from measured import launch_together, on_backend, wall_times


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


def run_seconds(backend: str, workers: int, name: str, copies: int = 1) -> list[dict]:
    """The in-process measurements of ``copies`` runs started side by side."""
    return launch_together(__file__, [name, "--measure", backend, str(workers)], backend, workers, copies)


def cli_command(backend: str, workers: int, name: str) -> list[str]:
    """``aspect-dist solve name`` on ``workers`` workers of ``backend``, as a user types it."""
    command = [sys.executable, "-m", "aspect_dist", "solve", name, "--backend", backend]
    return on_backend(command if backend == "mpi" else command + ["--workers", str(workers)], backend, workers)


def wall_seconds(backend: str, workers: int, name: str, copies: int = 1) -> list[dict]:
    """The CLI's wall time, start to exit (Python's start, imports, the backend's start and
    stop included), of ``copies`` commands started side by side."""
    return [{"run_seconds": s} for s in wall_times([cli_command(backend, workers, name)] * copies)]


def rounds(timed, backend: str, name: str, repeat: int) -> tuple[dict, dict, float]:
    """``repeat`` rounds of a 1-worker run, two 1-worker runs side by side and a 2-worker run,
    each measured by ``timed`` (:func:`run_seconds` or :func:`wall_seconds`), interleaved so
    that a drift of the machine's speed reaches all three alike; the fastest of each:
    ``(1-worker, 2-worker, T_pair)``."""
    one, two, pairs = [], [], []
    for _ in range(repeat):
        one += timed(backend, 1, name)
        pairs.append(sum(st["run_seconds"] for st in timed(backend, 1, name, copies=2)) / 2)
        two += timed(backend, 2, name)
    fastest = lambda runs: min(runs, key=lambda st: st["run_seconds"])   # noqa: E731
    return fastest(one), fastest(two), min(pairs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("system", nargs="?", default="cyclic7")
    parser.add_argument("--backends", nargs="+", default=["processes", "dask", "mpi"])
    parser.add_argument("--repeat", type=int, default=2, help="rounds; the fastest run of each kind counts")
    parser.add_argument("--wall", action="store_true", help="time the CLI command, start to exit")
    parser.add_argument("--measure", nargs=2, metavar=("BACKEND", "WORKERS"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        stats = measure(args.measure[0], int(args.measure[1]), args.system)
        if stats is not None:
            print(json.dumps(stats))
        return

    if args.wall:
        print(f"{args.system}: CLI wall time, `{' '.join(cli_command('BACKEND', 2, args.system)[1:])}`")
        print(f"{'backend':10} {'1 worker s':>10} {'2 workers s':>11} {'pair s':>7} {'speed-up':>8} {'bound':>6} {'of bound':>8}")
        for backend in args.backends:
            one, two, pair_s = rounds(wall_seconds, backend, args.system, args.repeat)
            t1, t2 = one["run_seconds"], two["run_seconds"]
            bound = 2 * t1 / pair_s
            print(f"{backend:10} {t1:10.2f} {t2:11.2f} {pair_s:7.2f} {t1 / t2:8.2f} {bound:6.2f} "
                  f"{100 * t1 / t2 / bound:7.0f}%", flush=True)
        return
    serial = min((st for _ in range(args.repeat) for st in run_seconds("serial", 1, args.system)),
                 key=lambda st: st["run_seconds"])
    print(f"{args.system}: serial reference {serial['run_seconds']:.2f} s, {serial['roots']} roots")
    print(f"{'backend':10} {'workers':>7} {'start s':>8} {'run s':>7} {'stop s':>7} {'tracking s':>10} "
          f"{'overhead s':>10} {'overhead %':>10} {'speed-up':>8} {'bound':>6} {'of bound':>8} {'roots':>6}")
    for backend in args.backends:
        one, two, pair_s = rounds(run_seconds, backend, args.system, args.repeat)
        bound = 2 * one["run_seconds"] / pair_s
        for st in (one, two):
            run = st["run_seconds"]
            overhead = run - st["tracking_seconds"] / st["workers"]
            speed = one["run_seconds"] / run
            shown = f"{bound:6.2f} {'':8}" if st is one else f"{'':6} {100 * speed / bound:7.0f}%"
            print(f"{backend:10} {st['workers']:7d} {st['startup_seconds']:8.2f} {run:7.2f} "
                  f"{st['teardown_seconds']:7.2f} {st['tracking_seconds']:10.2f} {overhead:10.2f} "
                  f"{100 * overhead / one['run_seconds']:9.1f}% {speed:8.2f} {shown} {st['roots']:6d}", flush=True)


if __name__ == "__main__":
    main()
