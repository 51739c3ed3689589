"""The view sphere's cell decomposition (Sect. 3.3): regions, areas, adjacency, location, errors."""

import itertools
import math

import numpy as np
import pytest
from scipy.sparse.csgraph import connected_components

from aspect_dist import InvalidInputError
from aspect_dist.graph.sphere import decompose_sphere

TORUS_LATITUDES = (-45, -30, 0, 30, 45)


def latitude_circle(degrees: float, n: int = 720, phase: float = 0.0) -> np.ndarray:
    """A closed polyline of ``n`` points (the last one is the first) along a circle of latitude."""
    lam = phase + np.linspace(0, 2 * np.pi, n)
    phi = math.radians(degrees)
    return np.stack([np.cos(phi) * np.cos(lam), np.cos(phi) * np.sin(lam), np.full(n, np.sin(phi))], axis=1)


def circle(center, radius: float, n: int = 720, phase: float = 0.0) -> np.ndarray:
    """A closed polyline along the circle of angular ``radius`` around ``center``."""
    c = np.asarray(center, float) / np.linalg.norm(center)
    u = np.cross(c, [0.3, 0.5, 0.7])
    u /= np.linalg.norm(u)
    v = np.cross(c, u)
    t = phase + np.linspace(0, 2 * np.pi, n)
    return np.cos(radius) * c + np.sin(radius) * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)


def arc(lat_deg, lon_deg) -> np.ndarray:
    """An open polyline along a straight line of the longitude/latitude grid (one of them fixed)."""
    lat, lon = np.radians(np.broadcast_arrays(np.atleast_1d(lat_deg), np.atleast_1d(lon_deg)))
    return np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], axis=1)


def band_of(views: np.ndarray, latitudes=TORUS_LATITUDES) -> np.ndarray:
    """Index of the latitude band of each view (0 the southernmost)."""
    return np.searchsorted(np.radians(latitudes), np.arcsin(np.clip(views[:, 2], -1, 1)))


def band_area(lo_deg: float, hi_deg: float) -> float:
    return 2 * np.pi * (math.sin(math.radians(hi_deg)) - math.sin(math.radians(lo_deg)))


def band_ids(cells) -> list[int]:
    """The regions of the six bands between the torus pattern's latitudes, south to north, each
    checked to have its band's area."""
    assert len(cells.regions) == 6
    bounds = (-90,) + TORUS_LATITUDES + (90,)
    ids = [cells.locate(arc((lo + hi) / 2, 10.0)[0]) for lo, hi in itertools.pairwise(bounds)]
    assert sorted(ids) == list(range(6))
    for i, lo, hi in zip(ids, bounds[:-1], bounds[1:]):
        assert cells.regions[i].area == pytest.approx(band_area(lo, hi), abs=1e-4)
    return ids


def torus_pattern(extra=(), extra_labels=()):
    return decompose_sphere([latitude_circle(d) for d in TORUS_LATITUDES] + list(extra),
                            ["parabolic"] * len(TORUS_LATITUDES) + list(extra_labels))


def random_rotation(seed: int) -> np.ndarray:
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q *= np.sign(np.diag(r))
    return q * np.linalg.det(q)


def test_no_curve_is_one_region():
    cells = decompose_sphere([], [])
    assert len(cells.regions) == 1 and cells.edges == [] and cells.boundaries() == []
    assert cells.regions[0].area == pytest.approx(4 * np.pi, abs=1e-12)
    views = np.random.default_rng(0).normal(size=(20, 3))
    assert {cells.locate(v) for v in views} == {0}
    assert cells.locate([0, 0, 1]) == cells.locate([0, 0, -1]) == cells.locate([-1, 0, 0]) == 0


def test_circle_of_latitude():
    cells = decompose_sphere([latitude_circle(30)], ["lip"])
    assert len(cells.regions) == 2
    north, south = cells.locate([0, 0, 1]), cells.locate([0, 0, -1])
    assert north != south
    assert cells.regions[north].area == pytest.approx(2 * np.pi * (1 - 0.5), abs=1e-4)
    assert cells.regions[south].area == pytest.approx(2 * np.pi * (1 + 0.5), abs=1e-4)
    assert sum(r.area for r in cells.regions) == pytest.approx(4 * np.pi, abs=1e-9)
    assert cells.edges == [(0, 1, "lip")]
    [(polyline, label, sides)] = cells.boundaries()
    assert label == "lip" and sides == (north, south)     # travelling east, the north is on the left
    assert np.allclose(np.arcsin(polyline[:, 2]), math.radians(30))
    assert np.allclose(polyline[0], polyline[-1]) and len(polyline) >= 720
    for region in cells.regions:
        assert np.linalg.norm(region.sample_view) == pytest.approx(1)
        assert cells.locate(region.sample_view) == region.id


def test_sample_views_keep_away_from_the_views_to_avoid():
    # the cap above latitude 60 has its sample view at its pole, unless the pole is avoided: then
    # half-way between the pole and the circle
    def sample_latitude(avoid):
        cells = decompose_sphere([latitude_circle(60)], ["lip"], avoid=avoid)
        return math.degrees(np.arcsin(cells.regions[cells.locate([0, 0, 1])].sample_view[2]))

    assert sample_latitude(None) > 88
    assert sample_latitude([[0, 0, 1], [0, 0, -1]]) == pytest.approx(75, abs=1.5)


def test_torus_pattern_bands():
    cells = torus_pattern()
    ids = band_ids(cells)
    chain = {tuple(sorted(pair)) for pair in itertools.pairwise(ids)}
    assert {(i, j) for i, j, _ in cells.edges} == chain and len(cells.edges) == 5


def test_duplicate_equator_keeps_both_labels():
    plain = torus_pattern()
    cells = torus_pattern([latitude_circle(0, n=500, phase=0.3)], ["flecnodal"])
    assert len(cells.regions) == 6
    assert sorted(r.area for r in cells.regions) == pytest.approx(sorted(r.area for r in plain.regions), abs=1e-6)
    north, south = sorted([cells.locate(arc(15, 0)[0]), cells.locate(arc(-15, 0)[0])])
    assert {label for i, j, label in cells.edges if (i, j) == (north, south)} == {"parabolic", "flecnodal"}
    assert sum(label == "flecnodal" for _, _, label in cells.edges) == 1
    assert len({(i, j) for i, j, _ in cells.edges}) == 5
    assert {b[1] for b in cells.boundaries() if sorted(b[2]) == [north, south]} == {"parabolic", "flecnodal"}


def test_same_circle_traced_by_several_curves():
    curves = [latitude_circle(30, n=300 + 100 * k, phase=0.1 * k) for k in range(4)]
    cells = decompose_sphere(curves, list("abcd"))
    assert len(cells.regions) == 2
    assert cells.edges == [(0, 1, label) for label in "abcd"]


def continued(before: np.ndarray, at: np.ndarray, length: float) -> np.ndarray:
    """The point ``length`` radians beyond ``at`` on the great circle from ``before``."""
    d = at - before
    d -= (d @ at) * at
    return np.cos(length) * at + np.sin(length) / np.linalg.norm(d) * d


def latitude_arc(degrees: float, lo: float, hi: float, step: float, phase: float, overshoot=(0.0, 0.0)) -> np.ndarray:
    """An open polyline along a circle of latitude from longitude ``lo`` to ``hi`` (radians),
    its other vertices at ``(k + phase) * step``, continued past its ends by ``overshoot``."""
    lam = (np.arange(np.ceil(lo / step - phase), np.floor(hi / step - phase) + 1) + phase) * step
    polyline = arc(degrees, np.degrees(np.r_[lo, lam[(lam > lo) & (lam < hi)], hi]))
    if overshoot[0]:
        polyline = np.vstack([continued(polyline[1], polyline[0], overshoot[0]), polyline])
    if overshoot[1]:
        polyline = np.vstack([polyline, continued(polyline[-2], polyline[-1], overshoot[1])])
    return polyline


def covering_arcs(degrees: float, rng: np.random.Generator) -> list[np.ndarray]:
    """Polylines, in random directions, whose union is the circle of latitude ``degrees``, as
    visual event curves come: 2–4 coverings of it, each with its own vertex spacing and phase,
    split at two longitudes common to all, each half cut once more (often less than a step and
    a half from its ends) with the pieces continued 2e-4 rad past the cut; now and then a
    closed copy instead."""
    seams = np.sort(rng.uniform(0, 2 * np.pi, 2))
    seams = np.r_[seams, seams[0] + 2 * np.pi]
    arcs = []
    for _ in range(rng.integers(2, 5)):
        step, phase = math.radians(rng.uniform(0.5, 1.0)), rng.uniform()
        if rng.random() < 0.1:
            ring = latitude_circle(degrees, int(2 * np.pi / step), phase=phase * step)
            ring[-1] = ring[0]
            arcs.append(ring)
            continue
        for lo, hi in itertools.pairwise(seams):
            cut = rng.choice([lo + rng.uniform(0, 1.5) * step, rng.uniform(lo, hi), hi - rng.uniform(0, 1.5) * step])
            arcs += [latitude_arc(degrees, lo, cut, step, phase, (0, 2e-4)),
                     latitude_arc(degrees, cut, hi, step, phase, (2e-4, 0))]
    return [a[::-1] if rng.random() < 0.5 else a for a in arcs]


@pytest.mark.parametrize("seed, twin", [(seed, False) for seed in range(8)] + [(seed, True) for seed in range(8, 12)])
def test_circles_covered_by_overlapping_arcs(seed, twin):
    """Each circle of the torus pattern given as pieces that overlap, abut or coincide, with
    different vertices, in random order: the same regions as with one copy of each circle.
    With ``twin``, one arc comes twice, with another label: the edge across it has both."""
    rng = np.random.default_rng(seed)
    arcs = {d: covering_arcs(d, rng) for d in TORUS_LATITUDES}
    curves = [(a, "parabolic") for d in TORUS_LATITUDES for a in arcs[d]]
    if twin:
        twinned = int(rng.integers(len(TORUS_LATITUDES)))
        curves.append((max(arcs[TORUS_LATITUDES[twinned]], key=len)[::-1], "flecnodal"))
    curves = [curves[i] for i in rng.permutation(len(curves))]
    cells = decompose_sphere([c for c, _ in curves], [label for _, label in curves], seed=seed)
    ids = band_ids(cells)
    chain = [tuple(sorted(pair)) for pair in itertools.pairwise(ids)]
    expected = {(i, j, "parabolic") for i, j in chain}
    if twin:
        expected.add(chain[twinned] + ("flecnodal",))
    assert set(cells.edges) == expected and len(cells.edges) == len(expected)
    assert {(*sorted(sides), label) for _, label, sides in cells.boundaries()} == expected


def test_two_great_circles_through_poles_and_seam():
    meridian = circle([0, 1, 0], np.pi / 2)          # through both poles and the seam lon = ±π
    other = circle([1, 0, 0], np.pi / 2, phase=0.2)  # through both poles, at right angles
    cells = decompose_sphere([meridian, other], ["a", "b"])
    assert len(cells.regions) == 4
    assert [r.area for r in cells.regions] == pytest.approx([np.pi] * 4, abs=1e-4)
    assert len(cells.edges) == 4
    for region in cells.regions:                      # each lune has one neighbour across each circle
        assert sorted(label for i, j, label in cells.edges if region.id in (i, j)) == ["a", "b"]


def test_many_curves_through_one_point():
    """Ten great circles through the poles: up to their discretisation the crossings near the
    poles are many, but the regions are the 20 lunes, each adjacent to its two neighbours only."""
    t = np.linspace(0, 2 * np.pi, 720)
    curves = [np.stack([np.cos(t + 0.1 * k) * np.cos(a), np.cos(t + 0.1 * k) * np.sin(a), np.sin(t + 0.1 * k)], axis=1)
              for k, a in enumerate(np.linspace(0, np.pi, 10, endpoint=False))]
    for seed in (1, 2):
        cells = decompose_sphere(curves, ["m"] * 10, seed=seed)
        assert len(cells.regions) == 20
        assert [r.area for r in cells.regions] == pytest.approx([np.pi / 5] * 20, abs=1e-4)
        assert len(cells.edges) == 20
        assert all(sum(r.id in e[:2] for e in cells.edges) == 2 for r in cells.regions)


def test_open_arcs_are_not_boundaries():
    cells = decompose_sphere([arc(10, np.linspace(0, 90, 200))], ["lip"])
    assert len(cells.regions) == 1 and cells.edges == [] and cells.boundaries() == []
    assert cells.regions[0].area == pytest.approx(4 * np.pi)
    inside = torus_pattern([arc(15, np.linspace(20, 100, 150))], ["lip"])
    assert len(inside.regions) == 6 and "lip" not in {label for _, _, label in inside.edges}


def test_arcs_ending_on_curves():
    band = [latitude_circle(30), latitude_circle(-30)]
    one = decompose_sphere(band + [arc(np.linspace(-30, 30, 100), 10.3)], ["a", "a", "b"])
    assert len(one.regions) == 3                      # cutting an annulus once leaves it connected
    two = decompose_sphere(band + [arc(np.linspace(-30, 30, 100), lon) for lon in (10.3, 190.3)], list("aabb"))
    assert len(two.regions) == 4
    assert sorted(r.area for r in two.regions)[:2] == pytest.approx([band_area(-30, 30) / 2] * 2, abs=1e-4)
    arcs_first = decompose_sphere([arc(np.linspace(-30, 30, 100), lon) for lon in (10.3, 190.3)] + band, list("bbaa"))
    assert sorted(r.area for r in arcs_first.regions) == pytest.approx(sorted(r.area for r in two.regions), abs=1e-6)


def test_coarse_polyline_follows_great_circles():
    octant = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 0]], float)   # 90° segments
    for seed in (0, 1):
        cells = decompose_sphere([octant], ["lip"], seed=seed)
        assert [r.area for r in cells.regions] == pytest.approx([3.5 * np.pi, 0.5 * np.pi], abs=1e-4)
        assert cells.regions[cells.locate([1, 1, 1])].area == pytest.approx(0.5 * np.pi, abs=1e-4)


def test_rotations_and_seeds_agree():
    curves = [latitude_circle(d) for d in (-30, 0, 30)]
    curves += [circle([1, 1, 0], np.pi / 2), arc(40, np.linspace(0, 60, 80))]
    labels = ["parabolic"] * 3 + ["flecnodal", "lip"]
    reference = decompose_sphere(curves, labels)
    assert len(reference.regions) == 8
    q = random_rotation(3)
    others = [decompose_sphere(curves, labels, seed=s) for s in (1, 2, 3)]
    others.append(decompose_sphere([c @ q.T for c in curves], labels))
    for cells in others:
        assert len(cells.regions) == len(reference.regions)
        assert [r.area for r in cells.regions] == pytest.approx([r.area for r in reference.regions], abs=1e-4)
        assert len(cells.edges) == len(reference.edges)


def test_same_input_same_output():
    curves = [latitude_circle(d) for d in (-30, 30)] + [circle([1, 0, 1], 0.8)]
    a, b = (decompose_sphere(curves, ["x", "y", "z"], seed=7) for _ in range(2))
    assert a.edges == b.edges
    assert [(r.id, r.area) for r in a.regions] == [(r.id, r.area) for r in b.regions]
    assert all(np.array_equal(r.sample_view, s.sample_view) for r, s in zip(a.regions, b.regions))


def test_locate_follows_latitude_bands():
    cells = torus_pattern()
    views = np.random.default_rng(4).normal(size=(500, 3))
    views /= np.linalg.norm(views, axis=1)[:, None]
    lat = np.degrees(np.arcsin(views[:, 2]))
    views = views[np.min(np.abs(lat[:, None] - np.array(TORUS_LATITUDES)), axis=1) > 0.05]
    samples = np.array([r.sample_view for r in cells.regions])
    located = np.array([cells.locate(v) for v in views])
    assert np.array_equal(band_of(samples)[located], band_of(views))
    assert sorted(band_of(samples)) == list(range(6))
    sample_lat = np.degrees(np.arcsin(samples[:, 2]))     # well inside: at least 5° from the circles
    assert np.min(np.abs(sample_lat[:, None] - np.array(TORUS_LATITUDES))) > 5
    assert cells.locate(3 * samples[0]) == 0            # any nonzero vector


def expected_regions(centers: np.ndarray, radii: np.ndarray) -> tuple[int, float]:
    """Euler's formula for circles in general position: the number of regions, and the smallest
    distance to a tangency or to three circles through one point (radians)."""
    n = len(radii)
    ang = np.arccos(np.clip(centers @ centers.T, -1, 1))
    off = ~np.eye(n, dtype=bool)
    outer, inner = np.abs(ang - radii[:, None] - radii[None]), np.abs(ang - np.abs(radii[:, None] - radii[None]))
    margin = np.minimum(outer, inner)[off].min()
    meet = (ang < radii[:, None] + radii[None]) & (ang > np.abs(radii[:, None] - radii[None])) & off
    for i, j in zip(*np.nonzero(np.triu(meet))):     # crossing points far from the other circles
        g = centers[i] @ centers[j]
        base = ((np.cos(radii[i]) - g * np.cos(radii[j])) * centers[i]
                + (np.cos(radii[j]) - g * np.cos(radii[i])) * centers[j]) / (1 - g * g)
        normal = np.cross(centers[i], centers[j])
        for sign in (1, -1):
            p = base + sign * math.sqrt(max(0.0, 1 - base @ base)) / np.linalg.norm(normal) * normal
            others = [k for k in range(n) if k not in (i, j)]
            if others:
                margin = min(margin, np.min(np.abs(np.arccos(np.clip(centers[others] @ p, -1, 1)) - radii[others])))
    degree = meet.sum(axis=1)
    vertices = meet.sum() + (degree == 0).sum()       # 2 crossings per meeting pair; a lone circle: 1
    edges = np.where(degree == 0, 1, 2 * degree).sum()
    return 1 + connected_components(meet)[0] - vertices + edges, margin


def test_random_circles_match_euler_formula():
    checked = 0
    for trial in itertools.count():
        rng = np.random.default_rng(trial)
        m = int(rng.integers(3, 9))
        centers = rng.normal(size=(m, 3))
        centers /= np.linalg.norm(centers, axis=1)[:, None]
        radii = rng.uniform(0.2, 1.5, m)
        regions, margin = expected_regions(centers, radii)
        if margin < 1e-2:
            continue
        curves = [circle(c, r, int(rng.integers(300, 1000)), rng.uniform(0, 6)) for c, r in zip(centers, radii)]
        cells = decompose_sphere(curves, ["x"] * m, seed=trial)
        assert len(cells.regions) == regions, trial
        assert sum(r.area for r in cells.regions) == pytest.approx(4 * np.pi, abs=1e-9)
        assert all(cells.locate(r.sample_view) == r.id for r in cells.regions)
        checked += 1
        if checked == 6:
            break


def test_large_input():
    rng = np.random.default_rng(11)
    curves = [circle(rng.normal(size=3), rng.uniform(0.2, 1.5), 2000, rng.uniform(0, 6)) for _ in range(20)]
    cells = decompose_sphere(curves, ["tangent_crossing"] * 20)
    assert sum(r.area for r in cells.regions) == pytest.approx(4 * np.pi, abs=1e-6)
    assert len(cells.regions) > 100
    assert all(cells.locate(r.sample_view) == r.id for r in cells.regions)


GOOD = latitude_circle(30)


@pytest.mark.parametrize("curves, labels, message", [
    (GOOD, ["a"], "curves"),
    ([GOOD], "a", "labels"),
    ([GOOD], ["a", "b"], "labels"),
    ([GOOD], [3], "labels"),
    ([GOOD[:1]], ["a"], "curves"),
    ([GOOD[:, :2]], ["a"], "curves"),
    ([np.zeros((4, 3, 1))], ["a"], "curves"),
    ([[["x", "y", "z"], [0, 0, 1]]], ["a"], "curves"),
    ([np.where(np.arange(720)[:, None] == 5, np.nan, GOOD)], ["a"], "curves"),
    ([np.where(np.arange(720)[:, None] == 5, np.inf, GOOD)], ["a"], "curves"),
    ([GOOD * 1.001], ["a"], "curves"),
    ([GOOD * (1 + 2e-6)], ["a"], "curves"),
    ([np.array([[1.0, 0, 0], [-1.0, 0, 0]])], ["a"], "antipodal"),
])
def test_bad_input(curves, labels, message):
    with pytest.raises(InvalidInputError, match=message):
        decompose_sphere(curves, labels)


def test_unit_tolerance_accepts_rounding():
    assert len(decompose_sphere([GOOD * (1 + 1e-7)], ["a"]).regions) == 2


@pytest.mark.parametrize("view", [[0, 0, 0], [], [1, 0], [np.nan, 0, 1], [np.inf, 0, 0], "up", [[0, 0, 1]]])
def test_bad_view(view):
    cells = decompose_sphere([GOOD], ["lip"])
    with pytest.raises(InvalidInputError, match="view"):
        cells.locate(view)
