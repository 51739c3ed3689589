"""The aspect graph end to end (steps 1–4) on the built-in examples, checked against closed forms
for the torus and, for every example, against views sampled at random."""

import json
import subprocess
import sys

import numpy as np
import pytest

from aspect_dist import InvalidInputError
from aspect_dist.graph import checks
from aspect_dist.graph.aspect_graph import AspectGraph, aspect_graph
from aspect_dist.graph.contour import aspects_at
from aspect_dist.surfaces.examples import example_surface

from helpers import tool
from raster import raster_counts

EXAMPLES = ["ellipsoid", "torus", "dimpled"]     # the bean and the squash: benchmarks/check_views.py
FAR = np.radians(2.0)      # views closer than this to an event curve are not compared


def latitude(V) -> float:
    return float(np.degrees(np.arcsin(np.clip(V[2], -1, 1))))


def test_ellipsoid_one_region(graphs):
    g = graphs("ellipsoid")
    assert len(g.regions) == 1 and g.edges == [] and g.events == []
    assert g.regions[0].area == pytest.approx(4 * np.pi)
    a = g.regions[0].aspect_dict()
    assert (a["cusps"], a["t_junctions"], a["image"]) == (0, 0, {"components": 1, "holes": 0})


# The torus (R = 2, r = 1) has its event curves on circles of latitude: the equator (the
# parabolic circles, which are flecnodal too, seen along their tangents), ±45° (swallowtails at
# the inner equator's asymptotic directions) and ±30° (tangent crossings: the lines tangent to
# both meridian circles across the hole).  Nothing hides them (the tangent crossings' segment
# passes through the hole), so the opaque and the transparent torus both have the 6 bands of
# Rieger (1992).  Transparent: a ring (0 cusps, 0 crossings) above 45°, two swallowtails (4
# cusps, 2 crossings) down to 30° where the hole closes, 4 cusps without crossing below.
BANDS = [(-90, -45), (-45, -30), (-30, 0), (0, 30), (30, 45), (45, 90)]
TRANSPARENT = [(0, 0, 1), (4, 2, 1), (4, 0, 0), (4, 0, 0), (4, 2, 1), (0, 0, 1)]
OPAQUE = [(0, 0, 1), (2, 2, 1), (2, 0, 0), (2, 0, 0), (2, 2, 1), (0, 0, 1)]


@pytest.mark.parametrize("opaque, expected", [pytest.param(False, TRANSPARENT, marks=pytest.mark.slow),
                                               (True, OPAQUE)])
def test_torus_bands(graphs, opaque, expected):
    g = graphs("torus", opaque)
    assert len(g.regions) == 6
    by_band = {}
    for r in g.regions:
        lat = latitude(r.sample_view)
        (band,) = [k for k, (a, b) in enumerate(BANDS) if a < lat < b]
        by_band[band] = r
    assert sorted(by_band) == list(range(6))
    for k, (a, b) in enumerate(BANDS):
        r = by_band[k]
        assert r.area == pytest.approx(2 * np.pi * (np.sin(np.radians(b)) - np.sin(np.radians(a))), rel=1e-3)
        aspect = r.aspect_dict()
        assert (aspect["cusps"], aspect["t_junctions"], aspect["image"]["holes"]) == expected[k]
    chain = {tuple(sorted((by_band[k].id, by_band[k + 1].id))) for k in range(5)}
    assert {tuple(sorted(e[:2])) for e in g.edges} == chain
    kinds = {}
    for i, j, kind in g.edges:
        kinds.setdefault(tuple(sorted((i, j))), set()).add(kind)
    assert kinds[tuple(sorted((by_band[1].id, by_band[2].id)))] == {"tangent_crossing"}
    assert kinds[tuple(sorted((by_band[0].id, by_band[1].id)))] == {"swallowtail"}
    assert kinds[tuple(sorted((by_band[2].id, by_band[3].id)))] & {"lip", "beak_to_beak"}


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in EXAMPLES if n != "torus"])
def test_view_sampling(graphs, name):
    """The regions' areas sum to 4π, the graph passes its checks, and 48 random views: each
    located in a region; away from the event curves the aspect seen from the view is its
    region's, and its cusps, T-junctions, components and holes are those counted on a ray-cast
    raster at every 8th of them.  (The torus's graph is sampled at 96 views through the
    rational torus, whose graph test_rational finds equal to it; every built-in at 200 views
    against the raster in benchmarks/check_views.py.)"""
    g = graphs(name)
    assert sum(r.area for r in g.regions) == pytest.approx(4 * np.pi, abs=1e-6)
    assert g.checks["passed"], checks.failures(g.checks)
    surface = example_surface(name)
    rng = np.random.default_rng(2026)
    views = rng.normal(size=(48, 3))
    views /= np.linalg.norm(views, axis=1, keepdims=True)
    regions = [g.locate(V) for V in views]
    assert all(0 <= r < len(g.regions) for r in regions)
    if g.boundaries:
        curve = np.concatenate([b for b, _ in g.boundaries])
        distance = np.arccos(np.clip(views @ curve.T, -1, 1)).min(axis=1)
    else:
        distance = np.full(len(views), np.pi)
    far = distance > FAR
    assert far.sum() >= 28
    aspects = aspects_at(surface, views[far], backend="processes", workers=2)
    regions = np.array(regions)[far]
    for V, r, a in zip(views[far], regions, aspects):
        expected = g.regions[r].aspect_dict()
        assert a.key == expected["key"], f"view {V.tolist()} in region {r}"
    for V, a in list(zip(views[far], aspects))[::8]:
        focus = np.vstack([a.cusp_points, a.junction_points])
        assert raster_counts(surface, V, focus=focus) == (a.cusps, a.t_junctions, a.components, a.holes), \
            f"view {V.tolist()}"


def test_the_torus_areas_sum_to_the_sphere(graphs):
    """(Every sampled example's areas are summed in test_view_sampling.)"""
    assert sum(r.area for r in graphs("torus").regions) == pytest.approx(4 * np.pi, abs=1e-6)


def test_json_graphml_and_locate_round_trip(graphs, tmp_path):
    import networkx as nx

    g = graphs("torus")
    json_path, graphml_path = g.write(tmp_path)
    doc = json.loads(json_path.read_text())
    assert doc["opaque"] is True and len(doc["regions"]) == 6
    assert set(doc["regions"][0]) >= {"id", "sample_view", "area", "aspect"}
    assert set(doc["regions"][0]["aspect"]) == {"key", "cusps", "t_junctions", "image", "visibility"}
    assert doc["checks"]["passed"]
    assert {e["event"] for e in doc["edges"]} <= {"lip", "beak_to_beak", "swallowtail", "tangent_crossing"}
    assert {e["kind"] for e in doc["events"]} >= {"swallowtail", "tangent_crossing"}
    back = AspectGraph.read(json_path)
    assert back.checks == doc["checks"]
    run = doc["run"]            # its steps' tasks (the events were traced apart, before)
    assert (run["backend"], run["workers"]) == ("processes", 2) and run["tasks"] >= run["batches"] > 0
    assert run["task_seconds"] > 0 and back.run == run
    rng = np.random.default_rng(5)
    for V in rng.normal(size=(50, 3)):
        assert back.locate(V) == g.locate(V)
    G = nx.read_graphml(graphml_path)
    assert G.number_of_nodes() == 6 and G.number_of_edges() == len(g.edges)


def test_unreadable_graph_files(tmp_path):
    with pytest.raises(InvalidInputError, match="graph: cannot read"):
        AspectGraph.read(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(InvalidInputError, match="graph: .*not valid JSON"):
        AspectGraph.read(tmp_path / "bad.json")
    (tmp_path / "other.json").write_text('{"regions": 3}')
    with pytest.raises(InvalidInputError, match="graph: .*not an aspect graph"):
        AspectGraph.read(tmp_path / "other.json")


def test_a_surface_that_reaches_its_box_bounds_no_solid():
    from aspect_dist import ImplicitSurface

    with pytest.raises(InvalidInputError, match=r"surface: F = 0 reaches the face of its box at \(-0.5, -0.5, "):
        aspect_graph(example_surface("menn"))
    # a compact circle inside a face is found too, not only the crossings of its edges
    slab = ImplicitSurface("x**2 + y**2 + z**2 - 1", box=((0.5, -2, -2), (0.6, 2, 2)))
    assert slab.box_point()[0] == 0.5
    assert ImplicitSurface("x**2 + y**2 + z**2 - 1", box=(-1.5, 1.5)).box_point() is None


@pytest.mark.dask
def test_dask_agrees(graphs):
    """Steps 2–4 on dask (2 workers) give the serial graph."""
    reference = graphs("torus")
    surface = example_surface("torus")
    dask = aspect_graph(surface, events=reference.events, backend="dask", workers=2)
    assert dask.to_dict()["regions"] == reference.to_dict()["regions"]


@pytest.mark.mpi
def test_mpiexec_agrees(graphs, tmp_path):
    """Steps 2–4 under ``mpiexec -n 3`` give the serial graph."""
    reference = graphs("torus")
    events = tmp_path / "events.json"
    events.write_text(json.dumps({"events": [e.to_dict() for e in reference.events]}))
    out = tmp_path / "mpi"
    run = subprocess.run([tool("mpiexec"), "-n", "3", sys.executable, "-m", "aspect_dist", "graph", "torus",
                          "--events", str(events), "--backend", "mpi", "--out", str(out)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert json.loads((out / "aspect_graph.json").read_text())["regions"] == reference.to_dict()["regions"]
    assert (out / "regions.png").stat().st_size > 10000 and (out / "aspects.png").stat().st_size > 10000
    assert (out / "aspect_graph.html").stat().st_size > 10000


def test_cli_graph_aspect_locate(tmp_path):
    run = subprocess.run([sys.executable, "-m", "aspect_dist", "graph", "ellipsoid", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "1 regions" in run.stdout and "checks passed" in run.stdout
    completeness = json.loads((tmp_path / "aspect_graph.json").read_text())["completeness"]
    assert completeness["critical_points"] == "sampled" and completeness["uncertified_points"] == 0
    for name in ("aspect_graph.json", "aspect_graph.graphml", "surface.png", "regions.png", "aspects.png",
                 "aspect_graph.html"):
        assert (tmp_path / name).exists()
    locate = subprocess.run([sys.executable, "-m", "aspect_dist", "locate", str(tmp_path / "aspect_graph.json"),
                             "0", "0", "1"], capture_output=True, text=True, timeout=120)
    assert locate.returncode == 0 and locate.stdout.strip() == "0"
    printed = subprocess.run([sys.executable, "-m", "aspect_dist", "locate", str(tmp_path / "aspect_graph.json"),
                              "-5.2e-07", "-1E+00", "-.5"], capture_output=True, text=True, timeout=120)
    assert printed.returncode == 0 and printed.stdout.strip() == "0", printed.stderr
    aspect = subprocess.run([sys.executable, "-m", "aspect_dist", "aspect", "ellipsoid", "--view", "0", "1", "1"],
                            capture_output=True, text=True, timeout=120)
    assert json.loads(aspect.stdout)["image"] == {"components": 1, "holes": 0}


def test_cli_graph_failing_a_check_exits_1_and_writes_it(tmp_path, monkeypatch, capsys):
    from aspect_dist import cli
    from aspect_dist.graph import aspect_graph as module

    def failing(graph):
        found = checks.check_graph(graph)
        found["parity"] = {"passed": False, "rule": "cusps + T-junctions even", "regions": [0]}
        return {**found, "passed": False}

    monkeypatch.setattr(module, "check_graph", failing)
    assert cli.main(["graph", "ellipsoid", "--out", str(tmp_path)]) == 1
    out, err = capsys.readouterr()
    assert "checks FAILED (parity)" in out and "parity: regions [0] have an odd count" in err
    assert not json.loads((tmp_path / "aspect_graph.json").read_text())["checks"]["passed"]


@pytest.mark.parametrize("args, message", [
    (["aspect", "ellipsoid", "--view", "0", "0", "0"], "view: a direction cannot have length 0"),
    (["aspect", "ellipsoid", "--view", "-inf", "0", "1"], "view: expected finite numbers"),
    (["aspect", "ellipsoid", "--view", "nan", "0", "1"], "view: expected finite numbers"),
    (["locate", "missing.json", "0", "0", "1"], "graph: cannot read"),
    (["graph", "z-x**2-y**2", "--out", "."], "is unbounded"),
])
def test_cli_errors_are_one_line(tmp_path, args, message):
    run = subprocess.run([sys.executable, "-m", "aspect_dist", *args], capture_output=True, text=True,
                         timeout=120, cwd=tmp_path)
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and message in run.stderr
