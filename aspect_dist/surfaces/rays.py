"""Exact ray casting: the real roots ``t`` of the univariate ``F(X + tV)`` (the design's visibility test).

The coefficients ``c_k(X, V)`` of ``F(X + tV) = Σ_k c_k t^k`` are compiled once per surface; the
roots of many lines at once come from one compiled loop, the companion matrices' eigenvalues
where it does not converge.
For a surface proved bounded, a root whose point lies outside the box that surely contains the
surface is round-off of a nearly vanishing leading coefficient (a line almost along a direction
where the leading form vanishes, as for a semidefinite one), not a hit, and is dropped.
"""

from __future__ import annotations

import weakref

import numba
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
        self._c = sympy.lambdify(list(XYZ) + list(V_SYMBOLS), [sympy.horner(c) for c in coefficients], "numpy")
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
    row's degree is that of its highest coefficient above round-off.  The roots of all rows
    are found at once by a compiled simultaneous iteration (:func:`_aberth_kernel`), a pair
    within round-off of a real double root (a tangent line of sight) made that root
    (:func:`_real_double_roots`); the rows where it has not converged (none of 2.2 million
    random lines through the built-ins) get the eigenvalues of their companion matrices
    instead, as every row does in :func:`companion_roots`."""
    C = np.atleast_2d(np.asarray(C, float))
    K, m = C.shape
    out = np.full((K, max(m - 1, 0)), np.nan, dtype=complex)
    if m < 2 or K == 0:
        return out
    degree = _degrees(C)
    converged = _aberth_kernel(np.ascontiguousarray(C), degree, out)
    if not converged.all():
        rows = np.flatnonzero(~converged)
        out[rows] = companion_roots(C[rows])
    return out


def companion_roots(C: np.ndarray) -> np.ndarray:
    """:func:`polynomial_roots` as the eigenvalues of the rows' companion matrices, in one
    batched call per degree (backward stable, and four times slower)."""
    C = np.atleast_2d(np.asarray(C, float))
    K, m = C.shape
    out = np.full((K, max(m - 1, 0)), np.nan, dtype=complex)
    if m < 2:
        return out
    degree = _degrees(C)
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


def _degrees(C: np.ndarray) -> np.ndarray:
    """Each row's degree: that of its highest coefficient above round-off of the largest."""
    scale = np.maximum(np.abs(C).max(axis=1), 1e-300)
    significant = np.abs(C[:, 1:]) > 1e-13 * scale[:, None]
    return np.where(significant.any(axis=1), C.shape[1] - 1 - np.argmax(significant[:, ::-1], axis=1), 0)


ABERTH_ITERATIONS = 200     # a row not converged after these goes to the companion matrix
PAIR = 1e-6                 # root estimates closer than this (relative) may be one real double root
EPS = float(np.finfo(float).eps)


@numba.njit(cache=True, nogil=True, inline="always")
def _horner(a, size_of, d, z):
    """The monic ``p(z) = z^d + Σ_{k<d} a_k z^k``, ``p'(z)`` and ``Σ |a_k| |z|^k`` (the
    round-off scale of evaluating ``p`` at ``z``), by Horner's rule."""
    p = 1.0 + 0.0j
    dp = 0.0j
    size = 1.0
    r = abs(z)
    for k in range(d - 1, -1, -1):
        dp = dp * z + p
        p = p * z + a[k]
        size = size * r + size_of[k]
    return p, dp, size


@numba.njit(cache=True, nogil=True)
def _aberth_kernel(C, degree, out):
    """The roots of every row ``C[i, :degree[i] + 1]`` into ``out[i, :degree[i]]`` by the
    Aberth–Ehrlich iteration: from ``d`` points on the circle about the roots' mean ``c``
    whose radius is their geometric mean distance from it, ``|p(c)|^{1/d}``, each root
    estimate ``z_j`` moves by ``N_j / (1 − N_j Σ_{k≠j} 1/(z_j − z_k))``,
    ``N_j = p(z_j)/p'(z_j)``; an estimate stops once ``|p(z_j)|`` is within round-off of its
    evaluation (``4 ε Σ |a_k| |z_j|^k``: the root of a polynomial that close to the row's, as
    close as the companion matrix's eigenvalues are).  Returns whether every root of each row
    converged."""
    K = C.shape[0]
    m = C.shape[1]
    ok = np.ones(K, dtype=np.bool_)
    a = np.empty(m)
    size_of = np.empty(m)
    z = np.empty(m, dtype=np.complex128)
    done = np.empty(m, dtype=np.bool_)
    for i in range(K):
        d = degree[i]
        if d == 0:
            continue
        for k in range(d + 1):
            a[k] = C[i, k] / C[i, d]
            size_of[k] = abs(a[k])
        if d == 1:
            out[i, 0] = -a[0]
            continue
        centre = -a[d - 1] / d
        value = 1.0
        for k in range(d - 1, -1, -1):
            value = value * centre + a[k]
        radius = abs(value) ** (1.0 / d)
        if radius == 0:
            radius = 1e-3 * (1.0 + abs(centre))
        for j in range(d):
            angle = 2.0 * np.pi * j / d + 0.4
            z[j] = centre + radius * (np.cos(angle) + 1j * np.sin(angle))
            done[j] = False
        remaining = d
        for _ in range(ABERTH_ITERATIONS):
            for j in range(d):
                if done[j]:
                    continue
                zj = z[j]
                p, dp, size = _horner(a, size_of, d, zj)
                bound = 4.0 * EPS * size
                if p.real * p.real + p.imag * p.imag <= bound * bound:
                    done[j] = True
                    remaining -= 1
                    continue
                if dp == 0:
                    z[j] = zj + 1e-3 * radius * (1.0 + 1j)
                    continue
                newton = p / dp
                s = 0.0j
                for k in range(d):
                    if k != j:
                        w = zj - z[k]
                        s += w.conjugate() / (w.real * w.real + w.imag * w.imag)
                z[j] = zj - newton / (1.0 - newton * s)
            if remaining == 0:
                break
        if remaining > 0:
            ok[i] = False
        _real_double_roots(a, size_of, d, z)
        for j in range(d):
            out[i, j] = z[j]
    return ok


@numba.njit(cache=True, nogil=True)
def _real_double_roots(a, size_of, d, z):
    """Two root estimates ``z_j, z_k`` of the real monic ``Σ a_k t^k`` closer than
    :data:`PAIR` (relative) become one real double root ``t`` where ``p'`` has a real root
    there at which ``|p(t)|`` is within round-off (``16 ε Σ |a_k| |t|^k``): the polynomial is
    then that close to one with a real double root at ``t`` — a line of sight tangent to the
    surface — which double precision can only tell from a pair split by ``√ε`` into two real
    roots or two complex ones at random."""
    for j in range(d):
        for k in range(j + 1, d):
            w = z[j] - z[k]
            if abs(w) > PAIR * (1.0 + abs(z[j])):
                continue
            t = 0.5 * (z[j] + z[k]).real
            for _ in range(8):
                dp = 0.0
                ddp = 0.0
                p = 1.0
                for m in range(d - 1, -1, -1):
                    ddp = ddp * t + 2.0 * dp
                    dp = dp * t + p
                    p = p * t + a[m]
                if ddp == 0:
                    break
                t -= dp / ddp
            p, _, size = _horner(a, size_of, d, complex(t))
            if abs(p) <= 16.0 * EPS * size and abs(t - 0.5 * (z[j] + z[k]).real) <= abs(w) + PAIR * (1.0 + abs(t)):
                z[j] = t
                z[k] = t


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
