"""Message encoding (cosim.recording.encoding): schemas, units, non-finite samples."""
from __future__ import annotations

import json
import math

import jsonschema
import numpy as np
import pytest

from cosim import foxglove as fg
from cosim.recording import Channel, Recorder
from cosim.recording.channels import plan_capture
from cosim.recording.encoding import ChannelEncoder
from trace_helpers import REFERENCE, STEP, read_trace, run_plant, validators


def test_schemas_carry_units_and_channels_carry_metadata(tmp_path):
    path = tmp_path / "run.mcap"
    run_plant(path, n=3)
    summary, _ = read_trace(path)
    for s in summary.schemas.values():
        assert fg.parser_problems(json.loads(s.data)) == [], s.name   # Foxglove can read them all
    ch = {c.topic: c for c in summary.channels.values()}
    pose = json.loads(summary.schemas[ch["/plant/pose"].schema_id].data)
    assert summary.schemas[ch["/plant/pose"].schema_id].name == "cosim.signal.plant.pose"
    assert pose["properties"]["phi"] == {"type": "number", "description": "unit: rad"}
    assert pose["required"] == ["timestamp"]
    torque = json.loads(summary.schemas[ch["/plant/torque"].schema_id].data)
    assert torque["properties"]["value"]["minItems"] == torque["properties"]["value"]["maxItems"] == 2
    assert ch["/plant/pose"].metadata == {"kind": "signal", "fields": "x,y,phi", "units": "m,m,rad"}
    assert ch["/ctl/u"].metadata["units"] == "V"
    assert summary.schemas[ch["/plant/pose3d"].schema_id].name == "foxglove.PoseInFrame"
    assert ch["/tf"].metadata["child_frame_id"] == "robot"


def test_non_finite_samples_are_left_out_and_json_stays_valid(tmp_path):
    path = tmp_path / "nan.mcap"
    pose, vec = [0.0, 0.0, 0.0], [0.0, 0.0]
    specs = [Channel("/p", [pose], ["x", "y", "phi"]), Channel("/v", [vec]),
             Channel("/p3", [pose], kind="pose2d")]
    with Recorder(path, specs, STEP, process=False) as rec:
        for k in range(6):
            pose[:] = [float(k), math.nan if k == 2 else 1.0, math.inf if k == 3 else 2.0]
            vec[:] = [1.0, -math.inf if k == 4 else 0.5]
            rec.capture(k)
    summary, msgs = read_trace(path)   # json.loads would fail on NaN/Infinity tokens
    validate = validators(summary)
    for topic, _, _, _, msg, raw in msgs:
        validate[topic].validate(msg)
        assert b"NaN" not in raw and b"Infinity" not in raw and b"null" not in raw
    p = {t // STEP: m for topic, _, t, _, m, _ in msgs if topic == "/p"}
    assert "y" not in p[2] and p[2]["x"] == 2.0 and p[2]["phi"] == 2.0
    assert "phi" not in p[3] and p[3]["y"] == 1.0
    v = {t // STEP: m for topic, _, t, _, m, _ in msgs if topic == "/v"}
    assert "value" not in v[4] and v[5]["value"] == [1.0, 0.5]
    assert sorted(t // STEP for topic, _, t, _, _, _ in msgs if topic == "/p3") == [0, 1, 4, 5]


@pytest.mark.skipif(not REFERENCE.is_dir(), reason="Foxglove reference schemas absent")
def test_structured_channels_validate_against_foxglove_reference(tmp_path):
    path = tmp_path / "run.mcap"
    run_plant(path, n=20)
    refs = {n: json.loads((REFERENCE / f"{n}.json").read_text())
            for n in ("foxglove.PoseInFrame", "foxglove.FrameTransform", "foxglove.Log")}
    with Recorder(tmp_path / "log.mcap", [], STEP, process=False) as rec:
        rec.log(5 * STEP, "error", "plant", "wheel slip")
    _, logs = read_trace(tmp_path / "log.mcap")
    _, msgs = read_trace(path)
    checked = 0
    for _, schema, _, _, msg, _ in msgs + logs:
        if schema in refs:
            jsonschema.validate(msg, refs[schema])
            checked += 1
    assert checked == 2 * 20 + 1


def _encoder(channel):
    return ChannelEncoder(plan_capture([channel])[0][0])


def _messages(enc, rows, t_ns):
    """Encode rows (values only) at t_ns the way the writer does; None: a dropped message."""
    out = enc.payloads(np.array(rows, dtype=np.float64), np.array(t_ns, dtype=np.int64))
    return [None if m is None else json.loads(m) for m in out]


def test_a_nan_sample_leaves_its_field_out():
    enc = _encoder(Channel("/p", [[0.0, 0.0]], ["a", "b"], ["m", ""]))
    assert enc.schema_name == "cosim.signal.p"
    assert enc.schema["properties"]["b"]["description"] == "dimensionless"
    got = _messages(enc, [[1.0, 2.0], [math.nan, 3.5]], [0, 1_500_000_000])
    assert got == [{"timestamp": {"sec": 0, "nsec": 0}, "a": 1.0, "b": 2.0},
                   {"timestamp": {"sec": 1, "nsec": 500_000_000}, "b": 3.5}]


def test_vectors_and_poses_with_non_finite_values():
    vec = _encoder(Channel("/v", [[0.0, 0.0]]))
    assert _messages(vec, [[1.0, 2.0], [1.0, math.inf]], [0, 1]) == [
        {"timestamp": {"sec": 0, "nsec": 0}, "value": [1.0, 2.0]},
        {"timestamp": {"sec": 0, "nsec": 1}}]
    pose = _encoder(Channel("/q", [[0.0, 0.0, 0.0]], kind="pose2d", frame_id="world"))
    first, dropped = _messages(pose, [[1.0, 2.0, math.pi], [math.nan, 0.0, 0.0]], [0, 1])
    assert dropped is None and first["frame_id"] == "world"
    assert first["pose"]["orientation"]["z"] == pytest.approx(1.0)
