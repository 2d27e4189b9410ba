"""An FMU run in a diagram against the same FMU run by fmpy.simulate_fmu, through
``cosim compare TRACE REFERENCE.csv`` (issue 17 item 4): the reference CSV is fmpy's own
(``fmpy.util.write_csv``, the FMI cross-check format)."""
from __future__ import annotations

import csv

import pytest

from cosim.cli import main

fmpy = pytest.importorskip("fmpy")
from fmpy.util import write_csv  # noqa: E402

START = {"mode": 1, "L": 0.05, "R": 2.0}
INPUTS = {"command[1]": 12.0, "command[2]": 6.0, "omega[1]": 3.0, "omega[2]": -2.0}
DIAGRAM = """
name: motor-fmu
simulation: {{step: 0.001, stop_time: 0.2, solver: rk4}}
blocks:
  v: {{type: constant, params: {{value: [12.0, 6.0]}}}}
  w: {{type: constant, params: {{value: [3.0, -2.0]}}}}
  motor: {{type: fmu, params: {{path: {fmu}, kind: {kind}, start: {start}}}}}
connections: [v.y -> motor.command, w.y -> motor.omega]
record: {{every: 0.001, signals: [motor.tau, motor.current]}}
"""
MAP = ["--map", "motor.tau.right=tau[1]", "--map", "motor.tau.left=tau[2]",
       "--map", "motor.current.right=current[1]", "--map", "motor.current.left=current[2]"]


def _reference(fmu, kind: str, path, start=START) -> None:
    inputs = INPUTS if "fmi3" not in fmu.name else {"command": [12.0, 6.0], "omega": [3.0, -2.0]}
    outputs = (["tau[1]", "tau[2]", "current[1]", "current[2]"] if "fmi3" not in fmu.name else
               ["tau", "current"])   # FMI 3 arrays: one column, cells "a b" (tau[1], tau[2])
    result = fmpy.simulate_fmu(
        str(fmu), fmi_type="CoSimulation" if kind == "cs" else "ModelExchange",
        stop_time=0.2, step_size=1e-3, output_interval=1e-3, relative_tolerance=1e-10,
        start_values={**start, **inputs}, output=outputs)
    write_csv(str(path), result)


def _trace(tmp_path, fmu, kind: str, start=START):
    d = tmp_path / "d.yaml"
    d.write_text(DIAGRAM.format(fmu=fmu, kind=kind, start=start))
    assert main(["run", str(d), "-o", str(tmp_path / "t.mcap"), "-q"]) == 0
    return tmp_path / "t.mcap"


@pytest.mark.parametrize("version", ["fmu2", "fmu3"])
def test_cosimulation_matches_fmpy_to_round_off(motor, tmp_path, capsys, version):
    fmu = getattr(motor, version)
    _reference(fmu, "cs", tmp_path / "ref.csv")
    trace = _trace(tmp_path, fmu, "cs")
    assert main(["compare", str(trace), str(tmp_path / "ref.csv"), *MAP, "--rtol", "0",
                 "--atol", "1e-12"]) == 0
    assert "4 of 4 signals pass" in capsys.readouterr().out
    rows = list(csv.DictReader(open(tmp_path / "t.compare.csv")))
    assert len(rows) == 4 and all(r["points"] == "201" for r in rows)
    assert (tmp_path / "t.compare.png").stat().st_size > 0


def test_model_exchange_matches_fmpy_cvode_within_the_tube(motor, tmp_path, capsys):
    """RK4 at 1 ms against fmpy's CVode: the same currents to well inside 1e-5 of their
    range, while another resistance (R 2.1 instead of 2.0) leaves the tube."""
    _reference(motor.fmu2, "me", tmp_path / "ref.csv")
    trace = _trace(tmp_path, motor.fmu2, "me")
    assert main(["compare", str(trace), str(tmp_path / "ref.csv"), *MAP, "--rtol",
                 "1e-5"]) == 0
    capsys.readouterr()
    other = _trace(tmp_path / "other" if (tmp_path / "other").mkdir() is None else tmp_path,
                   motor.fmu2, "me", start={**START, "R": 2.1})
    assert main(["compare", str(other), str(tmp_path / "ref.csv"), *MAP, "--rtol",
                 "1e-5"]) == 1
    out = capsys.readouterr().out
    assert "FAIL motor.current.right:" in out and "0 of 4 signals pass" in out
