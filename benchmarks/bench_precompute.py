"""What ``aspect-dist precompute`` costs per degree, from a random sample of each start system's paths.

    python benchmarks/bench_precompute.py [--degrees 4,5,6] [--kinds ...] [--sample 32]
                                          [--workers 1,2,8,64] [--seed 0]

For each event curve of each degree, builds the critical system ``precompute`` solves at the
generic surface (:func:`aspect_dist.events.generic.generic_system`), tracks ``--sample`` of its
multihomogeneous start paths drawn at random, in one process, in batches of full lanes (32
paths), with the trace's tracker settings, and prints:

* the start paths, the seconds to build the system, and the sample's seconds per path (the
  mean, and its standard error over the batches where there are several);
* how the sampled paths ended, and the estimate ``paths · regular / sample`` of the generic
  count ``N`` (a binomial proportion: its standard error is given);
* the whole solve's core-hours, and its hours on each of ``--workers`` workers (the paths
  divided evenly: an upper bound on the speed-up, which the scheduler's fixed costs lower).

The paths are independent tasks, so the sample is an unbiased estimate of the mean cost; a
path's cost varies (most end at infinity, after an endgame), so the standard error matters.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from aspect_dist import PolynomialSystem, executor, solve
from aspect_dist.continuation.evaluation import LANES
from aspect_dist.continuation.solve import make_plan, track_all
from aspect_dist.curves.witness import CURVE_TRACKING
from aspect_dist.events import generic


def measure(degree: int, name: str, sample: int, seed: int, ex) -> dict:
    started = time.perf_counter()
    system, groups, count = generic.generic_system(generic._curve(name, generic.generic_surface(degree, seed)), seed)
    built = time.perf_counter() - started
    _, plan = make_plan(system, seed=seed, start_system="multihomogeneous", variable_groups=groups,
                        tracker_options=CURVE_TRACKING, max_paths=10 ** 9)
    paths = np.random.default_rng([degree, seed, 5]).choice(count, size=min(sample, count), replace=False)
    ends, batch_seconds = [], []
    for part in np.array_split(paths, max(1, len(paths) // LANES)):      # batches of full lanes
        started = time.perf_counter()
        (results,), _ = track_all(ex, plan, np.sort(part))
        batch_seconds.append((time.perf_counter() - started) / len(part))
        ends += [r.return_code.value for r in results]
    per_path = np.array(batch_seconds)
    regular = ends.count("nonsingular")
    p = regular / len(paths)
    return {"degree": degree, "curve": name, "paths": count, "build_s": built, "sample": len(paths),
            "s_per_path": per_path.mean(),
            "se_per_path": per_path.std(ddof=1) / np.sqrt(len(per_path)) if len(per_path) > 1 else None,
            "ends": {k: ends.count(k) for k in ("nonsingular", "singular", "at_infinity", "failed")},
            "N": count * p, "N_se": count * np.sqrt(p * (1 - p) / len(paths))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--degrees", default="4,5,6")
    parser.add_argument("--kinds", default=None, help="event curves (default: all of each degree)")
    parser.add_argument("--sample", type=int, default=32)
    parser.add_argument("--workers", default="1,2,8,64")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    workers = [int(w) for w in args.workers.split(",")]
    print(f"{'d':>2} {'curve':17} {'start paths':>12} {'build s':>7} {'sample':>6} {'s/path':>12} "
          f"{'regular/inf/sing/failed':>23} {'N estimate':>18} {'core-h':>8} " + " ".join(f"{f'h on {w}':>8}" for w in workers))
    with executor("serial") as ex:
        solve(PolynomialSystem(["x^2 - 1"]), executor=ex)      # load the compiled kernels first
        for degree in (int(d) for d in args.degrees.split(",")):
            kinds = generic.event_curves(degree) if args.kinds is None else [
                k for k in args.kinds.split(",") if k in generic.event_curves(degree)]
            for name in kinds:
                m = measure(degree, name, args.sample, args.seed, ex)
                core_hours = m["paths"] * m["s_per_path"] / 3600
                e = m["ends"]
                se = "" if m["se_per_path"] is None else f" ± {m['se_per_path']:.2f}"
                print(f"{degree:2d} {name:17} {m['paths']:12,d} {m['build_s']:7.1f} {m['sample']:6d} "
                      f"{m['s_per_path']:6.2f}{se:>6} "
                      f"{e['nonsingular']:>8}/{e['at_infinity']}/{e['singular']}/{e['failed']:<6} "
                      f"{m['N']:9,.0f} ± {m['N_se']:<6,.0f} {core_hours:8.1f} "
                      + " ".join(f"{core_hours / w:8.2f}" for w in workers), flush=True)


if __name__ == "__main__":
    main()
