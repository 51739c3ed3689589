"""The classical counts of a generic quartic, on the built-in one that is smooth at infinity.

For a surface of degree d whose projective closure is smooth and in general position, the
parabolic curve is the complete intersection of F = 0 with the Hessian surface, of degree
4(d - 2) (Salmon, *A treatise on the analytic geometry of three dimensions*): degree
δ = 4d(d - 2) = 32 for d = 4, and genus g = 1 + δ (d + 4(d - 2) - 4) / 2 = 129 by adjunction.
A generic linear function on it has 2δ + 2g - 2 = 20 d (d - 2)² = 320 critical points
(Riemann–Hurwitz).  The critical system of App. C must find every one of them, complex ones
included, and classify them as regular; every real point of the trace is certified.
"""

import aspect_dist as ad
from aspect_dist.curves.trace import trace_curve
from aspect_dist.events.equations import event_curve
from aspect_dist.surfaces.examples import example_surface

D = 4


def test_the_parabolic_curve_has_salmons_degree_and_its_critical_points_their_true_number():
    curve = event_curve(example_surface("generic-quartic"), "parabolic")
    with ad.executor("serial") as ex:
        graph = trace_curve(curve.equations, curve.variables, (curve.lo, curve.hi), groups=curve.groups,
                            faces=curve.faces, critical="exact", executor=ex)
    st = graph.stats
    (witness,) = st["witness_sets"].values()
    assert witness["degree"] == 4 * D * (D - 2) and witness["complete"]
    assert st["complex_critical_points"] == 20 * D * (D - 2) ** 2
    assert st["proved_complete"] and st["uncertified_points"] == 0 and st["certified_points"] > 0
    assert st["critical_points"] == sum(n.kind == "critical" for n in graph.nodes) > 0
