"""FMUs from a second exporter (pythonfmu, built at test time by the ``pyfmu`` fixture):
0-based vectors, undriven inputs left alone, the FMI state machine after Fatal, the FMU's
own log in the error line, and FMUs that refuse multi-value fmi2SetReal calls."""
from __future__ import annotations

import subprocess
import sys

import fmpy
import numpy as np
import pytest

from cosim.api import run
from cosim.errors import RunError
from cosim.recording import read_log, read_signals

from conftest import MISSING_DEP


def diagram(tmp_path, fmu, params: str = "", blocks: str = "", conns: str = "",
            stop: float = 1.0) -> str:
    lines = ["name: pyfmu", f"simulation: {{step: 0.1, stop_time: {stop}}}", "blocks:",
             f"  m: {{type: fmu, params: {{path: '{fmu}'{params}}}}}"]
    lines += [f"  {blocks}"] if blocks else []
    lines += ["connections:"] + [f"  {conns}"] if conns else ["connections: []"]
    path = tmp_path / "d.yaml"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def cosim(*argv) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cosim.cli", *argv], capture_output=True,
                          text=True, timeout=300)


def fmpy_run(fmu, **start):
    return fmpy.simulate_fmu(str(fmu), stop_time=1.0, step_size=0.1, output_interval=0.1,
                             start_values=start)


# ---- 0-based vectors; unconnected inputs keep their own start values, unwritten -------
def test_zero_based_vectors_are_vector_ports(pyfmu, make):
    b = make(pyfmu.vec0, optional=True)
    ins, outs = b.port_specs()
    assert [(p.name, p.size, p.elements) for p in ins] == [("u", 3, ("u[0]", "u[1]", "u[2]"))]
    assert [(p.name, p.size, p.elements) for p in outs] == \
        [("y", 3, ("y[0]", "y[1]", "y[2]")), ("n_set", 1, ())]


def test_unconnected_vector_input_keeps_each_start_and_is_never_written(pyfmu, tmp_path):
    d = diagram(tmp_path, pyfmu.vec0, ", optional: [u]")
    run(d, tmp_path / "t.mcap")
    got = read_signals(tmp_path / "t.mcap")
    ref = fmpy_run(pyfmu.vec0)                       # fmpy writes no input it is not given
    for k in range(3):
        assert np.allclose(got["/m/y"][f"y[{k}]"], ref[f"y[{k}]"], rtol=0, atol=1e-12)
    assert got["/m/y"]["y[0]"][-1] == pytest.approx(3.0) and got["/m/y"]["y[1]"][-1] == 0.0
    assert np.all(got["/m/n_set"]["value"] == 0) and np.all(ref["n_set"] == 0)
    info = cosim("fmu", "info", d)
    assert info.returncode == 0
    assert "u [3] (any) <- u[0..2], start [3, 0, 0]  UNCONNECTED: not written, keeps start " \
           "[3, 0, 0]" in info.stdout


def test_start_of_an_unconnected_input_is_written_once_in_initialization(pyfmu, tmp_path):
    run(diagram(tmp_path, pyfmu.vec0, ", optional: [u], start: {u: [1, 2, 0.5]}"),
        tmp_path / "t.mcap")
    got = read_signals(tmp_path / "t.mcap")
    ref = fmpy_run(pyfmu.vec0, **{"u[0]": 1.0, "u[1]": 2.0, "u[2]": 0.5})
    for k in range(3):
        assert np.allclose(got["/m/y"][f"y[{k}]"], ref[f"y[{k}]"], rtol=0, atol=1e-12)
    assert got["/m/y"]["y[1]"][-1] == pytest.approx(2.0)
    assert np.all(got["/m/n_set"]["value"] == 3)     # three elements, once each


def test_connected_vector_input_matches_fmpy(pyfmu, tmp_path):
    d = diagram(tmp_path, pyfmu.vec0, blocks="c: {type: constant, params: {value: [1, -2, 4]}}",
                conns="- c.y -> m.u")
    run(d, tmp_path / "t.mcap")
    got = read_signals(tmp_path / "t.mcap")
    ref = fmpy_run(pyfmu.vec0, **{"u[0]": 1.0, "u[1]": -2.0, "u[2]": 4.0})
    for k in range(3):
        assert np.allclose(got["/m/y"][f"y[{k}]"], ref[f"y[{k}]"], rtol=0, atol=1e-12)
    assert got["/m/y"]["y[2]"][-1] == pytest.approx(4.0)


def test_partly_connected_vector_writes_only_the_driven_element(pyfmu, tmp_path):
    d = diagram(tmp_path, pyfmu.vec0, ", optional: [u]",
                blocks="c: {type: constant, params: {value: 5.0}}", conns="- c.y -> m.u[1]")
    run(d, tmp_path / "t.mcap")
    y = read_signals(tmp_path / "t.mcap")["/m/y"]
    assert (y["y[0]"][-1], y["y[1]"][-1], y["y[2]"][-1]) == pytest.approx((3.0, 5.0, 0.0))
    info = cosim("fmu", "info", d, "--block", "m").stdout
    assert "elements [0, 2] unconnected: not written" in info


# ---- an exception in do_step: Fatal, no further call, one line, exit 1, trace finished
def test_exception_in_do_step(pyfmu, tmp_path):
    d = diagram(tmp_path, pyfmu.boom, blocks="c: {type: constant, params: {value: 2.0}}",
                conns="- c.y -> m.u")
    proc = cosim("run", d, "-o", str(tmp_path / "t.mcap"))
    assert proc.returncode == 1, proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert "block 'm'" in line and "fmi2DoStep returned fmi2Fatal at t=0.3 s" in line
    assert "RuntimeError('boom at t=0.3')" in line
    log = [e.message for e in read_log(tmp_path / "t.mcap")]
    assert any(m.startswith("FMU fmi2Fatal: Fatal py exception") for m in log)
    y = read_signals(tmp_path / "t.mcap")["/m/y"]["value"]
    assert y[:4] == pytest.approx([0.0, 0.2, 0.4, 0.6])    # the trace holds the steps run


def test_ten_fatal_runs_in_one_process_do_not_crash(pyfmu, tmp_path):
    d = diagram(tmp_path, pyfmu.boom, blocks="c: {type: constant, params: {value: 2.0}}",
                conns="- c.y -> m.u")
    code = ("import sys, cosim\nfrom cosim.errors import RunError\nn = 0\n"
            "for _ in range(10):\n    try:\n        cosim.run(sys.argv[1])\n"
            "    except RunError as e:\n        n += 'fmi2Fatal' in str(e)\nprint(n)\n")
    proc = subprocess.run([sys.executable, "-c", code, d], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "10"


def test_no_call_after_fatal_in_process(pyfmu, tmp_path, monkeypatch):
    from cosim.fmu import api
    calls = []
    real = api.FmiInstance.free

    def spy(self):
        calls.append((self.state, self.fatal))
        real(self)
    monkeypatch.setattr(api.FmiInstance, "free", spy)
    with pytest.raises(RunError, match="fmi2Fatal"):
        run(diagram(tmp_path, pyfmu.boom, ", optional: true"))
    assert calls == [("fatal", True)] and not api._fatal and not api._loaded


# ---- a module the FMU's Python code imports is missing --------------------------------
def test_missing_module_is_named_in_the_error(pyfmu, tmp_path):
    proc = cosim("run", diagram(tmp_path, pyfmu.needs_dep, ", optional: true"), "-o",
                 str(tmp_path / "t.mcap"))
    assert proc.returncode == 2, proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert "block 'm'" in line and "fmi2Instantiate returned NULL" in line
    assert f"No module named '{MISSING_DEP}'" in line and "pip install" in line
    assert any(MISSING_DEP in e.message and e.level == 4 for e in read_log(tmp_path / "t.mcap"))


# ---- an FMU that refuses a whole vector in one fmi2SetReal ----------------------------
def test_multi_value_set_refused_at_initialization_says_per_variable_works(pyfmu, tmp_path):
    proc = cosim("run", diagram(tmp_path, pyfmu.single_set,
                                ", optional: true, start: {a: [1.0, 2.0]}"))
    assert proc.returncode == 2, proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert "fmi2SetReal returned fmi2Fatal" in line
    assert "set_real takes one value reference per call, got 2" in line
    assert "the FMU accepted the same values written one value reference per call: add " \
           "set_mode: per_variable" in line


def test_multi_value_set_refused_at_initialization_says_per_variable_works(pyfmu, tmp_path):
    # the drivers' values reach the FMU in initialization mode (issue 14), so the refused
    # multi-value call is the one there: a set-up error (exit 2)
    d = diagram(tmp_path, pyfmu.single_set, blocks="c: {type: constant, params: {value: [1, 2]}}",
                conns="- c.y -> m.a")
    proc = cosim("run", d)
    assert proc.returncode == 2, proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert "fmi2SetReal returned fmi2Fatal" in line and "set_mode: per_variable" in line


def test_per_variable_set_mode_runs_it_like_fmpy(pyfmu, tmp_path):
    d = diagram(tmp_path, pyfmu.single_set, ", set_mode: per_variable",
                blocks="c: {type: constant, params: {value: [1, 2]}}", conns="- c.y -> m.a")
    run(d, tmp_path / "t.mcap")
    y = read_signals(tmp_path / "t.mcap")["/m/y"]["value"]
    ref = fmpy_run(pyfmu.single_set, **{"a[0]": 1.0, "a[1]": 2.0})
    assert np.allclose(y[1:], ref["y"][1:], rtol=0, atol=1e-12) and y[-1] == 21.0
