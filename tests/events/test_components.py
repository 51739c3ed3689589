"""A surface whose polynomial factors: each event's contact points on its components, every
system of the components' degrees, and the three balls' events against their closed forms."""

import numpy as np
import pytest

from aspect_dist.events.equations import event_curves
from aspect_dist.events.tracing import visual_events
from aspect_dist.graph.contour.aspect import _aspect, image_basis
from aspect_dist.surfaces.examples import example_surface
from aspect_dist.surfaces.implicit import XYZ

# the three balls, in the order of their factors: centre and radius
BALLS = [(np.array([0, 16 / 25, -12 / 25]), 4 / 5), (np.array([2, -9 / 25, -12 / 25]), 3 / 5),
         (np.array([-11 / 5, 0, 1]), 1.0)]


def _values(curve, point):
    subs = dict(zip(curve.variables, point))
    return np.array([complex(e.subs(subs)) for e in curve.equations])


@pytest.fixture(scope="module")
def balls():
    return example_surface("three-balls")


def test_the_three_balls_split_into_their_spheres_and_each_event_into_ways_across_them(balls):
    assert len(balls.components) == 3 and balls.degree == 6
    for (c, r), G in zip(BALLS, balls.components):      # each factor is its sphere
        for point in (c + [r, 0, 0], c + [0, 0, -r]):
            assert abs(float(G.subs(dict(zip(XYZ, point))))) < 1e-9
    labels = {name: [c.label for c in event_curves(balls, name)] for name in
              ("parabolic", "flecnodal", "tangent_crossing", "cusp_crossing", "triple_point")}
    # a line meets a sphere twice: no flecnodal point or cusp on one, no bitangent, two
    # tangencies on three of them at most
    assert labels == {"parabolic": ["component 1", "component 2", "component 3"], "flecnodal": [],
                      "tangent_crossing": ["components 1, 2", "components 1, 3", "components 2, 3"],
                      "cusp_crossing": [], "triple_point": ["components 1, 2, 3"]}
    # the box holds the components' boxes, not the product's looser one
    assert balls.box[1][0] < 8


def test_the_systems_across_components_vanish_on_lines_tangent_to_two_and_three_balls(balls):
    # the x axis touches every ball at the foot of its centre: X_1 on the first, μ, ν to the others
    (triple,) = event_curves(balls, "triple_point")
    mu, nu = 2.0, -11 / 5
    assert np.abs(_values(triple, [0, 0, 0, 1, 0, 0, mu, nu, 1 / mu, 1 / nu])).max() < 1e-12
    assert np.abs(_values(triple, [0, 0, 0, 1, 0, 0, mu + 0.1, nu, 1 / mu, 1 / nu])).max() > 1e-3
    # a line tangent to the first two with one normal n there: (c_2 - c_1) · n = r_1 - r_2
    (c1, r1), (c2, r2) = BALLS[:2]
    D = np.linalg.norm(c2 - c1)
    u = (c2 - c1) / D
    w = np.cross(u, [0, 0, 1.0])
    w /= np.linalg.norm(w)
    a = (r1 - r2) / D
    n = a * u + np.sqrt(1 - a * a) * w
    X1, X2 = c1 + r1 * n, c2 + r2 * n
    V = (X2 - X1) / np.linalg.norm(X2 - X1)
    crossing = event_curves(balls, "tangent_crossing")[0]
    assert crossing.label == "components 1, 2"
    assert np.abs(_values(crossing, [*X1, *V, np.linalg.norm(X2 - X1)])).max() < 1e-12
    # the same line from the contact on the second ball is not a point of this system
    assert np.abs(_values(crossing, [*X2, *V, -np.linalg.norm(X2 - X1)])).max() > 1e-3


def test_every_traced_point_of_the_three_balls_events_has_its_closed_form(balls):
    events = visual_events(balls, kinds=["tangent_crossing", "triple_point"])
    kinds = [e.kind for e in events]
    assert kinds.count("tangent_crossing") == 24 and kinds.count("triple_point") == 8
    views = []
    for e in events:
        V = e.view_curve
        on = []
        for X in e.contact_curves:
            d = [np.abs(np.linalg.norm(X - c, axis=1) - r).max() for c, r in BALLS]
            k = int(np.argmin(d))
            assert d[k] < 1e-10                                   # on a sphere
            assert np.abs(np.linalg.norm(np.cross(BALLS[k][0] - X, V), axis=1) - BALLS[k][1]).max() < 1e-10
            on.append(k)
        assert len(set(on)) == len(on)                            # one contact on each ball
        if e.kind == "tangent_crossing":                          # parallel normals
            N = [X - BALLS[k][0] for X, k in zip(e.contact_curves, on)]
            assert np.abs(np.linalg.det(np.stack([N[0], N[1], V], axis=1))).max() < 1e-10
        else:
            views.append(V)
    V = np.concatenate(views)
    # the x axis touches all three: (±1, 0, 0) lie on the triple-point curve
    for axis in ([1, 0, 0], [-1, 0, 0]):
        assert np.arccos(np.clip(V @ axis, -1, 1)).min() < np.radians(0.5)


def test_the_view_along_the_x_axis_is_on_a_triple_point_where_a_hole_opens(balls):
    """The view is degenerate by a triple point, and views 2e-4 rad around it (as
    ``aspect_at``'s ring, four of its twelve) see the two sides: 4 T-junctions and no hole, 6
    and the triangular hole between the three discs."""
    V = np.array([1.0, 0, 0])
    _, events = _aspect(balls, V, True, 0)
    assert events == ["triple_point"]
    sides = set()
    for e in image_basis(V):
        for sign in (1, -1):
            side, on = _aspect(balls, np.cos(2e-4) * V + sign * np.sin(2e-4) * e, True, 0)
            assert not on
            sides.add((side.t_junctions, side.holes))
    assert sides == {(4, 0), (6, 1)}
