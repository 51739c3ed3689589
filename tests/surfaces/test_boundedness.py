"""Boundedness without a box: surfaces whose leading form is only semidefinite are proved bounded by
their critical distances, unbounded ones are refused and said to be unbounded."""

from dataclasses import replace

import numpy as np
import pytest
import sympy

import aspect_dist as ad
import aspect_dist.surfaces.implicit as surfaces
from aspect_dist.continuation.path_result import ReturnCode
from aspect_dist.continuation.result import SolveResult
from aspect_dist.surfaces.examples import SURFACES, example_surface
from aspect_dist.surfaces.implicit import XYZ, ImplicitSurface, UnboundedSurfaceError

from helpers import distance_to_polylines

AXIS = np.array([2.0, 3.0, 6.0]) / 7          # the tilted peanut's axis
UPRIGHT_PEANUT = "(z**2 - 1)**2 + 2*(x**2 + y**2) - 1.2"
# closed, with leading forms that vanish towards some directions
CLOSED = {
    "tilted-peanut": SURFACES["tilted-peanut"][0],
    "upright peanut": UPRIGHT_PEANUT,
    "squashed ball": "(x**2 + y**2)**2 + z**2 + x*z - 1",     # leading form zero towards z
}
# smooth and unbounded
UNBOUNDED = {
    "paraboloid": "z - x**2 - y**2",
    "quartic tube": "(x**2 + y**2)**2 - z**2 - 1",                # radius (1 + z^2)^(1/4)
    "quartic cylinder": "(x**2 + y**2)**2 + x**2 + 2*y**2 - 4",   # no z at all
}


def _sample(surface, half: float, h: float = 0.08) -> np.ndarray:
    """Points of ``F = 0`` in the cube ``[-half, half]^3``: the points of a grid of spacing ``h``
    next to the surface, projected onto it by Newton steps."""
    F = sympy.lambdify(XYZ, surface.F, "numpy")
    grad = sympy.lambdify(XYZ, surface.gradient, "numpy")

    def gradient(P):
        return np.stack([np.broadcast_to(np.asarray(g, float), (len(P),)) for g in grad(*P.T)], axis=1)

    t = np.arange(-half, half + h / 2, h)
    P = np.stack(np.meshgrid(t, t, t, indexing="ij"), axis=-1).reshape(-1, 3)
    P = P[np.abs(F(*P.T)) < 1.5 * h * np.linalg.norm(gradient(P), axis=1)]
    for _ in range(10):
        g = gradient(P)
        P = P - (F(*P.T) / np.einsum("ki,ki->k", g, g))[:, None] * g
    return P[np.abs(F(*P.T)) < 1e-10 * (1 + np.linalg.norm(gradient(P), axis=1))]


def test_the_leading_forms_are_semidefinite():
    x, y, z = XYZ
    lead = example_surface("tilted-peanut")._leading_form().as_expr()
    assert sympy.expand(lead - (2 * x + 3 * y + 6 * z)**4 / 7**4) == 0
    for F in CLOSED.values():
        assert ImplicitSurface(F, box=(-3, 3))._leading_extremes().minimum <= 0


@pytest.mark.parametrize("name", sorted(CLOSED))
def test_a_closed_surface_with_a_semidefinite_leading_form_is_proved_bounded(name):
    surface = ImplicitSurface(CLOSED[name])
    lo, hi = surface.box
    assert surface.bounded and np.all(hi - lo < 4)
    P = _sample(surface, 1.5 * float(np.abs([lo, hi]).max()))
    assert len(P) > 1000
    assert np.all(P >= lo) and np.all(P <= hi)
    # a tight box: the farthest sampled point from its centre is near its half-width
    centre, half = (lo + hi) / 2, (hi - lo)[0] / 2
    assert np.linalg.norm(P - centre, axis=1).max() > half / 1.1


def test_the_tilted_peanut_is_a_built_in():
    surface = example_surface("tilted-peanut")
    assert surface.bounded and surface.degree == 4
    # the ends of the axis, u = ±sqrt(1 + sqrt(1.2)), are on the surface and in the box
    u = np.sqrt(1 + np.sqrt(1.2))
    ends = np.array([u * AXIS, -u * AXIS])
    assert np.allclose(surfaces._values(surface.F, ends), 0, atol=1e-12)
    assert np.all(ends >= surface.box[0]) and np.all(ends <= surface.box[1])


@pytest.mark.parametrize("name", sorted(UNBOUNDED))
def test_an_unbounded_surface_is_refused_as_unbounded(name):
    with pytest.raises(UnboundedSurfaceError, match="is unbounded.*give box=") as info:
        ImplicitSurface(UNBOUNDED[name])
    assert info.value.unbounded
    assert ImplicitSurface(UNBOUNDED[name], box=(-1, 1)).bounded is False


def test_a_leading_form_of_both_signs_is_unbounded():
    with pytest.raises(UnboundedSurfaceError, match="takes both signs") as info:
        ImplicitSurface("x**2 + y**2 - z**2 - 1")
    assert info.value.unbounded


def test_a_failed_path_leaves_boundedness_unproved(monkeypatch):
    def failing(system, **options):
        result = ad.solve(system, **options)
        if "_mu" not in system.variable_names:
            return result
        first = replace(result.path_results[0], return_code=ReturnCode.FAILED)
        return SolveResult(result.variables, [first] + result.path_results[1:], result.seed, result.start_system)

    monkeypatch.setattr(surfaces, "solve", failing)
    with pytest.raises(UnboundedSurfaceError, match=r"not proved bounded.*3 random centres.*1 of the \d+ paths.*failed") as info:
        ImplicitSurface(CLOSED["squashed ball"])
    assert not info.value.unbounded


def test_a_surface_without_real_points_is_refused():
    with pytest.raises(ad.InvalidInputError, match="no real point"):
        ImplicitSurface("(x**2 + y**2)**2 + z**2 + 1")


def _rotation_to(a: np.ndarray) -> np.ndarray:
    """The rotation about ``e_z × a`` that takes ``e_z`` to the unit vector ``a`` (Rodrigues)."""
    k = np.cross([0.0, 0.0, 1.0], a)
    s, c = np.linalg.norm(k), a[2]
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]]) / s
    return np.eye(3) + s * K + (1 - c) * K @ K


def _hausdorff(first, second) -> float:
    """Symmetric Hausdorff distance between two sets of polylines (points to segments)."""
    return max(distance_to_polylines(np.concatenate(first), second).max(),
               distance_to_polylines(np.concatenate(second), first).max())


@pytest.mark.slow
def test_the_tilted_peanut_has_the_upright_peanuts_events_turned():
    R = _rotation_to(AXIS)
    kinds = ["parabolic", "flecnodal"]
    tilted = ad.visual_events(example_surface("tilted-peanut"), kinds=kinds)
    upright = ad.visual_events(ImplicitSurface(UPRIGHT_PEANUT), kinds=kinds)
    assert sorted(e.kind for e in tilted) == sorted(e.kind for e in upright)
    for kind in {e.kind for e in tilted}:
        ours = [e for e in tilted if e.kind == kind]
        turned = [e for e in upright if e.kind == kind]
        assert _hausdorff([e.surface_curve for e in ours], [e.surface_curve @ R.T for e in turned]) < 1e-4
        assert _hausdorff([e.view_curve for e in ours], [e.view_curve @ R.T for e in turned]) < 1e-4


def test_rays_across_a_semidefinite_direction_hit_only_the_surface():
    from aspect_dist.surfaces.rays import RayCaster

    surface = example_surface("tilted-peanut")
    axis = np.array([2.0, 3.0, 6.0]) / 7
    rng = np.random.default_rng(3)
    V = rng.normal(size=(20000, 3))
    V -= 0.999 * np.outer(V @ axis, axis)               # almost perpendicular to the axis
    V /= np.linalg.norm(V, axis=1, keepdims=True)
    X = np.broadcast_to(1.2 * axis, V.shape)              # inside one of the bulbs
    F = sympy.lambdify(XYZ, surface.F, "numpy")
    lo, hi = surface.box
    hits = RayCaster(surface).hits(X, V)
    assert sum(len(t) for t in hits) >= 2 * len(V)        # every line crosses the surface
    for x, v, t in zip(X, V, hits):
        P = x + t[:, None] * v
        assert ((P >= lo - 1e-6) & (P <= hi + 1e-6)).all() and np.abs(F(*P.T)).max() < 1e-6
