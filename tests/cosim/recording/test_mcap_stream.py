"""The streaming MCAP writer (cosim.recording.mcap_stream), read back with the mcap package."""
from __future__ import annotations

import io
import struct
import zlib

import numpy as np
import pytest
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Chunk, ChunkIndex, DataEnd, Footer, MessageIndex, SummaryOffset
from mcap.stream_reader import StreamReader

from cosim.recording.mcap_stream import MAGIC, McapStreamWriter, Tokens


def _writer(buf, **kw):
    w = McapStreamWriter(buf, **kw)
    w.start("test", "unit")
    sid = w.add_schema("s", b'{"type":"object"}')
    return w, sid


def _batch(n, t0=0, step=1000):
    times = t0 + step * np.arange(n, dtype=np.int64)
    a = [f'{{"a":{i}}}'.encode() for i in range(n)]
    b = Tokens([f"{i * 2}".encode() for i in range(n)], np.array([len(str(i * 2)) for i in range(n)]))
    return times, a, b


def _read_all(data: bytes):
    reader = make_reader(io.BytesIO(data), validate_crcs=True)
    summary = reader.get_summary()
    messages = list(reader.iter_messages(log_time_order=True))
    streamed = list(StreamReader(io.BytesIO(data), validate_crcs=True).records)
    return summary, messages, streamed


def test_batches_and_single_messages_read_back_with_valid_crcs():
    buf = io.BytesIO()
    w, sid = _writer(buf)
    c1 = w.add_channel("/a", sid, {"unit": "m"})
    c2 = w.add_channel("/b", sid)
    times, a, b = _batch(50)
    w.add_batch(times, [(c1, [a]), (c2, [b'{"b":', b, b"}"])])
    w.add_message(c2, 50_000, b'{"b":-1}')
    w.add_metadata("run", {"seed": 7, "solver": "rk4"})
    w.add_attachment("diagram.yaml", "application/yaml", "name: x\n", t_ns=0)
    w.finish()
    w.finish()  # idempotent
    data = buf.getvalue()
    assert data.startswith(MAGIC) and data.endswith(MAGIC)
    summary, messages, streamed = _read_all(data)
    st = summary.statistics
    assert st.message_count == 101 and st.channel_message_counts == {c1: 50, c2: 51}
    assert st.schema_count == 1 and st.channel_count == 2 and st.chunk_count == len(summary.chunk_indexes) == 1
    assert st.metadata_count == 1 and st.attachment_count == 1
    assert (st.message_start_time, st.message_end_time) == (0, 50_000)
    assert summary.channels[c1].metadata == {"unit": "m"} and summary.channels[c1].message_encoding == "json"
    assert summary.schemas[sid].encoding == "jsonschema"
    got = [(ch.topic, m.log_time, m.publish_time, m.sequence, m.data) for _, ch, m in messages]
    assert got[0] == ("/a", 0, 0, 0, b'{"a":0}')
    assert got[1] == ("/b", 0, 0, 0, b'{"b":0}')
    assert got[99] == ("/b", 49_000, 49_000, 49, b'{"b":98}')
    assert got[100] == ("/b", 50_000, 50_000, 50, b'{"b":-1}')
    assert sum(isinstance(r, DataEnd) and r.data_section_crc != 0 for r in streamed) == 1
    reader = make_reader(io.BytesIO(data))
    assert [m.name for m in reader.iter_metadata()] == ["run"]
    assert next(reader.iter_metadata()).metadata == {"seed": "7", "solver": "rk4"}
    att = next(reader.iter_attachments())
    assert (att.name, att.media_type, att.data) == ("diagram.yaml", "application/yaml", b"name: x\n")


def test_messages_interleave_in_time_order_inside_chunks():
    buf = io.BytesIO()
    w, sid = _writer(buf)
    ids = [w.add_channel(f"/c{i}", sid) for i in range(3)]
    times, a, _ = _batch(20)
    w.add_batch(times, [(cid, [a]) for cid in ids])
    w.finish()
    streamed = list(StreamReader(io.BytesIO(buf.getvalue())).records)
    file_order = [(r.log_time, r.channel_id) for r in streamed if type(r).__name__ == "Message"]
    assert file_order == [(int(t), cid) for t in times for cid in ids]


def _chunks_and_indexes(data: bytes):
    """Chunk records with the message index records that follow each one."""
    out = []
    for r in StreamReader(io.BytesIO(data), emit_chunks=True).records:
        if isinstance(r, Chunk):
            out.append((r, []))
        elif isinstance(r, MessageIndex):
            out[-1][1].append(r)
    return out


def test_chunks_are_cut_at_chunk_size_and_message_indexes_point_at_messages():
    buf = io.BytesIO()
    w, sid = _writer(buf, chunk_size=2000)
    c1, c2 = w.add_channel("/a", sid), w.add_channel("/b", sid)
    for k in range(5):
        times, a, b = _batch(40, t0=k * 40_000)
        w.add_batch(times, [(c1, [a]), (c2, [b])])
    w.finish()
    data = buf.getvalue()
    summary, messages, _ = _read_all(data)
    assert len(messages) == 400
    chunks = _chunks_and_indexes(data)
    assert len(chunks) == summary.statistics.chunk_count == len(summary.chunk_indexes) > 5
    for (chunk, indexes), ci in zip(chunks, summary.chunk_indexes):
        raw = zstandard.decompress(chunk.data, chunk.uncompressed_size)
        assert zlib.crc32(raw) == chunk.uncompressed_crc
        assert len(raw) < 2000 + 2 * 60   # at most one row past chunk_size
        assert ci.message_index_offsets.keys() == {ix.channel_id for ix in indexes}
        for ix in indexes:
            times = [t for t, _ in ix.records]
            assert times == sorted(times)
            for t, off in ix.records:
                op, length, cid, _, log_time = struct.unpack_from("<BQHIQ", raw, off)
                assert (op, cid, log_time) == (Opcode.MESSAGE, ix.channel_id, t)
        assert ci.message_start_time == chunk.message_start_time
        assert ci.compressed_size == len(chunk.data) and ci.uncompressed_size == len(raw)


def test_summary_offsets_footer_crc_and_index_locations():
    buf = io.BytesIO()
    w, sid = _writer(buf, chunk_size=500)
    cid = w.add_channel("/a", sid)
    times, a, _ = _batch(30)
    w.add_batch(times, [(cid, [a])])
    w.add_metadata("m", {"k": "v"})
    w.finish()
    data = buf.getvalue()
    footer = Footer.read(ReadDataStream(io.BytesIO(data[-len(MAGIC) - 20:-len(MAGIC)])))
    summary = data[footer.summary_start:len(data) - len(MAGIC) - 29]
    expected = zlib.crc32(data[footer.summary_start:len(data) - len(MAGIC) - 4])
    assert footer.summary_crc == expected
    assert zlib.crc32(summary) != 0
    offsets = [r for r in StreamReader(io.BytesIO(data[footer.summary_offset_start:]), skip_magic=True).records
               if isinstance(r, SummaryOffset)]
    assert {o.group_opcode for o in offsets} == {Opcode.SCHEMA, Opcode.CHANNEL, Opcode.STATISTICS,
                                                  Opcode.CHUNK_INDEX, Opcode.METADATA_INDEX}
    for o in offsets:
        assert data[o.group_start] == o.group_opcode
    for ci in make_reader(io.BytesIO(data)).get_summary().chunk_indexes:
        assert data[ci.chunk_start_offset] == Opcode.CHUNK
        for off in ci.message_index_offsets.values():
            assert data[off] == Opcode.MESSAGE_INDEX
        first = min(ci.message_index_offsets.values())
        assert first == ci.chunk_start_offset + ci.chunk_length
        assert isinstance(ci, ChunkIndex)


def test_overrides_replace_or_drop_single_messages():
    buf = io.BytesIO()
    w, sid = _writer(buf)
    c1, c2 = w.add_channel("/a", sid), w.add_channel("/b", sid)
    times, a, b = _batch(6)
    w.add_batch(times, [(c1, [a], {2: None, 4: b'{"x":1}'}), (c2, [b'{"b":', b, b"}"], {0: None})])
    w.finish()
    summary, messages, _ = _read_all(buf.getvalue())
    assert summary.statistics.channel_message_counts == {c1: 5, c2: 5}
    a_msgs = [(m.log_time, m.sequence, m.data) for _, ch, m in messages if ch.topic == "/a"]
    assert a_msgs == [(0, 0, b'{"a":0}'), (1000, 1, b'{"a":1}'), (3000, 2, b'{"a":3}'),
                      (4000, 3, b'{"x":1}'), (5000, 4, b'{"a":5}')]
    assert [m.log_time for _, ch, m in messages if ch.topic == "/b"] == [1000, 2000, 3000, 4000, 5000]


def test_each_complete_chunk_survives_a_cut_file():
    buf = io.BytesIO()
    w, sid = _writer(buf, chunk_size=300)
    cid = w.add_channel("/a", sid)
    times, a, _ = _batch(60)
    w.add_batch(times[:30], [(cid, [a[:30]])])
    for i in range(30, 60):
        w.add_message(cid, int(times[i]), a[i])
    w.finish()
    data = buf.getvalue()
    index = make_reader(io.BytesIO(data)).get_summary().chunk_indexes
    assert len(index) > 5
    for cut in (index[2].chunk_start_offset + 7, index[4].chunk_start_offset + index[4].chunk_length,
                index[-1].chunk_start_offset + index[-1].chunk_length - 1, len(data) - 30):
        complete = sum(ci.chunk_start_offset + ci.chunk_length <= cut for ci in index)
        n = 0
        with pytest.raises(Exception):   # the stream ends inside a record (or before the footer)
            for r in StreamReader(io.BytesIO(data[:cut]), emit_chunks=True, validate_crcs=True).records:
                n += isinstance(r, Chunk)
        assert n == complete


def test_empty_file_is_valid_and_errors_are_clear():
    buf = io.BytesIO()
    w = McapStreamWriter(buf)
    with pytest.raises(RuntimeError, match="start"):
        w.add_schema("s", b"{}")
    w.start()
    with pytest.raises(ValueError, match="unknown schema"):
        w.add_channel("/x", 99)
    with pytest.raises(ValueError, match="unknown channel"):
        w.add_message(5, 0, b"{}")
    w.finish()
    summary, messages, _ = _read_all(buf.getvalue())
    assert messages == [] and summary.statistics.message_count == 0
    with pytest.raises(RuntimeError, match="finished"):
        w.add_message(1, 0, b"")
    with pytest.raises(ValueError, match="compression"):
        McapStreamWriter(io.BytesIO(), compression="lz4")


def test_explicit_ids_and_uncompressed_chunks(tmp_path):
    path = tmp_path / "x.mcap"
    w = McapStreamWriter(path, compression="")
    w.start()
    sid = w.add_schema("s", b"{}", schema_id=7)
    cid = w.add_channel("/x", sid, channel_id=12)
    with pytest.raises(ValueError, match="taken"):
        w.add_channel("/y", sid, channel_id=12)
    w.add_batch([1, 2], [(cid, [[b"{}", b"[]"]])])
    w.finish()
    summary, messages, _ = _read_all(path.read_bytes())
    assert list(summary.schemas) == [7] and list(summary.channels) == [12]
    assert summary.chunk_indexes[0].compression == ""
    assert [m.data for _, _, m in messages] == [b"{}", b"[]"]
