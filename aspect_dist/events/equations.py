"""The curves of visual events of an implicit surface, as polynomial systems (Sect. 2, App. B).

Every event is a real curve ``Ω`` of ``n`` equations in ``n + 1`` unknowns, traced by
:func:`~aspect_dist.curves.trace.trace_curve`; its points give the surface points ``Γ`` and the viewing
direction ``V`` of the event (the view sphere curve ``Δ``).

The line through ``X`` along ``V`` meets the surface where ``f(s) = F(X + sV) = Σ_k c_k s^k``
vanishes, with ``c_k = D^k F(X)[V, ..., V] / k!``.  Every event is a contact condition on ``f``:

* *parabolic* (eq. 12 with ``F = 0``): ``Γ`` in ``R^3``; ``V`` is the single asymptotic direction
  (eq. 11: ``c_1 = c_2 = 0``), computed at each point → lip and beak-to-beak;
* *flecnodal* (eq. 13): ``c_0 = c_1 = c_2 = c_3 = 0`` — four-point contact — with ``V · V = 1``,
  in ``(X, V) ∈ R^6`` → swallowtail;
* *tangent crossing* (eq. 15): ``X_2 = X_1 + μV``; ``c_0 = c_1 = 0`` and ``μ`` a double root of
  ``g(s) = f(s) / s^2`` (``F(X_2) = 0`` and ``V · N_2 = 0``), and ``N_1 ∥ N_2``, i.e.
  ``det(N_1, N_2, V) = 0`` — written ``det(N_1, ∇F[X_1, X_2], V) = 0`` with the divided
  difference ``∇F[X_1, X_2] = (N_2 - N_1) / μ``;
* *cusp crossing* (eq. 16): ``c_0 = c_1 = c_2 = 0`` (``V`` asymptotic at ``X_1``) and ``μ`` a
  double root of ``f(s) / s^3``;
* *triple point* (eq. 14): ``c_0 = c_1 = 0`` and ``g`` with double roots at ``μ`` and ``ν``,
  written with the divided differences ``g[μ], g[μ,μ], g[μ,μ,ν], g[μ,μ,ν,ν]``.

Dividing ``f`` by the powers of ``s`` and the conditions at ``μ, ν`` by ``ν - μ`` (divided
differences) removes the excess components ``X_1 = X_2`` and ``X_2 = X_3`` from the equations
themselves.  For tangent crossings what is left on ``μ = 0`` is a finite set — ``c_2 = c_3 = 0``
and ``det(N, H V, V) = 0``, flecnodal points where a branch ends as its two contact points merge
— through which the curve passes into its mirror image under ``(X_1, μ) → (X_1 + μV, -μ)``; the
branches are kept on ``μ > 0`` (:func:`~aspect_dist.events.tracing.visual_events`).  For cusp
crossings and triple points what remains on ``μ = 0`` (``ν = 0``) is removed by the saturation
``μ w = 1`` (``ν u = 1``); a genuine event curve that approaches ``μ = 0`` leaves the box through
``|w| = W``, so the contact points of every traced point stay at least ``1 / W`` apart.

Counting intersections with the line gives the degrees where an event is possible at all:
contact of order 4 (flecnodal), 2 + 2 (tangent crossing), 3 + 2 (cusp crossing) and 2 + 2 + 2
(triple point) exceeds the degree ``d`` of ``F`` unless the line lies in the surface, which a
bounded surface cannot contain; so they need ``d >= 4, 4, 5`` and ``6`` (:data:`MINIMUM_DEGREE`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import comb

import numpy as np
import sympy
from sympy.polys.rings import ring

from ..errors import InvalidInputError
from ..surfaces.implicit import XYZ, ImplicitSurface
from ..surfaces.rays import V_SYMBOLS

EVENT_CURVES = ("parabolic", "flecnodal", "tangent_crossing", "cusp_crossing", "triple_point")
# the visual events of Kergosien's catalogue, by the curve that carries them
EVENT_KINDS = {"parabolic": ("lip", "beak_to_beak"), "flecnodal": ("swallowtail",),
               "tangent_crossing": ("tangent_crossing",), "cusp_crossing": ("cusp_crossing",),
               "triple_point": ("triple_point",)}
# the smallest degree of a surface (containing no line) with the event
MINIMUM_DEGREE = {"parabolic": 2, "flecnodal": 4, "tangent_crossing": 4, "cusp_crossing": 5, "triple_point": 6}
MU, NU, W, U = sympy.symbols("mu nu w u")   # distances from X_1 to X_2, X_3 along V; their saturations
_S = sympy.Symbol("_s")                     # the parameter of the line X + sV
MIN_SEPARATION = 1e-3      # the closest contact points of a traced multilocal event, over the box size
V_BOX = 1.0 + 1e-2         # the box of a unit direction's coordinates


@dataclass
class EventCurve:
    """The system ``Ω`` of one event curve, and how to read its points.

    Attributes:
        name: one of :data:`EVENT_CURVES`.
        equations, variables: ``n`` polynomials in ``n + 1`` sympy symbols.
        groups: the variable groups (names) of the multihomogeneous start systems.
        lo, hi: the box to trace in.
        faces: the variables whose box faces the curve may cross (elsewhere it stays inside).
        n_points: contact points per traced point (1 for a local event).
    """

    name: str
    equations: list
    variables: list
    groups: list
    lo: np.ndarray
    hi: np.ndarray
    faces: list = field(default_factory=list)
    n_points: int = 1

    def contacts(self, P: np.ndarray) -> list[np.ndarray]:
        """The contact points ``X_1 = X, X_2 = X + μV, ...`` of traced points ``P (K, n + 1)``."""
        X1 = P[:, :3]
        if self.n_points == 1:
            return [X1]
        V = P[:, 3:6]
        return [X1] + [X1 + P[:, 6 + i, None] * V for i in range(self.n_points - 1)]

    def directions(self, P: np.ndarray) -> np.ndarray:
        """Unit viewing directions at traced points (not for the parabolic curve, whose ``V`` is
        computed from ``X``)."""
        V = P[:, 3:6]
        return V / np.linalg.norm(V, axis=1, keepdims=True)


def polynomial_ring(F, X=XYZ):
    """``(R, F)``: a sparse polynomial ring over the field of ``F``'s coefficients, generated by
    ``X``, the direction ``V``, the distances and saturations of the multilocal events, the
    line's parameter ``_s`` and ``F``'s other symbols (a parameter ``t`` of a surface moved
    along a homotopy), and ``F`` in it.  The systems are built there: expanding the products
    of a quartic's derivatives as sympy expressions costs a hundred times as much."""
    base = list(X) + [v for v in (*V_SYMBOLS, MU, NU, W, U, _S) if v not in X]
    extra = sorted(sympy.sympify(F).free_symbols - set(base), key=str)
    gens = base + extra
    domain = sympy.Poly(F, *gens).domain.get_field()
    R = ring(gens, domain)[0]
    return R, R(sympy.sympify(F))


def _line_coefficients(R, F, X=XYZ) -> list:
    """``c_0, ..., c_d`` of ``F(X + sV) = Σ c_k s^k`` in the ring ``R`` (:func:`polynomial_ring`)."""
    s, k = R(_S), R.gens.index(R(_S))
    f = F.compose([(R(x), R(x) + s * R(v)) for x, v in zip(X, V_SYMBOLS)])
    out = [R.zero] * (max((m[k] for m in f.monoms()), default=0) + 1)
    for monom, coeff in f.terms():
        out[monom[k]] += R({monom[:k] + (0,) + monom[k + 1:]: coeff})
    return out


def parabolic_equation(F, X=XYZ) -> sympy.Expr:
    """Eq. (12): the parabolic curves are ``F = 0`` and this polynomial ``= 0``."""
    R, F = polynomial_ring(F, X)
    x, y, z = (R(v) for v in X)
    Fx, Fy, Fz = F.diff(x), F.diff(y), F.diff(z)
    Fxx, Fyy, Fzz = Fx.diff(x), Fy.diff(y), Fz.diff(z)
    Fxy, Fxz, Fyz = Fx.diff(y), Fx.diff(z), Fy.diff(z)
    return (Fx ** 2 * (Fyy * Fzz - Fyz ** 2) + Fy ** 2 * (Fxx * Fzz - Fxz ** 2)
            + Fz ** 2 * (Fxx * Fyy - Fxy ** 2) + 2 * Fx * Fy * (Fxz * Fyz - Fzz * Fxy)
            + 2 * Fy * Fz * (Fxy * Fxz - Fxx * Fyz) + 2 * Fx * Fz * (Fxy * Fyz - Fyy * Fxz)).as_expr()


def divided_difference(coefficients, points) -> sympy.Expr:
    """``g[p_0, ..., p_k]`` of ``g(s) = Σ_j a_j s^j`` at the multiset ``points`` (symbols, or
    elements of a polynomial ring with the coefficients): the divided difference of ``s^j`` is
    the complete homogeneous polynomial ``h_{j-k}(points)``, a polynomial even where points
    coincide."""
    distinct = sorted(set(points), key=str)
    mult = [points.count(p) for p in distinct]
    k = len(points) - 1

    def h(m):
        # Σ over exponents e_i summing to m of Π C(e_i + mult_i - 1, mult_i - 1) p_i^e_i
        total = 0
        for split in _compositions(m, len(distinct)):
            term = 1
            for p, e, r in zip(distinct, split, mult):
                term *= comb(e + r - 1, r - 1) * p ** e
            total += term
        return total

    total = sum(a * h(j - k) for j, a in enumerate(coefficients) if j >= k)
    return sympy.expand(total) if isinstance(total, sympy.Basic) else total


def _compositions(m: int, parts: int):
    if parts == 1:
        yield (m,)
        return
    for first in range(m + 1):
        for rest in _compositions(m - first, parts - 1):
            yield (first,) + rest


def event_curve(surface: ImplicitSurface, name: str) -> EventCurve:
    """The system of the event curve ``name`` of ``surface`` (see the module's description).

    Raises:
        InvalidInputError: ``name`` is not one of :data:`EVENT_CURVES`.
    """
    if name not in EVENT_BUILDERS:
        raise InvalidInputError(f"kinds: expected event curves among {', '.join(EVENT_CURVES)}, got {name!r}")
    return EVENT_BUILDERS[name](surface)


def _parabolic(surface: ImplicitSurface) -> EventCurve:
    """Eq. (12): ``F = 0`` and the parabolic equation, in ``X``."""
    F, (lo, hi) = surface.F, surface.box
    X = list(XYZ)
    return EventCurve("parabolic", [F, parabolic_equation(F)], X, [_names(X)], lo.copy(), hi.copy(),
                      _names(X) if not surface.bounded else [])


def _flecnodal(surface: ImplicitSurface) -> EventCurve:
    """Eq. (13): four-point contact ``c_0 = c_1 = c_2 = c_3 = 0``, in ``(X, V)``."""
    R, F = polynomial_ring(surface.F)
    c = _line_coefficients(R, F)
    return _curve_in_x_v(surface, "flecnodal", _expressions(c[:4]) + [_unit()], [], [])


def _tangent_crossing(surface: ImplicitSurface) -> EventCurve:
    """Eq. (15): ``c_0 = c_1 = 0``, ``μ`` a double root of ``f / s^2`` and
    ``det(N_1, ∇F[X_1, X_2], V) = 0``, in ``(X, V, μ)``."""
    R, F = polynomial_ring(surface.F)
    mu = R(MU)
    c = _line_coefficients(R, F)
    g = c[2:]
    N1 = [F.diff(R(v)) for v in XYZ]
    DN = [divided_difference(_line_coefficients(R, n), [0, mu]) for n in N1]
    a, b, e = N1, DN, [R(v) for v in V_SYMBOLS]
    det = (a[0] * (b[1] * e[2] - b[2] * e[1]) - a[1] * (b[0] * e[2] - b[2] * e[0])
           + a[2] * (b[0] * e[1] - b[1] * e[0]))
    equations = _expressions([c[0], c[1], divided_difference(g, [mu]), divided_difference(g, [mu, mu]), det])
    return _curve_in_x_v(surface, "tangent_crossing", equations + [_unit()], [MU], [])


def _cusp_crossing(surface: ImplicitSurface) -> EventCurve:
    """Eq. (16): ``c_0 = c_1 = c_2 = 0`` and ``μ`` a double root of ``f / s^3``, saturated by
    ``μ w = 1``, in ``(X, V, μ, w)``."""
    R, F = polynomial_ring(surface.F)
    mu = R(MU)
    c = _line_coefficients(R, F)
    h = c[3:]
    equations = _expressions([c[0], c[1], c[2], divided_difference(h, [mu]), divided_difference(h, [mu, mu])])
    return _curve_in_x_v(surface, "cusp_crossing", equations + [_unit(), MU * W - 1], [MU], [W])


def _triple_point(surface: ImplicitSurface) -> EventCurve:
    """Eq. (14): ``c_0 = c_1 = 0`` and ``f / s^2`` with double roots at ``μ`` and ``ν``, saturated
    by ``μ w = 1`` and ``ν u = 1``, in ``(X, V, μ, ν, w, u)``."""
    R, F = polynomial_ring(surface.F)
    mu, nu = R(MU), R(NU)
    c = _line_coefficients(R, F)
    g = c[2:]
    equations = _expressions([c[0], c[1], divided_difference(g, [mu]), divided_difference(g, [mu, mu]),
                              divided_difference(g, [mu, mu, nu]), divided_difference(g, [mu, mu, nu, nu])])
    return _curve_in_x_v(surface, "triple_point", equations + [_unit(), MU * W - 1, NU * U - 1], [MU, NU], [W, U])


def _expressions(polynomials) -> list:
    """Ring elements (or the integer 0 of an empty divided difference) as sympy expressions."""
    return [p.as_expr() if hasattr(p, "as_expr") else sympy.Integer(p) for p in polynomials]


# the builder of each event curve's system, from the surface
EVENT_BUILDERS = {"parabolic": _parabolic, "flecnodal": _flecnodal, "tangent_crossing": _tangent_crossing,
                  "cusp_crossing": _cusp_crossing, "triple_point": _triple_point}


def _curve_in_x_v(surface: ImplicitSurface, name: str, equations: list, distances: list,
                  saturations: list) -> EventCurve:
    """The :class:`EventCurve` of ``equations`` in ``(X, V, distances, saturations)``: one group
    per unknown besides ``X`` and ``V``; the box of the surface, ``|V_i| <= V_BOX``, distances
    within 1.01 box diagonals (crossed where the surface is boxed) and saturation unknowns within
    ``1 / (MIN_SEPARATION · diagonal)`` (crossed where the event curve nears ``μ = 0``)."""
    lo, hi = surface.box
    X, V = list(XYZ), list(V_SYMBOLS)
    size = float(np.linalg.norm(hi - lo))
    R, Wmax = 1.01 * size, 1.0 / (MIN_SEPARATION * size)
    bound = [R] * len(distances) + [Wmax] * len(saturations)
    faces = (_names(X) + _names(distances) if not surface.bounded else []) + _names(saturations)
    return EventCurve(name, equations, X + V + distances + saturations,
                      [_names(X), _names(V)] + [[str(v)] for v in distances + saturations],
                      np.concatenate([lo, np.full(3, -V_BOX), -np.array(bound)]),
                      np.concatenate([hi, np.full(3, V_BOX), bound]), faces, n_points=1 + len(distances))


def _unit() -> sympy.Expr:
    """``V · V - 1``."""
    return sum(v ** 2 for v in V_SYMBOLS) - 1


def _names(symbols) -> list[str]:
    return [str(v) for v in symbols]
