"""Step 2 of the algorithm: eliminate the events occluded in the opaque object (Sect. 3.2).

Each view sphere curve ``Δ`` is first cut where it meets another (or itself): between two such
points, the surface that may hide the event's contact points cannot move across them, so one
ray-tracing test per piece decides it.  The test is exact: a contact point ``X`` of an event seen
along ``V`` is hidden when ``F(X + tV)`` has a real root ``t < 0`` (surface between ``X`` and the
camera), other than the event's own contact points (for a tangent crossing, ``X_1`` hides
nothing of ``X_2``'s event: the two contacts are the event).  A piece is kept when every contact
point is visible at its middle vertex; every vertex is tested, and a curve is also cut between
two whose test differs (where the curve that explains it was not traced).

Pieces are extended past their cut points by a small overshoot, so that in the cell
decomposition a kept piece surely reaches the curve it stopped at (its other side is a dangling
tip, which bounds nothing).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..surfaces.rays import RayCaster

OWN_TOL = 1e-3           # roots within this fraction of the diagonal of a contact are that contact
OVERSHOOT = 2e-4         # radians a cut piece is continued past its cut point
COINCIDENT_TOL = 1e-4    # radians within which two view sphere polylines run along one curve


def _arc_crossings(A0, A1, B0, B1):
    """Points where the great-circle arcs ``A0 A1`` and ``B0 B1`` (rows) cross, with the
    fractions along ``A``; NaN where they do not."""
    n1, n2 = np.cross(A0, A1), np.cross(B0, B1)
    p = np.cross(n1, n2)
    norm = np.linalg.norm(p, axis=1, keepdims=True)
    p = p / np.where(norm > 1e-300, norm, 1.0)
    p = np.where(np.einsum("ki,ki->k", p, A0 + A1)[:, None] < 0, -p, p)
    on_a = (np.einsum("ki,ki->k", np.cross(A0, p), n1) >= 0) & (np.einsum("ki,ki->k", np.cross(p, A1), n1) >= 0)
    on_b = (np.einsum("ki,ki->k", np.cross(B0, p), n2) >= 0) & (np.einsum("ki,ki->k", np.cross(p, B1), n2) >= 0)
    # two polylines of one curve (a curve traced twice, or two events along one curve) run
    # within their chords' sagitta of each other: such segments do not cross
    u1 = n1 / np.maximum(np.linalg.norm(n1, axis=1, keepdims=True), 1e-300)
    along = np.maximum(np.abs(np.einsum("ki,ki->k", u1, B0)), np.abs(np.einsum("ki,ki->k", u1, B1))) < COINCIDENT_TOL
    ok = on_a & on_b & (norm[:, 0] > 1e-12) & ~along
    ang = lambda u, v: np.arctan2(np.linalg.norm(np.cross(u, v), axis=1), np.einsum("ki,ki->k", u, v))
    f = ang(A0, p) / np.maximum(ang(A0, A1), 1e-300)
    return p, np.where(ok, f, np.nan)


def cut_points(curves: list[np.ndarray]) -> list[list[float]]:
    """For each polyline, the positions ``segment + fraction`` where it meets another polyline or
    itself (not at shared ends of consecutive segments)."""
    if not curves:
        return []
    owner = np.concatenate([np.full(len(c) - 1, k) for k, c in enumerate(curves)])
    index = np.concatenate([np.arange(len(c) - 1) for c in curves])
    A = np.concatenate([c[:-1] for c in curves])
    B = np.concatenate([c[1:] for c in curves])
    cuts: list[list[float]] = [[] for _ in curves]
    if len(A) < 2:
        return cuts
    reach = float(np.linalg.norm(B - A, axis=1).max())
    pairs = cKDTree((A + B) / 2).query_pairs(reach, output_type="ndarray")
    if not len(pairs):
        return cuts
    i, j = pairs[:, 0], pairs[:, 1]
    keep = ~((owner[i] == owner[j]) & (np.abs(index[i] - index[j]) <= 1))
    i, j = i[keep], j[keep]
    _, fa = _arc_crossings(A[i], B[i], A[j], B[j])
    _, fb = _arc_crossings(A[j], B[j], A[i], B[i])
    for k in np.flatnonzero(np.isfinite(fa) & np.isfinite(fb)):
        cuts[owner[i[k]]].append(index[i[k]] + min(fa[k], 1.0))
        cuts[owner[j[k]]].append(index[j[k]] + min(fb[k], 1.0))
    return cuts


def _slerp(a, b, f):
    p = (1 - f) * a + f * b
    return p / np.linalg.norm(p)


def _pieces(curve: np.ndarray, cuts: list[float]):
    """The pieces of ``curve`` between its cut positions (``segment + fraction``): ``(start, end,
    polyline)`` with the positions where the piece starts and ends, its polyline including the
    cut points and continued past them by :data:`OVERSHOOT`."""
    positions = sorted(set(round(c, 12) for c in cuts if 0 < c < len(curve) - 1))
    bounds = [0.0] + positions + [float(len(curve) - 1)]
    out = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        ka, kb = int(np.floor(a)), int(np.floor(b))
        start = _slerp(curve[ka], curve[min(ka + 1, len(curve) - 1)], a - ka)
        end = _slerp(curve[kb], curve[min(kb + 1, len(curve) - 1)], b - kb) if b < len(curve) - 1 else curve[-1]
        middle = curve[ka + 1:kb + 1] if b > ka + 1 else curve[:0]
        if len(middle) and np.allclose(middle[-1], end):
            middle = middle[:-1]
        P = np.concatenate([start[None], middle, end[None]])
        if a > 0:
            P = np.concatenate([_extended(P[1], P[0])[None], P])
        if b < len(curve) - 1:
            P = np.concatenate([P, _extended(P[-2], P[-1])[None]])
        out.append((a, b, P))
    return out


def _extended(before: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The point :data:`OVERSHOOT` radians beyond ``at`` on the great circle from ``before``."""
    d = at - before
    t = d - (d @ at) * at
    n = np.linalg.norm(t)
    if n < 1e-300:
        return at
    t /= n
    return np.cos(OVERSHOOT) * at + np.sin(OVERSHOOT) * t


def visible_contacts(rays: RayCaster, size: float, contacts: list[np.ndarray], V: np.ndarray) -> np.ndarray:
    """Whether every contact point (rows of each array in ``contacts``) is visible along ``V``
    (rows), except for being hidden by the event's own contact points."""
    ok = np.ones(len(V), dtype=bool)
    for X in contacts:
        t = rays.roots(X, V)
        for Y in contacts:              # a contact, X's own included, is a multiple root there
            own = np.einsum("ki,ki->k", Y - X, V)
            t = np.where(np.abs(t - own[:, None]) > OWN_TOL * size, t, np.nan)
        ok &= ~(t < 0).any(axis=1)
    return ok


def occlusion_pieces(surface, events, curves=None):
    """The visible pieces of the events' view curves: ``[(event index, polyline), ...]``.

    ``curves`` are the view curves to cut (default the events' own).  Every traced vertex of a
    curve (a point of ``Ω``, not an interpolation) is tested; a curve is cut where it meets
    another and also between two vertices where the test changes (where the curve that makes
    it change, a contour passing over the contact point, was not traced), and a piece is kept
    when its contact points are visible at its vertex nearest to its middle.
    """
    curves = [e.view_curve for e in events] if curves is None else curves
    rays = RayCaster(surface)
    lo, hi = surface.box
    size = float(np.linalg.norm(hi - lo))
    out = []
    for n, (event, cuts) in enumerate(zip(events, cut_points(curves))):
        seen = visible_contacts(rays, size, event.contact_curves, event.view_curve)
        cuts = list(cuts) + [k + 0.5 for k in np.flatnonzero(seen[1:] != seen[:-1])]
        for a, b, P in _pieces(event.view_curve, cuts):
            k = int(np.clip(round(0.5 * (a + b)), np.ceil(a), np.floor(b)))
            if seen[k]:
                out.append((n, P))
    return out
