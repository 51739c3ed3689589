"""Steps 3.1–3.3 of the cell decomposition (Sect. 3.3): the vertical lines and the slabs.

1. *Extremal points* (step 3.1): for polylines, the vertices.
2. *Intersections* (step 3.2): between consecutive vertex longitudes every segment is linear, so
   two segments cross there exactly when their latitude order differs at the two ends.  Both
   take the same latitude at the crossing.
3. *Vertical lines* (step 3.3) at the longitudes of the vertices and the intersections cut the
   chart into slabs, and no two segments cross inside a slab.  The segments spanning a slab are
   sorted by latitude (at its left line, ties by its right one); the cells are the latitude
   intervals between consecutive segments (step 3.4).
"""

from __future__ import annotations

import numpy as np

from .chart import Segments


class Slabs:
    """The chart cut into slabs by the vertical lines, each slab's segments sorted upwards.

    Slab ``s`` lies between ``lines[s]`` and ``lines[s + 1]``; its ``count[s]`` segments are the
    incidences ``start[s] .. start[s] + count[s] - 1`` and its ``count[s] + 1`` cells, bottom to
    top, are ``offset[s] ..``.

    Attributes:
        seg: the chart's :class:`~aspect_dist.graph.sphere.chart.Segments`.
        lines: ``(L,)`` the longitudes of the vertical lines, increasing, from ``-π`` to ``π``.
        g, slab: ``(I,)`` the segment and the slab of each incidence (segment spanning a slab),
            by slab, then upwards.
        yl, yr: ``(I,)`` the latitudes of the incidences at the slab's left and right lines.
        count, start, offset: ``(L - 1,)`` per slab: its number of segments, its first
            incidence, its first cell.
        below: ``(I,)`` the cell just below each incidence (the one above is ``below + 1``).
        n_cells: the number of cells.
    """

    def __init__(self, seg: Segments):
        """Sweep the chart's segments ``seg`` (steps 3.1–3.3)."""
        vertex_lines = np.unique(np.r_[-np.pi, np.pi, seg.x0, seg.x1])
        over_g, over_x, over_y = _crossings(seg, vertex_lines)
        lines = np.unique(np.r_[vertex_lines, over_x])
        over_key, first = np.unique(over_g * len(lines) + np.searchsorted(lines, over_x), return_index=True)
        g, slab = _incidences(lines, seg)
        yl = _at_lines(seg, lines, g, slab, over_key, over_y[first])
        yr = _at_lines(seg, lines, g, slab + 1, over_key, over_y[first])
        order = _slab_order(slab, yl, yr)
        self.seg, self.lines = seg, lines
        self.g, self.slab, self.yl, self.yr = g[order], slab[order], yl[order], yr[order]
        self.count = np.bincount(self.slab, minlength=len(lines) - 1)
        self.start = np.cumsum(self.count) - self.count
        self.offset = np.cumsum(self.count + 1) - (self.count + 1)
        self.below = self.offset[self.slab] + np.arange(len(self.g)) - self.start[self.slab]
        self.n_cells = int(self.offset[-1] + self.count[-1] + 1)

    def locate(self, lam: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """The cells containing the chart points ``(lam, phi)``."""
        slab = np.clip(np.searchsorted(self.lines, lam, side="right") - 1, 0, len(self.count) - 1)
        n = self.count[slab]
        point = np.repeat(np.arange(len(lam)), n)
        inc = np.repeat(self.start[slab], n) + np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
        below = self.seg.at(self.g[inc], lam[point]) < phi[point]
        return self.offset[slab] + np.bincount(point, below, minlength=len(lam)).astype(int)

    def bounds(self, cells: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Latitudes of the segments below and above ``cells`` at ``lam`` (``∓inf`` for the caps)."""
        slab = np.searchsorted(self.offset, cells, side="right") - 1
        k = cells - self.offset[slab]
        lo, hi = np.full(len(cells), -np.inf), np.full(len(cells), np.inf)
        for bound, rank, valid in ((lo, k - 1, k > 0), (hi, k, k < self.count[slab])):
            bound[valid] = self.seg.at(self.g[self.start[slab[valid]] + rank[valid]], lam[valid])
        return lo, hi


def _crossings(seg: Segments, lines: np.ndarray):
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


def _incidences(lines: np.ndarray, seg: Segments) -> tuple[np.ndarray, np.ndarray]:
    """Every (segment, slab) pair with the segment spanning the slab (segment ends are on lines)."""
    i0 = np.searchsorted(lines, seg.x0)
    n = np.searchsorted(lines, seg.x1) - i0
    g = np.repeat(np.arange(len(n)), n)
    return g, np.repeat(i0, n) + np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)


def _at_lines(seg: Segments, lines, g, line, over_key, over_y) -> np.ndarray:
    """Latitudes of segments ``g`` on the vertical lines ``line``, the crossings' where given."""
    y = seg.at(g, lines[line])
    if len(over_key):
        key = g * len(lines) + line
        pos = np.minimum(np.searchsorted(over_key, key), len(over_key) - 1)
        hit = over_key[pos] == key
        y[hit] = over_y[pos[hit]]
    return y
