"""Foxglove layouts for traces: ``cosim trace layout TRACE -o layout.json``.

A layout is the JSON Foxglove exports from Layouts > Export (``configById``, ``layout``,
``globalVariables``, ``userNodes``, ``playbackConfig``). The one written here matches a
trace's topics: a 3D panel showing every ``foxglove.*`` topic (map, plan, poses, frames),
plots of the signal channels (grouped by topic, numeric fields only) and the log.
"""
from __future__ import annotations

import json
import os

from mcap.reader import make_reader

THREE_D_SCHEMAS = ("foxglove.SceneUpdate", "foxglove.PoseInFrame", "foxglove.PosesInFrame",
                   "foxglove.FrameTransform", "foxglove.FrameTransforms", "foxglove.Grid",
                   "foxglove.LaserScan", "foxglove.PointCloud")
MAX_PLOTS = 6


def trace_topics(path: str | os.PathLike) -> list[tuple[str, str, list[str]]]:
    """(topic, schema name, numeric field names) of every channel of a finished trace."""
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    if summary is None:
        from ..errors import TraceError
        raise TraceError(f"{path}: no summary (run `cosim trace recover` first)")
    out = []
    for ch in sorted(summary.channels.values(), key=lambda c: c.id):
        schema = summary.schemas.get(ch.schema_id)
        fields: list[str] = []
        if schema is not None and schema.encoding == "jsonschema":
            try:
                props = json.loads(schema.data).get("properties", {})
            except ValueError:
                props = {}
            fields = [k for k, v in props.items() if k != "timestamp"
                      and isinstance(v, dict) and v.get("type") in ("number", "integer")]
        out.append((ch.topic, schema.name if schema else "", fields))
    return out


def layout(topics: list[tuple[str, str, list[str]]]) -> dict:
    """The layout for these (topic, schema, fields)."""
    config: dict = {}
    scene = {t: {"visible": True} for t, s, _ in topics if s in THREE_D_SCHEMAS}
    config["3D!scene"] = {"cameraState": {"distance": 30, "perspective": False, "phi": 0,
                                          "thetaOffset": 90, "targetOffset": [0, 0, 0]},
                          "followMode": "follow-none", "scene": {},
                          "transforms": {}, "topics": scene, "layers": {
                              "grid": {"layerId": "foxglove.Grid", "visible": True,
                                       "size": 40, "divisions": 40}}}
    plots = [(t, f) for t, s, f in topics if f and s.startswith("cosim.signal")]
    plot_ids = []
    for i, (topic, fields) in enumerate(plots[:MAX_PLOTS]):
        pid = f"Plot!{i}"
        config[pid] = {"title": topic, "showLegend": True, "legendDisplay": "floating",
                       "paths": [{"value": f"{topic}.{f}", "enabled": True,
                                  "timestampMethod": "receiveTime"} for f in fields]}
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


def layout_for_trace(path: str | os.PathLike) -> dict:
    return layout(trace_topics(path))
