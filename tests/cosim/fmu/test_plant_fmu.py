"""The WMR plant FMU (fmus/wmr_plant) against the Python diff_drive block, and per-output
dependencies from the ModelStructure (Port.depends) keeping RAC -> plant free of loops.

Tolerances: model exchange evaluates the same floating-point operations in the same order
as blocks/robot (gcc -O2 -std=c99: no FMA contraction on x86-64; cos/sin from the same libm
as Python's math), so the engine's traces are bit-identical there (1e-9 relative allowed on
other machines). Co-simulation integrates inside doStep with the torques held and the
engine holds its outputs over the step (zero-order hold, also at solver stages): a
first-order coupling difference, measured 1.4e-4 m in pose.x over 2 s at h = 1 ms, halving
with h.
"""
from __future__ import annotations

import math
import platform
import re
import shutil
import zipfile
from pathlib import Path
from types import SimpleNamespace

import pytest
from fmpy.validation import validate_fmu

from blocks.robot.diff_drive import DiffDrive
from cosim.cli import main
from cosim.recording import read_signals
from cosim.recording.compare import compare
from cosim.diagram import load
from cosim.elaborate import elaborate
from cosim.errors import DiagramError
from cosim.fmu.block import FmuBlock
from cosim.fmu.build import build
from cosim.graph import evaluation_order
from cosim.testing import harness, integrate
from fmu_helpers import COMMON_SRC, ROOT

PLANT_SRC = ROOT / "fmus" / "wmr_plant"
FMU_DIAGRAMS = ROOT / "diagrams" / "fmu"
PAPER = ROOT / "diagrams" / "paper"
EXACT = platform.machine() in ("x86_64", "AMD64")
TOL_EXACT = 0.0 if EXACT else 1e-9           # relative; bit-identical on x86-64
ROBOT = {"r": 0.15, "b": 0.75, "d": 0.03, "m": 31.0, "m_w": 0.5, "I": 15.625, "I_w": 0.005}
OTHER = {"r": 0.1054, "b": 0.5, "d": 0.0165, "m": 36.0, "m_w": 1.5, "I": 10.0567, "I_w": 0.0083}


@pytest.fixture(scope="module")
def plant(tmp_path_factory) -> SimpleNamespace:
    folder = tmp_path_factory.mktemp("plant") / "wmr_plant"
    shutil.copytree(PLANT_SRC, folder, ignore=shutil.ignore_patterns("build"))
    shutil.copytree(COMMON_SRC, folder.parent / "common")
    fmu2, fmu3 = build(folder)
    return SimpleNamespace(folder=folder, fmu2=fmu2, fmu3=fmu3)


def made(cls, params, inputs, made_list, **kw):
    b = harness(cls, params, inputs=inputs, **kw)
    made_list.append(b)
    return b


@pytest.fixture
def blocks():
    out: list = []
    yield out
    for b in out:
        b.terminate()


def rewrite(src: Path, dst: Path, pattern: str, repl: str) -> Path:
    """A copy of an FMU with re.sub(pattern, repl) applied to its modelDescription.xml."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = re.sub(pattern, repl, data.decode(), flags=re.S).encode()
            zout.writestr(item, data)
    return dst


def outputs_of(b) -> dict[str, list[float]]:
    return {p.name: list(getattr(b, p.name)) for p in b.port_specs()[1]}


# ---- the FMU itself ------------------------------------------------------------------
def test_build_and_fmpy_validate(plant):
    assert plant.fmu2.name == "wmr_plant.fmu" and plant.fmu3.name == "wmr_plant-fmi3.fmu"
    assert validate_fmu(str(plant.fmu2)) == [] and validate_fmu(str(plant.fmu3)) == []


@pytest.mark.parametrize("which,kind", [("fmu2", "me"), ("fmu2", "cs"), ("fmu3", "me"),
                                        ("fmu3", "cs")])
def test_ports_equal_the_python_block(plant, blocks, which, kind):
    fmu = made(FmuBlock, {"path": str(getattr(plant, which)), "kind": kind}, None, blocks)
    py = made(DiffDrive, {}, None, blocks)

    def unit(p):  # an FMI 3.0 array has one unit: per-element units (m, m, rad) map to any
        return None if which == "fmu3" and isinstance(p.unit, tuple) else p.unit

    def view(b):
        ins, outs = b.port_specs()
        feed = tuple(p.name for p in ins if p.feedthrough)
        starts = {m.name: m.starts for m in getattr(b, "_in_maps", [])}
        return ([(p.name, b.declared_input_size(p), unit(p), p.elements, p.optional,
                  starts.get(p.name, [p.default] * b.declared_input_size(p)), p.feedthrough)
                 for p in ins],
                [(p.name, len(getattr(b, p.name)), unit(p), p.elements,
                  feed if p.depends is None else p.depends) for p in outs])

    assert view(fmu) == view(py)
    assert all(math.isnan(p.default) for p in fmu.port_specs()[0])   # ports.UNDRIVEN
    assert {p.name: p.depends for p in fmu.port_specs()[1]} == {
        "pose": (), "velocity": (), "body_velocity": (), "wheel_angle": (), "wheel_speed": (),
        "wheel_accel": ("torque", "disturbance")}
    assert fmu.state_count() == (7 if kind == "me" else 0)


@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
def test_me_outputs_and_derivatives_equal_python(plant, blocks, which):
    """Same state and inputs -> the very same floats (the math is ported operation by
    operation), for both robots and a state with heading, wheel speeds and angles."""
    for params in (ROBOT, OTHER):
        torque, dist = [0.7, -0.3], [0.05, -0.125]
        start = {**params, "pose0": [1.5, -2.0, 0.4], "wheel_speed0": [3.0, 1.25]}
        fmu = made(FmuBlock, {"path": str(getattr(plant, which)), "kind": "me",
                              "start": start}, {"torque": torque, "disturbance": dist}, blocks,
                   name=f"f{len(blocks)}")
        py = made(DiffDrive, {**params, "pose0": start["pose0"],
                              "wheel_speed0": start["wheel_speed0"]},
                  {"torque": torque, "disturbance": dist}, blocks)
        assert fmu.x == py.x
        for x in ([0.2, 0.1, 2.9, 4.0, -1.0, 7.5, -2.25], [-3.0, 5.0, -0.7, 0.0, 0.0, -1.0, 0.5]):
            fmu.x[:] = x
            py.x[:] = x
            fmu.output(0.5)
            py.output(0.5)
            assert outputs_of(fmu) == outputs_of(py)
            assert list(fmu.derivatives(0.5)) == list(py.derivatives(0.5))


@pytest.mark.parametrize("n_substeps", [1, 10])
def test_cs_step_is_rk4_substeps_with_inputs_held(plant, blocks, n_substeps):
    """doStep(t, h) = n_substeps RK4 steps of h/n with the inputs held; the Python block
    integrated that way (cosim.testing.integrate) gives the same floats."""
    h = 1e-3
    torque, dist = [0.0, 0.0], [0.0, 0.0]
    start = {"pose0": [0.5, 0.25, 0.3], "wheel_speed0": [1.0, 2.0], "n_substeps": n_substeps}
    fmu = made(FmuBlock, {"path": str(plant.fmu2), "kind": "cs", "start": start},
               {"torque": torque, "disturbance": dist}, blocks, step=h)
    py = made(DiffDrive, {"pose0": start["pose0"], "wheel_speed0": start["wheel_speed0"]},
              {"torque": torque, "disturbance": dist}, blocks, step=h)
    worst = 0.0
    for k in range(300):
        t = k * h
        torque[:] = [2.0 * math.sin(7.0 * t), 1.5 * math.cos(5.0 * t)]
        dist[0] = 0.3 if t > 0.1 else 0.0
        fmu.output(t)
        py.output(t)
        a, b = outputs_of(fmu), outputs_of(py)
        worst = max(worst, max(abs(u - v) / max(1.0, abs(v))
                               for name in a for u, v in zip(a[name], b[name])))
        fmu.update(t)
        integrate(py, t, t + h, h / n_substeps)
    assert worst <= TOL_EXACT
    assert py.x[5] != 1.0 and abs(py.x[2] - 0.3) > 1e-3      # it did move


# ---- per-output dependencies ------------------------------------------------------------
@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
def test_probe_outputs_depend_on_the_listed_inputs(probe, blocks, which):
    b = made(FmuBlock, {"path": str(getattr(probe, which))}, None, blocks)
    deps = {p.name: p.depends for p in b.port_specs()[1]}
    assert deps == {"y": ("u",), "step_out": (), "n_out": ("n_in",), "events": (),
                    "flag_out": ("flag_in",)}


def test_feedthrough_override_narrows_and_widens_dependencies(plant, blocks, tmp_path):
    b = made(FmuBlock, {"path": str(plant.fmu2), "feedthrough": {"torque": False}}, None,
             blocks)
    ins, outs = b.port_specs()
    assert [(p.name, p.feedthrough) for p in ins] == [("torque", False), ("disturbance", True)]
    assert {p.name: p.depends for p in outs}["wheel_accel"] == ("disturbance",)
    # wheel_accel declared to read only the torque: disturbance is then no feedthrough,
    # and feedthrough: {disturbance: true} makes every output depend on it
    narrow = rewrite(plant.fmu2, tmp_path / "narrow.fmu", r'dependencies="14 15 16 17 37 38"/>'
                     r'(\s*<!-- wheel_accel)', r'dependencies="14 15 37 38"/>\1')
    n = made(FmuBlock, {"path": str(narrow)}, None, blocks, name="n")
    assert [p.feedthrough for p in n.port_specs()[0]] == [True, False]
    assert {p.name: p.depends for p in n.port_specs()[1]}["wheel_accel"] == ("torque",)
    w = made(FmuBlock, {"path": str(narrow), "feedthrough": {"disturbance": True}}, None,
             blocks, name="w")
    deps = {p.name: p.depends for p in w.port_specs()[1]}
    assert deps["pose"] == ("disturbance",) and deps["wheel_accel"] == ("torque", "disturbance")


def _drop_output_deps(src: Path, tmp_path: Path) -> Path:
    """The plant FMU without output dependencies: every output depends on every input."""
    dst = tmp_path / "conservative.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                a, b = text.index("<Outputs>"), text.index("</Outputs>")
                text = text[:a] + re.sub(r' dependencies="[^"]*"', "", text[a:b]) + text[b:]
                data = text.encode()
            zout.writestr(item, data)
    return dst


def test_rac_only_diagram_has_no_algebraic_loop(plant, tmp_path):
    diagram = FMU_DIAGRAMS / "rac_none_plant_fmu_me.yaml"
    model = elaborate(load(diagram, [f"robot.plant.path={plant.fmu2}"]))
    assert model.loops == []
    order = evaluation_order(model.nodes, model.wires, model.loops)
    # pose before the controller, wheel_accel (torque feedthrough) after the motor
    assert order.index("robot.plant") < order.index("controller.rac") < order.index("robot.motor") \
        < len(order) - 1 - order[::-1].index("robot.plant")
    assert main(["validate", str(diagram), "--set", f"robot.plant.path={plant.fmu2}"]) == 0
    # the same FMU without per-output dependencies closes plant -> rac -> motor -> plant
    bad = _drop_output_deps(plant.fmu2, tmp_path)
    with pytest.raises(DiagramError, match="algebraic loop") as e:
        elaborate(load(diagram, [f"robot.plant.path={bad}"]))
    assert "controller.rac" in str(e.value) and "robot.plant" in str(e.value)


# ---- through the engine: cosim compare against the Python plant --------------------------
def _run(diagram: Path, out: Path, *sets: str, stop: float = 2.0) -> Path:
    argv = ["run", str(diagram), "-o", str(out), "--stop-time", str(stop), "--quiet"]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 0
    return out


@pytest.fixture(scope="module")
def traces(plant, tmp_path_factory):
    d = tmp_path_factory.mktemp("plant_runs")
    at = f"robot.plant.path={plant.fmu2}"
    half = "simulation.step=0.0005"
    return {
        "python": _run(PAPER / "rac_afc_harmonic.yaml", d / "python.mcap"),
        "me": _run(FMU_DIAGRAMS / "rac_afc_harmonic_plant_fmu_me.yaml", d / "me.mcap", at),
        "cs": _run(FMU_DIAGRAMS / "rac_afc_harmonic_plant_fmu.yaml", d / "cs.mcap", at),
        "python_half": _run(PAPER / "rac_afc_harmonic.yaml", d / "python_half.mcap", half,
                            stop=1.0),
        "cs_half": _run(FMU_DIAGRAMS / "rac_afc_harmonic_plant_fmu.yaml", d / "cs_half.mcap",
                        at, half, stop=1.0),
        "rac_python": _run(PAPER / "rac_none.yaml", d / "rac_python.mcap", stop=1.0),
        "rac_me": _run(FMU_DIAGRAMS / "rac_none_plant_fmu_me.yaml", d / "rac_me.mcap", at,
                       stop=1.0),
    }


def test_plant_diagrams_differ_in_one_line():
    for name in ("rac_afc_harmonic_plant_fmu_me.yaml", "rac_afc_harmonic_plant_fmu.yaml",
                 "rac_none_plant_fmu_me.yaml"):
        lines = [ln for ln in (FMU_DIAGRAMS / name).read_text().splitlines()
                 if ln.strip() and not ln.lstrip().startswith("#")]
        assert lines[0].startswith("extends:") and len(lines) == 4
        robot = re.search(r"diagram: (robot/plant_fmu\w*\.yaml)", lines[-1])   # the robot variant
        variant = [ln for ln in (FMU_DIAGRAMS / robot[1]).read_text().splitlines()
                   if ln.strip() and not ln.lstrip().startswith("#")]
        assert variant[0] == "extends: ../../paper/subsystems/robot.yaml" and len(variant) == 4
        assert "type: fmu" in variant[-1] and "start: $robot" in variant[-1]


@pytest.mark.parametrize("a,b,samples", [("me", "python", 201), ("rac_me", "rac_python", 101)])
def test_me_plant_matches_python_plant(traces, a, b, samples):
    diffs = compare(traces[a], traces[b])
    assert {d.topic for d in diffs} >= {"/robot/plant/pose", "/robot/motor/tau", "/controller/rac/error"}
    assert all(d.samples == samples for d in diffs)
    worst = max(diffs, key=lambda d: d.max_rel)
    assert worst.max_rel <= TOL_EXACT, worst


def _max_diff(a: Path, b: Path, topic: str, field: str, until: float) -> float:
    sa, sb = read_signals(a, [topic])[topic], read_signals(b, [topic])[topic]
    (ta, fa), (tb, fb) = (sa.t_ns, sa.fields), (sb.t_ns, sb.fields)
    n = min(len(ta), len(tb))
    assert (ta[:n] == tb[:n]).all()
    keep = ta[:n] <= until * 1e9
    return float(abs(fa[field][:n][keep] - fb[field][:n][keep]).max())


def test_cs_plant_matches_python_within_the_hold_error(traces):
    d = {f"{x.topic}.{x.field}": x for x in compare(traces["cs"], traces["python"])}
    # the path is ~1 m long after 2 s; the held plant outputs shift it by < 0.5 mm
    for f in ("x", "y", "phi"):
        assert d[f"/robot/plant/pose.{f}"].max_abs <= 5e-4, d[f"/robot/plant/pose.{f}"]
    assert d["/robot/plant/pose.x"].max_abs > 1e-6                       # it is a real difference
    for f in ("/robot/motor/tau.right", "/robot/motor/tau.left", "/controller/afc/disturbance_est.right",
              "/controller/afc/disturbance_est.left"):
        assert d[f].max_rel <= 1e-6, d[f]
    # first order in h: halving the step halves it (RK4 substeps alone would give h^4)
    full = _max_diff(traces["cs"], traces["python"], "/robot/plant/pose", "x", 1.0)
    half = _max_diff(traces["cs_half"], traces["python_half"], "/robot/plant/pose", "x", 1.0)
    assert 1.8 < full / half < 2.2, (full, half)


# ---- bad parameters ---------------------------------------------------------------------
@pytest.mark.parametrize("sets,said", [
    (["robot.plant.start.m=-1"], "m must be > 0 kg, got -1"),
    (["robot.plant.start.m_w=20"], "m_w must be in [0, m/2] (m = 31 kg includes both wheels), got 20"),
    (["robot.plant.start.m=2", "robot.plant.start.m_w=1", "robot.plant.start.d=1", "robot.plant.start.I=0.01"],
     "is not positive definite"),
    (["robot.plant.kind=cs", "robot.plant.start.n_substeps=0"], "n_substeps must be >= 1, got 0"),
])
def test_bad_parameters_fail_in_one_line(plant, capsys, sets, said):
    argv = ["run", str(FMU_DIAGRAMS / "rac_none_plant_fmu_me.yaml"), "--no-record",
            "--stop-time", "0.01", "--quiet", "--set", f"robot.plant.path={plant.fmu2}"]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "block 'robot.plant'" in err and "fmi2ExitInitializationMode returned fmi2Error" in err
    assert said in err


def test_bad_parameter_fmi3(plant, blocks):
    with pytest.raises(DiagramError, match=r"fmi3ExitInitializationMode returned fmi3Error "
                                           r".*I_w must be > 0 kg m\^2, got -0.1"):
        made(FmuBlock, {"path": str(plant.fmu3), "start": {"I_w": -0.1}}, None, blocks)
