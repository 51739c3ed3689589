"""Root counts of a square system and the start system that tracks the fewest paths.

* total degree ``∏ d_i`` (Bézout);
* the multi-homogeneous Bézout number of the best variable partition found: every partition
  for up to 6 variables (203 of them), otherwise the best of greedy merges from the
  partition into singletons (Wampler's bound, searched as PHCpack's blackbox does in spirit),
  each count a compiled dynamic programme (:func:`.bezout.bezout_number`);
* the mixed volume (BKK, :mod:`.mixed_cells`), or for systems whose roots may have zero
  coordinates the stable mixed volume, with the polyhedral start's path count.

``auto`` takes the smallest count; a tie goes to the Bézout start, whose paths each cost one
homotopy where a polyhedral path costs two (its cell's homotopy, then the straight line).
"""

from __future__ import annotations

import itertools
import time

import numpy as np

from ..evaluation import CompiledSystem
from .bezout import _bezout_kernel, bezout_number
from .mixed_cells import BudgetExceeded, supports_of, torus_cells
from .polyhedral import nonzero_at_roots, polyhedral_data

EXHAUSTIVE_VARIABLES = 6
VERTEX_LIMIT = 100_000     # vertices of a product of simplices looked for among an equation's terms
# The work (:func:`.mixed_cells.work_of`, about 1 ns a unit here) auto's mixed-cell searches may do
# per path of the best Bézout start: about 0.4 ms, under a third of what tracking a path costs.
WORK_PER_PATH = 400_000
MIN_WORK = 10_000_000


def multidegrees(system: CompiledSystem, groups) -> np.ndarray:
    """``(n, k)``: the degree of each equation in each group of variables."""
    member = np.zeros((system.n_variables, len(groups)), dtype=np.int64)
    for g, group in enumerate(groups):
        member[list(group), g] = 1
    per_term = system.exponents[:, :system.n_variables] @ member
    return np.maximum.reduceat(per_term, system.equation_starts[:-1], axis=0)


def partition_count(system: CompiledSystem, groups) -> int:
    return bezout_number(multidegrees(system, groups), [len(g) for g in groups])


def _partitions(items):
    if not items:
        yield []
        return
    first, rest = items[0], items[1:]
    for smaller in _partitions(rest):
        for k in range(len(smaller)):
            yield smaller[:k] + [[first] + smaller[k]] + smaller[k + 1:]
        yield [[first]] + smaller


def best_partition(system: CompiledSystem) -> tuple[int, list[list[int]]]:
    """The smallest multi-homogeneous Bézout number found and its partition (ties: fewer groups).

    A group's degree in an equation is the largest sum of its variables' exponents over the
    equation's terms; the greedy merges keep those sums per term, so that a trial merge costs
    one column of degrees and one :func:`.bezout.bezout_number` (compiled): katsura-11's 286
    trials take milliseconds."""
    n = system.n_variables
    if n <= EXHAUSTIVE_VARIABLES:
        best = None
        for groups in _partitions(list(range(n))):
            key = (partition_count(system, groups), len(groups))
            if best is None or key < best[0]:
                best = (key, groups)
        return best[0][0], sorted(sorted(g) for g in best[1])
    degree = lambda sums: np.maximum.reduceat(sums, system.equation_starts[:-1], axis=0)
    groups = [[j] for j in range(n)]
    sums = system.exponents[:, :n].astype(np.int64)     # per term, the exponent sum of each group
    D = degree(sums)
    # a merge never raises an equation's degree sum (the max of a sum is at most the sum of the
    # maxima), so where the singletons' product fits in int64 every count does: call the kernel
    count_of = _bezout_kernel if np.prod(D.sum(axis=1), dtype=np.float64) < 2.0 ** 62 else bezout_number
    best = (partition_count(system, [list(range(n))]), [list(range(n))])
    current = bezout_number(D, [1] * n)
    if current < best[0]:
        best = (current, [g[:] for g in groups])
    while len(groups) > 1:
        trial = None
        for a in range(len(groups)):
            for b in range(a + 1, len(groups)):
                rest = [k for k in range(len(groups)) if k not in (a, b)]
                merged = degree(sums[:, a] + sums[:, b])
                count = int(count_of(np.column_stack([D[:, rest], merged]),
                                     np.array([len(groups[k]) for k in rest] + [len(groups[a]) + len(groups[b])])))
                if trial is None or count < trial[0]:
                    trial = (count, a, b, rest)
        current, a, b, rest = trial
        column = sums[:, a] + sums[:, b]
        groups = [groups[k] for k in rest] + [groups[a] + groups[b]]
        sums = np.column_stack([sums[:, rest], column])
        D = np.column_stack([D[:, rest], degree(column)])
        if current < best[0]:
            best = (current, [sorted(g) for g in groups])
    return best[0], sorted(best[1])


def products_of_simplices(system: CompiledSystem, groups, with_origin: bool) -> bool:
    """Is every equation's Newton polytope (with the origin added, where ``with_origin``) the
    product ``Σ_g d_ig Δ_g`` of its multidegree's simplices?  Then the mixed volume the
    polyhedral start tracks equals the multi-homogeneous Bézout number of ``groups``: the
    Bézout number is the mixed volume of those products (mixed volumes only grow with the
    polytopes, and the supports lie in them), so the mixed cells need not be searched.  The
    test looks for each vertex of the product among the equation's exponents; a product of more
    than :data:`VERTEX_LIMIT` vertices counts as not matched."""
    n = system.n_variables
    D = multidegrees(system, groups)
    for i, (a, b) in enumerate(zip(system.equation_starts[:-1], system.equation_starts[1:])):
        terms = set(map(tuple, system.exponents[a:b, :n].tolist()))
        if with_origin:
            terms.add((0,) * n)
        choices = [[None] + list(g) if D[i, k] else [None] for k, g in enumerate(groups)]
        if np.prod([len(c) for c in choices]) > VERTEX_LIMIT:
            return False
        for pick in itertools.product(*choices):
            vertex = [0] * n
            for k, j in enumerate(pick):
                if j is not None:
                    vertex[j] = int(D[i, k])
            if tuple(vertex) not in terms:
                return False
    return True


def root_counts(system: CompiledSystem, rng: np.random.Generator, *, polyhedral: bool = True,
                bounded: bool = False, executor=None) -> dict:
    """The counts, the best partition and (where computed) the polyhedral start's data.

    Returns ``{"total_degree", "multihomogeneous", "groups", "mixed_volume",
    "stable_mixed_volume" (where roots may have zero coordinates), "polyhedral_paths",
    "polyhedral" (the data, or None, and then "polyhedral_refused": why), "mixed_cell_seconds"}``.
    With ``bounded`` the mixed-cell searches may solve
    :data:`WORK_PER_PATH` units of work per path of the best Bézout start (at least
    :data:`MIN_WORK`), so that counting never costs what tracking those paths would; a count
    whose search runs out is left out.  The budget counts work, not time: the choice of start
    does not depend on the machine or its load.  The mixed cells are searched on ``executor``
    where given (:func:`.mixed_cells.mixed_cells`).
    """
    total = int(np.prod(system.degrees(), dtype=object))
    mh, groups = best_partition(system)
    out = {"total_degree": total, "multihomogeneous": mh, "groups": groups, "polyhedral": None,
           "mixed_cell_seconds": 0.0}
    if not polyhedral:
        return out
    budget = max(MIN_WORK, WORK_PER_PATH * min(total, mh)) if bounded else None
    started = time.perf_counter()
    if bounded and products_of_simplices(system, groups, with_origin=not nonzero_at_roots(system).all()):
        out["polyhedral_refused"] = ("the polyhedral start cannot have fewer paths: every Newton polytope "
                                     "is its product of simplices, so the mixed volume is the Bézout number")
        return out
    try:
        data = polyhedral_data(system, rng, budget, executor)
        out.update({k: v for k, v in data["counts"].items() if k != "paths"})
        out["polyhedral"], out["polyhedral_paths"] = data, data["counts"]["paths"]
        if not data["torus"]:
            out["mixed_volume"] = sum(c.volume for c in torus_cells(supports_of(system), rng, budget, executor)[1])
    except BudgetExceeded as exc:
        out["polyhedral_refused"] = str(exc)
    out["mixed_cell_seconds"] = time.perf_counter() - started
    return out


def choose(counts: dict) -> str:
    """``auto``'s choice: the start with the fewest paths (ties to the Bézout starts)."""
    options = [(counts["total_degree"], 0, "total_degree"), (counts["multihomogeneous"], 1, "multihomogeneous")]
    if counts.get("polyhedral_paths") is not None:
        options.append((counts["polyhedral_paths"], 2, "polyhedral"))
    return min(options)[2]
