"""The traced curve as a graph: special points as nodes, polylines between them as arcs."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from ..errors import SolveError

NODE_TOL = 1e-6        # relative distance under which a slice point is a critical or box point
RANK_TOL = 1e-6        # relative singular value under which the curve's Jacobian is rank deficient
SNAP_TOL = 0.05        # a march must end within this fraction of the box of a slice point


@dataclass
class CurveNode:
    """A point of the curve: ``kind`` is ``critical`` (extremal in the sweep coordinate),
    ``singular`` (the curve's Jacobian drops rank), ``boundary`` (on a face of the box)."""

    point: np.ndarray
    kind: str


@dataclass
class CurveArc:
    """A smooth branch between two nodes: ``points (K, n + 1)`` from ``nodes[0]`` to ``nodes[1]``."""

    nodes: tuple[int, int]
    points: np.ndarray


class CurveGraph:
    """Nodes and arcs of a traced curve (the contract's ``aspect-dist curve`` JSON)."""

    def __init__(self, variables, nodes: list[CurveNode], arcs: list[CurveArc]):
        self.variables = list(variables)
        self.nodes = nodes
        self.arcs = arcs
        self.stats: dict = {}   # paths solved and branches marched by the trace

    @property
    def n_components(self) -> int:
        if not self.nodes:
            return 0
        i = [a.nodes[0] for a in self.arcs]
        j = [a.nodes[1] for a in self.arcs]
        from scipy.sparse import coo_matrix            # here, not at import: a solve never needs it
        from scipy.sparse.csgraph import connected_components

        adjacency = coo_matrix((np.ones(len(i)), (i, j)), shape=(len(self.nodes),) * 2)
        return int(connected_components(adjacency, directed=False)[0])

    def degrees(self) -> list[int]:
        """Number of arc ends at each node (a loop counts twice)."""
        d = [0] * len(self.nodes)
        for a in self.arcs:
            d[a.nodes[0]] += 1
            d[a.nodes[1]] += 1
        return d

    def points(self) -> np.ndarray:
        """Every polyline vertex, ``(K, n + 1)``."""
        return np.concatenate([a.points for a in self.arcs]) if self.arcs else np.zeros((0, len(self.variables)))

    def to_dict(self) -> dict:
        return {"variables": self.variables,
                "nodes": [{"point": n.point.tolist(), "kind": n.kind} for n in self.nodes],
                "arcs": [{"nodes": list(a.nodes), "points": a.points.tolist()} for a in self.arcs],
                "components": self.n_components}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), allow_nan=False)

    def __repr__(self) -> str:
        kinds = {}
        for n in self.nodes:
            kinds[n.kind] = kinds.get(n.kind, 0) + 1
        return f"CurveGraph({len(self.nodes)} nodes {kinds}, {len(self.arcs)} arcs, {self.n_components} components)"

    # -- assembly ------------------------------------------------------------------------------
    @classmethod
    def assemble(cls, tracer, names, breaks, at_breaks, mids, at_mids, critical, boundary) -> "CurveGraph":
        """Nodes from the breakpoint slices, arcs by marching every midpoint sample both ways,
        then the pass-through points of the breakpoint hyperplanes merged away."""
        lo, hi = tracer.lo, tracer.hi
        size = float(np.abs(hi - lo).max())
        points, kinds, slots = [], [], []
        for pts in at_breaks:
            slots.append(list(range(len(points), len(points) + len(pts))))
            for p in pts:
                points.append(p)
                kinds.append(_kind(tracer, p, critical, boundary, size))
        starts, c_from, c_to, ends = [], [], [], []
        for k, samples in enumerate(at_mids):
            for s in samples:
                for end in (k, k + 1):
                    starts.append(s)
                    c_from.append(mids[k])
                    c_to.append(breaks[end])
                    ends.append(end)
        arcs = []
        if starts:
            lines, ok, _ = tracer.march(np.array(starts), np.array(c_from), np.array(c_to))
            if not ok.all():
                raise SolveError(f"curve: {int((~ok).sum())} branch(es) could not be followed to the "
                                 "end of their interval")
            for b in range(0, len(starts), 2):
                back, forward = lines[b], lines[b + 1]
                i = _snap(points, slots[ends[b]], back, size)
                j = _snap(points, slots[ends[b + 1]], forward, size)
                polyline = np.concatenate([[points[i]], back[::-1], [starts[b]], forward, [points[j]]])
                arcs.append([i, j, polyline])
        return cls._contract(names, points, kinds, arcs)

    @classmethod
    def _contract(cls, names, points, kinds, arcs) -> "CurveGraph":
        """Join the two arcs at every pass-through point (degree 2, not special); drop the
        pass-through points left without arcs."""
        ends = {}
        for a, (i, j, _) in enumerate(arcs):
            ends.setdefault(i, []).append(a)
            ends.setdefault(j, []).append(a)
        alive = [True] * len(arcs)
        for node, kind in enumerate(kinds):
            at = [a for a in ends.get(node, []) if alive[a]]
            if kind != "regular" or len(at) != 2 or at[0] == at[1]:
                continue
            a, b = at
            ia, ja, pa = arcs[a]
            ib, jb, pb = arcs[b]
            if ja != node:
                ia, ja, pa = ja, ia, pa[::-1]
            if ib != node:
                ib, jb, pb = jb, ib, pb[::-1]
            arcs[a] = [ia, jb, np.concatenate([pa, pb[1:]])]
            alive[b] = False
            ends.setdefault(jb, []).append(a)
        arcs = [arc for arc, keep in zip(arcs, alive) if keep]
        used = {i for i, _, _ in arcs} | {j for _, j, _ in arcs}
        keep = [n for n in range(len(points)) if kinds[n] != "regular" or n in used]
        renumber = {old: new for new, old in enumerate(keep)}
        nodes = [CurveNode(np.asarray(points[n]), kinds[n]) for n in keep]
        return cls(names, nodes, [CurveArc((renumber[i], renumber[j]), p) for i, j, p in arcs])


def _kind(tracer, p, critical, boundary, size) -> str:
    def near(S):
        return len(S) and np.abs(S - p).max(axis=1).min() < NODE_TOL * (1 + size)

    if near(critical):
        return "singular" if _rank_deficient(tracer, p) else "critical"
    if near(boundary):
        return "boundary"
    return "regular"


def _rank_deficient(tracer, p) -> bool:
    _, J = tracer.compiled.evaluate(p[None, :].astype(np.complex128))
    s = np.linalg.svd(J[0], compute_uv=False)
    return bool(s[-1] <= RANK_TOL * max(s[0], 1.0))


def _snap(points, candidates, line, size) -> int:
    """The slice point a march (its polyline ``line``) ended next to: within :data:`SNAP_TOL` of
    the box, or within a few of its last steps (a branch steep in some coordinate, where the
    march's last point, just short of the hyperplane, is still far from it in that coordinate)."""
    if not candidates:
        raise SolveError("curve: a branch reached a hyperplane without any slice point on it")
    end = line[-1]
    d = [np.abs(points[c] - end).max() for c in candidates]
    best = int(np.argmin(d))
    reach = max(SNAP_TOL * size, 4 * float(np.abs(line[-1] - line[-2]).max()) if len(line) > 1 else 0.0)
    if d[best] > reach:
        raise SolveError(f"curve: a branch ended {d[best]:.3g} away from the nearest slice point")
    return candidates[best]
