"""Closed rational surfaces: the charts, the implicit equation, the checks, the command line, and
the aspect graph of the rational torus against the implicit torus's and against a raster made
from the parametrization alone."""

import json

import numpy as np
import pytest
import sympy

from aspect_dist.cli import main
from aspect_dist.errors import InvalidInputError
from aspect_dist.events.tracing import visual_events
from aspect_dist.graph.aspect_graph import aspect_graph
from aspect_dist.surfaces.examples import RATIONAL_SURFACES, example_surface
from aspect_dist.surfaces.implicit import SingularSurfaceError
from aspect_dist.surfaces.rational import RationalSurface

from helpers import distance_to_polylines
from raster import ParametricRaster

FAR = np.radians(2.0)      # views closer than this to a boundary are not compared
RASTERS = (160, 400, 720)  # pixels across the rasters, coarse to fine


def torus_point(theta, phi):
    return np.stack([(2 + np.cos(phi)) * np.cos(theta), (2 + np.cos(phi)) * np.sin(theta), np.sin(phi)], axis=-1)


@pytest.fixture(scope="module")
def rational_torus():
    return example_surface("torus-rational")


def test_the_rational_torus_is_the_torus(rational_torus):
    # the interpolated equation is the torus's, coefficient for coefficient
    assert sympy.expand(rational_torus.solid.F - example_surface("torus").F) == 0
    assert rational_torus.solid.degree == 4 and rational_torus.bounded
    # the four charts cover the whole torus, u = ∞ (θ = π) and v = ∞ (φ = π) included
    rng = np.random.default_rng(7)
    angles = np.concatenate([rng.uniform(-np.pi, np.pi, (400, 2)), [[np.pi, 0.3], [0.2, np.pi], [np.pi, np.pi]]])
    X = torus_point(angles[:, 0], angles[:, 1])
    charts, UV, left = rational_torus.pull_back(X)
    assert left.max() < 1e-9 and set(charts) == {0, 1, 2, 3}
    for c, p, x in zip(charts, UV, X):
        label, patch = rational_torus.charts[c]
        assert np.allclose(patch.point(p[None])[0], x, atol=1e-9)
        assert (np.abs(p) <= patch.hi + 0.05).all()          # at most a grid step beyond its edge
    assert [label for label, _ in rational_torus.charts] == ["(u, v)", "(1/u, v)", "(u, 1/v)", "(1/u, 1/v)"]
    # a point off the surface is not reached
    assert rational_torus.pull_back(np.array([[0.0, 0.0, 0.0]]))[2][0] == pytest.approx(1)   # the inner equator


def test_a_parametrization_that_is_not_closed_is_refused():
    with pytest.raises(InvalidInputError, match=r"not closed .* chart \(1/u, v\), where 1/u = 0 is u = ∞.*domain"):
        RationalSurface("u", "v", "u*v + 1")                      # a plane-like sheet, unbounded
    X, Y, Z = RATIONAL_SURFACES["torus-rational"][0]
    with pytest.raises(InvalidInputError, match=r"not closed .*denominator vanishes at \(1/u, v\) = \(0.707107, "):
        RationalSurface(X, Y, f"{Z} + 0.1/(u**2 - 2)")              # a pole at u = √2
    with pytest.raises(InvalidInputError, match=r"denominator vanishes at \(u, v\)"):
        RationalSurface("1/(u**2 + v**2 - 1)", "v", "u")              # a pole in the first chart


def test_a_singular_parametrization_is_refused():
    # the horn torus R = r = 1: the tube's inner circle shrinks to the origin (φ = π, v = ∞)
    cos_v, sin_v = "(1 - v**2)/(1 + v**2)", "2*v/(1 + v**2)"
    cos_u, sin_u = "(1 - u**2)/(1 + u**2)", "2*u/(1 + u**2)"
    with pytest.raises(SingularSurfaceError, match=r"chart \(u, 1/v\).*singular"):
        RationalSurface(f"(1 + {cos_v})*{cos_u}", f"(1 + {cos_v})*{sin_u}", sin_v)


def _write_spec(tmp_path, spec) -> str:
    path = tmp_path / "surface.json"
    path.write_text(json.dumps(spec))
    return str(path)


def test_parametric_json_on_the_command_line(tmp_path, capsys, rational_torus):
    # the rational torus in parameters named s, t, seen from latitude 40°: the torus's aspect
    coords = [c.replace("u", "s").replace("v", "t") for c in RATIONAL_SURFACES["torus-rational"][0]]
    spec = _write_spec(tmp_path, {"parametric": coords, "parameters": ["s", "t"]})
    phi = np.radians(40)
    view = [str(c) for c in -np.array([np.cos(phi) * np.cos(0.3), np.cos(phi) * np.sin(0.3), np.sin(phi)])]
    assert main(["aspect", spec, "--view", *view]) == 0
    seen = json.loads(capsys.readouterr().out)
    assert main(["aspect", "torus", "--view", *view]) == 0
    assert seen == json.loads(capsys.readouterr().out)
    assert (seen["cusps"], seen["t_junctions"], seen["image"]) == (2, 2, {"components": 1, "holes": 1})

    for bad, message in [({"parametric": coords, "parameters": ["u", "v"]}, "uses s, t, which is not among"),
                         ({"parametric": coords[:2], "parameters": ["s", "t"]}, "three expressions"),
                         ({"parametric": coords, "parameters": ["s", "s"]}, "two distinct names"),
                         ({"parametric": ["u", "v", "u*v"]}, "not closed")]:
        assert main(["aspect", _write_spec(tmp_path, bad), "--view", "0", "0", "1"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err
    # a patch over a domain has events but bounds no solid
    patch = _write_spec(tmp_path, {"parametric": ["u", "v", "u*v"], "domain": [[-1, 1], [-1, 1]]})
    assert main(["graph", patch, "--out", str(tmp_path / "g")]) == 2
    assert "bounds no solid" in capsys.readouterr().err


@pytest.fixture(scope="module")
def rational_graphs(graphs, rational_torus):
    """The rational torus's graphs, opaque and transparent.  Its local events are traced in
    parameter space, chart by chart; its multilocal ones live on its implicit equation, which is
    the torus's own (``test_the_rational_torus_is_the_torus``), so the torus's traced tangent
    crossings are taken rather than traced again."""
    local = visual_events(rational_torus, kinds=["parabolic", "flecnodal"], backend="processes", workers=2)
    assert {e.kind for e in local} == {"beak_to_beak", "swallowtail"}
    multilocal = [e for e in graphs("torus").events if e.kind == "tangent_crossing"]
    return {opaque: aspect_graph(rational_torus, opaque=opaque, events=local + multilocal, backend="processes",
                                 workers=2)
            for opaque in (True, False)}


@pytest.mark.parametrize("opaque", [True, False])
def test_the_rational_torus_has_the_torus_graph(graphs, rational_graphs, opaque):
    """The same 6 regions, areas, aspects and adjacencies, and boundaries within 1e-4 rad.  (The
    implicit torus also labels the equator 'swallowtail': its parabolic circles are a degenerate,
    double, flecnodal component that the implicit flecnodal trace follows and the parametric one
    cannot; the equator is a beak-to-beak boundary in both.)"""
    g, t = rational_graphs[opaque], graphs("torus", opaque)
    assert len(g.regions) == len(t.regions) == 6
    match = {r.id: t.locate(r.sample_view) for r in g.regions}
    assert sorted(match.values()) == list(range(6))
    for r in g.regions:
        s = t.regions[match[r.id]]
        assert r.area == pytest.approx(s.area, abs=1e-4)
        assert r.aspect_dict() == s.aspect_dict()
    pairs = lambda graph, m: {tuple(sorted((m(i), m(j)))) for i, j, _ in graph.edges}
    assert pairs(g, match.get) == pairs(t, int)
    for i, j, kind in g.edges:
        assert kind in {k for a, b, k in t.edges if {a, b} == {match[i], match[j]}}
    mine, theirs = [b for b, _ in g.boundaries], [b for b, _ in t.boundaries]
    assert distance_to_polylines(np.concatenate(mine), theirs).max() < 1e-4
    assert distance_to_polylines(np.concatenate(theirs), mine).max() < 1e-4


def test_view_sampling_of_the_rational_torus(rational_torus, rational_graphs):
    _sample_views(rational_torus, rational_graphs[True])


def _sample_views(surface, g):
    """96 random views: each in a region; away from the boundaries the region's image
    components and holes are those of a raster of the triangulated parametrization (no implicit
    equation, no ray), and an eighth of those views have their region's aspect (computed on the
    implicit equation, as test_graph's sampling does)."""
    from aspect_dist.graph.contour import aspects_at

    rng = np.random.default_rng(2027)
    views = rng.normal(size=(96, 3))
    views /= np.linalg.norm(views, axis=1, keepdims=True)
    regions = np.array([g.locate(V) for V in views])
    assert ((regions >= 0) & (regions < len(g.regions))).all()
    curve = np.concatenate([b for b, _ in g.boundaries])
    distance = np.arccos(np.clip(views @ curve.T, -1, 1)).min(axis=1)
    far = distance > FAR
    assert far.sum() >= 56
    rasters = {}
    for V, r in zip(views[far], regions[far]):
        image = g.regions[r].aspect_dict()["image"]
        expected = (image["components"], image["holes"])
        # a raster resolves a thin part of the image (a hole closing near an event) only when
        # fine enough: a disagreement is looked at again on finer rasters, and the finest must agree
        for pixels in RASTERS:
            if pixels not in rasters:
                rasters[pixels] = ParametricRaster(surface, pixels)
            seen = rasters[pixels].topology(V)
            if seen == expected:
                break
        assert seen == expected, f"view {V.tolist()}: {seen} on a {pixels}-pixel raster"
    some = np.flatnonzero(far)[::8]
    for V, r, a in zip(views[some], regions[some], aspects_at(surface, views[some], backend="processes", workers=2)):
        assert a.key == g.regions[r].aspect_dict()["key"], f"view {V.tolist()}"


def test_the_cyclide_against_its_closed_forms():
    """Its implicit equation, and its parabolic curves traced in parameter space.  (Its aspect
    graph, 12 regions, is judged against the raster at every region and 200 random views by
    benchmarks/check_views.py.)"""
    cyclide = example_surface("cyclide")
    x, y, z = sympy.symbols("x y z")
    closed = (x**2 + y**2 + z**2)**2 - 4 * (sympy.Rational(5, 2) * x - 3)**2 - 16 * y**2
    assert sympy.expand(cyclide.solid.F - closed) == 0
    # every traced point of its parabolic curves is on the circles v = ±1: in the planes
    # z = ±(3x/4 - 5/2) that touch it along them, on the ellipse (x - 6/5)^2/(8/5)^2 + y^2/4 = 1
    parabolic = visual_events(cyclide, kinds=["parabolic"], backend="processes", workers=2)
    assert parabolic and {e.kind for e in parabolic} <= {"lip", "beak_to_beak"}
    X = np.concatenate([e.surface_curve for e in parabolic])
    assert np.abs(np.abs(X[:, 2]) - np.abs(0.75 * X[:, 0] - 2.5)).max() < 1e-8
    assert np.abs(((X[:, 0] - 1.2) / 1.6) ** 2 + (X[:, 1] / 2) ** 2 - 1).max() < 1e-8
    assert (np.sign(X[:, 2]) > 0).any() and (np.sign(X[:, 2]) < 0).any()
