"""Certified real points (Krawczyk's test) and exact critical points where sampling misses."""

import numpy as np

from aspect_dist.continuation.certify import certify, with_hyperplane
from aspect_dist.continuation.polynomial import PolynomialSystem
from aspect_dist.curves.trace import trace_curve
from aspect_dist.events.equations import event_curve
from aspect_dist.surfaces.implicit import ImplicitSurface


def _compiled(equations, variables="x,y"):
    return PolynomialSystem(equations, variables=variables.split(",")).compile()


def test_regular_real_roots_are_certified_and_wrong_points_rejected():
    circle = _compiled(["x**2 + y**2 - 1", "x - y"])
    r = np.sqrt(0.5)
    proved = certify(circle, [[r, r], [-r, -r], [r + 1e-3, r], [0.5, 0.5], [0.0, 0.0]])
    assert proved.tolist() == [True, True, False, False, False]


def test_a_double_root_and_a_complex_system_are_not_certified():
    assert not certify(_compiled(["x**2", "y - 1"]), [[0.0, 1.0]]).any()
    assert not certify(_compiled(["x**2 + y**2 - 1", "x - 1j*y"]), [[1.0, 0.0]]).any()


def test_points_of_a_section_are_certified_on_their_hyperplane():
    section = with_hyperplane(_compiled(["x**2 + y**2 - 1"]), 0, 0.6)
    assert certify(section, [[0.6, 0.8], [0.6, -0.8], [0.6, 0.7]]).tolist() == [True, True, False]
    tangent = with_hyperplane(_compiled(["x**2 + y**2 - 1"]), 0, 1.0)
    assert not certify(tangent, [[1.0, 0.0]]).any()


def test_every_point_of_a_trace_is_certified():
    graph = trace_curve(["x**2 + y**2 + z**2 - 1", "z - x/3"], ["x", "y", "z"], (-2, 2))
    assert graph.stats["critical"] == "exact" and graph.stats["proved_complete"]
    assert graph.stats["witness_sets"]["x,y,z"]["degree"] == 2 and graph.stats["sections_proved_complete"]
    assert graph.stats["critical_points"] == 2
    assert graph.stats["uncertified_points"] == 0 and graph.stats["certified_points"] >= 6


def test_a_component_narrower_than_the_slices_is_found_only_by_the_exact_mode():
    # z = f(x - 5/2, y) with f = (u^2 + y^2)^2 - u^2 - 2 y^2: two parabolic ovals within
    # 1.5 <= x <= 3.5, |y| <= 0.73, -0.77 <= z <= 0, less than 1/50 of the box [-60, 60]^3 in
    # every coordinate, between the sampled slices x = 0, 5 and the seed sections y, z = ±6.7
    surface = ImplicitSurface("z - ((x - 5/2)**2 + y**2)**2 + (x - 5/2)**2 + 2*y**2", box=(-60, 60), name="narrow")
    curve = event_curve(surface, "parabolic")
    traced = {mode: trace_curve(curve.equations, curve.variables, (curve.lo, curve.hi), groups=curve.groups,
                                faces=curve.faces, critical=mode) for mode in ("sampled", "exact")}
    assert traced["sampled"].arcs == [] and traced["sampled"].stats["critical_points"] == 0
    exact = traced["exact"]
    assert exact.n_components == 2 and exact.stats["critical_points"] == 4
    points = np.concatenate([a.points for a in exact.arcs])
    assert np.ptp(points, axis=0).max() < 120 / 50
    assert exact.stats["uncertified_points"] == 0
