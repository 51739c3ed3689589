"""Every visual event of quartic surfaces, on 1 and 2 workers.

    python benchmarks/bench_events.py [--surfaces torus,peanut,lumpy] [--kinds parabolic,flecnodal]
                                      [--workers 1,2]

For each surface and worker count, traces the event curves and prints, per curve, the paths
solved (every start path of every polynomial solve of the trace), the branches marched, the arcs
found and the seconds; then the total.  ``lumpy`` is a quartic of our own without symmetry (a
Cassini peanut of revolution with odd terms added).  Cusp crossings and triple points need
degree 5 and 6 (see ``aspect_dist.events.equations``): a quartic has none, and they cost nothing here.
One worker is the serial backend, more are the processes backend.
"""

from __future__ import annotations

import argparse
import time

from aspect_dist import PolynomialSystem, solve
from aspect_dist.events.tracing import visual_events
from aspect_dist.surfaces.examples import example_surface
from aspect_dist.surfaces.implicit import ImplicitSurface

LUMPY = "(x**2+y**2+z**2)**2 + 2*(x**2+y**2) - 2*z**2 - 1.0736 + 0.3*x*z**2 + 0.2*x*y + 0.1*y*z + 0.15*x**3"


def surface(name: str):
    return ImplicitSurface(LUMPY, name="lumpy") if name == "lumpy" else example_surface(name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--surfaces", default="torus,peanut,lumpy")
    parser.add_argument("--kinds", default="parabolic,flecnodal,tangent_crossing,cusp_crossing,triple_point")
    parser.add_argument("--workers", default="1,2")
    args = parser.parse_args()
    kinds = args.kinds.split(",")
    solve(PolynomialSystem(["x^2 - 1"]))        # load the compiled kernels first
    print(f"{'surface':8} {'workers':>7} {'event curve':17} {'paths':>7} {'branches':>8} {'arcs':>5} {'seconds':>8}")
    for name in args.surfaces.split(","):
        S = surface(name)
        for workers in map(int, args.workers.split(",")):
            backend = "serial" if workers == 1 else "processes"
            stats: dict = {}
            started = time.perf_counter()
            visual_events(S, kinds=kinds, backend=backend, workers=None if workers == 1 else workers,
                          stats=stats)
            total = time.perf_counter() - started
            paths = 0
            for kind in kinds:
                if kind not in stats:
                    print(f"{name:8} {workers:7d} {kind:17} {'none: degree too low':>40}")
                    continue
                s = stats[kind]
                paths += s["paths"]
                print(f"{name:8} {workers:7d} {kind:17} {s['paths']:7d} {s['branches']:8d} {s['arcs']:5d} "
                      f"{s['seconds']:8.1f}")
            print(f"{name:8} {workers:7d} {'total':17} {paths:7d} {'':8} {'':5} {total:8.1f}", flush=True)


if __name__ == "__main__":
    main()
