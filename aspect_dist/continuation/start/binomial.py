"""Binomial systems ``y^{v_i} = r_i`` (``i = 1..n``), solved exactly: the start systems of the
polyhedral homotopy, one per mixed cell.

With ``V`` the integer matrix of rows ``v_i`` and a unimodular ``W`` that brings it to lower
triangular (column Hermite) form ``L = V W``, the monomial change of variables ``y = z^W``
turns the system into ``z^L = r``: ``z_1^{L_11} = r_1``, then ``z_2^{L_22} = r_2 / z_1^{L_21}``
and so on — ``|det V| = ∏ L_ii`` solutions, numbered in mixed radix by the root of unity each
step takes.  Everything runs on logarithms (``log y = W log z``), so that large exponents
neither overflow nor lose the branches.
"""

from __future__ import annotations

import numpy as np


def column_hermite(V) -> tuple[list[list[int]], list[list[int]]]:
    """``(L, W)`` with ``L = V W`` lower triangular, positive diagonal, ``W`` unimodular (exact
    integer arithmetic; extended Euclid on columns)."""
    n = len(V)
    L = [[int(x) for x in row] for row in V]
    W = [[int(i == j) for j in range(n)] for i in range(n)]

    def combine(j, k, a, b, c, d):           # columns (j, k) <- (a j + b k, c j + d k)
        for M in (L, W):
            for row in M:
                row[j], row[k] = a * row[j] + b * row[k], c * row[j] + d * row[k]

    for i in range(n):
        for k in range(i + 1, n):
            x, y = L[i][i], L[i][k]
            if y == 0:
                continue
            g, s, t = _extended_gcd(x, y)
            combine(i, k, s, t, -y // g, x // g)   # determinant s x / g + t y / g = 1
        if L[i][i] == 0:
            raise ValueError("binomial system: the exponent matrix is singular")
        if L[i][i] < 0:
            for M in (L, W):
                for row in M:
                    row[i] = -row[i]
    return L, W


def _extended_gcd(a: int, b: int) -> tuple[int, int, int]:
    """``(g, s, t)`` with ``s a + t b = g = gcd(a, b) > 0``."""
    old_r, r, old_s, s, old_t, t = a, b, 1, 0, 0, 1
    while r:
        q = old_r // r
        old_r, r = r, old_r - q * r
        old_s, s = s, old_s - q * s
        old_t, t = t, old_t - q * t
    if old_r < 0:
        old_r, old_s, old_t = -old_r, -old_s, -old_t
    return old_r, old_s, old_t


class BinomialSystem:
    """All ``|det V|`` solutions of ``y^{V[i]} = r[i]`` in the torus.

    Args:
        V: ``(n, n)`` integer exponent matrix, nonsingular.
        r: ``(n,)`` nonzero complex right-hand sides.
    """

    def __init__(self, V, r):
        self.L, self.W = column_hermite(np.asarray(V, dtype=np.int64).tolist())
        self.log_r = np.log(np.asarray(r, dtype=np.complex128))
        self.radix = [self.L[i][i] for i in range(len(self.L))]
        self.count = int(np.prod(self.radix, dtype=object))

    def solutions(self, indices=None) -> np.ndarray:
        """The solutions with the given numbers (default all), ``(len, n)``."""
        n = len(self.radix)
        k = np.arange(self.count) if indices is None else np.asarray(indices, dtype=np.int64)
        digits = np.empty((len(k), n), dtype=np.int64)
        rest = k.copy()
        for i in range(n - 1, -1, -1):
            digits[:, i] = rest % self.radix[i]
            rest //= self.radix[i]
        log_z = np.empty((len(k), n), dtype=np.complex128)
        for i in range(n):
            known = _combination(log_z, self.L[i][:i])
            log_z[:, i] = (self.log_r[i] - known + 2j * np.pi * digits[:, i]) / self.L[i][i]
        return np.exp(np.stack([_combination(log_z, row) for row in self.W], axis=1))


def _combination(columns: np.ndarray, weights) -> np.ndarray:
    """``Σ_j weights[j] columns[:, j]``, summed in order, row by row: unlike a matrix product
    (whose BLAS kernel blocks by the number of rows), a row's value never depends on the other
    rows, so that a path's start point does not depend on the paths it is computed beside."""
    total = np.zeros(len(columns), dtype=np.complex128)
    for j, w in enumerate(weights):
        if w:
            total = total + float(w) * columns[:, j]
    return total
