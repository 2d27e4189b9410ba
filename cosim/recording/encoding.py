"""Message encoding: JSON schemas and message bodies of recorded channels, a batch at a time.

Messages (log_time = publish_time = k * step_ns, and a ``timestamp`` field with the same time):

- ``signal``: ``{"timestamp": {"sec", "nsec"}, "x": .., "y": ..}`` for Foxglove's Plot panel;
  an unnamed vector is ``"value": [..]``, a scalar ``"value": ..``. Schema
  ``cosim.signal.<topic>``; units in the field descriptions and the channel metadata.
- ``pose2d``: (x, y, yaw) as ``foxglove.PoseInFrame`` in ``frame_id``.
- ``transform2d``: (x, y, yaw) as ``foxglove.FrameTransform`` ``frame_id`` -> ``child_frame_id``.

Non-finite samples: JSON has no NaN, and Foxglove's schema parser rejects ``["number",
"null"]``, so a NaN/Inf field is left out of its ``signal`` message (numeric fields are not
``required``; Plot shows a gap), an array field with any non-finite element is left out, and a
``pose2d``/``transform2d`` sample with one is not written. Every message validates against its
channel's schema.

A batch is encoded as *parts* (constant byte strings and per-row token lists, see
:meth:`McapStreamWriter.add_batch`), built with a few orjson calls per column.
"""
from __future__ import annotations

import math

import numpy as np
import orjson

from .. import foxglove as fg
from .channels import Channel
from .mcap_stream import Tokens

NS = 1_000_000_000
JSON_OPTIONS = orjson.OPT_SERIALIZE_NUMPY


def _split(data: bytes, sep: bytes) -> Tokens:
    """``data.split(sep)`` with the item lengths; sep[0] must occur only in separators."""
    items = data.split(sep)
    ends = np.flatnonzero(np.frombuffer(data, np.uint8) == sep[0])
    starts = np.empty(len(items), np.int64)
    stops = np.empty(len(items), np.int64)
    starts[0] = 0
    starts[1:] = ends + len(sep)
    stops[:-1] = ends
    stops[-1] = len(data)
    return Tokens(items, stops - starts)


def _tokens(column: np.ndarray) -> Tokens:
    """JSON text of each value of a 1-D array (NaN/Inf come out as null)."""
    return _split(orjson.dumps(np.ascontiguousarray(column), option=JSON_OPTIONS)[1:-1], b",")


def _row_tokens(values: np.ndarray) -> Tokens:
    """JSON text of each row of a 2-D array, without brackets: b'1.0,2.0'."""
    return _split(orjson.dumps(np.ascontiguousarray(values), option=JSON_OPTIONS)[2:-2], b"],[")


def time_prefixes(t_ns: np.ndarray) -> Tokens:
    """b'{"timestamp":{"sec":S,"nsec":N}' for each time, built with one join."""
    sec, nsec = np.divmod(t_ns, NS)
    n = len(t_ns)
    pieces: list = [None] * (5 * n)
    pieces[0::5] = [b'{"timestamp":{"sec":'] * n
    pieces[1::5] = _tokens(sec)
    pieces[2::5] = [b',"nsec":'] * n
    pieces[3::5] = _tokens(nsec)
    pieces[4::5] = [b"}\n"] * n
    return _split(b"".join(pieces)[:-1], b"\n")


def sparse_payload(message: dict, has_timestamp: bool, t_ns: int) -> bytes:
    """The bytes of a sparse message (``Recorder.publish``, the live view): a ``timestamp``
    added when its schema has one and the message lacks it."""
    if has_timestamp and "timestamp" not in message:
        message = {"timestamp": fg.timestamp(t_ns), **message}
    return orjson.dumps(message, option=JSON_OPTIONS)


def _key(name: str) -> bytes:
    return orjson.dumps(name) + b":"


class ChannelEncoder:
    """Turns a batch of rows of one channel into message parts (see McapStreamWriter.add_batch)."""

    def __init__(self, channel: Channel):
        self.topic = channel.topic
        self.kind = channel.kind
        self.fields = list(channel.fields)
        self.units = list(channel.units)
        self.width = len(self.units)
        self.vector = self.fields == ["value"] and self.width > 1
        self.frame_id = channel.frame_id
        self.child_frame_id = channel.child_frame_id
        self.metadata = {"kind": self.kind, "fields": ",".join(self.fields),
                         "units": ",".join(u or "" for u in self.units), **channel.metadata}
        if self.kind == "signal":
            self.schema_name = "cosim.signal" + (self.topic if self.topic.startswith("/")
                                                 else "/" + self.topic).replace("/", ".")
            self.schema = self._signal_schema(channel.description)
        elif self.kind == "pose2d":
            self.schema_name, self.schema = "foxglove.PoseInFrame", fg.POSE_IN_FRAME
            self.metadata["frame_id"] = self.frame_id
        else:
            self.schema_name, self.schema = "foxglove.FrameTransform", fg.FRAME_TRANSFORM
            self.metadata["frame_id"] = self.frame_id
            self.metadata["child_frame_id"] = self.child_frame_id

    @staticmethod
    def _unit_text(unit: str | None) -> str:
        """A field's unit in its schema description: none for "any" (None), "dimensionless"
        for "" and ``unit: m`` otherwise (REP-103 SI units on the robot's ports)."""
        if unit is None:
            return ""
        return f"unit: {unit}" if unit else "dimensionless"

    def _signal_schema(self, description: str) -> dict:
        props: dict = {"timestamp": {**fg.TIME_SCHEMA, "description": "Simulated time"}}
        if self.vector:
            props["value"] = {"type": "array", "items": {"type": "number"},
                              "minItems": self.width, "maxItems": self.width}
            if len(set(self.units)) == 1:
                text = self._unit_text(self.units[0])
            else:
                text = "units per element: " + ", ".join(
                    "any" if u is None else (u or "-") for u in self.units)
            if text:
                props["value"]["description"] = text
        else:
            for name, unit in zip(self.fields, self.units):
                props[name] = {"type": "number"}
                if text := self._unit_text(unit):
                    props[name]["description"] = text
        listing = ", ".join(f"{f} [{u}]" if u else f for f, u in zip(self.fields, self.units))
        source = f" ({description})" if description else ""
        return {"title": self.schema_name,
                "description": f"Recorded signal {self.topic}{source}: {listing}",
                "$comment": "wmr-cosim trace; a non-finite sample (NaN, Inf) is left out of its message",
                "type": "object", "properties": props, "required": ["timestamp"]}

    # -- batch encoding
    def encode(self, values: np.ndarray, t_ns: np.ndarray, prefixes: list[bytes]):
        finite = np.isfinite(values).all(axis=1)
        bad = np.flatnonzero(~finite)
        if self.kind == "signal":
            parts = self._signal_parts(values, prefixes)
            overrides = {int(i): self._signal_slow(values[i], int(t_ns[i])) for i in bad}
        else:
            parts = self._pose_parts(values, prefixes)
            overrides = {int(i): None for i in bad}
        return parts, overrides or None

    def payloads(self, values: np.ndarray, t_ns: np.ndarray) -> list[bytes | None]:
        """Each row's message bytes, one at a time (the writer joins the same parts per
        chunk instead); None where the message is left out (a non-finite pose)."""
        parts, overrides = self.encode(values, t_ns, time_prefixes(t_ns))
        out: list[bytes | None] = []
        for i in range(len(values)):
            if overrides and i in overrides:
                out.append(overrides[i])
            else:
                out.append(b"".join(p if isinstance(p, (bytes, bytearray)) else p[i]
                                    for p in parts))
        return out

    def _signal_parts(self, values, prefixes) -> list:
        if self.vector:
            return [prefixes, b',"value":[', _row_tokens(values), b"]}"]
        parts: list = [prefixes]
        for j, name in enumerate(self.fields):
            parts.append(b"," + _key(name))
            parts.append(_tokens(values[:, j]))
        parts.append(b"}")
        return parts

    def _signal_slow(self, row: np.ndarray, t: int) -> bytes:
        msg: dict = {"timestamp": fg.timestamp(t)}
        if self.vector:
            if np.isfinite(row).all():
                msg["value"] = row
        else:
            for name, v in zip(self.fields, row.tolist()):
                if math.isfinite(v):
                    msg[name] = v
        return orjson.dumps(msg, option=JSON_OPTIONS)

    def _pose_parts(self, values, prefixes) -> list:
        with np.errstate(invalid="ignore"):   # rows with Inf are dropped below
            half = 0.5 * values[:, 2]
            qz, qw = np.sin(half), np.cos(half)
        x, y, qz, qw = _tokens(values[:, 0]), _tokens(values[:, 1]), _tokens(qz), _tokens(qw)
        if self.kind == "pose2d":
            head = b',"frame_id":' + orjson.dumps(self.frame_id) + b',"pose":{"position":{"x":'
            rot, tail = b'},"orientation":{"x":0.0,"y":0.0,"z":', b"}}}"
        else:
            head = (b',"parent_frame_id":' + orjson.dumps(self.frame_id) + b',"child_frame_id":'
                    + orjson.dumps(self.child_frame_id) + b',"translation":{"x":')
            rot, tail = b'},"rotation":{"x":0.0,"y":0.0,"z":', b"}}"
        return [prefixes, head, x, b',"y":', y, b',"z":0.0' + rot, qz, b',"w":', qw, tail]
