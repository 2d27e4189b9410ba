"""Raw MCAP records (cosim.recording.records): opening, scanning a cut file, the summary."""
from __future__ import annotations

import pytest
from mcap.opcode import Opcode
from mcap.records import Header

from cosim.errors import TraceError
from cosim.recording.records import (RecordScan, open_trace_file, parse_record,
                                     summary_reader)
from trace_helpers import chunk_ends, record_demo


def test_a_scan_stops_at_the_first_incomplete_record(tmp_path):
    path = tmp_path / "t.mcap"
    record_demo(path)
    data = path.read_bytes()
    first_chunk_end = chunk_ends(path)[0][0]
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[:first_chunk_end + 5])
    with open_trace_file(cut) as f:
        scan = RecordScan(f)
        records = list(scan)
        assert summary_reader(f) is None
    assert records[0][0] == Opcode.HEADER and isinstance(parse_record(*records[0]), Header)
    assert Opcode.CHUNK in [op for op, _ in records]
    assert scan.stopped_at <= first_chunk_end + 5 and not scan.data_end
    with open_trace_file(path) as f:
        scan = RecordScan(f)
        list(scan)
        assert scan.data_end and summary_reader(f) is not None
    assert parse_record(Opcode.CHUNK, b"\x00") is None


def test_open_trace_file_checks_the_magic(tmp_path):
    (tmp_path / "x.txt").write_text("not mcap")
    with pytest.raises(TraceError, match=r"x\.txt: not an MCAP file"):
        open_trace_file(tmp_path / "x.txt")
