"""Channels (cosim.recording.channels): checks, shared buffers, the record: spec."""
from __future__ import annotations

import pytest

from cosim.diagram import loads
from cosim.elaborate import elaborate
from cosim.errors import DiagramError, RunError
from cosim.master import Simulation
from cosim.recording import Channel, Recorder, channels_from_record
from cosim.recording.channels import plan_capture
from cosim.registry import default_registry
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


def test_plan_capture_gives_columns_fields_and_units():
    a, b = [1.0, 2.0], [3.0]
    planned, buffers = plan_capture([Channel("/a", [a], ["x", "y"], "m"),
                                     Channel("/ab", [a, b], units=["V"], metadata={"n": 1})])
    assert buffers == [a, b] and buffers[0] is a
    assert [(c.topic, c.columns, list(c.fields), c.units) for c in planned] == [
        ("/a", (1, 2), ["x", "y"], ["m", "m"]), ("/ab", (1, 2, 3), ["value"], ["V", "V", "V"])]
    assert planned[1].buffers == () and planned[1].metadata == {"n": "1"}


RECORDED = """
name: channels-test
simulation: {step: 0.01, stop_time: 0.05, solver: euler}
blocks:
  c: {type: constant, params: {value: [1, 2, 3]}}
  g: {type: gain, params: {k: 2.0}}
connections: [c.y -> g.u]
record:
  signals:
    - c.y
    - {signal: c.y, as: pose2d, frame: world}
    - {signal: c.y, as: transform2d, parent: odom, child: robot, topic: /tf}
"""


def _model(text):
    return elaborate(loads(text, "channels-test.yaml"), default_registry())


def test_channels_from_a_record_spec():
    model = _model(RECORDED)
    sim = Simulation(model)
    channels = channels_from_record(model, sim.schedule.out_buffers)
    by_topic = {c.topic: c for c in channels}
    assert list(by_topic) == ["/c/y", "/c/y/pose2d", "/tf"]
    y = by_topic["/c/y"]
    assert y.buffers[0] is sim.buffer("c", "y")
    assert (y.kind, y.fields, y.description) == ("signal", ["value[0]", "value[1]", "value[2]"], "c.y")
    assert y.metadata == {"block": "c", "port": "y"}
    assert (by_topic["/c/y/pose2d"].kind, by_topic["/c/y/pose2d"].frame_id) == ("pose2d", "world")
    tf = by_topic["/tf"]
    assert (tf.kind, tf.frame_id, tf.child_frame_id) == ("transform2d", "odom", "robot")
    with pytest.raises(DiagramError, match=r"cannot record g\.nope: no such output"):
        _model(RECORDED.replace("    - c.y\n", "    - g.nope\n", 1))   # validate reports it


def test_record_all_skips_topics_recorded_already():
    model = _model(RECORDED.split("record:")[0] + "record: {signals: all}\n")
    channels = channels_from_record(model, Simulation(model).schedule.out_buffers)
    assert [c.topic for c in channels] == ["/c/y", "/g/y"]
