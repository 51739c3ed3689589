"""An independent count of the image's components and holes: the object ray-cast on a pixel grid
and the pixel sets labelled with scipy.ndimage (no contour, no curve tracing involved)."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from aspect_dist.aspects import image_basis
from aspect_dist.rays import RayCaster


def raster_topology(surface, view, pixels: int = 200) -> tuple[int, int]:
    """``(components, holes)`` of the image of ``surface`` seen along ``view``."""
    V = np.asarray(view, dtype=float)
    V = V / np.linalg.norm(V)
    basis = image_basis(V)
    lo, hi = surface.box
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    centre = 0.5 * (lo + hi)
    u = np.linspace(-radius, radius, pixels)
    a, b = np.meshgrid(u, u, indexing="ij")
    X = centre + a.reshape(-1, 1) * basis[0] + b.reshape(-1, 1) * basis[1]
    inside = np.array([len(t) > 0 for t in RayCaster(surface).hits(X, np.broadcast_to(V, X.shape))])
    inside = inside.reshape(pixels, pixels)
    eight = np.ones((3, 3), dtype=bool)
    _, components = ndimage.label(inside, structure=eight)
    background, n = ndimage.label(~inside)              # 4-connected, dual to the 8-connected object
    border = set(np.unique(np.concatenate([background[0], background[-1], background[:, 0], background[:, -1]])))
    holes = n - len(border - {0})
    return components, holes
