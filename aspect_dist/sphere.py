"""Step 3 of the algorithm: the regions of the view sphere delimited by the visual event curves (Sect. 3.3).

As in the paper's implementation, the cell decomposition works directly on the discrete
polylines of the curves.  They are seen in a longitude/latitude chart ``(λ, φ)`` — the paper's
``X0``, ``X1`` — after a random rotation (seeded) that keeps every vertex far from the chart's
poles; each polyline segment (subdivided along its great circle if longer than
:data:`MAX_STEP`) is a straight segment of the chart, split where it crosses the seam ``λ = ±π``.

0. *Clean-up*: where curves coincide within :data:`COINCIDE_TOL` (a curve traced twice or in
   overlapping pieces, a circle that is both a parabolic and a flecnodal curve) one geometry is
   kept, carrying all the labels: a curve is dropped where the kept ones run along it without a
   gap, and the rest of it starts and ends on them, at their vertices or at vertices inserted
   there.  So pieces that together cover a curve (overlapping, abutting, with other vertices,
   in any order) separate the regions that one copy of it does, and an arc ending on a curve
   meets it, whichever comes first.  Vertices closer than :data:`SNAP_TOL` are snapped together.
1. *Extremal points* (step 3.1): for polylines, the vertices.
2. *Intersections* (step 3.2): between consecutive vertex longitudes every segment is linear, so
   two segments cross there exactly when their latitude order differs at the two ends.  Both
   take the same latitude at the crossing.
3. *Vertical lines* (step 3.3) at the longitudes of the vertices and the intersections cut the
   chart into slabs, and no two segments cross inside a slab.
4. *Slabs* (step 3.4): the segments spanning a slab are sorted by latitude (at its left line,
   ties by its right one); the cells are the latitude intervals between consecutive segments.
   The area of a cell between ``φ = l1(λ)`` and ``φ = l2(λ)`` is ``∫ (sin l2 - sin l1) dλ``, in
   closed form.  Cells of neighbouring slabs whose intervals overlap along the vertical line
   between them are merged (connected components of the touching cells, across the seam too):
   a curve separates the cells on its two sides, around a dangling end they join, and the top
   (bottom) cells of all slabs make one region around the north (south) pole.  Slivers —
   regions narrower than :data:`COINCIDE_TOL`, which includes all those of area below 1e-9 sr
   and the noise where several curves nearly meet at a point — join their largest neighbour.
   The sample point of a region is, among a fine grid and the middle of its largest cell, the
   one farthest from the curves.

:class:`SphereCells` lists the regions, their adjacency across the curves with the curves'
labels, locates a view in a region, and gives the boundary pieces between regions.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .errors import InvalidInputError

UNIT_TOL = 1e-6         # largest deviation of a curve point's norm from 1
MAX_STEP = np.radians(1.0)   # longer segments are subdivided along their great circle
COINCIDE_TOL = 1e-4     # curves closer than this (radians) are one curve
SNAP_TOL = 1e-7         # vertices closer than this (radians) are one vertex
TOUCH_TOL = 1e-11       # overlap along a vertical line below which two cells do not touch
CONTACT = 1e-3          # regions sharing less boundary than this (radians) only touch where curves meet
POLE_CANDIDATES = 512   # random pole directions among which the chart's pole is chosen
SAMPLE_GRID = 20000     # grid points among which sample views are chosen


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


@dataclass
class _Segments:
    """Chart segments ``(x0, y0) → (x1, y1)`` with ``x0 < x1`` (``x`` longitude, ``y`` latitude)."""

    x0: np.ndarray
    y0: np.ndarray
    x1: np.ndarray
    y1: np.ndarray
    reversed: np.ndarray   # the polyline runs from (x1, y1) to (x0, y0)
    piece: np.ndarray      # index of the polyline piece
    label_set: np.ndarray  # index into the table of label sets

    def at(self, g: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Latitude of segments ``g`` at longitudes ``x`` (exact at the ends)."""
        t = (x - self.x0[g]) / (self.x1[g] - self.x0[g])
        return self.y0[g] * (1 - t) + self.y1[g] * t


class SphereCells:
    """The cell decomposition of the view sphere by a set of curves.

    Attributes:
        regions: the maximal regions, by decreasing area (ties by sample view).
        edges: ``(i, j, label)`` with ``i < j``: regions ``i`` and ``j`` share a boundary piece
            of a curve of that label (at least :data:`CONTACT` long in all: regions that touch
            only where curves meet are not adjacent); one entry per distinct triple, sorted.
    """

    def __init__(self, rotation, lines, segments, incidence, offset, cell_region, pieces, label_sets):
        """The sweep's data (see :func:`decompose_sphere`, which builds it and names the regions)."""
        self.regions: list[Region] = []
        self.edges: list[tuple[int, int, str]] = []
        self._rotation = rotation            # rows: the chart's axes in the original frame
        self._lines = lines                  # longitudes of the vertical lines
        self._seg = segments
        self._g, self._yl, self._yr, self._start, self._count = incidence   # segments by slab, upwards
        self._offset = offset                # first cell of each slab
        self._cell_region = cell_region
        self._pieces = pieces                # the curves after clean-up, original frame
        self._label_sets = label_sets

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
        lam, phi = _to_chart((self._rotation @ (v / norm))[None])
        return int(self._cell_region[self._locate_cells(lam, phi)][0])

    def boundaries(self) -> list[tuple[np.ndarray, str, tuple[int, int]]]:
        """The boundary pieces between regions: ``(polyline (K, 3), label, (left, right))``.

        A piece is a maximal run of one curve with the same regions on its sides and the same
        labels (one entry per label); ``left`` is the region on the left of the polyline's
        direction, seen from outside the sphere.  Dangling pieces (one region on both sides)
        are not listed; pieces shorter than :data:`CONTACT` (where curves meet) are, though
        they make no edge.
        """
        seg, lines = self._seg, self._lines
        if not len(self._g):
            return []
        slab = np.repeat(np.arange(len(self._count)), self._count)
        below = self._offset[slab] + np.arange(len(self._g)) - self._start[slab]
        rev = seg.reversed[self._g]
        nslab = len(self._count)                                     # travel order along the pieces:
        order = np.argsort(self._g * nslab + np.where(rev, nslab - 1 - slab, slab), kind="stable")
        g, slab, rev, below = self._g[order], slab[order], rev[order], below[order]
        yl, yr = self._yl[order], self._yr[order]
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
            pts = _from_chart(np.r_[xs[a], xe[a:b][keep]], np.r_[ys[a], ye[a:b][keep]]) @ self._rotation
            pts = pts[np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-12]]   # seam doubles
            runs.append((tuple(int(k) for k in key[a]), pts))
        out = []
        for piece, group in itertools.groupby(runs, key=lambda run: run[0][0]):
            group = list(group)
            ring = self._pieces[piece]
            if len(group) > 1 and group[0][0] == group[-1][0] and np.array_equal(ring[0], ring[-1]):
                group = [(group[0][0], np.vstack([group[-1][1], group[0][1][1:]]))] + group[1:-1]
            for (_, left, right, labels), pts in group:
                if left != right:
                    out += [(pts, label, (left, right)) for label in sorted(self._label_sets[labels])]
        return out

    def _locate_cells(self, lam: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """The cells containing the chart points ``(lam, phi)``."""
        slab = np.clip(np.searchsorted(self._lines, lam, side="right") - 1, 0, len(self._count) - 1)
        n = self._count[slab]
        point = np.repeat(np.arange(len(lam)), n)
        inc = np.repeat(self._start[slab], n) + np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
        below = self._seg.at(self._g[inc], lam[point]) < phi[point]
        return self._offset[slab] + np.bincount(point, below, minlength=len(lam)).astype(int)

    def _cell_bounds(self, cells: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Latitudes of the segments below and above ``cells`` at ``lam`` (``∓inf`` for the caps)."""
        slab = np.searchsorted(self._offset, cells, side="right") - 1
        k = cells - self._offset[slab]
        lo, hi = np.full(len(cells), -np.inf), np.full(len(cells), np.inf)
        for bound, rank, valid in ((lo, k - 1, k > 0), (hi, k, k < self._count[slab])):
            bound[valid] = self._seg.at(self._g[self._start[slab[valid]] + rank[valid]], lam[valid])
        return lo, hi


def decompose_sphere(curves: list[np.ndarray], labels: list[str], *, seed: int = 0) -> SphereCells:
    """Decompose the view sphere into the regions delimited by ``curves`` (Sect. 3.3).

    Args:
        curves: polylines, each a ``(K, 3)`` array of unit vectors (``K >= 2``), closed when
            the last point is the first (within :data:`SNAP_TOL`), else open: an open curve
            separates regions only together with the curves it ends on or overlaps.
        labels: one label (the visual event kind) per curve.
        seed: seeds the random rotation of the chart; the regions do not depend on it (up to
            the polylines' discretisation).

    Returns:
        The :class:`SphereCells`; the same input and seed give the same output.

    Raises:
        InvalidInputError: a curve is not a ``(K, 3)`` array of finite numbers with ``K >= 2``
            or of unit vectors (two consecutive ones antipodal), or ``labels`` is not one string
            per curve.
    """
    curves = _checked(curves, labels)
    rng = np.random.default_rng(seed)
    pieces, seg_sets, label_sets = _merge_coincident([_densified(c) for c in curves], list(labels))
    pieces, seg_sets = _snap(pieces, seg_sets)
    points = np.concatenate(pieces) if pieces else np.zeros((0, 3))
    for _ in range(8):   # a segment along a meridian would be vertical in the chart: rotate again
        rotation = _rotation(points, rng)
        seg = _chart([p @ rotation.T for p in pieces], seg_sets)
        if not np.any(seg.x0 == seg.x1):
            break

    # steps 3.1–3.3: vertical lines at the vertices and at the crossings
    vertex_lines = np.unique(np.r_[-np.pi, np.pi, seg.x0, seg.x1])
    over_g, over_x, over_y = _crossings(seg, vertex_lines)
    lines = np.unique(np.r_[vertex_lines, over_x])
    over_key, first = np.unique(over_g * len(lines) + np.searchsorted(lines, over_x), return_index=True)
    g, slab = _incidences(lines, seg)
    yl = _at_lines(seg, lines, g, slab, over_key, over_y[first])
    yr = _at_lines(seg, lines, g, slab + 1, over_key, over_y[first])
    order = _slab_order(slab, yl, yr)
    g, slab, yl, yr = g[order], slab[order], yl[order], yr[order]

    # step 3.4: the cells of each slab, their areas, merged across the vertical lines
    count = np.bincount(slab, minlength=len(lines) - 1)
    start = np.cumsum(count) - count
    offset = np.cumsum(count + 1) - (count + 1)
    below = offset[slab] + np.arange(len(g)) - start[slab]     # the cell below each segment
    ncell = int(offset[-1] + count[-1] + 1)
    width = np.diff(lines)
    flux = width[slab] * np.sin((yl + yr) / 2) * np.sinc((yr - yl) / (2 * np.pi))   # ∫ sin φ dλ
    upper, lower = np.empty(ncell), np.empty(ncell)
    upper[below], upper[offset + count] = flux, width
    lower[below + 1], lower[offset] = flux, -width
    area = upper - lower
    length = np.hypot(width[slab] * np.cos((yl + yr) / 2), yr - yl)   # of each segment in its slab
    a, b = _touching(slab, yl, yr, count, offset, below)
    ncomp, comp = connected_components(coo_matrix((np.ones(len(a)), (a, b)), shape=(ncell, ncell)), directed=False)
    root = _absorb_slivers(np.bincount(comp, area, minlength=ncomp), comp[below], comp[below + 1], length)

    cells = SphereCells(rotation, lines, seg, (g, yl, yr, start, count), offset, root[comp], pieces, label_sets)
    _name_regions(cells, area, below, length)
    return cells


def _name_regions(cells: SphereCells, area: np.ndarray, below: np.ndarray, length: np.ndarray) -> None:
    """Give ``cells`` its regions (sample views, areas; numbered by decreasing area) and edges
    (along at least :data:`CONTACT` of boundary: shorter contacts are where curves meet at a
    point, up to their discretisation).

    The sample view of a region is, among the points of a Fibonacci grid and the middle of the
    region's largest cell, the one in the region farthest from the curves (from their vertices
    and chord midpoints, and from the segments just below and above it).
    """
    cell_root = cells._cell_region
    k = np.arange(SAMPLE_GRID) + 0.5
    lam = (k * np.pi * (3 - np.sqrt(5))) % (2 * np.pi) - np.pi
    phi = np.arcsin(1 - 2 * k / SAMPLE_GRID)
    most = np.full(cell_root.max() + 1, -np.inf)
    np.maximum.at(most, cell_root, area)
    candidates = np.flatnonzero(area == most[cell_root])
    largest = candidates[np.unique(cell_root[candidates], return_index=True)[1]]
    slab = np.searchsorted(cells._offset, largest, side="right") - 1
    mid = (cells._lines[slab] + cells._lines[slab + 1]) / 2
    lo, hi = cells._cell_bounds(largest, mid)
    lam = np.r_[lam, mid]
    phi = np.r_[phi, (np.maximum(lo, -np.pi / 2) + np.minimum(hi, np.pi / 2)) / 2]
    cell = np.r_[cells._locate_cells(lam[:SAMPLE_GRID], phi[:SAMPLE_GRID]), largest]
    lo, hi = cells._cell_bounds(cell, lam)
    view = _from_chart(lam, phi) @ cells._rotation
    clearance = np.minimum(phi - lo, hi - phi)
    if cells._pieces:
        mids = [(p[1:] + p[:-1]) / 2 for p in cells._pieces]
        clearance = np.minimum(clearance, cKDTree(np.concatenate(cells._pieces + mids)).query(view)[0])
    region = cell_root[cell]
    order = np.lexsort((-clearance, region))
    best = order[np.r_[True, region[order][1:] != region[order][:-1]]]
    roots = region[best]
    root_area = np.bincount(cell_root, area)[roots]
    ranked = sorted(range(len(roots)), key=lambda r: (-root_area[r], tuple(view[best[r]])))
    number = np.empty(cell_root.max() + 1, dtype=int)
    number[roots[ranked]] = np.arange(len(roots))
    cells.regions = [Region(n, view[best[r]], float(root_area[r])) for n, r in enumerate(ranked)]
    cells._cell_region = number[cell_root]
    down, up = cells._cell_region[below], cells._cell_region[below + 1]
    nset, nreg = len(cells._label_sets), len(roots)
    side = down != up
    low, high = np.minimum(down, up)[side], np.maximum(down, up)[side]
    shared = coo_matrix((length[side], (low, high * nset + cells._seg.label_set[cells._g][side])),
                        shape=(nreg, nreg * nset)).tocsr()      # boundary length, duplicates summed
    long = shared.data >= CONTACT
    first = np.repeat(np.arange(nreg), np.diff(shared.indptr))[long]
    other, sets = np.divmod(shared.indices[long], nset)
    cells.edges = sorted({(int(i), int(j), label)
                          for i, j, s in zip(first, other, sets) for label in cells._label_sets[s]})


def _touching(slab, yl, yr, count, offset, below) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of cells of neighbouring slabs whose latitude intervals overlap by more than
    :data:`TOUCH_TOL` along the vertical line between them (the seam wraps around).

    On that line the cells of the right slab are bounded by its segments' latitudes, in sorted
    order, so the candidates for a cell of the left slab are a range found by binary search (the
    lines together, with the keys ``left slab + 1j * latitude``: complex numbers are ordered
    lexicographically).
    """
    nslab, ncell = len(count), int(offset[-1] + count[-1] + 1)
    right_of = np.r_[np.arange(1, nslab), 0]
    keys = np.roll((slab - 1) % nslab + 1j * yl, -count[0])  # by left slab: slab 0's segments last
    first = np.cumsum(count[right_of]) - count[right_of]
    bounds = []                                               # of the cells on their left, right line
    for y in (yl, yr):
        lo, hi = np.full(ncell, -10.0), np.full(ncell, 10.0)
        lo[below + 1], hi[below] = y, y
        bounds.append((lo, hi))
    (lo_left, hi_left), (lo_right, hi_right) = bounds
    left = np.repeat(np.arange(nslab), count + 1)
    a = np.searchsorted(keys, left + 1j * (lo_right + TOUCH_TOL), side="right") - first[left]
    b = np.searchsorted(keys, left + 1j * (hi_right - TOUCH_TOL), side="left") - first[left]
    n = np.maximum(b - a + 1, 0)
    cell = np.repeat(np.arange(ncell), n)
    other = offset[right_of[left[cell]]] + np.repeat(a, n) + np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    touch = np.minimum(hi_right[cell], hi_left[other]) - np.maximum(lo_right[cell], lo_left[other]) > TOUCH_TOL
    return cell[touch], other[touch]


def _absorb_slivers(comp_area: np.ndarray, a: np.ndarray, b: np.ndarray, length: np.ndarray) -> np.ndarray:
    """The region (a representative component) of each component.

    Components are adjacent across segment pieces (``a[k]`` below, ``b[k]`` above, of length
    ``length[k]``).  Slivers, narrower than :data:`COINCIDE_TOL` (twice the area over the
    perimeter), join their largest neighbour until none is left: they are the regions of area
    below about ``3e-8`` sr (isoperimetric inequality) and the noise where curves nearly meet.
    """
    n = len(comp_area)
    root = np.arange(n)
    while True:
        size = np.bincount(root, comp_area, minlength=n)
        u, v = np.r_[root[a], root[b]], np.r_[root[b], root[a]]
        perimeter = np.bincount(u, np.r_[length, length] * (u != v), minlength=n)
        sliver = (2 * size < COINCIDE_TOL * perimeter) & (root == np.arange(n))
        keep = sliver[u] & (u != v)
        if not keep.any():
            return root
        u, v = u[keep], v[keep]
        order = np.lexsort((-size[v], u))
        u, v = u[order], v[order]
        first = np.r_[True, u[1:] != u[:-1]]
        joins = coo_matrix((np.ones(first.sum()), (u[first], v[first])), shape=(n, n))
        _, group = connected_components(joins, directed=False)
        order = np.lexsort((-size, group))
        rep = np.empty(group.max() + 1, dtype=int)
        lead = np.r_[True, group[order][1:] != group[order][:-1]]
        rep[group[order][lead]] = order[lead]
        root = rep[group[root]]


def _crossings(seg: _Segments, lines: np.ndarray):
    """The crossings of the segments between consecutive vertex longitudes (step 3.2).

    There every segment is linear, so two segments cross exactly when their order at the left
    line (ties broken by the right one) differs from their order at the right line; only slabs
    where that order changes are searched, pair by pair.  At a crossing both segments take the
    same latitude (an end's latitude if one ends there, else the less steep one's).

    Returns:
        ``(g, x, y)``: segment ``g[k]`` is at latitude ``y[k]`` on the crossing's line ``x[k]``
        (for each crossing segment that does not end there).
    """
    g, slab = _incidences(lines, seg)
    yl, yr = seg.at(g, lines[slab]), seg.at(g, lines[slab + 1])
    order = _slab_order(slab, yl, yr)
    g, slab, yl, yr = g[order], slab[order], yl[order], yr[order]
    flagged = np.zeros(len(lines), bool)
    flagged[slab[1:][(slab[1:] == slab[:-1]) & (yr[1:] < yr[:-1])]] = True
    pos = np.flatnonzero(flagged[slab])
    n = np.searchsorted(slab, slab[pos], side="right") - 1 - pos
    i = np.repeat(pos, n)
    j = i + 1 + np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    i, j = i[yr[i] > yr[j]], j[yr[i] > yr[j]]       # yl[i] < yl[j] and yr[i] > yr[j]
    left, right = lines[slab[i]], lines[slab[i] + 1]
    dl, dr = yl[j] - yl[i], yr[i] - yr[j]
    x = np.clip(left + (right - left) * (dl / (dl + dr)), left, right)
    gi, gj = g[i], g[j]
    end_i = (x == seg.x0[gi]) | (x == seg.x1[gi])
    end_j = (x == seg.x0[gj]) | (x == seg.x1[gj])
    slope = np.abs((seg.y1 - seg.y0) / (seg.x1 - seg.x0))
    y = np.where(end_i | (~end_j & (slope[gi] <= slope[gj])), seg.at(gi, x), seg.at(gj, x))
    return np.r_[gi[~end_i], gj[~end_j]], np.r_[x[~end_i], x[~end_j]], np.r_[y[~end_i], y[~end_j]]


def _slab_order(slab: np.ndarray, yl: np.ndarray, yr: np.ndarray) -> np.ndarray:
    """The order of the segments by slab, then latitude at the left line, then at the right one."""
    order = np.argsort(yr, kind="stable")
    return order[np.argsort((slab + 1j * yl)[order], kind="stable")]   # complex: lexicographic


def _incidences(lines: np.ndarray, seg: _Segments) -> tuple[np.ndarray, np.ndarray]:
    """Every (segment, slab) pair with the segment spanning the slab (segment ends are on lines)."""
    i0 = np.searchsorted(lines, seg.x0)
    n = np.searchsorted(lines, seg.x1) - i0
    g = np.repeat(np.arange(len(n)), n)
    return g, np.repeat(i0, n) + np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)


def _at_lines(seg: _Segments, lines, g, line, over_key, over_y) -> np.ndarray:
    """Latitudes of segments ``g`` on the vertical lines ``line``, the crossings' where given."""
    y = seg.at(g, lines[line])
    if len(over_key):
        key = g * len(lines) + line
        pos = np.minimum(np.searchsorted(over_key, key), len(over_key) - 1)
        hit = over_key[pos] == key
        y[hit] = over_y[pos[hit]]
    return y


def _to_chart(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Longitude in ``(-π, π]`` and latitude of unit vectors ``q`` (rows)."""
    lam = np.arctan2(q[:, 1], q[:, 0])
    lam[lam == -np.pi] = np.pi
    return lam, np.arctan2(q[:, 2], np.hypot(q[:, 0], q[:, 1]))


def _from_chart(lam: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Unit vectors (rows) at longitudes ``lam`` and latitudes ``phi``."""
    return np.stack([np.cos(phi) * np.cos(lam), np.cos(phi) * np.sin(lam), np.sin(phi)], axis=1)


def _chart(pieces: list[np.ndarray], seg_sets: list[np.ndarray]) -> _Segments:
    """The chart segments of the (rotated) pieces, in travel order, split at the seam ``λ = ±π``."""
    size = np.array([len(p) for p in pieces], dtype=int)
    lam, phi = _to_chart(np.concatenate(pieces)) if pieces else (np.zeros(0), np.zeros(0))
    tail = np.cumsum(size) - 1
    a = np.setdiff1d(np.arange(size.sum()), tail)          # first vertex of each segment
    la, pa, lb, pb = lam[a], phi[a], lam[a + 1], phi[a + 1]
    east, west = lb - la < -np.pi, lb - la > np.pi         # crossing the seam
    wrap = east | west
    seam = np.where(east, np.pi, -np.pi)
    t = (seam - la) / np.where(east, lb - la + 2 * np.pi, lb - la - 2 * np.pi)
    ps = np.where(wrap, pa + t * (pb - pa), pb)
    rows = np.stack([
        np.stack([la, pa, np.where(wrap, seam, lb), ps], axis=1),
        np.stack([-seam, ps, lb, pb], axis=1),
    ], axis=1).reshape(-1, 4)                                # a segment, then its part past the seam
    piece = np.repeat(np.repeat(np.arange(len(pieces)), size - 1), 2)
    label_set = np.repeat(np.concatenate(seg_sets) if seg_sets else np.zeros(0, int), 2)
    used = np.repeat(np.ones(len(a), bool), 2) & np.c_[np.ones(len(a), bool), wrap].ravel()
    used &= (rows[:, 0] != rows[:, 2]) | (rows[:, 1] != rows[:, 3])
    rows, piece, label_set = rows[used], piece[used], label_set[used]
    rev = rows[:, 0] > rows[:, 2]
    x0, x1 = np.where(rev, rows[:, 2], rows[:, 0]), np.where(rev, rows[:, 0], rows[:, 2])
    y0, y1 = np.where(rev, rows[:, 3], rows[:, 1]), np.where(rev, rows[:, 1], rows[:, 3])
    return _Segments(x0, y0, x1, y1, rev, piece, label_set.astype(int))


def _rotation(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A random rotation (rows: the chart's axes) whose poles are far from ``points``: the
    farthest of :data:`POLE_CANDIDATES` random directions (both ways), with a random spin."""
    candidates = rng.normal(size=(POLE_CANDIDATES, 3))
    candidates /= np.linalg.norm(candidates, axis=1)[:, None]
    pole = candidates[0]
    if len(points):
        tree = cKDTree(points)
        pole = candidates[np.argmax(np.minimum(tree.query(candidates)[0], tree.query(-candidates)[0]))]
    u = np.cross(pole, np.eye(3)[np.argmin(np.abs(pole))])
    u /= np.linalg.norm(u)
    v = np.cross(pole, u)
    spin = rng.uniform(0, 2 * np.pi)
    return np.array([np.cos(spin) * u + np.sin(spin) * v, np.cos(spin) * v - np.sin(spin) * u, pole])


def _densified(pts: np.ndarray) -> np.ndarray:
    """``pts`` with its segments longer than :data:`MAX_STEP` subdivided along their great circles."""
    a, b = pts[:-1], pts[1:]
    angle = np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))
    n = np.maximum(np.ceil(angle / MAX_STEP).astype(int), 1)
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


def _checked(curves, labels) -> list[np.ndarray]:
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
