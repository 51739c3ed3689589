"""Closed rational surfaces: ``X(u, v)`` rational, over the whole real projective parameter torus.

A parametrization given without a domain describes a closed surface: ``u`` and ``v`` each range
over the real projective line ``R ∪ {∞}``, so the surface is the image of a torus
``RP^1 × RP^1`` (the rational torus, with ``cos θ = (1 - u^2) / (1 + u^2)``, is the example).

* **Charts.**  The real projective line is covered by ``|u| <= c`` and, with ``u = 1/s``,
  ``|s| <= 1/c`` (:data:`CHART`, ``c`` chosen away from the special values ``0, ±1`` that
  symmetric parametrizations favour).  The four products are :class:`ParametricSurface` patches
  whose domains tile the parameter torus, sharing only their edges, so no strip near ``u = ∞``
  is lost.  Each patch is checked as any patch is (no pole of the denominator, ``X_u × X_v ≠ 0``
  on its domain): a parametrization that fails in a chart at infinity is not closed, and the
  error says so and names the chart.
* **The implicit equation** ``F(x, y, z) = 0`` of the image, found by exact interpolation: for
  ``d = 2, 3, ...`` the coefficients of a degree-``d`` polynomial vanishing at rational points
  ``X(u_k, v_k)`` (more points than monomials) span the kernel of a matrix over ``Q``; at the first
  ``d`` with a kernel it is one-dimensional, and ``F(P / W) W^d ≡ 0`` is then checked as an
  identity of polynomials in ``u, v`` — exact, so the parametrization lies on ``F = 0``.  ``F``
  is an :class:`ImplicitSurface`, so it is proved smooth and bounded.  The converse, that every
  real point of ``F = 0`` is reached by real parameters (``F`` could have real points that only
  complex parameters reach), is checked at the hits of random lines: each is pulled back to
  ``(u, v)`` in a chart by Gauss–Newton from the nearest point of a grid, and must be reached
  to ``1e-9`` of the box.
* **What each step uses.**  The local events (parabolic and flecnodal curves, eqs. 5, 6) are
  traced in parameter space, chart by chart, and cut at the charts' edges.  The multilocal ones
  (eqs. 14–16) are traced on ``F``: in parameter space a pair of contact points lives in
  ``(u_1, v_1, u_2, v_2)``, where for the rational torus the tangent-crossing conditions
  ``N_i · (X_2 - X_1) = 0, det(N_1, N_2, X_2 - X_1) = 0`` over common denominators have total
  degrees 18, 18, 30 and vanish on the whole diagonal ``(u_1, v_1) = (u_2, v_2)`` (an excess
  component of dimension 2); the implicit form (eq. 15) has degrees 4, 4, 6, 5, 6, 2 with that
  component removed.  Occlusion and aspects cast rays against ``F``, whose real points are the
  surface (checked above), so a ray meets the surface exactly where ``F(P + tV)`` vanishes.
"""

from __future__ import annotations

from functools import reduce
from itertools import combinations_with_replacement

import numpy as np
import sympy
from scipy.spatial import cKDTree
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from ..errors import InvalidInputError
from .implicit import XYZ, ImplicitSurface, SingularSurfaceError, _expression
from .parametric import UV, ParametricSurface
from .rays import RayCaster

CHART = 1.3              # the charts |u| <= c and |1/u| <= 1/c (and the same for v)
MAX_DEGREE = 8           # highest implicit degree tried
EXTRA_POINTS = 12        # interpolation points beyond the number of monomials
IMAGE_LINES = 100        # random lines whose hits are pulled back to the parameters
GRID = 121               # grid points per chart side for the pull-back's first guesses
PULL_BACK_TOL = 1e-9     # relative distance under which a hit is reached by real parameters


def _chart_label(inverted: tuple[bool, bool]) -> str:
    return "(" + ", ".join(f"1/{n}" if inv else n for n, inv in zip("uv", inverted)) + ")"


class RationalSurface:
    """The closed surface ``X(u, v) = (X, Y, Z)``, ``u, v`` over the real projective line.

    Args:
        X, Y, Z: rational functions of ``u, v`` (sympy or strings).
        name: a label for reports.
        seed: seeds the checks.
        symmetries: the solid's symmetries, proved on its implicit equation (as for
            :class:`ImplicitSurface`).

    Attributes:
        charts: ``(label, ParametricSurface)`` for the four charts (see the module's description).
        solid: the :class:`ImplicitSurface` ``F = 0`` of the same points.
        symmetries: the solid's.

    Raises:
        SystemFormatError: a coordinate is not a rational function of ``u, v``.
        InvalidInputError: the parametrization is not closed (a pole, in a chart at infinity or
            not), its implicit degree exceeds :data:`MAX_DEGREE`, or ``F = 0`` has real points the
            parametrization does not reach.
        SingularSurfaceError: ``X_u × X_v = 0`` somewhere, or ``F = 0`` is singular.
    """

    kind = "rational"
    variables = UV

    def __init__(self, X, Y, Z, *, name: str | None = None, seed: int = 0, symmetries=None, _solid=None):
        self.expressions = [sympy.nsimplify(sympy.together(_expression(c, f"surface: coordinate {k}")), rational=True)
                            for k, c in zip("XYZ", (X, Y, Z))]
        self.name = name or "rational surface"
        self.seed = seed
        self.charts = []
        for inverted in [(False, False), (True, False), (False, True), (True, True)]:
            label = _chart_label(inverted)
            swap = {s: 1 / s for s, inv in zip(UV, inverted) if inv}
            coords = [sympy.together(e.subs(swap, simultaneous=True)) for e in self.expressions]
            domain = [(-1 / CHART, 1 / CHART) if inv else (-CHART, CHART) for inv in inverted]
            try:
                patch = ParametricSurface(*coords, domain, name=f"{self.name} {label}", seed=seed)
            except InvalidInputError as exc:
                if not any(inverted):
                    raise
                where = " and ".join(f"1/{n} = 0 is {n} = ∞" for n, inv in zip("uv", inverted) if inv)
                what = str(exc).removeprefix("surface: ").removeprefix("domain: ").replace("(u, v) = ", f"{label} = ")
                if isinstance(exc, SingularSurfaceError):
                    raise SingularSurfaceError(f"surface: in the chart {label} (where {where}) {what}") from None
                raise InvalidInputError(f"surface: the parametrization is not closed over the real projective line "
                                        f"(u, v = ∞ included, as a surface given without a domain must be): in the "
                                        f"chart {label}, where {where}, {what}; give a domain to describe a "
                                        "patch") from None
            self.charts.append((label, patch))
        if _solid is not None:             # rebuilt from to_dict(): checked when first built
            self.solid = _solid
        else:
            F = implicit_equation(self.charts[0][1])
            try:
                self.solid = ImplicitSurface(F, name=self.name, seed=seed, symmetries=symmetries)
            except SingularSurfaceError as exc:
                raise SingularSurfaceError(f"surface: the implicit equation {F} = 0 of the parametrization is "
                                           f"singular ({str(exc).removeprefix('surface: ')})") from None
            self._check_image()
        self.box, self.bounded = self.solid.box, True
        self.symmetries = self.solid.symmetries

    # -- the image covers F = 0 -------------------------------------------------------------
    def pull_back(self, points: np.ndarray):
        """For each point of ``F = 0``, the chart index and ``(u, v)`` in it whose image is
        nearest (Gauss–Newton from the nearest grid point), and the distance left."""
        grids, images = [], []
        for _, patch in self.charts:
            axes = [np.linspace(patch.lo[k], patch.hi[k], GRID) for k in range(2)]
            G = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 2)
            grids.append(G)
            images.append(patch.point(G))
        nearest = [cKDTree(I).query(points) for I in images]
        which = np.argmin(np.array([d for d, _ in nearest]), axis=0)
        UVs = np.array([grids[c][nearest[c][1][k]] for k, c in enumerate(which)])
        left = np.empty(len(points))
        for c in np.unique(which):
            rows = which == c
            patch = self.charts[c][1]
            UVs[rows] = patch.nearest_parameters(points[rows], UVs[rows])
            left[rows] = np.linalg.norm(patch.point(UVs[rows]) - points[rows], axis=1)
        return which, UVs, left

    def _check_image(self) -> None:
        rng = np.random.default_rng(self.seed)
        lo, hi = self.solid.box
        size = float(np.linalg.norm(hi - lo))
        X = lo + rng.random((IMAGE_LINES, 3)) * (hi - lo)
        V = rng.normal(size=(IMAGE_LINES, 3))
        t = RayCaster(self.solid).roots(X, V)
        hits = (X[:, None, :] + t[:, :, None] * V[:, None, :])[~np.isnan(t)]
        if not len(hits):
            return
        _, _, left = self.pull_back(hits)
        worst = int(np.argmax(left))
        if left[worst] > PULL_BACK_TOL * size:
            p = ", ".join(f"{c:.6g}" for c in hits[worst])
            raise InvalidInputError(f"surface: the implicit equation {self.solid.F} = 0 has real points that no real "
                                    f"parameters reach, e.g. ({p}) (distance {left[worst]:.3g} from the image): "
                                    "the solid it bounds is not the parametrization's")

    # -- description ------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"kind": self.kind, "coordinates": [str(e) for e in self.expressions], "name": self.name,
                "implicit": self.solid.to_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> "RationalSurface":
        """The surface described by :meth:`to_dict`, its implicit equation taken from there
        rather than interpolated and checked again."""
        return cls(*d["coordinates"], name=d["name"], _solid=ImplicitSurface.from_dict(d["implicit"]))

    def __repr__(self) -> str:
        return f"RationalSurface({self.name!r}, implicit degree {self.solid.degree})"


def implicit_of(surface):
    """The implicit surface whose real points are ``surface``'s: a rational surface's ``solid``,
    any other surface itself."""
    return surface.solid if isinstance(surface, RationalSurface) else surface


def surface_from_dict(d: dict):
    """An implicit or rational surface from its ``to_dict`` (as stored in ``aspect_graph.json``)."""
    if d.get("kind") == RationalSurface.kind:
        return RationalSurface.from_dict(d)
    return ImplicitSurface.from_dict(d)


def implicit_equation(patch: ParametricSurface, max_degree: int = MAX_DEGREE, seed: int = 0) -> sympy.Expr:
    """The irreducible ``F(x, y, z)`` of least degree vanishing on ``X(u, v) = P / W`` (see the
    module's description), with coprime integer coefficients.

    Raises:
        InvalidInputError: no such ``F`` of degree at most ``max_degree``, or the image is not a
            surface (a kernel of dimension above 1 at the least degree).
    """
    polys = [sympy.Poly(p, *UV, domain=QQ) for p in list(patch.P) + [patch.W]]
    rng = np.random.default_rng(seed)
    for d in range(2, max_degree + 1):
        monomials = [m for k in range(d + 1) for m in combinations_with_replacement(range(3), k)]
        rows = []
        while len(rows) < len(monomials) + EXTRA_POINTS:
            a, b = (QQ(int(rng.integers(-40, 41)), int(rng.integers(1, 24))) for _ in range(2))
            w = polys[3].eval((a, b))
            if w == 0:
                continue
            point = [p.eval((a, b)) / w for p in polys[:3]]
            rows.append([reduce(lambda acc, i: acc * point[i], m, QQ(1)) for m in monomials])
        kernel = DomainMatrix(rows, (len(rows), len(monomials)), QQ).nullspace().to_Matrix()
        if kernel.rows == 0:
            continue
        if kernel.rows > 1:
            raise InvalidInputError(f"surface: the parametrization's image lies on {kernel.rows} independent surfaces "
                                    f"of degree {d}: it is a curve or a point, not a surface")
        coefficients = list(kernel.row(0))
        scale = reduce(sympy.ilcm, [sympy.fraction(c)[1] for c in coefficients], 1)
        integers = [int(c * scale) for c in coefficients]
        common = reduce(sympy.igcd, [c for c in integers if c], 0)
        F = sum(c // common * sympy.Mul(*[XYZ[i] for i in m]) for c, m in zip(integers, monomials))
        F = sympy.expand(F)
        lead = sympy.Poly(F, *XYZ).LC()
        F = sympy.expand(-F) if lead < 0 else F
        _check_identity(F, polys, d)
        return F
    raise InvalidInputError(f"surface: the parametrization's implicit equation has degree above {max_degree}, "
                            "beyond what its events can be traced for")


def _check_identity(F: sympy.Expr, polys, d: int) -> None:
    """``W^d F(P / W) ≡ 0`` as polynomials in ``u, v`` (exact)."""
    Px, Py, Pz, W = polys
    total = sympy.Poly(0, *UV, domain=QQ)
    for (i, j, k), c in sympy.Poly(F, *XYZ).terms():
        total += Px ** i * Py ** j * Pz ** k * W ** (d - i - j - k) * QQ.convert(c)
    if not total.is_zero:
        raise InvalidInputError(f"surface: interpolation gave {F} = 0, which the parametrization does not satisfy "
                                "identically")
