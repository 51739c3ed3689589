"""An independent count of the image's components and holes: the object ray-cast on a pixel grid
and the pixel sets labelled with scipy.ndimage (no contour, no curve tracing involved)."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from aspect_dist.aspects import image_basis
from aspect_dist.rays import RayCaster


def raster_mask(surface, view, pixels: int = 200):
    """The object's image seen along ``view`` on a ``pixels``-square grid over the box:
    ``(inside (pixels, pixels) bool, coordinates u (pixels,), basis (2, 3), centre (3,))``, pixel
    ``[i, j]`` at ``centre + u[i] basis[0] + u[j] basis[1]``."""
    V = np.asarray(view, dtype=float)
    V = V / np.linalg.norm(V)
    basis = image_basis(V)
    lo, hi = surface.box
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    centre = 0.5 * (lo + hi)
    u = np.linspace(-radius, radius, pixels)
    a, b = np.meshgrid(u, u, indexing="ij")
    X = centre + a.reshape(-1, 1) * basis[0] + b.reshape(-1, 1) * basis[1]
    inside = ~np.isnan(RayCaster(surface).roots(X, V)).all(axis=1)
    return inside.reshape(pixels, pixels), u, basis, centre


def hole_pixels(inside: np.ndarray) -> np.ndarray:
    """The pixels outside the object that the border cannot reach (4-connected, dual to the
    8-connected object)."""
    background, _ = ndimage.label(~inside)
    border = np.unique(np.concatenate([background[0], background[-1], background[:, 0], background[:, -1]]))
    return (background > 0) & ~np.isin(background, border)


def raster_topology(surface, view, pixels: int = 200) -> tuple[int, int]:
    """``(components, holes)`` of the image of ``surface`` seen along ``view``."""
    inside = raster_mask(surface, view, pixels)[0]
    _, components = ndimage.label(inside, structure=np.ones((3, 3), dtype=bool))
    _, holes = ndimage.label(hole_pixels(inside))
    return components, holes
