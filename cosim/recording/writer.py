"""The trace writer: batches of captured rows and sparse messages encoded into an MCAP file.

Runs in the writer process (:mod:`.writer_process`), or in the main process when the
Recorder is made with ``process=False``; both write identical bytes. ``config`` is the dict
the :class:`~cosim.recording.recorder.Recorder` builds (planned channels, step, metadata, ...).
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import orjson

from ..errors import RunError
from .encoding import ChannelEncoder, time_prefixes
from .mcap_stream import McapStreamWriter


class TraceWriter:
    """Everything after capture: encoding batches and writing the MCAP file."""

    def __init__(self, stream, config: dict):
        self.config = config
        self._stream = stream
        self.step_ns = int(config["step_ns"])
        self.width = int(config["width"])
        self.writer = McapStreamWriter(stream, chunk_size=config["chunk_size"],
                                       level=config["level"])
        self.writer.start(profile=config["profile"], library=config["library"])
        self.encoders: list[tuple[int, ChannelEncoder, np.ndarray]] = []
        self._schema_ids: dict[tuple[str, bytes], int] = {}
        for channel in config["channels"]:
            enc = ChannelEncoder(channel)
            sid = self._schema(enc.schema_name, orjson.dumps(enc.schema))
            cid = self.writer.add_channel(enc.topic, sid, enc.metadata)
            self.encoders.append((cid, enc, np.asarray(channel.columns, np.intp)))
        self.sparse_channels: dict[str, int] = {}
        for name, data in config["metadata"].items():
            self.writer.add_metadata(name, data)
        for name, media_type, data in config["attachments"]:
            self.writer.add_attachment(name, media_type, data, t_ns=0)
        self.writer.flush()
        self.finished = False
        self.stats: dict = {}

    def _schema(self, name: str, data: bytes) -> int:
        key = (name, data)
        if key not in self._schema_ids:
            self._schema_ids[key] = self.writer.add_schema(name, data)
        return self._schema_ids[key]

    def write_batch(self, flat: Any, sparse: Sequence[tuple]) -> None:
        try:
            rows = np.array(flat, dtype=np.float64).reshape(-1, self.width)
        except (TypeError, ValueError) as exc:
            raise RunError(f"recorded values must be numbers in port buffers of fixed size ({exc})")
        if not sparse:
            self._rows(rows)
            return
        for item in sparse:   # channels first: a batch may hold a topic's messages out of order
            if item[3] is not None and item[1] not in self.sparse_channels:
                self._sparse_channel(item[1], item[2], item[3])
        t_rows = np.rint(rows[:, 0]).astype(np.int64) * self.step_ns
        start = 0
        for item in sorted(sparse, key=lambda s: s[0]):
            stop = int(np.searchsorted(t_rows, item[0], side="right"))
            if stop > start:
                self._rows(rows[start:stop])
                start = stop
            self._sparse(*item)
        self._rows(rows[start:])

    def add_metadata(self, name: str, data: dict) -> None:
        """A metadata record now (e.g. how the run ended, written at its end)."""
        self.writer.add_metadata(name, data)

    def _rows(self, rows: np.ndarray) -> None:
        if not len(rows) or not self.encoders:
            return
        t_ns = np.rint(rows[:, 0]).astype(np.int64) * self.step_ns
        prefixes = time_prefixes(t_ns)
        entries = []
        for cid, enc, cols in self.encoders:
            parts, overrides = enc.encode(rows[:, cols], t_ns, prefixes)
            entries.append((cid, parts, overrides))
        self.writer.add_batch(t_ns, entries)

    def _sparse_channel(self, topic: str, schema_name: str, schema: bytes | None) -> int:
        sid = self._schema(schema_name, schema or b"{}")
        cid = self.writer.add_channel(topic, sid, {"kind": "sparse"})
        self.sparse_channels[topic] = cid
        return cid

    def _sparse(self, t_ns: int, topic: str, schema_name: str, schema: bytes | None,
                data: bytes) -> None:
        cid = self.sparse_channels.get(topic)
        if cid is None:
            cid = self._sparse_channel(topic, schema_name, schema)
        self.writer.add_message(cid, int(t_ns), data)

    def finish(self) -> dict:
        if not self.finished:
            self.finished = True
            try:
                self.writer.finish()
            finally:
                self._stream.close()
            topics = self.writer.topics
            self.stats = {"messages": self.writer.message_count,
                          "chunks": self.writer.chunk_count,
                          "topics": {topics[c]: n for c, n in
                                     self.writer.channel_message_counts.items()}}
        return self.stats
