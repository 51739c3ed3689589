"""The local event curves of a parametric surface, in its parameter plane (App. A).

With the scaled derivatives of :class:`~aspect_dist.surfaces.parametric.ParametricSurface`
(``e, f, g = X_uu · N, X_uv · N, X_vv · N``, each a power of ``W`` times the true value):

* parabolic curves (eq. 5): ``e g - f^2 = 0``, a curve in the ``(u, v)`` plane; the asymptotic
  direction (eq. 4) is the double root ``(p, q)`` of ``e p^2 + 2 f p q + g q^2``;
* flecnodal curves (eq. 6): along an asymptotic curve with ``(u', v') = (p, q)``, the derivative
  of eq. (4) and ``(A' × A'') · N = 0`` are two linear equations in ``(u'', v'')`` whose matrix
  is singular (``(p, q)`` is in its kernel); they are compatible exactly where
  ``W m_21 b_1 - m_11 b_2 = 0`` (``m``, ``b`` the scaled matrix and right-hand sides).  With
  eq. (4) and ``p^2 + q^2 = 1`` this is a curve in ``(u, v, p, q)``.

Factors of ``W`` and of the common factor of ``N``'s components are removed from the equations:
they vanish only at poles or singular points of the parametrization, which the surface's checks
exclude from the domain.  The multilocal events are traced on a closed surface's implicit
equation instead (:mod:`aspect_dist.surfaces.rational` says why).
"""

from __future__ import annotations

import numpy as np
import sympy

from ..errors import InvalidInputError
from ..surfaces.parametric import UV, ParametricSurface
from .equations import V_BOX, EventCurve

PQ = sympy.symbols("p q")
LOCAL_CURVES = ("parabolic", "flecnodal")     # the event curves traced in the parameter plane


def _without(expr, factors) -> sympy.Expr:
    """``expr`` with every power of the given factors divided out."""
    poly = sympy.Poly(expr, *UV, *PQ)
    for f in factors:
        fp = sympy.Poly(f, *UV, *PQ)
        if fp.total_degree() == 0:
            continue
        while True:
            q, r = sympy.div(poly, fp)
            if not r.is_zero:
                break
            poly = q
    return poly.as_expr()


def parabolic_equation(surface: ParametricSurface) -> sympy.Expr:
    """Eq. (5): ``e g - f^2``, without the factors that cannot vanish on the domain."""
    e, f, g = surface.efg
    return _without(sympy.expand(e * g - f ** 2), surface.nonvanishing)


def flecnodal_equations(surface: ParametricSurface) -> list:
    """Eq. (4), eq. (6) and ``p^2 + q^2 = 1`` in ``(u, v, p, q)``."""
    p, q = PQ
    e, f, g = surface.efg
    u, v = UV
    E = sympy.expand(e * p ** 2 + 2 * f * p * q + g * q ** 2)
    b1 = sympy.expand((sympy.diff(e, u) * p + sympy.diff(e, v) * q) * p ** 2
                      + 2 * (sympy.diff(f, u) * p + sympy.diff(f, v) * q) * p * q
                      + (sympy.diff(g, u) * p + sympy.diff(g, v) * q) * q ** 2)
    m11 = 2 * (e * p + f * q)
    A1 = p * surface.Xu + q * surface.Xv
    S = p ** 2 * surface.Xuu + 2 * p * q * surface.Xuv + q ** 2 * surface.Xvv
    m21 = sympy.Matrix.hstack(A1, surface.Xu, surface.N).det()
    b2 = sympy.Matrix.hstack(A1, S, surface.N).det()
    flec = sympy.expand(surface.W * m21 * b1 - m11 * b2)
    return [_without(E, surface.nonvanishing), _without(flec, surface.nonvanishing), p ** 2 + q ** 2 - 1]


def check_local(names) -> None:
    """Refuse the event curves not traced in the parameter plane (the multilocal ones)."""
    for name in names:
        if name not in LOCAL_CURVES:
            raise InvalidInputError(f"kinds: the {name} events of a parametric surface are not implemented; "
                                    "trace them on its implicit equation")


def parametric_event_curve(surface: ParametricSurface, name: str) -> EventCurve:
    """The system of the local event curve ``name`` of ``surface``, in its parameter plane."""
    check_local([name])
    u, v = UV
    if name == "parabolic":
        return EventCurve(name, [parabolic_equation(surface)], [u, v], None, surface.lo.copy(), surface.hi.copy(),
                          ["u", "v"])
    box = np.full(2, V_BOX)
    return EventCurve(name, flecnodal_equations(surface), [u, v, *PQ], [["u", "v"], ["p", "q"]],
                      np.r_[surface.lo, -box], np.r_[surface.hi, box], ["u", "v"])
