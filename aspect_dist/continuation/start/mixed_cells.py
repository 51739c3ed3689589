"""Mixed cells of a random lifting, the mixed volume and the stable mixed volume (BKK).

Bernstein's theorem bounds the isolated roots in the torus ``(C*)^n`` of a square system by the
mixed volume of its Newton polytopes, the convex hulls of the supports ``A_1, …, A_n``.  Following
Huber and Sturmfels (1995), lift every point ``a ∈ A_i`` to ``(a, ω(a))`` with a generic
``ω``; the lower faces of the Minkowski sum of the lifted polytopes project to a fine mixed
subdivision, and its *mixed cells* — one edge ``{a_i, b_i}`` of every support, lower in every
lifted polytope for one common inner normal ``(α, 1)``:

    ⟨a_i, α⟩ + ω(a_i) = ⟨b_i, α⟩ + ω(b_i) ≤ ⟨c, α⟩ + ω(c)   for every c ∈ A_i, every i

— have volumes ``|det(a_i - b_i)|`` that sum to the mixed volume.

The cells are enumerated by a depth-first search over the supports (Gao–Li's MixedVol, in
outline): the edges that are lower edges of their own lifted support, a table of the pairs of
edges of two supports that are lower for one common normal, and, at each node of the search, a
linear feasibility problem for the partial cell (a small dense simplex, compiled); the last
support's edges fix ``α`` and are checked directly.

Roots with zero coordinates lie outside the torus.  Adding the origin to every support bounds
the roots in ``C^n`` (Li–Wang 1996); the *stable mixed volume* of Huber–Sturmfels (1997) is the
sharper count: lift the added origins by 1 and every other point by 0, and sum the mixed volumes
of the cells of that (coarse) subdivision whose inner normal is non-negative.  It is computed
from one fine subdivision of the lifting ``M·ω0 + ω`` (``M`` large), whose mixed cells refine the
coarse cells; the refinement is checked in exact arithmetic and ``M`` doubled until it holds.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import numba
import numpy as np

from ...errors import InvalidInputError
from ..execution import Batch, TaskKind
from ..phc import as_system
from ..plain import pack_array, unpack_array

EPS = 1e-9          # pivot and feasibility tolerance of the simplex (the data are O(1))


def work_of(rows, n):
    """The work of one feasibility problem of ``rows`` constraints on ``α ∈ R^n``, in the units
    of a search's budget: ``rows`` pivots on a tableau of ``rows × (2 n + rows)`` (so that a
    budget bounds the search's time whatever the size of its problems)."""
    return rows * rows * (2 * n + rows)


# the same, compiled for the search; Python calls the plain one, so that a search refused at
# once never loads the compiled code
lp_work = numba.njit(cache=True, nogil=True)(work_of)


@numba.njit(cache=True, nogil=True)
def feasible(A, b, n_eq):
    """Is there an ``α`` with ``A[:n_eq] α = b[:n_eq]`` and ``A[n_eq:] α ≥ b[n_eq:]``?

    Phase one of the simplex method on ``α = u - v`` (``u, v ≥ 0``) with a surplus variable per
    inequality and an artificial variable per row: minimize the sum of the artificials.
    Dantzig's rule, then Bland's (which cannot cycle) after ``4 (rows + columns)`` pivots.
    """
    m, n = A.shape
    ms = m - n_eq
    C = 2 * n + ms
    T = np.zeros((m, C + 1))
    for r in range(m):
        sign = -1.0 if b[r] < 0 else 1.0
        for j in range(n):
            T[r, j] = sign * A[r, j]
            T[r, n + j] = -sign * A[r, j]
        if r >= n_eq:
            T[r, 2 * n + r - n_eq] = -sign
        T[r, C] = sign * b[r]
    z = np.zeros(C + 1)            # reduced costs of phase one; z[C] = -(sum of the artificials)
    for r in range(m):
        for j in range(C + 1):
            z[j] -= T[r, j]
    basis = np.full(m, -1)         # -1: the row's artificial variable
    scale = 1.0 + np.abs(b).sum()
    limit = 4 * (m + C)
    for it in range(50 * (m + C)):
        enter = -1
        best = -EPS
        for j in range(C):
            if z[j] < best:
                enter = j
                if it >= limit:
                    break
                best = z[j]
        if enter < 0:
            break
        leave = -1
        ratio = np.inf
        for r in range(m):
            if T[r, enter] > EPS:
                q = T[r, C] / T[r, enter]
                if q < ratio - 1e-12 or (q <= ratio + 1e-12 and leave >= 0 and basis[r] < basis[leave]):
                    ratio = q
                    leave = r
        if leave < 0:          # unbounded phase one cannot happen (it is bounded below by 0)
            return False
        p = T[leave, enter]
        for j in range(C + 1):
            T[leave, j] /= p
        for r in range(m):
            if r != leave:
                f = T[r, enter]
                if f != 0.0:
                    for j in range(C + 1):
                        T[r, j] -= f * T[leave, j]
        f = z[enter]
        for j in range(C + 1):
            z[j] -= f * T[leave, j]
        basis[leave] = enter
    return -z[C] <= EPS * scale


@dataclass(frozen=True)
class MixedCell:
    """One mixed cell: the edge ``(a_i, b_i)`` (point indices into support ``i``) of every support,
    its inner normal ``α`` (the lifted cell lies on the hyperplane of normal ``(α, 1)``) and its
    normalized volume ``|det(a_i - b_i)|`` — the number of roots of its binomial start system."""

    edges: tuple
    normal: np.ndarray
    volume: int


def integer_determinant(M) -> int:
    """The exact determinant of an integer matrix (Bareiss' fraction-free elimination)."""
    A = [[int(v) for v in row] for row in M]
    n = len(A)
    sign, previous = 1, 1
    for k in range(n - 1):
        if A[k][k] == 0:
            swap = next((r for r in range(k + 1, n) if A[r][k] != 0), None)
            if swap is None:
                return 0
            A[k], A[swap] = A[swap], A[k]
            sign = -sign
        for i in range(k + 1, n):
            for j in range(k + 1, n):
                A[i][j] = (A[i][j] * A[k][k] - A[i][k] * A[k][j]) // previous
        previous = A[k][k]
    return sign * A[n - 1][n - 1] if n else 1


@numba.njit(cache=True, nogil=True)
def _edge_feasible(chosen, k, EQ, EQB, INQ, INQB, INQN):
    """:func:`feasible` for the partial cell of the edges ``chosen[:k]``."""
    rows = k
    for q in range(k):
        rows += INQN[chosen[q]]
    n = EQ.shape[1]
    A = np.empty((rows, n))
    b = np.empty(rows)
    r = k
    for q in range(k):
        e = chosen[q]
        A[q] = EQ[e]
        b[q] = EQB[e]
        for s in range(INQN[e]):
            A[r] = INQ[e, s]
            b[r] = INQB[e, s]
            r += 1
    return feasible(A, b, k)


@numba.njit(cache=True, nogil=True)
def _closing(chosen, EQ, EQB, INQ, INQB, INQN):
    """Do the ``n`` chosen edges fix a normal that is lower in every support?"""
    n = EQ.shape[1]
    V = np.empty((n, n))
    rhs = np.empty(n)
    for q in range(n):
        V[q] = EQ[chosen[q]]
        rhs[q] = EQB[chosen[q]]
    if abs(np.linalg.det(V)) < 0.5:          # an integer matrix: singular
        return False
    alpha = np.linalg.solve(V, rhs)
    for q in range(n):
        e = chosen[q]
        for s in range(INQN[e]):
            value = 0.0
            size = abs(INQB[e, s])
            for j in range(n):
                value += INQ[e, s, j] * alpha[j]
                size += abs(INQ[e, s, j] * alpha[j])
            if value < INQB[e, s] - EPS * (1.0 + size):
                return False
    return True


@numba.njit(cache=True, nogil=True)
def _pairs(level_start, EQ, EQB, INQ, INQB, INQN, budget):
    """The table of pairs of edges of two supports that are lower for one common normal, and
    the work it took (:func:`work_of`); it stops once the work exceeds ``budget``."""
    n = level_start.size - 1
    E = EQ.shape[0]
    pair = np.empty(2, np.int64)
    compatible = np.zeros((E, E), np.bool_)
    work = 0
    for d in range(n):
        for e in range(level_start[d], level_start[d + 1]):
            for f in range(level_start[d + 1], E):
                pair[0], pair[1] = e, f
                if _edge_feasible(pair, 2, EQ, EQB, INQ, INQB, INQN):
                    compatible[e, f] = compatible[f, e] = True
                work += lp_work(2 + INQN[e] + INQN[f], n)
                if work > budget:
                    return compatible, work
    return compatible, work


@numba.njit(cache=True, nogil=True)
def _search(level_start, EQ, EQB, INQ, INQB, INQN, compatible, node_support, node_chosen, node_allowed,
            depth0, emit_depth, budget):
    """Depth-first search over the supports (support ``d`` owns the edges
    ``level_start[d]:level_start[d + 1]``) below one node of the search tree.

    A node at depth ``k`` has chosen the edges ``node_chosen[:k]`` of the supports
    ``node_support[:k]``, takes next the support ``node_support[k]`` and allows the edges
    ``node_allowed``.  Each node takes next the support with the fewest edges still compatible
    with every chosen edge (and is dropped where some support has none).  Nodes of depth
    ``emit_depth`` are returned rather than searched (how a search is split into tasks).

    Returns ``(cells, supports, chosen, allowed, work)``: the cells as rows of edge indices in
    the supports' order, the emitted nodes, and the work done (:func:`work_of`; counted where a
    node's allowed edges are computed, so that a search split at any depth does the same work
    in all).  The search stops once its work exceeds ``budget`` (then the cells are incomplete).
    """
    n = level_start.size - 1
    E = EQ.shape[0]
    out = np.empty((64, n), np.int64)
    nodes_support = np.empty((16, n), np.int64)
    nodes_chosen = np.empty((16, n), np.int64)
    nodes_allowed = np.empty((16, E), np.bool_)
    count = 0
    emitted = 0
    work = 0
    allowed = np.ones((n + 1, E), np.bool_)
    taken = np.zeros(n, np.bool_)
    support = np.empty(n, np.int64)          # the support decided at each depth
    chosen = np.empty(n, np.int64)
    pos = np.zeros(n, np.int64)
    for q in range(depth0 + 1):
        support[q] = node_support[q]
        taken[support[q]] = True
    for q in range(depth0):
        chosen[q] = node_chosen[q]
    allowed[depth0] = node_allowed
    depth = depth0
    pos[depth0] = level_start[support[depth0]]
    while depth >= depth0 and work <= budget:
        d = support[depth]
        e = pos[depth]
        if e >= level_start[d + 1]:
            taken[d] = False
            depth -= 1
            continue
        pos[depth] += 1
        if not allowed[depth, e]:
            continue
        chosen[depth] = e
        if depth == n - 1:
            if count == out.shape[0]:
                grown = np.empty((2 * count, n), np.int64)
                grown[:count] = out
                out = grown
            for q in range(n):
                out[count, support[q]] = chosen[q]
            count += 1
            continue
        for f in range(E):
            allowed[depth + 1, f] = allowed[depth, f] and compatible[e, f]
        if depth >= 1 or depth + 2 == n:      # look ahead: every candidate of every support
            for d2 in range(n):
                if taken[d2]:
                    continue
                for f in range(level_start[d2], level_start[d2 + 1]):
                    if allowed[depth + 1, f]:
                        chosen[depth + 1] = f
                        rows = depth + 2
                        for q in range(depth + 2):
                            rows += INQN[chosen[q]]
                        if depth + 2 == n:
                            ok = _closing(chosen, EQ, EQB, INQ, INQB, INQN)
                            work += n * n * n + rows * n
                        else:
                            ok = _edge_feasible(chosen, depth + 2, EQ, EQB, INQ, INQB, INQN)
                            work += lp_work(rows, n)
                        allowed[depth + 1, f] = ok
        following = _fewest(level_start, allowed[depth + 1], taken)
        if following < 0:
            continue
        if depth + 1 == emit_depth:
            if emitted == nodes_support.shape[0]:
                grown_s = np.empty((2 * emitted, n), np.int64)
                grown_c = np.empty((2 * emitted, n), np.int64)
                grown_a = np.empty((2 * emitted, E), np.bool_)
                grown_s[:emitted], grown_c[:emitted], grown_a[:emitted] = (
                    nodes_support[:emitted], nodes_chosen[:emitted], nodes_allowed[:emitted])
                nodes_support, nodes_chosen, nodes_allowed = grown_s, grown_c, grown_a
            nodes_support[emitted, :depth + 1] = support[:depth + 1]
            nodes_support[emitted, depth + 1:] = -1
            nodes_support[emitted, depth + 1] = following
            nodes_chosen[emitted, :depth + 1] = chosen[:depth + 1]
            nodes_chosen[emitted, depth + 1:] = -1
            nodes_allowed[emitted] = allowed[depth + 1]
            emitted += 1
            continue
        depth += 1
        support[depth] = following
        taken[following] = True
        pos[depth] = level_start[following]
    return out[:count], nodes_support[:emitted], nodes_chosen[:emitted], nodes_allowed[:emitted], work


@numba.njit(cache=True, nogil=True)
def _fewest(level_start, allowed, taken):
    """The support not yet taken with the fewest allowed edges; -1 where one has none."""
    best, which = -1, -1
    for d in range(level_start.size - 1):
        if taken[d]:
            continue
        k = 0
        for e in range(level_start[d], level_start[d + 1]):
            k += allowed[e]
        if k == 0:
            return -1
        if which < 0 or k < best:
            best, which = k, d
    return which


def _edge_arrays(S, w, edges):
    """Each edge's constraints: its equation row and right side, its inequality rows and sides."""
    n = S[0].shape[1]
    width = max(len(s) for s in S) - 2
    E = len(edges)
    EQ, EQB = np.zeros((E, n)), np.zeros(E)
    INQ, INQB, INQN = np.zeros((E, max(width, 1), n)), np.zeros((E, max(width, 1))), np.zeros(E, np.int64)
    for k, (i, a, b) in enumerate(edges):
        others = [c for c in range(len(S[i])) if c != a and c != b]
        EQ[k], EQB[k] = S[i][a] - S[i][b], w[i][b] - w[i][a]
        INQ[k, :len(others)] = S[i][others] - S[i][a]
        INQB[k, :len(others)] = w[i][a] - w[i][others]
        INQN[k] = len(others)
    return EQ, EQB, INQ, INQB, INQN


class BudgetExceeded(Exception):
    """The mixed-cell search needed more work (:func:`work_of`) or memory than it was allowed."""


MEMORY = 2 ** 31        # bytes: the most the edges' constraints may take, budget or none


def mixed_cells(supports: Sequence[np.ndarray], liftings: Sequence[np.ndarray],
                budget: int | None = None, executor=None) -> list[MixedCell]:
    """The mixed cells of the fine mixed subdivision that the liftings induce (generic liftings:
    random reals).  ``supports[i]`` is an ``(m_i, n)`` integer array of exponents.

    On an ``executor`` of several workers the search tree is cut into subtrees searched as
    tasks (:data:`CELLS`); the cells, and the work counted, are the same however it is cut.

    Raises:
        BudgetExceeded: the search needed more than ``budget`` units of work (:func:`work_of`).
    """
    S = [np.asarray(s, dtype=np.float64) for s in supports]
    w = [np.asarray(v, dtype=np.float64) for v in liftings]
    n = S[0].shape[1]
    limit = np.iinfo(np.int64).max if budget is None else int(budget)
    pairs = [len(s) * (len(s) - 1) // 2 for s in S]
    work = sum(p * work_of(len(s) - 1, n) for p, s in zip(pairs, S))
    if work + _pair_work_bound([len(s) for s in S], n) > limit:
        raise BudgetExceeded(f"the mixed-cell search may need more than {limit} units of work")
    size = sum(pairs) * max(len(s) for s in S) * n * 8
    if size > MEMORY:
        raise BudgetExceeded(f"the mixed-cell search's constraints would take {size / 2 ** 30:.3g} GiB "
                             f"(more than {MEMORY / 2 ** 30:.3g} GiB)")
    candidates = [(i, a, b) for i, s in enumerate(S) for a in range(len(s)) for b in range(a + 1, len(s))]
    arrays = _edge_arrays(S, w, candidates)
    one = np.zeros(1, np.int64)
    lower = [[] for _ in S]
    for k, e in enumerate(candidates):
        one[0] = k
        if feasible_edge(one, arrays):
            lower[e[0]].append(e)
    if any(not edges for edges in lower):
        return []
    order = sorted(range(len(S)), key=lambda i: len(lower[i]))
    edges = [e for i in order for e in lower[i]]
    level_start = np.cumsum([0] + [len(lower[i]) for i in order]).astype(np.int64)
    arrays = _edge_arrays(S, w, edges)
    compatible, spent = _pairs(level_start, *arrays, limit - work)
    plan = CellSearch(level_start, *arrays, compatible)
    work += spent
    if work > limit:
        raise BudgetExceeded(f"the mixed-cell search needs more than {limit} units of work")
    rows, spent = search_tree(plan, limit - work, executor, spent > SPLIT_WORK)
    if work + spent > limit:
        raise BudgetExceeded(f"the mixed-cell search needs more than {limit} units of work")
    cells = []
    for row in rows:
        picked = sorted(edges[k] for k in row)
        V = np.array([S[i][a] - S[i][b] for i, a, b in picked]).astype(np.int64)
        alpha = np.linalg.solve(V.astype(np.float64), [w[i][b] - w[i][a] for i, a, b in picked])
        cells.append(MixedCell(tuple((a, b) for _, a, b in picked), alpha, abs(integer_determinant(V))))
    cells.sort(key=lambda c: c.edges)
    return cells


SPLIT_WORK = 1_000_000        # a search whose table of pairs took less runs in one piece
NODES_PER_WORKER = 8          # subtrees per worker when a search is split


class CellSearch:
    """The search's data — the edges' constraints and the table of compatible pairs — as a
    plan that tasks of kind :data:`CELLS` rebuild."""

    def __init__(self, level_start, EQ, EQB, INQ, INQB, INQN, compatible):
        self.level_start = level_start
        self.arrays = (EQ, EQB, INQ, INQB, INQN)
        self.compatible = compatible

    def search(self, support, chosen, allowed, depth: int, emit_depth: int, budget: int):
        """:func:`_search` below one node."""
        return _search(self.level_start, *self.arrays, self.compatible, support, chosen, allowed, depth,
                       emit_depth, budget)

    def root(self):
        """The root node: ``(support, chosen, allowed)`` at depth 0."""
        n, E = self.level_start.size - 1, self.arrays[0].shape[0]
        allowed = np.ones(E, np.bool_)
        support = np.full(n, -1, np.int64)
        support[0] = _fewest(self.level_start, allowed, np.zeros(n, np.bool_))
        return support, np.full(n, -1, np.int64), allowed

    def to_dict(self) -> dict:
        return {"level_start": pack_array(self.level_start), "arrays": [pack_array(a) for a in self.arrays],
                "compatible": pack_array(self.compatible)}

    @classmethod
    def from_dict(cls, d: dict) -> "CellSearch":
        return cls(unpack_array(d["level_start"]), *map(unpack_array, d["arrays"]), unpack_array(d["compatible"]))


def search_items(plan: CellSearch, items: dict, options: dict) -> dict:
    """The task of kind ``"cells"``: the subtrees below the nodes ``items`` (their supports,
    chosen edges and allowed edges, at depth ``options["depth"]``): each one's cells and work."""
    cells, work = [], []
    for support, chosen, allowed in zip(items["support"], items["chosen"], items["allowed"]):
        rows, _, _, _, spent = plan.search(support, chosen, allowed, options["depth"], -1, options["budget"])
        cells.append(rows.tolist())
        work.append(spent)
    return {"cells": cells, "work": np.array(work, dtype=np.int64)}


CELLS = TaskKind("cells", CellSearch, search_items, min_items=1)     # a subtree may be most of the search


def search_tree(plan: CellSearch, budget: int, executor=None, split: bool = True):
    """The cells of the whole search tree and the work of the search.  On an executor of
    several workers (and where ``split``) the tree is cut at the first depth with
    :data:`NODES_PER_WORKER` nodes per worker, and the subtrees run as one batch of tasks."""
    support, chosen, allowed = plan.root()
    workers = 1 if executor is None else executor.n_workers
    if workers == 1 or not split:
        rows, _, _, _, work = plan.search(support, chosen, allowed, 0, -1, budget)
        return rows, work
    nodes, depth, work = (support[None], chosen[None], allowed[None]), 0, 0
    n = plan.level_start.size - 1
    while len(nodes[0]) < NODES_PER_WORKER * workers and depth < n - 1 and work <= budget:
        parts = [plan.search(s, c, a, depth, depth + 1, budget - work) for s, c, a in zip(*nodes)]
        work += sum(p[4] for p in parts)
        nodes = tuple(np.concatenate([p[k] for p in parts]) for k in (1, 2, 3))
        depth += 1
    if work > budget or not len(nodes[0]):
        return np.zeros((0, n), np.int64), work
    batch = Batch(CELLS, plan, {"support": nodes[0], "chosen": nodes[1], "allowed": nodes[2]},
                  {"depth": depth, "budget": int(budget - work)})
    found = executor.gather(batch)
    rows = [np.asarray(r, dtype=np.int64).reshape(-1, n) for r in found["cells"]]
    return np.concatenate(rows), work + int(found["work"].sum())


def _pair_work_bound(sizes, n) -> int:
    """The work of the table of compatible pairs if every edge were a lower edge: an upper bound,
    known before any problem is solved (so that a search that cannot fit is refused at once)."""
    edges = [m * (m - 1) // 2 for m in sizes]
    return sum(edges[i] * edges[j] * work_of(sizes[i] + sizes[j] - 2, n)
               for i in range(len(sizes)) for j in range(i + 1, len(sizes)))


def feasible_edge(chosen, arrays) -> bool:
    """Are the edges ``chosen`` (indices into :func:`_edge_arrays`' rows) lower for one normal?"""
    return bool(_edge_feasible(chosen, len(chosen), *arrays))


def supports_of(system) -> list[np.ndarray]:
    """The exponent vectors of each equation (the compiled system's variable columns)."""
    c = system.compile() if hasattr(system, "compile") else system
    n = c.n_variables
    return [np.unique(c.exponents[a:b, :n], axis=0) for a, b in zip(c.equation_starts[:-1], c.equation_starts[1:])]


def _with_origin(supports):
    """Each support with the origin appended where it lacks it, and which ones got it."""
    out, added = [], []
    for s in supports:
        has = bool((s == 0).all(axis=1).any())
        out.append(s if has else np.vstack([s, np.zeros((1, s.shape[1]), dtype=s.dtype)]))
        added.append(not has)
    return out, added


def random_liftings(supports, rng: np.random.Generator) -> list[np.ndarray]:
    return [rng.random(len(s)) for s in supports]


def _check_supports(supports):
    n = len(supports)
    for i, s in enumerate(supports):
        if s.ndim != 2 or s.shape[1] != n or len(s) == 0:
            raise InvalidInputError(f"system: equation {i + 1} has no terms or the system is not square")


def torus_cells(supports, rng, budget: int | None = None, executor=None) -> tuple[list[np.ndarray], list[MixedCell]]:
    """A random lifting of the supports and its mixed cells (their volumes sum to the mixed
    volume)."""
    _check_supports(supports)
    lifting = random_liftings(supports, rng)
    return lifting, mixed_cells(supports, lifting, budget, executor)


def stable_cells(supports, rng, budget: int | None = None, executor=None):
    """The supports with the origin added, the lifting ``M·ω0 + ω``, its mixed cells and the
    stable mixed volume of Huber–Sturmfels (see the module's text): ``(supports, lifting,
    cells, stable_mixed_volume)``.  The cells' volumes sum to the mixed volume of the
    augmented supports (Li–Wang's count of the roots in ``C^n``)."""
    _check_supports(supports)
    augmented, added = _with_origin(supports)
    coarse = [np.zeros(len(s)) for s in augmented]
    for i, has in enumerate(added):
        if has:
            coarse[i][-1] = 1.0
    fine = random_liftings(augmented, rng)
    M = 8.0
    for _ in range(40):
        lifting = [M * c + f for c, f in zip(coarse, fine)]
        cells = mixed_cells(augmented, lifting, budget, executor)
        stable, refines = 0, True
        for cell in cells:
            alpha = _coarse_normal(augmented, coarse, cell)
            if alpha is None:
                refines = False
                break
            if all(a >= 0 for a in alpha):
                stable += cell.volume
        if refines:
            return augmented, lifting, cells, stable
        M *= 2
    raise InvalidInputError("system: the stable mixed volume's lifting did not refine (supports too large)")


def _coarse_normal(supports, coarse, cell: MixedCell):
    """The exact inner normal of the coarse cell that ``cell`` refines, or None where ``cell``'s
    edges are not lower for one coarse normal (the fine lifting does not yet refine the coarse)."""
    V = [[Fraction(int(x)) for x in supports[i][a] - supports[i][b]] for i, (a, b) in enumerate(cell.edges)]
    rhs = [Fraction(int(coarse[i][b] - coarse[i][a])) for i, (a, b) in enumerate(cell.edges)]
    alpha = _solve_exact(V, rhs)
    for i, (a, _) in enumerate(cell.edges):
        values = [sum(Fraction(int(x)) * y for x, y in zip(p, alpha)) + Fraction(int(coarse[i][k]))
                  for k, p in enumerate(supports[i])]
        if min(values) < values[a]:
            return None
    return alpha


def _solve_exact(V, rhs):
    """Gauss–Jordan elimination over the rationals (a nonsingular square system)."""
    n = len(V)
    M = [row[:] + [r] for row, r in zip(V, rhs)]
    for c in range(n):
        p = next(r for r in range(c, n) if M[r][c] != 0)
        M[c], M[p] = M[p], M[c]
        for r in range(n):
            if r != c and M[r][c] != 0:
                f = M[r][c] / M[c][c]
                M[r] = [x - f * y for x, y in zip(M[r], M[c])]
    return [M[r][n] / M[r][r] for r in range(n)]


def mixed_volume(system, *, stable: bool = False, seed: int = 0) -> int:
    """The mixed volume of a square system's Newton polytopes (its BKK root count in the torus),
    or with ``stable=True`` the stable mixed volume (its root count in ``C^n``).

    Args:
        system: a :class:`PolynomialSystem`, a list of equations, or a PHCpack file's path.
        seed: seeds the random lifting (the count does not depend on it).
    """
    system = as_system(system)
    system.require_square()
    supports = supports_of(system)
    rng = np.random.default_rng(seed)
    if stable:
        return stable_cells(supports, rng)[3]
    return sum(c.volume for c in torus_cells(supports, rng)[1])
