"""Batched evaluation of a polynomial system and its Jacobian.

A :class:`CompiledSystem` is a sparse list of terms: integer exponents ``(T, m)``, complex
coefficients ``(T,)`` and, for each equation, the range of its terms.  It carries no Python
callables, so it pickles and travels as msgpack.  Evaluation runs a numba kernel over the batch, ``LANES``
points at a time with real and imaginary parts apart, so that the inner loops vectorize; each
term is a product of factors ``x_j^e`` and prefix and suffix products give every partial
derivative of the term without division (exact at coordinates equal to zero).
:func:`evaluate_numpy` is the same computation in vectorized numpy, kept as the independent check
of the kernel and as the baseline it is measured against (``benchmarks/bench_evaluation.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numba
import numpy as np

from .plain import pack_array, unpack_array

LANES = 32  # points evaluated together: the inner loops run over them and vectorize (SIMD)


@numba.njit(cache=True, nogil=True)
def evaluate_block(Yr, Yi, L, eq_starts, cr, ci, fac_starts, fac_vars, fac_exps, col_deg, ws):
    """``F`` and ``J = dF/dY`` at the ``L`` points ``Yr + i Yi`` (``(m, LANES)``) into ``ws``.

    Real and imaginary parts are kept apart so that every inner loop is a plain float loop
    over the lanes.  Each term ``c ∏ y_v^e`` is accumulated as prefix products ``pre``; a sweep
    back with the suffix product ``s`` gives each partial derivative without division.
    """
    pwr, pwi, prer, prei, sr, si, Fr, Fi, Jr, Ji = ws
    m = Yr.shape[0]
    for j in range(m):
        for l in range(L):
            pwr[j, 0, l] = 1.0
            pwi[j, 0, l] = 0.0
        for e in range(1, col_deg[j] + 1):
            for l in range(L):
                a = pwr[j, e - 1, l]
                b = pwi[j, e - 1, l]
                pwr[j, e, l] = a * Yr[j, l] - b * Yi[j, l]
                pwi[j, e, l] = a * Yi[j, l] + b * Yr[j, l]
    for i in range(eq_starts.size - 1):
        for l in range(L):
            Fr[i, l] = 0.0
            Fi[i, l] = 0.0
        for j in range(m):
            for l in range(L):
                Jr[i, j, l] = 0.0
                Ji[i, j, l] = 0.0
        for t in range(eq_starts[i], eq_starts[i + 1]):
            k0 = fac_starts[t]
            nf = fac_starts[t + 1] - k0
            for l in range(L):
                prer[0, l] = cr[t]
                prei[0, l] = ci[t]
            for q in range(nf):
                v = fac_vars[k0 + q]
                e = fac_exps[k0 + q]
                for l in range(L):
                    a, b = prer[q, l], prei[q, l]
                    c, d = pwr[v, e, l], pwi[v, e, l]
                    prer[q + 1, l] = a * c - b * d
                    prei[q + 1, l] = a * d + b * c
            for l in range(L):
                Fr[i, l] += prer[nf, l]
                Fi[i, l] += prei[nf, l]
                sr[l] = 1.0
                si[l] = 0.0
            for q in range(nf - 1, -1, -1):
                v = fac_vars[k0 + q]
                e = fac_exps[k0 + q]
                if e == 1:
                    for l in range(L):
                        a, b, c, d = prer[q, l], prei[q, l], sr[l], si[l]
                        Jr[i, v, l] += a * c - b * d
                        Ji[i, v, l] += a * d + b * c
                        yr, yi = Yr[v, l], Yi[v, l]
                        sr[l] = c * yr - d * yi
                        si[l] = c * yi + d * yr
                else:
                    for l in range(L):
                        a, b, c, d = prer[q, l], prei[q, l], sr[l], si[l]
                        gr, gi = a * c - b * d, a * d + b * c
                        hr, hi = e * pwr[v, e - 1, l], e * pwi[v, e - 1, l]
                        Jr[i, v, l] += gr * hr - gi * hi
                        Ji[i, v, l] += gr * hi + gi * hr
                        pr, pi = pwr[v, e, l], pwi[v, e, l]
                        sr[l] = c * pr - d * pi
                        si[l] = c * pi + d * pr


@numba.njit(cache=True, nogil=True)
def workspace(n, m, fac_starts, col_deg):
    """Scratch arrays of :func:`evaluate_block` for ``n`` equations in ``m`` columns."""
    K = 1
    for t in range(fac_starts.size - 1):
        K = max(K, fac_starts[t + 1] - fac_starts[t])
    D = col_deg.max() + 1
    return (np.empty((m, D, LANES)), np.empty((m, D, LANES)), np.empty((K + 1, LANES)),
            np.empty((K + 1, LANES)), np.empty(LANES), np.empty(LANES), np.empty((n, LANES)),
            np.empty((n, LANES)), np.empty((n, m, LANES)), np.empty((n, m, LANES)))


@numba.njit(cache=True, nogil=True)
def _evaluate_kernel(Y, eq_starts, coefs, fac_starts, fac_vars, fac_exps, col_deg, F, J):
    B, m = Y.shape
    n = eq_starts.size - 1
    ws = workspace(n, m, fac_starts, col_deg)
    Fr, Fi, Jr, Ji = ws[6], ws[7], ws[8], ws[9]
    cr, ci = coefs.real.copy(), coefs.imag.copy()
    Yr, Yi = np.empty((m, LANES)), np.empty((m, LANES))
    for b0 in range(0, B, LANES):
        L = min(LANES, B - b0)
        Yr[:, :] = 0.0
        Yi[:, :] = 0.0
        for l in range(L):
            for j in range(m):
                Yr[j, l] = Y[b0 + l, j].real
                Yi[j, l] = Y[b0 + l, j].imag
        # always the full block: every point goes through the same (vectorized) instructions,
        # so its value does not depend on its position in the batch
        evaluate_block(Yr, Yi, LANES, eq_starts, cr, ci, fac_starts, fac_vars, fac_exps, col_deg, ws)
        for l in range(L):
            for i in range(n):
                F[b0 + l, i] = complex(Fr[i, l], Fi[i, l])
                for j in range(m):
                    J[b0 + l, i, j] = complex(Jr[i, j, l], Ji[i, j, l])


@dataclass(frozen=True)
class CompiledSystem:
    """Equations as term arrays; columns ``0..n_variables-1`` are variables, the rest parameters.

    Attributes:
        exponents: ``(T, m)`` int64, the exponent of each column in each term.
        coefficients: ``(T,)`` complex128.
        equation_starts: ``(N + 1,)`` int64; equation ``i`` owns terms ``starts[i]:starts[i+1]``.
        n_variables: how many leading columns are variables (the others are parameters).
    """

    exponents: np.ndarray
    coefficients: np.ndarray
    equation_starts: np.ndarray
    n_variables: int
    _factors: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        nonzero_t, nonzero_j = np.nonzero(self.exponents)
        counts = np.bincount(nonzero_t, minlength=len(self.coefficients))
        fac_starts = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        fac_exps = self.exponents[nonzero_t, nonzero_j].astype(np.int64)
        col_deg = self.exponents.max(axis=0) if self.exponents.size else np.zeros(self.exponents.shape[1])
        object.__setattr__(self, "_factors", (fac_starts, nonzero_j.astype(np.int64), fac_exps, col_deg.astype(np.int64)))

    @property
    def n_equations(self) -> int:
        return len(self.equation_starts) - 1

    @property
    def n_columns(self) -> int:
        return self.exponents.shape[1]

    def degrees(self, columns: Sequence[int] | None = None) -> np.ndarray:
        """Degree of each equation in the given columns (default: the variables)."""
        cols = list(range(self.n_variables)) if columns is None else list(columns)
        term_deg = self.exponents[:, cols].sum(axis=1)
        return np.array([term_deg[a:b].max() for a, b in zip(self.equation_starts[:-1], self.equation_starts[1:])])

    @property
    def kernel_arrays(self) -> tuple:
        """The arrays the numba kernels take, in their order."""
        return (self.equation_starts, self.coefficients) + self._factors

    def evaluate(self, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Values ``F (B, N)`` and Jacobian ``J (B, N, m)`` at the points ``Y (B, m)`` (complex)."""
        Y = np.ascontiguousarray(Y, dtype=np.complex128)
        B = Y.shape[0]
        F = np.empty((B, self.n_equations), dtype=np.complex128)
        J = np.empty((B, self.n_equations, self.n_columns), dtype=np.complex128)
        _evaluate_kernel(Y, *self.kernel_arrays, F, J)
        return F, J

    def absolute(self) -> "CompiledSystem":
        """The same terms with coefficients ``|c|``: evaluated at ``|x|`` it bounds ``|F(x)|``."""
        return CompiledSystem(self.exponents, np.abs(self.coefficients).astype(np.complex128),
                              self.equation_starts, self.n_variables)

    def normalized(self) -> "CompiledSystem":
        """Each equation divided by its largest coefficient's modulus: the same zeros, on the
        scale of a start system's equations.  A target of coefficients 1e12 joined to a start of
        coefficients 1 by the γ trick is the start system for all of ``t`` but a sliver next to
        1, and its paths fail there."""
        largest = np.maximum.reduceat(np.abs(self.coefficients), self.equation_starts[:-1])
        scale = np.repeat(np.where(largest > 0, largest, 1.0), np.diff(self.equation_starts))
        return CompiledSystem(self.exponents, self.coefficients / scale, self.equation_starts, self.n_variables)

    def substitute(self, columns: Sequence[int], values: Sequence[complex]) -> "CompiledSystem":
        """Fix the given (parameter) columns to values; they are removed from the system."""
        cols = list(columns)
        keep = [j for j in range(self.n_columns) if j not in cols]
        factor = np.prod(np.asarray(values, dtype=np.complex128)[None, :] ** self.exponents[:, cols], axis=1)
        return CompiledSystem(self.exponents[:, keep].copy(), self.coefficients * factor,
                              self.equation_starts.copy(), self.n_variables)

    def homogenize(self, groups: Sequence[Sequence[int]]) -> "CompiledSystem":
        """Multi-homogenize: one new variable per group, appended after the variables.

        Group ``g`` gets the column ``n_variables + g``; in equation ``i`` every term is
        multiplied by that column to the power ``deg_g(P_i) - deg_g(term)``.  The parameters
        (if any) stay the last columns and are not homogenized.
        """
        n, k = self.n_variables, len(groups)
        exps = self.exponents
        new = np.zeros((exps.shape[0], exps.shape[1] + k), dtype=np.int64)
        new[:, :n] = exps[:, :n]
        new[:, n + k:] = exps[:, n:]
        eq_of_term = np.repeat(np.arange(self.n_equations), np.diff(self.equation_starts))
        for g, group in enumerate(groups):
            term_deg = exps[:, list(group)].sum(axis=1)
            eq_deg = np.maximum.reduceat(term_deg, self.equation_starts[:-1])
            new[:, n + g] = eq_deg[eq_of_term] - term_deg
        return CompiledSystem(new, self.coefficients.copy(), self.equation_starts.copy(), n + k)

    def to_dict(self) -> dict:
        """Plain data (see :mod:`.plain`) for msgpack transport."""
        return {"exponents": pack_array(self.exponents), "coefficients": pack_array(self.coefficients),
                "equation_starts": pack_array(self.equation_starts), "n_variables": self.n_variables}

    @classmethod
    def from_dict(cls, d: dict) -> "CompiledSystem":
        return cls(unpack_array(d["exponents"]), unpack_array(d["coefficients"]),
                   unpack_array(d["equation_starts"]), int(d["n_variables"]))


def evaluate_numpy(system: CompiledSystem, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vectorized-numpy evaluation of ``F`` and ``J``, the reference for the compiled kernel."""
    Y = np.asarray(Y, dtype=np.complex128)
    exps, coefs = system.exponents, system.coefficients
    eq_of_term = np.repeat(np.arange(system.n_equations), np.diff(system.equation_starts))
    powers = Y[:, None, :] ** exps[None, :, :]                      # (B, T, m)
    terms = coefs * np.prod(powers, axis=2)                         # (B, T)
    F = np.zeros((Y.shape[0], system.n_equations), dtype=np.complex128)
    np.add.at(F.T, eq_of_term, terms.T)
    J = np.zeros((Y.shape[0], system.n_equations, system.n_columns), dtype=np.complex128)
    for j in range(system.n_columns):
        has = exps[:, j] > 0
        if not has.any():
            continue
        lowered = exps[has].copy()
        lowered[:, j] -= 1
        d_terms = coefs[has] * exps[has, j] * np.prod(Y[:, None, :] ** lowered[None], axis=2)
        np.add.at(J[:, :, j].T, eq_of_term[has], d_terms.T)
    return F, J
