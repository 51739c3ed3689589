"""The sweep of one curve (Sect. 3.1, App. C): its critical system, witness sets, sections, box
points and marches, each solved on the trace's executor (:class:`CurveTracer`).  The steps
they serve, and the order in which :func:`~aspect_dist.curves.trace.trace_curve` runs them, are
described in :mod:`aspect_dist.curves.trace`.
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import sympy

from ..continuation.certify import certify, with_hyperplane
from ..continuation.execution import Batch
from ..continuation.polynomial import PolynomialSystem, in_generators
from ..continuation.solve import solve, sweep
from ..continuation.start.bezout import bezout_number
from .marching import MARCH, MARCH_FRACTIONS, march_plan
from .monodromy import CriticalMonodromy
from .witness import CURVE_TRACKING, WitnessSet, distinct_rows

REAL_TOL = 1e-7        # relative imaginary part below which a point counts as real
MERGE_TOL = 1e-6       # relative distance below which two breakpoint points are one node
BOX_TOL = 1e-6         # points this far outside the box (relative to its size) are in it
SEED_SLICES = 8        # slices in each of the sweep variable's group-mates, when sampling


def _real_points(X: np.ndarray, lo, hi) -> np.ndarray:
    """Real rows of ``X`` (imaginary parts dropped) that lie in the box."""
    if not len(X):
        return np.zeros((0, len(lo)))
    scale = 1 + np.abs(X).max(axis=1)
    real = np.abs(X.imag).max(axis=1) < REAL_TOL * scale
    R = X[real].real
    pad = BOX_TOL * (hi - lo)         # a steep branch's point on a face may lie just beyond it
    return R[((R >= lo - pad) & (R <= hi + pad)).all(axis=1)]


def _distinct(X: np.ndarray, lo, hi) -> np.ndarray:
    """The rows of ``X`` in the box, those closer than :data:`MERGE_TOL` of the box merged."""
    X = _real_points(X.astype(np.complex128), lo, hi)
    size = float(np.abs(hi - lo).max())
    kept = []
    for x in X:
        if all(np.abs(x - y).max() > MERGE_TOL * size for y in kept):
            kept.append(x)
    return np.array(kept).reshape(-1, len(lo))


class CurveTracer:
    """The sweep of one curve: its systems, solved on the given executor with the given seed."""

    def __init__(self, system: PolynomialSystem, lo, hi, sweep: int, executor, seed: int, groups=None, faces=None,
                 use_witness: bool = True):
        self.system, self.lo, self.hi, self.sweep = system, lo, hi, sweep
        self.groups = groups            # variable groups (names), or None for total-degree starts
        self.faces = range(system.n_variables) if faces is None else faces
        self.compiled = system.compile()
        self.executor, self.seed = executor, seed
        self.use_witness = use_witness  # generic sections moved from witness sets (else solved)
        self.solve_paths = 0        # paths tracked by the critical systems' and direct sections' solves
        self.section_paths = 0      # paths of the sections moved along their coordinate
        self.branches = 0           # branches marched so far
        others = [v for j, v in enumerate(system.variables) if j != sweep]
        self.others = others
        self.slice_system = PolynomialSystem(system.equations, variables=others,
                                             parameters=[system.variables[sweep]])
        self._generic: dict = {}    # j -> (system, c*, finite solutions of the generic section X_j = c*)
        self._locks = {j: threading.Lock() for j in range(system.n_variables)}
        names = system.variable_names
        self.group_indices = [[names.index(v) for v in g] for g in (groups or [names])]
        self.group_of = {j: k for k, g in enumerate(self.group_indices) for j in g}
        self._witness: dict[int, WitnessSet] = {}   # variable group -> its witness set
        self._group_locks = {k: threading.Lock() for k in range(len(self.group_indices))}
        self._count = threading.Lock()
        self._critical = self._critical_compiled = None
        self._critical_lock = threading.RLock()
        self.critical_exact = False     # critical points complete: no path lost, or proved by monodromy
        self.critical_paths = 0         # paths of that step
        self.complex_critical = None    # its distinct finite regular solutions, complex included
        self.monodromy = None           # how the monodromy solve went, where it was used
        self.certified = 0
        self._uncertified: list = []    # (point, whether a critical point) not certified
        self._certified_critical = np.zeros((0, system.n_variables))

    def critical_system(self) -> tuple[PolynomialSystem, list[str]]:
        """``P = 0, J v = 0, a · v = 1`` and the names of the unknowns ``v``, built once per
        trace, in the ring of polynomials (the Jacobian of a multilocal event's equations as
        sympy expressions costs seconds)."""
        with self._critical_lock:
            if self._critical is None:
                n = self.system.n_equations
                vs = sympy.symbols(f"_v0:{n}")
                gens = tuple(self.system.variables) + vs
                P = [in_generators(p, gens) for p in self.system.equations]
                v = [sympy.Poly(s, *gens) for s in vs]
                J = [[p.diff(x) for x in self.others] for p in P]
                a = self._critical_a = np.random.default_rng(self.seed).normal(size=n)
                eqs = P + [sum(J[i][j] * v[j] for j in range(n)) for i in range(n)]
                eqs.append(sum(float(a[j]) * v[j] for j in range(n)) - 1)
                self._critical = (PolynomialSystem(eqs, variables=gens), [str(s) for s in vs])
            return self._critical

    @property
    def critical_compiled(self):
        """:meth:`critical_system`, compiled once."""
        with self._critical_lock:
            if self._critical_compiled is None:
                self._critical_compiled = self.critical_system()[0].compile()
            return self._critical_compiled

    def critical_points(self) -> np.ndarray:
        """Real critical points of the sweep coordinate on the curve, in the box (step 1), every
        solution of the critical system from a start system; their complex count is kept.
        Where paths of that solve failed, the points are also found by monodromy
        (:meth:`monodromy_critical_points`), whose trace test then proves the joined set
        complete (but for the curve's singular points, see :mod:`.monodromy`)."""
        system, vs = self.critical_system()
        result = self._solve(system, tracker_options=CURVE_TRACKING, **self._start(extra=vs))
        n = self.system.n_variables
        found = result.solutions()[:, :n]
        regular = result.solutions(only_nonsingular=True)[:, :n]
        if result.n_failed:
            more, more_regular = self._by_monodromy()
            found, regular = np.concatenate([found, more]), np.concatenate([regular, more_regular])
        else:
            self.critical_exact = True
        self.critical_paths += result.n_paths
        self.complex_critical = len(distinct_rows(regular))
        return _real_points(distinct_rows(found), self.lo, self.hi)

    def given_critical_points(self, points: np.ndarray, complete: bool, paths: int) -> np.ndarray:
        """Real critical points in the box (step 1) from the complex ``points`` found elsewhere
        (moved from generic data), with whether they are complete and the paths they cost."""
        points = np.asarray(points, dtype=np.complex128).reshape(-1, self.system.n_variables)
        self.critical_exact = bool(complete)
        with self._count:
            self.critical_paths += int(paths)
            self.solve_paths += int(paths)
        self.complex_critical = len(distinct_rows(points))
        return _real_points(distinct_rows(points), self.lo, self.hi)

    def monodromy_critical_points(self) -> np.ndarray:
        """Real critical points of the sweep coordinate on the curve, in the box (step 1), by
        monodromy from the witness set of the sweep variable's group (:mod:`.monodromy`): as
        many paths as there are critical points, times the loops, not a start system's count."""
        found, regular = self._by_monodromy()
        self.complex_critical = len(regular)
        return _real_points(found, self.lo, self.hi)

    def _by_monodromy(self) -> tuple[np.ndarray, np.ndarray]:
        """The critical points by monodromy, all and the regular ones (complex); whether they
        are proved complete goes to ``critical_exact``, the run to ``monodromy``."""
        expressions = [p.as_expr() for p in self.system.equations]
        M = CriticalMonodromy(expressions, self.system.variables, self.sweep, self.witness(self.sweep),
                              executor=self.executor, seed=self.seed)
        found = M.at_target()
        self.monodromy = {"loops": M.loops, "generic_critical_points": len(M.base), "trace_defect": M.defect,
                          "complete": M.complete, "seeds_lost": M.seeds_lost, "paths_by_step": dict(M.paths),
                          "lost_by_step": dict(M.lost)}
        self.critical_exact = (M.complete and M.seeds_lost == 0 and M.lost["target"] == 0
                               and self.witness(self.sweep).complete)
        with self._count:
            self.critical_paths += sum(M.paths.values())
            self.solve_paths += sum(M.paths.values())
        return found, M.regular_at_target

    def certify(self, points: np.ndarray, j: int | None = None, c: float | None = None) -> np.ndarray:
        """Which real ``points`` are certified (:mod:`aspect_dist.continuation.certify`): as zeros of the curve's
        equations and ``X_j = c``, or (without ``j``) of the critical system, their null vector
        ``v`` computed; the counts join the trace's."""
        if not len(points):
            return np.zeros(0, dtype=bool)
        if j is None:
            compiled = self.critical_compiled
            nowhere = np.full(compiled.n_variables, np.nan)      # no null vector: not certified
            Y = np.array([y if y is not None else nowhere for y in map(self._with_null_vector, points)])
        else:
            compiled, Y = with_hyperplane(self.compiled, j, c), points
        proved = certify(compiled, Y)
        with self._count:
            if j is None:
                self._certified_critical = np.concatenate([self._certified_critical, points[proved]])
            self.certified += int(proved.sum())
            self._uncertified.extend((p, j is None) for p in points[~proved])
        return proved

    def certificates(self) -> tuple[int, np.ndarray]:
        """The points certified, and those not: a section point that is a certified critical
        point counts as certified (the section is tangent to the curve there, so the point is
        a double root of the section, and the critical point's certificate is its own)."""
        size = float(np.abs(self.hi - self.lo).max())
        certified, left = self.certified, []
        for p, critical in self._uncertified:
            distance = np.abs(self._certified_critical - p).max(axis=1).min(initial=np.inf)
            if not critical and distance < MERGE_TOL * size:
                certified += 1
            else:
                left.append(p)
        return certified, np.array(left).reshape(-1, self.system.n_variables)

    def _with_null_vector(self, p: np.ndarray):
        """``(p, v)`` with ``J_0(p) v = 0``, ``a · v = 1``, or None where ``a · v = 0``."""
        _, J = self.compiled.evaluate(p[None].astype(np.complex128))
        v = np.linalg.svd(np.delete(J[0].real, self.sweep, axis=1))[2][-1]
        self.critical_system()              # draws a
        a = self._critical_a
        return None if abs(a @ v) < 1e-12 else np.concatenate([p, v / (a @ v)])

    def path_estimate(self, critical: str = "exact") -> int:
        """Start paths of the critical (or, when ``critical="sampled"``, the seed sections'; with
        ``"monodromy"``, the witness set's, the loops not counted),
        face and generic slice solves under the curve's multi-homogeneous groups (the parameter
        homotopies then take one path per finite solution of a generic hyperplane section).
        An upper bound: where a mixed volume is smaller, ``auto`` tracks that many."""
        def paths(system, extra=()):
            start = self._start(extra)
            if "variable_groups" not in start:
                return int(np.prod(system.degrees(), dtype=object))
            names = system.variable_names
            groups = [[names.index(v) for v in g] for g in start["variable_groups"]]
            return bezout_number(system.multidegrees(groups), [len(g) for g in groups])

        def hyperplane(j):
            """Paths of the curve's equations and ``X_j = c``, counted without building that system."""
            if not self.groups:
                return int(np.prod(self.system.degrees(), dtype=object))
            names = self.system.variable_names
            groups = [[names.index(v) for v in g] for g in self.groups]
            plane = [[int(j in g) for g in groups]]
            return bezout_number(np.vstack([self.system.multidegrees(groups), plane]), [len(g) for g in groups])

        if critical == "monodromy":     # the witness set; the loops' paths are not known before
            first = hyperplane(self.sweep)
        elif critical == "generic":     # moved from generic data, counted there
            first = 0
        elif critical != "sampled":
            system, vs = self.critical_system()
            first = paths(system, vs)
        else:                   # the critical system is not built: its sympy Jacobian costs seconds
            first = sum(hyperplane(j) for j in self.seed_variables())
        return first + sum(hyperplane(j) for j in self.faces) + hyperplane(self.sweep)

    def seed_variables(self) -> list[int]:
        """The variables sliced besides the sweep coordinate when the critical points are
        sampled: the others of the sweep variable's group (all others without groups)."""
        names = self.system.variable_names
        group = next((g for g in self.groups if names[self.sweep] in g), names) if self.groups else names
        return [names.index(v) for v in group if v != names[self.sweep]]

    def _start(self, extra=(), without=None) -> dict:
        """Start-system arguments of a solve over the variables (less ``without``) and ``extra``:
        the automatic choice (:mod:`aspect_dist.continuation.start.root_counts`), offered the curve's variable groups."""
        if self.groups is None:
            return dict(start_system="auto")
        groups = [[v for v in g if v != without] for g in self.groups] + ([list(extra)] if extra else [])
        return dict(start_system="auto", variable_groups=[g for g in groups if g])

    def _solve(self, system, **kwargs):
        result = solve(system, executor=self.executor, seed=self.seed, **kwargs)
        with self._count:
            self.solve_paths += result.n_paths
        return result

    @property
    def paths(self) -> int:
        """Paths tracked so far: the solves', the witness sets' and the sections'."""
        return self.solve_paths + self.section_paths + sum(w.paths for w in self._witness.values())

    def together(self, *calls) -> list:
        """The values of ``calls`` (functions of no argument): independent solves, run
        concurrently on an executor of several workers (their batches then share the workers)."""
        if self.executor.n_workers == 1 or len(calls) < 2:
            return [call() for call in calls]
        with ThreadPoolExecutor(len(calls)) as pool:
            return [f.result() for f in [pool.submit(call) for call in calls]]

    def witness(self, j: int) -> WitnessSet:
        """The witness set of ``X_j``'s variable group (:mod:`.witness`), solved once per trace
        (its hyperplane drawn from the seed and the group alone)."""
        k = self.group_of[j]
        with self._group_locks[k]:
            if k not in self._witness:
                self._witness[k] = WitnessSet(self.system.equations, self.system.variables, self.group_indices[k],
                                              executor=self.executor, seed=self.seed, groups=self.groups)
            return self._witness[k]

    @property
    def witness_sets(self) -> dict:
        """The witness sets solved so far, by their group's variables."""
        names = self.system.variable_names
        return {",".join(names[j] for j in self.group_indices[k]): w for k, w in sorted(self._witness.items())}

    def _generic_section(self, j: int):
        """``(system, c*, start)``: the section ``X_j = c*`` of the curve at a generic complex
        ``c*`` (drawn from the seed and ``j`` alone, so that the order the sections are asked
        for does not matter), kept for every section of ``X_j`` the trace needs.  It is the
        witness set of ``X_j``'s group moved onto ``X_j = c*`` — every finite point of that
        section, since the hyperplane ``X_j = c*`` belongs to the group's family — and a
        section of ``X_j`` is then only ever moved along ``X_j``, a short move with one path
        per finite point.  Moving a coordinate's section to a hyperplane of another coordinate
        would miss the points that come in from infinity there (see :mod:`.witness`).  Where
        the witness set is not proved complete, or a path of that move failed, the section is
        also solved from scratch, and the two are joined; without ``use_witness`` (a sampled
        trace, which proves nothing) it is only solved from scratch."""
        with self._locks[j]:
            if j not in self._generic:
                x = self.system.variables[j]
                others = [v for k, v in enumerate(self.system.variables) if k != j]
                system = (self.slice_system if j == self.sweep else
                          PolynomialSystem(self.system.equations, variables=others, parameters=[x]))
                rng = np.random.default_rng([self.seed, j])
                c_star = complex(rng.normal(), rng.normal())
                Y, complete = np.zeros((0, len(others)), complex), False
                if self.use_witness:
                    W = self.witness(j)
                    plane = np.r_[np.eye(len(W.group))[W.group.index(j)], c_star]
                    (Y,), lost = W.moved(W.points, W.hyperplane, [plane], only_nonsingular=True)
                    Y, complete = np.delete(Y, j, axis=1), W.complete and not lost
                if not complete:
                    again = self._solve(system, parameters=[c_star], **self._start(without=str(x)))
                    Y = distinct_rows(np.concatenate([Y, again.solutions(only_nonsingular=True)]))
                self._generic[j] = (system, c_star, Y)
            return self._generic[j]

    def _sweep(self, system, start, c_star: complex, values) -> list[np.ndarray]:
        """The solutions ``start`` of ``system`` at ``c*`` moved to each value (one batch)."""
        if not len(start) or not len(values):
            return [np.zeros((0, system.n_variables), complex) for _ in values]
        moved = sweep(system, start, [c_star], [[v] for v in values], executor=self.executor, seed=self.seed)
        with self._count:
            self.section_paths += sum(r.n_paths for r in moved)
        return [r.solutions() for r in moved]

    def sections(self, j: int, values) -> list[np.ndarray]:
        """Real points of ``Γ ∩ {X_j = c}`` in the box for each value: the generic complex
        section ``X_j = c*`` moved to each (solved directly where an equation involves ``X_j``
        alone)."""
        x = self.system.variables[j]
        others = [v for k, v in enumerate(self.system.variables) if k != j]
        if any(all(p.degree(v) <= 0 for v in others) for p in self.system.equations):
            found = [_real_points(self._solve(PolynomialSystem([*self.system.equations, x - float(c)],
                                                               variables=self.system.variables),
                                              **self._start()).solutions(), self.lo, self.hi) for c in values]
            for c, X in zip(values, found):
                self.certify(X, j, float(c))
            return found
        return self._moved_section(j, values)

    def _moved_section(self, j: int, values) -> list[np.ndarray]:
        """Real points of ``Γ ∩ {X_j = c}`` in the box for each value, from the generic section
        of ``X_j`` moved to each (one sweep)."""
        system, c_star, start = self._generic_section(j)
        values = [float(c) for c in values]
        moved = self._sweep(system, start, c_star, values)
        found = [_real_points(np.insert(Y, j, c, axis=1), self.lo, self.hi) for c, Y in zip(values, moved)]
        for c, X in zip(values, found):
            self.certify(X, j, c)
        return found

    def box_points(self) -> np.ndarray:
        """Real points where the curve meets a face of the box (step 2), every face variable's
        sections at once."""
        found = self.together(*[lambda j=j: self.sections(j, [self.lo[j], self.hi[j]]) for j in self.faces])
        found = [X for pair in found for X in pair]
        return np.concatenate(found) if found else np.zeros((0, len(self.lo)))

    def slices(self, values: np.ndarray) -> list[np.ndarray]:
        """Real points of ``Γ ∩ {X0 = c}`` in the box for each value (step 3)."""
        return self._moved_section(self.sweep, values)

    def march(self, starts: np.ndarray, c_from: np.ndarray, c_to: np.ndarray):
        """Follow each real point ``starts[i]`` (at ``X0 = c_from[i]``) towards ``c_to[i]``, each
        branch an item of one batch on the executor (step 4).  Returns the polylines ``(B, K, n + 1)``, stopping
        just short of ``c_to``, whether each branch was followed to the end, and the points
        ``(B, n + 1)`` where the others stopped (NaN for the branches followed)."""
        plan = march_plan(self.slice_system, self.seed)
        c_from, c_to = np.asarray(c_from, dtype=float), np.asarray(c_to, dtype=float)
        self.branches += len(starts)
        items = {"Y": np.delete(starts, self.sweep, axis=1).astype(float), "from": c_from, "to": c_to}
        done = self.executor.gather(Batch(MARCH, plan, items))
        lines, ok, stops = done["lines"], done["ok"], done["stops"]
        values = c_from[:, None] + MARCH_FRACTIONS[None, :] * (c_to - c_from)[:, None]
        return np.insert(lines, self.sweep, values, axis=2), ok, np.insert(stops[:, 1:], self.sweep, stops[:, 0], axis=1)

    def sampled_critical_points(self, n_slices: int, seeds=(), n_seeds: int = SEED_SLICES) -> np.ndarray:
        """Critical points of the sweep coordinate found without the critical system's start
        paths: ``Γ`` is sliced at ``n_slices + 1`` evenly spaced values, and also at ``n_seeds``
        values of each variable in ``seeds``; every real point is marched in the sweep
        coordinate to the neighbouring slices, and where a march stops (the branch turns back or
        meets another) Newton's method on the critical system, from the stopping point and the
        null vector of ``J`` there, gives the critical point.  A component of ``Γ`` is missed
        only if it meets none of the slices: narrower than ``1 / n_slices`` of the box in the
        sweep coordinate and than ``1 / n_seeds`` in every seed variable."""
        s = self.sweep
        values = np.linspace(self.lo[s], self.hi[s], n_slices + 1)
        starts, c_from, c_to = [], [], []

        def towards_neighbours(p, at):
            below, above = values[values < at - MERGE_TOL], values[values > at + MERGE_TOL]
            for c in ([below[-1]] if len(below) else []) + ([above[0]] if len(above) else []):
                starts.append(p)
                c_from.append(at)
                c_to.append(c)

        inner = {j: np.linspace(self.lo[j], self.hi[j], n_seeds + 2)[1:-1] for j in seeds}
        at_slices, *at_seeds = self.together(lambda: self.slices(values),
                                              *[lambda j=j: self.sections(j, inner[j]) for j in seeds])
        for c, points in zip(values, at_slices):
            for p in points:
                towards_neighbours(p, c)
        for sections in at_seeds:
            for points in sections:
                for p in points:
                    towards_neighbours(p, p[s])
        if not starts:
            return np.zeros((0, len(self.lo)))
        _, ok, stops = self.march(np.array(starts), np.array(c_from), np.array(c_to))
        found = [self._critical_newton(p) for p in stops[~ok]]
        return _distinct(np.array([p for p in found if p is not None]).reshape(-1, len(self.lo)), self.lo, self.hi)

    def _critical_newton(self, p: np.ndarray):
        """The critical point next to ``p`` (Newton on ``P = 0, J v = 0, a · v = 1``), or None."""
        compiled = self.critical_compiled
        n = self.system.n_equations
        y = self._with_null_vector(p)
        if y is None:
            return None
        y = y.astype(np.complex128)
        for _ in range(30):
            F, Jc = compiled.evaluate(y[None])
            step = np.linalg.lstsq(Jc[0], F[0], rcond=None)[0]
            y = y - step
            if np.abs(step).max() < 1e-13 * (1 + np.abs(y).max()):
                break
        x = y[:n + 1]
        F, _ = compiled.evaluate(y[None])
        if np.abs(F).max() > 1e-8 * (1 + np.abs(y).max()) or np.abs(x.imag).max() > REAL_TOL * (1 + np.abs(x).max()):
            return None
        if np.abs(x.real - p).max() > 0.05 * float(np.abs(self.hi - self.lo).max()):
            return None
        return x.real
