"""Crossings of the projected contour, where the contour is cut into *regular arcs*.

Candidates come from a k-d tree on the segments' middles (:func:`~.segments.near_pairs`), then an
exact segment test.  Each crossing is a vertex where two *passes* of the contour meet, one in
front of the other; the arcs before and after each pass are recorded, for the propagation of
visibility along the contour (:mod:`.visibility`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .pieces import Piece
from .segments import near_pairs, segments
from .separation import NEAR_VERTEX


@dataclass
class Arc:
    """A regular arc of the contour: no cusp or crossing inside.

    Attributes:
        points: ``(K, 3)`` on the contour generator (its ends interpolated at crossings).
        ends: its two vertex ids.
        piece: the index of the piece it is cut from (the arcs of a piece follow each other).
    """

    points: np.ndarray
    ends: list
    piece: int


def crossings(images: list[np.ndarray], ends: list[list[int]], tol: float, cusps=()):
    """Proper crossings of the projected polylines: ``(piece a, segment i, s, piece b, segment j, t)``
    with the crossing at ``A_i + s (A_{i+1} - A_i)``.  Two pieces that end at one vertex are not
    crossed there (within ``tol``); the two branches of a cusp (``cusps``: its image point and
    the pieces of its branches, as :func:`~.pieces.cusp_branches` gives them), tangent there
    and apart as the power 3/2 of the distance, do not cross beside it: a crossing of theirs
    within :data:`~.separation.NEAR_VERTEX` segment lengths of it is their chords', and is
    skipped, as :func:`~.separation.separated` does not refine them there."""
    A, B, seg_piece, seg_index = segments(images)
    if len(A) < 2:
        return []
    i, j = near_pairs(A, B, np.linalg.norm(B - A, axis=1))
    d1, d2, w = B[i] - A[i], B[j] - A[j], A[j] - A[i]
    den = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    ok = np.abs(den) > 1e-300
    den = np.where(ok, den, 1.0)
    s = (w[:, 0] * d2[:, 1] - w[:, 1] * d2[:, 0]) / den
    t = (w[:, 0] * d1[:, 1] - w[:, 1] * d1[:, 0]) / den
    hit = ok & (s >= 0) & (s < 1) & (t >= 0) & (t < 1)
    out = []
    for k in np.flatnonzero(hit):
        a, b = seg_piece[i[k]], seg_piece[j[k]]
        ia, ib = seg_index[i[k]], seg_index[j[k]]
        if a == b and abs(int(ia) - int(ib)) <= 1:
            continue
        X = A[i[k]] + s[k] * d1[k]
        reach = NEAR_VERTEX * float(max(np.linalg.norm(d1[k]), np.linalg.norm(d2[k])))
        if any(np.linalg.norm(X - _end(images[a], ends[a], v)) < tol for v in set(ends[a]) & set(ends[b])):
            continue
        if any(a in chain and b in chain and np.linalg.norm(X - c) < reach for c, chain in cusps):
            continue
        out.append((int(a), int(ia), float(s[k]), int(b), int(ib), float(t[k])))
    return out


def _end(image: np.ndarray, ends: list[int], vertex: int) -> np.ndarray:
    """The image point of a piece's end at ``vertex``."""
    return image[0] if ends[0] == vertex else image[-1]


def cut_at_crossings(pieces: list[Piece], basis: np.ndarray, vertices: dict, cusps: list, tol: float):
    """The pieces cut into regular arcs at their crossings in the image (``cusps``: as
    :func:`~.pieces.cusp_branches` gives them).

    Returns:
        ``(arcs, passes)``: the :class:`Arc` list, and for each crossing vertex (added to
        ``vertices`` as ``crossing``) its two passes, each ``(arc in, arc out)`` — the arcs
        before and after it along their piece (None for an arc too short to keep).
    """
    images = [p.points @ basis.T for p in pieces]
    chains = [(c @ basis.T, chain) for c, chain in cusps]
    cuts: dict[int, list] = {k: [] for k in range(len(pieces))}
    for a, ia, s, b, ib, t in crossings(images, [p.ends for p in pieces], tol, chains):
        vertex = len(vertices)
        vertices[vertex] = "crossing"
        cuts[a].append((ia + s, vertex))
        cuts[b].append((ib + t, vertex))
    arcs: list[Arc] = []
    passes: dict[int, list] = {}
    for k, piece in enumerate(pieces):
        before = None
        for Q, ends in _split(piece, cuts[k]):
            if Q is not None:
                arcs.append(Arc(Q, ends, k))
            here = len(arcs) - 1 if Q is not None else None
            if before is not None:
                passes.setdefault(ends[0], []).append((before[1], here))
            before = (ends[1], here)
    return arcs, passes


def _split(piece: Piece, cuts: list[tuple[float, int]]):
    """``piece`` cut at positions ``index + fraction`` along its polyline, at the given vertices:
    ``(points, [start vertex, end vertex])`` in order along it, points None where fewer than
    two are left."""
    P = piece.points
    pts, ends, start = [P[0]], [piece.ends[0]], 0
    out = []
    for position, vertex in sorted(cuts):
        k = int(position)
        f = position - k
        X = (1 - f) * P[k] + f * P[min(k + 1, len(P) - 1)]
        out.append((np.concatenate([np.array(pts), P[start + 1:k + 1], X[None]]), [ends[-1], vertex]))
        pts, ends, start = [X], [vertex], k
    out.append((np.concatenate([np.array(pts), P[start + 1:]]), [ends[-1], piece.ends[1]]))
    return [(Q if len(Q) >= 2 else None, e) for Q, e in out]
