"""Start paths of each start system for the solves from scratch of every event curve.

    python benchmarks/bench_root_counts.py [--surfaces torus,bean,...] [--kinds parabolic,...]
                                           [--timeout S]

For each built-in surface and event curve, two systems are solved from scratch by a trace: the
critical system ``P = 0, J v = 0, a · v = 1`` of the sweep coordinate (App. C; exact critical
points) and the curve's generic hyperplane section ``X_0 = c*`` (the start of every sweep).
For each the table gives the total degree, the multi-homogeneous Bézout number of the curve's
variable groups (the start used before polyhedral homotopies), the best partition found, the
mixed volume (or, where roots may have zero coordinates, the stable mixed volume and the
polyhedral start's paths), the seconds the mixed cells took, and the start ``auto`` picks.
A mixed-cell search that runs past ``--timeout`` seconds (in a child process) is reported so,
and one that fails (a section where an equation vanishes identically) as ``error``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import time

import numpy as np

from aspect_dist import PolynomialSystem
from aspect_dist.continuation.start.polyhedral import polyhedral_data
from aspect_dist.continuation.start.root_counts import best_partition, choose, partition_count
from aspect_dist.curves.tracer import CurveTracer
from aspect_dist.events.equations import EVENT_CURVES, event_curve
from aspect_dist.surfaces.examples import example_surface, surface_names


def _polyhedral(compiled, queue):
    started = time.perf_counter()
    data = polyhedral_data(compiled, np.random.default_rng(0))
    queue.put((data["counts"], time.perf_counter() - started))


def counts(system: PolynomialSystem, groups, timeout: float) -> dict:
    compiled = system.compile()
    names = system.variable_names
    index = [[names.index(v) for v in g] for g in groups]
    row = {"total_degree": int(np.prod(compiled.degrees(), dtype=object)),
           "groups": partition_count(compiled, index), "best": best_partition(compiled)[0]}
    queue = multiprocessing.Queue()
    child = multiprocessing.Process(target=_polyhedral, args=(compiled, queue))
    child.start()
    child.join(timeout)
    if child.is_alive():
        child.terminate()
        row.update(polyhedral=None, seconds=timeout, failure="timeout")
    elif child.exitcode != 0:           # e.g. a section where an equation vanishes identically
        row.update(polyhedral=None, seconds=0.0, failure="error")
    else:
        found, seconds = queue.get()
        row.update(polyhedral=found["paths"], seconds=seconds,
                   bkk=found.get("mixed_volume", found.get("stable_mixed_volume")))
    row["auto"] = choose({"total_degree": row["total_degree"], "multihomogeneous": min(row["groups"], row["best"]),
                          "polyhedral_paths": row["polyhedral"]})
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--surfaces", default=",".join(surface_names()))
    parser.add_argument("--kinds", default=",".join(EVENT_CURVES))
    parser.add_argument("--timeout", type=float, default=120.0)
    args = parser.parse_args()
    print(f"{'surface':14} {'event curve':17} {'system':9} {'total':>9} {'groups':>8} {'best mh':>8} "
          f"{'BKK':>7} {'poly':>7} {'cells s':>8}  auto")
    for name in args.surfaces.split(","):
        surface = example_surface(name)
        for kind in args.kinds.split(","):
            try:
                curve = event_curve(surface, kind)
            except Exception as exc:            # degree too low for the event: nothing to solve
                print(f"{name:14} {kind:17} none ({exc})")
                continue
            system = PolynomialSystem(curve.equations, variables=curve.variables)
            m = system.n_variables
            tracer = CurveTracer(system, np.zeros(m), np.ones(m), 0, None, 0, curve.groups, None)
            critical, vs = tracer.critical_system()
            x0 = curve.variables[0]
            section = PolynomialSystem([e.subs(x0, 0.3141592653589793) for e in curve.equations],
                                       variables=curve.variables[1:])
            rows = [("critical", critical, [g for g in curve.groups] + [vs]),
                    ("section", section, [[v for v in g if v != str(x0)] for g in curve.groups if
                                          [v for v in g if v != str(x0)]])]
            for label, sys_, groups in rows:
                r = counts(sys_, groups, args.timeout)
                poly = r["failure"] if r["polyhedral"] is None else str(r["polyhedral"])
                bkk = "" if r["polyhedral"] is None else str(r["bkk"])
                print(f"{name:14} {kind:17} {label:9} {r['total_degree']:9d} {r['groups']:8d} {r['best']:8d} "
                      f"{bkk:>7} {poly:>7} {r['seconds']:8.2f}  {r['auto']}", flush=True)


if __name__ == "__main__":
    main()
