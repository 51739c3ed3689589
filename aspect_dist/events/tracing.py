"""Step 1 of the algorithm: trace every visual event curve and map it to the view sphere (Sect. 3.1).

For each event curve ``Ω`` (:mod:`aspect_dist.events.equations`) the real branches are traced with
:func:`~aspect_dist.curves.trace.trace_curve`; each arc gives a :class:`VisualEvent` with its surface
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

The traced polylines are refined on ``Ω`` until consecutive directions differ by at most half a
degree, so the polylines of ``Δ`` are within about ``1e-5`` of the curve.
"""

from __future__ import annotations

import json
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import sympy

from ..continuation.execution import run_on
from ..continuation.polynomial import PolynomialSystem
from ..errors import InvalidInputError
from ..surfaces.implicit import XYZ, ImplicitSurface
from ..surfaces.parametric import ParametricSurface
from ..surfaces.rational import RationalSurface
from .equations import EVENT_CURVES, EVENT_KINDS, MINIMUM_DEGREE, EventCurve, event_curves
from .generic import find_generic_data, moved_critical_points
from .parametric import LOCAL_CURVES, check_local, parametric_event_curve

MAX_TURN = np.radians(0.5)   # largest angle between consecutive directions of a view sphere polyline
MAX_STEP = 0.005             # largest step of a surface polyline, over the box diagonal
REFINEMENTS = 4              # rounds of refinement at most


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


class _ImplicitGeometry:
    """Gradient, Hessian and third derivatives of ``F``, evaluated numerically, and the reading
    of traced points as contact points and directions."""

    def __init__(self, surface: ImplicitSurface):
        self.surface = surface
        g = surface.gradient
        H = surface.hessian
        T = [[[sympy.diff(H[i][j], v) for v in XYZ] for j in range(3)] for i in range(3)]
        self._g = sympy.lambdify(XYZ, g, "numpy")
        self._H = sympy.lambdify(XYZ, H, "numpy")
        self._T = sympy.lambdify(XYZ, T, "numpy")

    def curves(self, names):
        """``(name, EventCurve or None, why not)`` for each system of each event curve (one per
        way of putting its contact points on the surface's components, :func:`event_curves`)."""
        for name in names:
            curves = event_curves(self.surface, name)
            if not curves and len(self.surface.components) > 1:
                yield name, None, "no component has the degree, nor any way across components"
            elif not curves:
                yield name, None, (f"needs degree >= {MINIMUM_DEGREE[name]}, the surface has degree "
                                   f"{self.surface.degree}")
            for curve in curves:
                yield name, curve, ""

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

    def contacts(self, curve: EventCurve, P):
        return curve.contacts(P)

    def directions(self, curve: EventCurve, P):
        """The asymptotic direction at parabolic points (eq. 11); ``V`` elsewhere."""
        if curve.name != "parabolic":
            return curve.directions(P)
        N, T, H = self.frames(P)
        Q = np.einsum("kia,kij,kjb->kab", T, H, T)
        w, E = np.linalg.eigh(Q)
        null = E[np.arange(len(P)), :, np.argmin(np.abs(w), axis=1)]
        return _continued(np.einsum("kia,ka->ki", T, null))

    def is_lip(self, X, V) -> np.ndarray:
        """True where the parabolic event is a lip, False where it is a beak-to-beak."""
        grad = self._at(self._g, X, (3,))
        _, T, H = self.frames(X)
        D3 = self._at(self._T, X, (3, 3, 3))
        lam = np.einsum("kij,kj,ki->k", H, V, grad) / np.einsum("ki,ki->k", grad, grad)
        M = np.einsum("kijl,kl->kij", D3, V) - lam[:, None, None] * H
        R = np.einsum("kia,kij,kjb->kab", T, M, T)
        return np.linalg.det(R) > 0


class _ParametricGeometry:
    """Traced points ``(u, v[, p, q])`` read as surface points and directions."""

    def __init__(self, surface: ParametricSurface):
        self.surface = surface

    def curves(self, names):
        for name in names:
            yield name, parametric_event_curve(self.surface, name), ""

    def contacts(self, curve, P):
        return [self.surface.point(P[:, :2])]

    def directions(self, curve, P):
        if curve.name == "parabolic":
            return _continued(self.surface.tangent_vectors(P[:, :2], self.surface.asymptotic(P[:, :2])))
        return self.surface.tangent_vectors(P[:, :2], P[:, 2:4])

    def is_lip(self, P, V):
        return self.surface.is_lip(P[:, :2], V)


def _continued(V: np.ndarray) -> np.ndarray:
    """Unit directions with signs chosen so that consecutive ones do not flip."""
    V = V / np.linalg.norm(V, axis=1, keepdims=True)
    for k in range(1, len(V)):
        if V[k] @ V[k - 1] < 0:
            V[k] = -V[k]
    return V


def _runs(labels: np.ndarray) -> list[tuple[int, int]]:
    """Maximal index ranges ``[i, j]`` of equal labels; neighbouring runs share their end vertex."""
    cuts = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    bounds = np.concatenate([[0], cuts, [len(labels)]])
    return [(int(a), int(min(b, len(labels) - 1))) for a, b in zip(bounds[:-1], bounds[1:])]


def _densified(curve: EventCurve, compiled, P: np.ndarray, geometry):
    """The polyline ``P`` on ``Ω`` with points added where its image on the view sphere turns by
    more than :data:`MAX_TURN` or its surface curve steps more than :data:`MAX_STEP` of the box:
    each new point is interpolated, then projected back onto ``Ω`` by Gauss–Newton steps (the
    least-norm correction, well defined at extremal points too).  Returns the polyline, its
    contact points and its directions."""
    lo, hi = geometry.surface.box
    size = float(np.linalg.norm(hi - lo))
    for refinement in range(REFINEMENTS + 1):
        contacts = geometry.contacts(curve, P)
        V = geometry.directions(curve, P)
        if refinement == REFINEMENTS:
            break
        X = contacts[0]
        turn = np.arccos(np.clip(np.abs(np.einsum("ki,ki->k", V[1:], V[:-1])), -1, 1))
        step = np.linalg.norm(np.diff(X, axis=0), axis=1) / size
        pieces = np.maximum(np.ceil(turn / MAX_TURN), np.ceil(step / MAX_STEP)).astype(int)
        if (pieces <= 1).all():
            break
        P = subdivided(compiled, P, pieces)
    return P, contacts, V


def subdivided(compiled, P: np.ndarray, pieces: np.ndarray) -> np.ndarray:
    """The polyline ``P`` on the curve ``compiled = 0`` with segment ``k`` cut into ``pieces[k]``:
    the new points interpolated, then moved onto the curve by :func:`project_onto`."""
    new = [P[:1]]
    for k, m in enumerate(pieces):
        if m > 1:
            f = np.arange(1, m)[:, None] / m
            new.append(project_onto(compiled, (1 - f) * P[k] + f * P[k + 1]))
        new.append(P[k + 1:k + 2])
    return np.concatenate(new)


def project_onto(compiled, Y: np.ndarray) -> np.ndarray:
    """Rows of ``Y`` moved onto the curve ``compiled = 0`` by Gauss–Newton steps ``-J⁺ F``
    (least-norm corrections, well defined at extremal points too)."""
    for _ in range(8):
        F, J = compiled.evaluate(Y.astype(np.complex128))
        step = np.einsum("kij,kj->ki", np.linalg.pinv(J.real), F.real)
        Y = Y - step
        if np.abs(step).max() < 1e-14 * (1 + np.abs(Y).max()):
            break
    return Y


def kept_pieces(compiled, P: np.ndarray, positive: list) -> list[np.ndarray]:
    """The pieces of a polyline of a multilocal curve on which every difference of
    :attr:`~aspect_dist.events.equations.EventCurve.positive` is positive, ending where one
    vanishes (where two contact points on one polynomial meet, through which the curve passes
    into its image with the two taken in the other order, see
    :mod:`aspect_dist.events.equations`)."""
    gap = np.min([P[:, i] - (P[:, j] if j >= 0 else 0) for i, j in positive], axis=0)
    pieces, current = [], []
    for k in range(len(P)):
        if k and (gap[k - 1] > 0) != (gap[k] > 0):
            f = gap[k - 1] / (gap[k - 1] - gap[k])
            crossing = project_onto(compiled, ((1 - f) * P[k - 1] + f * P[k])[None])[0]
            current.append(crossing)
            if gap[k - 1] > 0:
                pieces.append(np.array(current))
            current = [crossing]
        if gap[k] > 0:
            current.append(P[k])
    if len(current) > 1 and gap[-1] > 0:
        pieces.append(np.array(current))
    return [Q for Q in pieces if len(Q) >= 2]


def _arc_events(curve: EventCurve, graph, geometry) -> list[VisualEvent]:
    special = [n.kind in ("critical", "singular") for n in graph.nodes]
    compiled = PolynomialSystem(curve.equations, variables=curve.variables).compile()
    pieces = [(arc.points, arc.nodes) for arc in graph.arcs]
    if curve.positive:
        pieces = [(Q, nodes) for P, nodes in pieces for Q in kept_pieces(compiled, P, curve.positive)]
    events = []
    for points, nodes in pieces:
        P, contacts, V = _densified(curve, compiled, points, geometry)
        ends = [graph.nodes[i].point[None] for i in nodes if special[i]]
        ends = geometry.contacts(curve, np.concatenate(ends))[0] if ends else np.zeros((0, 3))
        if curve.name == "parabolic":
            lip = geometry.is_lip(P, V)
            for a, b in _runs(lip):
                kind = "lip" if lip[a] else "beak_to_beak"
                X = contacts[0][a:b + 1]
                for sign in (1, -1):
                    events.append(VisualEvent(kind, X, sign * V[a:b + 1], [X], ends))
        else:
            events.append(VisualEvent(EVENT_KINDS[curve.name][0], contacts[0], V, contacts, ends))
    return events


def _generic_data(surface, names):
    """The generic data of an implicit surface's degree, holding the curves ``names``.

    Raises:
        InvalidInputError: there is no such data.
    """
    if len(surface.components) > 1:
        raise InvalidInputError(f"critical: 'generic' moves the critical points of one polynomial's event systems; "
                                f"this surface has {len(surface.components)} components, whose systems have their "
                                f"own degrees (take 'sampled' or 'exact')")
    data = find_generic_data(surface.degree)
    needed = [n for n in names if surface.degree >= MINIMUM_DEGREE[n]]
    missing = needed if data is None else [n for n in needed if n not in data.curves]
    if missing:
        raise InvalidInputError(f"critical: no generic data of degree {surface.degree} for {', '.join(missing)}; "
                                f"compute it with aspect-dist precompute --degree {surface.degree}")
    return data


def visual_events(surface: ImplicitSurface, *, kinds=None, critical: str = "sampled", executor=None,
                  backend: str = "serial", workers=None, scheduler: str | None = None, seed: int = 0, report=None,
                  stats=None) -> list[VisualEvent]:
    """Every visual event of ``surface``: its arcs on the surface and on the view sphere.

    Args:
        surface: an :class:`ImplicitSurface`, a :class:`ParametricSurface` (local events only) or a
            :class:`~aspect_dist.surfaces.rational.RationalSurface` (see :func:`_rational_events`).
        kinds: the event curves to trace (names from :data:`~aspect_dist.events.equations.EVENT_CURVES`);
            default all of them (for a parametric surface the local ones).  A curve that the
            degree rules out (see :mod:`aspect_dist.events.equations`) is not traced.
        critical: how each trace finds its critical points (see
            :func:`~aspect_dist.curves.trace.trace_curve`): ``"sampled"`` — from slices, without the
            critical systems' start paths (for a quartic's tangent crossings 55,024 of them,
            almost all ending at infinity); ``"exact"`` (or ``"solve"``) — every root of the
            critical system; ``"monodromy"`` — the same roots by monodromy from a witness set;
            ``"generic"`` — every root, moved from the generic data of the surface's degree
            (:mod:`aspect_dist.events.generic`) by as many paths as it has, twice.
        executor, backend, workers, scheduler, seed: as for :func:`aspect_dist.continuation.solve`; every
            solve and march of every trace runs there.
        report: called with one line of text before each trace (its estimated cost) and after it.
        stats: a dict to fill: per event curve its ``paths``, ``branches``, ``arcs``, ``seconds``,
            ``critical_points``, ``certified_points``, ``uncertified_points`` (and the points),
            ``proved_complete`` (see :func:`completeness`).

    Raises:
        InvalidInputError: ``surface`` is not a surface, or ``kinds`` names an unknown curve.
    """
    from ..curves.trace import CRITICAL_MODES, path_estimate, trace_curve

    if critical == "generic" and not isinstance(surface, ImplicitSurface):
        raise InvalidInputError(f"critical: 'generic' moves an implicit surface's critical points; "
                                f"{getattr(surface, 'name', 'this surface')} is {type(surface).__name__}")
    if isinstance(surface, RationalSurface):
        return _rational_events(surface, kinds, critical, executor, backend, workers, scheduler, seed, report, stats)
    if isinstance(surface, ImplicitSurface):
        geometry = _ImplicitGeometry(surface)
        names = EVENT_CURVES if kinds is None else [str(k) for k in kinds]
    elif isinstance(surface, ParametricSurface):
        geometry = _ParametricGeometry(surface)
        names = LOCAL_CURVES if kinds is None else [str(k) for k in kinds]
    else:
        raise InvalidInputError(f"surface: expected an ImplicitSurface or a ParametricSurface, got "
                                f"{type(surface).__name__}")
    if critical not in CRITICAL_MODES:
        raise InvalidInputError(f"critical: expected one of {', '.join(CRITICAL_MODES)}, got {critical!r}")
    unknown = [k for k in names if k not in EVENT_CURVES]
    if unknown:
        raise InvalidInputError(f"kinds: expected names among {', '.join(EVENT_CURVES)}, got {', '.join(unknown)}")
    if isinstance(surface, ParametricSurface):
        check_local(names)              # before any work
    say = report or (lambda line: None)
    data = _generic_data(surface, names) if critical == "generic" else None

    def trace(ex, name):
        return [e for _, curve, why_not in geometry.curves([name]) for e in trace_one(ex, name, curve, why_not)]

    def trace_one(ex, name, curve, why_not):
        if curve is None:
            say(f"{name}: none ({why_not})")
            return []
        key = f"{name} on {curve.label}" if curve.label else name
        estimate = path_estimate(curve.equations, curve.variables, curve.groups, curve.faces, critical=critical)
        started = time.perf_counter()
        known = None
        if data is not None:
            points, moved = moved_critical_points(surface.F, name, data, ex, seed)
            known = {"points": points, "complete": moved["complete"], "paths": moved["paths"]}
            say(f"{key}: {len(points)} critical points moved from the generic data by {moved['paths']} paths "
                f"({moved.get('at_infinity', 0)} at infinity, {moved.get('singular', 0)} singular, "
                f"{moved.get('failed', 0)} failed); about {estimate} paths to solve")
        else:
            say(f"{key}: about {estimate} paths to solve")
        graph = trace_curve(curve.equations, curve.variables, (curve.lo, curve.hi), groups=curve.groups,
                            faces=curve.faces, critical=critical, seed=seed, executor=ex, known_critical=known)
        seconds = time.perf_counter() - started
        found = _arc_events(curve, graph, geometry)
        st = graph.stats
        say(f"{key}: {len(graph.arcs)} arcs, {len(found)} events; {st['paths']} paths solved, "
            f"{st['branches']} branches marched in {seconds:.1f} s; {st['critical_points']} critical points "
            f"({st['critical']}), {st['certified_points']} points certified, {st['uncertified_points']} not"
            + "".join(f"\n{key}: uncertified point {np.array2string(p, precision=6)}" for p in graph.uncertified_points))
        if stats is not None:
            stats[key] = dict(st, arcs=len(graph.arcs), seconds=seconds,
                              uncertified=graph.uncertified_points.tolist())
            if data is not None:
                stats[key]["generic"] = moved
        return found

    def work(ex):
        if ex.n_workers == 1 or len(names) == 1:
            return [e for name in names for e in trace(ex, name)]
        # the traces are independent: while one prepares its systems in this process, the
        # workers track the paths of the others (the events come out in the order of names)
        with ThreadPoolExecutor(len(names)) as pool:
            return [e for found in pool.map(lambda name: trace(ex, name), names) for e in found]

    return run_on(work, executor, backend, workers, scheduler)


def _rational_events(surface: RationalSurface, kinds, critical, executor, backend, workers, scheduler, seed, report,
                     stats) -> list[VisualEvent]:
    """The events of a closed rational surface: its local event curves traced in parameter
    space in each of its four charts (cut at the charts' edges), its multilocal ones on its
    implicit equation (see :mod:`aspect_dist.surfaces.rational` for why)."""
    names = EVENT_CURVES if kinds is None else [str(k) for k in kinds]
    unknown = [k for k in names if k not in EVENT_CURVES]
    if unknown:
        raise InvalidInputError(f"kinds: expected names among {', '.join(EVENT_CURVES)}, got {', '.join(unknown)}")
    local = [n for n in names if n in LOCAL_CURVES]
    multilocal = [n for n in names if n not in LOCAL_CURVES]
    say = report or (lambda line: None)

    def traced(ex, part, names, label):
        def prefixed(line):
            say(f"{line} (chart {label})" if label else line)

        found = {}
        events = visual_events(part, kinds=names, critical=critical, executor=ex, seed=seed, report=prefixed,
                               stats=found)
        if stats is not None:
            stats.update({f"{name} in chart {label}" if label else name: st for name, st in found.items()})
        return events

    def work(ex):
        parts = [(patch, local, label) for label, patch in surface.charts if local]
        if multilocal:
            parts.append((surface.solid, multilocal, ""))
        if ex.n_workers == 1 or len(parts) == 1:
            return [e for part in parts for e in traced(ex, *part)]
        with ThreadPoolExecutor(len(parts)) as pool:
            return [e for found in pool.map(lambda part: traced(ex, *part), parts) for e in found]

    return run_on(work, executor, backend, workers, scheduler)


def completeness(stats: dict, critical: str) -> dict:
    """The ``completeness`` block of ``events.json`` and ``aspect_graph.json`` from the
    :func:`visual_events` ``stats``: how the critical points were found; whether every trace
    is proved complete — its sections moved from witness sets that passed the trace test
    (:mod:`aspect_dist.curves.witness`), and its critical system solved with no path lost or
    its critical points proved complete by monodromy (:mod:`aspect_dist.curves.monodromy`); how many points
    were certified (:mod:`aspect_dist.continuation.certify`) and how many not; and the same per event curve, with its
    witness sets (degree, paths, trace test) and the points left uncertified."""
    curves = {name: {k: st[k] for k in ("critical", "critical_points", "complex_critical_points",
                                         "sections_proved_complete", "proved_complete", "certified_points",
                                         "uncertified_points", "uncertified", "paths", "paths_by_step", "seconds",
                                         "witness_sets", "monodromy", "generic") if k in st}
              for name, st in stats.items()}
    return {"critical_points": "sampled" if critical == "sampled" else "exact",
            "traces_proved_complete": critical != "sampled" and all(c["proved_complete"] for c in curves.values()),
            "certified_points": sum(c["certified_points"] for c in curves.values()),
            "uncertified_points": sum(c["uncertified_points"] for c in curves.values()),
            "curves": curves}


def events_to_json(surface, events: list[VisualEvent], completeness: dict | None = None) -> str:
    """The ``aspect-dist events`` document: ``{"surface": ..., "events": [...], "completeness": ...}``."""
    d = {"surface": surface.to_dict(), "events": [e.to_dict() for e in events]}
    if completeness is not None:
        d["completeness"] = completeness
    return json.dumps(d, allow_nan=False)


def load_events(path) -> list[VisualEvent]:
    """The events of an ``events.json`` or ``aspect_graph.json`` written earlier.

    Raises:
        InvalidInputError: the file cannot be read or does not hold events with their contact curves.
    """
    from ..continuation.plain import read_json

    d = read_json(path, "events")
    try:
        return [VisualEvent(e["kind"], np.array(e["surface_curve"], dtype=float).reshape(-1, 3),
                            np.array(e["view_curve"], dtype=float).reshape(-1, 3),
                            [np.array(c, dtype=float).reshape(-1, 3) for c in e["contact_curves"]],
                            np.array(e.get("critical_points", []), dtype=float).reshape(-1, 3))
                for e in d["events"]]
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidInputError(f"events: {str(path)!r} does not hold events with their contact curves "
                                f"(missing or malformed {exc})") from None
