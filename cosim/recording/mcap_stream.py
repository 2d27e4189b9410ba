"""A streaming MCAP writer built for many small messages.

``mcap.writer.Writer.add_message`` costs ~11 us per message; a diagram records ~8 channels per
1 ms step, so this writer builds chunk contents for whole batches itself: message record headers
are packed by numpy (31 bytes each), payloads are given as *parts* (constant byte strings and
per-row token lists) that are joined once per chunk, and message indexes are packed as arrays.
Every other record (header, schema, channel, chunk, indexes, statistics, summary offsets, footer)
is written with the ``mcap`` package's own record classes.

File layout (MCAP spec, https://mcap.dev/spec)::

    magic header schema* channel* [metadata attachment]* (chunk message-index*)* data-end
    summary: schemas channels statistics chunk-indexes attachment-indexes metadata-indexes
             summary-offsets
    footer magic

Schemas and channels are written outside chunks, as soon as they are added. A chunk and its
message indexes go to the stream in one write, followed by a flush, once the chunk holds
``chunk_size`` uncompressed bytes: a file cut anywhere keeps every earlier chunk
(``cosim.recording.recover`` rebuilds a valid file from them). Memory holds one chunk at a time.
CRCs: every chunk (of its uncompressed records), the data section and the summary.
"""
from __future__ import annotations

import os
import struct
import zlib
from typing import IO, Any, Mapping, Sequence, Union

import numpy as np
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Attachment, AttachmentIndex, Channel, Chunk, ChunkIndex, DataEnd,
                          Footer, Header, McapRecord, Metadata, MetadataIndex, Schema,
                          Statistics, SummaryOffset)

MAGIC = b"\x89MCAP0\r\n"
MESSAGE_HEADER = np.dtype([("op", "u1"), ("len", "<u8"), ("channel", "<u2"), ("seq", "<u4"),
                           ("log_time", "<u8"), ("publish_time", "<u8")])  # packed: 31 bytes
HEADER_SIZE = MESSAGE_HEADER.itemsize
_MSG_HDR = struct.Struct("<BQHIQQ")
_MSG_INDEX_HDR = struct.Struct("<BQHI")


class Tokens(list):
    """A per-row payload part whose byte lengths are known already (``lengths``: int64 array)."""

    __slots__ = ("lengths",)

    def __init__(self, items: Sequence[bytes], lengths: np.ndarray):
        super().__init__(items)
        self.lengths = lengths


def _record_bytes(record: McapRecord) -> bytes:
    builder = RecordBuilder()
    record.write(builder)
    return builder.end()


class McapStreamWriter:
    """Write an MCAP file as a stream of complete, compressed, indexed chunks.

    ``output``: a path (opened and closed here) or a binary file object (left open).
    ``compression``: "zstd" or "" (none); ``level``: zstd level (1: ~400 MB/s, ~5x on recorded JSON).
    """

    def __init__(self, output: Union[str, os.PathLike, IO[bytes]], *, chunk_size: int = 1 << 20,
                 compression: str = "zstd", level: int = 1):
        if compression not in ("zstd", ""):
            raise ValueError(f"compression must be 'zstd' or '', got {compression!r}")
        if isinstance(output, (str, os.PathLike)):
            self._stream: IO[bytes] = open(output, "wb")
            self._owns_stream = True
        else:
            self._stream = output
            self._owns_stream = False
        self.chunk_size = int(chunk_size)
        self.compression = compression
        self._cctx = zstandard.ZstdCompressor(level=level) if compression else None
        self._pos = 0
        self._crc = 0
        self._started = self._finished = False
        self._schemas: dict[int, Schema] = {}
        self._channels: dict[int, Channel] = {}
        self._seq: dict[int, int] = {}
        self._counts: dict[int, int] = {}
        self._chunk_indexes: list[ChunkIndex] = []
        self._attachment_indexes: list[AttachmentIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self.message_count = 0
        self._t_min: int | None = None
        self._t_max = 0
        self._reset_chunk()

    # ----------------------------------------------------------------------- low level output
    def _write(self, data: bytes) -> int:
        """Append bytes to the data section; return their offset."""
        offset = self._pos
        self._stream.write(data)
        self._pos += len(data)
        self._crc = zlib.crc32(data, self._crc)
        return offset

    def _write_record(self, record: McapRecord) -> tuple[int, int]:
        data = _record_bytes(record)
        return self._write(data), len(data)

    def _reset_chunk(self) -> None:
        self._blocks: list[bytes] = []
        self._chunk_bytes = 0
        self._chunk_messages = 0
        self._chunk_start: int | None = None
        self._chunk_end = 0
        self._index: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}

    def _check_open(self) -> None:
        if not self._started:
            raise RuntimeError("McapStreamWriter.start() has not been called")
        if self._finished:
            raise RuntimeError("McapStreamWriter is finished")

    # ----------------------------------------------------------------------- records
    def start(self, profile: str = "", library: str = "wmr-cosim") -> None:
        if self._started:
            raise RuntimeError("McapStreamWriter.start() called twice")
        self._started = True
        self._write(MAGIC)
        self._write_record(Header(profile=profile, library=library))

    def add_schema(self, name: str, data: bytes, encoding: str = "jsonschema",
                   schema_id: int | None = None) -> int:
        self._check_open()
        sid = schema_id if schema_id is not None else max(self._schemas, default=0) + 1
        if sid in self._schemas or not 0 < sid < 65536:
            raise ValueError(f"schema id {sid} is taken or out of range")
        schema = Schema(id=sid, name=name, encoding=encoding, data=bytes(data))
        self._schemas[sid] = schema
        self._write_record(schema)
        return sid

    def add_channel(self, topic: str, schema_id: int, metadata: Mapping[str, str] | None = None,
                    message_encoding: str = "json", channel_id: int | None = None) -> int:
        self._check_open()
        if schema_id and schema_id not in self._schemas:
            raise ValueError(f"unknown schema id {schema_id} for channel {topic!r}")
        cid = channel_id if channel_id is not None else max(self._channels, default=0) + 1
        if cid in self._channels or not 0 < cid < 65536:
            raise ValueError(f"channel id {cid} is taken or out of range")
        channel = Channel(id=cid, topic=topic, message_encoding=message_encoding,
                          metadata={str(k): str(v) for k, v in (metadata or {}).items()},
                          schema_id=schema_id)
        self._channels[cid] = channel
        self._seq[cid] = 0
        self._counts[cid] = 0
        self._write_record(channel)
        return cid

    def add_metadata(self, name: str, data: Mapping[str, Any]) -> None:
        self._check_open()
        record = Metadata(name=name, metadata={str(k): str(v) for k, v in data.items()})
        offset, length = self._write_record(record)
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=length, name=name))

    def add_attachment(self, name: str, media_type: str, data: bytes | str, t_ns: int = 0,
                       create_time: int = 0) -> None:
        self._check_open()
        if isinstance(data, str):
            data = data.encode("utf-8")
        record = Attachment(create_time=int(create_time), log_time=int(t_ns), name=name,
                            media_type=media_type, data=bytes(data))
        offset, length = self._write_record(record)
        self._attachment_indexes.append(AttachmentIndex(
            offset=offset, length=length, log_time=int(t_ns), create_time=int(create_time),
            data_size=len(data), name=name, media_type=media_type))

    # ----------------------------------------------------------------------- messages
    def _note_times(self, t0: int, t1: int) -> None:
        if self._chunk_start is None or t0 < self._chunk_start:
            self._chunk_start = t0
        if t1 > self._chunk_end:
            self._chunk_end = t1
        if self._t_min is None or t0 < self._t_min:
            self._t_min = t0
        if t1 > self._t_max:
            self._t_max = t1

    def add_message(self, channel_id: int, t_ns: int, data: bytes,
                    publish_time: int | None = None) -> None:
        """One message (the slow path, ~2 us: sparse messages, recovery)."""
        self._check_open()
        if channel_id not in self._channels:
            raise ValueError(f"unknown channel id {channel_id}")
        t = int(t_ns)
        seq = self._seq[channel_id]
        self._seq[channel_id] = seq + 1
        self._counts[channel_id] += 1
        self.message_count += 1
        head = _MSG_HDR.pack(Opcode.MESSAGE, 22 + len(data), channel_id, seq & 0xFFFFFFFF, t,
                             t if publish_time is None else int(publish_time))
        self._index.setdefault(channel_id, []).append(
            (np.array([t], np.uint64), np.array([self._chunk_bytes], np.uint64)))
        self._blocks.append(head + data)
        self._chunk_bytes += HEADER_SIZE + len(data)
        self._chunk_messages += 1
        self._note_times(t, t)
        if self._chunk_bytes >= self.chunk_size:
            self._finish_chunk()

    def add_batch(self, times_ns: Any, channels: Sequence[tuple]) -> None:
        """Messages of several channels at the same ``n`` times, interleaved in time order.

        ``times_ns``: n integer times (non-decreasing), used as log and publish time.
        ``channels``: ``(channel_id, parts)`` or ``(channel_id, parts, overrides)`` per channel.
        Row i's payload is the concatenation over ``parts`` of ``part`` (bytes shared by every
        row) or ``part[i]`` (a sequence of n bytes, best a :class:`Tokens`); a plain payload
        list is ``[payloads]``. ``overrides`` maps a row to a replacement payload, or to None
        to leave that row's message out.
        """
        self._check_open()
        times = np.asarray(times_ns, dtype=np.int64)
        n = len(times)
        if n == 0 or not channels:
            return
        layout, lengths, present = self._plan(channels, n)
        heads = self._headers(times, layout, lengths, present)
        stride = sum(1 + len(parts) for _, parts, _ in layout)
        pieces: list = [None] * (n * stride)   # per row, per channel: header, parts...
        first = 0
        for c, (_, parts, overrides) in enumerate(layout):
            pieces[first::stride] = heads[c]
            for j, part in enumerate(parts, first + 1):
                pieces[j::stride] = [part] * n if isinstance(part, (bytes, bytearray)) else part
            for i, data in (overrides or {}).items():
                base = i * stride + first
                pieces[base:base + 1 + len(parts)] = [b""] * (1 + len(parts))
                if data is not None:
                    pieces[base:base + 2] = [heads[c][i], data]
            first += 1 + len(parts)
        record_len = lengths.T + HEADER_SIZE   # (n, channels); 0 where a message is left out
        if present is not None:
            record_len[~present.T] = 0
        self._append_rows(times, layout, pieces, stride, record_len, present)

    def _plan(self, channels: Sequence[tuple], n: int):
        """Per channel: (id, parts, overrides); payload lengths; present mask (None: all)."""
        layout = []
        lengths = np.zeros((len(channels), n), np.int64)
        present = None
        for c, entry in enumerate(channels):
            cid, parts = entry[0], entry[1]
            overrides = entry[2] if len(entry) > 2 else None
            if cid not in self._channels:
                raise ValueError(f"unknown channel id {cid}")
            for part in parts:
                if isinstance(part, (bytes, bytearray)):
                    lengths[c] += len(part)
                elif len(part) != n:
                    raise ValueError(f"channel {cid}: a part has {len(part)} rows, expected {n}")
                else:
                    known = getattr(part, "lengths", None)
                    lengths[c] += known if known is not None else np.fromiter(map(len, part), np.int64, n)
            for i, data in (overrides or {}).items():
                if data is None:
                    if present is None:
                        present = np.ones((len(channels), n), bool)
                    present[c, i] = False
                    lengths[c, i] = 0
                else:
                    lengths[c, i] = len(data)
            layout.append((cid, parts, overrides))
        return layout, lengths, present

    def _headers(self, times, layout, lengths, present) -> list[list[bytes]]:
        """Packed message record headers, per channel, numbered on from the last message."""
        n = len(times)
        heads = np.empty((len(layout), n), MESSAGE_HEADER)
        heads["op"] = Opcode.MESSAGE
        heads["len"] = lengths + 22
        heads["log_time"] = times
        heads["publish_time"] = times
        out = []
        for c, (cid, _, _) in enumerate(layout):
            seq0 = self._seq[cid]
            if present is None:
                got = n
                heads["seq"][c] = np.arange(seq0, seq0 + n) & 0xFFFFFFFF
            else:
                got = int(present[c].sum())
                heads["seq"][c] = (np.cumsum(present[c]) - 1 + seq0) & 0xFFFFFFFF
            heads["channel"][c] = cid
            self._seq[cid] = seq0 + got
            self._counts[cid] += got
            self.message_count += got
            out.append(heads[c].view(f"V{HEADER_SIZE}").tolist())
        return out

    def _append_rows(self, times, layout, pieces, stride, record_len, present) -> None:
        """Add rows to the open chunk, closing chunks as they reach chunk_size."""
        n = len(times)
        flat = record_len.reshape(-1)
        offsets = (np.cumsum(flat) - flat).reshape(record_len.shape)
        row_end = np.cumsum(record_len.sum(axis=1))
        start = 0
        while start < n:
            done = int(row_end[start - 1]) if start else 0
            room = self.chunk_size - self._chunk_bytes
            stop = int(np.searchsorted(row_end, done + room, side="left")) + 1
            stop = min(max(stop, start + 1), n)
            base = self._chunk_bytes - done
            t = times[start:stop].astype(np.uint64)
            for c, (cid, _, _) in enumerate(layout):
                off = (offsets[start:stop, c] + base).astype(np.uint64)
                if present is not None:
                    keep = present[c, start:stop]
                    entry = (t[keep], off[keep])
                else:
                    entry = (t, off)
                if len(entry[0]):
                    self._index.setdefault(cid, []).append(entry)
            whole = start == 0 and stop == n
            self._blocks.append(b"".join(pieces if whole else pieces[start * stride:stop * stride]))
            self._chunk_bytes += int(row_end[stop - 1]) - done
            self._chunk_messages += (stop - start) * len(layout) if present is None \
                else int(present[:, start:stop].sum())
            self._note_times(int(times[start]), int(times[stop - 1]))
            start = stop
            if self._chunk_bytes >= self.chunk_size:
                self._finish_chunk()

    # ----------------------------------------------------------------------- chunks
    def _finish_chunk(self) -> None:
        if not self._chunk_messages:
            self._reset_chunk()
            return
        data = self._blocks[0] if len(self._blocks) == 1 else b"".join(self._blocks)
        compressed = self._cctx.compress(data) if self._cctx else data
        chunk = Chunk(compression=self.compression, data=compressed,
                      message_start_time=self._chunk_start, message_end_time=self._chunk_end,
                      uncompressed_crc=zlib.crc32(data), uncompressed_size=len(data))
        chunk_bytes = _record_bytes(chunk)
        chunk_offset = self._pos
        index_offsets: dict[int, int] = {}
        index_parts: list[bytes] = []
        at = chunk_offset + len(chunk_bytes)
        for cid in sorted(self._index):
            segs = self._index[cid]
            t = np.concatenate([s[0] for s in segs])
            off = np.concatenate([s[1] for s in segs])
            order = np.lexsort((off, t))
            entries = np.empty((len(t), 2), "<u8")
            entries[:, 0] = t[order]
            entries[:, 1] = off[order]
            body = entries.tobytes()
            part = _MSG_INDEX_HDR.pack(Opcode.MESSAGE_INDEX, 6 + len(body), cid, len(body)) + body
            index_offsets[cid] = at
            at += len(part)
            index_parts.append(part)
        index_bytes = b"".join(index_parts)
        self._write(chunk_bytes + index_bytes)  # the chunk and its indexes in one write
        self._stream.flush()
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=self._chunk_start, message_end_time=self._chunk_end,
            chunk_start_offset=chunk_offset, chunk_length=len(chunk_bytes),
            message_index_offsets=index_offsets, message_index_length=len(index_bytes),
            compression=self.compression, compressed_size=len(compressed),
            uncompressed_size=len(data)))
        self._reset_chunk()

    def flush(self) -> None:
        """Close the chunk in progress (if any) and flush the stream."""
        self._check_open()
        self._finish_chunk()
        self._stream.flush()

    @property
    def chunk_count(self) -> int:
        return len(self._chunk_indexes)

    @property
    def channel_message_counts(self) -> dict[int, int]:
        return dict(self._counts)

    @property
    def topics(self) -> dict[int, str]:
        return {cid: ch.topic for cid, ch in self._channels.items()}

    # ----------------------------------------------------------------------- summary
    def finish(self) -> None:
        """Write the last chunk, the data end, the summary and the footer. Idempotent."""
        if self._finished or not self._started:
            self._finished = True
            self._close()
            return
        self._finish_chunk()
        self._write_record(DataEnd(data_section_crc=self._crc))
        self._finished = True
        summary_start = self._pos
        groups: list[tuple[int, list[McapRecord]]] = [
            (Opcode.SCHEMA, list(self._schemas.values())),
            (Opcode.CHANNEL, list(self._channels.values())),
            (Opcode.STATISTICS, [Statistics(
                message_count=self.message_count, schema_count=len(self._schemas),
                channel_count=len(self._channels),
                attachment_count=len(self._attachment_indexes),
                metadata_count=len(self._metadata_indexes), chunk_count=self.chunk_count,
                message_start_time=self._t_min or 0, message_end_time=self._t_max,
                channel_message_counts=dict(self._counts))]),
            (Opcode.CHUNK_INDEX, self._chunk_indexes),
            (Opcode.ATTACHMENT_INDEX, self._attachment_indexes),
            (Opcode.METADATA_INDEX, self._metadata_indexes),
        ]
        builder = RecordBuilder()
        offsets = []
        for opcode, records in groups:
            if not records:
                continue
            group_start = builder.count
            for record in records:
                record.write(builder)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + group_start,
                                         group_length=builder.count - group_start))
        summary_offset_start = summary_start + builder.count
        for offset in offsets:
            offset.write(builder)
        summary = builder.end()
        crc = zlib.crc32(summary)
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 20, summary_start,
                                     summary_offset_start), crc)
        footer = Footer(summary_start=summary_start, summary_offset_start=summary_offset_start,
                        summary_crc=crc)
        self._stream.write(summary + _record_bytes(footer) + MAGIC)
        self._stream.flush()
        self._close()

    def _close(self) -> None:
        if self._owns_stream and not self._stream.closed:
            self._stream.close()
