"""Shaded pictures of a surface by exact ray casting (the design's visibility test, as a camera).

A picture seen along ``V`` (rays travel along ``+V``) is a square grid of parallel rays: each
pixel's ray meets the surface first at the smallest real root ``t`` of ``F(X + tV)``
(:meth:`~aspect_dist.surfaces.rays.RayCaster.roots`) whose point lies in the surface's box, where the unit normal ``∇F / |∇F|``, turned towards
the camera, is shaded by a fixed light (Blinn–Phong: ambient, Lambert and specular terms).  The
mask of the pixels hit is the object's image exactly, up to the pixel size.

The camera frame has ``right × up = -V`` (towards the viewer), so that a picture is what a camera
looking along ``V`` sees, not its mirror image, and ``up`` is the direction closest to ``+z`` (to
``+y`` when looking along ``±z``).  Points, and the aspects' image coordinates in the axes
:func:`~aspect_dist.graph.contour.image_basis`, map to the picture's coordinates with
:meth:`Picture.screen` and :meth:`Picture.from_image_basis`.

:func:`pictures_at` draws many views as tasks of kind ``"picture"`` on an executor (the
regions' pictures of a graph's figures and viewer).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy

from ..continuation.execution import Batch, TaskKind, run_on
from ..graph.contour import unit_view
from ..surfaces.implicit import XYZ
from ..surfaces.rational import implicit_of
from ..surfaces.rays import RayCaster, within
from .view_maps import LIGHT, frame_about

AMBIENT, DIFFUSE, SPECULAR, SHININESS = 0.25, 0.65, 0.3, 30.0
MATERIAL = np.array([0.80, 0.72, 0.58])
BACKGROUND = np.array([1.0, 1.0, 1.0])
HIDDEN_TOL = 1e-6            # ray parameters below -HIDDEN_TOL * diagonal hide a surface point
MARGIN = 0.06           # blank border of a fitted picture, over its width


def camera_frame(V: np.ndarray) -> np.ndarray:
    """``(2, 3)`` the unit axes ``right, up`` of a camera looking along ``V``: ``right × up = -V``,
    ``up`` the projection of ``+z`` (of ``+y`` when ``V`` is within 1e-6 of ``±z``)."""
    return frame_about(-V)[:2]


@dataclass
class Picture:
    """A shaded picture of the surface seen along ``view``.

    Attributes:
        view: the unit viewing direction ``V``.
        frame: ``(2, 3)`` the camera axes ``right, up``.
        extent: ``(left, right, bottom, top)`` of the picture in the frame's coordinates.
        rgb: ``(n, n, 3)`` float colours in [0, 1], row 0 at the top.
        mask: ``(n, n)`` bool, the pixels whose ray meets the surface.
    """

    view: np.ndarray
    frame: np.ndarray
    extent: tuple
    rgb: np.ndarray
    mask: np.ndarray

    def screen(self, X: np.ndarray) -> np.ndarray:
        """``(K, 2)`` picture coordinates of the points ``X`` ``(K, 3)``."""
        return np.asarray(X, float) @ self.frame.T

    def from_image_basis(self, I: np.ndarray, basis: np.ndarray) -> np.ndarray:
        """``(K, 2)`` picture coordinates of image points ``I`` ``(K, 2)`` given in the axes ``basis``
        ``(2, 3)`` orthogonal to the view (an :class:`~aspect_dist.graph.contour.Aspect`'s)."""
        return np.asarray(I, float).reshape(-1, 2) @ (basis @ self.frame.T)


class Renderer:
    """Shaded pictures of ``surface`` (an :class:`~aspect_dist.surfaces.implicit.ImplicitSurface`) from any view."""

    def __init__(self, surface):
        surface = implicit_of(surface)
        self.surface = surface
        self.rays = RayCaster(surface)
        self._gradient = sympy.lambdify(XYZ, list(surface.gradient), "numpy")
        lo, hi = (np.asarray(b, float) for b in surface.box)
        self.centre = 0.5 * (lo + hi)
        self.size = float(np.linalg.norm(hi - lo))
        self.box = (lo - 1e-9 * self.size, hi + 1e-9 * self.size)

    def picture(self, view, pixels: int = 240, *, centre=None, half_width: float | None = None) -> Picture:
        """The shaded picture along ``view``, ``pixels`` square, centred on the projection of
        ``centre`` with half-width ``half_width``; by default fitted to the object's image (with a
        margin of :data:`MARGIN`).

        Raises:
            InvalidInputError: ``view`` is not three finite numbers or has length 0.
        """
        V = unit_view(view)
        frame = camera_frame(V)
        if half_width is None:
            centre, half_width = self._fit(V, frame)
        c = frame @ (self.centre if centre is None else np.asarray(centre, float))
        u = (np.arange(pixels) + 0.5) / pixels * 2 - 1
        a = c[0] + half_width * u                      # columns, left to right
        b = c[1] - half_width * u                      # rows, top to bottom
        A, B = np.meshgrid(a, b)
        colour, hit = self._cast(A.ravel(), B.ravel(), V, frame)
        rgb, mask = colour.reshape(pixels, pixels, 3), hit.reshape(pixels, pixels)
        edge = self._edges(mask)
        if edge.any():                                 # the silhouette, antialiased by 2 x 2 rays a pixel
            step = half_width / pixels
            samples = [self._cast(A[edge] + da, B[edge] + db, V, frame)[0]
                       for da in (-step / 2, step / 2) for db in (-step / 2, step / 2)]
            rgb[edge] = np.mean(samples, axis=0)
        extent = (a[0] - half_width / pixels, a[-1] + half_width / pixels,
                  b[-1] - half_width / pixels, b[0] + half_width / pixels)
        return Picture(V, frame, extent, rgb, mask)

    def _cast(self, A: np.ndarray, B: np.ndarray, V: np.ndarray, frame: np.ndarray):
        """Colours ``(K, 3)`` and hits ``(K,)`` of the rays along ``V`` through the picture points ``(A, B)``."""
        X = A[:, None] * frame[0] + B[:, None] * frame[1] + (self.centre @ V) * V
        t = self._first_in_box(X, V)
        hit = np.isfinite(t)
        rgb = np.tile(BACKGROUND, (len(t), 1))
        rgb[hit] = self.shade(X[hit] + t[hit, None] * V, V, frame)
        return rgb, hit

    @staticmethod
    def _edges(mask: np.ndarray) -> np.ndarray:
        """The pixels of ``mask`` with a 4-neighbour of the other kind."""
        edge = np.zeros_like(mask)
        edge[1:] |= mask[1:] != mask[:-1]
        edge[:-1] |= mask[1:] != mask[:-1]
        edge[:, 1:] |= mask[:, 1:] != mask[:, :-1]
        edge[:, :-1] |= mask[:, 1:] != mask[:, :-1]
        return edge

    def shade(self, P: np.ndarray, V: np.ndarray, frame: np.ndarray) -> np.ndarray:
        """``(K, 3)`` colours of the surface points ``P`` seen along ``V``: Blinn–Phong with the
        light :data:`LIGHT` fixed in the camera frame."""
        g = np.stack([np.broadcast_to(np.asarray(c, float), (len(P),)) for c in self._gradient(*P.T)], axis=1)
        n = g / np.maximum(np.linalg.norm(g, axis=1, keepdims=True), 1e-300)
        n[n @ V > 0] *= -1                              # the side facing the camera
        n_cam = np.stack([n @ frame[0], n @ frame[1], -(n @ V)], axis=1)
        light = LIGHT / np.linalg.norm(LIGHT)
        half = light + np.array([0.0, 0.0, 1.0])
        half /= np.linalg.norm(half)
        diffuse = np.clip(n_cam @ light, 0, None)
        specular = np.clip(n_cam @ half, 0, None) ** SHININESS
        colour = MATERIAL * (AMBIENT + DIFFUSE * diffuse)[:, None] + SPECULAR * specular[:, None]
        return np.clip(colour, 0, 0.98)                 # never the background's white

    def visible(self, view, X: np.ndarray) -> np.ndarray:
        """Whether each surface point of ``X`` ``(K, 3)`` is seen along ``view``: no surface
        between it and the camera (:data:`HIDDEN_TOL`)."""
        V = unit_view(view)
        X = np.asarray(X, float).reshape(-1, 3)
        return ~(self._in_box(X, V, self.rays.roots(X, V)) < -HIDDEN_TOL * self.size).any(axis=1)

    def _in_box(self, X: np.ndarray, V: np.ndarray, t: np.ndarray) -> np.ndarray:
        """The roots ``t`` ``(K, d)`` with NaN for those outside the surface's box (a patch given
        with a box, like Menn's surface, is drawn as the part of it in the box)."""
        V = np.broadcast_to(V, X.shape)
        return within(X, V, t, self.box)

    def _first_in_box(self, X: np.ndarray, V: np.ndarray) -> np.ndarray:
        """``(K,)`` where the rays along ``+V`` through ``X`` first meet the surface in its box (NaN: never)."""
        t = self._in_box(X, V, self.rays.roots(X, V))
        first = np.full(len(t), np.nan)
        hit = ~np.isnan(t).all(axis=1)
        first[hit] = np.nanmin(t[hit], axis=1)
        return first

    def _fit(self, V: np.ndarray, frame: np.ndarray) -> tuple[np.ndarray, float]:
        """Centre and half-width of a square just holding the object's image (a coarse picture
        of the whole box, then its mask's bounding square with a margin)."""
        coarse = self.picture(V, 64, centre=self.centre, half_width=0.5 * self.size)
        if not coarse.mask.any():
            return self.centre, 0.5 * self.size
        rows, cols = np.nonzero(coarse.mask)
        left, right, bottom, top = coarse.extent
        step = (right - left) / 64
        a0, a1 = left + step * cols.min(), left + step * (cols.max() + 1)
        b1, b0 = top - step * rows.min(), top - step * (rows.max() + 1)
        half = 0.5 * max(a1 - a0, b1 - b0) / (1 - 2 * MARGIN) + step
        plane = 0.5 * (a0 + a1) * frame[0] + 0.5 * (b0 + b1) * frame[1]
        return plane + (self.centre @ V) * V, half


@dataclass
class PicturePlan:
    """What a worker needs to draw pictures: the surface (plain data) and the picture size."""

    surface: dict
    pixels: int

    def to_dict(self) -> dict:
        return {"surface": self.surface, "pixels": self.pixels}

    @classmethod
    def from_dict(cls, d: dict) -> "PicturePlan":
        return cls(d["surface"], d["pixels"])

    def build(self) -> "PicturePlan":
        """The plan with its renderer built (once per worker)."""
        from ..surfaces.implicit import ImplicitSurface

        self._renderer = Renderer(ImplicitSurface.from_dict(self.surface))
        return self


def picture_items(plan: PicturePlan, items: dict, options: dict) -> dict:
    """The task of kind ``"picture"``: the fitted pictures along ``items["views"]``, colours as bytes."""
    pictures = [plan._renderer.picture(V, plan.pixels) for V in items["views"]]
    return {"rgb": np.array([np.rint(255 * p.rgb) for p in pictures], dtype=np.uint8),
            "mask": np.array([p.mask for p in pictures]), "extent": np.array([p.extent for p in pictures]),
            "frame": np.array([p.frame for p in pictures])}


PICTURE = TaskKind("picture", PicturePlan, picture_items, max_items=1, prepare=PicturePlan.build)


def pictures_at(surface, views, pixels: int = 240, *, executor=None, backend: str = "serial", workers=None,
                scheduler: str | None = None) -> list[Picture]:
    """:meth:`Renderer.picture` (fitted) along many views, each view a task on the executor (see
    :func:`aspect_dist.continuation.solve` for ``executor``, ``backend``, ``workers``, ``scheduler``); the
    colours come back rounded to 8 bits.

    Raises:
        InvalidInputError: a view is not three finite numbers or has length 0.
    """
    views = np.array([unit_view(V, f"views[{k}]") for k, V in enumerate(views)]).reshape(-1, 3)
    plan = PicturePlan(implicit_of(surface).to_dict(), int(pixels))

    def work(ex):
        if not len(views):
            return []
        c = ex.gather(Batch(PICTURE, plan, {"views": views}))
        return [Picture(V, c["frame"][k], tuple(c["extent"][k]), c["rgb"][k] / 255.0, c["mask"][k])
                for k, V in enumerate(views)]

    return run_on(work, executor, backend, workers, scheduler)
