"""Swapping the Python motor for the motor FMU by one YAML line leaves the traces unchanged
(cosim compare): model exchange against the continuous Python motor, co-simulation against
the Python motor run as a discrete (held) block."""
from __future__ import annotations

from pathlib import Path

import pytest

from cosim.cli import main
from cosim.recording.compare import compare

ROOT = Path(__file__).resolve().parents[3]
FMU = ROOT / "diagrams" / "fmu"
PAPER = ROOT / "diagrams" / "paper"
TOL = 1e-9  # relative to the signal's size; the runs are in fact bit-identical here


def _run(diagram: Path, out: Path) -> Path:
    assert main(["run", str(diagram), "-o", str(out), "--stop-time", "2", "--quiet"]) == 0
    return out


@pytest.fixture(scope="module")
def traces(tmp_path_factory):
    d = tmp_path_factory.mktemp("swap")
    return {
        "python": _run(PAPER / "rac_afc_harmonic.yaml", d / "python.mcap"),
        "held": _run(FMU / "rac_afc_harmonic_motor_held.yaml", d / "held.mcap"),
        "cs": _run(FMU / "rac_afc_harmonic_motor_fmu.yaml", d / "cs.mcap"),
        "me": _run(FMU / "rac_afc_harmonic_motor_fmu_me.yaml", d / "me.mcap"),
    }


def _lines(path: Path) -> list[str]:
    return [ln for ln in path.read_text().splitlines()
            if ln.strip() and not ln.lstrip().startswith("#")]


def test_diagrams_differ_in_one_line():
    # the case swaps the robot subsystem for a variant (robot/<name>.yaml) that swaps one block
    for name in ("motor_fmu", "motor_fmu_me"):
        lines = _lines(FMU / f"rac_afc_harmonic_{name}.yaml")
        assert lines[0].startswith("extends:") and lines[-1].strip() == \
            f"robot: {{type: subsystem, params: {{diagram: robot/{name}.yaml}}}}"
        assert len(lines) == 4                                       # extends, name, blocks, robot
        robot = _lines(FMU / "robot" / f"{name}.yaml")
        assert robot[0] == "extends: ../../paper/subsystems/robot.yaml"
        assert len(robot) == 4 and "type: fmu" in robot[-1]


@pytest.mark.parametrize("a,b", [("me", "python"), ("cs", "held")])
def test_fmu_matches_python_motor(traces, a, b):
    diffs = compare(traces[a], traces[b])
    assert {d.topic for d in diffs} >= {"/robot/plant/pose", "/robot/motor/tau", "/controller/afc/disturbance_est"}
    assert all(d.samples == 201 for d in diffs)
    worst = max(diffs, key=lambda d: d.max_rel)
    assert worst.max_rel <= TOL, worst


def test_cs_differs_from_continuous_motor_by_the_hold(traces):
    diffs = {f"{d.topic}.{d.field}": d for d in compare(traces["cs"], traces["python"])}
    # the held torque leaves about h * d(tau_dist)/dt = 1e-3 * 1e4 = 10 N m of residual
    assert 1.0 < diffs["/robot/motor/tau.left"].max_abs < 200.0


def test_compare_cli_reports_and_applies_tolerance(traces, capsys):
    assert main(["compare", str(traces["me"]), str(traces["python"]), "--tolerance", "1e-6"]) == 0
    out = capsys.readouterr().out
    assert "/robot/plant/pose.x" in out and "largest difference" in out
    assert main(["compare", str(traces["cs"]), str(traces["python"]), "--tolerance", "1e-6"]) == 1
    assert "EXCEEDS" in capsys.readouterr().out


def test_compare_bad_input(tmp_path, capsys):
    junk = tmp_path / "junk.mcap"
    junk.write_text("not mcap")
    assert main(["compare", str(junk), str(junk)]) == 2
    assert "not an MCAP file" in capsys.readouterr().err
