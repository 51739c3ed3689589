import numpy as np
import pytest
import sympy

from aspect_dist import PolynomialSystem, SystemFormatError, parse_phc, solve
from aspect_dist.continuation.polynomial import parse_polynomial


def test_strings_and_sympy_give_the_same_system():
    x, y = sympy.symbols("x y")
    a = PolynomialSystem(["x^2 + 2*x*y - 1", "y**3 = x"])
    b = PolynomialSystem([x**2 + 2 * x * y - 1, sympy.Eq(y**3, x)])
    assert a.variable_names == ["x", "y"] and b.variable_names == ["x", "y"]
    assert [p.as_expr() for p in a.equations] == [p.as_expr() for p in b.equations]
    assert a.degrees() == [2, 3]


def test_variable_order_is_first_appearance_for_strings():
    s = PolynomialSystem(["z + b*a", "a - 1", "z*b"])
    assert s.variable_names == ["z", "b", "a"]


def test_scientific_notation_and_imaginary_unit():
    s = PolynomialSystem(["1.5E-01*x + 2e3*I*y", "x - y"])
    assert s.variable_names == ["x", "y"]
    c = s.compile()
    assert sorted(c.coefficients.tolist(), key=lambda z: (z.real, z.imag)) == [-1, 2000j, 0.15, 1]


def test_parameters_are_not_variables():
    s = PolynomialSystem(["x^2 + a*x + b"], parameters=["a", "b"])
    assert s.variable_names == ["x"] and s.parameter_names == ["a", "b"]
    assert s.compile().n_columns == 3


def test_multidegrees():
    s = PolynomialSystem(["x*y + x + 1", "x^2*y^3 + y"])
    assert s.multidegrees([[0], [1]]).tolist() == [[1, 1], [2, 3]]


@pytest.mark.parametrize("equations, message", [
    (["sin(x) + y", "y"], "not polynomial"),
    (["1/x + y", "y"], "not polynomial"),
    (["x + y", "x - z"], None),
    (["x*y + nan", "x"], "not a finite number"),
    (["x*y + 1", "Inf*x"], "not a finite number"),
    (["", "x"], "empty"),
    (["x +* y", "x"], "not a valid expression"),
    (["x - x", "x"], "identically zero"),
])
def test_bad_equations_are_refused_with_a_clear_message(equations, message):
    if message is None:        # three variables are fine for a system, not for solve
        s = PolynomialSystem(equations)
        with pytest.raises(SystemFormatError, match="2 equations in 3 unknowns"):
            s.require_square()
        return
    with pytest.raises(SystemFormatError, match=message):
        PolynomialSystem(equations)


def test_nan_coefficient_is_refused():
    x = sympy.Symbol("x")
    with pytest.raises(SystemFormatError, match="finite"):
        PolynomialSystem([x + sympy.Float("nan")], variables=["x"])
    with pytest.raises(SystemFormatError, match="finite"):
        PolynomialSystem([x + float("inf")], variables=["x"])


def test_unknown_symbol_with_explicit_variables():
    with pytest.raises(SystemFormatError, match="unknown symbol.*z"):
        PolynomialSystem(["x + z", "y"], variables=["x", "y"])


def test_constant_equation_is_refused_by_solve():
    s = PolynomialSystem(["x + y", "3"], variables=["x", "y"])
    with pytest.raises(SystemFormatError, match="does not involve any variable"):
        s.require_square()


def test_decimal_literals_are_exact_rationals():
    x, y = sympy.symbols("x y")
    expr = sympy.expand(parse_polynomial("(x+2.1)**2*(y-0.3)"))
    R = sympy.Rational
    exact = sympy.expand((x + R(21, 10))**2 * (y - R(3, 10)))
    assert expr == exact
    coeffs = sympy.Poly(expr, x, y).coeffs()
    assert all(isinstance(c, sympy.Rational) for c in coeffs)
    assert sorted(coeffs) == sorted([R(1), R(-3, 10), R(21, 5), R(-63, 50), R(441, 100), R(-1323, 1000)])


@pytest.mark.parametrize("text, value", [
    ("1.5E-01", sympy.Rational(3, 20)), ("2e3", 2000), ("-.5", sympy.Rational(-1, 2)),
    ("1.5*I", sympy.Rational(3, 2) * sympy.I), ("1.2^4", sympy.Rational(1296, 625)),
])
def test_numbers_in_strings_are_exact(text, value):
    assert parse_polynomial(text) == value


def test_a_phc_file_with_decimals_is_exact_and_solves():
    s = parse_phc("2\n x^2 - 0.25;\n y - 1.5*i*x;\n")
    assert s.equations[0].as_expr() == sympy.Symbol("x")**2 - sympy.Rational(1, 4)
    assert s.equations[1].coeffs() == [-sympy.Rational(3, 2) * sympy.I, 1]
    X = solve(s, seed=0).solutions()
    X = X[np.argsort(X[:, 0].real)]
    assert np.allclose(X, [[-0.5, -0.75j], [0.5, 0.75j]], atol=1e-12)


def test_poly_equations_are_taken_as_they_are():
    """A ``sympy.Poly`` gives the system its expression gives, whatever its generators' order or
    number, and is refused as an expression would be."""
    x, y, a, z = sympy.symbols("x y a z")
    expr = 1.5 * x**2 * y - a * y + 3
    by_expr = PolynomialSystem([expr, x - y], variables=[x, y], parameters=[a])
    for gens in [(x, y, a), (x, y), (a, y, x)]:
        poly = sympy.Poly(expr, *gens, domain="RR") if a in gens else sympy.Poly(expr, *gens)
        by_poly = PolynomialSystem([poly, x - y], variables=[x, y], parameters=[a])
        assert by_poly.equations == by_expr.equations
        assert by_poly.compile().to_dict() == by_expr.compile().to_dict()
    with pytest.raises(SystemFormatError, match="unknown symbol"):
        PolynomialSystem([sympy.Poly(x + z, x, z)], variables=[x])
    with pytest.raises(SystemFormatError, match="identically zero"):
        PolynomialSystem([sympy.Poly(0, x, y)], variables=[x, y])
    assert PolynomialSystem([sympy.Poly(x + 1, x, z)]).variables == (x,)   # z: a generator of degree 0
