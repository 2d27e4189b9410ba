"""`cosim run --live`: a WebSocket client subscribes to two channels of a live run and
checks the messages against their schemas and the trace the same run wrote."""
from __future__ import annotations

import json
import socket
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
from mcap.reader import make_reader

from foxclient import free_port, watch_run

ROOT = Path(__file__).resolve().parents[3]
DEMO = str(ROOT / "diagrams" / "demo.yaml")
TOPICS = {"/plant/y", "/ref/y"}


def trace_messages(path: Path) -> dict[tuple[str, int], bytes]:
    with open(path, "rb") as f:
        return {(c.topic, m.log_time): m.data for _, c, m in make_reader(f).iter_messages()}


def trace_channels(path: Path) -> dict[str, tuple]:
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return {c.topic: (summary.schemas[c.schema_id].name, summary.schemas[c.schema_id].data,
                      dict(c.metadata)) for c in summary.channels.values()}


def test_live_messages_match_the_trace_and_validate_against_their_schemas(tmp_path):
    trace = tmp_path / "live.mcap"
    port = free_port()
    client, code, err = watch_run([DEMO, "--stop-time", "3", "--realtime", "1", "--live",
                                   f"127.0.0.1:{port}", "-o", str(trace), "-q"], tmp_path, TOPICS)
    assert code == 0, err
    assert client.url == f"ws://127.0.0.1:{port}"
    assert client.server_info is not None
    recorded = trace_messages(trace)
    channels = trace_channels(trace)
    advertised = {c["topic"]: c for c in client.channels.values()}
    assert set(advertised) >= set(k for k in channels if k != "/log")   # same channels
    for topic in TOPICS:
        ch = advertised[topic]
        name, schema_bytes, metadata = channels[topic]
        assert (ch["encoding"], ch["schemaEncoding"]) == ("json", "jsonschema")
        assert ch["schemaName"] == name and ch["schema"].encode() == schema_bytes
        assert ch.get("metadata", metadata) == metadata
    got = [m for m in client.messages if m[0] in TOPICS]
    per_topic = {t: [m for m in got if m[0] == t] for t in TOPICS}
    # realtime: every recorded step from the subscription on; the run lasts ~3 s
    assert all(len(v) > 500 for v in per_topic.values()), {t: len(v) for t, v in per_topic.items()}
    for topic, t_ns, data in got:
        assert recorded[(topic, t_ns)] == data          # the trace's bytes, at its log time
        msg = json.loads(data)
        jsonschema.validate(msg, json.loads(advertised[topic]["schema"]))
        assert msg["timestamp"]["sec"] * 10**9 + msg["timestamp"]["nsec"] == t_ns
    for v in per_topic.values():   # in time order, no step sent twice
        times = [t for _, t, _ in v]
        assert times == sorted(set(times))


def test_without_realtime_live_messages_are_a_rate_limited_subset(tmp_path):
    trace = tmp_path / "fast.mcap"
    paper = str(ROOT / "diagrams" / "paper" / "rac_afc_kf_none.yaml")   # ~1 s of steps or more
    client, code, err = watch_run([paper, "--stop-time", "5", "--live",
                                   f"127.0.0.1:{free_port()}", "-o", str(trace), "-q"],
                                  tmp_path, {"/plant/pose", "/kf/pose"})
    assert code == 0, err
    recorded = trace_messages(trace)
    n_trace = sum(1 for k in recorded if k[0] == "/plant/pose")
    got = [m for m in client.messages if m[0] == "/plant/pose"]
    assert 0 < len(got) < n_trace / 5     # sampled, not every step
    assert all(recorded[(t, ts)] == d for t, ts, d in got)


def _plain_messages(tmp_path: Path, name: str, extra: list[str]) -> list:
    out = tmp_path / name
    r = subprocess.run([sys.executable, "-m", "cosim", "run", DEMO, "--stop-time", "2", "-q",
                        "-o", str(out), *extra], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return sorted(trace_messages(out).items())


def test_a_late_client_that_disconnects_changes_nothing_in_the_trace(tmp_path):
    plain = _plain_messages(tmp_path, "plain.mcap", [])
    live = tmp_path / "live.mcap"
    client, code, err = watch_run([DEMO, "--stop-time", "2", "--realtime", "1", "--live",
                                   f"127.0.0.1:{free_port()}", "-o", str(live), "-q"], tmp_path,
                                  TOPICS, join_after=0.5, count=50)   # late, leaves mid-run
    assert code == 0, err
    assert len(client.messages) >= 50
    assert sorted(trace_messages(live).items()) == plain


def test_a_port_in_use_is_one_line_and_exit_2(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        r = subprocess.run([sys.executable, "-m", "cosim", "run", DEMO, "--live",
                            f"127.0.0.1:{port}", "-o", str(tmp_path / "t.mcap")],
                           capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"127.0.0.1:{port}" in lines[0] and "in use" in lines[0]
    assert "Traceback" not in r.stderr and not (tmp_path / "t.mcap").exists()


@pytest.mark.parametrize("arg", ["host:port", "127.0.0.1:70000", "::1:8765"])
def test_a_bad_live_address_is_one_line_and_exit_2(tmp_path, arg):
    r = subprocess.run([sys.executable, "-m", "cosim", "run", DEMO, "--live", arg, "-o",
                        str(tmp_path / "t.mcap")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "--live" in r.stderr and not (tmp_path / "t.mcap").exists()


def test_parse_address_defaults_to_localhost_8765():
    from cosim.live.options import parse_address
    assert parse_address("127.0.0.1:8765") == ("127.0.0.1", 8765)
    assert parse_address("9000") == ("127.0.0.1", 9000)
    assert parse_address("0.0.0.0") == ("0.0.0.0", 8765)
    assert parse_address("[::1]:9001") == ("::1", 9001)
    with pytest.raises(ValueError):
        parse_address("a:b:c")


def test_without_the_live_extra_it_is_one_line_naming_the_extra(monkeypatch, capsys, tmp_path):
    from cosim.cli import main
    monkeypatch.setitem(sys.modules, "foxglove", None)   # import foxglove -> ImportError
    code = main(["run", DEMO, "--live", f"127.0.0.1:{free_port()}", "-o",
                 str(tmp_path / "t.mcap")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "[live]" in err[0]
    assert not (tmp_path / "t.mcap").exists()


class FakeClock:
    """perf_counter that advances only when the pacer sleeps (a run of no compute time)."""

    def __init__(self):
        self.now = 100.0
        self.slept = 0.0

    def perf_counter(self):
        return self.now

    def sleep(self, s):
        self.now += s
        self.slept += s


@pytest.mark.parametrize("factor", [1.0, 4.0])
def test_realtime_sleeps_simulated_time_over_factor(monkeypatch, factor):
    from cosim import check
    from cosim.live import pacing
    from cosim.runner import run_diagram
    clock = FakeClock()
    monkeypatch.setattr(pacing, "time", clock)
    summary = run_diagram(check(DEMO, ["simulation.stop_time=2"]), None, realtime=factor)
    assert summary.result.completed
    # paced up to the last clock check (every CHECK_SECONDS of simulated time)
    assert clock.slept == pytest.approx(2.0 / factor, abs=pacing.CHECK_SECONDS / factor + 1e-9)


ONCE = '''
from cosim import Block, Port
from cosim import foxglove as fg


class Once(Block):
    """Publishes one message at t = 0, as the roundabout reference publishes its map."""
    type_name = "once"
    outputs = (Port("y"),)

    def initialize(self, ctx):
        ctx.publish("/once", "foxglove.Log", fg.log(0, "info", "published once", self.name))

    def output(self, t):
        self.y[0] = t
'''


def test_a_once_only_message_reaches_a_client_that_subscribes_later(tmp_path):
    (tmp_path / "once.py").write_text(ONCE)
    (tmp_path / "d.yaml").write_text(
        "modules: [once.py]\nsimulation: {step: 0.001, stop_time: 2.0}\n"
        "blocks:\n  o: {type: once}\nrecord: {signals: [o.y]}\n")
    trace = tmp_path / "once.mcap"
    client, code, err = watch_run([str(tmp_path / "d.yaml"), "--realtime", "1", "--live",
                                   f"127.0.0.1:{free_port()}", "-o", str(trace), "-q"], tmp_path,
                                  {"/once", "/o/y"}, join_after=0.5)   # long after t = 0
    assert code == 0, err
    recorded = trace_messages(trace)
    once = [m for m in client.messages if m[0] == "/once"]
    assert len(once) == 1 and once[0][1] == 0 and recorded[("/once", 0)] == once[0][2]
    late = [t for topic, t, _ in client.messages if topic == "/o/y"]
    assert late and min(late) > 100_000_000   # the signal's messages start when it joined
