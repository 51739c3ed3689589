"""Tracing the real branches of a curve of n equations in n + 1 unknowns (Sect. 3.1, App. C).

The curve ``Γ: P(X) = 0`` in ``R^(n+1)`` is swept along one coordinate ``X0`` inside a box:

1. *Critical points* of ``X0`` on ``Γ`` (singular points included): ``P = 0``, ``J v = 0``,
   ``a · v = 1`` with ``J = ∂P/∂(X1..Xn)`` and extra unknowns ``v`` — App. C's ``det J = 0``
   without expanding the determinant.  Solved from a total-degree start, or, when the
   variables fall into groups, from the multihomogeneous start of the groups and ``v`` — or,
   with ``critical="monodromy"``, from the witness set by monodromy (:mod:`.monodromy`, also
   run where paths of the start system's solve failed, to prove the points complete) — or,
   with ``critical="sampled"``, from evenly spaced slices and the marches between them
   (:meth:`CurveTracer.sampled_critical_points`), without that system's start paths.
2. *Box points*: ``Γ`` meets each face ``X_j = lo_j`` or ``hi_j`` (of the variables whose faces
   it may cross), by parameter homotopies from one generic complex hyperplane ``X_j = c*``.
3. *Slices*: ``Γ ∩ {X0 = c}`` at these breakpoints and at the midpoints between them, by
   parameter homotopies from one generic complex slice (``c`` is the parameter).

In an exact trace the generic section ``X_j = c*`` is the witness set of ``X_j``'s variable
group moved there (:mod:`.witness`: one solve per group and trace, proved complete by the
trace test); a sampled one solves it from scratch.

Each family of sections — the slices, the faces ``X_j = lo_j, hi_j``, the seed sections — is
one sweep: every start solution moved to every value, one batch of tasks on the executor
(:func:`aspect_dist.continuation.solve.sweep`), not one solve per value.  Every real point of a section and
every critical point is certified (:mod:`aspect_dist.continuation.certify`); those that are not are counted as such.
4. *Marching* (:mod:`.marching`): from each real midpoint sample towards both ends of its
   interval, tracking the slice's parameter homotopy along real ``c`` (the predictor–corrector of
   eqs. 20–21, here RK4 and Newton), the branches one batch of tasks; each branch ends on the
   nearest slice point at the end.
5. *Assembly* into a :class:`~aspect_dist.curves.curve_graph.CurveGraph`.
"""

from __future__ import annotations

import numpy as np

from ..continuation.execution import run_on
from ..continuation.polynomial import PolynomialSystem
from ..errors import InvalidInputError
from .curve_graph import CurveGraph
from .tracer import CurveTracer

# breakpoints closer than this (relative) are one slice.  Distinct critical points can be far
# closer in the sweep coordinate than in space: a contour generator seen from 0.01° off an
# event has pairs 5e-7 of the box apart in it and 2e-2 apart in space, and a slice through
# both would lose the branches between them.
BREAK_TOL = 1e-9
TANGENT_TOL = 1e-4     # slice points this close to a critical point on the slice (relative) are it
SAMPLED_SLICES = 24    # slices of a trace whose critical points are found by sampling
CRITICAL_MODES = ("exact", "solve", "monodromy", "sampled", "generic")   # "solve" is "exact"'s earlier name


def parse_box(box, m: int) -> tuple[np.ndarray, np.ndarray]:
    try:
        lo, hi = (np.broadcast_to(np.asarray(b, dtype=float), (m,)).copy() for b in box)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"box: expected (lo, hi), numbers or {m} numbers each, got {box!r}") from exc
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()) or (hi <= lo).any():
        raise InvalidInputError(f"box: every lower bound must be finite and below its upper bound, got {box!r}")
    return lo, hi


def _with_critical(X: np.ndarray, c: float, critical: np.ndarray, sweep: int, lo, hi) -> np.ndarray:
    """The points ``X`` of the breakpoint slice ``X_sweep = c``, with the critical points on it
    in place of the slice points beside them (within :data:`TANGENT_TOL` of the box).  The
    slice is tangent to the curve there: each is a double root of the slice, which its
    parameter homotopy ends only to about the square root of the precision, or loses (two at
    once, where a symmetry puts two critical points on one slice), while the critical point
    itself is known (and certified where it is regular)."""
    on = critical[np.abs(critical[:, sweep] - c) < BREAK_TOL * (hi[sweep] - lo[sweep])]
    if not len(on):
        return X
    size = float(np.abs(hi - lo).max())
    kept = []           # a singular point may come out of the critical solve as a close cluster
    for p in on:
        if all(np.abs(p - q).max() >= TANGENT_TOL * size for q in kept):
            kept.append(p)
    beside = np.zeros(len(X), dtype=bool)
    for p in kept:
        beside |= np.abs(X - p).max(axis=1) < TANGENT_TOL * size
    return np.concatenate([X[~beside], np.array(kept)])


def path_estimate(equations, variables, groups=None, faces=None, direction=None, critical: str = "exact") -> int:
    """How many start paths :func:`trace_curve` will track before the slices' parameter
    homotopies (same arguments; a box is not needed)."""
    system = PolynomialSystem(equations, variables=variables)
    names = system.variable_names
    sweep = 0 if direction is None else names.index(str(direction))
    face_indices = None if faces is None else [names.index(str(v)) for v in faces]
    groups = None if groups is None else [[str(v) for v in g] for g in groups]
    m = system.n_variables
    tracer = CurveTracer(system, np.zeros(m), np.ones(m), sweep, None, 0, groups, face_indices)
    return tracer.path_estimate(critical)


def trace_curve(equations, variables, box, *, direction=None, groups=None, faces=None, critical: str = "exact",
                samples: int = SAMPLED_SLICES, executor=None, backend: str = "serial", workers=None,
                scheduler: str | None = None, seed: int = 0, known_critical: dict | None = None) -> CurveGraph:
    """All real branches of ``P(X) = 0`` (``n`` equations in ``n + 1`` unknowns) inside ``box``.

    Args:
        equations: sympy expressions or strings.
        variables: the ``n + 1`` unknowns (names or Symbols).
        box: ``(lo, hi)``, each a number or one number per variable.
        direction: the sweep coordinate (a variable name or index; default the first).
        groups: a partition of the variables (names) for multihomogeneous start systems, where
            the equations have lower degrees in groups of variables; default total degree.
        faces: the variables (names) whose box faces the curve may cross; default all.  Leave
            out those the curve is known to stay strictly inside (saves their solves).
        critical: how the critical points are found: ``"exact"`` (or ``"solve"``) — every
            solution of the critical system (step 1) from a start system; ``"monodromy"`` —
            the same points from the witness set by monodromy (:mod:`.monodromy`), proved
            complete by a trace test, in paths a multiple of their true number;
            ``"sampled"`` — from ``samples + 1`` evenly spaced slices and
            :data:`~.tracer.SEED_SLICES` slices in each other variable of the sweep variable's
            group (:meth:`CurveTracer.sampled_critical_points`), without the critical system's
            start paths, missing only components narrower than
            ``1 / samples`` of the box in the sweep coordinate and ``1 / SEED_SLICES`` in each of
            those variables.
            ``"generic"`` — given as ``known_critical``.
        executor, backend, workers, scheduler, seed: as for :func:`aspect_dist.continuation.solve`; every
            polynomial solve and every branch's march of the trace runs there.
        known_critical: with ``critical="generic"``, the critical points found elsewhere (moved
            from generic data, :mod:`aspect_dist.events.generic`): ``points`` ``(m, n + 1)``
            complex, every isolated one, ``complete`` whether that is proved, ``paths`` their cost.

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
    lo, hi = parse_box(box, m)
    names = system.variable_names
    if direction is None:
        sweep = 0
    elif isinstance(direction, (int, np.integer)) and 0 <= direction < m:
        sweep = int(direction)
    elif str(direction) in names:
        sweep = names.index(str(direction))
    else:
        raise InvalidInputError(f"direction: expected one of {', '.join(names)}, got {direction!r}")
    if groups is not None:
        groups = [[str(v) for v in g] for g in groups]
        if sorted(v for g in groups for v in g) != sorted(names) or not all(groups):
            raise InvalidInputError(f"groups: expected a partition of {', '.join(names)}, got {groups!r}")
    face_indices = None
    if faces is not None:
        unknown = [str(v) for v in faces if str(v) not in names]
        if unknown:
            raise InvalidInputError(f"faces: {', '.join(unknown)} not among the variables {', '.join(names)}")
        face_indices = [names.index(str(v)) for v in faces]
    if critical not in CRITICAL_MODES:
        raise InvalidInputError(f"critical: expected one of {', '.join(CRITICAL_MODES)}, got {critical!r}")
    if (critical == "generic") != (known_critical is not None):
        raise InvalidInputError("known_critical: give the critical points exactly when critical is 'generic'")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 2:
        raise InvalidInputError(f"samples: expected an integer >= 2, got {samples!r}")
    def work(ex):
        tracer = CurveTracer(system, lo, hi, sweep, ex, seed, groups, face_indices, use_witness=critical != "sampled")
        if critical == "monodromy":
            critical_points = tracer.monodromy_critical_points
        elif critical == "generic":
            def critical_points():
                return tracer.given_critical_points(**known_critical)
        elif critical != "sampled":
            critical_points = tracer.critical_points
        else:
            def critical_points():
                return tracer.sampled_critical_points(int(samples), tracer.seed_variables())
        found, boundary = tracer.together(critical_points, tracer.box_points)
        tracer.certify(found)
        breaks = np.concatenate([found[:, sweep], boundary[:, sweep], [lo[sweep], hi[sweep]]])
        breaks = np.unique(np.round(breaks, 12))
        breaks = breaks[np.concatenate([[True], np.diff(breaks) > BREAK_TOL * (hi[sweep] - lo[sweep])])]
        mids = (breaks[:-1] + breaks[1:]) / 2
        at = tracer.slices(np.concatenate([breaks, mids]))
        at_breaks = [_with_critical(X, c, found, sweep, lo, hi) for c, X in zip(breaks, at[:len(breaks)])]
        graph = CurveGraph.assemble(tracer, names, breaks, at_breaks, mids, at[len(breaks):], found, boundary)
        certified, uncertified = tracer.certificates()
        witness = {g: {"degree": w.degree, "paths": w.paths, "trace_defect": w.defect, "complete": w.complete}
                   for g, w in tracer.witness_sets.items()}
        sections_complete = bool(witness) and all(w["complete"] for w in witness.values())
        witness_paths = sum(w["paths"] for w in witness.values())
        graph.stats = {"paths": tracer.paths, "branches": tracer.branches, "critical_points": len(found),
                       "paths_by_step": {"critical": tracer.critical_paths, "witness_sets": witness_paths,
                                         "sections": tracer.paths - tracer.critical_paths - witness_paths},
                       "critical": critical if critical in ("sampled", "monodromy", "generic") else "exact",
                       "complex_critical_points": tracer.complex_critical, "witness_sets": witness,
                       "sections_proved_complete": sections_complete,
                       "proved_complete": tracer.critical_exact and sections_complete,
                       "certified_points": certified, "uncertified_points": len(uncertified)}
        if tracer.monodromy is not None:
            graph.stats["monodromy"] = tracer.monodromy
        graph.uncertified_points = uncertified
        return graph

    return run_on(work, executor, backend, workers, scheduler)
