"""Certified real points: Krawczyk's test on a small box around each numerical solution.

For a square system ``f`` with real coefficients, a real point ``y`` and the box
``X = y + [-r, r]``, Krawczyk's operator

    K(X) = y - Y f(y) + (I - Y J(X)) (X - y),      Y ≈ J(y)^-1,

evaluated in interval arithmetic, lies inside ``X`` only if ``X`` holds exactly one zero of ``f``,
and that zero is real since the box is (Krawczyk 1969; Moore 1977).  The interval values are
rigorous: every term's range over the box is bounded, and each sum is widened by the a-priori
bound ``γ_k Σ |terms|`` of floating-point rounding (``γ_k = k u / (1 - k u)``, Higham, Thm. 3.1).
A point that no radius certifies — singular, or not a zero at all — is reported uncertified.
"""

from __future__ import annotations

import numpy as np

from .evaluation import CompiledSystem

UNIT = np.finfo(float).eps / 2
# box half-widths tried, relative to 1 + |y|, half a decade apart: the box must be wide enough
# for the rounding of the residual, times |J^-1|, and narrow enough for the Jacobian's variation
# over it, times |J^-1|, to contract; at a critical point of condition 2e6 on a generic quartic's
# parabolic curve only 1e-9 to 3e-9 does both (a ladder of whole decades skipped it)
RADII = tuple(10.0 ** np.arange(-10, -5.75, 0.5))


def _gamma(k) -> np.ndarray:
    k = np.asarray(k, dtype=float)
    return k * UNIT / (1 - k * UNIT)


def _power(lo, hi, k):
    """The range of ``x^k`` over ``[lo, hi]`` (elementwise, ``k >= 0`` integers)."""
    a, b = lo ** k, hi ** k
    even = (k % 2 == 0) & (k > 0)
    low = np.where(even & (lo <= 0) & (hi >= 0), 0.0, np.minimum(a, b))
    return low, np.maximum(a, b)


class IntervalSystem:
    """Rigorous ranges of the values and the Jacobian of a real square system over boxes."""

    def __init__(self, compiled: CompiledSystem):
        self.n = compiled.n_variables
        self.exponents = compiled.exponents[:, :self.n]
        self.coefficients = compiled.coefficients.real
        self.equation = np.repeat(np.arange(compiled.n_equations), np.diff(compiled.equation_starts))
        self.n_equations = compiled.n_equations
        # the Jacobian's terms: d/dx_j of c x^e is (c e_j) x^(e - e_j)
        t, j = np.nonzero(self.exponents)
        self.d_term, self.d_var = t, j
        self.d_coefficients = self.coefficients[t] * self.exponents[t, j]
        self.d_exponents = self.exponents[t].copy()
        self.d_exponents[np.arange(len(t)), j] -= 1
        self.ops = int(self.exponents.sum(axis=1).max(initial=0)) + 2 + int(np.bincount(self.equation).max())

    def _terms(self, lo, hi, exponents, coefficients):
        """Ranges ``(P, T)`` of ``c x^e`` over the boxes ``[lo, hi] (P, n)``."""
        tlo = np.broadcast_to(coefficients, (len(lo), len(coefficients))).copy()
        thi = tlo.copy()
        for j in range(self.n):
            k = exponents[:, j]
            if not k.any():
                continue
            plo, phi = _power(lo[:, j, None], hi[:, j, None], k[None, :])
            products = np.stack([tlo * plo, tlo * phi, thi * plo, thi * phi])
            tlo, thi = products.min(axis=0), products.max(axis=0)
        return tlo, thi

    def _sums(self, tlo, thi, rows, size):
        """Ranges of the sums of the terms by ``rows``, widened by twice the rounding bound."""
        sums = []
        for terms in (tlo, thi, np.maximum(np.abs(tlo), np.abs(thi))):
            total = np.zeros((size, len(tlo)))
            np.add.at(total, rows, terms.T)
            sums.append(total.T)
        lo, hi, mag = sums
        slack = 2 * _gamma(self.ops) * mag
        return lo - slack, hi + slack

    def values(self, lo, hi):
        """Ranges of ``f`` over the boxes: ``(P, N)`` lower and upper bounds."""
        tlo, thi = self._terms(lo, hi, self.exponents, self.coefficients)
        return self._sums(tlo, thi, self.equation, self.n_equations)

    def jacobian(self, lo, hi):
        """Ranges of ``J`` over the boxes: ``(P, N, n)`` lower and upper bounds."""
        tlo, thi = self._terms(lo, hi, self.d_exponents, self.d_coefficients)
        rows = self.equation[self.d_term] * self.n + self.d_var
        jlo, jhi = self._sums(tlo, thi, rows, self.n_equations * self.n)
        shape = (len(lo), self.n_equations, self.n)
        return jlo.reshape(shape), jhi.reshape(shape)


def krawczyk(system: IntervalSystem, y: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Whether Krawczyk's operator maps each box ``y ± r`` (``(P, n)`` each) into its interior."""
    flo, fhi = system.values(y, y)
    jlo, jhi = system.jacobian(y - r, y + r)
    jmid, jrad = (jlo + jhi) / 2, (jhi - jlo) / 2
    ok = np.zeros(len(y), dtype=bool)
    for k in range(len(y)):
        try:
            Y = np.linalg.inv(jmid[k])
        except np.linalg.LinAlgError:
            continue
        if not np.isfinite(Y).all():
            continue
        fmid, frad = (flo[k] + fhi[k]) / 2, (fhi[k] - flo[k]) / 2
        n = system.n
        M = np.eye(n) - Y @ jmid[k]
        # every product's rounding: γ_n times the magnitudes
        Mrad = np.abs(Y) @ jrad[k] + _gamma(n + 2) * (np.eye(n) + np.abs(Y) @ np.abs(jmid[k]))
        step = Y @ fmid
        step_rad = np.abs(Y) @ frad + _gamma(n + 2) * (np.abs(Y) @ np.abs(fmid))
        reach = np.abs(step) + step_rad + (np.abs(M) + Mrad) @ r[k]
        ok[k] = bool((reach * (1 + 4 * UNIT) < r[k]).all())
    return ok


def certify(compiled: CompiledSystem, points: np.ndarray) -> np.ndarray:
    """Which rows of ``points`` (real) are proved to be the only zero of the square real system
    ``compiled`` in a small box around them (some radius of :data:`RADII`)."""
    points = np.asarray(points, dtype=float).reshape(-1, compiled.n_variables)
    if np.abs(compiled.coefficients.imag).max(initial=0) > 0:
        return np.zeros(len(points), dtype=bool)        # complex coefficients: no real certificate
    system = IntervalSystem(compiled)
    proved = np.zeros(len(points), dtype=bool)
    scale = 1 + np.abs(points).max(axis=1, initial=0)[:, None]
    for radius in RADII:
        todo = np.flatnonzero(~proved & np.isfinite(points).all(axis=1))
        if not len(todo):
            break
        r = np.broadcast_to(radius * scale[todo], (len(todo), compiled.n_variables)).copy()
        proved[todo] = krawczyk(system, points[todo], r)
    return proved


def with_hyperplane(compiled: CompiledSystem, j: int, c: float) -> CompiledSystem:
    """``compiled`` with the equation ``X_j - c = 0`` appended."""
    m = compiled.n_columns
    rows = np.zeros((2, m), dtype=compiled.exponents.dtype)
    rows[0, j] = 1
    return CompiledSystem(np.vstack([compiled.exponents, rows]),
                          np.concatenate([compiled.coefficients, [1.0, -float(c)]]).astype(np.complex128),
                          np.concatenate([compiled.equation_starts, [compiled.equation_starts[-1] + 2]]),
                          compiled.n_variables)
