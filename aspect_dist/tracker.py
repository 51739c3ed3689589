"""Batched path tracker: many paths advanced together with per-path adaptive steps.

A path is a curve ``X(τ)``, ``τ ∈ [0, 1]``, of ``H(X, t(τ)) = 0`` where ``t(τ)`` runs along a
segment of the complex ``t`` plane (a line for the main homotopy, an arc for the Cauchy endgame).
Each iteration takes one RK4 predictor step (:mod:`.predictor`) and a Newton correction
(:mod:`.corrector`) for every active path at once.  Step control is per path: after an accepted
step the next one is scaled by ``(target / e)^(1/5)`` where ``e`` is the first Newton update (an
estimate of the order-4 predictor's local error), within ``[1/2, 2]``; a rejected step halves it.
A path whose step falls below ``min_step`` is *stalled* (singular endpoint ahead, or a failure).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import IntEnum

import numpy as np

from .corrector import newton
from .linalg import max_norm
from .predictor import rk4, tangent


@dataclass(frozen=True)
class TrackerOptions:
    """User knobs of the tracker (all steps are in units of the segment parameter ``τ``).

    Attributes:
        initial_step: first step size.
        max_step: largest step size.
        min_step: a path whose step falls below it stalls.
        max_steps: steps (accepted or not) a path may take on one segment.
        corrector_tol: relative Newton convergence tolerance.
        max_corrector_iterations: Newton iterations allowed per step.
        predictor_target: relative predictor error the step control aims at.
    """

    initial_step: float = 0.05
    max_step: float = 0.1
    min_step: float = 1e-12
    max_steps: int = 4000
    corrector_tol: float = 1e-10
    max_corrector_iterations: int = 3
    predictor_target: float = 1e-5

    def conservative(self) -> "TrackerOptions":
        """Tighter settings used to re-track paths that collided with another one."""
        return replace(self, initial_step=self.initial_step / 10, max_step=self.max_step / 10,
                       predictor_target=self.predictor_target / 100)


PRESETS = {"default": TrackerOptions(), "conservative": TrackerOptions().conservative()}

GROWTH, SHRINK = 2.0, 0.5   # bounds of the step-size factor after an accepted step
REJECT = 0.5                # step-size factor after a rejected step


class TrackStatus(IntEnum):
    ACTIVE = 0
    DONE = 1       # reached τ = 1
    STALLED = 2    # step size underflow, step budget exhausted or non-finite values


class LineSegment:
    """``t(τ) = t0 + (t1 - t0) τ`` for each path (arrays ``(B,)``)."""

    def __init__(self, t0, t1):
        self.t0 = np.asarray(t0, dtype=np.complex128)
        self.dt_ = np.asarray(t1, dtype=np.complex128) - self.t0

    def t(self, tau, idx):
        return self.t0[idx] + self.dt_[idx] * tau

    def dt(self, tau, idx):
        return self.dt_[idx] + 0.0 * tau


class ArcSegment:
    """``t(τ) = 1 - r exp(i (θ0 + Δθ τ))``: an arc of the circle of radius ``r`` around ``t = 1``."""

    def __init__(self, radius, theta0, dtheta):
        self.r = np.asarray(radius, dtype=np.float64)
        self.theta0 = np.asarray(theta0, dtype=np.float64)
        self.dtheta = np.asarray(dtheta, dtype=np.float64)

    def _e(self, tau, idx):
        return self.r[idx] * np.exp(1j * (self.theta0[idx] + self.dtheta[idx] * tau))

    def t(self, tau, idx):
        return 1.0 - self._e(tau, idx)

    def dt(self, tau, idx):
        return -1j * self.dtheta[idx] * self._e(tau, idx)


@dataclass
class TrackState:
    """Per-path outcome of :func:`track` (arrays over the batch)."""

    X: np.ndarray
    dXdt: np.ndarray
    tau: np.ndarray
    status: np.ndarray
    steps: np.ndarray
    rejected: np.ndarray


def track(homotopy, X0: np.ndarray, segment, options: TrackerOptions = PRESETS["default"],
          dXdt: np.ndarray | None = None, on_finished=None) -> TrackState:
    """Track every row of ``X0 (B, N)`` from ``τ = 0`` to ``τ = 1`` along ``segment``.

    Args:
        dXdt: the tangents at ``X0`` if already known (saves one Jacobian per path).
        on_finished: called with the number of paths that finished in an iteration.
    """
    B = X0.shape[0]
    X = np.array(X0, dtype=np.complex128)
    all_idx = np.arange(B)
    if dXdt is None:
        dXdt = tangent(homotopy, X, segment.t(np.zeros(B), all_idx)) if B else np.zeros_like(X)
    dXdt = np.array(dXdt, dtype=np.complex128)
    tau = np.zeros(B)
    h = np.full(B, options.initial_step)
    status = np.full(B, TrackStatus.ACTIVE, dtype=np.int8)
    steps = np.zeros(B, dtype=np.int64)
    rejected = np.zeros(B, dtype=np.int64)
    bad = ~np.isfinite(X).all(axis=1) | ~np.isfinite(dXdt).all(axis=1)
    status[bad] = TrackStatus.STALLED
    while True:
        act = np.flatnonzero(status == TrackStatus.ACTIVE)
        if not act.size:
            break
        ha = np.minimum(h[act], 1.0 - tau[act])
        Xp = rk4(homotopy, segment, act, X[act], tau[act], ha, dXdt[act])
        corr = newton(homotopy, Xp, segment.t(tau[act] + ha, act), options.corrector_tol,
                      options.max_corrector_iterations)
        ok = corr.converged
        steps[act] += 1
        acc, rej = act[ok], act[~ok]
        X[acc] = corr.X[ok]
        dXdt[acc] = corr.dXdt[ok]
        tau[acc] += ha[ok]
        with np.errstate(divide="ignore"):
            factor = (options.predictor_target / np.maximum(corr.first_update[ok], 1e-300)) ** 0.2
        h[acc] = np.minimum(ha[ok] * np.clip(factor, SHRINK, GROWTH), options.max_step)
        h[rej] *= REJECT
        rejected[rej] += 1
        finished = acc[tau[acc] >= 1.0 - 1e-13]
        tau[finished] = 1.0
        status[finished] = TrackStatus.DONE
        stalled = act[((h[act] < options.min_step) | (steps[act] >= options.max_steps))
                      & (status[act] == TrackStatus.ACTIVE)]
        status[stalled] = TrackStatus.STALLED
        if on_finished is not None and (finished.size or stalled.size):
            on_finished(int(finished.size + stalled.size))
    return TrackState(X, dXdt, tau, status, steps, rejected)


def relative_distance(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """``|X - Y|_∞ / (1 + |X|_∞)`` row by row."""
    return max_norm(X - Y) / (1.0 + max_norm(X))
