"""The live stream: a recorder-like object the master feeds, sending each sampled step to
the live server with the trace's own encoders (``ChannelEncoder.payloads`` and
``sparse_payload`` of :mod:`cosim.recording.encoding`): same topics, schemas, metadata and
message bytes as the MCAP trace of the run.

Without ``--realtime`` the run goes as fast as it can and each channel gets at most
``LIVE_RATE`` messages per second of wall time: ``capture`` looks at the clock only at
sampled steps and doubles or halves its stride in steps to keep to that rate. With
``--realtime`` every recorded step is sent. Sparse messages (``/log``, maps) are all sent,
and the last one of each sparse topic but ``/log`` is kept: a client that subscribes later
(the map is published once, at t = 0) gets it again at the next sent step, with its
original log time and bytes.
"""
from __future__ import annotations

import time
from typing import Sequence

import numpy as np
import orjson

from .. import foxglove as fg
from ..recording.channels import Channel, plan_capture
from ..recording.encoding import ChannelEncoder, sparse_payload
from .options import LIVE_RATE
from .server import LiveServer


class LiveStream:
    def __init__(self, server: LiveServer, channels: Sequence[Channel], step_ns: int, *,
                 limited: bool = True, rate: float = LIVE_RATE):
        planned, self._buffers = plan_capture(channels)
        self._server = server
        self._step_ns = int(step_ns)
        self._out = []
        for ch in planned:
            enc = ChannelEncoder(ch)
            live = server.channel(enc.topic, enc.schema_name, orjson.dumps(enc.schema),
                                  enc.metadata)
            self._out.append((enc, np.asarray(ch.columns, np.intp) - 1, live))
        self._sparse: dict[str, tuple[object, bool]] = {}
        self._latched: dict[str, tuple[object, bytes, int]] = {}   # topic: last message
        self._pending: set[str] = set()    # latched topics a client subscribed to since
        server.subscribed = self._subscribed
        self._period = 1.0 / rate if limited else 0.0
        self._stride = 1
        self._next = 0
        self._last = -1e9
        self.sent = 0   # sampled steps sent
        self.capture = self._capture_limited if limited else self._send

    def _capture_limited(self, k: int) -> None:
        if k < self._next:
            return
        now = time.perf_counter()
        gap = now - self._last
        if gap < self._period:                 # sampled too often: look half as often
            self._stride *= 2
        else:
            if gap > 2 * self._period and self._stride > 1:
                self._stride //= 2
            self._last = now
            self._send(k)
        self._next = k + self._stride

    def _subscribed(self, topic: str) -> None:   # an SDK thread
        if topic in self._latched:
            self._pending.add(topic)

    def _resend(self) -> None:
        while self._pending:
            live, data, t = self._latched[self._pending.pop()]
            live.log(data, log_time=t)

    def _send(self, k: int) -> None:
        if self._pending:
            self._resend()
        row = np.fromiter((v for b in self._buffers for v in b), np.float64)
        t_ns = np.array([k * self._step_ns], np.int64)
        t = int(t_ns[0])
        for enc, cols, live in self._out:
            data = enc.payloads(row[cols][None, :], t_ns)[0]
            if data is not None:
                live.log(data, log_time=t)
        self.sent += 1

    def publish(self, topic: str, schema_name: str, schema, message, t_ns: int) -> None:
        known = self._sparse.get(topic)
        if known is None:
            schema = schema if schema is not None else fg.SCHEMAS.get(schema_name)
            if schema is None:   # the trace's recorder reports it
                return
            live = self._server.channel(topic, schema_name, orjson.dumps(schema),
                                        {"kind": "sparse"})
            known = self._sparse[topic] = (live, "timestamp" in schema.get("properties", {}))
        try:
            data = sparse_payload(message, known[1], t_ns)
        except TypeError:
            return
        known[0].log(data, log_time=int(t_ns))
        if topic != "/log":
            self._latched[topic] = (known[0], data, int(t_ns))

    def log(self, t_ns: int, level, name: str, text: str) -> None:
        self.publish("/log", "foxglove.Log", fg.LOG, fg.log(t_ns, level, text, name), t_ns)

    def finish(self) -> dict:
        return {"sent": self.sent}
