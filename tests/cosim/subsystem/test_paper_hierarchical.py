"""The paper's cases rebuilt from subsystems give the flat cases' traces bit for bit.

diagrams/paper/hierarchical/<case>.yaml uses the robot and controller sub-diagrams of
diagrams/paper/subsystems/; its topics are the flat ones with the subsystem's name in
front (/plant/pose <-> /robot/plant/pose, /rac/error <-> /controller/rac/error)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cosim
from cosim.recording import read_signals

PAPER = Path(__file__).resolve().parents[3] / "diagrams" / "paper"
ROBOT = {"plant", "motor", "enc", "lrf", "cam"}
CASES = ["rac_constant", "afc_constant", "rac_afc_constant", "rac_afc_delayed_constant",
         "rac_afc_measured_constant", "rac_afc_kf_constant"]
STOP = ["simulation.stop_time=3.0"]   # 3000 steps: the whole trace compared
# A block's random stream is keyed by its full name (two instances of one subsystem must not
# share noise), so robot.cam draws other numbers than cam: the KF case is compared with its
# sensor noise off, and separately shown to differ (only) in the noisy signals.
QUIET = {"cam": "cam.noise_std=[0, 0, 0]", "lrf": "lrf.noise_std=[0]"}


def hierarchical_topic(topic: str) -> str:
    """/plant/pose -> /robot/plant/pose, /rac/error -> /controller/rac/error."""
    block = topic.split("/")[1]
    if block in ("ref", "dist"):
        return topic
    return ("/robot" if block in ROBOT else "/controller") + topic


@pytest.mark.parametrize("case", CASES)
def test_hierarchical_case_equals_flat_case(tmp_path, case):
    quiet = list(QUIET.values()) if "kf" in case else []
    flat, hier = _traces(tmp_path, case, quiet)
    assert {hierarchical_topic(t) for t in flat} == set(hier)
    for topic, sig in flat.items():
        other = hier[hierarchical_topic(topic)]
        assert np.array_equal(sig.t_ns, other.t_ns), topic
        assert len(sig.t_ns) == 301
        assert sig.fields.keys() == other.fields.keys(), topic
        for name, column in sig.fields.items():
            assert np.array_equal(column, other[name]), f"{topic} {name}"   # bit for bit
    assert np.ptp(flat["/plant/pose"]["x"]) > 0.1   # the robot moved: a real comparison


def _traces(tmp_path, case, flat_set):
    hier_set = [f"robot.{o}" for o in flat_set]
    cosim.run(str(PAPER / f"{case}.yaml"), trace=str(tmp_path / "flat.mcap"),
              overrides=STOP + flat_set)
    cosim.run(str(PAPER / "hierarchical" / f"{case}.yaml"), trace=str(tmp_path / "hier.mcap"),
              overrides=STOP + hier_set)
    return (read_signals(str(tmp_path / "flat.mcap"), None),
            read_signals(str(tmp_path / "hier.mcap"), None))


def test_kf_case_with_noise_differs_only_by_its_noise_draws(tmp_path):
    flat, hier = _traces(tmp_path, "rac_afc_kf_constant", [])
    z, z_h = flat["/meas/z"], hier["/controller/meas/z"]
    assert not np.array_equal(z["x"], z_h["x"])          # other draws of the laser noise
    dx = z["x"] - z_h["x"]
    assert np.std(dx) == pytest.approx(np.sqrt(2) * 0.01, rel=0.25)   # two N(0, 0.01) draws
    assert np.array_equal(flat["/ref/pose"]["x"], hier["/ref/pose"]["x"])
