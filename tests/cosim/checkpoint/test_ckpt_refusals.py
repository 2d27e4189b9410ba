"""Bad checkpoints and impossible checkpoints: one line each, exit 2 (issue 17)."""
from __future__ import annotations

import json
import zipfile
from pathlib import Path

import pytest

from cosim.cli import main

ROOT = Path(__file__).resolve().parents[3]
DEMO = ROOT / "diagrams" / "demo.yaml"


def run(*argv) -> int:
    return main(["run", *map(str, argv), "-q"])


@pytest.fixture(scope="module")
def demo_ckpt(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("demo_ckpt")
    assert run(DEMO, "-o", d / "demo.mcap", "--checkpoint-every", 1, "--stop-time", 2) == 0
    return d / "demo.checkpoints" / "t1s.ckpt"


def one_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def refused(capsys, *argv) -> str:
    assert run(*argv) == 2
    line = one_line(capsys)
    assert "Traceback" not in line and "hint" in line
    return line


def test_corrupted_checkpoint(tmp_path, capsys, demo_ckpt):
    bad = tmp_path / "bad.ckpt"
    data = bytearray(demo_ckpt.read_bytes())
    data[len(data) // 2] ^= 0xFF           # one flipped byte: the zip's CRC catches it
    bad.write_bytes(bytes(data))
    line = refused(capsys, DEMO, "--no-record", "--resume", bad)
    assert str(bad) in line and "corrupted" in line
    (tmp_path / "cut.ckpt").write_bytes(demo_ckpt.read_bytes()[:100])
    assert "corrupted" in refused(capsys, DEMO, "--no-record", "--resume", tmp_path / "cut.ckpt")
    (tmp_path / "text.ckpt").write_text("not a checkpoint")
    assert "corrupted" in refused(capsys, DEMO, "--no-record", "--from", tmp_path / "text.ckpt")


def _rewrite_header(src: Path, dst: Path, **changes) -> Path:
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for name in zin.namelist():
            data = zin.read(name)
            if name == "header.json":
                data = json.dumps({**json.loads(data), **changes}).encode()
            zout.writestr(name, data)
    return dst


def test_incompatible_version(tmp_path, capsys, demo_ckpt):
    future = _rewrite_header(demo_ckpt, tmp_path / "v99.ckpt", version=99, cosim="9.0")
    line = refused(capsys, DEMO, "--no-record", "--resume", future)
    assert "format version 99" in line and "cosim 9.0" in line
    other = _rewrite_header(demo_ckpt, tmp_path / "other.ckpt", format="something-else")
    assert "not a cosim checkpoint" in refused(capsys, DEMO, "--no-record", "--resume", other)


def test_checkpoint_of_another_diagram(tmp_path, capsys, demo_ckpt):
    other = tmp_path / "other.yaml"
    other.write_text(DEMO.read_text().replace("plant.y -> err.u2", "ref.y -> err.u2")
                     .replace("name: demo-servo", "name: other"))
    line = refused(capsys, other, "--no-record", "--resume", demo_ckpt)
    assert "a checkpoint of diagram 'demo-servo'" in line and "'other'" in line
    assert "parameters" in refused(capsys, DEMO, "--no-record", "--resume", demo_ckpt,
                                   "--set", "simulation.seed=2")


def test_resume_needs_the_same_parameters_from_does_not(tmp_path, capsys, demo_ckpt, messages):
    line = refused(capsys, DEMO, "--no-record", "--resume", demo_ckpt, "--set", "parameters.kp=50")
    assert "parameters" in line and "--from" in line
    assert run(DEMO, "-o", tmp_path / "kp50.mcap", "--from", demo_ckpt, "--stop-time", 2,
               "--set", "parameters.kp=50") == 0
    assert run(DEMO, "-o", tmp_path / "same.mcap", "--from", demo_ckpt, "--stop-time", 2) == 0
    assert run(DEMO, "-o", tmp_path / "full.mcap", "--stop-time", 2) == 0
    full, same, kp50 = (messages(tmp_path / f"{n}.mcap", 10**9) for n in ("full", "same", "kp50"))
    assert same == full                          # --from with equal parameters = resume
    assert kp50["/plant/y"][0] == full["/plant/y"][0]     # the plant's state at 1 s
    assert kp50["/sat/y"][0] != full["/sat/y"][0]         # the new kp acts from 1 s on
    assert kp50["/plant/y"][1:] != full["/plant/y"][1:]
    assert min(t for rows in messages(tmp_path / "kp50.mcap").values() for t, _ in rows) == 10**9


def test_fmu_without_state_capability_is_named(tmp_path, capsys, motor):
    d = tmp_path / "motor.yaml"
    d.write_text(f"""
name: motor
simulation: {{step: 0.001, stop_time: 0.1}}
blocks:
  cmd: {{type: constant, params: {{value: [1.0, 1.0]}}}}
  w: {{type: constant, params: {{value: [0.0, 0.0]}}}}
  m: {{type: fmu, params: {{path: '{motor.fmu2}'}}}}
connections:
  - cmd.y -> m.command
  - w.y -> m.omega
""")
    line = refused(capsys, d, "--no-record", "--checkpoint-every", 0.05)
    assert "block 'm'" in line and "dc_motor" in line and "canGetAndSetFMUstate" in line


def test_accelerated_mode_is_refused(capsys, demo_ckpt):
    line = refused(capsys, DEMO, "--no-record", "--checkpoint-every", 1, "--accelerated")
    assert "simulation.mode: interpreted" in line


@pytest.mark.parametrize("argv", [["--checkpoint-every", "0"], ["--checkpoint-every", "x"],
                                  ["--resume", "a.ckpt", "--from", "b.ckpt"]])
def test_bad_flags(capsys, argv):
    with pytest.raises(SystemExit) as e:   # argparse exits
        run(DEMO, "--no-record", *argv)
    assert e.value.code == 2
    assert "error: argument" in one_line(capsys)


def test_missing_checkpoint_file(tmp_path, capsys):
    assert "no such checkpoint" in refused(capsys, DEMO, "--no-record", "--resume",
                                           tmp_path / "nope.ckpt")


def test_the_diagram_path_as_written_does_not_matter(tmp_path, monkeypatch, capsys, demo_ckpt):
    monkeypatch.chdir(DEMO.parent)           # the checkpoint was written with an absolute path
    assert run("demo.yaml", "--no-record", "--resume", demo_ckpt, "--stop-time", 2) == 0


@pytest.mark.parametrize("how", ["block", "simulation"])
def test_isolated_fmu_is_refused(tmp_path, capsys, probe, how):
    iso = ", isolate: process" if how == "block" else ""
    sim = ", fmu_isolation: process" if how == "simulation" else ""
    d = tmp_path / "iso.yaml"
    d.write_text(f"""
name: iso
simulation: {{step: 0.01, stop_time: 0.1{sim}}}
blocks:
  n: {{type: constant, params: {{value: 1}}}}
  f: {{type: fmu, params: {{path: '{probe.fmu2}'{iso}}}}}
connections:
  - n.y -> f.u, f.n_in, f.flag_in
""")
    line = refused(capsys, d, "--no-record", "--checkpoint-every", 0.05)
    assert "block 'f'" in line and "process" in line
