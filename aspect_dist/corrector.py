"""Newton corrector at fixed ``t`` (the paper's eq. 21, for a homotopy), batched.

A step is accepted only when Newton converges within ``max_iterations`` and contracts at each
iteration: a predicted point that lands outside the quadratic convergence region of its own path
is rejected (and the step halved) rather than allowed to drift onto a neighbouring path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .linalg import max_norm

CONTRACTION = 0.5  # each Newton update must be at most this fraction of the previous one


@dataclass
class Correction:
    """Outcome of :func:`newton` for a batch.

    Attributes:
        X: ``(B, N)`` corrected points.
        converged: ``(B,)`` bool.
        first_update: ``(B,)`` relative size of the first Newton update (the predictor's error).
        dXdt: ``(B, N)`` tangent ``-H_X^{-1} H_t`` from the last Jacobian evaluated.
        iterations: ``(B,)`` Jacobians evaluated.
    """

    X: np.ndarray
    converged: np.ndarray
    first_update: np.ndarray
    dXdt: np.ndarray
    iterations: np.ndarray


def newton(homotopy, X: np.ndarray, t: np.ndarray, tol: float, max_iterations: int) -> Correction:
    """Newton's method on ``H(·, t) = 0`` from ``X (B, N)`` at ``t (B,)``.

    Convergence: the relative update ``|ΔX|_∞ / (1 + |X|_∞)`` falls below ``tol``.
    """
    B = X.shape[0]
    X = X.copy()
    converged = np.zeros(B, dtype=bool)
    first = np.full(B, np.inf)
    previous = np.full(B, np.inf)
    dXdt = np.zeros_like(X)
    iterations = np.zeros(B, dtype=np.int64)
    active = np.arange(B)
    for it in range(max_iterations):
        update, v, _ = homotopy.newton_tangent(X[active], t[active])
        Xa = X[active] + update
        with np.errstate(invalid="ignore"):
            d = max_norm(update) / (1.0 + max_norm(Xa))
        X[active] = Xa
        dXdt[active] = v
        iterations[active] += 1
        if it == 0:
            first[active] = d
        finite = np.isfinite(d)
        done = finite & (d < tol)
        converged[active[done]] = True
        keep = finite & ~done & (d <= CONTRACTION * previous[active])
        previous[active] = d
        active = active[keep]
        if not active.size:
            break
    return Correction(X, converged, first, dXdt, iterations)
