"""Parametric patches: checks, and the parabolic events of a rational torus patch against the implicit
torus's (its flecnodal ones, over the whole torus, are in test_rational)."""

import numpy as np
import pytest

from aspect_dist.errors import InvalidInputError, SystemFormatError
from aspect_dist.events.tracing import visual_events
from aspect_dist.surfaces.implicit import SingularSurfaceError
from aspect_dist.surfaces.parametric import ParametricSurface

from helpers import distance_to_polylines

COS_U, SIN_U = "(1 - u**2)/(1 + u**2)", "2*u/(1 + u**2)"
L = 4.0                              # u in [-L, L]: the longitudes |θ| < 2 atan(L)


def rational_torus() -> ParametricSurface:
    """The torus R = 2, r = 1 with cos θ, sin θ rational in u, and the tube angle φ rational in v,
    over a domain that leaves out a strip about θ = π and the inner equator φ = π."""
    cos_v, sin_v = "(1 - v**2)/(1 + v**2)", "2*v/(1 + v**2)"
    return ParametricSurface(f"(2 + {cos_v})*{COS_U}", f"(2 + {cos_v})*{SIN_U}", sin_v,
                             ((-L, L), (-2, 2)), name="rational torus")


@pytest.fixture(scope="module")
def implicit_events(torus_events):
    return torus_events[0]


def _compare(parametric, implicit, covered):
    """Hausdorff distance on the sphere below 1e-4, over the part the patch covers."""
    P = [e.view_curve for e in parametric]
    I = [e.view_curve[covered(e.surface_curve)] for e in implicit]
    I = [c for c in I if len(c) > 1]
    assert P and I
    assert distance_to_polylines(np.concatenate(P), [e.view_curve for e in implicit]).max() < 1e-4
    assert distance_to_polylines(np.concatenate(I), P).max() < 1e-4


def _longitude_inside(X, margin=0.05):
    return np.abs(np.arctan2(X[:, 1], X[:, 0])) < 2 * np.arctan(L) - margin


def test_parabolic_events_of_the_rational_and_the_implicit_torus_agree(implicit_events):
    parametric = visual_events(rational_torus(), kinds=["parabolic"])
    assert {e.kind for e in parametric} == {"beak_to_beak"}
    X = np.concatenate([e.surface_curve for e in parametric])
    assert np.abs(np.abs(X[:, 2]) - 1).max() < 1e-8 and np.abs(np.hypot(X[:, 0], X[:, 1]) - 2).max() < 1e-8
    _compare(parametric, [e for e in implicit_events if e.kind != "swallowtail"], _longitude_inside)


def test_parametric_checks():
    with pytest.raises(SingularSurfaceError, match=r"along u = 0"):       # a cuspidal edge
        ParametricSurface("u**2", "v", "u**3", ((-1, 1), (-1, 1)))
    with pytest.raises(SingularSurfaceError, match=r"\(u, v\) = \(0, 0\)"):  # N = (-2v, -2u, 4uv)
        ParametricSurface("u**2", "v**2", "u + v", ((-0.5, 0.5), (-0.5, 0.5)))
    with pytest.raises(InvalidInputError, match="denominator vanishes"):
        ParametricSurface("1/u", "v", "u", ((-1, 1), (-1, 1)))
    with pytest.raises(InvalidInputError, match=r"denominator vanishes at \(u, v\) = \(0.5, "):   # the line u = 1/2
        ParametricSurface("u", "v", "1/((2*u - 1)*(1 + v**2))", ((-1, 1), (-1, 1)))
    with pytest.raises(SystemFormatError, match="rational function"):
        ParametricSurface("sin(u)", "v", "u", ((-1, 1), (-1, 1)))
    with pytest.raises(SystemFormatError, match="only use u, v"):
        ParametricSurface("u", "v", "w", ((-1, 1), (-1, 1)))
    for domain in [((1, -1), (0, 1)), (0, 1), ((0, np.inf), (0, 1))]:
        with pytest.raises(InvalidInputError, match="domain"):
            ParametricSurface("u", "v", "u*v", domain)
    with pytest.raises(InvalidInputError, match="not implemented"):
        visual_events(ParametricSurface("u", "v", "u*v", ((-1, 1), (-1, 1))), kinds=["tangent_crossing"])
