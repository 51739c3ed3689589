"""Surfaces: the checks made when one is built, and the exact ray casting."""

import numpy as np
import pytest
import sympy

from aspect_dist.errors import InvalidInputError, SystemFormatError
from aspect_dist.surfaces.examples import SURFACES, example_surface
from aspect_dist.surfaces.implicit import XYZ, ImplicitSurface, SingularSurfaceError, UnboundedSurfaceError
from aspect_dist.surfaces.rays import RayCaster


def test_a_cone_is_refused_and_its_vertex_named():
    with pytest.raises(SingularSurfaceError, match=r"singular at \(0, 0, 0\)"):
        ImplicitSurface("x**2 + y**2 - z**2", box=(-1, 1))


def test_an_isolated_node_is_refused():
    # the unit sphere plus its centre: F = s - s^2 vanishes with its gradient at the origin
    with pytest.raises(SingularSurfaceError, match=r"\(0, 0, 0\)"):
        ImplicitSurface("x**2 + y**2 + z**2 - (x**2 + y**2 + z**2)**2")


def test_a_singular_point_off_the_origin_is_found():
    # two unit spheres touching at (1, 0, 0)
    F = "((x**2 + y**2 + z**2 - 1) * ((x - 2)**2 + y**2 + z**2 - 1))"
    with pytest.raises(SingularSurfaceError, match=r"\(1, 0, 0\)"):
        ImplicitSurface(F)


def test_a_paraboloid_needs_a_box():
    with pytest.raises(UnboundedSurfaceError, match="box"):
        ImplicitSurface("z - x**2 - y**2")
    assert ImplicitSurface("z - x**2 - y**2", box=(-1, 1)).bounded is False


@pytest.mark.parametrize("F, message", [
    ("sin(x) + y**2 + z**2 - 1", "not polynomial"),
    ("x**2 + y**2 + t**2 - 1", "only use x, y, z"),
    ("x + y - 1", "degree >= 2"),
    ("", "empty"),
])
def test_malformed_surfaces_are_refused_by_name(F, message):
    with pytest.raises(InvalidInputError, match=message) as info:
        ImplicitSurface(F)
    assert "surface" in str(info.value)


def test_malformed_boxes_are_refused():
    for box in [(1, -1), ("a", 1), (0, np.inf)]:
        with pytest.raises(InvalidInputError, match="box"):
            ImplicitSurface("z - x**2 - y**2", box=box)


@pytest.mark.parametrize("name", [n for n, (_, box, _) in SURFACES.items() if box is None])
def test_the_certified_box_contains_the_surface(name):
    surface = example_surface(name)
    lo, hi = surface.box
    caster = RayCaster(surface)
    rng = np.random.default_rng(0)
    V = rng.normal(size=(300, 3))
    X = rng.normal(size=(300, 3)) * 0.5
    for x, v, ts in zip(X, V, caster.hits(X, V)):
        for t in ts:
            assert np.all(x + t * v >= lo) and np.all(x + t * v <= hi)


def test_ray_casting_finds_the_torus_crossings():
    caster = RayCaster(example_surface("torus"))
    hits = caster.hits(np.array([[-5.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), np.array([[1.0, 0, 0], [1.0, 0, 0]]))
    assert np.allclose(hits[0], [2, 4, 6, 8])          # x = -3, -1, 1, 3
    assert np.allclose(hits[1], [-2, -2, 2, 2], atol=1e-6)   # in the plane z = 1: tangent at x = ±2


def test_the_bound_is_deterministic():
    assert np.array_equal(example_surface("torus").box[1], example_surface("torus").box[1])
    x, y, z = sympy.symbols("x y z")
    assert example_surface("torus").F == sympy.expand((x**2 + y**2 + z**2 + 3)**2 - 16 * (x**2 + y**2))


def test_non_polynomial_text_is_a_format_error():
    with pytest.raises(SystemFormatError):
        ImplicitSurface("x**2 + y**2 + z**2 - 1/x")


def test_decimals_in_the_equation_are_exact():
    surface = ImplicitSurface("(x + 2.1)**2 + y**2/0.25 + (z - 0.3)**2 - 1.5")
    x, y, z = XYZ
    R = sympy.Rational
    assert surface.F == sympy.expand((x + R(21, 10))**2 + 4 * y**2 + (z - R(3, 10))**2 - R(3, 2))
    assert all(isinstance(c, sympy.Rational) for c in surface.poly.coeffs())


def test_the_compiled_roots_are_the_companion_matrices_eigenvalues():
    """Degrees 1–6 with leading coefficients that vanish, clusters and double roots: each root
    of :func:`polynomial_roots` lies within round-off of one of the companion matrix's, as many
    of them are real, and a real double root (a tangent line of sight) is found real."""
    from aspect_dist.surfaces.rays import REAL_TOL, companion_roots, polynomial_roots

    rng = np.random.default_rng(7)
    rows = []
    for d in range(1, 7):
        C = rng.normal(size=(400, 7))
        C[:, d + 1:] = 0
        C[:100, d] *= 1e-15                       # a leading coefficient below round-off: degree d - 1
        rows.append(C)
    for roots in ([1.0, 1.0, -2.0, 3.0], [0.5, 0.5 + 1e-9, 2.0, 2.0], [1e3, 1e-3, -1.0, 7.0]):
        rows.append(np.pad(np.polynomial.polynomial.polyfromroots(roots), (0, 2))[None])
    C = np.vstack(rows)
    A, B = polynomial_roots(C), companion_roots(C)
    assert np.array_equal(np.isnan(A), np.isnan(B))
    distance = np.abs(np.nan_to_num(A, nan=1e300)[:, :, None] - np.nan_to_num(B, nan=-1e300)[:, None, :]).min(axis=2)
    simple = np.abs(C[:, 1:]).max(axis=1) > 0
    scale = 1 + np.abs(np.nan_to_num(B)).max(axis=1, keepdims=True)
    assert (np.where(np.isnan(A), 0, distance) <= 1e-7 * scale)[simple].all()
    real = lambda r: (np.abs(r.imag) <= REAL_TOL * (1 + np.abs(r))).sum(axis=1)
    assert np.array_equal(real(A[:-3]), real(B[:-3]))
    assert real(A[-3:]).tolist() == [4, 4, 4]
