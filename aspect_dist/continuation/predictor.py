"""Fourth-order Runge–Kutta predictor for the path ODE ``dX/dτ = -H_X^{-1} H_t · dt/dτ``.

The path ``H(X(τ), t(τ)) = 0`` satisfies the Davidenko equation obtained by differentiating it
(the homotopy analogue of the paper's eq. 20).  The first stage reuses the tangent ``dX/dt``
computed by the corrector at the accepted point, so a step costs three new Jacobians.  These are
compiled functions over the tracker's block of lanes (one path per lane).
"""

from __future__ import annotations

import numba
import numpy as np

from .homotopy import evaluate_lanes, lane_newton_tangent

LINE, ARC = 0, 1   # segment kinds: t = a + b τ, or t = 1 - r exp(i (θ0 + Δθ τ)) with (a, b) = (r, θ0), c = Δθ


@numba.njit(cache=True, nogil=True)
def segment_t(kind, sp, tau):
    """``t(τ)`` on the segment with parameters ``sp (3,)``."""
    if kind == LINE:
        return sp[0] + sp[1] * tau
    return 1.0 - sp[0].real * np.exp(1j * (sp[1].real + sp[2].real * tau))


@numba.njit(cache=True, nogil=True)
def segment_dt(kind, sp, tau):
    """``dt/dτ`` on the segment with parameters ``sp (3,)``."""
    if kind == LINE:
        return sp[1]
    return -1j * sp[2].real * sp[0].real * np.exp(1j * (sp[1].real + sp[2].real * tau))


RK4_NODES = (0.5, 0.5, 1.0)


@numba.njit(cache=True, nogil=True)
def rk4(L, lane_sp, xs, vs, taus, hh, kind, q0, dq, A, kernel, ws, Yr, Yi, M, R, K, Ys, ts, xp, ok):
    """Predict ``xp[l] ≈ X(τ_l + hh_l)`` for the lanes ``l < L`` (local error ``O(h^5)``).

    ``lane_sp[l]`` holds the parameters of lane ``l``'s segment and ``vs`` the tangents ``dX/dt``
    at ``xs``; ``ok[l]`` becomes False where a stage met a singular Jacobian.  ``K``, ``Ys``,
    ``ts`` are scratch; ``kernel`` the homotopy's arrays.
    """
    N = xs.shape[1]
    rates = kernel[11]
    for l in range(L):
        ok[l] = True
        dt = segment_dt(kind, lane_sp[l], taus[l])
        for j in range(N):
            K[0, l, j] = vs[l, j] * dt
    for s in range(3):
        c = RK4_NODES[s]
        for l in range(L):
            for j in range(N):
                Ys[l, j] = xs[l, j] + (c * hh[l]) * K[s, l, j]
            ts[l] = segment_t(kind, lane_sp[l], taus[l] + c * hh[l])
        evaluate_lanes(Ys, ts, L, N, q0, dq, kernel, ws, Yr, Yi)
        for l in range(L):
            if ok[l]:
                if lane_newton_tangent(ws, l, Ys[l], rates, A, M, R):
                    dt = segment_dt(kind, lane_sp[l], taus[l] + c * hh[l])
                    for j in range(N):
                        K[s + 1, l, j] = R[j, 1] * dt
                else:
                    ok[l] = False
    for l in range(L):
        if ok[l]:
            w = hh[l] / 6.0
            for j in range(N):
                xp[l, j] = xs[l, j] + w * (K[0, l, j] + 2.0 * K[1, l, j] + 2.0 * K[2, l, j] + K[3, l, j])
