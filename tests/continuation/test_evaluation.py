import pickle

import numpy as np
import sympy

from aspect_dist import CompiledSystem, PolynomialSystem
from aspect_dist.continuation.evaluation import evaluate_numpy

from helpers import random_dense_system


def _points(rng, B, m):
    return rng.normal(size=(B, m)) + 1j * rng.normal(size=(B, m))


def test_kernel_matches_sympy_values_and_derivatives():
    x, y, z = sympy.symbols("x y z")
    eqs = [x**3 * y - 2 * z + 1, (1 + 2j) * x * y * z**2 - y**4, z**5 - x]
    s = PolynomialSystem(eqs, variables=[x, y, z])
    F, J = s.compile().evaluate(np.array([[0.3 + 0.1j, -1.2, 0.5j]]))
    point = {x: 0.3 + 0.1j, y: -1.2, z: 0.5j}
    for i, e in enumerate(eqs):
        assert abs(F[0, i] - complex(e.subs(point))) < 1e-13
        for j, v in enumerate((x, y, z)):
            assert abs(J[0, i, j] - complex(sympy.diff(e, v).subs(point))) < 1e-13


def test_kernel_matches_numpy_reference_on_a_batch():
    eqs, xs = random_dense_system(4, 3, seed=1)
    c = PolynomialSystem(eqs, variables=xs).compile()
    Y = _points(np.random.default_rng(0), 50, 4)
    F, J = c.evaluate(Y)
    F2, J2 = evaluate_numpy(c, Y)
    assert np.allclose(F, F2, rtol=1e-12, atol=1e-12) and np.allclose(J, J2, rtol=1e-12, atol=1e-12)


def test_derivative_is_exact_at_zero_coordinates():
    c = PolynomialSystem(["x^3*y + x*y^2"]).compile()
    _, J = c.evaluate(np.array([[0.0, 2.0]]))
    assert J[0, 0].tolist() == [4.0, 0.0]      # d/dx = 3x^2 y + y^2, d/dy = x^3 + 2xy


def test_homogenize_is_x0_to_the_degree_times_f_of_x_over_x0():
    s = PolynomialSystem(["x^2*y - 3*x + 1", "y^2 + x"])
    c, h = s.compile(), s.compile().homogenize([[0, 1]])
    X = _points(np.random.default_rng(2), 5, 3)
    F, _ = c.evaluate(X[:, :2] / X[:, 2:])
    Fh, _ = h.evaluate(X)
    assert np.allclose(Fh, F * X[:, 2:] ** np.array([3, 2]))


def test_substitute_parameters():
    s = PolynomialSystem(["x^2 + a*x + b"], parameters=["a", "b"])
    c = s.compile().substitute([1, 2], [2.0, -3.0])
    F, _ = c.evaluate(np.array([[1.0], [-3.0]]))
    assert np.allclose(F, 0)


def test_compiled_system_pickles_and_packs():
    c = PolynomialSystem(["x^2*y - 1", "y - x"]).compile()
    Y = np.array([[1.0 + 1j, 2.0]])
    for copy in (pickle.loads(pickle.dumps(c)), CompiledSystem.from_dict(c.to_dict())):
        assert np.array_equal(copy.evaluate(Y)[0], c.evaluate(Y)[0])
