"""Step 4 of the algorithm: the aspect seen from one viewing direction (Sect. 3.4).

For a view ``V`` (rays travel along ``+V``) the *contour generator* is the real curve
``F = 0, ∇F · V = 0`` (the points where the line of sight grazes the surface).  It is traced with
:func:`~aspect_dist.curves.trace.trace_curve`, densified on the curve by Gauss–Newton projection, and
projected orthographically onto the image plane spanned by ``e1, e2 ⟂ V``.

* **Cusps** are the contour points where ``V`` is an asymptotic direction (eq. 11:
  ``V^T H V = 0`` on ``F = ∇F · V = 0``): sign changes of ``V^T H V`` along the traced polylines,
  each refined by Newton's method on the three equations.
* **Crossings** of the projected contour are found between polyline segments (candidates by a
  k-d tree on segment midpoints, then an exact segment test); the contour is cut there and at
  the cusps into *regular arcs*.
* **Visibility** is decided once per regular arc, by exact ray casting at its middle point
  (real roots ``t < 0`` of ``F(X + tV)``: surface between the point and the camera).  For an
  opaque object a crossing with three visible arcs out of four is a *T-junction*; for a
  transparent one every arc is drawn and every crossing counts.
* **The image** of the solid (the same for opaque and transparent objects) is bounded by the
  arcs with the object on one side only (tested by casting the two lines just beside the arc's
  middle point); these arcs close up into loops, and a loop nested in an even number of others
  bounds a component, in an odd number a hole.

The aspect is the labelled planar graph of the drawn contour: cusps, junctions (and one node
for a closed curve without any) joined by the arcs.  Its ``key`` is the Weisfeiler–Lehman hash
of that graph (networkx) with the node labels, prefixed by the counts of cusps, junctions,
components and holes; two views in one region of the aspect graph have the same key.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import networkx as nx
import numpy as np
import sympy
from scipy.spatial import cKDTree

from ..continuation.execution import Batch, TaskKind, run_on
from ..continuation.polynomial import PolynomialSystem
from ..errors import InvalidInputError, SolveError
from ..events.tracing import project_onto, subdivided
from ..surfaces.implicit import XYZ
from ..surfaces.rational import implicit_of
from ..surfaces.rays import ray_caster

MAX_STEP = 0.003             # largest step of a contour polyline, over the box diagonal
HIDDEN_TOL = 1e-6            # ray parameters below -HIDDEN_TOL * diagonal hide a contour point
SIDE_STEP = 1e-4             # offset, over the diagonal, of the lines cast beside a contour arc
NEWTON_STEPS = 12
SWEEPS = 4                   # sweep directions tried for the contour generator
SWEEP_STREAM = 0x5eed        # the random stream of the contour's sweep direction, beside the trace's seed
FINEST = 1e-9                # the shortest contour segment, and the closest arcs told apart, over the diagonal
NEAR_VERTEX = 4              # segment lengths from a vertex two pieces end at, where they are not compared
FINEST_SINE = 1e-5           # arcs at a smaller angle, closer than FINEST, coincide
SEPARATION_ROUNDS = 40       # halvings of the segments of close contour arcs
MAX_CONTOUR_POINTS = 100_000    # the most points the contour is refined to
EVENT_TOL = 1e-8             # features this close (over the diagonal) put the view on an event
CUSP_PAIR_TOL = 1e-5         # two cusps this close (over the diagonal) are one: the view is on an event
DIP = 1e-3                   # a local minimum of |V^T H V| below this fraction of its largest on the arc is tried as a cusp
RING = 12                    # views around a view on an event, to see the aspects beside it
RING_PHASE = 0.3             # the first one's angle from e1, off the image axes the event curves may follow
RING_ANGLE = 2e-4            # their angle (radians) to it: 0.011°, where aspects are checked (benchmarks/check_near_events.py)
CUSP_AT_NODE = 1e-7          # a cusp this close to a node of the trace (over the diagonal) is that node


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

    def to_dict(self) -> dict:
        """The contract's ``ASPECT`` object; for a view on an event, also ``"on_event":
        {"events": [kind, ...], "angle": radians, "sides": [ASPECT, ...]}`` (see :func:`aspect_at`)."""
        d = {"key": self.key, "cusps": self.cusps, "t_junctions": self.t_junctions,
             "image": {"components": self.components, "holes": self.holes}}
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


class ContourGeometry:
    """The contour generator of ``surface`` seen along ``V``, and the tests on it."""

    def __init__(self, surface, V: np.ndarray):
        self.surface, self.V = surface, V
        lo, hi = surface.box
        self.size = float(np.linalg.norm(hi - lo))
        g = surface.gradient
        self.G = sum(float(V[i]) * g[i] for i in range(3))
        II = sum(float(V[i] * V[j]) * surface.hessian[i][j] for i in range(3) for j in range(3))
        self.contour = PolynomialSystem([surface.F, self.G], variables=XYZ).compile()
        self.cusp_system = PolynomialSystem([surface.F, self.G, II], variables=XYZ).compile()
        self.rays = ray_caster(surface)

    def trace(self, seed: int):
        """The contour generator.  A bounded surface's is traced in an orthonormal frame whose
        first axis, the sweep, is a direction ``d`` drawn from ``seed``, and mapped back.  Both
        special choices fail near events.  A coordinate axis: the torus seen from just off its
        equator has the circles ``z = ±1`` in its contour generator, within 1e-8 of horizontal,
        and a sweep along ``z`` merges their critical points into one slice that misses the
        branches.  A direction of the image plane: every cusp of the image is a critical point
        of the sweep (the contour generator runs along ``V`` there), and near a swallowtail the
        contour generator runs along ``V`` between two cusps 2e-2 apart in depth and 5e-6 apart
        across, almost within one slice, whose parameter homotopy then jumps between its
        roots.  A generic ``d`` is at no angle special to the contour, and is not ``V``, along
        which the sweep could miss the whole curve (seen along the normal of a mirror plane,
        the contour generator contains that plane's section).  A patch cut by its box keeps
        the box's axes, and is swept along the coordinate most nearly orthogonal to ``V``.

        The contour generator of a closed surface is a closed curve: every node of its trace
        has an even degree.  Near an event a slice can still lose a branch (two paths of its
        parameter homotopy end on one point, where two roots are a hair apart, or a march
        stalls); a trace with a node of odd degree, or that failed, is redone in the next of
        :data:`SWEEPS` directions.

        Raises:
            SolveError: no direction gave a closed curve."""
        from ..curves.trace import trace_curve

        if not self.surface.bounded:
            return trace_curve([self.surface.F, self.G], XYZ, self.surface.box, seed=seed,
                               direction=int(np.argmin(np.abs(self.V))))
        lo, hi = self.surface.box
        radius = 0.5 * float(np.linalg.norm(hi - lo))
        for d in np.random.default_rng([seed, SWEEP_STREAM]).normal(size=(SWEEPS, 3)):
            R = np.linalg.qr(np.column_stack([d, np.eye(3)[:, :2]]))[0].T    # new coordinates: R X, R[0] ∥ d
            moved = [_linear_change(f, R.T) for f in (self.surface.F, self.G)]
            centre = R @ (0.5 * (lo + hi))
            try:
                graph = trace_curve(moved, XYZ, (centre - radius, centre + radius), faces=[], seed=seed, direction=0)
            except SolveError:
                continue
            if all(k % 2 == 0 for k in graph.degrees()):
                break
        else:
            raise SolveError(f"view: the contour generator seen from {self.V.tolist()} could not be traced as a "
                             f"closed curve in {SWEEPS} sweep directions")
        for node in graph.nodes:
            node.point = node.point @ R
        for arc in graph.arcs:
            arc.points = arc.points @ R
        return graph

    def densified(self, P: np.ndarray) -> np.ndarray:
        """The polyline ``P`` with points added, on the curve, so that no step exceeds
        :data:`MAX_STEP` of the box diagonal."""
        pieces = np.ceil(np.linalg.norm(np.diff(P, axis=0), axis=1) / (MAX_STEP * self.size)).astype(int)
        return P if (pieces <= 1).all() else subdivided(self.contour, P, pieces)

    def asymptotic(self, P: np.ndarray) -> np.ndarray:
        """``V^T H V`` at the points ``P``: it vanishes at the cusps."""
        return self.cusp_system.evaluate(P.astype(np.complex128))[0][:, 2].real

    def cusp(self, p: np.ndarray, steps: int = NEWTON_STEPS, tol: float = 1e-13) -> np.ndarray | None:
        """Newton's method on ``F = ∇F · V = V^T H V = 0`` from ``p``; None if no step falls
        below ``tol`` of the diagonal within ``steps`` (a double cusp, where the Jacobian is
        singular, converges linearly and needs more steps and a looser ``tol``)."""
        y = p.astype(np.complex128)[None]
        for _ in range(steps):
            F, J = self.cusp_system.evaluate(y)
            try:
                step = np.linalg.solve(J[0].real, F[0].real)
            except np.linalg.LinAlgError:
                return None
            y = y - step
            if np.abs(step).max() < tol * self.size:
                return y[0].real
        return None

    def is_cusp(self, p: np.ndarray) -> bool:
        """Whether the contour point ``p`` is a cusp (Newton's method on the cusp equations
        settles within :data:`CUSP_AT_NODE` of it)."""
        c = self.cusp(p)
        return c is not None and float(np.linalg.norm(c - p)) < CUSP_AT_NODE * self.size

    def hidden(self, X: np.ndarray) -> np.ndarray:
        """Whether surface lies between each point of ``X`` and the camera (rays along ``+V``)."""
        V = np.broadcast_to(self.V, X.shape)
        return (self.rays.roots(X, V) < -HIDDEN_TOL * self.size).any(axis=1)

    def covered(self, X: np.ndarray) -> np.ndarray:
        """Whether the line of sight through each point of ``X`` meets the object."""
        V = np.broadcast_to(self.V, X.shape)
        return ~np.isnan(self.rays.roots(X, V)).all(axis=1)


def _linear_change(f, M: np.ndarray):
    """``f(M X)``, expanded (polynomial arithmetic on the terms: ``sympy.expand`` of the
    substituted expression is ten times slower)."""
    forms = [sympy.Poly(sum(float(M[i, j]) * XYZ[j] for j in range(3)), *XYZ, domain="RR") for i in range(3)]
    powers = [[sympy.Poly(1, *XYZ, domain="RR")] for _ in range(3)]
    out = sympy.Poly(0, *XYZ, domain="RR")
    for exponents, c in sympy.Poly(f, *XYZ).terms():
        term = sympy.Poly(float(c), *XYZ, domain="RR")
        for i, e in enumerate(exponents):
            while len(powers[i]) <= e:
                powers[i].append(powers[i][-1] * forms[i])
            term = term * powers[i][e]
        out = out + term
    return out.as_expr()


def _with_cusps(geometry: ContourGeometry, P: np.ndarray, cusp_ends=(False, False)):
    """``P`` with its cusp points inserted; returns the polyline and the indices of the cusps.
    ``cusp_ends`` says which ends are cusps already (trace nodes): the sign change of
    ``V^T H V`` at such an end is that cusp, not another."""
    s = geometry.asymptotic(P)
    changes = np.flatnonzero(np.sign(s[1:]) * np.sign(s[:-1]) < 0)
    points, cusps, last = [], [], 0
    for k in changes:
        f = s[k] / (s[k] - s[k + 1])
        guess = (1 - f) * P[k] + f * P[k + 1]
        c = geometry.cusp(guess)
        if c is None or np.linalg.norm(c - guess) > np.linalg.norm(P[k + 1] - P[k]):
            c = project_onto(geometry.contour, guess[None])[0]
        if any(end and np.linalg.norm(c - Q) < CUSP_AT_NODE * geometry.size for end, Q in zip(cusp_ends, P[[0, -1]])):
            continue
        points.append(P[last:k + 1])
        points.append(c[None])
        cusps.append(k + 1 + len(cusps))
        last = k + 1
    points.append(P[last:])
    return np.concatenate(points), cusps


@dataclass
class _Piece:
    """A contour polyline between two vertices (cusps, junctions or joints of the trace)."""

    points: np.ndarray         # (K, 3)
    ends: list                 # two vertex ids


def _pieces(geometry: ContourGeometry, graph):
    """The traced arcs cut at their cusps; vertex kinds by id (``joint`` for the trace's nodes,
    ``cusp`` for a node that is a cusp: when ``V`` is orthogonal to the sweep coordinate, a
    cusp — where the contour's tangent is ``V`` — is an extremum of that coordinate)."""
    kinds = {i: "cusp" if geometry.is_cusp(n.point) else "joint" for i, n in enumerate(graph.nodes)}
    pieces = []
    for arc in graph.arcs:
        P, cusps = _with_cusps(geometry, geometry.densified(arc.points), [kinds[i] == "cusp" for i in arc.nodes])
        ids = [arc.nodes[0]]
        for _ in cusps:
            kinds[len(kinds)] = "cusp"
            ids.append(len(kinds) - 1)
        ids.append(arc.nodes[1])
        cuts = [0] + cusps + [len(P) - 1]
        for a, b, u, v in zip(cuts[:-1], cuts[1:], ids[:-1], ids[1:]):
            if b > a:
                pieces.append(_Piece(P[a:b + 1], [u, v]))
    return pieces, kinds


def _segments(images: list[np.ndarray]):
    """The segments of the projected polylines: ``(A, B, piece, index)``."""
    piece = np.concatenate([np.full(len(Q) - 1, k) for k, Q in enumerate(images)])
    index = np.concatenate([np.arange(len(Q) - 1) for Q in images])
    return np.concatenate([Q[:-1] for Q in images]), np.concatenate([Q[1:] for Q in images]), piece, index


def _point_segment(P: np.ndarray, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Distances of the points ``P`` to the segments ``[A, B]`` (row by row)."""
    d = B - A
    t = np.clip(np.einsum("si,si->s", P - A, d) / np.maximum(np.einsum("si,si->s", d, d), 1e-300), 0, 1)
    return np.linalg.norm(A + t[:, None] * d - P, axis=1)


def _near_pairs(A: np.ndarray, B: np.ndarray, L: np.ndarray):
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


def _branches(pieces: list, vertices: dict, cusp: int) -> list[int]:
    """The pieces of the two branches leaving ``cusp``, each followed through the trace's
    joints (not through another cusp)."""
    found, todo = set(), [cusp]
    while todo:
        v = todo.pop()
        for n, p in enumerate(pieces):
            if v in p.ends and n not in found:
                found.add(n)
                other = p.ends[1] if p.ends[0] == v else p.ends[0]
                if vertices[other] == "joint":
                    todo.append(other)
    return sorted(found)


def _separated(geometry: ContourGeometry, pieces: list, basis: np.ndarray, vertices: dict) -> tuple[list, bool]:
    """``pieces`` with points added, on the contour, until no two image segments that come
    close can be confused: wherever a segment pair's chord errors (the distance from a
    segment's middle to the curve's point there, in the image) exceed a quarter of what tells
    the two apart — their distance, or the shorter one's length times the sine of the angle
    between them — both are halved.  Near an event two contour arcs run closer than the steps
    of :data:`MAX_STEP`: from 0.01° off a tangent crossing or a beak-to-beak, 1e-4 of the
    diagonal apart, while a chord of a curved arc strays 1e-5 from it; a fixed step would make
    or miss crossings there.  Segments that share an end, or lie next to a vertex where both
    their pieces end or next to a cusp on its two branches (tangent there; a branch runs on
    through the joints of the trace), are never compared, and no
    segment is cut below :data:`FINEST` of the diagonal.  Two pieces that coincide in the
    image — closer than that, at an angle below :data:`FINEST_SINE` (seen along the normal of
    a mirror plane, the two halves of the contour) — are told apart by no step: the view is on
    an event.  Returns the pieces and whether some pair is left confused (coincident, or past
    :data:`SEPARATION_ROUNDS` halvings or :data:`MAX_CONTOUR_POINTS` points)."""
    if not pieces:
        return pieces, False
    floor = FINEST * geometry.size
    unresolved = False
    X = np.concatenate([p.points for p in pieces])
    owner = np.concatenate([np.full(len(p.points), n) for n, p in enumerate(pieces)])
    ends = np.array([p.ends for p in pieces])
    at = {v: P for p in pieces for v, P in zip(p.ends, p.points[[0, -1]])}
    cusps = [(at[v], _branches(pieces, vertices, v)) for v in sorted(at) if vertices[v] == "cusp"]
    for _ in range(SEPARATION_ROUNDS):
        first = np.flatnonzero(owner[:-1] == owner[1:])         # segment k runs from X[first[k]]
        start = np.searchsorted(owner, np.arange(len(pieces)))  # each piece's first and last point
        last = np.searchsorted(owner, np.arange(len(pieces)), side="right") - 1
        if len(first) < 2:
            break
        Y = X @ basis.T
        A, B = Y[first], Y[first + 1]
        L = np.linalg.norm(B - A, axis=1)
        i, j = _near_pairs(A, B, L)
        shared = np.minimum.reduce([np.linalg.norm(A[i] - A[j], axis=1), np.linalg.norm(A[i] - B[j], axis=1),
                                    np.linalg.norm(B[i] - A[j], axis=1), np.linalg.norm(B[i] - B[j], axis=1)])
        i, j = i[shared > floor], j[shared > floor]
        # the branches leaving one vertex (a cusp's two branches are tangent there) come
        # together at it: pairs near a vertex both their pieces end at, or near a cusp and on
        # its two branches (one may start with a short piece to a joint), are not compared
        a, b = owner[first[i]], owner[first[j]]
        reach = NEAR_VERTEX * np.maximum(L[i], L[j])
        near_vertex = np.zeros(len(i), dtype=bool)
        for ea in (0, 1):
            for eb in (0, 1):
                same = ends[a, ea] == ends[b, eb]
                c = Y[np.where(ea, last[a], start[a])]
                near_vertex |= same & (_point_segment(c, A[i], B[i]) < reach) & (_point_segment(c, A[j], B[j]) < reach)
        for c, chain in cusps:
            on = np.isin(a, chain) & np.isin(b, chain)
            c = np.broadcast_to(c @ basis.T, A[i].shape)
            near_vertex |= on & (_point_segment(c, A[i], B[i]) < reach) & (_point_segment(c, A[j], B[j]) < reach)
        i, j, a, b = i[~near_vertex], j[~near_vertex], a[~near_vertex], b[~near_vertex]
        d = np.minimum.reduce([_point_segment(A[i], A[j], B[j]), _point_segment(B[i], A[j], B[j]),
                               _point_segment(A[j], A[i], B[i]), _point_segment(B[j], A[i], B[i])])
        close = d < L[i] + L[j]
        i, j, d, a, b = i[close], j[close], d[close], a[close], b[close]
        if not len(i):
            break
        u, v = B[i] - A[i], B[j] - A[j]
        sine = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]) / np.maximum(L[i] * L[j], 1e-300)
        apart = np.maximum(d, np.minimum(L[i], L[j]) * sine)
        candidates = np.unique(np.concatenate([i, j]))
        middles = (X[first[candidates]] + X[first[candidates] + 1]) / 2
        on_curve = np.empty((len(A), 3))
        on_curve[candidates] = project_onto(geometry.contour, middles)
        sag = np.zeros(len(A))
        sag[candidates] = np.linalg.norm((on_curve[candidates] - middles) @ basis.T, axis=1)
        confused = sag[i] + sag[j] > 0.25 * apart
        coincident = confused & (d <= floor) & (sine <= FINEST_SINE) & (a != b)
        split = np.unique(np.concatenate([i[confused], j[confused]]))
        split = split[L[split] > floor]
        unresolved = bool(len(split)) or bool(coincident.any())
        if not len(split) or coincident.any() or len(X) + len(split) > MAX_CONTOUR_POINTS:
            break
        X = np.insert(X, first[split] + 1, on_curve[split], axis=0)
        owner = np.insert(owner, first[split] + 1, owner[first[split]])
    bounds = np.concatenate([[0], np.cumsum(np.bincount(owner, minlength=len(pieces)))])
    for n, p in enumerate(pieces):
        p.points = X[bounds[n]:bounds[n + 1]]
    return pieces, unresolved


def _crossings(images: list[np.ndarray], ends: list[list[int]], tol: float, cusps=frozenset()):
    """Proper crossings of the projected polylines: ``(piece a, segment i, s, piece b, segment j, t)``
    with the crossing at ``A_i + s (A_{i+1} - A_i)``.  Two pieces that end at one vertex are not
    crossed there (within ``tol``); the two branches of a cusp (one of the vertices ``cusps``),
    tangent there and apart as the power 3/2 of the distance, do not cross beside it: a
    crossing of theirs within :data:`NEAR_VERTEX` segment lengths of it is their chords', and
    is skipped."""
    A, B, seg_piece, seg_index = _segments(images)
    if len(A) < 2:
        return []
    i, j = _near_pairs(A, B, np.linalg.norm(B - A, axis=1))
    d1, d2, w = B[i] - A[i], B[j] - A[j], A[j] - A[i]
    den = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    ok = np.abs(den) > 1e-300
    den = np.where(ok, den, 1.0)
    s = (w[:, 0] * d2[:, 1] - w[:, 1] * d2[:, 0]) / den
    t = (w[:, 0] * d1[:, 1] - w[:, 1] * d1[:, 0]) / den
    hit = ok & (s >= 0) & (s < 1) & (t >= 0) & (t < 1)
    out = []
    for k in np.flatnonzero(hit):
        a, b = seg_piece[i[k]], seg_piece[j[k]]
        ia, ib = seg_index[i[k]], seg_index[j[k]]
        if a == b and abs(int(ia) - int(ib)) <= 1:
            continue
        X = A[i[k]] + s[k] * d1[k]
        reach = NEAR_VERTEX * float(max(np.linalg.norm(d1[k]), np.linalg.norm(d2[k])))
        if any(np.linalg.norm(X - _end(images[a], ends[a], v)) < (reach if v in cusps else tol)
               for v in set(ends[a]) & set(ends[b])):
            continue
        out.append((int(a), int(ia), float(s[k]), int(b), int(ib), float(t[k])))
    return out


def _end(image: np.ndarray, ends: list[int], vertex: int) -> np.ndarray:
    """The image point of a piece's end at ``vertex``."""
    return image[0] if ends[0] == vertex else image[-1]


def _split(piece: _Piece, cuts: list[tuple[float, int]]):
    """``piece`` cut at positions ``index + fraction`` along its polyline, at the given vertices."""
    P = piece.points
    pts, ends, start = [P[0]], [piece.ends[0]], 0
    out = []
    for position, vertex in sorted(cuts):
        k = int(position)
        f = position - k
        X = (1 - f) * P[k] + f * P[min(k + 1, len(P) - 1)]
        out.append((np.concatenate([np.array(pts), P[start + 1:k + 1], X[None]]), [ends[-1], vertex]))
        pts, ends, start = [X], [vertex], k
    out.append((np.concatenate([np.array(pts), P[start + 1:]]), [ends[-1], piece.ends[1]]))
    return [(Q, e) for Q, e in out if len(Q) >= 2]


def _inside(point: np.ndarray, loop_segments: np.ndarray) -> bool:
    """Even–odd test of an image point against the segments ``(m, 2, 2)`` of a closed loop."""
    a, b = loop_segments[:, 0], loop_segments[:, 1]
    straddle = (a[:, 1] > point[1]) != (b[:, 1] > point[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a[:, 0] + (point[1] - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return bool(np.count_nonzero(straddle & (x > point[0])) % 2)


def _clearances(images: list[np.ndarray], points: np.ndarray) -> np.ndarray:
    """For the image point ``points[n]`` on arc ``n``, its distance to the nearest other arc."""
    owner = np.concatenate([np.full(len(I) - 1, n) for n, I in enumerate(images)])
    A = np.concatenate([I[:-1] for I in images])
    B = np.concatenate([I[1:] for I in images])
    out = np.full(len(points), np.inf)
    for n, p in enumerate(points):
        other = owner != n
        if other.any():
            a, d = A[other], B[other] - A[other]
            t = np.clip(np.einsum("si,si->s", p - a, d) / np.maximum(np.einsum("si,si->s", d, d), 1e-300), 0, 1)
            out[n] = float(np.linalg.norm(a + t[:, None] * d - p, axis=1).min())
    return out


def _image_topology(geometry: ContourGeometry, basis, arcs, images) -> tuple[int, int]:
    """Components and holes of the object's image, from the arcs that bound it.  The lines
    cast beside an arc's middle are :data:`SIDE_STEP` of the diagonal away from it, or less
    where another arc passes nearer (between the two branches leaving a cusp), so that the two
    sides tested are those of this arc alone."""
    boundary = nx.MultiGraph()
    segments = {}
    middles = [min(len(Q) // 2, len(Q) - 2) for Q, _ in arcs]
    clearance = _clearances(images, np.array([(I[k] + I[k + 1]) / 2 for I, k in zip(images, middles)]).reshape(-1, 2))
    for n, ((Q, ends), I) in enumerate(zip(arcs, images)):
        k = middles[n]
        tangent = I[k + 1] - I[k]
        normal = np.array([-tangent[1], tangent[0]]) / max(np.linalg.norm(tangent), 1e-300)
        X = (Q[k] + Q[k + 1]) / 2
        offset = max(min(SIDE_STEP, 0.25 * clearance[n] / geometry.size), 1e-9) * geometry.size * (normal @ basis)
        sides = geometry.covered(np.array([X + offset, X - offset]))
        if sides[0] != sides[1]:
            boundary.add_edge(ends[0], ends[1], key=n)
            segments[n] = np.stack([I[:-1], I[1:]], axis=1)
    loops = [np.concatenate([segments[k] for _, _, k in boundary.subgraph(c).edges(keys=True)])
             for c in nx.connected_components(boundary)]
    depth = [sum(_inside(L[0, 0] * 0.5 + L[0, 1] * 0.5, M) for M in loops if M is not L) for L in loops]
    components = sum(1 for d in depth if d % 2 == 0)
    return components, len(loops) - components


def _key(vertices: dict, drawn: list, counts: tuple) -> str:
    """Canonical string of the drawn contour graph (see the module docstring)."""
    G = nx.MultiGraph()
    for u, v in drawn:
        G.add_edge(u, v)
    # vertices of degree 2 that are no junction (joints of the trace, crossings with a hidden
    # arc) are contracted; a closed curve left without any vertex keeps one, labelled ``loop``
    for n in [n for n in G.nodes if vertices[n] in ("joint", "crossing")]:
        if G.degree(n) != 2:
            continue
        nbrs = [v for _, v in G.edges(n)]
        if nbrs == [n]:
            vertices[n] = "loop"
            continue
        G.remove_node(n)
        G.add_edge(*nbrs)
    H = nx.Graph()
    for n in G.nodes:
        H.add_node(("v", n), kind=vertices[n])
    for k, (u, v, _) in enumerate(G.edges(keys=True)):
        H.add_node(("e", k), kind="arc")
        H.add_edge(("v", u), ("e", k))
        H.add_edge(("e", k), ("v", v))
    cusps, junctions, components, holes = counts
    digest = nx.weisfeiler_lehman_graph_hash(H, node_attr="kind", iterations=4, digest_size=8)
    return f"{cusps}c{junctions}t{components}i{holes}h-{digest}"


def aspect_at(surface, view, *, opaque: bool = True, seed: int = 0, check_events: bool = True) -> Aspect:
    """The aspect of ``surface`` (an :class:`~aspect_dist.surfaces.implicit.ImplicitSurface`, or a
    :class:`~aspect_dist.surfaces.rational.RationalSurface` through its implicit equation) seen along
    ``view`` (rays travel along ``+view``), computed as described in the module docstring.

    A view on an event curve sees a degenerate contour (:func:`_degenerate`: arcs that no step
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
        SolveError: the contour generator could not be traced (see :meth:`ContourGeometry.trace`).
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
    pieces, vertices = _pieces(geometry, graph)
    pieces, unresolved = _separated(geometry, pieces, basis, vertices)
    images = [Q.points @ basis.T for Q in pieces]
    tol = 1e-9 * geometry.size
    cuts: dict[int, list] = {k: [] for k in range(len(pieces))}
    cusps = {v for v, kind in vertices.items() if kind == "cusp"}
    for a, ia, s, b, ib, t in _crossings(images, [p.ends for p in pieces], tol, cusps):
        vertex = len(vertices)
        vertices[vertex] = "crossing"
        cuts[a].append((ia + s, vertex))
        cuts[b].append((ib + t, vertex))
    arcs = [arc for k, p in enumerate(pieces) for arc in _split(p, cuts[k])]
    arc_images = [Q @ basis.T for Q, _ in arcs]
    if opaque and arcs:
        middles = np.array([Q[len(Q) // 2] if len(Q) > 2 else Q.mean(axis=0) for Q, _ in arcs])
        visible = ~geometry.hidden(middles)
    else:
        visible = np.ones(len(arcs), dtype=bool)
    incident: dict[int, int] = {}
    for (_, ends), seen in zip(arcs, visible):
        if seen:
            for v in ends:
                incident[v] = incident.get(v, 0) + 1
    cusp_ids = [v for v, kind in vertices.items() if kind == "cusp" and incident.get(v, 0) > 0]
    if opaque:
        junction_ids = [v for v, kind in vertices.items() if kind == "crossing" and incident.get(v, 0) == 3]
    else:
        junction_ids = [v for v, kind in vertices.items() if kind == "crossing"]
    at = {}                   # each vertex's point and image point, from the arcs ending there
    for (Q, ends), I in zip(arcs, arc_images):
        at[ends[0]], at[ends[-1]] = (Q[0], I[0]), (Q[-1], I[-1])
    events = _degenerate(geometry, graph, vertices, arcs, arc_images, at, unresolved)
    for v in junction_ids:
        vertices[v] = "junction"
    components, holes = _image_topology(geometry, basis, arcs, arc_images)
    drawn = [tuple(ends) for (_, ends), seen in zip(arcs, visible) if seen]
    counts = (len(cusp_ids), len(junction_ids), components, holes)
    key = _key(dict(vertices), drawn, counts)
    points = lambda ids: np.array([at[v][1] for v in ids]).reshape(-1, 2)
    aspect = Aspect(V, opaque, len(cusp_ids), len(junction_ids), components, holes, key, basis,
                    [I for I, seen in zip(arc_images, visible) if seen], points(cusp_ids), points(junction_ids))
    return aspect, events


def _degenerate(geometry: ContourGeometry, graph, vertices: dict, arcs: list, images: list, at: dict,
                unresolved: bool) -> list[str]:
    """The events whose degeneracy the contour seen along ``V`` has (``at``: each arc end's
    vertex, its point and image point), to within :data:`EVENT_TOL`
    of the diagonal (:data:`CUSP_PAIR_TOL` for two cusps, which meet as the square root of the
    angle to the event) — hidden parts included; each kind once:

    * ``tangent_crossing``: two image arcs closer than any step tells apart (:func:`_separated`);
    * ``lip`` / ``beak_to_beak``: a singular point of the contour generator, isolated (a lip)
      or where two of its branches cross;
    * ``swallowtail``: two cusps in one, away from any singular point — two cusps that close
      (but not one cusp met twice, within :data:`CUSP_AT_NODE`),
      or a zero of ``V^T H V`` along the contour where it does not change sign;
    * ``cusp_crossing``: a cusp's image on a crossing, or on an arc away from the cusp's own;
    * ``triple_point``: two crossings of the image in one.
    """
    size = geometry.size
    kinds = ["tangent_crossing"] if unresolved else []
    degree = graph.degrees()
    singular = [n.point for n in graph.nodes if n.kind == "singular"]
    for n, node in enumerate(graph.nodes):
        if node.kind == "singular":
            kinds.append("lip" if degree[n] == 0 else "beak_to_beak")
    cusps = [v for v, k in vertices.items() if k == "cusp" and v in at]
    for a, u in enumerate(cusps):
        for w in cusps[a + 1:]:
            X = at[u][0]
            if CUSP_AT_NODE * size < np.linalg.norm(X - at[w][0]) < CUSP_PAIR_TOL * size and \
                    all(np.linalg.norm(X - p) >= CUSP_PAIR_TOL * size for p in singular):
                kinds.append("swallowtail")
    for Q, _ in arcs:            # a double zero of V^T H V: two cusps in one, with no sign change
        a = np.abs(geometry.asymptotic(Q))
        dips = np.flatnonzero((a[1:-1] <= a[:-2]) & (a[1:-1] <= a[2:]) & (a[1:-1] < DIP * a.max())) + 1
        for k in dips:
            c = geometry.cusp(Q[k], steps=4 * NEWTON_STEPS, tol=EVENT_TOL)
            reach = max(np.linalg.norm(Q[k + 1] - Q[k]), np.linalg.norm(Q[k] - Q[k - 1]))
            if c is not None and np.linalg.norm(c - Q[k]) < reach and \
                    all(np.linalg.norm(c - at[v][0]) >= CUSP_PAIR_TOL * size for v in cusps):
                kinds.append("swallowtail")
    crossings = np.array([at[v][1] for v, k in vertices.items() if k == "crossing" and v in at]).reshape(-1, 2)
    for u in cusps:
        # the arcs of the cusp's own neighbourhood (a swallowtail's other branch, which passes
        # its cusps as the square of the angle to the event) are left out
        own = {v for _, ends in arcs if u in ends for v in ends}
        others = [I for (_, ends), I in zip(arcs, images) if not own & set(ends)]
        near = len(crossings) and np.linalg.norm(crossings - at[u][1], axis=1).min() < EVENT_TOL * size
        if others:
            A, B, _, _ = _segments(others)
            near = near or _point_segment(np.broadcast_to(at[u][1], A.shape), A, B).min() < EVENT_TOL * size
        if near:
            kinds.append("cusp_crossing")
    if len(crossings) > 1 and len(cKDTree(crossings).query_pairs(EVENT_TOL * size)):
        kinds.append("triple_point")
    return sorted(set(kinds))


@dataclass
class AspectPlan:
    """What a worker needs to compute aspects: the surface, opacity and seed (plain data)."""

    surface: dict
    opaque: bool
    seed: int = 0

    def to_dict(self) -> dict:
        return {"surface": self.surface, "opaque": self.opaque, "seed": self.seed}

    @classmethod
    def from_dict(cls, d: dict) -> "AspectPlan":
        return cls(d["surface"], d["opaque"], d["seed"])

    def build(self):
        """The plan with its surface rebuilt (once per worker)."""
        from ..surfaces.implicit import ImplicitSurface

        self._surface = ImplicitSurface.from_dict(self.surface)
        return self

    def run(self, views: np.ndarray) -> list[dict]:
        """The aspects of the views, as plain data (:func:`aspect_to_plain`)."""
        return [aspect_to_plain(aspect_at(self._surface, V, opaque=self.opaque, seed=self.seed)) for V in views]


def aspect_to_plain(a: Aspect) -> dict:
    """An :class:`Aspect` as plain data for transport (arrays packed, floats exact)."""
    from ..continuation.plain import pack_array

    return {"view": pack_array(a.view), "opaque": a.opaque, "cusps": a.cusps, "t_junctions": a.t_junctions,
            "components": a.components, "holes": a.holes, "key": a.key, "basis": pack_array(a.basis),
            "arcs": [pack_array(I) for I in a.arcs], "cusp_points": pack_array(a.cusp_points),
            "junction_points": pack_array(a.junction_points), "on_event": a.on_event}


def aspect_from_plain(d: dict) -> Aspect:
    """The inverse of :func:`aspect_to_plain`."""
    from ..continuation.plain import unpack_array

    return Aspect(unpack_array(d["view"]), d["opaque"], d["cusps"], d["t_junctions"], d["components"],
                  d["holes"], d["key"], unpack_array(d["basis"]), [unpack_array(I) for I in d["arcs"]],
                  unpack_array(d["cusp_points"]), unpack_array(d["junction_points"]), d.get("on_event"))


def aspect_items(plan: AspectPlan, items: dict, options: dict) -> dict:
    """The task of kind ``"aspect"``: the aspects of the views ``items["views"]``, as plain data."""
    return {"aspects": plan.run(items["views"])}


ASPECT = TaskKind("aspect", AspectPlan, aspect_items, max_items=1, prepare=AspectPlan.build)


def aspects_at(surface, views, *, opaque: bool = True, executor=None, backend: str = "serial", workers=None,
               scheduler: str | None = None, seed: int = 0) -> list[Aspect]:
    """:func:`aspect_at` for many views, each view a task on the executor (see
    :func:`aspect_dist.continuation.solve` for ``executor``, ``backend``, ``workers``, ``scheduler``).

    Raises:
        InvalidInputError: a view is not three finite numbers or has length 0.
    """
    views = np.array([unit_view(V, f"views[{k}]") for k, V in enumerate(views)]).reshape(-1, 3)
    plan = AspectPlan(implicit_of(surface).to_dict(), bool(opaque), int(seed))

    def work(ex):
        plain = ex.gather(Batch(ASPECT, plan, {"views": views}))["aspects"]
        return [aspect_from_plain(d) for d in plain]

    return run_on(work, executor, backend, workers, scheduler)
