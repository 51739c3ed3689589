"""The interactive aspect graph viewer: one self-contained HTML file (``aspect_graph.html``).

The page draws the view sphere on a canvas with about 200 lines of plain JavaScript (no
library, no network): each pixel's direction is looked up in a grid of region ids (a
longitude/latitude grid of :data:`GRID_WIDTH` by :data:`GRID_HEIGHT` cells in the graph's frame,
computed here by :meth:`~aspect_dist.graph.aspect_graph.AspectGraph.locate` and run-length coded), shaded and
overdrawn with the visible event curves.  Dragging turns the sphere and shows the region facing
the viewer, the wheel zooms in on it (up to 200 times, for the smallest regions), a click picks
a direction.  The panel then shows the region's id, area and aspect
counts, the object seen from the region's sample view (pre-rendered by :mod:`.render`, a PNG in
the page) with the aspect's contour, cusps and T-junctions drawn over it, and the adjacent regions
with the events that separate them.

The page exposes ``window.viewer`` (``lookAt(v)``, ``show(v)``, ``screenPoint(v)``,
``zoom(factor)``, ``regionAt(v)``, ``data``) for scripts and tests.
"""

from __future__ import annotations

import base64
import io
import json
from importlib import resources
from pathlib import Path

import numpy as np

from .figures import COLOURS, region_aspect
from .render import pictures_at
from .view_maps import map_frame, oblique_view, region_colours

GRID_WIDTH, GRID_HEIGHT = 1440, 720     # the region grid: 0.25° cells
PICTURE_PIXELS = 200                    # the pre-rendered picture of each region
CURVE_POINTS = 400                      # most points kept of a boundary polyline
TEMPLATE_PACKAGE = "aspect_dist.pictures.assets"


def write_viewer(graph, surface, path, executor=None) -> Path:
    """Write the viewer of ``graph`` (an :class:`~aspect_dist.graph.aspect_graph.AspectGraph` of ``surface``)
    to ``path``, the regions' pictures drawn on ``executor`` (in this process where None);
    returns the path."""
    path = Path(path)
    files = resources.files(TEMPLATE_PACKAGE)
    page = files.joinpath("viewer.html").read_text()
    data = json.dumps(viewer_data(graph, surface, executor), separators=(",", ":"), allow_nan=False)
    page = (page.replace("/*VIEWER_CSS*/", files.joinpath("viewer.css").read_text())
                .replace("/*VIEWER_JS*/", files.joinpath("viewer.js").read_text())
                .replace("__TITLE__", _escape(str(graph.surface.get("name"))))
                .replace("__DATA__", data.replace("</", "<\\/")))
    path.write_text(page)
    return path


def viewer_data(graph, surface, executor=None) -> dict:
    """What the page shows, as plain data (see the module docstring)."""
    keys = [r.aspect_dict()["key"] for r in graph.regions]
    colours, aspect_of = region_colours(keys, [r.area for r in graph.regions])
    points = np.concatenate([np.asarray(P).reshape(-1, 3) for P, _ in graph.boundaries]) \
        if graph.boundaries else np.zeros((0, 3))
    frame = map_frame(points)
    pictures = pictures_at(surface, [r.sample_view for r in graph.regions], PICTURE_PIXELS, executor=executor)
    neighbours: dict[int, dict[int, set]] = {r.id: {} for r in graph.regions}
    for i, j, kind in graph.edges:
        neighbours[i].setdefault(j, set()).add(kind)
        neighbours[j].setdefault(i, set()).add(kind)
    regions = []
    for r, region in enumerate(graph.regions):
        regions.append({"id": region.id, "area": float(region.area),
                        "sample_view": np.round(np.asarray(region.sample_view, float), 6).tolist(),
                        "aspect": region.aspect_dict(), "aspect_index": aspect_of[r],
                        "colour": "#" + "".join(f"{int(round(255 * c)):02x}" for c in colours[r]),
                        "neighbours": [{"region": n, "events": sorted(k)} for n, k in sorted(neighbours[region.id].items())],
                        **_picture(pictures[r], region_aspect(surface, graph, region))})
    c = graph.completeness
    return {"surface": graph.surface.get("name"), "opaque": bool(graph.opaque), "regions": regions,
            "n_aspects": len(set(aspect_of)), "n_edges": len(graph.edges),
            "boundaries": [{"event": kind, "points": _decimated(P)} for P, kind in graph.boundaries],
            "event_colours": {k: _hex(v) for k, v in COLOURS.items()},
            "grid": region_grid(graph),
            "start_view": oblique_view(frame).tolist(),
            "completeness": None if c is None else
            (f"critical points {c['critical_points']}, traces {'' if c['traces_proved_complete'] else 'not '}"
             f"proved complete, {c['certified_points']} points certified, {c['uncertified_points']} not")}


def region_grid(graph) -> dict:
    """The region of every cell of the longitude/latitude grid, run-length coded in row order:
    ``{"width", "height", "runs": [id, count, id, count, ...]}``, row 0 at latitude ``+π/2``."""
    lon = -np.pi + (np.arange(GRID_WIDTH) + 0.5) / GRID_WIDTH * 2 * np.pi
    lat = np.pi / 2 - (np.arange(GRID_HEIGHT) + 0.5) / GRID_HEIGHT * np.pi
    L, F = np.meshgrid(lon, lat)
    V = np.stack([np.cos(F) * np.cos(L), np.cos(F) * np.sin(L), np.sin(F)], axis=-1).reshape(-1, 3)
    ids = graph.locate_many(V)
    change = np.flatnonzero(np.diff(ids) != 0) + 1
    starts = np.r_[0, change]
    counts = np.diff(np.r_[starts, len(ids)])
    return {"width": GRID_WIDTH, "height": GRID_HEIGHT,
            "runs": np.stack([ids[starts], counts], axis=1).ravel().tolist()}


def _picture(picture, aspect) -> dict:
    """The region's pre-rendered picture (a PNG data URI) and its aspect's drawing in the
    picture's unit square (``x`` right, ``y`` down)."""
    import matplotlib.image

    buffer = io.BytesIO()
    matplotlib.image.imsave(buffer, picture.rgb, format="png")
    left, right, bottom, top = picture.extent

    def unit(I):
        S = picture.from_image_basis(I, aspect.basis)
        return np.round(np.stack([(S[:, 0] - left) / (right - left), (top - S[:, 1]) / (top - bottom)], axis=1),
                        4).tolist()

    return {"picture": "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii"),
            "drawing": {"arcs": [unit(I[_decimation(len(I))]) for I in aspect.arcs],
                        "cusps": unit(aspect.cusp_points), "junctions": unit(aspect.junction_points)}}


def _decimation(n: int) -> np.ndarray:
    """At most :data:`CURVE_POINTS` indices of ``0 .. n - 1``, the ends kept."""
    return np.unique(np.r_[np.linspace(0, n - 1, min(n, CURVE_POINTS)).round().astype(int), n - 1]) if n else \
        np.zeros(0, dtype=int)


def _decimated(P) -> list:
    P = np.asarray(P, float).reshape(-1, 3)
    return np.round(P[_decimation(len(P))], 4).tolist()


def _hex(name: str) -> str:
    from matplotlib.colors import to_hex

    return to_hex(name)


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
