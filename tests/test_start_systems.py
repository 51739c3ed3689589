import numpy as np

from aspect_dist import MultiHomogeneousStart, PolynomialSystem, TotalDegreeStart
from conftest import random_bilinear_system


def test_total_degree_start_solutions_are_distinct_roots():
    start = TotalDegreeStart([2, 3, 1])
    assert start.n_paths == 6
    X = start.solutions(np.arange(6))
    G, _ = start.compiled().evaluate(X)
    assert np.abs(G).max() < 1e-14
    assert len({tuple(np.round(x, 8)) for x in X}) == 6


def test_multihomogeneous_start_realizes_the_two_group_bezout_number():
    # bidegree (1, 1) equations in groups {x1, x2}, {y1, y2}: 2-homogeneous Bezout = C(4, 2) = 6
    s = PolynomialSystem(random_bilinear_system(0))
    assert s.variable_names == ["x1", "y1", "y2", "x2"]
    groups = [[0, 3], [1, 2]]
    start = MultiHomogeneousStart(groups, s.multidegrees(groups), np.random.default_rng(0))
    assert start.n_paths == 6
    X = start.solutions(np.arange(start.n_paths))
    G, _ = start.compiled().evaluate(X)
    assert np.abs(G).max() < 1e-12
    assert len({tuple(np.round(x, 8)) for x in X}) == 6
