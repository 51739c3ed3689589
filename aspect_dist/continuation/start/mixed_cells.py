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
from ..phc import as_system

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
def _search(level_start, EQ, EQB, INQ, INQB, INQN, budget):
    """Depth-first search over the supports (support ``d`` owns the edges
    ``level_start[d]:level_start[d + 1]``); returns the cells as rows of edge indices, in the
    supports' order, and the work done (:func:`work_of`).  Each node takes next the support
    with the fewest edges still compatible with every chosen edge (and is dropped where some
    support has none).  The search stops once its work exceeds ``budget`` (then the work
    returned exceeds it and the cells are incomplete)."""
    n = level_start.size - 1
    E = EQ.shape[0]
    pair = np.empty(2, np.int64)
    compatible = np.zeros((E, E), np.bool_)
    out = np.empty((64, n), np.int64)
    work = 0
    for d in range(n):
        for e in range(level_start[d], level_start[d + 1]):
            for f in range(level_start[d + 1], E):
                pair[0], pair[1] = e, f
                if _edge_feasible(pair, 2, EQ, EQB, INQ, INQB, INQN):
                    compatible[e, f] = compatible[f, e] = True
                work += lp_work(2 + INQN[e] + INQN[f], n)
                if work > budget:
                    return out[:0], work
    allowed = np.ones((n + 1, E), np.bool_)
    taken = np.zeros(n, np.bool_)
    support = np.empty(n, np.int64)          # the support decided at each depth
    chosen = np.empty(n, np.int64)
    pos = np.zeros(n, np.int64)
    count = 0
    depth = 0
    support[0] = _fewest(level_start, allowed[0], taken)
    taken[support[0]] = True
    pos[0] = level_start[support[0]]
    while depth >= 0 and work <= budget:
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
        depth += 1
        support[depth] = following
        taken[following] = True
        pos[depth] = level_start[following]
    return out[:count], work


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
    """The mixed-cell search needed more work (:func:`work_of`) than it was allowed."""


def mixed_cells(supports: Sequence[np.ndarray], liftings: Sequence[np.ndarray],
                budget: int | None = None) -> list[MixedCell]:
    """The mixed cells of the fine mixed subdivision that the liftings induce (generic liftings:
    random reals).  ``supports[i]`` is an ``(m_i, n)`` integer array of exponents.

    Raises:
        BudgetExceeded: the search needed more than ``budget`` units of work (:func:`work_of`).
    """
    S = [np.asarray(s, dtype=np.float64) for s in supports]
    w = [np.asarray(v, dtype=np.float64) for v in liftings]
    candidates = [(i, a, b) for i, s in enumerate(S) for a in range(len(s)) for b in range(a + 1, len(s))]
    arrays = _edge_arrays(S, w, candidates)
    one = np.zeros(1, np.int64)
    lower = [[] for _ in S]
    n = S[0].shape[1]
    limit = np.iinfo(np.int64).max if budget is None else int(budget)
    work = sum(work_of(len(S[i]) - 1, n) for i, _, _ in candidates)
    if work + _pair_work_bound([len(s) for s in S], n) > limit:
        raise BudgetExceeded(f"the mixed-cell search may need more than {limit} units of work")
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
    cells = []
    rows, spent = _search(level_start, *arrays, limit - work)
    if spent > limit - work:
        raise BudgetExceeded(f"the mixed-cell search needs more than {limit} units of work")
    for row in rows:
        picked = sorted(edges[k] for k in row)
        V = np.array([S[i][a] - S[i][b] for i, a, b in picked]).astype(np.int64)
        alpha = np.linalg.solve(V.astype(np.float64), [w[i][b] - w[i][a] for i, a, b in picked])
        cells.append(MixedCell(tuple((a, b) for _, a, b in picked), alpha, abs(integer_determinant(V))))
    cells.sort(key=lambda c: c.edges)
    return cells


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


def torus_cells(supports, rng, budget: int | None = None) -> tuple[list[np.ndarray], list[MixedCell]]:
    """A random lifting of the supports and its mixed cells (their volumes sum to the mixed
    volume)."""
    _check_supports(supports)
    lifting = random_liftings(supports, rng)
    return lifting, mixed_cells(supports, lifting, budget)


def stable_cells(supports, rng, budget: int | None = None):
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
        cells = mixed_cells(augmented, lifting, budget)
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
