"""A trace documents its run (issue 9): command line, overrides, resolved diagram, how the
run ended; no wall-clock data in messages; -o onto an existing trace replaces it only with a
complete one."""
from __future__ import annotations

import json
from pathlib import Path

import yaml
from mcap.reader import make_reader

from cosim.cli import main
from cosim.recording import read_metadata, read_signals

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "diagrams" / "demo.yaml"
DIVERGES = ROOT / "diagrams" / "paper" / "rac_harmonic.yaml"


def _attachments(path) -> dict[str, bytes]:
    with open(path, "rb") as f:
        return {a.name: a.data for a in make_reader(f).iter_attachments()}


def test_metadata_holds_command_line_overrides_resolved_diagram_and_stop(tmp_path, capsys):
    out = tmp_path / "t.mcap"
    argv = ["run", str(DEMO), "-o", str(out), "--set", "parameters.kp=5", "--stop-time", "0.5"]
    assert main(argv) == 0
    meta = read_metadata(out)
    assert json.loads(meta["run"]["argv"]) == ["cosim", *argv]
    assert json.loads(meta["run"]["overrides"]) == ["parameters.kp=5", "simulation.stop_time=0.5"]
    assert meta["stop"] == {"reason": "completed", "time_reached": "0.5", "steps": "501"}
    assert float(meta["timing"]["wall_time_s"]) > 0
    resolved = yaml.safe_load(_attachments(out)["demo.resolved.yaml"])
    assert resolved["parameters"]["kp"] == 5 and resolved["simulation"]["stop_time"] == 0.5
    # the summary counts the channels in the file
    n = len(read_signals(out))
    assert f"({n} channels)" in capsys.readouterr().out


def test_complete_run_replaces_an_existing_trace(tmp_path, capsys):
    out = tmp_path / "t.mcap"
    out.write_bytes(b"old")
    assert main(["run", str(DEMO), "-o", str(out), "--stop-time", "0.2", "-q"]) == 0
    assert read_metadata(out)["stop"]["reason"] == "completed"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.mcap"]


def test_failed_run_leaves_the_old_trace_and_keeps_its_own_beside(tmp_path, capsys):
    out = tmp_path / "t.mcap"
    out.write_bytes(b"old trace")
    code = main(["run", str(DIVERGES), "-o", str(out), "--stop-time", "1", "-q"])
    err = capsys.readouterr().err
    assert code == 1 and len(err.strip().splitlines()) == 1, err
    failed = tmp_path / "t.failed.mcap"
    assert f"the previous {out} is kept, this run's trace is {failed}" in err
    assert out.read_bytes() == b"old trace"
    meta = read_metadata(failed)
    assert meta["stop"]["reason"].startswith("failed: t=0.068 s") and "NaN" in meta["stop"]["reason"]
    assert float(meta["stop"]["time_reached"]) == 0.068
    assert not (tmp_path / "t.partial.mcap").exists()


def test_failed_run_without_an_old_trace_writes_the_named_file(tmp_path, capsys):
    out = tmp_path / "t.mcap"
    assert main(["run", str(DIVERGES), "-o", str(out), "--stop-time", "1", "-q"]) == 1
    assert read_metadata(out)["stop"]["reason"].startswith("failed: ")


def _payloads(path):
    """Every message (topic, log time, bytes) and every channel and schema, in file order."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        msgs = [(c.topic, m.log_time, m.publish_time, m.data)
                for _, c, m in reader.iter_messages(log_time_order=True)]
        summary = reader.get_summary()
        channels = sorted((c.id, c.topic, c.schema_id, c.message_encoding, tuple(c.metadata.items()))
                          for c in summary.channels.values())
        schemas = sorted((s.id, s.name, s.data) for s in summary.schemas.values())
    return msgs, channels, schemas


def test_two_identical_runs_of_the_main_job_give_identical_message_data(tmp_path, capsys):
    """The planner's wall-clock timings go to the timing metadata, not to /log or /plan."""
    main_job = ROOT / "diagrams" / "roundabout_rac_afc_kf.yaml"
    traces = []
    for i in range(2):
        out = tmp_path / f"{i}.mcap"
        assert main(["run", str(main_job), "-o", str(out), "--stop-time", "0.5", "-q"]) == 0
        traces.append(_payloads(out))
    assert traces[0] == traces[1]
    meta = read_metadata(tmp_path / "0.mcap")
    assert any(k.endswith("plan_time_s") for k in meta["timing"]), meta["timing"]
    assert not any(b"time_s" in m[3] for m in traces[0][0])


def test_stopped_run_keeps_the_old_trace_and_its_own_as_stopped(tmp_path):
    import signal
    import subprocess
    import sys
    import time
    from test_cli import LONG
    diagram = tmp_path / "long.yaml"
    diagram.write_text(LONG)
    out = tmp_path / "long.mcap"
    out.write_bytes(b"old trace")
    partial = tmp_path / "long.partial.mcap"
    proc = subprocess.Popen([sys.executable, "-m", "cosim.cli", "run", str(diagram), "-o",
                             str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while (not partial.exists() or partial.stat().st_size < 200_000) and time.time() < deadline:
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, stderr   # 143: stopped by SIGTERM
    stopped = tmp_path / "long.stopped.mcap"
    assert f"the previous {out} is kept, this run's trace is {stopped}" in stderr
    assert out.read_bytes() == b"old trace" and not partial.exists()
    assert read_metadata(stopped)["stop"]["reason"] == "stopped by signal SIGTERM"
