"""The checks every graph makes on itself: parity, the catalogue of events across each adjacency,
the surface's symmetries and the visibility's own ray casts — each passes on a graph that is
right and refuses one that is not."""

import copy

import numpy as np
import pytest

from aspect_dist.graph import checks
from aspect_dist.graph.aspect_graph import Region, aspect_graph
from aspect_dist.graph.catalogue import KINDS, changes, steps
from aspect_dist.surfaces.examples import example_surface


def latitude(V) -> float:
    return float(np.degrees(np.arcsin(np.clip(V[2], -1, 1))))


def altered(graph, region: int, **fields):
    """A copy of ``graph`` in which one region's aspect has other ``fields`` (its cells kept)."""
    g = copy.copy(graph)
    g.regions = []
    for r in graph.regions:
        a = copy.deepcopy(r.aspect_dict())
        if r.id == region:
            for name, value in fields.items():
                if name in ("components", "holes"):
                    a["image"][name] = value
                else:
                    a[name] = value
        g.regions.append(Region(r.id, r.sample_view, r.area, a))
    return g


def band(graph, lo: float, hi: float) -> int:
    (r,) = [r.id for r in graph.regions if lo < latitude(r.sample_view) < hi]
    return r


def test_the_torus_graph_passes(graphs):
    g = graphs("torus")
    assert g.checks["passed"], checks.failures(g.checks)
    assert g.checks["symmetry"]["maps"] and g.checks["catalogue"]["adjacencies"] == 5
    assert g.to_dict()["checks"] == g.checks


def test_parity_refuses_an_odd_aspect(graphs):
    g = graphs("torus")
    r = band(g, 30, 45)                          # 2 cusps, 2 T-junctions
    found = checks.check_graph(altered(g, r, t_junctions=1))
    assert not found["parity"]["passed"] and found["parity"]["regions"] == [r]
    assert any(f"regions [{r}]" in line for line in checks.failures(found))


def test_the_catalogue_refuses_a_change_no_event_makes(graphs):
    """Two more cusps keep the parity, but across the tangent crossing at 30° (which changes
    only the T-junctions and the hole) and the swallowtails at 45° no event makes them."""
    g = graphs("torus")
    r = band(g, 30, 45)
    found = checks.check_graph(altered(g, r, cusps=4))
    assert found["parity"]["passed"] and not found["catalogue"]["passed"]
    pairs = {tuple(f["regions"]) for f in found["catalogue"]["failures"]}
    assert pairs and all(r in p for p in pairs)


def test_symmetry_refuses_mirror_images_with_different_aspects(graphs):
    """The band 30°-45° and its mirror image in z = 0, -45° to -30°, must have one aspect."""
    g = graphs("torus")
    r, mirror = band(g, 30, 45), band(g, -45, -30)
    a = g.regions[r].aspect_dict()
    found = checks.check_graph(altered(g, r, key=a["key"].split("-")[0] + "-0123456789abcdef"))
    assert found["parity"]["passed"] and found["catalogue"]["passed"] and not found["symmetry"]["passed"]
    assert {(f["region"], f["image"]) for f in found["symmetry"]["failures"]} >= {(r, mirror), (mirror, r)}


def test_visibility_refuses_a_cast_that_disagrees(graphs):
    g = graphs("torus")
    r = band(g, 30, 45)
    found = checks.check_graph(altered(g, r, visibility={**g.regions[r].aspect_dict()["visibility"],
                                                          "disagreements": 1}))
    assert not found["visibility"]["passed"] and found["visibility"]["regions"] == [r]


def test_a_graph_with_one_arcs_visibility_flipped_is_refused(graphs, monkeypatch):
    """The visibility of one arc of one region's contour turned over after it is computed
    (the fault a lone ray cast made at a grazing point): the graph fails its checks."""
    from aspect_dist.graph.contour import aspect as assembly

    reference = graphs("torus")
    target = reference.regions[band(reference, 30, 45)].sample_view
    computed = assembly.quantitative_invisibility

    def flipped(geometry, arcs, passes, vertices, basis):
        found = computed(geometry, arcs, passes, vertices, basis)
        if np.allclose(geometry.V, target):
            found.q[0] = 2 if found.q[0] == 0 else 0
        return found

    monkeypatch.setattr(assembly, "quantitative_invisibility", flipped)
    g = aspect_graph(example_surface("torus"), events=reference.events)
    assert not g.checks["passed"]
    assert not (g.checks["parity"]["passed"] and g.checks["catalogue"]["passed"] and g.checks["symmetry"]["passed"])


def test_the_catalogues_steps():
    """A swallowtail seen makes one cusp and one T-junction, or two cusps and a crossing when
    transparent; the torus's two swallowtails at 45° (one on either side of its mirror plane
    through the view) make twice that; a change no event makes is refused."""
    assert steps("swallowtail", True) == {(1, 1, 0, 0), (-1, -1, 0, 0)}
    assert (4, 2, 0, 0) in changes({"swallowtail": 2}, False)
    assert (4, 2, 0, 0) not in changes({"swallowtail": 1}, False)
    assert (2, 2, 0, 0) in changes({"swallowtail": 2}, True)
    assert (0, -2, 0, -1) in changes({"tangent_crossing": 1}, True)
    assert (1, 0, 0, 0) not in changes({"beak_to_beak": 1, "swallowtail": 1, "tangent_crossing": 1}, True)
    assert (0, 0, 0, 0) not in changes({"lip": 1}, True)
    assert all(c % 2 == t % 2 for kind in KINDS for c, t, _, _ in steps(kind, True))
    # a triple point of three outline arcs opens a triangular hole, with two more T-junctions
    # (the three balls seen along the x axis: 4 T-junctions, no hole, against 6 and one)
    assert (0, 2, 0, 1) in steps("triple_point", True) and (0, -2, 0, 1) not in steps("triple_point", True)
    assert (0, 0, 0, -1) in steps("triple_point", False)


@pytest.mark.parametrize("declared, message", [
    ([{"mirror": [1, 0, 0]}], "not the normal of a mirror plane"), ([{"axis": [0, 1, 0]}], "not an axis of revolution"),
    ([{"mirror": [0, 0, 0]}], "three rational numbers"), ([{"turn": [0, 0, 1]}], "expected"), ("y", "expected a list")])
def test_a_symmetry_the_surface_does_not_have_is_refused(declared, message):
    from aspect_dist import ImplicitSurface, InvalidInputError
    from aspect_dist.surfaces.examples import SURFACES

    with pytest.raises(InvalidInputError, match=f"symmetries.*{message}"):
        ImplicitSurface(SURFACES["bean"][0], symmetries=declared)
