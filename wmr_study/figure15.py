"""Figure 15 of the paper from a roundabout trace: map, planned path, driven and KF paths.

``figure15(trace, png)`` reads everything from the trace itself: the map from ``/map``
(foxglove.Grid), the plan from ``/plan/path`` and ``/plan/beams`` (SceneUpdate), the
poses from the signal channels ``/ref/pose``, ``/robot/plant/pose`` and ``/controller/kf/pose``. So the
figure shows what was run, ``--set`` overrides included. With ``params`` (the
``roundabout_reference`` block's parameters) the map and plan are rebuilt from them
instead (lane colours and direction arrows as in ``cosim plan --png``).

Numbers returned (mm): tracking error e = ref.pose[0:2] - robot.plant.pose[0:2] (max and RMS per
axis, and of |e|), KF estimation error controller.kf.pose[0:2] - robot.plant.pose[0:2], and the driven
path's distance to the planned path (cross-track, max and RMS); with ``/controller/fuzzy/saturated``
recorded, the share of samples in which the fuzzy IN (Tables 1-2) sits at an outer value.
"""
from __future__ import annotations

import math
import os
from typing import Any, Mapping

import numpy as np

from cosim import TraceError
from cosim.recording import read_messages, read_signals

from blocks.roundabout import scene
from blocks.roundabout.reference_block import RoundaboutReference

from .plotting import draw_map, frame_map_axes, new_figure

from .signals import KF_TOPIC as KF, MEAS_TOPIC as MEAS, PLANT_TOPIC as PLANT, REF_TOPIC as REF
from .signals import SATURATED_TOPIC as SATURATED


def read_plan(trace: str | os.PathLike):
    """(RoadMap, PlanResult) from a trace's /map, /plan/path and /plan/beams messages."""
    found: dict[str, dict] = {}
    for topic, _, _, message in read_messages(trace, ["/map", "/plan/path", "/plan/beams"]):
        found.setdefault(topic, message)
    if "/map" not in found or "/plan/path" not in found:
        raise TraceError(f"{trace}: no /map and /plan/path messages (not a roundabout_reference "
                         "run, or publish: false)")
    return (scene.road_map_from_grid(found["/map"]),
            scene.plan_from_scenes(found["/plan/path"], found.get("/plan/beams")))


def _xy(signals, topic: str):
    if topic not in signals:
        return None
    s = signals[topic]
    return s.t_ns, s.columns("x", "y")


def _common(a, b):
    t, ia, ib = np.intersect1d(a[0], b[0], return_indices=True)
    return t, a[1][ia], b[1][ib]


def _max_rms_mm(e: np.ndarray) -> tuple[float, float]:
    e = np.abs(e[np.isfinite(e)])
    if e.size == 0:
        return math.nan, math.nan
    return float(e.max() * 1e3), float(math.sqrt(np.mean(e * e)) * 1e3)


def _pair_stats(prefix: str, a, b) -> dict[str, float]:
    _, pa, pb = _common(a, b)
    e = pa - pb
    out = {}
    for name, col in (("x", e[:, 0]), ("y", e[:, 1]), ("norm", np.hypot(e[:, 0], e[:, 1]))):
        out[f"{prefix}_max_{name}_mm"], out[f"{prefix}_rms_{name}_mm"] = _max_rms_mm(col)
    return out


def distance_to_path(points: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Distance [m] of each point to the polyline ``path`` (nearest segment)."""
    from scipy.spatial import cKDTree

    a, b = path[:-1], path[1:]
    ab = b - a
    tree = cKDTree(0.5 * (a + b))
    seg_len = float(np.hypot(*ab.T).max())
    near = tree.query_ball_point(points, r=seg_len + 0.5)
    out = np.empty(len(points))
    for i, (p, idx) in enumerate(zip(points, near)):
        idx = np.asarray(idx if idx else [tree.query(p)[1]])
        u = np.clip(np.einsum("ij,ij->i", p - a[idx], ab[idx]) /
                    np.maximum(np.einsum("ij,ij->i", ab[idx], ab[idx]), 1e-12), 0.0, 1.0)
        out[i] = np.hypot(*(a[idx] + u[:, None] * ab[idx] - p).T).min()
    return out


def tracking_numbers(signals: Mapping, path) -> dict[str, float]:
    """The error numbers (mm) of a run from its signals and the planned path."""
    ref, plant, kf = _xy(signals, REF), _xy(signals, PLANT), _xy(signals, KF)
    if ref is None or plant is None:
        raise TraceError(f"the trace lacks {REF} or {PLANT} (record ref.pose and robot.plant.pose)")
    out = _pair_stats("tracking", ref, plant)
    if kf is not None:
        out.update(_pair_stats("kf", kf, plant))
    d = distance_to_path(plant[1][np.all(np.isfinite(plant[1]), axis=1)], np.asarray(path, float))
    out["path_max_mm"], out["path_rms_mm"] = _max_rms_mm(d)
    out["duration_s"] = float((plant[0][-1] - plant[0][0]) * 1e-9)
    if SATURATED in signals:
        sig = signals[SATURATED]
        flag = np.asarray(sig.fields[next(iter(sig.fields))], float).ravel()
        out["in_saturated_share"] = float(np.mean(flag > 0.5)) if flag.size else math.nan
    return out


def plan_from_params(params: Mapping[str, Any]):
    """(RoadMap, PlanResult) as a ``roundabout_reference`` block with ``params`` plans them:
    the block built as a Python object, its parameters coerced, its check() run."""
    values = {p.name: p.coerce(params[p.name]) for p in RoundaboutReference.params
              if p.name in params}
    block = RoundaboutReference("ref", values)
    block.check()
    return block.road_map, block.plan


def _plan_of(trace, params):
    return read_plan(trace) if params is None else plan_from_params(params)


def figure15(trace: str | os.PathLike, png: str | os.PathLike,
             params: Mapping[str, Any] | None = None, title: str | None = None) -> dict:
    """Draw map, beams, planned path, driven (plant) and KF paths of ``trace`` into ``png``
    with the tracking errors over time; return the numbers of :func:`tracking_numbers`."""
    road_map, result = _plan_of(trace, params)
    signals = read_signals(trace, [REF, PLANT, KF, MEAS, SATURATED])
    numbers = tracking_numbers(signals, result.path)
    fig = new_figure((14, 10.5))
    ax = fig.add_axes((0.05, 0.33, 0.5, 0.62))
    zoom = fig.add_axes((0.62, 0.33, 0.36, 0.55))
    for a in (ax, zoom):
        draw_map(a, road_map)
        _draw_plan(a, result)
        for topic, style, label in _PATHS:
            xy = _xy(signals, topic)
            if xy is not None:
                a.plot(xy[1][:, 0], xy[1][:, 1], label=label, **style)
    _zoom(ax, zoom, signals)
    st = result.stats
    side = st.get("traffic") or "no"
    ax.set_title((title or f"{str(st.get('planner', '')).upper()} plan and RAC-AFC-KF run, "
                  f"{side}-hand traffic") +
                 f"\ntracking error max {numbers['tracking_max_norm_mm']:.2f} mm, RMS "
                 f"{numbers['tracking_rms_norm_mm']:.2f} mm; off the planned path max "
                 f"{numbers['path_max_mm']:.2f} mm", fontsize=10)
    frame_map_axes(ax, road_map)
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper left", bbox_to_anchor=(0.62, 0.33), ncol=2,
               fontsize=8, frameon=False)
    _draw_errors(fig.add_axes((0.05, 0.05, 0.5, 0.2)), signals)
    fig.savefig(png)
    return numbers


_PATHS = (
    (MEAS, dict(color="0.35", lw=0, marker=".", ms=2.5, alpha=0.7),
     "sensor path before the KF (z: LRF x, odometry y)"),
    (KF, dict(color="#16a085", lw=0.9), "after the KF (KF path)"),
    (PLANT, dict(color="#d35400", lw=1.3), "AFC path (driven, RAC-AFC)"),
)


def _zoom(ax, zoom, signals, half: float = 0.25) -> None:
    """A 2 x ``half`` m window of the map around the largest KF error, boxed on the map."""
    kf, plant = _xy(signals, KF), _xy(signals, PLANT)
    if kf is None or plant is None:
        zoom.set_visible(False)
        return
    _, pk, pp = _common(kf, plant)
    e = np.hypot(*(pk - pp).T)
    i = int(np.nanargmax(np.where(np.isfinite(e), e, -1.0)))
    cx, cy = pp[i]
    from matplotlib.patches import Rectangle
    ax.add_patch(Rectangle((cx - half, cy - half), 2 * half, 2 * half, fill=False,
                           ec="black", lw=1.0, zorder=10))
    zoom.set_xlim(cx - half, cx + half)
    zoom.set_ylim(cy - half, cy + half)
    zoom.set_aspect("equal", adjustable="box")
    zoom.set_title(f"zoom (box on the map): largest KF error {e[i] * 1e3:.1f} mm", fontsize=9)
    if zoom.get_legend() is not None:
        zoom.get_legend().remove()


def _draw_plan(ax, result) -> None:
    from matplotlib.collections import LineCollection

    if result.beams:
        beams = np.asarray(result.beams[::max(1, math.ceil(len(result.beams) / 6000))])
        ax.add_collection(LineCollection(beams, colors="#e8a33d", linewidths=0.4, alpha=0.3,
                                         label="laser beams"))
    path, wp = np.asarray(result.path), np.asarray(result.waypoints)
    ax.plot(path[:, 0], path[:, 1], "-", color="#1f5fbf", lw=2.2, alpha=0.6,
            label="planned path")
    if len(wp):
        ax.plot(wp[:, 0], wp[:, 1], "o", ms=3.5, color="#c0392b", label="waypoints")
        ax.plot(*wp[0], "s", ms=9, color="#27ae60", label="start")
        ax.plot(*wp[-1], "*", ms=13, color="#8e44ad", label="goal")


def _draw_errors(ax, signals) -> None:
    ref, plant = _xy(signals, REF), _xy(signals, PLANT)
    t, pr, pp = _common(ref, plant)
    e = (pr - pp) * 1e3
    ts = (t - t[0]) * 1e-9
    ax.plot(ts, e[:, 0], lw=0.8, label="e_x")
    ax.plot(ts, e[:, 1], lw=0.8, label="e_y")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("ref - plant [mm]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=7)
