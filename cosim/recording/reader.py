"""The public trace reader: recorded signals, channels, metadata, log entries and messages.

Every tool that looks into a trace (``cosim compare``, CSV export, reports, figures) reads it
through these functions, so a trace is parsed one way only.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Iterable, Iterator

import numpy as np
import orjson
from mcap.reader import make_reader

from ..errors import TraceError
from .records import open_trace_file, summary_reader

SIGNAL_SCHEMA_PREFIX = "cosim.signal."
LOG_TOPIC = "/log"


@dataclass(frozen=True)
class Signal:
    """One recorded channel: log times and one column per numeric field."""

    topic: str
    t_ns: np.ndarray                      # int64 log times [ns]
    fields: dict[str, np.ndarray] = field(default_factory=dict)
    block: str = ""
    port: str = ""

    @property
    def t(self) -> np.ndarray:
        """Log times [s]."""
        return self.t_ns / 1e9

    def __getitem__(self, name: str) -> np.ndarray:
        return self.fields[name]

    def columns(self, *names: str) -> np.ndarray:
        """The named fields side by side, shape (samples, len(names))."""
        return np.column_stack([self.fields[n] for n in names])


@dataclass(frozen=True)
class LogEntry:
    t: float          # s
    level: int        # foxglove.Log level (1 debug .. 5 fatal)
    name: str
    message: str


@dataclass(frozen=True)
class TraceChannel:
    """One channel as the trace's summary describes it."""

    id: int
    topic: str
    schema_name: str
    schema: dict | None               # the decoded JSON schema (None: not jsonschema)
    message_encoding: str
    metadata: dict[str, str]
    messages: int


def _damaged(trace, exc: Exception) -> TraceError:
    return TraceError(f"{os.fspath(trace)}: cannot read the trace ({exc}); "
                      "try cosim trace recover")


def _records(trace: str | os.PathLike, topics: Iterable[str] | None = None):
    """(schema, channel, log time [ns], decoded message) in log-time order; a damaged file
    is one TraceError line."""
    f = open_trace_file(trace)
    try:
        for schema, channel, message in make_reader(f).iter_messages(
                topics=None if topics is None else list(topics), log_time_order=True):
            yield schema, channel, message.log_time, orjson.loads(message.data)
    except TraceError:
        raise
    except Exception as exc:  # a damaged file: one line
        raise _damaged(trace, exc) from None
    finally:
        f.close()


def read_messages(trace: str | os.PathLike, topics: Iterable[str] | None = None
                  ) -> Iterator[tuple[str, str, int, dict]]:
    """(topic, schema name, log time [ns], decoded message) in log-time order."""
    for schema, channel, t_ns, data in _records(trace, topics):
        yield channel.topic, schema.name if schema else "", t_ns, data


def read_channels(trace: str | os.PathLike) -> list[TraceChannel]:
    """The trace's channels in id order, from its summary section (TraceError without one)."""
    path = os.fspath(trace)
    with open_trace_file(path) as f:
        found = summary_reader(f)
        if found is None:
            raise TraceError(f"{path}: no summary section (the run was cut short?); "
                             f"run `cosim trace recover {path} OUT` first")
        summary = found[1]
        counts = summary.statistics.channel_message_counts
        out = []
        for cid in sorted(summary.channels):
            ch = summary.channels[cid]
            schema = summary.schemas.get(ch.schema_id)
            decoded = None
            if schema is not None and schema.encoding == "jsonschema":
                try:
                    decoded = orjson.loads(schema.data)
                except orjson.JSONDecodeError:
                    decoded = None
            out.append(TraceChannel(cid, ch.topic, schema.name if schema else "", decoded,
                                    ch.message_encoding, dict(ch.metadata), int(counts.get(cid, 0))))
        return out


def read_metadata(trace: str | os.PathLike) -> dict[str, dict[str, str]]:
    """Every metadata record of the trace: name -> {key: value}."""
    f = open_trace_file(trace)
    try:
        return {m.name: dict(m.metadata) for m in make_reader(f).iter_metadata()}
    except Exception as exc:
        raise TraceError(f"{os.fspath(trace)}: cannot read the trace metadata ({exc})") from None
    finally:
        f.close()


def read_log(trace: str | os.PathLike) -> list[LogEntry]:
    """The ``/log`` channel's entries in time order."""
    return [LogEntry(t_ns / 1e9, int(m.get("level", 0)), str(m.get("name", "")),
                     str(m.get("message", "")))
            for _, _, t_ns, m in read_messages(trace, [LOG_TOPIC])]


def read_signals(trace: str | os.PathLike, names: Iterable[str] | None = None
                 ) -> dict[str, Signal]:
    """The recorded signals of a trace, by topic.

    ``names`` selects channels by topic (``/plant/pose``) or by ``block.port``
    (``plant.pose``); None reads every signal channel. Fields missing from some messages are
    NaN there. Raises TraceError for a missing or damaged file.
    """
    wanted = None if names is None else set(names)
    rows: dict[str, tuple[list, dict]] = {}
    origin: dict[str, tuple[str, str]] = {}
    try:
        for schema, channel, t_ns, data in _records(trace):
            if schema is None or not schema.name.startswith(SIGNAL_SCHEMA_PREFIX):
                continue
            topic = channel.topic
            if topic not in origin:
                md = channel.metadata or {}
                origin[topic] = (md.get("block", ""), md.get("port", ""))
            block, port = origin[topic]
            if wanted is not None and topic not in wanted and f"{block}.{port}" not in wanted:
                continue
            times, fields = rows.setdefault(topic, ([], {}))
            k = len(times)
            times.append(t_ns)
            for name, value in data.items():
                if name == "timestamp":
                    continue
                values = value if isinstance(value, list) else [value]
                for i, v in enumerate(values):
                    key = name if not isinstance(value, list) else f"{name}[{i}]"
                    col = fields.setdefault(key, [])
                    col.extend([math.nan] * (k - len(col)))
                    col.append(float(v))
    except (TypeError, ValueError) as exc:  # a field that is not a number
        raise _damaged(trace, exc) from None
    out = {}
    for topic, (times, fields) in rows.items():
        n = len(times)
        cols = {k: np.array(v + [math.nan] * (n - len(v))) for k, v in fields.items()}
        out[topic] = Signal(topic, np.array(times, dtype=np.int64), cols, *origin[topic])
    return out
