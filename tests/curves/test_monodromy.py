"""Critical points by monodromy: counts known in closed form (Riemann–Hurwitz), the trace test in
the tangent coordinates, and the same real critical points as the critical system's solve."""

import numpy as np
import pytest
import sympy

import aspect_dist as ad
from aspect_dist.curves.monodromy import CriticalMonodromy
from aspect_dist.curves.trace import trace_curve
from aspect_dist.curves.witness import TRACE_TOL, WitnessSet, trace_defect

x, y, z = sympy.symbols("x y z")
# a sphere and a quadric in general position: a smooth space quartic of genus 1, so a generic
# linear form has 2·4 + 2·1 - 2 = 8 critical points on it
QUADRICS = [x**2 + y**2 + z**2 - 4, x**2 + 2 * y**2 - 1 + x * z / 3]
# the sphere cut by z = ±1: two circles (two components, each of genus 0 and degree 2), so
# 2 + 2 critical points; those of x are (±√3, 0, ±1)
CIRCLES = [x**2 + y**2 + z**2 - 4, z**2 - 1]


def _monodromy(equations, ex, seed=0):
    W = WitnessSet(equations, [x, y, z], [0, 1, 2], executor=ex, seed=seed)
    return CriticalMonodromy(equations, [x, y, z], 0, W, executor=ex, seed=seed)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_smooth_quartic_of_genus_one_has_eight_critical_points(seed):
    with ad.executor("serial") as ex:
        M = _monodromy(QUADRICS, ex, seed)
        found = M.at_target()
    assert M.complete and M.defect < TRACE_TOL and len(M.base) == 8
    assert len(found) == 8 and len(M.regular_at_target) == 8
    assert sum(M.lost.values()) == 0
    curve = ad.PolynomialSystem(QUADRICS, variables=[x, y, z]).compile()
    assert np.abs(curve.evaluate(found)[0]).max() < 1e-10


def test_every_component_gets_seeds_and_the_critical_points_are_the_closed_form_ones():
    with ad.executor("serial") as ex:
        M = _monodromy(CIRCLES, ex)
        found = M.at_target()
    assert M.complete and len(M.base) == 4
    expected = np.array([[s * np.sqrt(3), 0, h] for s in (1, -1) for h in (1, -1)])
    got = np.sort_complex(found[:, 0] + 10 * found[:, 2])
    assert np.allclose(got, np.sort_complex(expected[:, 0] + 10 * expected[:, 2]), atol=1e-10)


def test_the_trace_test_in_the_tangent_coordinates_rejects_a_fibre_with_a_point_missing():
    with ad.executor("serial") as ex:
        M = _monodromy(QUADRICS, ex)
        p0 = M.parameters(M.beta0)
        offsets = [0.4 + 0.3j, -0.2 + 0.5j]
        moved = [M.move(M.base, p0, M.parameters(M.beta0 + s), "trace") for s in offsets]
    fibres = [M.base] + moved
    assert trace_defect([F[:, 3:] for F in fibres], offsets) < TRACE_TOL
    assert trace_defect([F[1:, 3:] for F in fibres], offsets) > 1e4 * TRACE_TOL


def test_a_monodromy_trace_has_the_critical_points_of_the_solved_one():
    graphs = {mode: trace_curve([str(e) for e in QUADRICS], ["x", "y", "z"], (-3, 3), critical=mode)
              for mode in ("exact", "monodromy")}
    exact, monodromy = graphs["exact"], graphs["monodromy"]
    for g in graphs.values():
        assert g.stats["complex_critical_points"] == 8 and g.stats["proved_complete"]
    assert monodromy.stats["critical"] == "monodromy" and monodromy.stats["monodromy"]["complete"]

    def critical(g):
        return np.array(sorted(n.point.tolist() for n in g.nodes if n.kind == "critical"))

    assert len(critical(exact)) == 4 and np.allclose(critical(exact), critical(monodromy), atol=1e-9)
    assert len(exact.arcs) == len(monodromy.arcs)
