"""FMUs in the accelerated mode: the FMI C functions called from the compiled step.

Co-simulation and model exchange, FMI 2.0 and 3.0: the traces equal the interpreted ones
bit for bit; a failing FMI call stops the run naming the block, the call and the time, with
the trace kept; what the kernel does not cover is named in one line.
"""
from __future__ import annotations

import math
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("numba")

import cosim  # noqa: E402
from cosim.errors import InputError, RunError  # noqa: E402
from cosim.recording import read_signals  # noqa: E402
from test_accel_core import assert_same  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]
FMU_TESTS = ROOT / "tests" / "cosim" / "fmu"
sys.path.insert(0, str(FMU_TESTS))

from fmu_helpers import PROBE_SRC, build_test_fmu  # noqa: E402

MOTOR_CS = ROOT / "diagrams" / "fmu" / "rac_afc_harmonic_motor_fmu.yaml"
MOTOR_ME = ROOT / "diagrams" / "fmu" / "rac_afc_harmonic_motor_fmu_me.yaml"


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("COSIM_ACCEL_CACHE", str(tmp_path_factory.getbasetemp() / "accel"))


@pytest.fixture(scope="module")
def probe_real(tmp_path_factory):
    """The probe test model (tests/cosim/fmu/probe) with its Integer and Boolean ports made
    local variables: Real ports only, so the kernel form takes it."""
    built = build_test_fmu(tmp_path_factory.mktemp("probe"), PROBE_SRC, "probe")
    out = {}
    for v, src in (("2", built.fmu2), ("3", built.fmu3)):
        for events in (False, True):
            dst = src.with_name(f"probe_real{v}{'e' if events else ''}.fmu")
            with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
                for item in zin.infolist():
                    data = zin.read(item.filename)
                    if item.filename == "modelDescription.xml":
                        data = _real_only(data.decode(), v, events).encode()
                    zout.writestr(item, data)
            out[v + ("e" if events else "")] = dst
    return out


def _real_only(xml: str, version: str, events: bool) -> str:
    """Integer/Boolean ports made local; unless ``events``, the event indicator undeclared
    (threshold 1e30: it never crosses), so model exchange runs compiled too."""
    import re
    if not events:
        xml = xml.replace('numberOfEventIndicators="1"', 'numberOfEventIndicators="0"')
        xml = re.sub(r'\s*<EventIndicator valueReference="19"/>', "", xml)
    if version == "2":
        for name in ("n_in", "n_out", "events", "flag_in", "flag_out"):
            xml = re.sub(rf'(name="{name}"[^>]*causality=")(input|output)"', r'\1local"', xml)
        for index in ("15", "16", "18"):
            xml = re.sub(rf'\s*<Unknown index="{index}"[^/]*/>', "", xml)
        return xml
    for name in ("n_in", "n_out", "events", "flag_in", "flag_out"):
        xml = re.sub(rf'(name="{name}"[^>]*causality=")(input|output)"', r'\1local"', xml)
    return re.sub(r'\s*<Output valueReference="(13|14|15|17)"[^/]*/>', "", xml)


def probe_diagram(folder: Path, fmu: Path, kind: str = "cs", stop: float = 0.2,
                  start: dict | None = None, **extra) -> Path:
    """constant 1.5 -> probe.u, the probe recorded; written to folder/probe.yaml."""
    spec = {"name": "probe-accel",
            "simulation": {"step": 1e-3, "stop_time": stop, "solver": "rk4"},
            "blocks": {"src": {"type": "constant", "params": {"value": 1.5}},
                       "p": {"type": "fmu", "params": {"path": str(fmu), "kind": kind,
                                                       "start": {"k": 3.0, **(start or {})},
                                                       **extra}}},
            "connections": ["src.y -> p.u"],
            "record": ["p.y", "p.step_out"]}
    path = folder / "probe.yaml"
    path.write_text(yaml.safe_dump(spec), encoding="utf-8")
    return path


def run_mode(spec, tmp_path, mode, overrides=()):
    trace = tmp_path / f"{mode}.mcap"
    res = cosim.run(str(spec), trace, overrides=[*overrides, f"simulation.mode={mode}"],
                    writer="inline")
    return res, read_signals(trace, None)


# ---- the same traces ------------------------------------------------------------------------
@pytest.mark.parametrize("path", [MOTOR_CS, MOTOR_ME], ids=["cs", "me"])
@pytest.mark.parametrize("version", ["2", "3"])
def test_motor_fmu_diagram_compiled_equals_interpreted(path, version, tmp_path):
    sets = ["simulation.stop_time=0.5", f"robot.motor.fmi_version={version}"]
    _, a = run_mode(str(path), tmp_path, "interpreted", sets)
    res, b = run_mode(str(path), tmp_path, "accelerated", sets)
    assert not [w for w in res.result.warnings if "interpreted" in w]
    assert_same(a, b)      # 1e-12 relative: the harmonic disturbance's sin is numba's


@pytest.mark.parametrize("kind", ["cs", "me"])
@pytest.mark.parametrize("version", ["2", "3"])
def test_probe_compiled_equals_interpreted(probe_real, kind, version, tmp_path):
    spec = probe_diagram(tmp_path, probe_real[version], kind)
    _, a = run_mode(spec, tmp_path, "interpreted")
    _, b = run_mode(spec, tmp_path, "accelerated")
    assert_same(a, b, rel=0.0)
    assert b["/p/y"].fields["value"][-1] != 0.0


# ---- errors keep their quality -----------------------------------------------------------------
@pytest.mark.parametrize("version,call,status", [("2", "fmi2DoStep", "fmi2Error"),
                                                 ("3", "fmi3DoStep", "fmi3Error")])
def test_failing_step_names_block_call_and_time_and_keeps_the_trace(probe_real, version, call,
                                                                    status, tmp_path):
    spec = probe_diagram(tmp_path, probe_real[version], start={"fail_at": 0.0505})
    messages = {}
    for mode in ("interpreted", "accelerated"):
        trace = tmp_path / f"{mode}.mcap"
        with pytest.raises(RunError) as e:
            cosim.run(str(spec), trace, overrides=[f"simulation.mode={mode}"], writer="inline")
        messages[mode] = str(e.value)
        sig = read_signals(trace, None)["/p/y"]
        assert sig.t_ns[-1] == 51_000_000        # recorded up to the failing step
    text = messages["accelerated"]
    assert "block 'p'" in text and f"{call} returned {status} at t=0.051 s" in text
    assert "failure requested at t=0.051" in text     # the FMU's own message
    assert messages["interpreted"].split(": ", 1)[1] == text.split(": ", 1)[1]


@pytest.mark.parametrize("version", ["2", "3"])
def test_integer_and_boolean_ports_compiled_equal_interpreted(version, tmp_path):
    """The whole probe: Integer in/out (n_out = n_in + events) and Boolean in/out
    (flag_out = not flag_in), driven by a ramp (rounded half to even: 0.5 -> 0, 1.5 -> 2)."""
    built = build_test_fmu(tmp_path, PROBE_SRC, "probe")
    path = probe_diagram(tmp_path, getattr(built, f"fmu{version}"))
    spec = yaml.safe_load(path.read_text())
    spec["blocks"]["r"] = {"type": "ramp", "params": {"slope": 10.0}}
    spec["connections"] += ["r.y -> p.n_in", "r.y -> p.flag_in"]
    spec["record"] += ["p.n_out", "p.flag_out"]
    path.write_text(yaml.safe_dump(spec))
    _, a = run_mode(path, tmp_path, "interpreted")
    _, b = run_mode(path, tmp_path, "accelerated")
    assert_same(a, b, rel=0.0)
    n_out = b["/p/n_out"].fields["value"]
    ramp = 10.0 * (np.arange(len(n_out)) * 1e-3)
    assert list(n_out) == [float(round(v)) for v in ramp]
    assert n_out[50] == 0.0 and n_out[150] == 2.0      # 0.5 and 1.5: halves to even
    flag = b["/p/flag_out"].fields["value"]
    assert list(flag) == [0.0 if v else 1.0 for v in ramp]


@pytest.fixture(scope="module")
def gear(tmp_path_factory):
    return build_test_fmu(tmp_path_factory.mktemp("gear"), PROBE_SRC.parent / "gear", "gear")


def gear_yaml(folder: Path, fmu: Path, gear: str = "3.0", small: str = "[-7.0, 200.0]") -> Path:
    path = folder / "gear.yaml"
    path.write_text(f"""name: gear
simulation: {{step: 0.01, stop_time: 0.03}}
blocks:
  top: {{type: constant, params: {{value: {gear}}}}}
  small: {{type: constant, params: {{value: {small}}}}}
  g: {{type: fmu, params: {{path: '{fmu}', optional: [w]}}}}
connections: [top.y -> g.gear, "small.y[0] -> g.i8", "small.y[1] -> g.u8"]
record: [g.y, g.gear0]
""")
    return path


@pytest.mark.parametrize("version", ["2", "3"])
def test_enumeration_int8_uint8_compiled(gear, version, tmp_path):
    path = gear_yaml(tmp_path, getattr(gear, f"fmu{version}"))
    _, a = run_mode(path, tmp_path, "interpreted")
    _, b = run_mode(path, tmp_path, "accelerated")
    assert_same(a, b, rel=0.0)
    assert b["/g/y"].fields["value"][-1] == 300.0 - 7.0 + 200.0


@pytest.mark.parametrize("which,gear_v,small,limits,expect", [
    ("fmu3", "2.0", "[-7.0, 200.0]", "warn", "input 'gear' (FMU variable gear) got 2.0 at t=0 s, "
     "outside the range the model description gives it (one of 1, 3)"),
    ("fmu3", "3.0", "[-7.0, 300.0]", "warn", "input 'u8' (FMU variable u8) got 300.0 at t=0 s, "
     "outside the range of UInt8 (0..255)"),
    ("fmu2", "3.0", "[-7.0, 256.0]", "fail", "input 'u8' (FMU variable u8) got 256.0 at t=0 s, "
     "outside the range the model description gives it (0..255)"),
    ("fmu3", "3.0", "[-200.0, 0.0]", "warn", "input 'i8' (FMU variable i8) got -200.0 at t=0 s, "
     "outside the range of Int8 (-128..127)"),
])
def test_out_of_range_values_stop_the_compiled_run_with_the_same_line(gear, which, gear_v, small,
                                                                      limits, expect, tmp_path):
    path = gear_yaml(tmp_path, getattr(gear, which), gear_v, small)
    lines = {}
    for mode in ("interpreted", "accelerated"):
        r = subprocess.run([sys.executable, "-m", "cosim", "run", str(path), "-o",
                            str(tmp_path / f"{mode}.mcap"), "-q", "--set",
                            f"simulation.mode={mode}", "--set", f"simulation.fmu_limits={limits}"],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 1, r.stderr
        body = [x for x in r.stderr.splitlines() if x.strip() and "compiled in" not in x]
        assert len(body) == 1, r.stderr
        lines[mode] = body[0]
    assert "block 'g'" in lines["accelerated"] and expect in lines["accelerated"]
    assert lines["accelerated"] == lines["interpreted"]


def test_limits_warn_once_in_both_modes(gear, tmp_path):
    path = gear_yaml(tmp_path, gear.fmu2, "3.0", "[-120.0, 20.0]")   # i8 min -100
    warned = {}
    for mode in ("interpreted", "accelerated"):
        res, _ = run_mode(path, tmp_path, mode)
        warned[mode] = [w for w in res.result.warnings if "outside the range" in w]
    assert warned["accelerated"] == warned["interpreted"] and len(warned["interpreted"]) == 1
    assert "input 'i8' (FMU variable i8) got -120.0 at t=0 s" in warned["accelerated"][0]


def test_an_fmu_the_kernel_does_not_cover_is_named(probe_real, tmp_path):
    spec = probe_diagram(tmp_path, probe_real["2"], set_mode="per_variable")
    with pytest.raises(InputError) as e:
        run_mode(spec, tmp_path, "accelerated")
    assert "block 'p' (fmu) has no kernel form: set_mode: per_variable" in str(e.value)
    res, _ = run_mode(spec, tmp_path, "auto")
    assert any("running interpreted" in w and "per_variable" in w for w in res.result.warnings)


@pytest.mark.parametrize("version", ["2", "3"])
def test_model_exchange_with_events_is_named(probe_real, version, tmp_path):
    spec = probe_diagram(tmp_path, probe_real[version + "e"], "me")
    with pytest.raises(InputError, match="no kernel form: model exchange with event indicators"):
        run_mode(spec, tmp_path, "accelerated")
    res, _ = run_mode(spec, tmp_path, "auto")
    assert any("running interpreted" in w for w in res.result.warnings)


def test_isolated_fmu_is_named(probe_real, tmp_path):
    spec = probe_diagram(tmp_path, probe_real["2"], isolate="process")
    with pytest.raises(InputError, match="runs in a separate process"):
        run_mode(spec, tmp_path, "accelerated")


def test_cli_exit_code_for_a_refused_fmu(probe_real, tmp_path):
    path = probe_diagram(tmp_path, probe_real["2e"], "me")
    r = subprocess.run([sys.executable, "-m", "cosim", "run", str(path), "--accelerated",
                        "-o", str(tmp_path / "t.mcap")], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and "no kernel form: model exchange with event" in lines[0], r.stderr
    assert "Traceback" not in r.stderr


def test_compiled_fmu_calls_reach_the_fmu(probe_real, tmp_path):
    """The compiled run steps the FMU with its start values: y = k u + x, der(x) = u - a x,
    k = 3 (params.start), a = 1, u = 1.5: y(0) = 4.5, x(0.2) = 1.5 (1 - exp(-0.2))."""
    _, b = run_mode(probe_diagram(tmp_path, probe_real["2"]), tmp_path, "accelerated")
    y = b["/p/y"].fields["value"]
    assert y[0] == 4.5
    assert y[-1] == pytest.approx(4.5 + 1.5 * (1 - math.exp(-0.2)), abs=2e-3)


@pytest.mark.parametrize("version", ["2", "3"])
def test_an_fmu_ending_the_run_is_named(probe_real, version, tmp_path):
    spec = probe_diagram(tmp_path, probe_real[version], start={"stop_at": 0.1})
    with pytest.raises(RunError) as e:
        run_mode(spec, tmp_path, "accelerated")
    assert "the FMU ended the simulation" in str(e.value) and "t=0.1 s" in str(e.value)
    assert "simulation.mode: interpreted" in str(e.value)
