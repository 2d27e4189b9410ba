"""A diagram exported as an FMU (pythonfmu-hosted): passes fmpy validate, runs in
fmpy.simulate_fmu, and as an fmu block reproduces the original diagram's trace."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import cosim
from cosim.cli import main
from cosim.recording import read_signals

pytest.importorskip("pythonfmu", reason="pythonfmu is not installed (pip install -e .[test])")
fmpy = pytest.importorskip("fmpy")

ROOT = Path(__file__).resolve().parents[3]
SUBS = ROOT / "diagrams" / "paper" / "subsystems"
CASE = ROOT / "diagrams" / "paper" / "hierarchical" / "rac_constant.yaml"
# The FMU block is a discrete (co-simulation) block: its outputs are held over each step, so
# the original controller is made discrete every step too (the same sampling).
DISCRETE = ["controller.rac.sample_time=-1", "controller.amps.sample_time=-1"]
COMMON = ["simulation.stop_time=2.0", "record.every=0.001",
          "record.signals=[robot.plant.pose, controller.error, controller.current]"]


@pytest.fixture(scope="module")
def rac_fmu(tmp_path_factory):
    out = tmp_path_factory.mktemp("export") / "rac.fmu"
    assert main(["fmu", "export", str(SUBS / "rac.yaml"), "-o", str(out)]) == 0
    return out


def test_passes_fmpy_validate_and_describes_the_interface(rac_fmu):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(rac_fmu)) == []
    md = fmpy.read_model_description(str(rac_fmu))
    by = {}
    for v in md.modelVariables:
        by.setdefault(v.causality, []).append(v.name)
    assert by["input"] == [f"{p}[{i}]" for p in ("pose_ref", "vel_ref", "acc_ref", "pose",
                                                 "velocity") for i in (1, 2, 3)]
    assert by["output"] == ["current[1]", "current[2]", "error[1]", "error[2]", "error[3]"]
    assert "robot.m" in by["parameter"] and "gains.kp[3]" in by["parameter"]
    assert md.coSimulation is not None and md.defaultExperiment.stepSize == "0.001"


def test_runs_in_fmpy_simulate_fmu(rac_fmu):
    # a constant pose error: e = pose_ref - pose = [0.1, 0, 0]; RAC's error output is it
    inputs = np.array([(0.0, 0.1), (1.0, 0.1)], dtype=[("time", float), ("pose_ref[1]", float)])
    res = fmpy.simulate_fmu(str(rac_fmu), stop_time=0.01, step_size=0.001, input=inputs)
    assert res["error[1]"][-1] == pytest.approx(0.1, abs=1e-12)
    assert res["error[2]"][-1] == 0.0
    assert abs(res["current[1]"][-1]) > 0      # a torque, hence a current, to close it


def test_reimported_fmu_reproduces_the_diagram(rac_fmu, tmp_path):
    a, b = tmp_path / "python.mcap", tmp_path / "fmu.mcap"
    cosim.run(str(CASE), trace=str(a), overrides=COMMON + DISCRETE)
    swap = f"controller={{type: fmu, params: {{path: {rac_fmu}}}}}"
    cosim.run(str(CASE), trace=str(b), overrides=COMMON + [swap])
    sa, sb = read_signals(str(a), None), read_signals(str(b), None)
    assert set(sa) == set(sb) == {"/robot/plant/pose", "/controller/error", "/controller/current"}
    for topic, sig in sa.items():
        for f, col in sig.fields.items():
            other = sb[topic].columns(*sb[topic].fields)[:, list(sig.fields).index(f)]
            assert np.max(np.abs(col - other)) <= 1e-9, (topic, f)
    assert np.ptp(sa["/robot/plant/pose"]["x"]) > 0.1     # the robot moved


def test_parameters_reach_the_blocks(rac_fmu):
    inputs = np.array([(0.0, 0.1), (1.0, 0.1)], dtype=[("time", float), ("pose_ref[1]", float)])
    base = fmpy.simulate_fmu(str(rac_fmu), stop_time=0.002, step_size=0.001, input=inputs)
    more = fmpy.simulate_fmu(str(rac_fmu), stop_time=0.002, step_size=0.001, input=inputs,
                             start_values={"current_per_torque": 2 * 3.7735849056603774})
    assert more["current[1]"][-1] == pytest.approx(2 * base["current[1]"][-1], rel=1e-12)


def test_export_without_outports_is_one_line(tmp_path, capsys):
    d = tmp_path / "noout.yaml"
    d.write_text("name: x\ninports: [u]\nblocks:\n  g: {type: gain, params: {k: 2.0}}\n"
                 "connections:\n  - u -> g.u\n", encoding="utf-8")
    code = main(["fmu", "export", str(d), "-o", str(tmp_path / "x.fmu")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert re.search(rf"{re.escape(str(d))}:1:1: error: cannot export: the diagram declares "
                     r"no outports", err), err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.fmu").exists()
