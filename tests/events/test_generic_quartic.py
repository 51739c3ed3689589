"""The classical counts of a generic quartic, on the built-in one that is smooth at infinity.

For a surface of degree d whose projective closure is smooth and in general position, the
parabolic curve is the complete intersection of F = 0 with the Hessian surface, of degree
4(d - 2) (Salmon, *A treatise on the analytic geometry of three dimensions*): degree
δ = 4d(d - 2) = 32 for d = 4, and genus g = 1 + δ (d + 4(d - 2) - 4) / 2 = 129 by adjunction.
A generic linear function on it has 2δ + 2g - 2 = 20 d (d - 2)² = 320 critical points
(Riemann–Hurwitz).  The critical system of App. C must find every one of them, complex ones
included, and classify them as regular.
"""

import numpy as np

import aspect_dist as ad
from aspect_dist.continuation.polynomial import PolynomialSystem
from aspect_dist.curves.tracer import CurveTracer
from aspect_dist.events.equations import event_curve
from aspect_dist.surfaces.examples import example_surface

D = 4


def test_the_parabolic_curve_has_salmons_degree_and_its_critical_points_their_true_number():
    curve = event_curve(example_surface("generic-quartic"), "parabolic")
    system = PolynomialSystem(curve.equations, variables=curve.variables)
    with ad.executor("serial") as ex:
        tracer = CurveTracer(system, curve.lo, curve.hi, 0, ex, 0, curve.groups, None)
        witness = tracer.witness(0)
        real = tracer.critical_points()
    assert witness.degree == 4 * D * (D - 2) and witness.complete
    assert tracer.complex_critical == 20 * D * (D - 2) ** 2 and tracer.critical_exact
    # the real ones are critical: on the curve, with a tangent orthogonal to the x axis
    F, J = system.compile().evaluate(real.astype(np.complex128))
    assert len(real) and np.abs(F).max(axis=1).max() < 1e-6 * np.abs(J).max()
    tangents = np.array([np.linalg.svd(j.real)[2][-1] for j in J])
    assert np.abs(tangents[:, 0]).max() < 1e-6
