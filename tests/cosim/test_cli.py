"""`cosim run` end to end: the MCAP trace, metadata, schemas, export, stop signals."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import jsonschema
import pytest
from mcap.reader import make_reader

from cosim.cli import main

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "diagrams" / "demo.yaml"

LONG = """
name: long-run
simulation: {step: 0.001, stop_time: 2000.0, solver: rk4}
blocks:
  src: {type: sine, params: {amplitude: [1.0, 2.0]}}
  int: {type: integrator}
connections: [src.y -> int.u]
record: {signals: [src.y, int.y]}
"""


def _read(path):
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        msgs = [(ch.topic, json.loads(m.data), m.log_time, m.publish_time, sc)
                for sc, ch, m in reader.iter_messages()]
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
        atts = [a.name for a in reader.iter_attachments()]
    return summary, msgs, meta, atts


def test_run_writes_a_valid_trace(tmp_path, capsys):
    out = tmp_path / "demo.mcap"
    assert main(["run", str(DEMO), "-o", str(out), "--stop-time", "1"]) == 0
    assert "1001 steps" in capsys.readouterr().out
    summary, msgs, meta, atts = _read(out)
    topics = {ch.topic for ch in summary.channels.values()}
    assert topics == {"/ref/y", "/plant/y", "/err/y", "/sat/y"}
    counts = summary.statistics.channel_message_counts
    assert set(counts.values()) == {1001}
    run = meta["run"]
    assert run["diagram"] == "demo-servo" and run["solver"] == "bs3" and run["seed"] == "1"
    assert "numpy" in run and "wmr_cosim" in run
    assert atts == ["demo.yaml", "demo.resolved.yaml"]
    schemas = {}
    for topic, data, log_time, pub_time, sc in msgs[:400]:
        assert log_time == pub_time
        ts = data["timestamp"]
        assert ts["sec"] * 1_000_000_000 + ts["nsec"] == log_time
        schema = schemas.setdefault(sc.id, json.loads(sc.data))
        jsonschema.validate(data, schema)
    last = [d for t, d, *_ in msgs if t == "/plant/y"][-1]
    assert last["value"] == pytest.approx(1.0, abs=1e-3)


def test_trace_info_and_csv_export(tmp_path, capsys):
    out = tmp_path / "demo.mcap"
    assert main(["run", str(DEMO), "-o", str(out), "--stop-time", "0.5", "--quiet"]) == 0
    assert main(["trace", "info", str(out)]) == 0
    info = capsys.readouterr().out
    assert "/plant/y" in info and "501" in info
    csv = tmp_path / "demo.csv"
    assert main(["trace", "export", str(out), "-o", str(csv)]) == 0
    lines = csv.read_text().splitlines()
    header = lines[0].split(",")
    assert header[0] == "time" and "/plant/y.value" in header
    assert len(lines) == 502
    assert float(lines[-1].split(",")[0]) == pytest.approx(0.5)


def test_overrides_reach_the_run(tmp_path):
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    assert main(["run", str(DEMO), "-o", str(a), "--stop-time", "1", "--quiet"]) == 0
    assert main(["run", str(DEMO), "-o", str(b), "--stop-time", "1", "--quiet",
                 "--set", "parameters.kp=5"]) == 0
    ya = [d["value"] for t, d, *_ in _read(a)[1] if t == "/plant/y"]
    yb = [d["value"] for t, d, *_ in _read(b)[1] if t == "/plant/y"]
    assert abs(ya[700] - yb[700]) > 1e-3


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_stop_signal_finishes_a_readable_trace(tmp_path, sig):
    diagram = tmp_path / "long.yaml"
    diagram.write_text(LONG)
    out = tmp_path / "long.mcap"
    proc = subprocess.Popen([sys.executable, "-m", "cosim.cli", "run", str(diagram), "-o",
                             str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    deadline = time.time() + 60
    while (not out.exists() or out.stat().st_size < 200_000) and time.time() < deadline:
        time.sleep(0.1)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, stderr  # 143 SIGTERM, 130 Ctrl-C (issue 10)
    assert "stopped on request" in stdout
    summary, msgs, meta, _ = _read(out)  # complete file: summary, CRCs valid
    assert summary is not None and len(msgs) > 1000
    assert meta["run"]["diagram"] == "long-run"
    assert meta["stop"]["reason"] == f"stopped by signal {sig.name}"
    assert 0 < float(meta["stop"]["time_reached"]) < 1000
    logs = [m[1]["message"] for m in msgs if m[0] == "/log"]
    assert any(f"stopped by {sig.name} at t=" in m for m in logs), logs


def test_killed_run_is_recoverable(tmp_path, capsys):
    diagram = tmp_path / "long.yaml"
    diagram.write_text(LONG)
    out = tmp_path / "killed.mcap"
    proc = subprocess.Popen([sys.executable, "-m", "cosim.cli", "run", str(diagram), "-o",
                             str(out), "--quiet"], start_new_session=True)
    deadline = time.time() + 60
    while (not out.exists() or out.stat().st_size < 400_000) and time.time() < deadline:
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGKILL)  # main and writer die: no summary, maybe a cut chunk
    proc.wait(timeout=30)
    fixed = tmp_path / "fixed.mcap"
    assert main(["trace", "recover", str(out), "-o", str(fixed)]) == 0
    summary, msgs, meta, atts = _read(fixed)
    assert len(msgs) > 1000 and meta["run"]["diagram"] == "long-run" and atts
    times = [m[2] for m in msgs if m[0] == "/int/y"]
    assert times == sorted(times) and times[0] == 0


def test_failed_run_keeps_a_readable_trace_with_the_error_logged(tmp_path, capsys):
    """RAC alone under 1e4 N m diverges (output NaN at t=0.068 s): exit 1, one line, and the
    trace up to the failure is finished, readable and carries the error on /log."""
    out = tmp_path / "diverged.mcap"
    code = main(["run", str(ROOT / "diagrams" / "paper" / "rac_harmonic.yaml"), "-o", str(out),
                 "--stop-time", "1", "--quiet"])
    err = capsys.readouterr().err
    assert code == 1
    assert err.startswith("cosim: run failed: t=0.068 s, block ") and "NaN" in err
    assert len(err.strip().splitlines()) == 1
    summary, msgs, meta, _ = _read(out)
    assert meta["run"]["diagram"] == "rac-harmonic"
    poses = [m for m in msgs if m[0] == "/robot/plant/pose"]
    assert len(poses) == 7  # t = 0 .. 0.06 s at record.every = 0.01 s
    logs = [m[1] for m in msgs if m[0] == "/log"]
    assert logs and "output became NaN" in logs[-1]["message"]
