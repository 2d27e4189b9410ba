"""Channels: what a run records, from the diagram's ``record:`` section to captured columns.

Each recorded output port becomes one :class:`Channel` ``/<block>/<port>`` whose JSON messages
hold one field per element (the port's element names, else ``value``), so Foxglove's Plot
panel can plot every scalar. ``as: pose2d`` / ``as: transform2d`` add Foxglove's PoseInFrame /
FrameTransform views of an [x, y, yaw] signal for the 3D panel.
"""
from __future__ import annotations

import dataclasses
import platform
from dataclasses import dataclass, field
from typing import Mapping, Sequence

from ..diagram import SignalSpec
from ..model import Model
from ..errors import DiagramError, Problem

KINDS = ("signal", "pose2d", "transform2d")


@dataclass
class Channel:
    """One recorded signal.

    ``buffers``: the port lists to read (their values are concatenated); ``fields``: one name
    per value, or None for ``value`` (a number, or an array for vectors); ``units``: one per
    value, or one string for all (None: unknown); ``kind``: signal | pose2d | transform2d.
    ``columns``: positions of the values in a captured row, set by :func:`plan_capture`.
    """

    topic: str
    buffers: Sequence[list]
    fields: Sequence[str] | None = None
    units: Sequence[str | None] | str | None = None
    kind: str = "signal"
    frame_id: str = "map"
    child_frame_id: str = "base_link"
    description: str = ""
    metadata: Mapping[str, str] = field(default_factory=dict)
    columns: tuple[int, ...] = ()


def plan_capture(channels: Sequence[Channel]) -> tuple[list[Channel], list[list]]:
    """Checked channels with full field and unit lists and their ``columns`` (no buffers:
    they go to the writer), and the unique buffers a captured row holds after the step k."""
    buffers: list[list] = []
    position: dict[int, int] = {}
    planned, topics = [], set()
    for ch in channels:
        if ch.kind not in KINDS:
            raise ValueError(f"channel {ch.topic!r}: kind must be one of {KINDS}, got {ch.kind!r}")
        if ch.topic in topics:
            raise ValueError(f"channel {ch.topic!r} is recorded twice")
        topics.add(ch.topic)
        columns: list[int] = []
        for buf in ch.buffers:
            if id(buf) not in position:
                position[id(buf)] = 1 + sum(len(b) for b in buffers)
                buffers.append(buf)
            columns.extend(range(position[id(buf)], position[id(buf)] + len(buf)))
        width = len(columns)
        if width == 0:
            raise ValueError(f"channel {ch.topic!r} records no values")
        fields = list(ch.fields) if ch.fields else ["value"]
        if ch.fields and len(fields) != width:
            raise ValueError(f"channel {ch.topic!r}: {len(fields)} field names for {width} values")
        if len(set(fields)) != len(fields) or "timestamp" in fields:
            raise ValueError(f"channel {ch.topic!r}: field names must be unique and not 'timestamp'")
        if ch.kind != "signal" and width != 3:
            raise ValueError(f"channel {ch.topic!r}: kind {ch.kind} needs 3 values (x, y, yaw), got {width}")
        units = ch.units
        if units is None or isinstance(units, str):
            units = [units] * width
        elif len(units) == 1 and width > 1:
            units = list(units) * width
        if len(units) != width:
            raise ValueError(f"channel {ch.topic!r}: {len(units)} units for {width} values")
        planned.append(dataclasses.replace(
            ch, buffers=(), fields=fields, units=list(units), columns=tuple(columns),
            metadata={str(k): str(v) for k, v in ch.metadata.items()}))
    return planned, buffers


def channels_from_record(model: Model, out_buffers: dict) -> list[Channel]:
    """The ``record:`` spec as channels on the output buffers; DiagramError for unknown ports."""
    P: list[Problem] = []
    out: list[Channel] = []
    seen_topics: set[str] = set()
    for s in model.spec.record.signals:
        if s.signal is None:
            for name, node in model.nodes.items():
                for port in node.outputs:
                    _add(out, seen_topics, model, out_buffers, name, port, SignalSpec(None), P)
            continue
        ep = s.signal
        node = model.nodes.get(ep.block)
        if node is None or ep.port not in node.outputs:
            have = ", ".join(node.outputs) if node else ", ".join(model.nodes)
            P.append(Problem(f"cannot record {ep}: no such output", s.where, block=ep.block,
                             port=ep.port, hint=f"outputs: {have}"))
            continue
        _add(out, seen_topics, model, out_buffers, ep.block, ep.port, s, P)
    if P:
        raise DiagramError(P)
    return out


def _add(out, seen, model, bufs, block, port, s: SignalSpec, P) -> None:
    node = model.nodes[block]
    buf = bufs[(block, port)]
    decl = node.outputs[port]
    kind = s.kind
    topic = s.topic or f"/{block}/{port}" + ("" if kind == "signal" else f"/{kind}")
    if topic in seen:
        if s.signal is None:
            return
        P.append(Problem(f"topic {topic!r} recorded twice", s.where,
                         hint="give one of them its own topic:"))
        return
    seen.add(topic)
    n = len(buf)
    if kind in ("pose2d", "transform2d") and n < 3:
        P.append(Problem(f"'as: {kind}' needs a signal of at least 3 elements [x, y, yaw], "
                         f"{block}.{port} has {n}", s.where, block=block, port=port))
        return
    names = list(s.options.get("fields") or decl.elements)
    if len(names) != n:
        names = ["value"] if n == 1 else [f"value[{i}]" for i in range(n)]
    o = s.options
    out.append(Channel(topic, [buf], names, decl.units(n), kind,
                       frame_id=str(o.get("parent", o.get("frame", "map"))),
                       child_frame_id=str(o.get("child", "base_link")),
                       description=f"{block}.{port}", metadata={"block": block, "port": port}))


def run_metadata(model: Model, solver_extra: dict | None = None) -> dict[str, str]:
    """The metadata record written into every trace."""
    import mcap
    import numpy
    from .. import __version__
    sim = model.spec.simulation
    meta = {
        "diagram": model.spec.name,
        "file": model.spec.file,
        "seed": str(sim.seed),
        "step": repr(sim.step),
        "stop_time": repr(sim.stop_time),
        "solver": sim.solver,
        "wmr_cosim": __version__,
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "mcap": getattr(mcap, "__version__", "unknown"),
    }
    meta.update(solver_extra or {})
    return meta
