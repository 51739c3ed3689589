"""Built-in examples, by name: the benchmark systems of the literature and the surfaces."""

from __future__ import annotations

from importlib import resources

from .errors import InvalidInputError
from .phc import parse_phc
from .polynomial import PolynomialSystem

SYSTEMS_PACKAGE = "aspect_dist.data.systems"


def example_names() -> list[str]:
    """Names of the built-in polynomial systems (``cyclic5``, ``katsura5``, ...)."""
    return sorted(p.name[:-4] for p in resources.files(SYSTEMS_PACKAGE).iterdir() if p.name.endswith(".phc"))


def example_system(name: str) -> PolynomialSystem:
    """The built-in system ``name`` (see :func:`example_names`)."""
    if name not in example_names():
        raise InvalidInputError(f"example: unknown system {name!r}; built-in: {', '.join(example_names())}")
    text = resources.files(SYSTEMS_PACKAGE).joinpath(f"{name}.phc").read_text()
    return parse_phc(text, source=name)


# Built-in surfaces: name -> (F(x, y, z), box or None (proved bounded), description)
SURFACES = {
    "ellipsoid": ("x**2 + y**2/4 + z**2/9 - 1", None, "the ellipsoid with semi-axes 1, 2, 3: convex, no event"),
    "torus": ("(x**2 + y**2 + z**2 + 3)**2 - 16*(x**2 + y**2)", None,
              "the torus of revolution about z with radii R = 2, r = 1"),
    "peanut": ("(x**2 + y**2 + z**2)**2 + 2*(x**2 + y**2) - 2*z**2 + 1 - 1.2**4", None,
               "Cassini's oval of foci (0, 0, ±1) and product 1.2^2 turned about z: a quartic of revolution "
               "with a waist"),
    "menn": ("z - y**4 - x*y**2 + x**2", ((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5)),
             "Menn's surface z = y^4 + x y^2 - x^2 near the origin (Rieger 1992): parabolic x + 7y^2 = 0"),
}


def surface_names() -> list[str]:
    """Names of the built-in surfaces."""
    return sorted(SURFACES)


def example_surface(name: str, seed: int = 0):
    """The built-in surface ``name`` (see :func:`surface_names`) as an :class:`ImplicitSurface`."""
    from .surfaces import ImplicitSurface

    if name not in SURFACES:
        raise InvalidInputError(f"surface: unknown example {name!r}; built-in: {', '.join(surface_names())}")
    F, box, _ = SURFACES[name]
    return ImplicitSurface(F, box=box, name=name, seed=seed)
