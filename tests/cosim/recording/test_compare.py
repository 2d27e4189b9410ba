"""``cosim compare`` (cosim.recording.compare): differences read through the public reader."""
from __future__ import annotations

import math

import pytest

from cosim.errors import TraceError
from cosim.recording import Channel, Recorder
from cosim.recording.compare import compare, format_diffs
from trace_helpers import STEP


def _record(path, scale, topic="/p", n=50):
    pose = [0.0, 0.0]
    with Recorder(path, [Channel(topic, [pose], ["x", "y"])], STEP, process=False) as rec:
        for k in range(n):
            pose[:] = [k * scale, math.nan if k == 7 else 1.0]
            rec.capture(k)


def test_largest_difference_per_field(tmp_path):
    _record(tmp_path / "a.mcap", 1.0)
    _record(tmp_path / "b.mcap", 1.0 + 1e-6, n=40)   # only common times count
    diffs = {d.field: d for d in compare(tmp_path / "a.mcap", tmp_path / "b.mcap")}
    x, y = diffs["x"], diffs["y"]
    assert (x.topic, x.samples, x.worst_time) == ("/p", 40, pytest.approx(0.039))
    assert x.max_abs == pytest.approx(39e-6, rel=1e-6)
    assert x.max_rel == pytest.approx(1e-6, rel=1e-6)   # to max |a| over the common times
    assert y.max_abs == 0.0   # NaN on both sides counts as equal
    text = format_diffs(list(diffs.values()), tolerance=1e-6)
    assert "/p.x" in text and "EXCEEDS" in text and "largest difference: 3.900e-05 in /p.x" in text


def test_traces_without_common_topics(tmp_path):
    _record(tmp_path / "a.mcap", 1.0)
    _record(tmp_path / "b.mcap", 1.0, topic="/q")
    with pytest.raises(TraceError, match="no signal topic in common"):
        compare(tmp_path / "a.mcap", tmp_path / "b.mcap")
