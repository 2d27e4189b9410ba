"""The writer process (cosim.recording.writer_process): fork, spawn, deaths on either side."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import psutil
import pytest

from cosim.errors import RunError
from cosim.recording import Channel, Recorder
from cosim.recording.recover import recover
from cosim.recording.tools import info
from trace_helpers import ROOT, STEP, read_trace, run_plant


def test_process_and_inline_modes_write_identicaltrace_messages(tmp_path):
    run_plant(tmp_path / "a.mcap", n=1500, process=False, batch_rows=400)
    run_plant(tmp_path / "b.mcap", n=1500, process=True, batch_rows=400)
    sa, a = read_trace(tmp_path / "a.mcap")
    sb, b = read_trace(tmp_path / "b.mcap")
    assert [(m[0], m[2], m[5]) for m in a] == [(m[0], m[2], m[5]) for m in b]
    assert len(a) == 5 * 1500
    assert [s.data for s in sa.schemas.values()] == [s.data for s in sb.schemas.values()]


def test_a_killed_writer_raises_run_error_and_leaves_recoverable_chunks(tmp_path):
    path = tmp_path / "w.mcap"
    x = [0.0, 0.0]
    rec = Recorder(path, [Channel("/x", [x])], STEP, process=True, batch_rows=500,
                   chunk_size=16 * 1024)
    for k in range(5000):
        x[0] = k
        rec.capture(k)
    rec.flush()
    for _ in range(200):   # until the writer has put a few chunks on disk
        if os.path.getsize(path) > 40_000:
            break
        time.sleep(0.02)
    os.kill(rec._writer.proc.pid, signal.SIGKILL)
    rec._writer.proc.wait()
    with pytest.raises(RunError, match="writer process.*stopped.*cosim trace recover"):
        for k in range(5000, 6000):
            rec.capture(k)
    rec.finish()   # already reported: no second error
    counts = recover(path, tmp_path / "fixed.mcap")
    assert counts["chunks"] > 0
    _, msgs = read_trace(tmp_path / "fixed.mcap")
    assert [m[4]["value"][0] for m in msgs] == list(range(len(msgs)))


KILL_SCRIPT = textwrap.dedent("""
    import os, signal, sys
    from cosim.recording import Channel, Recorder

    def main():
        path, process = sys.argv[1], sys.argv[2] == "process"
        pose = [0.0, 0.0, 0.0]
        rec = Recorder(path, [Channel("/p", [pose], ["x", "y", "phi"])], 1_000_000,
                       process=process, batch_rows=100, chunk_size=8192)
        for k in range(3000):
            pose[0] = float(k)
            rec.capture(k)
        print(rec._writer.proc.pid if process else 0, flush=True)
        os.kill(os.getpid(), signal.SIGKILL)

    if __name__ == "__main__":
        main()
""")


@pytest.mark.parametrize("mode", ["process", "inline"])
def test_a_killed_main_process_leaves_a_readable_trace(tmp_path, mode):
    script = tmp_path / "kill_me.py"
    script.write_text(KILL_SCRIPT)
    path = tmp_path / "killed.mcap"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, str(script), str(path), mode], capture_output=True,
                          timeout=120, env=env)
    assert proc.returncode == -signal.SIGKILL, proc.stderr.decode()
    writer_pid = int(proc.stdout.split()[0])
    if writer_pid:
        try:   # the orphaned writer sees end-of-file and finishes the file
            psutil.Process(writer_pid).wait(timeout=60)
        except psutil.NoSuchProcess:
            pass
    d = info(path)
    if mode == "process":
        # every batch sent before the kill: at most the open batch (< batch_rows) is lost
        assert d["summary"] and 3000 - 100 < d["messages"] <= 3000
    else:
        assert not d["summary"] and 0 < d["messages"] <= 3000
    counts = recover(path, tmp_path / "recovered.mcap")
    assert counts["messages"] == d["messages"]
    _, msgs = read_trace(tmp_path / "recovered.mcap")
    assert [m[4]["x"] for m in msgs] == [float(k) for k in range(d["messages"])]


def test_single_threaded_process_forks_the_writer(tmp_path):
    """In a process with one thread the writer is forked (no interpreter start-up); the
    trace is complete and valid either way."""
    import subprocess
    import sys
    import textwrap
    out = tmp_path / "fork.mcap"
    script = textwrap.dedent(f"""
        import threading
        from cosim.recording import Channel, Recorder
        from cosim.recording.writer_process import ForkedWriter
        assert threading.active_count() == 1
        buf = [0.0, 0.0]
        rec = Recorder({str(out)!r}, [Channel("/s", [buf], fields=["a", "b"])], 1_000_000)
        assert isinstance(rec._writer.proc, ForkedWriter)
        for k in range(5000):
            buf[0] = k * 0.5
            buf[1] = -k
            rec.capture(k)
        print(rec.finish()["messages"])
    """)
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "5000"
    from mcap.reader import make_reader
    with open(out, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        assert reader.get_summary().statistics.message_count == 5000
