"""The aspect graph of each built-in example end to end, on 1 and 2 workers, step by step.

    python benchmarks/bench_graph.py [--examples ellipsoid,torus,bean,squash,dimpled]
                                     [--workers 1,2] [--backends processes,dask] [--transparent] [--wall]

For each example and worker count, computes the full opaque (or transparent) aspect graph —
every event curve, occlusion, the view sphere's regions, one aspect per region — and prints the
seconds of each step (events, occlusion, cells, aspects), the total, the regions and the distinct
aspects, and how the run used its one executor: the pools it started and the batches of tasks
it ran, and the seconds spent inside tasks (the rest of a 1-worker run is the serial part).  One
worker is the serial backend (in this process), more are each of ``--backends``.
With 1 and 2 workers, ``bound`` is what the machine gives two workers: two 1-worker graphs side
by side (each in its own process) take ``T_pair`` each, and no scheduler beats ``2 T_1 / T_pair``;
``of bound`` is the 2-worker speed-up's share of it.
Then, per event curve of the last run of each example: the paths tracked, the critical points and
how they were found, whether the trace is proved complete, and the points certified and not.

With ``--wall`` it times the command a user types instead, ``aspect-dist graph NAME --out DIR``,
from its start to its exit: serial, two serial commands side by side (the bound), and
``--backend B --workers 2`` for each of ``--backends``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import aspect_dist as ad
from aspect_dist import PolynomialSystem, solve
from aspect_dist.graph.aspect_graph import aspect_graph
from aspect_dist.surfaces.examples import example_surface

from measured import launch_together, wall_times


def one_worker(name: str, transparent: bool, critical: str) -> float:
    """The seconds of one serial graph of ``name`` (kernels loaded first)."""
    solve(PolynomialSystem(["x^2 - 1"]))
    started = time.perf_counter()
    with ad.executor("serial") as ex:
        aspect_graph(example_surface(name), opaque=not transparent, executor=ex, critical=critical)
    return time.perf_counter() - started


def graph_command(name: str, backend: str, workers: int, out: str, args) -> list[str]:
    """``aspect-dist graph name`` as a user types it."""
    flags = ["--critical", args.critical] + (["--transparent"] if args.transparent else [])
    command = [sys.executable, "-m", "aspect_dist", "graph", name, "--out", out, "--backend", backend, *flags]
    return command + (["--workers", str(workers)] if backend != "serial" else [])


STEPS = ("events", "occlusion", "cells", "aspects", "checks")   # a graph's timings, in order


def _row(name: str, label: str, seconds: float, out: str, speed="", bound="", share="") -> None:
    """One line of :func:`wall`: the command's ``seconds``, and where they went by the graph it
    wrote in ``out``."""
    g = json.loads((Path(out) / "aspect_graph.json").read_text())
    t, run = g["timings"], g["run"]
    inside = sum(t.get(s, 0.0) for s in STEPS)
    driver = f"{inside - run['task_seconds']:8.1f}" if run["workers"] == 1 else f"{'':8}"
    print(f"{name:10} {label:14} {seconds:7.1f} " + " ".join(f"{t.get(s, 0.0):9.1f}" for s in STEPS)
          + f" {run['task_seconds']:10.1f} {driver} {seconds - inside:7.1f} {speed:>8} {bound:>6} {share:>8}",
          flush=True)


def wall(names: list[str], backends: list[str], args) -> None:
    """The CLI's wall time, start to exit, of each graph: 1 worker (serial), two serial
    commands side by side, then 2 workers of each backend; and where each run's seconds went,
    from the graph it wrote: its steps, the seconds inside tasks (summed over the workers), the
    driver's own part of the steps (on 1 worker: the steps less the seconds in tasks), and the
    rest of the wall time (Python's start, imports, the backend's start and stop, the figures)."""
    print(f"{'example':10} {'run':14} {'wall s':>7} " + " ".join(f"{s:>9}" for s in STEPS)
          + f" {'in tasks s':>10} {'driver s':>8} {'rest s':>7} {'speed-up':>8} {'bound':>6} {'of bound':>8}")
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            one, = wall_times([graph_command(name, "serial", 1, f"{tmp}/one", args)])
            pair = wall_times([graph_command(name, "serial", 1, f"{tmp}/pair{k}", args) for k in (0, 1)])
            bound = 2 * one / (sum(pair) / 2)
            _row(name, "serial", one, f"{tmp}/one", bound=f"{bound:.2f}")
            for k in (0, 1):
                _row(name, "serial, paired", pair[k], f"{tmp}/pair{k}")
            for backend in backends:
                two, = wall_times([graph_command(name, backend, 2, f"{tmp}/{backend}", args)])
                _row(name, f"{backend} 2", two, f"{tmp}/{backend}", f"{one / two:.2f}", "",
                     f"{100 * one / two / bound:.0f}%")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", default="ellipsoid,torus,bean,squash,dimpled")
    parser.add_argument("--workers", default="1,2")
    parser.add_argument("--backends", default="processes", help="the backends of the runs on more than 1 worker")
    parser.add_argument("--transparent", action="store_true")
    parser.add_argument("--critical", default="sampled", choices=("sampled", "exact"))
    parser.add_argument("--wall", action="store_true", help="time the CLI command, start to exit")
    parser.add_argument("--measure", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        print(json.dumps({"seconds": one_worker(args.measure, args.transparent, args.critical)}))
        return
    if args.wall:
        wall(args.examples.split(","), args.backends.split(","), args)
        return
    solve(PolynomialSystem(["x^2 - 1"]))        # load the compiled kernels first
    steps = ("events", "occlusion", "cells", "aspects")
    print(f"{'example':10} {'backend':9} {'workers':>7} " + " ".join(f"{s:>9}" for s in steps)
          + f" {'total s':>8} {'regions':>7} {'aspects':>7} {'pools':>5} {'batches':>7} {'tasks':>6} {'in tasks s':>10}"
          + f" {'speed-up':>8} {'bound':>6} {'of bound':>8}")
    traces = []
    for name in args.examples.split(","):
        surface = example_surface(name)
        base = bound = None
        runs = [("serial", 1)] if "1" in args.workers.split(",") else []
        runs += [(b, w) for b in args.backends.split(",") for w in map(int, args.workers.split(",")) if w > 1]
        for backend, workers in runs:
            started = time.perf_counter()
            with ad.executor(backend, workers=None if workers == 1 else workers) as ex:
                g = aspect_graph(surface, opaque=not args.transparent, executor=ex, critical=args.critical)
            total = time.perf_counter() - started
            keys = {r.aspect.key for r in g.regions}
            if workers == 1:
                base = total
                flags = [name, "--critical", args.critical] + (["--transparent"] if args.transparent else [])
                pair = launch_together(__file__, ["--measure", *flags], "serial", 1)
                bound = 2 * total / (sum(p["seconds"] for p in pair) / len(pair))
            speed = base / total if base else float("nan")
            share = f"{100 * speed / bound:7.0f}%" if workers == 2 and bound else f"{'':8}"
            print(f"{name:10} {backend:9} {workers:7d} " + " ".join(f"{g.timings[s]:9.1f}" for s in steps)
                  + f" {total:8.1f} {len(g.regions):7d} {len(keys):7d} {ex.pools:5d} {ex.batches:7d} {ex.tasks:6d} {ex.task_seconds:10.1f}"
                  + f" {speed:8.2f} {bound if workers == 1 and bound else float('nan'):6.2f} {share}", flush=True)
        traces.append((name, g.completeness))
    print(f"\n{'example':10} {'curve':30} {'paths':>7} {'critical':>8} {'found by':>8} {'sections':>8} "
          f"{'proved':>6} {'certified':>9} {'not':>4}")
    for name, completeness in traces:
        for curve, c in completeness["curves"].items():
            print(f"{name:10} {curve:30} {c['paths']:7d} {c['critical_points']:8d} {completeness['critical_points']:>8} "
                  f"{'complete' if c['sections_proved_complete'] else 'no':>8} {'yes' if c['proved_complete'] else 'no':>6} "
                  f"{c['certified_points']:9d} {c['uncertified_points']:4d}")


if __name__ == "__main__":
    main()
