"""Figures (matplotlib, headless): the shaded surface with its parabolic and flecnodal curves (the
paper's Fig. 4), the regions of the view sphere filled with their aspects' colours (Fig. 5a) and
the gallery of aspects, each drawn over the object seen from a view in it (Fig. 5b).

Pictures of the object are exact ray casts (:mod:`.render`); maps of the view sphere are the
equal-area halves of :mod:`.view_maps`, centred on the event curves, with a stretched chart of
the band they lie in where they do and a close-up where sample views crowd.  Region colours come
from :func:`~aspect_dist.pictures.view_maps.region_colours`, shared with the viewer page.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .render import Renderer, pictures_at
from .view_maps import (
    band_coordinates,
    band_frame,
    band_grid,
    frame_about,
    front_runs,
    globe,
    hemisphere_grid,
    hemispheres,
    lambert,
    lambert_inverse,
    map_frame,
    oblique_view,
    region_colours,
)

COLOURS = {"lip": "tab:red", "beak_to_beak": "tab:orange", "swallowtail": "tab:blue",
           "tangent_crossing": "tab:green", "cusp_crossing": "tab:purple", "triple_point": "tab:brown"}
CURVE_NAMES = {"lip": "parabolic", "beak_to_beak": "parabolic", "swallowtail": "flecnodal"}
SURFACE_VIEWS = ((35.0, -60.0), (-35.0, 120.0))    # (latitude, longitude) of the cameras of surface.png
PICTURE_PIXELS = 320
MAP_PIXELS = 360
CROWD, CROWD_RADIUS = 5, 0.2   # five sample views within 0.2 rad of one get a close-up map
DETAIL = 0.05           # two cusps or junctions closer than this, over the picture's width, get a close-up


def camera_view(latitude: float, longitude: float) -> np.ndarray:
    """The viewing direction of a camera at ``latitude``, ``longitude`` (degrees) looking at the object."""
    lat, lon = np.radians(latitude), np.radians(longitude)
    return -np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, path) -> Path:
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _kind_label(kind: str) -> str:
    return kind.replace("_", "-")


def draw_on_picture(ax, renderer: Renderer, picture, X: np.ndarray, colour, lw: float = 2.0) -> None:
    """The surface polyline ``X`` ``(K, 3)`` over ``picture``: solid where seen, dotted and thin where hidden."""
    X = np.asarray(X, float).reshape(-1, 3)
    if len(X) < 2:
        return
    seen = renderer.visible(picture.view, X)
    S = picture.screen(X)
    for run in _runs_of(seen):
        style = dict(lw=lw) if seen[run[-1]] else dict(lw=0.9, ls=(0, (2, 2)), alpha=0.75)
        ax.plot(S[run, 0], S[run, 1], color=colour, **style)


def _runs_of(flags: np.ndarray) -> list[np.ndarray]:
    """Index runs of equal flags, each sharing its first point with the previous run's last."""
    cuts = np.flatnonzero(flags[1:] != flags[:-1]) + 1
    bounds = np.r_[0, cuts, len(flags)]
    return [np.arange(max(a - 1, 0), b) for a, b in zip(bounds[:-1], bounds[1:])]


def show_picture(ax, picture, title: str) -> None:
    ax.imshow(picture.rgb, extent=picture.extent, origin="upper", interpolation="bilinear")
    ax.set_xlim(picture.extent[0], picture.extent[1])
    ax.set_ylim(picture.extent[2], picture.extent[3])
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(title, fontsize=9)


def _hemisphere_axes(ax, title: str) -> None:
    r = np.sqrt(2)
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(r * np.cos(t), r * np.sin(t), color="0.4", lw=0.8)
    ax.set_xlim(-1.05 * r, 1.05 * r)
    ax.set_ylim(-1.05 * r, 1.05 * r)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(title, fontsize=9)


def _half_title(frame: np.ndarray, k: int) -> str:
    C = frame[2]
    return f"{'half' if k == 0 else 'opposite half'} about V = ({C[0]:.2f}, {C[1]:.2f}, {C[2]:.2f})"


def _curves_on_map(ax, curves, frame: np.ndarray, legend: set) -> None:
    """View sphere polylines ``[(P, kind), ...]`` on the half about ``frame[2]`` (Lambert)."""
    for P, kind in curves:
        P = np.asarray(P, float).reshape(-1, 3)
        for run in front_runs(P, frame[2], slack=0.02):
            xy = lambert(P[run], frame)
            ax.plot(xy[:, 0], xy[:, 1], color=COLOURS.get(kind, "k"), lw=_map_width(kind),
                    label=_kind_label(kind) if kind not in legend else None)
            legend.add(kind)


def _band_title(band) -> str:
    frame, lo, hi = band
    N = frame[2]
    return (f"the band of the view sphere within {np.degrees(max(-lo, hi)):.0f}° of the great circle "
            f"normal to ({N[0]:.2f}, {N[1]:.2f}, {N[2]:.2f}), latitude stretched")


def _band_axes(ax, band) -> tuple[float, float]:
    """Axes of the band chart; returns its latitude range (the band with a margin)."""
    _, lo, hi = band
    margin = 0.25 * (hi - lo) + 0.02
    lo, hi = lo - margin, hi + margin
    ax.set_xlim(-np.pi, np.pi)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("longitude about the normal (rad)")
    ax.set_ylabel("latitude (rad)")
    ax.set_title(_band_title(band), fontsize=9)
    return lo, hi


def _curves_on_band(ax, curves, frame: np.ndarray, legend: set) -> None:
    """View sphere polylines ``[(P, kind), ...]`` in the band chart about ``frame[2]``, cut at the seam."""
    for P, kind in curves:
        xy = band_coordinates(P, frame)
        cut = np.flatnonzero(np.abs(np.diff(xy[:, 0])) > np.pi) + 1
        for piece in np.split(np.arange(len(xy)), cut):
            ax.plot(xy[piece, 0], xy[piece, 1], color=COLOURS.get(kind, "k"), lw=_map_width(kind),
                    label=_kind_label(kind) if kind not in legend else None)
            legend.add(kind)


def _map_width(kind: str) -> float:
    return 2.8 if kind in ("lip", "beak_to_beak") else 1.4


def events_figure(surface, events, path: Path) -> Path:
    """Top: the shaded surface from above and from below with its parabolic and flecnodal curves
    (hidden parts dashed); bottom: every event curve on the two halves of the view sphere.
    Written to ``path`` (PNG)."""
    plt = _pyplot()
    from matplotlib.lines import Line2D

    fig, axes = plt.subplots(2, 2, figsize=(11, 10.5))
    renderer = Renderer(surface)
    for ax, (lat, lon) in zip(axes[0], SURFACE_VIEWS):
        picture = renderer.picture(camera_view(lat, lon), PICTURE_PIXELS)
        show_picture(ax, picture, f"{surface.name} seen from latitude {lat:.0f}°, longitude {lon:.0f}°")
        shown = set()
        for e in events:
            if e.kind in CURVE_NAMES:
                draw_on_picture(ax, renderer, picture, e.surface_curve, COLOURS[e.kind],
                                lw=1.3 if e.kind == "swallowtail" else 3.4)
                shown.add(e.kind)
        if shown:
            ax.legend(handles=[Line2D([], [], color=COLOURS[k], lw=2, label=f"{CURVE_NAMES[k]} ({_kind_label(k)})")
                               for k in sorted(shown)], loc="upper left", fontsize="small",
                      title="solid: seen, dotted: hidden", title_fontsize="x-small")
    curves = [(np.asarray(e.view_curve).reshape(-1, 3), e.kind) for e in events]
    points = np.concatenate([P for P, _ in curves]) if curves else np.zeros((0, 3))
    band = band_frame(points)
    legend: set = set()
    if band is not None:
        for ax in axes[1]:
            ax.remove()
        ax = fig.add_subplot(2, 1, 2)
        _band_axes(ax, band)
        _curves_on_band(ax, curves, band[0], legend)
        legend_axes = ax
    else:
        for k, (ax, half) in enumerate(zip(axes[1], hemispheres(map_frame(points)))):
            _hemisphere_axes(ax, "visual events, " + _half_title(half, k))
            _curves_on_map(ax, curves, half, legend)
            if not curves:
                ax.text(0, 0, "no visual event", ha="center", va="center", color="0.4")
        legend_axes = axes[1][0]
    if legend:
        fig.legend(*legend_axes.get_legend_handles_labels(), loc="lower center", ncol=len(legend), fontsize="small",
                   frameon=False)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return _save(plt, fig, path)


def _region_image(graph, colours: np.ndarray, mask: np.ndarray, V: np.ndarray, shade=None) -> np.ndarray:
    image = np.ones(mask.shape + (4,))
    image[..., 3] = 0.0
    rgb = colours[graph.locate_many(V)]
    if shade is not None:
        rgb = rgb * shade[:, None]
    image[mask, :3], image[mask, 3] = rgb, 1.0
    return image


def regions_figure(graph, path: Path) -> Path:
    """The regions of the view sphere (the paper's Fig. 5a), each filled with its colour (one hue
    per aspect): the two equal-area halves centred on the boundaries, a close-up of the most
    crowded sample views, the sphere seen from outside, and above them the band chart where the
    boundaries lie in a band; boundaries coloured by event, sample views with their region ids."""
    plt = _pyplot()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    keys = [r.aspect_dict()["key"] for r in graph.regions]
    colours, aspect_of = region_colours(keys, [r.area for r in graph.regions])
    points = np.concatenate([np.asarray(P).reshape(-1, 3) for P, _ in graph.boundaries]) \
        if graph.boundaries else np.zeros((0, 3))
    frame, band = map_frame(points), band_frame(points)
    views = np.array([r.sample_view for r in graph.regions]).reshape(-1, 3)
    crowd = crowded_views(views)
    rows, cols = 1 if band is None else 2, 3 if crowd is None else 4
    fig = plt.figure(figsize=(4.6 * cols, 6.4 * rows))
    legend: set = set()
    if band is not None:
        _band_panel(fig.add_subplot(2, 1, 1), graph, colours, band, views, legend)
    for k, half in enumerate(hemispheres(frame)):
        _half_panel(fig.add_subplot(rows, cols, cols * (rows - 1) + k + 1), graph, colours, half, views, k, legend)
    if crowd is not None:
        _close_up_panel(fig.add_subplot(rows, cols, cols * rows - 1), graph, colours, crowd, views, legend)
    _globe_panel(fig.add_subplot(rows, cols, cols * rows), graph, colours, frame, views)
    state = "opaque" if graph.opaque else "transparent"
    fig.suptitle(f"{graph.surface.get('name')} ({state}): {len(graph.regions)} regions, "
                 f"{len(set(keys))} distinct aspects", fontsize=12)
    handles = [Line2D([], [], color=COLOURS.get(k, "k"), lw=2, label=_kind_label(k)) for k in sorted(legend)]
    first: dict[int, int] = {}
    for r, a in enumerate(aspect_of):
        first.setdefault(a, r)
    for a in sorted(first)[:12]:
        d = graph.regions[first[a]].aspect_dict()
        handles.append(Patch(color=colours[first[a]], label=f"aspect {a}: {d['cusps']} cusps, {d['t_junctions']} T"))
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 6), fontsize="small", frameon=False)
    fig.tight_layout(rect=(0, 0.08 / rows, 1, 1 - 0.05 / rows))
    return _save(plt, fig, path)


def _band_panel(ax, graph, colours, band, views, legend: set) -> None:
    lo, hi = _band_axes(ax, band)
    V = band_grid(band[0], lo, hi, 3 * MAP_PIXELS, MAP_PIXELS)
    ax.imshow(colours[graph.locate_many(V)].reshape(MAP_PIXELS, 3 * MAP_PIXELS, 3), extent=(-np.pi, np.pi, lo, hi),
              origin="upper", aspect="auto")
    _curves_on_band(ax, graph.boundaries, band[0], legend)
    xy = band_coordinates(views, band[0])
    _label_points(ax, [(r, x, y) for r, (x, y) in enumerate(xy) if lo < y < hi])


def _half_panel(ax, graph, colours, half, views, k: int, legend: set) -> None:
    mask, V = hemisphere_grid(half, MAP_PIXELS)
    r2 = np.sqrt(2)
    ax.imshow(_region_image(graph, colours, mask, V), extent=(-r2, r2, -r2, r2), origin="upper")
    _hemisphere_axes(ax, _half_title(half, k))
    _curves_on_map(ax, graph.boundaries, half, legend)
    _label_views(ax, views, half[2], lambda P: lambert(P, half))


def _close_up_panel(ax, graph, colours, crowd, views, legend: set) -> None:
    """The disc of angular radius ``extent`` about ``centre`` (Lambert, nearly true angles)."""
    centre, extent = crowd
    frame = frame_about(centre)
    u = (np.arange(MAP_PIXELS) + 0.5) / MAP_PIXELS * 2 * extent - extent
    x, y = np.meshgrid(u, -u)
    V = lambert_inverse(np.stack([x.ravel(), y.ravel()], axis=1), frame)
    ax.imshow(colours[graph.locate_many(V)].reshape(MAP_PIXELS, MAP_PIXELS, 3), extent=(-extent, extent, -extent, extent),
              origin="upper")
    _curves_on_map(ax, graph.boundaries, frame, legend)
    near = [r for r, v in enumerate(views) if (np.abs(lambert(v[None], frame)[0]) < extent).all() and v @ centre > 0]
    _label_points(ax, [(r, *lambert(views[r][None], frame)[0]) for r in near])
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"close-up: {np.degrees(extent):.1f}° about ({centre[0]:.2f}, {centre[1]:.2f}, {centre[2]:.2f})",
                 fontsize=9)


def _globe_panel(ax, graph, colours, frame, views) -> None:
    mask, V, shade, (right, up, w) = globe(oblique_view(frame), MAP_PIXELS)
    ax.imshow(_region_image(graph, colours, mask, V, shade), extent=(-1, 1, -1, 1), origin="upper")
    for P, kind in graph.boundaries:
        P = np.asarray(P, float).reshape(-1, 3)
        for run in front_runs(P, w):
            ax.plot(P[run] @ right, P[run] @ up, color=COLOURS.get(kind, "k"), lw=_map_width(kind))
    _label_views(ax, views, w, lambda P: np.stack([P @ right, P @ up], axis=1))
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(np.cos(t), np.sin(t), color="0.4", lw=0.8)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title("the view sphere seen from outside", fontsize=9)


def crowded_views(views: np.ndarray, radius: float = CROWD_RADIUS):
    """Where sample views crowd: ``(centre, extent)`` of the disc holding the most views within
    ``radius`` (rad) of one of them, at least :data:`CROWD` of them; None where none is so crowded."""
    if len(views) < CROWD:
        return None
    angles = np.arccos(np.clip(views @ views.T, -1, 1))
    near = angles < radius
    best = int(np.argmax(near.sum(axis=1)))
    if near[best].sum() < CROWD:
        return None
    members = views[near[best]]
    centre = members.sum(axis=0) / np.linalg.norm(members.sum(axis=0))
    extent = 1.4 * float(np.arccos(np.clip(members @ centre, -1, 1)).max()) + 0.01
    return centre, extent


def _label_views(ax, views: np.ndarray, centre: np.ndarray, project) -> None:
    """Sample views on the side ``·centre > 0`` as dots with their region ids."""
    front = [r for r, v in enumerate(views) if v @ centre > 0]
    if front:
        xy = project(views[front])
        _label_points(ax, [(r, x, y) for r, (x, y) in zip(front, xy)])


def _label_points(ax, labelled) -> None:
    """Dots with region ids: ``[(id, x, y), ...]``."""
    for r, x, y in labelled:
        ax.scatter([x], [y], s=10, c="k", zorder=3)
        ax.annotate(str(r), (x, y), textcoords="offset points", xytext=(3, 2), fontsize=7, zorder=4)


def distinct_aspects(graph) -> list[tuple[int, list[int]]]:
    """``[(representative region, regions with that aspect), ...]``, aspects by the area they
    cover (the numbering of :func:`~aspect_dist.pictures.view_maps.region_colours`); the representative
    is the largest region."""
    keys = [r.aspect_dict()["key"] for r in graph.regions]
    _, aspect_of = region_colours(keys, [r.area for r in graph.regions])
    groups: dict[int, list[int]] = {}
    for r, a in enumerate(aspect_of):
        groups.setdefault(a, []).append(r)
    return [(max(rs, key=lambda r: graph.regions[r].area), rs) for _, rs in sorted(groups.items())]


def region_aspect(surface, graph, region):
    """The region's :class:`~aspect_dist.graph.contour.Aspect` with its drawing (recomputed at the
    sample view when the graph was read back from disk, which keeps only the counts)."""
    from ..graph.contour import Aspect, aspect_at

    if isinstance(region.aspect, Aspect):
        return region.aspect
    return aspect_at(surface, region.sample_view, opaque=graph.opaque, seed=graph.seed)


def draw_aspect(ax, picture, aspect) -> None:
    """The aspect's drawn contour over ``picture``: arcs in black, cusps as red dots, T-junctions
    (crossings, for a transparent object) as blue squares."""
    for I in aspect.arcs:
        S = picture.from_image_basis(I, aspect.basis)
        ax.plot(S[:, 0], S[:, 1], color="k", lw=1.1)
    for points, marker, colour in ((aspect.cusp_points, "o", "tab:red"), (aspect.junction_points, "s", "tab:blue")):
        if len(points):
            S = picture.from_image_basis(points, aspect.basis)
            ax.scatter(S[:, 0], S[:, 1], s=22, marker=marker, color=colour, zorder=3, edgecolors="white",
                       linewidths=0.5)


def aspects_figure(surface, graph, path: Path, executor=None) -> Path:
    """The gallery of distinct aspects (the paper's Fig. 5b): for each, the shaded object seen
    from the sample view of its largest region with the drawn contour over it, the regions that
    share it, and beside it a close-up of its cusps and junctions where they are small.  The
    pictures are drawn on ``executor`` (in this process where None)."""
    plt = _pyplot()
    groups = distinct_aspects(graph)
    pairs = min(max(len(groups), 1), 2)
    rows = (max(len(groups), 1) + pairs - 1) // pairs
    fig, axes = plt.subplots(rows, 2 * pairs, figsize=(6.4 * pairs, 3.6 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.set_axis_off()
    renderer = Renderer(surface)
    pictures = pictures_at(surface, [graph.regions[r].sample_view for r, _ in groups], 220, executor=executor)
    for a, ((r, members), picture) in enumerate(zip(groups, pictures)):
        ax, zoom_ax = axes[a // pairs][2 * (a % pairs)], axes[a // pairs][2 * (a % pairs) + 1]
        aspect = region_aspect(surface, graph, graph.regions[r])
        show_picture(ax, picture, f"aspect {a}: {aspect.cusps} cusps, {aspect.t_junctions} T, "
                                  f"{aspect.components} piece{'s' * (aspect.components != 1)}, "
                                  f"{aspect.holes} hole{'s' * (aspect.holes != 1)}\n"
                                  f"regions {_id_list(members)}")
        draw_aspect(ax, picture, aspect)
        close = _close_up(renderer, picture, aspect)
        if close is not None:
            zoomed, factor = close
            show_picture(zoom_ax, zoomed, f"its smallest detail, ×{factor:.0f}")
            draw_aspect(zoom_ax, zoomed, aspect)
            zoom_ax.set_xlim(zoomed.extent[0], zoomed.extent[1])
            zoom_ax.set_ylim(zoomed.extent[2], zoomed.extent[3])
    fig.tight_layout()
    return _save(plt, fig, path)


def _close_up(renderer: Renderer, picture, aspect):
    """A picture zoomed on the aspect's smallest detail, the two closest of its cusps and
    junctions, and its magnification; None where no two are closer than :data:`DETAIL` of the
    picture's width."""
    from scipy.spatial.distance import pdist, squareform

    points = np.concatenate([aspect.cusp_points, aspect.junction_points]).reshape(-1, 2)
    if len(points) < 2:
        return None
    S = picture.from_image_basis(points, aspect.basis)
    width = picture.extent[1] - picture.extent[0]
    D = squareform(pdist(S))
    np.fill_diagonal(D, np.inf)
    i, j = np.unravel_index(np.argmin(D), D.shape)
    if D[i, j] > DETAIL * width:
        return None
    half = max(2.5 * D[i, j], width / 2000)
    centre = 0.5 * (S[i] + S[j]) @ picture.frame + (renderer.centre @ picture.view) * picture.view
    return renderer.picture(picture.view, 220, centre=centre, half_width=half), width / (2 * half)


def _id_list(ids: list[int], most: int = 12) -> str:
    ids = sorted(ids)
    text = ", ".join(map(str, ids[:most]))
    return text + (f" and {len(ids) - most} more" if len(ids) > most else "")
