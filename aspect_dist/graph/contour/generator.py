"""The contour generator ``F = 0, ∇F · V = 0`` seen along ``V`` (Sect. 3.4), traced as a curve,
and the local tests on it: the cusp equation ``V^T H V = 0`` (eq. 11) and ray casts.

For a view ``V`` (rays travel along ``+V``) the contour generator is the real curve of the points
where the line of sight grazes the surface.  It is traced with
:func:`~aspect_dist.curves.trace.trace_curve` in a frame swept along a generic direction
(:meth:`ContourGeometry.trace`) and densified on the curve by Gauss–Newton projection.
"""

from __future__ import annotations

import numpy as np
import sympy

from ...continuation.polynomial import PolynomialSystem, complex_terms
from ...errors import SolveError
from ...events.tracing import subdivided
from ...surfaces.implicit import XYZ
from ...surfaces.rays import ray_caster

MAX_STEP = 0.003             # largest step of a contour polyline, over the box diagonal
NEWTON_STEPS = 12
SWEEPS = 4                   # sweep directions tried for the contour generator
SWEEP_STREAM = 0x5eed        # the random stream of the contour's sweep direction, beside the trace's seed
CUSP_AT_NODE = 1e-7          # a cusp this close to a node of the trace (over the diagonal) is that node


class ContourGeometry:
    """The contour generator of ``surface`` seen along ``V``, and the tests on it.

    Attributes:
        surface, V: the implicit surface and the unit view.
        F, G: ``F`` and ``∇F · V`` as ``sympy.Poly`` in ``x, y, z``.
        size: the diagonal of the surface's box (the scale of every tolerance).
        contour: ``F = ∇F · V = 0`` compiled (2 equations in ``x, y, z``).
        cusp_system: ``F = ∇F · V = V^T H V = 0`` compiled (its zeros are the cusps, eq. 11).
        rays: the surface's :class:`~aspect_dist.surfaces.rays.RayCaster`.
    """

    def __init__(self, surface, V: np.ndarray):
        self.surface, self.V = surface, V
        lo, hi = surface.box
        self.size = float(np.linalg.norm(hi - lo))
        # in the ring of polynomials in x, y, z: sympy expressions of these sums, expanded, cost
        # more than the rest of an aspect's sympy work
        self.F = surface.poly
        g = [self.F.diff(v) for v in XYZ]
        self.G = _weighted_sum(g, V)
        II = _weighted_sum([g[i].diff(XYZ[j]) for i in range(3) for j in range(3)], np.outer(V, V).ravel())
        self.contour = PolynomialSystem([self.F, self.G], variables=XYZ).compile()
        self.cusp_system = PolynomialSystem([self.F, self.G, II], variables=XYZ).compile()
        self.rays = ray_caster(surface)

    def trace(self, seed: int):
        """The contour generator.  A bounded surface's is traced in an orthonormal frame whose
        first axis, the sweep, is a direction ``d`` drawn from ``seed``, and mapped back.  Both
        special choices fail near events.  A coordinate axis: the torus seen from just off its
        equator has the circles ``z = ±1`` in its contour generator, within 1e-8 of horizontal,
        and a sweep along ``z`` merges their critical points into one slice that misses the
        branches.  A direction of the image plane: every cusp of the image is a critical point
        of the sweep (the contour generator runs along ``V`` there), and near a swallowtail the
        contour generator runs along ``V`` between two cusps 2e-2 apart in depth and 5e-6 apart
        across, almost within one slice, whose parameter homotopy then jumps between its
        roots.  A generic ``d`` is at no angle special to the contour, and is not ``V``, along
        which the sweep could miss the whole curve (seen along the normal of a mirror plane,
        the contour generator contains that plane's section).  A patch cut by its box keeps
        the box's axes, and is swept along the coordinate most nearly orthogonal to ``V``.

        The contour generator of a closed surface is a closed curve: every node of its trace
        has an even degree.  Near an event a slice can still lose a branch (two paths of its
        parameter homotopy end on one point, where two roots are a hair apart, or a march
        stalls); a trace with a node of odd degree, or that failed, is redone in the next of
        :data:`SWEEPS` directions.

        Raises:
            SolveError: no direction gave a closed curve."""
        from ...curves.trace import trace_curve

        if not self.surface.bounded:
            return trace_curve([self.F, self.G], XYZ, self.surface.box, seed=seed,
                               direction=int(np.argmin(np.abs(self.V))))
        lo, hi = self.surface.box
        radius = 0.5 * float(np.linalg.norm(hi - lo))
        for d in np.random.default_rng([seed, SWEEP_STREAM]).normal(size=(SWEEPS, 3)):
            R = np.linalg.qr(np.column_stack([d, np.eye(3)[:, :2]]))[0].T    # new coordinates: R X, R[0] ∥ d
            moved = [_linear_change(f, R.T) for f in (self.F, self.G)]
            centre = R @ (0.5 * (lo + hi))
            try:
                graph = trace_curve(moved, XYZ, (centre - radius, centre + radius), faces=[], seed=seed, direction=0)
            except SolveError:
                continue
            if all(k % 2 == 0 for k in graph.degrees()):
                break
        else:
            raise SolveError(f"view: the contour generator seen from {self.V.tolist()} could not be traced as a "
                             f"closed curve in {SWEEPS} sweep directions")
        for node in graph.nodes:
            node.point = node.point @ R
        for arc in graph.arcs:
            arc.points = arc.points @ R
        return graph

    def densified(self, P: np.ndarray) -> np.ndarray:
        """The polyline ``P`` with points added, on the curve, so that no step exceeds
        :data:`MAX_STEP` of the box diagonal."""
        pieces = np.ceil(np.linalg.norm(np.diff(P, axis=0), axis=1) / (MAX_STEP * self.size)).astype(int)
        return P if (pieces <= 1).all() else subdivided(self.contour, P, pieces)

    def asymptotic(self, P: np.ndarray) -> np.ndarray:
        """``V^T H V`` at the points ``P``: it vanishes at the cusps."""
        return self.cusp_system.evaluate(P.astype(np.complex128))[0][:, 2].real

    def normals(self, P: np.ndarray) -> np.ndarray:
        """``(K, 3)`` the gradients ``∇F`` at the points ``P``."""
        J = self.cusp_system.evaluate(P.astype(np.complex128))[1]
        return J[:, 0, :].real

    def line_coefficients(self, P: np.ndarray) -> np.ndarray:
        """``(K, d + 1)`` the coefficients ``c_k`` of ``F(P + tV) = Σ c_k t^k`` (at a contour
        point ``c_0 = c_1 = 0``: the line of sight touches the surface there)."""
        return self.rays.coefficients(P, np.broadcast_to(self.V, P.shape))

    def cusp(self, p: np.ndarray, steps: int = NEWTON_STEPS, tol: float = 1e-13) -> np.ndarray | None:
        """Newton's method on ``F = ∇F · V = V^T H V = 0`` from ``p``; None if no step falls
        below ``tol`` of the diagonal within ``steps`` (a double cusp, where the Jacobian is
        singular, converges linearly and needs more steps and a looser ``tol``)."""
        y = p.astype(np.complex128)[None]
        for _ in range(steps):
            F, J = self.cusp_system.evaluate(y)
            try:
                step = np.linalg.solve(J[0].real, F[0].real)
            except np.linalg.LinAlgError:
                return None
            y = y - step
            if np.abs(step).max() < tol * self.size:
                return y[0].real
        return None

    def is_cusp(self, p: np.ndarray) -> bool:
        """Whether the contour point ``p`` is a cusp (Newton's method on the cusp equations
        settles within :data:`CUSP_AT_NODE` of it)."""
        c = self.cusp(p)
        return c is not None and float(np.linalg.norm(c - p)) < CUSP_AT_NODE * self.size

    def covered(self, X: np.ndarray) -> np.ndarray:
        """Whether the line of sight through each point of ``X`` meets the object."""
        V = np.broadcast_to(self.V, X.shape)
        return ~np.isnan(self.rays.roots(X, V)).all(axis=1)


def _weighted_sum(polys, weights) -> sympy.Poly:
    """``Σ w_k p_k`` over the reals, each weight converted once (sympy converts a bare float
    in polynomial arithmetic by building a new real field, a millisecond each)."""
    out = sympy.Poly(0, *XYZ, domain=sympy.RR)
    for p, w in zip(polys, weights):
        out += p.set_domain(sympy.RR).mul_ground(sympy.RR(float(w)))
    return out


def _linear_change(f: sympy.Poly, M: np.ndarray) -> sympy.Poly:
    """``f(M X)``, in floating point.  A polynomial of degree ``d`` in ``x, y, z`` is held as the
    coefficients of one variable ``t`` by Kronecker's substitution ``x^i y^j z^k → t^(i + Bj +
    B²k)``, ``B = d + 1``: no product here exceeds degree ``d``, so no exponent carries, and each
    term's product of powers of the linear forms ``(M X)_i`` is two ``numpy.convolve`` calls.
    (The same in sympy's polynomial ring takes a tenth of a second per quartic; this, a
    millisecond.)"""
    d = f.total_degree()
    B = d + 1
    forms = []
    for i in range(3):
        L = np.zeros(B * B + 1)
        L[1], L[B], L[B * B] = M[i]
        forms.append(L)
    powers = [[np.ones(1)] for _ in range(3)]
    out = np.zeros(d * B * B + 1)
    for exponents, c in complex_terms(f):
        for i, e in enumerate(exponents):
            while len(powers[i]) <= e:
                powers[i].append(np.convolve(powers[i][-1], forms[i]))
        a, b, k = (powers[i][e] for i, e in enumerate(exponents))
        term = c.real * np.convolve(np.convolve(a, b), k)
        out[:len(term)] += term
    terms = {(int(n % B), int(n // B % B), int(n // (B * B))): sympy.RR(float(out[n])) for n in np.flatnonzero(out)}
    return sympy.Poly.from_dict(terms or {(0, 0, 0): 0.0}, *XYZ, domain=sympy.RR)
