"""The observed surfaces: implicit ``F(x, y, z) = 0`` (App. B) and parametric ``X(u, v)`` (App. A).

An :class:`ImplicitSurface` is checked when it is built, because everything downstream assumes a
smooth compact surface:

* *polynomial* in ``x, y, z``, of degree at least 2;
* *smooth*: no real point with ``F = ∇F = 0``.  The singular points solve the randomized square
  system ``F_x + r_1 F = F_y + r_2 F = F_z + r_3 F = 0`` (random complex ``r``): by Bertini's
  theorem its isolated solutions include every isolated singular point, and ``F = 0`` is then
  checked at each real one;
* *bounded*, or given a box.  ``F = 0`` is bounded when the leading form ``F_d`` is definite on
  the unit sphere: ``min |F_d| >= m > 0`` gives ``F ≠ 0`` for ``|X| > R`` with ``R`` the root of
  ``m R^d = Σ_k c_k R^k`` (``c_k`` the sum of the absolute coefficients of degree ``k``), and the
  box ``[-R, R]^3`` contains the surface.  ``m`` is certified from the critical points of
  ``G = F_d + δ Q`` on the sphere (``Q`` a random form, ``δ`` small, so that the critical points
  are isolated): ``F_d >= min G - δ max |Q|``.
"""

from __future__ import annotations

import numpy as np
import sympy

from .curves import parse_box
from .errors import InvalidInputError, SystemFormatError
from .polynomial import PolynomialSystem, parse_polynomial
from .solve import solve

XYZ = sympy.symbols("x y z")
REAL_TOL = 1e-6          # relative imaginary part under which a solution is a real point
SINGULAR_TOL = 1e-8      # relative size of F and ∇F under which a real point is singular
PERTURBATION = 1e-3      # δ of the boundedness certificate, relative to F_d's coefficients


class SingularSurfaceError(InvalidInputError):
    """The surface has a real singular point (``F = ∇F = 0``); the message gives the point."""


class UnboundedSurfaceError(InvalidInputError):
    """The surface is not proved bounded and no box was given."""


def _expression(F, what: str) -> sympy.Expr:
    if isinstance(F, str):
        F = parse_polynomial(F, label=what)
    try:
        F = sympy.sympify(F)
    except (sympy.SympifyError, TypeError) as exc:
        raise SystemFormatError(f"{what}: not an expression: {F!r}") from exc
    return F


def _size(poly: sympy.Poly, X: np.ndarray) -> float:
    """``Σ |c| |X|^deg`` over the terms of ``poly``: the scale its value is measured against."""
    r = float(np.abs(X).max()) if len(X) else 1.0
    return sum(abs(complex(c)) * max(r, 1.0) ** sum(m) for m, c in poly.terms())


def point_text(X: np.ndarray) -> str:
    """Coordinates for a message, with round-off below ``1e-9`` of the point's size shown as 0."""
    X = np.where(np.abs(X) < 1e-9 * (1 + np.abs(X).max()), 0.0, X) + 0.0
    return ", ".join(f"{c:.6g}" for c in X)


def _real(solutions: np.ndarray) -> np.ndarray:
    if not len(solutions):
        return np.zeros((0, solutions.shape[1]))
    scale = 1 + np.abs(solutions).max(axis=1)
    return solutions[np.abs(solutions.imag).max(axis=1) < REAL_TOL * scale].real


class ImplicitSurface:
    """``F(x, y, z) = 0``, checked to be polynomial, smooth and bounded (or boxed).

    Args:
        F: a polynomial in ``x, y, z`` (sympy expression or string).
        box: ``(lo, hi)`` — numbers or three numbers each — the region of space to study;
            required when the surface is not proved bounded (a paraboloid, a local patch).
        name: a label for reports.
        seed: seeds the checks' solves.

    Raises:
        SystemFormatError: ``F`` is not a polynomial in ``x, y, z``.
        InvalidInputError: ``F`` has degree below 2, or the box is malformed.
        SingularSurfaceError: ``F = ∇F = 0`` at a real point (in the box, when one is given).
        UnboundedSurfaceError: no box and the leading form of ``F`` is not definite.
    """

    kind = "implicit"
    variables = XYZ

    def __init__(self, F, *, box=None, name: str | None = None, seed: int = 0, _checked=None):
        expr = _expression(F, "surface")
        extra = expr.free_symbols - set(XYZ)
        if extra:
            raise SystemFormatError(f"surface: F may only use x, y, z, got {sorted(map(str, extra))}")
        try:
            PolynomialSystem([expr], variables=XYZ)      # refuses non-polynomial or non-finite input
        except SystemFormatError as exc:
            raise SystemFormatError(f"surface: {exc}".replace("equation 1 ", "F ")) from None
        self.F = sympy.expand(expr)
        self.poly = sympy.Poly(self.F, *XYZ)
        self.degree = self.poly.total_degree()
        if self.degree < 2:
            raise InvalidInputError(f"surface: F must have degree >= 2 (a closed surface), got degree {self.degree}")
        self.name = name or str(self.F)
        self.seed = seed
        self.gradient = [sympy.diff(self.F, v) for v in XYZ]
        self.hessian = [[sympy.diff(g, v) for v in XYZ] for g in self.gradient]
        if _checked is not None:           # rebuilt from to_dict(): checked when first built
            self.bounded, self.box = _checked["bounded"], parse_box(_checked["box"], 3)
            return
        self._check_smooth(box)
        self.bounded = box is None         # proved bounded (else only the box is studied)
        self.box = parse_box(box, 3) if box is not None else self._bounding_box()

    @classmethod
    def from_dict(cls, d: dict) -> "ImplicitSurface":
        """The surface described by :meth:`to_dict`, without repeating the checks (a worker
        rebuilding a surface the scheduling process has checked)."""
        return cls(d["equation"], name=d["name"], _checked=d)

    # -- checks -------------------------------------------------------------------------------
    def _check_smooth(self, box) -> None:
        rng = np.random.default_rng(self.seed)
        r = rng.normal(size=3) + 1j * rng.normal(size=3)
        eqs = [g + complex(ri) * self.F for g, ri in zip(self.gradient, r)]
        points = _real(solve(PolynomialSystem(eqs, variables=XYZ), seed=self.seed).solutions())
        funcs = [sympy.Poly(e, *XYZ) for e in [self.F] + self.gradient]
        lo, hi = parse_box(box, 3) if box is not None else (-np.inf, np.inf)
        for X in points:
            if ((X < lo) | (X > hi)).any():
                continue
            values = [abs(complex(p.eval(tuple(X)))) / _size(p, X) for p in funcs if not p.is_zero]
            if max(values) < SINGULAR_TOL:
                raise SingularSurfaceError(f"surface: F = 0 is singular at ({point_text(X)}): F and its "
                                           "gradient vanish there; the surface must be smooth")

    def _leading_minimum(self) -> tuple[float, np.ndarray]:
        """A lower bound of ``|F_d|`` on the unit sphere (negative when ``F_d`` is indefinite),
        and the direction where ``|F_d|`` is smallest."""
        d = self.degree
        lead = sympy.Poly(sum(c * sympy.Mul(*[v ** e for v, e in zip(XYZ, m)])
                              for m, c in self.poly.terms() if sum(m) == d), *XYZ)
        rng = np.random.default_rng(self.seed + 1)
        monomials = sorted(sympy.itermonomials(XYZ, d, d), key=sympy.default_sort_key)
        q = rng.normal(size=len(monomials))
        delta = PERTURBATION * max(abs(float(c)) for c in lead.coeffs())
        G = lead.as_expr() + delta * sum(float(c) * m for c, m in zip(q, monomials))
        lam = sympy.Symbol("_lambda")
        eqs = [sympy.diff(G, v) - lam * v for v in XYZ] + [sum(v ** 2 for v in XYZ) - 1]
        sol = _real(solve(PolynomialSystem(eqs, variables=list(XYZ) + [lam]), seed=self.seed).solutions())
        if not len(sol):
            return -1.0, np.array([0.0, 0.0, 1.0])
        lead_f = sympy.lambdify(XYZ, lead.as_expr(), "numpy")
        G_f = sympy.lambdify(XYZ, G, "numpy")
        P = sol[:, :3] / np.linalg.norm(sol[:, :3], axis=1, keepdims=True)
        g = np.asarray(G_f(*P.T), dtype=float) * np.ones(len(P))
        sign = np.sign(g)
        worst = P[np.argmin(np.abs(np.asarray(lead_f(*P.T), dtype=float) * np.ones(len(P))))]
        bound = delta * float(np.abs(q).sum())
        if (sign == sign[0]).all() and np.abs(g).min() > bound:
            return float(np.abs(g).min() - bound), worst
        return -1.0, worst

    def _bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        m, worst = self._leading_minimum()
        if m <= 0:
            shown = ", ".join(f"{c:.3g}" for c in worst + 0.0)
            raise UnboundedSurfaceError(
                f"surface: F = 0 is not proved bounded (its leading form of degree {self.degree} is not "
                f"definite; it is smallest towards ({shown})); give box=(lo, hi) for the region to study")
        c = np.zeros(self.degree + 1)
        for mono, coef in self.poly.terms():
            c[sum(mono)] += abs(complex(coef))
        c[self.degree] = -m
        roots = np.roots(c[::-1])
        R = max(r.real for r in roots if abs(r.imag) < 1e-9 * (1 + abs(r)) and r.real > 0)
        R = 1.05 * R
        return np.full(3, -R), np.full(3, R)

    # -- description --------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"kind": self.kind, "equation": str(self.F), "name": self.name, "degree": self.degree,
                "box": [self.box[0].tolist(), self.box[1].tolist()], "bounded": self.bounded}

    def __repr__(self) -> str:
        return f"ImplicitSurface({self.name!r}, degree {self.degree})"
