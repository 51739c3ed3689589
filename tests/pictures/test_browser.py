"""The viewer page in a real browser: headless Chromium driven by selenium.

Skipped where Chromium, ChromeDriver or selenium is missing, unless ``ASPECT_DIST_REQUIRE_BROWSER``
is set (as CI does after installing them), where it fails instead.
"""

import colorsys
import json
import os
import shutil

import matplotlib.image
import numpy as np
import pytest

from aspect_dist.pictures.viewer import write_viewer
from aspect_dist.surfaces.examples import example_surface

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")


@pytest.fixture(scope="module")
def browser():
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        selenium = None
    else:
        selenium = webdriver
    if selenium is None or CHROMIUM is None or DRIVER is None:
        missing = "selenium" if selenium is None else "chromium" if CHROMIUM is None else "chromedriver"
        if os.environ.get("ASPECT_DIST_REQUIRE_BROWSER"):
            pytest.fail(f"ASPECT_DIST_REQUIRE_BROWSER is set but {missing} is missing")
        pytest.skip(f"{missing} not found")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1300,1000",
                     "--force-device-scale-factor=1"):
        options.add_argument(argument)
    driver = webdriver.Chrome(options=options, service=Service(DRIVER))
    yield driver
    driver.quit()


def click_canvas(driver, canvas, x: float, y: float) -> None:
    """Click the canvas pixel ``(x, y)`` (from its top left corner)."""
    from selenium.webdriver.common.action_chains import ActionChains

    ActionChains(driver).move_to_element_with_offset(canvas, x - canvas.size["width"] / 2,
                                                     y - canvas.size["height"] / 2).click().perform()


def shown(driver) -> dict:
    from selenium.webdriver.common.by import By

    text = lambda name: driver.find_element(By.ID, name).text
    return {"region": int(text("region-id")), "cusps": int(text("aspect-cusps")),
            "t_junctions": int(text("aspect-tjunctions")),
            "image": {"components": int(text("aspect-components")), "holes": int(text("aspect-holes"))},
            "view": json.loads(driver.find_element(By.ID, "view-dir").get_attribute("data-view"))}


def agrees(graph, page: dict) -> bool:
    """The region shown is the one :meth:`locate` finds for the direction shown, with its aspect's counts."""
    region = graph.regions[graph.locate(page["view"])]
    aspect = region.aspect_dict()
    return page["region"] == region.id and all(page[k] == aspect[k] for k in ("cusps", "t_junctions", "image"))


def test_torus_viewer_in_chromium(graphs, browser, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    g = graphs("torus")
    page = write_viewer(g, example_surface("torus"), tmp_path / "aspect_graph.html")
    browser.get(page.resolve().as_uri())
    assert int(browser.find_element(By.ID, "n-regions").text) == len(g.regions) == 6
    canvas = browser.find_element(By.ID, "sphere")
    size = canvas.size["width"]
    # two regions with different aspects: the first clicked at the sphere's centre after turning it
    # to face the region's sample view, the second clicked off centre
    first = max(g.regions, key=lambda r: r.area)
    second = max((r for r in g.regions if r.aspect_dict()["key"] != first.aspect_dict()["key"]), key=lambda r: r.area)
    browser.execute_script("viewer.lookAt(arguments[0])", first.sample_view.tolist())
    click_canvas(browser, canvas, size / 2, size / 2)
    seen = shown(browser)
    assert seen["region"] == first.id and agrees(g, seen)
    screenshot = tmp_path / "viewer.png"
    browser.save_screenshot(str(screenshot))
    off = second.sample_view + 0.5 * np.cross(second.sample_view, [0.3, 0.5, 0.8])
    browser.execute_script("viewer.lookAt(arguments[0])", (off / np.linalg.norm(off)).tolist())
    point = browser.execute_script("return viewer.screenPoint(arguments[0])", second.sample_view.tolist())
    assert point is not None and abs(point["x"] - size / 2) + abs(point["y"] - size / 2) > 40
    click_canvas(browser, canvas, point["x"], point["y"])
    seen = shown(browser)
    assert seen["region"] == second.id and agrees(g, seen)
    assert np.degrees(np.arccos(np.clip(np.dot(seen["view"], second.sample_view), -1, 1))) < 2
    # dragging turns the sphere and shows the region facing the viewer
    before = seen["view"]
    ActionChains(browser).drag_and_drop_by_offset(canvas, 60, 25).perform()
    seen = shown(browser)
    assert np.dot(seen["view"], before) < 0.99 and agrees(g, seen)
    # zoomed 20 times, 10 pixels from the centre is a direction about 0.004 rad from the facing one
    facing = seen["view"]
    browser.execute_script("viewer.zoom(20)")
    click_canvas(browser, canvas, size / 2 + 10, size / 2)
    seen = shown(browser)
    assert 0.001 < np.arccos(np.clip(np.dot(seen["view"], facing), -1, 1)) < 0.01 and agrees(g, seen)
    browser.execute_script("viewer.zoom(1)")
    assert len(browser.find_elements(By.CSS_SELECTOR, "#neighbours li")) > 0
    assert browser.find_elements(By.CSS_SELECTOR, "#aspect-drawing image")
    assert not [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    check_screenshot(screenshot, canvas.location, size, g, first)


def check_screenshot(path, origin: dict, size: int, graph, facing) -> None:
    """Not blank; the sphere's centre has the colour of the region facing the viewer, shaded;
    and at least three regions' colours are on the sphere."""
    from aspect_dist.pictures.view_maps import region_colours

    image = matplotlib.image.imread(path)[..., :3]
    assert image.std() > 0.05
    sphere = image[origin["y"]:origin["y"] + size, origin["x"]:origin["x"] + size]
    colours, _ = region_colours([r.aspect_dict()["key"] for r in graph.regions], [r.area for r in graph.regions])
    centre = sphere[size // 2 + 10, size // 2 + 10]              # beside the ring of the picked point
    hue = lambda c: colorsys.rgb_to_hsv(*c)
    assert abs(hue(centre)[0] - hue(colours[facing.id])[0]) < 0.02
    assert abs(hue(centre)[1] - hue(colours[facing.id])[1]) < 0.05
    pixels = sphere.reshape(-1, 3)
    chroma = pixels / np.maximum(pixels.sum(axis=1, keepdims=True), 1e-9)
    present = 0
    for c in colours:
        present += (np.abs(chroma - c / c.sum()).max(axis=1) < 0.004).sum() > 300
    assert present >= 3
