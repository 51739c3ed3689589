"""The image of the solid: its connected components and holes (Sect. 3.4).

The image (the same for an opaque and a transparent object) is bounded by the contour arcs with
the object on one side only, tested by casting the two lines just beside each arc's middle.
These arcs close up into loops; a loop nested in an even number of others bounds a component, in
an odd number a hole.
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from .crossings import Arc
from .generator import ContourGeometry
from .segments import nearest_other

SIDE_STEP = 1e-4             # offset, over the diagonal, of the lines cast beside a contour arc


def image_topology(geometry: ContourGeometry, basis: np.ndarray, arcs: list[Arc],
                   images: list[np.ndarray]) -> tuple[int, int]:
    """Components and holes of the object's image, from the arcs that bound it.  The lines
    cast beside an arc's middle are :data:`SIDE_STEP` of the diagonal away from it, or less
    where another arc passes nearer (between the two branches leaving a cusp), so that the two
    sides tested are those of this arc alone."""
    boundary = nx.MultiGraph()
    segments = {}
    middles = [min(len(a.points) // 2, len(a.points) - 2) for a in arcs]
    clearance = nearest_other(images, np.array([(I[k] + I[k + 1]) / 2 for I, k in zip(images, middles)]).reshape(-1, 2))
    for n, (arc, I) in enumerate(zip(arcs, images)):
        k, Q = middles[n], arc.points
        tangent = I[k + 1] - I[k]
        normal = np.array([-tangent[1], tangent[0]]) / max(np.linalg.norm(tangent), 1e-300)
        X = (Q[k] + Q[k + 1]) / 2
        offset = max(min(SIDE_STEP, 0.25 * clearance[n] / geometry.size), 1e-9) * geometry.size * (normal @ basis)
        sides = geometry.covered(np.array([X + offset, X - offset]))
        if sides[0] != sides[1]:
            boundary.add_edge(arc.ends[0], arc.ends[1], key=n)
            segments[n] = np.stack([I[:-1], I[1:]], axis=1)
    loops = [np.concatenate([segments[k] for _, _, k in boundary.subgraph(c).edges(keys=True)])
             for c in nx.connected_components(boundary)]
    depth = [sum(_inside(L[0, 0] * 0.5 + L[0, 1] * 0.5, M) for M in loops if M is not L) for L in loops]
    components = sum(1 for d in depth if d % 2 == 0)
    return components, len(loops) - components


def _inside(point: np.ndarray, loop_segments: np.ndarray) -> bool:
    """Even–odd test of an image point against the segments ``(m, 2, 2)`` of a closed loop."""
    a, b = loop_segments[:, 0], loop_segments[:, 1]
    straddle = (a[:, 1] > point[1]) != (b[:, 1] > point[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a[:, 0] + (point[1] - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return bool(np.count_nonzero(straddle & (x > point[0])) % 2)
