"""The fmu block's mapping and life cycle: naming rule, renaming, start values, several
instances, source folders, Integer/Boolean ports and model-exchange events (probe FMU)."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from cosim.errors import ParameterError
from cosim.fmu import unpack
from cosim.fmu.block import FmuBlock, resolve_path
from cosim.fmu.ports import normalize_unit, sanitize, split_name

from fmu_helpers import copy_motor


def test_naming_rule_helpers():
    assert split_name("tau[2]") == ("tau", 2)
    assert split_name("a[1].b[12]") == ("a[1].b", 12)
    assert split_name("kt") == ("kt", None)
    assert sanitize("motorR.tau") == "motorR_tau"
    assert sanitize("a[1].b") == "a_1_b"
    assert normalize_unit("N.m") == "N m"
    assert normalize_unit("m/s2") == "m/s^2"
    assert normalize_unit("kg.m2") == "kg m^2"
    assert normalize_unit("1") == ""
    assert normalize_unit(None) is None


def test_vendor_fmu_unmapped_names_are_sanitized(make, vendor):
    b = make(vendor)
    names = [p.name for p in b.port_specs()[0]] + [p.name for p in b.port_specs()[1]]
    assert names == ["motorR_command", "motorL_command", "motorR_omega", "motorL_omega",
                     "motorR_tau", "motorL_tau", "motorR_current", "motorL_current"]
    assert all(p.size == 1 for p in b.port_specs()[0])


def test_renaming_makes_a_vendor_fmu_stand_in_for_the_motor(make, vendor, motor):
    ports = {"command": ["motorR.command", "motorL.command"],
             "omega": ["motorR.omega", "motorL.omega"],
             "tau": ["motorR.tau", "motorL.tau"],
             "current": ["motorR.current", "motorL.current"]}
    inputs = {"command": [1.5, -0.5], "omega": [2.0, 1.0]}
    v = make(vendor, dict(inputs), ports=ports, start={"mode": 1}, name="vendor")
    m = make(motor.fmu2, dict(inputs), start={"mode": 1}, name="motor")
    assert [(p.name, p.size, p.unit, p.feedthrough) for p in v.port_specs()[0]] == \
        [(p.name, p.size, p.unit, p.feedthrough) for p in m.port_specs()[0]]
    assert [(p.name, p.size, p.unit) for p in v.port_specs()[1]] == \
        [(p.name, p.size, p.unit) for p in m.port_specs()[1]]
    for n in range(20):
        for b in (v, m):
            b.output(n * 1e-3)
            b.update(n * 1e-3)
    v.output(0.02)
    m.output(0.02)
    assert v.tau == m.tau and v.current == m.current and abs(v.tau[0]) > 0.1


def test_elements_and_optional_params(make, vendor):
    ports = {"tau": ["motorR.tau", "motorL.tau"], "omega": ["motorR.omega", "motorL.omega"]}
    b = make(vendor, ports=ports, elements={"tau": ["right", "left"]}, optional=["omega"])
    specs = {p.name: p for p in b.port_specs()[0] + b.port_specs()[1]}
    assert specs["tau"].elements == ("right", "left") and specs["omega"].elements == ()
    assert specs["omega"].optional and not specs["motorR_command"].optional
    every = make(vendor, optional=True, name="all")
    assert all(p.optional for p in every.port_specs()[0])
    with pytest.raises(ParameterError, match="elements.tau must list 2 names"):
        make(vendor, ports=ports, elements={"tau": ["right"]}, name="bad1")
    with pytest.raises(ParameterError, match="optional: 'tau' is not an input port"):
        make(vendor, ports=ports, optional=["tau"], name="bad2")


def test_renaming_a_single_variable(make, motor):
    b = make(motor.fmu2, {"cmd": [1.0, 2.0]}, ports={"torque": "tau", "cmd": "command"})
    assert [p.name for p in b.port_specs()[0]] == ["cmd", "omega"]
    assert [p.name for p in b.port_specs()[1]] == ["torque", "current"]
    b.output(0.0)
    assert b.torque == pytest.approx([0.265, 0.53], rel=1e-15)


def test_start_values_by_name_and_vector_base(make, motor):
    b = make(motor.fmu2, {"command": [0.0, 0.0], "omega": [0.0, 0.0]}, kind="me",
             start={"mode": 1, "kt": 0.5, "i": [0.2, -0.4]})
    assert b.x == [0.2, -0.4]                       # state start values via vector base "i"
    b.output(0.0)
    assert b.tau == pytest.approx([0.1, -0.2], rel=1e-15)
    b2 = make(motor.fmu3, {"command": [0.0, 0.0], "omega": [0.0, 0.0]}, kind="me",
              start={"mode": 1, "i": 0.25}, name="b2")   # FMI 3.0 array, one value for all
    assert b2.x == [0.25, 0.25]


def test_two_instances_share_the_unzip_folder_and_stay_independent(make, motor):
    a = make(motor.fmu2, {"command": [1.0, 1.0]}, name="left_motor")
    b = make(motor.fmu2, {"command": [1.0, 1.0]}, name="right_motor",
             start={"kt": 1.0, "tau_i": 0.01})
    assert a._fmi.instance_name == "left_motor" and b._fmi.instance_name == "right_motor"
    assert a._unzip == b._unzip and unpack.users(motor.fmu2) == 2
    for n in range(10):
        for blk in (a, b):
            blk.output(n * 1e-3)
            blk.update(n * 1e-3)
    a.output(0.01)
    b.output(0.01)
    assert a.tau == pytest.approx([0.265, 0.265], rel=1e-15)
    assert b.current[0] == pytest.approx(1 - 2.718281828459045 ** -1, rel=1e-12)
    folder = a._unzip
    a.terminate()
    assert unpack.users(motor.fmu2) == 1 and folder.is_dir()
    b.terminate()
    assert unpack.users(motor.fmu2) == 0 and not folder.exists()


def test_unzip_folder_removed_after_last_instance(make, motor):
    b = make(motor.fmu3)
    folder = b._unzip
    assert (folder / "modelDescription.xml").is_file()
    b.terminate()
    b.terminate()                                   # idempotent
    assert not folder.exists()


def test_source_folder_is_built_on_first_use_and_rebuilt_when_stale(make, tmp_path):
    folder = copy_motor(tmp_path / "dc_motor")
    b = make(folder, {"command": [1.0, 0.0]})
    built = folder / "build" / "dc_motor.fmu"
    assert built.is_file() and b._spec.path == built
    b.output(0.0)
    assert b.tau[0] == pytest.approx(0.265)
    first = built.stat().st_mtime_ns
    make(folder, name="again")                      # up to date: not rebuilt
    assert built.stat().st_mtime_ns == first
    src = folder / "sources" / "dc_motor.c"
    os.utime(src, ns=(first + 10**9, first + 10**9))
    b3 = make(folder, name="stale", fmi_version=2)
    assert built.stat().st_mtime_ns > first and b3._spec.md.fmiVersion == "2.0"
    b4 = make(folder, name="v3", fmi_version="3")
    assert b4._spec.path.name == "dc_motor-fmi3.fmu" and b4._spec.fmi3


def test_relative_paths_are_read_from_the_cwd_without_a_file(tmp_path, monkeypatch):
    # a path from the YAML file is read from that file's folder (tests/cosim/test_paths.py)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ParameterError, match="resolved to"):
        resolve_path("fmus/dc_motor")
    (tmp_path / "fmus").mkdir()
    shutil.copytree(Path(__file__).resolve().parents[3] / "fmus" / "dc_motor" / "sources", tmp_path / "fmus" / "dc_motor")
    assert resolve_path("fmus/dc_motor") == tmp_path / "fmus" / "dc_motor"


def test_period_sets_the_sample_time(make, motor):
    b = make(motor.fmu2, period=0.005)
    assert b.sample_time == 0.005


def test_state_names(make, motor):
    assert make(motor.fmu2, kind="me").state_names() == ["i[1]", "i[2]"]
    assert make(motor.fmu3, kind="me", name="b3").state_names() == ["i[1]", "i[2]"]


def test_unknown_port_hints(make, motor):
    b = make(motor.fmu2)
    assert "output of the FMU" in b.hint_for_port("tau", want_input=True)
    assert "cannot be driven" in b.hint_for_port("tau", want_input=True)
    assert "input of the FMU" in b.hint_for_port("command", want_input=False)
    assert "element 1 of port 'command' (size 2)" in b.hint_for_port("command[1]", True)
    assert "params.start: {kt: ...}" in b.hint_for_port("kt", True)
    assert "local variable" in b.hint_for_port("i", True)
    assert "did you mean 'omega'" in b.hint_for_port("omgea", True)
    r = make(motor.fmu2, ports={"torque": "tau"}, name="renamed")
    assert "exposed as port 'torque'" in r.hint_for_port("tau", False)


# ---- the probe FMU: Integer/Boolean ports and events -------------------------------------
@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
def test_probe_ports_types_units(make, probe, which):
    b = make(getattr(probe, which))
    ins, outs = b.port_specs()
    assert [(p.name, p.unit, p.feedthrough) for p in ins] == [
        ("u", "m/s", True), ("n_in", None, True), ("flag_in", None, True)]
    assert [(p.name, p.unit) for p in outs] == [
        ("y", "m"), ("step_out", None), ("n_out", None), ("events", None), ("flag_out", None)]


@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
def test_probe_cs_integer_and_boolean_exchange(make, probe, which):
    u, n_in, flag = [0.5], [2.6], [1.0]
    b = make(getattr(probe, which), {"u": u, "n_in": n_in, "flag_in": flag})
    b.output(0.0)
    assert b.y == [1.0] and b.n_out == [3.0] and b.flag_out == [0.0]
    assert all(type(v) is float for v in b.n_out + b.flag_out)
    flag[0] = 0.0
    b.output(0.0)
    assert b.flag_out == [1.0]


def me_run(b, h, steps, inputs=lambda t: None):
    """Explicit Euler master with update(t) once per major step."""
    for n in range(steps):
        t = n * h
        inputs(t)
        b.output(t)
        b.update(t)
        dx = b.derivatives(t)
        b.x[:] = [x + h * d for x, d in zip(b.x, dx)]
    b.output(steps * h)
    b.update(steps * h)


@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
def test_probe_me_state_event_located_logged_and_handled(make, probe, which):
    h = 0.003
    b = make(getattr(probe, which), {"u": [1.0]}, kind="me", step=h,
             start={"a": 0.0, "threshold": 0.5, "reset": 0.0})
    me_run(b, h, 200)                               # x = t, crossing at 0.5 inside [0.498, 0.501]
    events = [m for lvl, m in b._logged if lvl == "info" and "state event" in m]
    assert len(events) == 1 and "crossed zero at t=0.5 s" in events[0]
    assert "[0.498, 0.501]" in events[0] and "handled there" in events[0]
    assert b.events == [1.0]
    assert b.x[0] == pytest.approx(0.6 - 0.5, abs=1e-8)     # reset to 0 at 0.5, then x' = 1


@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
def test_probe_me_time_event_and_discrete_inputs(make, probe, which):
    h = 0.01
    n_in = [0.0]
    b = make(getattr(probe, which), {"u": [0.0], "n_in": n_in}, kind="me", step=h,
             start={"t_event": 0.25})
    seen = []

    def inputs(t):
        n_in[0] = 5.0 if t >= 0.1 - 1e-12 else 0.0
        seen.append((round(t, 6), b.step_out[0], b.n_out[0]))

    me_run(b, h, 40, inputs)
    at = dict((t, (s, n)) for t, s, n in seen)
    assert at[0.24][0] == 0.0 and at[0.26][0] == 1.0      # handled at the first t >= 0.25
    assert at[0.09][1] == 0.0 and at[0.11][1] == 5.0      # set in event mode at t = 0.1
    assert b.step_out == [1.0] and b.n_out == [5.0]


def test_probe_cs_state_event_inside_the_fmu(make, probe):
    b = make(probe.fmu2, {"u": [1.0]}, start={"a": 0.0, "threshold": 0.5})
    for n in range(600):
        b.output(n * 1e-3)
        b.update(n * 1e-3)
    b.output(0.6)
    assert b.events == [1.0] and b.y[0] == pytest.approx(2.0 + 0.1, abs=2e-3)


def test_block_class_declares_params_with_docs():
    names = [p.name for p in FmuBlock.params]
    assert names == ["path", "kind", "fmi_version", "start", "ports", "feedthrough",
                     "elements", "optional", "instance_name", "period", "log", "isolate", "timeout", "spin", "limits",
                     "set_mode", "event_tolerance"]
    assert all(p.doc for p in FmuBlock.params)
    assert FmuBlock.type_name == "fmu"
