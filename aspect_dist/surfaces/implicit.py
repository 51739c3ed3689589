"""The observed surfaces: implicit ``F(x, y, z) = 0`` (App. B) and parametric ``X(u, v)`` (App. A).

An :class:`ImplicitSurface` is checked when it is built, because everything downstream assumes a
smooth compact surface:

* *polynomial* in ``x, y, z``, of degree at least 2;
* *smooth*: no real point with ``F = ∇F = 0``.  The singular points solve the randomized square
  system ``F_x + r_1 F = F_y + r_2 F = F_z + r_3 F = 0`` (random complex ``r``): by Bertini's
  theorem its isolated solutions include every isolated singular point, and ``F = 0`` is then
  checked at each real one;
* *bounded*, or given a box.  Three cases, by the leading form ``F_d`` on the unit sphere.

  1. ``F_d`` definite: ``min |F_d| >= m > 0`` gives ``F ≠ 0`` for ``|X| > R`` with ``R`` the root
     of ``m R^d = Σ_k c_k R^k`` (``c_k`` the sum of the absolute coefficients of degree ``k``),
     and the box ``[-R, R]^3`` contains the surface.  ``m`` is certified from the critical points
     of ``G = F_d + δ Q`` on the sphere (``Q`` a random form, ``δ`` small, so that the critical
     points are isolated): ``F_d >= min G - δ max |Q|``.
  2. ``F_d`` takes both signs (seen at those critical points): far out, ``F`` is positive in one
     direction and negative in another, so ``F = 0`` meets every large sphere — unbounded.
  3. Otherwise (``F_d`` semidefinite, zero towards some directions): the *critical distances*.
     For a random centre ``c`` the squared distance ``|X - c|^2`` on the surface has finitely many
     critical points, the real solutions of ``F = 0, ∇F = μ (X - c)`` (every critical point has
     ``X ≠ c``, so ``μ`` is finite; ``μ = 0`` at a singular point); let ``R`` be the largest
     critical distance.  A bounded component of the surface attains its largest distance at a
     critical point, so it lies in the ball ``|X - c| <= R``.  An unbounded component is closed,
     so it attains its smallest distance, at most ``R``, and being connected it meets every sphere
     ``|X - c| = ρ`` with ``ρ > R``.  Hence the surface is bounded iff it misses one such sphere.
     Their intersection is compact, so when it is not empty a random linear function ``ℓ · X``
     has a maximum on it, a real solution of ``F = 0, |X - c|^2 = ρ^2, det(ℓ, ∇F, X - c) = 0``
     (where ``∇F`` and ``X - c`` are independent this says ``ℓ`` is normal to the curve).  No real
     solution: the surface lies in the ball of radius ``R`` about ``c``, and the box ``c ± ρ``
     contains it; a real solution: the surface is unbounded.  Both systems are solved with
     every path ending at a solution or at infinity (at most ``d max(d - 1, 2)^3`` and ``2 d^2``
     paths); a failed path (a centre near a special position) sends the proof to another random
     centre, and after three leaves boundedness unproved.
"""

from __future__ import annotations

from functools import cached_property
from typing import NamedTuple

import numpy as np
import sympy

from ..continuation.polynomial import PolynomialSystem, parse_polynomial
from ..continuation.solve import solve
from ..curves.trace import parse_box
from ..errors import InvalidInputError, SystemFormatError
from .symmetry import parse_symmetries

XYZ = sympy.symbols("x y z")
REAL_TOL = 1e-6          # relative imaginary part under which a solution is a real point
SINGULAR_TOL = 1e-8      # relative size of F and ∇F under which a real point is singular
PERTURBATION = 1e-3      # δ of the boundedness certificate, relative to F_d's coefficients
SIGN_TOL = 1e-8          # |F_d| above this, relative to its coefficients, has a certain sign
CENTRE_SCALE = 0.1       # size of the coordinates of the random centre c of the critical distances
CENTRE_ATTEMPTS = 3      # centres tried before boundedness is left unproved
DISTANCE_MARGIN = 0.05   # ρ = (1 + margin) × the largest critical distance


class SingularSurfaceError(InvalidInputError):
    """The surface has a real singular point (``F = ∇F = 0``); the message gives the point."""


class UnboundedSurfaceError(InvalidInputError):
    """The surface is not proved bounded and no box was given; ``unbounded`` is true when it is
    proved unbounded (the message says which)."""

    def __init__(self, message: str, *, unbounded: bool = False):
        super().__init__(message)
        self.unbounded = unbounded


class LeadingForm(NamedTuple):
    """What is known of the leading form ``F_d`` on the unit sphere."""

    minimum: float                   # a lower bound of |F_d| (> 0: definite; else -1)
    positive_towards: np.ndarray | None   # a direction where F_d > 0, if one was found
    negative_towards: np.ndarray | None   # a direction where F_d < 0, if one was found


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


def _values(expr: sympy.Expr, P: np.ndarray) -> np.ndarray:
    """``expr`` at the rows of ``P (k, 3)``, as a ``(k,)`` float array."""
    f = sympy.lambdify(XYZ, expr, "numpy")
    return np.asarray(f(*P.T), dtype=float) * np.ones(len(P))


class _Unfinished(Exception):
    """A solve that a proof needs complete had failed paths (the message says how many)."""


def _complete_real_points(eqs, variables, what: str, seed: int) -> np.ndarray:
    """The points ``(k, 3)`` of the solutions of ``eqs`` whose ``x, y, z`` are real, once every
    path of the solve has ended at a solution or at infinity; else raises :class:`_Unfinished`."""
    result = solve(PolynomialSystem(eqs, variables=variables), seed=seed)
    if result.n_failed:
        raise _Unfinished(f"{result.n_failed} of the {result.n_paths} paths of the solve for {what} failed")
    return _real(result.solutions()[:, :3])


def _real(solutions: np.ndarray) -> np.ndarray:
    if not len(solutions):
        return np.zeros((0, solutions.shape[1]))
    scale = 1 + np.abs(solutions).max(axis=1)
    return solutions[np.abs(solutions.imag).max(axis=1) < REAL_TOL * scale].real


def _edge_root(f, t, a: float, b: float) -> float | None:
    """A real root in ``[a, b]`` of the univariate polynomial ``f(t)``, or None."""
    poly = sympy.Poly(sympy.expand(f), t)
    if poly.is_zero:
        return float(a)
    roots = np.roots([complex(c) for c in poly.all_coeffs()])
    tol = REAL_TOL * (1 + np.abs(roots))
    inside = roots[(np.abs(roots.imag) < tol) & (roots.real >= a - tol) & (roots.real <= b + tol)]
    return float(np.clip(inside[0].real, a, b)) if len(inside) else None


def _point(coordinates: dict) -> np.ndarray:
    return np.array([float(coordinates[m]) for m in range(3)])


class ImplicitSurface:
    """``F(x, y, z) = 0``, checked to be polynomial, smooth and bounded (or boxed).

    Args:
        F: a polynomial in ``x, y, z`` (sympy expression or string).
        box: ``(lo, hi)`` — numbers or three numbers each — the region of space to study;
            required when the surface is not proved bounded (a paraboloid, a local patch).
        name: a label for reports.
        seed: seeds the checks' solves.
        symmetries: the surface's symmetries, ``[{"mirror": [a, b, c]} | {"axis": [a, b, c]}, ...]``
            (see :mod:`~aspect_dist.surfaces.symmetry`), each proved on ``F``.

    Raises:
        SystemFormatError: ``F`` is not a polynomial in ``x, y, z``.
        InvalidInputError: ``F`` has degree below 2, the box is malformed, a declared symmetry
            is malformed or not one of ``F``'s, or (no box, the leading form not definite)
            ``F = 0`` has no real point.
        SingularSurfaceError: ``F = ∇F = 0`` at a real point (in the box, when one is given).
        UnboundedSurfaceError: no box, and ``F = 0`` is unbounded or not proved bounded (see the
            module's description; the message says which).
    """

    kind = "implicit"
    variables = XYZ

    def __init__(self, F, *, box=None, name: str | None = None, seed: int = 0, symmetries=None, _checked=None):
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
            self.symmetries = list(_checked.get("symmetries", []))
            return
        self.symmetries = parse_symmetries(symmetries, self.F, XYZ)
        self._check_smooth(box)
        self.bounded = box is None         # proved bounded (else only the box is studied)
        self.box = parse_box(box, 3) if box is not None else self._bounding_box()

    @classmethod
    def from_dict(cls, d: dict) -> "ImplicitSurface":
        """The surface described by :meth:`to_dict`, without repeating the checks (a worker
        rebuilding a surface the scheduling process has checked)."""
        return cls(d["equation"], name=d["name"], _checked=d)

    @cached_property
    def components(self) -> list[sympy.Expr]:
        """The factors of ``F`` over the rationals, ``F = c F_1 ⋯ F_m``: the surface is the union of
        the ``F_i = 0``, disjoint since ``F`` is smooth; ``[F]`` where ``F`` is irreducible or has
        coefficients that are not rational (decimals are not factored)."""
        if not (self.poly.domain.is_ZZ or self.poly.domain.is_QQ):
            return [self.F]
        parts = [f.as_expr() for f, _ in sympy.factor_list(self.poly)[1] if f.total_degree() > 0]
        return parts if len(parts) > 1 else [self.F]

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

    def _leading_form(self) -> sympy.Poly:
        """``F_d``, the terms of ``F`` of the top degree ``d``."""
        return sympy.Poly(sum(c * sympy.Mul(*[v ** e for v, e in zip(XYZ, m)])
                              for m, c in self.poly.terms() if sum(m) == self.degree), *XYZ)

    def _leading_extremes(self) -> LeadingForm:
        """What the critical points on the unit sphere of ``G = F_d + δ Q`` tell about ``F_d``:
        a certified lower bound of ``|F_d|`` when ``F_d`` is definite, and directions where
        ``F_d`` is positive and negative."""
        lead = self._leading_form()
        rng = np.random.default_rng(self.seed + 1)
        monomials = sorted(sympy.itermonomials(XYZ, self.degree, self.degree), key=sympy.default_sort_key)
        q = rng.normal(size=len(monomials))
        delta = PERTURBATION * max(abs(float(c)) for c in lead.coeffs())
        G = lead.as_expr() + delta * sum(float(c) * m for c, m in zip(q, monomials))
        lam = sympy.Symbol("_lambda")
        eqs = [sympy.diff(G, v) - lam * v for v in XYZ] + [sum(v ** 2 for v in XYZ) - 1]
        sol = _real(solve(PolynomialSystem(eqs, variables=list(XYZ) + [lam]), seed=self.seed).solutions())
        if not len(sol):
            return LeadingForm(-1.0, None, None)
        P = sol[:, :3] / np.linalg.norm(sol[:, :3], axis=1, keepdims=True)
        g = _values(G, P)
        f = _values(lead.as_expr(), P)
        tol = SIGN_TOL * sum(abs(float(c)) for c in lead.coeffs())
        positive = P[np.argmax(f)] if f.max() > tol else None
        negative = P[np.argmin(f)] if f.min() < -tol else None
        bound = delta * float(np.abs(q).sum())
        m = -1.0
        if (np.sign(g) == np.sign(g[0])).all() and np.abs(g).min() > bound:
            m = float(np.abs(g).min() - bound)
        return LeadingForm(m, positive, negative)

    def _bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        """A box that contains the surface, by the leading form or else by the critical distances
        (see the module's description), or for a surface of several :attr:`components` the box
        around theirs, each proved so (tighter: a product's leading form bounds it loosely); raises
        :class:`UnboundedSurfaceError` otherwise."""
        if len(self.components) > 1:
            try:
                boxes = [ImplicitSurface(G, seed=self.seed).box for G in self.components]
                return np.min([lo for lo, _ in boxes], axis=0), np.max([hi for _, hi in boxes], axis=0)
            except InvalidInputError:
                pass                       # a component with no real point, or not proved bounded alone
        lead = self._leading_extremes()
        if lead.minimum > 0:
            return self._leading_box(lead.minimum)
        if lead.positive_towards is not None and lead.negative_towards is not None:
            raise UnboundedSurfaceError(
                f"surface: F = 0 is unbounded: its leading form of degree {self.degree} takes both signs "
                f"(F > 0 far towards ({point_text(lead.positive_towards)}), F < 0 far towards "
                f"({point_text(lead.negative_towards)})), so F = 0 meets every large sphere; "
                "give box=(lo, hi) for the region to study", unbounded=True)
        return self._critical_distance_box()

    def _leading_box(self, m: float) -> tuple[np.ndarray, np.ndarray]:
        """``[-R, R]^3``, ``R`` 1.05 times the root of ``m R^d = Σ_{k<d} c_k R^k``."""
        c = np.zeros(self.degree + 1)
        for mono, coef in self.poly.terms():
            c[sum(mono)] += abs(complex(coef))
        c[self.degree] = -m
        roots = np.roots(c[::-1])
        R = max(r.real for r in roots if abs(r.imag) < 1e-9 * (1 + abs(r)) and r.real > 0)
        R = 1.05 * R
        return np.full(3, -R), np.full(3, R)

    def _critical_distance_box(self) -> tuple[np.ndarray, np.ndarray]:
        """The box of :meth:`_box_about` for the first of :data:`CENTRE_ATTEMPTS` random centres
        whose solves finish (a centre near a special position leaves paths that fail)."""
        rng = np.random.default_rng(self.seed + 2)
        for attempt in range(CENTRE_ATTEMPTS):
            centre = CENTRE_SCALE * rng.choice([-1.0, 1.0], size=3) * rng.uniform(0.5, 1.5, size=3)
            try:
                return self._box_about(centre, rng.normal(size=3), self.seed + attempt)
            except _Unfinished as exc:
                failure = exc
        raise UnboundedSurfaceError(
            f"surface: F = 0 is not proved bounded: its leading form of degree {self.degree} is not "
            f"definite, and the critical distances to {CENTRE_ATTEMPTS} random centres were not all found "
            f"(last: {failure}); give box=(lo, hi) for the region to study")

    def _box_about(self, centre: np.ndarray, ell: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
        """The box ``c ± ρ`` around the ball that holds every critical point of ``|X - c|^2`` on
        the surface, once the sphere ``|X - c| = ρ`` is shown not to meet the surface.

        Raises:
            _Unfinished: a path of a solve failed.
            UnboundedSurfaceError: the surface meets the sphere, so it is unbounded.
            InvalidInputError: the surface has no real point.
        """
        critical = self._critical_points(centre, seed)
        if not len(critical):
            raise InvalidInputError("surface: F = 0 has no real point (the distance to a point has no "
                                    "critical point on it)")
        rho = (1 + DISTANCE_MARGIN) * float(np.linalg.norm(critical - centre, axis=1).max())
        beyond = self._sphere_points(centre, rho, ell, seed)
        if len(beyond):
            raise UnboundedSurfaceError(
                f"surface: F = 0 is unbounded: it passes through ({point_text(beyond[0])}), at distance "
                f"{rho:.4g} from ({point_text(centre)}), farther than any critical point of the distance "
                "to that point, so it goes on to infinity; give box=(lo, hi) for the region to study",
                unbounded=True)
        return centre - rho, centre + rho

    def _critical_points(self, centre: np.ndarray, seed: int) -> np.ndarray:
        """The real critical points ``(k, 3)`` of ``|X - c|^2`` on ``F = 0``: the solutions of
        ``F = 0, ∇F = μ (X - c)`` (``μ = 0`` at a singular point)."""
        mu = sympy.Symbol("_mu")
        eqs = [self.F] + [g - mu * (v - float(c)) for g, v, c in zip(self.gradient, XYZ, centre)]
        return _complete_real_points(eqs, list(XYZ) + [mu], "the critical distances", seed)

    def _sphere_points(self, centre: np.ndarray, rho: float, ell: np.ndarray, seed: int) -> np.ndarray:
        """Real points ``(k, 3)`` of ``F = 0`` on the sphere ``|X - c| = ρ`` where ``ℓ · X`` is
        critical on their curve: one at least (its maximum) when the curve is not empty."""
        D = [v - float(c) for v, c in zip(XYZ, centre)]
        det = sympy.Matrix([[float(e) for e in ell], self.gradient, D]).det()
        eqs = [self.F, sum(d ** 2 for d in D) - rho ** 2, sympy.expand(det)]
        return _complete_real_points(eqs, list(XYZ), "the section by a sphere", seed)

    def box_point(self) -> np.ndarray | None:
        """A real point of ``F = 0`` on a face of the box, or None when the surface misses them
        all (then, in the box, it bounds a solid).  A real curve ``F = 0`` in a face's plane
        meets the face's square iff it crosses one of the square's edges or has a component
        inside it, and a compact component has the critical points of a generic linear form
        ``ℓ`` on it; so the edges' real roots and those critical points in the square decide.

        Raises:
            InvalidInputError: a face's critical solve did not finish, so that it was not shown.
        """
        if self.bounded:
            return None
        lo, hi = self.box
        rng = np.random.default_rng(self.seed + 3)
        for k in range(3):
            i, j = (m for m in range(3) if m != k)
            for c in (lo[k], hi[k]):
                face = self.F.subs(XYZ[k], float(c))
                for u, v in ((i, j), (j, i)):                  # the four edges of the face
                    for w in (lo[v], hi[v]):
                        point = _edge_root(face.subs(XYZ[v], float(w)), XYZ[u], lo[u], hi[u])
                        if point is not None:
                            return _point({k: c, v: w, u: point})
                ell = rng.normal(size=2)
                gi, gj = sympy.diff(face, XYZ[i]), sympy.diff(face, XYZ[j])
                try:
                    found = _complete_real_points([face, sympy.expand(gi * ell[1] - gj * ell[0])],
                                                  [XYZ[i], XYZ[j]], "a face of the box", self.seed)
                except _Unfinished as exc:
                    raise InvalidInputError(f"surface: whether F = 0 meets the box's face "
                                            f"{XYZ[k]} = {c:g} is not shown ({exc})") from None
                for a, b in found[:, :2]:
                    if lo[i] <= a <= hi[i] and lo[j] <= b <= hi[j]:
                        return _point({k: c, i: a, j: b})
        return None

    # -- description --------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"kind": self.kind, "equation": str(self.F), "name": self.name, "degree": self.degree,
                "box": [self.box[0].tolist(), self.box[1].tolist()], "bounded": self.bounded,
                "symmetries": self.symmetries}

    def __repr__(self) -> str:
        return f"ImplicitSurface({self.name!r}, degree {self.degree})"
