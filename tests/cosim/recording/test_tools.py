"""Trace tools (cosim.recording.tools): info and CSV export, and their errors."""
from __future__ import annotations

import csv

import pytest

from cosim.errors import TraceError
from cosim.recording.recover import recover
from cosim.recording.tools import export_csv, format_info, info
from trace_helpers import STEP, chunk_ends, record_demo


def test_info_of_a_complete_trace(tmp_path):
    path = tmp_path / "t.mcap"
    record_demo(path)
    d = info(path)
    assert d["summary"] and d["complete"] and d["library"].startswith("wmr-cosim/")
    assert d["messages"] == 3 * 400 - 1 + 4 and d["chunks"] > 3 and d["bad_chunks"] == 0
    assert (d["start_ns"], d["end_ns"], d["duration_s"]) == (0, 399 * STEP, pytest.approx(0.399))
    counts = {c["topic"]: (c["schema"], c["messages"]) for c in d["channels"]}
    assert counts == {"/p": ("cosim.signal.p", 400), "/v": ("cosim.signal.v", 400),
                      "/p3": ("foxglove.PoseInFrame", 399), "/slow": ("demo.Slow", 4)}
    assert d["metadata"] == {"run": {"diagram": "demo", "seed": "3"}}
    assert d["attachments"] == ["diagram.yaml"]
    text = format_info(d)
    assert "summary   yes" in text and "run: diagram=demo, seed=3" in text
    assert any(line.split() == ["/p3", "foxglove.PoseInFrame", "399"] for line in text.splitlines())


def test_info_of_a_cut_trace_counts_its_complete_chunks(tmp_path):
    path = tmp_path / "t.mcap"
    record_demo(path)
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[:len(data) // 2])
    d = info(cut)
    assert not d["summary"] and not d["complete"] and 0 < d["messages"] < 1203
    assert d["metadata"] and d["attachments"] == ["diagram.yaml"]
    assert "cut short" in format_info(d)


def _csv(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def test_csv_export_of_signal_channels(tmp_path):
    path = tmp_path / "t.mcap"
    record_demo(path)
    out = tmp_path / "t.csv"
    res = export_csv(path, out)
    rows = _csv(out)
    assert rows[0] == ["time", "/p.x", "/p.y", "/p.phi", "/v.value[0]", "/v.value[1]"]
    assert res == {"rows": 400, "columns": 6, "topics": ["/p", "/v"]}
    assert len(rows) == 401
    assert rows[1] == ["0.0", "0.0", "0.0", "0.25", "0.0", "0.0"]
    assert rows[4] == ["0.003", "1.5", "", "0.25", "3.0", "6.0"]   # NaN was left out: empty cell
    assert rows[-1][0] == "0.399" and float(rows[-1][2]) == -399.0


def test_csv_export_of_chosen_and_structured_channels(tmp_path):
    path = tmp_path / "t.mcap"
    record_demo(path)
    out = tmp_path / "c.csv"
    export_csv(path, out, topics=["/slow", "/p3"])
    rows = _csv(out)
    assert rows[0][:2] == ["time", "/slow.level"] and "/p3.pose.position.x" in rows[0]
    col = rows[0].index("/p3.pose.position.x")
    by_time = {r[0]: r for r in rows[1:]}
    assert len(rows) == 1 + 399 and "0.003" not in by_time   # no message at all at 3 ms (NaN pose)
    assert by_time["0.1"][:2] == ["0.1", "10.0"] and by_time["0.101"][1] == ""
    assert float(by_time["0.002"][col]) == 1.0
    export_csv(path, out, structured=True)
    header = _csv(out)[0]
    assert "/p3.pose.orientation.w" in header and "/slow.level" in header
    with pytest.raises(TraceError, match="no channel '/nope'"):
        export_csv(path, out, topics=["/nope"])


def test_errors_name_the_file(tmp_path):
    with pytest.raises(TraceError, match=r"missing\.mcap: no such file"):
        info(tmp_path / "missing.mcap")
    text = tmp_path / "notes.txt"
    text.write_text("hello, not a trace\n")
    for fn in (info, lambda p: recover(p, tmp_path / "o.mcap"),
               lambda p: export_csv(p, tmp_path / "o.csv")):
        with pytest.raises(TraceError, match=r"notes\.txt: not an MCAP file"):
            fn(text)
    with pytest.raises(TraceError, match="directory"):
        info(tmp_path)
    path = tmp_path / "t.mcap"
    record_demo(path)
    data = path.read_bytes()
    head = tmp_path / "head.mcap"
    head.write_bytes(data[:chunk_ends(path)[0][0] - 1])   # no complete chunk yet
    with pytest.raises(TraceError, match=r"head\.mcap: nothing to recover"):
        recover(head, tmp_path / "h.mcap")
    assert not (tmp_path / "h.mcap").exists()
    with pytest.raises(TraceError, match="recover"):
        export_csv(head, tmp_path / "h.csv")
    with pytest.raises(TraceError, match="different output"):
        recover(path, path)
    with pytest.raises(TraceError) as err:
        info(tmp_path / "missing.mcap")
    assert "\n" not in str(err.value)
