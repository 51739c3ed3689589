"""Fourth-order Runge–Kutta predictor for the path ODE ``dX/dτ = -H_X^{-1} H_t · dt/dτ``.

The path ``H(X(τ), t(τ)) = 0`` satisfies the Davidenko equation obtained by differentiating it
(the homotopy analogue of the paper's eq. 20).  The first stage reuses the tangent ``dX/dt``
already computed by the corrector at the accepted point, so a step costs three new Jacobians.
"""

from __future__ import annotations

import numpy as np



def tangent(homotopy, X: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``dX/dt = -H_X^{-1} H_t`` at the points ``X (B, N)``, times ``t (B,)``."""
    return homotopy.newton_tangent(X, t)[1]


def rk4(homotopy, segment, idx: np.ndarray, X: np.ndarray, tau: np.ndarray, h: np.ndarray,
        dXdt: np.ndarray) -> np.ndarray:
    """Predict ``X(τ + h)`` from ``X(τ)`` with classical RK4 (local error ``O(h^5)``).

    Args:
        segment: the path of ``t`` in the complex plane (``t(τ, idx)``, ``dt(τ, idx)``).
        idx: which paths of the segment these rows are.
        dXdt: the tangent at ``X`` (first stage, reused from the corrector).
    """
    hh = h[:, None]
    half = tau + h / 2
    k1 = dXdt * segment.dt(tau, idx)[:, None]
    k2 = tangent(homotopy, X + 0.5 * hh * k1, segment.t(half, idx)) * segment.dt(half, idx)[:, None]
    k3 = tangent(homotopy, X + 0.5 * hh * k2, segment.t(half, idx)) * segment.dt(half, idx)[:, None]
    end = tau + h
    k4 = tangent(homotopy, X + hh * k3, segment.t(end, idx)) * segment.dt(end, idx)[:, None]
    return X + hh / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
