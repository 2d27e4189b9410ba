"""Raw MCAP records: opening a trace, scanning a file cut short, parsing records and chunks.

The low level under :mod:`.reader`, :mod:`.tools` and :mod:`.recover`: a scan reads records in
order up to the first incomplete one, so it works on files of killed runs.
"""
from __future__ import annotations

import io
import os
import struct
from typing import IO, Any, Iterator

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Attachment, Channel, Chunk, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import CRCValidationError, breakup_chunk

from ..errors import TraceError
from .mcap_stream import MAGIC


def open_trace_file(path: str | os.PathLike) -> IO[bytes]:
    """The trace opened for reading, after checking it exists and starts as MCAP."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise TraceError(f"{path}: no such file")
    if os.path.isdir(path):
        raise TraceError(f"{path}: is a directory, not a trace")
    f = open(path, "rb")
    if f.read(len(MAGIC)) != MAGIC:
        f.close()
        raise TraceError(f"{path}: not an MCAP file (no MCAP magic at the start)")
    f.seek(0)
    return f


def parse_record(opcode: int, body: bytes) -> Any:
    """The mcap record object of a record body; None for unknown or damaged records."""
    try:
        return _record(opcode, body)
    except (McapError, ValueError, EOFError, struct.error, KeyError):
        return None


def _record(opcode: int, body: bytes) -> Any:
    stream = ReadDataStream(io.BytesIO(body))
    readers = {Opcode.HEADER: Header.read, Opcode.SCHEMA: Schema.read,
               Opcode.CHANNEL: Channel.read, Opcode.METADATA: Metadata.read,
               Opcode.ATTACHMENT: Attachment.read, Opcode.CHUNK: Chunk.read,
               Opcode.FOOTER: Footer.read}
    if opcode == Opcode.MESSAGE:
        return Message.read(stream, len(body))
    return readers[opcode](stream) if opcode in readers else None


class RecordScan:
    """Records of a file in order, stopping at the first incomplete one (or the data end)."""

    def __init__(self, f: IO[bytes]):
        self.f = f
        self.size = os.fstat(f.fileno()).st_size
        self.stopped_at = len(MAGIC)   # offset just after the last complete record read
        self.data_end = False          # reached the DataEnd record (the data section is whole)

    def __iter__(self) -> Iterator[tuple[int, bytes]]:
        f, pos = self.f, len(MAGIC)
        f.seek(pos)
        while True:
            head = f.read(9)
            if len(head) < 9:
                return
            opcode, length = head[0], int.from_bytes(head[1:], "little")
            if pos + 9 + length > self.size:
                return
            body = f.read(length)
            if len(body) < length:
                return
            pos += 9 + length
            self.stopped_at = pos
            if opcode == Opcode.DATA_END:
                self.data_end = True
                return
            yield opcode, body


def chunk_records(chunk: Chunk) -> list | None:
    """Records inside a chunk, or None when it does not decompress or its CRC is wrong."""
    try:
        return breakup_chunk(chunk, validate_crc=True)
    except (CRCValidationError, zstandard.ZstdError, McapError, ValueError, EOFError, struct.error):
        return None


def summary_reader(f: IO[bytes]):
    """(mcap reader, summary) when the file ends with a footer pointing at a summary, else None."""
    f.seek(0, os.SEEK_END)
    if f.tell() < 2 * len(MAGIC) + 29:
        return None
    f.seek(-len(MAGIC), os.SEEK_END)
    if f.read(len(MAGIC)) != MAGIC:
        return None
    try:
        f.seek(0)
        reader = make_reader(f)
        summary = reader.get_summary()
    except Exception:   # a damaged footer or summary: fall back to scanning
        return None
    if summary is None or summary.statistics is None:
        return None
    return reader, summary
