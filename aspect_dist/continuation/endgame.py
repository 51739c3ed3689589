"""Endgame near ``t = 1``: direct finish for regular endpoints, Cauchy loops for singular ones.

Near ``t = 1`` write ``s = 1 - t``.  A path ending at a regular point is analytic in ``s`` and is
simply tracked to ``s = 0`` (then the Jacobian there is well conditioned), from the start radius
or, failing that, from a smaller radius of the descent below.  A path ending at a
singular point — a multiple root, or a singular point at infinity in homogeneous coordinates — is
a Puiseux series in ``s^(1/c)`` with winding number ``c``: direct tracking stalls or ends on an
ill-conditioned point.  For those the Cauchy endgame (Morgan, Sommese and Wampler) tracks the
circle ``|s| = r`` around ``t = 1`` until the path closes up (after ``c`` loops) and estimates the
endpoint by the mean of equally spaced samples on the loops — the trapezoid rule of Cauchy's
integral formula in the uniformizing variable.  Radii shrink geometrically until two successive
estimates agree.  Meanwhile the valuation of the homogenizing coordinates, ``ρ ~ s^ν``, is
estimated from the samples; a stable ``ν > 0`` classifies the path ``at_infinity`` early.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import IntEnum

import numpy as np

from .linalg import batched_solve, condition_numbers, max_norm
from .tracker import LineSegment, TrackerOptions, TrackStatus, relative_distance, track, track_loops


@dataclass(frozen=True)
class EndgameOptions:
    """Knobs of the endgame.

    Attributes:
        start_radius: the endgame takes over at ``t = 1 - start_radius``.
        ratio: successive Cauchy radii ``r_k = start_radius * ratio^k``.
        min_radius: below it a path that has not converged fails.
        samples_per_loop: equally spaced samples per loop around ``t = 1``.
        max_winding: loops tried before giving up at one radius.
        first_winding: loops tried at a path's first looped radius; a path whose loops did
            not close within them is looped up to ``max_winding`` times at the radii after.
            Most paths that look finite at a radius but do not close within two loops there
            are not yet near their endpoint (on the torus's tangent-crossing sections most go
            on to infinity), and a loop that never closes costs every loop allowed; an
            endpoint of winding number above ``first_winding`` pays one radius more.
        cauchy_tol: relative agreement of two successive Cauchy estimates.
        cauchy_residual: largest backward error of an accepted Cauchy estimate.
        descent_tol: corrector tolerance between radii, where only the valuation (a few digits)
            is read off the path; the loops and the direct finish keep the tracker's own.
        direct_max_steps: steps allowed to the direct finish, from the start radius and again
            from each radius where the path looks finite, before Cauchy loops are run there.
        closure_tol: relative distance at which a loop is taken as closed.
        regular_condition: a directly tracked endpoint whose row-scaled Jacobian has a smaller
            condition number is regular.
        infinity_tol: a homogenizing coordinate below this (relative) is at infinity.
        valuation_min, valuation_tol: the at-infinity test: the valuation estimate ``ν`` of the
            homogenizing coordinates exceeds ``valuation_min`` and changed by less than the
            fraction ``valuation_tol`` since the previous radius.  (At a finite endpoint with
            winding number ``c``, ``ν`` decays by the factor ``ratio^(1/c)`` per radius, so
            endpoints with ``c`` up to about 100 are never mistaken for points at infinity.)
        valuation_radius: the at-infinity test is trusted only at radii below it: a path that
            passes near infinity (cyclic-7 has such paths) can show a steady valuation over
            several radii before it turns back to a finite root.
        stall_radius: a path that stalls below this radius while its valuation says it diverges
            is at infinity (the Jacobian at a singular point at infinity stops the tracker).
        loop_valuation: Cauchy loops are run only where ``|ν|`` was below it at the last two
            radii (the endpoint looks finite).
    """

    start_radius: float = 0.1
    ratio: float = 0.25
    min_radius: float = 1e-14
    samples_per_loop: int = 8
    max_winding: int = 16
    first_winding: int = 2
    cauchy_tol: float = 1e-8
    closure_tol: float = 1e-7
    cauchy_residual: float = 1e-7
    descent_tol: float = 1e-6
    direct_max_steps: int = 15
    regular_condition: float = 1e8
    infinity_tol: float = 1e-8
    valuation_min: float = 0.1
    valuation_tol: float = 0.01
    valuation_radius: float = 1e-8
    stall_radius: float = 1e-6
    loop_valuation: float = 0.05


# Endgame segments (short lines in s, arcs of 2π/M) are tracked with steps up to the whole segment;
# where a stall is the expected sign of a singular endpoint, steps stop shrinking at LOCAL_MIN_STEP.
LOCAL_INITIAL_STEP, LOCAL_MAX_STEP, LOCAL_MIN_STEP = 0.25, 1.0, 1e-4
# a Cauchy estimate may be the mean of two close roots (:func:`_far_from_its_estimate`): each
# path is then tracked straight on in at most BESIDE_MAX_STEPS steps, and a regular root it
# reaches farther than APART (relative) from the estimate is its endpoint (closer, the
# two are one double root to the precision of the estimate)
APART, BESIDE_MAX_STEPS = 1e-6, 200


class EndStatus(IntEnum):
    REGULAR = 0     # tracked directly to t = 1, well conditioned there
    CAUCHY = 1      # converged Cauchy estimate (singular endpoint)
    INFINITE = 2    # classified at infinity by the valuation test
    FAILED = 3


@dataclass
class EndgameResult:
    """Arrays over the paths given to :func:`endgame`."""

    X: np.ndarray
    status: np.ndarray
    winding: np.ndarray
    steps: np.ndarray


def homogeneous_ratio(X: np.ndarray, columns) -> np.ndarray:
    """Smallest ``|h_g| / |X_g|_∞`` over the groups: 0 at infinity, about 1 for moderate points."""
    ratios = [np.abs(X[:, cols[-1]]) / np.maximum(max_norm(X[:, cols]), 1e-300) for cols in columns]
    return np.min(ratios, axis=0)


def _on_target(homotopy, X, tol):
    """Rows of ``X`` whose backward error at ``t = 1`` is below ``tol``."""
    if not X.shape[0]:
        return np.zeros(0, dtype=bool)
    return homotopy.backward_error(X, np.ones(X.shape[0], dtype=np.complex128)) < tol


def row_scaled_condition(homotopy, X) -> np.ndarray:
    """Condition numbers of ``H_X(X, 1)`` with its rows scaled to unit max-norm."""
    _, HX, _ = homotopy.evaluate(X, np.ones(X.shape[0], dtype=np.complex128))
    with np.errstate(invalid="ignore"):          # a row of NaN (a path that blew up) stays NaN
        return condition_numbers(HX / np.maximum(np.abs(HX).max(axis=2, keepdims=True), 1e-300))


def _cauchy_loops(homotopy, X, V, radius, limit, opts: EndgameOptions, topts: TrackerOptions):
    """Loop around ``t = 1`` at ``radius`` from ``X`` (tangents ``V``) until each path closes,
    path ``i`` at most ``limit[i]`` times; returns the estimates (the mean of the samples, the
    trapezoid rule of Cauchy's integral formula), the winding numbers (-1: did not close) and
    the steps taken."""
    M = opts.samples_per_loop
    total, winding, steps = track_loops(homotopy, X, V, radius, limit, M, opts.closure_tol, topts)
    good = winding > 0
    estimate = np.full_like(X, np.nan)
    estimate[good] = total[good] / (M * winding[good])[:, None]
    return estimate, winding, steps


def _far_from_its_estimate(homotopy, X, opts: EndgameOptions) -> np.ndarray:
    """Rows of ``X`` (Cauchy estimates of winding number above 1) where Newton's first step on
    ``H(·, 1)`` is longer than ``APART / max_winding`` (relative).  Towards a root of
    multiplicity ``m`` each Newton step is ``(m − 1)/m`` of the one before, so from an accurate
    estimate of a singular endpoint the steps add up to less than ``APART``.  A longer
    one says the loops went around a point where two paths meet just off ``t = 1`` — two
    distinct roots close together (katsura-11 has a pair 1.3e-3 apart) — and returned their
    mean, where the Jacobian is nearly singular."""
    if not X.shape[0]:
        return np.zeros(0, dtype=bool)
    H, HX, _ = homotopy.evaluate(X, np.ones(X.shape[0], dtype=np.complex128))
    with np.errstate(all="ignore"):
        step = batched_solve(HX, H[:, :, None])[:, :, 0]     # NaN where singular: not far
        return max_norm(step) > APART * max_norm(X) / opts.max_winding


def _finish_directly(homotopy, X, V, radius: float, opts: EndgameOptions, topts: TrackerOptions, max_steps: int):
    """Track from ``t = 1 - radius`` straight to ``t = 1`` in at most ``max_steps`` steps; returns
    the indices of the paths that arrived at a well-conditioned (regular) endpoint, those
    endpoints, and the steps taken."""
    B = X.shape[0]
    if not B:
        return np.zeros(0, dtype=np.int64), X, np.zeros(0, dtype=np.int64)
    direct = track(homotopy, X, LineSegment(np.full(B, 1 - radius), np.ones(B)),
                   replace(topts, max_steps=max_steps), V)
    done = np.flatnonzero(direct.status == TrackStatus.DONE)
    if done.size:
        done = done[row_scaled_condition(homotopy, direct.X[done]) < opts.regular_condition]
    return done, direct.X[done], direct.steps


def endgame(homotopy, X: np.ndarray, V: np.ndarray, opts: EndgameOptions, topts: TrackerOptions) -> EndgameResult:
    """Finish paths given at ``t = 1 - opts.start_radius`` (rows of ``X``, tangents ``V``)."""
    B = X.shape[0]
    topts = replace(topts, initial_step=LOCAL_INITIAL_STEP, max_step=LOCAL_MAX_STEP)
    # below stall_radius a stalling path is expected (singular endpoint): let it stall cheaply
    quick = replace(topts, min_step=LOCAL_MIN_STEP)
    descent = replace(topts, corrector_tol=opts.descent_tol)
    quick_descent = replace(quick, corrector_tol=opts.descent_tol)
    out = np.full_like(X, np.nan)
    status = np.full(B, EndStatus.FAILED, dtype=np.int8)
    winding = np.zeros(B, dtype=np.int64)
    steps = np.zeros(B, dtype=np.int64)
    regular, end, steps[:] = _finish_directly(homotopy, X, V, opts.start_radius, opts, topts, opts.direct_max_steps)
    out[regular], status[regular], winding[regular] = end, EndStatus.REGULAR, 1

    pending = np.flatnonzero(status != EndStatus.REGULAR)
    current, tangent = X[pending], V[pending]
    radius = opts.start_radius
    rho_prev = homogeneous_ratio(current, homotopy.columns)
    nu_prev = np.full(pending.size, np.nan)
    limit = np.full(pending.size, opts.first_winding)
    previous = np.full_like(current, np.nan)
    while pending.size and radius * opts.ratio >= opts.min_radius:
        new_radius = radius * opts.ratio
        st = track(homotopy, current, LineSegment(np.full(pending.size, 1 - radius),
                                                  np.full(pending.size, 1 - new_radius)),
                   quick_descent if radius <= opts.stall_radius else descent, tangent)
        steps[pending] += st.steps
        radius = new_radius
        alive = st.status == TrackStatus.DONE
        current, tangent = st.X, st.dXdt
        rho = homogeneous_ratio(current, homotopy.columns)
        with np.errstate(divide="ignore", invalid="ignore"):
            nu = np.log(rho / rho_prev) / np.log(opts.ratio)
        settled = radius <= opts.valuation_radius
        diverging = alive & (nu > opts.valuation_min)
        steady = np.abs(nu - nu_prev) < opts.valuation_tol * nu
        infinite = diverging & ((settled & steady) | (rho < opts.infinity_tol))
        status[pending[infinite]] = EndStatus.INFINITE
        out[pending[infinite]] = current[infinite]
        # where the valuation says the endpoint is finite, a regular one is finished directly
        # from this radius, where its path is straighter than at the start radius (the generic
        # quartic's parabolic critical system: of its 320 regular endpoints, condition numbers
        # ~5e3, the first direct finish reaches 8, and Cauchy loops took the others a median of
        # 1000 steps); only the others are looped
        finite = np.flatnonzero(alive & (np.abs(nu) < opts.loop_valuation) & (np.abs(nu_prev) < opts.loop_valuation))
        finished, end, direct_steps = _finish_directly(homotopy, current[finite], tangent[finite], radius, opts, topts,
                                                       opts.direct_max_steps)
        finished = finite[finished]
        steps[pending[finite]] += direct_steps
        out[pending[finished]], status[pending[finished]], winding[pending[finished]] = end, EndStatus.REGULAR, 1
        looping = np.setdiff1d(finite, finished)
        estimate, w, loop_steps = _cauchy_loops(homotopy, current[looping], tangent[looping], radius,
                                                limit[looping], opts, quick)
        unclosed = looping[w < 0]
        limit[unclosed] = opts.max_winding
        steps[pending[looping]] += loop_steps
        estimates = np.full_like(current, np.nan)
        estimates[looping] = estimate
        agree = (w > 0) & (relative_distance(estimate, previous[looping]) < opts.cauchy_tol)
        agree &= _on_target(homotopy, estimate, opts.cauchy_residual)
        converged = looping[agree]
        out[pending[converged]] = estimate[agree]
        status[pending[converged]] = EndStatus.CAUCHY
        winding[pending[converged]] = w[agree]
        # beside two close roots each path goes straight on to its own, past the point where
        # the two meet (off the real segment); there the loops' mean was no endpoint, and the
        # root the path reaches replaces it
        beside = np.flatnonzero(agree & (w > 1))
        beside = beside[_far_from_its_estimate(homotopy, estimate[beside], opts)]
        arrived, end, direct_steps = _finish_directly(homotopy, current[looping[beside]], tangent[looping[beside]],
                                                      radius, opts, topts, BESIDE_MAX_STEPS)
        steps[pending[looping[beside]]] += direct_steps
        apart = relative_distance(end, estimate[beside[arrived]]) > APART   # else one double root
        arrived = pending[looping[beside[arrived[apart]]]]
        out[arrived], status[arrived], winding[arrived] = end[apart], EndStatus.REGULAR, 1
        # a path that stalls while diverging is at infinity
        lost = ~alive & (radius <= opts.stall_radius) & (nu_prev > opts.valuation_min)
        status[pending[lost]] = EndStatus.INFINITE
        out[pending[lost]] = current[lost]
        keep = alive & ~infinite
        keep[converged] = False
        keep[finished] = False
        previous = estimates[keep]
        rho_prev, nu_prev, limit = rho[keep], nu[keep], limit[keep]
        pending, current, tangent = pending[keep], current[keep], tangent[keep]
    # out of radii: a path still diverging is at infinity, any other has failed
    last_diverging = pending[nu_prev > opts.valuation_min]
    status[last_diverging] = EndStatus.INFINITE
    out[last_diverging] = current[nu_prev > opts.valuation_min]
    return EndgameResult(out, status, winding, steps)
