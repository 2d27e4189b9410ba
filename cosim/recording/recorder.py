"""The Recorder: a run recorded to MCAP, one channel per recorded signal.

The master calls ``rec.capture(k)`` at every recorded step ``k``. ``capture`` is a small
generated function that appends ``k`` and the current buffer values to one flat list
(~0.5 us); when the list holds ``limit`` rows it goes to the trace writer
(:class:`~.writer.TraceWriter`). ``limit`` is the smallest of ``batch_rows``, the rows of
about one chunk, and the rows captured in FLUSH_SECONDS of wall time at the rate measured
over the last batch: rows reach the writer at least every ~0.2 s or every chunk, so a kill -9
of the main process loses at most that much (the writer then finishes the file). The wall
clock is read once per batch, never per step. By default it runs in a writer process (``process=True``,
:mod:`.writer_process`), so the simulation core is not slowed; ``process=False`` does the same
work inline (identical bytes). Messages and schemas: :mod:`.encoding`.

Sparse messages: ``rec.publish(...)`` (e.g. a map, once) and ``rec.log(...)`` (``/log``,
``foxglove.Log``) are sent with the next batch and written in time order among the rows.

If the writer dies, the next batch raises :class:`cosim.errors.RunError`; the complete chunks
on disk can be read back with ``cosim trace recover``.
"""
from __future__ import annotations

import os
import time
from typing import Any, Mapping, Sequence

import orjson

from .. import foxglove as fg
from .channels import Channel, plan_capture
from .encoding import sparse_payload
from .writer import TraceWriter
from .writer_process import WriterProcess

SPARSE_FLUSH = 1000        # pending sparse messages that force a batch
FLUSH_SECONDS = 0.2        # rows reach the writer at least this often (at the measured rate)
FIRST_ROWS = 64            # the first batch, before a rate is measured


class Recorder:
    """Record a run to an MCAP file at ``path`` (see the module docstring).

    ``channels``: what to record (:class:`Channel`, buffers included); ``step_ns``: time of one step index k in ns; ``metadata``: metadata records
    ``{name: {key: value}}`` (e.g. ``{"run": {...}}``); ``attachments``: ``(name, media_type,
    data)`` (e.g. the diagram YAML). Use as a context manager, or call ``finish()`` (and
    ``close_on_error()`` on error paths).
    """

    def __init__(self, path: str | os.PathLike, channels: Sequence[Channel], step_ns: int, *,
                 metadata: Mapping[str, Mapping[str, Any]] | None = None,
                 attachments: Sequence[tuple[str, str, bytes | str]] = (),
                 process: bool = True, batch_rows: int = 2000, chunk_size: int = 1 << 20,
                 level: int = 1, profile: str = "", library: str | None = None):
        from .. import __version__
        self.path = os.fspath(path)
        self.process = bool(process)
        planned, self._buffers = plan_capture(channels)
        self._width = 1 + sum(len(b) for b in self._buffers)
        self._topics = {ch.topic for ch in planned}
        config = {
            "step_ns": int(step_ns), "width": self._width, "channels": planned,
            "chunk_size": int(chunk_size), "level": int(level), "profile": profile,
            "library": library or f"wmr-cosim/{__version__}",
            "metadata": {str(n): {str(k): str(v) for k, v in d.items()}
                         for n, d in (metadata or {}).items()},
            "attachments": [(n, m, d.encode("utf-8") if isinstance(d, str) else bytes(d))
                            for n, m, d in attachments],
        }
        self.step_ns = int(step_ns)
        self._flat: list = []
        self._sparse: list[tuple] = []
        self._sparse_schemas: dict[str, tuple[str, bool]] = {}   # topic: (schema, has timestamp)
        self._batch_rows = max(1, int(batch_rows))
        # rows of about one chunk (JSON: ~24 bytes a value, ~70 a message header)
        row_bytes = sum(70 + 24 * len(ch.columns) for ch in planned) or 1
        self._chunk_rows = max(1, int(chunk_size) // row_bytes)
        self._limit = [min(FIRST_ROWS, self._batch_rows, self._chunk_rows) * self._width]
        self._last_flush = time.perf_counter()
        self._done = False
        self._stats: dict = {}
        stream = open(self.path, "wb")   # errors (no such directory, permission) surface here
        try:
            self._writer: TraceWriter | WriterProcess = (
                WriterProcess(stream, config, self.path) if self.process
                else TraceWriter(stream, config))
        except BaseException:
            stream.close()
            raise
        self.capture = self._make_capture()

    # -- setup
    def _make_capture(self):
        names = [f"b{i}" for i in range(len(self._buffers))]
        args = "".join(f", {n}=_bufs[{i}]" for i, n in enumerate(names))
        body = "".join(f"    _ext({n})\n" for n in names)
        src = (f"def capture(k, _app=_flat.append, _ext=_flat.extend, _len=len, _flat=_flat,"
               f" _lim=_lim, _flush=_flush{args}):\n"
               f"    _app(k)\n{body}"
               f"    if _len(_flat) >= _lim[0]:\n        _flush()\n")
        namespace = {"_flat": self._flat, "_bufs": self._buffers, "_lim": self._limit,
                     "_flush": self._flush_rows}
        exec(src, namespace)
        capture = namespace["capture"]
        capture.__doc__ = "Record the current buffer values as step k (time k * step_ns)."
        return capture

    # -- handing over
    def _flush_rows(self) -> None:
        if self._done:          # captures after finish() are dropped
            self._flat.clear()
            return
        if not self._flat and not self._sparse:
            return
        sparse, self._sparse = self._sparse, []
        rows = len(self._flat) // self._width
        try:
            self._writer.write_batch(self._flat, sparse)
        finally:
            self._flat.clear()
            now = time.perf_counter()
            if rows:   # next batch: the rows of FLUSH_SECONDS at this batch's rate
                rate = rows / max(now - self._last_flush, 1e-6)
                self._limit[0] = self._width * max(1, min(
                    self._batch_rows, self._chunk_rows, int(rate * FLUSH_SECONDS)))
            self._last_flush = now

    # -- public API
    @property
    def buffers(self) -> list[list]:
        """The lists a row captures, in column order (after the step k)."""
        return list(self._buffers)

    def capture_rows(self, rows) -> None:
        """Record many steps at once (the accelerated mode's chunks): ``rows`` is a 2-D
        array, column 0 the step k, then the values of :attr:`buffers`."""
        self._flat.extend(rows.ravel().tolist())
        if len(self._flat) >= self._limit[0]:
            self._flush_rows()

    def flush(self) -> None:
        """Hand the pending rows and sparse messages to the writer now."""
        if not self._done:
            self._flush_rows()

    def publish(self, topic: str, schema_name: str, schema: Mapping | None, message: Mapping,
                t_ns: int) -> None:
        """Record one sparse message (e.g. a map) at ``t_ns``.

        ``schema`` None: the Foxglove schema ``schema_name`` (cosim.foxglove.SCHEMAS). The
        message is encoded now (later changes to the dict are not recorded); a ``timestamp``
        is added when the schema has one and the message lacks it; NaN becomes null.
        """
        if self._done:
            return
        known = self._sparse_schemas.get(topic)
        schema_bytes = None
        if known is None:
            if topic in self._topics:
                raise ValueError(f"topic {topic!r} is a recorded signal; publish on another topic")
            if schema is None:
                schema = fg.SCHEMAS.get(schema_name)
                if schema is None:
                    raise ValueError(f"unknown schema {schema_name!r} for topic {topic!r}: give its "
                                     f"JSON schema (known: {', '.join(sorted(fg.SCHEMAS))})")
            problems = fg.parser_problems(schema)
            if problems:
                raise ValueError(f"schema {schema_name!r} for topic {topic!r} cannot be read by "
                                 f"Foxglove: {problems[0]}")
            schema_bytes = orjson.dumps(schema)
            known = (schema_name, "timestamp" in schema.get("properties", {}))
            self._sparse_schemas[topic] = known
        elif known[0] != schema_name:
            raise ValueError(f"topic {topic!r} carries {known[0]}, not {schema_name}")
        try:
            data = sparse_payload(message, known[1], t_ns)
        except TypeError as exc:
            raise ValueError(f"message on {topic!r} is not JSON-serialisable: {exc}") from None
        self._sparse.append((int(t_ns), topic, schema_name, schema_bytes, data))
        if len(self._sparse) >= SPARSE_FLUSH:
            self._flush_rows()

    def log(self, t_ns: int, level: int | str, name: str, text: str) -> None:
        """A foxglove.Log message on ``/log``."""
        self.publish("/log", "foxglove.Log", fg.LOG, fg.log(t_ns, level, text, name), t_ns)

    def add_metadata(self, name: str, data: Mapping[str, Any]) -> None:
        """Write a metadata record ``name`` now, after the rows captured so far (e.g. how
        the run ended). Nothing after finish()."""
        if self._done:
            return
        self._flush_rows()
        self._writer.add_metadata(str(name), {str(k): str(v) for k, v in data.items()})

    def finish(self) -> dict:
        """Flush, write the summary and close. Idempotent; returns counts
        ``{"messages", "chunks", "topics": {topic: n}}`` (empty if the writer was lost)."""
        if self._done:
            return self._stats
        try:
            self._flush_rows()
        finally:
            self._done = True
            self._stats = self._writer.finish()
        return self._stats

    def close_on_error(self) -> None:
        """Finish as well as possible after an error or Ctrl-C; never raises."""
        try:
            self.finish()
        except Exception:
            pass

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.finish()
        else:
            self.close_on_error()
