"""What each visual event of the catalogue does to an aspect's counts (Sect. 2; Koenderink & van
Doorn 1976, Rieger 1992), for an opaque and a transparent object.

A step is the change ``(cusps, T-junctions, components, holes)`` of the aspect from one side of an
event curve to the other (either direction: every step's negative is one too).  For a
transparent object every cusp and crossing of the contour is drawn; for an opaque one, the
visible ones, and the step is derived from the quantitative invisibility ``q`` of the contour
(:mod:`.contour.visibility`: ``q`` changes by ±1 at a cusp and by ±2 where the contour passes
behind another contour arc, onto the side that arc's surface projects to).  An event kept by the
occlusion step has all its contact points seen, so the contour near the event has ``q = 0``.

* **lip** (eq. 12, a parabolic point, elliptic side): a closed contour loop is born with two
  cusps, drawn whole when transparent; opaque, one half of it has ``q = 0`` and the other
  ``q = 1`` (the cusps change ``q`` by one each), and both cusps end the seen half:
  ``(±2, 0)`` either way.
* **beak-to-beak** (eq. 12, hyperbolic side): the contour generator goes through a saddle; its
  two branches cross the parabolic curve (where the cusps lie) on one side and not on the other:
  two cusps appear, ``(±2, 0)``; opaque, each cusp ends a seen branch (the two seen branches
  join into one arc on the side without cusps, the two hidden ones too), ``(±2, 0)``.
* **swallowtail** (eq. 13, a flecnodal point): a smooth arc gains two cusps and a crossing of
  itself, ``(±2, ±1)`` (same sign) transparent.  Opaque: along the new stretch ``q`` goes
  0, (the first pass of the crossing, in front) 0, (cusp) 1, (cusp) 2, (the second pass,
  behind) 0 — the sum of the steps around is 0 and ``q ≥ 0`` force it — so one cusp is seen,
  and the crossing, with three of its four arcs seen, is a T-junction: ``(±1, ±1)``.
* **tangent crossing** (eq. 15): two contour arcs touch in the image and pass each other, making
  or removing two crossings: ``(0, ±2)``.  Opaque, the arc behind dips into the side the front
  arc's surface projects to between the two crossings (both T-junctions), or pokes out of it:
  ``(0, ±2)``.  Where both arcs bound the image (the outline), the image is cut or joined
  there: two components merge (or one splits), or a hole opens (or closes) —
  ``(components, holes)`` changes by ``(0, 0)``, ``(±1, 0)`` or ``(0, ±1)``; no other event
  but the triple point changes them, since a cusp and a lip or beak are interior to the image.
* **cusp crossing** (eq. 16): a cusp passes over another contour arc.  Transparent, the arc
  crosses both branches of the cusp on one side and neither on the other: ``(0, ±2)``.  Opaque,
  the cusp is behind the arc (were it in front, the arc near it would be hidden by the cusp's
  own surface, which covers a whole neighbourhood of the cusp's image, and the event would be
  occluded): beyond the arc the cusp is hidden and the seen branch ends at a T-junction on it;
  on this side the cusp is seen and, as the arc's surface lies on the cusp's side or away from
  it, crosses nothing or ends the seen branch at a T-junction too: ``(±1, ±1)``, either signs.
* **triple point** (eq. 14): three contour arcs pass through one point and the small triangle
  of their crossings turns over.  Transparent ``(0, 0)``.  Opaque, the crossing of the front
  and middle arcs is a T-junction on both sides; each crossing with the back arc is one exactly
  where it lies off the other arc's side, which flips: ``(0, 0)`` or ``(0, ±2)``.  Where all
  three arcs bound the image (three bodies, or three parts of one, side by side), each surface
  projects to one side of its arc, locally a half-plane, and the image near the point is their
  union: the triangle lies outside all three on one side of the event, a hole, and inside all
  three on the other.  Opaque, the hole's three corners are T-junctions; on the other side the
  corner of the front and middle arcs is one, the corner with the back arc and the front one
  lies where the middle surface hides the back arc, and the third where the front surface
  hides both: ``(0, ±2, 0, ±1)``, same signs.  Transparent ``(0, 0, 0, ±1)``.
"""

from __future__ import annotations

from itertools import product

KINDS = ("lip", "beak_to_beak", "swallowtail", "tangent_crossing", "cusp_crossing", "triple_point")

_TOPOLOGY = [(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)]


def _signed(*steps) -> frozenset:
    """The steps and their negatives, with no change of components and holes."""
    return frozenset({(c, t, 0, 0) for c, t in steps} | {(-c, -t, 0, 0) for c, t in steps})


# kind -> (opaque steps, transparent steps), each a set of (Δcusps, ΔT-junctions, Δcomponents, Δholes)
STEPS = {
    "lip": (_signed((2, 0)), _signed((2, 0))),
    "beak_to_beak": (_signed((2, 0)), _signed((2, 0))),
    "swallowtail": (_signed((1, 1)), _signed((2, 1))),
    "tangent_crossing": (frozenset((0, t, *d) for t, d in product((2, -2), _TOPOLOGY)),
                         frozenset((0, t, *d) for t, d in product((2, -2), _TOPOLOGY))),
    "cusp_crossing": (_signed((1, 1), (1, -1)), _signed((0, 2))),
    "triple_point": (_signed((0, 0), (0, 2)) | {(0, 2, 0, 1), (0, -2, 0, -1)},
                     _signed((0, 0)) | {(0, 0, 0, 1), (0, 0, 0, -1)}),
}


def steps(kind: str, opaque: bool) -> frozenset:
    """The changes of ``(cusps, T-junctions, components, holes)`` the event ``kind`` may make."""
    return STEPS[kind][0 if opaque else 1]


def changes(events: dict, opaque: bool) -> set:
    """The changes that crossing some of ``events`` (``{kind: how many}``), at least one, may
    make: the sums of one step of each event crossed."""
    reached = {(0, 0, 0, 0): False}          # change -> whether some event was crossed to make it
    for kind, count in sorted(events.items()):
        for _ in range(count):
            out = dict(reached)
            for change in reached:
                for step in steps(kind, opaque):
                    out[tuple(a + b for a, b in zip(change, step))] = True
            reached = out
    return {change for change, crossed in reached.items() if crossed}
