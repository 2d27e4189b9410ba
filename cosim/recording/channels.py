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

from ..elaborate import record_plan
from ..errors import DiagramError
from ..model import Model

KINDS = ("signal", "pose2d", "transform2d")


@dataclass
class Channel:
    """One recorded signal.

    ``buffers``: the port lists to read (their values are concatenated); ``fields``: one name
    per value, or None for ``value`` (a number, or an array for vectors); ``units``: one per
    value, or one string for all (None: unknown); ``kind``: signal | pose2d | transform2d.
    ``select``: indices into the concatenated buffer values to record (None: all).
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
    select: Sequence[int] | None = None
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
        if ch.select is not None:
            if any(not 0 <= i < len(columns) for i in ch.select):
                raise ValueError(f"channel {ch.topic!r}: selection {list(ch.select)} out of "
                                 f"range for {len(columns)} values")
            columns = [columns[i] for i in ch.select]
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
            ch, buffers=(), fields=fields, units=list(units), columns=tuple(columns), select=None,
            metadata={str(k): str(v) for k, v in ch.metadata.items()}))
    return planned, buffers


def channels_from_record(model: Model, out_buffers: dict) -> list[Channel]:
    """The ``record:`` spec as channels on the output buffers (checked by
    :func:`cosim.elaborate.record_plan`, which ``validate`` runs too); DiagramError if wrong."""
    entries, problems = record_plan(model.spec, model.nodes)
    if problems:
        raise DiagramError(problems)
    out = []
    for e in entries:
        buf = out_buffers[(e.block, e.port)]
        units = model.nodes[e.block].outputs[e.port].units(len(buf))  # None: no unit
        if e.indices is not None:
            units = [units[i] for i in e.indices]
        o = e.signal.options
        out.append(Channel(e.topic, [buf], list(e.fields), list(units), e.signal.kind,
                           frame_id=str(o.get("parent", o.get("frame", "map"))),
                           child_frame_id=str(o.get("child", "base_link")),
                           description=f"{e.block}.{e.port}" + (
                               f"[{','.join(map(str, e.indices))}]" if e.indices is not None else ""),
                           metadata={"block": e.block, "port": e.port},
                           select=e.indices))
    return out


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
