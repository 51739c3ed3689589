"""Visibility along the contour by quantitative invisibility (Appel 1967; for smooth surfaces
Markosian et al. 1997, and Bénard & Hertzmann, *Line drawings from 3D models*, 2019).

The *quantitative invisibility* ``q(X)`` of a contour point ``X`` is the number of times its line
of sight to the camera, ``X + tV`` for ``t < 0`` (rays travel along ``+V``), crosses the surface;
``X`` is seen when ``q = 0``.  On ``f(t) = F(X + tV) = Σ c_k t^k`` the contour point itself is the
double root ``t = 0`` (``c_0 = c_1 = 0``), and ``q`` counts the real roots of
``g(t) = f(t) / t^2 = c_2 + c_3 t + …`` below zero.  Along a contour curve those roots move
continuously, and ``q`` changes only where one of them reaches 0 or two of them meet:

* **at a cusp** (``c_2 = 0``, eq. 11) the root ``t* ≈ -c_2 / c_3`` of ``g`` crosses 0: ``q``
  changes by ±1, and ``t*`` is in front (``t* < 0``) on the side where ``c_2 c_3 > 0``;
* **at a crossing of the image where the curve passes behind another contour point** ``Y``
  the line of sight becomes tangent to the surface at ``Y``, and a pair of roots appears or
  vanishes: ``q`` changes by ±2.  Near ``Y`` the surface is ``Y + a e + b n + t V`` with
  ``b ≈ -c_2(Y) t² / |∇F(Y)|`` (``n = ∇F / |∇F|``), so it projects onto the side
  ``-sign(c_2(Y)) ∇F(Y)`` of ``Y``'s arc: entering that side adds the pair (+2), leaving it
  removes it (-2).  Passing in front of another arc changes nothing.

So one ray cast fixes a whole closed curve, and every other cast must agree.  The casts are
taken where they are well conditioned: ``q`` is read from the roots of ``g`` (the contour
point's own double root divided out exactly), at the point of each arc whose roots lie
farthest from 0 and from each other.  Each connected curve is seeded by its best cast, and
every arc's own trusted cast is then checked against the propagated value, and the parity
of ``q`` against the side of the solid the line of sight leaves ``X`` on (the line lies outside
the solid near ``X`` exactly when ``c_2`` has the sign ``F`` takes outside, and then ``q`` is
even: each layer in front is entered and left).  A disagreement is a missed crossing or a
wrong step, reported (:class:`Visibility`) and never outvoted.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ...events.tracing import project_onto
from ...surfaces.rays import polynomial_roots
from .crossings import Arc
from .generator import ContourGeometry

CAST_POINTS = 7              # points of an arc where its cast is tried
TRUSTED = 1e-7               # a cast whose roots are this far (over the diagonal) from 0 and each other is trusted
REAL_TOL = 1e-8              # relative imaginary part under which a root of g is real


@dataclass
class Visibility:
    """The quantitative invisibility of the arcs of one view's contour, and how it was checked.

    Attributes:
        q: ``(n,)`` int, the layers in front of each arc (0: seen).
        curves: the connected contour curves the propagation ran along.
        checked: arcs whose own trusted cast was compared with the propagated value.
        disagreements: arcs whose trusted cast, or parity, differs from the propagated value.
        conflicts: steps at cusps and crossings that contradict the others around a closed curve.
    """

    q: np.ndarray
    curves: int = 0
    checked: int = 0
    disagreements: list = field(default_factory=list)
    conflicts: int = 0

    @property
    def consistent(self) -> bool:
        return not self.disagreements and not self.conflicts

    def summary(self) -> dict:
        return {"arcs": int(len(self.q)), "curves": self.curves, "checked": self.checked,
                "disagreements": len(self.disagreements), "conflicts": self.conflicts}


def quantitative_invisibility(geometry: ContourGeometry, arcs: list[Arc], passes: dict, vertices: dict,
                              basis: np.ndarray) -> Visibility:
    """The layers in front of each arc (see the module docstring), propagated along the contour
    from its best-conditioned casts and checked against every arc's own cast.

    Args:
        geometry: the view's contour geometry.
        arcs: the regular arcs (:func:`~.crossings.cut_at_crossings`).
        passes: each crossing vertex's two passes ``(arc in, arc out)``.
        vertices: the vertex kinds by id (``joint``, ``cusp``, ``crossing``).
        basis: ``(2, 3)`` the image axes.
    """
    n = len(arcs)
    if not n:
        return Visibility(np.zeros(0, dtype=int))
    steps = []
    if geometry.surface.bounded:       # in a box that cuts the surface, roots also leave through its faces
        steps = _cusp_steps(geometry, arcs, vertices) + _crossing_steps(geometry, arcs, passes, basis)
        steps += [(a, b, 0) for a, b in _joint_pairs(arcs, vertices)]
    relative, component, conflicts = _propagate(n, steps)
    cast, margin, parity = _casts(geometry, arcs)
    q = np.zeros(n, dtype=int)
    for c in range(int(component.max()) + 1):
        members = np.flatnonzero(component == c)
        seed = members[np.argmax(margin[members])]
        q[members] = relative[members] + cast[seed] - relative[seed]
    trusted = margin >= TRUSTED
    wrong = (trusted & (cast != q)) | (q < 0)
    if geometry.surface.bounded:
        wrong |= q % 2 != parity
    return Visibility(q, curves=int(component.max()) + 1, checked=int(trusted.sum()),
                      disagreements=[int(k) for k in np.flatnonzero(wrong)], conflicts=conflicts)


def _joint_pairs(arcs: list[Arc], vertices: dict) -> list[tuple[int, int]]:
    """The arcs that continue each other through a joint of the trace (a node of degree 2; at
    a node of another degree, a singular point of the contour generator, the branches are
    seeded apart)."""
    at: dict[int, list[int]] = {}
    for k, arc in enumerate(arcs):
        for v in arc.ends:
            at.setdefault(v, []).append(k)
    return [tuple(ks) for v, ks in at.items() if vertices[v] == "joint" and len(ks) == 2]


def _cusp_steps(geometry: ContourGeometry, arcs: list[Arc], vertices: dict) -> list[tuple[int, int, int]]:
    """``(a, b, Δq)`` across each cusp joining arcs ``a`` and ``b``: the root ``-c_2 / c_3`` is in
    front on the side where ``c_2 c_3 > 0`` (``c_3`` at the cusp, ``c_2`` on each arc beside it)."""
    at: dict[int, list[tuple[int, int]]] = {}
    for k, arc in enumerate(arcs):
        for e, v in enumerate(arc.ends):
            if vertices[v] == "cusp":
                at.setdefault(v, []).append((k, e))
    out = []
    for v, ends in at.items():
        if len(ends) != 2:
            continue
        cusp = arcs[ends[0][0]].points[-ends[0][1]]
        beside = np.array([_beside(geometry, arcs[k], e) for k, e in ends])
        C = geometry.line_coefficients(np.vstack([cusp, beside]))
        if C.shape[1] < 4:
            continue
        in_front = C[1:, 2] * C[0, 3] > 0
        (a, _), (b, _) = ends
        if in_front[0] != in_front[1]:
            out.append((a, b, int(in_front[1]) - int(in_front[0])))
    return out


def _beside(geometry: ContourGeometry, arc: Arc, end: int) -> np.ndarray:
    """The point of ``arc`` next to its end ``end`` (0 or 1) that is no vertex: its second or
    last but one point, or the middle of a two-point arc projected onto the contour."""
    if len(arc.points) > 2:
        return arc.points[1] if end == 0 else arc.points[-2]
    return project_onto(geometry.contour, arc.points.mean(axis=0)[None])[0]


def _crossing_steps(geometry: ContourGeometry, arcs: list[Arc], passes: dict,
                    basis: np.ndarray) -> list[tuple[int, int, int]]:
    """``(in, out, Δq)`` along each pass of each crossing: 0 for the pass in front, ±2 for the
    one behind, by the side of the front pass's arc it enters (see the module docstring)."""
    out = []
    for v, pair in passes.items():
        if len(pair) != 2 or any(k is None for p in pair for k in p):
            continue
        depth = [float(arcs[k_in].points[-1] @ geometry.V) for k_in, _ in pair]
        front, back = (pair[0], pair[1]) if depth[0] <= depth[1] else (pair[1], pair[0])
        Y = arcs[front[0]].points[-1]
        c2 = geometry.line_coefficients(Y[None])[0, 2]
        sheet = -np.sign(c2) * (geometry.normals(Y[None])[0] @ basis.T)
        k_in, k_out = back
        direction = (arcs[k_out].points[1] - arcs[k_in].points[-2]) @ basis.T
        out.append((front[0], front[1], 0))
        out.append((k_in, k_out, 2 if direction @ sheet > 0 else -2))
    return out


def _propagate(n: int, steps: list[tuple[int, int, int]]) -> tuple[np.ndarray, np.ndarray, int]:
    """Values ``r`` with ``r[b] = r[a] + Δ`` for every step, by breadth-first search from the
    lowest arc of each connected curve; returns ``(r, curve of each arc, conflicts)``, where a
    conflict is a step that contradicts the values already set."""
    neighbours: list[list[tuple[int, int]]] = [[] for _ in range(n)]
    for a, b, d in steps:
        neighbours[a].append((b, d))
        neighbours[b].append((a, -d))
    relative = np.zeros(n, dtype=int)
    component = np.full(n, -1)
    conflicts, count = 0, 0
    for start in range(n):
        if component[start] >= 0:
            continue
        component[start] = count
        todo = deque([start])
        while todo:
            a = todo.popleft()
            for b, d in neighbours[a]:
                if component[b] < 0:
                    component[b], relative[b] = count, relative[a] + d
                    todo.append(b)
                elif relative[b] != relative[a] + d:
                    conflicts += 1
        count += 1
    return relative, component, conflicts // 2


def _cast_points(geometry: ContourGeometry, arc: Arc) -> np.ndarray:
    """Up to :data:`CAST_POINTS` points of the arc's interior (its traced points; the middle of
    a two-point arc projected onto the contour)."""
    P = arc.points
    if len(P) <= 2:
        return project_onto(geometry.contour, P.mean(axis=0)[None])
    inner = np.unique(np.linspace(1, len(P) - 2, min(CAST_POINTS, len(P) - 2)).round().astype(int))
    return P[inner]


def _casts(geometry: ContourGeometry, arcs: list[Arc]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each arc's own cast, at its best-conditioned point: the roots of ``g`` below zero, the
    point's margin (the least distance of a root from 0 and from another root, over the
    diagonal; roots outside the box are not hits), and the parity of ``q`` that the side of
    the solid there requires (even where ``c_2`` has the sign ``F`` takes outside the box, the
    line of sight lying outside the solid near the contour point; odd where it has the other)."""
    points = [_cast_points(geometry, a) for a in arcs]
    owner = np.concatenate([np.full(len(p), k) for k, p in enumerate(points)])
    X = np.concatenate(points)
    C = geometry.line_coefficients(X)
    r = polynomial_roots(C[:, 2:])
    V = np.broadcast_to(geometry.V, X.shape)
    outside = np.isnan(geometry.rays.in_box(X, V, r.real)) & ~np.isnan(r.real)
    r = np.where(outside, np.nan, r)
    real = np.abs(r.imag) <= REAL_TOL * (1 + np.abs(r))
    count = np.sum(real & (r.real < 0), axis=1)
    gaps = np.abs(r[:, :, None] - r[:, None, :])
    gaps[:, np.arange(r.shape[1]), np.arange(r.shape[1])] = np.inf
    spread = np.minimum(np.where(np.isnan(r), np.inf, np.abs(r)).min(axis=1, initial=np.inf),
                        np.where(np.isnan(gaps), np.inf, gaps).min(axis=(1, 2), initial=np.inf))
    margin = spread / geometry.size
    lo, hi = geometry.surface.box
    outside_sign = np.sign(geometry.line_coefficients((2 * hi - lo)[None])[0, 0])
    parity = (np.sign(C[:, 2]) != outside_sign).astype(int)
    best = np.array([np.flatnonzero(owner == a)[np.argmax(margin[owner == a])] for a in range(len(arcs))])
    return count[best], margin[best], parity[best]
