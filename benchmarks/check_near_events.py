"""The aspect seen from views close to the event curves, against a ray-cast raster.

    python benchmarks/check_near_events.py GRAPH_DIR [GRAPH_DIR ...] [--views 100] [--seed 0]

Each GRAPH_DIR is the ``--out`` directory of ``aspect-dist graph``.  For each graph, ``--views``
views are drawn at angles between 0.01° and 1° (log-uniform) from a random point of a boundary
of its regions, on a random side, across the boundary.  Each view's aspect (``aspect_at``) is
compared with the components and holes of the raster of ``tests/raster.py``, graded around the
contact points of the nearest event point (features near an event are far smaller than a
pixel) and turned to the contour's tangent at the first of them (so that a sliver running
along the contour is resolved all along), and its key with that of the graph's region containing the view (``locate``, on the
boundaries' polylines); a view that ``aspect_at`` reports as on an event is counted apart.
Prints, per graph, the views that agree with the raster, those whose key is their region's,
those on an event, and each view that disagrees.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from raster import raster_topology

from aspect_dist.graph.aspect_graph import AspectGraph
from aspect_dist.graph.contour import aspect_at
from aspect_dist.surfaces.examples import example_surface, surface_names
from aspect_dist.surfaces.implicit import XYZ, ImplicitSurface
from aspect_dist.surfaces.rational import implicit_of


def near_views(graph: AspectGraph, count: int, rng) -> list[tuple[np.ndarray, float, np.ndarray]]:
    """``(view, angle in degrees, focus points)``: views across the boundaries, at 0.01°–1°."""
    pieces = [b for b, _ in graph.boundaries if len(b) >= 2]
    lengths = np.array([np.linalg.norm(np.diff(b, axis=0), axis=1).sum() for b in pieces])
    events = [(np.asarray(e["view_curve"], dtype=float).reshape(-1, 3),
               [np.asarray(c, dtype=float).reshape(-1, 3) for c in e["contact_curves"]]) for e in graph.events]
    out = []
    for _ in range(count):
        b = pieces[rng.choice(len(pieces), p=lengths / lengths.sum())]
        k = rng.integers(len(b) - 1)
        f = rng.random()
        P = (1 - f) * b[k] + f * b[k + 1]
        P /= np.linalg.norm(P)
        n = np.cross(P, b[k + 1] - b[k])
        n /= np.linalg.norm(n)
        angle = 10 ** rng.uniform(-2, 0)
        theta = np.radians(angle) * rng.choice([-1, 1])
        V = np.cos(theta) * P + np.sin(theta) * n
        # the contact points where the event curve passes nearest to the view
        nearest = max(events, key=lambda e: float(np.max(e[0] @ P)))
        i = int(np.argmax(nearest[0] @ P))
        near = [c[min(i, len(c) - 1)] for c in nearest[1]]
        out.append((V, angle, np.array(near).reshape(-1, 3)))
    return out


def tangent(surface, X: np.ndarray, V: np.ndarray) -> np.ndarray:
    """The tangent ``∇F × H V`` at ``X`` of the contour generator ``F = ∇F · V = 0`` seen along ``V``."""
    gradient = np.array([float(g.subs(dict(zip(XYZ, X)))) for g in surface.gradient])
    hessian = np.array([[float(h.subs(dict(zip(XYZ, X)))) for h in row] for row in surface.hessian])
    return np.cross(gradient, hessian @ V)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("graphs", nargs="+")
    parser.add_argument("--views", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"{'surface':16} {'views':>5} {'raster':>6} {'region':>6} {'on event':>8} {'s/view':>7}")
    for directory in args.graphs:
        graph = AspectGraph.read(Path(directory) / "aspect_graph.json")
        name = graph.surface.get("name")
        built_in = name in surface_names()
        surface = implicit_of(example_surface(name) if built_in else ImplicitSurface.from_dict(graph.surface))
        if not graph.boundaries:
            print(f"{name:16} {0:>5}   (no event curve)")
            continue
        rng = np.random.default_rng(args.seed)
        agree, same_key, on_event, wrong = 0, 0, 0, []
        started = time.perf_counter()
        views = near_views(graph, args.views, rng)
        for V, angle, focus in views:
            try:
                a = aspect_at(surface, V, opaque=graph.opaque)
            except Exception as exc:  # noqa: BLE001 (reported, not raised: every view is checked)
                wrong.append((V, angle, "error", None, f"{type(exc).__name__}: {exc}"))
                continue
            if getattr(a, "on_event", None):
                on_event += 1
                continue
            seen = raster_topology(surface, V, focus=focus if len(focus) else None,
                                   along=tangent(surface, focus[0], V) if len(focus) else None)
            region = graph.regions[graph.locate(V)].aspect_dict()["key"]
            agree += seen == (a.components, a.holes)
            same_key += region == a.key
            if seen != (a.components, a.holes) or region != a.key:
                wrong.append((V, angle, (a.components, a.holes), seen, f"{a.key}, region's {region}"))
        per_view = (time.perf_counter() - started) / len(views)
        print(f"{name:16} {len(views):>5} {agree:>6} {same_key:>6} {on_event:>8} {per_view:>7.2f}")
        for V, angle, mine, seen, key in wrong:
            print(f"    view {V.tolist()} at {angle:.3f}°: aspect {mine} ({key}), raster {seen}")


if __name__ == "__main__":
    main()
