"""Mixed volumes, binomial systems and the polyhedral start (Huber–Sturmfels)."""

import json
import math

import numpy as np
import pytest

import aspect_dist as ad
from aspect_dist.continuation.start.binomial import BinomialSystem
from aspect_dist.continuation.start.mixed_cells import (BudgetExceeded, feasible, mixed_cells, random_liftings,
                                                       stable_cells, supports_of)
from aspect_dist.continuation.start.polyhedral import nonzero_at_roots
from aspect_dist.continuation.start.root_counts import best_partition, choose, root_counts

# -- counts against closed forms and PHCpack 2.4.86 (phc -b, "ROOT COUNTS") ----------------------

@pytest.mark.parametrize("name, mv, smv", [
    ("cyclic5", 70, 70), ("cyclic6", 156, 156), ("noon3", 21, 21), ("eco6", 16, 16),
    ("katsura5", 30, 32), ("katsura6", 54, 64)])
def test_mixed_volumes_of_the_reference_systems(name, mv, smv):
    system = ad.example_system(name)
    assert ad.mixed_volume(system) == mv
    assert ad.mixed_volume(system, stable=True) == smv


def test_cyclic7_mixed_volume_for_several_liftings():
    for seed in (0, 1, 2):
        assert ad.mixed_volume(ad.example_system("cyclic7"), seed=seed) == 924


def test_unmixed_simplices_and_mixed_boxes():
    # n equal supports: MV = n! vol(conv A); the standard simplex scaled by d: MV = d^n
    for n, d in ((2, 3), (3, 2), (4, 2)):
        xs = [f"x{i}" for i in range(n)]
        eq = " + ".join(f"{x}^{d}" for x in xs) + " + 1"
        assert ad.mixed_volume([eq] * n) == d ** n
    # box supports [0, d_1] x ... in each equation: MV = n! ∏ d_i, a product of boxes
    eqs = ["1 + x + y + x*y + x^2*y + x^2 + x^2*y^2 + y^2 + x*y^2", "1 + x + y + x*y"]
    # MV(P, Q) = vol(P + Q) - vol(P) - vol(Q) = 9 - 4 - 1 for the boxes [0,2]^2 and [0,1]^2
    assert ad.mixed_volume(eqs) == 4
    # Bernstein's classic: a generic bilinear pair has 2 roots although the Bézout number is 4
    assert ad.mixed_volume(["1 + x + y + x*y", "2 + 3*x + 5*y + 7*x*y"]) == 2


def test_roots_on_coordinate_hyperplanes_are_counted_by_the_stable_mixed_volume():
    # x (x - 1) = 0, y (y - 1) = 0: four roots, three of them with a zero coordinate
    eqs = ["x^2 - x", "y^2 - y"]
    assert ad.mixed_volume(eqs) == 1
    assert ad.mixed_volume(eqs, stable=True) == 4
    r = ad.solve(eqs, start_system="polyhedral")
    assert r.summary()["nonsingular"] == 4 and r.root_counts["stable_mixed_volume"] == 4
    assert sorted(map(tuple, np.round(r.real_solutions(), 8))) == [(0, 0), (0, 1), (1, 0), (1, 1)]


def test_the_multihomogeneous_search_finds_the_two_group_count_of_eco6():
    count, groups = best_partition(ad.example_system("eco6").compile())
    assert count == 48 and len(groups) == 2


# -- the pieces ------------------------------------------------------------------------------------

def test_the_simplex_decides_feasibility():
    A = np.array([[1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    assert feasible(A, np.array([1.0, 0.0, 0.0]), 1)          # x + y = 1, x, y >= 0
    assert not feasible(A, np.array([-1.0, 0.0, 0.0]), 1)     # x + y = -1, x, y >= 0
    assert feasible(np.array([[1.0, -1.0]]), np.array([-3.0]), 0)


def test_binomial_systems_have_det_many_distinct_roots():
    rng = np.random.default_rng(3)
    V = np.array([[3, 1, 0], [-1, 2, 4], [2, 0, -5]])
    r = rng.normal(size=3) + 1j * rng.normal(size=3)
    B = BinomialSystem(V, r)
    assert B.count == abs(round(np.linalg.det(V)))
    Y = B.solutions()
    assert np.abs(np.prod(Y[:, None, :] ** V[None], axis=2) - r).max() < 1e-10
    assert len(np.unique(np.round(Y, 6), axis=0)) == B.count


def test_cells_volumes_sum_to_the_mixed_volume_and_their_normals_are_lower():
    supports = supports_of(ad.example_system("cyclic5"))
    lifting = random_liftings(supports, np.random.default_rng(5))
    cells = mixed_cells(supports, lifting)
    assert sum(c.volume for c in cells) == 70
    for cell in cells:
        for S, w, (a, b) in zip(supports, lifting, cell.edges):
            values = S @ cell.normal + w
            assert abs(values[a] - values[b]) < 1e-9 and values.min() >= values[a] - 1e-9


def _threshold(supports, lifting):
    """The least budget the serial search fits in (bisection on the budget)."""
    low, high = 0, 1 << 40
    while high - low > 1:
        middle = (low + high) // 2
        try:
            mixed_cells(supports, lifting, budget=middle)
            high = middle
        except BudgetExceeded:
            low = middle
    return high


def test_a_search_split_into_tasks_finds_the_same_cells_with_the_same_work():
    supports = supports_of(ad.example_system("cyclic6"))
    lifting = random_liftings(supports, np.random.default_rng(3))
    serial = mixed_cells(supports, lifting)
    budget = _threshold(supports, lifting)
    with ad.executor("processes", workers=3) as ex:
        split = mixed_cells(supports, lifting, executor=ex)
        assert ex.batches == 1 and ex.tasks > 3                # the subtrees ran as tasks
        assert [c.edges for c in split] == [c.edges for c in serial]
        assert [c.volume for c in split] == [c.volume for c in serial] and sum(c.volume for c in split) == 156
        assert all(np.array_equal(a.normal, b.normal) for a, b in zip(split, serial))
        assert len(mixed_cells(supports, lifting, budget=budget, executor=ex)) == len(serial)
        with pytest.raises(BudgetExceeded):            # the work is counted the same, however it is cut
            mixed_cells(supports, lifting, budget=budget - 1, executor=ex)


def test_a_search_whose_constraints_outgrow_memory_is_refused_before_it_allocates(monkeypatch):
    from aspect_dist.continuation.start import mixed_cells as module
    system = ad.example_system("cyclic6")
    supports = supports_of(system)
    lifting = random_liftings(supports, np.random.default_rng(3))
    monkeypatch.setattr(module, "MEMORY", 1000)             # bytes: cyclic-6's constraints take more
    monkeypatch.setattr(module, "_edge_arrays", lambda *a: pytest.fail("allocated"))
    with pytest.raises(BudgetExceeded, match="GiB"):
        mixed_cells(supports, lifting)
    counts = root_counts(system.compile(), np.random.default_rng(0), bounded=True)
    assert counts["polyhedral"] is None and "GiB" in counts["polyhedral_refused"]
    assert choose(counts) in ("total_degree", "multihomogeneous")       # auto goes on without it
    with pytest.raises(ad.InvalidInputError, match="start_system: the polyhedral start is out of reach"):
        ad.solve(system, start_system="polyhedral")


def test_auto_skips_the_mixed_cells_where_every_newton_polytope_is_its_product_of_simplices():
    # dense: every monomial of degree <= 2 in (x, y), and of bidegree <= (1, 1) in ({x, y}, {z})
    dense = ["1 + x + y + x^2 + x*y + y^2", "2 - x + 3*y - x^2 + 2*x*y + y^2"]
    counts = root_counts(ad.PolynomialSystem(dense).compile(), np.random.default_rng(0), bounded=True)
    assert counts["polyhedral"] is None and "product of simplices" in counts["polyhedral_refused"]
    assert choose(counts) == "total_degree" and ad.mixed_volume(dense) == counts["total_degree"] == 4
    bilinear = ["1 + x + y + z + x*z + y*z", "2 + x - y + 3*z - x*z + y*z", "1 - x + 2*y - z + 2*x*z - y*z"]
    counts = root_counts(ad.PolynomialSystem(bilinear).compile(), np.random.default_rng(0), bounded=True)
    assert counts["multihomogeneous"] == 3 and counts["polyhedral"] is None
    assert ad.mixed_volume(bilinear) == 3
    # vertices missing (cyclic-5's x1 ... x5 has no x1^5): the search runs, and wins
    counts = root_counts(ad.example_system("cyclic5").compile(), np.random.default_rng(0), bounded=True)
    assert counts["polyhedral_paths"] == 70 and choose(counts) == "polyhedral"


def test_zero_coordinates_are_ruled_out_only_where_an_equation_forces_it():
    assert nonzero_at_roots(ad.example_system("cyclic7").compile()).all()      # x1 ... x7 = 1
    assert not nonzero_at_roots(ad.example_system("katsura5").compile()).any()
    _, _, cells, stable = stable_cells(supports_of(ad.example_system("katsura5")), np.random.default_rng(0))
    assert stable == 32 and sum(c.volume for c in cells) >= stable


# -- the polyhedral solve --------------------------------------------------------------------------

@pytest.mark.parametrize("name, roots", [("cyclic5", 70), ("cyclic6", 156), ("katsura5", 32), ("eco6", 16),
                                          ("noon3", 21)])
def test_polyhedral_solves_find_every_root_with_one_path_each(name, roots):
    for seed in (0, 1):
        r = ad.solve(ad.example_system(name), start_system="polyhedral", seed=seed)
        s = r.summary()
        assert s["nonsingular"] == roots and s["failed"] == 0, (name, seed, s)
        assert r.start_system == "polyhedral"


@pytest.mark.slow
def test_cyclic7_tracks_924_paths_and_finds_924_roots():
    r = ad.solve(ad.example_system("cyclic7"), start_system="auto")
    assert r.start_system == "polyhedral"
    assert r.summary() == {"paths": 924, "nonsingular": 924, "singular": 0, "at_infinity": 0, "failed": 0,
                           "real": 56}
    assert r.root_counts == {"total_degree": 5040, "multihomogeneous": 5040, "mixed_volume": 924}


def test_polyhedral_paths_that_diverge_are_classified_at_infinity():
    # mixed volume 2 (a bilinear pair) but the target has one finite root: x y = 1, x = 2 (deficient)
    r = ad.solve(["x*y - 1", "x + x*y - 3"], start_system="polyhedral")
    s = r.summary()
    assert s["paths"] == ad.mixed_volume(["x*y - 1", "x + x*y - 3"]) and s["nonsingular"] == 1
    assert s["at_infinity"] + s["nonsingular"] == s["paths"] and s["failed"] == 0


def test_polyhedral_results_do_not_depend_on_the_executor():
    system = ad.example_system("cyclic5")
    a = ad.solve(system, start_system="polyhedral", seed=4)
    with ad.executor("processes", workers=2) as ex:
        b = ad.solve(system, start_system="polyhedral", seed=4, executor=ex)
    assert json.dumps(a.to_dict()) == json.dumps(b.to_dict())


def test_auto_takes_the_fewest_paths_and_ties_go_to_bezout():
    counts = root_counts(ad.example_system("katsura5").compile(), np.random.default_rng(0))
    assert counts["total_degree"] == 32 and counts["stable_mixed_volume"] == 32
    assert choose(counts) == "total_degree"
    assert ad.solve(ad.example_system("cyclic5")).start_system == "polyhedral"
    assert ad.solve(ad.example_system("eco6")).start_system == "polyhedral"


def test_json_reports_the_start_system_and_the_root_counts(tmp_path):
    from aspect_dist.cli import main

    out = tmp_path / "s.json"
    assert main(["solve", "cyclic5", "--start-system", "auto", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["start_system"] == "polyhedral"
    assert doc["root_counts"] == {"total_degree": 120, "multihomogeneous": 120, "mixed_volume": 70}
    assert doc["summary"]["paths"] == 70


def test_a_system_that_is_not_square_is_refused_by_mixed_volume():
    with pytest.raises(ad.InvalidInputError):
        ad.mixed_volume(["x + y - 1"])
    assert math.isfinite(ad.mixed_volume(["x - 1"]))
