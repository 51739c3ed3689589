"""The aspect seen from one viewing direction (step 4, Sect. 3.4), assembled from the stages of
this package:

1. the contour generator ``F = 0, ∇F · V = 0``, traced (:mod:`.generator`);
2. cut at its cusps, where ``V^T H V = 0`` (eq. 11, :mod:`.pieces`);
3. refined where two arcs come close in the image (:mod:`.separation`);
4. cut at the crossings of its image into regular arcs (:mod:`.crossings`);
5. for an opaque object, the layers in front of each arc, propagated along the contour from
   its best ray casts and checked against all of them (:mod:`.visibility`; where they disagree,
   the contour's segments are halved and its crossings found again, up to
   :data:`REFINEMENTS` times): an arc is drawn when none is; a crossing with three drawn arcs
   out of four is a *T-junction*, a cusp with a drawn arc is drawn.  For a transparent one
   every arc is drawn and every crossing counts;
6. the image's components and holes (:mod:`.topology`), the key (:mod:`.key`), and for a view
   on an event curve the degeneracy that puts it there (:mod:`.degenerate`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ...errors import InvalidInputError
from ...events.tracing import subdivided
from ...surfaces.rational import implicit_of
from .crossings import cut_at_crossings
from .degenerate import degenerate_events
from .generator import MAX_STEP, ContourGeometry
from .key import aspect_key
from .pieces import Piece, contour_pieces, cusp_branches
from .separation import NEAR_VERTEX, separated
from .topology import image_topology
from .visibility import quantitative_invisibility

RING = 12                    # views around a view on an event, to see the aspects beside it
RING_PHASE = 0.3             # the first one's angle from e1, off the image axes the event curves may follow
RING_ANGLE = 2e-4            # their angle (radians) to it: 0.011°, where aspects are checked (benchmarks/check_near_events.py)
CROSSING_TOL = 1e-9          # two pieces ending at one vertex are not crossed within this (over the diagonal) of it
REFINEMENTS = 2              # halvings of the contour's segments where its casts disagree with its propagated visibility


@dataclass
class Aspect:
    """The structure of the image contours seen from ``view``.

    Attributes:
        view: the unit viewing direction.
        opaque: whether hidden contour arcs were removed.
        cusps, t_junctions: counts of the drawn cusps and junctions (crossings when transparent).
        components, holes: connected pieces of the object's image and the holes in them.
        key: canonical string, equal for equal aspects.
        basis: ``(2, 3)`` the image axes ``e1, e2``.
        arcs: the drawn arcs, each ``(K, 2)`` in image coordinates.
        cusp_points, junction_points: ``(m, 2)`` image points of the drawn cusps and junctions.
        on_event: None, or for a view on an event curve the events and the aspects beside it
            (:func:`aspect_at`); the counts and key are then those of the degenerate contour.
        visibility: for an opaque aspect, how its arcs' visibility was checked
            (:meth:`~.visibility.Visibility.summary`: arcs, curves, casts checked, disagreements,
            conflicts); None when transparent.
    """

    view: np.ndarray
    opaque: bool
    cusps: int
    t_junctions: int
    components: int
    holes: int
    key: str
    basis: np.ndarray
    arcs: list = field(default_factory=list)
    cusp_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    junction_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    on_event: dict | None = None
    visibility: dict | None = None

    def to_dict(self) -> dict:
        """The contract's ``ASPECT`` object; for an opaque aspect also ``"visibility"`` (see
        the attribute), and for a view on an event ``"on_event": {"events": [kind, ...],
        "angle": radians, "sides": [ASPECT, ...]}`` (see :func:`aspect_at`)."""
        d = {"key": self.key, "cusps": self.cusps, "t_junctions": self.t_junctions,
             "image": {"components": self.components, "holes": self.holes}}
        if self.visibility is not None:
            d["visibility"] = self.visibility
        if self.on_event is not None:
            d["on_event"] = self.on_event
        return d


def unit_view(view, what: str = "view") -> np.ndarray:
    """``view`` as a unit 3-vector.

    Raises:
        InvalidInputError: not three finite numbers, or of length 0.
    """
    try:
        V = np.asarray(view, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{what}: expected three numbers, got {view!r}") from None
    if V.shape != (3,):
        raise InvalidInputError(f"{what}: expected three numbers, got {V.size}")
    if not np.isfinite(V).all():
        raise InvalidInputError(f"{what}: expected finite numbers, got {V.tolist()}")
    norm = float(np.linalg.norm(V))
    if norm < 1e-12:
        raise InvalidInputError(f"{what}: a direction cannot have length 0")
    return V / norm


def image_basis(V: np.ndarray) -> np.ndarray:
    """``(2, 3)`` orthonormal image axes ``e1, e2`` with ``e1 × e2 = V``."""
    helper = np.eye(3)[int(np.argmin(np.abs(V)))]
    e1 = np.cross(helper, V)
    e1 /= np.linalg.norm(e1)
    return np.array([e1, np.cross(V, e1)])


def aspect_at(surface, view, *, opaque: bool = True, seed: int = 0, check_events: bool = True) -> Aspect:
    """The aspect of ``surface`` (an :class:`~aspect_dist.surfaces.implicit.ImplicitSurface`, or a
    :class:`~aspect_dist.surfaces.rational.RationalSurface` through its implicit equation) seen along
    ``view`` (rays travel along ``+view``), computed as described in the module docstring.

    A view on an event curve sees a degenerate contour (:func:`~.degenerate.degenerate_events`: arcs that no step
    tells apart, a singular contour generator, two cusps or two junctions in one, a cusp on an
    arc).  With ``check_events``, the aspects at :data:`RING` views :data:`RING_ANGLE` around
    such a view are computed, leaving out those that are degenerate too.  A ring view can lie
    far closer to the event curve than the ring's angle, where the curve runs along it (two
    such views, at opposite ends of the ring); an aspect seen from fewer than a quarter of the
    ring views is left out for that reason.  If they differ, or some
    are degenerate, the view is on an event: ``on_event`` says which, and gives the aspects
    seen from a quarter of the ring views or more (two across an event curve, more where curves cross,
    one where the event changes nothing that is seen).  If none is degenerate and all agree
    (a hidden event passes near), the view lies in their region and their aspect is returned.

    Raises:
        InvalidInputError: ``view`` is not three finite numbers or has length 0.
        SolveError: the contour generator could not be traced (see :meth:`~.generator.ContourGeometry.trace`).
    """
    V = unit_view(view)
    solid = implicit_of(surface)
    aspect, events = _aspect(solid, V, opaque, seed)
    if not events or not check_events:
        return aspect
    e1, e2 = image_basis(V)
    seen, along = {}, False
    for phi in RING_PHASE + 2 * np.pi * np.arange(RING) / RING:
        W = np.cos(RING_ANGLE) * V + np.sin(RING_ANGLE) * (np.cos(phi) * e1 + np.sin(phi) * e2)
        side, on = _aspect(solid, W, opaque, seed)
        along |= bool(on)
        if not on:
            seen.setdefault(side.key, []).append(side)
    sides = [found[0] for found in seen.values() if len(found) >= RING // 4]
    if len(sides) == 1 and len(seen) == 1 and not along:
        return replace(sides[0], view=V)
    aspect.on_event = {"events": events, "angle": RING_ANGLE, "sides": [a.to_dict() for a in sides]}
    return aspect


def _aspect(surface, V: np.ndarray, opaque: bool, seed: int) -> tuple[Aspect, list[str]]:
    """The aspect seen along ``V``, and the kinds of event its contour is degenerate by."""
    basis = image_basis(V)
    geometry = ContourGeometry(surface, V)
    graph = geometry.trace(seed)
    pieces, traced = contour_pieces(geometry, graph)
    cusps = cusp_branches(pieces, traced, NEAR_VERTEX * MAX_STEP * geometry.size)
    pieces, unresolved = separated(geometry, pieces, basis, cusps)
    for refinement in range(REFINEMENTS + 1):
        vertices = dict(traced)
        arcs, passes = cut_at_crossings(pieces, basis, vertices, cusps, CROSSING_TOL * geometry.size)
        if not opaque:
            visibility, visible = None, np.ones(len(arcs), dtype=bool)
            break
        visibility = quantitative_invisibility(geometry, arcs, passes, vertices, basis)
        visible = visibility.q == 0
        if visibility.consistent or refinement == REFINEMENTS:
            break
        # a crossing the chords missed, or a false one: every segment halved, on the contour
        pieces = [Piece(subdivided(geometry.contour, p.points, np.full(len(p.points) - 1, 2)), p.ends) for p in pieces]
    images = [a.points @ basis.T for a in arcs]
    incident: dict[int, int] = {}
    for arc, seen in zip(arcs, visible):
        if seen:
            for v in arc.ends:
                incident[v] = incident.get(v, 0) + 1
    cusp_ids = [v for v, kind in vertices.items() if kind == "cusp" and incident.get(v, 0) > 0]
    if opaque:
        junction_ids = [v for v, kind in vertices.items() if kind == "crossing" and incident.get(v, 0) == 3]
    else:
        junction_ids = [v for v, kind in vertices.items() if kind == "crossing"]
    at = {}                   # each vertex's point and image point, from the arcs ending there
    for arc, I in zip(arcs, images):
        at[arc.ends[0]], at[arc.ends[-1]] = (arc.points[0], I[0]), (arc.points[-1], I[-1])
    events = degenerate_events(geometry, graph, vertices, arcs, images, at, unresolved)
    for v in junction_ids:
        vertices[v] = "junction"
    components, holes = image_topology(geometry, basis, arcs, images)
    drawn = [tuple(arc.ends) for arc, seen in zip(arcs, visible) if seen]
    counts = (len(cusp_ids), len(junction_ids), components, holes)
    key = aspect_key(vertices, drawn, counts)
    points = lambda ids: np.array([at[v][1] for v in ids]).reshape(-1, 2)
    aspect = Aspect(V, opaque, len(cusp_ids), len(junction_ids), components, holes, key, basis,
                    [I for I, seen in zip(images, visible) if seen], points(cusp_ids), points(junction_ids),
                    visibility=None if visibility is None else visibility.summary())
    return aspect, events
