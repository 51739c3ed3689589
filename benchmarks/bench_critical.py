"""The critical points of event curves, from a start system and by monodromy, in the same run.

    python benchmarks/bench_critical.py [--surfaces generic-quartic,bean] [--kinds parabolic]
                                        [--modes exact,monodromy] [--workers 2]

For each surface, event curve and way of finding the critical points (``exact``: the critical
system from its start system; ``monodromy``: from the witness set, stopped by the trace test;
see ``aspect_dist.curves.monodromy``), prints the paths of the critical step, the complex
critical points found (distinct, finite, regular), the real ones in the box, whether the trace is
proved complete, the paths of the whole trace and the seconds.  For monodromy it adds the loops
and the paths of each of its steps.

``generic-quartic`` is the built-in quartic with arbitrary coefficients, smooth at infinity: its
parabolic curve is the complete intersection of degrees 4 and 8, of degree 32 and genus 129, so a
generic linear form has 2·32 + 2·129 - 2 = 320 = 20·d·(d-2)² critical points on it.
"""

from __future__ import annotations

import argparse
import time

import aspect_dist as ad
from aspect_dist.events.tracing import visual_events
from aspect_dist.surfaces.examples import example_surface


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--surfaces", default="generic-quartic")
    parser.add_argument("--kinds", default="parabolic")
    parser.add_argument("--modes", default="exact,monodromy")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    backend = "serial" if args.workers == 1 else "processes"
    print(f"{'surface':15} {'curve':17} {'mode':10} {'critical paths':>14} {'complex':>7} {'real':>5} "
          f"{'complete':>8} {'all paths':>9} {'seconds':>8}")
    with ad.executor(backend, workers=args.workers) as ex:
        ad.solve(ad.PolynomialSystem(["x^2 - 1"]), executor=ex)      # load the compiled kernels first
        for name in args.surfaces.split(","):
            for kind in args.kinds.split(","):
                for mode in args.modes.split(","):
                    stats: dict = {}
                    started = time.perf_counter()
                    visual_events(example_surface(name), kinds=[kind], critical=mode, executor=ex, stats=stats)
                    seconds = time.perf_counter() - started
                    st = stats[kind]
                    print(f"{name:15} {kind:17} {mode:10} {st['paths_by_step']['critical']:14d} "
                          f"{st['complex_critical_points']:7d} {st['critical_points']:5d} "
                          f"{st['proved_complete']!s:>8} {st['paths']:9d} {seconds:8.1f}")
                    if "monodromy" in st:
                        m = st["monodromy"]
                        print(f"{'':15} {'':17} {'':10} loops {m['loops']}, paths by step {m['paths_by_step']}, "
                              f"lost {m['lost_by_step']}, trace defect {m['trace_defect']:.1e}")


if __name__ == "__main__":
    main()
