"""Homotopies ``H(X, t) = 0`` tracked from ``t = 0`` to ``t = 1`` in homogeneous coordinates.

Every homotopy here has one form: a polynomial system ``P(X, q)`` in the homogeneous
coordinates ``X`` (the variables, then one homogenizing coordinate per group) and parameters
``q`` that move on a line, ``q(t) = q0 + t dq``, completed by one random affine patch
``a_g · X_g = 1`` per variable group.  On the patches a path that diverges in affine space stays
bounded — its homogenizing coordinate goes to zero — and is classified ``at_infinity``.

* :func:`straight_line` — the paper's eq. (22), ``(1 - t) γ G(X) + t F(X)``, as one system in
  ``(X, t)``; the random unit complex ``γ`` (the "gamma trick") keeps every path regular for
  ``t < 1``.
* :func:`parameter_homotopy` — ``F(X; (1 - t) p0 + t p1)``, which moves the solutions of a
  system at parameters ``p0`` to parameters ``p1`` (the sweeps of curve tracing, App. C).

The hot operation, :func:`lane_newton_tangent` after :func:`evaluate_lanes`, runs inside the
compiled tracker: evaluate ``P`` and its Jacobian for a block of paths, append the patch rows,
and solve ``H_X [ΔX, dX/dt] = -[H, H_t]`` by LU with partial pivoting.
"""

from __future__ import annotations

from functools import cached_property
from typing import Sequence

import numba
import numpy as np

from .evaluation import CompiledSystem, evaluate_block
from .start.bezout import group_columns


class Patches:
    """Affine patches ``a_g · X_g = 1``: ``A`` is ``(k, N)``, row ``g`` supported on group ``g``."""

    def __init__(self, columns: Sequence[np.ndarray], n_coords: int, rng: np.random.Generator):
        self.columns = [np.asarray(c, dtype=np.int64) for c in columns]
        self.A = np.zeros((len(self.columns), n_coords), dtype=np.complex128)
        for g, cols in enumerate(self.columns):
            a = rng.normal(size=len(cols)) + 1j * rng.normal(size=len(cols))
            self.A[g, cols] = a / np.linalg.norm(a)

    def residual(self, X: np.ndarray) -> np.ndarray:
        return np.einsum("bn,kn->bk", X, self.A) - 1.0

    def project(self, X: np.ndarray) -> np.ndarray:
        """Rescale each group of ``X`` onto its patch."""
        X = np.array(X, dtype=np.complex128)
        for g, cols in enumerate(self.columns):
            X[:, cols] /= np.einsum("bc,c->b", X[:, cols], self.A[g, cols])[:, None]
        return X


@numba.njit(cache=True, nogil=True)
def _solve_inplace(M, R):
    """Gaussian elimination with partial pivoting: ``M X = R``; ``R`` is overwritten by ``X``.

    Pivots are chosen by ``|re| + |im|`` (no square root; any norm serves for pivoting).
    """
    N = M.shape[0]
    r = R.shape[1]
    for c in range(N):
        p = c
        best = abs(M[c, c].real) + abs(M[c, c].imag)
        for i in range(c + 1, N):
            size = abs(M[i, c].real) + abs(M[i, c].imag)
            if size > best:
                best = size
                p = i
        if best == 0.0:
            return False
        if p != c:
            for j in range(N):
                M[c, j], M[p, j] = M[p, j], M[c, j]
            for j in range(r):
                R[c, j], R[p, j] = R[p, j], R[c, j]
        inv = 1.0 / M[c, c]
        for i in range(c + 1, N):
            f = M[i, c] * inv
            if f != 0.0:
                for j in range(c + 1, N):
                    M[i, j] -= f * M[c, j]
                for j in range(r):
                    R[i, j] -= f * R[c, j]
    for c in range(N - 1, -1, -1):
        inv = 1.0 / M[c, c]
        for j in range(r):
            s = R[c, j]
            for k in range(c + 1, N):
                s -= M[c, k] * R[k, j]
            R[c, j] = s * inv
    return True


@numba.njit(cache=True, nogil=True)
def _add_start_products(xs, ts, L, N, forms, counts, gamma, ws):
    """Add ``γ (1 - t) G(X)`` to the lanes' values and ``X``-Jacobians and ``-γ G(X)`` to their
    ``t`` column (column ``N``), where ``G_i = ∏_k forms[i, k] · X`` (``counts[i]`` factors).

    Each partial derivative is a sum of prefix times suffix products: no division by a factor
    that may vanish.
    """
    Fr, Fi, Jr, Ji = ws[6], ws[7], ws[8], ws[9]
    F = forms.shape[1]
    values = np.empty(F, dtype=np.complex128)
    prefix = np.empty(F + 1, dtype=np.complex128)
    suffix = np.empty(F + 1, dtype=np.complex128)
    g0 = gamma[0]
    for l in range(L):
        scale = g0 * (1.0 - ts[l])
        for i in range(counts.size):
            c = counts[i]
            for k in range(c):
                acc = 0.0j
                for j in range(N):
                    acc += forms[i, k, j] * xs[l, j]
                values[k] = acc
            prefix[0] = 1.0
            for k in range(c):
                prefix[k + 1] = prefix[k] * values[k]
            suffix[c] = 1.0
            for k in range(c - 1, -1, -1):
                suffix[k] = suffix[k + 1] * values[k]
            v = scale * prefix[c]
            Fr[i, l] += v.real
            Fi[i, l] += v.imag
            w = -g0 * prefix[c]
            Jr[i, N, l] += w.real
            Ji[i, N, l] += w.imag
            for k in range(c):
                d = scale * prefix[k] * suffix[k + 1]
                for j in range(N):
                    a = forms[i, k, j]
                    if a != 0.0:
                        e = d * a
                        Jr[i, j, l] += e.real
                        Ji[i, j, l] += e.imag


@numba.njit(cache=True, nogil=True)
def evaluate_lanes(xs, ts, L, N, q0, dq, kernel, ws, Yr, Yi):
    """Evaluate the homotopy and its Jacobian at the lanes' points ``xs[l] (N,)`` and ``t = ts[l]``.

    ``kernel`` holds the term arrays of ``P``, then the product-form start system, if any
    (:func:`_add_start_products`), then the lanes' powers and the buffer of the rates.  The
    parameter columns get ``q0 + t dq`` or, where ``powers`` has columns, ``t^{powers[l]}`` with
    each lane's own exponents (real ``t ∈ [0, 1]``: the polyhedral homotopies of all mixed cells
    at once); ``rates[p, l]`` receives ``dq_p/dt``.  Results stay in ``ws``.
    """
    (eq_starts, cr, ci, fac_starts, fac_vars, fac_exps, col_deg, start_forms, start_counts, start_gamma,
     powers, rates) = kernel
    P = q0.size
    for l in range(L):
        for j in range(N):
            Yr[j, l] = xs[l, j].real
            Yi[j, l] = xs[l, j].imag
        if powers.shape[1]:
            t = max(ts[l].real, 0.0)
            for p in range(P):
                e = powers[l, p]
                q = t ** e
                Yr[N + p, l] = q
                Yi[N + p, l] = 0.0
                rates[p, l] = e * q / t if t > 0.0 else (1.0 if e == 1.0 else 0.0)
            continue
        for p in range(P):
            q = q0[p] + ts[l] * dq[p]
            Yr[N + p, l] = q.real
            Yi[N + p, l] = q.imag
            rates[p, l] = dq[p]
    evaluate_block(Yr, Yi, L, eq_starts, cr, ci, fac_starts, fac_vars, fac_exps, col_deg, ws)
    if start_forms.shape[1]:
        _add_start_products(xs, ts, L, N, start_forms, start_counts, start_gamma, ws)


@numba.njit(cache=True, nogil=True)
def lane_newton_tangent(ws, l, x, rates, A, M, R):
    """After :func:`evaluate_lanes`: solve ``H_X [ΔX, dX/dt] = -[H, H_t]`` for lane ``l``.

    ``x (N,)`` is the lane's point (for the patch rows), ``rates`` the parameters' ``dq/dt``.
    On return ``R[:, 0]`` is the Newton update and ``R[:, 1]`` the tangent; the result is False
    where ``H_X`` is singular.
    """
    Fr, Fi, Jr, Ji = ws[6], ws[7], ws[8], ws[9]
    N = x.size
    n = Fr.shape[0]
    P = rates.shape[0]
    for i in range(n):
        ht = 0.0j
        for p in range(P):
            ht += complex(Jr[i, N + p, l], Ji[i, N + p, l]) * rates[p, l]
        for j in range(N):
            M[i, j] = complex(Jr[i, j, l], Ji[i, j, l])
        R[i, 0] = -complex(Fr[i, l], Fi[i, l])
        R[i, 1] = -ht
    for g in range(A.shape[0]):
        s = -1.0 + 0.0j
        for j in range(N):
            M[n + g, j] = A[g, j]
            s += A[g, j] * x[j]
        R[n + g, 0] = -s
        R[n + g, 1] = 0.0
    return _solve_inplace(M, R)


class Homotopy:
    """``H(X, t) = [P(X, q0 + t dq) + γ (1 - t) G(X); a_g · X_g - 1]`` on ``N = n + k`` homogeneous
    coordinates, where ``G`` is an optional start system in product form.

    Args:
        system: ``n`` equations; columns are the ``N`` coordinates, then the ``len(q0)`` parameters.
        n: number of affine variables.
        groups: the variable groups (each has a homogenizing coordinate ``n + g``).
        q0, dq: the parameter line.
        rng: draws the random patches.
        start_forms, start_counts, gamma: ``G_i = ∏_{k < counts[i]} forms[i, k] · X`` (then the
            only parameter must be ``t`` itself: ``q0 = 0``, ``dq = 1``).
        powered: the parameters are ``t^{e_p}`` instead of the line, with exponents given
            path by path to :func:`.tracker.track` (the polyhedral homotopies; ``q0``, ``dq``
            then only give the number of parameters).  Such a homotopy runs in the compiled
            tracker only.
    """

    def __init__(self, system: CompiledSystem, n: int, groups, q0, dq, rng: np.random.Generator,
                 start_forms=None, start_counts=None, gamma: complex = 1.0, powered: bool = False):
        self.system = system
        self.n = n
        self.groups = [list(g) for g in groups]
        self.n_coords = n + len(self.groups)
        self.columns = group_columns(self.groups, n)
        self.patches = Patches(self.columns, self.n_coords, rng)
        self.q0 = np.asarray(q0, dtype=np.complex128)
        self.dq = np.asarray(dq, dtype=np.complex128)
        m = system.n_equations
        self.start_forms = (np.zeros((m, 0, self.n_coords), np.complex128) if start_forms is None
                            else np.asarray(start_forms, dtype=np.complex128))
        self.start_counts = (np.zeros(m, np.int64) if start_counts is None
                             else np.asarray(start_counts, dtype=np.int64))
        self.gamma = np.array([gamma], dtype=np.complex128)
        self.powered = powered

    @property
    def kernel_arguments(self) -> tuple:
        """``(q0, dq, A)``, the product-form start and the system's arrays, as the compiled
        tracker takes them."""
        return ((self.q0, self.dq, self.patches.A, self.start_forms, self.start_counts, self.gamma)
                + self.system.kernel_arrays)

    def _start_part(self, X: np.ndarray):
        """``G (B, n)`` and ``G_X (B, n, N)`` of the product-form start (zeros without one)."""
        B, N = X.shape
        G = np.zeros((B, len(self.start_counts)), dtype=np.complex128)
        GX = np.zeros((B, len(self.start_counts), N), dtype=np.complex128)
        for i, c in enumerate(self.start_counts):
            if not c:
                continue
            values = X @ self.start_forms[i, :c].T                 # (B, c)
            G[:, i] = values.prod(axis=1)
            for k in range(c):
                others = np.delete(values, k, axis=1).prod(axis=1)
                GX[:, i] += others[:, None] * self.start_forms[i, k][None, :]
        return G, GX

    def _with_parameters(self, X: np.ndarray, t: np.ndarray) -> np.ndarray:
        """The system's columns at ``(X, t)``: the coordinates, then ``q0 + t dq``."""
        q = self.q0[None, :] + np.asarray(t)[:, None] * self.dq[None, :]
        return np.concatenate([X, q], axis=1)

    @cached_property
    def _absolute(self) -> CompiledSystem:
        return self.system.absolute()

    def backward_error(self, X: np.ndarray, t: np.ndarray) -> np.ndarray:
        """``max_i |H_i| / Σ_terms |c| ‖X‖^deg`` row by row: the residual relative to the size the
        terms of each equation have at that scale — independent of how the equations are scaled,
        and meaningful where every term vanishes (a root at a coordinate origin)."""
        B, N = X.shape
        Y = self._with_parameters(X, t)
        F, _ = self.system.evaluate(Y)
        size = np.broadcast_to(np.abs(X).max(axis=1, keepdims=True), (B, N))
        scale, _ = self._absolute.evaluate(np.concatenate([size, np.abs(Y[:, N:])], axis=1).astype(np.complex128))
        patch = np.abs(self.patches.residual(X)) / (1.0 + np.abs(X) @ np.abs(self.patches.A).T)
        with np.errstate(invalid="ignore", divide="ignore"):
            rel = np.abs(F) / np.maximum(scale.real, 1e-300)
        return np.maximum(rel.max(axis=1), patch.max(axis=1))

    def evaluate(self, X: np.ndarray, t: np.ndarray):
        """``H (B, N)``, ``H_X (B, N, N)`` and ``H_t (B, N)`` (numpy; for diagnostics)."""
        B, N = X.shape
        t = np.asarray(t, dtype=np.complex128)
        F, J = self.system.evaluate(self._with_parameters(X, t))
        G, GX = self._start_part(X)
        s = self.gamma[0] * (1 - t)
        F = F + s[:, None] * G
        FX = J[:, :, :N] + s[:, None, None] * GX
        Ft = np.einsum("bip,p->bi", J[:, :, N:], self.dq) - self.gamma[0] * G
        k = len(self.groups)
        H = np.concatenate([F, self.patches.residual(X)], axis=1)
        HX = np.concatenate([FX, np.broadcast_to(self.patches.A, (B, k, N))], axis=1)
        Ht = np.concatenate([Ft, np.zeros((B, k))], axis=1)
        return H, HX, Ht


def straight_line(target: CompiledSystem, start, gamma: complex, rng: np.random.Generator) -> Homotopy:
    """``(1 - t) γ G + t F`` in ``(X, t)``.

    A start system with ``product_forms()`` (a linear-product system) is evaluated as products
    of its linear forms; any other is expanded into terms (``compiled()``) and joins ``t F`` as
    one system.

    Args:
        target: the homogenized target system (columns: the ``n + k`` coordinates only).
        start: a start system on the same coordinates (``compiled()``, ``n``, ``groups``).
    """
    gamma = complex(gamma)
    if hasattr(start, "product_forms"):
        with_t = np.hstack([target.exponents, np.ones((len(target.exponents), 1), np.int64)])
        system = CompiledSystem(with_t, target.coefficients, target.equation_starts, target.n_variables)
        forms, counts = start.product_forms()
        return Homotopy(system, start.n, start.groups, [0.0], [1.0], rng, forms, counts, gamma)
    G = start.compiled()
    exps, coefs, starts = [], [], [0]
    for i in range(target.n_equations):
        fe = target.exponents[target.equation_starts[i]:target.equation_starts[i + 1]]
        fc = target.coefficients[target.equation_starts[i]:target.equation_starts[i + 1]]
        ge = G.exponents[G.equation_starts[i]:G.equation_starts[i + 1]]
        gc = G.coefficients[G.equation_starts[i]:G.equation_starts[i + 1]]
        ones, zeros = np.ones((len(fe), 1), np.int64), np.zeros((len(ge), 1), np.int64)
        exps += [np.hstack([fe, ones]), np.hstack([ge, zeros]), np.hstack([ge, zeros + 1])]
        coefs += [fc, gamma * gc, -gamma * gc]
        starts.append(starts[-1] + len(fe) + 2 * len(ge))
    system = CompiledSystem(np.vstack(exps), np.concatenate(coefs), np.array(starts, np.int64),
                            target.n_variables)
    return Homotopy(system, start.n, start.groups, [0.0], [1.0], rng)


def parameter_homotopy(target: CompiledSystem, n: int, groups, p0, p1, rng: np.random.Generator) -> Homotopy:
    """``F(X; (1 - t) p0 + t p1)``; ``target`` is homogenized over ``groups``, parameters last."""
    p0 = np.asarray(p0, dtype=np.complex128)
    return Homotopy(target, n, groups, p0, np.asarray(p1, dtype=np.complex128) - p0, rng)
