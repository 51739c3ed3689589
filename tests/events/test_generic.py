"""Generic data: each event system solved once per degree, and a surface's critical points moved
from it by a coefficient-parameter homotopy, checked against a solve from a start system and
against the closed-form count."""

import subprocess
import sys

import msgpack
import numpy as np
import pytest
import sympy

from aspect_dist import executor
from aspect_dist.continuation.solve import solve
from aspect_dist.curves.witness import CURVE_TRACKING
from aspect_dist.errors import InvalidInputError
from aspect_dist.events import generic
from aspect_dist.events.generic import GenericData, critical_system, moved_critical_points
from aspect_dist.surfaces.implicit import XYZ


@pytest.fixture(scope="module")
def cubic_data(tmp_path_factory):
    """The parabolic data of degree 3, computed by the command line."""
    folder = tmp_path_factory.mktemp("generic")
    run = subprocess.run([sys.executable, "-m", "aspect_dist", "precompute", "--degree", "3", "--kinds", "parabolic",
                          "--out", str(folder)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "parabolic: 60 critical points, 126 paths, complete" in run.stdout
    return folder / generic.data_name(3, 0)


def test_the_parabolic_curve_of_a_generic_cubic_has_its_closed_form_count(cubic_data):
    data = GenericData.load(cubic_data)
    c = data.curves["parabolic"]
    # 20 d (d - 2)^2 critical points of x on the parabolic curve of a generic surface of degree d
    assert len(c.solutions) == 60 and c.complete
    assert c.paths["total"] == c.paths["nonsingular"] + c.paths["at_infinity"] + c.paths["failed"]


def test_a_surface_moved_from_the_generic_data_has_every_critical_point(cubic_data):
    data = GenericData.load(cubic_data)
    F = generic.generic_surface(3, seed=5) / 7          # another generic cubic, of other coefficients' size
    with executor("serial") as ex:
        moved, stats = moved_critical_points(F, "parabolic", data, ex)
        curve = generic._curve("parabolic", F)
        system = critical_system(curve.equations, curve.variables, 0, generic._patch(2, 0))
        direct = solve(system, executor=ex, start_system="multihomogeneous",
                       variable_groups=[["x", "y", "z"], ["_v0", "_v1"]], tracker_options=CURVE_TRACKING)
    assert stats["complete"] and stats["paths"] == 120 and stats["nonsingular"] == 60
    expected = direct.solutions()[:, :3]
    assert len(moved) == len(expected) == 60
    distance = np.abs(moved[:, None, :] - expected[None, :, :]).max(axis=2)
    assert distance.min(axis=1).max() < 1e-6 and distance.min(axis=0).max() < 1e-6


def test_data_of_another_formulation_is_refused(cubic_data, tmp_path):
    document = msgpack.unpackb(cubic_data.read_bytes(), strict_map_key=False)
    document["formulation"] = "0" * 16
    other = tmp_path / cubic_data.name
    other.write_bytes(msgpack.packb(document))
    with pytest.raises(InvalidInputError, match="another formulation"):
        GenericData.load(other)
    other.write_bytes(b"not msgpack")
    with pytest.raises(InvalidInputError, match="not generic data"):
        GenericData.load(other)


def test_the_mirror_image_of_a_flecnodal_critical_point_is_one():
    data = generic.find_generic_data(4)
    flecnodal = data.curves["flecnodal"]
    F0 = data.surface
    curve = generic._curve("flecnodal", F0)
    system = critical_system(curve.equations, curve.variables, 0, generic._patch(5, 0))
    X = flecnodal.solutions
    assert len(X) % 2 == 0 and not len(generic._mirror_images(system, X, generic.MIRRORS["flecnodal"],
                                                                  generic._patch(5, 0)))
    back = generic._mirror_images(system, X[1:], generic.MIRRORS["flecnodal"], generic._patch(5, 0))
    assert len(back) == 1 and np.abs(back[0] - X[0]).max() < 1e-8 * (1 + np.abs(X[0]).max())


def test_precompute_refuses_a_degree_without_the_curve(tmp_path):
    with pytest.raises(InvalidInputError, match="tangent_crossing not among the event curves of degree 3"):
        generic.precompute(3, executor=None, kinds=["tangent_crossing"], folder=tmp_path)
    with pytest.raises(InvalidInputError, match="degree"):
        generic.precompute(1, executor=None, folder=tmp_path)
    assert sympy.Poly(generic.generic_surface(3), *XYZ).total_degree() == 3


def test_runs_of_one_degree_for_other_kinds_merge_their_curves_into_the_file(tmp_path):
    """Two jobs of degree 4, one for each curve, each loading the file before the other saved:
    the second save keeps the first one's curve."""
    path = tmp_path / generic.data_name(4, 0)
    first, second = (GenericData(4, 0, generic.formulation_hash(4)) for _ in range(2))
    for data, name in ((first, "parabolic"), (second, "flecnodal")):
        data.curves[name] = generic.CriticalData(["x"], np.ones((1, 1), complex), {"total": 1}, True,
                                                 "multihomogeneous", 0.0)
    generic._merged_save(first, path)
    generic._merged_save(second, path)
    assert sorted(GenericData.load(path).curves) == ["flecnodal", "parabolic"]


@pytest.mark.parametrize("degree", [4, 5])
def test_the_shipped_parabolic_data_has_the_closed_form_count(degree):
    data = generic.find_generic_data(degree)
    parabolic = data.curves["parabolic"]
    assert parabolic.complete and len(parabolic.solutions) == 20 * degree * (degree - 2) ** 2
    assert len(generic.distinct_rows(parabolic.solutions)) == len(parabolic.solutions)
    system, _, _ = generic.generic_system(generic._curve("parabolic", data.surface))
    X = parabolic.solutions
    residual, J = system.compile().evaluate(X)      # a Newton step there moves each point by nothing
    step = np.linalg.solve(J, residual[..., None])[..., 0]
    assert (np.abs(step).max(axis=1) / (1 + np.abs(X).max(axis=1))).max() < 1e-8
