"""Step 3.4 of the cell decomposition (Sect. 3.3): the cells of the slabs merged into regions.

The area of a cell between ``φ = l1(λ)`` and ``φ = l2(λ)`` is ``∫ (sin l2 - sin l1) dλ``, in
closed form.  Cells of neighbouring slabs whose intervals overlap along the vertical line
between them are merged (connected components of the touching cells, across the seam too): a
curve separates the cells on its two sides, around a dangling end they join, and the top
(bottom) cells of all slabs make one region around the north (south) pole.  Slivers — regions
narrower than :data:`~aspect_dist.graph.sphere.curves.COINCIDE_TOL`, which includes all those of area
below 1e-9 sr and the noise where several curves nearly meet at a point — join their largest
neighbour.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .curves import COINCIDE_TOL
from .sweep import Slabs

TOUCH_TOL = 1e-11       # overlap along a vertical line below which two cells do not touch


def merged_cells(slabs: Slabs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The cells of ``slabs`` merged into regions.

    Returns:
        ``(region, area, length)``: ``(n_cells,)`` a representative cell's component for each
        cell (equal for the cells of one region, not numbered ``0 ..``), ``(n_cells,)`` the
        cells' areas in steradians, ``(I,)`` the length in radians of each incidence's segment
        within its slab.
    """
    s = slabs
    width = np.diff(s.lines)
    flux = width[s.slab] * np.sin((s.yl + s.yr) / 2) * np.sinc((s.yr - s.yl) / (2 * np.pi))   # ∫ sin φ dλ
    upper, lower = np.empty(s.n_cells), np.empty(s.n_cells)
    upper[s.below], upper[s.offset + s.count] = flux, width
    lower[s.below + 1], lower[s.offset] = flux, -width
    area = upper - lower
    length = np.hypot(width[s.slab] * np.cos((s.yl + s.yr) / 2), s.yr - s.yl)
    a, b = _touching(s)
    touch = coo_matrix((np.ones(len(a)), (a, b)), shape=(s.n_cells, s.n_cells))
    ncomp, comp = connected_components(touch, directed=False)
    root = _absorb_slivers(np.bincount(comp, area, minlength=ncomp), comp[s.below], comp[s.below + 1], length)
    return root[comp], area, length


def _touching(slabs: Slabs) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of cells of neighbouring slabs whose latitude intervals overlap by more than
    :data:`TOUCH_TOL` along the vertical line between them (the seam wraps around).

    On that line the cells of the right slab are bounded by its segments' latitudes, in sorted
    order, so the candidates for a cell of the left slab are a range found by binary search (the
    lines together, with the keys ``left slab + 1j * latitude``: complex numbers are ordered
    lexicographically).
    """
    slab, yl, yr, count, offset, below = slabs.slab, slabs.yl, slabs.yr, slabs.count, slabs.offset, slabs.below
    nslab, ncell = len(count), slabs.n_cells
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
