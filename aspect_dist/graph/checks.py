"""What geometry forces on an aspect graph, checked on every graph it computes.

* **parity**: in an opaque generic view the visible contour is a union of arcs, and an arc that
  is not closed ends at a cusp (the contour goes on hidden by the surface itself) or at a
  T-junction (it passes behind another part of the contour), each the end of exactly one
  visible arc: *cusps + T-junctions is even*.  Transparent, the cusps of each closed contour
  curve are the sign changes of ``V^T H V`` around it: *cusps is even*.
* **catalogue**: across every adjacency the counts change as its events allow
  (:mod:`.catalogue`).  The boundary of two regions may carry several events: curves that
  coincide (crossed at once), and curves crossed one after the other where a sliver between
  them, narrower than the sphere's tolerance, was merged into a region; the change must be the
  sum of one step of each of some of them.  An event is counted once per curve that runs along
  the boundary (a symmetric surface has several at once: the torus's two swallowtails at 45°).
* **symmetry**: for each declared symmetry ``g`` of the surface (:mod:`aspect_dist.surfaces.symmetry`)
  the region of ``g V`` has the aspect of ``V``'s region (mirrored when ``g`` is a reflection, which
  the key does not see); a transparent object's graph is also symmetric under ``V → -V``, which
  sees the same contour from behind.
* **visibility**: in every region's aspect, the visibility propagated along the contour agrees
  with every well-conditioned ray cast (:mod:`.contour.visibility`).
"""

from __future__ import annotations

from collections import Counter

import numpy as np
from scipy.spatial import cKDTree

from ..surfaces.symmetry import surface_symmetries, symmetry_maps
from .catalogue import changes
from .sphere.curves import densified

PASS_TOL = 2e-4      # radians: a curve this close to a boundary piece at three points runs along it
NEAR = 1e-3          # radians: a curve inside a region this close to its boundary with another may lie between them
DENSE = 2e-5         # radians between the points of the curves searched near a boundary piece
CHECKS = ("parity", "catalogue", "symmetry", "visibility")   # the blocks of check_graph, in order


def check_graph(graph) -> dict:
    """The ``checks`` block of an :class:`~aspect_dist.graph.aspect_graph.AspectGraph`:
    ``{"passed": bool, "parity": {...}, "catalogue": {...}, "symmetry": {...}, "visibility": {...}}``,
    each with ``"passed"`` and the regions that fail it."""
    counts = {r.id: _counts(r.aspect_dict()) for r in graph.regions}
    out = {"parity": _parity(counts, graph.opaque), "catalogue": _catalogue(graph, counts),
           "symmetry": _symmetry(graph), "visibility": _visibility(graph)}
    return {"passed": all(c["passed"] for c in out.values()), **out}


def failures(checks: dict) -> list[str]:
    """One line per failed check, naming the regions."""
    lines = []
    if not checks["parity"]["passed"]:
        lines.append(f"parity: regions {checks['parity']['regions']} have an odd count")
    for f in checks["catalogue"]["failures"]:
        lines.append(f"catalogue: regions {f['regions'][0]} and {f['regions'][1]} differ by {f['change']} "
                     f"(cusps, T-junctions, components, holes), which no crossing of {', '.join(f['events'])} makes")
    for f in checks["symmetry"]["failures"]:
        lines.append(f"symmetry: region {f['region']} and its image region {f['image']} under the "
                     f"{f['symmetry']} have different aspects")
    if not checks["visibility"]["passed"]:
        lines.append(f"visibility: in regions {checks['visibility']['regions']} the ray casts disagree with "
                     "the visibility propagated along the contour")
    return lines


def _counts(aspect: dict) -> tuple[int, int, int, int]:
    return aspect["cusps"], aspect["t_junctions"], aspect["image"]["components"], aspect["image"]["holes"]


def _parity(counts: dict, opaque: bool) -> dict:
    odd = sorted(r for r, (c, t, _, _) in counts.items() if (c + t if opaque else c) % 2)
    return {"passed": not odd, "rule": "cusps + T-junctions even" if opaque else "cusps even", "regions": odd}


def _catalogue(graph, counts: dict) -> dict:
    events = _boundary_events(graph)
    failed = []
    for (i, j), kinds in sorted(events.items()):
        change = tuple(b - a for a, b in zip(counts[i], counts[j]))
        if change not in changes(kinds, graph.opaque):
            failed.append({"regions": [i, j], "events": sorted(kinds), "change": list(change)})
    return {"passed": not failed, "adjacencies": len(events), "failures": failed}


def _boundary_events(graph) -> dict:
    """For each pair of adjacent regions, the events that may lie between their sample views, as
    ``Counter(kind: curves)``: each kind on their common boundary as many times as event curves
    run along one piece of it, and the same for the curves inside either region within
    :data:`NEAR` of that boundary (a merged sliver's side, which the way from one region to the
    other may cross too)."""
    edges = {(min(i, j), max(i, j)) for i, j, _ in graph.edges}
    curves: dict[str, list[np.ndarray]] = {}
    for e in graph.events:              # whole event curves: a boundary's pieces overlap where they were cut
        e = e if isinstance(e, dict) else e.to_dict()
        curves.setdefault(e["kind"], []).append(np.asarray(e["view_curve"], dtype=float).reshape(-1, 3))
    along = {kind: _Along(c) for kind, c in curves.items()}
    cells = graph.cells()
    runs: dict[tuple, dict] = {}
    for polyline, kind, (left, right) in cells.boundaries():
        pair = (min(left, right), max(left, right))
        if pair in edges:
            runs.setdefault(pair, {}).setdefault(id(polyline), (polyline, set()))[1].add(kind)
    inner: dict[int, list] = {}
    for polyline, labels, region in cells.inner_pieces():
        inner.setdefault(region, []).append((polyline, labels))
    out = {}
    for pair, pieces in runs.items():
        pieces = list(pieces.values())
        tree = cKDTree(np.concatenate([densified(P, NEAR / 2) for P, _ in pieces]))
        near = [(P, labels) for r in pair for P, labels in inner.get(r, [])
                if np.isfinite(tree.query(densified(P, NEAR / 2), distance_upper_bound=NEAR)[0]).any()]
        events: Counter = Counter()
        for group in (pieces, near):
            most: Counter = Counter()
            for polyline, labels in group:
                for kind in labels:
                    most[kind] = max(most[kind], 1, along[kind].passes(polyline) if kind in along else 0)
            events += most
        out[pair] = events
    return out


class _Along:
    """The curves of one kind, to count those that run along a boundary piece."""

    def __init__(self, curves: list[np.ndarray]):
        points = [densified(c, DENSE) for c in curves]
        self.curve = np.concatenate([np.full(len(p), k) for k, p in enumerate(points)])
        self.index = np.concatenate([np.arange(len(p)) for p in points])
        self.tree = cKDTree(np.concatenate(points))

    def passes(self, piece: np.ndarray) -> int:
        """How many times the curves run along ``piece``: their passes near the piece's middle,
        by the curves that also pass near the points a quarter of the way from either end —
        within :data:`PASS_TOL`, or a tenth of the piece's length for a short one (where
        several curves meet, a curve crossing a short piece comes near all three)."""
        arc = np.r_[0, np.cumsum(np.linalg.norm(np.diff(piece, axis=0), axis=1))]
        tol = min(PASS_TOL, 0.1 * arc[-1])
        marks = [piece[min(np.searchsorted(arc, f * arc[-1]), len(piece) - 1)] for f in (0.25, 0.75, 0.5)]
        near = [np.array(self.tree.query_ball_point(m, tol), dtype=int) for m in marks]
        along = set(self.curve[near[0]]) & set(self.curve[near[1]])
        total = 0
        for c in along:
            idx = np.sort(self.index[near[2][self.curve[near[2]] == c]])
            total += int(len(idx) > 0) + int(np.count_nonzero(np.diff(idx) > 1))
        return total


def _symmetry(graph) -> dict:
    maps = symmetry_maps(surface_symmetries(graph.surface))
    if not graph.opaque:
        maps.append(("antipodal map V -> -V", -np.eye(3)))
    failed = []
    if maps:
        views = np.array([r.sample_view for r in graph.regions])
        keys = [r.aspect_dict()["key"] for r in graph.regions]
        for name, g in maps:
            for r, image in zip(graph.regions, graph.locate_many(views @ g.T)):
                if keys[image] != keys[r.id]:
                    failed.append({"region": r.id, "image": int(image), "symmetry": name})
    return {"passed": not failed, "maps": [name for name, _ in maps], "failures": failed}


def _visibility(graph) -> dict:
    summaries = {r.id: r.aspect_dict().get("visibility") or {} for r in graph.regions}
    bad = sorted(k for k, v in summaries.items() if v.get("disagreements", 0) or v.get("conflicts", 0))
    return {"passed": not bad, "regions": bad}
