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

from dataclasses import dataclass, field

import networkx as nx
import numpy as np
from scipy.spatial import cKDTree

from ..continuation.execution import Batch, TaskKind, run_on
from ..continuation.polynomial import PolynomialSystem
from ..errors import InvalidInputError
from ..events.tracing import project_onto, subdivided
from ..surfaces.implicit import XYZ
from ..surfaces.rational import implicit_of
from ..surfaces.rays import ray_caster

MAX_STEP = 0.003        # largest step of a contour polyline, over the box diagonal
HIDDEN_TOL = 1e-6       # ray parameters below -HIDDEN_TOL * diagonal hide a contour point
SIDE_STEP = 1e-4        # offset, over the diagonal, of the lines cast beside a contour arc
NEWTON_STEPS = 12
CUSP_AT_NODE = 1e-7     # a cusp this close to a node of the trace (over the diagonal) is that node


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

    def to_dict(self) -> dict:
        """The contract's ``ASPECT`` object."""
        return {"key": self.key, "cusps": self.cusps, "t_junctions": self.t_junctions,
                "image": {"components": self.components, "holes": self.holes}}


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
        """The contour generator, swept along the coordinate most nearly orthogonal to ``V``.
        Along ``V`` itself the sweep could miss the whole curve: seen along the normal of a
        mirror plane, the contour generator contains that plane's section (``∇F · V`` has the
        plane's equation as a factor), which a sweep across the plane meets at one instant."""
        from ..curves.trace import trace_curve

        faces = [] if self.surface.bounded else None
        return trace_curve([self.surface.F, self.G], XYZ, self.surface.box, faces=faces, seed=seed,
                           direction=int(np.argmin(np.abs(self.V))))

    def densified(self, P: np.ndarray) -> np.ndarray:
        """The polyline ``P`` with points added, on the curve, so that no step exceeds
        :data:`MAX_STEP` of the box diagonal."""
        pieces = np.ceil(np.linalg.norm(np.diff(P, axis=0), axis=1) / (MAX_STEP * self.size)).astype(int)
        return P if (pieces <= 1).all() else subdivided(self.contour, P, pieces)

    def asymptotic(self, P: np.ndarray) -> np.ndarray:
        """``V^T H V`` at the points ``P``: it vanishes at the cusps."""
        return self.cusp_system.evaluate(P.astype(np.complex128))[0][:, 2].real

    def cusp(self, p: np.ndarray) -> np.ndarray | None:
        """Newton's method on ``F = ∇F · V = V^T H V = 0`` from ``p``; None if it does not settle."""
        y = p.astype(np.complex128)[None]
        for _ in range(NEWTON_STEPS):
            F, J = self.cusp_system.evaluate(y)
            try:
                step = np.linalg.solve(J[0].real, F[0].real)
            except np.linalg.LinAlgError:
                return None
            y = y - step
            if np.abs(step).max() < 1e-13 * self.size:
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


def _crossings(images: list[np.ndarray], ends: list[list[int]], tol: float):
    """Proper crossings of the projected polylines: ``(piece a, segment i, s, piece b, segment j, t)``
    with the crossing at ``A_i + s (A_{i+1} - A_i)``; segments sharing a vertex are skipped."""
    seg_piece = np.concatenate([np.full(len(Q) - 1, k) for k, Q in enumerate(images)])
    seg_index = np.concatenate([np.arange(len(Q) - 1) for Q in images])
    A = np.concatenate([Q[:-1] for Q in images])
    B = np.concatenate([Q[1:] for Q in images])
    if len(A) < 2:
        return []
    reach = float(np.linalg.norm(B - A, axis=1).max())
    pairs = cKDTree((A + B) / 2).query_pairs(reach, output_type="ndarray")
    if not len(pairs):
        return []
    i, j = pairs[:, 0], pairs[:, 1]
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
        if any(np.linalg.norm(X - _end(images[a], ends[a], v)) < tol for v in set(ends[a]) & set(ends[b])):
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


def aspect_at(surface, view, *, opaque: bool = True, seed: int = 0) -> Aspect:
    """The aspect of ``surface`` (an :class:`~aspect_dist.surfaces.implicit.ImplicitSurface`, or a
    :class:`~aspect_dist.surfaces.rational.RationalSurface` through its implicit equation) seen along
    ``view`` (rays travel along ``+view``), computed as described in the module docstring.

    Raises:
        InvalidInputError: ``view`` is not three finite numbers or has length 0.
    """
    V = unit_view(view)
    basis = image_basis(V)
    geometry = ContourGeometry(implicit_of(surface), V)
    graph = geometry.trace(seed)
    pieces, vertices = _pieces(geometry, graph)
    images = [Q.points @ basis.T for Q in pieces]
    tol = 1e-9 * geometry.size
    cuts: dict[int, list] = {k: [] for k in range(len(pieces))}
    for a, ia, s, b, ib, t in _crossings(images, [p.ends for p in pieces], tol):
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
    for v in junction_ids:
        vertices[v] = "junction"
    components, holes = _image_topology(geometry, basis, arcs, arc_images)
    drawn = [tuple(ends) for (_, ends), seen in zip(arcs, visible) if seen]
    counts = (len(cusp_ids), len(junction_ids), components, holes)
    key = _key(dict(vertices), drawn, counts)
    location = {}
    for (Q, ends), I in zip(arcs, arc_images):
        location[ends[0]], location[ends[1]] = I[0], I[-1]
    points = lambda ids: np.array([location[v] for v in ids]).reshape(-1, 2)
    return Aspect(V, opaque, len(cusp_ids), len(junction_ids), components, holes, key, basis,
                  [I for I, seen in zip(arc_images, visible) if seen], points(cusp_ids), points(junction_ids))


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
            "junction_points": pack_array(a.junction_points)}


def aspect_from_plain(d: dict) -> Aspect:
    """The inverse of :func:`aspect_to_plain`."""
    from ..continuation.plain import unpack_array

    return Aspect(unpack_array(d["view"]), d["opaque"], d["cusps"], d["t_junctions"], d["components"],
                  d["holes"], d["key"], unpack_array(d["basis"]), [unpack_array(I) for I in d["arcs"]],
                  unpack_array(d["cusp_points"]), unpack_array(d["junction_points"]))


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
