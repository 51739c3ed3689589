"""Tracing a parabolic curve: the torus (a quartic) cut by the paper's eq. (12).

    python benchmarks/bench_curves.py [--backend serial] [--workers N]

Eq. (12) (App. B.1.2, ``aspect_dist.events.equations.parabolic_equation``); with ``F = 0`` it is the
parabolic curve, here known in closed form: the circles ``z = ±r``, ``x² + y² = R²``.
Prints the total time, the paths solved and branches marched, the time per arc,
and the distance of the traced points to the closed form.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import sympy

from aspect_dist import PolynomialSystem, solve
from aspect_dist.curves.trace import trace_curve
from aspect_dist.events.equations import parabolic_equation

R, r = 2, 1


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="serial")
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    x, y, z = sympy.symbols("x y z")
    F = sympy.expand((x**2 + y**2 + z**2 + R**2 - r**2) ** 2 - 4 * R**2 * (x**2 + y**2))
    P = parabolic_equation(F)
    print(f"F: degree 4; eq. (12): degree {sympy.Poly(P, x, y, z).total_degree()}")
    solve(PolynomialSystem(["x^2 - 1"]))        # load the compiled kernels first
    started = time.perf_counter()
    graph = trace_curve([F, P], [x, y, z], (-4, 4), backend=args.backend, workers=args.workers)
    elapsed = time.perf_counter() - started
    pts = graph.points()
    error = np.abs(np.stack([np.abs(pts[:, 2]) - r, np.hypot(pts[:, 0], pts[:, 1]) - R])).max()
    branches = len(graph.arcs)
    print(f"traced: {graph}")
    print(f"{elapsed:.2f} s in all; {graph.stats['paths']} paths solved, {graph.stats['branches']} branches "
          f"marched; {branches} arcs after merging ({elapsed / max(branches, 1):.2f} s per arc)")
    print(f"largest distance of a traced point to the closed form z = ±{r}, x² + y² = {R}²: {error:.2e}")


if __name__ == "__main__":
    main()
