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
        positive: pairs ``(i, j)`` of the traced point's coordinates, ``P_i - P_j > 0`` (``j`` -1:
            ``P_i > 0``) on the arcs kept: the curve holds each event line more than once where
            contact points on one polynomial can be taken in either order
            (:func:`~aspect_dist.events.tracing.kept_pieces`).
        label: which components of the surface carry the contact points, for reports (empty
            for a surface of one component).
    """

    name: str
    equations: list
    variables: list
    groups: list
    lo: np.ndarray
    hi: np.ndarray
    faces: list = field(default_factory=list)
    n_points: int = 1
    positive: list = field(default_factory=list)
    label: str = ""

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


def event_curves(surface: ImplicitSurface, name: str) -> list[EventCurve]:
    """The systems of the event curve ``name`` of ``surface``, none where the degrees rule it out.

    A surface whose polynomial factors, ``F = F_1 ⋯ F_m`` (its
    :attr:`~aspect_dist.surfaces.implicit.ImplicitSurface.components`), is the union of the
    ``F_i = 0``, which are disjoint in ``R^3`` since ``F`` is smooth (``∇F = 0`` where two meet);
    at a real point of ``F_i`` the other factors do not vanish, so a line's contact with ``F``
    there is its contact with ``F_i``.  So every event puts each of its contact points on one
    component, and is traced with that component's polynomial there (one system per way of
    doing so, :func:`_assignments`): the events of each ``F_i`` alone, and the multilocal
    events across components, whose systems have the components' degrees rather than ``F``'s.
    A way is left out where it puts more contact on a component than a line meets it
    (the sum of the orders over its degree, as :data:`MINIMUM_DEGREE` for one component).

    Raises:
        InvalidInputError: ``name`` is not one of :data:`EVENT_CURVES`.
    """
    if name not in EVENT_BUILDERS:
        raise InvalidInputError(f"kinds: expected event curves among {', '.join(EVENT_CURVES)}, got {name!r}")
    parts = surface.components
    if len(parts) == 1:
        return [EVENT_BUILDERS[name](surface)] if surface.degree >= MINIMUM_DEGREE[name] else []
    degrees = [sympy.Poly(G, *XYZ).total_degree() for G in parts]
    curves = []
    for way in _assignments(name, len(parts)):
        load = [sum(o for i, o in zip(way, CONTACT_ORDERS[name]) if i == k) for k in range(len(parts))]
        if any(load[k] > degrees[k] for k in range(len(parts))):
            continue
        curve = EVENT_BUILDERS[name](surface, [parts[i] for i in way])
        shown = sorted(set(way))
        curve.label = (f"component {shown[0] + 1}" if len(shown) == 1
                       else "components " + ", ".join(str(i + 1) for i in way))
        curves.append(curve)
    return curves


# the order of contact of the line with the surface at each contact point of an event
CONTACT_ORDERS = {"parabolic": [2], "flecnodal": [4], "tangent_crossing": [2, 2], "cusp_crossing": [3, 2],
                  "triple_point": [2, 2, 2]}


def _assignments(name: str, m: int) -> list[tuple]:
    """The ways of putting the contact points of an event ``name`` on ``m`` components, each
    line once: a tangent crossing's two points in either order are one line (``i <= j``); a
    cusp crossing's are not; a triple point's multiset of components with its repeated one
    first (the traced curve keeps ``μ > 0`` where ``X_1, X_2`` share it, see
    :attr:`EventCurve.positive`)."""
    r = range(m)
    if name in ("parabolic", "flecnodal"):
        return [(i,) for i in r]
    if name == "tangent_crossing":
        return [(i, j) for i in r for j in r if i <= j]
    if name == "cusp_crossing":
        return [(i, j) for i in r for j in r]
    return ([(i, i, i) for i in r] + [(i, i, j) for i in r for j in r if i != j]
            + [(i, j, k) for i in r for j in r for k in r if i < j < k])


def _parabolic(surface: ImplicitSurface, parts=None) -> EventCurve:
    """Eq. (12): ``F = 0`` and the parabolic equation, in ``X``."""
    F, (lo, hi) = (parts or [surface.F])[0], surface.box
    X = list(XYZ)
    return EventCurve("parabolic", [F, parabolic_equation(F)], X, [_names(X)], lo.copy(), hi.copy(),
                      _names(X) if not surface.bounded else [])


def _flecnodal(surface: ImplicitSurface, parts=None) -> EventCurve:
    """Eq. (13): four-point contact ``c_0 = c_1 = c_2 = c_3 = 0``, in ``(X, V)``."""
    _, c, _ = _contact_conditions(surface, parts or [surface.F], [4], [])
    return _curve_in_x_v(surface, "flecnodal", c + [_unit()], [], [])


def _tangent_crossing(surface: ImplicitSurface, parts=None) -> EventCurve:
    """Eq. (15): ``c_0 = c_1 = 0``, ``μ`` a double root of ``f / s^2`` and
    ``det(N_1, ∇F[X_1, X_2], V) = 0``, in ``(X, V, μ)``; with the contact points on two
    components ``F_a, F_b`` of the surface, ``F_b`` has a double root at ``μ`` and
    ``det(∇F_a(X_1), ∇F_b(X_2), V) = 0``."""
    parts = parts or [surface.F, surface.F]
    R, equations, P = _contact_conditions(surface, parts, [2, 2], [MU])
    mu = R(MU)
    N1 = [P[0].diff(R(v)) for v in XYZ]
    if parts[0] == parts[1]:      # the divided difference (N_2 - N_1) / μ, parallel to N_2 where N_1 is
        b = [divided_difference(_line_coefficients(R, n), [0, mu]) for n in N1]
    else:
        b = [sum((ck * mu ** k for k, ck in enumerate(_line_coefficients(R, P[1].diff(R(v))))), R.zero) for v in XYZ]
    a, e = N1, [R(v) for v in V_SYMBOLS]
    det = (a[0] * (b[1] * e[2] - b[2] * e[1]) - a[1] * (b[0] * e[2] - b[2] * e[0])
           + a[2] * (b[0] * e[1] - b[1] * e[0]))
    return _curve_in_x_v(surface, "tangent_crossing", equations + _expressions([det]) + [_unit()], [MU], [],
                         parts)


def _cusp_crossing(surface: ImplicitSurface, parts=None) -> EventCurve:
    """Eq. (16): ``c_0 = c_1 = c_2 = 0`` and ``μ`` a double root of ``f / s^3``, saturated by
    ``μ w = 1``, in ``(X, V, μ, w)``."""
    parts = parts or [surface.F, surface.F]
    _, equations, _ = _contact_conditions(surface, parts, [3, 2], [MU])
    return _curve_in_x_v(surface, "cusp_crossing", equations + [_unit(), MU * W - 1], [MU], [W], parts)


def _triple_point(surface: ImplicitSurface, parts=None) -> EventCurve:
    """Eq. (14): ``c_0 = c_1 = 0`` and ``f / s^2`` with double roots at ``μ`` and ``ν``, saturated
    by ``μ w = 1`` and ``ν u = 1``, in ``(X, V, μ, ν, w, u)``."""
    parts = parts or [surface.F] * 3
    _, equations, _ = _contact_conditions(surface, parts, [2, 2, 2], [MU, NU])
    return _curve_in_x_v(surface, "triple_point", equations + [_unit(), MU * W - 1, NU * U - 1], [MU, NU], [W, U],
                         parts)


def _contact_conditions(surface: ImplicitSurface, parts: list, orders: list, distances: list):
    """The contact conditions of a line ``X + sV`` meeting the polynomial ``parts[i]`` at
    ``s = 0, μ, ν`` (``[0] + distances``) with contact of order ``orders[i]``: for each distinct
    polynomial ``G`` among ``parts`` (a component of the surface, see
    :attr:`~aspect_dist.surfaces.implicit.ImplicitSurface.components`), the divided differences
    of ``g(s) = G(X + sV)`` over the multiset of its contact parameters, one per prefix —
    ``c_0, ..., c_{m-1}`` for an ``m``-fold root at 0, then ``g[0^m, μ], g[0^m, μ, μ], ...``,
    which vanish exactly where ``g`` has those roots, with no excess component where two of a
    polynomial's contact points coincide.  Returns the ring, the conditions as sympy
    expressions and the parts in the ring."""
    R, _ = polynomial_ring(surface.F)
    P = [R(sympy.sympify(G)) for G in parts]
    points = [0] + [R(d) for d in distances]
    equations = []
    for G in dict.fromkeys(parts):
        mine = [(points[i], orders[i]) for i, H in enumerate(parts) if H == G]
        c = _line_coefficients(R, P[parts.index(G)])
        zeros = mine[0][1] if mine[0][0] == 0 else 0
        rest = [p for p, m in mine if not (p == 0 and zeros) for _ in range(m)]
        equations += c[:zeros] + [divided_difference(c[zeros:], rest[:k]) for k in range(1, len(rest) + 1)]
    return R, _expressions(equations), P


def _expressions(polynomials) -> list:
    """Ring elements (or the integer 0 of an empty divided difference) as sympy expressions."""
    return [p.as_expr() if hasattr(p, "as_expr") else sympy.Integer(p) for p in polynomials]


# the builder of each event curve's system, from the surface
EVENT_BUILDERS = {"parabolic": _parabolic, "flecnodal": _flecnodal, "tangent_crossing": _tangent_crossing,
                  "cusp_crossing": _cusp_crossing, "triple_point": _triple_point}


def _curve_in_x_v(surface: ImplicitSurface, name: str, equations: list, distances: list,
                  saturations: list, parts=None) -> EventCurve:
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
    # the same polynomial at X_1 and X_2: μ > 0; and at X_3 too: ν > μ
    parts = parts or [None]
    positive = [(6, -1)] * (len(parts) > 1 and parts[0] == parts[1] and name != "cusp_crossing")
    positive += [(7, 6)] * (len(parts) > 2 and positive != [] and parts[1] == parts[2])
    return EventCurve(name, equations, X + V + distances + saturations,
                      [_names(X), _names(V)] + [[str(v)] for v in distances + saturations],
                      np.concatenate([lo, np.full(3, -V_BOX), -np.array(bound)]),
                      np.concatenate([hi, np.full(3, V_BOX), bound]), faces, n_points=1 + len(distances),
                      positive=positive)


def _unit() -> sympy.Expr:
    """``V · V - 1``."""
    return sum(v ** 2 for v in V_SYMBOLS) - 1


def _names(symbols) -> list[str]:
    return [str(v) for v in symbols]
