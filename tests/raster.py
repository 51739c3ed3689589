"""An independent count of an aspect from a ray-cast raster (no contour, no curve tracing
involved): the image's components and holes, the pixel sets labelled with scipy.ndimage; and
the visible cusps and T-junctions, the free ends and the junctions of the curves where the
visible surface is discontinuous."""

from __future__ import annotations

import networkx as nx
import numpy as np
from scipy import ndimage

from aspect_dist.graph.contour import image_basis
from aspect_dist.surfaces.rays import RayCaster, polynomial_roots

FINEST = 1e-8     # the finest spacing of a graded grid, over the box diagonal
GRADING = 40      # lines on either side of a focus point, per axis


def raster_mask(surface, view, pixels: int = 200, focus=None, along=None):
    """The object's image seen along ``view`` on a grid of ``pixels`` lines a side over the box:
    ``(inside (n1, n2) bool, coordinates u (n1,), basis (2, 3), centre (3,))``, pixel ``[i, j]``
    at ``centre + u[i] basis[0] + v[j] basis[1]``.  The grid is square (``v = u``) unless
    ``focus`` gives points ``(m, 3)`` near which features may be far smaller than a pixel
    (views close to an event curve): then lines are added, on both axes, at distances growing
    geometrically from :data:`FINEST` of the diagonal to a pixel on either side of each focus
    point's image, and ``v`` is returned too: ``(inside, (u, v), basis, centre)``.  Labelling
    pixels by grid adjacency needs no uniform spacing, only a grid that resolves the features.
    ``along`` (a direction) turns the grid's first axis to its image, so that the graded lines
    parallel to it resolve a sliver running that way all along (the thin hole between two
    contour arcs beside their tangent crossing)."""
    V = np.asarray(view, dtype=float)
    V = V / np.linalg.norm(V)
    basis = image_basis(V)
    if along is not None:
        a = np.asarray(along, dtype=float) @ basis.T
        a /= np.linalg.norm(a)
        basis = np.array([a @ basis, np.cross(V, a @ basis)])
    lo, hi = surface.box
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    centre = 0.5 * (lo + hi)
    u = np.linspace(-radius, radius, pixels)
    axes = [u, u]
    if focus is not None:
        F = (np.asarray(focus, dtype=float).reshape(-1, 3) - centre) @ basis.T
        steps = np.geomspace(FINEST * 2 * radius, u[1] - u[0], GRADING)
        axes = [np.unique(np.concatenate([u, *(c + s * steps for c in F[:, k] for s in (-1, 1))]))
                for k in range(2)]
        axes = [a[np.abs(a) <= radius] for a in axes]
    a, b = np.meshgrid(*axes, indexing="ij")
    X = centre + a.reshape(-1, 1) * basis[0] + b.reshape(-1, 1) * basis[1]
    inside = ~np.isnan(RayCaster(surface).roots(X, V)).all(axis=1)
    inside = inside.reshape(len(axes[0]), len(axes[1]))
    return (inside, u, basis, centre) if focus is None else (inside, tuple(axes), basis, centre)


def hole_pixels(inside: np.ndarray) -> np.ndarray:
    """The pixels outside the object that the border cannot reach (4-connected, dual to the
    8-connected object)."""
    background, _ = ndimage.label(~inside)
    border = np.unique(np.concatenate([background[0], background[-1], background[:, 0], background[:, -1]]))
    return (background > 0) & ~np.isin(background, border)


def raster_topology(surface, view, pixels: int = 200, focus=None, along=None) -> tuple[int, int]:
    """``(components, holes)`` of the image of ``surface`` seen along ``view`` (``focus`` and
    ``along``: as for :func:`raster_mask`).  Hole pixels touching at a corner belong to one
    hole, as in :meth:`ParametricRaster.topology`: a hole that ends in a cusp of the contour
    narrows below any pixel at its tip, most of all on a graded grid, whose cells near a
    focus point are long and thin."""
    inside = raster_mask(surface, view, pixels, focus, along)[0]
    eight = np.ones((3, 3), dtype=bool)
    _, components = ndimage.label(inside, structure=eight)
    _, holes = ndimage.label(hole_pixels(inside), structure=eight)
    return components, holes


SPUR = 3          # cells: a discontinuity's branch or piece this short is the raster's noise
THIN = 1.0        # cells: a cycle of the discontinuities at most this wide is two arcs touching
THIN_REACH = 12   # edges from a branch point within which thin cycles are looked for
GAP = 2.0         # cells: a free end this close to another part of the discontinuities ends on it
ZOOM = 8          # the refined grid's lines per pixel near an end or a branch point
ZOOM_REACH = 3    # pixels around an end or a branch point where the grid is refined
SEPARATIONS = 2   # times the grid is refined again around the ends found on another curve, and where four meet
JUMP = 0.1        # cells: a discontinuity's curve has a jump of the depth seen above this somewhere
JUMP_LOW = 0.01   # cells: a smaller jump is none (a cusp's tip)
SUBSAMPLES = 15   # lines of sight cast between two neighbours that pass near a fold


def raster_counts(surface, view, pixels: int = 200, focus=None) -> tuple[int, int, int, int]:
    """``(cusps, T-junctions, components, holes)`` seen along ``view`` on a ray-cast raster.

    Every pixel's line of sight meets the surface at its real roots ``t_0 < t_1 < …`` (the
    first is what is seen).  Between two neighbouring pixels the roots move a little, and a
    pair of them appears where the line crosses the image of the contour (the line grazes the
    surface there).  The surface seen is continuous between the two unless the pair is the
    first two roots of one of them: the roots of the other then continue its third root, not
    its first.  The edges between pixels where the seen surface is discontinuous (or meets the
    background) form the visible contour on the grid's dual; a visible arc ends freely at a
    cusp (where the sheets it separates join, and the depth's jump fades) and on another arc at
    a T-junction.  So the cusps are the free ends of those curves and the junctions their
    branch points (counted by degree − 2), after dropping branches and pieces shorter than
    :data:`SPUR` cells; an arc
    that passes behind another stops within a cell of it on the grid, so an end within
    :data:`GAP` cells of another part of the curves is a junction too — once the grid has been
    refined around it :data:`SEPARATIONS` times more: an arc that passes behind another stays
    on it at every scale, while a cusp's tip beside another arc parts from it.  The grid is
    refined so around a point where four curves meet too, which no visible contour has (two
    arcs that run closer than a cell touch there).

    The grid has ``pixels`` lines across the image's extent, then lines :data:`ZOOM` times
    denser within :data:`ZOOM_REACH` pixels of every end and branch point found on it, and of
    the image points ``focus`` ``(m, 2)`` (``X @ image_basis(view).T``, as an
    :class:`~aspect_dist.graph.contour.Aspect`'s points are: where features may lie closer
    than a pixel, a cusp beside a T-junction), denser again near spots closer to each other
    (:func:`_refined`), and the curves are found again on that grid (a rectilinear grid of any
    spacing is a grid graph all the same)."""
    G, R = visible_contour(surface, view, pixels, focus)[:2]
    ends = [n for n, d in G.degree() if d == 1]
    on_another = [_ends_on_another(G, n) for n in ends]
    branching = sum(max(d - 2, 0) for _, d in G.degree())
    inside = ~np.isnan(R[:, :, 0])
    eight = np.ones((3, 3), dtype=bool)
    components = ndimage.label(inside, structure=eight)[1]
    holes = ndimage.label(hole_pixels(inside), structure=eight)[1]
    return len(ends) - sum(on_another), branching + sum(on_another), components, holes


def visible_contour(surface, view, pixels: int = 200, focus=None):
    """The graph of the visible contour on the raster of :func:`raster_counts`, the roots of
    its lines of sight ``(n1, n2, d)`` and its lines ``(u, v)`` (corner ``(p, q)`` of the
    graph lies between lines ``p, p + 1`` and ``q, q + 1``)."""
    V = np.asarray(view, dtype=float)
    V = V / np.linalg.norm(V)
    basis = image_basis(V)
    caster = RayCaster(surface)
    lo, hi = surface.box
    centre = 0.5 * (lo + hi)
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    coarse = np.linspace(-radius, radius, 64)
    hit = ~np.isnan(_roots(caster, centre, basis, V, coarse, coarse, 0.0)[0][:, :, 0])
    step = coarse[1] - coarse[0]
    extent = [(coarse[hit.any(axis=1 - k)].min() - 2 * step, coarse[hit.any(axis=1 - k)].max() + 2 * step)
              for k in range(2)]
    h = max(b - a for a, b in extent) / pixels
    axes = [np.arange(a, b + h / 2, h) for a, b in extent]
    spots = [] if focus is None else list(np.asarray(focus, dtype=float).reshape(-1, 2) - centre @ basis.T)
    near = np.sqrt(h * 2 * radius)
    cast = lambda points: _cast(caster, centre, basis, V, points, near)[0]
    R, fold = _roots(caster, centre, basis, V, *axes, near)
    G = _discontinuities(R, fold, axes, h, cast)
    spots += [np.array([axes[0][p] + h / 2, axes[1][q] + h / 2]) for (p, q), d in G.degree() if d != 2]
    if spots:
        axes = [_refined(axes[k], [c[k] for c in spots], h, _spacings(spots, h)) for k in range(2)]
        R, fold = _roots(caster, centre, basis, V, *axes, near)
        G = _discontinuities(R, fold, axes, h, cast)
    for k in range(SEPARATIONS):    # a cusp beside another arc parts from it, two arcs that touch part
        touching = [(p, q) for (p, q), d in G.degree() if d >= 4 or d == 1 and _ends_on_another(G, (p, q))]
        touching += G.graph.get("merged", []) if k == 0 else []     # once: a sliver a cell wide widens
        if not touching:
            break
        corners = [np.array([axes[0][p:p + 2].mean(), axes[1][q:q + 2].mean()]) for p, q in touching]
        cells = [min(np.diff(axes[0][p:p + 2])[0], np.diff(axes[1][q:q + 2])[0]) for p, q in touching]
        axes = [_refined(axes[k], [c[k] for c in corners], h, np.array(cells)) for k in range(2)]
        R, fold = _roots(caster, centre, basis, V, *axes, near)
        G = _discontinuities(R, fold, axes, h, cast)
    return G, R, axes, centre @ basis.T


def _spacings(spots: list, h: float) -> np.ndarray:
    """The finest scale each spot needs: the distance to the nearest other spot, at most ``h``
    (a cusp 1e-4 from a T-junction beside a swallowtail)."""
    P = np.array(spots)
    d = np.linalg.norm(P[:, None] - P[None], axis=2)
    d[d == 0] = np.inf
    return np.minimum(d.min(axis=1), h)


def _refined(lines: np.ndarray, centres: list, h: float, scales: np.ndarray) -> np.ndarray:
    """``lines`` with, around each centre, lines :data:`ZOOM` times denser than ``h`` within
    :data:`ZOOM_REACH` pixels, then :data:`ZOOM` times denser again within as many of those
    cells, down to the centre's scale (lines closer than a hundredth of the finest step
    merged)."""
    out = [lines]
    finest = h / ZOOM
    for c, scale in zip(centres, scales):
        step = h / ZOOM
        while True:
            k = np.arange(-ZOOM_REACH * ZOOM, ZOOM_REACH * ZOOM + 1)
            out.append(lines[0] + (np.round((c - lines[0]) / step) + k) * step)
            finest = min(finest, step)
            if step <= scale / ZOOM:
                break
            step /= ZOOM
    merged = np.sort(np.concatenate(out))
    merged = merged[(merged >= lines[0]) & (merged <= lines[-1])]
    return merged[np.r_[True, np.diff(merged) > 0.01 * finest]]


def _roots(caster, centre, basis, V, u, v, near: float):
    """``(len(u), len(v), d)`` the sorted real roots of the lines of sight through the grid, and
    whether each passes near a fold (:func:`_cast`)."""
    a, b = np.meshgrid(u, v, indexing="ij")
    R, fold = _cast(caster, centre, basis, V, np.stack([a.reshape(-1), b.reshape(-1)], axis=1), near)
    return R.reshape(len(u), len(v), -1), fold.reshape(len(u), len(v))


def _cast(caster, centre, basis, V, points: np.ndarray, near: float):
    """``(K, d)`` the sorted real roots of the lines of sight through the image points
    ``(K, 2)``, and ``(K,)`` whether two of their complex roots lie within ``near`` of each
    other near the real axis (the line passes near a fold, where two real roots meet: those
    of a fold just crossed are a pair of complex roots close to each other)."""
    X = centre + points @ basis
    V = np.broadcast_to(V, X.shape)
    r = polynomial_roots(caster.coefficients(X, V))
    R = caster.real_roots(X, V, r)
    close = np.abs(r[:, :, None] - r[:, None, :]) < near
    close &= (np.abs(r.imag) < near)[:, :, None] & ~np.eye(r.shape[1], dtype=bool)
    return R, close.any(axis=(1, 2))


def _discontinuities(R: np.ndarray, fold: np.ndarray, axes, h: float, cast) -> nx.Graph:
    """The graph of the cell edges where the surface seen is discontinuous, on the corners of
    the grid of roots ``R`` (corner ``(p, q)`` lies between the lines of sight ``(p, q)``,
    ``(p + 1, q)``, ``(p, q + 1)``, ``(p + 1, q + 1)``; ``axes`` the lines, ``h`` the pixel): a jump of the depth
    seen above :data:`JUMP_LOW` of the cell's width, on a curve whose jump exceeds :data:`JUMP` somewhere
    (towards a cusp's tip the jump fades to 0, and where the three first roots are closer
    than the grid can tell which sheet continues which, it flickers about any threshold);
    pruned (:func:`_prune`), and with two free ends within :data:`GAP` cells of each other
    joined (one curve, broken where its jump came near the threshold)."""
    across = _jumps(R, fold, 0, axes, cast)       # between lines (i, j) and (i + 1, j)
    along = _jumps(R, fold, 1, axes, cast)        # between lines (i, j) and (i, j + 1)
    across = across / np.diff(axes[0])[:, None]       # in cells: the grid is finer near the spots
    along = along / np.diff(axes[1])[None, :]
    G = nx.Graph()
    for i, j in zip(*(k.tolist() for k in np.nonzero(across[:, 1:-1] > JUMP_LOW))):
        G.add_edge((i, j), (i, j + 1), jump=across[i, j + 1])
    for i, j in zip(*(k.tolist() for k in np.nonzero(along[1:-1, :] > JUMP_LOW))):
        G.add_edge((i, j), (i + 1, j), jump=along[i + 1, j])
    for c in list(nx.connected_components(G)):
        if max(d for _, _, d in G.subgraph(c).edges(data="jump")) <= JUMP:
            G.remove_nodes_from(c)
    G = _loops_closed(G)
    _prune(G)
    ends = [n for n, d in G.degree() if d == 1]
    for k, e in enumerate(ends):          # a curve broken where its jump dipped below the threshold
        for f in ends[k + 1:]:
            if (e[0] - f[0]) ** 2 + (e[1] - f[1]) ** 2 <= GAP ** 2 and G.degree(e) == G.degree(f) == 1 and \
                    f not in nx.single_source_shortest_path_length(G, e, cutoff=int(2 * GAP) + 1):
                G.add_edge(e, f)
    return G


def _ends_on_another(G: nx.Graph, end) -> bool:
    """Whether the free end ``end`` lies within :data:`GAP` cells of a corner of the curves
    that is not on its own stretch (the corners within ``2 GAP + 1`` steps along it)."""
    own = set(nx.single_source_shortest_path_length(G, end, cutoff=int(2 * GAP) + 1))
    p, q = end
    reach = int(np.ceil(GAP))
    return any((p + i, q + j) in G and (p + i, q + j) not in own
               for i in range(-reach, reach + 1) for j in range(-reach, reach + 1) if i * i + j * j <= GAP * GAP)


def _jumps(R: np.ndarray, fold: np.ndarray, axis: int, axes, cast) -> np.ndarray:
    """How far the surface seen jumps between neighbouring lines of sight along ``axis`` of the
    grid of sorted roots ``R`` (NaN padded, the last axis; ``axes`` the grid's lines; the result
    has one fewer along ``axis``) — :func:`_jump` of the two, or, where both have as many
    roots and one passes near a fold (``fold``), the largest :func:`_jump` between
    :data:`SUBSAMPLES` lines of sight cast between them: a thin wedge of the contour between
    two lines (both its folds crossed at once, as towards a cusp's tip, or along a shallow
    fold) changes the layer seen with no change in the number of roots."""
    A = R[:-1] if axis == 0 else R[:, :-1]
    B = R[1:] if axis == 0 else R[:, 1:]
    out = _jump(A, B)
    near = (fold[:-1] | fold[1:]) if axis == 0 else (fold[:, :-1] | fold[:, 1:])
    na, nb = (~np.isnan(A)).sum(axis=-1), (~np.isnan(B)).sum(axis=-1)
    pairs = np.argwhere(near & (na == nb) & (na > 0))
    if len(pairs):
        f = np.linspace(0, 1, SUBSAMPLES + 2)
        start = np.stack([axes[0][pairs[:, 0]], axes[1][pairs[:, 1]]], axis=1)
        end = start.copy()
        end[:, axis] = axes[axis][pairs[:, axis] + 1]
        points = start[:, None, :] + f[None, :, None] * (end - start)[:, None, :]
        S = cast(points.reshape(-1, 2)).reshape(len(pairs), len(f), -1)
        out[tuple(pairs.T)] = np.maximum(out[tuple(pairs.T)], _jump(S[:, :-1], S[:, 1:]).max(axis=1))
    return out


def _jump(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """How far the surface seen jumps between lines of sight with the sorted roots ``A`` and
    ``B`` (NaN padded, the last axis): infinite where one meets the object and the other not;
    where one has more roots and the other's first root is nearer its third than its first
    (the pair of its first two roots has vanished: a fold seen is crossed), the change of the
    first root; else 0."""
    na, nb = (~np.isnan(A)).sum(axis=-1), (~np.isnan(B)).sum(axis=-1)
    more = np.where((na > nb)[..., None], A, B)
    fewer = np.where((na > nb)[..., None], B, A)
    differ = (na != nb) & (na > 0) & (nb > 0) & (np.maximum(na, nb) >= 3)
    third = np.abs(more[..., min(2, more.shape[-1] - 1)] - fewer[..., 0])
    first = np.abs(more[..., 0] - fewer[..., 0])
    out = np.where(differ & (third < first), first, 0.0)
    return np.where((na == 0) != (nb == 0), np.inf, out)


def _loops_closed(G: nx.Graph) -> nx.Graph:
    """``G`` with each cycle through a branch point made one node when it is short (at most
    ``2 SPUR + 2`` edges) or thin (at most :data:`THIN` cells wide): where an arc meets another
    at a shallow angle their cells touch more than once, and two arcs that run within a cell
    of each other towards the point where one passes behind the other (a thin sliver of the
    layer behind) touch at corners and part again all along."""
    merge = {}
    for b in [n for n, d in G.degree() if d >= 3]:
        for cycle in nx.minimum_cycle_basis(nx.ego_graph(G, b, radius=THIN_REACH)):
            if len(cycle) <= 2 * SPUR + 2 or _width(G.subgraph(cycle)) <= THIN:
                root = merge.get(cycle[0], cycle[0])
                for n in cycle:
                    merge[n] = root
    if not merge:
        return G
    H = nx.Graph(merged=sorted(set(merge.values())))     # where to look again, on a finer grid
    H.add_nodes_from(merge.get(n, n) for n in G.nodes)
    H.add_edges_from((merge.get(u, u), merge.get(v, v)) for u, v in G.edges if merge.get(u, u) != merge.get(v, v))
    return H


def _width(C: nx.Graph) -> float:
    """The mean width in cells of the cycle ``C`` on the grid's corners (twice its enclosed
    area over its length); infinite when ``C`` has a chord, so that it is no simple cycle."""
    if any(d != 2 for _, d in C.degree()):
        return np.inf
    order = [next(iter(C.nodes))]
    while len(order) < len(C):
        order.append(next(m for m in C.neighbors(order[-1]) if len(order) < 2 or m != order[-2]))
    P = np.array(order, dtype=float)
    area = 0.5 * abs(np.dot(P[:, 0], np.roll(P[:, 1], -1)) - np.dot(P[:, 1], np.roll(P[:, 0], -1)))
    return 2 * area / len(P)


def _prune(G: nx.Graph) -> None:
    """Drop the branches of ``G`` that end freely within :data:`SPUR` edges of a branch point,
    and the components of at most :data:`SPUR` edges (noise where the roots are ambiguous: a
    cusp's tip, where three roots meet)."""
    for c in [c for c in nx.connected_components(G) if G.subgraph(c).number_of_edges() <= SPUR]:
        G.remove_nodes_from(c)
    changed = True
    while changed:
        changed = False
        for end in [n for n, d in G.degree() if d == 1]:
            if end not in G or G.degree(end) != 1:
                continue
            walk = [end]
            while len(walk) <= SPUR + 1 and G.degree(walk[-1]) <= 2:
                step = [m for m in G.neighbors(walk[-1]) if m not in walk]
                if not step:
                    break
                walk.append(step[0])
            if len(walk) <= SPUR + 1 and G.degree(walk[-1]) >= 3:
                G.remove_nodes_from(walk[:-1])
                changed = True


def _nodes(patch, axis: int, spacing: float) -> np.ndarray:
    """Parameter values along ``axis`` of a chart whose images are at most ``spacing`` apart
    (the speed ``|X_u|`` taken as its largest over a few lines across)."""
    fine = np.linspace(patch.lo[axis], patch.hi[axis], 2001)
    across = np.linspace(patch.lo[1 - axis], patch.hi[1 - axis], 9)
    speed = np.zeros(len(fine))
    for c in across:
        UV = np.empty((len(fine), 2))
        UV[:, axis], UV[:, 1 - axis] = fine, c
        speed = np.maximum(speed, np.linalg.norm(patch.jacobian(UV)[:, :, axis], axis=1))
    arc = np.concatenate([[0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(fine))])
    n = int(np.ceil(1.1 * arc[-1] / spacing)) + 1
    return np.interp(np.linspace(0, arc[-1], n), arc, fine)



def _in_triangle(P, A, B, C) -> np.ndarray:
    """Whether each point of ``P`` lies in its triangle ``(A, B, C)`` (edges included, to
    round-off, so that a point on an edge shared by two triangles counts)."""
    e1, e2, r = B - A, C - A, P - A
    det = e1[:, 0] * e2[:, 1] - e2[:, 0] * e1[:, 1]
    ok = np.abs(det) > 1e-12
    det = np.where(ok, det, 1.0)
    s = (e2[:, 1] * r[:, 0] - e2[:, 0] * r[:, 1]) / det
    t = (-e1[:, 1] * r[:, 0] + e1[:, 0] * r[:, 1]) / det
    return ok & (s >= -1e-9) & (t >= -1e-9) & (s + t <= 1 + 1e-9)


class ParametricRaster:
    """The image of a :class:`RationalSurface` from its parametrization alone (no implicit
    equation, no ray): each chart's grid of points ``X(u, v)``, spaced so that its triangles are
    smaller than a pixel, is computed once; seen along a view, a pixel (of a grid fitted to the
    object) is inside where its centre lies in a projected triangle — the criterion of
    :func:`raster_mask`, which casts a ray through each centre."""

    def __init__(self, surface, pixels: int = 160):
        coarse = []
        for _, patch in surface.charts:
            axes = [np.linspace(patch.lo[k], patch.hi[k], 50) for k in range(2)]
            coarse.append(patch.point(np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 2)))
        points = np.concatenate(coarse)
        self.centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
        self.radius = 1.05 * float(np.linalg.norm(points - self.centre, axis=1).max())
        self.pixels = pixels
        self.step = 2 * self.radius / (pixels - 1)
        self.grids = []
        for _, patch in surface.charts:
            axes = [_nodes(patch, k, self.step / 2) for k in range(2)]
            P = patch.point(np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 2))
            self.grids.append(P.reshape(len(axes[0]), len(axes[1]), 3) - self.centre)

    def mask(self, view) -> np.ndarray:
        V = np.asarray(view, dtype=float)
        basis = image_basis(V / np.linalg.norm(V))
        inside = np.zeros((self.pixels, self.pixels), dtype=bool)
        for grid in self.grids:
            Q = (grid @ basis.T + self.radius) / self.step                     # in pixels
            a, b, c, d = Q[:-1, :-1], Q[1:, :-1], Q[1:, 1:], Q[:-1, 1:]
            first = np.ceil(np.minimum(np.minimum(a, b), np.minimum(c, d)))
            last = np.maximum(np.maximum(a, b), np.maximum(c, d))
            assert (last - first).max() < 1, "a cell spans more than a pixel"
            # a cell narrower than a pixel holds at most the 2 x 2 centres from its lowest corner up
            cells = np.flatnonzero((first <= last).all(axis=-1).reshape(-1))
            corners = [q.reshape(-1, 2)[cells] for q in (a, b, c, d)]
            first, last = first.reshape(-1, 2)[cells], last.reshape(-1, 2)[cells]
            for offset in ([0, 0], [1, 0], [0, 1], [1, 1]):
                ij = first + offset
                keep = (ij <= last).all(axis=1)
                ij = ij[keep]
                A, B, C, D = (q[keep] for q in corners)
                hit = _in_triangle(ij, A, B, C) | _in_triangle(ij, A, C, D)
                ij = ij[hit].astype(int)
                ij = ij[((ij >= 0) & (ij < self.pixels)).all(axis=1)]
                inside[ij[:, 0], ij[:, 1]] = True
        return inside

    def topology(self, view) -> tuple[int, int]:
        """``(components, holes)`` of the image seen along ``view``.  Hole pixels touching at a
        corner belong to one hole: a hole ends in a cusp of the contour wherever it has one
        (the aspects ``2c2t1i1h`` of the torus and the cyclide), and the pixels near its tip
        touch only at corners at every resolution."""
        inside = self.mask(view)
        eight = np.ones((3, 3), dtype=bool)
        _, components = ndimage.label(inside, structure=eight)
        _, holes = ndimage.label(hole_pixels(inside), structure=eight)
        return components, holes
