"""Aspects from single views (step 4): contour generator, cusps, junctions, visibility, image."""

import numpy as np
import pytest

from aspect_dist import InvalidInputError
from aspect_dist.graph.contour import aspect_at, aspects_at
from aspect_dist.surfaces.examples import example_surface

from raster import raster_counts, raster_topology


def view_at(latitude_deg: float, longitude: float = 0.3) -> np.ndarray:
    """The direction looking down on the origin from the given latitude (rays along the view)."""
    phi = np.radians(latitude_deg)
    return -np.array([np.cos(phi) * np.cos(longitude), np.cos(phi) * np.sin(longitude), np.sin(phi)])


@pytest.fixture(scope="module")
def torus():
    return example_surface("torus")


def test_ellipsoid_one_contour(tmp_path):
    surface = example_surface("ellipsoid")
    for opaque in (True, False):
        a = aspect_at(surface, [0.3, -0.4, 0.8], opaque=opaque).to_dict()
        assert (a["cusps"], a["t_junctions"], a["image"]) == (0, 0, {"components": 1, "holes": 0})


# Rieger (1992) lists the transparent torus's aspects: a ring seen from high up (two nested
# closed contours), then — below the flecnodal latitude 45° — the inner contour with two
# swallowtails (4 cusps, 2 crossings), then — below the tangent crossings at 30°, where the
# hole closes — 4 cusps without crossing.  Opaque, half of each swallowtail is hidden: 2 cusps,
# and the 2 crossings become T-junctions while the hole is open.
@pytest.mark.parametrize("latitude, transparent, opaque, holes", [
    (80, (0, 0), (0, 0), 1), (40, (4, 2), (2, 2), 1), (15, (4, 0), (2, 0), 0)])
def test_torus_aspects(torus, latitude, transparent, opaque, holes):
    V = view_at(latitude)
    seen = aspect_at(torus, V, opaque=False)
    hidden = aspect_at(torus, V, opaque=True)
    assert (seen.cusps, seen.t_junctions) == transparent
    assert (hidden.cusps, hidden.t_junctions) == opaque
    assert (seen.components, seen.holes) == (hidden.components, hidden.holes) == (1, holes)
    assert raster_topology(torus, V) == (1, holes)
    assert raster_counts(torus, V, focus=np.vstack([hidden.cusp_points, hidden.junction_points])) == \
        (*opaque, 1, holes)
    assert hidden.visibility["checked"] == hidden.visibility["arcs"] and hidden.visibility["disagreements"] == 0
    # the key sees the difference between the aspects, and only that
    assert aspect_at(torus, view_at(latitude, 2.1), opaque=True).key == hidden.key


def test_a_view_across_a_coordinate_axis(torus):
    """Seen along a view orthogonal to x, the aspect is the one seen at any other longitude, not
    one with a cusp counted twice or a crossing at it (when the contour was swept along x, each
    cusp, where the contour's tangent is V, was an extremum of x, so a node of the trace)."""
    for latitude in (40, -40, 15):
        across = aspect_at(torus, view_at(latitude, -np.pi / 2), opaque=True)
        assert across.key == aspect_at(torus, view_at(latitude, 0.3), opaque=True).key
        assert abs(across.view[0]) < 1e-15


def test_torus_keys_differ_between_bands(torus):
    keys = {aspect_at(torus, view_at(lat), opaque=True).key for lat in (80, 40, 15)}
    assert len(keys) == 3


def test_drawn_arcs_lie_on_the_contour(torus):
    """Every traced point of a drawn arc (its ends are cut points, interpolated) projects to an
    image point whose line of sight touches the surface: ``f(t) = F(X + tV)`` has a double root."""
    from aspect_dist.surfaces.rays import RayCaster

    V = view_at(40)
    a = aspect_at(torus, V, opaque=False)
    I = np.concatenate([arc[1:-1] for arc in a.arcs])
    X = I @ a.basis
    C = RayCaster(torus).coefficients(X, np.broadcast_to(V, X.shape))
    worst = 0.0
    for c in C:
        p = np.polynomial.Polynomial(c)
        roots = p.deriv().roots()
        real = roots[np.abs(roots.imag) < 1e-6].real
        worst = max(worst, min(abs(p(t)) for t in real) / np.abs(c).max())
    assert len(I) > 100 and worst < 1e-9


# Two views of the dimpled ball where a lone ray cast at an arc's middle misjudged the arc (a
# two-point arc's middle, off the contour, inside the solid), and their mirror images in y = 0.
# The second one's region is 2e-4 sr, and a cusp there lies 1e-4 from a T-junction, on an arc
# that runs along the outline closer than the raster's pixels can tell apart.
@pytest.mark.parametrize("view, expected, raster", [((0.568, -0.822, -0.032), (1, 1), True),
                                                    ((0.574, -0.816, -0.075), (3, 1), False)])
def test_visibility_is_propagated_along_the_contour(view, expected, raster):
    surface = example_surface("dimpled")
    for seed in (0, 1):
        a = aspect_at(surface, view, seed=seed)
        assert (a.cusps, a.t_junctions) == expected, f"seed {seed}"
        assert a.visibility["disagreements"] == a.visibility["conflicts"] == 0
        assert a.visibility["checked"] == a.visibility["arcs"]
        assert aspect_at(surface, [view[0], -view[1], view[2]], seed=seed).key == a.key
    if raster:
        assert raster_counts(surface, view, focus=np.vstack([a.cusp_points, a.junction_points])) == (*expected, 1, 0)


def test_the_raster_at_a_shallow_crossing():
    """3.5° off the peanut's axis its two lobes' outlines, nearly equal circles, cross at a
    shallow angle: the lobe behind shows as a crescent, and its two arcs run within a cell of
    each other towards each T-junction, touching at corners on the raster."""
    surface = example_surface("peanut")
    view = (-0.033414, 0.058117, -0.99775)
    a = aspect_at(surface, view)
    assert (a.cusps, a.t_junctions, a.components, a.holes) == (0, 2, 1, 0)
    assert raster_counts(surface, view, focus=np.vstack([a.cusp_points, a.junction_points])) == (0, 2, 1, 0)


def test_the_raster_at_a_cusp_beside_the_silhouette():
    """Seen from the squash's region 12 a contour arc comes out from behind the silhouette at
    a T-junction and ends at a cusp 2.4e-4 further on, within a cell of the silhouette all the
    way at 200 pixels and its first refinement: a thin cycle, refined around until it parts."""
    surface = example_surface("squash")
    view = (-0.4191209518083202, -0.3743663332315513, 0.8271562586948438)
    a = aspect_at(surface, view)
    assert (a.cusps, a.t_junctions, a.components, a.holes) == (1, 1, 1, 0)
    assert raster_counts(surface, view, focus=np.vstack([a.cusp_points, a.junction_points])) == (1, 1, 1, 0)


def test_a_missed_crossing_is_caught_by_the_casts(torus, monkeypatch):
    """Without one of the crossings at which the contour passes behind itself, the layers
    propagated along it disagree with its ray casts."""
    from aspect_dist.graph.contour import crossings

    found = crossings.crossings
    monkeypatch.setattr(crossings, "crossings", lambda *args: found(*args)[1:])
    a = aspect_at(torus, view_at(40), check_events=False)
    assert a.visibility["disagreements"] or a.visibility["conflicts"]


def test_many_views_on_backends(torus):
    views = [view_at(lat, lon) for lat, lon in ((80, 0.1), (40, 1.0), (15, 2.0), (-40, -1.0))]
    serial = aspects_at(torus, views, opaque=True)
    parallel = aspects_at(torus, views, opaque=True, backend="processes", workers=2)
    assert [a.key for a in serial] == [a.key for a in parallel]
    assert [a.key for a in serial] == [aspect_at(torus, V).key for V in views]


@pytest.mark.parametrize("view, message", [([0, 0, 0], "length 0"), ([np.nan, 0, 1], "finite"),
                                           ([1, 2], "three numbers"), ("up", "three numbers")])
def test_bad_views(torus, view, message):
    with pytest.raises(InvalidInputError, match=f"view: .*{message}"):
        aspect_at(torus, view)


def test_a_slice_through_two_critical_points_at_once():
    # seen from 20° off its axis, the peanut's contour generator swept along x has two critical
    # points at x = ±0.72 on one slice each (mirror images in z): the slices' double roots there
    # were lost, and the march that reached them found no slice point; the certified critical
    # points now stand in for them
    surface = example_surface("peanut")
    V = np.array([0.00439487, -0.33479027, -0.94228242])
    a = aspect_at(surface, V)
    assert (a.components, a.holes) == raster_topology(surface, V)


def _tilted(V, towards, degrees: float) -> np.ndarray:
    """``V`` turned by ``degrees`` towards the unit vector ``towards`` (orthogonal to it)."""
    t = np.radians(degrees)
    return np.cos(t) * np.asarray(V, dtype=float) + np.sin(t) * np.asarray(towards, dtype=float)


def test_views_on_and_beside_the_dimpled_balls_boundary():
    """The dimpled ball seen along the normal (0, 1, 0) of its mirror plane: the two halves of
    its contour coincide in the image, and tangent crossing, beak-to-beak and swallowtail curves
    pass through the view.  It is reported as on an event, with the aspects around it; 0.13°
    away the aspects are those of the graph's regions there (one cusp and one T-junction towards
    +x, none towards +z, two cusps towards -z), and the image is the raster's."""
    surface = example_surface("dimpled")
    on = aspect_at(surface, [0, 1, 0])
    assert on.on_event is not None and "tangent_crossing" in on.on_event["events"]
    beside = {}
    for towards, expected in (([1, 0, 0], (1, 1)), ([0, 0, 1], (0, 0)), ([0, 0, -1], (2, 0))):
        V = _tilted([0, 1, 0], towards, 0.13)
        a = aspect_at(surface, V)
        assert a.on_event is None
        assert (a.cusps, a.t_junctions) == expected, f"towards {towards}"
        assert (a.components, a.holes) == raster_topology(surface, V) == (1, 0)
        beside[tuple(towards)] = a.key
    sides = {s["key"] for s in on.on_event["sides"]}
    assert {beside[(0, 0, 1)], beside[(0, 0, -1)]} <= sides
    assert on.to_dict()["on_event"]["sides"]


def counts_of(aspect: dict) -> tuple[int, int, int]:
    return aspect["cusps"], aspect["t_junctions"], aspect["image"]["holes"]


# The opaque torus's event latitudes have closed forms (see test_graph): the hole closes at the
# tangent crossings of 30°, the swallowtails are at 45°.
@pytest.mark.parametrize("latitude, kind, below, above", [
    (30, "tangent_crossing", (2, 0, 0), (2, 2, 1)), (45, "swallowtail", (2, 2, 1), (0, 0, 1))])
def test_torus_views_on_and_near_its_events(torus, latitude, kind, below, above):
    """On the event latitude the view is reported on that event, with the two bands' aspects
    beside it; 0.01° and 0.1° off it, on either side, the aspect is its band's."""
    on = aspect_at(torus, view_at(latitude))
    assert on.on_event["events"] == [kind]
    assert sorted(counts_of(s) for s in on.on_event["sides"]) == sorted([below, above])
    for offset in (-0.1, -0.01, 0.01, 0.1):
        a = aspect_at(torus, view_at(latitude + offset))
        assert a.on_event is None and counts_of(a.to_dict()) == (above if offset > 0 else below), f"{offset}°"


def test_the_contour_frame_change_is_the_substitution():
    """The sweep frame's ``F(M X)`` (Kronecker substitution in numpy) is sympy's exact
    substitution expanded, to rounding, and ``∇F · V`` and ``V^T H V`` built in the ring are
    the expressions' sums."""
    import sympy

    from aspect_dist.graph.contour.generator import ContourGeometry, _linear_change
    from aspect_dist.surfaces.implicit import XYZ

    surface = example_surface("bean")
    M = np.linalg.qr(np.random.default_rng(7).normal(size=(3, 3)))[0]
    exact = sympy.Poly(sympy.expand(surface.F.subs({v: sum(sympy.Rational(float(M[i, j])) * XYZ[j] for j in range(3))
                                                    for i, v in enumerate(XYZ)}, simultaneous=True)), *XYZ)
    moved = _linear_change(surface.poly, M)
    scale = max(abs(float(c)) for c in exact.coeffs())
    for monom in set(exact.monoms()) | set(moved.monoms()):
        assert abs(float(exact.coeff_monomial(monom)) - float(moved.coeff_monomial(monom))) < 1e-14 * scale
    V = np.array([0.3, -0.5, 0.81]) / np.linalg.norm([0.3, -0.5, 0.81])
    geometry = ContourGeometry(surface, V)
    G = sum(float(V[i]) * surface.gradient[i] for i in range(3))
    P = np.random.default_rng(8).normal(size=(5, 3))
    values = geometry.contour.evaluate(P.astype(complex))[0]
    assert np.allclose(values[:, 1], sympy.lambdify(XYZ, G)(*P.T), rtol=1e-12, atol=1e-12)
    II = sum(float(V[i] * V[j]) * surface.hessian[i][j] for i in range(3) for j in range(3))
    assert np.allclose(geometry.asymptotic(P), sympy.lambdify(XYZ, II)(*P.T), rtol=1e-12, atol=1e-12)
