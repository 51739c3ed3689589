"""Visual events: the event systems at configurations known in closed form, and traced events
checked against closed forms and independent tests."""

import json
import subprocess
import sys

import numpy as np
import pytest
import sympy

from aspect_dist.errors import InvalidInputError
from aspect_dist.events.equations import divided_difference, event_curve, parabolic_equation
from aspect_dist.events.tracing import _ImplicitGeometry, events_to_json, visual_events
from aspect_dist.surfaces.examples import example_surface
from aspect_dist.surfaces.implicit import XYZ, ImplicitSurface

from helpers import STORED_TANGENT_CROSSINGS, stored_tangent_crossings, tool

LOCAL = ["parabolic", "flecnodal"]


def _values(curve, point):
    subs = dict(zip(curve.variables, point))
    return np.array([complex(e.subs(subs)) for e in curve.equations])


def test_parabolic_equation_is_the_bordered_hessian():
    rng = np.random.default_rng(0)
    monomials = sorted(sympy.itermonomials(XYZ, 3), key=sympy.default_sort_key)
    F = sum(int(c) * m for c, m in zip(rng.integers(-3, 4, size=len(monomials)), monomials))
    grad = sympy.Matrix([sympy.diff(F, v) for v in XYZ])
    bordered = sympy.Matrix(sympy.BlockMatrix([[sympy.hessian(F, XYZ), grad], [grad.T, sympy.zeros(1, 1)]]))
    assert sympy.expand(parabolic_equation(F) + bordered.det()) == 0


def test_divided_differences_of_monomials():
    s, m, n = sympy.symbols("s m n")
    # g(s) = s^3: g[m] = m^3, g[m, m] = 3 m^2, g[m, m, n] = 2m + n, g[m, m, n, n] = 1
    assert divided_difference([0, 0, 0, 1], [m]) == m ** 3
    assert divided_difference([0, 0, 0, 1], [m, m]) == 3 * m ** 2
    assert sympy.expand(divided_difference([0, 0, 0, 1], [m, m, n]) - (2 * m + n)) == 0
    assert divided_difference([0, 0, 0, 1], [m, m, n, n]) == 1
    g = [1, 2, 3, 4, 5]
    G = sum(c * s ** k for k, c in enumerate(g))
    expected = sympy.cancel((G.subs(s, n) - G.subs(s, m)) / (n - m))
    assert sympy.expand(divided_difference(g, [m, n]) - expected) == 0


def test_the_torus_bitangent_satisfies_the_tangent_crossing_system():
    # the plane through the inner common tangent of the meridian circles touches the torus twice
    curve = event_curve(example_surface("torus"), "tangent_crossing")
    X1 = np.array([1.5, 0, np.sqrt(3) / 2])
    mu = 2 * np.linalg.norm(X1)
    V = -X1 / np.linalg.norm(X1)
    assert np.abs(_values(curve, [*X1, *V, mu])).max() < 1e-12
    # the same points with a direction that misses X2 do not
    assert np.abs(_values(curve, [*X1, *V, mu / 2])).max() > 1e-3


def test_the_torus_inner_equator_is_flecnodal():
    curve = event_curve(example_surface("torus"), "flecnodal")
    assert np.abs(_values(curve, [1, 0, 0, 0, 1 / np.sqrt(2), 1 / np.sqrt(2)])).max() < 1e-12
    assert np.abs(_values(curve, [1, 0, 0, 0, 1, 0])).max() > 1e-3


def test_cusp_crossing_and_triple_point_systems_at_constructed_lines():
    # along x = 0, z = 1, direction y: F restricted is y^3 (y - 1)^2 (triple contact at y = 0,
    # double at y = 1), resp. (y (y^2 - 4))^2 (double contact at y = -2, 0, 2)
    quintic = ImplicitSurface("x**2 + z**2 - 1 + y**3*(y - 1)**2", box=(-3, 3))
    curve = event_curve(quintic, "cusp_crossing")
    assert np.abs(_values(curve, [0, 0, 1, 0, 1, 0, 1.0, 1.0])).max() < 1e-12
    assert curve.contacts(np.array([[0, 0, 1, 0, 1, 0, 1.0, 1.0]]))[1].tolist() == [[0, 1, 1]]
    sextic = ImplicitSurface("x**2 + z**2 - 1 + (y*(y**2 - 4))**2", box=(-3, 3))
    curve = event_curve(sextic, "triple_point")
    point = [0, -2, 1, 0, 1, 0, 2.0, 4.0, 0.5, 0.25]
    assert np.abs(_values(curve, point)).max() < 1e-12
    X1, X2, X3 = curve.contacts(np.array([point]))
    assert X2.tolist() == [[0, 0, 1]] and X3.tolist() == [[0, 2, 1]]
    # the excess: coincident points solve eq. 14 but not the divided differences
    assert np.abs(_values(curve, [0, -2, 1, 0, 1, 0, 2.0, 2.0, 0.5, 0.5])).max() > 1e-3


def test_an_ellipsoid_has_no_real_event():
    assert visual_events(example_surface("ellipsoid")) == []


def _latitudes_are_constant(events):
    for e in events:
        lat = np.arcsin(np.clip(e.view_curve[:, 2], -1, 1))
        assert np.ptp(lat) < 1e-6, (e.kind, np.ptp(lat))
        assert np.allclose(np.linalg.norm(e.view_curve, axis=1), 1, atol=1e-12)


def _longitudes_cover_the_circle(events, latitude):
    """The Δ arcs at one latitude, together, go all the way round (no gap wider than the
    polylines' own spacing, well below the half circle a missing arc would leave)."""
    lon = np.concatenate([np.arctan2(e.view_curve[:, 1], e.view_curve[:, 0]) for e in events
                          if abs(np.arcsin(e.view_curve[0, 2]) - latitude) < 1e-6])
    gaps = np.diff(np.sort(np.concatenate([lon, [lon.min() + 2 * np.pi]])))
    assert gaps.max() < np.radians(15)


def test_torus_parabolic_curves_are_the_circles_z_pm_1(torus_events):
    events, stats = torus_events
    parabolic = [e for e in events if e.kind in ("lip", "beak_to_beak")]
    X = np.concatenate([e.surface_curve for e in parabolic])
    assert np.abs(np.abs(X[:, 2]) - 1).max() < 1e-8
    assert np.abs(np.hypot(X[:, 0], X[:, 1]) - 2).max() < 1e-8
    assert {round(float(z)) for z in X[:, 2]} == {-1, 1}
    V = np.concatenate([e.view_curve for e in parabolic])
    assert np.abs(V[:, 2]).max() < 1e-8                      # Δ: the equator
    _longitudes_cover_the_circle(parabolic, 0.0)
    assert stats["parabolic"]["arcs"] == 4 and stats["parabolic"]["paths"] > 0


def test_torus_events_lie_on_circles_of_latitude(torus_events):
    events, _ = torus_events
    _latitudes_are_constant(events)
    swallowtails = [e for e in events if e.kind == "swallowtail"]
    latitudes = {round(float(np.degrees(np.arcsin(e.view_curve[0, 2])))) for e in swallowtails}
    # the inner equator (x^2 + y^2 = 1, z = 0) is flecnodal with asymptotic directions at ±45°;
    # the parabolic circles of this (non-generic) torus are flecnodal too, seen from the equator
    assert latitudes == {-45, 0, 45}
    for lat in (-45, 45):
        _longitudes_cover_the_circle(swallowtails, np.radians(lat))


def test_a_quartic_of_revolution_has_events_on_circles_of_latitude():
    events = visual_events(example_surface("peanut"), kinds=LOCAL)
    assert {e.kind for e in events} == {"beak_to_beak", "swallowtail"}
    _latitudes_are_constant(events)
    waist = [e for e in events if e.kind == "swallowtail"]
    X = np.concatenate([e.surface_curve for e in waist])
    assert np.abs(X[:, 2]).max() < 1e-8 and np.abs(np.hypot(X[:, 0], X[:, 1]) - np.sqrt(0.44)).max() < 1e-8


@pytest.fixture(scope="module")
def menn_events():
    return visual_events(example_surface("menn"), kinds=LOCAL)


def test_menn_surface_closed_forms(menn_events):
    parabolic = np.concatenate([e.surface_curve for e in menn_events if e.kind != "swallowtail"])
    flecnodal = np.concatenate([e.surface_curve for e in menn_events if e.kind == "swallowtail"])
    assert len(parabolic) and len(flecnodal)
    assert np.abs(parabolic[:, 0] + 7 * parabolic[:, 1] ** 2).max() < 1e-8
    assert np.abs(flecnodal[:, 0] - 18 * flecnodal[:, 1] ** 2).max() < 1e-8
    # both reach the box on both sides of the origin, where they meet
    for X in (parabolic, flecnodal):
        assert X[:, 1].min() < -0.15 and X[:, 1].max() > 0.15


def _sign_changes_around(surface, X0, V, radius=1e-3, samples=360):
    """How often ∇F · V changes sign on a small loop of the surface around X0: 0 if the contour
    generator has an isolated point there (lip), 4 if two branches cross (beak-to-beak)."""
    geometry = _ImplicitGeometry(surface)
    _, T, _ = geometry.frames(X0[None])
    F = sympy.lambdify(XYZ, surface.F)
    signs = []
    for theta in np.linspace(0, 2 * np.pi, samples, endpoint=False):
        p = X0 + radius * (np.cos(theta) * T[0][:, 0] + np.sin(theta) * T[0][:, 1])
        for _ in range(30):
            g = np.asarray(geometry._g(*p), float)
            p = p - F(*p) * g / (g @ g)
        signs.append(np.sign(np.asarray(geometry._g(*p), float) @ V))
    signs = np.array(signs)
    return int((signs != np.roll(signs, 1)).sum())


def test_lips_and_beaks_agree_with_the_contour_generator(menn_events):
    # z = x^2 + x^2 y + y^3 has a lip at the origin; Menn's parabolic points are beak-to-beaks
    lip_surface = ImplicitSurface("z - x**2 - x**2*y - y**3", box=(-0.3, 0.3))
    checked = set()
    for surface, events in [(lip_surface, visual_events(lip_surface, kinds=["parabolic"])),
                            (example_surface("menn"), menn_events)]:
        for e in events:
            if e.kind == "swallowtail":
                continue
            k = len(e.surface_curve) // 3
            changes = _sign_changes_around(surface, e.surface_curve[k], e.view_curve[k])
            assert changes == (0 if e.kind == "lip" else 4)
            checked.add(e.kind)
    assert checked == {"lip", "beak_to_beak"}


def test_events_json_follows_the_contract(menn_events):
    doc = json.loads(events_to_json(example_surface("menn"), menn_events))
    assert doc["surface"]["kind"] == "implicit"
    for e in doc["events"]:
        assert e["kind"] in ("lip", "beak_to_beak", "swallowtail")
        assert len(e["view_curve"]) == len(e["surface_curve"]) > 2
        assert all(len(p) == 3 for p in e["view_curve"] + e["surface_curve"])


@pytest.mark.dask
def test_the_same_events_on_dask(menn_events):
    reference = events_to_json(example_surface("menn"), menn_events)
    dask = visual_events(example_surface("menn"), kinds=LOCAL, backend="dask", workers=2)
    assert events_to_json(example_surface("menn"), dask) == reference


@pytest.mark.mpi
def test_the_same_events_under_mpiexec(menn_events, tmp_path):
    reference = events_to_json(example_surface("menn"), menn_events)
    out = tmp_path / "mpi"
    run = subprocess.run([tool("mpiexec"), "-n", "3", sys.executable, "-m", "aspect_dist", "events", "menn",
                          "--kinds", "parabolic,flecnodal", "--backend", "mpi", "--out", str(out)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    written = json.loads((out / "events.json").read_text())
    assert written.pop("completeness")["critical_points"] == "sampled"
    assert written == json.loads(reference)


def test_events_cli_writes_json_and_figure(tmp_path):
    run = subprocess.run([sys.executable, "-m", "aspect_dist", "events", "ellipsoid", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    doc = json.loads((tmp_path / "events.json").read_text())
    assert doc["events"] == [] and doc["surface"]["equation"]
    completeness = doc["completeness"]
    parabolic = completeness.pop("curves")["parabolic"]
    assert completeness == {"critical_points": "sampled", "traces_proved_complete": False,
                            "certified_points": 0, "uncertified_points": 0}
    assert parabolic["critical_points"] == parabolic["uncertified_points"] == 0 and parabolic["uncertified"] == []
    assert (tmp_path / "events.png").stat().st_size > 10000
    assert "tangent_crossing: none (needs degree >= 4" in run.stderr


def test_exact_events_are_proved_complete_and_certified(tmp_path):
    run = subprocess.run([sys.executable, "-m", "aspect_dist", "events", "menn", "--kinds", "parabolic,flecnodal",
                          "--critical", "exact", "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    completeness = json.loads((tmp_path / "events.json").read_text())["completeness"]
    assert completeness["critical_points"] == "exact" and completeness["traces_proved_complete"]
    assert completeness["uncertified_points"] == 0 and completeness["certified_points"] > 0
    for curve in completeness["curves"].values():
        assert curve["sections_proved_complete"] and all(w["complete"] for w in curve["witness_sets"].values())
    assert "(exact)" in run.stderr


@pytest.mark.parametrize("args, message", [
    (["x**2+y**2-z**2", "--box", "-1", "1"], "singular at (0, 0, 0)"),
    (["z-x**2-y**2"], "is unbounded"),
    (["x**2+y**2+z**2-cos(x)"], "not polynomial"),
    (["torus", "--kinds", "parabolic,bogus"], "kinds"),
])
def test_events_cli_errors_are_one_line(tmp_path, args, message):
    run = subprocess.run([sys.executable, "-m", "aspect_dist", "events", *args, "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    assert message in run.stderr and len(run.stderr.strip().splitlines()) == 1
    assert "Traceback" not in run.stderr


def test_bad_arguments():
    with pytest.raises(InvalidInputError, match="kinds"):
        visual_events(example_surface("ellipsoid"), kinds=["lips"])
    with pytest.raises(InvalidInputError, match="surface"):
        visual_events("x**2+y**2+z**2-1")


@pytest.mark.parametrize("name", STORED_TANGENT_CROSSINGS)
def test_the_stored_tangent_crossings_are_tangent_crossings(name):
    """The tangent crossings the suite's graphs read back (helpers.STORED_TANGENT_CROSSINGS):
    at every point of every arc, the surface's tangent-crossing equations as they are now hold
    to 1e-8 at ``(X1, V, mu)``, ``X2 = X1 + mu V`` is the second contact along the view ``V``,
    and the two are apart inside the arc."""
    from aspect_dist.events.tracing import load_events
    from aspect_dist.surfaces.rational import implicit_of

    curve = event_curve(implicit_of(example_surface(name)), "tangent_crossing")
    values = sympy.lambdify(curve.variables, curve.equations, "numpy")
    events = load_events(stored_tangent_crossings(name))
    assert events and {e.kind for e in events} == {"tangent_crossing"}
    for e in events:
        X1, X2 = e.contact_curves
        V = e.view_curve
        mu = np.einsum("ij,ij->i", X2 - X1, V)
        assert np.allclose(X1 + mu[:, None] * V, X2, atol=1e-8)
        # an arc may end where its contacts meet (a flecnodal point); the dimpled ball's mirror
        # plane has three arcs of two coincident points, at its normal (0, ±1, 0)
        assert np.abs(mu[1:-1]).min(initial=np.inf) > 1e-3
        residual = np.array([np.broadcast_to(f, mu.shape) for f in values(*X1.T, *V.T, mu)])
        assert np.abs(residual).max() < 1e-8, f"{name}: residual {np.abs(residual).max():.1e}"
