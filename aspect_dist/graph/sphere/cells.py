"""The regions of the view sphere delimited by the visual event curves (Sect. 3.3, step 3.4).

:func:`decompose_sphere` runs the steps — clean-up of the curves (:mod:`.curves`), the chart
(:mod:`.chart`), the sweep (:mod:`.sweep`), the cells merged into regions (:mod:`.merge`) — and
:class:`SphereCells` holds the result: the regions with their sample views and areas, their
adjacency across the curves with the curves' labels, the location of a view in a region, and
the boundary pieces between regions.  The sample view of a region is, among a fine grid and the
middle of its largest cell, the one farthest from the curves and from the special views given
(the axes of a surface of revolution).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.spatial import cKDTree

from ...errors import InvalidInputError
from .chart import from_chart, rotated_chart, to_chart
from .curves import clean_curves
from .merge import merged_cells
from .sweep import Slabs

CONTACT = 1e-3          # regions sharing less boundary than this (radians) only touch where curves meet
SAMPLE_GRID = 20000     # grid points among which sample views are chosen
LOCATE_CHUNK = 20000    # views located at once (the work grows with the segments per slab)


@dataclass
class Region:
    """A maximal region of the view sphere.

    Attributes:
        id: its index in :attr:`SphereCells.regions`.
        sample_view: ``(3,)`` a unit view well inside the region (original frame).
        area: its area in steradians.
    """

    id: int
    sample_view: np.ndarray
    area: float


def decompose_sphere(curves: list[np.ndarray], labels: list[str], *, seed: int = 0, avoid=None) -> SphereCells:
    """Decompose the view sphere into the regions delimited by ``curves`` (Sect. 3.3).

    Args:
        curves: polylines, each a ``(K, 3)`` array of unit vectors (``K >= 2``), closed when
            the last point is the first (within :data:`~aspect_dist.graph.sphere.curves.SNAP_TOL`),
            else open: an open curve separates regions only together with the curves it ends
            on or overlaps.
        labels: one label (the visual event kind) per curve.
        seed: seeds the random rotation of the chart; the regions do not depend on it (up to
            the polylines' discretisation).
        avoid: ``(k, 3)`` unit views that the sample views keep away from as from the curves:
            special views with no curve through them (the axes of a surface of revolution).

    Returns:
        The :class:`SphereCells`; the same input and seed give the same output.

    Raises:
        InvalidInputError: a curve is not a ``(K, 3)`` array of finite numbers with ``K >= 2``
            or of unit vectors (two consecutive ones antipodal), or ``labels`` is not one string
            per curve.
    """
    pieces, seg_sets, label_sets = clean_curves(curves, labels)
    rotation, seg = rotated_chart(pieces, seg_sets, np.random.default_rng(seed))
    avoid = np.zeros((0, 3)) if avoid is None else np.asarray(avoid, dtype=float).reshape(-1, 3)
    return SphereCells(rotation, Slabs(seg), pieces, label_sets, avoid)


class SphereCells:
    """The cell decomposition of the view sphere by a set of curves.

    Attributes:
        regions: the maximal regions, by decreasing area (ties by sample view).
        edges: ``(i, j, label)`` with ``i < j``: regions ``i`` and ``j`` share a boundary piece
            of a curve of that label (at least :data:`CONTACT` long in all: regions that touch
            only where curves meet are not adjacent); one entry per distinct triple, sorted.
    """

    def __init__(self, rotation: np.ndarray, slabs: Slabs, pieces: list[np.ndarray], label_sets: list[frozenset],
                 avoid: np.ndarray):
        """The regions of the swept chart (step 3.4; :func:`decompose_sphere` runs the steps before).

        Args:
            rotation: ``(3, 3)`` rows: the chart's axes in the original frame.
            slabs: the sweep of the chart's segments.
            pieces: the curves after clean-up, ``(K, 3)`` each, original frame.
            label_sets: the label set of each index in ``slabs.seg.label_set``.
            avoid: ``(k, 3)`` views the sample views keep away from.
        """
        self._rotation, self._slabs, self._avoid = rotation, slabs, avoid
        self._pieces, self._label_sets = pieces, label_sets
        root, area, length = merged_cells(slabs)
        cell, view, clearance = self._candidate_views(root, area)
        self._cell_region, self.regions = _numbered_regions(root, area, cell, view, clearance)
        self.edges = self._edges(length)

    def locate(self, view) -> int:
        """The id of the region containing the direction ``view`` (any nonzero 3-vector)."""
        try:
            v = np.asarray(view, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"view: expected 3 numbers, got {view!r}") from exc
        if v.shape != (3,):
            raise InvalidInputError(f"view: expected 3 numbers, got shape {v.shape}")
        if not np.isfinite(v).all():
            raise InvalidInputError(f"view: contains NaN or infinite values: {v}")
        norm = np.linalg.norm(v)
        if norm == 0:
            raise InvalidInputError("view: has length 0")
        return int(self.locate_many((v / norm)[None])[0])

    def locate_many(self, views: np.ndarray) -> np.ndarray:
        """``(K,)`` the ids of the regions containing the unit directions ``views`` ``(K, 3)``
        (unchecked; located :data:`LOCATE_CHUNK` at a time)."""
        views = np.asarray(views, dtype=float).reshape(-1, 3)
        out = np.empty(len(views), dtype=int)
        for start in range(0, len(views), LOCATE_CHUNK):
            lam, phi = to_chart(views[start:start + LOCATE_CHUNK] @ self._rotation.T)
            out[start:start + LOCATE_CHUNK] = self._cell_region[self._slabs.locate(lam, phi)]
        return out

    def boundaries(self) -> list[tuple[np.ndarray, str, tuple[int, int]]]:
        """The boundary pieces between regions: ``(polyline (K, 3), label, (left, right))``.

        A piece is a maximal run of one curve with the same regions on its sides and the same
        labels (one entry per label); ``left`` is the region on the left of the polyline's
        direction, seen from outside the sphere.  Dangling pieces (one region on both sides)
        are not listed; pieces shorter than :data:`CONTACT` (where curves meet) are, though
        they make no edge.
        """
        out = []
        for piece, group in itertools.groupby(self._runs(), key=lambda run: run[0][0]):
            group = list(group)
            ring = self._pieces[piece]
            if len(group) > 1 and group[0][0] == group[-1][0] and np.array_equal(ring[0], ring[-1]):
                group = [(group[0][0], np.vstack([group[-1][1], group[0][1][1:]]))] + group[1:-1]
            for (_, left, right, labels), pts in group:
                if left != right:
                    out += [(pts, label, (left, right)) for label in sorted(self._label_sets[labels])]
        return out

    def inner_pieces(self) -> list[tuple[np.ndarray, frozenset, int]]:
        """The pieces of curves with one region on both sides: ``(polyline (K, 3), labels,
        region)`` — the boundary of a sliver merged into its neighbour, the end of a curve that
        stops inside a region.  The aspect need not be the same on their two sides."""
        return [(pts, self._label_sets[labels], left) for (_, left, right, labels), pts in self._runs()
                if left == right]

    def _runs(self) -> list[tuple[tuple[int, int, int, int], np.ndarray]]:
        """The runs of the pieces, in travel order: ``((piece, left, right, label set), polyline)``
        for each maximal run of incidences with the same key (a closed piece's first and last
        runs may be one)."""
        s = self._slabs
        seg, lines = s.seg, s.lines
        if not len(s.g):
            return []
        rev = seg.reversed[s.g]
        nslab = len(s.count)                                         # travel order along the pieces:
        order = np.argsort(s.g * nslab + np.where(rev, nslab - 1 - s.slab, s.slab), kind="stable")
        g, slab, rev, below = s.g[order], s.slab[order], rev[order], s.below[order]
        yl, yr = s.yl[order], s.yr[order]
        up, down = self._cell_region[below + 1], self._cell_region[below]
        key = np.stack([seg.piece[g], np.where(rev, down, up), np.where(rev, up, down), seg.label_set[g]], axis=1)
        xs, ys = np.where(rev, lines[slab + 1], lines[slab]), np.where(rev, yr, yl)
        xe, ye = np.where(rev, lines[slab], lines[slab + 1]), np.where(rev, yl, yr)
        vertex = xe == np.where(rev, seg.x0[g], seg.x1[g])    # the run's points: segment ends
        cut = np.r_[0, np.flatnonzero(np.any(key[1:] != key[:-1], axis=1)) + 1, len(g)]
        runs = []
        for a, b in itertools.pairwise(cut):
            keep = vertex[a:b].copy()
            keep[-1] = True
            pts = from_chart(np.r_[xs[a], xe[a:b][keep]], np.r_[ys[a], ye[a:b][keep]]) @ self._rotation
            pts = pts[np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-12]]   # seam doubles
            runs.append((tuple(int(k) for k in key[a]), pts))
        return runs

    def _candidate_views(self, root: np.ndarray, area: np.ndarray):
        """Candidate sample views: the points of a Fibonacci grid and the middle of each
        region's largest cell (``root``: each cell's region, ``area``: each cell's area).

        Returns:
            ``(cell, view, clearance)``: the cell of each candidate, its view (original frame)
            and its distance to the curves (to their vertices and chord midpoints, and to the
            segments just below and above it) and to the views to avoid.
        """
        s = self._slabs
        k = np.arange(SAMPLE_GRID) + 0.5
        lam = (k * np.pi * (3 - np.sqrt(5))) % (2 * np.pi) - np.pi
        phi = np.arcsin(1 - 2 * k / SAMPLE_GRID)
        most = np.full(root.max() + 1, -np.inf)
        np.maximum.at(most, root, area)
        candidates = np.flatnonzero(area == most[root])
        largest = candidates[np.unique(root[candidates], return_index=True)[1]]
        slab = np.searchsorted(s.offset, largest, side="right") - 1
        mid = (s.lines[slab] + s.lines[slab + 1]) / 2
        lo, hi = s.bounds(largest, mid)
        lam = np.r_[lam, mid]
        phi = np.r_[phi, (np.maximum(lo, -np.pi / 2) + np.minimum(hi, np.pi / 2)) / 2]
        cell = np.r_[s.locate(lam[:SAMPLE_GRID], phi[:SAMPLE_GRID]), largest]
        lo, hi = s.bounds(cell, lam)
        view = from_chart(lam, phi) @ self._rotation
        clearance = np.minimum(phi - lo, hi - phi)
        near = [self._avoid] + self._pieces + [(p[1:] + p[:-1]) / 2 for p in self._pieces]
        if sum(map(len, near)):
            clearance = np.minimum(clearance, cKDTree(np.concatenate(near)).query(view)[0])
        return cell, view, clearance

    def _edges(self, length: np.ndarray) -> list[tuple[int, int, str]]:
        """The adjacent regions, along at least :data:`CONTACT` of boundary (shorter contacts
        are where curves meet at a point, up to their discretisation); ``length``: of each
        incidence's segment within its slab."""
        s = self._slabs
        down, up = self._cell_region[s.below], self._cell_region[s.below + 1]
        nset, nreg = len(self._label_sets), len(self.regions)
        side = down != up
        low, high = np.minimum(down, up)[side], np.maximum(down, up)[side]
        shared = coo_matrix((length[side], (low, high * nset + s.seg.label_set[s.g][side])),
                            shape=(nreg, nreg * nset)).tocsr()      # boundary length, duplicates summed
        long = shared.data >= CONTACT
        first = np.repeat(np.arange(nreg), np.diff(shared.indptr))[long]
        other, sets = np.divmod(shared.indices[long], nset)
        return sorted({(int(i), int(j), label)
                       for i, j, k in zip(first, other, sets) for label in self._label_sets[k]})


def _numbered_regions(root, area, cell, view, clearance) -> tuple[np.ndarray, list[Region]]:
    """The regions numbered by decreasing area (ties by sample view), each with the candidate
    view of its cells farthest from the curves.

    Args:
        root, area: each cell's region (a representative) and area.
        cell, view, clearance: the candidate views (:meth:`SphereCells._candidate_views`).

    Returns:
        ``(cell_region, regions)``: each cell's region id, the :class:`Region` list.
    """
    region = root[cell]
    order = np.lexsort((-clearance, region))
    best = order[np.r_[True, region[order][1:] != region[order][:-1]]]
    roots = region[best]
    root_area = np.bincount(root, area)[roots]
    ranked = sorted(range(len(roots)), key=lambda r: (-root_area[r], tuple(view[best[r]])))
    number = np.empty(root.max() + 1, dtype=int)
    number[roots[ranked]] = np.arange(len(roots))
    return number[root], [Region(n, view[best[r]], float(root_area[r])) for n, r in enumerate(ranked)]
