"""`cosim explain` / `validate --schedule` and `cosim blocks`: what users read to understand
a diagram's timing and its blocks."""
from __future__ import annotations

from pathlib import Path

from cosim.cli import main

ROOT = Path(__file__).resolve().parents[2]


def test_explain_shows_order_loops_stages_and_delays(capsys):
    assert main(["explain", str(ROOT / "diagrams" / "paper" / "rac_afc_kf_none.yaml")]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    order = [ln.split(".", 1)[1].split()[0] for ln in lines if ln[:4].strip().rstrip(".").isdigit()]
    # the pose is read before the controller
    assert order.index("robot.plant") < order.index("controller.rac")
    assert "algebraic loop solved each step: robot.motor, robot.plant, controller.afc" in out
    assert "re-evaluated at each solver stage" in out
    assert "controller.kf.pose -> controller.rac.pose: controller.kf is discrete" in out
    assert "reads this input only in its update, so it acts on it one sample" in out


def test_explain_rac_evaluates_plant_before_and_after_controller(capsys):
    assert main(["validate", "--schedule", str(ROOT / "diagrams" / "paper" / "rac_none.yaml")]) == 0
    out = capsys.readouterr().out
    seq = [ln.split(".", 1)[1].split()[0] for ln in out.splitlines()
           if ln[:4].strip().rstrip(".").isdigit()]
    assert seq == ["ref", "dist", "robot.plant", "controller.rac", "controller.amps",
                   "robot.motor", "robot.plant"]
    assert "none: every signal is used at the time it is computed" in out


def test_blocks_lists_and_describes(capsys):
    assert main(["blocks"]) == 0
    listing = capsys.readouterr().out
    for name in ("gain", "diff_drive", "afc", "kalman_pose", "fmu", "trajectory"):
        assert name in listing
    assert main(["blocks", "afc"]) == 0
    text = capsys.readouterr().out
    assert "eq 14" in text and "torque_cmd" in text and "form" in text
