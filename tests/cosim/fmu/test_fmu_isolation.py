"""isolate: process: crashes, hangs and timeouts of the FMU end the run cleanly (exit 1, one
line naming block, FMI call and time), the trace is complete to the last finished step, and
no unzip folder is left behind."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from cosim.fmu import unpack
from cosim.fmu.block import FmuBlock
from cosim.recording import read_signals
from cosim.testing import harness

COSIM = [sys.executable, "-c", "import sys; from cosim.cli import main; sys.exit(main())"]
DIAGRAM = """
name: iso
simulation: {{step: 0.01, stop_time: 1.0, solver: rk4}}
blocks:
  src: {{type: constant, params: {{value: 1.0}}}}
  p: {{type: fmu, params: {{path: '{fmu}', kind: {kind}, isolate: process, timeout: {timeout}, optional: true,
       start: {{fail_at: 0.5, fail_status: {status}}}}}}}
connections: [src.y -> p.u]
"""


def left_behind(pid: int) -> list[Path]:
    """Unzip folders made by process ``pid`` that are still there."""
    return list(Path(tempfile.gettempdir()).glob(f"cosim-fmu-{pid}-*"))


def run_cli(tmp_path, text, *extra, timeout=120):
    d = tmp_path / "d.yaml"
    d.write_text(text)
    out = tmp_path / "t.mcap"
    proc = subprocess.Popen([*COSIM, "run", str(d), "-o", str(out), "-q", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout, proc.stderr = proc.communicate(timeout=timeout)
    assert proc.returncode is not None and not left_behind(proc.pid)
    return proc, out


def last_time(out: Path) -> float:
    (sig,) = read_signals(str(out), ["p.y"]).values()
    return float(sig.t[-1])


@pytest.mark.parametrize("kind,call", [("cs", "fmi2DoStep"), ("me", "fmi2GetDerivatives")])
def test_segfault_ends_the_run_with_one_line(tmp_path, probe, kind, call):
    proc, out = run_cli(tmp_path, DIAGRAM.format(fmu=probe.fmu2, kind=kind, timeout=0,
                                                 status=11))
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "block 'p'" in lines[0] and "the FMU process died (SIGSEGV)" in lines[0]
    assert call in lines[0] and "t=0.5" in lines[0]
    assert 0.49 - 1e-9 <= last_time(out) <= 0.5 + 1e-9     # up to the last finished step


def test_hang_with_timeout_fails_cleanly(tmp_path, probe):
    t0 = time.monotonic()
    proc, out = run_cli(tmp_path, DIAGRAM.format(fmu=probe.fmu2, kind="cs", timeout=1.0,
                                                 status=12))
    assert time.monotonic() - t0 < 30
    assert proc.returncode == 1, proc.stderr
    line = proc.stderr.strip()
    assert "fmi2DoStep did not return within timeout=1 s at t=0.5 s" in line, line


def wait_until_spinning(parent: int, limit: float = 60.0) -> None:
    """Until the FMU process of ``parent`` has used 0.5 s of CPU (it is in the loop)."""
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        for d in Path("/proc").iterdir():
            try:
                stat = (d / "stat").read_text().rsplit(")", 1)[1].split()
                if int(stat[1]) == parent and \
                        (int(stat[11]) + int(stat[12])) / os.sysconf("SC_CLK_TCK") > 0.5:
                    return
            except (OSError, ValueError, IndexError):
                continue
        time.sleep(0.2)
    raise AssertionError("the FMU process never started to spin")


def test_sigterm_and_sigint_work_while_the_fmu_hangs(tmp_path, probe):
    for sig in (signal.SIGTERM, signal.SIGINT):
        d = tmp_path / "d.yaml"
        d.write_text(DIAGRAM.format(fmu=probe.fmu2, kind="cs", timeout=0, status=12))
        proc = subprocess.Popen([*COSIM, "run", str(d), "-o",
                                 str(tmp_path / "t.mcap"), "-q"], stderr=subprocess.PIPE,
                                text=True)
        try:
            wait_until_spinning(proc.pid)
            proc.send_signal(sig)
            _, err = proc.communicate(timeout=30)
        finally:
            if proc.poll() is None:              # never leave a run (and its FMU) behind
                proc.send_signal(signal.SIGTERM)
                proc.send_signal(signal.SIGTERM)
                proc.wait(timeout=30)
        assert proc.returncode not in (None, -9), err
        assert f"stopped by {sig.name} while the FMU was in fmi2DoStep at t=0.5 s" in err, err
        assert not left_behind(proc.pid)


def test_isolated_block_matches_in_process(probe):
    res = {}
    for iso in ("none", "process"):
        u = [0.0]
        b = harness(FmuBlock, {"path": str(probe.fmu2), "kind": "cs", "isolate": iso},
                    inputs={"u": u}, step=0.01)
        ys = []
        for k in range(50):
            u[0] = 0.1 * k
            b.output(k * 0.01)
            ys.append(b.y[0])
            b.update(k * 0.01)
        b.terminate()
        res[iso] = ys
    assert res["none"] == res["process"]


def test_stale_folders_of_dead_processes_are_removed(probe):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = Path(tempfile.mkdtemp(prefix=f"cosim-fmu-{dead.pid}-old-"))
    (stale / "f").write_text("x")
    mine = Path(tempfile.mkdtemp(prefix=f"cosim-fmu-{os.getpid()}-live-"))
    try:
        unpack.clean_stale(force=True)
        assert not stale.exists() and mine.exists()
    finally:
        mine.rmdir()


def test_isolate_fmus_option_of_cosim_run(tmp_path, probe):
    text = DIAGRAM.format(fmu=probe.fmu2, kind="cs", timeout=0, status=11).replace(
        "isolate: process", "isolate: auto")
    proc, _ = run_cli(tmp_path, text, "--isolate-fmus")
    assert proc.returncode == 1 and "the FMU process died (SIGSEGV)" in proc.stderr


def test_simulation_fmu_isolation_isolates_every_auto_block(tmp_path, probe):
    text = DIAGRAM.format(fmu=probe.fmu2, kind="cs", timeout=0, status=11).replace(
        "isolate: process", "isolate: auto").replace("solver: rk4}", "solver: rk4, fmu_isolation: process}")
    proc, _ = run_cli(tmp_path, text)
    assert proc.returncode == 1 and "the FMU process died (SIGSEGV)" in proc.stderr
    # the diagram key accepts blocks that set isolate: none themselves (an FMU that does not fail)
    ok = DIAGRAM.format(fmu=probe.fmu2, kind="cs", timeout=0, status=0).replace(
        "isolate: process", "isolate: none").replace("solver: rk4}", "solver: rk4, fmu_isolation: process}")
    proc, _ = run_cli(tmp_path, ok)
    assert proc.returncode == 0, proc.stderr
