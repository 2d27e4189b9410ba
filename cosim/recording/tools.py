"""Trace tools behind ``cosim trace info | export``.

- :func:`info` summarises a trace (header, time range, channels with message counts, metadata,
  attachments, chunks); from the summary section when the file has one, else by scanning it.
- :func:`export_csv` writes a wide CSV: ``time`` [s], then ``<topic>.<field>`` for every numeric
  field of the recorded ``signal`` channels (array fields as ``<field>[i]``), one row per distinct
  time, read through :func:`.reader.read_messages`. Structured (Foxglove) channels only when
  asked for.

Errors are :class:`cosim.errors.TraceError` with a one-line message naming the file.
"""
from __future__ import annotations

import csv
import os
from typing import IO, Any, Sequence

from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Chunk, Message, Metadata, Schema

from ..errors import TraceError
from .mcap_stream import MAGIC
from .reader import SIGNAL_SCHEMA_PREFIX, TraceChannel, read_channels, read_messages
from .records import RecordScan, chunk_records, open_trace_file, parse_record, summary_reader

NS = 1_000_000_000


def info(path: str | os.PathLike) -> dict:
    """What a trace holds (see the module docstring); works on truncated files too."""
    path = os.fspath(path)
    with open_trace_file(path) as f:
        out: dict = {"path": path, "size": os.fstat(f.fileno()).st_size}
        f.seek(len(MAGIC))
        scan = RecordScan(f)
        first = next(iter(scan), None)
        if first is None or first[0] != Opcode.HEADER:
            raise TraceError(f"{path}: no MCAP header record")
        header = parse_record(*first)
        out.update(profile=header.profile, library=header.library)
        found = summary_reader(f)
        if found is not None:
            out.update(_info_from_summary(*found), summary=True, complete=True)
        else:
            out.update(_info_from_scan(f), summary=False)
    start, end = out["start_ns"], out["end_ns"]
    out["duration_s"] = (end - start) / NS if out["messages"] else 0.0
    return out


def _channel_rows(channels: dict, schemas: dict, counts: dict) -> list[dict]:
    rows = []
    for cid in sorted(channels):
        ch = channels[cid]
        schema = schemas.get(ch.schema_id)
        rows.append({"id": cid, "topic": ch.topic, "schema": schema.name if schema else "",
                     "encoding": ch.message_encoding, "messages": int(counts.get(cid, 0)),
                     "metadata": dict(ch.metadata)})
    return rows


def _info_from_summary(reader, summary) -> dict:
    st = summary.statistics
    return {"start_ns": st.message_start_time, "end_ns": st.message_end_time,
            "messages": st.message_count, "chunks": len(summary.chunk_indexes), "bad_chunks": 0,
            "channels": _channel_rows(summary.channels, summary.schemas, st.channel_message_counts),
            "metadata": {m.name: dict(m.metadata) for m in reader.iter_metadata()},
            "attachments": [a.name for a in summary.attachment_indexes]}


def _info_from_scan(f: IO[bytes]) -> dict:
    schemas: dict = {}
    channels: dict = {}
    counts: dict = {}
    metadata: dict = {}
    attachments: list = []
    chunks = bad = 0
    t0, t1 = None, 0
    complete = False
    scan = RecordScan(f)

    def note(rec) -> None:
        nonlocal t0, t1
        if isinstance(rec, Schema):
            schemas[rec.id] = rec
        elif isinstance(rec, Channel):
            channels[rec.id] = rec
        elif isinstance(rec, Message):
            counts[rec.channel_id] = counts.get(rec.channel_id, 0) + 1
            t0 = rec.log_time if t0 is None else min(t0, rec.log_time)
            t1 = max(t1, rec.log_time)

    for opcode, body in scan:
        rec = parse_record(opcode, body)
        if isinstance(rec, Chunk):
            inner = chunk_records(rec)
            if inner is None:
                bad += 1
                continue
            chunks += 1
            for r in inner:
                note(r)
        elif isinstance(rec, Metadata):
            metadata[rec.name] = dict(rec.metadata)
        elif isinstance(rec, Attachment):
            attachments.append(rec.name)
        else:
            note(rec)
    complete = scan.data_end
    return {"start_ns": t0 or 0, "end_ns": t1, "messages": sum(counts.values()),
            "chunks": chunks, "bad_chunks": bad, "complete": complete,
            "channels": _channel_rows(channels, schemas, counts), "metadata": metadata,
            "attachments": attachments, "readable_bytes": scan.stopped_at}


def format_info(d: dict) -> str:
    """Text for ``cosim trace info``."""
    lines = [f"trace     {d['path']} ({d['size'] / 1e6:.2f} MB)",
             f"writer    {d['library'] or '-'}" + (f", profile {d['profile']}" if d["profile"] else "")]
    span = (f"{d['start_ns'] / NS:.6g} .. {d['end_ns'] / NS:.6g} s ({d['duration_s']:.6g} s)"
            if d["messages"] else "no messages")
    lines.append(f"time      {span}")
    chunks = f"{d['chunks']} chunks" + (f" (+{d['bad_chunks']} damaged)" if d["bad_chunks"] else "")
    lines.append(f"messages  {d['messages']} in {chunks}")
    if d["summary"]:
        lines.append("summary   yes")
    else:
        state = "data section complete" if d.get("complete") else \
            f"cut short after {d.get('readable_bytes', 0)} bytes"
        lines.append(f"summary   no ({state}; `cosim trace recover` writes a clean copy)")
    for name, meta in d["metadata"].items():
        lines.append(f"metadata  {name}: " + ", ".join(f"{k}={v}" for k, v in meta.items()))
    if d["attachments"]:
        lines.append("attached  " + ", ".join(d["attachments"]))
    if d["channels"]:
        width = max(len(c["topic"]) for c in d["channels"])
        swidth = max(len(c["schema"]) for c in d["channels"])
        lines.append("channels")
        for c in d["channels"]:
            lines.append(f"  {c['topic']:<{width}}  {c['schema']:<{swidth}}  {c['messages']:>9}")
    return "\n".join(lines)


def _columns(schema: dict, prefix: str = "", path: tuple = ()) -> list[tuple[str, tuple]]:
    """(column suffix, key path) of every numeric leaf of a JSON schema object.

    Arrays count only with a fixed length (minItems == maxItems); ``timestamp`` is the time.
    """
    out: list[tuple[str, tuple]] = []
    for name, prop in (schema.get("properties") or {}).items():
        if not path and name == "timestamp":
            continue
        label = f"{prefix}{name}"
        kind = prop.get("type")
        kinds = kind if isinstance(kind, list) else [kind]
        if "number" in kinds or "integer" in kinds:
            out.append((label, path + (name,)))
        elif "object" in kinds:
            out.extend(_columns(prop, label + ".", path + (name,)))
        elif "array" in kinds:
            items = prop.get("items") or {}
            size = prop.get("maxItems")
            if size is not None and size == prop.get("minItems") and \
                    items.get("type") in ("number", "integer", ["number", "null"]):
                out.extend((f"{label}[{i}]", path + (name, i)) for i in range(size))
    return out


def _lookup(msg: Any, path: tuple) -> Any:
    for key in path:
        try:
            msg = msg[key]
        except (KeyError, IndexError, TypeError):
            return None
    return msg


def _cell(value: Any) -> str:
    if value is None or isinstance(value, (dict, list, str, bool)):
        return ""
    return repr(value) if isinstance(value, float) else str(value)


def _is_signal(ch: TraceChannel) -> bool:
    return ch.metadata.get("kind") == "signal" or ch.schema_name.startswith(SIGNAL_SCHEMA_PREFIX)


def export_csv(path: str | os.PathLike, out_path: str | os.PathLike,
               topics: Sequence[str] | None = None, structured: bool = False) -> dict:
    """Write the wide CSV (see the module docstring); returns ``{"rows", "columns", "topics"}``.

    ``topics``: export these channels (any kind) instead of every signal channel;
    ``structured``: also flatten the numeric fields of Foxglove (structured) channels.
    """
    path = os.fspath(path)
    channels = read_channels(path)
    by_topic = {ch.topic: ch for ch in channels}
    if topics:
        unknown = [t for t in topics if t not in by_topic]
        if unknown:
            raise TraceError(f"{path}: no channel {unknown[0]!r} (channels: {', '.join(sorted(by_topic))})")
        chosen = [by_topic[t] for t in topics]
    else:
        chosen = [ch for ch in channels if _is_signal(ch) or structured]
    plan: dict[str, list[tuple[str, tuple]]] = {}
    header = ["time"]
    for ch in chosen:
        if ch.schema is None or ch.message_encoding != "json":
            continue
        cols = _columns(ch.schema)
        if cols:
            plan[ch.topic] = [(f"{ch.topic}.{label}", p) for label, p in cols]
            header.extend(name for name, _ in plan[ch.topic])
    index = {name: i for i, name in enumerate(header)}
    rows = 0
    with open(out_path, "w", newline="") as out:
        writer = csv.writer(out)
        writer.writerow(header)
        row: list[str] | None = None
        t_row = None
        for topic, _, t_ns, msg in read_messages(path, list(plan)) if plan else ():
            if t_ns != t_row:
                if row is not None:
                    writer.writerow(row)
                    rows += 1
                t_row = t_ns
                row = [repr(t_row / NS)] + [""] * (len(header) - 1)
            for name, key_path in plan[topic]:
                row[index[name]] = _cell(_lookup(msg, key_path))
        if row is not None:
            writer.writerow(row)
            rows += 1
    return {"rows": rows, "columns": len(header), "topics": list(plan)}
