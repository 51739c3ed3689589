"""PHCpack's plain-text format for polynomial systems.

The first line holds the number of equations, optionally followed by the number of unknowns;
then come the polynomials, each ended by ``;`` and possibly spread over several lines, with
``^`` or ``**`` for powers and ``i`` or ``I`` for the imaginary unit.  Anything after the last
polynomial (PHCpack appends ``THE SOLUTIONS`` to its output) is ignored.  Variables are ordered
by first appearance, as PHCpack orders them.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import SystemFormatError
from .polynomial import PolynomialSystem, parse_polynomial, symbol_names_in


def parse_phc(text: str, source: str = "input") -> PolynomialSystem:
    """Read a system from PHCpack-format text.

    Raises:
        SystemFormatError: empty input, a bad header, too few polynomials, a malformed
            polynomial, or an unknown count that does not match the variables used.
    """
    stripped = text.strip()
    if not stripped:
        raise SystemFormatError(f"{source}: the file is empty")
    header, _, body = stripped.partition("\n")
    fields = header.split()
    if not 1 <= len(fields) <= 2 or not all(f.isdigit() for f in fields):
        raise SystemFormatError(f"{source}: the first line must hold the number of equations "
                                f"(and optionally of unknowns), got {header.strip()!r}")
    n_eq = int(fields[0])
    n_unknowns = int(fields[1]) if len(fields) == 2 else n_eq
    if n_eq < 1:
        raise SystemFormatError(f"{source}: the number of equations must be at least 1")
    pieces = body.split(";")
    if len(pieces) <= n_eq or any(not p.strip() for p in pieces[:n_eq]):
        found = sum(1 for p in pieces[:-1] if p.strip())
        raise SystemFormatError(f"{source}: expected {n_eq} polynomials ended by ';', found {found}")
    exprs = [parse_polynomial(" ".join(p.split()), label=f"{source}: polynomial {i + 1}",
                              imaginary_unit=("i", "I"))
             for i, p in enumerate(pieces[:n_eq])]
    names: list[str] = []
    for p in pieces[:n_eq]:
        names += [n for n in symbol_names_in(p) if n not in names and n not in ("i", "I")]
    if len(names) != n_unknowns:
        raise SystemFormatError(f"{source}: the header declares {n_unknowns} unknowns but the "
                                f"polynomials use {len(names)} ({', '.join(names)})")
    return PolynomialSystem(exprs, variables=names)


def read_phc(path) -> PolynomialSystem:
    """Read a PHCpack-format file (see :func:`parse_phc`)."""
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise SystemFormatError(f"{path}: cannot read the file ({exc.__class__.__name__}: {exc})") from exc
    return parse_phc(text, source=str(path))


def write_phc(system: PolynomialSystem) -> str:
    """The system in PHCpack format (for running ``phc -b`` on the same system)."""
    lines = [f"{system.n_equations} {system.n_variables}"]
    for p in system.equations:
        lines.append(" " + re.sub(r"\bI\b", "i", str(p.as_expr()).replace("**", "^")) + ";")
    return "\n".join(lines) + "\n"


def as_system(system, variables=None, parameters=None) -> PolynomialSystem:
    """Accept a :class:`PolynomialSystem`, a list of expressions/strings, or a PHCpack file path."""
    if isinstance(system, PolynomialSystem):
        return system
    if isinstance(system, Path):
        return read_phc(system)
    return PolynomialSystem(system, variables=variables, parameters=parameters)
