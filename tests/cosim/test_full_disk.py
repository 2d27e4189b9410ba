"""A full disk (issue 9): the run's error says what was kept and where; recover refuses a
folder without space in one line and leaves no empty file.

On a tiny tmpfs when this process may mount one (root in a container), else skipped; the
recover cases also run everywhere with ENOSPC simulated in-process."""
from __future__ import annotations

import errno
import subprocess
import uuid
from pathlib import Path

import pytest

from cosim.cli import main
from cosim.recording import recover as recover_module
from cosim.recording.mcap_stream import McapStreamWriter

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "diagrams" / "demo.yaml"


@pytest.fixture
def tiny_disk(tmp_path):
    where = tmp_path / f"full-{uuid.uuid4().hex[:6]}"
    where.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=128k", "tmpfs", str(where)],
                       capture_output=True)
    if r.returncode:
        pytest.skip("cannot mount a tmpfs here")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], capture_output=True)


@pytest.mark.parametrize("inline", [False, True])
def test_full_disk_run_says_what_was_kept(tiny_disk, capsys, monkeypatch, inline):
    if inline:
        from cosim import runner
        real = runner.open_trace
        monkeypatch.setattr(runner, "open_trace", lambda *a, **k: real(*a, **dict(k, process=False)))
    out = tiny_disk / "demo.mcap"
    code = main(["run", str(DEMO), "-o", str(out), "-q"])
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert code == 1 and len(err) == 1, err
    assert err[0].startswith(f"cosim: run failed: the disk is full: {out} keeps the chunks "
                             "written before"), err
    assert f"cosim trace recover {out} -o <folder>/demo.recovered.mcap" in err[0]
    assert out.exists()
    # recovering into the same full folder: refused in one line, no file left
    assert main(["trace", "recover", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"cosim: error: not enough space in {tiny_disk}")
    assert sorted(p.name for p in tiny_disk.iterdir()) == ["demo.mcap"]


def test_recover_on_enospc_leaves_no_file(tmp_path, capsys, monkeypatch):
    trace = tmp_path / "t.mcap"
    assert main(["run", str(DEMO), "-o", str(trace), "--stop-time", "0.5", "-q"]) == 0

    def full(self, data):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(McapStreamWriter, "_write", full)
    out = tmp_path / "r.mcap"
    assert main(["trace", "recover", str(trace), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"no space left in {tmp_path} for {out}; nothing was written" in err[0]
    assert not out.exists()


def test_recover_refuses_a_folder_without_room(tmp_path, capsys, monkeypatch):
    trace = tmp_path / "t.mcap"
    assert main(["run", str(DEMO), "-o", str(trace), "--stop-time", "0.5", "-q"]) == 0
    monkeypatch.setattr(recover_module.shutil, "disk_usage",
                        lambda p: type("U", (), {"free": 1000})())
    assert main(["trace", "recover", str(trace)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not enough space in" in err[0] and "MB free" in err[0]
    assert not (tmp_path / "t.recovered.mcap").exists()
