"""The trace writer (cosim.recording.writer): batches and sparse messages into one MCAP file."""
from __future__ import annotations

import pytest

from cosim.errors import RunError
from cosim.recording import Channel, read_messages
from cosim.recording.channels import plan_capture
from cosim.recording.writer import TraceWriter
from trace_helpers import STEP


def _config(channels, width):
    return {"step_ns": STEP, "width": width, "channels": channels, "chunk_size": 4096,
            "level": 1, "profile": "", "library": "test", "metadata": {"run": {"a": "1"}},
            "attachments": []}


def test_rows_and_sparse_messages_are_written_in_time_order(tmp_path):
    planned, _ = plan_capture([Channel("/x", [[0.0]])])
    path = tmp_path / "w.mcap"
    writer = TraceWriter(open(path, "wb"), _config(planned, 2))
    flat = [v for k in range(6) for v in (k, 10.0 * k)]
    sparse = [(4 * STEP, "/note", "demo.Note", b'{"type":"object"}', b'{"n":2}'),
              (1 * STEP, "/note", "demo.Note", None, b'{"n":1}')]
    writer.write_batch(flat, sparse)
    stats = writer.finish()
    assert stats == {"messages": 8, "chunks": 1, "topics": {"/x": 6, "/note": 2}}
    assert writer.finish() == stats
    got = [(topic, t // STEP, msg.get("value", msg.get("n"))) for topic, _, t, msg in read_messages(path)]
    assert got == [("/x", 0, 0.0), ("/x", 1, 10.0), ("/note", 1, 1), ("/x", 2, 20.0),
                   ("/x", 3, 30.0), ("/x", 4, 40.0), ("/note", 4, 2), ("/x", 5, 50.0)]


def test_values_that_are_not_numbers_raise_run_error(tmp_path):
    planned, _ = plan_capture([Channel("/x", [[0.0]])])
    writer = TraceWriter(open(tmp_path / "bad.mcap", "wb"), _config(planned, 2))
    with pytest.raises(RunError, match="numbers"):
        writer.write_batch([0, "oops"], [])
    writer.finish()
