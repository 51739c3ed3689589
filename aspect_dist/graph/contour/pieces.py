"""The traced contour generator cut into pieces at its cusps (eq. 11).

A cusp of the image is a contour point where ``V`` is an asymptotic direction: ``V^T H V = 0`` on
``F = ∇F · V = 0``.  Along each traced arc the sign changes of ``V^T H V`` are found and refined
by Newton's method on the three equations; a node of the trace may itself be a cusp (when ``V``
is orthogonal to the sweep coordinate, a cusp, where the contour's tangent is ``V``, is an
extremum of that coordinate).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...events.tracing import project_onto
from .generator import CUSP_AT_NODE, ContourGeometry


@dataclass
class Piece:
    """A contour polyline between two vertices (cusps or joints of the trace).

    Attributes:
        points: ``(K, 3)`` its points, on the contour generator.
        ends: its two vertex ids.
    """

    points: np.ndarray
    ends: list


def contour_pieces(geometry: ContourGeometry, graph) -> tuple[list[Piece], dict]:
    """The traced arcs of ``graph`` densified and cut at their cusps; returns the pieces and the
    vertex kinds by id (``joint`` for the trace's nodes, ``cusp`` for a node that is a cusp and
    for the cusps found inside the arcs)."""
    kinds = {i: "cusp" if geometry.is_cusp(n.point) else "joint" for i, n in enumerate(graph.nodes)}
    pieces = []
    for arc in graph.arcs:
        P, cusps = _with_cusps(geometry, geometry.densified(arc.points), [kinds[i] == "cusp" for i in arc.nodes])
        ids = [arc.nodes[0]]
        for _ in cusps:
            kinds[len(kinds)] = "cusp"
            ids.append(len(kinds) - 1)
        ids.append(arc.nodes[1])
        cuts = [0] + cusps + [len(P) - 1]
        for a, b, u, v in zip(cuts[:-1], cuts[1:], ids[:-1], ids[1:]):
            if b > a:
                pieces.append(Piece(P[a:b + 1], [u, v]))
    return pieces, kinds


def _with_cusps(geometry: ContourGeometry, P: np.ndarray, cusp_ends=(False, False)):
    """``P`` with its cusp points inserted; returns the polyline and the indices of the cusps.
    ``cusp_ends`` says which ends are cusps already (trace nodes): the sign change of
    ``V^T H V`` at such an end is that cusp, not another."""
    s = geometry.asymptotic(P)
    changes = np.flatnonzero(np.sign(s[1:]) * np.sign(s[:-1]) < 0)
    points, cusps, last = [], [], 0
    for k in changes:
        f = s[k] / (s[k] - s[k + 1])
        guess = (1 - f) * P[k] + f * P[k + 1]
        c = geometry.cusp(guess)
        if c is None or np.linalg.norm(c - guess) > np.linalg.norm(P[k + 1] - P[k]):
            c = project_onto(geometry.contour, guess[None])[0]
        if any(end and np.linalg.norm(c - Q) < CUSP_AT_NODE * geometry.size for end, Q in zip(cusp_ends, P[[0, -1]])):
            continue
        points.append(P[last:k + 1])
        points.append(c[None])
        cusps.append(k + 1 + len(cusps))
        last = k + 1
    points.append(P[last:])
    return np.concatenate(points), cusps


def cusp_branches(pieces: list[Piece], vertices: dict, radius: float) -> list[tuple[np.ndarray, frozenset]]:
    """For each cusp, its point and the pieces of its two branches near it, each followed
    through the trace's joints within ``radius`` of the cusp (not through another cusp): near
    the cusp the two are tangent, apart as the power 3/2 of the distance, and their chords
    neither tell them apart nor cross.  (Followed farther, round a closed contour, the branch
    of one cusp would reach the far branch of the next, which a swallowtail's crossing joins.)"""
    at = {v: P for p in pieces for v, P in zip(p.ends, p.points[[0, -1]])}
    out = []
    for cusp in sorted(v for v in at if vertices[v] == "cusp"):
        found, todo = set(), [cusp]
        while todo:
            v = todo.pop()
            for n, p in enumerate(pieces):
                if v in p.ends and n not in found:
                    found.add(n)
                    other = p.ends[1] if p.ends[0] == v else p.ends[0]
                    if vertices[other] == "joint" and np.linalg.norm(at[other] - at[cusp]) <= radius:
                        todo.append(other)
        out.append((at[cusp], frozenset(found)))
    return out
