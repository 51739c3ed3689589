"""The public names of ``import aspect_dist as ad``: every name of ``ad.__all__`` resolves, and each
entry point the README documents answers once, through ``ad``, on a small case."""

import subprocess
import sys

import numpy as np
import pytest

import aspect_dist as ad

from helpers import DATA

# the names ``ad`` offered before the package was laid out by stage; none may go
NAMES = {
    "AspectDistError", "InvalidInputError", "SolveError", "SystemFormatError", "Executor", "InProcessExecutor",
    "executor", "PolynomialSystem", "CompiledSystem", "parse_phc", "read_phc", "write_phc", "TotalDegreeStart",
    "MultiHomogeneousStart", "Homotopy", "straight_line", "parameter_homotopy", "TrackerOptions", "PRESETS",
    "EndgameOptions", "PathResult", "ReturnCode", "Solution", "SolveResult", "solve", "mixed_volume",
    "example_names", "example_system", "trace_curve", "CurveGraph", "CurveNode", "CurveArc", "ImplicitSurface",
    "ParametricSurface", "RationalSurface", "SingularSurfaceError", "UnboundedSurfaceError", "VisualEvent",
    "visual_events", "example_surface", "surface_names", "Aspect", "aspect_at", "aspects_at", "AspectGraph",
    "Region", "aspect_graph", "Renderer", "write_viewer",
}


def test_every_public_name_resolves():
    assert set(ad.__all__) >= NAMES
    missing = [n for n in ad.__all__ if getattr(ad, n, None) is None]
    assert missing == []


def test_import_aspect_dist_loads_only_the_solver():
    """The geometry (surfaces, events, graphs, pictures) is loaded on first use only."""
    code = "import sys, aspect_dist; print(sorted({m.split('.')[1] for m in sys.modules if m.startswith('aspect_dist.')}))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "['continuation', 'errors']"


def test_the_solver_entry_points():
    r = ad.solve(["x^2 + y^2 - 4", "x*y - 1"], seed=0)
    assert r.summary() == {"paths": 4, "nonsingular": 4, "singular": 0, "at_infinity": 0, "failed": 0, "real": 4}
    assert r.solutions().shape == (4, 2) and r.real_solutions().shape == (4, 2)
    assert isinstance(r.distinct[0], ad.Solution) and isinstance(r.path_results[0], ad.PathResult)
    assert ad.solve(["(x - 1)^2", "y - 2"]).distinct[0].multiplicity == 2
    assert ad.read_phc(DATA / "katsura5.phc").n_equations == 6
    assert "cyclic7" in ad.example_names()
    assert ad.mixed_volume(ad.example_system("cyclic5")) == 70
    F = ad.PolynomialSystem(["x^2 + a*y - 1", "y^3 - b*x"], parameters=["a", "b"])
    p0, p1 = [0.3 + 0.2j, -0.7 + 0.1j], [1.1, 0.4]
    start = ad.solve(F, parameters=p0)
    moved = ad.solve(F, start_solutions=start.solutions(), start_parameters=p0, target_parameters=p1)
    assert moved.summary()["nonsingular"] == start.summary()["nonsingular"] == 6
    with ad.executor("serial") as ex:
        assert ad.solve(["x^2 - 1"], executor=ex).summary()["real"] == 2


def test_the_curve_tracer_entry_point():
    g = ad.trace_curve(["(x^2+y^2)^2 - x^2 + y^2"], ["x", "y"], (-2, 2))
    assert isinstance(g, ad.CurveGraph) and sorted(g.degrees()) == [2, 2, 4]


def test_the_geometry_entry_points(tmp_path):
    assert "torus" in ad.surface_names()
    ellipsoid = ad.example_surface("ellipsoid")
    assert isinstance(ellipsoid, ad.ImplicitSurface)
    assert ad.visual_events(ellipsoid) == []                   # convex: no visual event
    g = ad.aspect_graph(ellipsoid)
    assert isinstance(g, ad.AspectGraph) and len(g.regions) == 1 and g.locate([0, 0.3, -1]) == 0
    aspect = ad.aspect_at(ellipsoid, [0, 0.3, -1])
    assert isinstance(aspect, ad.Aspect) and aspect.key == g.regions[0].aspect.key
    assert [a.key for a in ad.aspects_at(ellipsoid, np.array([[0, 0, 1.0], [1.0, 0, 0]]))] == [aspect.key] * 2
    picture = ad.Renderer(ellipsoid).picture([0, 0.3, -1], 32)
    assert picture.rgb.shape == (32, 32, 3) and picture.mask.any()
    page = ad.write_viewer(g, ellipsoid, tmp_path / "aspect_graph.html")
    assert page.read_text().startswith("<!DOCTYPE html>")


def test_the_parametric_entry_points():
    torus = ad.RationalSurface("(2 + (1 - v^2)/(1 + v^2))*(1 - u^2)/(1 + u^2)",
                               "(2 + (1 - v^2)/(1 + v^2))*2*u/(1 + u^2)", "2*v/(1 + v^2)")
    assert torus.solid.F.equals(ad.example_surface("torus").F)
    assert [name for name, _ in torus.charts] == ["(u, v)", "(1/u, v)", "(u, 1/v)", "(1/u, 1/v)"]
    patch = ad.ParametricSurface("u", "v", "u^2 + v^2", ((-1, 1), (-1, 1)))
    assert np.allclose(patch.point([[0.5, -0.5]]), [[0.5, -0.5, 0.5]])


def test_the_surface_errors_are_the_projects():
    with pytest.raises(ad.UnboundedSurfaceError):
        ad.ImplicitSurface("x^2 + y^2 - z")
    with pytest.raises(ad.SingularSurfaceError):
        ad.ImplicitSurface("x^2 + y^2 - z^2")
    assert issubclass(ad.UnboundedSurfaceError, ad.AspectDistError)
