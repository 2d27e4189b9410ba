"""The public trace reader: signals by topic or block.port, metadata, log, errors."""
from __future__ import annotations

import numpy as np
import pytest

import cosim
from cosim.recording import read_channels, read_log, read_metadata, read_signals

DIAGRAM = """
name: reader-test
simulation: {step: 0.01, stop_time: 0.5, solver: euler}
blocks:
  ramp: {type: ramp, params: {slope: 2.0}}
  g:    {type: gain, params: {k: 3.0}}
connections: [ramp.y -> g.u]
record: {signals: [ramp.y, {signal: g.y, topic: /scaled}]}
"""


@pytest.fixture(scope="module")
def trace(tmp_path_factory):
    folder = tmp_path_factory.mktemp("reader")
    d = folder / "d.yaml"
    d.write_text(DIAGRAM)
    out = folder / "d.mcap"
    cosim.run(d, trace=out)
    return out


def test_signals_by_topic_and_by_block_port(trace):
    every = read_signals(trace)
    assert set(every) == {"/ramp/y", "/scaled"}
    by_port = read_signals(trace, ["g.y"])
    assert list(by_port) == ["/scaled"]
    s = by_port["/scaled"]
    assert (s.block, s.port) == ("g", "y")
    assert len(s.t) == 51 and s.t[0] == 0.0 and s.t[-1] == pytest.approx(0.5)
    np.testing.assert_allclose(s["value"], 6.0 * s.t, atol=1e-12)
    np.testing.assert_allclose(s.columns("value")[:, 0], s["value"])


def test_metadata_and_empty_log(trace):
    md = read_metadata(trace)
    assert float(md["run"]["step"]) == pytest.approx(0.01)
    assert read_log(trace) == []


def test_missing_and_foreign_files_are_trace_errors(tmp_path):
    with pytest.raises(cosim.TraceError, match="no such file"):
        read_signals(tmp_path / "nope.mcap")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not a trace at all")
    with pytest.raises(cosim.TraceError, match="not an MCAP file"):
        read_signals(junk)


def test_channels_from_the_summary(trace):
    channels = {c.topic: c for c in read_channels(trace)}
    assert set(channels) >= {"/ramp/y", "/scaled"}
    scaled = channels["/scaled"]
    assert scaled.schema_name == "cosim.signal.scaled" and scaled.messages == 51
    assert scaled.schema["properties"]["value"]["type"] == "number"
    assert (scaled.metadata["block"], scaled.message_encoding) == ("g", "json")
