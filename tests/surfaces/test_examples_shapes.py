"""The built-in quartics of the paper's Fig. 4b-d (``bean``, ``squash``, ``dimpled``): each is proved
bounded without a box, and has the curvature structure the paper describes.

The structure is read off sampled surface points, without tracing any event: the points of a grid
near ``F = 0`` are projected onto the surface by Newton steps, each is classified by its principal
curvatures (hyperbolic, convex or concave with respect to the outward normal ``∇F``, ``F`` being
positive outside), and the classes are split into connected components of the graph joining points
closer than ``2 h``.  A parabolic curve shows as a component of the hyperbolic points that lie next
to elliptic ones.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from aspect_dist.surfaces.examples import SURFACES, example_surface
from aspect_dist.surfaces.implicit import XYZ

H = 0.05            # grid spacing of the sample
HALF = 3.0          # the sampled cube [-HALF, HALF]^3, which each surface must fit in
LINK = 2 * H        # points closer than this are neighbours
HYPERBOLIC, CONVEX, CONCAVE = 0, 1, 2

# name -> components of (hyperbolic, convex, concave) points, parabolic curves bordering
# (convex, concave) points
STRUCTURE = {
    "bean": ((1, 1, 0), (1, 0)),        # one hyperbolic patch in a convex surface
    "squash": ((1, 2, 0), (2, 0)),      # a hyperbolic band between two convex lobes
    "dimpled": ((1, 1, 1), (1, 1)),     # concave island, hyperbolic annulus, convex rest
}
NAMES = sorted(STRUCTURE)


def _compiled(exprs):
    f = sympy.lambdify(XYZ, exprs, "numpy")

    def evaluate(P):
        return np.stack([np.broadcast_to(np.asarray(v, float), (len(P),)) for v in f(*P.T)], axis=1)

    return evaluate


def _sample(surface) -> np.ndarray:
    """Points of ``F = 0`` about ``H / 2`` apart, from the grid of spacing ``H`` over the cube."""
    F, grad = _compiled([surface.F]), _compiled(surface.gradient)
    t = np.arange(-HALF, HALF + H / 2, H)
    P = np.stack(np.meshgrid(t, t, t, indexing="ij"), axis=-1).reshape(-1, 3)
    P = P[np.abs(F(P)[:, 0]) < 1.5 * H * np.linalg.norm(grad(P), axis=1)]
    for _ in range(10):
        g = grad(P)
        P = P - (F(P)[:, 0] / np.einsum("ki,ki->k", g, g))[:, None] * g
    g = grad(P)
    P = P[np.abs(F(P)[:, 0]) < 1e-10 * (1 + np.linalg.norm(g, axis=1))]
    _, first = np.unique(np.floor(P / (H / 2)).astype(np.int64), axis=0, return_index=True)
    return P[np.sort(first)]


def _classes(surface, P: np.ndarray) -> np.ndarray:
    """HYPERBOLIC, CONVEX or CONCAVE at each point: the signs of the principal curvatures, the
    eigenvalues of the Hessian restricted to the tangent plane over ``|∇F|``."""
    g = _compiled(surface.gradient)(P)
    Hess = _compiled([e for row in surface.hessian for e in row])(P).reshape(-1, 3, 3)
    N = g / np.linalg.norm(g, axis=1, keepdims=True)
    _, _, Vt = np.linalg.svd(N[:, None, :])
    T = np.transpose(Vt[:, 1:, :], (0, 2, 1))              # tangent bases (K, 3, 2)
    k = np.linalg.eigvalsh(np.einsum("kia,kij,kjb->kab", T, Hess, T)) / np.linalg.norm(g, axis=1)[:, None]
    return np.where(k[:, 0] * k[:, 1] < 0, HYPERBOLIC, np.where(k[:, 0] > 0, CONVEX, CONCAVE))


def _components(P: np.ndarray) -> int:
    if not len(P):
        return 0
    pairs = cKDTree(P).query_pairs(LINK, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(P), len(P)))
    return connected_components(graph, directed=False)[0]


def _next_to(P: np.ndarray, here: np.ndarray, there: np.ndarray) -> np.ndarray:
    """The points of ``here`` that have a point of ``there`` closer than LINK."""
    if not there.any():
        return np.zeros(len(P), dtype=bool)
    d, _ = cKDTree(P[there]).query(P, distance_upper_bound=LINK)
    return here & np.isfinite(d)


@pytest.fixture(scope="module")
def sampled():
    out = {}
    for name in NAMES:
        surface = example_surface(name)
        P = _sample(surface)
        out[name] = surface, P, _classes(surface, P)
    return out


@pytest.mark.parametrize("name", NAMES)
def test_the_quartic_is_proved_bounded_without_a_box(name):
    F, box, description = SURFACES[name]
    assert box is None and description
    surface = example_surface(name)
    assert surface.bounded and surface.degree == 4
    assert np.all(surface.box[1] < 4)                  # a tight certificate: the surface is of size ~1.6


@pytest.mark.parametrize("name", NAMES)
def test_a_single_mirror_plane_among_the_coordinate_reflections(name):
    """Of the seven reflections X -> (±x, ±y, ±z) only one maps F to itself (not a surface of
    revolution about an axis, no centre of symmetry)."""
    F = example_surface(name).F
    flips = [s for s in np.ndindex(2, 2, 2) if any(s)]
    same = [s for s in flips
            if sympy.expand(F - F.subs({v: -v for v, f in zip(XYZ, s) if f}, simultaneous=True)) == 0]
    assert len(same) == 1 and sum(same[0]) == 1


@pytest.mark.parametrize("name", NAMES)
def test_the_sample_covers_one_closed_surface_inside_the_cube(name, sampled):
    surface, P, _ = sampled[name]
    assert len(P) > 5000
    assert np.abs(P).max() < HALF - 0.5
    assert _components(P) == 1


@pytest.mark.parametrize("name", NAMES)
def test_the_curvature_structure_is_the_papers(name, sampled):
    surface, P, cls = sampled[name]
    (hyperbolic, convex, concave), (outer, inner) = STRUCTURE[name]
    assert [_components(P[cls == c]) for c in (HYPERBOLIC, CONVEX, CONCAVE)] == [hyperbolic, convex, concave]
    # every class is well sampled (no component is a sampling accident)
    for c in (HYPERBOLIC, CONVEX, CONCAVE):
        assert (cls == c).sum() == 0 or (cls == c).sum() > 100
    # elliptic points of opposite signs never meet: a hyperbolic region lies between
    assert not _next_to(P, cls == CONVEX, cls == CONCAVE).any()
    # the parabolic curves: hyperbolic points next to convex ones, next to concave ones
    hyp = cls == HYPERBOLIC
    assert _components(P[_next_to(P, hyp, cls == CONVEX)]) == outer
    assert _components(P[_next_to(P, hyp, cls == CONCAVE)]) == inner
