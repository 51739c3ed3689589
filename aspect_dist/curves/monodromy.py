"""The critical points of a curve by monodromy: paths that grow with their true number, not a bound.

App. C's critical points of the sweep coordinate ``X_s`` on ``Γ: P(X) = 0`` (``n`` equations in
``m = n + 1`` unknowns) are the points where a tangent vector ``t`` of ``Γ`` has ``t_s = 0``.
Solved from a start system, they cost its Bézout or BKK number of paths, which for a multilocal
event is ten times the true count or more.  Here they are found as the fibre of an incidence
curve instead.

**The incidence curve.** ``Z = {(X, t): P(X) = 0, J(X) t = 0, a · t = 1}`` (``J = ∂P/∂X``, ``a``
random) is ``Γ`` with its tangent direction.  A hyperplane ``ρ · t = β`` of the ``t`` coordinates
meets ``Z`` in the critical points of the linear form ``c · X`` with ``c = ρ - β a`` (on ``Z``,
``ρ · t - β = c · t``), so the critical points of a generic linear form are a witness set of
``Z`` for hyperplanes of ``t``, and those of ``X_s`` are its section ``t_s = 0`` (``ρ = e_s``,
``β = 0``), reached from a generic one by a parameter homotopy (Morgan–Sommese: every isolated
critical point of ``X_s`` is the end of a path).  For a smooth curve of degree ``δ`` and genus
``g`` there are ``2δ + 2g - 2`` of them (Riemann–Hurwitz).

**Seeds.** Each point ``p`` of the witness set of ``Γ`` for a hyperplane of one variable group,
with its tangent ``t_p``, is a critical point of the pencil's form at ``β_p = ρ₀ · t_p``; moved
along the pencil to the base ``β₀`` (one path each, from its own parameters) it gives a base
point on its own component, so every component of ``Γ`` that the group's hyperplanes meet has
seeds.

**Monodromy** (as in Duff et al., *Solving polynomial systems via homotopy continuation and
monodromy*, 2019): the known points at the base ``p₀ = (ρ₀, β₀)`` are carried around loops —
triangles ``p₀ → p₁ → p₂ → p₀`` with fresh generic vertices ``(ρ, β)`` for each loop — whose
permutations of the fibre generate its monodromy group, so the orbit of the seeds is the whole
fibre of each component they lie on.  A point whose path fails on a loop is not carried round
that loop again.  New points are the ends of paths refined at the base, told apart from the
known ones by their distance relative to their size.  Every loop is carried out in chunks, the
oldest loop's pending points first, so that the points a loop brings are carried round the
earlier loops, and tested, before a new loop starts.

**Stopping: the trace test in ``t``.**  Along the pencil ``ρ₀ · t = β``, the sum of the ``t``
coordinates of a complete fibre is an affine function of ``β``: the projection of ``Z``'s closure
in ``P^m × C^m`` (``X`` compactified, ``t`` not) to ``β`` is finite for generic ``ρ₀``, so the
trace is a polynomial, of degree one because the ``t`` coordinates grow at most linearly with
``β``.  The sum of the ``X`` coordinates would not do: a critical point runs to infinity
wherever ``c`` vanishes on an asymptotic direction of ``Γ``, while its ``t`` stays finite.  The
test moves every base point to two more points ``β₀ + s₁, β₀ + s₂`` of the pencil (two paths per
point, each tracked once) and is taken after every chunk of a loop.  (Loops confined to the
pencil would give those fibres for free, but they permute far fewer points: measured on a
generic quartic's parabolic curve, 4 to 71 of 320 against about 2/3 for generic triangles.)

**What it does not find.**  At a singular point ``p`` of ``Γ`` the null space of ``J`` has
dimension two, and ``{p} ×`` (that null space, ``a · t = 1``) is a line in ``Z``: a component of
its own, met by every hyperplane of ``t``, which no loop from the seeds reaches.  Singular points
are not critical points in the sense above; the curve tracer meets them as branches that cross
(the march of each smooth branch goes through) or stop (it says so).  Nor does it see
components of ``Γ`` on which the seeding group's coordinates are constant.
"""

from __future__ import annotations

import numpy as np
import sympy

from ..continuation.polynomial import PolynomialSystem
from ..continuation.result import clusters
from ..continuation.solve import SolvePlan, track_all
from .witness import (
    CURVE_TRACKING,
    SAME_TOL,
    TRACE_TOL,
    WitnessSet,
    distinct_rows,
    trace_defect,
)

MAX_LOOPS = 40          # loops at most
STALLED_LOOPS = 5       # loops in a row that bring no new point: give up
REDRAWS = 3             # times the pencil's points q1, q2 may be drawn again after a failed path
# a random β (the base, the trace test's points, the loops' vertices) lies this many spreads of
# the witness values from their mean: measured on a generic quartic's parabolic curve (320
# critical points), a loop then permutes about 2/3 of them, against 1/3 or less with 2 or 8 spreads
LOOP_WIDTH = 0.5
CHUNK = 64              # points carried round a loop at a time, at least (a quarter of them at most)


class CriticalMonodromy:
    """The critical points of ``X_sweep`` on a curve, from one group's witness set by monodromy.

    Attributes:
        base: ``(N, 2m)`` the critical points ``(X, t)`` of the generic linear form ``ρ₀ - β₀ a``.
        complete: the trace test passed on them.
        defect: the last trace defect measured (see :func:`~.witness.trace_defect`).
        paths: paths tracked, by step: ``seeds``, ``loops``, ``trace`` (the legs to the pencil's
            points), ``target``.
        lost: the paths of each step that ended at infinity or failed.
        seeds_lost: witness points that reached the base by neither of two ways (their
            components may then have no seed: the trace test does not see a component missing).
        loops: loops made.
        regular_at_target: ``(k, m)`` the distinct regular critical points of ``X_sweep`` (after
            :meth:`at_target`).
    """

    def __init__(self, expressions, variables, sweep: int, witness: WitnessSet, *, executor, seed: int):
        variables = list(variables)
        m = len(variables)
        ts = sympy.symbols(f"_t0:{m}")
        rhos = sympy.symbols(f"_rho0:{m}")
        beta = sympy.Symbol("_beta")
        rng = np.random.default_rng([seed, 307])
        self.a = rng.normal(size=m)
        P = list(expressions)
        tangent = [sum(sympy.diff(p, x) * t for x, t in zip(variables, ts)) for p in P]
        plane = sum(r * t for r, t in zip(rhos, ts)) - beta
        eqs = P + tangent + [sum(float(a) * t for a, t in zip(self.a, ts)) - 1, plane]
        self.system = PolynomialSystem(eqs, variables=variables + list(ts), parameters=list(rhos) + [beta])
        self.compiled = self.system.compile()
        self.curve = PolynomialSystem(P, variables=variables).compile()
        self.m, self.sweep = m, sweep
        self.executor, self.seed, self.rng = executor, seed, rng
        self.paths = {"seeds": 0, "loops": 0, "trace": 0, "target": 0}
        self.loops = 0
        self.lost = dict.fromkeys(self.paths, 0)
        self.defect = np.inf
        self.regular_at_target = None
        self.seeds_lost = 0
        self.tangents = self._tangents(witness.points)
        self.rho = self._complex(m)
        self.beta0 = self._typical(self.rho)
        self.base = self._seeds(witness.points)
        self.complete = self._monodromy()

    def _complex(self, size: int) -> np.ndarray:
        return self.rng.normal(size=size) + 1j * self.rng.normal(size=size)

    def _tangents(self, X: np.ndarray) -> np.ndarray:
        """Tangent vectors ``t`` of the curve at the points ``X``, with ``a · t = 1``."""
        _, J = self.curve.evaluate(X)
        T = np.array([np.linalg.svd(Jk)[2][-1].conj() for Jk in J]).reshape(len(X), self.m)
        return T / (T @ self.a)[:, None]

    def _typical(self, rho: np.ndarray) -> complex:
        """A random ``β`` for the form ``ρ`` about the mean of its values ``ρ · t`` at the witness
        points, :data:`LOOP_WIDTH` times their spread away: a hyperplane far from them would put
        every critical point near infinity."""
        values = self.tangents @ rho
        spread = float(np.std(values)) if len(values) > 1 else 1.0
        return complex(np.mean(values)) + LOOP_WIDTH * max(spread, 1e-3) * complex(*self.rng.normal(size=2))

    def parameters(self, beta: complex, rho=None) -> np.ndarray:
        """The parameter vector ``(ρ, β)`` (``ρ = ρ₀`` unless given)."""
        return np.concatenate([self.rho if rho is None else rho, [beta]]).astype(np.complex128)

    def _track(self, points: np.ndarray, p0, p1, step: str) -> list:
        """The path results of ``points`` at parameters ``p0`` (one vector, or one row per
        point) moved to ``p1``, ordered as the points; counted under ``step``."""
        p0 = np.asarray(p0, dtype=np.complex128)
        plan = SolvePlan(self.compiled, [list(range(2 * self.m))], "parameter", self.seed, CURVE_TRACKING,
                         start_solutions=points, start_parameters=p0 if p0.ndim == 1 else p0[0],
                         target_parameters=p1)
        (results,), _ = track_all(self.executor, plan, np.arange(len(points)), targets=[p1],
                                  starts=p0 if p0.ndim == 2 else None)
        self.paths[step] += len(points)
        self.lost[step] += sum(not r.return_code.is_success for r in results)
        return results

    def move(self, points: np.ndarray, p0, p1, step: str) -> np.ndarray:
        """``points`` at parameters ``p0`` (one vector, or one row per point) moved to ``p1``:
        ``(len(points), 2m)``, a row of NaN where the path did not end at a finite point.  An
        end classified singular counts: at generic parameters the fibre has no singular point,
        and the label comes from the Jacobian's condition number, unscaled, which exceeds the
        threshold at points of size 5 on a degree-10 equation (measured: 4e11 at a point that
        the loops then reach again as a regular one)."""
        out = np.full((len(points), 2 * self.m), np.nan, complex)
        if len(points):
            for r in self._track(points, p0, p1, step):
                if r.return_code.is_success:
                    out[r.path_number] = r.solution
        return out

    def _seeds(self, X: np.ndarray) -> np.ndarray:
        """The witness points with their tangents, each moved along the pencil from the form it
        is a critical point of, ``β = ρ₀ · t``, to the base ``β₀``; one of each point reached."""
        starts = np.array([self.parameters(b) for b in self.tangents @ self.rho])
        points = np.hstack([X, self.tangents])
        moved = self.move(points, starts, self.parameters(self.beta0), "seeds")
        lost = ~np.isfinite(moved).all(axis=1)
        if lost.any():          # once more, by another way: through a random point of the pencil
            via = self.parameters(self._typical(self.rho))
            again = self.move(self.move(points[lost], starts[lost], via, "seeds"), via, self.parameters(self.beta0),
                              "seeds")
            moved[lost] = again
            self.seeds_lost = int((~np.isfinite(again).all(axis=1)).sum())
        return distinct_rows(moved[np.isfinite(moved).all(axis=1)])

    def _new(self, Y: np.ndarray) -> np.ndarray:
        """The rows of ``Y`` (finite ones) that are not base points yet, one of each."""
        Y = distinct_rows(Y[np.isfinite(Y).all(axis=1)])
        if not len(Y) or not len(self.base):
            return Y
        known = {i for g in clusters(np.vstack([self.base, Y]), SAME_TOL) if min(g) < len(self.base) for i in g}
        return Y[[k for k in range(len(Y)) if len(self.base) + k not in known]]

    def _monodromy(self) -> bool:
        """Loops until the trace test passes (True), or :data:`STALLED_LOOPS` loops in a row
        bring nothing, :data:`MAX_LOOPS` are made or the pencil's points keep losing paths
        (False)."""
        p0 = self.parameters(self.beta0)
        redraws, stalled = 0, 0
        loops = []              # [its two vertices, how many base points went round, whether it brought any]
        while len(self.base):
            offsets = [self._typical(self.rho) - self.beta0 for _ in range(2)]
            q = [self.parameters(self.beta0 + s) for s in offsets]
            at_q = [np.zeros((0, 2 * self.m), complex) for _ in q]
            while True:
                at_q = [np.vstack([F, self.move(self.base[len(F):], p0, qi, "trace")]) for F, qi in zip(at_q, q)]
                if not all(np.isfinite(F).all() for F in at_q):
                    break
                self.defect = trace_defect([F[:, self.m:] for F in [self.base] + at_q], offsets)
                if self.defect < TRACE_TOL:
                    return True
                pending = [k for k, loop in enumerate(loops) if loop[1] < len(self.base)]
                if not pending:
                    if stalled >= STALLED_LOOPS or self.loops >= MAX_LOOPS:
                        return False
                    self.loops += 1
                    vertices = [self._complex(self.m) for _ in range(2)]
                    loops.append([[self.parameters(self._typical(rho), rho) for rho in vertices], 0, False])
                    pending = [len(loops) - 1]
                loop = loops[pending[0]]
                size = min(len(self.base) - loop[1], max(CHUNK, len(self.base) // 4))
                y = self.base[loop[1]:loop[1] + size]
                loop[1] += size
                for a, b in zip([p0] + loop[0], loop[0] + [p0]):
                    y = self.move(y[np.isfinite(y).all(axis=1)], a, b, "loops")
                new = self._new(y)
                if len(new):
                    self.base = np.vstack([self.base, new])
                    loop[2] = True
                if loop[1] == len(self.base):       # the loop is closed
                    stalled = 0 if loop[2] else stalled + 1
            redraws += 1
            if redraws > REDRAWS:
                return False
        return False

    def at_target(self) -> np.ndarray:
        """The critical points of ``X_sweep``: the base points moved to ``t_sweep = 0``, the
        finite ends ``(k, m)`` (complex), regular or not; ``regular_at_target`` holds the
        regular ones.  A path that ends at infinity is a critical point of the generic form
        that ``X_sweep`` does not have."""
        target = self.parameters(0.0, rho=np.eye(self.m)[self.sweep])
        results = self._track(self.base, self.parameters(self.beta0), target, "target") if len(self.base) else []
        ends = [r for r in results if r.return_code.is_success]
        regular = np.array([r.solution for r in ends if not r.return_code.is_singular]).reshape(-1, 2 * self.m)
        self.regular_at_target = distinct_rows(regular)[:, :self.m]
        return distinct_rows(np.array([r.solution for r in ends]).reshape(-1, 2 * self.m))[:, :self.m]
