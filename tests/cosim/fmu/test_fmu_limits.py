"""min/max of the model description, checked on inputs and start values (the gear test
FMU: w in 0..10, i8 in -100..100, k in 0..5, gear an Enumeration of 1 and 3), with
``limits`` / ``simulation.fmu_limits``: warn | fail | off."""
from __future__ import annotations

import subprocess
import sys

import pytest

from cosim.errors import BlockError, ParameterError
from cosim.recording import read_log, read_signals

COSIM = [sys.executable, "-c", "import sys; from cosim.cli import main; sys.exit(main())"]
INPUTS = {"gear": [1.0], "i8": [0.0], "u8": [0.0], "w": [0.0]}


def inputs(**over):
    return {k: list(over.get(k, v)) for k, v in INPUTS.items()}


def warnings(b) -> list[str]:
    return [m for level, m in b._logged if level == "warning"]


@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
def test_warn_once_per_element_by_default(make, gear, which):
    ins = inputs(w=[12.0])
    b = make(getattr(gear, which), ins)
    b.output(0.0)
    b.update(0.0)
    b.output(0.001)
    (w,) = warnings(b)
    assert "input 'w' (FMU variable w) got 12.0 at t=0 s, outside the range the model " \
           "description gives it (0..10)" in w
    assert b.y == [12.0 + 100.0]                 # the value still reaches the FMU
    ins["i8"][0] = -101.0
    b.output(0.001)
    ws = warnings(b)
    assert len(ws) == 2 and "input 'i8'" in ws[1] and "(-100..100)" in ws[1]


def test_fail_stops_with_one_line_naming_port_value_and_range(make, gear):
    ins = inputs()
    b = make(gear.fmu3, ins, limits="fail")
    b.output(0.0)
    assert b.y == [100.0]
    ins["w"][0] = 10.5
    with pytest.raises(BlockError) as e:
        b.output(0.002)
    assert e.value.port == "w"
    assert "input 'w' (FMU variable w) got 10.5 at t=0.002 s, outside the range the model " \
           "description gives it (0..10)" in str(e.value)


def test_off_checks_nothing_but_enumerations(make, gear):
    ins = inputs(w=[50.0], i8=[120.0])
    b = make(gear.fmu3, ins, limits="off")
    b.output(0.0)
    assert b.y == [50.0 + 100.0 + 120.0] and not warnings(b)
    ins["gear"][0] = 2.0                          # inside 1..3, but not an item
    with pytest.raises(BlockError, match=r"input 'gear' \(FMU variable gear\) got 2.0 at "
                                         r"t=0 s, .*\(one of 1, 3\)"):
        b.output(0.0)


def test_start_values(make, gear):
    b = make(gear.fmu2, inputs(), start={"k": 7.0})
    (w,) = warnings(b)
    assert "start.k = 7.0 is outside the range the model description gives k (0..5)" in w
    with pytest.raises(ParameterError, match=r"start.k = -1.0 is outside .* \(0..5\)"):
        make(gear.fmu2, inputs(), start={"k": -1}, limits="fail")
    with pytest.raises(ParameterError, match=r"start.gear = 2 is outside .*\(one of 1, 3\)"):
        make(gear.fmu2, inputs(), start={"gear": 2})


DIAGRAM = """\
name: limits
simulation: {{step: 0.01, stop_time: 1.0{sim}}}
blocks:
  ramp: {{type: ramp, params: {{slope: 20.0}}}}
  one: {{type: constant, params: {{value: 1.0}}}}
  g: {{type: fmu, params: {{path: '{fmu}', optional: [i8, u8]{extra}}}}}
connections: [ramp.y -> g.w, one.y -> g.gear]
"""


def run(tmp_path, text, *extra):
    d = tmp_path / "d.yaml"
    d.write_text(text)
    out = tmp_path / "t.mcap"
    proc = subprocess.run([*COSIM, "run", str(d), "-o", str(out), "-q", *extra],
                          capture_output=True, text=True, timeout=120)
    return proc, out


@pytest.mark.parametrize("iso", ["none", "process"])
def test_simulation_fmu_limits_fail(tmp_path, gear, iso):
    proc, out = run(tmp_path, DIAGRAM.format(sim=", fmu_limits: fail", fmu=gear.fmu2,
                                             extra=f", isolate: {iso}"))
    assert proc.returncode == 1, proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert "block 'g'" in line and "input 'w' (FMU variable w) got 10.2 at t=0.51 s" in line \
        and "(0..10)" in line, line
    (sig,) = read_signals(str(out), ["g.y"]).values()
    assert sig.t[-1] == pytest.approx(0.5)          # complete to the last good step


def test_default_warns_and_runs_to_the_end(tmp_path, gear):
    proc, out = run(tmp_path, DIAGRAM.format(sim="", fmu=gear.fmu3, extra=""))
    assert proc.returncode == 0, proc.stderr
    (sig,) = read_signals(str(out), ["g.y"]).values()
    (col,) = sig.fields.values()
    assert sig.t[-1] == pytest.approx(1.0) and col[-1] == pytest.approx(20.0 + 100.0)
    (w,) = [e for e in read_log(str(out)) if "outside the range" in e.message]
    assert w.name == "g" and w.t == pytest.approx(0.51) and "got 10.2" in w.message


def test_bad_setting_is_one_line_exit_2(tmp_path, gear):
    proc, _ = run(tmp_path, DIAGRAM.format(sim=", fmu_limits: maybe", fmu=gear.fmu2, extra=""))
    assert proc.returncode == 2
    (line,) = proc.stderr.strip().splitlines()
    assert "d.yaml:2" in line and "fmu_limits must be one of warn, fail, off, got 'maybe'" in line


def test_fmu_info_shows_the_ranges(gear, capsys):
    from cosim.cli import main
    assert main(["fmu", "info", str(gear.fmu3)]) == 0
    out = capsys.readouterr().out
    assert "    w [1] (any) <- w, start 0, range 0..10" in out
    assert "    gear [1] (any) <- gear, start 1, range one of 1, 3" in out
    assert "    u8 [1] (any) <- u8, start 0  (discrete)" in out        # no min/max: none shown


@pytest.mark.parametrize("sim,extra,where", [
    (", fmu_limits: fail", ", start: {k: -1}", "block 'g': FMU"),
    ("", ", start: {k: -1}, limits: fail", "d.yaml:6:"),
    ("", ", start: {gear: 2}", "d.yaml:6:"),
])
def test_start_value_failures_are_one_line_exit_2(tmp_path, gear, sim, extra, where):
    proc, _ = run(tmp_path, DIAGRAM.format(sim=sim, fmu=gear.fmu2, extra=extra))
    assert proc.returncode == 2, proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert where in line and "block 'g'" in line and "is outside the range the model " \
        "description gives" in line and "(hint: " in line, line
