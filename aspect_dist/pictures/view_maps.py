"""Maps of the view sphere for pictures: where to look at it from, its projections, region colours.

The event curves of an object often crowd into a small part of the view sphere (the dimpled
ball's lie within 0.3 rad of latitude), where a longitude/latitude chart squeezes them.  The
maps here are centred on them instead: :func:`map_frame` takes as centre ``C`` the principal
axis of the curves' points (the unit vector maximising the mean of ``(p·C)²``, turned towards
their mean), so a cluster of curves lies in the middle of a map and a great circle runs through
its middle.  Where the curves lie in a band about a great circle, :func:`band_frame` gives a
chart of that band alone (longitude about the circle's normal, latitude stretched to fill the
picture).  Each half of the sphere is drawn in Lambert's azimuthal equal-area projection about
``±C`` (:func:`lambert`), seen from outside the sphere, so that areas on the map are areas on
the sphere; :func:`globe` is the orthographic picture of the sphere seen from a direction.

:func:`region_colours` gives every region its colour: one hue per distinct aspect (the aspects
ordered by the area they cover), the regions of one aspect told apart by lightness.
"""

from __future__ import annotations

import colorsys

import numpy as np

GOLDEN = 0.618033988749895      # hue steps of successive aspects
LIGHT = np.array([-0.4, 0.6, 0.7])   # towards the light, in a picture's frame (right, up, viewer)
BAND_MAX = 0.35                 # curves within this latitude (rad, 20°) of a great circle get a band map


def map_frame(points: np.ndarray) -> np.ndarray:
    """``(3, 3)`` rows ``a, b, C``, right-handed: ``C`` the principal axis of the unit vectors
    ``points`` ``(K, 3)`` (``+z`` when there are none), ``a, b`` the map's right and up."""
    P = np.asarray(points, float).reshape(-1, 3)
    if len(P) == 0:
        C = np.array([0.0, 0.0, 1.0])
    else:
        C = np.linalg.eigh(P.T @ P)[1][:, -1]
        if P.sum(axis=0) @ C < 0:
            C = -C
    return frame_about(C)


def frame_about(C: np.ndarray) -> np.ndarray:
    """A right-handed frame ``a, b, C`` with ``b`` the projection of ``+z`` (``+y`` near ``±z``)."""
    C = C / np.linalg.norm(C)
    up = np.array([0.0, 0.0, 1.0]) if abs(C[2]) < 1 - 1e-6 else np.array([0.0, 1.0, 0.0])
    b = up - (up @ C) * C
    b /= np.linalg.norm(b)
    return np.array([np.cross(b, C), b, C])


def oblique_view(frame: np.ndarray) -> np.ndarray:
    """A direction from which the half about ``frame[2]`` is seen obliquely (about 45° off its
    centre, above and to the right): where the globe and the viewer first look from."""
    v = frame[2] + 0.9 * frame[1] + 0.5 * frame[0]
    return v / np.linalg.norm(v)


def hemispheres(frame: np.ndarray) -> list[np.ndarray]:
    """The frames of the two halves about ``±C``, each seen from outside the sphere."""
    a, b, C = frame
    return [frame, np.array([-a, b, -C])]


def lambert(V: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """``(K, 2)`` Lambert azimuthal equal-area coordinates about ``frame[2]`` of the unit vectors
    ``V``: the hemisphere ``V·C ≥ 0`` fills the disc of radius √2, the whole sphere that of radius 2."""
    V = np.asarray(V, float).reshape(-1, 3)
    k = np.sqrt(2.0 / np.maximum(1.0 + V @ frame[2], 1e-12))
    return np.stack([k * (V @ frame[0]), k * (V @ frame[1])], axis=1)


def lambert_inverse(xy: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """``(K, 3)`` the unit vectors at the Lambert coordinates ``xy`` ``(K, 2)`` (radius ≤ 2)."""
    xy = np.asarray(xy, float).reshape(-1, 2)
    rho2 = np.minimum((xy ** 2).sum(axis=1), 4.0)
    s = np.sqrt(1.0 - rho2 / 4.0)
    return (s * xy[:, 0])[:, None] * frame[0] + (s * xy[:, 1])[:, None] * frame[1] + (1.0 - rho2 / 2.0)[:, None] * frame[2]


def hemisphere_grid(frame: np.ndarray, pixels: int) -> tuple[np.ndarray, np.ndarray]:
    """The directions of a ``pixels``-square picture of the half about ``frame[2]`` in Lambert's
    projection (extent ``±√2``): ``(mask (n, n), directions (mask.sum(), 3))``, row 0 at the top."""
    u = (np.arange(pixels) + 0.5) / pixels * 2 * np.sqrt(2) - np.sqrt(2)
    x, y = np.meshgrid(u, -u)
    mask = x ** 2 + y ** 2 <= 2.0
    return mask, lambert_inverse(np.stack([x[mask], y[mask]], axis=1), frame)


def globe(toward: np.ndarray, pixels: int):
    """The orthographic picture of the view sphere seen from the direction ``toward`` (outside):
    ``(mask (n, n), directions (mask.sum(), 3), brightness (mask.sum(),), frame)``, row 0 at the
    top, ``frame`` the picture's right, up and ``toward`` (a point ``P`` is at ``(P·right, P·up)``)."""
    right, up, w = frame_about(np.asarray(toward, float))
    u = (np.arange(pixels) + 0.5) / pixels * 2 - 1
    x, y = np.meshgrid(u, -u)
    mask = x ** 2 + y ** 2 <= 1.0
    z = np.sqrt(1.0 - x[mask] ** 2 - y[mask] ** 2)
    V = x[mask][:, None] * right + y[mask][:, None] * up + z[:, None] * w
    light = LIGHT / np.linalg.norm(LIGHT)
    brightness = 0.55 + 0.45 * np.clip(np.stack([x[mask], y[mask], z], axis=1) @ light, 0, None)
    return mask, V, brightness, np.array([right, up, w])


def front_runs(P: np.ndarray, centre: np.ndarray, slack: float = 0.0) -> list[np.ndarray]:
    """The runs of the polyline ``P`` ``(K, 3)`` on the side ``P·centre ≥ -slack`` (index arrays)."""
    front = np.asarray(P, float) @ centre >= -slack
    runs, start = [], None
    for k, f in enumerate(np.r_[front, False]):
        if f and start is None:
            start = k
        elif not f and start is not None:
            if k - start >= 2:
                runs.append(np.arange(start, k))
            start = None
    return runs


def region_colours(keys: list[str], areas) -> tuple[np.ndarray, list[int]]:
    """Colours ``(n, 3)`` of the regions with aspect ``keys`` and ``areas``, and the index of each
    region's aspect (aspects numbered by the area they cover, largest first)."""
    totals: dict[str, float] = {}
    for key, area in zip(keys, areas):
        totals[key] = totals.get(key, 0.0) + float(area)
    order = sorted(totals, key=lambda k: (-totals[k], k))
    index = {k: i for i, k in enumerate(order)}
    colours = np.zeros((len(keys), 3))
    members: dict[str, list[int]] = {}
    for r, key in enumerate(keys):
        members.setdefault(key, []).append(r)
    for key, rs in members.items():
        hue = (0.08 + GOLDEN * index[key]) % 1.0
        rs = sorted(rs, key=lambda r: -float(areas[r]))
        for j, r in enumerate(rs):
            shade = j / max(len(rs) - 1, 1) if len(rs) > 1 else 0.0
            colours[r] = colorsys.hsv_to_rgb(hue, 0.55 - 0.3 * shade, 0.93 - 0.13 * shade)
    return colours, [index[k] for k in keys]


def band_frame(points: np.ndarray) -> tuple[np.ndarray, float, float] | None:
    """Where the unit vectors ``points`` lie in a band about a great circle (within
    :data:`BAND_MAX` of its plane, the dimpled ball's events for one): ``(frame, lo, hi)`` with
    ``frame`` rows ``a, b, N`` (``N`` the plane's normal, ``a`` the principal axis) and
    ``[lo, hi]`` the band's range of latitudes ``asin(p·N)``; None otherwise."""
    P = np.asarray(points, float).reshape(-1, 3)
    if len(P) < 3:
        return None
    vectors = np.linalg.eigh(P.T @ P)[1]
    N, a = vectors[:, 0], vectors[:, 2]
    lat = np.arcsin(np.clip(P @ N, -1, 1))
    if np.abs(lat).max() > BAND_MAX:
        return None
    return np.array([a, np.cross(N, a), N]), float(lat.min()), float(lat.max())


def band_coordinates(V: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """``(K, 2)`` longitude about ``frame[2]`` (from ``frame[0]``) and latitude of the unit vectors ``V``."""
    V = np.asarray(V, float).reshape(-1, 3)
    return np.stack([np.arctan2(V @ frame[1], V @ frame[0]), np.arcsin(np.clip(V @ frame[2], -1, 1))], axis=1)


def band_grid(frame: np.ndarray, lo: float, hi: float, width: int, height: int) -> np.ndarray:
    """``(height * width, 3)`` the directions of a ``height x width`` picture of the band
    ``lo ≤ latitude ≤ hi`` about ``frame[2]``, longitudes ``-π .. π`` left to right, row 0 at the top."""
    lon = -np.pi + (np.arange(width) + 0.5) / width * 2 * np.pi
    lat = hi - (np.arange(height) + 0.5) / height * (hi - lo)
    L, F = np.meshgrid(lon, lat)
    L, F = L.ravel(), F.ravel()
    return (np.cos(F) * np.cos(L))[:, None] * frame[0] + (np.cos(F) * np.sin(L))[:, None] * frame[1] + \
        np.sin(F)[:, None] * frame[2]
