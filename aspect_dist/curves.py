"""Tracing the real branches of a curve of n equations in n + 1 unknowns (Sect. 3.1, App. C).

The curve ``Γ: P(X) = 0`` in ``R^(n+1)`` is swept along one coordinate ``X0`` inside a box:

1. *Critical points* of ``X0`` on ``Γ`` (singular points included): ``P = 0``, ``J v = 0``,
   ``a · v = 1`` with ``J = ∂P/∂(X1..Xn)`` and extra unknowns ``v`` — App. C's ``det J = 0``
   without expanding the determinant.  Solved from a total-degree start: measured on the
   parabolic curve of the torus (``benchmarks/bench_curves.py``), 1600 total-degree paths took
   24.6 s against 80.9 s for the 480 paths of the two-group ``(X, v)`` start, whose
   linear-product start system, expanded into monomials, costs more to evaluate than it saves.
2. *Box points*: ``Γ`` meets each face ``X_j = lo_j`` or ``hi_j``.
3. *Slices*: ``Γ ∩ {X0 = c}`` at these breakpoints and at the midpoints between them, by
   parameter homotopies from one generic complex slice (``c`` is the parameter).
4. *Marching* (:mod:`.marching`): from each real midpoint sample towards both ends of its
   interval, tracking the slice's parameter homotopy along real ``c`` (the predictor–corrector of
   eqs. 20–21, here RK4 and Newton), each branch a task on the backend; each branch ends on the
   nearest slice point at the end.
5. *Assembly* into a :class:`~aspect_dist.curve_graph.CurveGraph`.
"""

from __future__ import annotations

import numpy as np
import sympy

from .curve_graph import CurveGraph
from .errors import InvalidInputError
from .marching import MARCH_FRACTIONS, march_plan
from .polynomial import PolynomialSystem
from .solve import solve

REAL_TOL = 1e-7        # relative imaginary part below which a point counts as real
MERGE_TOL = 1e-6       # relative distance below which two breakpoint points are one node


def _box(box, m: int) -> tuple[np.ndarray, np.ndarray]:
    try:
        lo, hi = (np.broadcast_to(np.asarray(b, dtype=float), (m,)).copy() for b in box)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"box: expected (lo, hi), numbers or {m} numbers each, got {box!r}") from exc
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()) or (hi <= lo).any():
        raise InvalidInputError(f"box: every lower bound must be finite and below its upper bound, got {box!r}")
    return lo, hi


def _real_points(X: np.ndarray, lo, hi) -> np.ndarray:
    """Real rows of ``X`` (imaginary parts dropped) that lie in the box."""
    if not len(X):
        return np.zeros((0, len(lo)))
    scale = 1 + np.abs(X).max(axis=1)
    real = np.abs(X.imag).max(axis=1) < REAL_TOL * scale
    R = X[real].real
    pad = 1e-9 * (hi - lo)
    return R[((R >= lo - pad) & (R <= hi + pad)).all(axis=1)]


class CurveTracer:
    """The sweep of one curve: its systems, solved with the given backend and seed."""

    def __init__(self, system: PolynomialSystem, lo, hi, sweep: int, options: dict):
        self.system, self.lo, self.hi, self.sweep = system, lo, hi, sweep
        self.compiled = system.compile()
        self.options = options
        self.rank = 0               # the MPI rank this process has in the solves (0 elsewhere)
        others = [v for j, v in enumerate(system.variables) if j != sweep]
        self.others = others
        self.expressions = [p.as_expr() for p in system.equations]
        self.slice_system = PolynomialSystem(self.expressions, variables=others,
                                             parameters=[system.variables[sweep]])
        self.rng = np.random.default_rng(options["seed"])

    def _full(self, c: float, Y: np.ndarray) -> np.ndarray:
        """Points ``(c, Y)`` with the sweep coordinate put back in its place."""
        return np.insert(Y, self.sweep, c, axis=1)

    def critical_points(self) -> np.ndarray:
        """Real critical points of the sweep coordinate on the curve, in the box (step 1)."""
        n = self.system.n_equations
        vs = sympy.symbols(f"_v0:{n}")
        P = self.expressions
        J = [[sympy.diff(p, x) for x in self.others] for p in P]
        a = self.rng.normal(size=n)
        eqs = P + [sum(J[i][j] * vs[j] for j in range(n)) for i in range(n)]
        eqs.append(sum(float(a[j]) * vs[j] for j in range(n)) - 1)
        variables = list(self.system.variables) + list(vs)
        result = self._solve(PolynomialSystem(eqs, variables=variables))
        return _real_points(result.solutions()[:, :n + 1], self.lo, self.hi)

    def _solve(self, system, **kwargs):
        result = solve(system, **self.options, **kwargs)
        self.rank = result.stats.get("rank", 0)
        return result

    def box_points(self) -> np.ndarray:
        """Real points where the curve meets a face of the box (step 2)."""
        found = []
        for j, x in enumerate(self.system.variables):
            for bound in (self.lo[j], self.hi[j]):
                face = self.expressions + [x - float(bound)]
                result = self._solve(PolynomialSystem(face, variables=self.system.variables))
                found.append(_real_points(result.solutions(), self.lo, self.hi))
        return np.concatenate(found) if found else np.zeros((0, len(self.lo)))

    def slices(self, values: np.ndarray) -> list[np.ndarray]:
        """Real points of ``Γ ∩ {X0 = c}`` in the box for each value (step 3)."""
        c_star = complex(self.rng.normal(), self.rng.normal())
        generic = self._solve(self.slice_system, parameters=[c_star])
        start = generic.solutions(only_nonsingular=True)
        out = []
        for c in values:
            if not len(start):
                out.append(np.zeros((0, len(self.lo))))
                continue
            moved = self._solve(self.slice_system, start_solutions=start, start_parameters=[c_star],
                                target_parameters=[c])
            out.append(_real_points(self._full(c, moved.solutions()), self.lo, self.hi))
        return out

    def march(self, starts: np.ndarray, c_from: np.ndarray, c_to: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Follow each real point ``starts[i]`` (at ``X0 = c_from[i]``) towards ``c_to[i]``, each
        branch a task on the backend (step 4).  Returns the polylines ``(B, K, n + 1)``, stopping
        just short of ``c_to``, and whether each branch was followed to the end."""
        from scheduler import run_march

        plan = march_plan(self.slice_system, self.options["seed"])
        c_from, c_to = np.asarray(c_from, dtype=float), np.asarray(c_to, dtype=float)
        lines, ok = run_march(plan, np.delete(starts, self.sweep, axis=1), c_from, c_to,
                              backend=self.options["backend"], workers=self.options["workers"],
                              scheduler=self.options["scheduler"])
        values = c_from[:, None] + MARCH_FRACTIONS[None, :] * (c_to - c_from)[:, None]
        return np.insert(lines, self.sweep, values, axis=2), ok


def trace_curve(equations, variables, box, *, direction=None, backend: str = "serial", workers=None,
                scheduler: str | None = None, seed: int = 0) -> CurveGraph:
    """All real branches of ``P(X) = 0`` (``n`` equations in ``n + 1`` unknowns) inside ``box``.

    Args:
        equations: sympy expressions or strings.
        variables: the ``n + 1`` unknowns (names or Symbols).
        box: ``(lo, hi)``, each a number or one number per variable.
        direction: the sweep coordinate (a variable name or index; default the first).
        backend, workers, scheduler, seed: as for :func:`aspect_dist.solve`; every polynomial
            solve and every branch's march of the trace runs there.

    Raises:
        SystemFormatError: an equation is invalid or not polynomial.
        InvalidInputError: the counts do not match, the box is empty or inverted, or the
            direction is not a variable.
    """
    system = PolynomialSystem(equations, variables=variables)
    m = system.n_variables
    if system.n_equations != m - 1:
        raise InvalidInputError(f"equations: a curve needs n equations in n + 1 unknowns, got "
                                f"{system.n_equations} equations in {m} unknowns")
    lo, hi = _box(box, m)
    names = system.variable_names
    if direction is None:
        sweep = 0
    elif isinstance(direction, (int, np.integer)) and 0 <= direction < m:
        sweep = int(direction)
    elif str(direction) in names:
        sweep = names.index(str(direction))
    else:
        raise InvalidInputError(f"direction: expected one of {', '.join(names)}, got {direction!r}")
    from workers import session

    with session(backend, workers, scheduler) as options:
        tracer = CurveTracer(system, lo, hi, sweep, dict(options, seed=seed))
        critical = tracer.critical_points()
        boundary = tracer.box_points()
        breaks = np.concatenate([critical[:, sweep], boundary[:, sweep], [lo[sweep], hi[sweep]]])
        breaks = np.unique(np.round(breaks, 12))
        breaks = breaks[np.concatenate([[True], np.diff(breaks) > MERGE_TOL * (hi[sweep] - lo[sweep])])]
        mids = (breaks[:-1] + breaks[1:]) / 2
        at_breaks = tracer.slices(breaks)
        at_mids = tracer.slices(mids)
        graph = CurveGraph.assemble(tracer, names, breaks, at_breaks, mids, at_mids, critical, boundary)
    graph.rank = tracer.rank
    return graph
