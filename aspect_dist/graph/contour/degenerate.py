"""Views on an event: the degeneracies of the contour that put a view on an event curve."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .crossings import Arc
from .generator import CUSP_AT_NODE, NEWTON_STEPS, ContourGeometry
from .segments import point_segment, segments

EVENT_TOL = 1e-8             # features this close (over the diagonal) put the view on an event
CUSP_PAIR_TOL = 1e-5         # two cusps this close (over the diagonal) are one: the view is on an event
DIP = 1e-3                   # a local minimum of |V^T H V| below this fraction of its largest on the arc is tried as a cusp
NEAR_CROSSINGS = 1e-3        # crossings this close (over the diagonal) are refined before they are compared


def degenerate_events(geometry: ContourGeometry, graph, vertices: dict, arcs: list[Arc], images: list,
                      at: dict, unresolved: bool) -> list[str]:
    """The events whose degeneracy the contour seen along ``V`` has (``at``: each arc end's
    vertex, its point and image point), to within :data:`EVENT_TOL`
    of the diagonal (:data:`CUSP_PAIR_TOL` for two cusps, which meet as the square root of the
    angle to the event) — hidden parts included; each kind once:

    * ``tangent_crossing``: two image arcs closer than any step tells apart
      (``unresolved``, :func:`~.separation.separated`);
    * ``lip`` / ``beak_to_beak``: a singular point of the contour generator, isolated (a lip)
      or where two of its branches cross;
    * ``swallowtail``: two cusps in one, away from any singular point — two cusps that close
      (but not one cusp met twice, within :data:`~.generator.CUSP_AT_NODE`),
      or a zero of ``V^T H V`` along the contour where it does not change sign;
    * ``cusp_crossing``: a cusp's image on a crossing, or on an arc away from the cusp's own;
    * ``triple_point``: two crossings of the image in one.
    """
    size = geometry.size
    kinds = ["tangent_crossing"] if unresolved else []
    degree = graph.degrees()
    singular = [n.point for n in graph.nodes if n.kind == "singular"]
    for n, node in enumerate(graph.nodes):
        if node.kind == "singular":
            kinds.append("lip" if degree[n] == 0 else "beak_to_beak")
    cusps = [v for v, k in vertices.items() if k == "cusp" and v in at]
    for a, u in enumerate(cusps):
        for w in cusps[a + 1:]:
            X = at[u][0]
            if CUSP_AT_NODE * size < np.linalg.norm(X - at[w][0]) < CUSP_PAIR_TOL * size and \
                    all(np.linalg.norm(X - p) >= CUSP_PAIR_TOL * size for p in singular):
                kinds.append("swallowtail")
    for arc in arcs:            # a double zero of V^T H V: two cusps in one, with no sign change
        Q = arc.points
        a = np.abs(geometry.asymptotic(Q))
        dips = np.flatnonzero((a[1:-1] <= a[:-2]) & (a[1:-1] <= a[2:]) & (a[1:-1] < DIP * a.max())) + 1
        for k in dips:
            c = geometry.cusp(Q[k], steps=4 * NEWTON_STEPS, tol=EVENT_TOL)
            reach = max(np.linalg.norm(Q[k + 1] - Q[k]), np.linalg.norm(Q[k] - Q[k - 1]))
            if c is not None and np.linalg.norm(c - Q[k]) < reach and \
                    all(np.linalg.norm(c - at[v][0]) >= CUSP_PAIR_TOL * size for v in cusps):
                kinds.append("swallowtail")
    crossings = np.array([at[v][1] for v, k in vertices.items() if k == "crossing" and v in at]).reshape(-1, 2)
    for u in cusps:
        # the arcs of the cusp's own neighbourhood (a swallowtail's other branch, which passes
        # its cusps as the square of the angle to the event) are left out
        own = {v for arc in arcs if u in arc.ends for v in arc.ends}
        others = [I for arc, I in zip(arcs, images) if not own & set(arc.ends)]
        near = len(crossings) and np.linalg.norm(crossings - at[u][1], axis=1).min() < EVENT_TOL * size
        if others:
            A, B, _, _ = segments(others)
            near = near or point_segment(np.broadcast_to(at[u][1], A.shape), A, B).min() < EVENT_TOL * size
        if near:
            kinds.append("cusp_crossing")
    if _coincident_crossings(geometry, vertices, arcs, at):
        kinds.append("triple_point")
    return sorted(set(kinds))


def _coincident_crossings(geometry: ContourGeometry, vertices: dict, arcs: list[Arc], at: dict) -> bool:
    """Two crossings of the image within :data:`EVENT_TOL` of the diagonal.  A crossing found
    from the polylines' chords is off by their error (about 1e-5 of the diagonal), so each
    crossing within :data:`NEAR_CROSSINGS` of another is first refined by Newton's method: two
    points ``X, Y`` on the contour generator (``F = ∇F · V = 0`` at each) with one image,
    ``B (X - Y) = 0`` (six equations in six unknowns), from the arcs' ends there."""
    size = geometry.size
    ids = [v for v, k in vertices.items() if k == "crossing" and v in at]
    if len(ids) < 2:
        return False
    images = np.array([at[v][1] for v in ids])
    near = sorted({i for pair in cKDTree(images).query_pairs(NEAR_CROSSINGS * size) for i in pair})
    if not near:
        return False
    refined = np.array([_refined_crossing(geometry, [a.points[0] if a.ends[0] == ids[i] else a.points[-1]
                                                     for a in arcs if ids[i] in a.ends]) for i in near])
    return len(cKDTree(refined).query_pairs(EVENT_TOL * size)) > 0


def _refined_crossing(geometry: ContourGeometry, ends: list) -> np.ndarray:
    """The image point of a crossing, refined from the contour points ``ends`` of the arcs that
    meet there (two passes at two depths along ``V``)."""
    V = geometry.V
    B = np.linalg.svd(V[None, :])[2][1:]                  # the image plane's axes
    P = np.array(ends, dtype=float)
    depth = P @ V
    front = depth < depth.mean()
    if front.all() or not front.any():
        return P.mean(axis=0) @ B.T
    Z = np.concatenate([P[front].mean(axis=0), P[~front].mean(axis=0)])
    for _ in range(NEWTON_STEPS):
        F, J = geometry.contour.evaluate(Z.reshape(2, 3).astype(np.complex128))
        r = np.concatenate([F.real.ravel(), B @ (Z[:3] - Z[3:])])
        M = np.zeros((6, 6))
        M[0:2, 0:3], M[2:4, 3:6] = J[0].real, J[1].real
        M[4:6, 0:3], M[4:6, 3:6] = B, -B
        step = np.linalg.lstsq(M, r, rcond=None)[0]
        Z = Z - step
        if np.abs(step).max() < 1e-15 * geometry.size:
            break
    return Z[:3] @ B.T
