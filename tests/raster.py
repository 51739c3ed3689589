"""An independent count of the image's components and holes: the object ray-cast on a pixel grid
and the pixel sets labelled with scipy.ndimage (no contour, no curve tracing involved)."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from aspect_dist.graph.aspects import image_basis
from aspect_dist.surfaces.rays import RayCaster

FINEST = 1e-8     # the finest spacing of a graded grid, over the box diagonal
GRADING = 40      # lines on either side of a focus point, per axis


def raster_mask(surface, view, pixels: int = 200, focus=None, along=None):
    """The object's image seen along ``view`` on a grid of ``pixels`` lines a side over the box:
    ``(inside (n1, n2) bool, coordinates u (n1,), basis (2, 3), centre (3,))``, pixel ``[i, j]``
    at ``centre + u[i] basis[0] + v[j] basis[1]``.  The grid is square (``v = u``) unless
    ``focus`` gives points ``(m, 3)`` near which features may be far smaller than a pixel
    (views close to an event curve): then lines are added, on both axes, at distances growing
    geometrically from :data:`FINEST` of the diagonal to a pixel on either side of each focus
    point's image, and ``v`` is returned too: ``(inside, (u, v), basis, centre)``.  Labelling
    pixels by grid adjacency needs no uniform spacing, only a grid that resolves the features.
    ``along`` (a direction) turns the grid's first axis to its image, so that the graded lines
    parallel to it resolve a sliver running that way all along (the thin hole between two
    contour arcs beside their tangent crossing)."""
    V = np.asarray(view, dtype=float)
    V = V / np.linalg.norm(V)
    basis = image_basis(V)
    if along is not None:
        a = np.asarray(along, dtype=float) @ basis.T
        a /= np.linalg.norm(a)
        basis = np.array([a @ basis, np.cross(V, a @ basis)])
    lo, hi = surface.box
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    centre = 0.5 * (lo + hi)
    u = np.linspace(-radius, radius, pixels)
    axes = [u, u]
    if focus is not None:
        F = (np.asarray(focus, dtype=float).reshape(-1, 3) - centre) @ basis.T
        steps = np.geomspace(FINEST * 2 * radius, u[1] - u[0], GRADING)
        axes = [np.unique(np.concatenate([u, *(c + s * steps for c in F[:, k] for s in (-1, 1))]))
                for k in range(2)]
        axes = [a[np.abs(a) <= radius] for a in axes]
    a, b = np.meshgrid(*axes, indexing="ij")
    X = centre + a.reshape(-1, 1) * basis[0] + b.reshape(-1, 1) * basis[1]
    inside = ~np.isnan(RayCaster(surface).roots(X, V)).all(axis=1)
    inside = inside.reshape(len(axes[0]), len(axes[1]))
    return (inside, u, basis, centre) if focus is None else (inside, tuple(axes), basis, centre)


def hole_pixels(inside: np.ndarray) -> np.ndarray:
    """The pixels outside the object that the border cannot reach (4-connected, dual to the
    8-connected object)."""
    background, _ = ndimage.label(~inside)
    border = np.unique(np.concatenate([background[0], background[-1], background[:, 0], background[:, -1]]))
    return (background > 0) & ~np.isin(background, border)


def raster_topology(surface, view, pixels: int = 200, focus=None, along=None) -> tuple[int, int]:
    """``(components, holes)`` of the image of ``surface`` seen along ``view`` (``focus`` and
    ``along``: as for :func:`raster_mask`).  Hole pixels touching at a corner belong to one
    hole, as in :meth:`ParametricRaster.topology`: a hole that ends in a cusp of the contour
    narrows below any pixel at its tip, most of all on a graded grid, whose cells near a
    focus point are long and thin."""
    inside = raster_mask(surface, view, pixels, focus, along)[0]
    eight = np.ones((3, 3), dtype=bool)
    _, components = ndimage.label(inside, structure=eight)
    _, holes = ndimage.label(hole_pixels(inside), structure=eight)
    return components, holes


def _nodes(patch, axis: int, spacing: float) -> np.ndarray:
    """Parameter values along ``axis`` of a chart whose images are at most ``spacing`` apart
    (the speed ``|X_u|`` taken as its largest over a few lines across)."""
    fine = np.linspace(patch.lo[axis], patch.hi[axis], 2001)
    across = np.linspace(patch.lo[1 - axis], patch.hi[1 - axis], 9)
    speed = np.zeros(len(fine))
    for c in across:
        UV = np.empty((len(fine), 2))
        UV[:, axis], UV[:, 1 - axis] = fine, c
        speed = np.maximum(speed, np.linalg.norm(patch.jacobian(UV)[:, :, axis], axis=1))
    arc = np.concatenate([[0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(fine))])
    n = int(np.ceil(1.1 * arc[-1] / spacing)) + 1
    return np.interp(np.linspace(0, arc[-1], n), arc, fine)



def _in_triangle(P, A, B, C) -> np.ndarray:
    """Whether each point of ``P`` lies in its triangle ``(A, B, C)`` (edges included, to
    round-off, so that a point on an edge shared by two triangles counts)."""
    e1, e2, r = B - A, C - A, P - A
    det = e1[:, 0] * e2[:, 1] - e2[:, 0] * e1[:, 1]
    ok = np.abs(det) > 1e-12
    det = np.where(ok, det, 1.0)
    s = (e2[:, 1] * r[:, 0] - e2[:, 0] * r[:, 1]) / det
    t = (-e1[:, 1] * r[:, 0] + e1[:, 0] * r[:, 1]) / det
    return ok & (s >= -1e-9) & (t >= -1e-9) & (s + t <= 1 + 1e-9)


class ParametricRaster:
    """The image of a :class:`RationalSurface` from its parametrization alone (no implicit
    equation, no ray): each chart's grid of points ``X(u, v)``, spaced so that its triangles are
    smaller than a pixel, is computed once; seen along a view, a pixel (of a grid fitted to the
    object) is inside where its centre lies in a projected triangle — the criterion of
    :func:`raster_mask`, which casts a ray through each centre."""

    def __init__(self, surface, pixels: int = 160):
        coarse = []
        for _, patch in surface.charts:
            axes = [np.linspace(patch.lo[k], patch.hi[k], 50) for k in range(2)]
            coarse.append(patch.point(np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 2)))
        points = np.concatenate(coarse)
        self.centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
        self.radius = 1.05 * float(np.linalg.norm(points - self.centre, axis=1).max())
        self.pixels = pixels
        self.step = 2 * self.radius / (pixels - 1)
        self.grids = []
        for _, patch in surface.charts:
            axes = [_nodes(patch, k, self.step / 2) for k in range(2)]
            P = patch.point(np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 2))
            self.grids.append(P.reshape(len(axes[0]), len(axes[1]), 3) - self.centre)

    def mask(self, view) -> np.ndarray:
        V = np.asarray(view, dtype=float)
        basis = image_basis(V / np.linalg.norm(V))
        inside = np.zeros((self.pixels, self.pixels), dtype=bool)
        for grid in self.grids:
            Q = (grid @ basis.T + self.radius) / self.step                     # in pixels
            a, b, c, d = Q[:-1, :-1], Q[1:, :-1], Q[1:, 1:], Q[:-1, 1:]
            first = np.ceil(np.minimum(np.minimum(a, b), np.minimum(c, d)))
            last = np.maximum(np.maximum(a, b), np.maximum(c, d))
            assert (last - first).max() < 1, "a cell spans more than a pixel"
            # a cell narrower than a pixel holds at most the 2 x 2 centres from its lowest corner up
            cells = np.flatnonzero((first <= last).all(axis=-1).reshape(-1))
            corners = [q.reshape(-1, 2)[cells] for q in (a, b, c, d)]
            first, last = first.reshape(-1, 2)[cells], last.reshape(-1, 2)[cells]
            for offset in ([0, 0], [1, 0], [0, 1], [1, 1]):
                ij = first + offset
                keep = (ij <= last).all(axis=1)
                ij = ij[keep]
                A, B, C, D = (q[keep] for q in corners)
                hit = _in_triangle(ij, A, B, C) | _in_triangle(ij, A, C, D)
                ij = ij[hit].astype(int)
                ij = ij[((ij >= 0) & (ij < self.pixels)).all(axis=1)]
                inside[ij[:, 0], ij[:, 1]] = True
        return inside

    def topology(self, view) -> tuple[int, int]:
        """``(components, holes)`` of the image seen along ``view``.  Hole pixels touching at a
        corner belong to one hole: a hole ends in a cusp of the contour wherever it has one
        (the aspects ``2c2t1i1h`` of the torus and the cyclide), and the pixels near its tip
        touch only at corners at every resolution."""
        inside = self.mask(view)
        eight = np.ones((3, 3), dtype=bool)
        _, components = ndimage.label(inside, structure=eight)
        _, holes = ndimage.label(hole_pixels(inside), structure=eight)
        return components, holes
