"""Pictures: shaded ray casts against closed forms and the raster mask, the figures' contents,
and the self-contained viewer page (its region grid, the ``view`` command)."""

import json
import re
import subprocess
import sys

import matplotlib.image
import numpy as np
from scipy import ndimage

from aspect_dist.pictures.figures import aspects_figure, camera_view, events_figure, regions_figure
from aspect_dist.pictures.render import AMBIENT, DIFFUSE, LIGHT, MATERIAL, SHININESS, SPECULAR, Renderer
from aspect_dist.pictures.view_maps import lambert, lambert_inverse, map_frame, region_colours
from aspect_dist.pictures.viewer import viewer_data, write_viewer
from aspect_dist.surfaces.examples import example_surface
from aspect_dist.surfaces.implicit import ImplicitSurface

from raster import hole_pixels, raster_mask, raster_topology


def foreground(rgb: np.ndarray) -> np.ndarray:
    """The pixels of a picture that are not the white background."""
    return (np.abs(rgb[..., :3] - 1.0) > 0.01).any(axis=-1)


def test_sphere_is_shaded_as_the_closed_form():
    """Seen along -z, the unit sphere's pixel (a, b) has the normal (a, b, √(1 - a² - b²)) in the
    camera frame: its colour is Blinn-Phong's formula there."""
    sphere = ImplicitSurface("x**2 + y**2 + z**2 - 1", name="sphere")
    picture = Renderer(sphere).picture([0, 0, -1], 120, centre=[0, 0, 0], half_width=1.2)
    left, right, bottom, top = picture.extent
    step = (right - left) / 120
    a = left + step * (np.arange(120) + 0.5)
    A, B = np.meshgrid(a, top - step * (np.arange(120) + 0.5))
    inside = A ** 2 + B ** 2 < 1
    interior = A ** 2 + B ** 2 < (1 - 2 * step) ** 2
    assert (picture.mask == inside)[~(inside ^ (A ** 2 + B ** 2 < (1 + 2 * step) ** 2))].all()
    n = np.stack([A, B, np.sqrt(np.clip(1 - A ** 2 - B ** 2, 0, None))], axis=-1)
    light = LIGHT / np.linalg.norm(LIGHT)
    half = (light + [0, 0, 1]) / np.linalg.norm(light + [0, 0, 1])
    expected = MATERIAL * (AMBIENT + DIFFUSE * np.clip(n @ light, 0, None))[..., None] \
        + SPECULAR * (np.clip(n @ half, 0, None) ** SHININESS)[..., None]
    assert np.abs(picture.rgb[interior] - np.clip(expected, 0, 0.98)[interior]).max() < 1e-9
    assert (picture.rgb[~inside & ~(A ** 2 + B ** 2 < (1 + 2 * step) ** 2)] == 1.0).all()


def test_camera_sees_the_object_unmirrored():
    """From a camera at latitude 0, longitude 0 (on +x, looking along -x), +y is on the picture's
    right and +z up, as for anyone looking at the yz-plane from +x: the frame is a camera's, not
    its mirror image."""
    picture = Renderer(example_surface("ellipsoid")).picture(camera_view(0, 0), 32)
    right, up = picture.frame
    assert np.allclose(right, [0, 1, 0]) and np.allclose(up, [0, 0, 1])
    assert np.allclose(np.cross(right, up), -picture.view)


def test_torus_from_latitude_40_has_its_hole_where_the_raster_mask_has_it(tmp_path):
    """The shaded torus seen from latitude 40°, saved as a PNG and read back, has one piece and
    one hole, as the raster topology check, and the hole's pixels are the raster mask's up to the
    antialiased pixels of the silhouette."""
    torus = example_surface("torus")
    V = camera_view(40, 30)
    n = 400
    inside, u, basis, centre = raster_mask(torus, V, n)
    assert raster_topology(torus, V) == (1, 1)
    radius = float(u[-1])
    picture = Renderer(torus).picture(V, n, centre=centre, half_width=radius)
    matplotlib.image.imsave(tmp_path / "torus.png", picture.rgb)
    shown = foreground(matplotlib.image.imread(tmp_path / "torus.png"))
    _, pieces = ndimage.label(shown, structure=np.ones((3, 3), dtype=bool))
    holes = hole_pixels(shown)
    assert pieces == 1 and ndimage.label(holes)[1] == 1
    # each picture pixel's point of the image plane, as the raster grid's nearest pixel
    left, right, bottom, top = picture.extent
    step = (right - left) / n
    A, B = np.meshgrid(left + step * (np.arange(n) + 0.5), top - step * (np.arange(n) + 0.5))
    X = A[..., None] * picture.frame[0] + B[..., None] * picture.frame[1]
    X = X - (X @ V)[..., None] * V + (centre - (centre @ V) * V)
    index = [np.clip(np.rint(((X - centre) @ e + radius) / (2 * radius) * (n - 1)).astype(int), 0, n - 1)
             for e in basis]
    raster_holes = hole_pixels(inside)[index[0], index[1]]
    assert raster_holes.sum() > 300
    assert not (holes & ~ndimage.binary_dilation(raster_holes)).any()
    assert not (ndimage.binary_erosion(raster_holes, iterations=2) & ~holes).any()


def test_lambert_maps_are_inverse_and_equal_area():
    rng = np.random.default_rng(1)
    V = rng.normal(size=(2000, 3))
    V /= np.linalg.norm(V, axis=1, keepdims=True)
    frame = map_frame(V[:50])
    assert np.allclose(lambert_inverse(lambert(V, frame), frame), V, atol=1e-9)
    # equal area: uniform directions fall uniformly on the disc of radius 2 (half of them inside radius √2)
    rho = np.linalg.norm(lambert(V, frame), axis=1)
    assert abs((rho <= np.sqrt(2)).mean() - 0.5) < 0.04 and abs((rho <= 1).mean() - 0.25) < 0.04


def test_region_colours_share_a_hue_per_aspect():
    import colorsys

    colours, index = region_colours(["a", "b", "a", "c", "a"], [1.0, 3.0, 0.5, 0.2, 0.1])
    assert index == [1, 0, 1, 2, 1]                     # aspects by area: b (3), a (1.6), c
    hues = [colorsys.rgb_to_hsv(*c)[0] for c in colours]
    assert np.isclose(hues[0], hues[2]) and np.isclose(hues[0], hues[4])
    assert len({tuple(np.round(c, 6)) for c in colours}) == 5


def test_figures_of_the_torus(graphs, tmp_path):
    """surface.png is a shaded picture (large connected pieces of shading, not dots), regions.png
    has every region's colour, aspects.png one picture per distinct aspect."""
    g = graphs("torus")
    torus = example_surface("torus")
    events_figure(torus, g.events, tmp_path / "surface.png")
    regions_figure(g, tmp_path / "regions.png")
    aspects_figure(torus, g, tmp_path / "aspects.png")
    surface = matplotlib.image.imread(tmp_path / "surface.png")[..., :3]
    top = foreground(surface[: surface.shape[0] // 2])
    labels, n = ndimage.label(top)
    assert np.bincount(labels.ravel())[1:].max() > 0.1 * top.size
    regions = matplotlib.image.imread(tmp_path / "regions.png")[..., :3]
    colours, _ = region_colours([r.aspect_dict()["key"] for r in g.regions], [r.area for r in g.regions])
    for colour in colours:
        assert (np.abs(regions - colour).max(axis=-1) < 0.02).sum() > 200
    aspects = matplotlib.image.imread(tmp_path / "aspects.png")[..., :3]
    _, pictures = ndimage.label(ndimage.binary_closing(foreground(aspects), iterations=3))
    assert pictures >= 3


def test_viewer_page_is_self_contained(graphs, tmp_path):
    g = graphs("torus")
    page = write_viewer(g, example_surface("torus"), tmp_path / "aspect_graph.html")
    text = page.read_text()
    assert page.stat().st_size < 10_000_000
    assert not re.search(r"<script[^>]*\bsrc=|<link\b|@import|https://", text)
    assert not re.search(r"""(?:src|href)\s*=\s*["'](?!data:)""", text)
    assert set(re.findall(r"http://[^\"' ]+", text)) <= {"http://www.w3.org/2000/svg"}   # a namespace name
    data = json.loads(re.search(r'<script type="application/json" id="graph-data">(.*?)</script>', text,
                                re.S).group(1).replace("<\\/", "</"))
    assert len(data["regions"]) == 6 and all(r["picture"].startswith("data:image/png;base64,") for r in data["regions"])


def test_viewer_region_grid_agrees_with_locate(graphs):
    """The page's grid of region ids, decoded and looked up as the page does, gives the region
    of :meth:`locate` for views away from the boundaries."""
    g = graphs("torus")
    grid = viewer_data(g, example_surface("torus"))["grid"]
    ids = np.repeat(grid["runs"][0::2], grid["runs"][1::2])
    assert len(ids) == grid["width"] * grid["height"]
    rng = np.random.default_rng(3)
    V = rng.normal(size=(500, 3))
    V /= np.linalg.norm(V, axis=1, keepdims=True)
    far = np.array([min(np.arccos(np.clip(np.asarray(P) @ v, -1, 1)).min() for P, _ in g.boundaries) for v in V])
    V = V[far > np.radians(1.0)]
    lon, lat = np.arctan2(V[:, 1], V[:, 0]), np.arcsin(V[:, 2])
    j = np.minimum(((lon + np.pi) / (2 * np.pi) * grid["width"]).astype(int), grid["width"] - 1)
    i = np.minimum(((np.pi / 2 - lat) / np.pi * grid["height"]).astype(int), grid["height"] - 1)
    assert len(V) > 300 and (ids[i * grid["width"] + j] == [g.locate(v) for v in V]).all()


def test_view_command(graphs, tmp_path):
    """``view DIR`` prints where the viewer is (no screen here), building it from
    ``aspect_graph.json`` where the page is missing; a wrong DIR is a one-line error."""
    g = graphs("ellipsoid")
    g.write(tmp_path)
    run = subprocess.run([sys.executable, "-m", "aspect_dist", "view", str(tmp_path), "--no-browser"],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "aspect_graph.html").exists() and str((tmp_path / "aspect_graph.html").resolve()) in run.stdout
    missing = subprocess.run([sys.executable, "-m", "aspect_dist", "view", str(tmp_path / "nowhere")],
                             capture_output=True, text=True, timeout=120)
    assert missing.returncode == 2 and missing.stderr.count("\n") == 1 and "DIR:" in missing.stderr


def test_pictures_on_worker_processes_are_the_local_ones():
    """Pictures drawn as tasks on two worker processes are the in-process pictures, to 8 bits."""
    from aspect_dist.pictures.render import pictures_at

    torus = example_surface("torus")
    views = [camera_view(40, 30), camera_view(-10, 100), camera_view(90, 0)]
    remote = pictures_at(torus, views, 64, backend="processes", workers=2)
    renderer = Renderer(torus)
    for V, picture in zip(views, remote):
        local = renderer.picture(V, 64)
        assert np.allclose(picture.extent, local.extent) and np.allclose(picture.frame, local.frame)
        assert (picture.mask == local.mask).all() and np.abs(picture.rgb - local.rgb).max() <= 0.5 / 255 + 1e-12
