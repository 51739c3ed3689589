"""Exact ray casting: the real roots ``t`` of the univariate ``F(X + tV)`` (the design's visibility test).

The coefficients ``c_k(X, V)`` of ``F(X + tV) = Σ_k c_k t^k`` are compiled once per surface; the
roots of many lines at once are the eigenvalues of their companion matrices, in one batched call.
For a surface proved bounded, a root whose point lies outside the box that surely contains the
surface is round-off of a nearly vanishing leading coefficient (a line almost along a direction
where the leading form vanishes, as for a semidefinite one), not a hit, and is dropped.
"""

from __future__ import annotations

import weakref

import numpy as np
import sympy

from .implicit import XYZ

V_SYMBOLS = sympy.symbols("a b c")     # a direction V of the line X + tV
REAL_TOL = 1e-8     # relative imaginary part under which a root is real
BOX_PAD = 1e-6      # hits this far outside a bounded surface's box (relative to its size) are kept


def line_coefficients(F, X=XYZ, V=V_SYMBOLS) -> list:
    """``c_0, ..., c_d`` of ``F(X + sV) = Σ c_k s^k``: ``c_k = D^k F(X)[V]^k / k!``."""
    s = sympy.Symbol("_s")
    f = sympy.Poly(sympy.expand(F.subs({x: x + s * v for x, v in zip(X, V)}, simultaneous=True)), s)
    return [sympy.expand(f.coeff_monomial(s ** k)) for k in range(f.degree() + 1)]


class RayCaster:
    """Intersections of lines with the surface ``F = 0``."""

    def __init__(self, surface):
        coefficients = line_coefficients(surface.F)
        self.degree = len(coefficients) - 1
        self._c = sympy.lambdify(list(XYZ) + list(V_SYMBOLS), coefficients, "numpy")
        self._box = None
        if getattr(surface, "bounded", False):
            lo, hi = surface.box
            pad = BOX_PAD * float(np.max(hi - lo))
            self._box = (lo - pad, hi + pad)

    def coefficients(self, X: np.ndarray, V: np.ndarray) -> np.ndarray:
        """``(K, d + 1)`` coefficients ``c_0..c_d`` of the lines ``X[k] + t V[k]``."""
        X, V = np.broadcast_arrays(np.atleast_2d(np.asarray(X, float)), np.atleast_2d(np.asarray(V, float)))
        cols = self._c(*X.T, *V.T)
        return np.stack([np.broadcast_to(np.asarray(c, dtype=float), (len(X),)) for c in cols], axis=1)

    def hits(self, X: np.ndarray, V: np.ndarray) -> list[np.ndarray]:
        """The sorted real roots ``t`` of ``F(X[k] + t V[k])``, line by line."""
        return [r[~np.isnan(r)] for r in self.roots(X, V)]

    def roots(self, X: np.ndarray, V: np.ndarray) -> np.ndarray:
        """``(K, d)`` the real roots ``t`` of ``F(X[k] + t V[k])`` in increasing order, each row
        padded with NaN: ``roots[:, 0]`` is where a ray along ``+V`` first meets the surface
        (NaN where it misses)."""
        X, V = np.broadcast_arrays(np.atleast_2d(np.asarray(X, float)), np.atleast_2d(np.asarray(V, float)))
        return self.real_roots(X, V, polynomial_roots(self.coefficients(X, V)))

    def real_roots(self, X: np.ndarray, V: np.ndarray, r: np.ndarray) -> np.ndarray:
        """The real ones of the complex roots ``r`` ``(K, d)`` of the lines ``X + tV`` that are
        hits, sorted and padded with NaN (as :meth:`roots` gives them)."""
        t = np.where(np.abs(r.imag) <= REAL_TOL * (1 + np.abs(r)), r.real, np.nan)
        return np.sort(self.in_box(X, V, t), axis=1)

    def in_box(self, X: np.ndarray, V: np.ndarray, t: np.ndarray) -> np.ndarray:
        """The parameters ``t`` ``(K, m)`` of points on the lines ``X + tV``, NaN where the point
        lies outside a bounded surface's box (round-off of a nearly vanishing leading
        coefficient, not a hit)."""
        return t if self._box is None else within(X, V, t, self._box)


def polynomial_roots(C: np.ndarray) -> np.ndarray:
    """``(K, m - 1)`` the complex roots of ``Σ_k C[i, k] t^k``, row by row, padded with NaN.
    The leading coefficient may vanish (a line along an asymptotic direction at infinity): a
    row's degree is that of its highest coefficient above round-off.  The roots of many rows
    are the eigenvalues of their companion matrices, in one batched call per degree."""
    C = np.atleast_2d(np.asarray(C, float))
    K, m = C.shape
    out = np.full((K, max(m - 1, 0)), np.nan, dtype=complex)
    if m < 2:
        return out
    scale = np.maximum(np.abs(C).max(axis=1), 1e-300)
    significant = np.abs(C[:, 1:]) > 1e-13 * scale[:, None]
    degree = np.where(significant.any(axis=1), m - 1 - np.argmax(significant[:, ::-1], axis=1), 0)
    for d in np.unique(degree):
        rows = np.flatnonzero(degree == d)
        if d == 0:
            continue
        lead = C[rows, d]
        companion = np.zeros((len(rows), d, d))
        companion[:, 0, :] = -C[rows, d - 1::-1][:, :d] / lead[:, None]
        if d > 1:
            companion[:, np.arange(1, d), np.arange(d - 1)] = 1.0
        out[rows, :d] = np.linalg.eigvals(companion)
    return out


_CASTERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def ray_caster(surface) -> RayCaster:
    """The :class:`RayCaster` of ``surface``, built once per surface object (its line
    coefficients are a sympy expansion, a tenth of a second for a quartic)."""
    caster = _CASTERS.get(surface)
    if caster is None:
        caster = _CASTERS.setdefault(surface, RayCaster(surface))
    return caster


def within(X: np.ndarray, V: np.ndarray, t: np.ndarray, box) -> np.ndarray:
    """The roots ``t`` ``(K, d)`` of the lines ``X + tV`` (``(K, 3)`` each) with NaN for those
    whose points lie outside ``box = (lo, hi)``."""
    P = X[:, None, :] + t[:, :, None] * V[:, None, :]
    return np.where(((P >= box[0]) & (P <= box[1])).all(axis=2), t, np.nan)
