"""A graph's aspects against ray-cast rasters, all four counts, at its regions' sample views and at
random views away from its event curves.

    python benchmarks/check_views.py GRAPH_DIR [GRAPH_DIR ...] [--views 200] [--far 2] [--seed 0] [--pixels 200]

Each GRAPH_DIR is the ``--out`` directory of ``aspect-dist graph``.  For each graph:

* **regions**: at every region's sample view, the region's aspect (as written in the graph)
  against :func:`raster.raster_counts` (cusps, T-junctions, components, holes), counted apart
  for the regions larger than 1e-3 sr;
* **random views**: ``--views`` uniform random views farther than ``--far`` degrees from every
  boundary of the regions: each view's ``aspect_at`` against the raster, and its key against
  that of the graph's region containing it (``locate``).

Each view's judgment is appended to ``GRAPH_DIR/check_views-PIXELSpx-seedSEED.jsonl`` as it comes,
so that a check interrupted (a large graph's takes hours) and run again judges only the rest.

The raster (``--pixels`` lines across the image) refines its grid around the aspect's cusps and
junctions (features closer than a pixel), but counts on its own.  Where it disagrees with the
aspect it is cast again with 2 and 3 times as many lines, and the finest is the judgment (the
record keeps all three).  Prints a row per graph and each view that disagrees.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from raster import raster_counts

from aspect_dist.graph.aspect_graph import AspectGraph
from aspect_dist.graph.contour import aspect_at
from aspect_dist.surfaces.rational import implicit_of, surface_from_dict

LARGE = 1e-3      # steradians: the regions whose sample views must all agree
FINER = (2, 3)    # a raster that disagrees is cast again with these times as many lines


def _counts(aspect: dict) -> tuple[int, int, int, int]:
    return aspect["cusps"], aspect["t_junctions"], aspect["image"]["components"], aspect["image"]["holes"]


_SURFACE = {}


def _load(description: dict) -> None:
    """A worker's surface, built once."""
    _SURFACE["surface"] = implicit_of(surface_from_dict(description))


def _judge(args):
    """``(aspect_at's counts, its key, the raster's counts, whether on an event, the finer
    rasters' counts)`` at one view: where the raster disagrees with the aspect, it is cast again
    with :data:`FINER` times as many lines, finest last (two features closer than a pixel)."""
    view, seed, pixels = args
    surface = _SURFACE["surface"]
    a = aspect_at(surface, view, seed=seed)
    counts = (a.cusps, a.t_junctions, a.components, a.holes)
    focus = np.vstack([a.cusp_points, a.junction_points])
    raster = raster_counts(surface, view, pixels, focus=focus)
    finer = [] if raster == counts else [(k * pixels, raster_counts(surface, view, k * pixels, focus=focus))
                                         for k in FINER]
    return counts, a.key, raster, a.on_event is not None, finer


def _judged(pool, record: Path, phase: str, views, seed: int, pixels: int, among=None) -> list:
    """:func:`_judge` at every view (of the indices ``among`` only, if given), each judgment
    appended to ``record`` (JSON lines) as it comes: a check interrupted and run again judges
    only the views not yet recorded.  The judgments recorded, in the order of ``views``."""
    done = {}
    if record.exists():
        for line in record.read_text().splitlines():
            entry = json.loads(line)
            if entry["phase"] == phase:
                done[entry["index"]] = entry
    todo = [k for k, v in enumerate(views) if k not in done or not np.allclose(done[k]["view"], v)
            or done[k]["raster"] != done[k]["counts"] and "finer" not in done[k]]
    todo = todo if among is None else sorted(set(todo) & set(map(int, among)))
    with record.open("a") as out:
        for k, (counts, key, raster, event, finer) in zip(todo, pool.map(_judge, [(views[k], seed, pixels)
                                                                                  for k in todo])):
            done[k] = {"phase": phase, "index": k, "view": list(map(float, views[k])), "counts": [int(c) for c in counts],
                       "key": key, "raster": [int(c) for c in raster], "event": bool(event),
                       "finer": [[p, [int(c) for c in r]] for p, r in finer]}
            out.write(json.dumps(done[k]) + "\n")
            out.flush()
    return [(tuple(done[k]["counts"]), done[k]["key"], tuple(done[k]["finer"][-1][1] if done[k].get("finer")
                                                              else done[k]["raster"]), done[k]["event"],
             bool(done[k].get("finer"))) for k in range(len(views)) if k in done]


def far_views(graph: AspectGraph, count: int, far: float, rng) -> np.ndarray:
    """``count`` uniform random views farther than ``far`` radians from every boundary."""
    curve = np.concatenate([np.asarray(b) for b, _ in graph.boundaries]) if graph.boundaries else np.zeros((0, 3))
    out = []
    while len(out) < count:
        V = rng.normal(size=(4 * count, 3))
        V /= np.linalg.norm(V, axis=1, keepdims=True)
        if len(curve):
            V = V[np.arccos(np.clip(V @ curve.T, -1, 1)).min(axis=1) > far]
        out.extend(V[:count - len(out)])
    return np.array(out)


def check(directory: Path, views: int, far: float, seed: int, workers: int, pixels: int) -> None:
    graph = AspectGraph.read(directory / "aspect_graph.json")
    name = graph.surface.get("name")
    started = time.perf_counter()
    pool = ProcessPoolExecutor(workers, initializer=_load, initargs=(graph.surface,))
    record = directory / f"check_views-{pixels}px-seed{seed}.jsonl"
    samples = [r.sample_view for r in graph.regions]
    large = [r.area > LARGE for r in graph.regions]
    # the views the acceptance counts first: the large regions', the random ones, then the rest
    _judged(pool, record, "region", samples, graph.seed, pixels, among=np.flatnonzero(large))
    V = far_views(graph, views, np.radians(far), np.random.default_rng(seed))
    at_random = _judged(pool, record, "random", V, graph.seed, pixels)
    judged = _judged(pool, record, "region", samples, graph.seed, pixels)
    pool.shutdown()
    region_ok = [_counts(r.aspect_dict()) == raster for r, (_, _, raster, _, _) in zip(graph.regions, judged)]
    refined = sum(j[4] for j in judged)
    for r, ok, (_, _, raster, _, _) in zip(graph.regions, region_ok, judged):
        if not ok:
            print(f"  {name} region {r.id} ({r.area:.1e} sr): graph {_counts(r.aspect_dict())}, raster {raster}, "
                  f"view {np.round(r.sample_view, 6).tolist()}")
    located = graph.locate_many(V)
    raster_ok = key_ok = on_event = 0
    refined += sum(j[4] for j in at_random)
    for v, r, (counts, key, raster, event, _) in zip(V, located, at_random):
        on_event += event
        raster_ok += counts == raster
        key_ok += key == graph.regions[r].aspect_dict()["key"]
        if counts != raster or key != graph.regions[r].aspect_dict()["key"]:
            print(f"  {name} view {np.round(v, 6).tolist()} in region {r}: aspect {counts}, raster {raster}, "
                  f"region {_counts(graph.regions[r].aspect_dict())}")
    print(f"| {name} | {len(graph.regions)} | {sum(region_ok)} | {sum(o for o, l in zip(region_ok, large) if l)} of "
          f"{sum(large)} | {views} | {raster_ok} | {key_ok} | {on_event} | {refined} | {time.perf_counter() - started:.0f} |",
          flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("graphs", nargs="+", type=Path)
    parser.add_argument("--views", type=int, default=200)
    parser.add_argument("--far", type=float, default=2.0, help="degrees from every boundary")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--pixels", type=int, default=200, help="the raster's lines across the image")
    args = parser.parse_args()
    print("| surface | regions | sample views agreeing | regions > 1e-3 sr agreeing | random views | raster agrees "
          "| region's key | on an event | judged on a finer raster | s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for directory in args.graphs:
        check(directory, args.views, args.far, args.seed, args.workers, args.pixels)


if __name__ == "__main__":
    main()
