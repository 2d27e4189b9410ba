"""Foxglove layouts for traces: ``cosim trace layout TRACE -o layout.json``.

A layout is the JSON Foxglove exports from Layouts > Export (``configById``, ``layout``,
``globalVariables``, ``userNodes``, ``playbackConfig``). The one written here matches a
trace's topics: a 3D panel showing every ``foxglove.*`` topic (map, plan, poses, frames),
plots of the signal channels (grouped by topic, numeric fields only) and the log.

A trace of the study (RAC-AFC-KF diagrams: ``rac/error``, ``motor/tau`` and
``afc/disturbance_est`` recorded, at the top level or inside subsystems, e.g.
``/controller/rac/error``) gets the study's plots instead: the tracking errors, the wheel
torques, and the AFC disturbance estimate against the applied disturbance; the true,
reference and KF poses get their own colours. The layout shipped as package data
(``cosim/data/foxglove-study-layout.json``, :func:`shipped_study_layout`) is the one
``cosim trace layout`` writes for the main job's trace (diagrams/roundabout_rac_afc_kf.yaml).
"""
from __future__ import annotations

import json
import os

from .reader import read_channels

THREE_D_SCHEMAS = ("foxglove.SceneUpdate", "foxglove.PoseInFrame", "foxglove.PosesInFrame",
                   "foxglove.FrameTransform", "foxglove.FrameTransforms", "foxglove.Grid",
                   "foxglove.LaserScan", "foxglove.PointCloud")
MAX_PLOTS = 6

STUDY_PLOTS: tuple[tuple[str, tuple[tuple[str, str], ...]], ...] = (
    ("Tracking error pose_ref - pose (e_x, e_y [m], e_phi [rad])",
     (("rac/error", "e_x"), ("rac/error", "e_y"), ("rac/error", "e_phi"))),
    ("Wheel torques (motor output) [N m]",
     (("motor/tau", "right"), ("motor/tau", "left"))),
    ("Disturbance: AFC estimate and applied [N m]",
     (("afc/disturbance_est", "right"), ("afc/disturbance_est", "left"),
      ("dist/torque", "right"), ("dist/torque", "left"))),
)
"""The study's plots: (title, (topic tail, field) series); a tail names the topic that ends
in it (:func:`find_topic`); a series whose topic the trace lacks is left out, and a trace
without the first three tails gets the generic plots."""
STUDY_REQUIRED = ("rac/error", "motor/tau", "afc/disturbance_est")
POSE_COLORS = {"ref/pose/pose2d": "#1f77b4", "plant/pose/pose2d": "#2ca02c",
               "kf/pose/pose2d": "#ff7f0e"}
"""3D arrows by topic tail: reference (blue), true pose (green), KF estimate (orange)."""
STUDY_LAYOUT_FILE = "foxglove-study-layout.json"


def trace_topics(path: str | os.PathLike) -> list[tuple[str, str, list[str]]]:
    """(topic, schema name, numeric field names) of every channel of a finished trace (read
    through :func:`read_channels`: a missing, foreign or unfinished file is a TraceError)."""
    out = []
    for ch in read_channels(path):
        props = (ch.schema or {}).get("properties", {})
        fields = [k for k, v in props.items() if k != "timestamp"
                  and isinstance(v, dict) and v.get("type") in ("number", "integer")]
        out.append((ch.topic, ch.schema_name, fields))
    return out


def layout(topics: list[tuple[str, str, list[str]]],
           plots: list[tuple[str, list[str]]] | None = None) -> dict:
    """The layout for these (topic, schema, fields); ``plots``: (title, message paths) per
    plot (default: the study's plots for a study trace, else one plot per signal channel)."""
    config: dict = {}
    scene = {}
    for t, s, _ in topics:
        if s in THREE_D_SCHEMAS:
            scene[t] = {"visible": True}
            color = next((c for tail, c in POSE_COLORS.items() if _ends_in(t, tail)), None)
            if color:
                scene[t].update(type="arrow", color=color)
    config["3D!scene"] = {"cameraState": {"distance": 30, "perspective": False, "phi": 0,
                                          "thetaOffset": 90, "targetOffset": [0, 0, 0]},
                          "followMode": "follow-none", "followTf": "map", "scene": {},
                          "transforms": {}, "topics": scene, "layers": {
                              "grid": {"layerId": "foxglove.Grid", "visible": True,
                                       "size": 40, "divisions": 40}}}
    if plots is None:
        plots = study_plots(topics)
    if plots is None:
        plots = [(t, [f"{t}.{f}" for f in fs]) for t, s, fs in topics
                 if fs and s.startswith("cosim.signal")][:MAX_PLOTS]
    plot_ids = []
    for i, (title, paths) in enumerate(plots):
        pid = f"Plot!{i}"
        config[pid] = {"title": title, "showLegend": True, "legendDisplay": "floating",
                       "paths": [{"value": p, "enabled": True,
                                  "timestampMethod": "receiveTime"} for p in paths]}
        plot_ids.append(pid)
    logs = [t for t, s, _ in topics if s == "foxglove.Log"]
    config["RosOut!log"] = {"searchTerms": [], "minLogLevel": 1,
                            **({"topicToRender": logs[0]} if logs else {})}
    right: object = "RosOut!log"
    for pid in reversed(plot_ids):
        right = {"first": pid, "second": right, "direction": "column"}
    return {"configById": config, "globalVariables": {}, "userNodes": {},
            "playbackConfig": {"speed": 1},
            "layout": {"first": "3D!scene", "second": right, "direction": "row",
                       "splitPercentage": 55}}


def study_plots(topics: list[tuple[str, str, list[str]]]) -> list[tuple[str, list[str]]] | None:
    """The study's plots (:data:`STUDY_PLOTS`) for these topics, or None for another trace."""
    fields = {t: set(fs) for t, _, fs in topics}
    if not all(find_topic(tail, fields) for tail in STUDY_REQUIRED):
        return None
    found = {tail: find_topic(tail, fields) for _, series in STUDY_PLOTS for tail, _ in series}
    return [(title, [f"{found[tail]}.{f}" for tail, f in series
                     if found[tail] and f in fields[found[tail]]])
            for title, series in STUDY_PLOTS]


def _ends_in(topic: str, tail: str) -> bool:
    return topic == "/" + tail or topic.endswith("/" + tail)


def find_topic(tail: str, topics) -> str | None:
    """The topic ending in ``tail`` (``rac/error``: ``/rac/error`` or a subsystem's
    ``/controller/rac/error``); the shortest if several, None if none."""
    hits = sorted((t for t in topics if _ends_in(t, tail)), key=lambda t: (len(t), t))
    return hits[0] if hits else None


def layout_for_trace(path: str | os.PathLike) -> dict:
    return layout(trace_topics(path))


def shipped_study_layout() -> dict:
    """The Foxglove layout shipped for the study traces (package data)."""
    from importlib.resources import files
    return json.loads((files("cosim") / "data" / STUDY_LAYOUT_FILE).read_text())


def layout_topics(doc: dict) -> set[str]:
    """Every topic a layout names: 3D topics and the topics of the plot series and log."""
    out: set[str] = set()
    for pid, cfg in doc.get("configById", {}).items():
        out.update(cfg.get("topics", {}))
        for p in cfg.get("paths", ()):
            out.add(p["value"].rsplit(".", 1)[0])
        if "topicToRender" in cfg:
            out.add(cfg["topicToRender"])
    return out
