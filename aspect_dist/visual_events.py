"""Step 1 of the algorithm: trace every visual event curve and map it to the view sphere (Sect. 3.1).

For each event curve ``Ω`` (:mod:`.events`) the real branches are traced with
:func:`~aspect_dist.curves.trace_curve`; each arc gives a :class:`VisualEvent` with its surface
curve ``Γ`` (the contact points) and its view sphere curve ``Δ`` (unit directions ``V``).

* Parabolic arcs: ``V`` is the asymptotic direction at each point (eq. 11: the null direction of
  the second fundamental form, which is degenerate there).  An arc is cut where the event changes
  type: the contour generator ``{F = 0, ∇F · V = 0}`` has a Morse point at the parabolic point,
  and ``∇F · V`` restricted to the surface has there the Hessian ``T^T (Σ_k V_k ∂H/∂x_k - λ H) T``
  (``T`` a tangent basis, ``λ = (H V · N) / |N|^2``): definite — the contour is born as an
  isolated point, a *lip*; indefinite — two branches cross, a *beak-to-beak*.  Both ``V`` and
  ``-V`` are views of the event.
* The other curves carry ``V`` (with ``V · V = 1``) among their unknowns; ``Ω`` is symmetric under
  ``V → -V`` (with ``μ → -μ``), so both views are traced as arcs of their own.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field

import numpy as np
import sympy

from .errors import InvalidInputError
from .events import EVENT_CURVES, EVENT_KINDS, MINIMUM_DEGREE, EventCurve, event_curve
from .surfaces import XYZ, ImplicitSurface


@dataclass
class VisualEvent:
    """One arc of a visual event.

    Attributes:
        kind: ``lip``, ``beak_to_beak``, ``swallowtail``, ``tangent_crossing``, ``cusp_crossing``
            or ``triple_point``.
        surface_curve: ``(K, 3)`` the contact point ``X_1`` along the arc (``Γ``).
        view_curve: ``(K, 3)`` unit viewing directions (``Δ``).
        contact_curves: every contact point along the arc (one curve for a local event).
        critical_points: ``(m, 3)`` the critical or singular points of the trace at the arc's ends.
    """

    kind: str
    surface_curve: np.ndarray
    view_curve: np.ndarray
    contact_curves: list = field(default_factory=list)
    critical_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def to_dict(self) -> dict:
        return {"kind": self.kind, "view_curve": self.view_curve.tolist(),
                "surface_curve": self.surface_curve.tolist(),
                "contact_curves": [c.tolist() for c in self.contact_curves],
                "critical_points": self.critical_points.tolist()}


class _LocalGeometry:
    """Gradient, Hessian and third derivatives of ``F``, evaluated numerically."""

    def __init__(self, surface: ImplicitSurface):
        F = surface.F
        g = surface.gradient
        H = surface.hessian
        T = [[[sympy.diff(H[i][j], v) for v in XYZ] for j in range(3)] for i in range(3)]
        self._g = sympy.lambdify(XYZ, g, "numpy")
        self._H = sympy.lambdify(XYZ, H, "numpy")
        self._T = sympy.lambdify(XYZ, T, "numpy")
        del F

    @staticmethod
    def _at(f, X, shape):
        out = np.empty((len(X),) + shape)
        for k, p in enumerate(X):
            out[k] = np.asarray(f(*p), dtype=float)
        return out

    def frames(self, X):
        """Unit normals ``(K, 3)``, tangent bases ``(K, 3, 2)`` and Hessians ``(K, 3, 3)``."""
        N = self._at(self._g, X, (3,))
        N /= np.linalg.norm(N, axis=1, keepdims=True)
        H = self._at(self._H, X, (3, 3))
        # the last two left singular vectors of N^T span the tangent plane
        _, _, Vt = np.linalg.svd(N[:, None, :])
        return N, np.transpose(Vt[:, 1:, :], (0, 2, 1)), H

    def asymptotic(self, X) -> np.ndarray:
        """The asymptotic direction at parabolic points (eq. 11), continued without sign flips."""
        N, T, H = self.frames(X)
        Q = np.einsum("kia,kij,kjb->kab", T, H, T)
        w, E = np.linalg.eigh(Q)
        null = E[np.arange(len(X)), :, np.argmin(np.abs(w), axis=1)]
        V = np.einsum("kia,ka->ki", T, null)
        V /= np.linalg.norm(V, axis=1, keepdims=True)
        for k in range(1, len(V)):
            if V[k] @ V[k - 1] < 0:
                V[k] = -V[k]
        return V

    def is_lip(self, X, V) -> np.ndarray:
        """True where the parabolic event is a lip, False where it is a beak-to-beak."""
        grad = self._at(self._g, X, (3,))
        _, T, H = self.frames(X)
        D3 = self._at(self._T, X, (3, 3, 3))
        lam = np.einsum("kij,kj,ki->k", H, V, grad) / np.einsum("ki,ki->k", grad, grad)
        M = np.einsum("kijl,kl->kij", D3, V) - lam[:, None, None] * H
        R = np.einsum("kia,kij,kjb->kab", T, M, T)
        return np.linalg.det(R) > 0


def _runs(labels: np.ndarray) -> list[tuple[int, int]]:
    """Maximal index ranges ``[i, j]`` of equal labels; neighbouring runs share their end vertex."""
    cuts = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    bounds = np.concatenate([[0], cuts, [len(labels)]])
    return [(int(a), int(min(b, len(labels) - 1))) for a, b in zip(bounds[:-1], bounds[1:])]


def _arc_events(curve: EventCurve, graph, geometry: _LocalGeometry) -> list[VisualEvent]:
    special = [n.kind in ("critical", "singular") for n in graph.nodes]
    events = []
    for arc in graph.arcs:
        P = arc.points
        ends = np.array([graph.nodes[i].point[:3] for i in arc.nodes if special[i]]).reshape(-1, 3)
        contacts = curve.contacts(P)
        if curve.name == "parabolic":
            V = geometry.asymptotic(P)
            lip = geometry.is_lip(P, V)
            for a, b in _runs(lip):
                kind = "lip" if lip[a] else "beak_to_beak"
                X = P[a:b + 1]
                for sign in (1, -1):
                    events.append(VisualEvent(kind, X, sign * V[a:b + 1], [X], ends))
        else:
            events.append(VisualEvent(EVENT_KINDS[curve.name][0], contacts[0], curve.directions(P), contacts, ends))
    return events


def visual_events(surface: ImplicitSurface, *, kinds=None, backend: str = "serial", workers=None,
                  scheduler: str | None = None, seed: int = 0, report=None, stats=None) -> list[VisualEvent]:
    """Every visual event of ``surface``: its arcs on the surface and on the view sphere.

    Args:
        surface: an :class:`ImplicitSurface`.
        kinds: the event curves to trace (names from :data:`~aspect_dist.events.EVENT_CURVES`);
            default all of them.  A curve that the degree rules out (see :mod:`.events`) is not
            traced.
        backend, workers, scheduler, seed: as for :func:`aspect_dist.solve`; every solve and march
            of every trace runs there.
        report: called with one line of text before each trace (its estimated cost) and after it.
        stats: a dict to fill: per event curve its ``paths``, ``branches``, ``arcs``, ``seconds``;
            ``rank`` the MPI rank of this process (0 elsewhere; only rank 0 reports).

    Raises:
        InvalidInputError: ``surface`` is not a surface, or ``kinds`` names an unknown curve.
    """
    from .curves import path_estimate, trace_curve
    from workers import session

    if not isinstance(surface, ImplicitSurface):
        raise InvalidInputError(f"surface: expected an ImplicitSurface, got {type(surface).__name__}")
    names = EVENT_CURVES if kinds is None else [str(k) for k in kinds]
    unknown = [k for k in names if k not in EVENT_CURVES]
    if unknown:
        raise InvalidInputError(f"kinds: expected names among {', '.join(EVENT_CURVES)}, got {', '.join(unknown)}")
    say = report or (lambda line: None)
    geometry = _LocalGeometry(surface)
    events: list[VisualEvent] = []
    with session(backend, workers, scheduler) as options:
        for name in names:
            if surface.degree < MINIMUM_DEGREE[name]:
                say(f"{name}: none (needs degree >= {MINIMUM_DEGREE[name]}, the surface has degree {surface.degree})")
                continue
            curve = event_curve(surface, name)
            say(f"{name}: about {path_estimate(curve.equations, curve.variables, curve.groups, curve.faces)} "
                "paths to solve")
            started = time.perf_counter()
            graph = trace_curve(curve.equations, curve.variables, (curve.lo, curve.hi), groups=curve.groups,
                                faces=curve.faces, seed=seed, **options)
            seconds = time.perf_counter() - started
            found = _arc_events(curve, graph, geometry)
            say(f"{name}: {len(graph.arcs)} arcs, {len(found)} events; {graph.stats['paths']} paths solved, "
                f"{graph.stats['branches']} branches marched in {seconds:.1f} s")
            if stats is not None:
                stats[name] = dict(graph.stats, arcs=len(graph.arcs), seconds=seconds)
                stats["rank"] = graph.rank
            events += found
    return events


def events_to_json(surface: ImplicitSurface, events: list[VisualEvent]) -> str:
    """The ``aspect-dist events`` document: ``{"surface": ..., "events": [...]}``."""
    return json.dumps({"surface": surface.to_dict(), "events": [e.to_dict() for e in events]}, allow_nan=False)
