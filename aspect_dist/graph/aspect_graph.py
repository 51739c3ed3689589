"""The aspect graph (Sect. 3): visual events → occlusion → view sphere regions → aspects.

:func:`aspect_graph` runs the paper's four steps, each on the chosen backend:

1. the visual events (:func:`~aspect_dist.events.tracing.visual_events`, Sect. 3.1);
2. for an opaque object, the pieces of their view sphere curves that are visible
   (:mod:`.occlusion`, Sect. 3.2);
3. the decomposition of the view sphere by those curves into maximal regions, with a sample
   view in each and the adjacencies labelled by event (:mod:`.sphere`, Sect. 3.3);
4. the aspect of each region, at its sample view (:mod:`.contour`, Sect. 3.4), one task per region;
5. the checks of what geometry forces on the result (:mod:`.checks`: parity, the catalogue of
   events across every adjacency, the surface's symmetries, the visibility's own casts).

An :class:`AspectGraph` is written as the contract's ``aspect_graph.json`` (which also carries
the boundary curves and seed the regions were built from, so that :meth:`AspectGraph.locate`
works on a graph read back from disk) and as GraphML.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import networkx as nx
import numpy as np

from ..continuation.execution import run_on
from ..continuation.plain import read_json
from ..errors import InvalidInputError
from .checks import check_graph
from .contour import Aspect, aspects_at, unit_view


@dataclass
class Region:
    """A maximal region of the view sphere: its sample view, area (steradians) and aspect."""

    id: int
    sample_view: np.ndarray
    area: float
    aspect: Aspect | dict

    def aspect_dict(self) -> dict:
        return self.aspect.to_dict() if isinstance(self.aspect, Aspect) else self.aspect


class AspectGraph:
    """Regions of the view sphere with their aspects, and the events between them.

    Attributes:
        surface: the surface's description (``to_dict``).
        opaque: whether occluded events were eliminated.
        regions: the :class:`Region` list, by id.
        edges: ``(i, j, event kind)`` for each pair of adjacent regions and separating event.
        events: the visual events (:class:`~aspect_dist.events.tracing.VisualEvent` or dicts).
        boundaries: ``(polyline, kind)``, the curve pieces the regions are bounded by.
        seed: the seed of the decomposition.
        timings: seconds spent in each step.
        completeness: how complete and how certified the traces were
            (:func:`~aspect_dist.events.tracing.completeness`), or None where the events came
            from elsewhere without it.
        checks: what geometry forces on the graph, checked (:func:`~aspect_dist.graph.checks.check_graph`),
            or None for a graph written before the checks.
        run: how the run used its executor: ``backend``, ``workers``, the ``batches`` and
            ``tasks`` it ran and ``task_seconds``, the seconds spent inside tasks summed over the
            workers (on one worker the rest of the run is what the driver did itself).
    """

    def __init__(self, surface: dict, opaque: bool, regions, edges, events, boundaries, seed: int, timings=None,
                 completeness=None, checks=None, run=None):
        self.surface, self.opaque = surface, opaque
        self.completeness = completeness
        self.regions, self.edges, self.events = regions, edges, events
        self.boundaries, self.seed = boundaries, seed
        self.timings = timings or {}
        self._cells = None
        self.checks = checks
        self.run = run or {}

    def locate(self, view) -> int:
        """The id of the region containing the viewing direction ``view``.

        Raises:
            InvalidInputError: ``view`` is not three finite numbers or has length 0.
        """
        return int(self.locate_many(unit_view(view)[None])[0])

    def locate_many(self, views: np.ndarray) -> np.ndarray:
        """``(K,)`` the ids of the regions containing the unit directions ``views`` ``(K, 3)``."""
        return self.cells().locate_many(views)

    def cells(self):
        """The :class:`~aspect_dist.graph.sphere.SphereCells` of the regions (rebuilt from the
        boundaries and the seed for a graph read back from disk)."""
        if self._cells is None:
            self._cells = _cells(self.boundaries, self.seed, self.surface)
        return self._cells

    # -- export -------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        events = [e if isinstance(e, dict) else e.to_dict() for e in self.events]
        return {"surface": self.surface, "opaque": self.opaque,
                "regions": [{"id": r.id, "sample_view": np.asarray(r.sample_view).tolist(), "area": r.area,
                             "aspect": r.aspect_dict()} for r in self.regions],
                "edges": [{"regions": [i, j], "event": k} for i, j, k in self.edges],
                "events": [{k: e[k] for k in ("kind", "view_curve", "surface_curve", "contact_curves")}
                           for e in events],
                "boundaries": [{"event": k, "view_curve": np.asarray(b).tolist()} for b, k in self.boundaries],
                "seed": self.seed, "timings": self.timings, **({"run": self.run} if self.run else {}),
                **({} if self.completeness is None else {"completeness": self.completeness}),
                **({} if self.checks is None else {"checks": self.checks})}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), allow_nan=False)

    def to_networkx(self) -> nx.MultiGraph:
        """Regions as nodes (area, sample view, aspect fields), one edge per separating event."""
        G = nx.MultiGraph()
        for r in self.regions:
            a = r.aspect_dict()
            G.add_node(r.id, area=float(r.area), sample_view=" ".join(f"{c:.17g}" for c in r.sample_view),
                       key=a["key"], cusps=a["cusps"], t_junctions=a["t_junctions"],
                       components=a["image"]["components"], holes=a["image"]["holes"])
        for i, j, k in self.edges:
            G.add_edge(i, j, event=k)
        return G

    def write(self, directory) -> list[Path]:
        """Write ``aspect_graph.json`` and ``aspect_graph.graphml`` into ``directory``."""
        directory = Path(directory)
        paths = [directory / "aspect_graph.json", directory / "aspect_graph.graphml"]
        paths[0].write_text(self.to_json() + "\n")
        nx.write_graphml(self.to_networkx(), paths[1])
        return paths

    @classmethod
    def read(cls, path) -> "AspectGraph":
        """A graph written by :meth:`write` (its JSON file).

        Raises:
            InvalidInputError: the file cannot be read or is not an aspect graph.
        """
        d = read_json(path, "graph")
        try:
            regions = [Region(int(r["id"]), np.array(r["sample_view"], dtype=float), float(r["area"]), r["aspect"])
                       for r in d["regions"]]
            edges = [(int(e["regions"][0]), int(e["regions"][1]), str(e["event"])) for e in d["edges"]]
            boundaries = [(np.array(b["view_curve"], dtype=float).reshape(-1, 3), str(b["event"]))
                          for b in d["boundaries"]]
            return cls(d["surface"], bool(d["opaque"]), regions, edges, d["events"], boundaries, int(d["seed"]),
                       d.get("timings"), d.get("completeness"), d.get("checks"), d.get("run"))
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise InvalidInputError(f"graph: {str(path)!r} is not an aspect graph written by aspect-dist "
                                    f"(missing or malformed {exc})") from None

    def __repr__(self) -> str:
        keys = {r.aspect_dict()["key"] for r in self.regions}
        return (f"AspectGraph({self.surface.get('name')!r}, {'opaque' if self.opaque else 'transparent'}, "
                f"{len(self.regions)} regions, {len(keys)} distinct aspects, {len(self.edges)} edges)")


def _cells(boundaries, seed: int, surface: dict):
    """The view sphere's cells delimited by ``boundaries`` (``(polyline, kind)``), their sample
    views kept off the axes of revolution among the symmetries of ``surface`` (its ``to_dict``)."""
    from ..surfaces.symmetry import axis_views, surface_symmetries
    from .sphere import decompose_sphere

    return decompose_sphere([b for b, _ in boundaries], [k for _, k in boundaries], seed=seed,
                            avoid=axis_views(surface_symmetries(surface)))


def aspect_graph(surface, *, opaque: bool = True, executor=None, backend: str = "serial", workers=None,
                 scheduler: str | None = None, seed: int = 0, kinds=None, critical: str = "sampled", events=None,
                 completeness=None, report=None) -> AspectGraph:
    """The aspect graph of the solid bounded by ``surface``.

    Args:
        surface: an :class:`~aspect_dist.surfaces.implicit.ImplicitSurface` or a closed
            :class:`~aspect_dist.surfaces.rational.RationalSurface`.
        opaque: eliminate the occluded events (step 2); False gives the transparent object's graph.
        executor, backend, workers, scheduler, seed: as for :func:`aspect_dist.continuation.solve`; every
            solve, march and region's aspect of the run runs on that one executor.
        kinds, critical: the event curves to trace (default all) and how their critical points
            are found (see :func:`~aspect_dist.events.tracing.visual_events`).
        events: visual events already computed for this surface (then none is traced), and
            ``completeness``, their ``completeness`` block if known.
        report: called with one line of text as each step starts and ends.

    Raises:
        InvalidInputError: ``surface`` is neither an implicit nor a closed rational surface (a
            patch over a domain bounds no solid), an implicit surface reaches a face of its box,
            or ``kinds`` names an unknown curve.
    """
    from ..events.tracing import completeness as completeness_of
    from ..events.tracing import visual_events
    from ..surfaces.implicit import ImplicitSurface, point_text
    from ..surfaces.parametric import ParametricSurface
    from ..surfaces.rational import RationalSurface, implicit_of
    from .occlusion import occlusion_pieces

    if isinstance(surface, ParametricSurface):
        raise InvalidInputError("surface: a parametric patch over a domain bounds no solid, so it has no aspect graph "
                                "here; give a closed parametrization without a domain (a RationalSurface)")
    if not isinstance(surface, (ImplicitSurface, RationalSurface)):
        raise InvalidInputError(f"surface: the aspect graph needs an ImplicitSurface or a closed RationalSurface, "
                                f"got {type(surface).__name__}")
    if isinstance(surface, ImplicitSurface) and (reached := surface.box_point()) is not None:
        raise InvalidInputError(f"surface: F = 0 reaches the face of its box at ({point_text(reached)}), so within "
                                "the box it bounds no solid and has no aspect graph; give a box that contains "
                                "the whole surface, or a closed surface")
    solid = implicit_of(surface)        # a rational surface's rays and contours: its implicit equation
    say = report or (lambda line: None)

    def work(ex):
        timings = {}
        before = ex.batches, ex.tasks, ex.task_seconds
        started = time.perf_counter()
        found, complete = events, completeness
        if found is None:
            stats = {}
            found = visual_events(surface, kinds=kinds, critical=critical, seed=seed, report=report, executor=ex,
                                  stats=stats)
            complete = completeness_of(stats, critical)
        timings["events"] = time.perf_counter() - started
        say(f"events: {len(found)} arcs in {timings['events']:.1f} s")

        started = time.perf_counter()
        if opaque:
            pieces = occlusion_pieces(solid, found)
        else:
            pieces = [(n, e.view_curve) for n, e in enumerate(found)]
        boundaries = [(P, found[n].kind) for n, P in pieces]
        timings["occlusion"] = time.perf_counter() - started
        say(f"occlusion: {len(boundaries)} visible pieces of {len(found)} event arcs "
            f"in {timings['occlusion']:.2f} s" if opaque else "occlusion: skipped (transparent)")

        started = time.perf_counter()
        cells = _cells(boundaries, seed, surface.to_dict())
        timings["cells"] = time.perf_counter() - started
        say(f"cells: {len(cells.regions)} regions, {len(cells.edges)} adjacencies in {timings['cells']:.2f} s")

        started = time.perf_counter()
        views = np.array([r.sample_view for r in cells.regions])
        aspects = aspects_at(solid, views, opaque=opaque, seed=seed, executor=ex)
        timings["aspects"] = time.perf_counter() - started
        say(f"aspects: {len(aspects)} regions, {len({a.key for a in aspects})} distinct aspects "
            f"in {timings['aspects']:.1f} s")
        regions = [Region(r.id, r.sample_view, float(r.area), a) for r, a in zip(cells.regions, aspects)]
        started = time.perf_counter()
        graph = AspectGraph(surface.to_dict(), bool(opaque), regions, list(cells.edges), found, boundaries, seed,
                            timings, complete)
        graph._cells = cells
        graph.checks = check_graph(graph)
        timings["checks"] = time.perf_counter() - started
        graph.run = {"backend": ex.name, "workers": ex.n_workers, "batches": ex.batches - before[0],
                     "tasks": ex.tasks - before[1], "task_seconds": ex.task_seconds - before[2]}
        say(f"checks: {'passed' if graph.checks['passed'] else 'FAILED'} in {timings['checks']:.2f} s")
        return graph

    return run_on(work, executor, backend, workers, scheduler)
