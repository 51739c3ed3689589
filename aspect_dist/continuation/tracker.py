"""Batched path tracker: many paths advanced together with per-path adaptive steps.

A path is a curve ``X(τ)``, ``τ ∈ [0, 1]``, of ``H(X, t(τ)) = 0`` where ``t(τ)`` runs along a
segment of the complex ``t`` plane (a line for the main homotopy, an arc for the Cauchy endgame).
The whole loop is compiled: up to ``LANES`` lanes hold one path each; every iteration takes
one RK4 predictor step (:mod:`.predictor`) and a Newton correction (:mod:`.corrector`) for all
occupied lanes at once (the evaluation vectorizes over the lanes); a lane whose path is done
takes the next waiting path, and when none waits the occupied lanes are kept contiguous, so an
iteration costs what its active paths cost.  Each path's arithmetic depends on that path alone, so the result
of a path does not depend on the batch it was tracked in.  Step control is per path: after an accepted
step the next one is scaled by ``(target / e)^(1/5)`` where ``e`` is the first Newton update (an
estimate of the order-4 predictor's local error), within ``[1/2, 2]``; a rejected step halves it.
A path whose step falls below ``min_step`` is *stalled* (singular endpoint ahead, or a failure).
The Cauchy endgame's loops around ``t = 1`` run in the same kernel (:func:`track_loops`): a
path goes from arc to arc in its lane until it closes up.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import IntEnum

import numba
import numpy as np

from .corrector import newton
from .evaluation import LANES, workspace
from .homotopy import evaluate_lanes, lane_newton_tangent
from .linalg import max_norm
from .predictor import ARC, LINE, rk4, segment_t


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


DONE, STALLED = int(TrackStatus.DONE), int(TrackStatus.STALLED)   # as the compiled kernel sees them


class LineSegment:
    """``t(τ) = t0 + (t1 - t0) τ`` for each path (arrays ``(B,)``)."""

    kind = LINE

    def __init__(self, t0, t1):
        t0 = np.asarray(t0, dtype=np.complex128)
        self.params = np.stack([t0, np.asarray(t1, dtype=np.complex128) - t0, np.zeros_like(t0)], axis=1)


class ArcSegment:
    """``t(τ) = 1 - r exp(i (θ0 + Δθ τ))``: an arc of the circle of radius ``r`` around ``t = 1``."""

    kind = ARC

    def __init__(self, radius, theta0, dtheta):
        self.params = np.stack([np.asarray(radius, dtype=np.complex128), np.asarray(theta0, dtype=np.complex128),
                                np.asarray(dtheta, dtype=np.complex128)], axis=1)


@dataclass
class TrackState:
    """Per-path outcome of :func:`track` (arrays over the batch)."""

    X: np.ndarray
    dXdt: np.ndarray
    tau: np.ndarray
    status: np.ndarray
    steps: np.ndarray
    rejected: np.ndarray


@numba.njit(cache=True, nogil=True)
def _next_arc(p, x, v, arcs, samples, limit, closure_tol, start, total, winding):
    """Whether path ``p``, at ``x`` (tangent ``v``) after ``arcs`` arcs of its loops, goes on to
    the next arc.  At the end of a loop it stops where it has closed up on ``start[p]``
    (relative distance below ``closure_tol``; ``winding[p]`` becomes the loops taken) or has
    gone ``limit[p]`` times round; a path going on adds ``x`` to ``total[p]``."""
    N = x.size
    if arcs % samples == 0:
        loop = arcs // samples
        gap, size = 0.0, 0.0
        for j in range(N):
            gap = max(gap, abs(x[j] - start[p, j]))
            size = max(size, abs(x[j]))
        if gap / (1.0 + size) < closure_tol:
            winding[p] = loop
            return False
        if limit[p] <= loop:
            return False
    for j in range(N):
        if not (np.isfinite(x[j]) and np.isfinite(v[j])):
            return False
        total[p, j] += x[j]
    return True


@numba.njit(cache=True, nogil=True)
def _track_kernel(X, V, has_v, kind, SP, h0, h_max, h_min, max_steps, tol, max_iterations, target,
                  q0, dq, A, start_forms, start_counts, start_gamma, eq_starts, coefs, fac_starts, fac_vars,
                  fac_exps, col_deg, path_powers, limit, samples, closure_tol, origin, total, winding,
                  tau_out, status_out, steps_out, rejected_out):
    """Track the paths ``X`` (tangents ``V``) along their segments ``SP``; with loops
    (``limit`` not empty, arcs ``SP`` of ``2π / samples`` from angle 0), path ``p`` goes on
    from arc to arc around the circle until it closes up on ``origin[p]`` (``winding[p]``: the
    loops it took) or has gone ``limit[p]`` times round; ``total[p]`` adds up the points where
    its arcs begin (:func:`track_loops`)."""
    B, N = X.shape
    looping = limit.size > 0
    n = eq_starts.size - 1
    m = N + q0.size
    lane_powers = np.zeros((LANES, path_powers.shape[1]))       # each lane's path's exponents
    kernel = (eq_starts, coefs.real.copy(), coefs.imag.copy(), fac_starts, fac_vars, fac_exps, col_deg,
              start_forms, start_counts, start_gamma, lane_powers, np.zeros((q0.size, LANES), dtype=np.complex128))
    ws = workspace(n, m, fac_starts, col_deg)
    Yr, Yi = np.empty((m, LANES)), np.empty((m, LANES))
    M = np.empty((N, N), dtype=np.complex128)
    R = np.empty((N, 2), dtype=np.complex128)
    xs = np.zeros((LANES, N), dtype=np.complex128)
    vs = np.zeros((LANES, N), dtype=np.complex128)
    xp = np.zeros((LANES, N), dtype=np.complex128)
    vnew = np.zeros((LANES, N), dtype=np.complex128)
    Ys = np.zeros((LANES, N), dtype=np.complex128)
    K = np.zeros((4, LANES, N), dtype=np.complex128)
    ts = np.zeros(LANES, dtype=np.complex128)
    taus, hs, hh, first = np.zeros(LANES), np.zeros(LANES), np.zeros(LANES), np.zeros(LANES)
    steps, rejected = np.zeros(LANES, dtype=np.int64), np.zeros(LANES, dtype=np.int64)
    lane_path = np.zeros(LANES, dtype=np.int64)
    lane_sp = np.zeros((LANES, 3), dtype=np.complex128)        # each lane's segment
    arcs = np.zeros(LANES, dtype=np.int64)                      # arcs each lane's path has finished
    ok = np.zeros(LANES, dtype=np.bool_)
    converged = np.zeros(LANES, dtype=np.bool_)
    following = 0   # the next path waiting for a lane
    L = 0           # lanes 0..L-1 hold the active paths
    while True:
        start = L
        while L < LANES and following < B:        # free lanes take the waiting paths
            p = following
            following += 1
            tau_out[p], steps_out[p], rejected_out[p] = 0.0, 0, 0
            finite = True
            for j in range(N):
                finite = finite and np.isfinite(X[p, j]) and np.isfinite(V[p, j])
            if not finite:
                status_out[p] = STALLED
                continue
            lane_path[L] = p
            for j in range(N):
                xs[L, j] = X[p, j]
                vs[L, j] = V[p, j]
            lane_powers[L] = path_powers[p]
            lane_sp[L] = SP[p]
            taus[L], hs[L], steps[L], rejected[L], arcs[L] = 0.0, h0, 0, 0, 0
            L += 1
        if not has_v and L > start:               # tangents at the new start points
            for l in range(start, L):
                ts[l] = segment_t(kind, lane_sp[l], 0.0)
            fresh = kernel[:10] + (lane_powers[start:], kernel[11])
            evaluate_lanes(xs[start:], ts[start:], L - start, N, q0, dq, fresh, ws, Yr, Yi)
            for l in range(start, L):
                ok[l] = lane_newton_tangent(ws, l - start, xs[l], kernel[11], A, M, R)
                for j in range(N):
                    vs[l, j] = R[j, 1]
        if L == 0:
            break
        for l in range(L):
            hh[l] = min(hs[l], 1.0 - taus[l])
        rk4(L, lane_sp, xs, vs, taus, hh, kind, q0, dq, A, kernel, ws, Yr, Yi, M, R, K, Ys, ts, xp, ok)
        for l in range(L):
            ts[l] = segment_t(kind, lane_sp[l], taus[l] + hh[l])
        newton(L, ok, xp, ts, tol, max_iterations, q0, dq, A, kernel, ws, Yr, Yi, M, R, vnew, converged, first)
        for l in range(L - 1, -1, -1):
            p = lane_path[l]
            steps[l] += 1
            status = 0
            if converged[l]:
                for j in range(N):
                    xs[l, j] = xp[l, j]
                    vs[l, j] = vnew[l, j]
                taus[l] += hh[l]
                factor = (target / max(first[l], 1e-300)) ** 0.2
                hs[l] = min(hh[l] * min(max(factor, SHRINK), GROWTH), h_max)
                if taus[l] >= 1.0 - 1e-13:
                    taus[l] = 1.0
                    status = DONE
            else:
                hs[l] *= REJECT
                rejected[l] += 1
            if status == 0 and not (hs[l] >= h_min and steps[l] < max_steps):
                status = STALLED
            if status:
                steps_out[p] += steps[l]
                rejected_out[p] += rejected[l]
            if status == DONE and looping:
                arcs[l] += 1
                if _next_arc(p, xs[l], vs[l], arcs[l], samples, limit, closure_tol, origin, total, winding):
                    lane_sp[l, 1] = arcs[l] * lane_sp[l, 2].real
                    taus[l], hs[l], steps[l], rejected[l] = 0.0, h0, 0, 0
                    status = 0
            if status:
                status_out[p] = status
                for j in range(N):
                    X[p, j] = xs[l, j]
                    V[p, j] = vs[l, j]
                tau_out[p] = taus[l]
                L -= 1                              # the last active lane moves into this one
                if l != L:
                    lane_path[l] = lane_path[L]
                    for j in range(N):
                        xs[l, j] = xs[L, j]
                        vs[l, j] = vs[L, j]
                    lane_powers[l] = lane_powers[L]
                    lane_sp[l] = lane_sp[L]
                    taus[l], hs[l], steps[l], rejected[l], arcs[l] = taus[L], hs[L], steps[L], rejected[L], arcs[L]


# the kernel's loop arguments (limit, samples, closure_tol, origin, total, winding) for no loops
NO_LOOPS = (np.zeros(0, dtype=np.int64), 1, 0.0, np.zeros((0, 0), dtype=np.complex128),
            np.zeros((0, 0), dtype=np.complex128), np.zeros(0, dtype=np.int64))


def track(homotopy, X0: np.ndarray, segment, options: TrackerOptions = PRESETS["default"],
          dXdt: np.ndarray | None = None, powers: np.ndarray | None = None) -> TrackState:
    """Track every row of ``X0 (B, N)`` from ``τ = 0`` to ``τ = 1`` along ``segment``.

    Args:
        dXdt: the tangents at ``X0`` if already known (saves one Jacobian per path).
        powers: ``(B, P)``, each path's exponents of a powered homotopy (see
            :class:`.homotopy.Homotopy`).
    """
    if homotopy.powered != (powers is not None):
        raise ValueError("track: a powered homotopy needs the paths' powers, and only it takes them")
    B = X0.shape[0]
    path_powers = np.zeros((B, 0)) if powers is None else np.ascontiguousarray(powers, dtype=np.float64)
    return _run(homotopy, X0, dXdt, segment, options, path_powers, NO_LOOPS)


def track_loops(homotopy, X0: np.ndarray, dXdt: np.ndarray, radius: float, limit: np.ndarray, samples: int,
                closure_tol: float, options: TrackerOptions) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Loop every row of ``X0 (B, N)`` (tangents ``dXdt``) around ``t = 1`` on the circle
    ``|1 - t| = radius``, in arcs of ``2π / samples``, until it closes up on its start (relative
    distance below ``closure_tol``) or has gone ``limit[i]`` times round.

    A path runs all its arcs in one lane, each arc tracked as :func:`track` tracks an
    :class:`ArcSegment` (the same steps, from the same step size, so the same endpoints): one
    call for the loops at a radius, not one per arc, and no path waits at the end of an arc for
    the slowest of the others.

    Returns:
        the sums of the points where each path's arcs begin (``samples · winding`` of them for
        a path that closed up), the winding numbers (-1: did not close, or an arc stalled) and
        the steps taken.
    """
    B = X0.shape[0]
    start = np.array(X0, dtype=np.complex128)
    total, winding = start.copy(), np.full(B, -1, dtype=np.int64)
    loops = (np.asarray(limit, dtype=np.int64), int(samples), float(closure_tol), start, total, winding)
    arcs = ArcSegment(np.full(B, radius), np.zeros(B), np.full(B, 2 * np.pi / samples))
    state = _run(homotopy, X0, dXdt, arcs, options, np.zeros((B, 0)), loops)
    return total, winding, state.steps


def _run(homotopy, X0, dXdt, segment, o: TrackerOptions, path_powers, loops) -> TrackState:
    """:func:`_track_kernel` on copies of ``X0`` and ``dXdt`` (zeros where not given)."""
    B = X0.shape[0]
    X = np.array(X0, dtype=np.complex128)
    V = np.zeros_like(X) if dXdt is None else np.array(dXdt, dtype=np.complex128)
    tau = np.zeros(B)
    status = np.full(B, TrackStatus.ACTIVE, dtype=np.int8)
    steps = np.zeros(B, dtype=np.int64)
    rejected = np.zeros(B, dtype=np.int64)
    _track_kernel(X, V, dXdt is not None, segment.kind, segment.params, o.initial_step, o.max_step,
                  o.min_step, o.max_steps, o.corrector_tol, o.max_corrector_iterations, o.predictor_target,
                  *homotopy.kernel_arguments, path_powers, *loops, tau, status, steps, rejected)
    return TrackState(X, V, tau, status, steps, rejected)


def relative_distance(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """``|X - Y|_∞ / (1 + |X|_∞)`` row by row."""
    return max_norm(X - Y) / (1.0 + max_norm(X))
