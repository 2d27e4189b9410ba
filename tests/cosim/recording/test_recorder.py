"""The Recorder (cosim.recording.recorder): capture, sparse messages, metadata, finish."""
from __future__ import annotations

import math
import os
import time

import psutil
import pytest
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader

from cosim import foxglove as fg
from cosim.recording import Channel, Recorder
from trace_helpers import STEP, Plant, read_trace, run_plant, validators


def test_signals_read_back_with_times_values_and_schemas(tmp_path):
    path = tmp_path / "run.mcap"
    stats = run_plant(path, n=700, batch_rows=256)
    summary, msgs = read_trace(path)
    topics = ["/plant/pose", "/ctl/u", "/plant/torque", "/plant/pose3d", "/tf"]
    assert stats["messages"] == summary.statistics.message_count == 5 * 700
    assert stats["topics"] == {t: 700 for t in topics}
    counts = summary.statistics.channel_message_counts
    assert {summary.channels[c].topic: n for c, n in counts.items()} == stats["topics"]
    validate = validators(summary)
    plant = Plant()
    by_time: dict = {}
    for topic, schema, log_time, publish_time, msg, _ in msgs:
        assert log_time == publish_time and log_time % STEP == 0
        assert msg["timestamp"] == fg.timestamp(log_time)
        validate[topic].validate(msg)
        by_time.setdefault(log_time, {})[topic] = msg
    assert sorted(by_time) == [k * STEP for k in range(700)]
    for k in (0, 1, 255, 256, 699):
        plant.step(k)
        row = by_time[k * STEP]
        assert row["/plant/pose"] == {"timestamp": fg.timestamp(k * STEP), "x": plant.pose[0],
                                      "y": plant.pose[1], "phi": plant.pose[2]}
        assert row["/ctl/u"]["value"] == plant.u[0]
        assert row["/plant/torque"]["value"] == plant.torque
        pose = row["/plant/pose3d"]
        assert pose["frame_id"] == "world"
        assert pose["pose"]["position"] == {"x": plant.pose[0], "y": plant.pose[1], "z": 0.0}
        q = pose["pose"]["orientation"]
        assert 2 * math.atan2(q["z"], q["w"]) == pytest.approx(plant.pose[2], abs=1e-12)
        tf = row["/tf"]
        assert (tf["parent_frame_id"], tf["child_frame_id"]) == ("world", "robot")
        assert tf["translation"] == pose["pose"]["position"] and tf["rotation"] == q


def test_publish_and_log_are_written_in_time_order(tmp_path):
    path = tmp_path / "sparse.mcap"
    x = [0.0]
    with Recorder(path, [Channel("/x", [x])], STEP, process=False, batch_rows=50) as rec:
        for k in range(200):
            x[0] = k
            if k == 0:
                rec.publish("/map", "foxglove.SceneUpdate", None,
                            fg.scene_update([fg.scene_entity(0, "map", "road")]), 0)
            if k in (10, 120):
                rec.log(k * STEP, "warning", "ctl", f"saturated at {k}")
            if k == 60:
                rec.publish("/custom", "my.Thing", {"type": "object", "properties": {
                    "timestamp": fg.TIME_SCHEMA, "n": {"type": "integer"}}}, {"n": k}, k * STEP)
            rec.capture(k)
        with pytest.raises(ValueError, match="unknown schema"):
            rec.publish("/y", "no.Such", None, {}, 0)
        with pytest.raises(ValueError, match="recorded signal"):
            rec.publish("/x", "foxglove.Log", None, {}, 0)
        with pytest.raises(ValueError, match="carries"):
            rec.publish("/map", "foxglove.Log", None, {}, 0)
        with pytest.raises(ValueError, match="cannot be read by Foxglove: n: unsupported type"):
            rec.publish("/z", "my.Z", {"type": "object", "properties": {"n": {"type": ["number", "null"]}}}, {}, 0)
    summary, msgs = read_trace(path)
    validate = validators(summary)
    for topic, _, _, _, msg, _ in msgs:
        validate[topic].validate(msg)
    with open(path, "rb") as f:
        file_order = [(r.log_time, r.channel_id) for r in StreamReader(f).records
                      if type(r).__name__ == "Message"]
    assert [t for t, _ in file_order] == sorted(t for t, _ in file_order)
    topic_of = {c.id: c.topic for c in summary.channels.values()}
    sparse = [(t // STEP, topic_of[c]) for t, c in file_order if topic_of[c] != "/x"]
    assert sparse == [(0, "/map"), (10, "/log"), (60, "/custom"), (120, "/log")]
    logs = [m for topic, _, _, _, m, _ in msgs if topic == "/log"]
    assert logs[0]["level"] == 3 and logs[0]["name"] == "ctl" and logs[1]["message"] == "saturated at 120"
    custom = [m for topic, _, _, _, m, _ in msgs if topic == "/custom"][0]
    assert custom == {"timestamp": fg.timestamp(60 * STEP), "n": 60}


def test_run_metadata_and_attachments(tmp_path):
    path = tmp_path / "meta.mcap"
    meta = {"run": {"diagram": "rac-afc", "seed": 7, "step": 0.001, "solver": "bs3",
                    "python": "3.11", "numpy": "2.4", "mcap": "1.6", "wmr-cosim": "0.1.0"}}
    with Recorder(path, [], STEP, metadata=meta, process=False,
                  attachments=[("diagram.yaml", "application/yaml", "name: rac-afc\n")]) as rec:
        rec.capture(0)
    with open(path, "rb") as f:
        reader = make_reader(f)
        got = {m.name: m.metadata for m in reader.iter_metadata()}
        att = list(reader.iter_attachments())
        header = reader.get_header()
    assert got == {"run": {k: str(v) for k, v in meta["run"].items()}}
    assert [(a.name, a.media_type, a.data) for a in att] == [("diagram.yaml", "application/yaml", b"name: rac-afc\n")]
    assert header.library.startswith("wmr-cosim/")


def test_finish_is_idempotent_and_exceptions_still_close_the_file(tmp_path):
    path = tmp_path / "ctrl_c.mcap"
    x = [0.0]
    with pytest.raises(KeyboardInterrupt):
        with Recorder(path, [Channel("/x", [x])], STEP, process=False, batch_rows=10) as rec:
            for k in range(25):
                x[0] = k
                rec.capture(k)
            raise KeyboardInterrupt
    assert rec.finish() == rec.finish()
    rec.capture(99)   # after finish: dropped
    summary, msgs = read_trace(path)
    assert [m[4]["value"] for m in msgs] == list(range(25))


@pytest.mark.parametrize("process", [False, True])
def test_memory_stays_flat_on_long_runs(tmp_path, process):
    plant = Plant()
    me = psutil.Process()
    path = tmp_path / "long.mcap"
    rec = Recorder(path, plant.specs()[:3], STEP, process=process, batch_rows=1000,
                   chunk_size=256 * 1024)
    writer = psutil.Process(rec._writer.proc.pid) if process else None
    for _ in range(500):   # the writer process has imported its modules once it wrote the header
        if os.path.getsize(path) > 0:
            break
        time.sleep(0.01)
    samples = []
    for k in range(120_000):
        plant.step(k)
        rec.capture(k)
        if k % 12_000 == 11_999:
            samples.append(me.memory_info().rss + (writer.memory_info().rss if writer else 0))
    stats = rec.finish()
    assert stats["messages"] == 360_000
    grown = max(samples[1:]) - samples[0]   # from 12k rows to 10x as many
    assert grown < 16 * 2**20, f"memory grew by {grown / 2**20:.1f} MB"
    assert os.path.getsize(path) > 4 * 2**20   # the data went to disk


def test_rows_reach_the_writer_within_the_flush_time(tmp_path, monkeypatch):
    """The batch shrinks to the rows of FLUSH_SECONDS at the measured rate (the wall clock is
    read once per batch): a slow run hands its rows over every ~0.2 s, not every 2000 rows."""
    import time as _time
    from cosim.recording import recorder as recorder_module
    buf = [0.0]
    sent = []
    rec = Recorder(tmp_path / "t.mcap", [Channel("/s", [buf])], 1_000_000, process=False)
    write = rec._writer.write_batch
    monkeypatch.setattr(rec._writer, "write_batch",
                        lambda flat, sparse: (sent.append(len(flat) // 2), write(flat, sparse)))
    for k in range(300):        # 1000 rows/s: batches of ~200 rows (0.2 s)
        buf[0] = float(k)
        rec.capture(k)
        _time.sleep(0.001)
    rec.finish()
    assert sent[0] == recorder_module.FIRST_ROWS
    assert all(n <= 1.6 * recorder_module.FLUSH_SECONDS * 1000 for n in sent), sent
    assert sum(sent) == 300
