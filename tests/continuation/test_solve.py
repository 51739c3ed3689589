import json

import numpy as np
import pytest

import aspect_dist as ad
from aspect_dist import InvalidInputError, ReturnCode, SystemFormatError

from helpers import phc_solutions, random_bilinear_system, random_dense_system

SEEDS = list(range(6))


def _same_points(A, B, tol):
    d = np.abs(A[:, None, :] - B[None, :, :]).max(axis=2)
    return len(A) == len(B) and d.min(axis=1).max() < tol and d.min(axis=0).max() < tol


def test_square_roots():
    for a in (2.0, -3.0, 1j):
        r = ad.solve([f"x^2 - ({a})"])
        root = np.sqrt(complex(a))
        assert _same_points(r.solutions(), np.array([[root], [-root]]), 1e-12)
        assert r.n_nonsingular == 2 and r.n_at_infinity == 0 and r.n_real == (2 if a == 2.0 else 0)


def test_product_of_linear_forms():
    r = ad.solve(["(x - 1)*(x + 2)", "(y - 3)*(2*y - 1)"])
    expected = {(a, b) for a in (1, -2) for b in (3, 0.5)}
    got = {tuple(np.round(s.real, 10)) for s in r.solutions()}
    assert got == expected and r.n_real == 4 and r.n_singular == 0


def test_double_and_triple_roots_get_their_multiplicity():
    r = ad.solve(["(x - 1)^2", "y - 2"])
    assert r.summary() == {"paths": 2, "nonsingular": 0, "singular": 1, "at_infinity": 0, "failed": 0, "real": 1}
    (s,) = r.distinct
    assert s.kind is ReturnCode.SINGULAR and s.multiplicity == 2
    assert np.allclose(s.x, [1, 2], atol=1e-6)
    r = ad.solve(["x^3", "(y + 1)*(y - 1)"])
    assert sorted((d.multiplicity, round(d.x[1].real, 6)) for d in r.distinct) == [(3, -1.0), (3, 1.0)]
    assert all(abs(d.x[0]) < 1e-5 for d in r.distinct)


def test_a_root_of_any_multiplicity_up_to_the_loop_budget_is_found():
    """Two loops at a path's first looped radius, and the whole budget (16) at the radii after
    for a path they did not close: roots of multiplicity 5 and 16 keep their winding number."""
    for k in (5, 16):
        r = ad.solve([f"x^{k}", "y - 1"])
        (s,) = r.distinct
        assert s.kind is ReturnCode.SINGULAR and s.multiplicity == k and abs(s.x[1] - 1) < 1e-8
        assert {p.winding_number for p in r.path_results} == {k}


def test_close_distinct_roots_are_not_merged():
    for gap in (1e-4, 1e-6):
        r = ad.solve([f"(x - 1)*(x - 1 - {gap})", "y - 2"])
        assert r.n_nonsingular == 2 and r.n_singular == 0
        xs = np.sort(r.solutions()[:, 0].real)
        assert abs(xs[1] - xs[0] - gap) < 1e-3 * gap


def test_loops_around_two_close_roots_are_no_singular_endpoint():
    """Two roots 1e-5 to 3e-4 apart whose paths meet just off t = 1: the Cauchy loops at the
    first radii go around that point, close after two turns and agree on the roots' mean (a
    false double root, as katsura-11 showed); each path goes straight on to its own root."""
    for gap in (3e-4, 1e-4, 1e-5):
        for seed in range(3):
            r = ad.solve([f"(x - 0.3)*(x - 0.3 - {gap})*(x + 0.5)", "y - x"], seed=seed)
            assert r.n_nonsingular == 3 and r.n_singular == 0, (gap, seed)
            xs = np.sort(r.solutions()[:, 0].real)
            assert np.allclose(xs, [-0.5, 0.3, 0.3 + gap], rtol=0, atol=1e-3 * gap)


def test_solutions_at_infinity():
    r = ad.solve(["x*y - 1", "x - 2"], start_system="total_degree")   # Bezout 2: one path to infinity
    assert r.summary() == {"paths": 2, "nonsingular": 1, "singular": 0, "at_infinity": 1, "failed": 0, "real": 1}
    assert np.allclose(r.solutions()[0], [2, 0.5])
    r = ad.solve(["x + y - 1", "x + y - 2"], start_system="total_degree")   # they meet only at infinity
    assert r.n_at_infinity == 1 and len(r.distinct) == 0


def test_mixed_singular_regular_and_infinite():
    # (x-1)^2 (x+1) = 0 and x*y = 1: roots (1, 1) double, (-1, -1) simple; 3 paths to infinity
    r = ad.solve(["(x - 1)^2*(x + 1)", "x*y - 1"], start_system="total_degree")
    kinds = sorted((d.kind.value, d.multiplicity) for d in r.distinct)
    assert kinds == [("nonsingular", 1), ("singular", 2)]
    assert r.n_at_infinity == 3 and r.n_failed == 0


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name, n_solutions, n_real", [
    ("cyclic5", 70, 10), ("katsura5", 32, 16), ("eco6", 16, None), ("noon3", 21, None)])
def test_literature_root_counts(name, n_solutions, n_real, seed):
    r = ad.solve(ad.example_system(name), seed=seed)
    assert r.n_nonsingular == n_solutions and r.n_singular == 0 and r.n_failed == 0
    assert r.n_at_infinity == r.n_paths - n_solutions
    if n_real is not None:
        assert r.n_real == n_real
    assert max(s.residual for s in r.distinct) < 1e-10


@pytest.mark.parametrize("name", ["cyclic5", "katsura5", "noon3"])
def test_roots_agree_with_phcpack(name):
    r = ad.solve(ad.example_system(name))
    theirs = np.array([[row[v] for v in r.variables] for row in phc_solutions(name)])
    assert _same_points(r.solutions(), theirs, 1e-8)


@pytest.mark.parametrize("seed", SEEDS)
def test_dense_random_cubics_reach_the_bezout_number(seed):
    eqs, xs = random_dense_system(3, 3, seed=seed + 10)
    r = ad.solve(ad.PolynomialSystem(eqs, variables=xs), seed=seed)
    assert r.n_paths == 27 and r.n_nonsingular == 27 and r.n_at_infinity == 0
    assert max(s.residual for s in r.distinct) < 1e-10


def test_parameter_homotopy_moves_every_root():
    system = ad.PolynomialSystem(["x^2 + a*y - 1", "y^3 - b*x + x*y"], parameters=["a", "b"])
    p0 = np.array([0.3 + 0.7j, -1.1 + 0.2j])
    p1 = np.array([2.0, 0.5])
    start = ad.solve(system, parameters=p0)
    assert start.n_nonsingular == 6
    moved = ad.solve(system, start_solutions=start.solutions(), start_parameters=p0, target_parameters=p1)
    direct = ad.solve(system, parameters=p1)
    assert moved.n_paths == 6 and moved.n_nonsingular == direct.n_nonsingular == 6
    assert _same_points(moved.solutions(), direct.solutions(), 1e-9)


def test_multihomogeneous_start_tracks_fewer_paths_to_the_same_roots():
    eqs = random_bilinear_system(3)
    total = ad.solve(eqs, start_system="total_degree")
    multi = ad.solve(eqs, start_system="multihomogeneous", variable_groups=[["x1", "x2"], ["y1", "y2"]])
    assert total.n_paths == 16 and multi.n_paths == 6
    assert multi.n_nonsingular == total.n_nonsingular == 6 and multi.n_at_infinity == 0
    assert _same_points(multi.solutions(), total.solutions(), 1e-9)


def test_same_seed_gives_identical_json_and_another_seed_the_same_roots():
    a = ad.solve(ad.example_system("cyclic5"), seed=7).to_json()
    b = ad.solve(ad.example_system("cyclic5"), seed=7).to_json()
    assert a == b
    c = ad.solve(ad.example_system("cyclic5"), seed=8)
    assert c.summary() == json.loads(a)["summary"]


def test_result_accessors():
    r = ad.solve(["x^2 - 4", "y^2 + 1"])
    assert r.solutions().shape == (4, 2) and r.solutions(only_nonsingular=True).shape == (4, 2)
    assert r.real_solutions().shape == (0, 2) and r.n_real == 0
    r = ad.solve(["x^2 - 4", "y^2 - 1"])
    assert np.allclose(np.sort(np.abs(r.real_solutions()), axis=0), [[2, 1]] * 4)
    assert all(p.return_code.is_success and p.steps > 0 for p in r.path_results)
    assert [p.path_number for p in r.path_results] == list(range(4))


@pytest.mark.parametrize("kwargs, error, message", [
    (dict(system=["x^2 - 1", "x + y", "y"]), SystemFormatError, "3 equations in 2 unknowns"),
    (dict(system=["x + y"]), SystemFormatError, "1 equations in 2 unknowns"),
    (dict(system=["x^2 - 1"], seed=-1), InvalidInputError, "seed"),
    (dict(system=["x^2 - 1"], start_system="linear_product"), InvalidInputError, "start_system"),
    (dict(system=["x^2 - 1"], backend="gpu"), InvalidInputError, "backend"),
    (dict(system=["x^2 - a"], ), SystemFormatError, None),
])
def test_bad_arguments(kwargs, error, message):
    system = kwargs.pop("system")
    if message is None:     # a free symbol is a variable: 1 equation in 2 unknowns
        with pytest.raises(SystemFormatError, match="1 equations in 2 unknowns"):
            ad.solve(system, **kwargs)
        return
    with pytest.raises(error, match=message):
        ad.solve(system, **kwargs)


def test_bad_parameter_arguments():
    system = ad.PolynomialSystem(["x^2 + a"], parameters=["a"])
    with pytest.raises(InvalidInputError, match="parameters"):
        ad.solve(system)
    with pytest.raises(InvalidInputError, match="parameters"):
        ad.solve(system, parameters=[float("nan")])
    with pytest.raises(InvalidInputError, match="variable_groups"):
        ad.solve(["x*y - 1", "x + y"], start_system="multihomogeneous", variable_groups=[["x"], ["x"]])


@pytest.mark.parametrize("seed", [0, 1])
def test_equations_of_any_scale_reach_every_root(seed):
    """A target whose equations are scaled by 1e12 and 1e-9 has the same roots, and its paths
    (joined to a start of unit coefficients by the γ trick) all arrive."""
    (f, g), xs = random_dense_system(2, 3, seed)
    plain = ad.solve(ad.PolynomialSystem([f, g], variables=xs), seed=seed)
    scaled = ad.solve(ad.PolynomialSystem([1e12 * f, 1e-9 * g], variables=xs), seed=seed)
    assert plain.n_nonsingular == scaled.n_nonsingular == 9 and scaled.n_failed == 0
    assert _same_points(plain.solutions(), scaled.solutions(), 1e-8)


def test_a_sweep_through_a_branch_point_takes_a_detour():
    """Moving the roots ±1 of x² = a from a = 1 to a = -1 along the real segment meets the
    double root at a = 0; the failed paths go round it and arrive at ±i."""
    system = ad.PolynomialSystem(["x^2 - a"], parameters=["a"])
    moved, = ad.continuation.solve.sweep(system, np.array([[1.0], [-1.0]]), [1.0], [[-1.0]],
                                         executor=ad.InProcessExecutor())
    assert moved.n_failed == 0 and moved.n_nonsingular == 2
    assert _same_points(moved.solutions(), np.array([[1j], [-1j]]), 1e-10)
