"""Curve tracing: topology of known curves, coverage by independent samples, residuals, errors."""

import math
import subprocess
import sys

import numpy as np
import pytest

import aspect_dist as ad
from aspect_dist import InvalidInputError, SystemFormatError
from aspect_dist.cli import main
from aspect_dist.curves.trace import trace_curve

from helpers import distance_to_polylines, tool

R, r = 2.0, 1.0
TORUS = f"(x^2+y^2+z^2+{R * R - r * r})^2 - {4 * R * R}*(x^2+y^2)"
VILLARCEAU = f"z - {r / math.sqrt(R * R - r * r)!r}*x"   # a plane through the centre, bitangent to the torus

CURVES = {
    # name: (equations, variables, box, node kinds with degrees, arcs, components)
    "circle": (["x^2 + y^2 - 1"], "xy", 2, {("critical", 2): 2}, 2, 1),
    "two ellipses": (["((x-2)^2 + 4*y^2 - 1)*((x+2)^2 + 4*y^2 - 1)"], "xy", 4, {("critical", 2): 4}, 4, 2),
    "lemniscate": (["(x^2+y^2)^2 - x^2 + y^2"], "xy", 2, {("critical", 2): 2, ("singular", 4): 1}, 4, 1),
    "cuspidal cubic": (["y^2 - x^3"], "xy", 1, {("singular", 2): 1, ("boundary", 1): 2}, 2, 1),
    "vertical inflection": (["x - y^3"], "xy", 1, {("critical", 2): 1, ("boundary", 1): 2}, 2, 1),
    "sphere and plane": (["x^2+y^2+z^2-1", "x+y+z-0.5"], "xyz", 2, {("critical", 2): 2}, 2, 1),
    "viviani": (["x^2+y^2+z^2-4", "(x-1)^2+y^2-1"], "xyz", 3, {("critical", 2): 2, ("singular", 4): 1}, 4, 1),
    "torus through its axis": ([TORUS, "y"], "xyz", 4, {("critical", 2): 4}, 4, 2),
    "villarceau circles": ([TORUS, VILLARCEAU], "xyz", 4, {("critical", 2): 4, ("singular", 4): 2}, 8, 1),
}


def _summary(graph):
    counts = {}
    for node, degree in zip(graph.nodes, graph.degrees()):
        counts[(node.kind, degree)] = counts.get((node.kind, degree), 0) + 1
    return counts


@pytest.fixture(scope="module")
def graphs():
    return {name: trace_curve(eqs, list(v), (-b, b)) for name, (eqs, v, b, *_) in CURVES.items()}


@pytest.mark.parametrize("name", list(CURVES))
def test_topology(graphs, name):
    _, _, _, nodes, n_arcs, components = CURVES[name]
    g = graphs[name]
    assert _summary(g) == nodes
    assert len(g.arcs) == n_arcs and g.n_components == components


def test_special_points_are_where_they_should_be(graphs):
    lemniscate = graphs["lemniscate"]
    (origin,) = [n.point for n in lemniscate.nodes if n.kind == "singular"]
    assert np.abs(origin).max() < 1e-6
    assert sorted(round(n.point[0], 6) for n in lemniscate.nodes if n.kind == "critical") == [-1.0, 1.0]
    (viviani,) = [n.point for n in graphs["viviani"].nodes if n.kind == "singular"]
    assert np.allclose(viviani, [2, 0, 0], atol=1e-6)
    crossings = sorted(n.point.tolist() for n in graphs["villarceau circles"].nodes if n.kind == "singular")
    assert np.allclose(crossings, [[-1.5, 0, -math.sqrt(3) / 2], [1.5, 0, math.sqrt(3) / 2]], atol=1e-6)


@pytest.mark.parametrize("name", ["circle", "lemniscate", "two ellipses", "viviani", "villarceau circles"])
def test_independent_samples_lie_on_the_traced_polylines(graphs, name):
    eqs, v, b, *_ = CURVES[name]
    rng = np.random.default_rng(7)
    samples = []
    for _ in range(30):                       # the curve cut by random hyperplanes a . X = c
        a = rng.normal(size=len(v))
        c = rng.uniform(-0.5, 0.5)
        plane = " + ".join(f"({float(ai)!r})*{x}" for ai, x in zip(a, v)) + f" - ({float(c)!r})"
        result = ad.solve(ad.PolynomialSystem(eqs + [plane], variables=list(v)))
        samples += [x for x in result.real_solutions() if np.abs(x).max() <= b]
    samples = np.array(samples)
    assert len(samples) >= 20
    assert distance_to_polylines(samples, [a.points for a in graphs[name].arcs]).max() < 0.02 * b


@pytest.mark.parametrize("name", list(CURVES))
def test_polyline_vertices_satisfy_the_equations(graphs, name):
    eqs, v, *_ = CURVES[name]
    system = ad.PolynomialSystem(eqs, variables=list(v)).compile()
    F, _ = system.evaluate(graphs[name].points().astype(np.complex128))
    assert np.abs(F).max() < 1e-8


def test_json_contract(graphs, tmp_path, capsys):
    out = tmp_path / "lemniscate.json"
    assert main(["curve", "(x^2+y^2)^2 - x^2 + y^2", "--vars", "x,y", "--box", "-2", "2", "--json", str(out)]) == 0
    assert "singular of degree 4" in capsys.readouterr().out
    import json
    doc = json.loads(out.read_text())
    assert doc["variables"] == ["x", "y"] and doc["components"] == 1
    assert {n["kind"] for n in doc["nodes"]} == {"critical", "singular"}
    assert all(len(a["nodes"]) == 2 and len(a["points"]) > 10 for a in doc["arcs"])
    assert doc == json.loads(graphs["lemniscate"].to_json())


@pytest.mark.mpi
def test_same_graph_under_mpi(graphs, tmp_path):
    out = tmp_path / "viviani.json"
    cmd = [tool("mpiexec"), "-n", "3", sys.executable, "-m", "aspect_dist", "curve", "x^2+y^2+z^2-4",
           "(x-1)^2+y^2-1", "--vars", "x,y,z", "--box", "-3", "3", "--backend", "mpi", "--json", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert out.read_text().strip() == graphs["viviani"].to_json()


@pytest.mark.dask
def test_same_graph_on_a_dask_cluster(graphs, dask_cluster):
    address, _, _ = dask_cluster
    g = trace_curve(["(x^2+y^2)^2 - x^2 + y^2"], ["x", "y"], (-2, 2), backend="dask", scheduler=address)
    assert g.to_json() == graphs["lemniscate"].to_json()


@pytest.mark.parametrize("kwargs, error, message", [
    (dict(equations=["x^2 + y^2 - 1"], variables=["x", "y", "z"], box=(-2, 2)), InvalidInputError, r"n \+ 1 unknowns"),
    (dict(equations=["x - y", "x + y"], variables=["x", "y"], box=(-2, 2)), InvalidInputError, r"n \+ 1 unknowns"),
    (dict(equations=["x^2 + y^2 - 1"], variables=["x", "y"], box=(2, -2)), InvalidInputError, "box"),
    (dict(equations=["x^2 + y^2 - 1"], variables=["x", "y"], box=(1, 1)), InvalidInputError, "box"),
    (dict(equations=["x^2 + y^2 - 1"], variables=["x", "y"], box=("a", 1)), InvalidInputError, "box"),
    (dict(equations=["sin(x) - y"], variables=["x", "y"], box=(-2, 2)), SystemFormatError, "not polynomial"),
    (dict(equations=["x - y"], variables=["x", "y"], box=(-2, 2), direction="w"), InvalidInputError, "direction"),
])
def test_bad_input(kwargs, error, message):
    with pytest.raises(error, match=message):
        trace_curve(**kwargs)


@pytest.mark.dask
def test_same_graph_on_a_local_cluster_started_for_the_trace(graphs):
    g = trace_curve(["(x^2+y^2)^2 - x^2 + y^2"], ["x", "y"], (-2, 2), backend="dask", workers=2)
    assert g.to_json() == graphs["lemniscate"].to_json()


def test_sampled_critical_points_find_a_loop_between_the_slices():
    """A loop 0.02 wide in the sweep coordinate, between two of the 25 slices of [-2, 2]: found by
    the slices in the other variables, with the same critical points as the exact solve."""
    equations = ["10000*(x - 0.06)^2 + y^2 - 1", "z - y/3"]
    exact = trace_curve(equations, ["x", "y", "z"], (-2, 2), faces=[])
    sampled = trace_curve(equations, ["x", "y", "z"], (-2, 2), faces=[], critical="sampled")
    assert exact.n_components == sampled.n_components == 1
    assert sorted(n.point[0] for n in sampled.nodes) == pytest.approx([0.05, 0.07], abs=1e-9)
    assert sampled.stats["critical_points"] == exact.stats["critical_points"] == 2
