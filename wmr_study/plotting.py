"""Plot a road map with lanes, legal directions, beams, waypoints and paths (PNG, Agg).

Uses matplotlib's object API with the Agg canvas, so the global backend is not touched.
"""
from __future__ import annotations

import math

import numpy as np


def new_figure(size):
    """A matplotlib Figure on its own Agg canvas (the global backend is not touched)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110)
    FigureCanvasAgg(fig)
    return fig


def draw_map(ax, road_map, arrows: int = 28) -> None:
    """Occupancy (grey), lanes (pale colours) and legal directions (arrows)."""
    from matplotlib.colors import ListedColormap

    ext = road_map.extent
    ax.imshow(np.where(road_map.occupancy, 0.35, 1.0), origin="lower", extent=ext,
              cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    lanes = np.ma.masked_where((road_map.lane_id == 0) | road_map.occupancy, road_map.lane_id)
    if lanes.count():
        pale = ListedColormap(["#dce9f5", "#f5e6d3", "#e0f0dc", "#f1dcef", "#f5f2cf", "#dcf2f0"])
        ax.imshow(lanes % 6, origin="lower", extent=ext, cmap=pale, vmin=0, vmax=5,
                  alpha=0.8, interpolation="nearest")
    ny, nx = road_map.shape
    step = max(1, max(ny, nx) // arrows)
    rows, cols = np.mgrid[step // 2:ny:step, step // 2:nx:step]
    d = road_map.direction[rows, cols]
    ok = ~np.isnan(d) & ~road_map.occupancy[rows, cols]
    if ok.any():
        x, y = road_map.cell_center(rows[ok], cols[ok])
        ax.quiver(x, y, np.cos(d[ok]), np.sin(d[ok]), color="#7a8ca0", scale=40, width=0.002,
                  headwidth=4)


def plot_plan(road_map, result, path_png, driven=None, title: str | None = None,
              max_beams: int = 6000) -> None:
    """Write a PNG of the map, the beams cast, waypoints, smoothed path and, if given, a
    driven trajectory (list of [x, y]) as in the paper's Figure 15."""
    from matplotlib.collections import LineCollection

    fig = new_figure((8, 8))
    ax = fig.add_subplot(1, 1, 1)
    draw_map(ax, road_map)
    beams = result.beams
    if beams:
        stride = max(1, math.ceil(len(beams) / max_beams))
        ax.add_collection(LineCollection(np.asarray(beams[::stride]), colors="#e8a33d",
                                         linewidths=0.4, alpha=0.35, label="laser beams"))
    wp, path = np.asarray(result.waypoints), np.asarray(result.path)
    if len(path):
        ax.plot(path[:, 0], path[:, 1], "-", color="#1f5fbf", lw=1.8, label="planned path")
    if len(wp):
        ax.plot(wp[:, 0], wp[:, 1], "o", ms=3.5, color="#c0392b", label="waypoints")
        ax.plot(*wp[0], "s", ms=9, color="#27ae60", label="start")
        ax.plot(*wp[-1], "*", ms=13, color="#8e44ad", label="goal")
    if result.vias:
        v = np.asarray(result.vias)
        ax.plot(v[:, 0], v[:, 1], "x", ms=7, color="k", label="via points")
    if driven is not None and len(driven):
        dr = np.asarray(driven, float)
        ax.plot(dr[:, 0], dr[:, 1], "--", color="#d35400", lw=1.4, label="driven")
    st = result.stats
    side = st.get("traffic") or "no"
    head = title or f"{st.get('planner', '').upper()} plan, {side}-hand traffic"
    ax.set_title(f"{head}\nlength {st.get('length_m', 0):.2f} m, min clearance "
                 f"{st.get('min_clearance_m', 0):.2f} m, violations {st.get('violations', 0)}",
                 fontsize=10)
    frame_map_axes(ax, road_map)
    fig.savefig(path_png)


def frame_map_axes(ax, road_map) -> None:
    """Limits, equal aspect, labels and legend of a map plot."""
    ax.set_xlim(road_map.extent[:2])
    ax.set_ylim(road_map.extent[2:])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
