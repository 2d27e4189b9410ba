"""Shared by the recording tests: demo recordings and a checked read-back of MCAP files."""
from __future__ import annotations

import json
import math
from pathlib import Path

import jsonschema
from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk
from mcap.stream_reader import StreamReader, breakup_chunk

from cosim import foxglove as fg
from cosim.recording import Channel, Recorder

STEP = 1_000_000  # 1 ms
REFERENCE = Path("/work/shared/reference/foxglove-jsonschema")
ROOT = Path(__file__).resolve().parents[3]


def read_trace(path):
    """(summary, [(topic, schema name, log_time, publish_time, message dict, raw)]) in time order."""
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        out = [(ch.topic, s.name if s else "", m.log_time, m.publish_time,
                json.loads(m.data, parse_constant=_no_constant), m.data)
               for s, ch, m in reader.iter_messages(log_time_order=True)]
    with open(path, "rb") as f:   # the data section CRC, through the streaming reader
        assert sum(1 for _ in StreamReader(f, validate_crcs=True).records) > 0
    return summary, out


def _no_constant(name):
    raise AssertionError(f"invalid JSON constant {name}")


def validators(summary):
    return {ch.topic: jsonschema.Draft202012Validator(json.loads(summary.schemas[ch.schema_id].data))
            for ch in summary.channels.values()}


class Plant:
    """Buffers like a small diagram's ports, changed in place every step."""

    def __init__(self):
        self.pose = [0.0, 0.0, 0.0]
        self.u = [0.0]
        self.torque = [0.0, 0.0]

    def step(self, k):
        t = k * 1e-3
        self.pose[:] = [math.cos(t), math.sin(t), 0.5 * t]
        self.u[0] = 3.0 * t
        self.torque[0] = -t
        self.torque[1] = k

    def specs(self):
        return [Channel("/plant/pose", [self.pose], ["x", "y", "phi"], ["m", "m", "rad"]),
                Channel("/ctl/u", [self.u], units="V"),
                Channel("/plant/torque", [self.torque], units="N m"),
                Channel("/plant/pose3d", [self.pose], kind="pose2d", frame_id="world"),
                Channel("/tf", [self.pose], kind="transform2d", frame_id="world",
                            child_frame_id="robot")]


def run_plant(path, n=600, process=False, **kw):
    plant = Plant()
    with Recorder(path, plant.specs(), STEP, process=process, **kw) as rec:
        for k in range(n):
            plant.step(k)
            rec.capture(k)
    return rec.finish()


def record_demo(path, n=400, chunk_size=4096):
    pose, vec = [0.0, 0.0, 0.0], [0.0, 0.0]
    specs = [Channel("/p", [pose], ["x", "y", "phi"], ["m", "m", "rad"]),
             Channel("/v", [vec], units="V"),
             Channel("/p3", [pose], kind="pose2d")]
    meta = {"run": {"diagram": "demo", "seed": "3"}}
    with Recorder(path, specs, STEP, process=False, batch_rows=64, chunk_size=chunk_size,
                  metadata=meta, attachments=[("diagram.yaml", "application/yaml", "name: demo\n")]) as rec:
        for k in range(n):
            pose[:] = [k * 0.5, math.nan if k == 3 else -k, 0.25]
            vec[:] = [k, 2.0 * k]
            if k % 100 == 0:
                rec.publish("/slow", "demo.Slow", {"type": "object", "properties": {
                    "timestamp": fg.TIME_SCHEMA, "level": {"type": "number"}}}, {"level": k / 10}, k * STEP)
            rec.capture(k)


def trace_messages(path):
    with open(path, "rb") as f:
        return [(ch.topic, m.log_time, m.data) for _, ch, m in
                make_reader(f, validate_crcs=True).iter_messages(log_time_order=True)]


def chunk_ends(path):
    """(end offset, number of messages) of every chunk, from the summary."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        out = []
        for ci in reader.get_summary().chunk_indexes:
            f.seek(ci.chunk_start_offset + 9)
            chunk = Chunk.read(ReadDataStream(f))
            n = sum(type(r).__name__ == "Message" for r in breakup_chunk(chunk))
            out.append((ci.chunk_start_offset + ci.chunk_length, n))
    return out
