"""Endpoints to solutions: dehomogenize, Newton-refine on the target system, classify."""

from __future__ import annotations

import numpy as np

from .endgame import EndStatus, homogeneous_ratio
from .evaluation import CompiledSystem
from .linalg import batched_solve, condition_numbers, max_norm
from .path_result import PathResult, ReturnCode

REFINE_ITERATIONS = 6
SINGULAR_CONDITION = 1e10   # an endpoint with a larger condition number (rows scaled) is singular
REGULAR_RESIDUAL = 1e-9     # a regular endpoint's residual, relative to its terms' size there, at most


def dehomogenize(X: np.ndarray, columns) -> np.ndarray:
    """Affine coordinates ``x_j = X_j / h_g`` of points ``X (B, n + k)``."""
    n = sum(len(c) - 1 for c in columns)
    x = np.empty((X.shape[0], n), dtype=np.complex128)
    for cols in columns:
        x[:, cols[:-1]] = X[:, cols[:-1]] / X[:, cols[-1:]]
    return x


def newton_refine(system: CompiledSystem, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Newton on the affine square ``system`` from ``x (B, n)``; keeps each row's best iterate.

    Returns the refined points and their residuals ``|F|_∞``.
    """
    best, best_res = x.copy(), np.full(x.shape[0], np.inf)
    cur = x.copy()
    for it in range(REFINE_ITERATIONS + 1):
        F, J = system.evaluate(cur)
        res = max_norm(F)
        better = (res < best_res) | (it == 0)
        best[better], best_res[better] = cur[better], res[better]
        if it < REFINE_ITERATIONS:
            step = batched_solve(J, -F[:, :, None])[:, :, 0]
            cur = np.where(np.isfinite(step), cur + step, cur)
    return best, best_res


def scaled_conditions(system: CompiledSystem, x: np.ndarray) -> np.ndarray:
    """Condition numbers of the Jacobians at ``x (B, n)`` with each equation's row divided by
    the size its terms can have there, ``max_j Σ |c| |∂_j x^a|`` at ``|x|``.  An equation's scale
    says nothing of a root's conditioning: a degree-10 equation at a point of size 10 has a row
    of size 1e9 beside those of linear ones (measured: 1.9e10 unscaled at a regular root whose
    scaled condition is 1e3), while a row that is small because the root is multiple stays
    small against its terms' size."""
    _, J = system.evaluate(x)
    _, bound = system.absolute().evaluate(np.abs(x).astype(np.complex128))
    scale = np.abs(bound).max(axis=2, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return condition_numbers(J / np.where(scale > 0, scale, 1.0))


def relative_residuals(system: CompiledSystem, x: np.ndarray) -> np.ndarray:
    """``max_i |F_i(x)| / max(Σ |c| |x^a|, max |c|)`` over equation ``i``'s terms: the residual
    on the scale rounding leaves at ``x`` (about 1e-16 at a root), or on the equation's own
    scale where all its terms are small there."""
    F, _ = system.evaluate(x)
    bound, _ = system.absolute().evaluate(np.abs(x).astype(np.complex128))
    largest = np.maximum.reduceat(np.abs(system.coefficients), system.equation_starts[:-1])
    with np.errstate(invalid="ignore", divide="ignore"):
        return (np.abs(F) / np.maximum(np.abs(bound), largest[None, :])).max(axis=1)


def classify(system: CompiledSystem, columns, path_numbers, X, end_status, winding, steps,
             infinity_tol: float) -> list[PathResult]:
    """One :class:`PathResult` per endpoint ``X (B, n + k)`` of the endgame."""
    B = X.shape[0]
    n = system.n_variables
    finite_end = np.isin(end_status, (EndStatus.REGULAR, EndStatus.CAUCHY)) & np.isfinite(X).all(axis=1)
    ratio = np.zeros(B)
    ratio[finite_end] = homogeneous_ratio(X[finite_end], columns)
    finite = finite_end & (ratio > infinity_tol)
    x = np.full((B, n), np.nan, dtype=np.complex128)
    residual = np.full(B, np.nan)
    condition = np.full(B, np.inf)
    singular = np.zeros(B, dtype=bool)
    if finite.any():
        x0 = dehomogenize(X[finite], columns)
        refined, res = newton_refine(system, x0)
        cond = scaled_conditions(system, refined)
        singular[finite] = (cond > SINGULAR_CONDITION) | (winding[finite] > 1)
        # a well-conditioned endpoint Newton's method does not settle is no root: the path failed
        unsettled = ~singular[finite] & ~(relative_residuals(system, refined) <= REGULAR_RESIDUAL)
        # a singular endpoint is not moved by Newton beyond its estimate's accuracy
        moved = max_norm(refined - x0) / (1 + max_norm(x0)) > 1e-4
        revert = singular[finite] & moved
        if revert.any():
            refined[revert] = x0[revert]
            res[revert] = max_norm(system.evaluate(x0[revert])[0])
        x[finite], residual[finite], condition[finite] = refined, res, cond
        failed = np.flatnonzero(finite)[unsettled]
        finite[failed], finite_end[failed] = False, False
        x[failed] = np.nan
    results = []
    for b in range(B):
        if finite[b]:
            code = ReturnCode.SINGULAR if singular[b] else ReturnCode.NONSINGULAR
        elif finite_end[b] or end_status[b] == EndStatus.INFINITE:
            code = ReturnCode.AT_INFINITY
        else:
            code = ReturnCode.FAILED
        results.append(PathResult(int(path_numbers[b]), code, x[b], float(residual[b]), float(condition[b]),
                                  int(winding[b]), int(steps[b])))
    return results
