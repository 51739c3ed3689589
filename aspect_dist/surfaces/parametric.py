"""Parametric surfaces ``X(u, v)``, rational in ``u, v`` (App. A): their checks and geometry.

Write ``X = P / W`` with polynomials ``P`` (three) and ``W`` (the common denominator).  Scaled
derivatives keep everything polynomial: ``X_u = (P_u W - P W_u) / W^2``, ``X_uu = (∂_u(W^2 X_u) W
- 2 W_u W^2 X_u) / W^3``, ...; every quantity below is one of these times a power of ``W``, which
does not vanish on the domain, so the equations keep their real zeros.

The event curves traced in the parameter plane (eqs. 4–6) are built from these quantities by
:mod:`aspect_dist.events.parametric`.
"""

from __future__ import annotations

from functools import reduce

import numpy as np
import sympy

from ..continuation.polynomial import PolynomialSystem
from ..continuation.solve import solve
from ..errors import InvalidInputError, SystemFormatError
from .implicit import SingularSurfaceError, _expression, _real, point_text

UV = sympy.symbols("u v")


def _domain(domain) -> tuple[np.ndarray, np.ndarray]:
    try:
        (u0, u1), (v0, v1) = domain
        lo, hi = np.array([u0, v0], dtype=float), np.array([u1, v1], dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"domain: expected ((u_lo, u_hi), (v_lo, v_hi)), got {domain!r}") from exc
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()) or (hi <= lo).any():
        raise InvalidInputError(f"domain: bounds must be finite with lo < hi, got {domain!r}")
    return lo, hi


class ParametricSurface:
    """``X(u, v) = (X, Y, Z)`` on the domain ``[u_lo, u_hi] × [v_lo, v_hi]``.

    Args:
        X, Y, Z: rational functions of ``u, v`` (sympy or strings).
        domain: ``((u_lo, u_hi), (v_lo, v_hi))``.
        name: a label for reports.

    Raises:
        SystemFormatError: a coordinate is not a rational function of ``u, v``.
        InvalidInputError: the domain is malformed, or a denominator vanishes on it.
        SingularSurfaceError: ``X_u × X_v = 0`` at a point of the domain.
    """

    kind = "parametric"
    variables = UV

    def __init__(self, X, Y, Z, domain, *, name: str | None = None, seed: int = 0):
        exprs = [sympy.together(_expression(c, f"surface: coordinate {k}")) for k, c in zip("XYZ", (X, Y, Z))]
        for k, e in zip("XYZ", exprs):
            extra = e.free_symbols - set(UV)
            if extra:
                raise SystemFormatError(f"surface: coordinate {k} may only use u, v, got {sorted(map(str, extra))}")
        parts = [sympy.fraction(e) for e in exprs]
        for k, (n, d) in zip("XYZ", parts):
            try:
                PolynomialSystem([n, d], variables=UV)
            except SystemFormatError:
                raise SystemFormatError(f"surface: coordinate {k} is not a rational function of u, v") from None
        self.lo, self.hi = _domain(domain)
        self.name = name or "parametric surface"
        self.seed = seed
        self.expressions = exprs
        W = reduce(sympy.lcm, [d for _, d in parts])
        self.W = sympy.expand(W)
        self.P = sympy.Matrix([sympy.expand(sympy.cancel(n * W / d)) for n, d in parts])
        self._derive()
        self._check()
        self._compile()
        grid = np.stack(np.meshgrid(np.linspace(self.lo[0], self.hi[0], 41),
                                    np.linspace(self.lo[1], self.hi[1], 41)), -1).reshape(-1, 2)
        X = self.point(grid)
        pad = 1e-3 * (X.max(axis=0) - X.min(axis=0)).max()
        self.box = (X.min(axis=0) - pad, X.max(axis=0) + pad)
        self.bounded = True

    # -- symbolic derivation ----------------------------------------------------------------
    def _derive(self):
        u, v = UV
        W, P = self.W, self.P
        Wu, Wv = sympy.diff(W, u), sympy.diff(W, v)
        Xu = (P.diff(u) * W - P * Wu).expand()                 # W^2 X_u
        Xv = (P.diff(v) * W - P * Wv).expand()                 # W^2 X_v
        self.Xu, self.Xv = Xu, Xv
        self.Xuu = (Xu.diff(u) * W - 2 * Wu * Xu).expand()     # W^3 X_uu
        self.Xuv = (Xu.diff(v) * W - 2 * Wv * Xu).expand()     # W^3 X_uv
        self.Xvv = (Xv.diff(v) * W - 2 * Wv * Xv).expand()     # W^3 X_vv
        self.N = Xu.cross(Xv).expand()                         # W^4 N
        self.efg = [sympy.expand(Y.dot(self.N)) for Y in (self.Xuu, self.Xuv, self.Xvv)]   # W^7 e, f, g
        self.content = reduce(sympy.gcd, list(self.N))
        self.nonvanishing = [f for f, _ in sympy.factor_list(W * self.content)[1]]

    def _check(self):
        from ..curves.trace import trace_curve

        u, v = UV

        def zeros(f):
            """The real zero set of an irreducible ``f(u, v)`` on the domain, swept along a
            coordinate whose complement it depends on (a factor of ``u`` alone vanishes on lines
            ``u = c``, which a sweep along ``u`` would cross only at one instant)."""
            direction = "u" if sympy.diff(f, v) != 0 else "v"
            return trace_curve([f], [u, v], (self.lo, self.hi), direction=direction, seed=self.seed)

        for factor, _ in sympy.factor_list(self.W)[1]:
            if sympy.Poly(factor, *UV).total_degree() > 0:
                poles = zeros(factor)
                if poles.nodes:
                    p = poles.nodes[0].point
                    raise InvalidInputError(f"domain: the denominator vanishes at (u, v) = ({p[0]:.6g}, {p[1]:.6g})")
        # a common factor of N's components vanishes along curves, the rest at isolated points
        for factor, _ in sympy.factor_list(self.content)[1]:
            if sympy.Poly(factor, *UV).total_degree() > 0:
                edge = zeros(factor)
                if edge.nodes:
                    p = edge.nodes[0].point
                    raise SingularSurfaceError(f"surface: the parametrization is singular (X_u × X_v = 0) along "
                                               f"{factor} = 0, e.g. at (u, v) = ({p[0]:.6g}, {p[1]:.6g})")
        reduced = [sympy.cancel(n / self.content) for n in self.N]
        rng = np.random.default_rng(self.seed)
        r = rng.normal(size=(2, 3)) + 1j * rng.normal(size=(2, 3))
        eqs = [sum(complex(r[i, k]) * reduced[k] for k in range(3)) for i in range(2)]
        found = _real(solve(PolynomialSystem(eqs, variables=UV), seed=self.seed).solutions())
        N = sympy.lambdify(UV, reduced, "numpy")
        scale = 1 + float(np.abs(np.asarray(N(*((self.lo + self.hi) / 2)), dtype=float)).max())
        for p in found:
            inside = (p >= self.lo - 1e-9).all() and (p <= self.hi + 1e-9).all()
            if inside and np.abs(np.asarray(N(*p), dtype=float)).max() < 1e-8 * scale:
                raise SingularSurfaceError(f"surface: the parametrization is singular (X_u × X_v = 0) at "
                                           f"(u, v) = ({point_text(p)})")

    def _compile(self):
        self._P = sympy.lambdify(UV, list(self.P) + [self.W], "numpy")
        self._tangents = sympy.lambdify(UV, [list(self.Xu), list(self.Xv)], "numpy")
        self._efg = sympy.lambdify(UV, self.efg, "numpy")
        N = [self.N[k] for k in range(3)]
        self._hessN = sympy.lambdify(UV, [[[sympy.diff(n, a, b) for b in UV] for a in UV] for n in N], "numpy")

    # -- numerics ---------------------------------------------------------------------------
    def point(self, UVs: np.ndarray) -> np.ndarray:
        """``X(u, v)`` at the rows of ``UVs``."""
        UVs = np.atleast_2d(np.asarray(UVs, dtype=float))
        vals = [np.broadcast_to(np.asarray(c, dtype=float), (len(UVs),)) for c in self._P(*UVs.T)]
        return np.stack(vals[:3], axis=1) / vals[3][:, None]

    def jacobian(self, UVs: np.ndarray) -> np.ndarray:
        """``(K, 3, 2)`` the derivatives ``X_u, X_v`` at the rows of ``UVs``."""
        UVs = np.atleast_2d(np.asarray(UVs, dtype=float))
        W = np.broadcast_to(np.asarray(self._P(*UVs.T)[3], dtype=float), (len(UVs),))
        D = np.array([[np.broadcast_to(np.asarray(c, dtype=float), (len(UVs),)) for c in t]
                      for t in self._tangents(*UVs.T)])            # (2, 3, K): W^2 X_u, W^2 X_v
        return np.transpose(D, (2, 1, 0)) / (W ** 2)[:, None, None]

    def nearest_parameters(self, points: np.ndarray, UVs: np.ndarray, steps: int = 12) -> np.ndarray:
        """Gauss–Newton steps on ``X(u, v) = point`` from ``UVs`` (close guesses): the parameters
        of the nearest point of the parametrization, which may lie a little outside the domain."""
        UVs = np.array(UVs, dtype=float)
        for _ in range(steps):
            J = self.jacobian(UVs)
            r = self.point(UVs) - points
            JtJ = np.einsum("kia,kib->kab", J, J)
            delta = np.linalg.solve(JtJ, np.einsum("kia,ki->ka", J, r)[..., None])[..., 0]
            UVs = UVs - delta
            if np.abs(delta).max() < 1e-15 * (1 + np.abs(UVs).max()):
                break
        return UVs

    def tangent_vectors(self, UVs: np.ndarray, PQs: np.ndarray) -> np.ndarray:
        """Unit vectors along ``p X_u + q X_v``."""
        out = np.einsum("kia,ka->ki", self.jacobian(UVs), np.asarray(PQs, dtype=float))
        return out / np.linalg.norm(out, axis=1, keepdims=True)

    def asymptotic(self, UVs: np.ndarray) -> np.ndarray:
        """The parameter direction ``(p, q)`` of the double asymptotic direction at parabolic points."""
        out = np.empty((len(UVs), 2))
        for k, (a, b) in enumerate(UVs):
            e, f, g = (float(x) for x in self._efg(a, b))
            c1, c2 = np.array([-f, e]), np.array([g, -f])
            out[k] = c1 if np.linalg.norm(c1) >= np.linalg.norm(c2) else c2
        return out

    def is_lip(self, UVs: np.ndarray, V: np.ndarray) -> np.ndarray:
        """Lip where the Hessian of ``N(u, v) · V`` (the contour generator's function, critical
        at the parabolic point) is definite; beak-to-beak where it is indefinite."""
        out = np.empty(len(UVs), dtype=bool)
        for k, ((a, b), w) in enumerate(zip(UVs, V)):
            H = np.einsum("kij,k->ij", np.asarray(self._hessN(a, b), dtype=float), w)
            out[k] = np.linalg.det(H) > 0
        return out

    def to_dict(self) -> dict:
        return {"kind": self.kind, "coordinates": [str(e) for e in self.expressions], "name": self.name,
                "domain": [[float(self.lo[0]), float(self.hi[0])], [float(self.lo[1]), float(self.hi[1])]]}

    def __repr__(self) -> str:
        return f"ParametricSurface({self.name!r})"
