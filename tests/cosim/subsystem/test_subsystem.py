"""Sub-diagrams: flattening, hierarchical names, --set, record, sweeps, bad input."""
from __future__ import annotations

import re
import textwrap
from pathlib import Path

import numpy as np
import pytest

import cosim
from cosim.cli import main
from cosim.recording import read_signals
from cosim.subsystem import compose
from cosim.diagram import Selection

ROOT = Path(__file__).resolve().parents[3]
EX = ROOT / "diagrams" / "examples"

LOOP = """\
name: loop
inports: [r]
outports: [y, e]
parameters: {k: 2.0}
blocks:
  err: {type: sum, params: {signs: "+-"}}
  g: {type: gain, params: {k: $k}}
  int: {type: integrator}
connections:
  - r -> err.u1
  - int.y -> err.u2, y
  - err.y -> g.u, e
  - g.y -> int.u
"""
TOP = """\
name: top
simulation: {step: 0.01, stop_time: 1.0, solver: rk4}
blocks:
  src: {type: step, params: {time: 0.1, after: 1.0}}
  a: {type: subsystem, params: {diagram: sub/loop.yaml, k: 3.0}}
connections:
  - src.y -> a.r
record: [a.int.y, a.y, a.e]
"""


def _write(tmp_path: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(textwrap.dedent(text), encoding="utf-8")
    return tmp_path / next(iter(files))


def _run(diagram, trace, overrides=()):
    cosim.run(str(diagram), trace=str(trace), overrides=list(overrides))
    return read_signals(str(trace), None)


def test_demo_subsystem_trace_equals_flat_demo(tmp_path):
    flat = _run(ROOT / "diagrams" / "demo.yaml", tmp_path / "flat.mcap")
    sub = _run(EX / "demo_subsystem.yaml", tmp_path / "sub.mcap")
    pairs = {"/ref/y": "/ref/y", "/plant/y": "/servo/plant/y", "/err/y": "/servo/err/y",
             "/sat/y": "/servo/sat/y"}
    assert set(sub) == set(pairs.values())
    for f, s in pairs.items():
        assert np.array_equal(flat[f].t, sub[s].t)
        assert np.array_equal(flat[f]["value"], sub[s]["value"]), f   # bit for bit
        assert len(flat[f].t) == 5001


def test_flattened_names_params_and_record(tmp_path):
    top = _write(tmp_path, {"top.yaml": TOP, "sub/loop.yaml": LOOP})
    spec = cosim.load(top)
    assert list(spec.blocks) == ["src", "a.err", "a.g", "a.int"]
    assert spec.blocks["a.g"].params["k"] == 3.0          # the including block's value
    sig = _run(top, tmp_path / "t.mcap")
    assert set(sig) == {"/a/int/y", "/a/y", "/a/e"}         # an outport keeps its name
    assert np.array_equal(sig["/a/int/y"]["value"], sig["/a/y"]["value"])
    # y' = k (r - y): y(1) = 1 - exp(-3 * 0.9)
    assert sig["/a/y"]["value"][-1] == pytest.approx(1 - np.exp(-2.7), rel=1e-6)
    assert sig["/a/e"]["value"][-1] == pytest.approx(np.exp(-2.7), rel=1e-5)


def test_set_reaches_inner_blocks_and_parameters(tmp_path):
    top = _write(tmp_path, {"top.yaml": TOP, "sub/loop.yaml": LOOP})
    assert cosim.load(top, ["a.g.k=5"]).blocks["a.g"].params["k"] == 5
    assert cosim.load(top, ["a.k=4"]).blocks["a.g"].params["k"] == 4
    spec = cosim.load(top, ["a.g={type: gain, params: {k: 7}}"])
    assert spec.blocks["a.g"].params["k"] == 7
    sig = _run(top, tmp_path / "t.mcap", ["a.g.k=1"])
    assert sig["/a/y"]["value"][-1] == pytest.approx(1 - np.exp(-0.9), rel=1e-6)


def test_nested_and_registered_subsystems(tmp_path):
    mid = """\
    name: mid
    inports: [u]
    outports: [y]
    parameters: {k: 1.0}
    subsystems: {loop: loop.yaml}
    blocks:
      inner: {type: loop, params: {k: $k}}
      out: {type: gain, params: {k: 10.0}}
    connections:
      - u -> inner.r
      - inner.y -> out.u
      - out.y -> y
    """
    top = """\
    name: top
    simulation: {step: 0.01, stop_time: 1.0, solver: rk4}
    blocks:
      src: {type: step, params: {time: 0.1, after: 1.0}}
      m: {type: subsystem, params: {diagram: sub/mid.yaml, k: 3.0}}
      probe: {type: gain, params: {k: 1.0}}
    connections:
      - src.y -> m.u
      - m.y[0] -> probe.u
    record: [m.inner.int.y, probe.y]
    """
    f = _write(tmp_path, {"top.yaml": top, "sub/mid.yaml": mid, "sub/loop.yaml": LOOP})
    spec = cosim.load(f, ["m.inner.g.k=2"])
    assert "m.inner.g" in spec.blocks and spec.blocks["m.inner.g"].params["k"] == 2
    assert set(spec.subsystems) == {"m", "m.inner"}
    sig = _run(f, tmp_path / "t.mcap")
    y = sig["/m/inner/int/y"]["value"]
    assert sig["/probe/y"]["value"][-1] == pytest.approx(10 * y[-1], rel=1e-12)
    assert y[-1] == pytest.approx(1 - np.exp(-2.7), rel=1e-6)


def test_explain_shows_the_hierarchy(tmp_path, capsys):
    top = _write(tmp_path, {"top.yaml": TOP, "sub/loop.yaml": LOOP})
    assert main(["explain", str(top)]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^  a \(subsystem: .*loop.yaml; in: r; out: y, e\): err, g, int$", out,
                     re.M), out


def test_paths_inside_a_subsystem_resolve_from_its_file(tmp_path):
    # an FMU-free check: an extends of the sub-diagram is read from the sub-diagram's folder
    base = LOOP.replace("name: loop\n", "")
    files = {"top.yaml": TOP, "sub/loop.yaml": "extends: base/loop_base.yaml\nname: loop\n",
             "sub/base/loop_base.yaml": base}
    top = _write(tmp_path, files)
    assert "a.int" in cosim.load(top).blocks


def test_selection_composition():
    s = Selection(None, 2, None, "2:")
    assert compose(s, Selection((1,), text="1")).indices == (3,)
    assert compose(Selection((4, 5, 6), text="4,5,6"), Selection(None, 1, 3, "1:3")).indices == (5, 6)
    with pytest.raises(ValueError):
        compose(Selection((4, 5), text="4,5"), Selection((2,), text="2"))


def test_sweep_over_a_hierarchical_path(tmp_path):
    from cosim.sweep import run_sweep
    # the swept --set path is hierarchical; a metric names top-level blocks only
    # (``a.int.y`` would read as block.port.field), so the output goes through a probe
    text = TOP.replace("connections:\n", "  probe: {type: gain, params: {k: 1.0}}\n"
                       "connections:\n  - a.y -> probe.u\n").replace(
        "record: [a.int.y, a.y, a.e]", "record: [probe.y]")
    top = _write(tmp_path, {"top.yaml": text, "sub/loop.yaml": LOOP})
    sweep = tmp_path / "s.yaml"
    sweep.write_text("name: s\ndiagram: top.yaml\ngrid:\n  a.g.k: [1.0, 3.0]\n"
                     "metrics:\n  last: final(probe.y)\n", encoding="utf-8")
    res = run_sweep(sweep, tmp_path / "out", workers=1)
    last = sorted(float(r["last"]) for r in res.rows)
    assert last == pytest.approx([1 - np.exp(-0.9), 1 - np.exp(-2.7)], rel=1e-6)
    assert top.exists()


BAD = [
    ("cycle direct", {"sub/loop.yaml": LOOP.replace(
        "  int: {type: integrator}\n", "  int: {type: integrator}\n  me: {type: subsystem, "
        "params: {diagram: loop.yaml}}\n")}, r"subsystem cycle: .*loop.yaml -> .*loop.yaml",
     "sub/loop.yaml:9:"),
    ("cycle indirect", {"sub/loop.yaml": LOOP.replace(
        "  int: {type: integrator}\n", "  int: {type: integrator}\n  o: {type: subsystem, "
        "params: {diagram: other.yaml}}\n"),
        "sub/other.yaml": "name: o\nblocks:\n  back: {type: subsystem, params: {diagram: loop.yaml}}\n"},
     r"subsystem cycle: .*loop.yaml -> .*other.yaml -> .*loop.yaml", "sub/other.yaml:3:"),
    ("inport unconnected", {"top.yaml": TOP.replace("  - src.y -> a.r\n", "")},
     r"block 'a', port 'r': inport a.r is not connected", "top.yaml:5:3"),
    ("inport named like a block", {"sub/loop.yaml": LOOP.replace("inports: [r]", "inports: [g]")
                                   .replace("r -> err.u1", "g -> err.u1"),
                                   "top.yaml": TOP.replace("src.y -> a.r", "src.y -> a.g")},
     r"'g' is both an inport and a block", "sub/loop.yaml:2:"),
    ("unknown inner param", {"top.yaml": TOP.replace("k: 3.0", "kk: 3.0")},
     r"has no parameter 'kk'.*did you mean 'k'", "top.yaml:5:"),
    ("error inside the sub-diagram", {"sub/loop.yaml": LOOP.replace("type: integrator",
                                                                    "type: integratr")},
     r"block 'a.int': unknown block type 'integratr'", "sub/loop.yaml:8:"),
    ("unknown outport", {"top.yaml": TOP.replace("record: [a.int.y, a.y, a.e]",
                                                 "blocks2: 0").replace("blocks2: 0", "")
                         + "  - a.z -> nothing.u\n"},
     r"subsystem 'a' has no outport 'z'", "top.yaml:"),
    ("outport undriven", {"sub/loop.yaml": LOOP.replace("outports: [y, e]", "outports: [y, e, w]")},
     r"outport 'w' of subsystem 'a' is not driven", "sub/loop.yaml:3:"),
    ("missing sub-diagram", {"top.yaml": TOP.replace("sub/loop.yaml", "sub/none.yaml")},
     r"sub-diagram .*none.yaml' not found", "top.yaml:5:"),
    ("running a diagram with inports", {"top.yaml": LOOP},
     r"inport 'r' is not connected: a diagram with inports runs only inside", "top.yaml:2:"),
    ("bad --set into a subsystem", {}, r"--set a.g.kp=1: error: block 'a.g': unknown parameter "
                                       r"'kp'", None),
]


@pytest.mark.parametrize("name,changes,pattern,where", BAD, ids=[b[0] for b in BAD])
def test_bad_subsystem_input(tmp_path, capsys, name, changes, pattern, where):
    files = {"top.yaml": TOP, "sub/loop.yaml": LOOP}
    files.update(changes)
    top = _write(tmp_path, files)
    extra = ["--set", "a.g.kp=1"] if name.startswith("bad --set") else []
    code = main(["run", str(top), "-o", str(tmp_path / "t.mcap"), "--quiet"] + extra)
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    assert re.search(pattern, err), err
    if where:
        assert f"{tmp_path}/{where}" in err, err
    assert len([ln for ln in err.splitlines() if ln.strip()]) == 1, err
