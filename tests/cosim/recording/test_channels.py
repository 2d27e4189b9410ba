"""Channels (cosim.recording.channels): checks, shared buffers, the record: spec."""
from __future__ import annotations

import pytest

from cosim.errors import RunError
from cosim.recording import Channel, Recorder
from trace_helpers import STEP


@pytest.mark.parametrize("spec, match", [
    (Channel("/a", [[1.0]], kind="nope"), "kind"),
    (Channel("/a", [[1.0, 2.0]], ["x"]), "2 values"),
    (Channel("/a", [[1.0, 2.0]], kind="pose2d"), "needs 3"),
    (Channel("/a", [[1.0, 2.0]], units=["m", "m", "m"]), "3 units"),
    (Channel("/a", [[1.0]], ["timestamp"]), "timestamp"),
    (Channel("/a", []), "no values"),
])
def test_bad_channel_specs_are_refused(tmp_path, spec, match):
    with pytest.raises(ValueError, match=match):
        Recorder(tmp_path / "x.mcap", [spec], STEP, process=False)


def test_shared_buffers_duplicate_topics_and_bad_values(tmp_path):
    buf = [1.0, 2.0, 3.0]
    with pytest.raises(ValueError, match="twice"):
        Recorder(tmp_path / "d.mcap", [Channel("/a", [buf]), Channel("/a", [buf])], STEP, process=False)
    rec = Recorder(tmp_path / "s.mcap", [Channel("/a", [buf]), Channel("/b", [buf], kind="pose2d")],
                   STEP, process=False)
    assert rec._width == 4   # k and the shared buffer once
    rec.capture(0)
    buf[1] = "oops"
    rec.capture(1)
    with pytest.raises(RunError, match="numbers"):
        rec.flush()
    rec.finish()
