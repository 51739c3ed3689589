"""Newton corrector at fixed ``t`` (the paper's eq. 21, for a homotopy), over a block of lanes.

A step is accepted only when Newton converges within ``max_iterations`` and contracts at each
iteration: a predicted point that lands outside the quadratic convergence region of its own path
is rejected (and the step halved) rather than allowed to drift onto a neighbouring path.
"""

from __future__ import annotations

import numba
import numpy as np

from .homotopy import evaluate_lanes, lane_newton_tangent

CONTRACTION = 0.5  # each Newton update must be at most this fraction of the previous one


@numba.njit(cache=True, nogil=True)
def newton(L, ok, xp, ts, tol, max_iterations, q0, dq, A, kernel, ws, Yr, Yi, M, R, vnew, converged, first):
    """Correct ``xp[l]`` at ``t = ts[l]`` for the lanes ``l < L`` with ``ok[l]``.

    Convergence: the relative update ``|ΔX|_∞ / (1 + |X|_∞)`` falls below ``tol``.  On return
    ``converged[l]`` says whether lane ``l`` converged, ``first[l]`` is its first relative update
    (an estimate of the predictor's error) and ``vnew[l]`` the tangent from its last Jacobian.
    """
    N = xp.shape[1]
    rates = kernel[11]
    correcting = ok.copy()
    correcting[L:] = False
    previous = np.full(L, np.inf)
    for l in range(L):
        converged[l] = False
        first[l] = np.inf
    for it in range(max_iterations):
        if not correcting.any():
            break
        evaluate_lanes(xp, ts, L, N, q0, dq, kernel, ws, Yr, Yi)
        for l in range(L):
            if not correcting[l]:
                continue
            if not lane_newton_tangent(ws, l, xp[l], rates, A, M, R):
                correcting[l] = False
                continue
            size = 0.0
            scale = 0.0
            for j in range(N):
                xp[l, j] += R[j, 0]
                vnew[l, j] = R[j, 1]
                size = max(size, abs(R[j, 0]))
                scale = max(scale, abs(xp[l, j]))
            d = size / (1.0 + scale)
            if it == 0:
                first[l] = d
            if d < tol:
                converged[l] = True
                correcting[l] = False
            elif not d <= CONTRACTION * previous[l]:     # also catches NaN
                correcting[l] = False
            previous[l] = d
