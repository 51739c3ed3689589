"""Witness sets: degrees known in closed form, the trace test, and sections moved from them."""

import numpy as np
import sympy

import aspect_dist as ad
from aspect_dist.curves.witness import TRACE_STEPS, TRACE_TOL, WitnessSet, trace_defect

x, y, z, v = sympy.symbols("x y z v")


def _witness(equations, variables, group, groups=None):
    with ad.executor("serial") as ex:
        return WitnessSet(equations, variables, group, executor=ex, seed=0, groups=groups)


def test_the_witness_set_of_two_quadrics_has_degree_four_and_passes_the_trace_test():
    W = _witness([x**2 + y**2 + z**2 - 4, x * y - 1], [x, y, z], [0, 1, 2])
    assert W.degree == 4 and W.complete and W.defect < TRACE_TOL
    curve = ad.PolynomialSystem([x**2 + y**2 + z**2 - 4, x * y - 1], variables=[x, y, z]).compile()
    assert np.abs(curve.evaluate(W.points)[0]).max() < 1e-10


def test_the_trace_test_rejects_a_set_with_a_point_missing():
    with ad.executor("serial") as ex:
        W = WitnessSet([x**2 + y**2 + z**2 - 4, x * y - 1], [x, y, z], [0, 1, 2], executor=ex, seed=0)
        partial = W.points[1:]
        size = 1 + np.abs(partial).max()
        steps = [s * size for s in TRACE_STEPS]
        moved, _ = W.moved(partial, W.hyperplane, [W.hyperplane + np.r_[0, 0, 0, s] for s in steps])
    assert trace_defect([partial] + moved, steps) > 100 * TRACE_TOL


def test_each_group_has_its_own_degree():
    # x^2 + y^2 = 1 and v x = 1: a line of (x, y) meets the circle twice, and v = c gives
    # x = 1/c and two values of y
    equations, variables = [x**2 + y**2 - 1, v * x - 1], [x, y, v]
    groups = [["x", "y"], ["v"]]
    assert _witness(equations, variables, [0, 1], groups).degree == 2
    assert _witness(equations, variables, [2], groups).degree == 2

