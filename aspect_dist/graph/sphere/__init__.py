"""Step 3 of the algorithm: the regions of the view sphere delimited by the visual event curves (Sect. 3.3).

As in the paper's implementation, the cell decomposition works directly on the discrete
polylines of the curves, in the order of its steps:

0. :mod:`.curves` — clean-up: curves that coincide are kept once, carrying all the labels.
1. :mod:`.chart` — the longitude/latitude chart ``(λ, φ)`` (the paper's ``X0``, ``X1``) after a
   random rotation, where every polyline segment is a straight segment.
2. :mod:`.sweep` — steps 3.1–3.3: extremal points, intersections, vertical lines and slabs.
3. :mod:`.merge` — step 3.4: the cells of the slabs, their areas, merged into regions.
4. :mod:`.cells` — :func:`decompose_sphere` and :class:`SphereCells`: the regions, their
   adjacency, the location of a view, the boundaries between regions.
"""

from .cells import Region, SphereCells, decompose_sphere

__all__ = ["Region", "SphereCells", "decompose_sphere"]
