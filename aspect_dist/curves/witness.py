"""Witness sets of a curve, and the trace test that proves them complete.

A curve ``Γ: P(X) = 0`` (``n`` equations in ``n + 1`` unknowns) whose variables fall into groups
(``X``, ``V``, ``μ``, ... of :mod:`aspect_dist.events.equations`) is a curve in a product of spaces, with one degree
per group: the number of points where it meets a generic hyperplane ``α · X_g = β`` in the
variables ``X_g`` of group ``g``.  That section, solved once from scratch, is the group's
*witness set*.  Any other hyperplane of the group — a coordinate hyperplane ``X_j = c`` of a
slice or a box face included — belongs to the same family, so the witness set moved there
(``(α, β) → (e_j, c)``, one path per witness point) finds every isolated point of that section.
The curve tracer moves it once to a generic ``X_j = c*`` for each coordinate it sections, and
from there along ``X_j`` (:meth:`~aspect_dist.curves.tracer.CurveTracer._generic_section`).

Why a generic hyperplane of the group, and not a coordinate section, is the hub: ``X_j = c*``
has as many finite points as the projection ``Γ → X_j`` has sheets, fewer than the group's degree
wherever a branch of ``Γ`` goes to infinity with ``X_j`` bounded.  Moving such a section to a
hyperplane of another coordinate ``X_k`` misses the points that come in from infinity there, and
moving it to another group's hyperplane misses more: that is how sections moved across
coordinates once gave the bean 25 regions instead of 29.

The *trace test* (Sommese–Verschelde–Wampler; Leykin–Rodriguez–Sottile for products of spaces)
proves a witness set complete: on the pencil of parallel hyperplanes ``α · X_g = β + t`` the sum
of the points' coordinates in the group is an affine function of ``t`` exactly when no point is
missing from any component met (:func:`trace_defect`).  It needs the generic hyperplane too: on
a coordinate pencil ``X_j = t`` even a complete section can have a curved trace (the parabola
``y = x²`` meets ``x = t`` once, at ``y = t²``), because the curve has points at infinity on the
pencil's axis.
"""

from __future__ import annotations

import numpy as np
import sympy

from ..continuation.polynomial import PolynomialSystem
from ..continuation.result import clusters
from ..continuation.solve import solve, sweep
from ..continuation.tracker import TrackerOptions

TRACE_TOL = 1e-7        # relative defect of linearity below which a trace test passes
SAME_TOL = 1e-6         # relative distance below which two points are one (ill-conditioned points are
                        # known to about 1e-16 times their condition number, up to 1e9)
# Newton's steps on event curves stop near 1e-9 of |X|: a degree-10 equation (the parabolic one)
# evaluated at |X| ~ 7 has a rounding error of ~1e-6, and complex points near a quartic's circle
# at infinity have condition numbers of 1e5 to 1e9; the default 1e-10 stalls such paths.  The
# bean's parabolic critical system loses 32 of its 480 paths with it, 13 at 1e-9, none at 1e-8.
CURVE_TRACKING = TrackerOptions(corrector_tol=1e-8)
TRACE_STEPS = (0.01, 0.02)  # the pencil's offsets t, times the witness points' size: small, so that no path is lost


def trace_defect(points: list[np.ndarray], steps) -> float:
    """How far the traces (column sums) of ``points[k]`` — the solutions at offsets
    ``0, steps[0], steps[1]`` of a pencil — are from an affine function of the offset,
    relative to the largest point (0 for a complete set, up to rounding: a missing point
    leaves its own second difference, of the order of its curvature times ``t²``)."""
    if any(len(P) != len(points[0]) for P in points):
        return np.inf                   # a path was lost on the way
    traces = [P.sum(axis=0) for P in points]
    t1, t2 = steps
    defect = traces[2] - traces[0] - (t2 / t1) * (traces[1] - traces[0])
    scale = 1.0 + max(float(np.abs(P).max(initial=0)) for P in points)
    return float(np.abs(defect).max() / scale) if len(defect) else 0.0


def distinct_rows(X: np.ndarray, tol: float = SAME_TOL) -> np.ndarray:
    """One row of each cluster of rows closer than ``tol`` (relative)."""
    return X[[g[0] for g in clusters(X, tol)]] if len(X) else X


class WitnessSet:
    """The points of ``Γ`` on a generic hyperplane of one variable group, and its moves.

    Attributes:
        system: ``P(X) = 0`` and ``α · X_g - β = 0``, with parameters ``α`` (one per variable of
            the group) and ``β``.
        group: the indices of the group's variables.
        hyperplane: the generic ``(α, β)``, complex.
        points: ``(d, n + 1)`` the witness points (regular, finite).
        paths: paths tracked to find and test them, and to move them since.
        defect: the trace test's defect (see :func:`trace_defect`); ``complete`` when below
            :data:`TRACE_TOL`.
    """

    def __init__(self, equations, variables, group, *, executor, seed: int, groups=None):
        self.variables, self.group = list(variables), list(group)
        alphas = sympy.symbols(f"_alpha0:{len(group)}")
        beta = sympy.Symbol("_beta")
        plane = sum(a * self.variables[j] for a, j in zip(alphas, group)) - beta
        self.system = PolynomialSystem(list(equations) + [plane], variables=self.variables,
                                       parameters=list(alphas) + [beta])
        self.executor, self.seed = executor, seed
        rng = np.random.default_rng([seed, 211, *group])
        self.hyperplane = rng.normal(size=len(group) + 1) + 1j * rng.normal(size=len(group) + 1)
        start = dict(start_system="auto", variable_groups=groups) if groups else dict(start_system="auto")
        result = solve(self.system, parameters=self.hyperplane, executor=executor, seed=seed,
                       tracker_options=CURVE_TRACKING, **start)
        self.paths = result.n_paths
        self.points = result.solutions(only_nonsingular=True)
        self.defect = self._trace_test()

    @property
    def degree(self) -> int:
        return len(self.points)

    @property
    def complete(self) -> bool:
        return self.defect < TRACE_TOL

    def moved(self, points, start, targets, only_nonsingular: bool = False) -> tuple[list[np.ndarray], int]:
        """``points`` on the hyperplane ``start`` moved to each hyperplane of ``targets`` (one
        batch): the finite endpoints (only the regular ones if ``only_nonsingular``), and how
        many paths failed."""
        if not len(points):
            return [np.zeros((0, len(self.variables)), complex) for _ in targets], 0
        results = sweep(self.system, points, start, targets, executor=self.executor, seed=self.seed,
                        tracker_options=CURVE_TRACKING)
        self.paths += sum(r.n_paths for r in results)
        return [r.solutions(only_nonsingular) for r in results], sum(r.n_failed for r in results)

    def _trace_test(self) -> float:
        if not len(self.points):
            return 0.0
        size = 1.0 + float(np.abs(self.points[:, self.group]).max())
        steps = [s * size for s in TRACE_STEPS]
        targets = [self.hyperplane + np.r_[np.zeros(len(self.group)), s] for s in steps]
        moved, _ = self.moved(self.points, self.hyperplane, targets, only_nonsingular=True)
        return trace_defect([P[:, self.group] for P in [self.points] + moved], steps)
