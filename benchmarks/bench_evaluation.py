"""Compiled (numba) evaluation of F and its Jacobian against the vectorized-numpy reference.

    python benchmarks/bench_evaluation.py [cyclic7] [--batch 5040]

Prints the time per batch of each, their ratio, and the largest difference between them.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from aspect_dist import example_system
from aspect_dist.continuation.evaluation import evaluate_numpy


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        fn()
        times.append(time.perf_counter() - started)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("systems", nargs="*", default=["cyclic7", "katsura8", "eco6"])
    parser.add_argument("--batch", type=int, default=5040)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'system':10} {'batch':>6} {'numba ms':>9} {'numpy ms':>9} {'speed-up':>9} {'max diff':>9}")
    for name in args.systems:
        system = example_system(name).compile()
        homogeneous = system.homogenize([list(range(system.n_variables))])
        Y = rng.normal(size=(args.batch, homogeneous.n_columns)) + 1j * rng.normal(size=(args.batch, homogeneous.n_columns))
        F, J = homogeneous.evaluate(Y)
        F2, J2 = evaluate_numpy(homogeneous, Y)
        diff = max(np.abs(F - F2).max() / np.abs(F2).max(), np.abs(J - J2).max() / np.abs(J2).max())
        fast = best_of(lambda: homogeneous.evaluate(Y), 20)
        slow = best_of(lambda: evaluate_numpy(homogeneous, Y), 3)
        print(f"{name:10} {args.batch:6d} {fast * 1e3:9.2f} {slow * 1e3:9.2f} {slow / fast:9.1f} {diff:9.1e}")


if __name__ == "__main__":
    main()
