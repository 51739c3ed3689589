"""Start systems ``G(X) = 0`` with known solutions, in homogeneous coordinates.

Coordinates follow :meth:`CompiledSystem.homogenize`: the ``n`` affine variables, then one
homogenizing coordinate per variable group.  Every start system offers

* ``n_paths`` — its number of solutions (the Bézout number it realizes);
* ``solutions(indices)`` — the start solutions with those path numbers, ``(len, n + k)``;
  path numbers are stable, so a task can be described by a range of integers;
* ``compiled()`` — ``G`` as a :class:`CompiledSystem` on the ``n + k`` homogeneous coordinates.

:class:`TotalDegreeStart` is ``x_i^{d_i} - x_0^{d_i}`` (Bézout number ``∏ d_i``);
:class:`MultiHomogeneousStart` is a product of random linear forms, one factor per unit of
degree in each group (the multi-homogeneous Bézout number, smaller when the variables fall into
groups, as in the multilocal event systems of the paper's App. A.2, B.2).
"""

from __future__ import annotations

from typing import Sequence

import numba
import numpy as np

from ...errors import InvalidInputError
from ..evaluation import CompiledSystem


def group_columns(groups: Sequence[Sequence[int]], n: int) -> list[np.ndarray]:
    """Homogeneous coordinates of each group: its variables, then its column ``n + g``."""
    return [np.array(list(g) + [n + j], dtype=np.int64) for j, g in enumerate(groups)]


def bezout_number(multidegrees: np.ndarray, sizes: Sequence[int]) -> int:
    """The multi-homogeneous Bézout number: the coefficient of ``∏ α_g^{|g|}`` in
    ``∏_i Σ_g D[i, g] α_g``, by a dynamic programme over the equations whose states are the
    groups' remaining sizes (at most ``∏ (|g| + 1)`` of them: 4096 for 12 singletons), compiled;
    in Python integers where the count could pass 2^62."""
    D = np.ascontiguousarray(multidegrees, dtype=np.int64).reshape(-1, len(sizes))
    sizes = np.asarray(sizes, dtype=np.int64)
    if len(D) != sizes.sum():
        return 0
    if np.prod(D.sum(axis=1), dtype=np.float64) < 2.0 ** 62:      # no count can overflow
        return int(_bezout_kernel(D, sizes))
    return _bezout_exact(D, tuple(int(k) for k in sizes))


@numba.njit(cache=True, nogil=True)
def _bezout_kernel(D, sizes):
    """:func:`bezout_number` in int64.  A state is the mixed-radix number of the remaining sizes;
    after ``i`` equations only the states of ``Σ_g left_g = n - i`` are reached, so each equation
    visits that level alone (``Σ_i C(12, i) = 4096`` visits in all for 12 singletons, not
    ``12 · 4096``), and moves each count one level down, in place."""
    m = sizes.size
    radix = np.empty(m, np.int64)
    total = 1
    for g in range(m):
        radix[g] = total
        total *= sizes[g] + 1
    digits = np.empty((total, m), np.int64)
    level = np.empty(total, np.int64)
    n = D.shape[0]
    starts = np.zeros(n + 2, np.int64)
    digit = np.zeros(m, np.int64)
    height = 0
    for state in range(total):          # an odometer: no division in the loop
        digits[state] = digit
        level[state] = height
        starts[height + 1] += 1
        g = 0
        while g < m and digit[g] == sizes[g]:
            height -= digit[g]
            digit[g] = 0
            g += 1
        if g < m:
            digit[g] += 1
            height += 1
    for h in range(n + 1):
        starts[h + 1] += starts[h]
    order = np.empty(total, np.int64)          # the states level by level (a counting sort)
    filled = starts[:-1].copy()
    for state in range(total):
        order[filled[level[state]]] = state
        filled[level[state]] += 1
    A = np.zeros(total, np.int64)
    A[total - 1] = 1                   # every group's whole size left
    for i in range(n):
        for k in range(starts[n - i], starts[n - i + 1]):
            state = order[k]
            ways = A[state]
            if ways == 0:
                continue
            A[state] = 0
            for g in range(m):
                if D[i, g] and digits[state, g]:
                    A[state - radix[g]] += ways * D[i, g]
    return A[0]


def _bezout_exact(D: np.ndarray, sizes: tuple) -> int:
    """:func:`bezout_number` in Python integers, the states in a dictionary."""
    counts = {sizes: 1}
    for row in D:
        after: dict = {}
        for left, ways in counts.items():
            for g, d in enumerate(row):
                if d and left[g]:
                    key = left[:g] + (left[g] - 1,) + left[g + 1:]
                    after[key] = after.get(key, 0) + ways * int(d)
        counts = after
    return counts.get((0,) * len(sizes), 0)


class TotalDegreeStart:
    """``G_i = x_i^{d_i} - h^{d_i}`` with ``h`` the single homogenizing coordinate (column ``n``).

    Solutions: ``h = 1``, ``x_i = exp(2πi k_i / d_i)``; path number ``p`` is the mixed-radix
    number with digits ``k_i`` (the first variable varies slowest).
    """

    def __init__(self, degrees: Sequence[int]):
        self.degrees = np.asarray(degrees, dtype=np.int64)
        if (self.degrees < 1).any():
            raise InvalidInputError("degrees: every equation needs degree >= 1")
        self.n = len(self.degrees)
        self.groups = [list(range(self.n))]
        self.n_paths = int(np.prod(self.degrees, dtype=object))

    def solutions(self, indices: np.ndarray) -> np.ndarray:
        indices = np.asarray(indices, dtype=np.int64)
        X = np.empty((len(indices), self.n + 1), dtype=np.complex128)
        rest = indices.copy()
        for i in range(self.n - 1, -1, -1):
            digit = rest % self.degrees[i]
            rest //= self.degrees[i]
            X[:, i] = np.exp(2j * np.pi * digit / self.degrees[i])
        X[:, self.n] = 1.0
        return X

    def compiled(self) -> CompiledSystem:
        n = self.n
        exps = np.zeros((2 * n, n + 1), dtype=np.int64)
        exps[0::2][np.arange(n), np.arange(n)] = self.degrees
        exps[1::2, n] = self.degrees
        coefs = np.tile([1.0 + 0j, -1.0 + 0j], n)
        return CompiledSystem(exps, coefs, np.arange(0, 2 * n + 1, 2, dtype=np.int64), n + 1)


class MultiHomogeneousStart:
    """Linear-product start system for a variable partition (multi-homogeneous Bézout count).

    Equation ``i`` becomes ``∏_g ∏_{l < D[i,g]} L_{igl}(X_g)`` where ``X_g`` are the coordinates
    of group ``g`` with its homogenizing coordinate and ``L`` are random complex linear forms.
    A start solution picks, for each equation, one group ``g`` and one factor ``l`` so that
    every group is picked exactly ``|g|`` times; each group's picks then form a linear system.

    Args:
        groups: a partition of the variable indices ``0..n-1``.
        multidegrees: ``(n, k)`` degree of each equation in each group.
        rng: the generator of the random linear forms.
    """

    def __init__(self, groups: Sequence[Sequence[int]], multidegrees: np.ndarray, rng: np.random.Generator):
        self.groups = [list(g) for g in groups]
        self.n = sum(len(g) for g in self.groups)
        self.D = np.asarray(multidegrees, dtype=np.int64)
        k = len(self.groups)
        # coordinates of group g in the homogeneous vector: its variables, then column n + g
        self.columns = group_columns(self.groups, self.n)
        self.forms = [
            [rng.normal(size=(self.D[i, g], len(self.groups[g]) + 1))
             + 1j * rng.normal(size=(self.D[i, g], len(self.groups[g]) + 1)) for g in range(k)]
            for i in range(self.n)]
        self._choices = self._enumerate_choices()
        self.n_paths = len(self._choices)

    def _enumerate_choices(self) -> list[tuple[tuple[int, int], ...]]:
        """Every (group, factor) pick per equation with group ``g`` picked ``|g|`` times, in
        lexicographic order (only feasible partial picks are extended)."""
        sizes = [len(g) for g in self.groups]
        choices = []

        def extend(i, left, picked):
            if i == self.n:
                choices.append(tuple(picked))
                return
            for g in range(len(sizes)):
                if left[g] and self.D[i, g]:
                    left[g] -= 1
                    for factor in range(self.D[i, g]):
                        extend(i + 1, left, picked + [(g, factor)])
                    left[g] += 1

        extend(0, list(sizes), [])
        return choices

    def solutions(self, indices: np.ndarray) -> np.ndarray:
        X = np.empty((len(indices), self.n + len(self.groups)), dtype=np.complex128)
        for row, p in enumerate(np.asarray(indices, dtype=np.int64)):
            choice = self._choices[p]
            for g, cols in enumerate(self.columns):
                rows = [self.forms[i][g][l] for i, (gi, l) in enumerate(choice) if gi == g]
                # the picked forms vanish; the homogenizing coordinate is fixed to 1
                A = np.array(rows).reshape(len(rows), len(cols))
                x = np.linalg.solve(A[:, :-1], -A[:, -1])
                X[row, cols[:-1]] = x
                X[row, cols[-1]] = 1.0
        return X

    def product_forms(self) -> tuple[np.ndarray, np.ndarray]:
        """The linear forms as rows over all ``n + k`` coordinates: ``forms (n, F, n + k)`` (zero
        padded) and ``counts (n,)``, so that ``G_i = ∏_{f < counts[i]} forms[i, f] · X``."""
        N = self.n + len(self.groups)
        counts = self.D.sum(axis=1)
        forms = np.zeros((self.n, max(int(counts.max()), 1), N), dtype=np.complex128)
        for i in range(self.n):
            f = 0
            for g, cols in enumerate(self.columns):
                for form in self.forms[i][g]:
                    forms[i, f, cols] = form
                    f += 1
        return forms, counts

    def compiled(self) -> CompiledSystem:
        """The products of linear forms expanded into monomials of the homogeneous coordinates."""
        N = self.n + len(self.groups)
        exps, coefs, starts = [], [], [0]
        for i in range(self.n):
            poly = {(0,) * N: 1.0 + 0j}
            for g, cols in enumerate(self.columns):
                for form in self.forms[i][g]:
                    product: dict = {}
                    for monom, c in poly.items():
                        for col, a in zip(cols, form):
                            key = list(monom)
                            key[col] += 1
                            key = tuple(key)
                            product[key] = product.get(key, 0) + c * a
                    poly = product
            for monom in sorted(poly):
                exps.append(monom)
                coefs.append(poly[monom])
            starts.append(len(coefs))
        return CompiledSystem(np.array(exps, dtype=np.int64), np.array(coefs, dtype=np.complex128),
                              np.array(starts, dtype=np.int64), N)
