"""Built-in surfaces, by name: quartics of the paper's figures and of our own, a sextic of three
balls, and closed rational surfaces, each described where it is defined."""

from __future__ import annotations

from ..errors import InvalidInputError

# Built-in surfaces: name -> (F(x, y, z), box or None (proved bounded), description); their
# symmetries, proved when the surface is built, are in SYMMETRIES
SURFACES = {
    "ellipsoid": ("x**2 + y**2/4 + z**2/9 - 1", None, "the ellipsoid with semi-axes 1, 2, 3: convex, no event"),
    "torus": ("(x**2 + y**2 + z**2 + 3)**2 - 16*(x**2 + y**2)", None,
              "the torus of revolution about z with radii R = 2, r = 1"),
    "peanut": ("(x**2 + y**2 + z**2)**2 + 2*(x**2 + y**2) - 2*z**2 + 1 - 1.2**4", None,
               "Cassini's oval of foci (0, 0, ±1) and product 1.2^2 turned about z: a quartic of revolution "
               "with a waist"),
    "tilted-peanut": ("((2*x + 3*y + 6*z)**2/49 - 1)**2 + 2*(x**2 + y**2 + z**2) - 2*(2*x + 3*y + 6*z)**2/49 - 1.2",
                      None,
                      "a peanut of revolution about the axis (2, 3, 6)/7, along no coordinate axis: with u the "
                      "coordinate along the axis and r the distance from it, (u^2 - 1)^2 + 2 r^2 = 1.2, two lobes "
                      "of radius 0.77 about u = ±1 joined by a waist of radius 0.32, 2.9 long.  Its leading form "
                      "((2x + 3y + 6z)/7)^4 vanishes on the plane of directions across the axis, so it is proved "
                      "bounded by its critical distances rather than by its leading form"),
    "menn": ("z - y**4 - x*y**2 + x**2", ((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5)),
             "Menn's surface z = y^4 + x y^2 - x^2 near the origin (Rieger 1992): parabolic x + 7y^2 = 0"),
    # The three smooth quartics of the paper's Fig. 4b-d (their equations are not printed there):
    # shapes built to have the curvature structure the paper describes.  Each keeps a single
    # mirror plane, so that no event degenerates as it would on a surface of revolution.
    "bean": ("(x**2 + y**2 + z**2)**2 - (1.8 + 1.5*z)*x**2 + y**2 + 0.2*x**3 - 1", None,
             "a bean, about 3.2 long (x), 2.1 high (z) and 1.6 thick (y): (x^2 + y^2 + z^2)^2 - 1.8 x^2 + y^2 = 1 "
             "is an oval, elongated along x and flattened in y, whose top is almost flat in the middle; "
             "-1.5 z x^2 bends both ends up, which hollows the middle of the top into a saddle, and 0.2 x^3 "
             "makes the end x < 0 the larger one (the mirror y -> -y is the only symmetry).  The surface is "
             "convex except one hyperbolic patch, a band over the top of the middle bounded by a single closed "
             "parabolic curve: the paper's Fig. 4b, 'a hyperbolic patch within a larger convex region'"),
    "squash": ("(x**2 + y**2 + z**2)**2 + 2*x**2 + 2.5*y**2 - 2*z**2 + 0.5*z**3 + 0.2*y*z - 1", None,
               "a squash, about 3.2 long (z) and 1.5 wide: (x^2 + y^2 + z^2)^2 + 2 x^2 + 2.5 y^2 - 2 z^2 = 1 is "
               "a peanut, two lobes on the z-axis joined by a waist of elliptic section (a Cassini surface "
               "made anisotropic); 0.5 z^3 makes the lower lobe the larger one and 0.2 y z tilts the waist "
               "(the mirror x -> -x is the only symmetry).  Two convex lobes are separated by a hyperbolic "
               "band around the waist, bounded by two closed parabolic curves that surround the two "
               "flecnodal curves running inside the band: the paper's Fig. 4c"),
    "dimpled": ("(x**2 + y**2 + z**2)**2 - 2*x**2 - 2.4*y**2 - 0.8*z*(x**2 + y**2) + 0.3*x*z - 1", None,
                "a dimpled ball, about 3.3 wide and 2.1 high (z): the poles (0, 0, ±1) of (x^2 + y^2 + z^2)^2 "
                "- b (x^2 + y^2) = 1 are concave when b > 2 (flat when b = 2); here the coefficient of -x^2 is "
                "2 + 0.8 z and that of -y^2 is 2.4 + 0.8 z, so the top pole is dimpled and the bottom one "
                "convex, and 0.3 x z tilts the dimple (the mirror y -> -y is the only symmetry).  A concave "
                "island at the top lies within a hyperbolic annulus between two closed parabolic curves, the "
                "rest is convex, and the flecnodal curve runs within about 0.01 of the outer parabolic curve: "
                "the paper's Fig. 4d"),
    "generic-quartic": ("x**4 + 1.1*y**4 + 0.9*z**4 + 0.3*x**2*y**2 + 0.2*y**2*z**2 + 0.25*x**2*z**2 + 0.1*x**3*y"
                        " - 0.15*y*z**3 + 0.12*x*y*z**2 + 0.3*x**3 - 0.2*y**2*z + 0.1*x*y*z - 2*x**2 - 1.5*y**2"
                        " + 0.5*z**2 + 0.3*x*z + 0.1*y - 1", None,
                        "a quartic with arbitrary coefficients and no symmetry, about 3.2 long (x), 2.5 wide and 2.4 "
                        "high, waisted by -2 x^2 - 1.5 y^2: its leading form is definite (at least 0.36 on the unit "
                        "sphere) and not a power of x^2 + y^2 + z^2, so unlike the other quartics it meets the plane "
                        "at infinity transversally and is smooth there, and the classical counts of a generic quartic "
                        "hold: a parabolic curve of degree 4d(d - 2) = 32 (the complete intersection of degrees 4 and "
                        "8, of genus 129) with 2*32 + 2*129 - 2 = 20 d (d - 2)^2 = 320 critical points of a generic "
                        "linear form"),
    # A smooth surface of odd degree is never bounded (a line far from the origin, in a
    # direction where the leading form does not vanish, meets it), so a solid needs an even
    # degree, and the first with cusp crossings (contact 3 + 2) and triple points (2 + 2 + 2)
    # is 6.  A sextic here is a product: its components' events across each other have
    # systems of the components' degrees (aspect_dist.events.equations.event_curves).
    "three-balls": ("((x + 11/5)**2 + y**2 + (z - 1)**2 - 1)*(x**2 + (y - 16/25)**2 + (z + 12/25)**2 - 16/25)"
                    "*((x - 2)**2 + (y + 9/25)**2 + (z + 12/25)**2 - 9/25)", None,
                    "three disjoint balls of radii 1, 4/5 and 3/5 about (-11/5, 0, 1), (0, 16/25, -12/25) and "
                    "(2, -9/25, -12/25), each at its radius from the x axis: a smooth sextic of three components, "
                    "with no parabolic or flecnodal point.  Its events have closed forms: a tangent crossing is a "
                    "line tangent to two balls with parallel normals there (at distance r_i from each centre c_i, "
                    "the contact points the feet of the centres), a triple point a line tangent to all three; the "
                    "x axis touches all three, so (1, 0, 0) is a triple-point view, where the image gains or loses "
                    "a triangular hole between the three discs"),
}


# cos, sin of an angle as rational functions of the tangent of its half: t = tan(θ/2) runs over
# the real projective line (t = ∞ is θ = π) as θ goes once round
_CU, _SU, _CV, _SV = (f.format(t=t) for t in "uv" for f in ("(1 - {t}**2)/(1 + {t}**2)", "2*{t}/(1 + {t}**2)"))

# Built-in closed rational surfaces: name -> ((X, Y, Z) in u, v, description)
RATIONAL_SURFACES = {
    "torus-rational": ((f"(2 + {_CV})*{_CU}", f"(2 + {_CV})*{_SU}", _SV),
                       "the torus R = 2, r = 1 of 'torus', parametrized by the tangents u, v of the half angles "
                       "about the axis and about the tube: bidegree (2, 2), closed over the real projective "
                       "parameter torus; its implicit equation is torus's"),
    # x = (μ (c - a cos θ cos φ) + b^2 cos θ) / D, y = b sin θ (a - μ cos φ) / D,
    # z = b sin φ (c cos θ - μ) / D, D = a - c cos θ cos φ, with a, c, b, μ = 5/2, 3/2, 2, 2
    "cyclide": ((f"(2*(3/2 - 5/2*{_CU}*{_CV}) + 4*{_CU})/(5/2 - 3/2*{_CU}*{_CV})",
                 f"2*{_SU}*(5/2 - 2*{_CV})/(5/2 - 3/2*{_CU}*{_CV})",
                 f"2*{_SV}*(3/2*{_CU} - 2)/(5/2 - 3/2*{_CU}*{_CV})"),
                "a ring Dupin cyclide, a classic blending surface of geometric design (the image of a torus by an "
                "inversion; a = 5/2, c = 3/2, b = 2, μ = 2 in the classical parametrization by the angles θ, φ "
                "with u, v the tangents of their halves), 9 across in x (from -6 to 3) and in y, 7 high, with only "
                "two mirror planes (y -> -y, z -> -z).  Closed forms: its implicit equation is "
                "(x^2 + y^2 + z^2)^2 = 4 (5x/2 - 3)^2 + 16 y^2; its lines of curvature are the circles u, v = "
                "constant, and its parabolic curves are the two circles v = ±1, where the planes "
                "z = ±(3x/4 - 5/2) touch it all along ((x - 6/5)^2 / (8/5)^2 + y^2 / 4 = 1 in them).  A "
                "ring whose tube is thick on the side x < 0 and thin on the side x > 0, so that, unlike the "
                "torus's, its events are hidden in part"),
}


MIRROR_X, MIRROR_Y, MIRROR_Z = ({"mirror": [int(i == k) for i in range(3)]} for k in range(3))
AXIS_Z = {"axis": [0, 0, 1]}
# name -> symmetries (see aspect_dist.surfaces.symmetry); a surface of revolution's axis brings
# the mirrors through it
SYMMETRIES = {
    "ellipsoid": [MIRROR_X, MIRROR_Y, MIRROR_Z],
    "torus": [AXIS_Z, MIRROR_Z],
    "peanut": [AXIS_Z, MIRROR_Z],
    "tilted-peanut": [{"axis": [2, 3, 6]}, {"mirror": [2, 3, 6]}],
    "menn": [MIRROR_Y],
    "bean": [MIRROR_Y],
    "squash": [MIRROR_X],
    "dimpled": [MIRROR_Y],
    "generic-quartic": [],
    "three-balls": [],
    "torus-rational": [AXIS_Z, MIRROR_Z],
    "cyclide": [MIRROR_Y, MIRROR_Z],
}


def surface_names() -> list[str]:
    """Names of the built-in surfaces."""
    return sorted([*SURFACES, *RATIONAL_SURFACES])


def example_surface(name: str, seed: int = 0):
    """The built-in surface ``name`` (see :func:`surface_names`): an :class:`ImplicitSurface`,
    or a :class:`~aspect_dist.surfaces.rational.RationalSurface` for those of :data:`RATIONAL_SURFACES`."""
    from .implicit import ImplicitSurface
    from .rational import RationalSurface

    if name in RATIONAL_SURFACES:
        return RationalSurface(*RATIONAL_SURFACES[name][0], name=name, seed=seed, symmetries=SYMMETRIES[name])
    if name not in SURFACES:
        raise InvalidInputError(f"surface: unknown example {name!r}; built-in: {', '.join(surface_names())}")
    F, box, _ = SURFACES[name]
    return ImplicitSurface(F, box=box, name=name, seed=seed, symmetries=SYMMETRIES[name])
