"""``cosim trace recover``: a valid MCAP rebuilt from a file cut short (a killed run).

The file is read record by record up to the first incomplete record; every chunk that is
complete and whose CRC verifies is kept. Errors are :class:`cosim.errors.TraceError`.
"""
from __future__ import annotations

import errno
import os
import shutil

from mcap.records import Attachment, Channel, Chunk, Header, Message, Metadata, Schema

from ..errors import TraceError
from .mcap_stream import McapStreamWriter
from .records import RecordScan, chunk_records, open_trace_file, parse_record

SPACE_MARGIN = 64 * 1024   # bytes free beyond the input's size that recover asks for


def recover(path: str | os.PathLike, out_path: str | os.PathLike) -> dict:
    """Rewrite what can be read of ``path`` into a valid MCAP at ``out_path``; return counts.

    Keeps the header, schemas, channels, metadata and attachments seen, and the messages of
    every complete chunk whose CRC verifies (and of complete top-level message records).
    """
    path, out_path = os.fspath(path), os.fspath(out_path)
    if os.path.exists(out_path) and os.path.exists(path) and os.path.samefile(path, out_path):
        raise TraceError(f"{path}: recover needs a different output file")
    counts = {"chunks": 0, "bad_chunks": 0, "messages": 0, "dropped_messages": 0, "schemas": 0,
              "channels": 0, "metadata": 0, "attachments": 0}
    _check_space(path, out_path)
    with open_trace_file(path) as f:
        scan = RecordScan(f)
        writer = McapStreamWriter(out_path)
        try:
            _recover_records(scan, writer, counts)
            if counts["messages"] == 0:
                raise TraceError(f"{path}: nothing to recover (no complete chunk with messages "
                                 f"in the first {scan.stopped_at} bytes)")
            writer.finish()
        except BaseException as exc:
            try:
                writer.finish()
            except BaseException:
                pass
            try:
                os.remove(out_path)   # never leave an empty or half-written file
            except OSError:
                pass
            if isinstance(exc, OSError) and exc.errno == errno.ENOSPC:
                raise TraceError(f"no space left in {_folder(out_path)} for {out_path}; nothing "
                                 f"was written: free space or give -o in another folder") from None
            raise
        counts.update(size=scan.size, read_bytes=scan.stopped_at, data_section_complete=scan.data_end)
    return counts


def _folder(path: str) -> str:
    return os.path.dirname(os.path.abspath(path))


def _check_space(path: str, out_path: str) -> None:
    """Refuse before writing when the output folder cannot hold about the input's size."""
    try:
        need = os.path.getsize(path)
        free = shutil.disk_usage(_folder(out_path)).free
    except OSError:
        return   # no such file / folder: reported when opened
    if free < need + SPACE_MARGIN:
        raise TraceError(f"not enough space in {_folder(out_path)} for {out_path}: the "
                         f"recovered trace needs about {need / 1e6:.2f} MB, {free / 1e6:.2f} MB "
                         f"free; free space or give -o in another folder")


def _recover_records(scan: RecordScan, writer: McapStreamWriter, counts: dict) -> None:
    schema_ids: set[int] = set()
    channel_ids: set[int] = set()

    def keep(rec) -> None:
        if isinstance(rec, Schema) and rec.id not in schema_ids:
            writer.add_schema(rec.name, rec.data, rec.encoding, schema_id=rec.id)
            schema_ids.add(rec.id)
            counts["schemas"] += 1
        elif isinstance(rec, Channel) and rec.id not in channel_ids:
            if rec.schema_id and rec.schema_id not in schema_ids:
                return   # its schema was lost: the channel cannot be described
            writer.add_channel(rec.topic, rec.schema_id, rec.metadata, rec.message_encoding,
                               channel_id=rec.id)
            channel_ids.add(rec.id)
            counts["channels"] += 1
        elif isinstance(rec, Message):
            if rec.channel_id in channel_ids:
                writer.add_message(rec.channel_id, rec.log_time, rec.data, rec.publish_time)
                counts["messages"] += 1
            else:
                counts["dropped_messages"] += 1

    started = False
    for opcode, body in scan:
        rec = parse_record(opcode, body)
        if isinstance(rec, Header):
            if not started:
                writer.start(rec.profile, rec.library)
                started = True
            continue
        if not started:
            writer.start("", "wmr-cosim (recovered)")
            started = True
        if isinstance(rec, Chunk):
            inner = chunk_records(rec)
            if inner is None:
                counts["bad_chunks"] += 1
                continue
            counts["chunks"] += 1
            for r in inner:
                keep(r)
        elif isinstance(rec, Metadata):
            writer.add_metadata(rec.name, rec.metadata)
            counts["metadata"] += 1
        elif isinstance(rec, Attachment):
            writer.add_attachment(rec.name, rec.media_type, rec.data, rec.log_time, rec.create_time)
            counts["attachments"] += 1
        elif rec is not None:
            keep(rec)
    if not started:
        writer.start("", "wmr-cosim (recovered)")
