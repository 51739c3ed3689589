"""Clean-up of the curves before the sweep (Sect. 3.3, before step 3.1).

Where curves coincide within :data:`COINCIDE_TOL` (a curve traced twice or in overlapping
pieces, a circle that is both a parabolic and a flecnodal curve) one geometry is kept, carrying
all the labels: a curve is dropped where the kept ones run along it without a gap, and the rest
of it starts and ends on them, at their vertices or at vertices inserted there.  So pieces that
together cover a curve (overlapping, abutting, with other vertices, in any order) separate the
regions that one copy of it does, and an arc ending on a curve meets it, whichever comes first.
Segments longer than :data:`MAX_STEP` are first subdivided along their great circles, and
vertices closer than :data:`SNAP_TOL` are snapped together afterwards.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ...errors import InvalidInputError

UNIT_TOL = 1e-6         # largest deviation of a curve point's norm from 1
MAX_STEP = np.radians(1.0)   # longer segments are subdivided along their great circle
COINCIDE_TOL = 1e-4     # curves closer than this (radians) are one curve
SNAP_TOL = 1e-7         # vertices closer than this (radians) are one vertex


def clean_curves(curves, labels):
    """The curves checked, subdivided, with each geometry once and their close vertices snapped.

    Args:
        curves, labels: as :func:`~aspect_dist.graph.sphere.decompose_sphere` takes them.

    Returns:
        ``(pieces, seg_sets, label_sets)``: the polylines (``(K, 3)`` unit vectors), the label
        set of each of their segments (an ``int`` array per piece, indices into
        ``label_sets``, a list of frozensets of labels).

    Raises:
        InvalidInputError: a curve is not a ``(K, 3)`` array of finite numbers with ``K >= 2``
            or of unit vectors (two consecutive ones antipodal), or ``labels`` is not one string
            per curve.
    """
    curves = _checked_curves(curves, labels)
    pieces, seg_sets, label_sets = _merge_coincident([densified(c) for c in curves], list(labels))
    pieces, seg_sets = _snap(pieces, seg_sets)
    return pieces, seg_sets, label_sets


def _checked_curves(curves, labels) -> list[np.ndarray]:
    """The curves as unit ``(K, 3)`` float arrays; raise :class:`InvalidInputError` if malformed."""
    if isinstance(curves, np.ndarray) or not isinstance(curves, (list, tuple)):
        raise InvalidInputError(f"curves: expected a list of (K, 3) arrays, got {type(curves).__name__}")
    if isinstance(labels, str) or not isinstance(labels, (list, tuple)):
        raise InvalidInputError(f"labels: expected a list of strings, got {type(labels).__name__}")
    if len(labels) != len(curves):
        raise InvalidInputError(f"labels: {len(labels)} labels for {len(curves)} curves")
    out = []
    for i, (curve, label) in enumerate(zip(curves, labels)):
        if not isinstance(label, str):
            raise InvalidInputError(f"labels[{i}]: expected a string, got {label!r}")
        try:
            pts = np.asarray(curve, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"curves[{i}]: expected a (K, 3) array of numbers") from exc
        if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2:
            raise InvalidInputError(f"curves[{i}]: expected a (K, 3) array with K >= 2, got shape {pts.shape}")
        if not np.isfinite(pts).all():
            raise InvalidInputError(f"curves[{i}]: contains NaN or infinite values")
        norm = np.linalg.norm(pts, axis=1)
        bad = np.flatnonzero(np.abs(norm - 1) > UNIT_TOL)
        if len(bad):
            raise InvalidInputError(f"curves[{i}]: point {bad[0]} has length {norm[bad[0]]!r}, expected unit vectors")
        pts = pts / norm[:, None]
        bad = np.flatnonzero(np.einsum("ij,ij->i", pts[:-1], pts[1:]) < -1 + 1e-12)
        if len(bad):
            raise InvalidInputError(f"curves[{i}]: points {bad[0]} and {bad[0] + 1} are antipodal: "
                                    "the segment between them is undefined")
        out.append(pts)
    return out


def densified(pts: np.ndarray, step: float = MAX_STEP) -> np.ndarray:
    """``pts`` with its segments longer than ``step`` (radians) subdivided along their great circles."""
    if len(pts) < 2:
        return pts
    a, b = pts[:-1], pts[1:]
    angle = np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))
    n = np.maximum(np.ceil(angle / step).astype(int), 1)
    if n.max() == 1:
        return pts
    seg = np.repeat(np.arange(len(a)), n)
    t = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / n[seg]
    theta = np.maximum(angle[seg], 1e-300)
    inner = (np.sin((1 - t) * theta)[:, None] * a[seg] + np.sin(t * theta)[:, None] * b[seg]) / np.sin(theta)[:, None]
    inner = np.where((n[seg] == 1)[:, None], a[seg], inner)
    return np.vstack([inner, pts[-1:]])


def _merge_coincident(curves: list[np.ndarray], labels: list[str]):
    """The curves with each geometry once (clean-up before step 3.1).

    Curve by curve, the stretches along which the pieces kept so far run are dropped
    (:func:`_uncovered`) and the curve's label is added to the kept segments along it; what is
    left of it starts and ends on the kept pieces, at their vertices or at points inserted
    into them.

    Returns:
        ``(pieces, seg_sets, label_sets)``: the polylines, the label set (an index into
        ``label_sets``, a list of frozensets) of each of their segments.
    """
    label_sets, index = [], {}

    def set_id(labels: frozenset) -> int:
        if labels not in index:
            index[labels] = len(label_sets)
            label_sets.append(labels)
        return index[labels]

    pieces, seg_sets = [], []
    for pts, label in zip(curves, labels):
        new = [pts]
        if pieces:
            for sets, along in zip(seg_sets, _along(pieces, pts)):
                old, inverse = np.unique(sets[along], return_inverse=True)
                sets[along] = np.array([set_id(label_sets[s] | {label}) for s in old], dtype=int)[inverse]
            inserts = {}
            new = _uncovered(pts, pieces, inserts)
            for p, entries in inserts.items():
                s, _, f = zip(*sorted(entries.values(), key=lambda e: e[:2]))
                pieces[p] = np.insert(pieces[p], np.array(s) + 1, np.array(f), axis=0)
                seg_sets[p] = np.insert(seg_sets[p], s, seg_sets[p][list(s)])
        own = set_id(frozenset([label]))
        pieces += new
        seg_sets += [np.full(len(q) - 1, own, dtype=int) for q in new]
    return pieces, seg_sets, label_sets


def _snap(pieces: list[np.ndarray], seg_sets: list[np.ndarray]):
    """The pieces with their vertices closer than :data:`SNAP_TOL` made one (the lowest-numbered),
    the segments that collapse dropped, and the pieces that collapse to a point dropped."""
    if not pieces:
        return pieces, seg_sets
    points = np.concatenate(pieces)
    pairs = cKDTree(points).query_pairs(SNAP_TOL, output_type="ndarray")
    if len(pairs):
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(points),) * 2)
        n, comp = connected_components(graph, directed=False)
        rep = np.full(n, len(points))
        np.minimum.at(rep, comp, np.arange(len(points)))
        points = points[rep[comp]]
    out, out_sets = [], []
    for p, sets in zip(np.split(points, np.cumsum([len(p) for p in pieces])[:-1]), seg_sets):
        keep = np.r_[True, np.any(p[1:] != p[:-1], axis=1)]
        if keep.sum() >= 2:
            out.append(p[keep])
            out_sets.append(sets[keep[1:]])
    return out, out_sets


def _uncovered(pts: np.ndarray, pieces: list[np.ndarray], inserts: dict) -> list[np.ndarray]:
    """The parts of ``pts`` that the kept ``pieces`` do not cover, each starting (ending) on
    them where it leaves (reaches) them.

    Along ``pts`` lie, in order, its vertices — moved to their nearest point of the kept pieces
    where within :data:`COINCIDE_TOL` — and the kept vertices within :data:`COINCIDE_TOL` of it
    (not beyond its ends).  ``pts`` is covered between two consecutive ones on one kept segment
    (or kept vertices closer than :data:`SNAP_TOL`): only where the kept pieces run along it
    without a gap, however its vertices lie.  The parts are the polylines through the points
    between the covered stretches; those of their points inside a kept segment are recorded in
    ``inserts[piece][k]`` (``k`` the vertex of ``pts`` moved there) as ``(segment, parameter,
    point)``, to be inserted.
    """
    closed = np.array_equal(pts[0], pts[-1])
    n = len(pts) - 1 if closed else len(pts)            # distinct vertices
    points = np.concatenate(pieces)
    size = np.array([len(p) for p in pieces])
    offset = np.cumsum(size) - size
    first, last = np.repeat(offset, size), np.repeat(offset + size - 1, size)   # of each kept vertex's piece

    dist, piece, seg, t, foot = _nearest(pts[:n], pieces)
    moved = dist < COINCIDE_TOL
    foot /= np.linalg.norm(foot, axis=1)[:, None]
    g = offset[piece] + seg                             # the kept segment, by its first vertex
    vertex = np.where(np.linalg.norm(foot - points[g], axis=1) <= SNAP_TOL, g,
                      np.where(np.linalg.norm(foot - points[g + 1], axis=1) <= SNAP_TOL, g + 1, -1))
    reach = COINCIDE_TOL + np.linalg.norm(np.diff(pts, axis=0), axis=1).max()
    kept = np.flatnonzero(cKDTree(pts).query(points, distance_upper_bound=reach)[0] < np.inf)
    kept_dist, _, kept_seg, kept_t, _ = _nearest(points[kept], [pts])
    pos = kept_seg + kept_t                             # along pts
    near = (kept_dist < COINCIDE_TOL) & (closed | ((pos > 0) & (pos < len(pts) - 1)))
    kept, pos = kept[near], pos[near] % n if closed else pos[near]

    # the points along pts, its vertices then the kept ones: on the kept pieces or not, at kept
    # vertex ref or else inside kept segment ref, on the kept segments lo..hi
    on = np.r_[moved, np.ones(len(kept), bool)]
    if not on.any():
        return [pts]
    at_vertex = np.r_[moved & (vertex >= 0), np.ones(len(kept), bool)]
    ref = np.r_[np.where(vertex >= 0, vertex, g), kept]
    lo = np.where(at_vertex, ref - (ref > first[ref]), ref)
    hi = np.where(at_vertex, ref - (ref == last[ref]), ref)
    lo[~on], hi[~on] = 0, -1
    order = np.argsort(np.r_[np.arange(n), pos], kind="stable")
    a, b = order, np.roll(order, -1)                    # consecutive points (the last with the first)
    one_segment = np.maximum(lo[a], lo[b]) <= np.minimum(hi[a], hi[b])
    one_vertex = at_vertex[a] & at_vertex[b] & (np.linalg.norm(points[ref[a]] - points[ref[b]], axis=1) <= SNAP_TOL)
    joined = on[a] & on[b] & (one_segment | one_vertex)
    if closed:              # start after a covered stretch, or else at (and back to) a point on the pieces
        if joined.any():
            shift = int(np.argmax(joined)) + 1
            order, joined = np.roll(order, -shift), np.roll(joined, -shift)
        else:
            shift = int(np.argmax(on[order]))
            order = np.r_[np.roll(order, -shift), order[shift]]
            joined = np.zeros(len(order), bool)
    cut = np.r_[0, np.flatnonzero(joined[:-1]) + 1, len(order)]
    out = []
    for start, stop in itertools.pairwise(cut):
        if stop - start < 2:
            continue
        run = []
        for i in order[start:stop]:
            if at_vertex[i]:
                run.append(points[ref[i]])
            elif not on[i]:
                run.append(pts[i])
            else:
                inserts.setdefault(piece[i], {})[i] = (seg[i], t[i], foot[i])
                run.append(foot[i])
        out.append(np.array(run))
    return out


def _along(pieces: list[np.ndarray], pts: np.ndarray) -> list[np.ndarray]:
    """For each piece, the mask of its segments along ``pts`` (ends and middle within :data:`COINCIDE_TOL`)."""
    points = np.concatenate(pieces)
    reach = COINCIDE_TOL + np.linalg.norm(np.diff(pts, axis=0), axis=1).max()
    near = np.split(cKDTree(pts).query(points, distance_upper_bound=reach)[0] < np.inf,
                    np.cumsum([len(p) for p in pieces])[:-1])
    cand = [np.flatnonzero(n[:-1] & n[1:]) for n in near]
    masks = [np.zeros(len(p) - 1, bool) for p in pieces]
    ends = [np.stack([p[c], p[c + 1], (p[c] + p[c + 1]) / 2]) for p, c in zip(pieces, cand)]
    if sum(len(c) for c in cand):
        q = np.concatenate([e.reshape(-1, 3) for e in ends])
        q /= np.linalg.norm(q, axis=1)[:, None]
        close = np.split(_nearest(q, [pts])[0] < COINCIDE_TOL, np.cumsum([3 * len(c) for c in cand])[:-1])
        for m, c, ok in zip(masks, cand, close):
            m[c] = ok.reshape(3, -1).all(axis=0)
    return masks


def _nearest(q: np.ndarray, pieces: list[np.ndarray]):
    """For each point of ``q``, the nearest point of the pieces' chords, searched among the
    segments at its nearest vertices.

    Returns:
        ``(dist, piece, seg, t, foot)``: the distance, the piece and its segment, the parameter
        along the segment and the nearest point.
    """
    points = np.concatenate(pieces)
    size = np.array([len(p) for p in pieces])
    piece_of = np.repeat(np.arange(len(pieces)), size)
    local = np.arange(len(points)) - np.repeat(np.cumsum(size) - size, size)
    k = min(8, len(points))
    near = cKDTree(points).query(q, k=k)[1].reshape(len(q), k)
    a = np.concatenate([near - 1, near], axis=1)
    valid = np.concatenate([local[near] > 0, local[near] < size[piece_of[near]] - 1], axis=1)
    a = np.where(valid, a, 0)
    start, d = points[a], points[np.minimum(a + 1, len(points) - 1)] - points[a]
    t = np.einsum("qkc,qkc->qk", q[:, None] - start, d) / np.maximum(np.einsum("qkc,qkc->qk", d, d), 1e-300)
    t = np.clip(t, 0, 1)
    foot = start + t[..., None] * d
    dist = np.where(valid, np.linalg.norm(q[:, None] - foot, axis=2), np.inf)
    best = np.argmin(dist, axis=1)
    r = np.arange(len(q))
    a = a[r, best]
    return dist[r, best], piece_of[a], local[a], t[r, best], foot[r, best]
