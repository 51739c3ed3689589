"""Figures (matplotlib, headless): the surface with its event curves (the paper's Fig. 4), the
event curves on the view sphere in longitude and latitude, the regions of the aspect graph there
with their sample views (Fig. 5a) and the gallery of their aspects (Fig. 5b)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .rays import RayCaster

COLOURS = {"lip": "tab:red", "beak_to_beak": "tab:orange", "swallowtail": "tab:blue",
           "tangent_crossing": "tab:green", "cusp_crossing": "tab:purple", "triple_point": "tab:brown"}
CURVE_NAMES = {"lip": "parabolic", "beak_to_beak": "parabolic", "swallowtail": "flecnodal"}


def surface_points(surface, per_axis: int = 70) -> np.ndarray:
    """Points of ``F = 0`` where the lines of a grid parallel to each axis cross it (for drawing)."""
    caster = RayCaster(surface)
    lo, hi = surface.box
    points = []
    for axis in range(3):
        a, b = [k for k in range(3) if k != axis]
        u, v = np.meshgrid(np.linspace(lo[a], hi[a], per_axis), np.linspace(lo[b], hi[b], per_axis))
        X = np.zeros((u.size, 3))
        X[:, a], X[:, b], X[:, axis] = u.ravel(), v.ravel(), lo[axis]
        V = np.zeros(3)
        V[axis] = 1.0
        for x, ts in zip(X, caster.hits(X, V)):
            ts = ts[(ts >= 0) & (ts <= hi[axis] - lo[axis])]
            points += [x + t * V for t in ts]
    return np.array(points).reshape(-1, 3)


def longitude_latitude(V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    V = V / np.linalg.norm(V, axis=1, keepdims=True)
    return np.arctan2(V[:, 1], V[:, 0]), np.arcsin(np.clip(V[:, 2], -1, 1))


def _sphere_line(ax, V, **style):
    """A view sphere curve in (longitude, latitude), cut where it wraps around ±π."""
    lon, lat = longitude_latitude(V)
    cut = np.flatnonzero(np.abs(np.diff(lon)) > np.pi) + 1
    for piece in np.split(np.arange(len(lon)), cut):
        ax.plot(lon[piece], lat[piece], **style)
        style.pop("label", None)


def _sphere_axes(ax, title: str, legend: bool) -> None:
    """Longitude and latitude axes over the whole view sphere, with a title (and a legend)."""
    ax.set_xlim(-np.pi, np.pi)
    ax.set_ylim(-np.pi / 2, np.pi / 2)
    ax.set_xlabel("longitude")
    ax.set_ylabel("latitude")
    ax.set_title(title)
    if legend:
        ax.legend(loc="lower left", fontsize="small")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path) -> Path:
    path = Path(path)
    fig.savefig(path, dpi=110)
    fig.clf()
    return path


def events_figure(surface, events, path: Path) -> Path:
    """Left: the surface (sampled points) with its parabolic and flecnodal curves; right: every
    event curve on the view sphere.  Written to ``path`` (PNG)."""
    plt = _pyplot()
    fig = plt.figure(figsize=(12, 5.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    P = surface_points(surface)
    if len(P):
        ax.scatter(P[:, 0], P[:, 1], P[:, 2], s=0.3, c="0.75", alpha=0.5, depthshade=False)
    shown = set()
    for e in events:
        if e.kind not in CURVE_NAMES:
            continue
        label = CURVE_NAMES[e.kind] if CURVE_NAMES[e.kind] not in shown else None
        shown.add(CURVE_NAMES[e.kind])
        X = e.surface_curve
        flecnodal = CURVE_NAMES[e.kind] == "flecnodal"       # dashed over the parabolic where they meet
        ax.plot(X[:, 0], X[:, 1], X[:, 2], color=COLOURS[e.kind], lw=1.5 if flecnodal else 3,
                ls="--" if flecnodal else "-", label=label)
    lo, hi = (P.min(axis=0), P.max(axis=0)) if len(P) else surface.box
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo)
    ax.set_title(f"{surface.name}: parabolic and flecnodal curves")
    if shown:
        ax.legend(loc="upper left")
    ax2 = fig.add_subplot(1, 2, 2)
    kinds = set()
    for e in events:
        _sphere_line(ax2, e.view_curve, color=COLOURS[e.kind], lw=1.5 if e.kind == "swallowtail" else 3,
                     ls="--" if e.kind == "swallowtail" else "-",
                     label=e.kind.replace("_", "-") if e.kind not in kinds else None)
        kinds.add(e.kind)
    _sphere_axes(ax2, "visual events on the view sphere", bool(kinds))
    fig.tight_layout()
    path = _save(fig, path)
    plt.close(fig)
    return path


def regions_figure(graph, path: Path) -> Path:
    """The view sphere in longitude and latitude (the paper's Fig. 5a): the boundaries of the
    regions coloured by event kind, each region's sample view with its id."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 5.5))
    kinds = set()
    for P, kind in graph.boundaries:
        _sphere_line(ax, np.asarray(P), color=COLOURS.get(kind, "k"), lw=1.5,
                     label=kind.replace("_", "-") if kind not in kinds else None)
        kinds.add(kind)
    lon, lat = longitude_latitude(np.array([r.sample_view for r in graph.regions]).reshape(-1, 3))
    ax.scatter(lon, lat, s=18, c="k", zorder=3)
    for r, x, y in zip(graph.regions, lon, lat):
        ax.annotate(str(r.id), (x, y), textcoords="offset points", xytext=(4, 3), fontsize=8)
    state = "opaque" if graph.opaque else "transparent"
    _sphere_axes(ax, f"{graph.surface.get('name')} ({state}): {len(graph.regions)} regions of the view sphere",
                 bool(kinds))
    fig.tight_layout()
    path = _save(fig, path)
    plt.close(fig)
    return path


def aspects_figure(graph, aspects, path: Path) -> Path:
    """The gallery of aspects (the paper's Fig. 5b): the drawn contour of each region's aspect
    seen from its sample view, cusps as dots and junctions as squares."""
    plt = _pyplot()
    n = max(len(aspects), 1)
    cols = min(n, 6)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(2.2 * cols, 2.4 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.set_axis_off()
    for ax, region, aspect in zip(axes.ravel(), graph.regions, aspects):
        for I in aspect.arcs:
            ax.plot(I[:, 0], I[:, 1], color="k", lw=1)
        for points, marker in ((aspect.cusp_points, "o"), (aspect.junction_points, "s")):
            if len(points):
                ax.scatter(points[:, 0], points[:, 1], s=12, marker=marker, color="tab:red", zorder=3)
        ax.set_aspect("equal")
        ax.set_title(f"{region.id}: {aspect.cusps} cusps, {aspect.t_junctions} T", fontsize=8)
    fig.tight_layout()
    path = _save(fig, path)
    plt.close(fig)
    return path
