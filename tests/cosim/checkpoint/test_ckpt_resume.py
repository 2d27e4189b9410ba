"""--resume continues the uninterrupted run bit for bit (issue 17): the resumed trace's
messages from the checkpoint time on are byte-identical to the uninterrupted trace's."""
from __future__ import annotations

from pathlib import Path

import pytest

from cosim.checkpoint import read
from cosim.cli import main
from cosim.recording.reader import read_metadata

ROOT = Path(__file__).resolve().parents[3]
DEMO = ROOT / "diagrams" / "demo.yaml"
PAPER = ROOT / "diagrams" / "paper" / "rac_afc_kf_none.yaml"


def run(*argv) -> int:
    return main(["run", *map(str, argv), "-q"])


def resume_matches(diagram, tmp_path, messages, every: float, at: str, *extra) -> int:
    """Run with checkpoints, resume from ``at``; assert equal messages; their count."""
    full, again = tmp_path / "full.mcap", tmp_path / "resumed.mcap"
    assert run(diagram, "-o", full, "--checkpoint-every", every, *extra) == 0
    ckpt = tmp_path / "full.checkpoints" / at
    header, _ = read(ckpt)
    assert run(diagram, "-o", again, "--resume", ckpt, *extra) == 0
    assert read_metadata(again)["checkpoint"] == {"resume": str(ckpt)}
    t0 = int(round(header["time"] * 1e9))
    a, b = messages(full, t0), messages(again, t0)
    assert sorted(a) == sorted(b) and a, "the same channels after the checkpoint"
    for topic in a:
        assert a[topic] == b[topic], topic
    starts = {topic: rows[0][0] for topic, rows in messages(again).items()}
    assert all(starts[topic] == t0 for topic in a if len(a[topic]) > 1), \
        "the resumed trace starts at the checkpoint"
    return sum(len(v) for v in a.values())


def test_demo_resume_is_bit_for_bit(tmp_path, messages):
    n = resume_matches(DEMO, tmp_path, messages, 2, "t2s.ckpt")
    assert n == 4 * 3001   # 4 signals, t = 2 .. 5 s every 1 ms
    written = sorted(p.name for p in (tmp_path / "full.checkpoints").iterdir())
    assert written == ["t2s.ckpt", "t4s.ckpt"]


def test_paper_diagram_with_seeded_noise_resumes_bit_for_bit(tmp_path, messages):
    # sensors with seeded noise, the Kalman filter (filterpy), the motor-plant-AFC loop
    n = resume_matches(PAPER, tmp_path, messages, 0.5, "t0.5s.ckpt", "--stop-time", "1.5")
    assert n > 1000


@pytest.mark.parametrize("which,kind", [("fmu2", "cs"), ("fmu3", "cs"), ("fmu2", "me"),
                                        ("fmu3", "me")])
def test_fmu_with_state_capability_resumes_bit_for_bit(tmp_path, messages, probe, which, kind):
    d = tmp_path / "probe.yaml"
    d.write_text(f"""
name: probe-ckpt
simulation: {{step: 0.01, stop_time: 2.0, solver: rk4, seed: 3}}
blocks:
  src: {{type: sine, params: {{amplitude: 1.5, frequency: 0.7}}}}
  n: {{type: constant, params: {{value: 2}}}}
  fmu: {{type: fmu, params: {{path: '{getattr(probe, which)}', kind: {kind},
        start: {{a: 0.5, threshold: 0.8, reset: 0.1, t_event: 1.23}}}}}}
connections:
  - src.y -> fmu.u
  - n.y -> fmu.n_in, fmu.flag_in
record: {{signals: [fmu.y, fmu.step_out, fmu.n_out]}}
""")
    n = resume_matches(d, tmp_path, messages, 0.7, "t0.7s.ckpt")
    assert n == 3 * 131


def test_a_resumed_run_writes_the_same_later_checkpoints(tmp_path):
    import numpy as np
    assert run(DEMO, "-o", tmp_path / "a.mcap", "--checkpoint-every", 1, "--stop-time", 3) == 0
    assert run(DEMO, "-o", tmp_path / "b.mcap", "--checkpoint-every", 1, "--stop-time", 3,
               "--resume", tmp_path / "a.checkpoints" / "t1s.ckpt") == 0
    assert sorted(p.name for p in (tmp_path / "b.checkpoints").iterdir()) == ["t2s.ckpt",
                                                                                "t3s.ckpt"]
    (ha, a), (hb, b) = (read(tmp_path / f"{n}.checkpoints" / "t2s.ckpt") for n in "ab")
    assert ha == hb and a.data == b.data and a.arrays.keys() == b.arrays.keys()
    assert all(np.array_equal(a.arrays[k], b.arrays[k]) for k in a.arrays)
