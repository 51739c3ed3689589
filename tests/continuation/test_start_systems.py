import numpy as np

from aspect_dist import MultiHomogeneousStart, PolynomialSystem, TotalDegreeStart, straight_line
from aspect_dist.continuation.start.bezout import bezout_number
from aspect_dist.continuation.tracker import LineSegment, track

from helpers import random_bilinear_system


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


def test_bezout_number_counts_the_start_solutions():
    rng = np.random.default_rng(3)
    for _ in range(5):
        sizes = [2, 1, 2]
        groups = [[0, 1], [2], [3, 4]]
        D = rng.integers(0, 3, size=(5, 3))
        D[np.arange(5), rng.integers(0, 3, size=5)] += 1
        start = MultiHomogeneousStart(groups, D, rng)
        assert bezout_number(D, sizes) == start.n_paths


def test_product_form_start_matches_the_expanded_start():
    """The homotopy evaluates a linear-product start as products of its forms: the same values,
    Jacobians and t-derivatives as the start expanded into monomials, in numpy and compiled."""
    s = PolynomialSystem(random_bilinear_system(1))
    groups = [[0, 3], [1, 2]]
    target = s.compile().homogenize(groups)
    start = MultiHomogeneousStart(groups, s.multidegrees(groups), np.random.default_rng(0))

    class Expanded:                          # the same start, seen without its product form
        n, groups, compiled = start.n, start.groups, start.compiled

    gamma = np.exp(0.7j)
    product = straight_line(target, start, gamma, np.random.default_rng(1))
    expanded = straight_line(target, Expanded(), gamma, np.random.default_rng(1))
    rng = np.random.default_rng(2)
    X = rng.normal(size=(7, 6)) + 1j * rng.normal(size=(7, 6))
    t = rng.random(7) + 0.1j * rng.normal(size=7)
    for a, b in zip(product.evaluate(X, t), expanded.evaluate(X, t)):
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12)
    X0 = product.patches.project(start.solutions(np.arange(start.n_paths)))
    segment = LineSegment(np.zeros(len(X0)), np.full(len(X0), 0.9))
    assert np.allclose(track(product, X0, segment).X, track(expanded, X0, segment).X, atol=1e-9)


def _coefficient(D, sizes):
    """The Bézout number as sympy reads it off the expanded product ``∏_i Σ_g D[i, g] z_g``."""
    import sympy
    z = sympy.symbols(f"z0:{len(sizes)}")
    product = sympy.Poly(sympy.prod(sum(int(d) * zg for d, zg in zip(row, z)) for row in D), *z)
    return int(product.coeff_monomial(sympy.prod(zg ** int(k) for zg, k in zip(z, sizes))))


def test_the_compiled_bezout_number_is_the_coefficient_of_the_product():
    rng = np.random.default_rng(5)
    for _ in range(20):
        sizes = rng.integers(1, 4, size=rng.integers(1, 5))
        D = rng.integers(0, 4, size=(sizes.sum(), len(sizes)))
        assert bezout_number(D, sizes) == _coefficient(D, sizes)
    # degrees whose product passes 2^62: counted in Python integers, still exact
    D = rng.integers(20, 60, size=(12, 3))
    assert bezout_number(D, [4, 4, 4]) == _coefficient(D, [4, 4, 4]) > 2 ** 62
    assert bezout_number(np.ones((3, 2), np.int64), [1, 1]) == 0          # not square: no count


def test_the_partition_search_keeps_its_counts():
    """The best partition's Bézout number of every reference system and of the generic
    surfaces' critical systems, as the search found them before it was compiled."""
    import aspect_dist as ad
    from aspect_dist.continuation.start.root_counts import best_partition
    from aspect_dist.events import generic

    known = {"cyclic5": 120, "cyclic6": 720, "cyclic7": 5040, "eco6": 48, "katsura5": 32, "katsura6": 64,
             "katsura7": 128, "katsura8": 256, "katsura11": 2048, "noon3": 27}
    for name, count in known.items():
        assert best_partition(ad.example_system(name).compile())[0] == count, name
    assert best_partition(ad.example_system("eco6").compile())[1] == [[0, 1, 3, 4, 5], [2]]
    for degree, name, count in ((3, "parabolic", 126), (4, "parabolic", 480), (4, "flecnodal", 3328),
                                (4, "tangent_crossing", 74592)):
        curve = generic._curve(name, generic.generic_surface(degree))
        system = generic.critical_system(curve.equations, curve.variables, 0, generic._patch(len(curve.equations), 0))
        assert best_partition(system.compile())[0] == count, (degree, name)
