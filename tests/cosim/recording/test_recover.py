"""Recovery of cut files (cosim.recording.recover)."""
from __future__ import annotations

import json

from mcap.reader import make_reader
from mcap.writer import Writer as McapWriter

from cosim.recording.recover import recover
from trace_helpers import STEP, chunk_ends, record_demo, trace_messages


def test_recover_keeps_every_complete_chunk_whatever_the_cut(tmp_path):
    path = tmp_path / "t.mcap"
    record_demo(path)
    data = path.read_bytes()
    full = trace_messages(path)
    ends = chunk_ends(path)
    assert len(ends) >= 6
    cuts = [ends[0][0], ends[0][0] + 1, (ends[1][0] + ends[2][0]) // 2, ends[3][0] - 1,
            ends[-1][0], len(data) - 100, len(data)]
    for cut in cuts:
        part = tmp_path / f"cut{cut}.mcap"
        part.write_bytes(data[:cut])
        expected = sum(n for end, n in ends if end <= cut)
        out = tmp_path / f"rec{cut}.mcap"
        counts = recover(part, out)
        assert counts["messages"] == expected, cut
        assert counts["bad_chunks"] == 0 and counts["metadata"] == 1 and counts["attachments"] == 1
        got = trace_messages(out)
        assert sorted(got) == sorted(full[:len(got)]) and len(got) == expected
        with open(out, "rb") as f:
            reader = make_reader(f)
            assert reader.get_summary().statistics.message_count == expected
            assert [a.name for a in reader.iter_attachments()] == ["diagram.yaml"]


def test_recover_skips_a_damaged_chunk(tmp_path):
    path = tmp_path / "t.mcap"
    record_demo(path)
    data = bytearray(path.read_bytes())
    ends = chunk_ends(path)
    with open(path, "rb") as f:
        ci = make_reader(f).get_summary().chunk_indexes[1]
    data[ci.chunk_start_offset + ci.chunk_length - 10] ^= 0xFF   # inside the compressed data
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    counts = recover(bad, tmp_path / "fixed.mcap")
    assert counts["bad_chunks"] == 1
    assert counts["messages"] == sum(n for _, n in ends) - ends[1][1]


def test_recover_reads_files_of_other_writers(tmp_path):
    """mcap's own Writer puts schemas and channels inside chunks."""
    path = tmp_path / "other.mcap"
    with open(path, "wb") as f:
        w = McapWriter(f, chunk_size=2000)
        w.start()
        sid = w.register_schema("s", "jsonschema", b'{"type":"object"}')
        cid = w.register_channel("/o", "json", sid)
        for k in range(300):
            w.add_message(cid, k * STEP, json.dumps({"k": k}).encode(), k * STEP)
        w.finish()
    data = path.read_bytes()
    (tmp_path / "cut.mcap").write_bytes(data[:len(data) * 2 // 3])
    counts = recover(tmp_path / "cut.mcap", tmp_path / "fixed.mcap")
    got = trace_messages(tmp_path / "fixed.mcap")
    assert counts["messages"] == len(got) > 100
    assert [json.loads(d)["k"] for _, _, d in got] == list(range(len(got)))
