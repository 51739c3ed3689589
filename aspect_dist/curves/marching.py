"""Marching along curve branches (App. C, eqs. 20–21).

Between two breakpoints a branch of ``Γ`` is the path of the slice system ``P(c, Y) = 0`` as the
sweep value ``c`` moves along the real line: a parameter homotopy (a :class:`SolvePlan` of kind
``"parameter"`` with ``p(t) = t``) tracked by the RK4–Newton tracker, which records a polyline,
denser towards the end where the branch may run into a critical or singular point, and stops just
short of it.  Branches are the items of tasks of kind ``"march"`` (:data:`MARCH`), on any executor.
"""

from __future__ import annotations

import numpy as np

from ..continuation.execution import TaskKind
from ..continuation.solve import SolvePlan
from ..continuation.tracker import LineSegment, TrackStatus, track

# where the polyline gets a vertex, as fractions of the way from the sample to the end value
MARCH_FRACTIONS = np.concatenate([np.arange(1, 16) / 16, 1 - np.ldexp(1 / 16, -np.arange(1, 9))])


def march_plan(slice_system, seed: int) -> SolvePlan:
    """The plan whose homotopy moves the slice parameter as ``c = t`` (no start solutions of its own)."""
    compiled = slice_system.compile()
    n = compiled.n_variables
    return SolvePlan(compiled, [list(range(n))], "parameter", seed, start_solutions=np.zeros((0, n), complex),
                     start_parameters=np.zeros(1, complex), target_parameters=np.ones(1, complex))


def march(plan: SolvePlan, Y: np.ndarray, c_from: np.ndarray, c_to: np.ndarray):
    """Follow the real points ``Y[i]`` of the slices ``c = c_from[i]`` towards ``c_to[i]``.

    Returns the polylines ``(B, K, n)`` (real, the non-sweep coordinates at the values
    ``c_from + MARCH_FRACTIONS * (c_to - c_from)``), whether each branch was followed, and for a
    branch that was not, where it stopped: ``(B, n + 1)`` the sweep value then the coordinates
    (NaN for the branches followed), next to the critical or singular point that stopped it.
    """
    homotopy, _ = plan.build()
    n = plan.n_variables
    c_from, c_to = np.asarray(c_from, dtype=float), np.asarray(c_to, dtype=float)
    X = homotopy.patches.project(np.concatenate([np.asarray(Y, complex), np.ones((len(Y), 1))], axis=1))
    lines, ok = [], np.ones(len(Y), dtype=bool)
    stops = np.full((len(Y), n + 1), np.nan)
    previous, tangent = c_from, None
    for f in MARCH_FRACTIONS:
        c = c_from + f * (c_to - c_from)
        st = track(homotopy, X, LineSegment(previous, c), dXdt=tangent)
        failed = ok & (st.status != TrackStatus.DONE)
        stops[failed, 0] = (previous + st.tau * (c - previous))[failed]
        stops[failed, 1:] = (st.X[failed, :n] / st.X[failed, n:]).real
        ok &= ~failed
        X, tangent, previous = st.X, st.dXdt, c
        lines.append((X[:, :n] / X[:, n:]).real)
    return np.stack(lines, axis=1), ok, stops


def march_items(plan: SolvePlan, items: dict, options: dict) -> dict:
    """The task of kind ``"march"``: :func:`march` of the branches ``items["Y"]``, ``["from"]``, ``["to"]``."""
    lines, ok, stops = march(plan, items["Y"], items["from"], items["to"])
    return {"lines": lines, "ok": ok, "stops": stops}


MARCH = TaskKind("march", SolvePlan, march_items)
