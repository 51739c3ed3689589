"""The aspect graph of each built-in example end to end, on 1 and 2 workers, step by step.

    python benchmarks/bench_graph.py [--examples ellipsoid,torus,bean,squash,dimpled]
                                     [--workers 1,2] [--transparent]

For each example and worker count, computes the full opaque (or transparent) aspect graph —
every event curve, occlusion, the view sphere's regions, one aspect per region — and prints the
seconds of each step (events, occlusion, cells, aspects), the total, the regions and the distinct
aspects, and how the run used its one executor: the pools it started and the batches of tasks
it ran, and the seconds spent inside tasks (the rest of a 1-worker run is the serial part).  One worker is the serial backend (in this process), more are the processes backend.
With 1 and 2 workers, ``bound`` is what the machine gives two workers: two 1-worker graphs side
by side (each in its own process) take ``T_pair`` each, and no scheduler beats ``2 T_1 / T_pair``;
``of bound`` is the 2-worker speed-up's share of it.
Then, per event curve of the last run of each example: the paths tracked, the critical points and
how they were found, whether the trace is proved complete, and the points certified and not.
"""

from __future__ import annotations

import argparse
import json
import time

import aspect_dist as ad
from aspect_dist import PolynomialSystem, solve
from aspect_dist.graph.aspect_graph import aspect_graph
from aspect_dist.surfaces.examples import example_surface

from measured import launch_together


def one_worker(name: str, transparent: bool, critical: str) -> float:
    """The seconds of one serial graph of ``name`` (kernels loaded first)."""
    solve(PolynomialSystem(["x^2 - 1"]))
    started = time.perf_counter()
    with ad.executor("serial") as ex:
        aspect_graph(example_surface(name), opaque=not transparent, executor=ex, critical=critical)
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", default="ellipsoid,torus,bean,squash,dimpled")
    parser.add_argument("--workers", default="1,2")
    parser.add_argument("--transparent", action="store_true")
    parser.add_argument("--critical", default="sampled", choices=("sampled", "exact"))
    parser.add_argument("--measure", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        print(json.dumps({"seconds": one_worker(args.measure, args.transparent, args.critical)}))
        return
    solve(PolynomialSystem(["x^2 - 1"]))        # load the compiled kernels first
    steps = ("events", "occlusion", "cells", "aspects")
    print(f"{'example':10} {'workers':>7} " + " ".join(f"{s:>9}" for s in steps)
          + f" {'total s':>8} {'regions':>7} {'aspects':>7} {'pools':>5} {'batches':>7} {'tasks':>6} {'in tasks s':>10}"
          + f" {'speed-up':>8} {'bound':>6} {'of bound':>8}")
    traces = []
    for name in args.examples.split(","):
        surface = example_surface(name)
        base = bound = None
        for workers in map(int, args.workers.split(",")):
            backend = "serial" if workers == 1 else "processes"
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
            print(f"{name:10} {workers:7d} " + " ".join(f"{g.timings[s]:9.1f}" for s in steps)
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
