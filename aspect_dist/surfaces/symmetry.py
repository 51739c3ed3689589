"""Declared symmetries of a surface, proved exactly, and the orthogonal maps they give.

A symmetry is declared as plain data, ``{"mirror": [a, b, c]}`` (the reflection in the plane
through the origin with that normal) or ``{"axis": [a, b, c]}`` (every rotation about that line:
a surface of revolution).  Each is proved on the polynomial when the surface is built, in exact
rational arithmetic: ``F(g X) = F(X)`` for a mirror ``g = I - 2 n nᵀ / (n · n)``, and
``(a × X) · ∇F = 0`` for an axis (the derivative of ``F`` along every rotation about ``a``
vanishes, so ``F`` is constant along the circles about it).  A surface of revolution is also
symmetric in every plane through its axis (``F`` depends on the distance to the axis and the
coordinate along it only).

The aspect graph of a solid with symmetry ``g`` maps to itself: the region of ``g V`` has the
aspect of ``V``'s, mirrored when ``g`` is a reflection (:mod:`aspect_dist.graph.checks`).
"""

from __future__ import annotations

import numpy as np
import sympy

from ..errors import InvalidInputError

ROTATIONS = 5          # rotations about an axis of revolution used as its maps (angles 2πk/(ROTATIONS + 1))


def parse_symmetries(declared, F, variables) -> list[dict]:
    """The declared symmetries of ``F = 0``, checked and normalised to
    ``[{"mirror" | "axis": [a, b, c]}, ...]`` (integers or decimals, kept as written).

    Raises:
        InvalidInputError: a declaration is malformed, or ``F`` does not have that symmetry.
    """
    if declared is None:
        return []
    if not isinstance(declared, (list, tuple)):
        raise InvalidInputError(f"symmetries: expected a list of {{\"mirror\": [a, b, c]}} or "
                                f"{{\"axis\": [a, b, c]}}, got {declared!r}")
    out = []
    for k, d in enumerate(declared):
        if not (isinstance(d, dict) and len(d) == 1 and next(iter(d)) in ("mirror", "axis")):
            raise InvalidInputError(f"symmetries[{k}]: expected {{\"mirror\": [a, b, c]}} or "
                                    f"{{\"axis\": [a, b, c]}}, got {d!r}")
        (kind, vector), = d.items()
        try:
            n = [sympy.nsimplify(sympy.sympify(str(c)), rational=True) for c in vector]
        except (TypeError, sympy.SympifyError):
            n = []
        if len(n) != 3 or not all(c.is_Rational for c in n) or all(c == 0 for c in n):
            raise InvalidInputError(f"symmetries[{k}]: {kind} needs three rational numbers, not all 0, got {vector!r}")
        X = sympy.Matrix(variables)
        nv = sympy.Matrix(n)
        if kind == "mirror":
            image = X - 2 * (nv.dot(X) / nv.dot(nv)) * nv
            defect = sympy.expand(F.subs(dict(zip(variables, image)), simultaneous=True) - F)
        else:
            gradient = sympy.Matrix([sympy.diff(F, v) for v in variables])
            defect = sympy.expand(nv.cross(X).dot(gradient))
        if defect != 0:
            what = "the normal of a mirror plane" if kind == "mirror" else "an axis of revolution"
            raise InvalidInputError(f"symmetries[{k}]: {vector!r} is not {what} of the surface "
                                    f"(F changes by {sympy.sstr(defect)[:80]})")
        out.append({kind: [float(c) if not c.is_Integer else int(c) for c in n]})
    return out


def symmetry_maps(symmetries: list[dict]) -> list[tuple[str, np.ndarray]]:
    """``(name, g)`` the orthogonal ``3 × 3`` maps of the declared symmetries: each mirror's
    reflection; for each axis, :data:`ROTATIONS` rotations about it and the reflection in one
    plane through it."""
    out = []
    for d in symmetries:
        (kind, vector), = d.items()
        n = np.asarray(vector, dtype=float)
        n /= np.linalg.norm(n)
        if kind == "mirror":
            out.append((f"mirror {vector}", np.eye(3) - 2 * np.outer(n, n)))
            continue
        K = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
        for k in range(1, ROTATIONS + 1):
            angle = 2 * np.pi * k / (ROTATIONS + 1)
            out.append((f"rotation {angle:.3f} about {vector}",
                        np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K))
        m = np.cross(n, np.eye(3)[int(np.argmin(np.abs(n)))])
        m /= np.linalg.norm(m)
        out.append((f"mirror through the axis {vector}", np.eye(3) - 2 * np.outer(m, m)))
    return out


def surface_symmetries(d: dict) -> list[dict]:
    """The symmetries recorded in a surface's ``to_dict`` (a rational surface's are its
    implicit equation's)."""
    return d.get("symmetries") or d.get("implicit", {}).get("symmetries") or []


def axis_views(symmetries: list[dict]) -> np.ndarray:
    """``(k, 3)`` the unit views along the axes of revolution, both ways.  Such a view is special
    with no event curve through it: the contour's circles project to concentric circles, and
    two of equal radius (a peanut's lobes) coincide."""
    axes = [np.asarray(next(iter(d.values())), dtype=float) for d in symmetries if "axis" in d]
    return np.array([s * a / np.linalg.norm(a) for a in axes for s in (1, -1)]).reshape(-1, 3)
