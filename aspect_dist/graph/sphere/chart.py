"""The longitude/latitude chart of the view sphere (Sect. 3.3: the paper's ``X0``, ``X1``).

The curves are seen in a chart ``(λ, φ)`` after a random rotation (seeded) that keeps every
vertex far from the chart's poles; each polyline segment is a straight segment of the chart,
split where it crosses the seam ``λ = ±π``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

POLE_CANDIDATES = 512   # random pole directions among which the chart's pole is chosen


@dataclass
class Segments:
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


def to_chart(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Longitude in ``(-π, π]`` and latitude of unit vectors ``q`` (rows)."""
    lam = np.arctan2(q[:, 1], q[:, 0])
    lam[lam == -np.pi] = np.pi
    return lam, np.arctan2(q[:, 2], np.hypot(q[:, 0], q[:, 1]))


def from_chart(lam: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Unit vectors (rows) at longitudes ``lam`` and latitudes ``phi``."""
    return np.stack([np.cos(phi) * np.cos(lam), np.cos(phi) * np.sin(lam), np.sin(phi)], axis=1)


def _chart_segments(pieces: list[np.ndarray], seg_sets: list[np.ndarray]) -> Segments:
    """The chart segments of the (rotated) pieces, in travel order, split at the seam ``λ = ±π``."""
    size = np.array([len(p) for p in pieces], dtype=int)
    lam, phi = to_chart(np.concatenate(pieces)) if pieces else (np.zeros(0), np.zeros(0))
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
    return Segments(x0, y0, x1, y1, rev, piece, label_set.astype(int))


def _chart_rotation(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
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


def rotated_chart(pieces: list[np.ndarray], seg_sets: list[np.ndarray], rng: np.random.Generator):
    """The chart of ``pieces`` after a random rotation (:func:`_chart_rotation`), drawn again
    (up to 8 times) while a segment runs along a meridian (it would be vertical in the chart).

    Returns:
        ``(rotation, segments)``: the rotation's rows are the chart's axes in the original frame;
        the :class:`Segments` of the rotated pieces (:func:`_chart_segments`).
    """
    points = np.concatenate(pieces) if pieces else np.zeros((0, 3))
    for _ in range(8):
        rotation = _chart_rotation(points, rng)
        seg = _chart_segments([p @ rotation.T for p in pieces], seg_sets)
        if not np.any(seg.x0 == seg.x1):
            break
    return rotation, seg
