"""Close contour arcs refined until their chords cannot be confused.

Near an event two contour arcs run closer than the steps of
:data:`~aspect_dist.graph.contour.generator.MAX_STEP`: from 0.01° off a tangent crossing or a
beak-to-beak, 1e-4 of the diagonal apart, while a chord of a curved arc strays 1e-5 from it; a
fixed step would make or miss crossings there.
"""

from __future__ import annotations

import numpy as np

from ...events.tracing import project_onto
from .generator import ContourGeometry
from .pieces import Piece
from .segments import near_pairs, point_segment

FINEST = 1e-9                # the shortest contour segment, and the closest arcs told apart, over the diagonal
NEAR_VERTEX = 4              # segment lengths from a vertex two pieces end at, where they are not compared
FINEST_SINE = 1e-5           # arcs at a smaller angle, closer than FINEST, coincide
SEPARATION_ROUNDS = 40       # halvings of the segments of close contour arcs
MAX_CONTOUR_POINTS = 100_000    # the most points the contour is refined to


def separated(geometry: ContourGeometry, pieces: list[Piece], basis: np.ndarray,
              cusps: list[tuple[np.ndarray, frozenset]]) -> tuple[list[Piece], bool]:
    """``pieces`` with points added, on the contour, until no two image segments that come
    close can be confused: wherever a segment pair's chord errors (the distance from a
    segment's middle to the curve's point there, in the image) exceed a quarter of what tells
    the two apart — their distance, or the shorter one's length times the sine of the angle
    between them — both are halved.  Segments that share an end, or lie next to a vertex where
    both their pieces end or next to a cusp on its two branches (``cusps``, from
    :func:`~.pieces.cusp_branches`: tangent there), are never compared, and no segment is cut below
    :data:`FINEST` of the diagonal.  Two pieces that coincide in the image — closer than that,
    at an angle below :data:`FINEST_SINE` (seen along the normal of a mirror plane, the two
    halves of the contour) — are told apart by no step: the view is on an event.  Returns the
    pieces and whether some pair is left confused (coincident, or past
    :data:`SEPARATION_ROUNDS` halvings or :data:`MAX_CONTOUR_POINTS` points)."""
    if not pieces:
        return pieces, False
    floor = FINEST * geometry.size
    unresolved = False
    X = np.concatenate([p.points for p in pieces])
    owner = np.concatenate([np.full(len(p.points), n) for n, p in enumerate(pieces)])
    ends = np.array([p.ends for p in pieces])
    cusps = [(c, np.array(sorted(chain))) for c, chain in cusps]
    for _ in range(SEPARATION_ROUNDS):
        first = np.flatnonzero(owner[:-1] == owner[1:])         # segment k runs from X[first[k]]
        start = np.searchsorted(owner, np.arange(len(pieces)))  # each piece's first and last point
        last = np.searchsorted(owner, np.arange(len(pieces)), side="right") - 1
        if len(first) < 2:
            break
        Y = X @ basis.T
        A, B = Y[first], Y[first + 1]
        L = np.linalg.norm(B - A, axis=1)
        i, j = near_pairs(A, B, L)
        shared = np.minimum.reduce([np.linalg.norm(A[i] - A[j], axis=1), np.linalg.norm(A[i] - B[j], axis=1),
                                    np.linalg.norm(B[i] - A[j], axis=1), np.linalg.norm(B[i] - B[j], axis=1)])
        i, j = i[shared > floor], j[shared > floor]
        # the branches leaving one vertex (a cusp's two branches are tangent there) come
        # together at it: pairs near a vertex both their pieces end at, or near a cusp and on
        # its two branches (one may start with a short piece to a joint), are not compared
        a, b = owner[first[i]], owner[first[j]]
        reach = NEAR_VERTEX * np.maximum(L[i], L[j])
        near_vertex = np.zeros(len(i), dtype=bool)
        for ea in (0, 1):
            for eb in (0, 1):
                same = ends[a, ea] == ends[b, eb]
                c = Y[np.where(ea, last[a], start[a])]
                near_vertex |= same & (point_segment(c, A[i], B[i]) < reach) & (point_segment(c, A[j], B[j]) < reach)
        for c, chain in cusps:
            on = np.isin(a, chain) & np.isin(b, chain)
            c = np.broadcast_to(c @ basis.T, A[i].shape)
            near_vertex |= on & (point_segment(c, A[i], B[i]) < reach) & (point_segment(c, A[j], B[j]) < reach)
        i, j, a, b = i[~near_vertex], j[~near_vertex], a[~near_vertex], b[~near_vertex]
        d = np.minimum.reduce([point_segment(A[i], A[j], B[j]), point_segment(B[i], A[j], B[j]),
                               point_segment(A[j], A[i], B[i]), point_segment(B[j], A[i], B[i])])
        close = d < L[i] + L[j]
        i, j, d, a, b = i[close], j[close], d[close], a[close], b[close]
        if not len(i):
            break
        u, v = B[i] - A[i], B[j] - A[j]
        sine = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]) / np.maximum(L[i] * L[j], 1e-300)
        apart = np.maximum(d, np.minimum(L[i], L[j]) * sine)
        candidates = np.unique(np.concatenate([i, j]))
        middles = (X[first[candidates]] + X[first[candidates] + 1]) / 2
        on_curve = np.empty((len(A), 3))
        on_curve[candidates] = project_onto(geometry.contour, middles)
        sag = np.zeros(len(A))
        sag[candidates] = np.linalg.norm((on_curve[candidates] - middles) @ basis.T, axis=1)
        confused = sag[i] + sag[j] > 0.25 * apart
        coincident = confused & (d <= floor) & (sine <= FINEST_SINE) & (a != b)
        split = np.unique(np.concatenate([i[confused], j[confused]]))
        split = split[L[split] > floor]
        unresolved = bool(len(split)) or bool(coincident.any())
        if not len(split) or coincident.any() or len(X) + len(split) > MAX_CONTOUR_POINTS:
            break
        X = np.insert(X, first[split] + 1, on_curve[split], axis=0)
        owner = np.insert(owner, first[split] + 1, owner[first[split]])
    bounds = np.concatenate([[0], np.cumsum(np.bincount(owner, minlength=len(pieces)))])
    for n, p in enumerate(pieces):
        p.points = X[bounds[n]:bounds[n + 1]]
    return pieces, unresolved
