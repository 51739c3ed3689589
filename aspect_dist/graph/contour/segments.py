"""Segments of the projected contour polylines, and the search for the pairs that come close."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def segments(images: list[np.ndarray]):
    """The segments of the projected polylines: ``(A, B, piece, index)``."""
    piece = np.concatenate([np.full(len(Q) - 1, k) for k, Q in enumerate(images)])
    index = np.concatenate([np.arange(len(Q) - 1) for Q in images])
    return np.concatenate([Q[:-1] for Q in images]), np.concatenate([Q[1:] for Q in images]), piece, index


def point_segment(P: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Distances of the points ``P`` to the segments ``[A, B]`` (row by row)."""
    d = B - A
    t = np.clip(np.einsum("si,si->s", P - A, d) / np.maximum(np.einsum("si,si->s", d, d), 1e-300), 0, 1)
    return np.linalg.norm(A + t[:, None] * d - P, axis=1)


def near_pairs(A: np.ndarray, B: np.ndarray, L: np.ndarray):
    """The pairs ``(i, j)`` of segments ``[A, B]`` (lengths ``L``) whose middles lie within 3
    times the longer one's length — every pair closer than the sum of its lengths — each once.
    Each segment looks around itself as far as its own length says, so that the short
    segments of a refined stretch are not compared with all their neighbours."""
    middles = (A + B) / 2
    near = cKDTree(middles).query_ball_point(middles, 3 * L)
    i = np.repeat(np.arange(len(A)), [len(n) for n in near])
    j = np.concatenate(near).astype(int)
    own = (L[i] > L[j]) | ((L[i] == L[j]) & (i < j))
    return i[own], j[own]


def nearest_other(images: list[np.ndarray], points: np.ndarray) -> np.ndarray:
    """For the image point ``points[n]`` on polyline ``n``, its distance to the nearest other
    polyline."""
    A, B, owner, _ = segments(images)
    out = np.full(len(points), np.inf)
    for n, p in enumerate(points):
        other = owner != n
        if other.any():
            out[n] = float(point_segment(np.broadcast_to(p, A[other].shape), A[other], B[other]).min())
    return out
