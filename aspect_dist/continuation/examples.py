"""Built-in polynomial systems, by name: the benchmark systems of the literature (PHCpack files in
:mod:`aspect_dist.continuation.systems`)."""

from __future__ import annotations

from importlib import resources

from ..errors import InvalidInputError
from .phc import parse_phc
from .polynomial import PolynomialSystem

SYSTEMS_PACKAGE = "aspect_dist.continuation.systems"


def example_names() -> list[str]:
    """Names of the built-in polynomial systems (``cyclic5``, ``katsura5``, ...)."""
    return sorted(p.name[:-4] for p in resources.files(SYSTEMS_PACKAGE).iterdir() if p.name.endswith(".phc"))


def example_system(name: str) -> PolynomialSystem:
    """The built-in system ``name`` (see :func:`example_names`)."""
    if name not in example_names():
        raise InvalidInputError(f"example: unknown system {name!r}; built-in: {', '.join(example_names())}")
    text = resources.files(SYSTEMS_PACKAGE).joinpath(f"{name}.phc").read_text()
    return parse_phc(text, source=name)
