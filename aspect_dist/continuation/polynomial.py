"""Polynomial systems: construction from sympy or strings, validation, and compilation.

A :class:`PolynomialSystem` holds sympy expressions with their variables and optional
parameters.  :meth:`PolynomialSystem.compile` turns it into a :class:`~aspect_dist.continuation.evaluation.
CompiledSystem`: plain integer and complex arrays (picklable, msgpack-able) that evaluate the
equations and their Jacobian on a whole batch of points at once.
"""

from __future__ import annotations

import math
import re
from typing import Iterable, Sequence

import numpy as np
import sympy
from sympy.parsing.sympy_parser import convert_xor, parse_expr, rationalize, standard_transformations

from ..errors import SystemFormatError
from .evaluation import CompiledSystem

# ``^`` is a power, and a decimal literal is the rational it spells (``2.1`` is 21/10, ``1.5E-01``
# is 3/20), so that expanding a product of decimals leaves no round-off terms behind.
_TRANSFORMATIONS = standard_transformations + (convert_xor, rationalize)
# An identifier not preceded by a digit, a letter or a dot (so the E of 1.0E-01 is not one).
_IDENTIFIER = re.compile(r"(?<![\w.])([A-Za-z_]\w*)(\s*\()?")
# Names that keep their sympy meaning when they appear in a string.
_RESERVED = {"I": sympy.I, "pi": sympy.pi}
# Names of non-finite numbers (any case): read as such, so that validation refuses them.
_NON_FINITE = {"nan": sympy.nan, "inf": sympy.oo, "infinity": sympy.oo}


def symbol_names_in(text: str) -> list[str]:
    """Identifiers of ``text`` that are not function calls, in order of first appearance."""
    names: list[str] = []
    for match in _IDENTIFIER.finditer(text):
        name, call = match.group(1), match.group(2)
        if call is None and name not in _RESERVED and name.lower() not in _NON_FINITE and name not in names:
            names.append(name)
    return names


def parse_polynomial(text: str, *, label: str = "equation", imaginary_unit: Sequence[str] = ("I",)):
    """Parse one polynomial written as a string (``^`` and ``**`` both mean power).

    Numbers are exact: a decimal literal (``2.1``, ``0.5``, ``1.5E-01``) is read as the sympy
    Rational it spells, a factor of the imaginary unit (``1.5*I``) as an exact complex rational.
    Every identifier becomes a sympy Symbol, except the names in ``imaginary_unit`` (the
    imaginary unit) and ``pi``; a name followed by ``(`` stays a sympy function, so that
    ``sin(x)`` is read and later refused as non-polynomial rather than misread.

    Raises:
        SystemFormatError: the text is empty or is not a valid expression.
    """
    if not isinstance(text, str) or not text.strip():
        raise SystemFormatError(f"{label} is empty")
    local = {name: sympy.Symbol(name) for name in symbol_names_in(text)}
    local.update(_RESERVED)
    for match in _IDENTIFIER.finditer(text):
        if match.group(1).lower() in _NON_FINITE:
            local[match.group(1)] = _NON_FINITE[match.group(1).lower()]
    for unit in imaginary_unit:
        local[unit] = sympy.I
    try:
        return parse_expr(text, local_dict=local, transformations=_TRANSFORMATIONS, evaluate=True)
    except Exception as exc:  # SyntaxError, TypeError, ... and the tokenizer's own error types
        raise SystemFormatError(f"{label} is not a valid expression: {text.strip()!r}") from exc


def _as_symbols(names, what: str) -> tuple[sympy.Symbol, ...]:
    if names is None:
        return ()
    if isinstance(names, (str, sympy.Symbol)):
        names = [names]
    symbols = []
    for name in names:
        if isinstance(name, sympy.Symbol):
            symbols.append(name)
        elif isinstance(name, str) and re.fullmatch(r"[A-Za-z_]\w*", name.strip()):
            symbols.append(sympy.Symbol(name.strip()))
        else:
            raise SystemFormatError(f"{what}: {name!r} is not a valid symbol name")
    if len(set(symbols)) != len(symbols):
        raise SystemFormatError(f"{what}: a name is repeated in {[str(s) for s in symbols]}")
    return tuple(symbols)


def _natural_key(symbol: sympy.Symbol):
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", symbol.name)]


MAX_DEGREE = 10_000_000     # an equation of higher degree needs more start paths than any solve allows


def _used_symbols(expr) -> set:
    """The symbols ``expr`` depends on: a ``Poly``'s generators of positive degree in some
    term (and the symbols of its coefficients), an expression's free symbols."""
    if not isinstance(expr, sympy.Poly):
        return expr.free_symbols
    used = {g for g, degree in zip(expr.gens, expr.degree_list()) if degree > 0}
    return used | expr.free_symbols_in_domain


def complex_terms(p: sympy.Poly) -> list[tuple[tuple[int, ...], complex]]:
    """``p.terms()`` with each coefficient as a complex number, in the same order.  The
    integer, rational, real and complex domains' elements convert themselves, correctly
    rounded, where ``complex()`` of a sympy number is slower (it made a compile of a curve's
    critical system cost more than a slice's solve) and for a rational not always correctly
    rounded (``-1038/25`` gave ``-41.519999999999996``); any other domain goes through sympy."""
    domain = p.rep.dom
    if domain.is_ZZ or domain.is_QQ or domain.is_RR or domain.is_CC:
        return [(m, complex(c)) for m, c in p.rep.terms()]
    return [(m, complex(domain.to_sympy(c))) for m, c in p.rep.terms()]


def in_generators(p: sympy.Poly, gens) -> sympy.Poly:
    """``p`` as a polynomial in ``gens``, which hold its own generators in any order, and maybe
    more (term by term; ``sympy.Poly(p, *gens)`` goes through the expression)."""
    if tuple(p.gens) == tuple(gens):
        return p
    where = [list(gens).index(g) for g in p.gens]

    def moved(m):
        out = [0] * len(gens)
        for k, e in zip(where, m):
            out[k] = e
        return tuple(out)

    return sympy.Poly.from_dict({moved(m): c for m, c in p.as_dict(native=True).items()}, *gens, domain=p.domain)


def _sparse_degree(expanded, variables) -> int:
    """The total degree in ``variables`` of an expanded expression, read off its terms."""
    names = set(variables)
    degree = 0
    for term in sympy.Add.make_args(expanded):
        powers = term.as_powers_dict()
        degree = max(degree, sum(int(e) for b, e in powers.items() if b in names))
    return degree


class PolynomialSystem:
    """Polynomial equations ``P_i(x; p) = 0`` in variables ``x`` with optional parameters ``p``.

    Args:
        equations: sympy expressions, ``sympy.Poly`` objects or strings (a string may contain
            ``=``: ``"x^2 = 2"``).  A ``Poly`` is taken as it is, without expanding it again (the
            curve tracer's slice and critical systems are built from the curve's ``Poly``
            equations: expanding their expressions again costs more than the solve of a slice).
        variables: the unknowns, as names or Symbols.  When omitted they are every free symbol
            that is not a parameter: in order of first appearance for strings, in natural name
            order for sympy expressions.
        parameters: symbols the coefficients depend on (used by parameter homotopies).

    Raises:
        SystemFormatError: an equation is empty, malformed, not polynomial in the variables and
            parameters, uses an unknown symbol, is identically zero or has a coefficient that is
            not a finite number.
    """

    def __init__(self, equations: Iterable, variables=None, parameters=None):
        if isinstance(equations, (str, sympy.Expr)):
            equations = [equations]
        equations = list(equations)
        if not equations:
            raise SystemFormatError("equations: the system has no equations")
        self.parameters = _as_symbols(parameters, "parameters")
        exprs, appearance = [], []
        for i, eq in enumerate(equations):
            label = f"equation {i + 1}"
            if isinstance(eq, str):
                text = eq
                if text.count("=") == 1:
                    lhs, rhs = text.split("=")
                    text = f"({lhs}) - ({rhs})"
                expr = parse_polynomial(text, label=label)
                appearance += [n for n in symbol_names_in(text) if n not in appearance]
            elif isinstance(eq, sympy.Poly):
                expr = eq
            else:
                try:
                    expr = sympy.sympify(eq)
                except (sympy.SympifyError, TypeError) as exc:
                    raise SystemFormatError(f"{label} is not an expression: {eq!r}") from exc
                if isinstance(expr, sympy.Equality):
                    expr = expr.lhs - expr.rhs
            exprs.append(expr)
        free = set().union(*(_used_symbols(e) for e in exprs)) - set(self.parameters)
        if variables is None:
            by_name = {s.name: s for s in free}
            ordered = [by_name[n] for n in appearance if n in by_name]
            ordered += sorted(free - set(ordered), key=_natural_key)
            self.variables = tuple(ordered)
        else:
            self.variables = _as_symbols(variables, "variables")
        if not self.variables:
            raise SystemFormatError("variables: the system has no variables")
        overlap = set(self.variables) & set(self.parameters)
        if overlap:
            raise SystemFormatError(f"parameters: {sorted(map(str, overlap))} are also variables")
        self.equations = tuple(self._validated(i, e) for i, e in enumerate(exprs))

    def _validated(self, i: int, expr) -> sympy.Poly:
        label = f"equation {i + 1}"
        known = set(self.variables) | set(self.parameters)
        unknown = sorted(str(s) for s in _used_symbols(expr) - known)
        if unknown:
            raise SystemFormatError(f"{label} uses unknown symbol(s) {', '.join(unknown)}")
        gens = self.variables + self.parameters
        if isinstance(expr, sympy.Poly) and (not set(expr.gens) <= set(gens)
                                             or expr.free_symbols_in_domain & set(gens)):
            expr = expr.as_expr()        # other generators: through the expression
        if isinstance(expr, sympy.Poly):
            poly = in_generators(expr, gens)
            terms = complex_terms(poly)
            degree = max((sum(m[:len(self.variables)]) for m, _ in terms), default=0)
        else:
            if expr.has(sympy.nan, sympy.zoo, sympy.oo, -sympy.oo):
                raise SystemFormatError(f"{label} has a coefficient that is not a finite number")
            if not expr.is_polynomial(*gens):
                raise SystemFormatError(f"{label} is not polynomial in {', '.join(map(str, gens))}: {expr}")
            expanded = sympy.expand(expr)
            degree = _sparse_degree(expanded, self.variables)
            poly = None
        if degree > MAX_DEGREE:       # checked on the terms: a dense Poly of that degree is out of reach
            raise SystemFormatError(f"{label} has degree {degree}: a start system would need at least "
                                    f"{degree} paths, more than the {MAX_DEGREE} a solve may track")
        if poly is None:
            poly = sympy.Poly(expanded, *gens)
            terms = complex_terms(poly)
        for _, value in terms:
            if not (math.isfinite(value.real) and math.isfinite(value.imag)):
                raise SystemFormatError(f"{label} has a coefficient that is not a finite number: {value}")
        if poly.is_zero:
            raise SystemFormatError(f"{label} is identically zero")
        return poly

    @classmethod
    def from_polys(cls, polys: Sequence[sympy.Poly], variables, parameters=None) -> "PolynomialSystem":
        """The system of ``sympy.Poly`` equations whose generators are ``variables`` then
        ``parameters`` (built in a polynomial ring, as the event systems are: converting them to
        expressions and back costs more than building them).

        Raises:
            SystemFormatError: as for the constructor.
        """
        system = cls.__new__(cls)
        system.variables = _as_symbols(variables, "variables")
        system.parameters = _as_symbols(parameters, "parameters")
        gens = system.variables + system.parameters
        for i, poly in enumerate(polys):
            if tuple(poly.gens) != gens:
                raise SystemFormatError(f"equation {i + 1}: its generators {poly.gens} are not {gens}")
            if poly.is_zero:
                raise SystemFormatError(f"equation {i + 1} is identically zero")
            if not all(math.isfinite(abs(complex(c))) for c in poly.coeffs()):
                raise SystemFormatError(f"equation {i + 1} has a coefficient that is not a finite number")
        system.equations = tuple(polys)
        return system

    # -- shape ---------------------------------------------------------------------------------
    @property
    def n_equations(self) -> int:
        return len(self.equations)

    @property
    def n_variables(self) -> int:
        return len(self.variables)

    @property
    def variable_names(self) -> list[str]:
        return [s.name for s in self.variables]

    @property
    def parameter_names(self) -> list[str]:
        return [s.name for s in self.parameters]

    def degrees(self) -> list[int]:
        """Total degree of each equation in the variables (parameters do not count)."""
        n = self.n_variables
        return [max(sum(m[:n]) for m in p.monoms()) for p in self.equations]

    def multidegrees(self, groups: Sequence[Sequence[int]]) -> np.ndarray:
        """Degree of each equation in each group of variables: an ``(n_equations, n_groups)`` array."""
        out = np.zeros((self.n_equations, len(groups)), dtype=np.int64)
        for i, p in enumerate(self.equations):
            for g, group in enumerate(groups):
                out[i, g] = max(sum(m[j] for j in group) for m in p.monoms())
        return out

    def require_square(self) -> None:
        """Raise unless there are as many equations as variables, each involving some variable."""
        if self.n_equations != self.n_variables:
            raise SystemFormatError(
                f"system: {self.n_equations} equations in {self.n_variables} unknowns "
                f"({', '.join(self.variable_names)}); solve needs a square system")
        for i, d in enumerate(self.degrees()):
            if d == 0:
                raise SystemFormatError(f"equation {i + 1} does not involve any variable")

    def compile(self) -> CompiledSystem:
        """The numeric form: columns are the variables followed by the parameters."""
        exps, coefs, starts = [], [], [0]
        for p in self.equations:
            for monom, coeff in complex_terms(p):
                exps.append(monom)
                coefs.append(coeff)
            starts.append(len(coefs))
        return CompiledSystem(
            exponents=np.array(exps, dtype=np.int64).reshape(len(coefs), -1),
            coefficients=np.array(coefs, dtype=np.complex128),
            equation_starts=np.array(starts, dtype=np.int64),
            n_variables=self.n_variables,
        )

    def __repr__(self) -> str:
        eqs = ", ".join(str(p.as_expr()) for p in self.equations)
        return f"PolynomialSystem([{eqs}], variables={self.variable_names}, parameters={self.parameter_names})"

